/**
 * @file quintic_law.c
 * @brief The quintic law and its time-to-go selection (see quintic_law.h).
 */
#include "fsw/quintic_law.h"

#include <math.h>

double plan_initial_accel(const quintic_bc_t *bc, plan_end_t end, double T_s)
{
    double a0;
    if (end == PLAN_END_FREE_POS) {
        /* Rate profile v0 + a0 t + k t^3 (zero initial jerk) meeting vf and af at T. */
        a0 = 0.5 * (((3.0 * (bc->vf - bc->v0)) / T_s) - bc->af);
    } else {
        const double D = bc->pf - bc->p0 - (bc->v0 * T_s);
        const double E = bc->vf - bc->v0;
        a0 = ((20.0 * D) - (8.0 * E * T_s) + (bc->af * T_s * T_s)) / (3.0 * T_s * T_s);
    }
    return a0;
}

bool plan_solve(const plan_bc_t *bc, double T_s, plan_t *plan)
{
    bool ok = (isfinite(T_s) != 0) && (T_s > 0.0);
    for (uint32_t k = 0u; (k < PLAN_AXES) && ok; k++) {
        quintic_bc_t b = bc->axis[k];
        b.a0 = plan_initial_accel(&b, bc->end[k], T_s);
        if (bc->end[k] == PLAN_END_FREE_POS) {
            /* Where the quartic of the rate profile ends: the integral of v0 + a0 t + k t^3. */
            b.pf = b.p0 + (b.v0 * T_s) + (0.5 * b.a0 * T_s * T_s) + ((b.af - b.a0) * T_s * T_s / 12.0);
        }
        ok = quintic_solve(&b, T_s, &plan->axis[k]);
    }
    if (ok) {
        plan->T_s = T_s;
        plan->violation = 0.0;
    }
    return ok;
}

static double excess(double value, double limit)
{
    return (value > limit) ? ((value - limit) / fmax(fabs(limit), 1e-9)) : 0.0;
}

static double excess_abs(double value, double limit) { return (value > limit) ? (value - limit) : 0.0; }

/** The limits of one search, computed once (the same expressions as per candidate before). */
typedef struct {
    double f_hi;         /**< [N] thrust ceiling with margin */
    double f_lo;         /**< [N] thrust floor with margin */
    double v_lim;        /**< [m/s] vertical speed limit */
    double cos_tilt_max; /**< cosine of the tilt limit */
    double slew_rps;     /**< [rad/s] slew rate limit */
} viol_lim_t;

static viol_lim_t viol_limits(const tgo_limits_t *lim, double vz0_mps)
{
    viol_lim_t vl;
    vl.f_hi = lim->thrust_max_N * (1.0 - lim->thrust_hi_margin);
    vl.f_lo = lim->thrust_min_N * (1.0 + lim->thrust_lo_margin);
    vl.v_lim = fmax(lim->speed_limit_mps, fabs(vz0_mps) + 1e-6);
    vl.cos_tilt_max = cos(lim->tilt_max_deg * FSW_RAD_PER_DEG);
    vl.slew_rps = lim->slew_max_dps * FSW_RAD_PER_DEG;
    return vl;
}

/** One sample of a plan: specific thrust |f|, its up component, vertical rate, turn rate. */
typedef struct {
    double fn;     /**< [m/s^2] |a - g| */
    double fz;     /**< [m/s^2] up component of a - g */
    double vz;     /**< [m/s] vertical rate */
    double rate;   /**< [rad/s] |f x j| / |f|^2 (valid when fn > 1e-9) */
} plan_sample_t;

static double sample_time(const plan_t *plan, uint32_t i)
{
    return plan->T_s * (double)i / (double)(PLAN_SAMPLES - 1u);
}

/** Specific thrust a - g at t (its derivative is the jerk) into f; returns |f|.
 *  vec3_sub, vec3_cross, vec3_norm are written out here and below (the same expressions,
 *  without the calls). */
static inline double sample_thrust(const plan_t *plan, vec3_t g_enu_mps2, double t, double f[3])
{
    const quintic_t *q = plan->axis;
    f[0] = quintic_acc(&q[0], t) - g_enu_mps2.x;
    f[1] = quintic_acc(&q[1], t) - g_enu_mps2.y;
    f[2] = quintic_acc(&q[2], t) - g_enu_mps2.z;
    return sqrt((f[0] * f[0]) + (f[1] * f[1]) + (f[2] * f[2]));
}

