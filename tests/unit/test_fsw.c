/** Unit tests of the top level (fsw.h): init, input checks, faults, dead reckoning in main
 *  braking, reset; the braking law in closed loop on a point-mass truth; the thrust-acceleration
 *  estimate; the fast adjustment's law and its fallback. */
#include "test_util.h"

#include "fsw/fsw.h"

#define LAT 33.12
#define LON (-19.51)
#define DT 0.02

static fsw_config_t g_cfg;
static fsw_state_t g_st;

/** Good nav input at perilune: 15 km above the mean radius, 1692.53 m/s due north. */
static fsw_input_t perilune_input(double t_s)
{
    fsw_input_t in;
    memset(&in, 0, sizeof in);
    in.t_s = t_s;
    in.nav_t_s = t_s;
    in.r_mci_m = tu_scale(tu_up_at(LAT, LON), TEST_MOON_RADIUS_M + 15000.0);
    in.v_mci_mps = tu_scale(tu_north_at(LAT, LON), 1692.53);
    in.nav_valid = true;
    in.altimeter_m = 17641.0;
    in.altimeter_valid = true;
    in.contact = false;
    in.site.valid = false;
    return in;
}

static int setup(void **s)
{
    (void)s;
    fsw_config_default(&g_cfg);
    g_cfg.nav_filter_on = 0.0; /* guidance on the model state given in the input, not the filter */
    g_cfg.target_lat_deg = LAT + 12.672; /* the target the nominal descent from this perilune reaches */
    g_cfg.target_lon_deg = LON;
    g_cfg.moon_rotation_radps = 0.0;     /* the truth here does not rotate */
    memset(&g_st, 0, sizeof g_st);
    return (fsw_init(&g_cfg, &g_st) == FSW_OK) ? 0 : -1;
}

static void assert_output_finite(const fsw_output_t *o)
{
    assert_finite(o->thrust_N);
    assert_true(tu_vec_finite(o->dir_mci));
    assert_true(tu_vec_finite(o->image_center_mci_m));
    assert_true(tu_vec_finite(o->target_mci_m));
    assert_finite(o->alt_m);
    assert_finite(o->vz_mps);
    assert_finite(o->hspeed_mps);
    assert_finite(o->speed_mps);
    assert_finite(o->mass_est_kg);
    assert_finite(o->tgo_s);
    assert_finite(o->pitch_deg);
}

static fsw_output_t step(const fsw_input_t *in)
{
    fsw_output_t out;
    memset(&out, 0xA5, sizeof out); /* garbage: every field must be written */
    assert_int_equal(fsw_step(&g_cfg, &g_st, in, &out), FSW_OK);
    assert_output_finite(&out);
    return out;
}

/* ---- init */

static void test_default_config_validates(void **s)
{
    (void)s;
    fsw_config_t c;
    fsw_config_default(&c);
    c.nav_filter_on = 0.0; /* guidance on the model state given in the input, not the filter */
    c.moon_rotation_radps = 0.0; /* the model Moon of the test does not rotate */
    assert_int_equal(fsw_config_validate(&c), FSW_OK);
    assert_int_equal(fsw_config_validate(NULL), FSW_ERR_NULL);
}

static void test_init_rejects(void **s)
{
    (void)s;
    fsw_config_t c;
    fsw_state_t st;
    fsw_config_default(&c);
    c.nav_filter_on = 0.0; /* guidance on the model state given in the input, not the filter */
    c.moon_rotation_radps = 0.0; /* the model Moon of the test does not rotate */
    assert_int_equal(fsw_init(NULL, &st), FSW_ERR_NULL);
    assert_int_equal(fsw_init(&c, NULL), FSW_ERR_NULL);

    c.mass0_kg = NAN;
    assert_int_equal(fsw_init(&c, &st), FSW_ERR_CONFIG);
    assert_false(st.initialised);

    fsw_config_default(&c);

    c.nav_filter_on = 0.0; /* guidance on the model state given in the input, not the filter */

    c.moon_rotation_radps = 0.0; /* the model Moon of the test does not rotate */
    static btable_t bad;
    bad = btable_default;
    bad.rows[10].pitch_deg = NAN;
    c.braking.table = &bad;
    assert_int_equal(fsw_init(&c, &st), FSW_ERR_TABLE);
    assert_false(st.initialised);
    /* and a step on that state is refused */
    fsw_input_t in = perilune_input(0.0);
    fsw_output_t out;
    assert_int_equal(fsw_step(&c, &st, &in, &out), FSW_ERR_NOT_INIT);
}

