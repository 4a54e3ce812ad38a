/**
 * @file quintic_law.h
 * @brief The quintic law: a three-axis quintic plan from the current state to a phase target,
 *        re-solved every step, with the time-to-go chosen under limits. It flies the descent of
 *        phases 3-5 by default (descent_law = 0), the hover hold (fine avoidance), and is the fallback
 *        of the fast-adjustment and coast-brake laws.
 *
 * Axes are east, north, up of a target frame (inertial, since the Moon does not rotate). The
 * vertical channel (up) is the throttle law of the descent; the horizontal channels are set by
 * the divert module (to a site, or free position with the velocity nulled).
 *
 * Each step the plan is the quintic from the current position and velocity, with zero initial
 * jerk, to the target (position, rate, acceleration) in T: the minimum-integral-jerk-squared path
 * when the initial acceleration is free (its natural boundary condition is jerk(0) = 0). Its
 * initial acceleration is the command:
 *     a_cmd = (20 D - 8 E T + af T^2) / (3 T^2),  D = pf - p0 - v0 T,  E = vf - v0,
 * a closed-loop law like Apollo's E-guidance (12 D / T^2 - 6 E / T + af, the quartic case), with
 * softer gains. With the position free (velocity nulling) the plan is the quartic with
 * a_cmd = (3 (vf - v0) / T - af) / 2. As T counts down the gains grow as 1/T^2; below
 * tgo_floor_s T is held there (a fixed-horizon approach, damping 0.77); a fly-through target
 * (vf != 0) releases its vertical position there and holds the rate (throttle_fly_through).
 *
 * Time-to-go: the shortest T in [tgo_min, tgo_max] whose plan keeps the thrust within the engine
 * limits (with margins) and the vertical rate within the speed limit (if the vehicle starts
 * faster, or the target rate is faster, that rate is the limit). Found by a geometric scan and a bisection, fixed loop
 * counts. It is searched on entry and on a new target; then T counts down. Every
 * research_period_s while T is above tgo_freeze_s the running plan is checked: if it now breaks a
 * hard limit (engine, tilt, speed) T is searched again; if not it is kept, so the plan does not
 * recede. Arrival is declared on the state, when every error is inside its tolerance.
 * In HOLD mode T is a fixed horizon (station keeping, e.g. the hover).
 */
#ifndef FSW_QUINTIC_LAW_H
#define FSW_QUINTIC_LAW_H

#include <stdbool.h>
#include <stdint.h>

#include "fsw/quintic.h"
#include "fsw/vec3.h"

#define PLAN_AXES 3u
#define PLAN_AXIS_UP 2u
#define TGO_SCAN_POINTS 24u
#define TGO_BISECT_ITERS 12u
#define PLAN_SAMPLES 16u
/** Weight of the hard limits against the slew-rate limit in a plan's violation. */
#define PLAN_HARD_WEIGHT 1000.0

/** End condition of an axis: FIXED (pf, vf, af) imposed, or FREE_POS (position left free). */
typedef enum { PLAN_END_FIXED = 0, PLAN_END_FREE_POS = 1 } plan_end_t;

/** Boundary conditions of the three axes (east, north, up) [m, m/s, m/s^2]; a0 is an output. */
typedef struct {
    quintic_bc_t axis[PLAN_AXES];
    plan_end_t end[PLAN_AXES];
} plan_bc_t;

typedef struct {
    quintic_t axis[PLAN_AXES];
    double T_s;          /**< [s] time-to-go of this plan */
    double violation;    /**< [-] 0 when every limit holds, else the weighted sum of the two below */
    double violation_hard; /**< [-] relative excess over the engine, tilt and speed limits */
    double violation_slew; /**< [-] relative excess over the slew-rate limit */
} plan_t;

typedef struct {
    double speed_limit_mps;  /**< [m/s] max |vertical rate| along the plan */
    double thrust_min_N;     /**< [N] engine minimum */
    double thrust_max_N;     /**< [N] engine maximum */
    double thrust_lo_margin; /**< [-] plan thrust >= thrust_min * (1 + margin) */
    double thrust_hi_margin; /**< [-] plan thrust <= thrust_max * (1 - margin) */
    double tilt_max_deg;     /**< [deg] max angle of the thrust from the target frame's up */
    double slew_max_dps;     /**< [deg/s] max rotation rate of the thrust direction */
    double tgo_min_s;        /**< [s] scan range */
    double tgo_max_s;        /**< [s] */
} tgo_limits_t;

