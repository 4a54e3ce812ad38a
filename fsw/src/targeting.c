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

void tgt_reset(tgt_state_t *st)
{
    st->valid = false;
    st->frozen = false;
    st->down_frozen = false;
    st->t_solve_s = 0.0;
    st->hump_m = 0.0;
    st->lat_acc_mci_mps2 = vec3_make(0.0, 0.0, 0.0);
    st->tgo_s = 0.0;
    st->miss_down_m = 0.0;
    st->miss_cross_m = 0.0;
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

bool tgt_predict_gate(const tgt_model_t *m, const braking_config_t *bc, const braking_state_t *bs,
                      const tgt_start_t *s0, double hump_m, tgt_gate_t *out)
{
    braking_state_t st = *bs;
    vec3_t r = s0->r_mci_m;
    vec3_t v = s0->v_mci_mps;
    double mass = s0->mass_kg;
    double t = s0->t_s;
    const double r0 = vec3_norm(r);
    bool ok = true;
    bool reached = false;
    for (uint32_t i = 0u; ok && !reached && (i < TGT_PRED_STEPS_MAX); i++) {
        const double alt = s0->alt_m + (vec3_norm(r) - r0);
        const vec3_t v_g = ground_velocity(m, r, v);
        braking_input_t bi;
        braking_output_t bo;
        reached = (alt <= m->gate_alt_m) || (vec3_norm(v_g) <= m->gate_speed_mps);
        ok = pred_input(m, r, v_g, alt, mass, hump_m, &bi) && braking_step(bc, &st, &bi, &bo);
        if (ok && !reached) {
            /* thrust held over the step, gravity at the midpoint */
            const vec3_t a_thr = vec3_scale(bo.dir_mci, bo.thrust_N / mass);
            const double dt = TGT_PRED_DT_S;
            const vec3_t a0 = vec3_add(a_thr, gravity_at(m, r));
            const vec3_t r_mid = vec3_add(r, vec3_add(vec3_scale(v, 0.5 * dt), vec3_scale(a0, 0.125 * dt * dt)));
            const vec3_t a_mid = vec3_add(a_thr, gravity_at(m, r_mid));
            r = vec3_add(r, vec3_add(vec3_scale(v, dt), vec3_scale(a_mid, 0.5 * dt * dt)));
            v = vec3_add(v, vec3_scale(a_mid, dt));
            mass -= (bo.thrust_N / m->exhaust_vel_mps) * dt;
            t += dt;
            ok = vec3_is_finite(r) && vec3_is_finite(v) && (mass > 0.0);
        }
    }
    if (ok) {
        out->reached = reached;
        out->t_s = t;
        out->r_mci_m = r;
        out->v_mci_mps = v;
        out->v_ground_mci_mps = ground_velocity(m, r, v);
        out->alt_m = s0->alt_m + (vec3_norm(r) - r0);
        out->mass_kg = mass;
    }
    return ok;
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

/** Predicted misses with the hump A (false: the prediction failed or did not reach the gate). */
static bool miss_at(const tgt_model_t *m, const tgt_site_t *site, const braking_config_t *bc,
                    const braking_state_t *bs, const fastadj_limits_t *fl, const tgt_start_t *s0, double hump_m,
                    double *down_m, double *cross_m, double *tgo_s)
{
    tgt_gate_t g;
    bool ok = tgt_predict_gate(m, bc, bs, s0, hump_m, &g) && g.reached;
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

bool tgt_update(const tgt_model_t *m, const tgt_site_t *site, const braking_config_t *bc, const braking_state_t *bs,
                const fastadj_limits_t *fl, const tgt_start_t *s0, tgt_state_t *st)
{
    bool ok = true;
    const bool due = !st->valid || ((s0->t_s - st->t_solve_s) >= (TGT_PERIOD_S - 1e-9));
    if (due && !st->frozen) {
        double d0;
        double c0;
        double tgo;
        double d1;
        double c1;
        double tgo1;
        const double a0 = st->hump_m;
        const double probe = (a0 >= 0.0) ? -TGT_HUMP_PROBE_M : TGT_HUMP_PROBE_M;
        ok = miss_at(m, site, bc, bs, fl, s0, a0, &d0, &c0, &tgo) &&
             miss_at(m, site, bc, bs, fl, s0, a0 + probe, &d1, &c1, &tgo1);
        if (ok) {
            const double slope = (d1 - d0) / probe; /* [m/m] */
            double a_new = a0;
            if (fabs(slope) > 1e-3) {
                a_new = a0 - fmin(fmax(d0 / slope, -TGT_HUMP_STEP_MAX_M), TGT_HUMP_STEP_MAX_M);
            }
            st->valid = true;
            st->t_solve_s = s0->t_s;
            st->tgo_s = tgo;
            st->miss_down_m = d0;
            st->miss_cross_m = c0;
            st->frozen = tgo < TGT_FREEZE_S;
            st->down_frozen = st->down_frozen || (tgo < TGT_DOWN_FREEZE_S);
            st->hump_m = st->down_frozen ? a0 : fmin(fmax(a_new, -TGT_HUMP_MAX_M), TGT_HUMP_MAX_M);
            st->lat_acc_mci_mps2 = st->frozen ? vec3_make(0.0, 0.0, 0.0) : lateral_acc(m, bc, s0, c0, tgo);
        }
    }
    return ok;
}
