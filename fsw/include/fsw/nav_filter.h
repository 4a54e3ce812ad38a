/**
 * @file nav_filter.h
 * @brief The flight software's navigation from the raw sensors (issue 12): starts the error-state
 *        filter (eskf.h) from the uplinked state and the first star-tracker attitude, then runs the
 *        strapdown propagation and the measurement updates every step, choosing the range beam, and
 *        gives the navigation solution guidance derives from (nav.h), with the height above the
 *        terrain measured by the range beam.
 *
 * Range beam: the plant has two (docs/sensors.md): a long-range beam 70 deg from -z_B toward +x_B
 * (near nadir in main braking) and a short one along -z_B (nadir once the thrust axis is vertical).
 * Each step the valid beam whose direction (with the filter's attitude) is closest to the local down
 * is fused (the geometry crosses over near 55 deg of pitch, in fast adjustment).
 *
 * Height above the terrain: the descent laws need the height above the local ground (the 30 m and
 * 4 m gates, the hover), not above the datum sphere. The filter's range update is to the datum (the
 * site's elevation; a map is not carried, docs/navigation.md), so over a crater floor or a slope its
 * altitude is off by the relief. The range measured by the beam in use, when it is within
 * agl_max_off_nadir_rad of the local down, gives the height of the vehicle above the ground it hits:
 * agl = rho cos(off-nadir angle) (the altimeter reading the laws used before, now made on board). The
 * laws take that height when it is available, else the filter's datum altitude (nav.h).
 *
 * Targets relative to the vehicle: a site is measured by the camera relative to where the vehicle
 * truly is, so its MCI estimate carries the vehicle's position error at the image. The horizontal
 * position is barely observable (range and velocimeter see height and velocity): a later filter
 * correction of it (through the position-velocity correlation) is a correction of an error the
 * site shares. fsw.c moves the target by the horizontal part of each step's correction
 * (dr_update_mci_m), so a correction of the estimate is not flown as a divert.
 */
#ifndef FSW_NAV_FILTER_H
#define FSW_NAV_FILTER_H

#include <stdbool.h>
#include <stdint.h>

#include "fsw/eskf.h"
#include "fsw/quat.h"
#include "fsw/vec3.h"

#define FSW_RANGE_BEAMS 2u /**< laser range beams: [0] long range, [1] short range (docs/sensors.md) */
#define FSW_VEL_BEAMS 4u   /**< velocimeter beams (= ESKF_BEAMS) */

/**
 * The raw measurements of one step (docs/sensors.md): each group with its time of
 * validity and its valid flag. The flight app's boundary clears the flag of a group whose value or
 * time tag is not finite, out of its plausible range or stale (fsw/app/boundary.c).
 */
typedef struct {
    double imu_t_s;            /**< [s] end of the IMU interval (t_{k-1}, t_k] */
    vec3_t imu_dv_b_mps;       /**< [m/s] specific-force integral over the interval, body; 0 at step 0 */
    vec3_t imu_dtheta_b_rad;   /**< [rad] rotation vector of the interval, body; 0 at step 0 */
    bool imu_valid;
    double star_t_s;           /**< [s] */
    quat_t star_q_mci_b;       /**< [-] body to MCI (Hamilton, scalar first) */
    bool star_valid;
    double range_t_s;          /**< [s] */
    double range_m[FSW_RANGE_BEAMS]; /**< [m] slant range along [long, short] beam */
    bool range_valid[FSW_RANGE_BEAMS];
    double vel_t_s;            /**< [s] */
    double vel_mps[FSW_VEL_BEAMS];   /**< [m/s] ground-relative velocity along each beam, + toward the ground */
    bool vel_valid[FSW_VEL_BEAMS];
} fsw_raw_sensors_t;

/** The ground-tracked initial state uplinked before ignition (every step carries it unchanged). */
typedef struct {
    bool valid;
    double t_s;                /**< [s] time of validity */
    vec3_t r0_mci_m;           /**< [m] MCI */
    vec3_t v0_mci_mps;         /**< [m/s] MCI */
    double p0_diag[6];         /**< [m^2 x3, m^2/s^2 x3] covariance diagonal of (r0, v0) */
} fsw_uplink_t;

