/** Unit tests of fsw/nav: solution and altimeter checks, derived quantities. */
#include "test_util.h"

#include "fsw/nav.h"

#define R_SURF (TEST_MOON_RADIUS_M - 2641.0)

static nav_limits_t limits(void)
{
    nav_limits_t l;
    l.gm_m3ps2 = TEST_MOON_GM;
    l.surface_radius_m = R_SURF;
    l.radius_min_m = TEST_MOON_RADIUS_M - 20000.0;
    l.radius_max_m = TEST_MOON_RADIUS_M + 200000.0;
    l.speed_max_mps = 2500.0;
    l.max_age_s = 1.0;
    l.alt_valid_max_m = 30000.0;
    l.omega_moon_radps = 0.0;
    return l;
}

static const vec3_t R_GOOD = {TEST_MOON_RADIUS_M + 15000.0, 0.0, 0.0};
static const vec3_t V_GOOD = {0.0, 0.0, 1692.53};

static void test_accepts_good(void **s)
{
    (void)s;
    const nav_limits_t l = limits();
    assert_true(nav_solution_ok(&l, 10.0, 10.0, R_GOOD, V_GOOD, true));
    assert_true(nav_solution_ok(&l, 10.0, 9.0, R_GOOD, V_GOOD, true)); /* age exactly the max */
}

static void test_rejects_flag(void **s)
{
    (void)s;
    const nav_limits_t l = limits();
    assert_false(nav_solution_ok(&l, 10.0, 10.0, R_GOOD, V_GOOD, false));
}

static void test_rejects_nonfinite(void **s)
{
    (void)s;
    const nav_limits_t l = limits();
    const double bad[] = {NAN, INFINITY, -INFINITY};
    for (size_t i = 0; i < 3; i++) {
        vec3_t r = R_GOOD;
        vec3_t v = V_GOOD;
        r.y = bad[i];
        assert_false(nav_solution_ok(&l, 10.0, 10.0, r, V_GOOD, true));
        v.x = bad[i];
        assert_false(nav_solution_ok(&l, 10.0, 10.0, R_GOOD, v, true));
        assert_false(nav_solution_ok(&l, 10.0, bad[i], R_GOOD, V_GOOD, true));
        assert_false(nav_solution_ok(&l, bad[i], 10.0, R_GOOD, V_GOOD, true));
    }
}

static void test_rejects_radius(void **s)
{
    (void)s;
    const nav_limits_t l = limits();
    assert_false(nav_solution_ok(&l, 0.0, 0.0, vec3_make(l.radius_min_m - 1.0, 0, 0), V_GOOD, true));
    assert_false(nav_solution_ok(&l, 0.0, 0.0, vec3_make(0, l.radius_max_m + 1.0, 0), V_GOOD, true));
    assert_false(nav_solution_ok(&l, 0.0, 0.0, vec3_make(0, 0, 0), V_GOOD, true));
}

static void test_rejects_speed(void **s)
{
    (void)s;
    const nav_limits_t l = limits();
    assert_false(nav_solution_ok(&l, 0.0, 0.0, R_GOOD, vec3_make(2000.0, 1600.0, 0.0), true)); /* 2561 */
}

static void test_rejects_age(void **s)
{
    (void)s;
    const nav_limits_t l = limits();
    assert_false(nav_solution_ok(&l, 10.0, 10.5, R_GOOD, V_GOOD, true)); /* from the future */
    assert_false(nav_solution_ok(&l, 10.0, 8.9, R_GOOD, V_GOOD, true));  /* older than 1 s */
}

static void test_altimeter(void **s)
{
    (void)s;
    const nav_limits_t l = limits();
    assert_true(nav_altimeter_ok(&l, 17641.0, true));
    assert_true(nav_altimeter_ok(&l, 0.0, true));
    assert_false(nav_altimeter_ok(&l, 17641.0, false));
    assert_false(nav_altimeter_ok(&l, NAN, true));
    assert_false(nav_altimeter_ok(&l, INFINITY, true));
    assert_false(nav_altimeter_ok(&l, 30001.0, true));
    assert_false(nav_altimeter_ok(&l, -100.0, true));
}

