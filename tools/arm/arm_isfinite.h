/**
 * @file arm_isfinite.h
 * @brief isfinite() as an exponent test for the Cortex-M4F images (make arm, make pil): forced
 *        into every flight translation unit of the ARM build with `-include` (mk/reliability.mk,
 *        ARM_FSW_FLAGS); the host build does not see it.
 *
 * Why: the M4F's FPU is single precision, so GCC expands `__builtin_isfinite(x)` on a double into
 * two soft-float library calls (`__aeabi_dcmpun(x, x)` and a compare of |x| with DBL_MAX), about
 * 30 bytes and 50 instructions per check; the flight code has over a hundred such checks. A double
 * is finite exactly when its 11 exponent bits are not all ones (IEEE 754 binary64; a float: 8
 * bits), so the test below returns the same answer for every bit pattern (NaNs, infinities,
 * subnormals, signed zeros) in three instructions. No arithmetic changes: the flight code's
 * numbers on the target are those of the plain build. Measured (docs/reliability.md): -3.2 KB.
 *
 * <math.h> is included first (its include guard makes the flight sources' own #include a no-op),
 * then its isfinite is replaced; the argument is evaluated once (_Generic selects, does not
 * evaluate). An integer argument converts to double, as with the standard macro.
 */
#ifndef FSW_ARM_ISFINITE_H
#define FSW_ARM_ISFINITE_H

#include <math.h>
#include <stdint.h>

static inline int fsw_arm_isfinite_d_(double x)
{
    union {
        double d;
        uint64_t u;
    } b;
    b.d = x;
    return (int)(((b.u >> 52) & 0x7ffu) != 0x7ffu);
}

static inline int fsw_arm_isfinite_f_(float x)
{
    union {
        float f;
        uint32_t u;
    } b;
    b.f = x;
    return (int)(((b.u >> 23) & 0xffu) != 0xffu);
}

#undef isfinite
#define isfinite(x) _Generic((x), float: fsw_arm_isfinite_f_, default: fsw_arm_isfinite_d_)(x)

#endif /* FSW_ARM_ISFINITE_H */
