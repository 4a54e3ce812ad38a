/**
 * Unit tests of fsw/nav_filter: the source of the height above the terrain (nav_filter.h). A craft
 * hovers 100 m above flat ground at the datum, short beam (-z_B) straight down, every sensor exact.
 * The beam flies while the filter trusts it; a +50 m lie is refused by the filter's gate, then the
 * channel is excluded, and the laws get the filter's height (datum altitude + learnt offset), not
 * the lie; once the range is honest again and re-admitted, the beam flies again. A lie from the
 * first sample (no offset learnt) gives no height (the laws fly the datum altitude).
 */
#include "test_util.h"

#include "fsw/nav_filter.h"

#define DT 0.02
#define R_D TEST_MOON_RADIUS_M
#define H0 100.0

typedef struct {
    nav_filter_config_t cfg;
    nav_filter_state_t st;
    fsw_raw_sensors_t raw;
    fsw_uplink_t up;
    nav_solution_t sol;
    double t;
    bool no_vel; /* the velocimeter silent (a rig flying across the ground with hover thrust) */
} rig_t;

static void rig_init(rig_t *r)
{
    (void)memset(r, 0, sizeof *r);
    nav_filter_config_default(&r->cfg);
    r->cfg.eskf.omega_moon_radps = 0.0;
    assert_true(nav_filter_config_validate(&r->cfg));
    nav_filter_reset(&r->st);
    r->t = 10.0;
    r->up.valid = true;
    r->up.t_s = r->t;
    r->up.r0_mci_m = vec3_make(R_D + H0, 0.0, 0.0);
    r->up.v0_mci_mps = vec3_make(0.0, 0.0, 0.0);
    for (uint32_t i = 0u; i < 6u; i++) {
        r->up.p0_diag[i] = (i < 3u) ? 1.0 : 1e-4;
    }
    /* +90 deg about y: z_B -> +x_MCI (up), so -z_B (the short beam) points down */
    const double h = 0.70710678118654752;
    r->raw.star_q_mci_b = quat_make(h, 0.0, h, 0.0);
}

/** One step; the short beam reads the true 100 m plus lie_m. */
static void rig_step(rig_t *r, double lie_m, bool first)
{
    const double g = TEST_MOON_GM / ((R_D + H0) * (R_D + H0));
    r->raw.imu_t_s = r->t;
    r->raw.imu_dv_b_mps = first ? vec3_make(0.0, 0.0, 0.0) : vec3_make(0.0, 0.0, g * DT); /* hover thrust */
    r->raw.imu_dtheta_b_rad = vec3_make(0.0, 0.0, 0.0);
    r->raw.imu_valid = true;
    r->raw.star_t_s = r->t;
    r->raw.star_valid = true;
    r->raw.range_t_s = r->t;
    r->raw.range_m[0] = 0.0;
    r->raw.range_valid[0] = false;
    r->raw.range_m[1] = H0 + lie_m;
    r->raw.range_valid[1] = true;
    r->raw.vel_t_s = r->t;
    for (uint32_t i = 0u; i < FSW_VEL_BEAMS; i++) {
        r->raw.vel_mps[i] = 0.0;
        r->raw.vel_valid[i] = !r->no_vel;
    }
    const nav_filter_moon_t moon = {TEST_MOON_GM, r->cfg.eskf.omega_moon_radps, R_D};
    nav_filter_step(&r->cfg, &moon, &r->st, &r->raw, &r->up, r->t, &r->sol);
    r->t += DT;
}

