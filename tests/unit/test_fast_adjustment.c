/** Unit tests of fsw/fast_adjustment: the limits from the parameters, the prediction against a
 *  numerical integration, the segments, a closed loop. */
#include "test_util.h"

#include "fsw/fast_adjustment.h"
#include "fsw/fsw.h"


#define FA_MASS 1338.0

#define FA_G (TEST_MOON_GM / ((TEST_MOON_RADIUS_M - 2641.0) * (TEST_MOON_RADIUS_M - 2641.0)))

static fastadj_limits_t fa_cfg(void)
{
    fastadj_limits_t c;
    c.thrust_hi_N = 7500.0;
    c.thrust_lo_N = 1500.0;
    c.rotate_rate_dps = 9.0;
    c.end_alt_m = 2425.0;
    c.vz_min_mps = -65.0;
    c.pitch_min_deg = 10.0;
    c.pitch_max_deg = 85.0;
    c.hspeed_done_mps = 0.05;
    return c;
}

/** Planar state: up = +z, horizontal velocity along +x. */
static fastadj_input_t fa_in(double alt_m, double vh_mps, double vz_mps)
{
    fastadj_input_t in;
    in.alt_m = alt_m;
    in.vz_mps = vz_mps;
    in.up_mci = vec3_make(0.0, 0.0, 1.0);
    in.vh_mci_mps = vec3_make(vh_mps, 0.0, 0.0);
    in.mass_kg = FA_MASS;
    in.gravity_mps2 = FA_G;
    return in;
}

/** Independent reference of fastadj_predict: Euler integration of segments A and B (1 ms). */
static void fa_integrate(const fastadj_limits_t *c, double h, double vh, double vz, double m, double pA, double *h_end,
                         double *vz_end)
{
    const double w = tu_deg2rad(c->rotate_rate_dps);
    const double dt = 1e-3;
    double p = pA;
    bool rot = false;
    for (int i = 0; (i < 200000) && (p < TEST_PI / 2.0); i++) {
        /* switch to the rotation when the remaining vh is what it removes */
        if (!rot && (vh <= (1.0 - sin(pA)) * c->thrust_lo_N / (m * w))) {
            rot = true;
        }
        const double F = rot ? c->thrust_lo_N : c->thrust_hi_N;
        vh -= F * cos(p) / m * dt;
        vz += (F * sin(p) / m - FA_G) * dt;
        h += vz * dt;
        if (rot) {
            p += w * dt;
        }
    }
    *h_end = h;
    *vz_end = vz;
}

static bool fa_step(const fastadj_limits_t *c, fastadj_state_t *st, double alt_m, double vh_mps, double vz_mps,
                    fastadj_output_t *out)
{
    const fastadj_input_t in = fa_in(alt_m, vh_mps, vz_mps);
    return fastadj_step(c, st, &in, out);
}

static void test_fastadj_predict_matches_integration(void **s)
{
    (void)s;
    const fastadj_limits_t c = fa_cfg();
    const double pitches[] = {10.0, 20.0, 25.0, 40.0, 60.0};
    for (size_t k = 0; k < sizeof pitches / sizeof pitches[0]; k++) {
        const double pA = tu_deg2rad(pitches[k]);
        double h1, vz1, h2, vz2, hmin;
        fastadj_predict(&c, FA_G, 3000.0, 29.6, -48.7, FA_MASS, pA, &h1, &vz1, &hmin);
        assert_near(hmin, h1, 1e-9); /* descending all the way: the end is the lowest point */
        fa_integrate(&c, 3000.0, 29.6, -48.7, FA_MASS, pA, &h2, &vz2);
        assert_near(h1, h2, 0.5);   /* Euler at 1 ms over ~12 s */
        assert_near(vz1, vz2, 0.02);
    }
    /* a larger pitch holds the descent more: higher and slower at the end */
    double ha, va, hb, vb, hm;
    fastadj_predict(&c, FA_G, 3000.0, 29.6, -48.7, FA_MASS, tu_deg2rad(20.0), &ha, &va, &hm);
    fastadj_predict(&c, FA_G, 3000.0, 29.6, -48.7, FA_MASS, tu_deg2rad(30.0), &hb, &vb, &hm);
    assert_true((hb > ha) && (vb > va));
    /* a pitch that stops the descent within A: the lowest point is the stop, below the end */
    fastadj_predict(&c, FA_G, 3000.0, 29.6, -48.7, FA_MASS, tu_deg2rad(80.0), &ha, &va, &hm);
    const double az = c.thrust_hi_N * sin(tu_deg2rad(80.0)) / FA_MASS - FA_G;
    assert_near(hm, 3000.0 - 48.7 * 48.7 / (2.0 * az), 1e-6);
    assert_true(hm < ha);
}

