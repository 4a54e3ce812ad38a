/** Unit tests of fsw/targeting: the rotating target, the gate predictor against the law's own
 *  gate, the miss geometry, the corrector's signs and its re-solve period. */
#include "test_util.h"

#include "fsw/fsw.h"
#include "fsw/targeting.h"

typedef struct {
    fsw_config_t c;
    tgt_model_t m;
    tgt_site_t site;
    fastadj_limits_t fl;
    tgt_start_t s0;
} fixture_t;

/** The default mission at perilune: site on +x rotated back by the downrange, velocity north. */
static fixture_t fixture(void)
{
    fixture_t f;
    fsw_config_default(&f.c);
    f.m.gm_m3ps2 = f.c.moon_gm_m3ps2;
    f.m.exhaust_vel_mps = f.c.exhaust_vel_mps;
    f.m.gate_alt_m = f.c.braking_end_alt_m;
    f.m.gate_speed_mps = f.c.braking.gate_speed_mps;
    f.m.rotation_radps = 0.0;
    f.site.lat_deg = 12.672;
    f.site.lon_deg = 0.0;
    f.site.radius_m = f.c.moon_radius_m + f.c.site_elevation_m;
    f.site.rotation_radps = 0.0;
    f.fl = fastadj_limits(&f.c.fast_adjustment, f.c.thrust_min_N, f.c.thrust_max_N, f.c.slew_rate_dps,
                          f.c.fast_end_alt_m);
    const double rp = f.c.moon_radius_m + 15000.0;
    const double a = f.c.moon_radius_m + 57500.0;
    f.s0.t_s = 0.0;
    f.s0.r_mci_m = vec3_make(rp, 0.0, 0.0);
    f.s0.v_mci_mps = vec3_make(0.0, 0.0, sqrt(f.c.moon_gm_m3ps2 * ((2.0 / rp) - (1.0 / a))));
    f.s0.alt_m = 15000.0 - f.c.site_elevation_m;
    f.s0.mass_kg = f.c.mass0_kg;
    return f;
}

static void test_site_rotates_with_the_moon(void **s)
{
    (void)s;
    tgt_site_t site = {44.12, -19.51, 1734372.0, 2.6617e-6};
    const vec3_t p0 = tgt_site_mci(&site, 0.0);
    const vec3_t p1 = tgt_site_mci(&site, 100.0);
    assert_near(vec3_norm(p0), 1734372.0, 1e-6);
    assert_near(p0.z, p1.z, 1e-6);                                     /* about +z */
    assert_near(vec3_norm(vec3_sub(p1, p0)) / 100.0, 3.31, 0.01);     /* ~3.3 m/s at 44 N */
    site.rotation_radps = 0.0;
    assert_near(vec3_norm(vec3_sub(tgt_site_mci(&site, 100.0), p0)), 0.0, 1e-9);
}

static void test_prediction_reaches_the_gate(void **s)
{
    (void)s;
    const fixture_t f = fixture();
    braking_state_t bs;
    braking_reset(&bs);
    tgt_gate_t g;
    assert_true(tgt_predict_gate(&f.m, &f.c.braking, &bs, &f.s0, 0.0, &g));
    assert_true(g.reached);
    assert_near(g.t_s, 416.0, 3.0);                                  /* the optimum's 416 s */
    assert_true((g.alt_m <= f.m.gate_alt_m + 60.0) && (g.alt_m >= f.m.gate_alt_m - 60.0));
    assert_near(vec3_norm(g.v_mci_mps), 57.0, 2.0);
    assert_near(f.s0.mass_kg - g.mass_kg, 1061.2, 5.0);                 /* the optimum's 1061 kg */
    const double angle_deg = vec3_angle(g.r_mci_m, f.s0.r_mci_m) * FSW_DEG_PER_RAD;
    assert_near(angle_deg, 12.67, 0.02);                             /* the optimum's downrange */
}

