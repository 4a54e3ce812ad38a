/**
 * @file braking.h
 * @brief Main braking (phase 1): full thrust along a scheduled thrust angle, with closed-loop
 *        correction of the angle so that the altitude-vs-speed profile of the table is flown.
 *
 * Schedule: the table gives, at the current inertial speed, the nominal thrust angle p_nom
 * (above local horizontal, opposing the horizontal velocity), altitude h_ref and vertical rate
 * vz_ref. Correction (a second-order loop on the altitude error, with the thrust acceleration
 * as the control authority):
 *     dp = (w^2 (h_ref' - h) + 2 z w (vz_ref - vz)) / (F/m),  |dp| <= dp_max,
 * where h_ref' = h_ref + (h_entry - h_ref_entry) * s and s falls linearly from 1 at the entry
 * speed to 0 at the table's first breakpoint (the gate speed): a start off the nominal altitude (another site elevation, an
 * orbit error) is brought back smoothly, and the gate is always the table's end.
 *
 * Terminal segment (speed below terminal_speed_mps, the last ~30 s): the gate itself is targeted.
 * With the time to the gate speed t = (v - v_gate) / |dv/dt| (dv/dt: thrust and gravity along the
 * velocity, at the current angle), the vertical acceleration that puts
 * the altitude on the gate at that time is az = 2 (h_gate - h - vz t) / t^2, and the angle is
 * asin((az + g - vh^2/r) / (F/m)), blended in from the table angle over the first 20 % of the
 * segment. Below terminal_tgo_min_s the angle is held.
 */
#ifndef FSW_BRAKING_H
#define FSW_BRAKING_H

#include <stdbool.h>

#include "fsw/table.h"
#include "fsw/vec3.h"

typedef struct {
    const btable_t *table;   /**< validated schedule (not owned) */
    double thrust_N;         /**< [N] braking thrust magnitude (full thrust is fuel-optimal) */
    double loop_omega_radps; /**< [rad/s] natural frequency of the altitude-error loop */
    double loop_zeta;        /**< [-] damping ratio of that loop */
    double dpitch_max_deg;   /**< [deg] limit of the correction */
    double min_hspeed_mps;   /**< [m/s] below this the horizontal direction is undefined */
    double terminal_speed_mps; /**< [m/s] below this speed the gate is targeted predictively */
    double terminal_tgo_min_s; /**< [s] the prediction is frozen below this time-to-gate */
    double gate_alt_m;       /**< [m] altitude of the gate */
    double gate_speed_mps;   /**< [m/s] speed at the gate */
    double gravity_mps2;     /**< [m/s^2] local gravity (for the prediction) */
} braking_config_t;

typedef struct {
    bool entered;            /**< entry captured */
    bool have_terminal;      /**< terminal angle held */
    double terminal_pitch_rad; /**< [rad] last terminal angle */
    double alt_offset_m;     /**< [m] entry altitude minus the table's altitude at entry speed */
    double speed_entry_mps;  /**< [m/s] speed at entry */
} braking_state_t;

typedef struct {
    double alt_m;          /**< [m] altitude above the local surface */
    double vz_mps;         /**< [m/s] vertical rate, positive up */
    double speed_mps;      /**< [m/s] inertial speed */
    vec3_t up_mci;         /**< [-] local vertical (unit), MCI */
    vec3_t vh_mci_mps;     /**< [m/s] horizontal velocity, MCI */
    double radius_m;       /**< [m] distance from the Moon's centre */
    double mass_kg;        /**< [kg] estimated mass */
} braking_input_t;

typedef struct {
    vec3_t dir_mci;        /**< [-] thrust direction (unit), MCI */
    double thrust_N;       /**< [N] */
    double pitch_deg;      /**< [deg] commanded thrust angle above local horizontal */
    double pitch_nom_deg;  /**< [deg] table angle at this speed */
    double alt_ref_m;      /**< [m] reference altitude being tracked */
    double vz_ref_mps;     /**< [m/s] reference vertical rate */
} braking_output_t;

void braking_reset(braking_state_t *st);
/** One step. Returns false (out untouched) when an input is not finite or the table lookup fails. */
bool braking_step(const braking_config_t *cfg, braking_state_t *st, const braking_input_t *in,
                  braking_output_t *out);

#endif /* FSW_BRAKING_H */
