/**
 * @file targeting.c
 * @brief Main braking's targeting (see targeting.h).
 */
#include "fsw/targeting.h"

#include <math.h>

vec3_t tgt_site_mci(const tgt_site_t *s, double t_s)
{
    const double lat = s->lat_deg / FSW_DEG_PER_RAD;
    const double lon = (s->lon_deg / FSW_DEG_PER_RAD) + (s->rotation_radps * t_s);
    return vec3_scale(vec3_make(cos(lat) * cos(lon), cos(lat) * sin(lon), sin(lat)), s->radius_m);
}

void tgt_begin_braking(tgt_state_t *st)
{
    st->valid = false;
    st->frozen = false;
    st->down_frozen = false;
    st->t_solve_s = 0.0;
    st->hump_m = 0.0;
    st->lat_acc_mci_mps2 = vec3_make(0.0, 0.0, 0.0);
    st->job.stage = 0u;
}

void tgt_reset(tgt_state_t *st)
{
    st->job = (tgt_job_t){0};
    tgt_begin_braking(st);
    st->tgo_s = 0.0;
    st->miss_down_m = 0.0;
    st->miss_cross_m = 0.0;
    st->latency_s = 0.0;
    st->ign_valid = false;
    st->ign_solves = 0u;
    st->ign_t_s = 0.0;
    st->ign_step_s = 0.0;
    st->ign_miss_down_m = 0.0;
}

/** The law's input at a predicted state (altitude: the start's, moved by the change of radius). */
static bool pred_input(const tgt_model_t *m, vec3_t r, vec3_t v, double alt_m, double mass_kg, double hump_m,
                       braking_input_t *bi)
{
    const double rn = vec3_norm(r);
    vec3_t up;
    const bool ok = vec3_unit(r, 1.0, &up);
    if (ok) {
        bi->alt_m = alt_m;
        bi->vz_mps = vec3_dot(v, up);
        bi->speed_mps = vec3_norm(v);
        bi->up_mci = up;
        bi->vh_mci_mps = vec3_reject(v, up);
        bi->radius_m = rn;
        bi->mass_kg = mass_kg;
        bi->gravity_mps2 = m->gm_m3ps2 / (rn * rn);
        bi->hump_m = hump_m;
        bi->lat_acc_mci_mps2 = vec3_make(0.0, 0.0, 0.0);
    }
    return ok;
}

/** Velocity relative to the ground, v - w x r (w = rotation about MCI +z), MCI axes: what the laws
 *  see (nav_derived_t.v_mci_mps) and what the phase's speed gate compares. */
static vec3_t ground_velocity(const tgt_model_t *m, vec3_t r, vec3_t v)
{
    const double w = m->rotation_radps;
    return vec3_sub(v, vec3_make(-w * r.y, w * r.x, 0.0));
}

static vec3_t gravity_at(const tgt_model_t *m, vec3_t r)
{
    const double rn = vec3_norm(r);
    return vec3_scale(r, -m->gm_m3ps2 / (rn * rn * rn));
}

void tgt_pred_begin(tgt_pred_t *p, const braking_state_t *bs, const tgt_start_t *s0, double hump_m, double coast_s)
{
    p->coast_s = fmax(coast_s, 0.0);
    p->bs = *bs;
    p->r_mci_m = s0->r_mci_m;
    p->v_mci_mps = s0->v_mci_mps;
    p->mass_kg = s0->mass_kg;
    p->t_s = s0->t_s;
    p->r0_m = vec3_norm(s0->r_mci_m);
    p->alt0_m = s0->alt_m;
    p->hump_m = hump_m;
    p->steps = 0u;
    p->ok = true;
    p->reached = false;
    p->done = false;
}

/** The law's altitude at a predicted state: the start's, moved by the change of radius (the terrain
 *  under the start held). */
static double pred_alt(const tgt_pred_t *p, vec3_t r)
{
    return p->alt0_m + (vec3_norm(r) - p->r0_m);
}