/** [rad/s] turn rate |f x j| / |f|^2 of the thrust direction at t (fn > 1e-9). */
static inline double sample_rate(const plan_t *plan, double t, const double f[3], double fn)
{
    const quintic_t *q = plan->axis;
    const double jx = quintic_jerk(&q[0], t);
    const double jy = quintic_jerk(&q[1], t);
    const double jz = quintic_jerk(&q[2], t);
    const double cx = (f[1] * jz) - (f[2] * jy);
    const double cy = (f[2] * jx) - (f[0] * jz);
    const double cz = (f[0] * jy) - (f[1] * jx);
    return sqrt((cx * cx) + (cy * cy) + (cz * cz)) / (fn * fn);
}

static plan_sample_t plan_sample(const plan_t *plan, vec3_t g_enu_mps2, uint32_t i)
{
    const double t = sample_time(plan, i);
    double f[3];
    plan_sample_t s;
    s.fn = sample_thrust(plan, g_enu_mps2, t, f);
    s.fz = f[2];
    s.vz = quintic_vel(&plan->axis[PLAN_AXIS_UP], t);
    s.rate = (s.fn > 1e-9) ? sample_rate(plan, t, f, s.fn) : 0.0;
    return s;
}

static double violation_of(const viol_lim_t *vl, plan_t *plan, double mass_kg, vec3_t g_enu_mps2)
{
    double thrust_hi = 0.0;
    double thrust_lo = HUGE_VAL;
    double vz_max = 0.0;
    double cos_tilt_min = 1.0;
    double rate_max_rps = 0.0;
    for (uint32_t i = 0u; i < PLAN_SAMPLES; i++) {
        const plan_sample_t s = plan_sample(plan, g_enu_mps2, i);
        const double f = mass_kg * s.fn;
        thrust_hi = fmax(thrust_hi, f);
        thrust_lo = fmin(thrust_lo, f);
        vz_max = fmax(vz_max, fabs(s.vz));
        if (s.fn > 1e-9) {
            cos_tilt_min = fmin(cos_tilt_min, s.fz / s.fn);
            rate_max_rps = fmax(rate_max_rps, s.rate);
        }
    }
    /* Hard limits (engine, tilt, speed) outweigh the slew rate, which the attitude loop can
     * exceed for a moment at the cost of a lag: the least-violating fallback keeps the former. */
    const double hard = excess(thrust_hi, vl->f_hi) + excess(-thrust_lo, -vl->f_lo) + excess(vz_max, vl->v_lim) +
                        excess_abs(vl->cos_tilt_max, cos_tilt_min);
    const double slew = excess(rate_max_rps, vl->slew_rps);
    const double v = (PLAN_HARD_WEIGHT * hard) + slew;
    plan->violation_hard = (isfinite(hard) != 0) ? hard : HUGE_VAL;
    plan->violation_slew = (isfinite(slew) != 0) ? slew : HUGE_VAL;
    return (isfinite(v) != 0) ? v : HUGE_VAL;
}

/** violation_of(...) <= 0 without its value: stops at the first sample over a limit. Every
 *  excess term is > 0 exactly when its running max (min) passes the limit, and fmax/fmin skip
 *  a NaN sample as the comparisons below do, so the answer is the same. */
static bool plan_feasible(const viol_lim_t *vl, const plan_t *plan, double mass_kg, vec3_t g_enu_mps2)
{
    bool ok = !(0.0 > vl->f_hi) && !(0.0 > vl->v_lim) && !(vl->cos_tilt_max > 1.0) && !(0.0 > vl->slew_rps);
    for (uint32_t i = 0u; (i < PLAN_SAMPLES) && ok; i++) {
        /* the cheap tests first: the jerks and the turn rate only when the rest passes */
        const double t = sample_time(plan, i);
        double fv[3];
        const double fn = sample_thrust(plan, g_enu_mps2, t, fv);
        const double f = mass_kg * fn;
        ok = !(f > vl->f_hi) && !(f < vl->f_lo) && !(fabs(quintic_vel(&plan->axis[PLAN_AXIS_UP], t)) > vl->v_lim);
        if (ok && (fn > 1e-9)) {
            ok = !(vl->cos_tilt_max > (fv[2] / fn)) && !(sample_rate(plan, t, fv, fn) > vl->slew_rps);
        }
    }
    return ok;
}

double plan_violation(const tgo_limits_t *lim, plan_t *plan, double mass_kg, vec3_t g_enu_mps2, double vz0_mps)
{
    const viol_lim_t vl = viol_limits(lim, vz0_mps);
    return violation_of(&vl, plan, mass_kg, g_enu_mps2);
}

/** The vertical rate the speed limit must at least allow: the target rate itself is inside it
 *  (a fly-through target at the limit). */
