/**
 * @file eskf.h
 * @brief Error-state Kalman filter of the descent navigation: strapdown INS (fsw/ins.h) corrected
 *        by the star tracker, the laser range sensor and the velocimeter beams (docs/sensors.md,
 *        conventions restated in docs/navigation.md).
 *
 * State. The nominal state is the INS's (r, v, q_mci_b, b_a, b_g). The filter estimates the
 * 19-element error  dx = [dr_mci(3) dv_mci(3) dtheta_mci(3) db_a_b(3) db_g_b(3) ds(4)]  with
 *   r = r^ + dr, v = v^ + dv, q = exp(dtheta) (x) q^ (attitude error in MCI, "global"),
 *   b_a = b_a^ + db_a, b_g = b_g^ + db_g, s = s^ + ds (the velocimeter beams' scale factors,
 *   eskf_state_t.vel_sf: turn-on constants; fused as white noise they averaged down over 4 beams
 *   at 50 Hz and made the filter overconfident in the horizontal velocity, docs/navigation.md).
 * Why these and no more: position and velocity are what guidance needs; the attitude error
 * couples the thrust (a few m/s^2) into velocity (10 arcsec of tilt is 1.5e-4 m/s^2); the biases
 * are the errors of a navigation-grade IMU that grow without bound when not estimated (50 ug of
 * accelerometer bias is 90 m of position after 600 s). Left out, and why: accelerometer scale
 * factor and misalignment (together ~150 ppm of the specific force; modelled as extra velocity
 * noise, accel_sf_frac, because they are not separable from the bias over one descent with a
 * nearly constant thrust), gyro scale factor (body rates are small: slews of a few deg/s),
 * range sensor bias (unobservable against the terrain datum: a variance, range_bias_sigma_m),
 * the terrain height (a variance
 * growing with the slant range, see below), the lunar gravity field beyond the central term.
 * With the attitude error in MCI, its dynamics are d(dtheta)/dt = -C db_g: the transition
 * matrix is sparse (five 3x3 blocks besides the identity), which the propagation exploits.
 *
 * Continuous model (C = C_mci_b, f the specific force in MCI, G the gravity gradient):
 *   d(dr) = dv
 *   d(dv) = G dr - [f x] dtheta - C db_a - C w_a        (w_a: VRW)
 *   d(dtheta) = -C db_g - C w_g                          (w_g: ARW)
 *   d(db_a) = w_ba,  d(db_g) = w_bg                      (bias random walks)
 * Discrete: Phi = I + F dt, Q = diag(0, q_v dt, q_th dt, q_ba dt, q_bg dt) (isotropic, so the
 * body-to-MCI rotation of the white noises drops out). P = Phi P Phi^T + Q every step, in place:
 * Phi applied to every column, then to every row (~60 flops per 15-vector by the blocks), then
 * mirrored: about 1 800 flops instead of the 6 750 multiply-adds of two dense products.
 *
 * Measurements, each fused as scalars in Joseph form (mat_nn_joseph) and injected at once (the
 * next scalar is linearised at the corrected state):
 *   star tracker: y = log(q_meas (x) conj(q^)), three scalars, H = [0 0 I 0 0].
 *   laser range: the slant range along the beam u = C u_b to the datum sphere |p| = R_d, R_d the
 *     Moon radius plus the site elevation (datum_radius_m). H_r = -p^T / (p.u),
 *     H_theta = -rho (u x p)^T / (p.u), p = r + rho u the hit point. Noise: the sensor's
 *     (sigma + frac rho) plus its bias plus the terrain's relief about the datum,
 *     (terrain_sigma_m + terrain_sigma_frac rho) / cos(incidence): a rim or a slope under a
 *     grazing beam is a large range error, so it is weighted down, and refused past
 *     range_incidence_max_rad.
 *   velocimeter beam i: m = (1 + s_i) e.(v - w x r), e = C e_b[i], w = (0, 0, omega_moon);
 *     H_r = (1 + s_i) (w x e)^T, H_v = (1 + s_i) e^T, H_theta = (1 + s_i) (e x (v - w x r))^T,
 *     H_s_i = e.(v - w x r).
 * Every scalar is gated: NIS = y^2 / s > gate_chi2 is refused. A channel refused exclude_after
 * times in a row, or whose value repeats (|dz| <= stuck_tol) stuck_after times while its
 * prediction moves by more than stuck_change_sigma sigmas, is excluded; it is re-admitted after
 * readmit_after consecutive measurements inside the gate (and no longer repeating). Measurements
 * older than max_age_s (stale), not newer than the channel's last one (out of order) or from the
 * future are refused. A measurement up to max_age_s old is compared with the nominal state
 * extrapolated back to its time tag (constant acceleration).
 */
