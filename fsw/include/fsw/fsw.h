/**
 * @file fsw.h
 * @brief Public API of the lunar-landing flight library (libfsw.a).
 *
 * Embedded-Coder style, re-entrant: the caller owns the configuration and the state;
 *     fsw_config_default(&cfg);            // the brief's mission, every number with its source
 *     fsw_init(&cfg, &state);              // validates cfg and the braking table
 *     every 1/50 s: fsw_step(&cfg, &state, &in, &out);
 * No heap, no globals, no I/O, no clock: time comes in with the input.
 *
 * Rate: 50 Hz (dt = 0.02 s). The fastest dynamics to close are the thrust-axis slew (10 deg/s)
 * and the terminal descent at ~2 m/s; at 50 Hz a step moves the axis 0.2 deg and the vehicle
 * 4 cm, so the 4 m cut-off and the 0.1 m/s gates are resolved far inside their tolerances, while
 * the per-step cost (one quintic re-solve) stays small for a flight processor.
 *
 * Frames: MCI = Moon-centred inertial, z along the spin axis, x through (lat 0, lon 0) at t = 0.
 * Navigation, thrust direction and image anchors are in MCI. Site offsets are (east, north) in
 * the ENU frame of the image centre. Altitudes are above the local surface.
 */
#ifndef FSW_FSW_H
#define FSW_FSW_H

#include <stdbool.h>
#include <stdint.h>

#include "fsw/coast_brake.h"
#include "fsw/divert.h"
#include "fsw/estimators.h"
#include "fsw/fast_adjustment.h"
#include "fsw/imaging.h"
#include "fsw/main_braking.h"
#include "fsw/nav_filter.h"
#include "fsw/phase.h"
#include "fsw/quat.h"
#include "fsw/quintic_law.h"
#include "fsw/table.h"
#include "fsw/targeting.h"
#include "fsw/vec3.h"

/* ---- status and fault bits (out->status, out->faults) ---- */
#define FSW_STATUS_ENGINE_ON      (1u << 0)
#define FSW_STATUS_THRUST_SAT     (1u << 1) /**< demand outside the engine limits this step */
#define FSW_STATUS_PLAN_FEASIBLE  (1u << 2) /**< the quintic plan meets its limits */
#define FSW_STATUS_COARSE_SITE    (1u << 3) /**< a coarse site has been accepted */
#define FSW_STATUS_FINE_SITE      (1u << 4) /**< a fine site has been accepted */
#define FSW_STATUS_HOVERING       (1u << 5) /**< hover (station keeping) at 100 m */
#define FSW_STATUS_ALT_GEOMETRIC  (1u << 6) /**< altitude from the nav position (altimeter not used) */
#define FSW_STATUS_DEAD_RECKONING (1u << 7) /**< navigation invalid: the last good state propagated with the own commands */

#define FSW_FAULT_NAV_INVALID   (1u << 0) /**< nav input rejected this step (flag, NaN, range, age) */
#define FSW_FAULT_NAV_LOST      (1u << 1) /**< nav invalid longer than nav_timeout_s */
#define FSW_FAULT_ALT_INVALID   (1u << 2) /**< altimeter rejected (flag, NaN, range) */
#define FSW_FAULT_TIME          (1u << 3) /**< input time not finite or not increasing */
#define FSW_FAULT_SITE_REJECTED (1u << 4) /**< a site arrived that was malformed, stale or out of range */
#define FSW_FAULT_SITE_TIMEOUT  (1u << 5) /**< no site within the timeout: fallback target used */
#define FSW_FAULT_GUIDANCE      (1u << 6) /**< a law produced no finite command: last command held */
#define FSW_FAULT_OVERRUN       (1u << 7) /**< fsw_step re-entered before the previous call ended */

typedef enum {
    FSW_OK = 0,
    FSW_ERR_NULL,         /**< a pointer argument is NULL */
    FSW_ERR_CONFIG,       /**< a configuration value is out of range or not finite */
    FSW_ERR_TABLE,        /**< the braking table failed validation */
    FSW_ERR_NOT_INIT,     /**< fsw_step before a successful fsw_init */
    FSW_ERR_OVERRUN       /**< fsw_step re-entered */
} fsw_status_t;