static void test_agl_source_switches_when_range_refused(void **s)
{
    (void)s;
    rig_t r;
    rig_init(&r);
    rig_step(&r, 0.0, true);
    for (int k = 0; k < 100; k++) {
        rig_step(&r, 0.0, false);
        assert_true(r.sol.valid && r.sol.agl_valid);
        assert_int_equal(r.sol.agl_source, NAV_AGL_BEAM);
        assert_near(r.sol.agl_m, H0, 1e-9);
    }
    assert_true(nav_filter_range_trusted(&r.st.kf));
    assert_true(r.st.terrain_off_valid);
    assert_near(r.st.terrain_off_m, 0.0, 0.05);
    /* the lie: gated at once, excluded after exclude_after refusals; never flown */
    for (int k = 0; k < 200; k++) {
        rig_step(&r, 50.0, false);
        assert_true(r.sol.agl_valid);
        assert_false(nav_filter_range_trusted(&r.st.kf));
        assert_int_equal(r.sol.agl_source, NAV_AGL_FILTER);
        const double datum_alt = vec3_norm(r.sol.r_mci_m) - R_D;
        assert_near(r.sol.agl_m, datum_alt + r.st.terrain_off_m, 1e-9);
        assert_near(r.sol.agl_m, H0, 0.5);
    }
    assert_true(r.st.kf.ch[ESKF_CH_RANGE].excluded);
    /* honest again: re-admitted after readmit_after agreements, then the beam flies */
    int beam_again = -1;
    for (int k = 0; k < 100; k++) {
        rig_step(&r, 0.0, false);
        if ((beam_again < 0) && (r.sol.agl_source == NAV_AGL_BEAM)) {
            beam_again = k;
        }
    }
    assert_false(r.st.kf.ch[ESKF_CH_RANGE].excluded);
    assert_true(beam_again >= 0);
    assert_int_equal(r.sol.agl_source, NAV_AGL_BEAM);
    assert_near(r.sol.agl_m, H0, 1e-9);
}

static void test_small_refused_jump_still_flies_the_beam(void **s)
{
    (void)s;
    rig_t r;
    rig_init(&r);
    rig_step(&r, 0.0, true);
    for (int k = 0; k < 100; k++) {
        rig_step(&r, 0.0, false);
    }
    /* 10 m more range (relief the datum does not know): refused by the filter, but within
     * agl_jump_max_m of the learnt terrain: the beam still gives the height */
    for (int k = 0; k < 50; k++) {
        rig_step(&r, 10.0, false);
        assert_false(nav_filter_range_trusted(&r.st.kf));
        assert_int_equal(r.sol.agl_source, NAV_AGL_BEAM);
        assert_near(r.sol.agl_m, H0 + 10.0, 1e-9);
    }
}

static void test_first_sample_learns_and_reset_forgets(void **s)
{
    (void)s;
    rig_t r;
    rig_init(&r);
    rig_step(&r, 0.0, true);
    /* the very first sample is flown (nothing learnt to compare it with) and starts the offset */
    assert_int_equal(r.sol.agl_source, NAV_AGL_BEAM);
    assert_true(r.st.terrain_off_valid);
    assert_near(r.st.terrain_off_m, 0.0, 1e-6);
    nav_filter_reset(&r.st);
    assert_false(r.st.terrain_off_valid);
    assert_int_equal(r.st.beam, FSW_RANGE_BEAMS);
}

static void test_config_terrain_fields_checked(void **s)
{
    (void)s;
    nav_filter_config_t c;
    nav_filter_config_default(&c);
    assert_true(nav_filter_config_validate(&c));
    c.agl_jump_max_m = 0.0;
    assert_false(nav_filter_config_validate(&c));
    nav_filter_config_default(&c);
    c.agl_jump_max_m = NAN;
    assert_false(nav_filter_config_validate(&c));
    nav_filter_config_default(&c);
    c.terrain_gain = 0.0;
    assert_false(nav_filter_config_validate(&c));
    c.terrain_gain = 1.5;
    assert_false(nav_filter_config_validate(&c));
}

/* Relief (docs/navigation.md "Relief"): over the same ground (no ground speed) nothing is learnt and
 * the relief seen before weighs the range down by relief_corr_max; flown across a +-3 m square-wave
 * relief the variance is learnt near 9 m^2; over flat ground it stays at zero. */
