/**
 * @file eskf.c
 * @brief Error-state Kalman filter of the descent navigation (see eskf.h, docs/navigation.md).
 */
#include "fsw/eskf.h"

#include <math.h>
#include <string.h>

/** The transition matrix Phi = I + F dt (eskf.h), by its non-zero blocks. */
typedef struct {
    double u[3];    /**< [-] unit position (gravity gradient G = k_g (3 u u^T - I)) */
    double k_g;     /**< [1/s] GM / |r|^3 * dt */
    double f[3];    /**< [m/s] specific force (MCI) * dt: velocity from attitude is -[f x] */
    double c[3][3]; /**< [s] C_mci_b * dt: velocity from accel bias and attitude from gyro bias, negated */
    double fz[3];   /**< [m/s] C_mci_b e_z dv_z: velocity from the z scale factor, negated */
    double dt_s;    /**< [s] position from velocity */
} eskf_phi_t;

void eskf_config_default(eskf_config_t *cfg)
{
    const double deg = 3.14159265358979323846 / 180.0;
    const double arcsec = deg / 3600.0;
    const double ug = 9.80665e-6; /* [m/s^2] one micro-g */
    const double rt_h = 60.0;     /* sqrt(3600 s) */
    (void)memset(cfg, 0, sizeof *cfg);
    cfg->gm_m3ps2 = 4.9028e12;                  /* docs/sensors.md, as the flight config */
    cfg->omega_moon_radps = 2.6617e-6;          /* docs/sensors.md: sidereal rate */
    cfg->datum_radius_m = 1737013.0 - 2641.0;   /* mean radius + default site elevation (scenario) */
    cfg->dt_max_s = 0.1;                        /* 5 steps of 50 Hz */
    /* Navigation-grade IMU (Groves 2013, Principles of GNSS, Inertial and Multisensor Integrated
     * Navigation Systems, 2nd ed., sec. 4.4, aviation/navigation grade; the values of issue 12). */
    cfg->vrw_mps_rts = 0.02 / rt_h;             /* 0.02 m/s/sqrt(h) */
    cfg->arw_rad_rts = (0.005 * deg) / rt_h;    /* 0.005 deg/sqrt(h) */
    cfg->ba_sigma0_mps2 = 50.0 * ug;            /* 50 ug turn-on bias */
    cfg->bg_sigma0_radps = (0.01 * deg) / 3600.0; /* 0.01 deg/h */
    cfg->ba_rw_mps2_rts = (10.0 * ug) / sqrt(600.0);               /* 10 ug over a 600 s descent */
    cfg->bg_rw_radps_rts = ((0.003 * deg) / 3600.0) / sqrt(600.0); /* 0.003 deg/h over 600 s */
    cfg->accel_sf_frac = 30e-6;                 /* misalignment 20 urad per off-diagonal, 2 axes (docs/sensors.md) */
    cfg->accel_sf_tau_s = 10.0;
    cfg->accel_sfz_sigma0 = 100e-6;             /* scale factor 100 ppm (docs/sensors.md, HG9900), estimated on z */
    cfg->imu_dv_max_mps = 0.5;                  /* 25 m/s^2 over 20 ms: 4x the engine's most */
    cfg->imu_dth_max_rad = 0.02;                /* 57 deg/s over 20 ms */
    cfg->imu_hold_sigma_frac = 0.5;             /* a held sample: the thrust may change 7500 -> 1500 N, the axis 10 deg/s */
    cfg->star_sigma_rad = 10.0 * arcsec;        /* docs/sensors.md: 10 arcsec per axis */
    cfg->range_beam_b = vec3_make(0.70710678118654752, 0.0, -0.70710678118654752);
    cfg->range_sigma_m = 0.1;                   /* docs/sensors.md: 0.1 m + 0.1 % of range */
    cfg->range_sigma_frac = 1e-3;
    cfg->range_bias_sigma_m = 0.0;              /* docs/sensors.md: the plant has none by default */
    cfg->terrain_sigma_m = 0.2;                 /* the selected site is flat to ~0.2 m */
    cfg->terrain_sigma_frac = 2e-3;             /* 30 m of relief seen from 15 km (mare) */
    cfg->terrain_var_m2 = 0.0;                  /* none known: nav_filter.c sets the relief it measures */
    cfg->terrain_gate_var_m2 = 0.0;
    cfg->range_min_m = 1.0;                     /* docs/sensors.md */
    cfg->range_max_m = 20000.0;
    cfg->range_incidence_max_rad = 70.0 * deg;
    cfg->beam_b[0] = vec3_make(0.0, 0.34202014332566873, -0.93969262078590838);
    cfg->beam_b[1] = vec3_make(0.0, -0.34202014332566873, -0.93969262078590838);
    cfg->beam_b[2] = vec3_make(0.34202014332566873, 0.0, -0.93969262078590838);
    cfg->beam_b[3] = vec3_make(-0.34202014332566873, 0.0, -0.93969262078590838);
    cfg->vel_sigma_mps = 0.02;                  /* docs/sensors.md: 0.02 m/s + 0.1 % */
    cfg->vel_sigma_frac = 1e-3;
    cfg->vel_scale_sigma_frac = 5e-4;           /* the plant's per-beam turn-on scale factor (docs/sensors.md) */
    cfg->gate_chi2 = 10.828;                    /* 99.9 % point of chi-square, 1 dof */
    cfg->max_age_s = 0.1;
    cfg->exclude_after = 10u;                   /* 0.2 s of refusals at 50 Hz */
    cfg->readmit_after = 25u;                   /* 0.5 s of agreement */
    cfg->stuck_after = 10u;
    cfg->stuck_tol = 1e-9;
    cfg->stuck_change_sigma = 3.0;
    cfg->vel_jump_beams = 3u;                   /* 3 of 4 beams disagree together: the state is wrong */
    cfg->vel_jump_gain = 9.0;                   /* (3 y)^2: a beam 20 deg off the axis sees 0.34 of a lateral error */
}