static void test_step_before_init(void **s)
{
    (void)s;
    fsw_config_t c;
    fsw_state_t st;
    fsw_config_default(&c);
    c.nav_filter_on = 0.0; /* guidance on the model state given in the input, not the filter */
    c.moon_rotation_radps = 0.0; /* the model Moon of the test does not rotate */
    memset(&st, 0, sizeof st);
    const fsw_input_t in = perilune_input(0.0);
    fsw_output_t out;
    assert_int_equal(fsw_step(&c, &st, &in, &out), FSW_ERR_NOT_INIT);
    assert_int_equal(fsw_step(NULL, &st, &in, &out), FSW_ERR_NULL);
    assert_int_equal(fsw_step(&c, &st, NULL, &out), FSW_ERR_NULL);
    assert_int_equal(fsw_step(&c, &st, &in, NULL), FSW_ERR_NULL);
}

/* ---- nominal */

static void test_perilune_step(void **s)
{
    (void)s;
    const fsw_input_t in = perilune_input(0.0);
    const fsw_output_t o = step(&in);
    assert_true(o.engine_on);
    assert_near(o.thrust_N, 7500.0, 0.0);
    assert_near(tu_norm(o.dir_mci), 1.0, 1e-12);
    assert_int_equal(o.phase, PHASE_MAIN_BRAKING);
    assert_int_equal(o.faults, 0u);
    assert_int_equal(o.faults_latched, 0u);
    assert_true((o.status & FSW_STATUS_ENGINE_ON) != 0u);
    assert_true((o.status & FSW_STATUS_ALT_GEOMETRIC) == 0u);
    assert_near(o.alt_m, 17641.0, 1e-9);
    assert_near(o.speed_mps, 1692.53, 1e-6);
    assert_near(o.hspeed_mps, 1692.53, 1e-6);
    assert_near(o.vz_mps, 0.0, 1e-6);
    assert_int_equal(o.steps, 1u);
    /* braking: thrust against the velocity (southward), close to the table's first angle (-2 deg) */
    assert_true(tu_dot(o.dir_mci, tu_north_at(LAT, LON)) < -0.99);
    assert_true(fabs(o.pitch_deg) < 5.0);
    /* nothing burnt yet; the next step's mass has fallen by F / ve over the elapsed time */
    assert_near(o.mass_est_kg, 2400.0, 0.0);
    const fsw_input_t in2 = perilune_input(DT);
    assert_near(step(&in2).mass_est_kg, 2400.0 - ((7500.0 / 2940.0) * DT), 1e-9);
    /* a late step (0.1 s): the burn integrates the elapsed time, not the configured step */
    const fsw_input_t in3 = perilune_input(DT + 0.1);
    assert_near(step(&in3).mass_est_kg, 2400.0 - ((7500.0 / 2940.0) * (DT + 0.1)), 1e-9);
}

/* ---- bad nav */

/* In main braking a rejected navigation input is dead-reckoned (issue 11): the law flies on the
 * last good state propagated with its own command, not on a held command. */
