/**
 * @file fast_adjustment.c
 * @brief The fast-adjustment law (see fast_adjustment.h).
 */
#include "fsw/fast_adjustment.h"

#include <math.h>

#define FASTADJ_BISECT_ITERS 30u

fastadj_limits_t fastadj_limits(const fastadj_config_t *cfg, double thrust_min_N, double thrust_max_N,
                                double slew_rate_dps, double gate_alt_m)
{
    fastadj_limits_t l;
    l.thrust_hi_N = thrust_max_N * (1.0 - cfg->thrust_hi_margin);
    l.thrust_lo_N = thrust_min_N * (1.0 + cfg->thrust_lo_margin);
    l.rotate_rate_dps = slew_rate_dps * cfg->slew_fraction;
    l.end_alt_m = gate_alt_m + cfg->end_margin_m;
    l.vz_min_mps = -cfg->end_speed_max_mps;
    l.pitch_min_deg = 90.0 - cfg->tilt_max_deg;
    l.pitch_max_deg = cfg->pitch_max_deg;
    l.hspeed_done_mps = cfg->hspeed_done_mps;
    return l;
}

void fastadj_reset(fastadj_state_t *st)
{
    st->segment = FASTADJ_NULLING;
    st->have_back = false;
    st->back_mci = vec3_make(0.0, 0.0, 0.0);
}

void fastadj_predict(const fastadj_limits_t *lim, double gravity_mps2, double alt_m, double vh_mps, double vz_mps,
                     double mass_kg, double pA_rad, double *alt_end_m, double *vz_end_mps, double *alt_min_m)
{
    const fastadj_limits_t *cfg = lim;
    const double w = cfg->rotate_rate_dps / FSW_DEG_PER_RAD;
    const double g = gravity_mps2;
    const double a_lo = cfg->thrust_lo_N / mass_kg;
    const double a_hi = cfg->thrust_hi_N / mass_kg;
    const double s = sin(pA_rad);
    const double c = cos(pA_rad);
    const double vh_b = ((1.0 - s) * a_lo) / w;            /* horizontal speed the rotation removes */
    const double t_a = fmax(vh_mps - vh_b, 0.0) / fmax(a_hi * c, 1e-6);
    const double az_a = (a_hi * s) - g;
    const double vz_a = vz_mps + (az_a * t_a);
    const double h_a = alt_m + (vz_mps * t_a) + (0.5 * az_a * t_a * t_a);
    const double t_b = (FSW_HALF_PI - pA_rad) / w;
    *vz_end_mps = vz_a + ((a_lo * c) / w) - (g * t_b);
    *alt_end_m = h_a + (vz_a * t_b) + (a_lo * (((t_b * c) / w) - ((1.0 - s) / (w * w)))) - (0.5 * g * t_b * t_b);
    /* Lowest point: in A where the descent stops (if it does), else the end (B descends). */
    const double t_stop = ((vz_mps < 0.0) && (az_a > 0.0)) ? ((-vz_mps) / az_a) : HUGE_VAL;
    const double h_stop = alt_m + (vz_mps * t_stop) + (0.5 * az_a * t_stop * t_stop);
    *alt_min_m = (t_stop < t_a) ? fmin(h_stop, *alt_end_m) : fmin(h_a, *alt_end_m);
}

/** The state segment A starts from, and the local gravity. */
typedef struct {
    double alt_m;
    double vh_mps;
    double vz_mps;
    double mass_kg;
    double gravity_mps2;
} fastadj_start_t;

static bool fastadj_meets(const fastadj_limits_t *cfg, const fastadj_start_t *s0, double p_rad, double *h_end,
                          double *vz_end)
{
    double h_min;
    fastadj_predict(cfg, s0->gravity_mps2, s0->alt_m, s0->vh_mps, s0->vz_mps, s0->mass_kg, p_rad, h_end, vz_end,
                    &h_min);
    return (h_min >= cfg->end_alt_m) && (*vz_end >= cfg->vz_min_mps);
}

/** Segment A's pitch: the smallest in [min, max] meeting the end conditions (they are met more
 *  easily at a larger pitch: more of the thrust holds the descent). */
