/** Unit tests of fsw/quintic_law: the command law, plan limits, time-to-go selection, the step,
 *  a closed loop. */
#include "law_fixtures.h"

/* ---- the command law */

static void test_initial_accel_closed_form(void **s)
{
    (void)s;
    const quintic_bc_t cases[] = {
        {2400.0, -12.0, 0.0, 100.0, 0.0, 0.0},
        {100.0, 0.0, 0.0, 30.0, 0.0, 0.0},
        {-40.0, 3.5, 0.7, 12.0, -1.0, 0.25},
    };
    const double Ts[] = {0.5, 10.0, 300.0};
    for (size_t i = 0; i < 3; i++) {
        for (size_t j = 0; j < 3; j++) {
            const quintic_bc_t *b = &cases[i];
            const double T = Ts[j];
            const double D = b->pf - b->p0 - (b->v0 * T);
            const double E = b->vf - b->v0;
            const double a_ref = ((20.0 * D) - (8.0 * E * T) + (b->af * T * T)) / (3.0 * T * T);
            const double a = plan_initial_accel(b, PLAN_END_FIXED, T);
            assert_near(a, a_ref, 1e-12 * fmax(1.0, fabs(a_ref)));

            /* The quintic with this a0 has zero initial jerk and meets the end. */
            quintic_bc_t bb = *b;
            bb.a0 = a;
            quintic_t q;
            assert_true(quintic_solve(&bb, T, &q));
            assert_near(q.c[3], 0.0, 1e-9 * fmax(1.0, fabs(q.c[4]) * T));
            assert_near(quintic_jerk(&q, 0.0), 0.0, 1e-9 * fmax(1.0, 2400.0 / (T * T * T)));
            const double ps = fmax(1.0, fmax(fabs(b->p0), fabs(b->pf)));
            assert_near(quintic_pos(&q, T), b->pf, 1e-9 * ps);
            assert_near(quintic_vel(&q, T), b->vf, 1e-9 * fmax(1.0, ps / T));
            assert_near(quintic_acc(&q, T), b->af, 1e-9 * fmax(1.0, ps / (T * T)));
        }
    }
}

static void test_initial_accel_apollo_like_hover(void **s)
{
    (void)s;
    /* already at the target at rest: no acceleration demanded */
    const quintic_bc_t b = {30.0, 0.0, 0.0, 30.0, 0.0, 0.0};
    assert_near(plan_initial_accel(&b, PLAN_END_FIXED, 7.0), 0.0, 0.0);
    /* free position: a = (3 (vf - v0) / T - af) / 2 */
    const quintic_bc_t f = {0.0, 51.0, 0.0, 0.0, 0.0, 0.3};
    assert_near(plan_initial_accel(&f, PLAN_END_FREE_POS, 20.0), 0.5 * ((3.0 * -51.0 / 20.0) - 0.3), 1e-12);
}

static void test_free_pos_axis(void **s)
{
    (void)s;
    plan_bc_t bc = rest_bc(2900.0, -25.0, 0.0, 2400.0, -12.0, 0.0);
    bc.axis[0] = (quintic_bc_t){10.0, 51.0, -2.0, 0.0, 0.0, 0.0};
    bc.end[0] = PLAN_END_FREE_POS;
    bc.end[PLAN_AXIS_UP] = PLAN_END_FREE_POS;
    const double Ts[] = {2.0, 25.0, 150.0};
    for (size_t i = 0; i < 3; i++) {
        const double T = Ts[i];
        plan_t p;
        assert_true(plan_solve(&bc, T, &p));
        assert_near(p.T_s, T, 0.0);
        const uint32_t axes[] = {0u, PLAN_AXIS_UP};
        for (size_t k = 0; k < 2; k++) {
            const quintic_bc_t *b = &bc.axis[axes[k]];
            const quintic_t *q = &p.axis[axes[k]];
            assert_near(quintic_vel(q, 0.0), b->v0, 1e-9 * fabs(b->v0));
            assert_near(quintic_vel(q, T), b->vf, 1e-9 * fmax(1.0, fabs(b->v0)));
            assert_near(quintic_acc(q, T), b->af, 1e-9 * fmax(1.0, fabs(b->v0) / T));
            assert_near(quintic_jerk(q, 0.0), 0.0, 1e-9 * fmax(1.0, fabs(b->v0) / (T * T)));
            assert_near(q->c[5], 0.0, 1e-12); /* the quartic */
        }
    }
}

