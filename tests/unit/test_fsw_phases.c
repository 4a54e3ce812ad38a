/**
 * Unit tests of the fsw step through every phase (fsw.h): the phase machine driven by synthetic
 * navigation states that sit exactly on each gate or target (so arrival is decided by the state,
 * as the law says, without flying the whole descent), the imaging requests and site answers
 * (accepted, malformed, stale, out of range, late), their timeouts, navigation loss in each
 * powered phase, free fall and its timeout, the guidance fault (no valid target frame) and the
 * overrun guard. Every output of every step is checked: finite, thrust within the engine limits
 * or 0 with the engine off, a unit direction. The closed-loop landings (tests/sil) fly the laws;
 * these tests pin the logic around them.
 */
#include "test_util.h"

#include "fsw/fsw.h"

#define SITE_LAT 44.12
#define SITE_LON (-19.51)
#define DT 0.02

static fsw_config_t g_cfg;
static fsw_state_t g_st;
static double g_t;
static fsw_output_t g_out;

static int setup(void **s)
{
    (void)s;
    fsw_config_default(&g_cfg);
    g_cfg.nav_filter_on = 0.0; /* guidance on the model state given in the input, not the filter */
    g_cfg.moon_rotation_radps = 0.0; /* the model Moon of the test does not rotate */
    memset(&g_st, 0, sizeof g_st);
    memset(&g_out, 0, sizeof g_out);
    g_t = 0.0;
    return (fsw_init(&g_cfg, &g_st) == FSW_OK) ? 0 : -1;
}

/** Navigation input at `alt_m` above the site's surface at (lat, lon), moving north at vh_mps
 *  and vertically at vz_mps; the altimeter reads the same altitude. Time advances by dt_s. */
static fsw_input_t at_ll(double lat, double lon, double alt_m, double vh_mps, double vz_mps, double dt_s)
{
    g_t += dt_s;
    fsw_input_t in;
    memset(&in, 0, sizeof in);
    in.t_s = g_t;
    in.nav_t_s = g_t;
    const double rs = TEST_MOON_RADIUS_M + g_cfg.site_elevation_m;
    const vec3_t up = tu_up_at(lat, lon);
    const vec3_t north = tu_north_at(lat, lon);
    in.r_mci_m = tu_scale(up, rs + alt_m);
    in.v_mci_mps = vec3_make((north.x * vh_mps) + (up.x * vz_mps), (north.y * vh_mps) + (up.y * vz_mps),
                             (north.z * vh_mps) + (up.z * vz_mps));
    in.nav_valid = true;
    in.altimeter_m = alt_m;
    in.altimeter_valid = true;
    return in;
}

static fsw_input_t at(double alt_m, double vh_mps, double vz_mps, double dt_s)
{
    return at_ll(SITE_LAT, SITE_LON, alt_m, vh_mps, vz_mps, dt_s);
}

static void check_output(const fsw_output_t *o)
{
    assert_true((uint32_t)o->phase < (uint32_t)PHASE_COUNT);
    assert_finite(o->thrust_N);
    if (o->engine_on) {
        assert_true(o->thrust_N >= g_cfg.thrust_min_N);
        assert_true(o->thrust_N <= g_cfg.thrust_max_N);
    } else {
        assert_near(o->thrust_N, 0.0, 0.0);
    }
    assert_true(tu_vec_finite(o->dir_mci));
    assert_near(tu_norm(o->dir_mci), 1.0, 1e-9);
    assert_finite(o->alt_m);
    assert_finite(o->mass_est_kg);
    assert_finite(o->tgo_s);
    assert_finite(o->pitch_deg);
    assert_true(tu_vec_finite(o->target_mci_m));
    assert_true(tu_vec_finite(o->image_center_mci_m));
    assert_int_equal(o->faults & ~o->faults_latched, 0u);
}

static fsw_output_t step(const fsw_input_t *in)
{
    memset(&g_out, 0xA5, sizeof g_out); /* every field must be written */
    assert_int_equal(fsw_step(&g_cfg, &g_st, in, &g_out), FSW_OK);
    check_output(&g_out);
    return g_out;
}