static void test_miss_geometry(void **s)
{
    (void)s;
    const fixture_t f = fixture();
    tgt_gate_t g = {true, 0.0, vec3_make(f.site.radius_m + 3000.0, 0.0, 0.0), vec3_make(0.0, 0.0, 50.0),
                    vec3_make(0.0, 0.0, 50.0), 3000.0, 1300.0};
    tgt_site_t site = f.site;
    const double dlat_deg = (1000.0 / site.radius_m) * FSW_DEG_PER_RAD;
    site.lat_deg = dlat_deg;
    site.lon_deg = (-500.0 / site.radius_m) * FSW_DEG_PER_RAD;
    double down;
    double cross;
    tgt_miss(&site, &g, vec3_cross(g.r_mci_m, g.v_mci_mps), 200.0, &down, &cross);
    assert_near(down, 800.0, 1.0);   /* 1000 m ahead, less the fast adjustment's 200 m */
    assert_near(cross, 500.0, 1.0);  /* r x v = x x z = -y: the site at -y is +500 */
}

/** The rotating Moon (exaggerated x10 so the frames differ clearly): the predictor flies a point
 *  mass in MCI from the INERTIAL state, the law and the speed gate see the velocity relative to the
 *  ground. An equatorial prograde pass: the ground moves w r along the track. The same truth
 *  flown with w = 0 but from its ground-relative velocity sees the same law inputs at the start,
 *  so it reaches the gate at nearly the same time and place over the ground (to the Coriolis drift);
 *  the law fed the inertial velocity sees its table speed shifted by w r = 46 m/s. */
static void test_prediction_on_a_rotating_moon(void **s)
{
    (void)s;
    fixture_t f = fixture();
    const double w = 10.0 * 2.6617e-6;
    const vec3_t v_ground = vec3_make(0.0, f.s0.v_mci_mps.z, 0.0);
    braking_state_t bs;
    braking_reset(&bs);
    tgt_gate_t g_rot;
    tgt_gate_t g_ref;
    f.m.rotation_radps = w;
    f.s0.v_mci_mps = vec3_add(v_ground, vec3_make(0.0, w * f.s0.r_mci_m.x, 0.0)); /* v = v_g + w x r */
    assert_true(tgt_predict_gate(&f.m, &f.c.braking, &bs, &f.s0, 0.0, &g_rot) && g_rot.reached);
    f.m.rotation_radps = 0.0;
    f.s0.v_mci_mps = v_ground;
    assert_true(tgt_predict_gate(&f.m, &f.c.braking, &bs, &f.s0, 0.0, &g_ref) && g_ref.reached);
    const vec3_t wxr = vec3_make(-w * g_rot.r_mci_m.y, w * g_rot.r_mci_m.x, 0.0);
    assert_near(vec3_norm(vec3_sub(g_rot.v_ground_mci_mps, vec3_sub(g_rot.v_mci_mps, wxr))), 0.0, 1e-9);
    assert_near(vec3_norm(g_rot.v_ground_mci_mps), vec3_norm(g_ref.v_ground_mci_mps), 1.0);
    assert_near(g_rot.t_s, g_ref.t_s, 2.0);
    assert_near(g_rot.mass_kg, g_ref.mass_kg, 3.0); /* one 1 s step of 2.55 kg */
    /* the gate over the ground: Moon-fixed (turned back by w t), the same to the Coriolis drift */
    const double th = -w * g_rot.t_s;
    const vec3_t r_fixed = vec3_make((cos(th) * g_rot.r_mci_m.x) - (sin(th) * g_rot.r_mci_m.y),
                                     (sin(th) * g_rot.r_mci_m.x) + (cos(th) * g_rot.r_mci_m.y), g_rot.r_mci_m.z);
    const double down_rot_m = vec3_angle(r_fixed, f.s0.r_mci_m) * f.site.radius_m;
    const double down_ref_m = vec3_angle(g_ref.r_mci_m, f.s0.r_mci_m) * f.site.radius_m;
    /* measured: 482 m of Coriolis and centrifugal drift at 10 w; the law fed the inertial velocity:
     * 723 m; the inertial start taken as ground-relative: several km */
    assert_near(down_rot_m, down_ref_m, 600.0);
}