/* ---- limits of a plan */

static double violation_of(const tgo_limits_t *l, const plan_bc_t *bc, double T, double mass, vec3_t g)
{
    plan_t p;
    assert_true(plan_solve(bc, T, &p));
    return plan_violation(l, &p, mass, g, bc->axis[PLAN_AXIS_UP].v0);
}

static void test_violation_zero_for_hover(void **s)
{
    (void)s;
    const tgo_limits_t l = limits();
    const plan_bc_t bc = rest_bc(100.0, 0.0, 0.0, 100.0, 0.0, 0.0);
    /* 1300 kg * 1.62 = 2106 N: inside [1575, 6750] */
    assert_near(violation_of(&l, &bc, 10.0, 1300.0, G), 0.0, 0.0);
    /* a gentle 100 m -> 30 m descent in 60 s also holds */
    const plan_bc_t d = rest_bc(100.0, 0.0, 0.0, 30.0, 0.0, 0.0);
    assert_near(violation_of(&l, &d, 60.0, 1300.0, G), 0.0, 0.0);
}

static void test_violation_thrust_high(void **s)
{
    (void)s;
    const tgo_limits_t l = limits();
    const plan_bc_t bc = rest_bc(100.0, 0.0, 0.0, 100.0, 0.0, 0.0);
    /* 5000 kg * 1.62 = 8100 N > 6750 N: relative excess 8100/6750 - 1 = 0.2, weighted 1000 */
    plan_t p;
    assert_true(plan_solve(&bc, 10.0, &p));
    const double v = plan_violation(&l, &p, 5000.0, G, 0.0);
    assert_near(p.violation_hard, (8100.0 / 6750.0) - 1.0, 1e-9);
    assert_near(v, PLAN_HARD_WEIGHT * ((8100.0 / 6750.0) - 1.0), 1e-6);
}

static void test_violation_thrust_low(void **s)
{
    (void)s;
    const tgo_limits_t l = limits();
    const plan_bc_t bc = rest_bc(100.0, 0.0, 0.0, 100.0, 0.0, 0.0);
    /* 500 kg * 1.62 = 810 N < 1575 N */
    assert_true(violation_of(&l, &bc, 10.0, 500.0, G) > 0.0);
}

static void test_violation_tilt(void **s)
{
    (void)s;
    tgo_limits_t l = limits();
    const plan_bc_t bc = rest_bc(100.0, 0.0, 0.0, 100.0, 0.0, 0.0);
    /* a horizontal gravity component of 2 m/s^2: the hover thrust leans 51 deg from up */
    const vec3_t g = {2.0, 0.0, -1.62};
    assert_true(violation_of(&l, &bc, 10.0, 1300.0, g) > 0.0);
    l.tilt_max_deg = 60.0; /* then it holds */
    assert_near(violation_of(&l, &bc, 10.0, 1300.0, g), 0.0, 0.0);
}

static void test_violation_speed(void **s)
{
    (void)s;
    tgo_limits_t l = limits();
    l.speed_limit_mps = 3.0;
    /* 50 m in 20 s from rest, zero initial jerk: a0 = 20 D / (3 T^2) = -0.833 m/s^2, peak rate
     * about 4.33 m/s (> 3 m/s); 2500 kg keeps the thrust inside [1575, 6750] N */
    const plan_bc_t bc = rest_bc(100.0, 0.0, 0.0, 50.0, 0.0, 0.0);
    assert_true(violation_of(&l, &bc, 20.0, 2500.0, G) > 0.0);
    l.speed_limit_mps = 5.0;
    assert_near(violation_of(&l, &bc, 20.0, 2500.0, G), 0.0, 0.0);
}

/* ---- time-to-go */