static void test_nan_position_dead_reckons_in_main_braking(void **s)
{
    (void)s;
    const fsw_input_t good = perilune_input(0.0);
    const fsw_output_t o1 = step(&good);
    fsw_input_t bad = perilune_input(DT);
    bad.r_mci_m.x = NAN;
    const fsw_output_t o2 = step(&bad);
    assert_true((o2.faults & FSW_FAULT_NAV_INVALID) != 0u);
    assert_true((o2.faults & FSW_FAULT_NAV_LOST) == 0u);
    assert_true((o2.status & FSW_STATUS_DEAD_RECKONING) != 0u);
    assert_int_equal(o2.nav_rejects, 1u);
    assert_true(o2.engine_on);
    assert_near(o2.thrust_N, 7500.0, 0.0);
    assert_int_equal(o2.phase, PHASE_MAIN_BRAKING);
    /* the propagated speed: 0.02 s of braking at 7500 N / 2400 kg (and gravity across the track) */
    assert_near(o2.speed_mps, o1.speed_mps - (7500.0 / 2400.0) * DT, 2e-3);
    assert_near(tu_norm(o2.dir_mci), 1.0, 1e-12);
}

/* Navigation lost (past the 1 s timeout) in main braking: no safe hold (thrust at weight is
 * meaningless at 1.7 km/s), the schedule is flown on the dead-reckoned state. */
static void test_nav_lost_in_main_braking_keeps_braking(void **s)
{
    (void)s;
    const fsw_input_t good = perilune_input(0.0);
    const fsw_output_t o0 = step(&good);
    fsw_output_t o;
    bool lost_seen = false;
    for (int k = 1; k <= 150; k++) {
        fsw_input_t bad = perilune_input(k * DT);
        bad.r_mci_m.y = NAN;
        o = step(&bad);
        const double t = k * DT;
        if (t <= g_cfg.nav_timeout_s - 1e-9) {
            assert_true((o.faults & FSW_FAULT_NAV_LOST) == 0u);
        }
        lost_seen = lost_seen || ((o.faults & FSW_FAULT_NAV_LOST) != 0u);
        assert_int_equal(o.phase, PHASE_MAIN_BRAKING);
        assert_true((o.status & FSW_STATUS_DEAD_RECKONING) != 0u);
        assert_near(o.thrust_N, 7500.0, 0.0);
    }
    assert_true(lost_seen);
    assert_true((o.faults_latched & FSW_FAULT_NAV_LOST) != 0u);
    /* 3 s of braking at about 3.1 m/s^2 */
    assert_near(o.speed_mps, o0.speed_mps - 3.0 * 7500.0 / 2395.0, 0.2);
    assert_int_equal(o.nav_rejects, 150u);
}

static void test_time_not_increasing(void **s)
{
    (void)s;
    const fsw_input_t a = perilune_input(1.0);
    (void)step(&a);
    fsw_output_t o = step(&a); /* same time */
    assert_true((o.faults & FSW_FAULT_TIME) != 0u);
    const fsw_input_t b = perilune_input(0.5); /* backwards */
    o = step(&b);
    assert_true((o.faults & FSW_FAULT_TIME) != 0u);
    fsw_input_t c = perilune_input(NAN);
    c.nav_t_s = 1.1;
    o = step(&c);
    assert_true((o.faults & FSW_FAULT_TIME) != 0u);
    const fsw_input_t d = perilune_input(1.0 + DT); /* back to normal */
    o = step(&d);
    assert_true((o.faults & FSW_FAULT_TIME) == 0u);
    assert_true((o.faults_latched & FSW_FAULT_TIME) != 0u);
}

static void test_other_nav_rejects(void **s)
{
    (void)s;
    const fsw_input_t good = perilune_input(0.0);
    (void)step(&good);
    fsw_input_t in = perilune_input(1 * DT);
    in.v_mci_mps.z = INFINITY;
    assert_true((step(&in).faults & FSW_FAULT_NAV_INVALID) != 0u);
    in = perilune_input(2 * DT);
    in.nav_valid = false;
    assert_true((step(&in).faults & FSW_FAULT_NAV_INVALID) != 0u);
    in = perilune_input(3 * DT);
    in.nav_t_s = in.t_s - (g_cfg.nav_timeout_s + 0.5); /* stale */
    assert_true((step(&in).faults & FSW_FAULT_NAV_INVALID) != 0u);
    in = perilune_input(4 * DT);
    const fsw_output_t o = step(&in);
    assert_int_equal(o.faults, 0u);
    assert_int_equal(o.nav_rejects, 3u);
}