/** The fast adjustment's travel is over the ground: a gate with no travel straight above the
 *  rotating target at the gate time misses by nothing, whatever the fast adjustment lasts. */
static void test_miss_on_a_rotating_moon(void **s)
{
    (void)s;
    const fixture_t f = fixture();
    tgt_site_t site = {30.0, -40.0, f.site.radius_m, 2.6617e-6};
    const double t_gate_s = 416.0;
    const vec3_t below = tgt_site_mci(&site, t_gate_s);
    vec3_t up;
    assert_true(vec3_unit(below, 1.0, &up));
    const vec3_t v = vec3_scale(vec3_cross(vec3_make(0.0, 0.0, 1.0), up), 50.0); /* east */
    const tgt_gate_t g = {true, t_gate_s, vec3_scale(up, site.radius_m + 3000.0), v, v, 3000.0, 1300.0};
    double down;
    double cross;
    tgt_miss(&site, &g, vec3_cross(g.r_mci_m, v), 0.0, &down, &cross);
    assert_near(down, 0.0, 1e-3);
    assert_near(cross, 0.0, 1e-3);
}

/** Calls tgt_update at 50 Hz from the same start (as if the vehicle stood still) until a solve
 *  is applied; returns the number of calls (0: none within max_calls). */
static uint32_t update_until_valid(fixture_t *f, const braking_state_t *bs, tgt_state_t *st, uint32_t max_calls)
{
    const double t0 = f->s0.t_s;
    uint32_t calls = 0u;
    for (uint32_t i = 0u; (i < max_calls) && (calls == 0u); i++) {
        f->s0.t_s = t0 + (0.02 * (double)i);
        assert_true(tgt_update(&f->m, &f->site, &f->c.braking, bs, &f->fl, &f->s0, st));
        calls = (st->valid && (st->t_solve_s == t0)) ? (i + 1u) : 0u;
    }
    f->s0.t_s = t0;
    return calls;
}

static void test_corrector_signs_and_period(void **s)
{
    (void)s;
    fixture_t f = fixture();
    braking_state_t bs;
    braking_reset(&bs);
    tgt_state_t st;
    tgt_reset(&st);
    f.site.lat_deg = 12.672 + 0.05;  /* 1.5 km beyond the nominal */
    f.site.lon_deg = 0.03;           /* ~0.9 km east: +y, opposite r x v */
    assert_true(update_until_valid(&f, &bs, &st, 100u) > 0u);
    assert_true(st.valid);
    assert_true(st.miss_down_m > 1000.0);
    assert_true(st.miss_cross_m < -500.0);
    assert_true(st.lat_acc_mci_mps2.y > 0.0);   /* toward the site */
    assert_true(fabs(st.hump_m) > 1.0);
    const tgt_state_t before = st;
    f.s0.t_s = 1.9;                              /* inside the period: no re-solve starts */
    assert_true(tgt_update(&f.m, &f.site, &f.c.braking, &bs, &f.fl, &f.s0, &st));
    assert_int_equal(st.job.stage, 0u);
    assert_near(st.t_solve_s, before.t_solve_s, 0.0);
    assert_near(st.hump_m, before.hump_m, 0.0);
    f.s0.t_s = 2.0;                              /* due: the next one starts from this state */
    assert_true(tgt_update(&f.m, &f.site, &f.c.braking, &bs, &f.fl, &f.s0, &st));
    assert_int_equal(st.job.stage, 1u);
    assert_near(st.job.s0.t_s, 2.0, 0.0);
    assert_near(st.t_solve_s, before.t_solve_s, 0.0); /* the old solution flies meanwhile */
}