static double fastadj_pitch(const fastadj_limits_t *cfg, const fastadj_start_t *s0, bool *feasible, double *h_end,
                            double *vz_end)
{
    double lo = cfg->pitch_min_deg / FSW_DEG_PER_RAD;
    double hi = cfg->pitch_max_deg / FSW_DEG_PER_RAD;
    double p = lo;
    if (fastadj_meets(cfg, s0, lo, h_end, vz_end)) {
        *feasible = true;
    } else if (!fastadj_meets(cfg, s0, hi, h_end, vz_end)) {
        *feasible = false;
        p = hi;
    } else {
        *feasible = true;
        for (uint32_t i = 0u; i < FASTADJ_BISECT_ITERS; i++) {
            const double mid = 0.5 * (lo + hi);
            double hm;
            double vm;
            if (fastadj_meets(cfg, s0, mid, &hm, &vm)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        p = hi;
        (void)fastadj_meets(cfg, s0, p, h_end, vz_end);
    }
    return p;
}

void fastadj_travel(const fastadj_limits_t *lim, double gravity_mps2, double alt_m, double vh_mps, double vz_mps,
                    double mass_kg, double *travel_m, double *dur_s)
{
    const fastadj_start_t s0 = {alt_m, fmax(vh_mps, 0.0), vz_mps, mass_kg, gravity_mps2};
    bool feasible;
    double h_end;
    double vz_end;
    const double p_a = fastadj_pitch(lim, &s0, &feasible, &h_end, &vz_end);
    const double w = lim->rotate_rate_dps / FSW_DEG_PER_RAD;
    const double a_lo = lim->thrust_lo_N / mass_kg;
    const double a_hi = lim->thrust_hi_N / mass_kg;
    const double s = sin(p_a);
    const double c = cos(p_a);
    const double vh_b = ((1.0 - s) * a_lo) / w;
    const double t_a = fmax(s0.vh_mps - vh_b, 0.0) / fmax(a_hi * c, 1e-6);
    const double vh_start_b = s0.vh_mps - (a_hi * c * t_a);
    const double t_b = (FSW_HALF_PI - p_a) / w;
    const double x_a = (s0.vh_mps * t_a) - (0.5 * a_hi * c * t_a * t_a);
    const double x_b = (vh_start_b * t_b) - ((a_lo / w) * ((c / w) - (t_b * s)));
    *travel_m = x_a + fmax(x_b, 0.0);
    *dur_s = t_a + t_b;
}

static bool fastadj_inputs_finite(const fastadj_input_t *in)
{
    return (isfinite(in->alt_m) != 0) && (isfinite(in->vz_mps) != 0) && (isfinite(in->mass_kg) != 0) &&
           (in->mass_kg > 0.0) && vec3_is_finite(in->up_mci) && vec3_is_finite(in->vh_mci_mps) &&
           (isfinite(in->gravity_mps2) != 0);
}

/** The horizontal thrust direction follows the velocity while it is well defined; returns the
 *  horizontal speed along the nulling direction (negative: overshot). */
static double nulling_speed(const fastadj_limits_t *cfg, fastadj_state_t *st, const fastadj_input_t *in)
{
    vec3_t back;
    if (vec3_unit(vec3_scale(in->vh_mci_mps, -1.0), (10.0 * cfg->hspeed_done_mps) + 1.0, &back)) {
        st->back_mci = back;
        st->have_back = true;
    } else if (!st->have_back) {
        st->segment = FASTADJ_VERTICAL; /* no horizontal motion to null */
    } else {
        /* nearly nulled: the last well-defined direction is kept */
    }
    return st->have_back ? -vec3_dot(in->vh_mci_mps, st->back_mci) : 0.0;
}

/** Segment A's step (when the rotation's pitch has not yet reached A's): its pitch and thrust. */
static void nulling_step(const fastadj_limits_t *cfg, fastadj_state_t *st, const fastadj_input_t *in, double vh,
                         double p_b, double *pitch, double *thrust, fastadj_output_t *out)
{
    double h_end;
    double vz_end;
    bool feasible;
    const fastadj_start_t s0 = {in->alt_m, fmax(vh, 0.0), in->vz_mps, in->mass_kg, in->gravity_mps2};
    const double p_a = fastadj_pitch(cfg, &s0, &feasible, &h_end, &vz_end);
    if (p_b >= p_a) {
        st->segment = FASTADJ_ROTATING;
    } else {
        *pitch = p_a;
        *thrust = cfg->thrust_hi_N;
        out->feasible = feasible;
        out->pred_alt_m = h_end;
        out->pred_vz_mps = vz_end;
    }
}

bool fastadj_step(const fastadj_limits_t *lim, fastadj_state_t *st, const fastadj_input_t *in,
                  fastadj_output_t *out)
{
    const fastadj_limits_t *cfg = lim;
    bool ok = fastadj_inputs_finite(in);
    if (ok) {
        const double vh = nulling_speed(cfg, st, in);
        const double w = cfg->rotate_rate_dps / FSW_DEG_PER_RAD;
        const double sin_b = 1.0 - ((vh * in->mass_kg * w) / cfg->thrust_lo_N);
        const double p_b = asin(fmin(fmax(sin_b, -1.0), 1.0));
        double pitch = FSW_HALF_PI;
        double thrust = cfg->thrust_lo_N;
        out->feasible = true;
        out->pred_alt_m = 0.0;
        out->pred_vz_mps = 0.0;
        if (st->segment == FASTADJ_NULLING) {
            nulling_step(cfg, st, in, vh, p_b, &pitch, &thrust, out);
        }
        if ((st->segment == FASTADJ_ROTATING) && (vh <= cfg->hspeed_done_mps)) {
            st->segment = FASTADJ_VERTICAL;
        }
        if (st->segment == FASTADJ_ROTATING) {
            pitch = p_b;
        }
        vec3_t dir = in->up_mci;
        if (st->segment != FASTADJ_VERTICAL) {
            dir = vec3_add(vec3_scale(st->back_mci, cos(pitch)), vec3_scale(in->up_mci, sin(pitch)));
        }
        ok = vec3_unit(dir, 1e-6, &dir);
        if (ok) {
            out->dir_mci = dir;
            out->thrust_N = thrust;
            out->pitch_deg = pitch * FSW_DEG_PER_RAD;
            out->segment = st->segment;
        }
    }
    return ok;
}
