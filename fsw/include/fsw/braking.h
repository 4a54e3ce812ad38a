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
 * speed to 0 at the gate speed: a start off the nominal altitude (another site elevation, an
 * orbit error) is brought back smoothly, and the gate is always the table's end.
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
} braking_config_t;

typedef struct {
    bool entered;            /**< entry captured */
    double alt_offset_m;     /**< [m] entry altitude minus the table's altitude at entry speed */
    double speed_entry_mps;  /**< [m/s] speed at entry */
} braking_state_t;

typedef struct {
    double alt_m;          /**< [m] altitude above the local surface */
    double vz_mps;         /**< [m/s] vertical rate, positive up */
    double speed_mps;      /**< [m/s] inertial speed */
    vec3_t up_mci;         /**< [-] local vertical (unit), MCI */
    vec3_t vh_mci_mps;     /**< [m/s] horizontal velocity, MCI */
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