static void test_select_tgo_coarse_descent(void **s)
{
    (void)s;
    const tgo_limits_t l = limits();
    const plan_bc_t bc = rest_bc(2400.0, -12.0, -1.62 + (2106.0 / 1300.0), 100.0, 0.0, 0.0);
    plan_t best;
    assert_true(throttle_select_tgo(&l, &bc, 1300.0, G, &best));
    assert_true(best.T_s >= l.tgo_min_s);
    assert_true(best.T_s <= l.tgo_max_s);
    assert_near(best.violation, 0.0, 0.0);
    /* independent check of the chosen plan */
    assert_near(violation_of(&l, &bc, best.T_s, 1300.0, G), 0.0, 0.0);
    assert_near(quintic_pos(&best.axis[PLAN_AXIS_UP], best.T_s), 100.0, 1e-6);
    /* shorter by 10 % is infeasible (it is the shortest) */
    if (best.T_s * 0.9 > l.tgo_min_s) {
        assert_true(violation_of(&l, &bc, best.T_s * 0.9, 1300.0, G) > 0.0);
    }
}

/* ---- the step */

static void test_hold_mode(void **s)
{
    (void)s;
    const throttle_config_t c = tcfg(THROTTLE_HOLD);
    throttle_state_t st;
    throttle_reset(&st);
    const plan_bc_t bc = rest_bc(100.0, 0.0, 0.0, 100.0, 0.0, 0.0);
    for (int i = 0; i < 3; i++) {
        throttle_output_t out;
        assert_true(throttle_step(&c, &st, &bc, 1300.0, G, &out));
        assert_near(out.tgo_s, c.hold_horizon_s, 0.0);
        assert_false(out.arrived);
        assert_near(out.acc_cmd_mps2.z, 0.0, 1e-12); /* at rest on target: total acceleration 0 */
    }
}

static void test_plan_counts_down(void **s)
{
    (void)s;
    const throttle_config_t c = tcfg(THROTTLE_PLAN);
    throttle_state_t st;
    throttle_reset(&st);
    const plan_bc_t bc = rest_bc(100.0, 0.0, 0.0, 30.0, 0.0, 0.0);
    throttle_output_t o1;
    throttle_output_t o2;
    throttle_output_t o3;
    assert_true(throttle_step(&c, &st, &bc, 1300.0, G, &o1));
    assert_true(st.active);
    assert_true(o1.tgo_s > c.lim.tgo_min_s);
    assert_true(throttle_step(&c, &st, &bc, 1300.0, G, &o2));
    assert_true(throttle_step(&c, &st, &bc, 1300.0, G, &o3));
    assert_near(o2.tgo_s, o1.tgo_s - c.dt_s, 1e-12);
    assert_near(o3.tgo_s, o1.tgo_s - (2.0 * c.dt_s), 1e-12);
    assert_false(o3.arrived);
}

static void test_arrived_at_target(void **s)
{
    (void)s;
    const throttle_config_t c = tcfg(THROTTLE_PLAN);
    throttle_state_t st;
    throttle_reset(&st);
    throttle_output_t out;
    const plan_bc_t at = rest_bc(30.1, 0.02, 0.0, 30.0, 0.0, 0.0); /* inside 0.3 m, 0.05 m/s */
    assert_true(throttle_step(&c, &st, &at, 1300.0, G, &out));
    assert_true(out.arrived);
    throttle_reset(&st);
    const plan_bc_t off = rest_bc(30.5, 0.0, 0.0, 30.0, 0.0, 0.0);
    assert_true(throttle_step(&c, &st, &off, 1300.0, G, &out));
    assert_false(out.arrived);
    throttle_reset(&st);
    const plan_bc_t fast = rest_bc(30.0, 0.1, 0.0, 30.0, 0.0, 0.0);
    assert_true(throttle_step(&c, &st, &fast, 1300.0, G, &out));
    assert_false(out.arrived);
}

static void test_reset_clears_active(void **s)
{
    (void)s;
    const throttle_config_t c = tcfg(THROTTLE_PLAN);
    throttle_state_t st;
    throttle_reset(&st);
    const plan_bc_t bc = rest_bc(100.0, 0.0, 0.0, 30.0, 0.0, 0.0);
    throttle_output_t out;
    assert_true(throttle_step(&c, &st, &bc, 1300.0, G, &out));
    assert_true(st.active);
    throttle_reset(&st);
    assert_false(st.active);
    assert_near(st.tgo_s, 0.0, 0.0);
}

static void test_nonfinite_state_rejected(void **s)
{
    (void)s;
    const throttle_config_t c = tcfg(THROTTLE_PLAN);
    throttle_state_t st;
    throttle_reset(&st);
    const plan_bc_t bc = rest_bc(NAN, 0.0, 0.0, 30.0, 0.0, 0.0);
    throttle_output_t out;
    out.tgo_s = 77.0;
    assert_false(throttle_step(&c, &st, &bc, 1300.0, G, &out));
    assert_near(out.tgo_s, 77.0, 0.0);
}