/** The prediction spread over calls of any size equals the one-shot one exactly. */
static void test_spread_prediction_equals_one_shot(void **s)
{
    (void)s;
    const fixture_t f = fixture();
    braking_state_t bs;
    braking_reset(&bs);
    tgt_gate_t one;
    assert_true(tgt_predict_gate(&f.m, &f.c.braking, &bs, &f.s0, 300.0, &one) && one.reached);
    const uint32_t chunks[] = {1u, 7u, TGT_PRED_STEPS_PER_CALL, 1000u};
    for (uint32_t c = 0u; c < 4u; c++) {
        tgt_pred_t p;
        tgt_gate_t g;
        tgt_pred_begin(&p, &bs, &f.s0, 300.0, 0.0);
        uint32_t calls = 0u;
        while (!tgt_pred_advance(&p, &f.m, &f.c.braking, chunks[c])) {
            assert_false(tgt_pred_result(&p, &f.m, &g)); /* not done: no result */
            calls++;
            assert_true(calls <= TGT_PRED_STEPS_MAX);
        }
        assert_true(tgt_pred_result(&p, &f.m, &g));
        assert_true(g.reached);
        assert_true(g.t_s == one.t_s);
        assert_true(g.mass_kg == one.mass_kg);
        assert_true(g.alt_m == one.alt_m);
        assert_true(vec3_norm(vec3_sub(g.r_mci_m, one.r_mci_m)) == 0.0);
        assert_true(vec3_norm(vec3_sub(g.v_mci_mps, one.v_mci_mps)) == 0.0);
        assert_true(vec3_norm(vec3_sub(g.v_ground_mci_mps, one.v_ground_mci_mps)) == 0.0);
        assert_false(tgt_pred_advance(&p, &f.m, &f.c.braking, 0u) != true); /* done stays done */
        assert_int_equal(p.steps, (uint32_t)(one.t_s - f.s0.t_s) + 1u);   /* the gate test counts */
    }
}

/** The solve spread over fsw steps from its captured start equals the one-shot solve exactly, even
 *  when the state given later differs (the start is captured), and is applied within the period
 *  (the longest: the first solve, the whole burn predicted twice). */
static void test_spread_solve_equals_one_shot_within_the_period(void **s)
{
    (void)s;
    fixture_t f = fixture();
    f.site.lat_deg = 12.672 + 0.05;
    f.site.lon_deg = 0.03;
    braking_state_t bs;
    braking_reset(&bs);
    tgt_state_t one;
    tgt_reset(&one);
    assert_true(tgt_step(&f.m, &f.site, &f.c.braking, &bs, &f.fl, &f.s0, 2u * TGT_PRED_STEPS_MAX, &one));
    assert_true(one.valid);
    tgt_state_t st;
    tgt_reset(&st);
    const uint32_t period_calls = (uint32_t)(TGT_PERIOD_S / f.c.dt_s);
    uint32_t calls = 0u;
    tgt_start_t later = f.s0;
    for (uint32_t i = 0u; (i < period_calls) && !st.valid; i++) {
        later.t_s = f.s0.t_s + (f.c.dt_s * (double)i);
        later.r_mci_m.x = f.s0.r_mci_m.x + (10.0 * (double)i); /* moved: ignored by the running job */
        assert_true(tgt_update(&f.m, &f.site, &f.c.braking, &bs, &f.fl, (i == 0u) ? &f.s0 : &later, &st));
        calls = i + 1u;
    }
    assert_true(st.valid);
    /* both predictions of ~417 iterations, 20 per call: 42 calls = 0.84 s after the state */
    assert_true(calls < (period_calls / 2u));
    assert_int_equal(calls, (2u * 417u + TGT_PRED_STEPS_PER_CALL - 1u) / TGT_PRED_STEPS_PER_CALL);
    assert_near(st.latency_s, f.c.dt_s * (double)(calls - 1u), 1e-9);
    assert_true(st.hump_m == one.hump_m);
    assert_true(st.miss_down_m == one.miss_down_m);
    assert_true(st.miss_cross_m == one.miss_cross_m);
    assert_true(st.tgo_s == one.tgo_s);
    assert_true(st.t_solve_s == one.t_solve_s);
    assert_true(vec3_norm(vec3_sub(st.lat_acc_mci_mps2, one.lat_acc_mci_mps2)) == 0.0);
    /* the worst case, two predictions of TGT_PRED_STEPS_MAX, within the period as well */
    assert_true(((2u * TGT_PRED_STEPS_MAX) / TGT_PRED_STEPS_PER_CALL) < period_calls);
}