static double bc_vz0(const plan_bc_t *bc)
{
    const quintic_bc_t *up = &bc->axis[PLAN_AXIS_UP];
    return fmax(fabs(up->v0), fabs(up->vf));
}

static bool evaluate_vl(const viol_lim_t *vl, const plan_bc_t *bc, double mass_kg, vec3_t g_enu_mps2, double T_s,
                        plan_t *plan)
{
    bool ok = plan_solve(bc, T_s, plan);
    if (ok) {
        plan->violation = violation_of(vl, plan, mass_kg, g_enu_mps2);
    }
    return ok;
}

static bool evaluate(const tgo_limits_t *lim, const plan_bc_t *bc, double mass_kg, vec3_t g_enu_mps2, double T_s,
                     plan_t *plan)
{
    const viol_lim_t vl = viol_limits(lim, bc_vz0(bc));
    return evaluate_vl(&vl, bc, mass_kg, g_enu_mps2, T_s, plan);
}

/** evaluate(...) and violation <= 0, the plan (violations 0) written only then. */
static bool evaluate_feasible(const viol_lim_t *vl, const plan_bc_t *bc, double mass_kg, vec3_t g_enu_mps2,
                              double T_s, plan_t *plan)
{
    plan_t p;
    bool ok = plan_solve(bc, T_s, &p) && plan_feasible(vl, &p, mass_kg, g_enu_mps2);
    if (ok) {
        p.violation = 0.0;
        p.violation_hard = 0.0;
        p.violation_slew = 0.0;
        *plan = p;
    }
    return ok;
}

bool throttle_fly_through(const throttle_config_t *cfg, const plan_bc_t *bc)
{
    return (bc->end[PLAN_AXIS_UP] == PLAN_END_FIXED) && (fabs(bc->axis[PLAN_AXIS_UP].vf) > cfg->arrive_vel_mps);
}

/** The boundary conditions the counting plan flies: below the floor a fly-through target's
 *  vertical position is released (the rate is held at vf until the phase's altitude gate). */
static plan_bc_t counting_bc(const throttle_config_t *cfg, const throttle_state_t *st, const plan_bc_t *bc)
{
    plan_bc_t b = *bc;
    if ((st->tgo_s < cfg->tgo_floor_up_s) && throttle_fly_through(cfg, bc)) {
        b.end[PLAN_AXIS_UP] = PLAN_END_FREE_POS;
    }
    return b;
}

static double scan_time(const tgo_limits_t *lim, uint32_t k)
{
    const double ratio = lim->tgo_max_s / lim->tgo_min_s;
    return lim->tgo_min_s * pow(ratio, (double)k / (double)(TGO_SCAN_POINTS - 1u));
}

/** The scan's first feasible candidate (its plan into best, its time into t_first, the last
 *  solvable infeasible time before it into t_prev); feasibility only, each candidate stops at
 *  its first sample over a limit. The infeasible candidates' values are not needed: a feasible
 *  one (violation 0) is always below them and becomes the least-violating choice. */
static bool scan_first_feasible(const tgo_limits_t *lim, const viol_lim_t *vl, const plan_bc_t *bc, double mass_kg,
                                vec3_t g_enu_mps2, plan_t *best, double *t_prev, double *t_first)
{
    bool found = false;
    for (uint32_t k = 0u; (k < TGO_SCAN_POINTS) && !found; k++) {
        const double T = scan_time(lim, k);
        plan_t p;
        if (plan_solve(bc, T, &p)) {
            found = plan_feasible(vl, &p, mass_kg, g_enu_mps2);
            if (found) {
                p.violation = 0.0;
                p.violation_hard = 0.0;
                p.violation_slew = 0.0;
                *best = p;
                *t_first = T;
            } else {
                *t_prev = T;
            }
        }
    }
    return found;
}

/** No feasible candidate: the least violating one over the whole scan (false if none solves). */
static bool scan_least_violating(const tgo_limits_t *lim, const viol_lim_t *vl, const plan_bc_t *bc, double mass_kg,
                                 vec3_t g_enu_mps2, plan_t *best)
{
    bool have = false;
    plan_t cand;
    for (uint32_t k = 0u; k < TGO_SCAN_POINTS; k++) {
        if (evaluate_vl(vl, bc, mass_kg, g_enu_mps2, scan_time(lim, k), &cand)) {
            if (!have || (cand.violation < best->violation)) {
                *best = cand;
                have = true;
            }
        }
    }
    return have;
}