static void test_relief_learnt_over_the_track(void **s)
{
    (void)s;
    rig_t r;
    rig_init(&r);
    rig_step(&r, 0.0, true);
    r.st.relief_var_m2 = 4.0;
    for (int i = 0; i < 100; i++) {
        rig_step(&r, ((i / 5) % 2 == 0) ? 3.0 : -3.0, false);
        const eskf_channel_t *ch = &r.st.kf.ch[ESKF_CH_RANGE];
        if (((ch->status & ESKF_CS_FUSED) != 0u) && (ch->nis[0] > 1e-12)) {
            /* the gate counts the relief's variance, not its correlation factor */
            const double s_gate = (ch->innov[0] * ch->innov[0]) / ch->nis[0];
            assert_true((s_gate > 4.0) && (s_gate < 4.0 * r.cfg.relief_corr_max));
        }
    }
    assert_near(r.st.relief_var_m2, 4.0, 1e-12);
    /* the fusion is weighted by the factor: the datum altitude's variance stays far above a flat site's */
    rig_t flat;
    rig_init(&flat);
    rig_step(&flat, 0.0, true);
    for (int i = 0; i < 100; i++) {
        rig_step(&flat, 0.0, false);
    }
    assert_true(r.st.kf.p.a[0][0] > 10.0 * flat.st.kf.p.a[0][0]);
    for (int lie = 0; lie < 2; lie++) {
        rig_init(&r);
        r.no_vel = true;
        r.cfg.relief_learn_len_m = 100.0; /* 2 m a step at 100 m/s: 2 % a step */
        r.up.v0_mci_mps = vec3_make(0.0, 100.0, 0.0);
        rig_step(&r, 0.0, true);
        for (int i = 0; i < 300; i++) {
            rig_step(&r, (lie == 0) ? 0.0 : (((i / 10) % 2 == 0) ? 3.0 : -3.0), false);
        }
        if (lie == 0) {
            assert_true(r.st.relief_var_m2 < 0.01);
        } else {
            assert_true((r.st.relief_var_m2 > 4.0) && (r.st.relief_var_m2 < 12.0));
        }
    }
    nav_filter_config_t c;
    nav_filter_config_default(&c);
    c.relief_corr_max = 0.5;
    assert_false(nav_filter_config_validate(&c));
    nav_filter_config_default(&c);
    c.relief_learn_len_m = 0.0;
    assert_false(nav_filter_config_validate(&c));
}

/* cov_every: the nominal state every step, the covariance and the updates every cov_every steps (and
 * on a star sample); the Moon is the one given at the filter's start. */
static void test_fusion_every_cov_every_steps(void **s)
{
    (void)s;
    for (uint32_t every = 1u; every <= 2u; every++) {
        rig_t r;
        rig_init(&r);
        r.cfg.cov_every = every;
        rig_step(&r, 0.0, true);
        assert_true(r.st.initialised);
        assert_near(r.st.ecfg.omega_moon_radps, 0.0, 0.0);
        assert_near(r.st.ecfg.datum_radius_m, R_D, 0.0);
        rig_step(&r, 0.0, false);
        const uint32_t fused0 = r.st.kf.ch[ESKF_CH_RANGE].n_fused;
        for (int k = 0; k < 100; k++) {
            r.raw.star_valid = false;
            const double t_before = r.st.kf.nom.t_s;
            const double t = r.t;
            r.raw.imu_t_s = t;
            r.raw.range_t_s = t;
            r.raw.vel_t_s = t;
            const nav_filter_moon_t moon = {TEST_MOON_GM, 1e-3, R_D + 10.0}; /* not read after the start */
            nav_filter_step(&r.cfg, &moon, &r.st, &r.raw, &r.up, t, &r.sol);
            r.t += DT;
            assert_true(r.sol.valid);
            assert_true(r.st.kf.nom.t_s > t_before); /* the nominal state every step */
            assert_true(r.st.kf.acc.n < every);
        }
        assert_int_equal(r.st.kf.ch[ESKF_CH_RANGE].n_fused - fused0, 100u / every);
        assert_near(r.st.ecfg.omega_moon_radps, 0.0, 0.0);
        assert_near(r.st.ecfg.datum_radius_m, R_D, 0.0);
        assert_near(r.sol.agl_m, H0, 0.5);
    }
    nav_filter_config_t c;
    nav_filter_config_default(&c);
    c.cov_every = 0u;
    assert_false(nav_filter_config_validate(&c));
    c.cov_every = 6u;
    assert_false(nav_filter_config_validate(&c));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_agl_source_switches_when_range_refused),
        cmocka_unit_test(test_small_refused_jump_still_flies_the_beam),
        cmocka_unit_test(test_first_sample_learns_and_reset_forgets),
        cmocka_unit_test(test_config_terrain_fields_checked),
        cmocka_unit_test(test_fusion_every_cov_every_steps),
        cmocka_unit_test(test_relief_learnt_over_the_track),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
