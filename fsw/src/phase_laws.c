/**
 * @file phase_laws.c
 * @brief The law of each phase descriptor (phase.h) on this step's navigation: the inputs of each
 *        law module from the navigation and the estimators, its command to the engine (see
 *        phase_laws.h). The laws themselves are their modules (main_braking, fast_adjustment,
 *        coast_brake, quintic_law).
 */
#include "fsw/phase_laws.h"

#include <math.h>
#include <stddef.h>

#include "fsw/targeting.h"
#include "fsw/thrust.h"

static thrust_limits_t engine_limits(const fsw_config_t *cfg)
{
    thrust_limits_t l;
    l.thrust_min_N = cfg->thrust_min_N;
    l.thrust_max_N = cfg->thrust_max_N;
    return l;
}

throttle_config_t fsw_throttle_cfg(const fsw_config_t *cfg, const fsw_descent_law_t *law, throttle_mode_t mode,
                                   bool fixed_end)
{
    throttle_config_t t;
    t.lim.speed_limit_mps = law->speed_limit_mps;
    t.lim.thrust_min_N = cfg->thrust_min_N;
    t.lim.thrust_max_N = cfg->thrust_max_N;
    t.lim.thrust_lo_margin = law->thrust_lo_margin;
    t.lim.thrust_hi_margin = law->thrust_hi_margin;
    t.lim.tilt_max_deg = law->tilt_max_deg;
    t.lim.slew_max_dps = cfg->slew_rate_dps * cfg->slew_margin;
    t.lim.tgo_min_s = law->tgo_min_s;
    t.lim.tgo_max_s = law->tgo_max_s;
    t.mode = mode;
    t.hold_horizon_s = cfg->hold_horizon_s;
    t.research_period_s = law->research_period_s;
    t.tgo_freeze_s = law->tgo_freeze_s;
    t.tgo_floor_s = law->tgo_floor_s;
    /* the descent: the vertical counts down to the shortest time-to-go the law plans */
    t.tgo_floor_up_s = ((mode == THROTTLE_PLAN) && fixed_end) ? fmin(law->tgo_floor_s, law->tgo_min_s) : law->tgo_floor_s;
    t.arrive_pos_m = law->arrive_pos_m;
    t.arrive_hpos_m = law->arrive_hpos_m;
    t.arrive_vel_mps = law->arrive_vel_mps;
    t.dt_s = cfg->dt_s;
    return t;
}

/** The quintic/coast-brake parameters of a phase. */
static const fsw_descent_law_t *phase_law_params(const fsw_config_t *cfg, fsw_phase_t p)
{
    const fsw_descent_law_t *law = &cfg->slow_law;
    if (p == PHASE_FAST_ADJUSTMENT) {
        law = &cfg->fast_law;
    } else if (p == PHASE_COARSE_AVOIDANCE) {
        law = &cfg->coarse_law;
    } else if (p == PHASE_FINE_AVOIDANCE) {
        law = &cfg->fine_law;
    } else {
        /* slow descent (the other phases fly no quintic or coast-brake law) */
    }
    return law;
}

double fsw_phase_altitude(const fsw_config_t *cfg, phase_alt_t a, double *vz_mps)
{
    const double alt_m[] = {-HUGE_VAL,
                            cfg->braking_end_alt_m,
                            cfg->fast_end_alt_m,
                            cfg->hover_alt_m,
                            cfg->hover_alt_m - cfg->coarse_floor_margin_m,
                            cfg->fine_end_alt_m,
                            cfg->fine_end_alt_m - cfg->gate_margin_m,
                            cfg->cutoff_alt_m,
                            cfg->cutoff_alt_m - (0.5 * cfg->gate_margin_m),
                            cfg->braking_end_alt_m - cfg->braking_floor_margin_m};
    const double rate_mps[] = {0.0, 0.0, cfg->fast_end_vz_mps, 0.0, 0.0, cfg->fine_end_vz_mps, 0.0, 0.0, 0.0, 0.0};
    const uint32_t i = ((uint32_t)a < (uint32_t)(sizeof alt_m / sizeof alt_m[0])) ? (uint32_t)a : 0u;
    if (vz_mps != NULL) {
        *vz_mps = rate_mps[i];
    }
    return alt_m[i];
}

