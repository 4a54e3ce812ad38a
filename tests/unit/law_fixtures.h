/**
 * @file law_fixtures.h
 * @brief Shared fixtures of the quintic-law and coast-brake-law tests: gravity, the limits and
 *        the configuration of a descent, and the boundary conditions of a vertical plan.
 */
#ifndef LAW_FIXTURES_H
#define LAW_FIXTURES_H

#include "test_util.h"

#include "fsw/quintic_law.h"

static const vec3_t G = {0.0, 0.0, -1.62};

static inline tgo_limits_t limits(void)
{
    tgo_limits_t l;
    l.speed_limit_mps = 60.0;
    l.thrust_min_N = 1500.0;
    l.thrust_max_N = 7500.0;
    l.thrust_lo_margin = 0.05;
    l.thrust_hi_margin = 0.10;
    l.tilt_max_deg = 45.0;
    l.slew_max_dps = 6.0;
    l.tgo_min_s = 10.0;
    l.tgo_max_s = 400.0;
    return l;
}

/** Every axis at rest at its target, except the vertical one set below. */
static inline plan_bc_t rest_bc(double p0, double v0, double a0, double pf, double vf, double af)
{
    plan_bc_t bc;
    memset(&bc, 0, sizeof bc);
    for (uint32_t k = 0; k < PLAN_AXES; k++) {
        bc.end[k] = PLAN_END_FIXED;
    }
    bc.axis[PLAN_AXIS_UP] = (quintic_bc_t){p0, v0, a0, pf, vf, af};
    return bc;
}

static inline throttle_config_t tcfg(throttle_mode_t mode)
{
    throttle_config_t c;
    c.lim = limits();
    c.lim.speed_limit_mps = 3.0;
    c.lim.tilt_max_deg = 20.0;
    c.lim.tgo_min_s = 3.0;
    c.lim.tgo_max_s = 200.0;
    c.mode = mode;
    c.hold_horizon_s = 8.0;
    c.research_period_s = 1e9;
    c.tgo_freeze_s = 3.0;
    c.tgo_floor_s = 5.0;
    c.tgo_floor_up_s = 5.0;
    c.arrive_pos_m = 0.3;
    c.arrive_hpos_m = 0.3;
    c.arrive_vel_mps = 0.05;
    c.dt_s = 0.02;
    return c;
}

#endif /* LAW_FIXTURES_H */
