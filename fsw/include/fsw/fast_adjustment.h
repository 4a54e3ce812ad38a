/**
 * @file fast_adjustment.h
 * @brief The fast-adjustment law (phase 2): null the horizontal speed and turn the thrust
 *        vertical (the structure of the fuel optimum, docs/optimal.md).
 */
#ifndef FSW_FAST_ADJUSTMENT_H
#define FSW_FAST_ADJUSTMENT_H

#include <stdbool.h>
#include <stdint.h>

#include "fsw/vec3.h"

/*
 * The fuel optimum of phase 2 (tools/optimal, docs/optimal.md) nulls the horizontal speed at
 * full thrust, then turns the thrust vertical at the slew limit while the engine is at its
 * minimum, and carries on falling at minimum thrust: the descent is not braked before the
 * coarse avoidance's final burn. The law flies that structure in closed loop:
 *   segment A (nulling): thrust F_hi, opposing the horizontal velocity, raised by the pitch p_A
 *     that is re-solved every step (bisection) as the smallest pitch whose predicted path, to the
 *     end of segment B, stays at or above end_alt_m and ends with a vertical rate at or above
 *     vz_min_mps;
 *   segment B (rotation): thrust F_lo, sin p = 1 - vh m w / F_lo: the pitch that reaches 90 deg
 *     at the rate w exactly when the horizontal speed vh reaches 0 (it is also the feedback: a
 *     larger vh keeps the thrust lower). A switches to B when that pitch reaches p_A;
 *   segment C: thrust F_lo, vertical, once vh <= hspeed_done_mps.
 * Prediction (constant mass and gravity over the ~12 s; the centripetal vh^2/r < 1e-3 m/s^2 is
 * neglected): A lasts tA = (vh - vhB) / (F_hi cos pA / m), vhB = (1 - sin pA) F_lo / (m w), with
 * vertical acceleration F_hi sin pA / m - g; B lasts tB = (pi/2 - pA) / w and adds
 *   dvz = F_lo cos pA / (m w) - g tB,
 *   dh  = vzA tB + (F_lo / m) (tB cos pA / w - (1 - sin pA) / w^2) - g tB^2 / 2.
 * When even pitch_max_deg cannot meet the end conditions, the law reports infeasible (the caller
 * then flies its fallback).
 */

/** The law's parameters (fsw_config_t.fast_adjustment; the vehicle's limits and the gate altitude
 *  come from the rest of the configuration, see fastadj_limits()). */
typedef struct {
    double thrust_hi_margin;  /**< [-] segment A thrust = thrust_max (1 - this) */
    double thrust_lo_margin;  /**< [-] segments B, C thrust = thrust_min (1 + this) */
    double slew_fraction;     /**< [-] the rotation to vertical uses this fraction of the slew rate */
    double end_margin_m;      /**< [m] the law aims to be vertical with vh = 0 this far above the gate */
    double end_speed_max_mps; /**< [m/s] fastest descent accepted there */
    double tilt_max_deg;      /**< [deg] segment A's pitch >= 90 - this */
    double pitch_max_deg;     /**< [deg] upper end of segment A's pitch search (a little short of vertical,
                               *   where the nulling would take unboundedly long) */
    double hspeed_done_mps;   /**< [m/s] horizontal speed below which the thrust is vertical (C) */
} fastadj_config_t;

/** The law's limits in physical units, from its parameters and the vehicle (fastadj_limits). */
typedef struct {
    double thrust_hi_N;      /**< [N] thrust of segment A (full thrust: fuel-optimal) */
    double thrust_lo_N;      /**< [N] thrust of segments B and C (the engine minimum: fuel-optimal) */
    double rotate_rate_dps;  /**< [deg/s] rate of the rotation to vertical (inside the slew limit) */
    double end_alt_m;        /**< [m] altitude at which the thrust is to be vertical with vh = 0 */
    double vz_min_mps;       /**< [m/s] fastest vertical rate accepted there (negative: down) */
    double pitch_min_deg;    /**< [deg] search range of segment A's pitch */
    double pitch_max_deg;    /**< [deg] */
    double hspeed_done_mps;  /**< [m/s] horizontal speed below which the thrust is vertical (C) */
} fastadj_limits_t;

typedef struct {
    double alt_m;          /**< [m] altitude above the local surface */
    double vz_mps;         /**< [m/s] vertical rate, positive up */
    vec3_t up_mci;         /**< [-] local vertical (unit), MCI */
    vec3_t vh_mci_mps;     /**< [m/s] horizontal velocity, MCI */
    double mass_kg;        /**< [kg] estimated mass (over the thrust-acceleration scale) */
    double gravity_mps2;   /**< [m/s^2] local gravity GM / r^2 */
} fastadj_input_t;

typedef enum { FASTADJ_NULLING = 0, FASTADJ_ROTATING = 1, FASTADJ_VERTICAL = 2 } fastadj_segment_t;

typedef struct {
    fastadj_segment_t segment; /**< current segment (never goes back) */
    bool have_back;            /**< back_mci is set */
    vec3_t back_mci;           /**< [-] horizontal thrust direction (opposing the horizontal velocity), MCI */
} fastadj_state_t;

typedef struct {
    vec3_t dir_mci;          /**< [-] thrust direction (unit), MCI */
    double thrust_N;         /**< [N] */
    double pitch_deg;        /**< [deg] thrust angle above local horizontal */
    fastadj_segment_t segment;
    bool feasible;           /**< segment A found a pitch meeting the end conditions (B, C: true) */
    double pred_alt_m;       /**< [m] predicted altitude at the end of the rotation (A only, else 0) */
    double pred_vz_mps;      /**< [m/s] predicted vertical rate there (A only, else 0) */
} fastadj_output_t;

/** The limits of the law from its parameters, the engine (thrust_min_N, thrust_max_N), the slew
 *  rate and the gate altitude. */
fastadj_limits_t fastadj_limits(const fastadj_config_t *cfg, double thrust_min_N, double thrust_max_N,
                                double slew_rate_dps, double gate_alt_m);
void fastadj_reset(fastadj_state_t *st);
/**
 * Predicted altitude and vertical rate at the end of the rotation, and the lowest altitude on
 * the way, for segment A at pitch pA_rad from altitude alt_m, horizontal speed vh_mps, vertical
 * rate vz_mps and mass_kg (see above). The end conditions: lowest altitude >= end_alt_m and end
 * rate >= vz_min_mps.
 */
void fastadj_predict(const fastadj_limits_t *lim, double gravity_mps2, double alt_m, double vh_mps, double vz_mps,
                     double mass_kg, double pA_rad, double *alt_end_m, double *vz_end_mps, double *alt_min_m);
/**
 * Horizontal travel and duration of the law (segments A and B) from a start state, at segment
 * A's pitch pA re-solved as in flight (targeting: the gate point whose fast adjustment ends over
 * the target). A: x = vh tA - F_hi cos pA tA^2 / (2 m); B, from vhB' = vh - F_hi cos pA tA / m:
 *   x = vhB' tB - (F_lo / (m w)) (cos pA / w - tB sin pA).
 */
void fastadj_travel(const fastadj_limits_t *lim, double gravity_mps2, double alt_m, double vh_mps, double vz_mps,
                    double mass_kg, double *travel_m, double *dur_s);
/** One step. Returns false (out untouched) when an input is not finite. */
bool fastadj_step(const fastadj_limits_t *lim, fastadj_state_t *st, const fastadj_input_t *in,
                  fastadj_output_t *out);

#endif /* FSW_FAST_ADJUSTMENT_H */
