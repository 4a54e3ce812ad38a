/**
 * @file mat.c
 * @brief Fixed-size matrix helpers (see mat.h).
 */
#include "fsw/mat.h"

#include <math.h>

void mat_nn_zero(mat_nn_t *m)
{
    for (size_t i = 0u; i < MAT_N; i++) {
        for (size_t j = 0u; j < MAT_N; j++) {
            m->a[i][j] = 0.0;
        }
    }
}

void mat_nn_mul_vec(const mat_nn_t *m, const double v[MAT_N], double out[MAT_N])
{
    for (size_t i = 0u; i < MAT_N; i++) {
        double acc = 0.0;
        for (size_t j = 0u; j < MAT_N; j++) {
            acc += m->a[i][j] * v[j];
        }
        out[i] = acc;
    }
}

double mat_nn_quad(const mat_nn_t *m, const double v[MAT_N])
{
    double mv[MAT_N];
    double q = 0.0;
    mat_nn_mul_vec(m, v, mv);
    for (size_t i = 0u; i < MAT_N; i++) {
        q += v[i] * mv[i];
    }
    return q;
}

void mat_nn_symmetrise(mat_nn_t *m)
{
    for (size_t i = 0u; i < MAT_N; i++) {
        for (size_t j = i + 1u; j < MAT_N; j++) {
            const double avg = 0.5 * (m->a[i][j] + m->a[j][i]);
            m->a[i][j] = avg;
            m->a[j][i] = avg;
        }
    }
}

void mat_nn_transpose(mat_nn_t *m)
{
    for (size_t i = 0u; i < MAT_N; i++) {
        for (size_t j = i + 1u; j < MAT_N; j++) {
            const double t = m->a[i][j];
            m->a[i][j] = m->a[j][i];
            m->a[j][i] = t;
        }
    }
}

bool mat_nn_cholesky(const mat_nn_t *a, size_t n, mat_nn_t *l)
{
    bool ok = (n > 0u) && (n <= MAT_N);
    mat_nn_zero(l);
    for (size_t j = 0u; ok && (j < n); j++) {
        double d = a->a[j][j];
        for (size_t k = 0u; k < j; k++) {
            d -= l->a[j][k] * l->a[j][k];
        }
        ok = (d > 0.0) && (isfinite(d) != 0);
        if (ok) {
            const double ljj = sqrt(d);
            l->a[j][j] = ljj;
            for (size_t i = j + 1u; i < n; i++) {
                double s = a->a[i][j];
                for (size_t k = 0u; k < j; k++) {
                    s -= l->a[i][k] * l->a[j][k];
                }
                l->a[i][j] = s / ljj;
            }
        }
    }
    return ok;
}

double mat_nn_innov(const mat_nn_t *p, const double h[MAT_N], double r_var, double ph[MAT_N])
{
    /* p symmetric: p h is the sum of the rows of p weighted by h, read contiguously; the zero
     * entries of h (a measurement row has 1 to 10 of 19 non-zero) are skipped. */
    double s = r_var;
    for (size_t i = 0u; i < MAT_N; i++) {
        ph[i] = 0.0;
    }
    for (size_t j = 0u; j < MAT_N; j++) {
        const double hj = h[j];
        if (hj != 0.0) {
            for (size_t i = 0u; i < MAT_N; i++) {
                ph[i] += hj * p->a[j][i];
            }
        }
    }
    for (size_t i = 0u; i < MAT_N; i++) {
        s += h[i] * ph[i];
    }
    return s;
}

bool mat_nn_joseph_ph(mat_nn_t *p, const double ph[MAT_N], double s, double k_out[MAT_N])
{
    const bool ok = (s > 0.0) && (isfinite(s) != 0);
    if (ok) {
        for (size_t i = 0u; i < MAT_N; i++) {
            k_out[i] = ph[i] / s;
        }
        for (size_t i = 0u; i < MAT_N; i++) {
            const double ki = k_out[i];
            const double phi = ph[i];
            const double ski = s * ki;
            for (size_t j = i; j < MAT_N; j++) {
                const double v = p->a[i][j] - (ki * ph[j]) - (phi * k_out[j]) + (ski * k_out[j]);
                p->a[i][j] = v;
                p->a[j][i] = v;
            }
        }
    }
    return ok;
}

bool mat_nn_joseph(mat_nn_t *p, const double h[MAT_N], double r_var, double k_out[MAT_N], double *s_out)
{
    double ph[MAT_N];
    const double s = mat_nn_innov(p, h, r_var, ph);
    const bool ok = mat_nn_joseph_ph(p, ph, s, k_out);
    if (ok) {
        *s_out = s;
    }
    return ok;
}

vec3_t mat33_mul_vec(const mat33_t *m, vec3_t v)
{
    return vec3_make((m->a[0][0] * v.x) + (m->a[0][1] * v.y) + (m->a[0][2] * v.z),
                     (m->a[1][0] * v.x) + (m->a[1][1] * v.y) + (m->a[1][2] * v.z),
                     (m->a[2][0] * v.x) + (m->a[2][1] * v.y) + (m->a[2][2] * v.z));
}

vec3_t mat33_tmul_vec(const mat33_t *m, vec3_t v)
{
    return vec3_make((m->a[0][0] * v.x) + (m->a[1][0] * v.y) + (m->a[2][0] * v.z),
                     (m->a[0][1] * v.x) + (m->a[1][1] * v.y) + (m->a[2][1] * v.z),
                     (m->a[0][2] * v.x) + (m->a[1][2] * v.y) + (m->a[2][2] * v.z));
}

void mat33_skew(vec3_t a, mat33_t *out)
{
    out->a[0][0] = 0.0;
    out->a[0][1] = -a.z;
    out->a[0][2] = a.y;
    out->a[1][0] = a.z;
    out->a[1][1] = 0.0;
    out->a[1][2] = -a.x;
    out->a[2][0] = -a.y;
    out->a[2][1] = a.x;
    out->a[2][2] = 0.0;
}