static void test_fastadj_pitch_is_smallest_meeting_the_end(void **s)
{
    (void)s;
    const fastadj_limits_t c = fa_cfg();
    fastadj_state_t st;
    fastadj_reset(&st);
    const fastadj_input_t in = fa_in(3000.0, 29.6, -48.7);
    fastadj_output_t out;
    assert_true(fastadj_step(&c, &st, &in, &out));
    assert_int_equal(out.segment, FASTADJ_NULLING);
    assert_true(out.feasible);
    assert_near(out.thrust_N, c.thrust_hi_N, 0.0);
    assert_near(out.pred_alt_m, c.end_alt_m, 0.01); /* on the boundary: the smallest pitch */
    double h_lo, vz_lo, hm;
    fastadj_predict(&c, FA_G, 3000.0, 29.6, -48.7, FA_MASS, tu_deg2rad(out.pitch_deg - 0.1), &h_lo, &vz_lo, &hm);
    assert_true(h_lo < c.end_alt_m);
    /* direction: opposing the horizontal velocity (-x), raised by the pitch toward +z */
    const double p = tu_deg2rad(out.pitch_deg);
    assert_vec_near(out.dir_mci, vec3_make(-cos(p), 0.0, sin(p)), 1e-12);
    /* a higher end altitude takes a larger pitch; so does a tighter cap on the descent rate */
    fastadj_limits_t c2 = c;
    c2.end_alt_m = 2500.0;
    fastadj_reset(&st);
    fastadj_output_t out2;
    assert_true(fastadj_step(&c2, &st, &in, &out2));
    assert_true(out2.pitch_deg > out.pitch_deg + 1.0);
    c2 = c;
    c2.vz_min_mps = -45.0;
    fastadj_reset(&st);
    assert_true(fastadj_step(&c2, &st, &in, &out2));
    assert_true(out2.pitch_deg > out.pitch_deg + 1.0);
    assert_true(out2.pred_vz_mps >= -45.0 - 1e-6);
}

static void test_fastadj_infeasible_and_easy(void **s)
{
    (void)s;
    const fastadj_limits_t c = fa_cfg();
    fastadj_state_t st;
    fastadj_output_t out;
    /* far too low and fast: no pitch makes it; reported, pitch at the top of the range */
    fastadj_reset(&st);
    fastadj_input_t in = fa_in(2440.0, 29.6, -60.0);
    assert_true(fastadj_step(&c, &st, &in, &out));
    assert_false(out.feasible);
    assert_near(out.pitch_deg, c.pitch_max_deg, 1e-9);
    /* very high: the bottom of the range already meets it */
    fastadj_reset(&st);
    in = fa_in(6000.0, 29.6, -20.0);
    assert_true(fastadj_step(&c, &st, &in, &out));
    assert_true(out.feasible);
    assert_near(out.pitch_deg, c.pitch_min_deg, 1e-9);
}

static void test_fastadj_segments(void **s)
{
    (void)s;
    const fastadj_limits_t c = fa_cfg();
    fastadj_state_t st;
    fastadj_reset(&st);
    fastadj_output_t out;
    assert_true(fa_step(&c, &st, 2800.0, 20.0, -48.0, &out)); /* nulling */
    assert_int_equal(out.segment, FASTADJ_NULLING);
    /* little horizontal speed left: the rotation law, sin p = 1 - vh m w / F_lo */
    const double vh = 2.0;
    assert_true(fa_step(&c, &st, 2700.0, vh, -48.0, &out));
    assert_int_equal(out.segment, FASTADJ_ROTATING);
    assert_near(out.thrust_N, c.thrust_lo_N, 0.0);
    const double sin_b = 1.0 - vh * FA_MASS * tu_deg2rad(c.rotate_rate_dps) / c.thrust_lo_N;
    assert_near(out.pitch_deg, tu_rad2deg(asin(sin_b)), 1e-9);
    /* the segment never goes back, even if vh grows again */
    assert_true(fa_step(&c, &st, 2690.0, 20.0, -48.0, &out));
    assert_int_equal(out.segment, FASTADJ_ROTATING);
    /* nulled: vertical at the minimum */
    assert_true(fa_step(&c, &st, 2600.0, 0.01, -49.0, &out));
    assert_int_equal(out.segment, FASTADJ_VERTICAL);
    assert_vec_near(out.dir_mci, vec3_make(0.0, 0.0, 1.0), 1e-12);
    assert_near(out.thrust_N, c.thrust_lo_N, 0.0);
    assert_near(out.pitch_deg, 90.0, 1e-9);
    /* a reset clears the segment */
    fastadj_reset(&st);
    assert_true(fa_step(&c, &st, 2800.0, 20.0, -48.0, &out));
    assert_int_equal(out.segment, FASTADJ_NULLING);
    /* no horizontal motion at entry: vertical at once */
    fastadj_reset(&st);
    assert_true(fa_step(&c, &st, 2800.0, 0.0, -48.0, &out));
    assert_int_equal(out.segment, FASTADJ_VERTICAL);
}