#ifndef FSW_ESKF_H
#define FSW_ESKF_H

#include <stdbool.h>
#include <stdint.h>

#include "fsw/ins.h"
#include "fsw/mat.h"
#include "fsw/quat.h"
#include "fsw/vec3.h"

/** Indices of the error-state blocks. */
#define ESKF_IR 0u
#define ESKF_IV 3u
#define ESKF_ITH 6u
#define ESKF_IBA 9u
#define ESKF_IBG 12u
#define ESKF_ISV 15u /**< velocimeter beam scale factors, one per beam (ESKF_BEAMS) */
#define ESKF_ISA 19u /**< accelerometer scale factor of the body z (thrust) axis */

#define ESKF_BEAMS 4u
/** Measurement channels: the star tracker, the range sensor, then the beams. */
#define ESKF_CH_STAR 0u
#define ESKF_CH_RANGE 1u
#define ESKF_CH_BEAM0 2u
#define ESKF_CHANNELS (ESKF_CH_BEAM0 + ESKF_BEAMS)

/** Channel status bits (of its last measurement), eskf_channel_t.status. */
#define ESKF_CS_PRESENT ((uint32_t)0x001u)  /**< a measurement with its valid flag set arrived */
#define ESKF_CS_FUSED ((uint32_t)0x002u)    /**< it was fused */
#define ESKF_CS_GATED ((uint32_t)0x004u)    /**< refused by the chi-square gate */
#define ESKF_CS_STALE ((uint32_t)0x008u)    /**< refused: older than max_age_s */
#define ESKF_CS_ORDER ((uint32_t)0x010u)    /**< refused: not newer than the last, or from the future */
#define ESKF_CS_EXCLUDED ((uint32_t)0x020u) /**< the channel is excluded (consecutive refusals or stuck) */
#define ESKF_CS_STUCK ((uint32_t)0x040u)    /**< the stuck detector holds the channel */
#define ESKF_CS_GEOMETRY ((uint32_t)0x080u) /**< no model: beam misses the datum, incidence or range limits */
#define ESKF_CS_NUMERIC ((uint32_t)0x100u)  /**< innovation variance not positive and finite */

/** Filter status bits, eskf_state_t.status. */
#define ESKF_FS_INIT ((uint32_t)0x01u)     /**< initialised */
#define ESKF_FS_IMU_HELD ((uint32_t)0x02u) /**< the last IMU sample was invalid: the previous one was used */
#define ESKF_FS_TIME ((uint32_t)0x04u)     /**< the last step was refused (time not after the filter's) */
#define ESKF_FS_COV_BAD ((uint32_t)0x08u)  /**< the covariance diagonal was not positive and finite */
#define ESKF_FS_VEL_WIDENED ((uint32_t)0x10u) /**< this step vel_jump_beams beams were gated together: P_vv widened */

