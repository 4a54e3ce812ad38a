/**
 * @file nav_filter.c
 * @brief The navigation from the raw sensors (see nav_filter.h).
 */
#include "fsw/nav_filter.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

void nav_filter_config_default(nav_filter_config_t *cfg)
{
    const double deg = 3.14159265358979323846 / 180.0;
    const double s20 = 0.34202014332566873; /* sin 20 deg */
    const double c20 = 0.93969262078590838; /* cos 20 deg */
    const double h = 0.70710678118654752;   /* cos 45 deg = sin 45 deg */
    eskf_config_default(&cfg->eskf);
    /* The plant's sensors (sil/sensor_config.hpp, docs/sensors.md); the harness checks they agree. */
    /* omega_moon_radps: eskf_config_default's; fsw_step flies the upload's moon_rotation_radps (param 107) */
    cfg->range_beam_b[0] = vec3_make(0.93969262078590838, 0.0, -0.34202014332566873); /* 70 deg from -z_B to +x_B */
    cfg->range_beam_b[1] = vec3_make(0.0, 0.0, -1.0);                                 /* -z_B */
    cfg->eskf.range_beam_b = cfg->range_beam_b[0];
    /* 4 beams on a 20 deg cone about -z_B at azimuths 45 + k 90 deg from y_B toward x_B */
    cfg->eskf.beam_b[0] = vec3_make(s20 * h, s20 * h, -c20);
    cfg->eskf.beam_b[1] = vec3_make(s20 * h, -s20 * h, -c20);
    cfg->eskf.beam_b[2] = vec3_make(-s20 * h, -s20 * h, -c20);
    cfg->eskf.beam_b[3] = vec3_make(-s20 * h, s20 * h, -c20);
    cfg->eskf.vel_scale_sigma_frac = 5e-4; /* the plant's per-beam scale factor, 1-sigma */
    /* The accelerometer z scale factor (100 ppm, HG9900) is a turn-on constant: over main braking it
     * integrates to 100e-6 x 1700 m/s = 0.17 m/s; it is a state (ESKF_ISA). The misalignment left as
     * noise (accel_sf_frac) is a turn-on constant too: a correlation time of the braking's length. */
    cfg->eskf.accel_sf_tau_s = 400.0;
    /* The plant's IMU (sil/sensor_config.hpp ImuConfig, docs/sensors.md "IMU": HG9900 and project
     * values), not the class figures of eskf_config_default: with those the filter was pessimistic
     * on flat ground (campaign NEES 2.7 of 6). */
    cfg->eskf.vrw_mps_rts = 9.81e-5;         /* 10 ug/sqrt(Hz) */
    cfg->eskf.arw_rad_rts = 5.8178e-7;       /* 0.002 deg/sqrt(h) */
    cfg->eskf.ba_sigma0_mps2 = 2.4517e-4;    /* 25 ug turn-on */
    cfg->eskf.bg_sigma0_radps = 1.6968e-8;   /* 0.0035 deg/h turn-on */
    cfg->eskf.ba_rw_mps2_rts = 8.2e-7;       /* 5 ug in 1 h */
    cfg->eskf.bg_rw_radps_rts = 8.1e-11;     /* 0.001 deg/h in 1 h */
    cfg->eskf.accel_sfz_sigma0 = 100e-6;     /* 100 ppm turn-on, estimated on z */
    cfg->eskf.accel_sf_frac = 28e-6;         /* misalignment 20 urad on each of the 2 axes across the thrust */
    cfg->agl_max_off_nadir_rad = 30.0 * deg; /* design: the beam sees the ground within 0.58 h of below */
    cfg->agl_jump_max_m = 20.0;              /* design: 10 sigma of the range at 2 km; the craters' relief under way */
    cfg->terrain_gain = 0.02;                /* design: 1 s low-pass at 50 Hz: 2 m of range noise at 2 km -> 0.2 m */
    cfg->relief_learn_len_m = 10000.0;       /* design: ~10 s of main braking's ground track (~100 crater lengths) */
    cfg->relief_corr_len_m = 100.0;          /* design: docs/navigation.md "Relief" (crater floors and rims) */
    cfg->relief_corr_max = 2500.0;           /* design: 50 s of correlation at 25 Hz fusion: over the same ground (the final descent) the relief is a bias */
    cfg->init_max_age_s = 0.1;               /* design: 5 steps; the uplink is not propagated without the IMU */
    cfg->imu_hold_max = 5u;                  /* design: 0.1 s on a held sample (the eskf's max_age_s) */
    cfg->cov_every = 2u;                     /* design: 25 Hz covariance and fusion, docs/navigation.md "Cost" */
}