double fsw_phase_timeout(const fsw_config_t *cfg, phase_timeout_t t)
{
    double limit_s = HUGE_VAL;
    if (t == PHASE_TIMEOUT_COARSE) {
        limit_s = cfg->coarse_timeout_s;
    } else if (t == PHASE_TIMEOUT_FREE_FALL) {
        limit_s = cfg->freefall_timeout_s;
    } else {
        /* none */
    }
    return limit_s;
}

/* ---------------------------------------------------------------- the laws */

static braking_input_t braking_input(const fsw_state_t *st, const nav_derived_t *nav)
{
    braking_input_t bi;
    bi.alt_m = est_track_alt(&st->est, nav->geometric_alt_m, nav->alt_m);
    bi.vz_mps = nav->vz_mps;
    bi.speed_mps = nav->speed_mps;
    bi.up_mci = nav->up_mci;
    bi.vh_mci_mps = nav->vh_mci_mps;
    bi.radius_m = nav->radius_m;
    bi.mass_kg = est_law_mass(&st->est);
    bi.gravity_mps2 = nav->gravity_mps2;
    bi.hump_m = st->targeting.hump_m;
    bi.lat_acc_mci_mps2 = st->targeting.lat_acc_mci_mps2;
    return bi;
}

/** Main braking's targeting (targeting.h): re-solved every TGT_PERIOD_S from this step's state.
 *  A failed prediction (a state the law refuses, a mass estimate used up) is not a guidance
 *  failure: the table flies on with the hump held and no lateral correction. */
/** The targeting's world, target and fast adjustment from the configuration; its start from this
 *  step's navigation. */
typedef struct {
    tgt_model_t m;
    tgt_site_t site;
    fastadj_limits_t fl;
    tgt_start_t s0;
} tgt_world_t;

static tgt_world_t targeting_world(const fsw_config_t *cfg, const fsw_state_t *st, const nav_derived_t *nav)
{
    tgt_world_t w;
    /* the predictor stops where the phase does: on the speed gate, or at the altitude floor below it */
    w.m = (tgt_model_t){cfg->moon_gm_m3ps2, cfg->exhaust_vel_mps, cfg->braking_end_alt_m - cfg->braking_floor_margin_m,
                        cfg->braking.gate_speed_mps,
                        cfg->moon_rotation_radps};
    w.site = (tgt_site_t){cfg->target_lat_deg, cfg->target_lon_deg, cfg->moon_radius_m + cfg->site_elevation_m,
                          cfg->moon_rotation_radps};
    w.fl = fastadj_limits(&cfg->fast_adjustment, cfg->thrust_min_N, cfg->thrust_max_N, cfg->slew_rate_dps,
                          cfg->fast_end_alt_m);
    w.s0 = (tgt_start_t){st->t_last_s, nav->r_mci_m, nav->v_inertial_mci_mps,
                         est_track_alt(&st->est, nav->geometric_alt_m, nav->alt_m), est_law_mass(&st->est)};
    return w;
}

static void run_targeting(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav)
{
    const tgt_world_t w = targeting_world(cfg, st, nav);
    if (!tgt_update(&w.m, &w.site, &cfg->braking, &st->braking, &w.fl, &w.s0, &st->targeting)) {
        st->targeting.lat_acc_mci_mps2 = vec3_make(0.0, 0.0, 0.0);
    }
}

static void engine_off(vec3_t dir_mci, fsw_command_t *cmd);

/** Main braking's hold stage, the coast before ignition: engine off, the axis at the direction the
 *  braking law would command at entry now (no slew at ignition), while the targeting chooses the
 *  ignition time (fsw.c lights the engine, tgt_ignite). A failed ignition solve keeps the last
 *  time (or the window's end). */