typedef struct {
    double gm_m3ps2;          /**< [m^3/s^2] 4.9028e12 (docs/sensors.md) */
    double omega_moon_radps;  /**< [rad/s] Moon rotation about MCI z (docs/sensors.md 2.6617e-6; 0 allowed) */
    double datum_radius_m;    /**< [m] range datum: Moon radius 1737013 + site elevation */
    double dt_max_s;          /**< [s] longest IMU step integrated */
    double vrw_mps_rts;       /**< [m/s/sqrt(s)] velocity random walk */
    double arw_rad_rts;       /**< [rad/sqrt(s)] angle random walk */
    double ba_rw_mps2_rts;    /**< [m/s^2/sqrt(s)] accelerometer bias random walk */
    double bg_rw_radps_rts;   /**< [rad/s/sqrt(s)] gyro bias random walk */
    double ba_sigma0_mps2;    /**< [m/s^2] initial accelerometer bias 1-sigma per axis */
    double bg_sigma0_radps;   /**< [rad/s] initial gyro bias 1-sigma per axis */
    double accel_sf_frac;     /**< [-] the accelerometer error not estimated (misalignment), fraction of |f|, as noise */
    double accel_sfz_sigma0;  /**< [-] z-axis accelerometer scale factor, turn-on 1-sigma (estimated: ESKF_ISA) */
    double accel_sf_tau_s;    /**< [s] correlation time given to that error */
    double imu_dv_max_mps;    /**< [m/s] largest plausible |dv| of one step */
    double imu_dth_max_rad;   /**< [rad] largest plausible |dtheta| of one step */
    double imu_hold_sigma_frac; /**< [-] a held (replaced) IMU sample is uncertain by this fraction of
                                     itself, 1-sigma, growing linearly over consecutive held steps */
    double star_sigma_rad;    /**< [rad] star tracker 1-sigma per axis */
    vec3_t range_beam_b;      /**< [-] unit range beam, body */
    double range_sigma_m;     /**< [m] range noise, constant part (1-sigma) */
    double range_sigma_frac;  /**< [-] range noise, part proportional to range */
    double range_bias_sigma_m;   /**< [m] range bias 1-sigma (not estimated) */
    double terrain_sigma_m;      /**< [m] terrain relief about the datum at zero range */
    double terrain_sigma_frac;   /**< [m/m] relief growth with slant range */
    double terrain_var_m2;       /**< [m^2] relief about the datum under the beam, as an equivalent white
                                      range variance at the fusion rate (its correlation along the track
                                      folded in); 0 in the defaults, set each fusion by nav_filter.c */
    double terrain_gate_var_m2;  /**< [m^2] its part the chi-square gate counts (the relief's own variance,
                                      <= terrain_var_m2): the correlation weighs the fusion down, it does
                                      not widen the gate (a lie is a jump the relief does not make) */
    double range_min_m;          /**< [m] */
    double range_max_m;          /**< [m] */
    double range_incidence_max_rad; /**< [rad] beam incidence beyond which range is refused */
    vec3_t beam_b[ESKF_BEAMS];   /**< [-] unit velocimeter beams, body */
    double vel_sigma_mps;        /**< [m/s] beam noise, constant part */
    double vel_sigma_frac;       /**< [-] beam noise, part proportional to the measurement */
    double vel_scale_sigma_frac; /**< [-] beam scale factor, turn-on 1-sigma (estimated: states ESKF_ISV..) */
    double gate_chi2;            /**< [-] NIS threshold per scalar */
    double max_age_s;            /**< [s] older measurements are stale */
    uint32_t exclude_after;      /**< consecutive refusals that exclude a channel */
    uint32_t readmit_after;      /**< consecutive agreements that re-admit it */
    uint32_t stuck_after;        /**< repeats of one value that make a channel stuck */
    double stuck_tol;            /**< [m or m/s] a change at most this is a repeat */
    double stuck_change_sigma;   /**< [-] predicted change, in sigmas, that a repeat contradicts */
    uint32_t vel_jump_beams;     /**< admitted beams gated in one step that widen the velocity covariance */
    double vel_jump_gain;        /**< [-] the widening: gain x (largest of their innovations)^2 per axis */
} eskf_config_t;

/** One scalar measurement with its time of validity. */
typedef struct {
    double value; /**< [m] range or [m/s] beam velocity */
    double t_s;   /**< [s] time of validity */
    bool valid;
} eskf_scalar_t;

/** The sensors of one flight step (docs/sensors.md). */
typedef struct {
    double t_s;             /**< [s] end of the IMU interval, the step's time */
    vec3_t dv_b_mps;        /**< [m/s] IMU delta-v over (t_prev, t_s], body */
    vec3_t dtheta_b_rad;    /**< [rad] IMU delta-angle, body */
    bool imu_valid;
    quat_t star_q_mci_b;    /**< [-] star tracker attitude */
    double star_t_s;        /**< [s] */
    bool star_valid;
    eskf_scalar_t range;    /**< slant range [m] along range_beam_b */
    eskf_scalar_t beam[ESKF_BEAMS]; /**< velocity [m/s] along beam_b[i], relative to the ground */
} eskf_input_t;

