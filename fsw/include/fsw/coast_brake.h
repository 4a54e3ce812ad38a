/**
 * @file coast_brake.h
 * @brief The coast-brake law: the descent of phases 3-5 when descent_law = 1 (the default is the
 *        quintic law) (coarse avoidance, the fine avoidance's
 *        descent to 30 m, slow descent), with the quintic law (quintic_law.h) as its capture.
 */
#ifndef FSW_COAST_BRAKE_H
#define FSW_COAST_BRAKE_H

#include <stdbool.h>

#include "fsw/quintic_law.h"
#include "fsw/vec3.h"

/*
 * The fuel optimum of a descent to a point under the engine's limits (tools/optimal,
 * docs/optimal.md) is bang-bang in the vertical: fall at minimum thrust, then brake at maximum
 * thrust so as to arrive at the target rate exactly at the target height (fuel ~ time: every
 * second of the descent costs the weight's impulse). The law flies that structure in closed loop:
 *   coast:   thrust F_c = thrust_min (1 + thrust_lo_margin); its horizontal part (the divert)
 *            within the tilt limit takes from the vertical part; at the speed limit the descent
 *            rate is held there instead (gain speed_gain_ps);
 *   burn:    once the deceleration needed to reach the target rate at the target height,
 *            a = (s^2 - sf^2) / (2 x) (s: descent speed, sf: target descent speed, x: height
 *            above the target), reaches the planned a_b = F_b / m - g, F_b = thrust_max
 *            (1 - thrust_hi_margin), the law commands a every step (constant-deceleration
 *            guidance; thrust_max - F_b is the authority for errors). Within freeze_speed_mps of
 *            the target rate the last a is held, and on the last step it is cut to what ends on
 *            the target rate;
 *   height:  x is the measured height through a velocity-aided complementary filter,
 *            x <- x - s dt, then x <- x + k (x_meas - x), k = dt / height_filter_s (altimeter
 *            noise divided by ~sqrt(2 / k); a velocity error integrates into it only over ~1/k steps);
 *   divert:  the quintic to the horizontal target (DIVERT_TO_SITE in bc) with T = the vertical
 *            plan's time-to-go (at least tgo_floor_s), limited to the tilt and, in the burn, to
 *            what the vertical demand leaves within thrust_max (the vertical has priority);
 *   arrival: every axis inside the arrival tolerances (as the quintic law, on the filtered height);
 *   capture: the quintic plan (throttle_step) flies the rest of the phase when the engine cannot
 *            shape a coast-brake (a_c or a_b <= 0), when the divert does not fit the vertical plan
 *            (on the first step of a target, its initial horizontal acceleration above
 *            divert_excess x what the coast or burn can give), after passing below the target or
 *            reversing past the target rate.
 * The vertical plan: coast at a_c = g - F_c / m (down) up to the speed limit, then brake at
 * a_b; the switch speed vs solves vs^2 (1/(2 a_c) + 1/(2 a_b)) = x + s^2/(2 a_c) + sf^2/(2 a_b).
 */
typedef struct {
    throttle_config_t base;   /**< limits, margins, arrival tolerances, floor, dt (and the capture's T search) */
    double freeze_speed_mps;  /**< [m/s] the burn's deceleration is held this close to the target rate */
    double speed_gain_ps;     /**< [1/s] gain of the descent-rate hold at the speed limit */
    double height_filter_s;   /**< [s] time constant of the height filter */
    double divert_excess;     /**< [-] divert demand / availability above which the quintic flies */
} coast_brake_config_t;

typedef struct {
    throttle_state_t quintic; /**< the capture's quintic plan; its tgo_s and feasible are the law's telemetry */
    bool braking;            /**< the final burn has begun (latched) */
    bool frozen;             /**< its deceleration is held for the last metres per second */
    double brake_acc_mps2;   /**< [m/s^2] the held deceleration */
    bool capture;            /**< fallback: the quintic plan finishes the approach */
    bool have_height;        /**< height_m is initialised */
    double height_m;         /**< [m] height above the vertical target, filtered (velocity-aided) */
} coast_brake_state_t;

/** A new target: everything cleared. */
void coast_brake_reset(coast_brake_state_t *st);

/**
 * One step of the coast-brake law. bc: the current state and the target (vertical: pf,
 * vf <= 0; horizontal: DIVERT_TO_SITE), in the target frame; g_enu: gravity there. out->acc_cmd
 * is the total acceleration (incl. gravity) as for throttle_step; out->tgo_s the vertical plan's
 * time to the target. Returns false (out untouched) when no command can be formed (non-finite
 * input or configuration).
 */
bool coast_brake_step(const coast_brake_config_t *cfg, coast_brake_state_t *st, const plan_bc_t *bc, double mass_kg,
                  vec3_t g_enu_mps2, throttle_output_t *out);
/**
 * Time of the vertical plan from height x_m above the target at descent speed s_mps (positive
 * down) to the descent speed sf_mps >= 0: coast at a_c_mps2 (down, > 0) up to the speed limit
 * v_lim_mps, cruise, brake at a_b_mps2 (> 0); if s is already past the switch, a constant
 * deceleration from now. Returns false when an argument is out of range (x < 0, a <= 0, ...).
 */
bool coast_brake_plan_time(double x_m, double s_mps, double sf_mps, double a_c_mps2, double a_b_mps2,
                       double v_lim_mps, double *t_s);

#endif /* FSW_COAST_BRAKE_H */