static bool eskf_pos(double x) { return (isfinite(x) != 0) && (x > 0.0); }

static bool eskf_nonneg(double x) { return (isfinite(x) != 0) && (x >= 0.0); }

static bool eskf_unit_ok(vec3_t u) { return vec3_is_finite(u) && (fabs(vec3_norm(u) - 1.0) <= 1e-9); }

static bool eskf_config_noise_ok(const eskf_config_t *c)
{
    return eskf_pos(c->vrw_mps_rts) && eskf_pos(c->arw_rad_rts) && eskf_pos(c->ba_rw_mps2_rts) &&
           eskf_pos(c->bg_rw_radps_rts) && eskf_pos(c->ba_sigma0_mps2) && eskf_pos(c->bg_sigma0_radps) &&
           eskf_nonneg(c->accel_sf_frac) && eskf_nonneg(c->accel_sf_tau_s) && eskf_pos(c->accel_sfz_sigma0) &&
           eskf_pos(c->star_sigma_rad) &&
           eskf_pos(c->range_sigma_m) && eskf_nonneg(c->range_sigma_frac) && eskf_nonneg(c->range_bias_sigma_m) &&
           eskf_nonneg(c->terrain_sigma_m) && eskf_nonneg(c->terrain_sigma_frac) && eskf_nonneg(c->terrain_var_m2) && eskf_nonneg(c->terrain_gate_var_m2) && (c->terrain_gate_var_m2 <= c->terrain_var_m2) && eskf_pos(c->vel_sigma_mps) &&
           eskf_nonneg(c->vel_sigma_frac) && eskf_pos(c->vel_scale_sigma_frac) &&
           eskf_nonneg(c->imu_hold_sigma_frac) && (c->imu_hold_sigma_frac <= 10.0);
}

bool eskf_config_validate(const eskf_config_t *cfg)
{
    bool ok = eskf_pos(cfg->gm_m3ps2) && (isfinite(cfg->omega_moon_radps) != 0) && eskf_pos(cfg->datum_radius_m) &&
              eskf_pos(cfg->dt_max_s) && eskf_config_noise_ok(cfg) && eskf_pos(cfg->imu_dv_max_mps) &&
              eskf_pos(cfg->imu_dth_max_rad) && eskf_unit_ok(cfg->range_beam_b) && eskf_nonneg(cfg->range_min_m) &&
              eskf_pos(cfg->range_max_m) && (cfg->range_max_m > cfg->range_min_m) &&
              eskf_pos(cfg->range_incidence_max_rad) && (cfg->range_incidence_max_rad < 1.5) &&
              eskf_pos(cfg->gate_chi2) && eskf_pos(cfg->max_age_s) && (cfg->exclude_after > 0u) &&
              (cfg->readmit_after > 0u) && (cfg->stuck_after > 1u) && eskf_nonneg(cfg->stuck_tol) &&
              eskf_nonneg(cfg->stuck_change_sigma) && (cfg->vel_jump_beams >= 2u) && eskf_pos(cfg->vel_jump_gain);
    for (size_t i = 0u; i < ESKF_BEAMS; i++) {
        ok = ok && eskf_unit_ok(cfg->beam_b[i]);
    }
    return ok;
}

static void eskf_channels_clear(eskf_state_t *st)
{
    for (size_t c = 0u; c < ESKF_CHANNELS; c++) {
        (void)memset(&st->ch[c], 0, sizeof st->ch[c]);
    }
}

static bool eskf_p0_ok(const mat_nn_t *p)
{
    mat_nn_t l;
    bool sym = true;
    for (size_t i = 0u; i < MAT_N; i++) {
        for (size_t j = 0u; j < MAT_N; j++) {
            sym = sym && (isfinite(p->a[i][j]) != 0) && (p->a[i][j] == p->a[j][i]);
        }
    }
    return sym && mat_nn_cholesky(p, MAT_N, &l);
}

