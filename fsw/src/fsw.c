/**
 * @file fsw.c
 * @brief The fixed step (see fsw.h): check the inputs, derive the navigation quantities once,
 *        run the phase table (phase.h) and its laws (phase_laws.h), pack the output. Every output
 *        is finite.
 */
#include "fsw/fsw.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "fsw/nav.h"
#include "fsw/phase_laws.h"

/* ---------------------------------------------------------------- views of the configuration */

static nav_limits_t nav_limits(const fsw_config_t *cfg)
{
    nav_limits_t l;
    l.gm_m3ps2 = cfg->moon_gm_m3ps2;
    l.surface_radius_m = cfg->moon_radius_m + cfg->site_elevation_m;
    l.radius_min_m = cfg->nav_radius_min_m;
    l.radius_max_m = cfg->nav_radius_max_m;
    l.speed_max_mps = cfg->nav_speed_max_mps;
    l.max_age_s = cfg->nav_timeout_s;
    l.alt_valid_max_m = cfg->alt_valid_max_m;
    l.omega_moon_radps = cfg->moon_rotation_radps;
    return l;
}

/* ---------------------------------------------------------------- targets and imaging */

/** Surface point directly below the lander, from the measured altitude. */
static vec3_t point_below(const nav_derived_t *nav) { return vec3_scale(nav->up_mci, nav->radius_m - nav->alt_m); }

static void reset_laws(fsw_state_t *st)
{
    throttle_reset(&st->quintic);
    coast_brake_reset(&st->descent);
    st->plan_arrived = false;
}

static void set_target_frame(fsw_state_t *st, vec3_t origin_mci_m)
{
    st->frame_valid = divert_frame(origin_mci_m, &st->frame);
    reset_laws(st);
}

/** The kind of site the current phase and stage accept. */
static fsw_image_kind_t accepting(const fsw_state_t *st)
{
    fsw_image_kind_t k = FSW_IMAGE_NONE;
    if (st->phase == PHASE_COARSE_AVOIDANCE) {
        k = FSW_IMAGE_COARSE;
    } else if ((st->phase == PHASE_FINE_AVOIDANCE) && (st->stage == FSW_STAGE_HOLD)) {
        k = FSW_IMAGE_FINE;
    } else {
        /* no site expected */
    }
    return k;
}

/** A site answer and the request timeout. Returns the fault bits raised. */
static uint32_t handle_sites(const fsw_config_t *cfg, fsw_state_t *st, const fsw_site_t *site, double t_s)
{
    uint32_t faults = 0u;
    vec3_t site_mci_m;
    const fsw_image_kind_t kind = accepting(st);
    const imaging_answer_t a = imaging_answer(&cfg->imaging, &st->imaging, site, kind, &site_mci_m);
    if ((a == IMAGING_ACCEPTED) && (kind == FSW_IMAGE_COARSE)) {
        set_target_frame(st, site_mci_m);
    } else if (a == IMAGING_REJECTED) {
        faults |= FSW_FAULT_SITE_REJECTED;
        st->site_rejects += 1u;
    } else {
        /* no answer, or the fine site (kept for the end of the hover) */
    }
    if (imaging_timed_out(&cfg->imaging, &st->imaging, t_s)) {
        faults |= FSW_FAULT_SITE_TIMEOUT;
    }
    return faults;
}

/* ---------------------------------------------------------------- phase table */

/** The entry action of the phase table's descriptor. */
static void entry_action(fsw_state_t *st, phase_entry_t e, const nav_derived_t *nav, double t_s)
{
    if (((e == PHASE_ENTRY_FRAME_BELOW) || (e == PHASE_ENTRY_COARSE_IMAGE)) && (nav != NULL)) {
        const vec3_t below = point_below(nav);
        set_target_frame(st, below); /* the fallback's frame; coarse: hover over the image centre until a site */
        if (e == PHASE_ENTRY_COARSE_IMAGE) {
            imaging_request(&st->imaging, FSW_IMAGE_COARSE, below, t_s);
        }
    } else if (e == PHASE_ENTRY_FINE_IMAGE) {
        /* The frame stays at the coarse site; the hover is held over it while imaging. */
        imaging_request(&st->imaging, FSW_IMAGE_FINE, st->frame.origin_mci_m, t_s);
    } else if (e == PHASE_ENTRY_END_IMAGING) {
        imaging_cancel(&st->imaging);
    } else {
        /* nothing */
    }
}