bool throttle_select_tgo(const tgo_limits_t *lim, const plan_bc_t *bc, double mass_kg, vec3_t g_enu_mps2,
                         plan_t *best)
{
    const viol_lim_t vl = viol_limits(lim, bc_vz0(bc));
    double t_prev = lim->tgo_min_s;
    double t_first = lim->tgo_min_s;
    /* Geometric scan: the first feasible candidate, or else the least violating one. */
    const bool found = scan_first_feasible(lim, &vl, bc, mass_kg, g_enu_mps2, best, &t_prev, &t_first);
    const bool have = found || scan_least_violating(lim, &vl, bc, mass_kg, g_enu_mps2, best);
    /* Bisection between the last infeasible and the first feasible candidate. */
    if (found && (t_first > lim->tgo_min_s)) {
        double lo = t_prev;
        double hi = t_first;
        for (uint32_t i = 0u; i < TGO_BISECT_ITERS; i++) {
            const double mid = 0.5 * (lo + hi);
            if (evaluate_feasible(&vl, bc, mass_kg, g_enu_mps2, mid, best)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
    }
    return have;
}

void throttle_reset(throttle_state_t *st)
{
    st->active = false;
    st->tgo_s = 0.0;
    st->since_search_s = 0.0;
    st->feasible = false;
}

bool throttle_at_target(const throttle_config_t *cfg, const plan_bc_t *bc)
{
    bool in = true;
    for (uint32_t k = 0u; k < PLAN_AXES; k++) {
        const quintic_bc_t *b = &bc->axis[k];
        const double tol_m = (k == PLAN_AXIS_UP) ? cfg->arrive_pos_m : cfg->arrive_hpos_m;
        const bool pos_ok = (bc->end[k] == PLAN_END_FREE_POS) || (fabs(b->pf - b->p0) <= tol_m);
        in = in && pos_ok && (fabs(b->vf - b->v0) <= cfg->arrive_vel_mps);
    }
    return in;
}

bool throttle_step(const throttle_config_t *cfg, throttle_state_t *st, const plan_bc_t *bc, double mass_kg,
                   vec3_t g_enu_mps2, throttle_output_t *out)
{
    bool ok = true;
    plan_t plan;
    if (cfg->mode == THROTTLE_HOLD) {
        ok = evaluate(&cfg->lim, bc, mass_kg, g_enu_mps2, cfg->hold_horizon_s, &plan);
        if (ok) {
            st->active = true;
            st->tgo_s = cfg->hold_horizon_s;
            st->feasible = (plan.violation <= 0.0);
        }
    } else {
        bool search = !st->active;
        if (!search) {
            /* Count down (held at the floor); the plan is re-solved from the current state. */
            const plan_bc_t cb = counting_bc(cfg, st, bc);
            ok = evaluate(&cfg->lim, &cb, mass_kg, g_enu_mps2, fmax(st->tgo_s, cfg->tgo_floor_s), &plan);
            if (ok && (st->since_search_s >= cfg->research_period_s) && (st->tgo_s > cfg->tgo_freeze_s)) {
                /* Periodic check: a plan that still meets the hard limits is kept (no receding). */
                st->since_search_s = 0.0;
                st->feasible = (plan.violation <= 0.0);
                search = (plan.violation_hard > 0.0);
            }
        }
        if (search) {
            ok = throttle_select_tgo(&cfg->lim, bc, mass_kg, g_enu_mps2, &plan);
            if (ok) {
                st->active = true;
                st->tgo_s = plan.T_s;
                st->since_search_s = 0.0;
                st->feasible = (plan.violation <= 0.0);
            }
        }
    }
    if (ok) {
        vec3_t a = vec3_make(quintic_acc(&plan.axis[0], 0.0), quintic_acc(&plan.axis[1], 0.0),
                             quintic_acc(&plan.axis[2], 0.0));
        if ((cfg->mode == THROTTLE_PLAN) && (st->tgo_s < cfg->tgo_floor_s)) {
            /* below the floor the vertical axis counts on to its own floor */
            const plan_bc_t cb = counting_bc(cfg, st, bc);
            a.z = plan_initial_accel(&cb.axis[PLAN_AXIS_UP], cb.end[PLAN_AXIS_UP], fmax(st->tgo_s, cfg->tgo_floor_up_s));
        }
        ok = vec3_is_finite(a);
        if (ok) {
            out->acc_cmd_mps2 = a;
            out->tgo_s = st->tgo_s;
            out->arrived = (cfg->mode == THROTTLE_PLAN) && throttle_at_target(cfg, bc);
            out->feasible = st->feasible;
            if (cfg->mode == THROTTLE_PLAN) {
                st->tgo_s = fmax(st->tgo_s - cfg->dt_s, 0.0);
                st->since_search_s += cfg->dt_s;
            }
        }
    }
    return ok;
}