bool eskf_init(const eskf_config_t *cfg, eskf_state_t *st, const eskf_init_t *in)
{
    const double s_th2 = cfg->star_sigma_rad * cfg->star_sigma_rad;
    const double s_ba2 = cfg->ba_sigma0_mps2 * cfg->ba_sigma0_mps2;
    const double s_bg2 = cfg->bg_sigma0_radps * cfg->bg_sigma0_radps;
    const double s_sv2 = cfg->vel_scale_sigma_frac * cfg->vel_scale_sigma_frac;
    quat_t q0 = quat_identity();
    (void)memset(st, 0, sizeof *st);
    bool ok = eskf_config_validate(cfg) && (isfinite(in->t_s) != 0) && vec3_is_finite(in->r0_mci_m) &&
              vec3_is_finite(in->v0_mci_mps) && (vec3_norm(in->r0_mci_m) > 1.0) && quat_normalise(in->q0_mci_b, &q0);
    if (ok) {
        st->nom.r_mci_m = in->r0_mci_m;
        st->nom.v_mci_mps = in->v0_mci_mps;
        st->nom.q_mci_b = q0;
        st->nom.ba_b_mps2 = vec3_make(0.0, 0.0, 0.0);
        st->nom.bg_b_radps = vec3_make(0.0, 0.0, 0.0);
        st->nom.t_s = in->t_s;
        mat_nn_zero(&st->p);
        for (size_t i = 0u; i < 6u; i++) {
            for (size_t j = 0u; j < 6u; j++) {
                st->p.a[i][j] = in->p0_rv[i][j];
            }
        }
        for (size_t i = 0u; i < 3u; i++) {
            st->p.a[ESKF_ITH + i][ESKF_ITH + i] = s_th2;
            st->p.a[ESKF_IBA + i][ESKF_IBA + i] = s_ba2;
            st->p.a[ESKF_IBG + i][ESKF_IBG + i] = s_bg2;
        }
        for (size_t i = 0u; i < ESKF_BEAMS; i++) {
            st->p.a[ESKF_ISV + i][ESKF_ISV + i] = s_sv2;
        }
        st->p.a[ESKF_ISA][ESKF_ISA] = cfg->accel_sfz_sigma0 * cfg->accel_sfz_sigma0;
        ok = eskf_p0_ok(&st->p);
    }
    eskf_channels_clear(st);
    st->status = ok ? ESKF_FS_INIT : 0u;
    return ok;
}

bool eskf_reset(const eskf_config_t *cfg, eskf_state_t *st, const eskf_init_t *in)
{
    const uint32_t resets = st->n_resets + 1u;
    const bool ok = eskf_init(cfg, st, in);
    st->n_resets = resets;
    return ok;
}

void eskf_inject(ins_state_t *nom, const double dx[MAT_N])
{
    quat_t q = quat_mul(quat_from_rotvec(vec3_make(dx[ESKF_ITH], dx[ESKF_ITH + 1u], dx[ESKF_ITH + 2u])), nom->q_mci_b);
    nom->r_mci_m = vec3_add(nom->r_mci_m, vec3_make(dx[ESKF_IR], dx[ESKF_IR + 1u], dx[ESKF_IR + 2u]));
    nom->v_mci_mps = vec3_add(nom->v_mci_mps, vec3_make(dx[ESKF_IV], dx[ESKF_IV + 1u], dx[ESKF_IV + 2u]));
    if (quat_normalise(q, &q)) {
        nom->q_mci_b = q;
    }
    nom->ba_b_mps2 = vec3_add(nom->ba_b_mps2, vec3_make(dx[ESKF_IBA], dx[ESKF_IBA + 1u], dx[ESKF_IBA + 2u]));
    nom->bg_b_radps = vec3_add(nom->bg_b_radps, vec3_make(dx[ESKF_IBG], dx[ESKF_IBG + 1u], dx[ESKF_IBG + 2u]));
}

/* ---------------------------------------------------------------- covariance propagation */

/** x = Phi x in place for one 15-vector (a column or a row of P); the bias entries do not change. */
static void eskf_phi_vec(const eskf_phi_t *phi, double x[MAT_N])
{
    const double ur = (phi->u[0] * x[ESKF_IR]) + (phi->u[1] * x[ESKF_IR + 1u]) + (phi->u[2] * x[ESKF_IR + 2u]);
    const double *xt = &x[ESKF_ITH];
    const double fxt[3] = {(phi->f[1] * xt[2]) - (phi->f[2] * xt[1]), (phi->f[2] * xt[0]) - (phi->f[0] * xt[2]),
                           (phi->f[0] * xt[1]) - (phi->f[1] * xt[0])};
    double y[ESKF_IBA];
    for (size_t i = 0u; i < 3u; i++) {
        const double ca = (phi->c[i][0] * x[ESKF_IBA]) + (phi->c[i][1] * x[ESKF_IBA + 1u]) +
                          (phi->c[i][2] * x[ESKF_IBA + 2u]);
        const double cg = (phi->c[i][0] * x[ESKF_IBG]) + (phi->c[i][1] * x[ESKF_IBG + 1u]) +
                          (phi->c[i][2] * x[ESKF_IBG + 2u]);
        const double gr = phi->k_g * ((3.0 * phi->u[i] * ur) - x[ESKF_IR + i]);
        y[ESKF_IR + i] = x[ESKF_IR + i] + (phi->dt_s * x[ESKF_IV + i]);
        y[ESKF_IV + i] = (((x[ESKF_IV + i] + gr) - fxt[i]) - ca) - (phi->fz[i] * x[ESKF_ISA]);
        y[ESKF_ITH + i] = x[ESKF_ITH + i] - cg;
    }
    for (size_t i = 0u; i < ESKF_IBA; i++) {
        x[i] = y[i];
    }
}

/**
 * p = Phi p Phi^T in place, p exactly symmetric on entry. Phi changes the rows of r, v, theta only
 * (0 .. ESKF_IBA-1), so: B = Phi p on every column (rows 0..8 change); the bias rows of B Phi^T are
 * Phi applied to the bias rows of p, which are the bias columns already transformed (p symmetric: the
 * same numbers, the same operations), so they are mirrored instead of computed again; Phi on rows
 * 0..8 of B; the 9x9 block is symmetrised (its two halves are formed by different operations) and
 * the bias block is untouched (already symmetric). The result is bit for bit that of applying Phi
 * to all 19 rows and symmetrising the whole matrix, with 28 applications of Phi instead of 38.
 */