/** The uplinked initial state and the first star-tracker attitude. */
typedef struct {
    double t_s;
    vec3_t r0_mci_m;
    vec3_t v0_mci_mps;
    double p0_rv[6][6];     /**< [m^2, m^2/s, m^2/s^2] covariance of (r0, v0) */
    quat_t q0_mci_b;        /**< [-] first star tracker attitude */
} eskf_init_t;

/** Per-channel fault detection state and housekeeping. */
typedef struct {
    double last_t_s;        /**< [s] time tag of the last measurement past the time checks */
    bool has_last;
    double last_z;          /**< last measured value (stuck detector) */
    double last_pred;       /**< prediction of the last measured value */
    bool has_z;             /**< last_z and last_pred hold a measurement */
    double pred_at_repeat;  /**< prediction when the value began to repeat */
    uint32_t repeats;
    uint32_t consec_reject;
    uint32_t consec_agree;
    bool excluded;
    bool stuck;
    uint32_t status;        /**< ESKF_CS_* of the last measurement */
    double innov[3];        /**< last innovations (star: 3 axes [rad]; others [0]) */
    double nis[3];          /**< their y^2 / s */
    uint32_t n_fused;
    uint32_t n_gated;
    uint32_t n_stale;
    uint32_t n_order;
    uint32_t n_geometry;
    uint32_t n_exclusions;
    uint32_t n_readmits;
} eskf_channel_t;

/**
 * The covariance propagation accumulated over the IMU steps since the last one (eskf_propagate_nominal
 * adds a step, eskf_propagate_cov applies and clears it): Phi = I + sum(F_k dt_k), the first-order
 * transition of the interval (the gravity gradient at its end), and the process noise of its steps.
 */
typedef struct {
    uint32_t n;             /**< IMU steps accumulated */
    double dt_s;            /**< [s] their total time */
    double f_dt_mps[3];     /**< [m/s] sum of the specific force (MCI) x dt */
    double c_dt_s[3][3];    /**< [s] sum of C_mci_b (end attitude of each step) x dt */
    double fz_dt_mps[3];    /**< [m/s] sum of C_mci_b e_z dv_z: the velocity per unit z scale factor error */
    double q_v;             /**< [m^2/s^2] velocity process noise per axis */
    double q_th;            /**< [rad^2] attitude */
    double q_ba;            /**< [m^2/s^4] accelerometer bias */
    double q_bg;            /**< [rad^2/s^2] gyro bias */
    double q_v_held;        /**< [m^2/s^2] velocity growth of held IMU samples */
    double q_th_held;       /**< [rad^2] attitude growth of held IMU samples */
} eskf_cov_acc_t;

typedef struct {
    ins_state_t nom;        /**< nominal state */
    eskf_cov_acc_t acc;     /**< covariance propagation not yet applied to p */
    mat_nn_t p;             /**< error covariance */
    vec3_t a_mci_mps2;      /**< [m/s^2] last total acceleration (latency extrapolation) */
    vec3_t dv_hold_b_mps;   /**< last good IMU sample */
    vec3_t dth_hold_b_rad;
    double vel_sf[ESKF_BEAMS]; /**< [-] estimated velocimeter scale factor of each beam */
    double accel_sfz;       /**< [-] estimated z-axis accelerometer scale factor (dv_z measured = (1 + s) dv_z) */
    eskf_channel_t ch[ESKF_CHANNELS];
    uint32_t status;        /**< ESKF_FS_* */
    uint32_t n_imu_held;
    uint32_t imu_held_run;  /**< consecutive steps flown on the held IMU sample (0: the last was good) */
    uint32_t n_time_refused;
    uint32_t n_resets;
    uint32_t n_vel_widened;  /**< steps whose beams widened the velocity covariance */
} eskf_state_t;