typedef struct {
    eskf_config_t eskf;        /**< the filter (copied into the state at the start; the copy's range_beam_b is set each step to the beam in use) */
    vec3_t range_beam_b[FSW_RANGE_BEAMS]; /**< [-] unit range beams, body: [long, short] */
    double agl_max_off_nadir_rad; /**< [rad] a beam this close to the local down measures the height */
    double agl_jump_max_m;     /**< [m] a refused beam this far off the learnt terrain offset is not flown */
    double terrain_gain;       /**< [-] per-step low-pass gain of the terrain offset (agl - datum altitude) */
    double relief_learn_len_m; /**< [m] ground track over which the relief variance is learnt (the offset's
                                    spread about its low-pass, less the range noise; docs/navigation.md "Relief") */
    double relief_corr_len_m;  /**< [m] correlation length of the relief along the ground track */
    double relief_corr_max;    /**< [-] cap of the correlation factor 2 tau / dt (tau = length / ground speed) */
    double init_max_age_s;     /**< [s] the uplink is used only this close to its time of validity */
    uint32_t imu_hold_max;     /**< consecutive steps without a valid IMU sample after which the solution is
                                    invalid (the filter holds the last sample; fsw.c then dead-reckons and
                                    reacts to the navigation loss as its phase table says) */
    uint32_t cov_every;        /**< IMU steps per covariance propagation and measurement fusion (1: every
                                    step; the nominal state is propagated every step; a star-tracker sample
                                    also fuses at once) */
} nav_filter_config_t;

typedef struct {
    bool initialised;
    eskf_config_t ecfg;        /**< the filter's configuration, fixed at its start: cfg->eskf with the
                                    flight configuration's Moon (gm, rotation, datum radius) */
    eskf_state_t kf;
    uint32_t beam;             /**< range beam fused last (FSW_RANGE_BEAMS: none) */
    uint32_t n_init_waits;     /**< steps without a usable uplink or star attitude before the start */
    uint32_t n_refused;        /**< steps whose propagation the filter refused */
    uint32_t imu_missing_run;  /**< consecutive steps without a valid IMU sample */
    double terrain_off_m;      /**< [m] height of the terrain under the trusted beam above the datum, low-passed */
    bool terrain_off_valid;    /**< terrain_off_m was learnt from at least one trusted sample */
    uint32_t terrain_off_beam; /**< the beam it was learnt on */
    double relief_var_m2;      /**< [m^2] variance of the relief under the trusted beam about its low-pass
                                    (the range noise removed; may dip below 0, used as >= 0) */
    double relief_t_s;         /**< [s] time of its last update */
} nav_filter_state_t;

/** Where a solution's agl_m comes from. */
#define NAV_AGL_NONE 0u   /**< none: agl_valid false, the laws fly the datum altitude */
#define NAV_AGL_BEAM 1u   /**< the range beam in use, trusted by the filter: rho cos(off-nadir) */
#define NAV_AGL_FILTER 2u /**< the beam refused: the filter's datum altitude + the learnt terrain offset */

/** The navigation solution of a step. */
typedef struct {
    bool valid;                /**< initialised, propagated this step, covariance sound */
    double t_s;                /**< [s] time of validity */
    vec3_t r_mci_m;            /**< [m] */
    vec3_t v_mci_mps;          /**< [m/s] */
    quat_t q_mci_b;            /**< [-] */
    vec3_t dr_update_mci_m;    /**< [m] position correction of this step's measurement updates */
    double agl_m;              /**< [m] height above the ground hit by the range beam in use */
    bool agl_valid;
    uint32_t agl_source;       /**< NAV_AGL_* */
} nav_solution_t;

/** Defaults: the eskf's (eskf.c) with the plant's beam geometry and sensor errors (docs/sensors.md). */
void nav_filter_config_default(nav_filter_config_t *cfg);
/** True when the filter configuration is valid and the beams are unit vectors. */
bool nav_filter_config_validate(const nav_filter_config_t *cfg);
/** Back to the start: the next step with a usable uplink and star attitude starts the filter. */
void nav_filter_reset(nav_filter_state_t *st);
/** The Moon of the flight configuration (they override the eskf's gm, omega and datum). */
typedef struct {
    double gm_m3ps2;           /**< [m^3/s^2] */
    double omega_radps;        /**< [rad/s] rotation about MCI z */
    double datum_radius_m;     /**< [m] Moon radius + site elevation */
} nav_filter_moon_t;

/**
 * One step at t_s. Before the filter runs, the uplink (valid, within init_max_age_s of t_s) and a
 * valid star attitude start it; the configuration (cfg->eskf with *moon) is copied into st->ecfg then,
 * once: later changes of cfg or moon take effect at the next start (nav_filter_reset). Then: the
 * nominal propagation with the IMU sample every step; every cov_every steps (or on a star sample)
 * the covariance propagation and the star, range and velocimeter updates.
 */
void nav_filter_step(const nav_filter_config_t *cfg, const nav_filter_moon_t *moon, nav_filter_state_t *st,
                     const fsw_raw_sensors_t *raw, const fsw_uplink_t *uplink, double t_s, nav_solution_t *out);
/** True when the filter trusts the range channel's last sample: not gated, the channel neither
 *  excluded nor stuck (the laws then fly the beam's height, else the filter's). */
bool nav_filter_range_trusted(const eskf_state_t *kf);

#endif /* FSW_NAV_FILTER_H */
