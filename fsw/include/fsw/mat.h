/**
 * @file mat.h
 * @brief Small fixed-size matrices for the navigation filter, on caller-owned storage.
 *
 * Sizes are compile-time constants: MAT_N (20, the error state of fsw/eskf.h) and 3x3.
 * Matrices are wrapped in structs so that const-correct pointers can be passed in C11.
 * Nothing allocates; every loop runs a fixed count.
 */
#ifndef FSW_MAT_H
#define FSW_MAT_H

#include <stdbool.h>
#include <stddef.h>

#include "fsw/vec3.h"

/** Dimension of the square matrices (the filter's error state). */
#define MAT_N 20u

/** MAT_N x MAT_N matrix, row-major: a[row][col]. */
typedef struct {
    double a[MAT_N][MAT_N];
} mat_nn_t;

/** 3x3 matrix, row-major. A rotation matrix C_x_y maps y-frame vectors into x: v_x = C v_y. */
typedef struct {
    double a[3][3];
} mat33_t;

/** Sets every element of m to zero. */
void mat_nn_zero(mat_nn_t *m);
/** out = m v. */
void mat_nn_mul_vec(const mat_nn_t *m, const double v[MAT_N], double out[MAT_N]);
/** v^T m v. */
double mat_nn_quad(const mat_nn_t *m, const double v[MAT_N]);
/** m = (m + m^T) / 2. */
void mat_nn_symmetrise(mat_nn_t *m);
/** m = m^T, in place. */
void mat_nn_transpose(mat_nn_t *m);
/**
 * Cholesky factor of the leading n x n block of the symmetric a: a = l l^T, l lower triangular
 * (the rest of l zero). Returns false when a pivot is not positive and finite (a not positive
 * definite) or n is 0 or above MAT_N.
 */
bool mat_nn_cholesky(const mat_nn_t *a, size_t n, mat_nn_t *l);
/** Innovation variance s = h^T p h + r_var of a scalar measurement row h; writes ph = p h (p symmetric). */
double mat_nn_innov(const mat_nn_t *p, const double h[MAT_N], double r_var, double ph[MAT_N]);
/**
 * Scalar measurement update of the symmetric covariance p in Joseph form, from ph = p h and
 * s = h^T p h + r_var (mat_nn_innov): k = ph / s and
 *   p = (I - k h^T) p (I - k h^T)^T + k r_var k^T = p - k ph^T - ph k^T + s k k^T,
 * the exact expansion of the Joseph form for any gain k (so a gain error enters to second order,
 * as in the product form), computed on the upper triangle and mirrored: symmetric by
 * construction, about 5 flops per element instead of the product form's 3 passes. Writes the gain
 * to k_out. Returns false (p untouched) when s is not positive and finite.
 */
bool mat_nn_joseph_ph(mat_nn_t *p, const double ph[MAT_N], double s, double k_out[MAT_N]);
/** mat_nn_innov then mat_nn_joseph_ph; writes s to *s_out. */
bool mat_nn_joseph(mat_nn_t *p, const double h[MAT_N], double r_var, double k_out[MAT_N], double *s_out);

/** out = m v. */
vec3_t mat33_mul_vec(const mat33_t *m, vec3_t v);
/** out = m^T v. */
vec3_t mat33_tmul_vec(const mat33_t *m, vec3_t v);
/** Cross-product matrix: skew(a) b = a x b. */
void mat33_skew(vec3_t a, mat33_t *out);

#endif /* FSW_MAT_H */