bool nav_filter_config_validate(const nav_filter_config_t *cfg)
{
    bool ok = eskf_config_validate(&cfg->eskf) && (isfinite(cfg->agl_max_off_nadir_rad) != 0) &&
              (cfg->agl_max_off_nadir_rad > 0.0) && (cfg->agl_max_off_nadir_rad < 1.5) &&
              (isfinite(cfg->init_max_age_s) != 0) && (cfg->init_max_age_s >= 0.0) &&
              (isfinite(cfg->agl_jump_max_m) != 0) && (cfg->agl_jump_max_m > 0.0) &&
              (isfinite(cfg->terrain_gain) != 0) && (cfg->terrain_gain > 0.0) && (cfg->terrain_gain <= 1.0) &&
              (isfinite(cfg->relief_learn_len_m) != 0) && (cfg->relief_learn_len_m > 0.0) &&
              (isfinite(cfg->relief_corr_len_m) != 0) && (cfg->relief_corr_len_m > 0.0) &&
              (isfinite(cfg->relief_corr_max) != 0) && (cfg->relief_corr_max >= 1.0) &&
              (cfg->cov_every >= 1u) && (cfg->cov_every <= 5u);
    for (uint32_t i = 0u; i < FSW_RANGE_BEAMS; i++) {
        ok = ok && vec3_is_finite(cfg->range_beam_b[i]) && (fabs(vec3_norm(cfg->range_beam_b[i]) - 1.0) <= 1e-9);
    }
    return ok;
}

void nav_filter_reset(nav_filter_state_t *st)
{
    (void)memset(st, 0, sizeof *st);
    st->beam = FSW_RANGE_BEAMS;
}

/** The filter started from the uplink and the star attitude; false if either is not usable. */
static bool start(const eskf_config_t *ecfg, const nav_filter_config_t *cfg, nav_filter_state_t *st,
                  const fsw_raw_sensors_t *raw, const fsw_uplink_t *up, double t_s)
{
    bool ok = up->valid && raw->star_valid && (fabs(t_s - up->t_s) <= cfg->init_max_age_s) &&
              (fabs(t_s - raw->star_t_s) <= cfg->init_max_age_s);
    if (ok) {
        eskf_init_t in;
        (void)memset(&in, 0, sizeof in);
        in.t_s = t_s;
        in.r0_mci_m = up->r0_mci_m;
        in.v0_mci_mps = up->v0_mci_mps;
        for (uint32_t i = 0u; i < 6u; i++) {
            in.p0_rv[i][i] = up->p0_diag[i];
        }
        in.q0_mci_b = raw->star_q_mci_b;
        ok = eskf_init(ecfg, &st->kf, &in);
    }
    return ok;
}

/** The valid range beam closest to the local down (FSW_RANGE_BEAMS: none), and its cosine. */
static uint32_t pick_beam(const nav_filter_config_t *cfg, const ins_state_t *nom, const fsw_raw_sensors_t *raw,
                          double *cos_nadir)
{
    const vec3_t down = vec3_scale(nom->r_mci_m, -1.0 / vec3_norm(nom->r_mci_m));
    uint32_t best = FSW_RANGE_BEAMS;
    *cos_nadir = -2.0;
    for (uint32_t i = 0u; i < FSW_RANGE_BEAMS; i++) {
        const double c = vec3_dot(quat_rotate(nom->q_mci_b, cfg->range_beam_b[i]), down);
        if (raw->range_valid[i] && (c > *cos_nadir)) {
            best = i;
            *cos_nadir = c;
        }
    }
    return best;
}

/** The covariance diagonal positive and finite (eskf_step's check). */
static bool cov_diag_ok(const mat_nn_t *p)
{
    bool ok = true;
    for (uint32_t i = 0u; i < MAT_N; i++) {
        ok = ok && (isfinite(p->a[i][i]) != 0) && (p->a[i][i] > 0.0);
    }
    return ok;
}

static eskf_input_t eskf_input(const fsw_raw_sensors_t *raw, uint32_t beam, double t_s)
{
    eskf_input_t in;
    (void)memset(&in, 0, sizeof in);
    in.t_s = t_s;
    in.dv_b_mps = raw->imu_dv_b_mps;
    in.dtheta_b_rad = raw->imu_dtheta_b_rad;
    in.imu_valid = raw->imu_valid && (fabs(raw->imu_t_s - t_s) <= 1e-9);
    in.star_q_mci_b = raw->star_q_mci_b;
    in.star_t_s = raw->star_t_s;
    in.star_valid = raw->star_valid;
    in.range.valid = beam < FSW_RANGE_BEAMS;
    in.range.value = in.range.valid ? raw->range_m[beam] : 0.0;
    in.range.t_s = raw->range_t_s;
    for (uint32_t i = 0u; i < FSW_VEL_BEAMS; i++) {
        in.beam[i].value = raw->vel_mps[i];
        in.beam[i].t_s = raw->vel_t_s;
        in.beam[i].valid = raw->vel_valid[i];
    }
    return in;
}

