/**
 * @file isfinite_check.c
 * @brief Check of tools/arm/arm_isfinite.h (make arm): its isfinite() against the C library's
 *        on the special values (zeros, subnormals, DBL_MAX, infinities, quiet and signalling NaNs
 *        of both signs, their float counterparts) and on 2^22 bit patterns of each width from a
 *        fixed-seed generator that spreads the exponent field. Built and run on the host; exit 1 and
 *        the first differing pattern on a disagreement.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static int std_isfinite_d(double x) { return isfinite(x) ? 1 : 0; }
static int std_isfinite_f(float x) { return isfinite(x) ? 1 : 0; }

#include "arm_isfinite.h" /* from here on, isfinite is the header's */

static uint64_t next(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

static int check_d(uint64_t u)
{
    double x;
    memcpy(&x, &u, sizeof x);
    if (std_isfinite_d(x) != (isfinite(x) ? 1 : 0)) {
        printf("isfinite_check: double 0x%016llx differs\n", (unsigned long long)u);
        return 1;
    }
    return 0;
}

static int check_f(uint32_t u)
{
    float x;
    memcpy(&x, &u, sizeof x);
    if (std_isfinite_f(x) != (isfinite(x) ? 1 : 0)) {
        printf("isfinite_check: float 0x%08lx differs\n", (unsigned long)u);
        return 1;
    }
    return 0;
}

int main(void)
{
    static const uint64_t d_special[] = {0x0ull, 0x8000000000000000ull, 0x1ull, 0x000fffffffffffffull,
                                         0x7fefffffffffffffull, 0xffefffffffffffffull,
                                         0x7ff0000000000000ull, 0xfff0000000000000ull,
                                         0x7ff8000000000000ull, 0xfff8000000000000ull,
                                         0x7ff0000000000001ull, 0x7fffffffffffffffull};
    static const uint32_t f_special[] = {0x0u, 0x80000000u, 0x1u, 0x007fffffu, 0x7f7fffffu, 0xff7fffffu,
                                         0x7f800000u, 0xff800000u, 0x7fc00000u, 0xffc00000u,
                                         0x7f800001u, 0x7fffffffu};
    int bad = 0;
    for (size_t i = 0; i < sizeof d_special / sizeof d_special[0]; i++) {
        bad |= check_d(d_special[i]);
    }
    for (size_t i = 0; i < sizeof f_special / sizeof f_special[0]; i++) {
        bad |= check_f(f_special[i]);
    }
    uint64_t s = 0x9e3779b97f4a7c15ull;
    for (uint32_t i = 0; (i < (1u << 22)) && (bad == 0); i++) {
        const uint64_t r = next(&s);
        /* every fourth pattern with the exponent field forced to all ones (Inf / NaN) */
        bad |= check_d(((i & 3u) == 0u) ? (r | 0x7ff0000000000000ull) : r);
        bad |= check_f(((i & 3u) == 0u) ? ((uint32_t)r | 0x7f800000u) : (uint32_t)(r >> 32));
    }
    if (isfinite(DBL_MAX) == 0 || isfinite(1) == 0 || isfinite(-FLT_MIN) == 0 || isfinite(INFINITY) != 0) {
        bad = 1;
        printf("isfinite_check: a literal argument differs\n");
    }
    printf("isfinite_check: %s (12 + 12 special values, 2^22 double and 2^22 float patterns)\n",
           (bad == 0) ? "ok, identical to the C library" : "FAILED");
    return bad;
}