typedef enum { THROTTLE_PLAN = 0, THROTTLE_HOLD = 1 } throttle_mode_t;

typedef struct {
    tgo_limits_t lim;
    throttle_mode_t mode;
    double hold_horizon_s;     /**< [s] fixed T in HOLD mode */
    double research_period_s;  /**< [s] time between T searches */
    double tgo_freeze_s;       /**< [s] no search below this T */
    double tgo_floor_s;        /**< [s] T is not counted below this */
    double tgo_floor_up_s;     /**< [s] ... on the vertical axis (the throttle needs no slew: it may be
                                *   shorter than tgo_floor_s, which the tilt's slew rate sets) */
    double arrive_pos_m;       /**< [m] position error of arrival (vertical axis, if fixed) */
    double arrive_hpos_m;      /**< [m] position error of arrival (horizontal axes, if fixed) */
    double arrive_vel_mps;     /**< [m/s] rate error of arrival (every axis) */
    double dt_s;               /**< [s] step */
} throttle_config_t;

typedef struct {
    bool active;             /**< a plan is running (cleared on reset / new target) */
    double tgo_s;            /**< [s] time-to-go now */
    double since_search_s;   /**< [s] time since the last search */
    bool feasible;           /**< last search met every limit */
} throttle_state_t;

typedef struct {
    vec3_t acc_cmd_mps2;     /**< [m/s^2] commanded total acceleration (incl. gravity), target frame */
    double tgo_s;            /**< [s] time-to-go of the plan used */
    bool arrived;            /**< PLAN mode: every position and rate error inside its tolerance */
    bool feasible;           /**< the plan meets the limits */
} throttle_output_t;

/** Command acceleration of one axis for a time-to-go T (the plan's a0, see above). */
double plan_initial_accel(const quintic_bc_t *bc, plan_end_t end, double T_s);
/** Solve the three axes for a given T: a0 from plan_initial_accel, pf of free axes from T. */
bool plan_solve(const plan_bc_t *bc, double T_s, plan_t *plan);
/**
 * Limit violation of a plan: 0 if, at PLAN_SAMPLES instants over [0, T], the thrust m |a(t) - g|
 * stays in the margins, its tilt from up within tilt_max, its rotation rate within slew_max (the
 * engine axis can follow) and |vz(t)| within the speed limit; otherwise the sum of the relative
 * excesses.
 * g_enu_mps2 is the gravity acceleration in the target frame (held constant over the plan).
 */
double plan_violation(const tgo_limits_t *lim, plan_t *plan, double mass_kg, vec3_t g_enu_mps2, double vz0_mps);
/** Shortest feasible T (or the least-violating candidate). Returns false if no plan solves. */
bool throttle_select_tgo(const tgo_limits_t *lim, const plan_bc_t *bc, double mass_kg, vec3_t g_enu_mps2,
                         plan_t *best);

void throttle_reset(throttle_state_t *st);
/** A fixed vertical end with a rate (|vf| > arrive_vel_mps) is flown through: once T counts below
 *  tgo_floor_s the vertical position is released and the rate held at vf (a held floor would
 *  otherwise settle 0.4 |vf| T above the target, never crossing it). */
bool throttle_fly_through(const throttle_config_t *cfg, const plan_bc_t *bc);
/** Every position and rate error of bc inside the arrival tolerances of cfg (free-position axes: rate only). */
bool throttle_at_target(const throttle_config_t *cfg, const plan_bc_t *bc);
/**
 * One step of the law. `bc` is the current state (p0, v0, a0 per axis) and the target.
 * Returns false (out untouched) when no plan can be solved (non-finite input).
 */
bool throttle_step(const throttle_config_t *cfg, throttle_state_t *st, const plan_bc_t *bc, double mass_kg,
                   vec3_t g_enu_mps2, throttle_output_t *out);

#endif /* FSW_QUINTIC_LAW_H */