/** The same state for n steps of dt_s. */
static fsw_output_t hold(double alt_m, double vh_mps, double vz_mps, double dt_s, int n)
{
    fsw_output_t o = g_out;
    for (int k = 0; k < n; k++) {
        const fsw_input_t in = at(alt_m, vh_mps, vz_mps, dt_s);
        o = step(&in);
    }
    return o;
}

/** Hold a state until the phase becomes `phase` (at most 10 s: the laws may filter the height,
 *  so arrival on a state that jumped there can take a few steps); fails if it does not. */
static fsw_output_t hold_until(fsw_phase_t phase, double alt_m, double vh_mps, double vz_mps)
{
    fsw_output_t o = g_out;
    for (int k = 0; (k < 500) && (o.phase != phase); k++) {
        const fsw_input_t in = at(alt_m, vh_mps, vz_mps, DT);
        o = step(&in);
    }
    assert_int_equal(o.phase, phase);
    return o;
}

/** On the end state of fine avoidance (its altitude and vertical rate, over the target) until
 *  slow descent begins. */
static fsw_output_t at_fine_end(void)
{
    return hold_until(PHASE_SLOW_DESCENT, g_cfg.fine_end_alt_m, 0.0, g_cfg.fine_end_vz_mps);
}

static fsw_output_t answer(uint32_t id, double east_m, double north_m, double alt_m)
{
    fsw_input_t in = at(alt_m, 0.0, 0.0, DT);
    in.site.valid = true;
    in.site.request_id = id;
    in.site.east_m = east_m;
    in.site.north_m = north_m;
    return step(&in);
}

/* ---- the way down */

static void to_fast_adjustment(void)
{
    fsw_input_t in = at_ll(33.1, SITE_LON, 15000.0, 1692.53, 0.0, DT);
    assert_int_equal(step(&in).phase, PHASE_MAIN_BRAKING);
    in = at(2999.5, 57.0, -25.0, DT); /* at 3 km, 62 m/s: main braking ends on its speed gate, not yet */
    assert_int_equal(step(&in).phase, PHASE_MAIN_BRAKING);
    in = at(2999.5, 51.0, -25.0, DT); /* the gate: 3 km, 56.8 m/s */
    const fsw_output_t o = step(&in);
    assert_int_equal(o.phase, PHASE_FAST_ADJUSTMENT);
    assert_true(o.engine_on);
}

static void to_coarse(void)
{
    to_fast_adjustment();
    const fsw_input_t in = at(2399.5, 0.0, -12.0, DT); /* the 2.4 km gate */
    const fsw_output_t o = step(&in);
    assert_int_equal(o.phase, PHASE_COARSE_AVOIDANCE);
    assert_int_equal(o.image_request_id, 1u);
    assert_int_equal(o.image_kind, FSW_IMAGE_COARSE);
    /* the image centre is the surface point below the lander */
    const double rs = TEST_MOON_RADIUS_M + g_cfg.site_elevation_m;
    assert_vec_near(o.image_center_mci_m, tu_scale(tu_up_at(SITE_LAT, SITE_LON), rs), 1e-6);
}

/** Into fine avoidance over the coarse site (the image centre, offset 0). */
static void to_fine(void)
{
    to_coarse();
    fsw_output_t o = answer(1u, 0.0, 0.0, 2399.5);
    assert_true((o.status & FSW_STATUS_COARSE_SITE) != 0u);
    assert_int_equal(o.faults & FSW_FAULT_SITE_REJECTED, 0u);
    o = hold_until(PHASE_FINE_AVOIDANCE, g_cfg.hover_alt_m, 0.0, 0.0); /* at the hover point at rest */
    assert_int_equal(o.image_request_id, 2u);
    assert_int_equal(o.image_kind, FSW_IMAGE_FINE);
    assert_true((o.status & FSW_STATUS_HOVERING) != 0u);
}

static void to_slow(bool with_fine_site)
{
    to_fine();
    if (with_fine_site) {
        const fsw_output_t o = answer(2u, 0.0, 0.0, 100.0);
        assert_true((o.status & FSW_STATUS_FINE_SITE) != 0u);
    }
    /* 12 s: the 10 s hover is over; without a site, 21 s: past the 20 s timeout of the image */
    fsw_output_t o = hold(100.0, 0.0, 0.0, 0.5, with_fine_site ? 24 : 42);
    assert_int_equal(o.phase, PHASE_FINE_AVOIDANCE);
    assert_true((o.status & FSW_STATUS_HOVERING) == 0u);
    o = at_fine_end(); /* on the fine avoidance's end state over the site: arrived */
    assert_int_equal(o.phase, PHASE_SLOW_DESCENT);
}