/** The range channel's last sample was neither gated nor from an excluded or stuck channel. */
bool nav_filter_range_trusted(const eskf_state_t *kf)
{
    const eskf_channel_t *ch = &kf->ch[ESKF_CH_RANGE];
    return (!ch->excluded) && (!ch->stuck) && ((ch->status & (ESKF_CS_GATED | ESKF_CS_EXCLUDED | ESKF_CS_STUCK)) == 0u);
}

/** [m/s] the filter's horizontal speed over the rotating ground (the beam footprint's, attitude aside). */
static double ground_speed(const nav_filter_state_t *st)
{
    const vec3_t r = st->kf.nom.r_mci_m;
    const vec3_t w_x_r = vec3_make(-st->ecfg.omega_moon_radps * r.y, st->ecfg.omega_moon_radps * r.x, 0.0);
    const vec3_t v = vec3_sub(st->kf.nom.v_mci_mps, w_x_r);
    const vec3_t up = vec3_scale(r, 1.0 / vec3_norm(r));
    return vec3_norm(vec3_sub(v, vec3_scale(up, vec3_dot(v, up))));
}

/** The relief variance: the terrain offset's spread about its low-pass, less the range noise (projected),
 *  learnt over the ground track (gain per metre flown: over the same ground it keeps what it saw). */
static void relief(const nav_filter_config_t *cfg, nav_filter_state_t *st, double beam_agl_m, double off_m)
{
    const double dt_s = st->kf.nom.t_s - st->relief_t_s;
    if (st->terrain_off_valid && (dt_s > 0.0) && (dt_s < 1.0)) {
        const double d = off_m - st->terrain_off_m;
        const double n = st->ecfg.range_sigma_m + (st->ecfg.range_sigma_frac * beam_agl_m);
        const double g = (ground_speed(st) * dt_s) / cfg->relief_learn_len_m;
        st->relief_var_m2 += ((g < 1.0) ? g : 1.0) * (((d * d) - (n * n)) - st->relief_var_m2);
    }
    st->relief_t_s = st->kf.nom.t_s;
}

/** The relief as an equivalent white range variance at the fusion interval dt_s: its variance times
 *  2 tau / dt (tau = correlation length / ground speed, capped), docs/navigation.md "Relief". */
static double relief_var(const nav_filter_config_t *cfg, const nav_filter_state_t *st, double dt_s)
{
    const double vh = ground_speed(st);
    const double f_max = cfg->relief_corr_max;
    const double f = ((vh * dt_s) > ((2.0 * cfg->relief_corr_len_m) / f_max)) ? ((2.0 * cfg->relief_corr_len_m) / (vh * dt_s)) : f_max;
    const double var = (st->relief_var_m2 > 0.0) ? st->relief_var_m2 : 0.0;
    return var * ((f > 1.0) ? f : 1.0);
}

/** The height above the terrain (nav_filter.h): the beam's while the filter trusts the range, else the
 *  filter's datum altitude plus the terrain offset learnt from the trusted beam. */
static void height(const nav_filter_config_t *cfg, double datum_radius_m, nav_filter_state_t *st,
                   const fsw_raw_sensors_t *raw, double cos_nadir, nav_solution_t *out)
{
    const bool geo = out->valid && (st->beam < FSW_RANGE_BEAMS) && (cos_nadir >= cos(cfg->agl_max_off_nadir_rad));
    const double datum_alt_m = vec3_norm(out->r_mci_m) - datum_radius_m;
    out->agl_source = NAV_AGL_NONE;
    out->agl_m = 0.0;
    const double beam_agl_m = geo ? (raw->range_m[st->beam] * cos_nadir) : 0.0;
    const double off_m = beam_agl_m - datum_alt_m;
    /* an offset learnt on the other beam is of other ground: the new beam's first sample starts it again */
    st->terrain_off_valid = st->terrain_off_valid && (st->terrain_off_beam == st->beam);
    /* refused: the filter refuses the range and it jumps off the terrain learnt so far */
    const bool refused = st->terrain_off_valid && (!nav_filter_range_trusted(&st->kf)) &&
                         (!(fabs(off_m - st->terrain_off_m) <= cfg->agl_jump_max_m));
    if (geo && (!refused)) {
        out->agl_m = beam_agl_m;
        out->agl_source = NAV_AGL_BEAM;
        if (isfinite(off_m) != 0) {
            relief(cfg, st, raw->range_m[st->beam] * cos_nadir, off_m);
            const double gain = st->terrain_off_valid ? cfg->terrain_gain : 1.0;
            st->terrain_off_m += gain * (off_m - st->terrain_off_m);
            st->terrain_off_valid = true;
            st->terrain_off_beam = st->beam;
        }
    } else if (geo && st->terrain_off_valid) {
        out->agl_m = datum_alt_m + st->terrain_off_m;
        out->agl_source = NAV_AGL_FILTER;
    } else {
        /* no height above the terrain: the laws fly the datum altitude (nav.h) */
    }
    out->agl_valid = (out->agl_source != NAV_AGL_NONE) && (isfinite(out->agl_m) != 0);
}

