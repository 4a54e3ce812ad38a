/**
 * @file vec3.c
 * @brief 3-vector helpers (see vec3.h).
 */
#include "fsw/vec3.h"

#include <math.h>

vec3_t vec3_make(double x, double y, double z)
{
    vec3_t v = {x, y, z};
    return v;
}

vec3_t vec3_add(vec3_t a, vec3_t b) { return vec3_make(a.x + b.x, a.y + b.y, a.z + b.z); }

vec3_t vec3_sub(vec3_t a, vec3_t b) { return vec3_make(a.x - b.x, a.y - b.y, a.z - b.z); }

vec3_t vec3_scale(vec3_t a, double s) { return vec3_make(a.x * s, a.y * s, a.z * s); }

double vec3_dot(vec3_t a, vec3_t b) { return (a.x * b.x) + (a.y * b.y) + (a.z * b.z); }

vec3_t vec3_cross(vec3_t a, vec3_t b)
{
    return vec3_make((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
}

double vec3_norm(vec3_t a) { return sqrt(vec3_dot(a, a)); }

bool vec3_is_finite(vec3_t a) { return (isfinite(a.x) != 0) && (isfinite(a.y) != 0) && (isfinite(a.z) != 0); }

bool vec3_unit(vec3_t a, double min_norm, vec3_t *out)
{
    bool ok = false;
    if (vec3_is_finite(a)) {
        const double n = vec3_norm(a);
        if ((n > min_norm) && (isfinite(n) != 0)) {
            *out = vec3_scale(a, 1.0 / n);
            ok = true;
        }
    }
    return ok;
}

vec3_t vec3_reject(vec3_t a, vec3_t u) { return vec3_sub(a, vec3_scale(u, vec3_dot(a, u))); }

double vec3_angle(vec3_t a, vec3_t b)
{
    /* atan2(|a x b|, a.b) keeps full precision near 0 and pi, unlike acos. */
    return atan2(vec3_norm(vec3_cross(a, b)), vec3_dot(a, b));
}

bool vec3_enu_frame(vec3_t up_unit, enu_frame_t *out)
{
    const vec3_t z_mci = {0.0, 0.0, 1.0};
    vec3_t east;
    bool ok = vec3_unit(vec3_cross(z_mci, up_unit), 1e-9, &east);
    if (ok) {
        out->east = east;
        out->north = vec3_cross(up_unit, east);
        out->up = up_unit;
    }
    return ok;
}

vec3_t vec3_to_enu(const enu_frame_t *f, vec3_t a_mci)
{
    return vec3_make(vec3_dot(a_mci, f->east), vec3_dot(a_mci, f->north), vec3_dot(a_mci, f->up));
}

vec3_t vec3_from_enu(const enu_frame_t *f, vec3_t a_enu)
{
    return vec3_add(vec3_add(vec3_scale(f->east, a_enu.x), vec3_scale(f->north, a_enu.y)),
                    vec3_scale(f->up, a_enu.z));
}
