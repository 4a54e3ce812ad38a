/**
 * @file ins.h
 * @brief Strapdown inertial propagation of the nominal state (position, velocity, attitude in
 *        MCI) from the IMU's delta-v and delta-angle of one flight step (docs/sensors.md,
 *        conventions restated in docs/navigation.md).
 *
 * Per step of dt (50 Hz), with the estimated biases removed first:
 *   dtheta = dtheta_b - b_g dt,  dv = dv_b - b_a dt;
 *   q+ = q (x) exp(dtheta)             (one rotation per step; coning: none within the plant's step, docs/sensors.md)
 *   dv_mci = q+ dv conj(q+)            (specific force at the attitude at the END of the interval:
 *                                       the plant turns its thrust axis at the start of each step and
 *                                       holds it, so the thrust of (t_{k-1}, t_k] is along q(t_k);
 *                                       docs/sensors.md: a perfect IMU then reproduces the truth
 *                                       velocity to 5e-8 m/s. The textbook mid-step attitude would be
 *                                       off by half a slew step, 2e-4 m/s per step while slewing.)
 *   r_mid = r + v dt/2 + dv_mci dt/8,  g_mid = -GM r_mid / |r_mid|^3   (central gravity at the
 *                                                                        midpoint)
 *   v+ = v + dv_mci + g_mid dt,  r+ = r + (v + v+) dt / 2.
 * This is second order: exact for a constant acceleration over the step, local error O(dt^3)
 * (the gravity term g dt^2/8 left out of r_mid moves g_mid by ~1e-10 m/s^2 at 50 Hz).
 */
#ifndef FSW_INS_H
#define FSW_INS_H

#include <stdbool.h>

#include "fsw/mat.h"
#include "fsw/quat.h"
#include "fsw/vec3.h"

typedef struct {
    double gm_m3ps2; /**< [m^3/s^2] lunar GM, 4.9028e12 (docs/sensors.md; as the flight config) */
    double dt_max_s; /**< [s] longest step accepted (a larger gap is refused, not integrated) */
} ins_config_t;

/** The nominal (whole) state the error-state filter corrects. */
typedef struct {
    vec3_t r_mci_m;     /**< [m] position, MCI */
    vec3_t v_mci_mps;   /**< [m/s] velocity, MCI */
    quat_t q_mci_b;     /**< [-] attitude, body to MCI */
    vec3_t ba_b_mps2;   /**< [m/s^2] accelerometer bias estimate, body */
    vec3_t bg_b_radps;  /**< [rad/s] gyro bias estimate, body */
    double t_s;         /**< [s] time of validity */
} ins_state_t;

/** What one propagation step used, for the covariance propagation. */
typedef struct {
    vec3_t f_mci_mps2;  /**< [m/s^2] mean specific force over the step, MCI */
    vec3_t a_mci_mps2;  /**< [m/s^2] mean total acceleration (specific force + gravity), MCI */
    mat33_t c_mci_b;    /**< [-] rotation matrix of the attitude the specific force was rotated with (end of step) */
    double dt_s;        /**< [s] */
} ins_aux_t;

/** Central gravity at r [m/s^2], MCI. r must be non-zero. */
vec3_t ins_gravity(double gm_m3ps2, vec3_t r_mci_m);
/**
 * Advances *s by dt_s with the raw IMU increments (bias-corrected here with s's biases).
 * Returns false and leaves *s and *aux untouched when dt_s is not in (0, dt_max_s], an input is
 * not finite, or the state is degenerate (|r| < 1 m, attitude not normalisable).
 */
bool ins_propagate(const ins_config_t *cfg, ins_state_t *s, vec3_t dv_b_mps, vec3_t dtheta_b_rad, double dt_s,
                   ins_aux_t *aux);

#endif /* FSW_INS_H */