/* A fly-through target (30 m at -3 m/s, the speed limit): the plan crosses 30 m at the target rate,
 * its position released below the vertical floor (a held floor would settle 0.4 |vf| T above it). */
static void test_fly_through_crosses_at_rate(void **s)
{
    (void)s;
    throttle_config_t c = tcfg(THROTTLE_PLAN);
    c.tgo_floor_up_s = 3.0;
    throttle_state_t st;
    throttle_reset(&st);
    double h = 100.0;
    double vz = 0.0;
    double az = 0.0;
    double t = 0.0;
    double tgo0 = 0.0;
    while ((h > 30.0) && (t < 300.0)) {
        const plan_bc_t bc = rest_bc(h, vz, az, 30.0, -3.0, 0.0);
        assert_true(throttle_fly_through(&c, &bc));
        throttle_output_t out;
        assert_true(throttle_step(&c, &st, &bc, 1300.0, G, &out));
        if (t == 0.0) {
            tgo0 = out.tgo_s;
        }
        az = out.acc_cmd_mps2.z;
        h += (vz * c.dt_s) + (0.5 * az * c.dt_s * c.dt_s);
        vz += az * c.dt_s;
        t += c.dt_s;
        assert_true(vz < 0.5); /* no climb */
        assert_true(fabs(vz) < c.lim.speed_limit_mps + 0.2);
    }
    assert_true(h <= 30.0);
    assert_true(t < tgo0 + 3.0);
    assert_near(vz, -3.0, 0.2);
    /* a rest target is not flown through */
    const plan_bc_t rest = rest_bc(100.0, 0.0, 0.0, 30.0, 0.0, 0.0);
    assert_false(throttle_fly_through(&c, &rest));
}

static void test_closed_loop_1d(void **s)
{
    (void)s;
    const throttle_config_t c = tcfg(THROTTLE_PLAN);
    throttle_state_t st;
    throttle_reset(&st);
    double h = 100.0;
    double vz = 0.0;
    double az = 0.0; /* total acceleration achieved at the last step */
    bool arrived = false;
    int k;
    for (k = 0; (k < 20000) && !arrived; k++) {
        const plan_bc_t bc = rest_bc(h, vz, az, 30.0, 0.0, 0.0);
        throttle_output_t out;
        assert_true(throttle_step(&c, &st, &bc, 1300.0, G, &out));
        arrived = out.arrived;
        if (!arrived) {
            az = out.acc_cmd_mps2.z; /* perfect actuator: the total acceleration is the command */
            assert_near(out.acc_cmd_mps2.x, 0.0, 1e-12);
            h += (vz * c.dt_s) + (0.5 * az * c.dt_s * c.dt_s);
            vz += az * c.dt_s;
            assert_true(fabs(vz) < c.lim.speed_limit_mps + 0.5);
        }
    }
    print_message("closed loop: arrived after %.2f s at h = %.4f m, vz = %.4f m/s\n", k * c.dt_s, h, vz);
    assert_true(arrived);
    assert_true(fabs(h - 30.0) < c.arrive_pos_m);
    assert_true(fabs(vz) < c.arrive_vel_mps);
}


int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_initial_accel_closed_form),
        cmocka_unit_test(test_initial_accel_apollo_like_hover),
        cmocka_unit_test(test_free_pos_axis),
        cmocka_unit_test(test_violation_zero_for_hover),
        cmocka_unit_test(test_violation_thrust_high),
        cmocka_unit_test(test_violation_thrust_low),
        cmocka_unit_test(test_violation_tilt),
        cmocka_unit_test(test_violation_speed),
        cmocka_unit_test(test_select_tgo_coarse_descent),
        cmocka_unit_test(test_hold_mode),
        cmocka_unit_test(test_plan_counts_down),
        cmocka_unit_test(test_arrived_at_target),
        cmocka_unit_test(test_reset_clears_active),
        cmocka_unit_test(test_nonfinite_state_rejected),
        cmocka_unit_test(test_fly_through_crosses_at_rate), cmocka_unit_test(test_closed_loop_1d),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
