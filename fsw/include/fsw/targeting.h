/**
 * @file targeting.h
 * @brief Main braking's targeting (issue 13): the landing target in MCI at a time, the predicted
 *        state at the 3 km gate, and the corrections that put the gate where the fast adjustment
 *        ends over the target.
 *
 * The target: the fsw parameters target.lat_deg, target.lon_deg on the sphere of radius
 * moon_radius_m + site_elevation_m, Moon-fixed; at time t its MCI position is Rz(w t) times the
 * Moon-fixed one (w = moon_rotation_radps; the surface moves ~3.3 m/s at 44 N, so the gate time
 * of the prediction is used, not the current time).
 *
 * Predictor (a predictor-corrector, as Apollo's P63 re-solved toward a target state every 2 s):
 * the main-braking law itself (braking_step: the table's thrust-angle schedule, its altitude loop
 * and its terminal part) is flown forward from the navigation state over a point mass in central
 * gravity at the braking thrust, TGT_PRED_DT_S steps, until the gate (altitude or speed, as the
 * phase table ends the phase). The gate point wanted is the point from which the fast adjustment's
 * horizontal travel (fastadj_travel) ends over the target at the gate time + the fast adjustment's
 * duration. Miss = wanted - predicted, downrange (along the gate's horizontal velocity) and
 * crossrange (along the orbit normal r x v).
 *
 * Correctors (full thrust stays: the table is the free-range fuel optimum, so a small change of
 * the range costs fuel only to second order, docs/optimal.md):
 *   downrange: the amplitude A of an altitude hump added to the table's altitude reference,
 *     A 4 q (1 - q), q from 1 at the entry speed to 0 at the terminal segment's speed
 *     (braking_input_t.hump_m): a hump
 *     up brakes later (more range), down earlier (less). A is found by a secant step on the
 *     predicted downrange miss at each re-solve (two predictions);
 *   crossrange: a lateral acceleration a = N miss_cross / tgo^2 along the orbit normal
 *     (proportional navigation, N = 3: the energy-optimal intercept), at most TGT_LAT_ACC_FRAC of
 *     the thrust acceleration.
 * Both are held (lateral 0) once the predicted time to the gate is below TGT_FREEZE_S.
 *
 * Spread over the steps (flight-like cost): a re-solve is a job (tgt_job_t) that captures its start
 * (the navigation state, the law's state, A) when it is due and flies its two predictions
 * (tgt_pred_t: begin / advance / result) TGT_PRED_STEPS_PER_CALL predictor steps per fsw step;
 * the solution is applied when the second prediction completes: a latency of
 * ceil(steps of both predictions / TGT_PRED_STEPS_PER_CALL) fsw steps (nominal first solve: 2 x 417
 * predictor steps = 42 fsw steps = 0.84 s at 50 Hz; at most 2 TGT_PRED_STEPS_MAX / 20 = 60 steps =
 * 1.2 s, inside the 2 s period). Meanwhile the last solution flies.
 */
#ifndef FSW_TARGETING_H
#define FSW_TARGETING_H

#include <stdbool.h>
#include <stdint.h>

#include "fsw/fast_adjustment.h"
#include "fsw/main_braking.h"
#include "fsw/vec3.h"

/* Design constants of the targeting (no upload ids: ids 107..119 are other helpers' and the table
 * is indexed by id, so 120+ cannot be appended before them). */
#define TGT_PERIOD_S 2.0          /**< [s] re-solve period (Apollo P63: 2 s) */
#define TGT_PRED_DT_S 1.0         /**< [s] predictor step (the law's fastest loop: 20 s) */
#define TGT_PRED_STEPS_MAX 700u   /**< predictor steps at most (700 s: a coast of <= 120 s and the burn, nominal 416 s) */
#define TGT_PRED_STEPS_PER_CALL 20u /**< predictor steps per fsw step (~1.6 k instructions each): two
                                     *   predictions of TGT_PRED_STEPS_MAX in 60 fsw steps < the period's 100 */
#define TGT_FREEZE_S 25.0         /**< [s] crossrange corrector off below this predicted time to the gate */
#define TGT_DOWN_FREEZE_S 45.0    /**< [s] hump held below this predicted time to the gate (its authority,
                                   *   4 q (1 - q), fades toward the gate; the terminal part flies the rest) */
#define TGT_HUMP_STEP_MAX_M 500.0 /**< [m] |change of A| per re-solve at most */
#define TGT_HUMP_MAX_M 2500.0     /**< [m] |A| at most (the nominal flies 3..17.7 km high) */
#define TGT_HUMP_PROBE_M 100.0    /**< [m] secant probe of A */
#define TGT_LAT_ACC_FRAC 0.15     /**< [-] lateral acceleration <= this x thrust acceleration */
#define TGT_CROSS_GAIN 3.0        /**< [-] proportional-navigation gain N */
#define TGT_IGN_STEP_MAX_S 10.0   /**< [s] |change of the ignition time| per ignition solve at most */
#define TGT_IGN_SOLVES_MIN 2u     /**< ignition solves before the engine may be lit on their time */