/** One coast step (engine off, gravity at the midpoint), the last one shortened to end the coast. */
static void pred_coast(tgt_pred_t *p, const tgt_model_t *m)
{
    const double dt = fmin(TGT_PRED_DT_S, p->coast_s);
    const vec3_t r = p->r_mci_m;
    const vec3_t v = p->v_mci_mps;
    const vec3_t r_mid = vec3_add(r, vec3_add(vec3_scale(v, 0.5 * dt), vec3_scale(gravity_at(m, r), 0.125 * dt * dt)));
    const vec3_t a_mid = gravity_at(m, r_mid);
    p->r_mci_m = vec3_add(r, vec3_add(vec3_scale(v, dt), vec3_scale(a_mid, 0.5 * dt * dt)));
    p->v_mci_mps = vec3_add(v, vec3_scale(a_mid, dt));
    p->t_s += dt;
    p->coast_s = ((p->coast_s - dt) > 1e-9) ? (p->coast_s - dt) : 0.0;
    p->ok = vec3_is_finite(p->r_mci_m) && vec3_is_finite(p->v_mci_mps);
}

/** One powered step: the gate test, the law, and (gate not reached) one step of the point mass. */
static void pred_burn(tgt_pred_t *p, const tgt_model_t *m, const braking_config_t *bc)
{
    const vec3_t r = p->r_mci_m;
    const vec3_t v = p->v_mci_mps;
    const double mass = p->mass_kg;
    const double alt = pred_alt(p, r);
    const vec3_t v_g = ground_velocity(m, r, v);
    braking_input_t bi;
    braking_output_t bo;
    p->reached = (alt <= m->gate_alt_m) || (vec3_norm(v_g) <= m->gate_speed_mps);
    p->ok = pred_input(m, r, v_g, alt, mass, p->hump_m, &bi) && braking_step(bc, &p->bs, &bi, &bo);
    if (p->ok && !p->reached) {
        /* thrust held over the step, gravity at the midpoint */
        const vec3_t a_thr = vec3_scale(bo.dir_mci, bo.thrust_N / mass);
        const double dt = TGT_PRED_DT_S;
        const vec3_t a0 = vec3_add(a_thr, gravity_at(m, r));
        const vec3_t r_mid = vec3_add(r, vec3_add(vec3_scale(v, 0.5 * dt), vec3_scale(a0, 0.125 * dt * dt)));
        const vec3_t a_mid = vec3_add(a_thr, gravity_at(m, r_mid));
        p->r_mci_m = vec3_add(r, vec3_add(vec3_scale(v, dt), vec3_scale(a_mid, 0.5 * dt * dt)));
        p->v_mci_mps = vec3_add(v, vec3_scale(a_mid, dt));
        p->mass_kg = mass - ((bo.thrust_N / m->exhaust_vel_mps) * dt);
        p->t_s += dt;
        p->ok = vec3_is_finite(p->r_mci_m) && vec3_is_finite(p->v_mci_mps) && (p->mass_kg > 0.0);
    }
}

/** One predictor iteration: a coast step, or a powered one. */
static void pred_iterate(tgt_pred_t *p, const tgt_model_t *m, const braking_config_t *bc)
{
    if (p->coast_s > 0.0) {
        pred_coast(p, m);
    } else {
        pred_burn(p, m, bc);
    }
    p->steps++;
    p->done = !p->ok || p->reached || (p->steps >= TGT_PRED_STEPS_MAX);
}

bool tgt_pred_advance(tgt_pred_t *p, const tgt_model_t *m, const braking_config_t *bc, uint32_t max_steps)
{
    const uint32_t n = (max_steps < TGT_PRED_STEPS_MAX) ? max_steps : TGT_PRED_STEPS_MAX;
    for (uint32_t i = 0u; (i < n) && !p->done; i++) {
        pred_iterate(p, m, bc);
    }
    return p->done;
}