static void eskf_phi_both(mat_nn_t *p, const eskf_phi_t *phi)
{
    double x[MAT_N];
    for (size_t j = 0u; j < MAT_N; j++) {
        for (size_t i = 0u; i < MAT_N; i++) {
            x[i] = p->a[i][j];
        }
        eskf_phi_vec(phi, x);
        for (size_t i = 0u; i < ESKF_IBA; i++) {
            p->a[i][j] = x[i];
        }
    }
    for (size_t i = 0u; i < ESKF_IBA; i++) {
        eskf_phi_vec(phi, p->a[i]);
    }
    for (size_t i = 0u; i < ESKF_IBA; i++) {
        for (size_t j = i + 1u; j < ESKF_IBA; j++) {
            const double avg = 0.5 * (p->a[i][j] + p->a[j][i]);
            p->a[i][j] = avg;
            p->a[j][i] = avg;
        }
        for (size_t j = ESKF_IBA; j < MAT_N; j++) {
            p->a[j][i] = p->a[i][j];
        }
    }
}

/** Phi of the accumulated interval: its sums, the gravity gradient at the current position. */
static void eskf_make_phi(const eskf_config_t *cfg, const ins_state_t *nom, const eskf_cov_acc_t *acc,
                          eskf_phi_t *phi)
{
    const double rn = vec3_norm(nom->r_mci_m);
    phi->k_g = (cfg->gm_m3ps2 / (rn * rn * rn)) * acc->dt_s;
    phi->u[0] = nom->r_mci_m.x / rn;
    phi->u[1] = nom->r_mci_m.y / rn;
    phi->u[2] = nom->r_mci_m.z / rn;
    for (size_t i = 0u; i < 3u; i++) {
        phi->f[i] = acc->f_dt_mps[i];
        phi->fz[i] = acc->fz_dt_mps[i];
        for (size_t j = 0u; j < 3u; j++) {
            phi->c[i][j] = acc->c_dt_s[i][j];
        }
    }
    phi->dt_s = acc->dt_s;
}

/** One IMU step into the accumulator: its transition terms and its white process noise (isotropic,
 *  so diagonal in MCI). */
static void eskf_acc_step(const eskf_config_t *cfg, eskf_cov_acc_t *acc, const ins_aux_t *aux, double dv_z_mps)
{
    const double sf = cfg->accel_sf_frac * vec3_norm(aux->f_mci_mps2);
    const double f[3] = {aux->f_mci_mps2.x, aux->f_mci_mps2.y, aux->f_mci_mps2.z};
    acc->n += 1u;
    acc->dt_s += aux->dt_s;
    for (size_t i = 0u; i < 3u; i++) {
        acc->f_dt_mps[i] += f[i] * aux->dt_s;
        acc->fz_dt_mps[i] += aux->c_mci_b.a[i][2] * dv_z_mps;
        for (size_t j = 0u; j < 3u; j++) {
            acc->c_dt_s[i][j] += aux->c_mci_b.a[i][j] * aux->dt_s;
        }
    }
    acc->q_v += ((cfg->vrw_mps_rts * cfg->vrw_mps_rts) + (sf * sf * cfg->accel_sf_tau_s)) * aux->dt_s;
    acc->q_th += cfg->arw_rad_rts * cfg->arw_rad_rts * aux->dt_s;
    acc->q_ba += cfg->ba_rw_mps2_rts * cfg->ba_rw_mps2_rts * aux->dt_s;
    acc->q_bg += cfg->bg_rw_radps_rts * cfg->bg_rw_radps_rts * aux->dt_s;
}

/**
 * A held IMU sample (eskf_propagate) is not the motion of the step: its error is systematic over a
 * run of held steps (the engine's thrust and axis keep changing), so its 1-sigma grows linearly,
 * sigma_n = frac |held| n, in velocity and attitude: the variance grows by (frac |held|)^2 (2n - 1)
 * on step n. Without it the covariance stays that of a measured IMU and the sensors that come back
 * after an outage are gated out against an estimate that is off (3 s in fast adjustment: 0.56 m/s
 * against a 3-sigma of 0.19).
 */
static void eskf_acc_held(const eskf_config_t *cfg, eskf_state_t *st)
{
    if (st->imu_held_run > 0u) {
        const double n2 = (2.0 * (double)st->imu_held_run) - 1.0;
        const double sv = cfg->imu_hold_sigma_frac * vec3_norm(st->dv_hold_b_mps);
        const double sth = cfg->imu_hold_sigma_frac * vec3_norm(st->dth_hold_b_rad);
        st->acc.q_v_held += sv * sv * n2;
        st->acc.q_th_held += sth * sth * n2;
    }
}