static void run_coast(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav, fsw_command_t *cmd)
{
    const tgt_world_t w = targeting_world(cfg, st, nav);
    braking_state_t entry;
    braking_reset(&entry);
    braking_input_t bi = braking_input(st, nav);
    bi.hump_m = 0.0;
    bi.lat_acc_mci_mps2 = vec3_make(0.0, 0.0, 0.0);
    braking_output_t bo;
    const bool dir_ok = braking_step(&cfg->braking, &entry, &bi, &bo);
    const double window_s = cfg->ignition_window_s;
    (void)tgt_ignition_step(&w.m, &w.site, &cfg->braking, &w.fl, &w.s0, st->phase_start_s + (0.5 * window_s),
                            st->phase_start_s + window_s, TGT_PRED_STEPS_PER_CALL, &st->targeting);
    engine_off(dir_ok ? bo.dir_mci : nav->up_mci, cmd);
    st->pitch_deg = dir_ok ? bo.pitch_deg : st->pitch_deg;
}

static bool run_braking(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav, fsw_command_t *cmd)
{
    run_targeting(cfg, st, nav);
    const braking_input_t bi = braking_input(st, nav);
    braking_output_t bo;
    const bool ok = braking_step(&cfg->braking, &st->braking, &bi, &bo);
    if (ok) {
        cmd->engine_on = true;
        cmd->thrust_N = bo.thrust_N;
        cmd->dir_mci = bo.dir_mci;
        cmd->feasible = true;
        st->pitch_deg = bo.pitch_deg;
    }
    return ok;
}

/** Engine command from a planned acceleration in the target frame; pitch telemetry. */
static bool command_from_accel(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav,
                               const throttle_output_t *to, fsw_command_t *cmd)
{
    const thrust_limits_t lim = engine_limits(cfg);
    thrust_cmd_t tcmd;
    const bool ok = thrust_from_accel(&lim, vec3_from_enu(&st->frame.enu, to->acc_cmd_mps2), nav->g_mci_mps2,
                                      est_law_mass(&st->est), nav->up_mci, &tcmd);
    cmd->engine_on = true;
    cmd->thrust_N = tcmd.thrust_N;
    cmd->dir_mci = tcmd.dir_mci;
    cmd->saturated = tcmd.saturated;
    cmd->feasible = to->feasible;
    st->tgo_s = to->tgo_s;
    st->pitch_deg = 90.0 - (vec3_angle(tcmd.dir_mci, nav->up_mci) * FSW_DEG_PER_RAD);
    st->plan_arrived = to->arrived;
    return ok;
}

/** Boundary conditions of a terminal plan in the current target frame: the state from the
 *  navigation, the height above the target from the altimeter when it is valid (flat ground around
 *  the site: the altimeter is far more precise than the navigation position), the horizontal mode and
 *  the vertical target (alt_m, vz_mps, end condition). */
static void plan_bc_from_nav(const fsw_state_t *st, const nav_derived_t *nav, divert_mode_t hmode, double alt_m,
                             double vz_mps, plan_end_t vend, plan_bc_t *bc)
{
    vec3_t p;
    vec3_t v;
    vec3_t a;
    divert_to_frame(&st->frame, nav->r_mci_m, nav->v_mci_mps, vec3_make(0.0, 0.0, 0.0), &p, &v, &a);
    if (!nav->alt_geometric) {
        p.z = nav->alt_m;
    }
    divert_horizontal_bc(hmode, p, v, a, bc);
    divert_vertical_bc(p, v, a, alt_m, vz_mps, 0.0, vend, bc);
}