static void enter_phase(fsw_state_t *st, fsw_phase_t next, const nav_derived_t *nav, double t_s)
{
    const phase_desc_t *d = phase_desc(next);
    const bool resuming = (st->phase == PHASE_SAFE_HOLD) && (next == st->resume_phase);
    if (next == PHASE_SAFE_HOLD) {
        st->resume_phase = st->phase; /* the stage is kept too: safe hold does not change it */
    }
    st->phase = next;
    st->phase_start_s = t_s;
    reset_laws(st);
    st->alt_ahead_m = HUGE_VAL;
    if ((d != NULL) && !resuming && (next != PHASE_SAFE_HOLD)) {
        st->stage = (d->hold_law != PHASE_LAW_NONE) ? FSW_STAGE_HOLD : FSW_STAGE_LAW;
        if (next == PHASE_FAST_ADJUSTMENT) {
            fastadj_reset(&st->fastadj);
            st->fast_fallback = false;
        }
        entry_action(st, d->entry, nav, t_s);
    }
}

/** The hold stage is over (hover done): to the fine site, or (timeout) straight down. */
static void leave_hold(fsw_state_t *st)
{
    st->stage = FSW_STAGE_LAW;
    if (st->phase == PHASE_MAIN_BRAKING) {
        /* ignition: the law's entry is this step; its targeting starts afresh */
        braking_reset(&st->braking);
        tgt_begin_braking(&st->targeting);
    } else if (st->imaging.fine_site_valid) {
        set_target_frame(st, st->imaging.fine_site_mci_m);
    } else {
        reset_laws(st);
    }
}

/** The navigation state of this step: measured, dead-reckoned, or none. */
typedef struct {
    bool have;              /**< d holds a navigation state */
    bool dead_reckoned;     /**< ... propagated from the last good one */
    bool lost;              /**< invalid past nav_timeout_s */
    bool good_again;        /**< valid for nav_recover_s */
    nav_derived_t d;
} step_nav_t;

/** The condition bits of the current phase's descriptor. */
static uint32_t phase_conditions(const fsw_config_t *cfg, const fsw_state_t *st, const fsw_input_t *in,
                                 const step_nav_t *nav, bool time_ok)
{
    const phase_desc_t *d = phase_desc(st->phase);
    uint32_t c = in->contact ? PHASE_COND_CONTACT : 0u;
    c |= nav->lost ? PHASE_COND_NAV_LOST : 0u;
    c |= nav->good_again ? PHASE_COND_NAV_GOOD : 0u;
    if ((d != NULL) && time_ok && ((in->t_s - st->phase_start_s) > fsw_phase_timeout(cfg, d->timeout))) {
        c |= PHASE_COND_TIMEOUT;
    }
    if ((d != NULL) && nav->have) {
        const double gate_m = fsw_phase_altitude(cfg, d->gate_alt, NULL);
        c |= (nav->d.alt_m <= gate_m) ? PHASE_COND_ALT_GATE : 0u;
        c |= (st->alt_ahead_m <= gate_m) ? PHASE_COND_ALT_AHEAD : 0u;
        c |= (nav->d.alt_m <= fsw_phase_altitude(cfg, d->floor_alt, NULL)) ? PHASE_COND_FLOOR : 0u;
        c |= (nav->d.speed_mps <= cfg->braking.gate_speed_mps) ? PHASE_COND_SPEED_GATE : 0u;
        c |= st->plan_arrived ? PHASE_COND_ARRIVED : 0u;
    }
    return c;
}

/** The phase table decides the phase, then the stage. */
static void run_table(const fsw_config_t *cfg, fsw_state_t *st, const fsw_input_t *in, const step_nav_t *nav,
                      bool time_ok)
{
    const uint32_t cond = phase_conditions(cfg, st, in, nav, time_ok);
    const phase_desc_t *d = phase_desc(st->phase);
    const bool in_hold = (d != NULL) && (d->hold_law != PHASE_LAW_NONE) && (st->stage == FSW_STAGE_HOLD);
    const fsw_phase_t next = phase_next(st->phase, cond, in_hold ? 1 : 0, st->resume_phase);
    if (next != st->phase) {
        enter_phase(st, next, nav->have ? &nav->d : NULL, in->t_s);
    }
    const bool hover_done = time_ok && nav->have && ((in->t_s - st->phase_start_s) >= cfg->hover_time_s) && !st->imaging.pending;
    /* main braking's hold stage is the coast before ignition: over when the targeting lights the engine */
    const bool ignite = time_ok && tgt_ignite(&st->targeting, in->t_s, 0.5 * cfg->dt_s,
                                              st->phase_start_s + cfg->ignition_window_s);
    const bool hold_done = (st->phase == PHASE_MAIN_BRAKING) ? ignite : hover_done;
    if ((st->stage == FSW_STAGE_HOLD) && (st->phase != PHASE_SAFE_HOLD) &&
        (phase_hold_over(st->phase, hold_done ? PHASE_COND_HOLD_DONE : 0u) != 0)) {
        leave_hold(st);
    }
}

