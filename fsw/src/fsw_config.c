/**
 * @file fsw_config.c
 * @brief The default configuration (from the parameter table, fsw/param_table.h, where each
 *        number has its source) and the configuration validator: every parameter in its range,
 *        and the relations between parameters.
 */
#include <math.h>
#include <stddef.h>

#include "fsw/fsw.h"
#include "fsw/param_table.h"
#include "fsw/params.h"

void fsw_config_default(fsw_config_t *cfg)
{
#define FSW_PARAM_DEFAULT_(id, name, field, def, unit, min, max, source) cfg->field = (def);
    FSW_PARAMS(FSW_PARAM_DEFAULT_)
    cfg->braking.table = &btable_default; /* generated: fsw/tables/braking_table.c */
    nav_filter_config_default(&cfg->nav_filter);
}

/** Every parameter inside its range of the parameter table (NaN fails). */
static bool params_in_range(const fsw_config_t *cfg)
{
    bool ok = true;
    const uint16_t n = fsw_param_count();
    for (uint16_t id = 0u; id < n; id++) {
        const fsw_param_info_t *p = fsw_param_info(id);
        double v = 0.0;
        const bool have = (p != NULL) && (fsw_param_get(cfg, id, &v) == FSW_PARAM_OK);
        ok = ok && have && (v >= p->min) && (v <= p->max);
    }
    return ok;
}

static bool pos(double x) { return (isfinite(x) != 0) && (x > 0.0); }

static bool law_ok(const fsw_descent_law_t *l)
{
    return pos(l->speed_limit_mps) && pos(l->tilt_max_deg) && (l->tilt_max_deg <= 90.0) && pos(l->tgo_min_s) && pos(l->tgo_max_s) && (l->tgo_max_s > l->tgo_min_s) &&
           pos(l->research_period_s) && (isfinite(l->tgo_freeze_s) != 0) && (l->tgo_freeze_s >= 0.0) &&
           pos(l->tgo_floor_s) && pos(l->arrive_pos_m) && pos(l->arrive_hpos_m) && pos(l->arrive_vel_mps) &&
           (isfinite(l->thrust_lo_margin) != 0) && (l->thrust_lo_margin >= 0.0) && (l->thrust_lo_margin < 1.0) &&
           (isfinite(l->thrust_hi_margin) != 0) && (l->thrust_hi_margin >= 0.0) && (l->thrust_hi_margin < 1.0);
}

static bool vehicle_ok(const fsw_config_t *cfg)
{
    return pos(cfg->dt_s) && pos(cfg->moon_gm_m3ps2) && pos(cfg->moon_radius_m) && pos(cfg->mass0_kg) &&
           pos(cfg->exhaust_vel_mps) && pos(cfg->thrust_min_N) && (cfg->thrust_max_N >= cfg->thrust_min_N) &&
           pos(cfg->slew_rate_dps) && pos(cfg->slew_margin) &&
           (cfg->nav_radius_max_m > cfg->nav_radius_min_m) && pos(cfg->nav_recover_s);
}

static bool braking_ok(const fsw_config_t *cfg)
{
    const braking_config_t *b = &cfg->braking;
    return (b->table != NULL) && (b->thrust_N <= cfg->thrust_max_N) && (b->thrust_N >= cfg->thrust_min_N) &&
           pos(b->loop_omega_radps) && pos(b->loop_zeta) && pos(b->dpitch_max_deg) && pos(b->min_hspeed_mps) &&
           pos(b->gate_speed_mps) && (b->terminal_speed_mps > b->gate_speed_mps) && pos(b->terminal_tgo_min_s);
}

/** The gates in their order down the descent, and the safety nets inside them. */
static bool gates_ok(const fsw_config_t *cfg)
{
    return (cfg->fast_end_alt_m < cfg->braking_end_alt_m) && (cfg->hover_alt_m < cfg->fast_end_alt_m) &&
           (cfg->fine_end_alt_m < cfg->hover_alt_m) && (cfg->cutoff_alt_m < cfg->fine_end_alt_m) &&
           pos(cfg->gate_margin_m) && (cfg->gate_margin_m < cfg->cutoff_alt_m) &&
           ((cfg->hover_alt_m - cfg->coarse_floor_margin_m) > cfg->fine_end_alt_m) &&
           ((cfg->fast_end_alt_m + cfg->fast_adjustment.end_margin_m) < cfg->braking_end_alt_m) &&
           pos(cfg->braking_floor_margin_m) &&
           ((cfg->fast_end_alt_m + cfg->fast_adjustment.end_margin_m) < (cfg->braking_end_alt_m - cfg->braking_floor_margin_m));
}

static bool sites_ok(const fsw_config_t *cfg)
{
    const imaging_config_t *im = &cfg->imaging;
    return pos(im->coarse_max_offset_m) && pos(im->coarse_site_timeout_s) && pos(im->fine_max_offset_m) &&
           pos(im->fine_site_timeout_s) && (im->coarse_site_timeout_s < cfg->coarse_timeout_s);
}

static bool laws_ok(const fsw_config_t *cfg)
{
    const fastadj_config_t *fa = &cfg->fast_adjustment;
    return law_ok(&cfg->fast_law) && law_ok(&cfg->coarse_law) && law_ok(&cfg->fine_law) && law_ok(&cfg->slow_law) &&
           pos(fa->tilt_max_deg) && ((90.0 - fa->tilt_max_deg) < fa->pitch_max_deg) && pos(fa->hspeed_done_mps) &&
           pos(fa->end_speed_max_mps) && pos(cfg->hold_horizon_s) && pos(cfg->estimators.accel_tau_s);
}

fsw_status_t fsw_config_validate(const fsw_config_t *cfg)
{
    fsw_status_t s = FSW_OK;
    if (cfg == NULL) {
        s = FSW_ERR_NULL;
    } else if (!(params_in_range(cfg) && vehicle_ok(cfg) && braking_ok(cfg) && gates_ok(cfg) && sites_ok(cfg) &&
                 laws_ok(cfg) && nav_filter_config_validate(&cfg->nav_filter))) {
        s = FSW_ERR_CONFIG;
    } else if (btable_validate(cfg->braking.table) != BTABLE_OK) {
        s = FSW_ERR_TABLE;
    } else {
        s = FSW_OK;
    }
    return s;
}