static void test_derive(void **s)
{
    (void)s;
    const nav_limits_t l = limits();
    const double lat = 33.12;
    const double lon = -19.51;
    const double rr = TEST_MOON_RADIUS_M + 15000.0;
    const vec3_t up = tu_up_at(lat, lon);
    const vec3_t north = tu_north_at(lat, lon);
    const vec3_t r = tu_scale(up, rr);
    /* 1692.53 north and 10 m/s down */
    const vec3_t v = {1692.53 * north.x - 10.0 * up.x, 1692.53 * north.y - 10.0 * up.y, 1692.53 * north.z - 10.0 * up.z};
    nav_derived_t d;
    nav_derive(&l, r, v, 17000.0, false, &d);
    assert_true(d.alt_geometric);
    assert_near(d.alt_m, rr - R_SURF, 1e-6); /* 17641 */
    assert_near(d.alt_m, 17641.0, 1e-6);
    assert_near(d.radius_m, rr, 1e-6);
    assert_vec_near(d.up_mci, up, 1e-14);
    assert_near(d.vz_mps, -10.0, 1e-9);
    assert_near(d.hspeed_mps, 1692.53, 1e-9);
    assert_vec_near(d.vh_mci_mps, tu_scale(north, 1692.53), 1e-9);
    assert_near(d.speed_mps, sqrt((1692.53 * 1692.53) + 100.0), 1e-9);
    const double gmag = TEST_MOON_GM / (rr * rr);
    assert_near(tu_norm(d.g_mci_mps2), gmag, 1e-12);
    assert_vec_near(d.g_mci_mps2, tu_scale(up, -gmag), 1e-12);
    assert_near(gmag, 1.5972, 1e-3); /* sanity: lunar gravity at 15 km */

    nav_derive(&l, r, v, 17000.0, true, &d);
    assert_false(d.alt_geometric);
    assert_near(d.alt_m, 17000.0, 0.0);
}

static void test_gravity(void **s)
{
    (void)s;
    const vec3_t g = nav_gravity(TEST_MOON_GM, vec3_make(0.0, -TEST_MOON_RADIUS_M, 0.0));
    const double gm = TEST_MOON_GM / (TEST_MOON_RADIUS_M * TEST_MOON_RADIUS_M);
    assert_vec_near(g, vec3_make(0.0, gm, 0.0), 1e-12);
}

/* The rotating Moon: the laws get the velocity relative to the ground. A vehicle at rest on the
 * rotating surface (v = w x r, computed by hand: w R cos(lat) due east) has zero ground speed; a
 * north-flying one keeps its north and vertical components and gains w R cos(lat) to the west. */
static void test_derive_ground_relative(void **s)
{
    (void)s;
    nav_limits_t l = limits();
    const double w = 2.6617e-6;
    l.omega_moon_radps = w;
    const double lat = 44.12;
    const double lon = -19.51;
    const double rr = TEST_MOON_RADIUS_M + 100.0;
    const vec3_t up = tu_up_at(lat, lon);
    const vec3_t north = tu_north_at(lat, lon);
    const vec3_t east = tu_east_at(lon);
    const vec3_t r = tu_scale(up, rr);
    const double ve = w * rr * cos(lat * (TEST_PI / 180.0)); /* 3.319 m/s */
    assert_near(ve, 3.31926, 1e-5);
    nav_derived_t d;
    nav_derive(&l, r, tu_scale(east, ve), 0.0, false, &d);
    assert_near(d.speed_mps, 0.0, 1e-12);
    assert_near(d.hspeed_mps, 0.0, 1e-12);
    assert_near(d.vz_mps, 0.0, 1e-12);
    assert_vec_near(d.v_inertial_mci_mps, tu_scale(east, ve), 0.0);
    const vec3_t v = {30.0 * north.x - 2.0 * up.x, 30.0 * north.y - 2.0 * up.y, 30.0 * north.z - 2.0 * up.z};
    nav_derive(&l, r, v, 0.0, false, &d);
    assert_near(d.vz_mps, -2.0, 1e-9);
    assert_near(vec3_dot(d.vh_mci_mps, north), 30.0, 1e-9);
    assert_near(vec3_dot(d.vh_mci_mps, east), -ve, 1e-9);
    assert_near(d.hspeed_mps, sqrt((30.0 * 30.0) + (ve * ve)), 1e-9);
    assert_near(d.speed_mps, sqrt((30.0 * 30.0) + (ve * ve) + 4.0), 1e-9);
    assert_vec_near(d.v_mci_mps, vec3_sub(v, tu_scale(east, ve)), 1e-12);
    /* omega 0: the inertial velocity, bit for bit */
    l.omega_moon_radps = 0.0;
    nav_derive(&l, r, v, 0.0, false, &d);
    assert_vec_near(d.v_mci_mps, v, 0.0);
}

