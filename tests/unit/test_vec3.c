/** Unit tests of fsw/vec3 (hand values and closed forms). */
#include "test_util.h"

#include "fsw/vec3.h"

static const vec3_t A = {1.0, -2.0, 3.0};
static const vec3_t B = {4.0, 5.0, -6.0};

static void test_add_sub_scale(void **s)
{
    (void)s;
    assert_vec_near(vec3_add(A, B), vec3_make(5.0, 3.0, -3.0), 0.0);
    assert_vec_near(vec3_sub(A, B), vec3_make(-3.0, -7.0, 9.0), 0.0);
    assert_vec_near(vec3_scale(A, -2.0), vec3_make(-2.0, 4.0, -6.0), 0.0);
}

static void test_dot_cross_norm(void **s)
{
    (void)s;
    assert_near(vec3_dot(A, B), 4.0 - 10.0 - 18.0, 0.0);
    /* (-2*-6 - 3*5, 3*4 - 1*-6, 1*5 - -2*4) = (-3, 18, 13) */
    assert_vec_near(vec3_cross(A, B), vec3_make(-3.0, 18.0, 13.0), 0.0);
    assert_vec_near(vec3_cross(vec3_make(1, 0, 0), vec3_make(0, 1, 0)), vec3_make(0, 0, 1), 0.0);
    assert_near(vec3_norm(vec3_make(3.0, 4.0, 12.0)), 13.0, 1e-15);
    assert_near(vec3_norm(vec3_make(0.0, 0.0, 0.0)), 0.0, 0.0);
}

static void test_is_finite(void **s)
{
    (void)s;
    assert_true(vec3_is_finite(A));
    assert_false(vec3_is_finite(vec3_make(NAN, 0, 0)));
    assert_false(vec3_is_finite(vec3_make(0, INFINITY, 0)));
    assert_false(vec3_is_finite(vec3_make(0, 0, -INFINITY)));
}

static void test_unit_ok(void **s)
{
    (void)s;
    vec3_t u;
    assert_true(vec3_unit(vec3_make(3.0, 4.0, 12.0), 1e-9, &u));
    assert_vec_near(u, vec3_make(3.0 / 13.0, 4.0 / 13.0, 12.0 / 13.0), 1e-15);
}

static void test_unit_rejects_and_leaves_out(void **s)
{
    (void)s;
    const vec3_t sentinel = {7.0, 8.0, 9.0};
    const vec3_t bad[] = {{0.0, 0.0, 0.0}, {1e-12, 0.0, 0.0}, {NAN, 1.0, 0.0}, {1.0, INFINITY, 0.0},
                          {0.0, 0.0, -INFINITY}, {1e200, 1e200, 1e200} /* |a| overflows */};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        vec3_t out = sentinel;
        assert_false(vec3_unit(bad[i], 1e-9, &out));
        assert_vec_near(out, sentinel, 0.0);
    }
}

static void test_reject(void **s)
{
    (void)s;
    assert_vec_near(vec3_reject(vec3_make(3.0, 4.0, 5.0), vec3_make(0, 0, 1)), vec3_make(3.0, 4.0, 0.0), 0.0);
}

static void test_angle_precise_near_0_and_pi(void **s)
{
    (void)s;
    const double e = 1e-9;
    const vec3_t x = {1.0, 0.0, 0.0};
    assert_near(vec3_angle(x, vec3_make(cos(e), sin(e), 0.0)), e, 1e-18);
    assert_near(vec3_angle(x, vec3_make(-cos(e), sin(e), 0.0)), TEST_PI - e, 1e-15);
    assert_near(vec3_angle(x, vec3_make(0.0, 2.0, 0.0)), TEST_PI / 2.0, 1e-15);
    assert_near(vec3_angle(x, vec3_make(5.0, 0.0, 0.0)), 0.0, 0.0);
    assert_near(vec3_angle(vec3_make(1, 1, 0), vec3_make(0, 1, 0)), TEST_PI / 4.0, 1e-15);
}

static void check_frame(double lat, double lon)
{
    enu_frame_t f;
    const vec3_t up = tu_up_at(lat, lon);
    assert_true(vec3_enu_frame(up, &f));
    assert_near(tu_norm(f.east), 1.0, 1e-14);
    assert_near(tu_norm(f.north), 1.0, 1e-14);
    assert_near(tu_norm(f.up), 1.0, 1e-14);
    assert_near(tu_dot(f.east, f.north), 0.0, 1e-14);
    assert_near(tu_dot(f.east, f.up), 0.0, 1e-14);
    assert_near(tu_dot(f.north, f.up), 0.0, 1e-14);
    /* right-handed: east x north = up */
    const vec3_t en = {(f.east.y * f.north.z) - (f.east.z * f.north.y), (f.east.z * f.north.x) - (f.east.x * f.north.z),
                       (f.east.x * f.north.y) - (f.east.y * f.north.x)};
    assert_vec_near(en, up, 1e-14);
    assert_near(f.east.z, 0.0, 0.0);
    /* hand closed forms of east and north */
    assert_vec_near(f.east, tu_east_at(lon), 1e-14);
    assert_vec_near(f.north, tu_north_at(lat, lon), 1e-14);
}

static void test_enu_frame_orthonormal(void **s)
{
    (void)s;
    check_frame(0.0, 0.0);
    check_frame(33.12, -19.51);
    check_frame(-45.0, 120.0);
    check_frame(89.0, 200.0);
}

static void test_enu_frame_fails_at_pole(void **s)
{
    (void)s;
    enu_frame_t f;
    memset(&f, 0, sizeof f);
    assert_false(vec3_enu_frame(vec3_make(0.0, 0.0, 1.0), &f));
    assert_false(vec3_enu_frame(vec3_make(0.0, 0.0, -1.0), &f));
    assert_near(f.up.z, 0.0, 0.0); /* untouched */
}

static void test_enu_round_trip(void **s)
{
    (void)s;
    enu_frame_t f;
    assert_true(vec3_enu_frame(tu_up_at(33.12, -19.51), &f));
    const vec3_t a = {123.0, -4567.0, 89.5};
    const vec3_t e = vec3_to_enu(&f, a);
    assert_vec_near(vec3_from_enu(&f, e), a, 1e-9);
    /* the up vector itself has ENU components (0, 0, 1) */
    assert_vec_near(vec3_to_enu(&f, tu_up_at(33.12, -19.51)), vec3_make(0, 0, 1), 1e-15);
    /* east 10 m in ENU is 10 * east in MCI */
    assert_vec_near(vec3_from_enu(&f, vec3_make(10, 0, 0)), tu_scale(tu_east_at(-19.51), 10.0), 1e-13);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_add_sub_scale),
        cmocka_unit_test(test_dot_cross_norm),
        cmocka_unit_test(test_is_finite),
        cmocka_unit_test(test_unit_ok),
        cmocka_unit_test(test_unit_rejects_and_leaves_out),
        cmocka_unit_test(test_reject),
        cmocka_unit_test(test_angle_precise_near_0_and_pi),
        cmocka_unit_test(test_enu_frame_orthonormal),
        cmocka_unit_test(test_enu_frame_fails_at_pole),
        cmocka_unit_test(test_enu_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