bool tgt_pred_result(const tgt_pred_t *p, const tgt_model_t *m, tgt_gate_t *out)
{
    const bool ok = p->done && p->ok;
    if (ok) {
        out->reached = p->reached;
        out->t_s = p->t_s;
        out->r_mci_m = p->r_mci_m;
        out->v_mci_mps = p->v_mci_mps;
        out->v_ground_mci_mps = ground_velocity(m, p->r_mci_m, p->v_mci_mps);
        out->alt_m = pred_alt(p, p->r_mci_m);
        out->mass_kg = p->mass_kg;
    }
    return ok;
}

bool tgt_predict_gate(const tgt_model_t *m, const braking_config_t *bc, const braking_state_t *bs,
                      const tgt_start_t *s0, double hump_m, tgt_gate_t *out)
{
    tgt_pred_t p;
    tgt_pred_begin(&p, bs, s0, hump_m, 0.0);
    (void)tgt_pred_advance(&p, m, bc, TGT_PRED_STEPS_MAX); /* done: at most TGT_PRED_STEPS_MAX iterations */
    return tgt_pred_result(&p, m, out);
}

void tgt_miss(const tgt_site_t *site, const tgt_gate_t *g, vec3_t normal_ref, double travel_m, double *down_m,
              double *cross_m)
{
    vec3_t up = vec3_make(0.0, 0.0, 1.0);
    vec3_t along = vec3_make(1.0, 0.0, 0.0);
    vec3_t normal = vec3_make(0.0, 1.0, 0.0);
    bool ok = vec3_unit(g->r_mci_m, 1.0, &up);
    ok = ok && vec3_unit(vec3_reject(normal_ref, up), 1e-6, &normal);
    ok = ok && vec3_unit(vec3_cross(normal, up), 1e-6, &along);
    const vec3_t below = vec3_scale(up, site->radius_m);
    /* the travel is over the ground: compared in the Moon-fixed frame, both at the gate time */
    const vec3_t d = vec3_reject(vec3_sub(tgt_site_mci(site, g->t_s), below), up);
    *down_m = ok ? (vec3_dot(d, along) - travel_m) : 0.0;
    *cross_m = ok ? vec3_dot(d, normal) : 0.0;
}

/** The fast adjustment's travel over the ground from a predicted gate (its law flies the
 *  ground-relative velocity). */
static double gate_travel(const tgt_model_t *m, const fastadj_limits_t *fl, const tgt_gate_t *g)
{
    vec3_t up = vec3_make(0.0, 0.0, 1.0);
    const double rn = vec3_norm(g->r_mci_m);
    if (!vec3_unit(g->r_mci_m, 1.0, &up)) {
        up = vec3_make(0.0, 0.0, 1.0);
    }
    const double vz = vec3_dot(g->v_ground_mci_mps, up);
    const double vh = vec3_norm(vec3_reject(g->v_ground_mci_mps, up));
    double travel_m;
    double dur_s;
    fastadj_travel(fl, m->gm_m3ps2 / (rn * rn), g->alt_m, vh, vz, g->mass_kg, &travel_m, &dur_s);
    return travel_m;
}

/** Predicted misses of a completed prediction from s0 (false: it failed or did not reach the gate). */
static bool miss_of(const tgt_model_t *m, const tgt_site_t *site, const fastadj_limits_t *fl, const tgt_pred_t *p,
                    const tgt_start_t *s0, double *down_m, double *cross_m, double *tgo_s)
{
    tgt_gate_t g;
    bool ok = tgt_pred_result(p, m, &g) && g.reached;
    if (ok) {
        const double travel_m = gate_travel(m, fl, &g);
        const vec3_t v_g = ground_velocity(m, s0->r_mci_m, s0->v_mci_mps);
        tgt_miss(site, &g, vec3_cross(s0->r_mci_m, v_g), travel_m, down_m, cross_m);
        *tgo_s = g.t_s - s0->t_s;
        ok = (isfinite(*down_m) != 0) && (isfinite(*cross_m) != 0);
    }
    return ok;
}

/** The lateral acceleration of the crossrange corrector (along the current ground track's normal,
 *  the axis the crossrange miss is measured on). */