/** Parameters of the quintic and coast-brake laws of one phase (thrust limits come from the vehicle). */
typedef struct {
    double speed_limit_mps;   /**< [m/s] max |vertical rate| of the plan */
    double tilt_max_deg;      /**< [deg] max thrust angle from vertical along the plan */
    double tgo_min_s;         /**< [s] shortest time-to-go tried */
    double tgo_max_s;         /**< [s] longest time-to-go tried */
    double research_period_s; /**< [s] period of the time-to-go search */
    double tgo_freeze_s;      /**< [s] no search below this time-to-go */
    double tgo_floor_s;       /**< [s] time-to-go held here at the end of the plan */
    double arrive_pos_m;      /**< [m] arrival tolerance on position (vertical; horizontal too for the quintic) */
    double arrive_hpos_m;     /**< [m] arrival tolerance on horizontal position */
    double arrive_vel_mps;    /**< [m/s] arrival tolerance on rate */
    double thrust_lo_margin;  /**< [-] plan thrust >= min * (1 + margin) */
    double thrust_hi_margin;  /**< [-] plan thrust <= max * (1 - margin) */
} fsw_descent_law_t;

/**
 * The configuration: every number of the mission. The parameter table (fsw/param_table.h) gives
 * each double its default with its source, unit, range and stable upload id. Read-only in flight:
 * fsw_step never writes it.
 */
typedef struct {
    double dt_s;               /**< [s] step period */
    /* Moon and site */
    double moon_gm_m3ps2;      /**< [m^3/s^2] */
    double moon_radius_m;      /**< [m] mean radius */
    double site_elevation_m;   /**< [m] nominal site height above the mean radius (geometric altitude) */
    double target_lat_deg;     /**< [deg] landing target, Moon-fixed latitude */
    double target_lon_deg;     /**< [deg] landing target, Moon-fixed longitude (east positive) */
    double moon_rotation_radps; /**< [rad/s] the Moon's rotation about MCI z: the filter's omega, guidance
                                     relative to the ground, the held targets turn with the surface */
    double ignition_window_s;  /**< [s] the coast before ignition lasts at most this (0: lit at once); the
                                     targeting's ignition solve chooses the time (targeting.h) */
    /* Vehicle */
    double mass0_kg;           /**< [kg] mass at ignition */
    double exhaust_vel_mps;    /**< [m/s] effective exhaust velocity (mdot = F / ve) */
    double thrust_min_N;       /**< [N] */
    double thrust_max_N;       /**< [N] */
    double slew_rate_dps;      /**< [deg/s] rate limit of the thrust axis (attitude control) */
    double slew_margin;        /**< [-] plans use at most this fraction of the slew rate */
    /* Input checks */
    double nav_timeout_s;      /**< [s] nav invalid this long -> navigation lost (the phase's reaction) */
    double nav_recover_s;      /**< [s] nav valid this long -> safe hold is left (hysteresis) */
    double nav_radius_min_m;   /**< [m] plausible |r| range */
    double nav_radius_max_m;   /**< [m] */
    double nav_speed_max_mps;  /**< [m/s] plausible |v| */
    double alt_valid_max_m;    /**< [m] altimeter readings above this are rejected */
    /* Phase 1: main braking (the gate speed is braking.gate_speed_mps) */
    braking_config_t braking;
    double braking_end_alt_m;  /**< [m] gate altitude */
    /* Phase 2: fast adjustment */
    double fast_end_alt_m;     /**< [m] */
    double fast_end_vz_mps;    /**< [m/s] vertical rate at 2.4 km targeted by the fallback (positive up) */
    fastadj_config_t fast_adjustment; /**< the nulling-rotation law */
    fsw_descent_law_t fast_law; /**< its fallback: quintic velocity targeting (the law found no feasible pitch) */
    /* Phase 3: coarse avoidance */
    double hover_alt_m;        /**< [m] hover altitude above the site */
    double coarse_floor_margin_m; /**< [m] safety net: below hover_alt_m - this, coarse avoidance ends */
    double coarse_timeout_s;   /**< [s] safety net: coarse avoidance ends after this long */
    fsw_descent_law_t coarse_law;
    imaging_config_t imaging;  /**< site offsets and timeouts of the coarse and fine images */
    /* Phase 4: fine avoidance */
    double hover_time_s;       /**< [s] minimum hover before descending */
    double hold_horizon_s;     /**< [s] horizon of the station-keeping plan while hovering */
    double fine_end_alt_m;     /**< [m] */
    double fine_end_vz_mps;    /**< [m/s] fastest vertical rate at 30 m (the descent flies through, braking only if faster) */
    fsw_descent_law_t fine_law;
    /* Phase 5: slow descent and cut-off */
    double cutoff_alt_m;       /**< [m] engine cut altitude */
    fsw_descent_law_t slow_law;
    double gate_margin_m;      /**< [m] safety-net altitude floor below the fine and slow targets */
    double braking_floor_margin_m; /**< [m] safety-net floor of main braking below braking_end_alt_m (the phase ends on its speed gate) */
    /* Coast-brake law of phases 3-5 (coast_brake.h) */
    double descent_freeze_speed_mps; /**< [m/s] the burn's deceleration is held this close to the target rate */
    double descent_speed_gain_ps;    /**< [1/s] gain of the descent-rate hold at a law's speed limit */
    double descent_height_filter_s;  /**< [s] time constant of the velocity-aided height filter */
    double descent_divert_excess;    /**< [-] divert demand / availability above which the quintic law flies */
    double descent_law;              /**< [-] the law of phases 3-5: < 0.5 the quintic law (quintic_law.h, default),
                                          >= 0.5 the coast-brake law (coast_brake.h) */
    estimators_config_t estimators;  /**< mass, thrust-acceleration scale, terrain (estimators.h) */
    /* Phase 6 */
    double freefall_timeout_s; /**< [s] free fall longer than this counts as touchdown (no contact signal) */
    /* Navigation */
    double nav_filter_on;      /**< [-] >= 0.5: the onboard filter from the raw sensors (flight); else the
                                    solution given in fsw_input_t (guidance tests on a point-mass model) */
    nav_filter_config_t nav_filter; /**< the filter and the sensor geometry (nav_filter.h) */
} fsw_config_t;