static void to_free_fall(void)
{
    to_slow(true);
    const fsw_output_t o = hold_until(PHASE_FREE_FALL, g_cfg.cutoff_alt_m, 0.0, 0.0); /* at the cut-off at rest */
    assert_false(o.engine_on);
}

static void test_every_phase_in_order(void **s)
{
    (void)s;
    to_free_fall();
    fsw_output_t o = hold(2.0, 0.0, -2.0, DT, 3);
    assert_int_equal(o.phase, PHASE_FREE_FALL);
    assert_false(o.engine_on);
    assert_vec_near(o.dir_mci, tu_up_at(SITE_LAT, SITE_LON), 1e-12); /* axis held vertical */
    fsw_input_t in = at(0.0, 0.0, -3.6, DT);
    in.contact = true;
    o = step(&in);
    assert_int_equal(o.phase, PHASE_TOUCHDOWN);
    assert_false(o.engine_on);
    o = hold(0.0, 0.0, 0.0, DT, 3); /* terminal */
    assert_int_equal(o.phase, PHASE_TOUCHDOWN);
    assert_int_equal(o.faults_latched, 0u);
    assert_int_equal(o.site_rejects, 0u);
}

/** Main braking's safety net: far below the 3 km gate (braking_floor_margin_m) it ends whatever the
 *  speed; just above that floor it does not. */
static void test_braking_floor_ends_main_braking(void **s)
{
    (void)s;
    fsw_input_t in = at_ll(33.1, SITE_LON, 15000.0, 1692.53, 0.0, DT);
    assert_int_equal(step(&in).phase, PHASE_MAIN_BRAKING);
    in = at(2901.0, 80.0, -40.0, DT); /* 99 m below the gate, 89 m/s */
    assert_int_equal(step(&in).phase, PHASE_MAIN_BRAKING);
    in = at(2899.0, 80.0, -40.0, DT); /* below the 100 m floor */
    assert_int_equal(step(&in).phase, PHASE_FAST_ADJUSTMENT);
}

static void test_plan_uses_geometric_altitude_without_altimeter(void **s)
{
    (void)s;
    to_coarse();
    fsw_input_t in = at(2000.0, 0.0, -12.0, DT);
    in.altimeter_valid = false;
    const fsw_output_t o = step(&in);
    assert_true((o.faults & FSW_FAULT_ALT_INVALID) != 0u);
    assert_true((o.status & FSW_STATUS_ALT_GEOMETRIC) != 0u);
    assert_near(o.alt_m, 2000.0, 1e-6);
    assert_true(o.engine_on);
}

/* ---- sites */

static void test_coarse_site_rejects(void **s)
{
    (void)s;
    to_coarse();
    fsw_output_t o = answer(7u, 0.0, 0.0, 2399.0); /* answers no request */
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    o = answer(1u, 1000.0, 500.0, 2398.0); /* 1118 m: beyond the 1100 m image */
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    o = answer(1u, NAN, 0.0, 2397.0);
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    o = answer(1u, 0.0, INFINITY, 2396.0);
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    assert_int_equal(o.site_rejects, 4u);
    assert_true((o.status & FSW_STATUS_COARSE_SITE) == 0u);
    o = answer(1u, 300.0, -400.0, 2395.0); /* 500 m: accepted, the target moves there */
    assert_int_equal(o.faults & FSW_FAULT_SITE_REJECTED, 0u);
    assert_true((o.status & FSW_STATUS_COARSE_SITE) != 0u);
    const double rs = TEST_MOON_RADIUS_M + g_cfg.site_elevation_m;
    const vec3_t centre = tu_scale(tu_up_at(SITE_LAT, SITE_LON), rs);
    const vec3_t d = vec3_sub(o.target_mci_m, centre);
    assert_near(tu_norm(d), 500.0, 0.5);
    assert_near(tu_dot(d, tu_east_at(SITE_LON)), 300.0, 0.5);
    assert_near(tu_norm(o.target_mci_m), rs, 1e-6); /* on the surface sphere */
    o = answer(1u, 0.0, 0.0, 2394.0); /* a second answer: no request outstanding any more */
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    assert_int_equal(o.site_rejects, 5u);
}