/** The quintic law (PLAN or HOLD) to a vertical target with a horizontal mode, in the current frame. */
static bool run_quintic(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav, throttle_mode_t mode,
                        divert_mode_t hmode, phase_alt_t target, plan_end_t vend, fsw_command_t *cmd)
{
    bool ok = st->frame_valid;
    if (ok) {
        plan_bc_t bc;
        throttle_output_t to;
        double vz_mps;
        const fsw_descent_law_t *law = phase_law_params(cfg, st->phase);
        const double alt_m = fsw_phase_altitude(cfg, target, &vz_mps);
        /* A fixed target's rate is flown at most at the law's speed limit ("at most" fine_end_vz). */
        vz_mps = fmax(vz_mps, -law->speed_limit_mps);
        plan_bc_from_nav(st, nav, hmode, alt_m, vz_mps, vend, &bc);
        const throttle_config_t tc = fsw_throttle_cfg(cfg, law, mode, vend == PLAN_END_FIXED);
        const vec3_t g_enu = vec3_to_enu(&st->frame.enu, nav->g_mci_mps2);
        ok = throttle_step(&tc, &st->quintic, &bc, est_law_mass(&st->est), g_enu, &to);
        if (ok) {
            ok = command_from_accel(cfg, st, nav, &to, cmd);
        }
    }
    return ok;
}

/** The coast-brake law (phases 3-5) to the target above the current frame's origin, with the divert there. */
static bool run_coast_brake(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav, phase_alt_t target,
                            fsw_command_t *cmd)
{
    bool ok = st->frame_valid;
    if (ok) {
        plan_bc_t bc;
        throttle_output_t to;
        double vz_mps;
        const double alt_m = fsw_phase_altitude(cfg, target, &vz_mps);
        plan_bc_from_nav(st, nav, DIVERT_TO_SITE, alt_m, vz_mps, PLAN_END_FIXED, &bc);
        coast_brake_config_t dc;
        dc.base = fsw_throttle_cfg(cfg, phase_law_params(cfg, st->phase), THROTTLE_PLAN, false);
        dc.freeze_speed_mps = cfg->descent_freeze_speed_mps;
        dc.speed_gain_ps = cfg->descent_speed_gain_ps;
        dc.height_filter_s = cfg->descent_height_filter_s;
        dc.divert_excess = cfg->descent_divert_excess;
        const vec3_t g_enu = vec3_to_enu(&st->frame.enu, nav->g_mci_mps2);
        ok = coast_brake_step(&dc, &st->descent, &bc, est_law_mass(&st->est), g_enu, &to);
        if (ok) {
            ok = command_from_accel(cfg, st, nav, &to, cmd);
        }
    }
    return ok;
}

/** Fast adjustment: the nulling-rotation law; the quintic velocity targeting when that law finds
 *  no feasible pitch (latched for the rest of the phase). */
static bool run_fast(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav, fsw_command_t *cmd)
{
    bool ok = true;
    if (!st->fast_fallback) {
        const fastadj_limits_t lim = fastadj_limits(&cfg->fast_adjustment, cfg->thrust_min_N, cfg->thrust_max_N,
                                                    cfg->slew_rate_dps, cfg->fast_end_alt_m);
        const fastadj_input_t fi = {est_track_alt(&st->est, nav->geometric_alt_m, nav->alt_m), nav->vz_mps,
                                    nav->up_mci, nav->vh_mci_mps, est_law_mass(&st->est), nav->gravity_mps2};
        fastadj_output_t fo;
        ok = fastadj_step(&lim, &st->fastadj, &fi, &fo);
        if (ok && fo.feasible) {
            cmd->engine_on = true;
            cmd->thrust_N = fo.thrust_N;
            cmd->dir_mci = fo.dir_mci;
            cmd->feasible = true;
            st->pitch_deg = fo.pitch_deg;
        } else if (ok) {
            st->fast_fallback = true;
        } else {
            /* not finite: the caller holds the last command */
        }
    }
    if (ok && st->fast_fallback) {
        /* Velocity targeting: horizontal 0, vertical fast_end_vz, acceleration 0 (thrust vertical). */
        ok = run_quintic(cfg, st, nav, THROTTLE_PLAN, DIVERT_NULL_VELOCITY, PHASE_ALT_FAST_END, PLAN_END_FREE_POS, cmd);
    }
    return ok;
}

static void engine_off(vec3_t dir_mci, fsw_command_t *cmd)
{
    cmd->engine_on = false;
    cmd->thrust_N = 0.0;
    cmd->dir_mci = dir_mci; /* attitude held (vertical when navigation is known) for the touchdown */
    cmd->feasible = true;
}