/** The solution fields of two states are the same (the job aside). */
static void assert_same_solution(const tgt_state_t *a, const tgt_state_t *b)
{
    assert_true(a->valid == b->valid);
    assert_true(a->frozen == b->frozen);
    assert_true(a->down_frozen == b->down_frozen);
    assert_true(a->t_solve_s == b->t_solve_s);
    assert_true(a->hump_m == b->hump_m);
    assert_true(vec3_norm(vec3_sub(a->lat_acc_mci_mps2, b->lat_acc_mci_mps2)) == 0.0);
    assert_true(a->tgo_s == b->tgo_s);
    assert_true(a->miss_down_m == b->miss_down_m);
    assert_true(a->miss_cross_m == b->miss_cross_m);
    assert_true(a->latency_s == b->latency_s);
}

/** A prediction that fails in the middle of a job (the mass used up after 30 predictor steps, in
 *  the job's second call) drops the job and leaves the solution untouched; the next due step
 *  starts a new one. */
static void test_failing_prediction_leaves_the_state(void **s)
{
    (void)s;
    fixture_t f = fixture();
    braking_state_t bs;
    braking_reset(&bs);
    tgt_state_t st;
    tgt_reset(&st);
    assert_true(update_until_valid(&f, &bs, &st, 100u) > 0u);
    const tgt_state_t before = st;
    f.m.exhaust_vel_mps = f.c.braking.thrust_N / 80.0; /* 80 kg/s: the 2400 kg gone in 30 s */
    f.s0.t_s = 2.0;
    assert_true(tgt_update(&f.m, &f.site, &f.c.braking, &bs, &f.fl, &f.s0, &st)); /* 20 steps: running */
    assert_int_equal(st.job.stage, 1u);
    f.s0.t_s = 2.02;
    assert_false(tgt_update(&f.m, &f.site, &f.c.braking, &bs, &f.fl, &f.s0, &st)); /* step 30 fails */
    assert_int_equal(st.job.stage, 0u);
    assert_same_solution(&st, &before);
    f.m.exhaust_vel_mps = f.c.exhaust_vel_mps;
    f.s0.t_s = 2.04; /* still due: a new job from this state, applied 42 steps later */
    assert_int_equal(update_until_valid(&f, &bs, &st, 100u), 42u);
    assert_near(st.t_solve_s, 2.04, 1e-12);
}

/** Ignition solves at 50 Hz from the same start (the engine off: the start does not move the
 *  solution, only the coast shrinks) until n solves are made; returns the calls. */
static uint32_t ignition_solves(fixture_t *f, tgt_state_t *st, uint32_t n)
{
    uint32_t calls = 0u;
    for (uint32_t i = 0u; (i < 1000u) && (st->ign_solves < n); i++) {
        assert_true(tgt_ignition_step(&f->m, &f->site, &f->c.braking, &f->fl, &f->s0, 20.0, 40.0,
                                      TGT_PRED_STEPS_PER_CALL, st));
        calls++;
    }
    return calls;
}

/** The ignition solve: a target 0.05 deg (1.5 km) further down the track is reached by lighting
 *  the engine later by that distance over the ground-track speed; the solves converge; the engine
 *  is lit at their time (or at the window's end without them). */