static void test_coarse_site_timeout(void **s)
{
    (void)s;
    to_coarse();
    fsw_output_t o = hold(2300.0, 0.0, -12.0, 0.5, 19); /* 9.5 s: still waiting */
    assert_int_equal(o.faults_latched & FSW_FAULT_SITE_TIMEOUT, 0u);
    o = hold(2250.0, 0.0, -12.0, 0.5, 2); /* past 10 s */
    assert_true((o.faults_latched & FSW_FAULT_SITE_TIMEOUT) != 0u);
    o = answer(1u, 0.0, 0.0, 2200.0); /* too late */
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    assert_true((o.status & FSW_STATUS_COARSE_SITE) == 0u);
    assert_int_equal(o.phase, PHASE_COARSE_AVOIDANCE);
    assert_true(o.engine_on);
}

static void test_fine_site_moves_the_target(void **s)
{
    (void)s;
    to_fine();
    const vec3_t coarse_target = g_out.target_mci_m;
    fsw_output_t o = answer(2u, 60.0, 0.0, 100.0); /* beyond the 45 m of the fine image */
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    o = answer(2u, 20.0, 0.0, 100.0);
    assert_true((o.status & FSW_STATUS_FINE_SITE) != 0u);
    assert_vec_near(o.target_mci_m, coarse_target, 0.0); /* still hovering over the coarse site */
    o = hold(100.0, 0.0, 0.0, 0.5, 24);
    assert_true((o.status & FSW_STATUS_HOVERING) == 0u);
    const vec3_t d = vec3_sub(o.target_mci_m, coarse_target);
    assert_near(tu_norm(d), 20.0, 0.01);
    assert_near(tu_dot(d, tu_east_at(SITE_LON)), 20.0, 0.01);
    o = answer(2u, 0.0, 0.0, 99.0); /* descending: no site is taken any more */
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
}

static void test_fine_site_timeout_descends_over_coarse_site(void **s)
{
    (void)s;
    to_fine();
    const vec3_t coarse_target = g_out.target_mci_m;
    fsw_output_t o = hold(100.0, 0.0, 0.0, 0.5, 30); /* 15 s: hover over but the site pending */
    assert_true((o.status & FSW_STATUS_HOVERING) != 0u);
    o = hold(100.0, 0.0, 0.0, 0.5, 12); /* past the 20 s timeout */
    assert_true((o.faults_latched & FSW_FAULT_SITE_TIMEOUT) != 0u);
    assert_true((o.status & FSW_STATUS_HOVERING) == 0u);
    assert_true((o.status & FSW_STATUS_FINE_SITE) == 0u);
    assert_vec_near(o.target_mci_m, coarse_target, 0.0); /* straight down */
    o = at_fine_end();
    assert_int_equal(o.phase, PHASE_SLOW_DESCENT);
}

static void test_slow_descent_altitude_safety_net(void **s)
{
    (void)s;
    to_slow(false);
    /* moving: not arrived, but 1 m below the 4 m cut-off altitude... the gate's margin */
    const fsw_output_t o = hold(3.0, 0.0, -1.0, DT, 1);
    assert_int_equal(o.phase, PHASE_FREE_FALL);
    assert_false(o.engine_on);
}

/* ---- navigation loss */