typedef struct {
    double t_s;            /**< [s] time of this step */
    double nav_t_s;        /**< [s] time of validity of the navigation solution */
    vec3_t r_mci_m;        /**< [m] position estimate, MCI */
    vec3_t v_mci_mps;      /**< [m/s] velocity estimate, MCI */
    bool nav_valid;        /**< navigation claims a valid solution */
    double altimeter_m;    /**< [m] height above the terrain below */
    bool altimeter_valid;
    bool contact;          /**< touchdown sensor (leg switches) */
    fsw_site_t site;       /**< hazard-detection answer, if one arrived this step */
    fsw_raw_sensors_t raw; /**< the raw measurements of this step */
    fsw_uplink_t uplink;   /**< the uplinked initial state */
} fsw_input_t;

#define FSW_NAV_CHANNELS 6u /**< = ESKF_CHANNELS, spelled out for the PIL codec generator (one literal per array) */
#ifdef __cplusplus
static_assert(FSW_NAV_CHANNELS == ESKF_CHANNELS, "FSW_NAV_CHANNELS is the filter's channel count");
#else
_Static_assert(FSW_NAV_CHANNELS == ESKF_CHANNELS, "FSW_NAV_CHANNELS is the filter's channel count");
#endif

/** The navigation filter's housekeeping (channels: ESKF_CH_STAR, ESKF_CH_RANGE, ESKF_CH_BEAM0 + i). */
typedef struct {
    bool running;              /**< the filter has started */
    double t_s;                /**< [s] time of validity of the estimate */
    vec3_t r_mci_m;            /**< [m] position estimate, MCI */
    vec3_t v_mci_mps;          /**< [m/s] velocity estimate, MCI */
    quat_t q_mci_b;            /**< [-] attitude estimate */
    double p_pos_m2[3];        /**< [m^2] covariance diagonal, position (MCI) */
    double p_vel_m2ps2[3];     /**< [m^2/s^2] velocity */
    double p_att_rad2[3];      /**< [rad^2] attitude error (MCI) */
    uint32_t filter_status;    /**< ESKF_FS_* */
    uint32_t range_beam;       /**< range beam fused (0 long, 1 short, 2 none) */
    uint32_t ch_status[FSW_NAV_CHANNELS]; /**< ESKF_CS_* of each channel's last measurement */
    double innov[FSW_NAV_CHANNELS];       /**< last innovation (star: x axis [rad]; range [m]; beams [m/s]) */
    double nis[FSW_NAV_CHANNELS];         /**< its normalised square */
    uint32_t n_fused[FSW_NAV_CHANNELS];
    uint32_t n_rejected[FSW_NAV_CHANNELS]; /**< gated, stale or out of order */
    uint32_t n_exclusions[FSW_NAV_CHANNELS];
} fsw_nav_telemetry_t;