static void test_ignition_time_moves_the_descent(void **s)
{
    (void)s;
    fixture_t f = fixture();
    tgt_state_t nom;
    tgt_reset(&nom);
    assert_false(tgt_ignite(&nom, 39.0, 0.01, 40.0));  /* no solve: not before the window's end */
    assert_true(tgt_ignite(&nom, 40.0, 0.01, 40.0));
    f.site.lat_deg = 12.672 + ((20.0 * 1690.0 / f.site.radius_m) * FSW_DEG_PER_RAD); /* ~20 s of coast */
    const uint32_t calls = ignition_solves(&f, &nom, 4u);
    assert_true(calls <= (4u * ((20u + 417u + TGT_PRED_STEPS_PER_CALL - 1u) / TGT_PRED_STEPS_PER_CALL)));
    assert_true(fabs(nom.ign_step_s) < 0.05);               /* converged */
    assert_near(nom.ign_t_s, 20.0, 2.0);
    tgt_state_t far;
    tgt_reset(&far);
    const double track_mps = f.s0.v_mci_mps.z * (f.site.radius_m / f.s0.r_mci_m.x);
    f.site.lat_deg += 0.05;
    (void)ignition_solves(&f, &far, 4u);
    const double later_s = (0.05 / FSW_DEG_PER_RAD) * f.site.radius_m / track_mps;
    assert_near(far.ign_t_s - nom.ign_t_s, later_s, 0.1 * later_s);
    assert_false(tgt_ignite(&far, far.ign_t_s - 0.02, 0.01, 40.0));
    assert_true(tgt_ignite(&far, far.ign_t_s - 0.005, 0.01, 40.0));
    /* the coast flown in the predictor: the gate is reached the coast later */
    braking_state_t bs;
    braking_reset(&bs);
    tgt_pred_t p;
    tgt_gate_t g0;
    tgt_gate_t g;
    assert_true(tgt_predict_gate(&f.m, &f.c.braking, &bs, &f.s0, 0.0, &g0));
    tgt_pred_begin(&p, &bs, &f.s0, 0.0, 2.5);
    (void)tgt_pred_advance(&p, &f.m, &f.c.braking, TGT_PRED_STEPS_MAX);
    assert_true(tgt_pred_result(&p, &f.m, &g) && g.reached);
    assert_near(g.t_s - g0.t_s, 2.5, 1.01);
    /* ignition: the braking solve starts afresh, the ignition record stays */
    far.valid = true;
    far.hump_m = 300.0;
    tgt_begin_braking(&far);
    assert_false(far.valid);
    assert_near(far.hump_m, 0.0, 0.0);
    assert_true(far.ign_valid);
}

static void test_bad_state_refused(void **s)
{
    (void)s;
    fixture_t f = fixture();
    braking_state_t bs;
    braking_reset(&bs);
    tgt_state_t st;
    tgt_reset(&st);
    f.s0.v_mci_mps.x = NAN;
    assert_false(tgt_update(&f.m, &f.site, &f.c.braking, &bs, &f.fl, &f.s0, &st));
    assert_false(st.valid);
}

static void test_fast_adjustment_travel(void **s)
{
    (void)s;
    const fixture_t f = fixture();
    double travel;
    double dur;
    fastadj_travel(&f.fl, 1.63, 3000.0, 30.6, -48.1, 1339.0, &travel, &dur);
    assert_true((travel > 100.0) && (travel < 400.0)); /* 30.6 m/s nulled in ~13 s */
    assert_near(dur, 13.0, 3.0);
    double t2;
    double d2;
    fastadj_travel(&f.fl, 1.63, 3000.0, 40.0, -48.1, 1339.0, &t2, &d2);
    assert_true(t2 > travel);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_site_rotates_with_the_moon),
        cmocka_unit_test(test_prediction_reaches_the_gate),
        cmocka_unit_test(test_miss_geometry),
        cmocka_unit_test(test_prediction_on_a_rotating_moon),
        cmocka_unit_test(test_miss_on_a_rotating_moon),
        cmocka_unit_test(test_corrector_signs_and_period),
        cmocka_unit_test(test_spread_prediction_equals_one_shot),
        cmocka_unit_test(test_spread_solve_equals_one_shot_within_the_period),
        cmocka_unit_test(test_failing_prediction_leaves_the_state),
        cmocka_unit_test(test_ignition_time_moves_the_descent),
        cmocka_unit_test(test_bad_state_refused),
        cmocka_unit_test(test_fast_adjustment_travel),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