/** Navigation lost (invalid longer than nav_timeout_s) in a terminal-descent phase: safe hold. */
static void nav_loss_enters_safe_hold(void)
{
    const double t0 = g_t;
    fsw_output_t o = g_out;
    for (int k = 0; k < 60; k++) {
        fsw_input_t in = at(500.0, 0.0, 0.0, DT);
        in.nav_valid = false;
        o = step(&in);
        assert_true((o.faults & FSW_FAULT_NAV_INVALID) != 0u);
        assert_int_equal(o.status & FSW_STATUS_DEAD_RECKONING, 0u); /* no dead reckoning here */
    }
    assert_true(g_t - t0 > g_cfg.nav_timeout_s);
    assert_int_equal(o.phase, PHASE_SAFE_HOLD);
    assert_true((o.faults_latched & FSW_FAULT_NAV_LOST) != 0u);
    assert_true(o.engine_on);
    assert_vec_near(o.dir_mci, tu_up_at(SITE_LAT, SITE_LON), 1e-12); /* along the last known up */
    /* about the estimated weight, and held: it changes only as the mass estimate falls */
    const double rs = TEST_MOON_RADIUS_M + g_cfg.site_elevation_m;
    const double weight_N = o.mass_est_kg * TEST_MOON_GM / (rs * rs);
    assert_true((o.thrust_N > 0.5 * weight_N) && (o.thrust_N < 1.5 * weight_N));
    fsw_input_t lost = at(500.0, 0.0, 0.0, DT);
    lost.nav_valid = false;
    const fsw_output_t o_next = step(&lost);
    assert_int_equal(o_next.phase, PHASE_SAFE_HOLD);
    assert_near(o_next.thrust_N, o.thrust_N, 1.0);
    assert_vec_near(o_next.dir_mci, o.dir_mci, 0.0);
}

/** Then navigation comes back: safe hold is left, to the phase it was lost in, only after
 *  nav_recover_s of valid navigation (hysteresis: a flicker does not leave it). */
static void nav_back_resumes(fsw_phase_t lost_in)
{
    fsw_output_t o = hold(400.0, 0.0, 0.0, DT, 3);
    assert_int_equal(o.phase, PHASE_SAFE_HOLD);
    fsw_input_t flicker = at(400.0, 0.0, 0.0, DT);
    flicker.nav_valid = false;
    o = step(&flicker); /* the run of good navigation starts again */
    const int n = (int)floor(g_cfg.nav_recover_s / DT);
    o = hold(400.0, 0.0, 0.0, DT, n - 2); /* (n - 1) DT < nav_recover_s: not yet */
    assert_int_equal(o.phase, PHASE_SAFE_HOLD);
    for (int k = 0; (k < 4) && (o.phase == PHASE_SAFE_HOLD); k++) {
        o = hold(400.0, 0.0, 0.0, DT, 1);
    }
    assert_int_equal(o.phase, lost_in);
    assert_true(o.engine_on);
    /* and contact still ends it */
    fsw_input_t in = at(0.0, 0.0, -1.0, DT);
    in.contact = true;
    o = step(&in);
    assert_int_equal(o.phase, PHASE_TOUCHDOWN);
    assert_false(o.engine_on);
}

/** In the braking phases navigation loss changes no phase: the law flies on the last good state
 *  propagated with the own commands (the status says so), and the gates still work on it. */
static void test_nav_loss_in_fast_adjustment_dead_reckons(void **s)
{
    (void)s;
    to_fast_adjustment();
    const fsw_output_t o0 = hold(2900.0, 20.0, -40.0, DT, 1);
    fsw_output_t o = o0;
    for (int k = 0; k < 75; k++) { /* 1.5 s: past the timeout */
        fsw_input_t in = at(2900.0, 20.0, -40.0, DT);
        in.nav_valid = false;
        in.altimeter_valid = false;
        o = step(&in);
        assert_int_equal(o.phase, PHASE_FAST_ADJUSTMENT);
        assert_true((o.status & FSW_STATUS_DEAD_RECKONING) != 0u);
        assert_true(o.engine_on);
    }
    assert_true((o.faults_latched & FSW_FAULT_NAV_LOST) != 0u);
    /* the propagated state has moved: down at about 40 m/s for 1.5 s (the law brakes a little) */
    assert_true((o.alt_m < o0.alt_m - 45.0) && (o.alt_m > o0.alt_m - 75.0));
    /* navigation back: the measured state is used again at once */
    o = hold(2800.0, 10.0, -40.0, DT, 1);
    assert_int_equal(o.status & FSW_STATUS_DEAD_RECKONING, 0u);
    assert_near(o.alt_m, 2800.0, 1e-9);
}

static void test_nav_loss_in_coarse(void **s)
{
    (void)s;
    to_coarse();
    nav_loss_enters_safe_hold();
    nav_back_resumes(PHASE_COARSE_AVOIDANCE);
}

static void test_nav_loss_in_fine(void **s)
{
    (void)s;
    to_fine();
    nav_loss_enters_safe_hold();
    nav_back_resumes(PHASE_FINE_AVOIDANCE);
}

