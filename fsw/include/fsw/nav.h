/**
 * @file nav.h
 * @brief Validation of the navigation input, once, where it enters; and the quantities the
 *        laws need (altitude, vertical rate, horizontal velocity, gravity).
 *
 * The Moon rotates (omega_moon_radps about MCI z, param 107 moon_rotation_radps): guidance flies
 * relative to the rotating surface. nav_derive hands the laws the velocity relative to the ground,
 * v_g = v - w x r (w = omega z), in MCI axes, and every speed from it; positions stay MCI at the
 * step's time, and the targets the flight software holds in MCI turn with the surface each step
 * (nav_turn_with_moon). The laws model the motion in this instantaneously Moon-fixed frame as
 * dv_g/dt = a_thrust + g, leaving out the frame's terms: Coriolis -2 w x v_g and centrifugal
 * -w x (w x r) (docs/architecture.md, "The rotating Moon": how large they are, where they are
 * absorbed). omega = 0: the non-rotating Moon, v_g = v bit for bit.
 */
#ifndef FSW_NAV_H
#define FSW_NAV_H

#include <stdbool.h>
#include <stdint.h>

#include "fsw/vec3.h"

typedef struct {
    double gm_m3ps2;          /**< [m^3/s^2] */
    double surface_radius_m;  /**< [m] nominal surface radius (geometric altitude) */
    double radius_min_m;      /**< [m] plausible |r| */
    double radius_max_m;      /**< [m] */
    double speed_max_mps;     /**< [m/s] plausible |v| */
    double max_age_s;         /**< [s] nav older than this is stale */
    double alt_valid_max_m;   /**< [m] altimeter sanity limit */
    double omega_moon_radps;  /**< [rad/s] the Moon's rotation about MCI z (0: not rotating) */
} nav_limits_t;

typedef struct {
    vec3_t r_mci_m;           /**< [m] position, MCI at the step's time */
    vec3_t v_mci_mps;         /**< [m/s] velocity relative to the ground, v - w x r, MCI axes (the laws') */
    vec3_t v_inertial_mci_mps; /**< [m/s] inertial velocity, MCI (the navigation's) */
    vec3_t up_mci;          /**< [-] local vertical (unit) */
    double radius_m;        /**< [m] |r| */
    double alt_m;           /**< [m] altitude used by the laws */
    bool alt_geometric;     /**< alt_m from |r| - surface radius, the altimeter not used */
    double vz_mps;          /**< [m/s] vertical rate relative to the ground, positive up */
    vec3_t vh_mci_mps;      /**< [m/s] horizontal velocity relative to the ground, MCI axes */
    double hspeed_mps;      /**< [m/s] its magnitude */
    double speed_mps;       /**< [m/s] speed relative to the ground */
    vec3_t g_mci_mps2;      /**< [m/s^2] central gravity at r */
    double gravity_mps2;    /**< [m/s^2] its magnitude GM / |r|^2 */
    double geometric_alt_m; /**< [m] |r| - nominal surface radius (whatever the altimeter) */
} nav_derived_t;

/** True when the position/velocity solution is usable at time t_s (flag, finite, range, age). */
bool nav_solution_ok(const nav_limits_t *lim, double t_s, double nav_t_s, vec3_t r_mci_m, vec3_t v_mci_mps,
                     bool valid);
/** True when an altimeter reading is usable. */
bool nav_altimeter_ok(const nav_limits_t *lim, double altimeter_m, bool valid);
/**
 * Derived quantities of a solution accepted by nav_solution_ok (r, v inertial, MCI). The altitude is
 * the altimeter's when alt_ok, else geometric. Velocities relative to the ground (lim->omega_moon_radps).
 */
void nav_derive(const nav_limits_t *lim, vec3_t r_mci_m, vec3_t v_mci_mps, double altimeter_m, bool alt_ok,
                nav_derived_t *d);
/** [m/s] velocity relative to the ground of the Moon rotating at omega about z: v - omega z x r
 *  (v itself, exactly, when omega = 0). */
vec3_t nav_ground_velocity(double omega_radps, vec3_t r_mci_m, vec3_t v_mci_mps);
/** A point (or direction) fixed on the Moon, MCI components, turned with it by omega dt about z:
 *  Rz(omega dt) p (p itself when omega dt = 0). */
vec3_t nav_turn_with_moon(double omega_radps, double dt_s, vec3_t p_mci);
/** Central gravity acceleration at r [m/s^2], MCI. */
vec3_t nav_gravity(double gm_m3ps2, vec3_t r_mci_m);
/**
 * Dead reckoning over dt_s: the state (r, v, MCI) moved under central gravity at r and the thrust
 * acceleration a_thrust (MCI), one constant-acceleration step: r += v dt + a dt^2 / 2, v += a dt.
 */
void nav_propagate(double gm_m3ps2, vec3_t a_thrust_mci_mps2, double dt_s, vec3_t *r_mci_m, vec3_t *v_mci_mps);

#endif /* FSW_NAV_H */
