/**
 * @file thrust.c
 * @brief Acceleration to engine command with limits (see thrust.h).
 */
#include "fsw/thrust.h"

#include <math.h>

double thrust_clamp(const thrust_limits_t *lim, double thrust_N, bool *saturated)
{
    double f = lim->thrust_min_N;
    *saturated = true;
    if (isfinite(thrust_N) != 0) {
        if (thrust_N > lim->thrust_max_N) {
            f = lim->thrust_max_N;
        } else if (thrust_N < lim->thrust_min_N) {
            f = lim->thrust_min_N;
        } else {
            f = thrust_N;
            *saturated = false;
        }
    }
    return f;
}

bool thrust_from_accel(const thrust_limits_t *lim, vec3_t acc_cmd_mci_mps2, vec3_t g_mci_mps2, double mass_kg,
                       vec3_t fallback_dir_mci, thrust_cmd_t *out)
{
    bool ok = vec3_is_finite(acc_cmd_mci_mps2) && vec3_is_finite(g_mci_mps2) && (isfinite(mass_kg) != 0) &&
              (mass_kg > 0.0);
    vec3_t dir = fallback_dir_mci;
    double demand_N = lim->thrust_min_N;
    if (ok) {
        const vec3_t f_mci_N = vec3_scale(vec3_sub(acc_cmd_mci_mps2, g_mci_mps2), mass_kg);
        demand_N = vec3_norm(f_mci_N);
        if (!vec3_unit(f_mci_N, 1e-6, &dir)) {
            dir = fallback_dir_mci; /* zero demand: keep pointing where we were told */
        }
    }
    out->dir_mci = dir;
    out->thrust_N = thrust_clamp(lim, demand_N, &out->saturated);
    out->saturated = out->saturated || !ok; /* a rejected demand is reported as saturated too */
    return ok;
}
