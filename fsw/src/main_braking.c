/**
 * @file main_braking.c
 * @brief The main-braking law (see main_braking.h).
 */
#include "fsw/main_braking.h"

#include <math.h>

void braking_reset(braking_state_t *st)
{
    st->entered = false;
    st->alt_offset_m = 0.0;
    st->speed_entry_mps = 0.0;
}

/** [m/s^2] rate of the speed at the table's angle: (thrust + gravity) along the velocity. */
static double speed_rate(const braking_input_t *in, double acc_thrust_mps2, double pitch_rad)
{
    const double vh = vec3_norm(in->vh_mci_mps);
    return ((acc_thrust_mps2 * ((-cos(pitch_rad) * vh) + (sin(pitch_rad) * in->vz_mps))) -
            (in->gravity_mps2 * in->vz_mps)) / fmax(in->speed_mps, 1.0);
}

/** [s] time to the gate speed at the current rate of the speed (speed_rate). */
static double time_to_gate(const braking_config_t *cfg, const braking_input_t *in, double dv_dt_mps2,
                           double acc_thrust_mps2)
{
    return (in->speed_mps - cfg->gate_speed_mps) / fmax(-dv_dt_mps2, 0.1 * acc_thrust_mps2);
}

static bool braking_inputs_finite(const braking_input_t *in)
{
    return (isfinite(in->alt_m) != 0) && (isfinite(in->vz_mps) != 0) && (isfinite(in->speed_mps) != 0) &&
           (isfinite(in->mass_kg) != 0) && (in->mass_kg > 0.0) && vec3_is_finite(in->up_mci) &&
           (isfinite(in->radius_m) != 0) && (in->radius_m > 0.0) &&
           vec3_is_finite(in->vh_mci_mps) && (isfinite(in->gravity_mps2) != 0) && (isfinite(in->hump_m) != 0) &&
           vec3_is_finite(in->lat_acc_mci_mps2);
}

/** A linear weight (v - v0) / span clamped to [0, 1], and its derivative d/dv [1/(m/s)] (0 where
 *  clamped or when the span is degenerate). */
static double ramp(double speed_mps, double v0_mps, double span_mps, double *dw_dv)
{
    double w = 0.0;
    *dw_dv = 0.0;
    if (span_mps > 1.0) {
        w = (speed_mps - v0_mps) / span_mps;
        if ((w > 0.0) && (w < 1.0)) {
            *dw_dv = 1.0 / span_mps;
        }
    }
    return fmin(fmax(w, 0.0), 1.0);
}

/** The altitude reference: the table's altitude, the entry offset weighted 1 at entry speed to 0 at
 *  the table's end speed, the targeting's hump 4 q (1 - q) with q 1 at entry to 0 at the
 *  terminal segment's speed (the hump is gone before the terminal part flies to the gate). *dh_dv [s] is the
 *  derivative of the offset and hump terms with the speed, so that the reference rate is that of
 *  the altitude reference actually flown (the table's rate alone lags a moving hump by
 *  kd/kp times its rate). */
static double alt_reference(const braking_config_t *cfg, const braking_state_t *st, const braking_input_t *in,
                            double table_alt_m, double *dh_dv)
{
    double ds_dv;
    double dq_dv;
    const double v_end = cfg->table->rows[0].speed_mps;
    const double s_w = ramp(in->speed_mps, v_end, st->speed_entry_mps - v_end, &ds_dv);
    const double q = ramp(in->speed_mps, cfg->terminal_speed_mps, st->speed_entry_mps - cfg->terminal_speed_mps, &dq_dv);
    const double b = q * (1.0 - q);
    *dh_dv = (st->alt_offset_m * ds_dv) + (in->hump_m * 4.0 * (1.0 - (2.0 * q)) * dq_dv);
    return table_alt_m + (st->alt_offset_m * s_w) + (in->hump_m * 4.0 * b);
}

bool braking_step(const braking_config_t *cfg, braking_state_t *st, const braking_input_t *in,
                  braking_output_t *out)
{
    btable_row_t ref;
    bool ok = braking_inputs_finite(in) && btable_lookup(cfg->table, in->speed_mps, &ref);
    if (ok) {
        if (!st->entered) {
            st->entered = true;
            st->alt_offset_m = in->alt_m - ref.alt_m;
            st->speed_entry_mps = in->speed_mps;
        }
        const double w = cfg->loop_omega_radps;
        const double acc_thrust_mps2 = cfg->thrust_N / in->mass_kg;
        const double pitch_nom_rad = ref.pitch_deg / FSW_DEG_PER_RAD;
        const double dv_dt = speed_rate(in, acc_thrust_mps2, pitch_nom_rad);
        double dh_dv;
        const double alt_ref_m = alt_reference(cfg, st, in, ref.alt_m, &dh_dv);
        const double vz_ref_mps = ref.vz_mps + (dh_dv * dv_dt);
        double kp = w * w;                   /* [1/s^2] */
        double kd = 2.0 * cfg->loop_zeta * w; /* [1/s] */
        double tgo_s = 0.0;
        if (in->speed_mps < cfg->terminal_speed_mps) {
            /* Terminal segment: the gains of the law that zeroes the reference error at the gate. */
            tgo_s = fmax(time_to_gate(cfg, in, dv_dt, acc_thrust_mps2), cfg->terminal_tgo_min_s);
            kp = fmax(kp, 6.0 / (tgo_s * tgo_s));
            kd = fmax(kd, 4.0 / tgo_s);
        }
        const double acc_corr_mps2 = (kp * (alt_ref_m - in->alt_m)) + (kd * (vz_ref_mps - in->vz_mps));
        const double dmax_rad = cfg->dpitch_max_deg / FSW_DEG_PER_RAD;
        const double dpitch_rad = fmin(fmax(acc_corr_mps2 / acc_thrust_mps2, -dmax_rad), dmax_rad);
        const double pitch_rad = pitch_nom_rad + dpitch_rad;

        /* Thrust opposes the horizontal velocity, raised by the pitch angle toward local up. */
        vec3_t back_mci;
        if (!vec3_unit(vec3_scale(in->vh_mci_mps, -1.0), cfg->min_hspeed_mps, &back_mci)) {
            back_mci = vec3_make(0.0, 0.0, 0.0); /* no horizontal motion left: thrust straight up */
        }
        vec3_t dir = vec3_add(vec3_scale(back_mci, cos(pitch_rad)), vec3_scale(in->up_mci, sin(pitch_rad)));
        dir = vec3_add(dir, vec3_scale(in->lat_acc_mci_mps2, 1.0 / acc_thrust_mps2)); /* targeting's crossrange */
        ok = vec3_unit(dir, 1e-6, &dir);
        if (ok) {
            out->dir_mci = dir;
            out->thrust_N = cfg->thrust_N;
            out->pitch_deg = pitch_rad * FSW_DEG_PER_RAD;
            out->pitch_nom_deg = ref.pitch_deg;
            out->alt_ref_m = alt_ref_m;
            out->vz_ref_mps = vz_ref_mps;
            out->tgo_s = tgo_s;
        }
    }
    return ok;
}