/** The law in a closed loop (planar point mass, 50 Hz, slew-limited axis): the thrust is vertical
 *  with the horizontal speed nulled above the gate, at the predicted altitude. */
static void test_fastadj_closed_loop(void **s)
{
    (void)s;
    const fastadj_limits_t c = fa_cfg();
    fastadj_state_t st;
    fastadj_reset(&st);
    double h = 3000.0, vh = 29.6, vz = -48.7, m = FA_MASS, axis = tu_deg2rad(23.0);
    const double dt = 0.02, slew = tu_deg2rad(10.0) * dt;
    double h_vertical = -1.0; /* altitude where the axis is vertical (within 0.5 deg) */
    for (int k = 0; (k < 2000) && (h > 2400.0); k++) {
        fastadj_input_t in = fa_in(h, vh, vz);
        in.mass_kg = m;
        fastadj_output_t out;
        assert_true(fastadj_step(&c, &st, &in, &out));
        const double cmd = tu_deg2rad(out.pitch_deg);
        axis += fmax(fmin(cmd - axis, slew), -slew);
        vh -= out.thrust_N * cos(axis) / m * dt;
        vz += (out.thrust_N * sin(axis) / m - FA_G) * dt;
        h += vz * dt;
        m -= out.thrust_N / 2940.0 * dt;
        if ((tu_rad2deg(axis) > 89.5) && (h_vertical < 0.0)) {
            h_vertical = h;
        }
    }
    assert_true(h_vertical > 2400.0);
    assert_near(h_vertical, c.end_alt_m, 15.0);
    assert_true(fabs(vh) < 0.1);
    assert_near(tu_rad2deg(axis), 90.0, 0.5);
    assert_true(vz < -45.0); /* the descent is not braked (fuel) */
}

static void test_fastadj_nonfinite_rejected(void **s)
{
    (void)s;
    const fastadj_limits_t c = fa_cfg();
    for (int k = 0; k < 3; k++) {
        fastadj_state_t st;
        fastadj_reset(&st);
        fastadj_input_t in = fa_in(2800.0, 20.0, -48.0);
        if (k == 0) {
            in.vz_mps = NAN;
        } else if (k == 1) {
            in.vh_mci_mps.x = INFINITY;
        } else {
            in.mass_kg = -1.0;
        }
        fastadj_output_t out;
        memset(&out, 0, sizeof out);
        out.thrust_N = 42.0;
        assert_false(fastadj_step(&c, &st, &in, &out));
        assert_near(out.thrust_N, 42.0, 0.0);
    }
}

/* The limits come from the law's own parameters and the vehicle (the default mission's values). */
static void test_fastadj_limits_from_parameters(void **s)
{
    (void)s;
    fsw_config_t cfg;
    fsw_config_default(&cfg);
    const fastadj_limits_t l = fastadj_limits(&cfg.fast_adjustment, cfg.thrust_min_N, cfg.thrust_max_N,
                                              cfg.slew_rate_dps, cfg.fast_end_alt_m);
    const fastadj_limits_t e = fa_cfg();
    assert_near(l.thrust_hi_N, e.thrust_hi_N, 0.0);
    assert_near(l.thrust_lo_N, e.thrust_lo_N, 0.0);
    assert_near(l.rotate_rate_dps, e.rotate_rate_dps, 1e-12);
    assert_near(l.end_alt_m, 2440.0, 0.0); /* 2.4 km + the 40 m default margin (id 26) */
    assert_near(l.vz_min_mps, e.vz_min_mps, 0.0);
    assert_near(l.pitch_min_deg, e.pitch_min_deg, 0.0);
    assert_near(l.pitch_max_deg, e.pitch_max_deg, 0.0);
    assert_near(l.hspeed_done_mps, e.hspeed_done_mps, 0.0);
    fastadj_config_t p = cfg.fast_adjustment;
    p.thrust_hi_margin = 0.1;
    p.thrust_lo_margin = 0.2;
    p.end_margin_m = 25.0;
    const fastadj_limits_t m = fastadj_limits(&p, 1500.0, 7500.0, 10.0, 2400.0);
    assert_near(m.thrust_hi_N, 6750.0, 1e-9);
    assert_near(m.thrust_lo_N, 1800.0, 1e-9);
    assert_near(m.end_alt_m, 2425.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fastadj_limits_from_parameters),
        cmocka_unit_test(test_fastadj_predict_matches_integration),
        cmocka_unit_test(test_fastadj_pitch_is_smallest_meeting_the_end),
        cmocka_unit_test(test_fastadj_infeasible_and_easy),
        cmocka_unit_test(test_fastadj_segments),
        cmocka_unit_test(test_fastadj_closed_loop),
        cmocka_unit_test(test_fastadj_nonfinite_rejected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