static vec3_t lateral_acc(const tgt_model_t *m, const braking_config_t *bc, const tgt_start_t *s0, double cross_m,
                          double tgo_s)
{
    vec3_t normal;
    vec3_t a = vec3_make(0.0, 0.0, 0.0);
    if (vec3_unit(vec3_cross(s0->r_mci_m, ground_velocity(m, s0->r_mci_m, s0->v_mci_mps)), 1e-3, &normal)) {
        const double a_max = TGT_LAT_ACC_FRAC * (bc->thrust_N / s0->mass_kg);
        const double a_cmd = (TGT_CROSS_GAIN * cross_m) / (tgo_s * tgo_s);
        a = vec3_scale(normal, fmin(fmax(a_cmd, -a_max), a_max));
    }
    return a;
}

/** The secant step on the two predictions of a job, applied to the solution. */
static void apply_solve(const tgt_model_t *m, const braking_config_t *bc, const tgt_job_t *j, double d1_m,
                        double t_now_s, tgt_state_t *st)
{
    const double slope = (d1_m - j->d0_m) / j->probe_m; /* [m/m] */
    double a_new = j->a0_m;
    if (fabs(slope) > 1e-3) {
        a_new = j->a0_m - fmin(fmax(j->d0_m / slope, -TGT_HUMP_STEP_MAX_M), TGT_HUMP_STEP_MAX_M);
    }
    st->valid = true;
    st->t_solve_s = j->s0.t_s;
    st->tgo_s = j->tgo0_s;
    st->miss_down_m = j->d0_m;
    st->miss_cross_m = j->c0_m;
    st->latency_s = t_now_s - j->s0.t_s;
    st->frozen = j->tgo0_s < TGT_FREEZE_S;
    st->down_frozen = st->down_frozen || (j->tgo0_s < TGT_DOWN_FREEZE_S);
    st->hump_m = st->down_frozen ? j->a0_m : fmin(fmax(a_new, -TGT_HUMP_MAX_M), TGT_HUMP_MAX_M);
    st->lat_acc_mci_mps2 = st->frozen ? vec3_make(0.0, 0.0, 0.0) : lateral_acc(m, bc, &j->s0, j->c0_m, j->tgo0_s);
}

/** Captures a re-solve's start: the state, the law's state and A; its first prediction begins. */
static void job_begin(const braking_state_t *bs, const tgt_start_t *s0, double a0_m, tgt_job_t *j)
{
    j->stage = 1u;
    j->calls = 0u;
    j->s0 = *s0;
    j->bs0 = *bs;
    j->a0_m = a0_m;
    j->probe_m = (a0_m >= 0.0) ? -TGT_HUMP_PROBE_M : TGT_HUMP_PROBE_M;
    j->d0_m = 0.0;
    j->c0_m = 0.0;
    j->tgo0_s = 0.0;
    j->t_ig_s = 0.0;
    tgt_pred_begin(&j->pred, bs, s0, a0_m, 0.0);
}

bool tgt_step(const tgt_model_t *m, const tgt_site_t *site, const braking_config_t *bc, const braking_state_t *bs,
              const fastadj_limits_t *fl, const tgt_start_t *s0, uint32_t steps_per_call, tgt_state_t *st)
{
    bool ok = true;
    tgt_job_t *j = &st->job;
    const bool due = !st->valid || ((s0->t_s - st->t_solve_s) >= (TGT_PERIOD_S - 1e-9));
    if ((j->stage == 0u) && due && !st->frozen) {
        job_begin(bs, s0, st->hump_m, j);
    }
    uint32_t budget = steps_per_call;
    j->calls = (j->stage != 0u) ? (j->calls + 1u) : j->calls;
    /* at most two passes: the end of the first prediction, then the second one */
    for (uint32_t k = 0u; (k < 2u) && ok && (j->stage != 0u) && (budget > 0u); k++) {
        const uint32_t before = j->pred.steps;
        const bool done = tgt_pred_advance(&j->pred, m, bc, budget);
        budget -= (j->pred.steps - before);
        if (done && (j->stage == 1u)) {
            ok = miss_of(m, site, fl, &j->pred, &j->s0, &j->d0_m, &j->c0_m, &j->tgo0_s);
            tgt_pred_begin(&j->pred, &j->bs0, &j->s0, j->a0_m + j->probe_m, 0.0);
            j->stage = 2u;
        } else if (done) {
            double d1;
            double c1;
            double tgo1;
            ok = miss_of(m, site, fl, &j->pred, &j->s0, &d1, &c1, &tgo1);
            if (ok) {
                apply_solve(m, bc, j, d1, s0->t_s, st);
            }
            j->stage = 0u;
        } else {
            /* budget used up: the job goes on at the next step */
        }
    }
    j->stage = ok ? j->stage : 0u;
    return ok;
}