typedef struct {
    double lat_deg;        /**< [deg] Moon-fixed latitude */
    double lon_deg;        /**< [deg] Moon-fixed longitude, east positive */
    double radius_m;       /**< [m] from the Moon's centre */
    double rotation_radps; /**< [rad/s] Moon rotation about MCI +z */
} tgt_site_t;

/** The world the predictor flies and the gate it stops at. */
typedef struct {
    double gm_m3ps2;        /**< [m^3/s^2] */
    double exhaust_vel_mps; /**< [m/s] mass flow = thrust / this */
    double gate_alt_m;      /**< [m] the phase ends at this altitude ... */
    double gate_speed_mps;  /**< [m/s] ... or at this speed (relative to the ground) */
    double rotation_radps;  /**< [rad/s] Moon rotation about MCI +z: the law and the gate see v - w x r */
} tgt_model_t;

/** The state the prediction starts from. */
typedef struct {
    double t_s;        /**< [s] time of the state */
    vec3_t r_mci_m;    /**< [m] */
    vec3_t v_mci_mps;  /**< [m/s] INERTIAL (nav_derived_t.v_inertial_mci_mps): the point mass flies in MCI */
    double alt_m;      /**< [m] the law's altitude above the surface */
    double mass_kg;    /**< [kg] the law's mass */
} tgt_start_t;

typedef struct {
    bool reached;      /**< the gate was reached within TGT_PRED_STEPS_MAX */
    double t_s;        /**< [s] gate time */
    vec3_t r_mci_m;    /**< [m] */
    vec3_t v_mci_mps;  /**< [m/s] inertial */
    vec3_t v_ground_mci_mps; /**< [m/s] relative to the ground, v - w x r (what the fast adjustment nulls) */
    double alt_m;      /**< [m] */
    double mass_kg;    /**< [kg] */
} tgt_gate_t;

/** An incremental prediction (tgt_predict_gate spread over calls). */
typedef struct {
    braking_state_t bs;  /**< the law's state, flown forward */
    vec3_t r_mci_m;      /**< [m] */
    vec3_t v_mci_mps;    /**< [m/s] inertial */
    double mass_kg;      /**< [kg] */
    double t_s;          /**< [s] */
    double r0_m;         /**< [m] radius at the start */
    double alt0_m;       /**< [m] altitude at the start */
    double hump_m;       /**< [m] the hump A flown */
    double coast_s;      /**< [s] engine-off coast still to fly before the law starts (ignition) */
    uint32_t steps;      /**< predictor iterations made (the gate test counts as one) */
    bool ok;             /**< no failure so far */
    bool reached;        /**< the gate was reached */
    bool done;           /**< failed, reached, or TGT_PRED_STEPS_MAX made */
} tgt_pred_t;

/** A re-solve in progress: its captured start and the first prediction's miss. */
typedef struct {
    uint32_t stage;      /**< 0 idle, 1 the prediction with A0, 2 the one with A0 + probe, 3 the ignition
                          *   prediction (a coast to t_ig_s, then the law with A = 0) */
    double t_ig_s;       /**< [s] stage 3: the ignition time it predicts */
    uint32_t calls;      /**< fsw steps (tgt_step calls) the job has run */
    tgt_start_t s0;      /**< the start state captured when the solve was due */
    braking_state_t bs0; /**< the law's state captured with it */
    double a0_m;         /**< [m] A at the start */
    double probe_m;      /**< [m] secant probe */
    double d0_m;         /**< [m] downrange miss with A0 */
    double c0_m;         /**< [m] crossrange miss with A0 */
    double tgo0_s;       /**< [s] time to the gate with A0 */
    tgt_pred_t pred;     /**< the prediction being flown */
} tgt_job_t;

typedef struct {
    bool valid;              /**< a solve has been made */
    bool frozen;             /**< below TGT_FREEZE_S: corrections held */
    bool down_frozen;        /**< below TGT_DOWN_FREEZE_S: the hump held */
    double t_solve_s;        /**< [s] time of the last solve */
    double hump_m;           /**< [m] downrange corrector A */
    vec3_t lat_acc_mci_mps2; /**< [m/s^2] crossrange corrector */
    double tgo_s;            /**< [s] predicted time to the gate at the last solve */
    double miss_down_m;      /**< [m] predicted downrange miss at the last solve (positive: gate short) */
    double miss_cross_m;     /**< [m] predicted crossrange miss (positive: target along r x v) */
    double latency_s;        /**< [s] last solve: applied this long after the state it started from */
    bool ign_valid;          /**< an ignition solve has been made */
    uint32_t ign_solves;     /**< ignition solves made */
    double ign_t_s;          /**< [s] the ignition time they chose */
    double ign_step_s;       /**< [s] the last solve's change of it */
    double ign_miss_down_m;  /**< [m] the last ignition solve's downrange miss before its change */
    tgt_job_t job;           /**< the re-solve in progress (spread over fsw steps) */
} tgt_state_t;