/* ---------------------------------------------------------------- navigation */

/** Dead reckoning: the state propagated from its time to t_s under gravity and the command in
 *  force (thrust over the law's mass along its direction). */
static void dead_reckon(const fsw_config_t *cfg, fsw_state_t *st, double t_s)
{
    const double dt = t_s - st->dr_t_s;
    if (dt > 0.0) {
        const vec3_t a_thrust = st->cmd_engine_on
                                    ? vec3_scale(st->cmd_dir_mci, st->cmd_thrust_N / est_law_mass(&st->est))
                                    : vec3_make(0.0, 0.0, 0.0);
        nav_propagate(cfg->moon_gm_m3ps2, a_thrust, dt, &st->dr_r_mci_m, &st->dr_v_mci_mps);
        st->dr_t_s = t_s;
    }
}

/** An accepted navigation solution: derived quantities, the estimators, the health record. */
static void nav_accepted(const fsw_config_t *cfg, fsw_state_t *st, const fsw_input_t *in, const nav_solution_t *sol,
                         bool alt_ok, step_nav_t *nav)
{
    const nav_limits_t nl = nav_limits(cfg);
    nav_derive(&nl, sol->r_mci_m, sol->v_mci_mps, sol->agl_m, alt_ok, &nav->d);
    const est_command_t c = {st->cmd_engine_on, st->cmd_thrust_N, st->cmd_dir_mci};
    est_accel_scale(&cfg->estimators, &st->est, sol->t_s, sol->v_mci_mps, nav->d.g_mci_mps2, &c, 2.0 * cfg->dt_s);
    if (!nav->d.alt_geometric) {
        est_terrain(&cfg->estimators, &st->est, nav->d.geometric_alt_m - nav->d.alt_m, in->t_s);
    }
    if (!st->nav_good_run) {
        st->nav_good_since_s = in->t_s;
    }
    st->nav_good_run = true;
    st->nav_last_good_s = in->t_s;
    st->last_up_mci = nav->d.up_mci;
    st->dr_valid = true;
    st->dr_r_mci_m = sol->r_mci_m;
    st->dr_v_mci_mps = sol->v_mci_mps;
    st->dr_t_s = in->t_s;
    nav->have = true;
    nav->good_again = (in->t_s - st->nav_good_since_s) >= cfg->nav_recover_s;
}

/** The navigation solution of this step: the onboard filter's from the raw sensors (the flight
 *  configuration), or the one given in the input (nav_filter_on = 0: guidance tests on a model). */
static void nav_source(const fsw_config_t *cfg, fsw_state_t *st, const fsw_input_t *in, bool time_ok,
                       nav_solution_t *sol)
{
    (void)memset(sol, 0, sizeof *sol);
    if (cfg->nav_filter_on >= 0.5) {
        if (time_ok) {
            /* the filter's Moon is the upload's (params 1, 2, 3, 107), read once at the filter's start */
            const nav_filter_moon_t moon = {cfg->moon_gm_m3ps2, cfg->moon_rotation_radps,
                                            cfg->moon_radius_m + cfg->site_elevation_m};
            nav_filter_step(&cfg->nav_filter, &moon, &st->nav, &in->raw, &in->uplink, in->t_s, sol);
        }
    } else {
        sol->valid = in->nav_valid;
        sol->t_s = in->nav_t_s;
        sol->r_mci_m = in->r_mci_m;
        sol->v_mci_mps = in->v_mci_mps;
        sol->agl_m = in->altimeter_m;
        sol->agl_valid = in->altimeter_valid;
    }
}

/** The targets follow the filter's horizontal position correction (nav_filter.h: targets relative
 *  to the vehicle). */
