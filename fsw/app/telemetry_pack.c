/**
 * @file telemetry_pack.c
 * @brief FSW_HK and FSW_IMAGE_REQUEST from fsw_output_t (see telemetry_pack.h).
 */
#include "telemetry_pack.h"

#include <string.h>

static void pack_nav(const fsw_nav_telemetry_t *n, lander_housekeeping_t *h)
{
    h->nav_running = n->running;
    h->nav_t_s = n->t_s;
    const double r[3] = {n->r_mci_m.x, n->r_mci_m.y, n->r_mci_m.z};
    const double v[3] = {n->v_mci_mps.x, n->v_mci_mps.y, n->v_mci_mps.z};
    for (int i = 0; i < 3; ++i) {
        h->nav_r_mci_m[i] = r[i];
        h->nav_v_mci_mps[i] = v[i];
        h->nav_p_pos_m2[i] = n->p_pos_m2[i];
        h->nav_p_vel_m2ps2[i] = n->p_vel_m2ps2[i];
        h->nav_p_att_rad2[i] = n->p_att_rad2[i];
    }
    h->nav_q_mci_b[0] = n->q_mci_b.w;
    h->nav_q_mci_b[1] = n->q_mci_b.x;
    h->nav_q_mci_b[2] = n->q_mci_b.y;
    h->nav_q_mci_b[3] = n->q_mci_b.z;
    h->nav_filter_status = (int32_t)n->filter_status;
    h->nav_range_beam = (int8_t)n->range_beam;
    for (int c = 0; c < (int)ESKF_CHANNELS; ++c) {
        h->nav_ch_status[c] = (int32_t)n->ch_status[c];
        h->nav_innov[c] = n->innov[c];
        h->nav_nis[c] = n->nis[c];
        h->nav_fused[c] = (int32_t)n->n_fused[c];
        h->nav_rejected[c] = (int32_t)n->n_rejected[c];
        h->nav_exclusions[c] = (int32_t)n->n_exclusions[c];
    }
}

static void pack_guidance(const fsw_output_t *o, lander_housekeeping_t *h)
{
    h->phase = (int8_t)o->phase;
    h->engine_on = o->engine_on;
    h->thrust_N = o->thrust_N;
    h->dir_mci[0] = o->dir_mci.x;
    h->dir_mci[1] = o->dir_mci.y;
    h->dir_mci[2] = o->dir_mci.z;
    h->pitch_deg = o->pitch_deg;
    h->alt_m = o->alt_m;
    h->vz_mps = o->vz_mps;
    h->hspeed_mps = o->hspeed_mps;
    h->speed_mps = o->speed_mps;
    h->mass_est_kg = o->mass_est_kg;
    h->tgo_s = o->tgo_s;
    h->target_mci_m[0] = o->target_mci_m.x;
    h->target_mci_m[1] = o->target_mci_m.y;
    h->target_mci_m[2] = o->target_mci_m.z;
    h->status = (int32_t)o->status;
    h->faults = (int32_t)o->faults;
    h->faults_latched = (int32_t)o->faults_latched;
    h->image_request_id = (int32_t)o->image_request_id;
    h->image_kind = (int8_t)o->image_kind;
    h->nav_rejects = (int32_t)o->nav_rejects;
    h->site_rejects = (int32_t)o->site_rejects;
    h->steps = (int32_t)o->steps;
    h->law = (int8_t)o->law;
}

void telemetry_pack_hk(int64_t utime, int64_t seq, int64_t step, double phase_time_s, const fsw_output_t *o,
                       const boundary_t *bnd, const telemetry_counts_t *c, lander_housekeeping_t *h)
{
    (void)memset(h, 0, sizeof *h);
    h->utime = utime;
    h->seq = seq;
    h->step = step;
    h->phase_time_s = phase_time_s;
    pack_guidance(o, h);
    h->app_faults = (int32_t)c->app_faults;
    h->app_faults_latched = (int32_t)c->app_faults_latched;
    h->safe_commands = (int32_t)c->safe_commands;
    h->msg_gaps = (int32_t)(bnd->gaps + c->link_gaps);
    h->msg_duplicates = (int32_t)(bnd->repeats + c->link_repeats);
    h->msg_out_of_order = (int32_t)(bnd->out_of_order + c->link_out_of_order);
    h->msg_malformed = (int32_t)(bnd->malformed + c->link_corrupt);
    h->msg_late_sites = (int32_t)bnd->late_sites;
    h->msg_sensor_nan = (int32_t)bnd->sensor_nan;
    h->msg_sensor_range = (int32_t)bnd->sensor_range;
    h->msg_sensor_stale = (int32_t)bnd->sensor_stale;
    h->msg_uplink_rejects = (int32_t)bnd->uplink_rejects;
    pack_nav(&o->nav, h);
}

void telemetry_pack_image_request(int64_t utime, int64_t seq, const fsw_output_t *o, lander_image_request_t *r)
{
    (void)memset(r, 0, sizeof *r);
    r->utime = utime;
    r->seq = seq;
    r->request_id = (int32_t)o->image_request_id;
    r->kind = (int8_t)o->image_kind;
    r->center_mci_m[0] = o->image_center_mci_m.x;
    r->center_mci_m[1] = o->image_center_mci_m.y;
    r->center_mci_m[2] = o->image_center_mci_m.z;
}
