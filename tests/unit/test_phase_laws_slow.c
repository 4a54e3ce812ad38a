/**
 * Slow descent's vertical approach to the 4 m cut-off (issue 13 s4): the quintic law with the
 * slow_law defaults of fsw_config_default(), configured as fsw/src/phase_laws.c configures a
 * descent plan (the vertical counts down to min(tgo_floor_s, tgo_min_s)), flown on a 1-D point
 * mass from fine avoidance's end (30 m, -5 m/s) with exact navigation. Below the vertical floor the
 * law is a receding cubic (damping 2/sqrt(6) whatever its horizon): at a 3 s floor the vehicle
 * crossed 4 m still descending and a dispersed landing met the 3.5 m safety floor at 0.24 m/s.
 */
#include "law_fixtures.h"

#include "fsw/fsw.h"
#include "fsw/phase_laws.h"

#define MASS_KG 1214.0 /* about the mass at slow descent (sil/scenarios/default.toml landing) */

/** The configuration slow descent flies (phase_laws.c): a descent to the fixed cut-off altitude. */
static throttle_config_t slow_cfg(const fsw_config_t *cfg)
{
    return fsw_throttle_cfg(cfg, &cfg->slow_law, THROTTLE_PLAN, true);
}

typedef struct {
    bool arrived;
    double z_end_m;   /* altitude at arrival or at the 3.5 m floor */
    double v_end_mps; /* vertical velocity there */
    double z_min_m;   /* lowest altitude before the end */
} approach_t;

static approach_t fly(const fsw_config_t *cfg)
{
    const throttle_config_t c = slow_cfg(cfg);
    throttle_state_t st;
    memset(&st, 0, sizeof st);
    approach_t r = {false, 30.0, -5.0, 30.0};
    double a_mps2 = 0.0;
    for (int k = 0; (k < 3000) && !r.arrived && (r.z_end_m > 3.5); k++) {
        const plan_bc_t bc = rest_bc(r.z_end_m, r.v_end_mps, a_mps2, cfg->cutoff_alt_m, 0.0, 0.0);
        throttle_output_t out;
        assert_true(throttle_step(&c, &st, &bc, MASS_KG, G, &out));
        r.arrived = out.arrived;
        if (!r.arrived) {
            const double thrust_N = fmin(fmax(MASS_KG * (out.acc_cmd_mps2.z - G.z), cfg->thrust_min_N), cfg->thrust_max_N);
            a_mps2 = (thrust_N / MASS_KG) + G.z;
            r.z_end_m += (r.v_end_mps * c.dt_s) + (0.5 * a_mps2 * c.dt_s * c.dt_s);
            r.v_end_mps += a_mps2 * c.dt_s;
            r.z_min_m = fmin(r.z_min_m, r.z_end_m);
        }
    }
    return r;
}

/** The defaults: arrival at 4 m from above, at rest within the gate, no dip below the target. */
static void test_slow_descent_arrives_from_above(void **s)
{
    (void)s;
    fsw_config_t cfg;
    fsw_config_default(&cfg);
    const approach_t r = fly(&cfg);
    assert_true(r.arrived);
    assert_true(fabs(r.v_end_mps) <= cfg.slow_law.arrive_vel_mps);
    assert_true(r.z_end_m >= cfg.cutoff_alt_m - 0.05);
    assert_true(r.z_min_m >= cfg.cutoff_alt_m - 0.05);
}

/** The old 3 s vertical floor: the receding cubic overshoots the target (why the default is 1 s). */
static void test_slow_descent_three_second_floor_overshoots(void **s)
{
    (void)s;
    fsw_config_t cfg;
    fsw_config_default(&cfg);
    cfg.slow_law.tgo_min_s = 3.0;
    const approach_t r = fly(&cfg);
    assert_true(r.z_min_m < cfg.cutoff_alt_m - 0.1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_slow_descent_arrives_from_above),
        cmocka_unit_test(test_slow_descent_three_second_floor_overshoots),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