/** The target's MCI position at time t_s (rotating Moon). */
vec3_t tgt_site_mci(const tgt_site_t *s, double t_s);
void tgt_reset(tgt_state_t *st);
/** Starts a prediction from s0 with the law's state bs (copied) and the hump A, after an engine-off
 *  coast of coast_s (0: the law from s0). */
void tgt_pred_begin(tgt_pred_t *p, const braking_state_t *bs, const tgt_start_t *s0, double hump_m, double coast_s);
/** At most max_steps more predictor iterations (none once done). Returns p->done. */
bool tgt_pred_advance(tgt_pred_t *p, const tgt_model_t *m, const braking_config_t *bc, uint32_t max_steps);
/** The gate of a completed prediction. Returns false (out untouched) when it is not done or failed. */
bool tgt_pred_result(const tgt_pred_t *p, const tgt_model_t *m, tgt_gate_t *out);
/** Flies the main-braking law (copy of its state bs) with the hump A from s0 to the gate in one call
 *  (begin, advance to the end, result). Returns false when the law fails (bad input) or a value is
 *  not finite. */
bool tgt_predict_gate(const tgt_model_t *m, const braking_config_t *bc, const braking_state_t *bs,
                      const tgt_start_t *s0, double hump_m, tgt_gate_t *out);
/** Downrange and crossrange miss of a predicted gate (see above), for a fast adjustment that
 *  travels travel_m over the ground down the track; the track's normal is normal_ref (the ground
 *  track's normal r x (v - w x r) at the solve, any length), downrange = normal x up at the gate.
 *  The travel is relative to the ground, so the gate point and the target are compared Moon-fixed,
 *  both at the gate time: the fast adjustment's duration drops out. */
void tgt_miss(const tgt_site_t *site, const tgt_gate_t *g, vec3_t normal_ref, double travel_m, double *down_m,
              double *cross_m);
/** One fsw step of the targeting with a budget of steps_per_call predictor steps: starts a re-solve
 *  from s0 and bs when TGT_PERIOD_S has passed since the last one started (or none was made) and
 *  none is running, advances the running one, applies it when both predictions are complete.
 *  Returns false when a prediction fails: the job is dropped, the solution (every field but job)
 *  untouched. steps_per_call >= 2 TGT_PRED_STEPS_MAX solves in one call (the one-shot solve). */
bool tgt_step(const tgt_model_t *m, const tgt_site_t *site, const braking_config_t *bc, const braking_state_t *bs,
              const fastadj_limits_t *fl, const tgt_start_t *s0, uint32_t steps_per_call, tgt_state_t *st);
/** Before ignition (main braking's coast stage): one fsw step of the ignition solve. Each solve (a
 *  job of one prediction: the coast from s0 to the ignition time t_ig, then the law from its entry
 *  with A = 0, to the gate) moves t_ig by the downrange miss over the ground-track speed (a later
 *  ignition moves the whole descent down the track), at most TGT_IGN_STEP_MAX_S, within
 *  [s0 time, t_latest_s]; the first from t_first_s; the next starts when one ends. Returns false
 *  when a prediction fails (the job dropped, the ignition time untouched). */
bool tgt_ignition_step(const tgt_model_t *m, const tgt_site_t *site, const braking_config_t *bc,
                       const fastadj_limits_t *fl, const tgt_start_t *s0, double t_first_s, double t_latest_s,
                       uint32_t steps_per_call, tgt_state_t *st);
/** The engine is to be lit at t_s (a step of half_step_s either side): TGT_IGN_SOLVES_MIN solves made
 *  and their time reached, or t_latest_s reached. */
bool tgt_ignite(const tgt_state_t *st, double t_s, double half_step_s, double t_latest_s);
/** At ignition: the braking solve starts afresh (none valid, A = 0, no job); the ignition record stays. */
void tgt_begin_braking(tgt_state_t *st);
/** tgt_step with TGT_PRED_STEPS_PER_CALL: the flight call, once per fsw step in main braking. */
bool tgt_update(const tgt_model_t *m, const tgt_site_t *site, const braking_config_t *bc, const braking_state_t *bs,
                const fastadj_limits_t *fl, const tgt_start_t *s0, tgt_state_t *st);

#endif /* FSW_TARGETING_H */