/* A Moon-fixed point turned by omega dt per step for 600 s stays on its latitude and moves east by
 * omega 600 s (the closed form), and dt = 0 or omega = 0 leaves it unchanged. */
static void test_turn_with_moon(void **s)
{
    (void)s;
    const double w = 2.6617e-6;
    const vec3_t p0 = tu_scale(tu_up_at(44.12, -19.51), TEST_MOON_RADIUS_M);
    vec3_t p = p0;
    for (int k = 0; k < 30000; k++) {
        p = nav_turn_with_moon(w, 0.02, p);
    }
    const vec3_t want = tu_scale(tu_up_at(44.12, -19.51 + (w * 600.0 / (TEST_PI / 180.0))), TEST_MOON_RADIUS_M);
    assert_vec_near(p, want, 1e-5); /* 30000 rotations: rounding of 1e-11 relative */
    assert_near(tu_norm(vec3_sub(p, p0)), w * 600.0 * TEST_MOON_RADIUS_M * cos(44.12 * (TEST_PI / 180.0)), 1e-3); /* 1.99 km */
    assert_vec_near(nav_turn_with_moon(w, 0.0, p0), p0, 0.0);
    assert_vec_near(nav_turn_with_moon(0.0, 0.02, p0), p0, 0.0);
}

/* Dead reckoning: exact for a constant acceleration (no gravity), and a circular orbit flown for
 * 10 s at 50 Hz stays on its circle (the independent reference: the rotation at the orbit rate). */
static void test_propagate(void **s)
{
    (void)s;
    vec3_t r = vec3_make(1.0e6, 0.0, 0.0);
    vec3_t v = vec3_make(0.0, 100.0, 0.0);
    nav_propagate(0.0, vec3_make(0.0, 0.0, 2.0), 3.0, &r, &v);
    assert_vec_near(r, vec3_make(1.0e6, 300.0, 9.0), 1e-9);
    assert_vec_near(v, vec3_make(0.0, 100.0, 6.0), 1e-12);
    const double R = TEST_MOON_RADIUS_M + 15000.0;
    const double w = sqrt(TEST_MOON_GM / (R * R * R));
    r = vec3_make(R, 0.0, 0.0);
    v = vec3_make(0.0, w * R, 0.0);
    for (int k = 0; k < 500; k++) {
        nav_propagate(TEST_MOON_GM, vec3_make(0.0, 0.0, 0.0), 0.02, &r, &v);
    }
    assert_vec_near(r, vec3_make(R * cos(10.0 * w), R * sin(10.0 * w), 0.0), 0.05);
    assert_near(tu_norm(v), w * R, 1e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_accepts_good),
        cmocka_unit_test(test_derive_ground_relative),
        cmocka_unit_test(test_turn_with_moon),
        cmocka_unit_test(test_rejects_flag),
        cmocka_unit_test(test_rejects_nonfinite),
        cmocka_unit_test(test_rejects_radius),
        cmocka_unit_test(test_rejects_speed),
        cmocka_unit_test(test_rejects_age),
        cmocka_unit_test(test_altimeter),
        cmocka_unit_test(test_derive),
        cmocka_unit_test(test_gravity),
        cmocka_unit_test(test_propagate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