static void test_nav_loss_in_slow_descent(void **s)
{
    (void)s;
    to_slow(true);
    nav_loss_enters_safe_hold();
    nav_back_resumes(PHASE_SLOW_DESCENT);
}

/* Contact cuts the engine in every phase and every navigation state (issue 11): leg switches
 * closed with the navigation invalid, for 50 steps. */
static void contact_without_nav_cuts_the_engine(void)
{
    for (int k = 0; k < 50; k++) {
        fsw_input_t in = at(0.0, 0.0, 0.0, DT);
        in.nav_valid = false;
        in.contact = true;
        const fsw_output_t o = step(&in);
        assert_int_equal(o.phase, PHASE_TOUCHDOWN);
        assert_false(o.engine_on);
        assert_near(o.thrust_N, 0.0, 0.0);
    }
}

static void test_contact_cuts_the_engine_in_every_phase(void **s)
{
    (void)s;
    for (int p = 0; p < 6; p++) {
        assert_int_equal(setup(NULL), 0);
        if (p == 0) {
            fsw_input_t in = at_ll(33.1, SITE_LON, 15000.0, 1692.53, 0.0, DT);
            assert_int_equal(step(&in).phase, PHASE_MAIN_BRAKING);
        } else if (p == 1) {
            to_fast_adjustment();
        } else if (p == 2) {
            to_coarse();
        } else if (p == 3) {
            to_fine();
        } else if (p == 4) {
            to_slow(true);
        } else {
            to_coarse();
            nav_loss_enters_safe_hold(); /* the case of the issue: safe hold, engine at 3900 N */
        }
        contact_without_nav_cuts_the_engine();
    }
    /* with navigation valid too, in a powered phase */
    assert_int_equal(setup(NULL), 0);
    to_coarse();
    fsw_input_t in = at(1500.0, 0.0, -20.0, DT);
    in.contact = true;
    const fsw_output_t o = step(&in);
    assert_int_equal(o.phase, PHASE_TOUCHDOWN);
    assert_false(o.engine_on);
}

/* The coarse avoidance's safety net: below the floor, or after the timeout, the hover begins. */
static void test_coarse_safety_net(void **s)
{
    (void)s;
    to_coarse();
    fsw_output_t o = hold(g_cfg.hover_alt_m - g_cfg.coarse_floor_margin_m + 1.0, 0.0, -5.0, DT, 1);
    assert_int_equal(o.phase, PHASE_COARSE_AVOIDANCE);
    o = hold(g_cfg.hover_alt_m - g_cfg.coarse_floor_margin_m - 0.1, 0.0, -5.0, DT, 1);
    assert_int_equal(o.phase, PHASE_FINE_AVOIDANCE);
    assert_int_equal(setup(NULL), 0);
    to_coarse();
    o = hold(1000.0, 0.0, 0.0, 1.0, (int)g_cfg.coarse_timeout_s - 1);
    assert_int_equal(o.phase, PHASE_COARSE_AVOIDANCE);
    o = hold(1000.0, 0.0, 0.0, 1.0, 2);
    assert_int_equal(o.phase, PHASE_FINE_AVOIDANCE);
}

static void test_nav_loss_in_free_fall_keeps_engine_off(void **s)
{
    (void)s;
    to_free_fall();
    fsw_output_t o = g_out;
    for (int k = 0; k < 60; k++) { /* 1.2 s without navigation */
        fsw_input_t in = at(2.0, 0.0, -2.0, DT);
        in.nav_valid = false;
        o = step(&in);
        assert_false(o.engine_on);
        assert_near(o.thrust_N, 0.0, 0.0);
    }
    assert_true((o.faults_latched & FSW_FAULT_NAV_LOST) != 0u);
    assert_int_equal(o.phase, PHASE_FREE_FALL); /* no safe hold once the engine is cut */
}

static void test_free_fall_timeout_is_touchdown(void **s)
{
    (void)s;
    to_free_fall();
    fsw_output_t o = hold(2.0, 0.0, 0.0, 0.5, 10); /* 5 s */
    assert_int_equal(o.phase, PHASE_FREE_FALL);
    o = hold(2.0, 0.0, 0.0, 0.5, 2); /* past the 5 s timeout, no contact signal */
    assert_int_equal(o.phase, PHASE_TOUCHDOWN);
    assert_false(o.engine_on);
}

