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

/** [s] time to the gate speed at the current rate of the speed ((thrust + gravity) along the
 *  velocity, at the table's angle). */
static double time_to_gate(const braking_config_t *cfg, const braking_input_t *in, double acc_thrust_mps2,
                           double pitch_rad)
{
    const double vh = vec3_norm(in->vh_mci_mps);
    const double dv_dt = ((acc_thrust_mps2 * ((-cos(pitch_rad) * vh) + (sin(pitch_rad) * in->vz_mps))) -
                          (in->gravity_mps2 * in->vz_mps)) / fmax(in->speed_mps, 1.0);
    return (in->speed_mps - cfg->gate_speed_mps) / fmax(-dv_dt, 0.1 * acc_thrust_mps2);
}

static bool braking_inputs_finite(const braking_input_t *in)
{
    return (isfinite(in->alt_m) != 0) && (isfinite(in->vz_mps) != 0) && (isfinite(in->speed_mps) != 0) &&
           (isfinite(in->mass_kg) != 0) && (in->mass_kg > 0.0) && vec3_is_finite(in->up_mci) &&
           (isfinite(in->radius_m) != 0) && (in->radius_m > 0.0) &&
           vec3_is_finite(in->vh_mci_mps) && (isfinite(in->gravity_mps2) != 0) && (isfinite(in->hump_m) != 0) &&
           vec3_is_finite(in->lat_acc_mci_mps2);
}

/** Weight of the entry altitude offset: 1 at entry speed, 0 at the table's end speed. */
static double offset_weight(const braking_config_t *cfg, const braking_state_t *st, double speed_mps)
{
    const double v_end = cfg->table->rows[0].speed_mps;
    const double span = st->speed_entry_mps - v_end;
    double w = 0.0;
    if (span > 1.0) {
        w = (speed_mps - v_end) / span;
    }
    return fmin(fmax(w, 0.0), 1.0);
}

/** Normalised speed of the targeting's hump: 1 at entry, 0 at the terminal segment's speed (the hump
 *  is gone before the terminal part flies to the gate). */
static double hump_weight(const braking_config_t *cfg, const braking_state_t *st, double speed_mps)
{
    const double span = st->speed_entry_mps - cfg->terminal_speed_mps;
    double q = 0.0;
    if (span > 1.0) {
        q = (speed_mps - cfg->terminal_speed_mps) / span;
    }
    return fmin(fmax(q, 0.0), 1.0);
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
        const double s_w = offset_weight(cfg, st, in->speed_mps);
        const double q = hump_weight(cfg, st, in->speed_mps);
        const double alt_ref_m = ref.alt_m + (st->alt_offset_m * s_w) + (in->hump_m * 4.0 * q * (1.0 - q));
        double kp = w * w;                   /* [1/s^2] */
        double kd = 2.0 * cfg->loop_zeta * w; /* [1/s] */
        double tgo_s = 0.0;
        if (in->speed_mps < cfg->terminal_speed_mps) {
            /* Terminal segment: the gains of the law that zeroes the reference error at the gate. */
            tgo_s = fmax(time_to_gate(cfg, in, acc_thrust_mps2, ref.pitch_deg / FSW_DEG_PER_RAD), cfg->terminal_tgo_min_s);
            kp = fmax(kp, 6.0 / (tgo_s * tgo_s));
            kd = fmax(kd, 4.0 / tgo_s);
        }
        const double acc_corr_mps2 = (kp * (alt_ref_m - in->alt_m)) + (kd * (ref.vz_mps - in->vz_mps));
        const double dmax_rad = cfg->dpitch_max_deg / FSW_DEG_PER_RAD;
        const double dpitch_rad = fmin(fmax(acc_corr_mps2 / acc_thrust_mps2, -dmax_rad), dmax_rad);
        const double pitch_rad = (ref.pitch_deg / FSW_DEG_PER_RAD) + dpitch_rad;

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
            out->vz_ref_mps = ref.vz_mps;
            out->tgo_s = tgo_s;
        }
    }
    return ok;
}
