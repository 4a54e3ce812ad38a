/**
 * @file fsw_app.c
 * @brief The flight software as a process: a thin LCM adapter around libfsw.a.
 *
 *   SIL_FSW_PARAMS  -> load parameters (fsw_param_set), fsw_init  -> FSW_PARAM_ACK
 *   HAZARD_SITE     -> held until its step (boundary.c)
 *   SIL_SENSORS k   -> fsw_step -> FSW_IMAGE_REQUEST (when a new one), FSW_HK, FSW_COMMAND k
 *
 * Lockstep: the plant waits for FSW_COMMAND of step k before it integrates, so results do not
 * depend on pacing or on how slow this process is. Faults at the boundary have a defined
 * behaviour (boundary.h); a failing fsw_step gives a safe substitute command (the previous
 * command, flagged `safe`). Exits cleanly on SIGINT/SIGTERM, and by itself after --idle-exit-s of
 * silence once it has flown (the plant is gone). LCM decoding of the fixed-size inputs allocates
 * nothing; encoding uses stack buffers.
 */
#define _POSIX_C_SOURCE 200809L

#include <inttypes.h>
#include <lcm/lcm.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "args.h"
#include "boundary.h"
#include "decode.h"
#include "fault_hooks.h"
#include "fsw/fsw.h"
#include "fsw/params.h"
#include "lander_command_t.h"
#include "lander_housekeeping_t.h"
#include "lander_image_request_t.h"
#include "lander_param_ack_t.h"
#include "lander_param_upload_t.h"

#define DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"

typedef struct {
    const char *url;
    const char *pub_url;    /* NULL: publish on url */
    double idle_exit_s;     /* [s] exit after this long without messages once flying */
    double site_wait_s;     /* [s] wall time to wait for an announced hazard site */
    fault_hooks_t faults;   /* test build only (fault_hooks.h); inert in the flight binary */
    int quiet;
} app_options_t;

typedef struct {
    lcm_t *lcm;     /* where we listen (--url) */
    lcm_t *lcm_tx;  /* where we publish: --pub-url, else the same as lcm */
    app_options_t opt;
    fsw_config_t cfg;
    fsw_state_t st;
    boundary_t bnd;
    int initialised;
    /* latest undecided inputs, filled by the LCM handlers, consumed by the main loop */
    int have_sensors;
    app_sensors_t sensors;
    /* outputs */
    fsw_output_t out;
    lander_command_t last_cmd;
    int have_cmd;
    int64_t cmd_seq, hk_seq, req_seq, ack_seq;
    uint32_t sent_cmd, sent_hk, sent_req, sent_ack; /* messages published (a log is checked against them) */
    uint32_t last_request_id;
    uint32_t app_faults_latched;
    uint32_t safe_commands;
    uint32_t step_faults;   /* app faults raised since the last published step */
    double last_msg_wall_s;
} app_t;