/* ---- sites */

static void test_unsolicited_site_rejected(void **s)
{
    (void)s;
    fsw_input_t in = perilune_input(0.0);
    in.site.valid = true;
    in.site.request_id = 5u;
    in.site.east_m = 10.0;
    in.site.north_m = 0.0;
    fsw_output_t o = step(&in);
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    assert_int_equal(o.site_rejects, 1u);
    assert_int_equal(o.image_request_id, 0u);
    in.t_s = in.nav_t_s = DT;
    in.site.request_id = 0u;
    o = step(&in);
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    assert_int_equal(o.site_rejects, 2u);
    assert_true((o.status & FSW_STATUS_COARSE_SITE) == 0u);
}

/* ---- reset */

static void test_reset_mid_run(void **s)
{
    (void)s;
    fsw_input_t in = perilune_input(0.0);
    (void)step(&in);
    for (int k = 1; k <= 60; k++) { /* navigation lost, unsolicited sites, then contact: touchdown */
        in = perilune_input(k * DT);
        in.nav_valid = false;
        in.site.valid = true;
        in.site.request_id = 9u;
        in.contact = (k == 60);
        (void)step(&in);
    }
    assert_int_equal(g_st.phase, PHASE_TOUCHDOWN);
    assert_true(g_st.site_rejects > 0u);
    assert_true(g_st.nav_rejects == 60u);
    assert_int_equal(fsw_init(&g_cfg, &g_st), FSW_OK);
    in = perilune_input(10.0);
    const fsw_output_t o = step(&in);
    assert_int_equal(o.phase, PHASE_MAIN_BRAKING);
    assert_int_equal(o.faults, 0u);
    assert_int_equal(o.faults_latched, 0u);
    assert_int_equal(o.nav_rejects, 0u);
    assert_int_equal(o.site_rejects, 0u);
    assert_int_equal(o.steps, 1u);
    assert_near(o.mass_est_kg, 2400.0, 0.0);
    assert_near(o.thrust_N, 7500.0, 0.0);
}

/* ---- altimeter */

static void test_altimeter_invalid(void **s)
{
    (void)s;
    fsw_input_t in = perilune_input(0.0);
    in.altimeter_valid = false;
    in.altimeter_m = 12345.0; /* must not be used */
    fsw_output_t o = step(&in);
    assert_true((o.faults & FSW_FAULT_ALT_INVALID) != 0u);
    assert_true((o.faults & FSW_FAULT_NAV_INVALID) == 0u);
    assert_true((o.status & FSW_STATUS_ALT_GEOMETRIC) != 0u);
    assert_near(o.alt_m, 15000.0 + 2641.0, 1e-6); /* |r| - (R + elevation) */
    assert_true(o.engine_on);
    in = perilune_input(DT);
    in.altimeter_m = NAN;
    o = step(&in);
    assert_true((o.faults & FSW_FAULT_ALT_INVALID) != 0u);
    assert_true((o.status & FSW_STATUS_ALT_GEOMETRIC) != 0u);
}

/* ---- a short run */

/** Main braking from perilune on a point-mass truth that flies the fsw's own commands (Euler,
 *  central gravity, mass flow 2.55 kg/s), started alt_offset_m off the nominal altitude, whose engine
 *  gives `scale` x the commanded thrust, with a navigation gap of gap_steps in the middle; the
 *  output after `seconds`. */