typedef struct {
    bool engine_on;
    double thrust_N;       /**< [N] in [thrust_min, thrust_max] when on, 0 when off */
    vec3_t dir_mci;        /**< [-] unit thrust direction = commanded body axis, MCI */
    fsw_phase_t phase;
    uint32_t image_request_id;     /**< increments with each request; 0 = none yet */
    fsw_image_kind_t image_kind;   /**< kind of the latest request */
    vec3_t image_center_mci_m;     /**< [m] surface point below the lander at the request */
    uint32_t status;       /**< FSW_STATUS_* */
    uint32_t faults;       /**< FSW_FAULT_* raised this step */
    uint32_t faults_latched; /**< every fault raised since init */
    /* Telemetry of the guidance */
    double alt_m;          /**< [m] altitude used */
    double vz_mps;         /**< [m/s] vertical rate, positive up */
    double hspeed_mps;     /**< [m/s] horizontal speed */
    double speed_mps;      /**< [m/s] */
    double mass_est_kg;    /**< [kg] */
    double accel_scale;    /**< [-] achieved / predicted thrust acceleration (the laws use mass_est / this) */
    double tgo_s;          /**< [s] time-to-go of the active plan (0 if none) */
    double pitch_deg;      /**< [deg] thrust angle above local horizontal */
    fsw_law_t law;         /**< the law that flew this step (phase.h FSW_LAWS; fallbacks included) */
    vec3_t target_mci_m;   /**< [m] current target surface point, MCI (0 if none) */
    uint32_t nav_rejects;  /**< [-] count of rejected nav inputs */
    uint32_t site_rejects; /**< [-] count of rejected sites */
    uint32_t steps;        /**< [-] steps executed */
    fsw_nav_telemetry_t nav; /**< the navigation filter */
} fsw_output_t;

/** Stage of a phase with a hold stage (fine avoidance: the hover, then the descent). */
typedef enum { FSW_STAGE_HOLD = 0, FSW_STAGE_LAW = 1 } fsw_stage_t;

typedef struct {
    bool initialised;
    bool in_step;              /**< overrun guard */
    fsw_phase_t phase;
    fsw_stage_t stage;         /**< hold stage or the phase's law (phase.h) */
    fsw_phase_t resume_phase;  /**< the phase safe hold returns to */
    double phase_start_s;      /**< [s] */
    bool have_time;
    double t_last_s;           /**< [s] */
    uint32_t steps;
    estimators_state_t est;    /**< mass, thrust-acceleration scale, terrain */
    /* last command (held when an input is rejected; integrated by the estimators) */
    bool cmd_engine_on;
    double cmd_thrust_N;
    vec3_t cmd_dir_mci;
    /* navigation health */
    double nav_last_good_s;    /**< [s] */
    double nav_good_since_s;   /**< [s] start of the current run of valid navigation */
    bool nav_good_run;         /**< the last input's navigation was valid */
    vec3_t last_up_mci;
    uint32_t nav_rejects;
    uint32_t site_rejects;
    uint32_t faults_latched;
    /* dead reckoning: the last good state, propagated with the flight software's own commands */
    bool dr_valid;
    vec3_t dr_r_mci_m;         /**< [m] */
    vec3_t dr_v_mci_mps;       /**< [m/s] */
    double dr_t_s;             /**< [s] time of the propagated state */
    /* laws */
    braking_state_t braking;
    tgt_state_t targeting;     /**< main braking's predictor-corrector toward the target (targeting.h) */
    fastadj_state_t fastadj;
    bool fast_fallback;        /**< fast adjustment: the law found no feasible pitch; quintic fallback flies */
    throttle_state_t quintic;  /**< the quintic law (hover hold, fast-adjustment fallback) */
    coast_brake_state_t descent; /**< the coast-brake law of phases 3-5 */
    bool plan_arrived;         /**< from the previous step's law */
    double alt_ahead_m;        /**< [m] the previous step's altitude + vz dt (PHASE_COND_ALT_AHEAD) */
    bool frame_valid;
    target_frame_t frame;      /**< target frame of the current descent phase */
    imaging_state_t imaging;   /**< requests and sites */
    double tgo_s;
    double pitch_deg;
    fsw_law_t law;             /**< the law that flew the last step */
    nav_filter_state_t nav;    /**< the navigation filter */
} fsw_state_t;

/** Fill cfg with the brief's mission (the sources are in fsw_config.c). */
void fsw_config_default(fsw_config_t *cfg);
/** Check every configuration value (finite, in range) and the braking table. */
fsw_status_t fsw_config_validate(const fsw_config_t *cfg);
/** Validate the configuration and reset the state (also mid-run: a reset clears everything). */
fsw_status_t fsw_init(const fsw_config_t *cfg, fsw_state_t *st);
/** One fixed step. Every output is finite whatever the input. */
fsw_status_t fsw_step(const fsw_config_t *cfg, fsw_state_t *st, const fsw_input_t *in, fsw_output_t *out);

#endif /* FSW_FSW_H */