/* ---- faults of the step itself */

static void test_no_target_frame_is_a_guidance_fault(void **s)
{
    (void)s;
    /* Coarse avoidance entered over the north pole: the ENU frame of its target (the point
     * below) is undefined there, so the law has no frame; the last command is held and the
     * guidance fault raised. */
    fsw_input_t in = at_ll(89.0, 0.0, 15000.0, 1692.53, 0.0, DT);
    assert_int_equal(step(&in).phase, PHASE_MAIN_BRAKING);
    in = at_ll(90.0, 0.0, 2999.0, 51.0, -25.0, DT);
    assert_int_equal(step(&in).phase, PHASE_FAST_ADJUSTMENT);
    in = at_ll(90.0, 0.0, 2500.0, 0.0, -12.0, DT);
    const fsw_output_t o1 = step(&in);
    in = at_ll(90.0, 0.0, 2399.0, 0.0, -12.0, DT);
    const fsw_output_t o2 = step(&in);
    assert_int_equal(o2.phase, PHASE_COARSE_AVOIDANCE);
    assert_true((o2.faults & FSW_FAULT_GUIDANCE) != 0u);
    assert_int_equal(o2.engine_on, o1.engine_on);
    assert_near(o2.thrust_N, o1.thrust_N, 0.0);
    assert_vec_near(o2.dir_mci, o1.dir_mci, 0.0);
    assert_true((o2.status & FSW_STATUS_PLAN_FEASIBLE) == 0u);
}

static void test_overrun_refused(void **s)
{
    (void)s;
    const fsw_input_t in = at(15000.0, 1692.53, 0.0, DT);
    (void)step(&in);
    /* What a re-entered call sees: the guard of the call in progress. */
    g_st.in_step = true;
    const fsw_input_t in2 = at(15000.0, 1692.53, 0.0, DT);
    fsw_output_t o;
    memset(&o, 0, sizeof o);
    assert_int_equal(fsw_step(&g_cfg, &g_st, &in2, &o), FSW_ERR_OVERRUN);
    assert_true((g_st.faults_latched & FSW_FAULT_OVERRUN) != 0u);
    g_st.in_step = false;
    const fsw_output_t o3 = step(&in2);
    assert_true((o3.faults_latched & FSW_FAULT_OVERRUN) != 0u);
    assert_int_equal(o3.faults & FSW_FAULT_OVERRUN, 0u);
}

static void test_site_after_safe_hold_rejected(void **s)
{
    (void)s;
    /* The coarse request is still outstanding when navigation is lost; its answer arrives in
     * safe hold and must not move the target. */
    to_coarse();
    nav_loss_enters_safe_hold();
    fsw_output_t o = answer(1u, 0.0, 0.0, 0.0);
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    assert_true((o.status & FSW_STATUS_COARSE_SITE) == 0u);
    /* and the same for a fine request */
    assert_int_equal(setup(NULL), 0);
    to_fine();
    nav_loss_enters_safe_hold();
    o = answer(2u, 0.0, 0.0, 0.0);
    assert_true((o.faults & FSW_FAULT_SITE_REJECTED) != 0u);
    assert_true((o.status & FSW_STATUS_FINE_SITE) == 0u);
}

static void test_null_state_refused(void **s)
{
    (void)s;
    const fsw_input_t in = at(15000.0, 1692.53, 0.0, DT);
    fsw_output_t o;
    assert_int_equal(fsw_step(&g_cfg, NULL, &in, &o), FSW_ERR_NULL);
}

static void test_exhausted_mass_estimate_holds_the_command(void **s)
{
    (void)s;
    /* A mass estimate that the burn uses up within a few steps (a corrupted state: a configured
     * mass that small is refused since issue 11): once the estimate is not positive the braking law
     * refuses, the last command is held, and the guidance fault raised every step. */
    g_cfg.mass0_kg = 0.1;
    assert_int_equal(fsw_init(&g_cfg, &g_st), FSW_ERR_CONFIG);
    fsw_config_default(&g_cfg);
    g_cfg.nav_filter_on = 0.0; /* guidance on the model state given in the input, not the filter */
    g_cfg.moon_rotation_radps = 0.0; /* the model Moon of the test does not rotate */
    assert_int_equal(fsw_init(&g_cfg, &g_st), FSW_OK);
    g_st.est.mass_kg = 0.1;
    fsw_input_t in = at_ll(33.1, SITE_LON, 15000.0, 1692.53, 0.0, DT);
    const fsw_output_t o1 = step(&in);
    assert_int_equal(o1.faults, 0u);
    fsw_output_t o = o1;
    for (int k = 0; k < 5; k++) {
        in = at_ll(33.1, SITE_LON, 15000.0, 1692.53, 0.0, DT);
        o = step(&in);
    }
    assert_true(o.mass_est_kg <= 0.0);
    assert_true((o.faults & FSW_FAULT_GUIDANCE) != 0u);
    assert_true(o.engine_on);
    assert_near(o.thrust_N, o1.thrust_N, 0.0);
}