static fsw_output_t fly_braking(double alt_offset_m, double scale, double seconds, uint32_t gap_steps)
{
    fsw_input_t in = perilune_input(0.0);
    vec3_t r = tu_scale(tu_up_at(LAT, LON), TEST_MOON_RADIUS_M + 15000.0 + alt_offset_m);
    vec3_t v = in.v_mci_mps;
    fsw_output_t o;
    memset(&o, 0, sizeof o);
    const int n = (int)(seconds / DT);
    for (int k = 0; k < n; k++) {
        in.t_s = k * DT;
        in.nav_t_s = in.t_s;
        in.r_mci_m = r;
        in.v_mci_mps = v;
        in.nav_valid = !((k > n / 2) && (k <= (n / 2) + (int)gap_steps));
        in.altimeter_m = tu_norm(r) - (TEST_MOON_RADIUS_M - 2641.0);
        o = step(&in);
        assert_int_equal(o.phase, PHASE_MAIN_BRAKING);
        assert_int_equal(o.steps, (uint32_t)(k + 1));
        const double rn = tu_norm(r);
        const vec3_t g = tu_scale(r, -TEST_MOON_GM / (rn * rn * rn));
        const vec3_t a = vec3_add(g, tu_scale(o.dir_mci, scale * o.thrust_N / (2400.0 - 2.55 * in.t_s)));
        r = vec3_add(r, tu_scale(v, DT));
        v = vec3_add(v, tu_scale(a, DT));
    }
    return o;
}

static double braking_pitch_after(double alt_offset_m, double seconds)
{
    const fsw_output_t o = fly_braking(alt_offset_m, 1.0, seconds, 0u);
    assert_int_equal(o.faults_latched, 0u);
    return o.pitch_deg;
}

/* The braking law does something: started below the schedule's altitude it pitches up (more of
 * the thrust holds the altitude), started above it pitches down, and the entry offset is kept as
 * the reference (the same start on the nominal altitude differs from neither by more than the
 * loop's authority). */
static void test_braking_closes_the_altitude_loop(void **s)
{
    (void)s;
    const double p_nom = braking_pitch_after(0.0, 20.0);
    assert_int_equal(fsw_init(&g_cfg, &g_st), FSW_OK);
    const double p_low = braking_pitch_after(-2000.0, 20.0);
    assert_int_equal(fsw_init(&g_cfg, &g_st), FSW_OK);
    const double p_high = braking_pitch_after(2000.0, 20.0);
    print_message("pitch after 20 s: nominal %.3f, 2 km low %.3f, 2 km high %.3f deg\n", p_nom, p_low, p_high);
    assert_true(fabs(p_nom) < 5.0);
    /* the entry offset is taken as the profile (it fades out toward the gate): after 20 s the
     * three differ, and in the right order */
    assert_true(p_low > p_nom);
    assert_true(p_high < p_nom);
    assert_true(fabs(p_low - p_nom) < g_cfg.braking.dpitch_max_deg);
}

/* ---- thrust-acceleration estimate */

static double braking_with_thrust_scale(double scale, double seconds, uint32_t gap_steps)
{
    return fly_braking(0.0, scale, seconds, gap_steps).accel_scale;
}

static void test_accel_scale_estimates_thrust_error(void **s)
{
    (void)s;
    const double scales[] = {0.95, 1.0, 1.05};
    for (size_t i = 0; i < 3; i++) {
        assert_int_equal(fsw_init(&g_cfg, &g_st), FSW_OK);
        assert_near(g_st.est.accel_scale, 1.0, 0.0); /* init clears it */
        const double k = braking_with_thrust_scale(scales[i], 40.0, 0u);
        /* the truth's mass model (2.55 kg/s) and Euler differ from the fsw's by < 0.1 % */
        assert_near(k, scales[i], 0.003);
    }
}

static void test_accel_scale_survives_a_nav_gap(void **s)
{
    (void)s;
    /* A 10-step navigation outage (under the 1 s timeout): no update across the gap (the velocity
     * change over it is not one step's), the estimate carries on. */
    const double k = braking_with_thrust_scale(0.95, 40.0, 10u);
    assert_near(k, 0.95, 0.003);
    assert_true(g_st.nav_rejects == 10u);
}

static void test_accel_scale_is_bounded(void **s)
{
    (void)s;
    /* A navigation that ignores the thrust (constant velocity): the estimate goes to its bound. */
    fsw_output_t o;
    for (int k = 0; k < 2000; k++) {
        fsw_input_t in = perilune_input(k * DT);
        o = step(&in);
        if (k == 0) {
            assert_near(o.accel_scale, 1.0, 1e-3); /* one step hardly moves the prior */
        }
    }
    assert_near(o.accel_scale, 1.0 - g_cfg.estimators.accel_scale_limit, 1e-12);
    assert_true(o.mass_est_kg > 0.0);
}

