/**
 * @file phase_laws.h
 * @brief The law of each phase descriptor, for the step (fsw.c): the configuration's values a
 *        descriptor names (altitudes, timeouts), and one law step on this step's navigation.
 */
#ifndef FSW_PHASE_LAWS_H
#define FSW_PHASE_LAWS_H

#include <stdbool.h>

#include "fsw/fsw.h"
#include "fsw/nav.h"

/** An engine command, and what the law says of it. */
typedef struct {
    bool engine_on;
    double thrust_N;  /**< [N] */
    vec3_t dir_mci;   /**< [-] unit, MCI */
    bool saturated;   /**< the demand was outside the engine limits */
    bool feasible;    /**< the law's plan meets its limits */
} fsw_command_t;

/** [m] an altitude of the phase table (phase.h) from the configuration; its target vertical rate
 *  [m/s] in *vz_mps when not NULL. PHASE_ALT_NONE is -inf (never reached). */
double fsw_phase_altitude(const fsw_config_t *cfg, phase_alt_t a, double *vz_mps);
/** [s] a timeout of the phase table (PHASE_TIMEOUT_NONE: +inf). */
double fsw_phase_timeout(const fsw_config_t *cfg, phase_timeout_t t);
/** The throttle law's configuration for a phase's law parameters; fixed_end (a descent to a fixed
 *  altitude, THROTTLE_PLAN): the vertical counts down to min(tgo_floor_s, tgo_min_s). */
throttle_config_t fsw_throttle_cfg(const fsw_config_t *cfg, const fsw_descent_law_t *law, throttle_mode_t mode,
                                   bool fixed_end);
/**
 * One step of the law of the current phase and stage (phase.h) into *cmd. nav is NULL when there
 * is no navigation state: then only the laws that need none run (engine off, safe hold) and *cmd
 * is left as given (the caller's held command). Returns false when the law gave no command.
 */
bool fsw_run_law(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav, fsw_command_t *cmd);

#endif /* FSW_PHASE_LAWS_H */
