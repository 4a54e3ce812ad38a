/**
 * @file nav.c
 * @brief Navigation input validation and derived quantities (see nav.h).
 */
#include "fsw/nav.h"

#include <math.h>

bool nav_solution_ok(const nav_limits_t *lim, double t_s, double nav_t_s, vec3_t r_mci_m, vec3_t v_mci_mps,
                     bool valid)
{
    bool ok = valid && vec3_is_finite(r_mci_m) && vec3_is_finite(v_mci_mps) && (isfinite(nav_t_s) != 0) &&
              (isfinite(t_s) != 0);
    if (ok) {
        const double radius_m = vec3_norm(r_mci_m);
        const double age_s = t_s - nav_t_s;
        ok = (radius_m >= lim->radius_min_m) && (radius_m <= lim->radius_max_m) &&
             (vec3_norm(v_mci_mps) <= lim->speed_max_mps) && (age_s >= 0.0) && (age_s <= lim->max_age_s);
    }
    return ok;
}

bool nav_altimeter_ok(const nav_limits_t *lim, double altimeter_m, bool valid)
{
    return valid && (isfinite(altimeter_m) != 0) && (altimeter_m >= -10.0) && (altimeter_m <= lim->alt_valid_max_m);
}

vec3_t nav_gravity(double gm_m3ps2, vec3_t r_mci_m)
{
    const double rn = vec3_norm(r_mci_m);
    return vec3_scale(r_mci_m, -gm_m3ps2 / (rn * rn * rn));
}

vec3_t nav_ground_velocity(double omega_radps, vec3_t r_mci_m, vec3_t v_mci_mps)
{
    vec3_t v = v_mci_mps;
    if (omega_radps != 0.0) {
        /* w x r with w = (0, 0, omega) */
        v = vec3_sub(v_mci_mps, vec3_make(-omega_radps * r_mci_m.y, omega_radps * r_mci_m.x, 0.0));
    }
    return v;
}

vec3_t nav_turn_with_moon(double omega_radps, double dt_s, vec3_t p_mci)
{
    vec3_t p = p_mci;
    const double a = omega_radps * dt_s;
    if (a != 0.0) {
        const double c = cos(a);
        const double s = sin(a);
        p = vec3_make((c * p_mci.x) - (s * p_mci.y), (s * p_mci.x) + (c * p_mci.y), p_mci.z);
    }
    return p;
}

void nav_derive(const nav_limits_t *lim, vec3_t r_mci_m, vec3_t v_mci_mps, double altimeter_m, bool alt_ok,
                nav_derived_t *d)
{
    const vec3_t v_ground = nav_ground_velocity(lim->omega_moon_radps, r_mci_m, v_mci_mps);
    d->r_mci_m = r_mci_m;
    d->v_mci_mps = v_ground;
    d->v_inertial_mci_mps = v_mci_mps;
    d->radius_m = vec3_norm(r_mci_m);
    d->up_mci = vec3_scale(r_mci_m, 1.0 / d->radius_m); /* radius >= radius_min_m > 0 (checked) */
    d->alt_geometric = !alt_ok;
    d->geometric_alt_m = d->radius_m - lim->surface_radius_m;
    d->alt_m = alt_ok ? altimeter_m : d->geometric_alt_m;
    d->vz_mps = vec3_dot(v_ground, d->up_mci);
    d->vh_mci_mps = vec3_reject(v_ground, d->up_mci);
    d->hspeed_mps = vec3_norm(d->vh_mci_mps);
    d->speed_mps = vec3_norm(v_ground);
    d->g_mci_mps2 = nav_gravity(lim->gm_m3ps2, r_mci_m);
    d->gravity_mps2 = lim->gm_m3ps2 / (d->radius_m * d->radius_m);
}

void nav_propagate(double gm_m3ps2, vec3_t a_thrust_mci_mps2, double dt_s, vec3_t *r_mci_m, vec3_t *v_mci_mps)
{
    const vec3_t a = vec3_add(nav_gravity(gm_m3ps2, *r_mci_m), a_thrust_mci_mps2);
    *r_mci_m = vec3_add(*r_mci_m, vec3_add(vec3_scale(*v_mci_mps, dt_s), vec3_scale(a, 0.5 * dt_s * dt_s)));
    *v_mci_mps = vec3_add(*v_mci_mps, vec3_scale(a, dt_s));
}