/** The accumulated process noise onto the diagonal (white noise first, then the held samples'). */
static void eskf_add_q(mat_nn_t *p, const eskf_cov_acc_t *acc)
{
    for (size_t i = 0u; i < 3u; i++) {
        p->a[ESKF_IV + i][ESKF_IV + i] += acc->q_v;
        p->a[ESKF_ITH + i][ESKF_ITH + i] += acc->q_th;
        p->a[ESKF_IBA + i][ESKF_IBA + i] += acc->q_ba;
        p->a[ESKF_IBG + i][ESKF_IBG + i] += acc->q_bg;
    }
    if ((acc->q_v_held != 0.0) || (acc->q_th_held != 0.0)) {
        for (size_t i = 0u; i < 3u; i++) {
            p->a[ESKF_IV + i][ESKF_IV + i] += acc->q_v_held;
            p->a[ESKF_ITH + i][ESKF_ITH + i] += acc->q_th_held;
        }
    }
}

static bool eskf_cov_ok(const mat_nn_t *p)
{
    bool ok = true;
    for (size_t i = 0u; i < MAT_N; i++) {
        ok = ok && (isfinite(p->a[i][i]) != 0) && (p->a[i][i] > 0.0);
    }
    return ok;
}

static bool eskf_imu_ok(const eskf_config_t *cfg, vec3_t dv_b_mps, vec3_t dtheta_b_rad, bool imu_valid)
{
    return imu_valid && vec3_is_finite(dv_b_mps) && vec3_is_finite(dtheta_b_rad) &&
           (vec3_norm(dv_b_mps) <= cfg->imu_dv_max_mps) && (vec3_norm(dtheta_b_rad) <= cfg->imu_dth_max_rad);
}

bool eskf_propagate_nominal(const eskf_config_t *cfg, eskf_state_t *st, double t_s, vec3_t dv_b_mps,
                            vec3_t dtheta_b_rad, bool imu_valid)
{
    const bool imu_ok = eskf_imu_ok(cfg, dv_b_mps, dtheta_b_rad, imu_valid);
    ins_config_t icfg;
    ins_aux_t aux;
    icfg.gm_m3ps2 = cfg->gm_m3ps2;
    icfg.dt_max_s = cfg->dt_max_s;
    st->status &= ~(ESKF_FS_IMU_HELD | ESKF_FS_TIME | ESKF_FS_VEL_WIDENED);
    if (imu_ok) {
        st->dv_hold_b_mps = dv_b_mps;
        st->dth_hold_b_rad = dtheta_b_rad;
        st->imu_held_run = 0u;
    } else {
        st->status |= ESKF_FS_IMU_HELD;
        st->n_imu_held += 1u;
        st->imu_held_run = (st->imu_held_run < 1000000u) ? (st->imu_held_run + 1u) : st->imu_held_run;
    }
    /* the z scale factor removed: dv_z measured = (1 + s) dv_z */
    const vec3_t dv = vec3_make(st->dv_hold_b_mps.x, st->dv_hold_b_mps.y, st->dv_hold_b_mps.z / (1.0 + st->accel_sfz));
    const bool ok = ((st->status & ESKF_FS_INIT) != 0u) &&
                    ins_propagate(&icfg, &st->nom, dv, st->dth_hold_b_rad, t_s - st->nom.t_s, &aux);
    if (ok) {
        st->nom.t_s = t_s; /* the filter's clock is the step's, not a sum of increments */
        st->a_mci_mps2 = aux.a_mci_mps2;
        eskf_acc_step(cfg, &st->acc, &aux, dv.z);
        eskf_acc_held(cfg, st);
    } else {
        st->status |= ESKF_FS_TIME;
        st->n_time_refused += 1u;
    }
    return ok;
}

void eskf_propagate_cov(const eskf_config_t *cfg, eskf_state_t *st)
{
    if (st->acc.n > 0u) {
        eskf_phi_t phi;
        eskf_make_phi(cfg, &st->nom, &st->acc, &phi);
        eskf_phi_both(&st->p, &phi);
        eskf_add_q(&st->p, &st->acc);
        (void)memset(&st->acc, 0, sizeof st->acc);
        if (!eskf_cov_ok(&st->p)) {
            st->status |= ESKF_FS_COV_BAD;
        }
    }
}

bool eskf_propagate(const eskf_config_t *cfg, eskf_state_t *st, double t_s, vec3_t dv_b_mps, vec3_t dtheta_b_rad,
                    bool imu_valid)
{
    const bool ok = eskf_propagate_nominal(cfg, st, t_s, dv_b_mps, dtheta_b_rad, imu_valid);
    if (ok) {
        eskf_propagate_cov(cfg, st);
    }
    return ok;
}

/* ---------------------------------------------------------------- measurement models */

/** h[i0 .. i0+2] = v. */
static void eskf_put3(double h[MAT_N], size_t i0, vec3_t v)
{
    h[i0] = v.x;
    h[i0 + 1u] = v.y;
    h[i0 + 2u] = v.z;
}

bool eskf_h_range(const eskf_config_t *cfg, const ins_state_t *nom, double *rho_m, double *cos_inc, double h[MAT_N])
{
    const vec3_t u = quat_rotate(nom->q_mci_b, cfg->range_beam_b);
    const vec3_t r = nom->r_mci_m;
    const double b = vec3_dot(r, u);
    const double c = vec3_dot(r, r) - (cfg->datum_radius_m * cfg->datum_radius_m);
    const double disc = (b * b) - c;
    const bool ok = (c > 0.0) && (b < 0.0) && (disc > 0.0);
    for (size_t i = 0u; i < MAT_N; i++) {
        h[i] = 0.0;
    }
    if (ok) {
        const double rho = -b - sqrt(disc);
        const vec3_t p = vec3_add(r, vec3_scale(u, rho));
        const double pu = vec3_dot(p, u); /* < 0: the beam enters the sphere */
        const vec3_t h_r = vec3_scale(p, -1.0 / pu);
        const vec3_t h_th = vec3_scale(vec3_cross(u, p), -rho / pu);
        eskf_put3(h, ESKF_IR, h_r);
        eskf_put3(h, ESKF_ITH, h_th);
        *rho_m = rho;
        *cos_inc = -pu / vec3_norm(p);
    }
    return ok;
}