/* ---- fast adjustment */

/** Input at altitude alt_m above the site's sphere, horizontal speed vh (north), vertical vz. */
static fsw_input_t state_input(double t_s, double alt_m, double vh_mps, double vz_mps)
{
    fsw_input_t in = perilune_input(t_s);
    const double rs = TEST_MOON_RADIUS_M - 2641.0;
    in.r_mci_m = tu_scale(tu_up_at(LAT, LON), rs + alt_m);
    in.v_mci_mps = vec3_add(tu_scale(tu_north_at(LAT, LON), vh_mps), tu_scale(tu_up_at(LAT, LON), vz_mps));
    in.altimeter_m = alt_m;
    return in;
}

static void test_fast_adjustment_law_and_fallback(void **s)
{
    (void)s;
    /* The optimum's gate state and mass: the law flies segment A at full thrust, opposing the motion. */
    g_st.est.mass_kg = 1338.0;
    fsw_input_t in = state_input(0.0, 2999.0, 29.6, -48.7);
    fsw_output_t o = step(&in); /* the 3 km gate is met: fast adjustment from the next step */
    in = state_input(DT, 2998.0, 29.6, -48.7);
    o = step(&in);
    assert_int_equal(o.phase, PHASE_FAST_ADJUSTMENT);
    assert_false(g_st.fast_fallback);
    assert_int_equal(g_st.fastadj.segment, FASTADJ_NULLING);
    assert_near(o.thrust_N, g_cfg.thrust_max_N, 1e-9);
    assert_true((o.pitch_deg > 15.0) && (o.pitch_deg < 35.0));
    assert_true(tu_dot(o.dir_mci, tu_north_at(LAT, LON)) < 0.0);
    /* Far too low and fast for the law: the quintic velocity targeting flies (latched). */
    assert_int_equal(fsw_init(&g_cfg, &g_st), FSW_OK);
    g_st.est.mass_kg = 1338.0;
    in = state_input(0.0, 2450.0, 29.6, -70.0);
    o = step(&in);
    in = state_input(DT, 2449.0, 29.6, -70.0);
    o = step(&in);
    assert_int_equal(o.phase, PHASE_FAST_ADJUSTMENT);
    assert_true(g_st.fast_fallback);
    assert_true(g_st.quintic.active); /* the quintic plan runs */
    assert_true((o.status & FSW_STATUS_ENGINE_ON) != 0u);
    in = state_input(2.0 * DT, 2448.0, 29.6, -69.0);
    o = step(&in);
    assert_true(g_st.fast_fallback);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_config_validates),
        cmocka_unit_test(test_init_rejects),
        cmocka_unit_test(test_step_before_init),
        cmocka_unit_test_setup(test_perilune_step, setup),
        cmocka_unit_test_setup(test_nan_position_dead_reckons_in_main_braking, setup),
        cmocka_unit_test_setup(test_nav_lost_in_main_braking_keeps_braking, setup),
        cmocka_unit_test_setup(test_time_not_increasing, setup),
        cmocka_unit_test_setup(test_other_nav_rejects, setup),
        cmocka_unit_test_setup(test_unsolicited_site_rejected, setup),
        cmocka_unit_test_setup(test_reset_mid_run, setup),
        cmocka_unit_test_setup(test_altimeter_invalid, setup),
        cmocka_unit_test_setup(test_braking_closes_the_altitude_loop, setup),
        cmocka_unit_test_setup(test_accel_scale_estimates_thrust_error, setup),
        cmocka_unit_test_setup(test_accel_scale_survives_a_nav_gap, setup),
        cmocka_unit_test_setup(test_accel_scale_is_bounded, setup),
        cmocka_unit_test_setup(test_fast_adjustment_law_and_fallback, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
