/**
 * @file thrust.h
 * @brief From a commanded acceleration to an engine command within the engine's limits.
 *
 * thrust vector = m (a_cmd - g); its magnitude is clamped to [thrust_min, thrust_max] (the
 * engine cannot fire below its minimum), its direction kept. Every output is finite: a bad
 * input gives the fallback direction at the minimum thrust and a false return.
 */
#ifndef FSW_THRUST_H
#define FSW_THRUST_H

#include <stdbool.h>

#include "fsw/vec3.h"

typedef struct {
    double thrust_min_N; /**< [N] engine minimum when on (brief: 1500 N) */
    double thrust_max_N; /**< [N] engine maximum (brief: 7500 N) */
} thrust_limits_t;

typedef struct {
    vec3_t dir_mci;  /**< [-] unit thrust direction, MCI */
    double thrust_N; /**< [N] magnitude, within the limits */
    bool saturated;  /**< the demand was outside the limits */
} thrust_cmd_t;

/** Clamp a magnitude to the limits; a non-finite demand gives the minimum and saturated = true. */
double thrust_clamp(const thrust_limits_t *lim, double thrust_N, bool *saturated);
/**
 * Engine command for acc_cmd (total acceleration wanted, incl. gravity) given gravity and mass,
 * all MCI. Returns false when an input is not finite or the mass is not positive (then the
 * output is fallback_dir at the minimum thrust).
 */
bool thrust_from_accel(const thrust_limits_t *lim, vec3_t acc_cmd_mci_mps2, vec3_t g_mci_mps2, double mass_kg,
                       vec3_t fallback_dir_mci, thrust_cmd_t *out);

#endif /* FSW_THRUST_H */