void eskf_h_beam(const eskf_config_t *cfg, const ins_state_t *nom, vec3_t e_b, double *m_mps, double h[MAT_N])
{
    const vec3_t e = quat_rotate(nom->q_mci_b, e_b);
    const vec3_t w = vec3_make(0.0, 0.0, cfg->omega_moon_radps);
    const vec3_t v_rel = vec3_sub(nom->v_mci_mps, vec3_cross(w, nom->r_mci_m));
    const vec3_t h_r = vec3_cross(w, e);
    const vec3_t h_th = vec3_cross(e, v_rel);
    for (size_t i = 0u; i < MAT_N; i++) {
        h[i] = 0.0;
    }
    eskf_put3(h, ESKF_IR, h_r);
    eskf_put3(h, ESKF_IV, e);
    eskf_put3(h, ESKF_ITH, h_th);
    *m_mps = vec3_dot(e, v_rel);
}

void eskf_h_beam_scaled(const eskf_config_t *cfg, const ins_state_t *nom, double sf, uint32_t beam, double *m_mps,
                        double h[MAT_N])
{
    /* m = (1 + s) e.(v - w x r): the scale factor is a state (a turn-on constant of each beam; as
     * white noise it averaged down over 4 beams at 50 Hz and the filter became overconfident) */
    const double g = 1.0 + sf;
    double m0 = 0.0;
    eskf_h_beam(cfg, nom, cfg->beam_b[(beam < ESKF_BEAMS) ? beam : 0u], &m0, h);
    for (size_t j = 0u; j < ESKF_ISV; j++) {
        h[j] *= g;
    }
    h[ESKF_ISV + ((beam < ESKF_BEAMS) ? beam : 0u)] = m0;
    *m_mps = g * m0;
}

vec3_t eskf_star_residual(const ins_state_t *nom, quat_t q_meas)
{
    return quat_to_rotvec(quat_mul(q_meas, quat_conj(nom->q_mci_b)));
}

/* ---------------------------------------------------------------- channels: time, stuck, gate */

/** Time checks of one measurement; on success *age_s is the filter time minus its time tag. */
static bool eskf_time_ok(const eskf_config_t *cfg, const eskf_state_t *st, eskf_channel_t *ch, double t_s,
                         double *age_s)
{
    const double age = st->nom.t_s - t_s;
    bool ok = false;
    if ((isfinite(t_s) != 0) && (age > cfg->max_age_s)) {
        ch->status |= ESKF_CS_STALE;
        ch->n_stale += 1u;
    } else if ((isfinite(t_s) == 0) || (age < -1e-9) || (ch->has_last && (t_s <= ch->last_t_s))) {
        ch->status |= ESKF_CS_ORDER;
        ch->n_order += 1u;
    } else {
        ch->last_t_s = t_s;
        ch->has_last = true;
        *age_s = (age > 0.0) ? age : 0.0;
        ok = true;
    }
    return ok;
}

/** The nominal state extrapolated back by age_s (constant acceleration; attitude kept). */
static void eskf_nominal_at(const eskf_state_t *st, double age_s, ins_state_t *out)
{
    *out = st->nom;
    out->r_mci_m = vec3_add(vec3_sub(st->nom.r_mci_m, vec3_scale(st->nom.v_mci_mps, age_s)),
                            vec3_scale(st->a_mci_mps2, 0.5 * age_s * age_s));
    out->v_mci_mps = vec3_sub(st->nom.v_mci_mps, vec3_scale(st->a_mci_mps2, age_s));
}

static void eskf_exclude(eskf_channel_t *ch)
{
    if (!ch->excluded) {
        ch->excluded = true;
        ch->n_exclusions += 1u;
    }
    ch->consec_agree = 0u;
}

/** Stuck detector: the same value again and again while the prediction moves. */
static void eskf_stuck_check(const eskf_config_t *cfg, eskf_channel_t *ch, double z, double pred, double sigma)
{
    if (ch->has_z && (fabs(z - ch->last_z) <= cfg->stuck_tol)) {
        if (ch->repeats == 0u) {
            ch->pred_at_repeat = ch->last_pred;
        }
        ch->repeats += 1u;
        if (((ch->repeats + 1u) >= cfg->stuck_after) &&
            (fabs(pred - ch->pred_at_repeat) > (cfg->stuck_change_sigma * sigma))) {
            ch->stuck = true;
            eskf_exclude(ch);
        }
    } else {
        ch->repeats = 0u;
        ch->stuck = false;
    }
    ch->last_z = z;
    ch->last_pred = pred;
    ch->has_z = true;
}

