/**
 * @file test_util.h
 * @brief Shared helpers of the cmocka unit tests (tests/unit/test_*.c).
 */
#ifndef TEST_UTIL_H
#define TEST_UTIL_H

/* cmocka needs these, in this order, before <cmocka.h>. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "fsw/vec3.h"

#define TEST_PI 3.14159265358979323846
#define TEST_MOON_RADIUS_M 1737013.0
#define TEST_MOON_GM 4.9028e12

/** |a - b| <= tol, printing both values on failure (NaN always fails). */
#define assert_near(a, b, tol)                                                                          \
    do {                                                                                                \
        const double tu_a_ = (double)(a);                                                               \
        const double tu_b_ = (double)(b);                                                               \
        const double tu_t_ = (double)(tol);                                                             \
        if (!(fabs(tu_a_ - tu_b_) <= tu_t_)) {                                                          \
            print_error("assert_near: %s = %.17g, %s = %.17g, |diff| = %.3g > tol %.3g\n", #a, tu_a_, #b, \
                        tu_b_, fabs(tu_a_ - tu_b_), tu_t_);                                             \
            fail();                                                                                     \
        }                                                                                               \
    } while (0)

/** Relative closeness: |a - b| <= rel * max(1, |b|). */
#define assert_rel_near(a, b, rel) assert_near((a), (b), (rel) * fmax(1.0, fabs((double)(b))))

/** Component-wise closeness of two vec3_t. */
#define assert_vec_near(u, v, tol)            \
    do {                                      \
        const vec3_t tu_u_ = (u);             \
        const vec3_t tu_v_ = (v);             \
        assert_near(tu_u_.x, tu_v_.x, (tol)); \
        assert_near(tu_u_.y, tu_v_.y, (tol)); \
        assert_near(tu_u_.z, tu_v_.z, (tol)); \
    } while (0)

#define assert_finite(x)                                             \
    do {                                                             \
        const double tu_x_ = (double)(x);                            \
        if (isfinite(tu_x_) == 0) {                                  \
            print_error("assert_finite: %s = %g\n", #x, tu_x_);      \
            fail();                                                  \
        }                                                            \
    } while (0)

static inline double tu_deg2rad(double d) { return d * TEST_PI / 180.0; }
static inline double tu_rad2deg(double r) { return r * 180.0 / TEST_PI; }

/* Independent vector arithmetic (not the library's), for references. */
static inline double tu_norm(vec3_t a) { return sqrt((a.x * a.x) + (a.y * a.y) + (a.z * a.z)); }
static inline double tu_dot(vec3_t a, vec3_t b) { return (a.x * b.x) + (a.y * b.y) + (a.z * b.z); }

/** MCI unit vector at (lat, lon) [deg]: z north, x through lat 0 lon 0. */
static inline vec3_t tu_up_at(double lat_deg, double lon_deg)
{
    const double la = tu_deg2rad(lat_deg);
    const double lo = tu_deg2rad(lon_deg);
    vec3_t u = {cos(la) * cos(lo), cos(la) * sin(lo), sin(la)};
    return u;
}
/** Local north (unit, MCI) at (lat, lon) [deg]. */
static inline vec3_t tu_north_at(double lat_deg, double lon_deg)
{
    const double la = tu_deg2rad(lat_deg);
    const double lo = tu_deg2rad(lon_deg);
    vec3_t n = {-sin(la) * cos(lo), -sin(la) * sin(lo), cos(la)};
    return n;
}
/** Local east (unit, MCI) at lon [deg]. */
static inline vec3_t tu_east_at(double lon_deg)
{
    const double lo = tu_deg2rad(lon_deg);
    vec3_t e = {-sin(lo), cos(lo), 0.0};
    return e;
}
static inline vec3_t tu_scale(vec3_t a, double s)
{
    vec3_t r = {a.x * s, a.y * s, a.z * s};
    return r;
}

static inline bool tu_vec_finite(vec3_t a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }

#endif /* TEST_UTIL_H */
