/** Unit tests of fsw/thrust: clamping and the acceleration-to-thrust conversion. */
#include "test_util.h"

#include "fsw/thrust.h"

static const thrust_limits_t LIM = {1500.0, 7500.0};
static const vec3_t G = {0.0, 0.0, -1.62};

static void test_clamp(void **s)
{
    (void)s;
    bool sat = false;
    assert_near(thrust_clamp(&LIM, 1000.0, &sat), 1500.0, 0.0);
    assert_true(sat);
    assert_near(thrust_clamp(&LIM, -5.0, &sat), 1500.0, 0.0);
    assert_true(sat);
    assert_near(thrust_clamp(&LIM, 9000.0, &sat), 7500.0, 0.0);
    assert_true(sat);
    assert_near(thrust_clamp(&LIM, 4321.0, &sat), 4321.0, 0.0);
    assert_false(sat);
    assert_near(thrust_clamp(&LIM, 1500.0, &sat), 1500.0, 0.0);
    assert_false(sat);
    assert_near(thrust_clamp(&LIM, 7500.0, &sat), 7500.0, 0.0);
    assert_false(sat);
}

static void test_clamp_nonfinite(void **s)
{
    (void)s;
    const double bad[] = {NAN, INFINITY, -INFINITY};
    for (size_t i = 0; i < 3; i++) {
        bool sat = false;
        assert_near(thrust_clamp(&LIM, bad[i], &sat), 1500.0, 0.0);
        assert_true(sat);
    }
}

static void test_hover(void **s)
{
    (void)s;
    thrust_cmd_t c;
    assert_true(thrust_from_accel(&LIM, vec3_make(0, 0, 0), G, 1300.0, vec3_make(1, 0, 0), &c));
    assert_near(c.thrust_N, 1300.0 * 1.62, 1e-9);
    assert_vec_near(c.dir_mci, vec3_make(0, 0, 1), 1e-15);
    assert_false(c.saturated);
}

static void test_direction_and_magnitude(void **s)
{
    (void)s;
    /* a_cmd - g = (3, 0, 4) -> |.| = 5, thrust 1000 * 5 = 5000 N along (0.6, 0, 0.8) */
    thrust_cmd_t c;
    assert_true(thrust_from_accel(&LIM, vec3_make(3.0, 0.0, 4.0 - 1.62), G, 1000.0, vec3_make(0, 0, 1), &c));
    assert_near(c.thrust_N, 5000.0, 1e-9);
    assert_vec_near(c.dir_mci, vec3_make(0.6, 0.0, 0.8), 1e-14);
    assert_near(tu_norm(c.dir_mci), 1.0, 1e-15);
    /* saturated above max, direction kept */
    assert_true(thrust_from_accel(&LIM, vec3_make(30.0, 0.0, 40.0 - 1.62), G, 1000.0, vec3_make(0, 0, 1), &c));
    assert_near(c.thrust_N, 7500.0, 0.0);
    assert_true(c.saturated);
    assert_vec_near(c.dir_mci, vec3_make(0.6, 0.0, 0.8), 1e-14);
}

static void test_zero_demand_keeps_fallback(void **s)
{
    (void)s;
    /* a_cmd = g: no thrust wanted; the engine stays at its minimum along the fallback */
    thrust_cmd_t c;
    const vec3_t fb = {0.0, 1.0, 0.0};
    assert_true(thrust_from_accel(&LIM, G, G, 1300.0, fb, &c));
    assert_vec_near(c.dir_mci, fb, 0.0);
    assert_near(c.thrust_N, 1500.0, 0.0);
    assert_true(c.saturated);
}

static void test_bad_inputs(void **s)
{
    (void)s;
    const vec3_t fb = {0.0, 0.0, 1.0};
    const double masses[] = {0.0, -10.0, NAN, INFINITY};
    for (size_t i = 0; i < 4; i++) {
        thrust_cmd_t c;
        assert_false(thrust_from_accel(&LIM, vec3_make(0, 0, 0), G, masses[i], fb, &c));
        assert_true(tu_vec_finite(c.dir_mci));
        assert_vec_near(c.dir_mci, fb, 0.0);
        assert_near(c.thrust_N, 1500.0, 0.0);
    }
    thrust_cmd_t c;
    assert_false(thrust_from_accel(&LIM, vec3_make(NAN, 0, 0), G, 1300.0, fb, &c));
    assert_vec_near(c.dir_mci, fb, 0.0);
    assert_near(c.thrust_N, 1500.0, 0.0);
    assert_false(thrust_from_accel(&LIM, vec3_make(0, 0, 0), vec3_make(0, INFINITY, 0), 1300.0, fb, &c));
    assert_near(c.thrust_N, 1500.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clamp),
        cmocka_unit_test(test_clamp_nonfinite),
        cmocka_unit_test(test_hover),
        cmocka_unit_test(test_direction_and_magnitude),
        cmocka_unit_test(test_zero_demand_keeps_fallback),
        cmocka_unit_test(test_bad_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