/** Exclusion with hysteresis. Returns true when the measurement may be fused. */
static bool eskf_decide(const eskf_config_t *cfg, eskf_channel_t *ch, bool pass)
{
    bool fuse = false;
    if (!pass) {
        ch->status |= ESKF_CS_GATED;
        ch->n_gated += 1u;
    }
    if ((!ch->stuck) && (!ch->excluded)) {
        ch->consec_reject = pass ? 0u : (ch->consec_reject + 1u);
        fuse = pass;
        if (ch->consec_reject >= cfg->exclude_after) {
            eskf_exclude(ch);
        }
    } else if ((!ch->stuck) && pass) {
        ch->consec_agree += 1u;
        if (ch->consec_agree >= cfg->readmit_after) {
            ch->excluded = false;
            ch->consec_reject = 0u;
            ch->n_readmits += 1u;
            fuse = true;
        }
    } else {
        ch->consec_agree = 0u;
    }
    return fuse;
}

/** Joseph update with one scalar (ph = P h, s its innovation variance) and injection. */
static bool eskf_fuse(eskf_state_t *st, double y, const double ph[MAT_N], double s)
{
    double k[MAT_N];
    const bool ok = mat_nn_joseph_ph(&st->p, ph, s, k);
    if (ok) {
        double dx[MAT_N];
        for (size_t i = 0u; i < MAT_N; i++) {
            dx[i] = k[i] * y;
        }
        eskf_inject(&st->nom, dx);
        for (size_t i = 0u; i < ESKF_BEAMS; i++) {
            st->vel_sf[i] += dx[ESKF_ISV + i];
        }
        st->accel_sfz += dx[ESKF_ISA];
    }
    return ok;
}

/** Gate, stuck detector, exclusion and fusion of one scalar channel; the gate's variance is the
 *  innovation variance less r_gate_less (a part of r_var that weights the fusion but is no jump). */
static bool eskf_scalar(const eskf_config_t *cfg, eskf_state_t *st, eskf_channel_t *ch, double z, double pred,
                        double r_var, double r_gate_less, const double h[MAT_N])
{
    double ph[MAT_N];
    const double y = z - pred;
    const double s = mat_nn_innov(&st->p, h, r_var, ph);
    bool fused = false;
    if ((s > 0.0) && (isfinite(s) != 0) && (isfinite(y) != 0)) {
        const double nis = (y * y) / (s - r_gate_less);
        ch->innov[0] = y;
        ch->nis[0] = nis;
        eskf_stuck_check(cfg, ch, z, pred, sqrt(s));
        fused = eskf_decide(cfg, ch, nis <= cfg->gate_chi2) && eskf_fuse(st, y, ph, s);
    } else {
        ch->status |= ESKF_CS_NUMERIC;
    }
    ch->status |= (fused ? ESKF_CS_FUSED : 0u) | (ch->excluded ? ESKF_CS_EXCLUDED : 0u) |
                  (ch->stuck ? ESKF_CS_STUCK : 0u);
    ch->n_fused += fused ? 1u : 0u;
    return fused;
}

static void eskf_geometry(eskf_channel_t *ch)
{
    ch->status |= ESKF_CS_GEOMETRY;
    ch->n_geometry += 1u;
}

/* ---------------------------------------------------------------- updates */

bool eskf_update_range(const eskf_config_t *cfg, eskf_state_t *st, const eskf_scalar_t *m)
{
    eskf_channel_t *ch = &st->ch[ESKF_CH_RANGE];
    double age_s = 0.0;
    bool fused = false;
    ch->status = m->valid ? ESKF_CS_PRESENT : 0u;
    if (m->valid && eskf_time_ok(cfg, st, ch, m->t_s, &age_s)) {
        ins_state_t nb;
        double h[MAT_N];
        double rho = 0.0;
        double cos_inc = 0.0;
        eskf_nominal_at(st, age_s, &nb);
        const bool geo = (isfinite(m->value) != 0) && (m->value >= cfg->range_min_m) &&
                         (m->value <= cfg->range_max_m) && eskf_h_range(cfg, &nb, &rho, &cos_inc, h) &&
                         (cos_inc >= cos(cfg->range_incidence_max_rad));
        if (geo) {
            const double s_sens = cfg->range_sigma_m + (cfg->range_sigma_frac * m->value);
            const double s_terr = (cfg->terrain_sigma_m + (cfg->terrain_sigma_frac * rho)) / cos_inc;
            const double r_var = (s_sens * s_sens) + (cfg->range_bias_sigma_m * cfg->range_bias_sigma_m) +
                                 (s_terr * s_terr) + (cfg->terrain_var_m2 / (cos_inc * cos_inc));
            const double c2 = cos_inc * cos_inc;
            fused = eskf_scalar(cfg, st, ch, m->value, rho, r_var, (cfg->terrain_var_m2 - cfg->terrain_gate_var_m2) / c2, h);
        } else {
            eskf_geometry(ch);
        }
    }
    return fused;
}

bool eskf_update_beam(const eskf_config_t *cfg, eskf_state_t *st, uint32_t beam, const eskf_scalar_t *m)
{
    bool fused = false;
    if (beam < ESKF_BEAMS) {
        eskf_channel_t *ch = &st->ch[ESKF_CH_BEAM0 + beam];
        double age_s = 0.0;
        ch->status = m->valid ? ESKF_CS_PRESENT : 0u;
        if (m->valid && eskf_time_ok(cfg, st, ch, m->t_s, &age_s)) {
            ins_state_t nb;
            double h[MAT_N];
            double pred = 0.0;
            eskf_nominal_at(st, age_s, &nb);
            eskf_h_beam_scaled(cfg, &nb, st->vel_sf[beam], beam, &pred, h);
            if ((isfinite(m->value) != 0) && (fabs(m->value) < 1e4)) {
                const double s_n = cfg->vel_sigma_mps + (cfg->vel_sigma_frac * fabs(m->value));
                fused = eskf_scalar(cfg, st, ch, m->value, pred, s_n * s_n, 0.0, h);
            } else {
                eskf_geometry(ch);
            }
        }
    }
    return fused;
}

