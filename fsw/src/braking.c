/**
 * @file braking.c
 * @brief Main braking law (see braking.h).
 */
#include "fsw/braking.h"

#include <math.h>

#define DEG_PER_RAD (57.295779513082320876798)

void braking_reset(braking_state_t *st)
{
    st->entered = false;
    st->alt_offset_m = 0.0;
    st->speed_entry_mps = 0.0;
    st->have_terminal = false;
    st->terminal_pitch_rad = 0.0;
}

/** Terminal segment: the angle that brings the altitude to the gate when the speed gets there. */
static double terminal_pitch(const braking_config_t *cfg, braking_state_t *st, const braking_input_t *in,
                             double acc_thrust_mps2, double pitch_table_rad)
{
    /* Rate of the speed under the current angle: (thrust + gravity) along the velocity. */
    const double vh = vec3_norm(in->vh_mci_mps);
    const double p_now = st->have_terminal ? st->terminal_pitch_rad : pitch_table_rad;
    const double dv_dt = ((acc_thrust_mps2 * ((-cos(p_now) * vh) + (sin(p_now) * in->vz_mps))) -
                          (cfg->gravity_mps2 * in->vz_mps)) / fmax(in->speed_mps, 1.0);
    const double t_s = (in->speed_mps - cfg->gate_speed_mps) / fmax(-dv_dt, 0.1 * acc_thrust_mps2);
    double pitch_rad = st->terminal_pitch_rad;
    if ((t_s > cfg->terminal_tgo_min_s) || !st->have_terminal) {
        const double t = fmax(t_s, cfg->terminal_tgo_min_s);
        const double az = (2.0 * (cfg->gate_alt_m - in->alt_m - (in->vz_mps * t))) / (t * t);
        const double s = (az + cfg->gravity_mps2 - ((vh * vh) / in->radius_m)) / acc_thrust_mps2;
        pitch_rad = asin(fmin(fmax(s, -0.5), 1.0));
        st->terminal_pitch_rad = pitch_rad;
        st->have_terminal = true;
    }
    /* Blend from the table angle over the first 20 % of the segment (no step at the switch). */
    const double span = cfg->terminal_speed_mps - cfg->gate_speed_mps;
    const double w = fmin(fmax((cfg->terminal_speed_mps - in->speed_mps) / (0.2 * span), 0.0), 1.0);
    return pitch_table_rad + (w * (pitch_rad - pitch_table_rad));
}

static bool inputs_finite(const braking_input_t *in)
{
    return (isfinite(in->alt_m) != 0) && (isfinite(in->vz_mps) != 0) && (isfinite(in->speed_mps) != 0) &&
           (isfinite(in->mass_kg) != 0) && (in->mass_kg > 0.0) && vec3_is_finite(in->up_mci) &&
           (isfinite(in->radius_m) != 0) && (in->radius_m > 0.0) &&
           vec3_is_finite(in->vh_mci_mps);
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

bool braking_step(const braking_config_t *cfg, braking_state_t *st, const braking_input_t *in,
                  braking_output_t *out)
{
    btable_row_t ref;
    bool ok = inputs_finite(in) && btable_lookup(cfg->table, in->speed_mps, &ref);
    if (ok) {
        if (!st->entered) {
            st->entered = true;
            st->alt_offset_m = in->alt_m - ref.alt_m;
            st->speed_entry_mps = in->speed_mps;
        }
        const double w = cfg->loop_omega_radps;
        const double acc_thrust_mps2 = cfg->thrust_N / in->mass_kg;
        const double alt_ref_m = ref.alt_m + (st->alt_offset_m * offset_weight(cfg, st, in->speed_mps));
        const double acc_corr_mps2 =
            (w * w * (alt_ref_m - in->alt_m)) + (2.0 * cfg->loop_zeta * w * (ref.vz_mps - in->vz_mps));
        const double dmax_rad = cfg->dpitch_max_deg / DEG_PER_RAD;
        const double dpitch_rad = fmin(fmax(acc_corr_mps2 / acc_thrust_mps2, -dmax_rad), dmax_rad);
        double pitch_rad = (ref.pitch_deg / DEG_PER_RAD) + dpitch_rad;
        if (in->speed_mps < cfg->terminal_speed_mps) {
            pitch_rad = terminal_pitch(cfg, st, in, acc_thrust_mps2, pitch_rad);
        }

        /* Thrust opposes the horizontal velocity, raised by the pitch angle toward local up. */
        vec3_t back_mci;
        if (!vec3_unit(vec3_scale(in->vh_mci_mps, -1.0), cfg->min_hspeed_mps, &back_mci)) {
            back_mci = vec3_make(0.0, 0.0, 0.0); /* no horizontal motion left: thrust straight up */
        }
        vec3_t dir = vec3_add(vec3_scale(back_mci, cos(pitch_rad)), vec3_scale(in->up_mci, sin(pitch_rad)));
        ok = vec3_unit(dir, 1e-6, &dir);
        if (ok) {
            out->dir_mci = dir;
            out->thrust_N = cfg->thrust_N;
            out->pitch_deg = pitch_rad * DEG_PER_RAD;
            out->pitch_nom_deg = ref.pitch_deg;
            out->alt_ref_m = alt_ref_m;
            out->vz_ref_mps = ref.vz_mps;
        }
    }
    return ok;
}