bool tgt_update(const tgt_model_t *m, const tgt_site_t *site, const braking_config_t *bc, const braking_state_t *bs,
                const fastadj_limits_t *fl, const tgt_start_t *s0, tgt_state_t *st)
{
    return tgt_step(m, site, bc, bs, fl, s0, TGT_PRED_STEPS_PER_CALL, st);
}

/** The ground-track speed at a start: how fast a later ignition moves the descent down the track
 *  (the horizontal velocity over the ground, scaled to the site's radius). */
static double track_speed(const tgt_model_t *m, const tgt_site_t *site, const tgt_start_t *s0)
{
    vec3_t up = vec3_make(0.0, 0.0, 1.0);
    const double rn = vec3_norm(s0->r_mci_m);
    const bool ok = vec3_unit(s0->r_mci_m, 1.0, &up);
    const double vh = vec3_norm(vec3_reject(ground_velocity(m, s0->r_mci_m, s0->v_mci_mps), up));
    return ok ? (vh * (site->radius_m / rn)) : 0.0;
}

/** The end of an ignition prediction: the Newton step on the ignition time. */
static bool ignition_solved(const tgt_model_t *m, const tgt_site_t *site, const fastadj_limits_t *fl,
                            const tgt_job_t *j, double t_now_s, double t_latest_s, tgt_state_t *st)
{
    double d;
    double c;
    double tgo;
    const double v_track = track_speed(m, site, &j->s0);
    bool ok = miss_of(m, site, fl, &j->pred, &j->s0, &d, &c, &tgo) && (v_track > 1.0);
    if (ok) {
        const double step_s = fmin(fmax(d / v_track, -TGT_IGN_STEP_MAX_S), TGT_IGN_STEP_MAX_S);
        st->ign_t_s = fmin(fmax(j->t_ig_s + step_s, t_now_s), t_latest_s);
        st->ign_step_s = step_s;
        st->ign_miss_down_m = d;
        st->ign_valid = true;
        st->ign_solves = (st->ign_solves < 1000000u) ? (st->ign_solves + 1u) : st->ign_solves;
    }
    return ok;
}

bool tgt_ignition_step(const tgt_model_t *m, const tgt_site_t *site, const braking_config_t *bc,
                       const fastadj_limits_t *fl, const tgt_start_t *s0, double t_first_s, double t_latest_s,
                       uint32_t steps_per_call, tgt_state_t *st)
{
    bool ok = true;
    tgt_job_t *j = &st->job;
    if (j->stage != 3u) {
        braking_state_t entry;
        braking_reset(&entry);
        job_begin(&entry, s0, 0.0, j);
        j->stage = 3u;
        j->t_ig_s = st->ign_valid ? st->ign_t_s : t_first_s;
        tgt_pred_begin(&j->pred, &entry, s0, 0.0, j->t_ig_s - s0->t_s);
    }
    j->calls++;
    if (tgt_pred_advance(&j->pred, m, bc, steps_per_call)) {
        ok = ignition_solved(m, site, fl, j, s0->t_s, t_latest_s, st);
        j->stage = 0u;
    }
    return ok;
}

bool tgt_ignite(const tgt_state_t *st, double t_s, double half_step_s, double t_latest_s)
{
    const bool planned = st->ign_valid && (st->ign_solves >= TGT_IGN_SOLVES_MIN) && (t_s >= (st->ign_t_s - half_step_s));
    return planned || (t_s >= (t_latest_s - half_step_s));
}