static void shift_targets(fsw_state_t *st, const nav_solution_t *sol)
{
    const double rn = vec3_norm(sol->r_mci_m);
    const bool usable = sol->valid && (isfinite(rn) != 0) && (rn > 0.0) && vec3_is_finite(sol->dr_update_mci_m);
    const vec3_t dh = usable ? vec3_reject(sol->dr_update_mci_m, vec3_scale(sol->r_mci_m, 1.0 / rn))
                             : vec3_make(0.0, 0.0, 0.0);
    if (vec3_is_finite(dh)) {
        if (st->frame_valid) {
            st->frame.origin_mci_m = vec3_add(st->frame.origin_mci_m, dh);
        }
        if (st->imaging.fine_site_valid) {
            st->imaging.fine_site_mci_m = vec3_add(st->imaging.fine_site_mci_m, dh);
        }
    }
}

/** The targets held in MCI are points of the ground: they turn with the Moon, omega dt per step
 *  (the target frame's origin and axes, the fine site, the image anchor the site offsets refer to).
 *  Held as MCI at the step's time, every law keeps working on MCI vectors of one instant. */
static void turn_targets(const fsw_config_t *cfg, fsw_state_t *st)
{
    const double w = cfg->moon_rotation_radps;
    if (w != 0.0) {
        st->frame.origin_mci_m = nav_turn_with_moon(w, cfg->dt_s, st->frame.origin_mci_m);
        st->frame.enu.east = nav_turn_with_moon(w, cfg->dt_s, st->frame.enu.east);
        st->frame.enu.north = nav_turn_with_moon(w, cfg->dt_s, st->frame.enu.north);
        st->frame.enu.up = nav_turn_with_moon(w, cfg->dt_s, st->frame.enu.up);
        st->imaging.fine_site_mci_m = nav_turn_with_moon(w, cfg->dt_s, st->imaging.fine_site_mci_m);
        st->imaging.anchor_mci_m = nav_turn_with_moon(w, cfg->dt_s, st->imaging.anchor_mci_m);
    }
}

/** This step's navigation state. Returns the fault bits raised. */
static uint32_t step_navigation(const fsw_config_t *cfg, fsw_state_t *st, const fsw_input_t *in, bool time_ok,
                                step_nav_t *nav)
{
    const nav_limits_t nl = nav_limits(cfg);
    nav_solution_t sol;
    nav_source(cfg, st, in, time_ok, &sol);
    shift_targets(st, &sol);
    turn_targets(cfg, st);
    const bool nav_ok = time_ok && nav_solution_ok(&nl, in->t_s, sol.t_s, sol.r_mci_m, sol.v_mci_mps, sol.valid);
    const bool alt_ok = nav_altimeter_ok(&nl, sol.agl_m, sol.agl_valid);
    const phase_desc_t *d = phase_desc(st->phase);
    uint32_t faults = 0u;
    nav->have = false;
    nav->dead_reckoned = false;
    nav->lost = false;
    nav->good_again = false;
    if (nav_ok) {
        /* an external altimeter that fails is a fault; the filter's beam out of its nadir cone or
         * range is geometry (FSW_STATUS_ALT_GEOMETRIC says the datum altitude flies) */
        faults |= (alt_ok || (cfg->nav_filter_on >= 0.5)) ? 0u : FSW_FAULT_ALT_INVALID;
        nav_accepted(cfg, st, in, &sol, alt_ok, nav);
    } else {
        faults |= FSW_FAULT_NAV_INVALID;
        st->nav_rejects += 1u;
        st->nav_good_run = false;
        nav->lost = time_ok && ((in->t_s - st->nav_last_good_s) > cfg->nav_timeout_s);
        faults |= nav->lost ? FSW_FAULT_NAV_LOST : 0u;
        if (time_ok && st->dr_valid && (d != NULL) && (d->nav_lost == PHASE_NAV_LOST_DEAD_RECKON)) {
            dead_reckon(cfg, st, in->t_s);
            /* the propagated state passes the checks of a measured one, or there is none */
            st->dr_valid = nav_solution_ok(&nl, in->t_s, in->t_s, st->dr_r_mci_m, st->dr_v_mci_mps, true);
            if (st->dr_valid) {
                nav_derive(&nl, st->dr_r_mci_m, st->dr_v_mci_mps, sol.agl_m, alt_ok, &nav->d);
                nav->have = true;
                nav->dead_reckoned = true;
            }
        }
    }
    return faults;
}

/* ---------------------------------------------------------------- API */