/** Every cov_every steps, or on a star sample: the covariance to now and the updates. */
static void fuse(const nav_filter_config_t *cfg, nav_filter_state_t *st, const eskf_input_t *in)
{
    if ((st->kf.acc.n >= cfg->cov_every) || in->star_valid) {
        st->ecfg.terrain_var_m2 = relief_var(cfg, st, st->kf.acc.dt_s);
        st->ecfg.terrain_gate_var_m2 = (st->relief_var_m2 > 0.0) ? st->relief_var_m2 : 0.0;
        eskf_propagate_cov(&st->ecfg, &st->kf);
        (void)eskf_update_star(&st->ecfg, &st->kf, in->star_q_mci_b, in->star_t_s, in->star_valid);
        (void)eskf_update_range(&st->ecfg, &st->kf, &in->range);
        eskf_update_beams(&st->ecfg, &st->kf, in->beam);
        st->kf.status |= cov_diag_ok(&st->kf.p) ? 0u : ESKF_FS_COV_BAD;
    }
}

void nav_filter_step(const nav_filter_config_t *cfg, const nav_filter_moon_t *moon, nav_filter_state_t *st,
                     const fsw_raw_sensors_t *raw, const fsw_uplink_t *uplink, double t_s, nav_solution_t *out)
{
    bool ok = false;
    double cos_nadir = -2.0;
    vec3_t r_prop = st->kf.nom.r_mci_m;
    if (!st->initialised) {
        st->ecfg = cfg->eskf; /* once per start: the filter's Moon is the flight configuration's */
        st->ecfg.gm_m3ps2 = moon->gm_m3ps2;
        st->ecfg.omega_moon_radps = moon->omega_radps;
        st->ecfg.datum_radius_m = moon->datum_radius_m;
        st->initialised = start(&st->ecfg, cfg, st, raw, uplink, t_s);
        st->n_init_waits += st->initialised ? 0u : 1u;
        ok = st->initialised;
        st->beam = ok ? pick_beam(cfg, &st->kf.nom, raw, &cos_nadir) : FSW_RANGE_BEAMS;
    } else {
        st->beam = pick_beam(cfg, &st->kf.nom, raw, &cos_nadir);
        st->ecfg.range_beam_b = cfg->range_beam_b[(st->beam < FSW_RANGE_BEAMS) ? st->beam : 0u];
        const eskf_input_t in = eskf_input(raw, st->beam, t_s);
        st->imu_missing_run = in.imu_valid ? 0u : (st->imu_missing_run + ((st->imu_missing_run < UINT32_MAX) ? 1u : 0u));
        ok = eskf_propagate_nominal(&st->ecfg, &st->kf, in.t_s, in.dv_b_mps, in.dtheta_b_rad, in.imu_valid);
        if (ok) { /* eskf_step's updates, with the position correction they make */
            r_prop = st->kf.nom.r_mci_m;
            fuse(cfg, st, &in);
        }
        st->n_refused += ok ? 0u : 1u;
    }
    (void)memset(out, 0, sizeof *out);
    out->valid = ok && ((st->kf.status & ESKF_FS_COV_BAD) == 0u) && (st->imu_missing_run <= cfg->imu_hold_max);
    out->t_s = st->kf.nom.t_s;
    out->r_mci_m = st->kf.nom.r_mci_m;
    out->v_mci_mps = st->kf.nom.v_mci_mps;
    out->q_mci_b = st->kf.nom.q_mci_b;
    out->dr_update_mci_m = ok ? vec3_sub(st->kf.nom.r_mci_m, r_prop) : vec3_make(0.0, 0.0, 0.0);
    height(cfg, st->ecfg.datum_radius_m, st, raw, cos_nadir, out);
}
