/**
 * @file quat.h
 * @brief Hamilton unit quaternions, scalar first [w, x, y, z] (docs/sensors.md).
 *
 * q_a_b rotates b-frame vectors into the a frame: v_a = q_a_b (x) v_b (x) conj(q_a_b), and
 * q_a_c = q_a_b (x) q_b_c. The matching rotation matrix is C_a_b (quat_to_dcm). Pure functions.
 */
#ifndef FSW_QUAT_H
#define FSW_QUAT_H

#include <stdbool.h>

#include "fsw/mat.h"
#include "fsw/vec3.h"

typedef struct {
    double w; /**< [-] scalar part */
    double x; /**< [-] */
    double y; /**< [-] */
    double z; /**< [-] */
} quat_t;

quat_t quat_make(double w, double x, double y, double z);
quat_t quat_identity(void);
/** Hamilton product a (x) b. */
quat_t quat_mul(quat_t a, quat_t b);
quat_t quat_conj(quat_t q);
/** q (x) v (x) conj(q) for a unit q (the matrix form, no quaternion products). */
vec3_t quat_rotate(quat_t q, vec3_t v);
/** exp: the unit quaternion of a rotation by |rv| [rad] about rv (exact; series near 0). */
quat_t quat_from_rotvec(vec3_t rv_rad);
/** log: the rotation vector [rad] of a unit q, angle in [0, pi] (q and -q give the same). */
vec3_t quat_to_rotvec(quat_t q);
/** q / |q| with w >= 0. Returns false (out untouched) when q is not finite or |q| < 1e-6. */
bool quat_normalise(quat_t q, quat_t *out);
bool quat_is_finite(quat_t q);
/** Rotation matrix C of a unit q: C v = q (x) v (x) conj(q). */
void quat_to_dcm(quat_t q, mat33_t *c);
/** Unit quaternion (w >= 0) of a rotation matrix (Shepperd's method: largest pivot). */
quat_t quat_from_dcm(const mat33_t *c);

#endif /* FSW_QUAT_H */