fsw_status_t fsw_init(const fsw_config_t *cfg, fsw_state_t *st)
{
    fsw_status_t s = FSW_ERR_NULL;
    if ((cfg != NULL) && (st != NULL)) {
        s = fsw_config_validate(cfg);
        (void)memset(st, 0, sizeof *st); /* every field 0, false, NULL: then the non-zero ones */
        st->initialised = (s == FSW_OK);
        st->phase = PHASE_MAIN_BRAKING;
        /* a coast before ignition when the window is open (the descriptor's hold stage) */
        st->stage = (cfg->ignition_window_s > 0.0) ? FSW_STAGE_HOLD : FSW_STAGE_LAW;
        st->resume_phase = PHASE_MAIN_BRAKING;
        est_init(&cfg->estimators, cfg->mass0_kg, cfg->thrust_max_N, cfg->dt_s, &st->est);
        st->cmd_dir_mci = vec3_make(0.0, 0.0, 1.0);
        st->last_up_mci = vec3_make(0.0, 0.0, 1.0);
        braking_reset(&st->braking);
        tgt_reset(&st->targeting);
        fastadj_reset(&st->fastadj);
        reset_laws(st);
        st->alt_ahead_m = HUGE_VAL;
        st->frame.enu.east = vec3_make(1.0, 0.0, 0.0);
        st->frame.enu.north = vec3_make(0.0, 1.0, 0.0);
        st->frame.enu.up = vec3_make(0.0, 0.0, 1.0);
        imaging_reset(&st->imaging);
        nav_filter_reset(&st->nav);
    }
    return s;
}

static uint32_t status_bits(const fsw_state_t *st, const fsw_command_t *cmd, const step_nav_t *nav)
{
    const bool hovering = (st->phase == PHASE_FINE_AVOIDANCE) && (st->stage == FSW_STAGE_HOLD);
    const bool bit[8] = {cmd->engine_on, cmd->saturated, cmd->feasible, st->imaging.coarse_site_ok,
                         st->imaging.fine_site_ok, hovering, !nav->have || nav->d.alt_geometric,
                         nav->dead_reckoned};
    const uint32_t mask[8] = {FSW_STATUS_ENGINE_ON, FSW_STATUS_THRUST_SAT, FSW_STATUS_PLAN_FEASIBLE,
                              FSW_STATUS_COARSE_SITE, FSW_STATUS_FINE_SITE, FSW_STATUS_HOVERING,
                              FSW_STATUS_ALT_GEOMETRIC, FSW_STATUS_DEAD_RECKONING};
    uint32_t s = 0u;
    for (uint32_t i = 0u; i < 8u; i++) {
        if (bit[i]) {
            s |= mask[i];
        }
    }
    return s;
}

/** The filter's estimate, covariance diagonal, innovations and rejections (housekeeping). */
static void nav_telemetry(const fsw_state_t *st, fsw_nav_telemetry_t *t)
{
    const eskf_state_t *kf = &st->nav.kf;
    (void)memset(t, 0, sizeof *t);
    t->running = st->nav.initialised;
    t->t_s = kf->nom.t_s;
    t->r_mci_m = kf->nom.r_mci_m;
    t->v_mci_mps = kf->nom.v_mci_mps;
    t->q_mci_b = kf->nom.q_mci_b;
    for (uint32_t i = 0u; i < 3u; i++) {
        t->p_pos_m2[i] = kf->p.a[ESKF_IR + i][ESKF_IR + i];
        t->p_vel_m2ps2[i] = kf->p.a[ESKF_IV + i][ESKF_IV + i];
        t->p_att_rad2[i] = kf->p.a[ESKF_ITH + i][ESKF_ITH + i];
    }
    t->filter_status = kf->status;
    t->range_beam = st->nav.beam;
    for (uint32_t c = 0u; c < ESKF_CHANNELS; c++) {
        t->ch_status[c] = kf->ch[c].status;
        t->innov[c] = kf->ch[c].innov[0];
        t->nis[c] = kf->ch[c].nis[0];
        t->n_fused[c] = kf->ch[c].n_fused;
        t->n_rejected[c] = kf->ch[c].n_gated + kf->ch[c].n_stale + kf->ch[c].n_order;
        t->n_exclusions[c] = kf->ch[c].n_exclusions;
    }
}