static volatile sig_atomic_t g_stop = 0; /* set by the signal handler (process-level, not flight code) */

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static double wall_s(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void publish_ack(app_t *a, int64_t upload_seq, int8_t status, int16_t bad_index, int16_t applied,
                        const char *message)
{
    lander_param_ack_t ack;
    memset(&ack, 0, sizeof ack);
    ack.utime = 0;
    ack.seq = ++a->ack_seq;
    ack.upload_seq = upload_seq;
    ack.status = status;
    ack.bad_index = bad_index;
    ack.applied = applied;
    char msg[160];
    (void)snprintf(msg, sizeof msg, "%s", message);
    ack.message = msg;
    uint8_t buf[512];
    const int n = lander_param_ack_t_encode(buf, 0, (int)sizeof buf, &ack);
    if (n < 0 || lcm_publish(a->lcm_tx, "FSW_PARAM_ACK", buf, (unsigned int)n) != 0) {
        fprintf(stderr, "fsw: cannot publish FSW_PARAM_ACK\n");
    } else {
        a->sent_ack++;
    }
}

static void on_params(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    app_t *a = (app_t *)user;
    a->last_msg_wall_s = wall_s();
    lander_param_upload_t up;
    if (lander_param_upload_t_decode(rbuf->data, 0, (int)rbuf->data_size, &up) < 0 || up.count < 0 || up.count > 96) {
        boundary_count_malformed(&a->bnd, &a->step_faults);
        fprintf(stderr, "fsw: malformed SIL_FSW_PARAMS ignored\n");
        return;
    }
    if (a->initialised && a->bnd.have_last) {
        publish_ack(a, up.seq, 1, -1, 0, "refused: the landing has started (parameters are loaded before step 0)");
        return;
    }
    fsw_config_t cfg;
    fsw_config_default(&cfg);
    for (int16_t i = 0; i < up.count; ++i) {
        const fsw_param_status_t s = fsw_param_set(&cfg, (uint16_t)up.id[i], up.value[i]);
        if (s != FSW_PARAM_OK || up.id[i] < 0) {
            char msg[160];
            const fsw_param_info_t *info = fsw_param_info((uint16_t)up.id[i]);
            (void)snprintf(msg, sizeof msg, "entry %d: parameter id %d (%s) = %.17g: %s", i, up.id[i],
                           info != NULL ? info->name : "?", up.value[i], fsw_param_status_name(s));
            fprintf(stderr, "fsw: parameter upload rejected: %s\n", msg);
            publish_ack(a, up.seq, 1, i, i, msg);
            return;
        }
    }
    fsw_state_t st;
    const fsw_status_t s = fsw_init(&cfg, &st);
    if (s != FSW_OK) {
        char msg[160];
        (void)snprintf(msg, sizeof msg, "fsw_init failed (status %d): configuration invalid", (int)s);
        fprintf(stderr, "fsw: parameter upload rejected: %s\n", msg);
        publish_ack(a, up.seq, 2, -1, up.count, msg);
        return;
    }
    a->cfg = cfg;
    a->st = st;
    a->initialised = 1;
    boundary_init(&a->bnd, cfg.dt_s);
    if (!a->opt.quiet) {
        printf("fsw: %d parameters loaded, initialised (dt %.3f s)\n", up.count, cfg.dt_s);
        fflush(stdout);
    }
    publish_ack(a, up.seq, 0, -1, up.count, "loaded");
}

static void on_site(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    app_t *a = (app_t *)user;
    a->last_msg_wall_s = wall_s();
    app_site_t s;
    if (!app_decode_site(rbuf->data, rbuf->data_size, &s)) {
        boundary_count_malformed(&a->bnd, &a->step_faults);
        return;
    }
    (void)boundary_site_store(&a->bnd, &s, &a->step_faults); /* refusals are counted inside */
}

static void on_sensors(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    app_t *a = (app_t *)user;
    a->last_msg_wall_s = wall_s();
    app_sensors_t s;
    if (!app_decode_sensors(rbuf->data, rbuf->data_size, &s)) {
        boundary_count_malformed(&a->bnd, &a->step_faults);
        return;
    }
    /* One message per main-loop turn: a second one before the first is used is processed next turn. */
    if (a->have_sensors) {
        return; /* the plant retransmits what we do not answer */
    }
    a->sensors = s;
    a->have_sensors = 1;
}

static void publish_command(app_t *a, const lander_command_t *c)
{
    if (fault_hooks_drop_command(&a->opt.faults)) {
        return; /* injected loss (test build): the plant resends the step, we answer the repeat */
    }
    uint8_t buf[256];
    const int n = lander_command_t_encode(buf, 0, (int)sizeof buf, c);
    if (n < 0 || lcm_publish(a->lcm_tx, "FSW_COMMAND", buf, (unsigned int)n) != 0) {
        fprintf(stderr, "fsw: cannot publish FSW_COMMAND\n");
    } else {
        a->sent_cmd++;
    }
}

static void hk_nav(const fsw_nav_telemetry_t *n, lander_housekeeping_t *h)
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

static void publish_hk(app_t *a, const app_sensors_t *s, uint32_t app_faults)
{
    const fsw_output_t *o = &a->out;
    lander_housekeeping_t h;
    memset(&h, 0, sizeof h);
    h.utime = s->utime;
    h.seq = ++a->hk_seq;
    h.step = s->step;
    h.phase = (int8_t)o->phase;
    h.phase_time_s = s->t_s - a->st.phase_start_s;
    h.engine_on = o->engine_on;
    h.thrust_N = o->thrust_N;
    h.dir_mci[0] = o->dir_mci.x;
    h.dir_mci[1] = o->dir_mci.y;
    h.dir_mci[2] = o->dir_mci.z;
    h.pitch_deg = o->pitch_deg;
    h.alt_m = o->alt_m;
    h.vz_mps = o->vz_mps;
    h.hspeed_mps = o->hspeed_mps;
    h.speed_mps = o->speed_mps;
    h.mass_est_kg = o->mass_est_kg;
    h.tgo_s = o->tgo_s;
    h.law = (int8_t)o->law;
    h.target_mci_m[0] = o->target_mci_m.x;
    h.target_mci_m[1] = o->target_mci_m.y;
    h.target_mci_m[2] = o->target_mci_m.z;
    h.status = (int32_t)o->status;
    h.faults = (int32_t)o->faults;
    h.faults_latched = (int32_t)o->faults_latched;
    h.app_faults = (int32_t)app_faults;
    h.app_faults_latched = (int32_t)a->app_faults_latched;
    h.image_request_id = (int32_t)o->image_request_id;
    h.image_kind = (int8_t)o->image_kind;
    h.nav_rejects = (int32_t)o->nav_rejects;
    h.site_rejects = (int32_t)o->site_rejects;
    h.steps = (int32_t)o->steps;
    h.msg_gaps = (int32_t)a->bnd.gaps;
    h.msg_duplicates = (int32_t)a->bnd.repeats;
    h.msg_out_of_order = (int32_t)a->bnd.out_of_order;
    h.msg_malformed = (int32_t)a->bnd.malformed;
    h.msg_late_sites = (int32_t)a->bnd.late_sites;
    h.safe_commands = (int32_t)a->safe_commands;
    h.msg_sensor_nan = (int32_t)a->bnd.sensor_nan;
    h.msg_sensor_range = (int32_t)a->bnd.sensor_range;
    h.msg_sensor_stale = (int32_t)a->bnd.sensor_stale;
    h.msg_uplink_rejects = (int32_t)a->bnd.uplink_rejects;
    hk_nav(&o->nav, &h);
    uint8_t buf[2048];
    const int n = lander_housekeeping_t_encode(buf, 0, (int)sizeof buf, &h);
    if (n < 0 || lcm_publish(a->lcm_tx, "FSW_HK", buf, (unsigned int)n) != 0) {
        fprintf(stderr, "fsw: cannot publish FSW_HK\n");
    } else {
        a->sent_hk++;
    }
}

static void publish_image_request(app_t *a, const app_sensors_t *s)
{
    const fsw_output_t *o = &a->out;
    lander_image_request_t r;
    memset(&r, 0, sizeof r);
    r.utime = s->utime;
    r.seq = ++a->req_seq;
    r.request_id = (int32_t)o->image_request_id;
    r.kind = (int8_t)o->image_kind;
    r.center_mci_m[0] = o->image_center_mci_m.x;
    r.center_mci_m[1] = o->image_center_mci_m.y;
    r.center_mci_m[2] = o->image_center_mci_m.z;
    uint8_t buf[256];
    const int n = lander_image_request_t_encode(buf, 0, (int)sizeof buf, &r);
    if (n < 0 || lcm_publish(a->lcm_tx, "FSW_IMAGE_REQUEST", buf, (unsigned int)n) != 0) {
        fprintf(stderr, "fsw: cannot publish FSW_IMAGE_REQUEST\n");
    } else {
        a->sent_req++;
    }
}

/* Handle LCM for up to `timeout_ms`; returns <0 on an LCM error. */
static int pump(app_t *a, int timeout_ms)
{
    const int r = lcm_handle_timeout(a->lcm, timeout_ms);
    if (r < 0 && g_stop) {
        return 0; /* interrupted by SIGINT/SIGTERM: not an error */
    }
    if (r < 0) {
        fprintf(stderr, "fsw: lcm_handle_timeout failed\n");
    }
    return r;
}

/* The boundary's decision on a sensors message; 1 when the flight software is to be stepped. */
static int admit(app_t *a, const app_sensors_t *s, uint32_t *faults)
{
    const boundary_action_t act = boundary_admit(&a->bnd, s, faults);
    if (act != BOUNDARY_STEP) {
        a->app_faults_latched |= *faults;
        if (act == BOUNDARY_REPEAT && a->have_cmd) {
            publish_command(a, &a->last_cmd); /* idempotent answer: same step, same command */
        }
        a->step_faults |= *faults; /* reported with the next step */
        return 0;
    }
    if (!a->initialised) {
        fsw_config_default(&a->cfg);
        if (fsw_init(&a->cfg, &a->st) != FSW_OK) {
            fprintf(stderr, "fsw: the built-in defaults do not initialise: cannot fly\n");
            g_stop = 1;
            return 0;
        }
        a->initialised = 1;
        *faults |= FSW_APP_FAULT_DEFAULT_PARAMS;
        fprintf(stderr, "fsw: no parameter upload before step %" PRId64 ": flying the built-in defaults\n", s->step);
    }
    return 1;
}

/* The flight software's input: the sensors and the site released for this step. An announced site
 * must be here before this step (deterministic in simulated time): waited for up to --site-wait-s. */
static void make_input(app_t *a, const app_sensors_t *s, uint32_t *faults, fsw_input_t *in)
{
    const double t_wait_end = wall_s() + a->opt.site_wait_s;
    while (boundary_site_missing(&a->bnd, s->hazard_seq) && !g_stop && wall_s() < t_wait_end) {
        (void)pump(a, 10);
    }
    *faults |= a->step_faults;
    a->step_faults = 0u;
    boundary_site_give_up(&a->bnd, s->hazard_seq, faults);
    const fsw_site_t site = boundary_site_take(&a->bnd, s->hazard_seq, faults);
    boundary_to_input(s, &site, in);
}

/* The command of this step: the flight software's, or a safe substitute when its step failed (the
 * previous command, or engine off before any, flagged). */
static lander_command_t command_of(app_t *a, fsw_status_t st, int64_t step, uint32_t *faults)
{
    lander_command_t c;
    memset(&c, 0, sizeof c);
    if (st == FSW_OK) {
        c.engine_on = a->out.engine_on;
        c.thrust_N = a->out.thrust_N;
        c.dir_mci[0] = a->out.dir_mci.x;
        c.dir_mci[1] = a->out.dir_mci.y;
        c.dir_mci[2] = a->out.dir_mci.z;
        c.phase = (int8_t)a->out.phase;
        c.safe = 0;
        return c;
    }
    if (a->have_cmd) {
        c = a->last_cmd;
    }
    c.safe = 1;
    a->safe_commands++;
    *faults |= FSW_APP_FAULT_SAFE_CMD;
    fprintf(stderr, "fsw: fsw_step failed (status %d) at step %" PRId64 ": safe command sent\n", (int)st, step);
    return c;
}

static void step_once(app_t *a, const app_sensors_t *s)
{
    uint32_t faults = a->step_faults;
    a->step_faults = 0u;
    if (!admit(a, s, &faults)) {
        return;
    }
    app_sensors_t checked = *s;
    boundary_check_raw(&a->bnd, &checked, &faults);
    fsw_input_t in;
    make_input(a, &checked, &faults, &in);
    fault_hooks_delay(&a->opt.faults, &g_stop);
    const fsw_status_t st = fsw_step(&a->cfg, &a->st, &in, &a->out);
    lander_command_t c = command_of(a, st, s->step, &faults);
    a->app_faults_latched |= faults;
    c.utime = s->utime;
    c.seq = ++a->cmd_seq;
    c.step = s->step;
    c.image_request_id = (int32_t)a->out.image_request_id;
    if (a->out.image_request_id != a->last_request_id && a->out.image_request_id != 0u) {
        a->last_request_id = a->out.image_request_id;
        publish_image_request(a, s);
    }
    publish_hk(a, s, faults);
    publish_command(a, &c);
    a->last_cmd = c;
    a->have_cmd = 1;
}

static void destroy_lcm(app_t *a)
{
    if (a->lcm_tx != NULL && a->lcm_tx != a->lcm) {
        lcm_destroy(a->lcm_tx);
    }
    if (a->lcm != NULL) {
        lcm_destroy(a->lcm);
    }
}

static void usage(void)
{
    fprintf(stderr,
            "usage: fsw [--url URL] [--pub-url URL] [--site-wait-s S] [--idle-exit-s S] [--quiet]\n"
            "  The flight software process. URL defaults to $LCM_DEFAULT_URL or " DEFAULT_URL ".\n"
            "  --pub-url: publish there instead of on --url (one LCM network per direction: we do\n"
            "             not receive our own messages)\n"
            "  --site-wait-s: wall time to wait for an announced hazard site (default 2)\n"
            "  --idle-exit-s: exit after this much silence once flying (default 30; 0 = never)\n"
            "%s",
            fault_hooks_usage());
}

/* The command line into a->opt; 0 to go on, else the exit status (after a message). */
static int parse_args(app_t *a, int argc, char **argv)
{
    for (int i = 1; i < argc; ++i) {
        const int more = i + 1 < argc;
        const int hook = fault_hooks_parse(&a->opt.faults, argc, argv, &i);
        if (hook != 0) {
            if (hook < 0) {
                return 1;
            }
        } else if (!strcmp(argv[i], "--url") && more) {
            a->opt.url = argv[++i];
        } else if (!strcmp(argv[i], "--pub-url") && more) {
            a->opt.pub_url = argv[++i];
        } else if (!strcmp(argv[i], "--site-wait-s") && more) {
            if (!app_parse_double(argv[++i], 0.0, 600.0, &a->opt.site_wait_s)) {
                fprintf(stderr, "fsw: --site-wait-s wants 0..600\n");
                return 1;
            }
        } else if (!strcmp(argv[i], "--idle-exit-s") && more) {
            if (!app_parse_double(argv[++i], 0.0, 1e6, &a->opt.idle_exit_s)) {
                fprintf(stderr, "fsw: --idle-exit-s wants a number >= 0\n");
                return 1;
            }
        } else if (!strcmp(argv[i], "--quiet")) {
            a->opt.quiet = 1;
        } else {
            usage();
            return 1;
        }
    }
    return 0;
}

/* Signal handlers, the LCM instances and the subscriptions; 0 on success. */
static int open_lcm(app_t *a)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    if (sigaction(SIGINT, &sa, NULL) != 0 || sigaction(SIGTERM, &sa, NULL) != 0) {
        fprintf(stderr, "fsw: cannot install signal handlers\n");
        return 1;
    }
    a->lcm = lcm_create(a->opt.url);
    a->lcm_tx = a->opt.pub_url != NULL ? lcm_create(a->opt.pub_url) : a->lcm;
    if (a->lcm == NULL || a->lcm_tx == NULL) {
        fprintf(stderr, "fsw: cannot open LCM at %s (network, multicast route?)\n",
                a->lcm == NULL ? a->opt.url : a->opt.pub_url);
        return 1;
    }
    if (lcm_subscribe(a->lcm, "SIL_SENSORS", on_sensors, a) == NULL ||
        lcm_subscribe(a->lcm, "HAZARD_SITE", on_site, a) == NULL ||
        lcm_subscribe(a->lcm, "SIL_FSW_PARAMS", on_params, a) == NULL) {
        fprintf(stderr, "fsw: cannot subscribe\n");
        return 1;
    }
    if (!a->opt.quiet) {
        printf("fsw: ready on %s (publishing on %s)\n", a->opt.url, a->opt.pub_url != NULL ? a->opt.pub_url : a->opt.url);
        fflush(stdout);
    }
    return 0;
}