/** Housekeeping: the estimate, the covariance diagonal and every channel's record. */
typedef struct {
    ins_state_t est;
    double p_diag[MAT_N];
    uint32_t status;
    uint32_t n_imu_held;
    uint32_t n_time_refused;
    uint32_t n_resets;
    uint32_t n_vel_widened;
    eskf_channel_t ch[ESKF_CHANNELS];
} eskf_hk_t;

/** Defaults (sources in docs/navigation.md and eskf.c). */
void eskf_config_default(eskf_config_t *cfg);
/** True when every field is finite and in its range and the beams are unit vectors. */
bool eskf_config_validate(const eskf_config_t *cfg);
/** Starts the filter; false (state marked uninitialised) on a bad config, state or covariance. */
bool eskf_init(const eskf_config_t *cfg, eskf_state_t *st, const eskf_init_t *in);
/** Re-initialises mid-run (every channel cleared) and counts the reset. */
bool eskf_reset(const eskf_config_t *cfg, eskf_state_t *st, const eskf_init_t *in);
/** Propagates the nominal state and the covariance to t_s with one IMU sample
 *  (eskf_propagate_nominal then eskf_propagate_cov). */
bool eskf_propagate(const eskf_config_t *cfg, eskf_state_t *st, double t_s, vec3_t dv_b_mps, vec3_t dtheta_b_rad,
                    bool imu_valid);
/** The nominal state to t_s with one IMU sample; the step's transition and process noise are
 *  accumulated (st->acc) for eskf_propagate_cov. False (state untouched) when refused. */
bool eskf_propagate_nominal(const eskf_config_t *cfg, eskf_state_t *st, double t_s, vec3_t dv_b_mps,
                            vec3_t dtheta_b_rad, bool imu_valid);
/** The covariance to the nominal state's time with the accumulated transition and noise (nothing
 *  when none is accumulated). Call it before a measurement update. */
void eskf_propagate_cov(const eskf_config_t *cfg, eskf_state_t *st);
/** Measurement updates; each returns true when the measurement was fused. */
bool eskf_update_star(const eskf_config_t *cfg, eskf_state_t *st, quat_t q_meas, double t_s, bool valid);
bool eskf_update_range(const eskf_config_t *cfg, eskf_state_t *st, const eskf_scalar_t *m);
bool eskf_update_beam(const eskf_config_t *cfg, eskf_state_t *st, uint32_t beam, const eskf_scalar_t *m);
/** The beams of one step in turn; when vel_jump_beams admitted beams are gated together the
 *  velocity covariance is widened (ESKF_FS_VEL_WIDENED, n_vel_widened) for the next step. */
void eskf_update_beams(const eskf_config_t *cfg, eskf_state_t *st, const eskf_scalar_t m[ESKF_BEAMS]);
/** One flight step: propagate, then star, range, beams. False when the propagation was refused. */
bool eskf_step(const eskf_config_t *cfg, eskf_state_t *st, const eskf_input_t *in);
void eskf_hk(const eskf_state_t *st, eskf_hk_t *hk);

/** Applies an error-state correction dx to the nominal state (q <- exp(dtheta) (x) q). */
void eskf_inject(ins_state_t *nom, const double dx[MAT_N]);
/** Range model: predicted slant range [m], cos(incidence), Jacobian row. False: no intersection. */
bool eskf_h_range(const eskf_config_t *cfg, const ins_state_t *nom, double *rho_m, double *cos_inc, double h[MAT_N]);
/** Beam model: predicted ground-relative velocity along e_b [m/s] and its Jacobian row. */
void eskf_h_beam(const eskf_config_t *cfg, const ins_state_t *nom, vec3_t e_b, double *m_mps, double h[MAT_N]);
/** Beam model with the beam's scale factor sf: (1 + sf) e.(v - w x r) and its Jacobian row (the
 *  scale factor state of the beam included). */
void eskf_h_beam_scaled(const eskf_config_t *cfg, const ins_state_t *nom, double sf, uint32_t beam, double *m_mps,
                        double h[MAT_N]);
/** Star residuals log(q_meas (x) conj(q^)) [rad] (the predicted value is 0, H picks dtheta). */
vec3_t eskf_star_residual(const ins_state_t *nom, quat_t q_meas);

#endif /* FSW_ESKF_H */