static void safe_hold(const fsw_config_t *cfg, const fsw_state_t *st, fsw_command_t *cmd)
{
    /* Thrust along the last known up at the estimated weight on the nominal surface. */
    const double rs_m = cfg->moon_radius_m + cfg->site_elevation_m;
    const double g_mps2 = cfg->moon_gm_m3ps2 / (rs_m * rs_m);
    const thrust_limits_t lim = engine_limits(cfg);
    cmd->engine_on = true;
    cmd->thrust_N = thrust_clamp(&lim, est_law_mass(&st->est) * g_mps2, &cmd->saturated);
    cmd->dir_mci = st->last_up_mci;
    cmd->feasible = false;
}

/** The descent law of phases 3-5 (descent_law): the quintic plan, or the coast-brake law (whose
 *  capture is the quintic plan). The law flown in *flown. */
static bool run_descent(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav, phase_alt_t target,
                        fsw_command_t *cmd, fsw_law_t *flown)
{
    bool ok;
    if (cfg->descent_law >= 0.5) {
        ok = run_coast_brake(cfg, st, nav, target, cmd);
        *flown = st->descent.capture ? FSW_LAW_QUINTIC : FSW_LAW_COAST_BRAKE;
    } else {
        ok = run_quintic(cfg, st, nav, THROTTLE_PLAN, DIVERT_TO_SITE, target, PLAN_END_FIXED, cmd);
        *flown = FSW_LAW_QUINTIC;
    }
    return ok;
}

/** The law of this phase and stage from its descriptor, and its target. */
static phase_law_t law_of(const fsw_state_t *st, phase_alt_t *target)
{
    const phase_desc_t *d = phase_desc(st->phase);
    phase_law_t law = PHASE_LAW_ENGINE_OFF;
    *target = PHASE_ALT_NONE;
    if ((d != NULL) && (st->stage == FSW_STAGE_HOLD) && (d->hold_law != PHASE_LAW_NONE)) {
        law = d->hold_law;
        *target = d->hold_target;
    } else if (d != NULL) {
        law = d->law;
        *target = d->target;
    } else {
        /* not a phase: engine off */
    }
    return law;
}

bool fsw_run_law(const fsw_config_t *cfg, fsw_state_t *st, const nav_derived_t *nav, fsw_command_t *cmd)
{
    bool ok = true;
    st->tgo_s = 0.0;
    phase_alt_t target;
    const phase_law_t law = law_of(st, &target);
    fsw_law_t flown = st->law; /* no navigation: the held command's law */
    if (law == PHASE_LAW_SAFE_HOLD) {
        safe_hold(cfg, st, cmd);
        flown = FSW_LAW_SAFE_HOLD;
    } else if (law == PHASE_LAW_ENGINE_OFF) {
        engine_off((nav != NULL) ? nav->up_mci : cmd->dir_mci, cmd);
        flown = FSW_LAW_ENGINE_OFF;
    } else if (nav == NULL) {
        ok = true; /* no navigation: the last command is held */
    } else if (law == PHASE_LAW_IGNITION_COAST) {
        run_coast(cfg, st, nav, cmd);
        flown = FSW_LAW_COAST;
    } else if (law == PHASE_LAW_MAIN_BRAKING) {
        ok = run_braking(cfg, st, nav, cmd);
        flown = FSW_LAW_TABLE;
    } else if (law == PHASE_LAW_FAST_ADJUSTMENT) {
        ok = run_fast(cfg, st, nav, cmd);
        flown = st->fast_fallback ? FSW_LAW_QUINTIC : FSW_LAW_FAST_ADJUSTMENT;
    } else if (law == PHASE_LAW_DESCENT) {
        ok = run_descent(cfg, st, nav, target, cmd, &flown);
    } else {
        ok = run_quintic(cfg, st, nav, THROTTLE_HOLD, DIVERT_TO_SITE, target, PLAN_END_FIXED, cmd);
        st->plan_arrived = false;
        flown = FSW_LAW_HOLD;
    }
    st->law = flown;
    return ok;
}