/* Steps on every sensors message until a signal, an LCM error (1) or silence once flying (3). */
static int run(app_t *a)
{
    a->last_msg_wall_s = wall_s();
    while (!g_stop) {
        if (pump(a, 100) < 0) {
            return 1;
        }
        if (a->have_sensors) {
            const app_sensors_t s = a->sensors;
            a->have_sensors = 0;
            step_once(a, &s);
        }
        if (a->opt.idle_exit_s > 0.0 && a->bnd.have_last && wall_s() - a->last_msg_wall_s > a->opt.idle_exit_s) {
            fprintf(stderr, "fsw: no message for %.0f s after flying: the plant is gone, exiting\n", a->opt.idle_exit_s);
            return 3;
        }
    }
    return 0;
}

static void print_stop(const app_t *a)
{
    if (!a->opt.quiet) {
        printf("fsw: stopped after %" PRIu32 " steps (phase %s); boundary: %" PRIu32 " gaps, %" PRIu32 " repeats, %" PRIu32
               " out of order, %" PRIu32 " malformed, %" PRIu32 " late sites, %" PRIu32 " safe commands; %" PRIu32
               " commands dropped by fault injection\n",
               a->out.steps, phase_name(a->out.phase), a->bnd.gaps, a->bnd.repeats, a->bnd.out_of_order, a->bnd.malformed,
               a->bnd.late_sites, a->safe_commands, a->opt.faults.drops);
    }
    /* Always (also --quiet): what a log of the run is checked against (tools/sil_run.sh). */
    printf("fsw: published FSW_COMMAND=%" PRIu32 " FSW_HK=%" PRIu32 " FSW_IMAGE_REQUEST=%" PRIu32
           " FSW_PARAM_ACK=%" PRIu32 "\n",
           a->sent_cmd, a->sent_hk, a->sent_req, a->sent_ack);
}

int main(int argc, char **argv)
{
    static app_t a; /* process state of the adapter (large; the flight library itself has none) */
    memset(&a, 0, sizeof a);
    a.opt.url = getenv("LCM_DEFAULT_URL") != NULL ? getenv("LCM_DEFAULT_URL") : DEFAULT_URL;
    a.opt.site_wait_s = 2.0; /* below the plant's 5 s silent-fsw timeout */
    a.opt.idle_exit_s = 30.0;
    boundary_init(&a.bnd, 0.02);
    int rc = parse_args(&a, argc, argv);
    if (rc != 0) {
        return rc;
    }
    if (open_lcm(&a) != 0) {
        destroy_lcm(&a);
        return 1;
    }
    rc = run(&a);
    print_stop(&a);
    destroy_lcm(&a);
    return rc;
}