static void test_unsolvable_hover_plan_holds_the_command(void **s)
{
    (void)s;
    /* A station-keeping horizon so short that no quintic can be solved on it: refused by the
     * validator since issue 11; written into the caller's configuration after init (the flight
     * software never writes it, nor checks it again), the hover law refuses, the command of the
     * step before is held. */
    g_cfg.hold_horizon_s = 1e-200;
    assert_int_equal(fsw_init(&g_cfg, &g_st), FSW_ERR_CONFIG);
    fsw_config_default(&g_cfg);
    g_cfg.nav_filter_on = 0.0; /* guidance on the model state given in the input, not the filter */
    g_cfg.moon_rotation_radps = 0.0; /* the model Moon of the test does not rotate */
    assert_int_equal(fsw_init(&g_cfg, &g_st), FSW_OK);
    g_cfg.hold_horizon_s = 1e-200;
    to_coarse();
    (void)answer(1u, 0.0, 0.0, 2399.5);
    fsw_output_t o1 = g_out;
    fsw_output_t o2 = g_out;
    for (int k = 0; (k < 500) && (o2.phase != PHASE_FINE_AVOIDANCE); k++) { /* until fine avoidance */
        o1 = o2;
        o2 = hold(g_cfg.hover_alt_m, 0.0, 0.0, DT, 1);
    }
    assert_int_equal(o2.phase, PHASE_FINE_AVOIDANCE);
    assert_true((o2.faults & FSW_FAULT_GUIDANCE) != 0u);
    assert_near(o2.thrust_N, o1.thrust_N, 0.0);
    assert_vec_near(o2.dir_mci, o1.dir_mci, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_every_phase_in_order, setup),
        cmocka_unit_test_setup(test_braking_floor_ends_main_braking, setup),
        cmocka_unit_test_setup(test_plan_uses_geometric_altitude_without_altimeter, setup),
        cmocka_unit_test_setup(test_coarse_site_rejects, setup),
        cmocka_unit_test_setup(test_coarse_site_timeout, setup),
        cmocka_unit_test_setup(test_fine_site_moves_the_target, setup),
        cmocka_unit_test_setup(test_fine_site_timeout_descends_over_coarse_site, setup),
        cmocka_unit_test_setup(test_slow_descent_altitude_safety_net, setup),
        cmocka_unit_test_setup(test_nav_loss_in_fast_adjustment_dead_reckons, setup),
        cmocka_unit_test_setup(test_contact_cuts_the_engine_in_every_phase, setup),
        cmocka_unit_test_setup(test_coarse_safety_net, setup),
        cmocka_unit_test_setup(test_nav_loss_in_coarse, setup),
        cmocka_unit_test_setup(test_nav_loss_in_fine, setup),
        cmocka_unit_test_setup(test_nav_loss_in_slow_descent, setup),
        cmocka_unit_test_setup(test_nav_loss_in_free_fall_keeps_engine_off, setup),
        cmocka_unit_test_setup(test_free_fall_timeout_is_touchdown, setup),
        cmocka_unit_test_setup(test_no_target_frame_is_a_guidance_fault, setup),
        cmocka_unit_test_setup(test_overrun_refused, setup),
        cmocka_unit_test_setup(test_site_after_safe_hold_rejected, setup),
        cmocka_unit_test_setup(test_null_state_refused, setup),
        cmocka_unit_test_setup(test_exhausted_mass_estimate_holds_the_command, setup),
        cmocka_unit_test_setup(test_unsolvable_hover_plan_holds_the_command, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