static void write_output(const fsw_state_t *st, const fsw_command_t *cmd, const step_nav_t *nav, uint32_t faults,
                         fsw_output_t *out)
{
    out->engine_on = cmd->engine_on;
    out->thrust_N = cmd->engine_on ? cmd->thrust_N : 0.0;
    out->dir_mci = cmd->dir_mci;
    out->phase = st->phase;
    out->image_request_id = st->imaging.request_id;
    out->image_kind = st->imaging.kind;
    out->image_center_mci_m = st->imaging.anchor_mci_m;
    out->status = status_bits(st, cmd, nav);
    out->faults = faults;
    out->faults_latched = st->faults_latched;
    out->alt_m = nav->have ? nav->d.alt_m : 0.0;
    out->vz_mps = nav->have ? nav->d.vz_mps : 0.0;
    out->hspeed_mps = nav->have ? nav->d.hspeed_mps : 0.0;
    out->speed_mps = nav->have ? nav->d.speed_mps : 0.0;
    out->mass_est_kg = st->est.mass_kg;
    out->accel_scale = st->est.accel_scale;
    out->tgo_s = st->tgo_s;
    out->pitch_deg = st->pitch_deg;
    out->law = st->law;
    out->target_mci_m = st->frame_valid ? st->frame.origin_mci_m : vec3_make(0.0, 0.0, 0.0);
    out->nav_rejects = st->nav_rejects;
    out->site_rejects = st->site_rejects;
    out->steps = st->steps;
    nav_telemetry(st, &out->nav);
}

/** The command in force from now on (held when this step's input cannot be trusted). */
static void commit_command(fsw_state_t *st, const fsw_command_t *cmd)
{
    st->cmd_engine_on = cmd->engine_on;
    st->cmd_thrust_N = cmd->engine_on ? cmd->thrust_N : 0.0;
    st->cmd_dir_mci = cmd->dir_mci;
}

/** The step proper, once the call itself is known to be sound. */
static void step_checked(const fsw_config_t *cfg, fsw_state_t *st, const fsw_input_t *in, fsw_output_t *out)
{
    const bool time_ok = (isfinite(in->t_s) != 0) && (!st->have_time || (in->t_s > st->t_last_s));
    uint32_t faults = 0u;
    if (!time_ok) {
        faults |= FSW_FAULT_TIME;
    }
    st->steps += 1u;
    if (time_ok && !st->have_time) {
        st->have_time = true;
        st->nav_last_good_s = in->t_s;
        st->phase_start_s = in->t_s;
    }
    if (time_ok) {
        /* the mass burnt by the command in force since the last step, over the elapsed time */
        const est_command_t c = {st->cmd_engine_on, st->cmd_thrust_N, st->cmd_dir_mci};
        est_burn(&st->est, &c, cfg->exhaust_vel_mps, in->t_s - st->t_last_s);
        st->t_last_s = in->t_s;
    }
    step_nav_t nav;
    faults |= step_navigation(cfg, st, in, time_ok, &nav);
    if (nav.have) {
        faults |= handle_sites(cfg, st, &in->site, in->t_s);
    }
    run_table(cfg, st, in, &nav, time_ok);

    const fsw_command_t held = {st->cmd_engine_on, st->cmd_thrust_N, st->cmd_dir_mci, false, false};
    fsw_command_t cmd = held;
    const bool law_ok = fsw_run_law(cfg, st, nav.have ? &nav.d : NULL, &cmd);
    const bool finite = (isfinite(cmd.thrust_N) != 0) && vec3_is_finite(cmd.dir_mci);
    if (!(law_ok && finite)) {
        cmd = held;
        faults |= FSW_FAULT_GUIDANCE;
    }
    if (nav.have) {
        st->alt_ahead_m = nav.d.alt_m + (nav.d.vz_mps * cfg->dt_s);
    }
    commit_command(st, &cmd);
    st->faults_latched |= faults;
    write_output(st, &cmd, &nav, faults, out);
}

fsw_status_t fsw_step(const fsw_config_t *cfg, fsw_state_t *st, const fsw_input_t *in, fsw_output_t *out)
{
    fsw_status_t s = FSW_OK;
    if ((cfg == NULL) || (st == NULL) || (in == NULL) || (out == NULL)) {
        s = FSW_ERR_NULL;
    } else if (!st->initialised) {
        s = FSW_ERR_NOT_INIT;
    } else if (st->in_step) {
        st->faults_latched |= FSW_FAULT_OVERRUN;
        s = FSW_ERR_OVERRUN;
    } else {
        st->in_step = true;
        step_checked(cfg, st, in, out);
        st->in_step = false;
    }
    return s;
}