/** Innovations of the three star-tracker axes; true when every one is inside the gate. */
static bool eskf_star_gate(const eskf_config_t *cfg, const eskf_state_t *st, eskf_channel_t *ch, quat_t q_meas)
{
    const vec3_t y = eskf_star_residual(&st->nom, q_meas);
    const double yy[3] = {y.x, y.y, y.z};
    const double r_var = cfg->star_sigma_rad * cfg->star_sigma_rad;
    bool pass = true;
    for (size_t i = 0u; i < 3u; i++) {
        const double s = st->p.a[ESKF_ITH + i][ESKF_ITH + i] + r_var;
        ch->innov[i] = yy[i];
        ch->nis[i] = (yy[i] * yy[i]) / s;
        pass = pass && (ch->nis[i] <= cfg->gate_chi2);
    }
    return pass;
}

bool eskf_update_star(const eskf_config_t *cfg, eskf_state_t *st, quat_t q_meas, double t_s, bool valid)
{
    eskf_channel_t *ch = &st->ch[ESKF_CH_STAR];
    const double r_var = cfg->star_sigma_rad * cfg->star_sigma_rad;
    double age_s = 0.0;
    quat_t q = quat_identity();
    bool fused = false;
    ch->status = valid ? ESKF_CS_PRESENT : 0u;
    if (valid && eskf_time_ok(cfg, st, ch, t_s, &age_s)) {
        if (quat_normalise(q_meas, &q)) {
            fused = eskf_decide(cfg, ch, eskf_star_gate(cfg, st, ch, q));
            for (size_t i = 0u; fused && (i < 3u); i++) {
                double h[MAT_N];
                for (size_t j = 0u; j < MAT_N; j++) {
                    h[j] = 0.0;
                }
                const vec3_t y = eskf_star_residual(&st->nom, q);
                const double yy[3] = {y.x, y.y, y.z};
                double ph[MAT_N];
                h[ESKF_ITH + i] = 1.0;
                const double s = mat_nn_innov(&st->p, h, r_var, ph);
                fused = eskf_fuse(st, yy[i], ph, s);
            }
        } else {
            eskf_geometry(ch);
        }
        ch->status |= (fused ? ESKF_CS_FUSED : 0u) | (ch->excluded ? ESKF_CS_EXCLUDED : 0u);
        ch->n_fused += fused ? 1u : 0u;
    }
    return fused;
}

void eskf_update_beams(const eskf_config_t *cfg, eskf_state_t *st, const eskf_scalar_t m[ESKF_BEAMS])
{
    uint32_t n_gated = 0u;
    double y2_max = 0.0;
    for (uint32_t i = 0u; i < ESKF_BEAMS; i++) {
        const eskf_channel_t *ch = &st->ch[ESKF_CH_BEAM0 + i];
        (void)eskf_update_beam(cfg, st, i, &m[i]);
        if (((ch->status & ESKF_CS_GATED) != 0u) && (!ch->excluded)) {
            n_gated += 1u;
            y2_max = fmax(y2_max, ch->innov[0] * ch->innov[0]);
        }
    }
    /* Several beams outside the gate together: the beams agree, the prediction is what is wrong (a
     * velocity step the IMU plausibility check let through, a long outage). The velocity variance is
     * widened so that the next step's beams correct it instead of being excluded one by one. */
    if (n_gated >= cfg->vel_jump_beams) {
        for (size_t i = 0u; i < 3u; i++) {
            st->p.a[ESKF_IV + i][ESKF_IV + i] += cfg->vel_jump_gain * y2_max;
        }
        st->status |= ESKF_FS_VEL_WIDENED;
        st->n_vel_widened += 1u;
    }
}

bool eskf_step(const eskf_config_t *cfg, eskf_state_t *st, const eskf_input_t *in)
{
    const bool ok = eskf_propagate(cfg, st, in->t_s, in->dv_b_mps, in->dtheta_b_rad, in->imu_valid);
    if (ok) {
        (void)eskf_update_star(cfg, st, in->star_q_mci_b, in->star_t_s, in->star_valid);
        (void)eskf_update_range(cfg, st, &in->range);
        eskf_update_beams(cfg, st, in->beam);
        if (!eskf_cov_ok(&st->p)) {
            st->status |= ESKF_FS_COV_BAD;
        }
    }
    return ok;
}

void eskf_hk(const eskf_state_t *st, eskf_hk_t *hk)
{
    hk->est = st->nom;
    for (size_t i = 0u; i < MAT_N; i++) {
        hk->p_diag[i] = st->p.a[i][i];
    }
    hk->status = st->status;
    hk->n_imu_held = st->n_imu_held;
    hk->n_time_refused = st->n_time_refused;
    hk->n_resets = st->n_resets;
    hk->n_vel_widened = st->n_vel_widened;
    for (size_t c = 0u; c < ESKF_CHANNELS; c++) {
        hk->ch[c] = st->ch[c];
    }
}
