/**
 * @file bridge.c
 * @brief The PIL bridge (make pil, docs/pil.md): the flight app's place on LCM, with the flight
 *        library itself running on the emulated Cortex-M4F at the other end of a serial link.
 *
 *   SIL_FSW_PARAMS  -> PARAMS frames (by id, in chunks) -> the target loads and fsw_init's them -> FSW_PARAM_ACK
 *   HAZARD_SITE     -> held until its step (fsw/app/boundary.c, linked as the flight app links it)
 *   SIL_SENSORS k   -> fsw/app/boundary.c admits it (gaps, repeats, order) and builds fsw_input_t
 *                   -> STEP frame -> one fsw_step on the target -> STEP_OUT frame
 *                   -> FSW_IMAGE_REQUEST (when a new one), FSW_HK, FSW_COMMAND k
 *
 * The messages on LCM are those of build/bin/fsw, so the plant, the hazard process, the logger and
 * the plots are unchanged. A link transaction that fails after every retry (host.h) gives the
 * safe substitute command of the flight app (the previous command, flagged safe). The link's
 * counters go into the housekeeping message-fault fields (docs/pil.md) and build/pil/link.json;
 * the target's instructions per step into the timing report (--timing-json, --steps-csv).
 */
#define _POSIX_C_SOURCE 200809L

#include <inttypes.h>
#include <lcm/lcm.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "boundary.h"
#include "decode.h"
#include "fsw/fsw.h"
#include "fsw/params.h"
#include "host.h"
#include "lander_command_t.h"
#include "lander_housekeeping_t.h"
#include "lander_image_request_t.h"
#include "lander_param_ack_t.h"
#include "lander_param_upload_t.h"
#include "link.h"
#include "telemetry_pack.h"
#include "wire.h"

#define DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"
#define N_PHASES 16
#define CLOCK_HZ 168e6    /* [Hz] STM32F4-class flight processor the instruction counts are converted at */
#define FRAME_S 0.02      /* [s] the 50 Hz step (fsw.h) */

typedef struct {
    const char *url, *socket, *timing_json, *link_json, *steps_csv, *faults;
    int timeout_ms, tries;
    double site_wait_s, idle_exit_s, boot_timeout_s;
    int quiet;
} options_t;

typedef struct {
    uint32_t n;
    double sum, worst;    /* [instructions] */
    int64_t worst_step;
} stat_t;

typedef struct {
    options_t opt;
    lcm_t *lcm;
    pil_host_t link;
    boundary_t bnd;
    double ns_per_tick, ns_per_insn;
    int have_sensors;
    app_sensors_t sensors;
    fsw_output_t out;
    double phase_start_s;
    uint8_t tgt[PIL_OUT_HDR];  /* the target's latest counters (STEP_OUT header) */
    lander_command_t last_cmd;
    int have_cmd;
    int64_t cmd_seq, hk_seq, req_seq, ack_seq;
    uint32_t last_request_id, app_faults_latched, safe_commands, link_safe, step_faults;
    stat_t all, phase[N_PHASES];
    FILE *csv;
    double last_msg_wall_s;
} bridge_t;

static volatile sig_atomic_t g_stop = 0;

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

static uint32_t tgt_u32(const bridge_t *b, size_t off) { return wire_get_u32(b->tgt + off); }

/* ------------------------------------------------------------------ parameters */

static void publish_ack(bridge_t *b, int64_t upload_seq, int8_t status, int16_t bad_index, int16_t applied,
                        const char *message)
{
    lander_param_ack_t ack;
    memset(&ack, 0, sizeof ack);
    ack.seq = ++b->ack_seq;
    ack.upload_seq = upload_seq;
    ack.status = status;
    ack.bad_index = bad_index;
    ack.applied = applied;
    char msg[200];
    (void)snprintf(msg, sizeof msg, "%s", message);
    ack.message = msg;
    uint8_t buf[512];
    const int n = lander_param_ack_t_encode(buf, 0, (int)sizeof buf, &ack);
    if (n < 0 || lcm_publish(b->lcm, "FSW_PARAM_ACK", buf, (unsigned int)n) != 0) {
        fprintf(stderr, "pil-bridge: cannot publish FSW_PARAM_ACK\n");
    }
}

/* One chunk of the upload to the target; returns the target's PIL_ACK_* (or -1: link failed). */
static int send_chunk(bridge_t *b, const lander_param_upload_t *up, int first, uint8_t *detail, int16_t *bad)
{
    uint8_t p[PIL_PARAMS_PAYLOAD] = {0};
    const int n = (up->count - first) < (int)PIL_PARAMS_PER_FRAME ? up->count - first : (int)PIL_PARAMS_PER_FRAME;
    wire_put_u16(p, (uint16_t)up->count);
    wire_put_u16(p + 2, (uint16_t)first);
    p[4] = (uint8_t)n;
    for (int i = 0; i < n; ++i) {
        wire_put_u16(p + 6 + 10 * i, (uint16_t)up->id[first + i]);
        wire_put_f64(p + 8 + 10 * i, up->value[first + i]);
    }
    uint8_t f[PIL_DOWN_FRAME];
    if (!pil_host_transact(&b->link, PIL_T_PARAMS, p, sizeof p, PIL_T_PARAM_ACK, f)) {
        return -1;
    }
    *detail = f[PIL_HDR_SIZE + 1];
    *bad = wire_get_i16(f + PIL_HDR_SIZE + 2);
    return f[PIL_HDR_SIZE];
}

static void on_params(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    bridge_t *b = (bridge_t *)user;
    b->last_msg_wall_s = wall_s();
    lander_param_upload_t up;
    if (lander_param_upload_t_decode(rbuf->data, 0, (int)rbuf->data_size, &up) < 0 || up.count < 0 || up.count > 96) {
        boundary_count_malformed(&b->bnd, &b->step_faults);
        return;
    }
    if (b->bnd.have_last) {
        publish_ack(b, up.seq, 1, -1, 0, "refused: the landing has started (parameters are loaded before step 0)");
        return;
    }
    for (int i = 0; i < up.count; ++i) {
        if (up.id[i] < 0) {
            publish_ack(b, up.seq, 1, (int16_t)i, (int16_t)i, "negative parameter id");
            return;
        }
    }
    int first = 0, status = PIL_ACK_PARTIAL;
    uint8_t detail = 0;
    int16_t bad = -1;
    do { /* an empty upload is one chunk of none: the target loads the defaults */
        status = send_chunk(b, &up, first, &detail, &bad);
        first += (int)PIL_PARAMS_PER_FRAME;
    } while (status == PIL_ACK_PARTIAL && first < up.count);
    char msg[200];
    if (status == PIL_ACK_LOADED) {
        boundary_init(&b->bnd, 0.02);
        if (!b->opt.quiet) {
            printf("pil-bridge: %d parameters loaded on the target, fsw_init ok\n", up.count);
            fflush(stdout);
        }
        publish_ack(b, up.seq, 0, -1, up.count, "loaded (on the PIL target)");
        return;
    }
    if (status == PIL_ACK_BAD_PARAM && bad >= 0 && bad < up.count) {
        const fsw_param_info_t *info = fsw_param_info((uint16_t)up.id[bad]);
        (void)snprintf(msg, sizeof msg, "entry %d: parameter id %d (%s) = %.17g: %s (on the PIL target)", bad, up.id[bad],
                       info != NULL ? info->name : "?", up.value[bad], fsw_param_status_name((fsw_param_status_t)detail));
    } else if (status == PIL_ACK_INVALID) {
        (void)snprintf(msg, sizeof msg, "fsw_init failed (status %u) on the PIL target: configuration invalid", detail);
    } else {
        (void)snprintf(msg, sizeof msg, "PIL link: %s", status < 0 ? "no answer from the target" : "upload refused by the target");
    }
    fprintf(stderr, "pil-bridge: parameter upload rejected: %s\n", msg);
    publish_ack(b, up.seq, (int8_t)(status == PIL_ACK_BAD_PARAM ? 1 : 2), bad, bad < 0 ? 0 : bad, msg);
}

/* ------------------------------------------------------------------ sites and sensors */

static void on_site(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    bridge_t *b = (bridge_t *)user;
    b->last_msg_wall_s = wall_s();
    app_site_t s;
    if (!app_decode_site(rbuf->data, rbuf->data_size, &s)) {
        boundary_count_malformed(&b->bnd, &b->step_faults);
        return;
    }
    (void)boundary_site_store(&b->bnd, &s, &b->step_faults);
}

static void on_sensors(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    bridge_t *b = (bridge_t *)user;
    b->last_msg_wall_s = wall_s();
    app_sensors_t s;
    if (!app_decode_sensors(rbuf->data, rbuf->data_size, &s)) {
        boundary_count_malformed(&b->bnd, &b->step_faults);
        return;
    }
    if (!b->have_sensors) {
        b->sensors = s;
        b->have_sensors = 1;
    }
}

/* ------------------------------------------------------------------ outputs */

static void publish_command(bridge_t *b, const lander_command_t *c)
{
    uint8_t buf[256];
    const int n = lander_command_t_encode(buf, 0, (int)sizeof buf, c);
    if (n < 0 || lcm_publish(b->lcm, "FSW_COMMAND", buf, (unsigned int)n) != 0) {
        fprintf(stderr, "pil-bridge: cannot publish FSW_COMMAND\n");
    }
}

/* Link counters of both ends, as the housekeeping's message-fault fields count them (docs/pil.md). */
static uint32_t link_lost(const bridge_t *b) { return b->link.timeouts + tgt_u32(b, PIL_OUT_RX_GAPS); }
static uint32_t link_repeats(const bridge_t *b) { return b->link.stale + tgt_u32(b, PIL_OUT_RX_REPEATS); }
static uint32_t link_corrupt(const bridge_t *b)
{
    return b->link.rx.crc_errors + tgt_u32(b, PIL_OUT_RX_CRC) + tgt_u32(b, PIL_OUT_RX_BAD) + b->link.unexpected;
}

static void publish_hk(bridge_t *b, const app_sensors_t *s, uint32_t app_faults)
{
    const telemetry_counts_t c = {.app_faults = app_faults,
                                  .app_faults_latched = b->app_faults_latched,
                                  .safe_commands = b->safe_commands,
                                  .link_gaps = link_lost(b),
                                  .link_repeats = link_repeats(b),
                                  .link_out_of_order = tgt_u32(b, PIL_OUT_RX_OLD),
                                  .link_corrupt = link_corrupt(b)};
    lander_housekeeping_t h;
    telemetry_pack_hk(s->utime, ++b->hk_seq, s->step, s->t_s - b->phase_start_s, &b->out, &b->bnd, &c, &h);
    uint8_t buf[2048];
    const int n = lander_housekeeping_t_encode(buf, 0, (int)sizeof buf, &h);
    if (n < 0 || lcm_publish(b->lcm, "FSW_HK", buf, (unsigned int)n) != 0) {
        fprintf(stderr, "pil-bridge: cannot publish FSW_HK\n");
    }
}

static void publish_image_request(bridge_t *b, const app_sensors_t *s)
{
    lander_image_request_t r;
    telemetry_pack_image_request(s->utime, ++b->req_seq, &b->out, &r);
    uint8_t buf[256];
    const int n = lander_image_request_t_encode(buf, 0, (int)sizeof buf, &r);
    if (n < 0 || lcm_publish(b->lcm, "FSW_IMAGE_REQUEST", buf, (unsigned int)n) != 0) {
        fprintf(stderr, "pil-bridge: cannot publish FSW_IMAGE_REQUEST\n");
    }
}

/* ------------------------------------------------------------------ the step */

static int pump(bridge_t *b, int timeout_ms)
{
    const int r = lcm_handle_timeout(b->lcm, timeout_ms);
    if (r < 0 && !g_stop) {
        fprintf(stderr, "pil-bridge: lcm_handle_timeout failed\n");
    }
    return g_stop ? 0 : r;
}

static void record_timing(bridge_t *b, int64_t step, double t_s, uint32_t ticks)
{
    const double insns = (double)ticks * b->ns_per_tick / b->ns_per_insn;
    const unsigned ph = (unsigned)b->out.phase < N_PHASES ? (unsigned)b->out.phase : N_PHASES - 1u;
    stat_t *st[2] = {&b->all, &b->phase[ph]};
    for (int i = 0; i < 2; ++i) {
        st[i]->n++;
        st[i]->sum += insns;
        if (insns > st[i]->worst || st[i]->n == 1u) {
            st[i]->worst = insns;
            st[i]->worst_step = step;
        }
    }
    if (b->csv != NULL) {
        fprintf(b->csv, "%" PRId64 ",%.2f,%s,%" PRIu32 ",%.0f\n", step, t_s, phase_name(b->out.phase), ticks, insns);
    }
}

/* fsw_step on the target: true with b->out filled when it ran and returned FSW_OK. */
static bool target_step(bridge_t *b, const app_sensors_t *s, const fsw_input_t *in, uint32_t *faults)
{
    uint8_t p[PIL_WIRE_SIZE_FSW_INPUT_T];
    uint8_t f[PIL_DOWN_FRAME];
    pil_pack_fsw_input_t(in, p);
    const uint32_t lost0 = link_lost(b), rep0 = link_repeats(b), bad0 = link_corrupt(b);
    const bool ok = pil_host_transact(&b->link, PIL_T_STEP, p, sizeof p, PIL_T_STEP_OUT, f);
    fsw_output_t o;
    bool stepped = false;
    if (ok) {
        memcpy(b->tgt, f + PIL_HDR_SIZE, sizeof b->tgt);
        const uint8_t st = b->tgt[PIL_OUT_STATUS];
        if (b->tgt[PIL_OUT_FLAGS] & PIL_OUT_F_DEFAULTS) {
            *faults |= FSW_APP_FAULT_DEFAULT_PARAMS;
        }
        if (st != PIL_OUT_BAD_INPUT && pil_unpack_fsw_output_t(f + PIL_HDR_SIZE + PIL_OUT_HDR, &o)) {
            b->out = o; /* the target's output, also after a failing fsw_step (as fsw_app keeps a->out) */
            b->phase_start_s = wire_get_f64(b->tgt + PIL_OUT_PHASE_START);
            record_timing(b, s->step, s->t_s, wire_get_u32(b->tgt + PIL_OUT_STEP_TICKS));
            stepped = (st == FSW_OK);
        }
    } else {
        b->link_safe++;
        fprintf(stderr, "pil-bridge: no answer from the target for step %" PRId64 " after %d tries: safe command\n",
                s->step, b->link.tries);
    }
    *faults |= (link_lost(b) > lost0 ? FSW_APP_FAULT_GAP : 0u) | (link_repeats(b) > rep0 ? FSW_APP_FAULT_REPEAT : 0u) |
               (link_corrupt(b) > bad0 ? FSW_APP_FAULT_MALFORMED : 0u);
    return stepped;
}

static void step_once(bridge_t *b, const app_sensors_t *s)
{
    uint32_t faults = b->step_faults;
    b->step_faults = 0u;
    const boundary_action_t act = boundary_admit(&b->bnd, s, &faults);
    b->app_faults_latched |= faults;
    if (act != BOUNDARY_STEP) {
        if (act == BOUNDARY_REPEAT && b->have_cmd) {
            publish_command(b, &b->last_cmd); /* same step, same command; the target is not asked again */
        }
        b->step_faults |= faults;
        return;
    }
    const double t_wait_end = wall_s() + b->opt.site_wait_s;
    while (boundary_site_missing(&b->bnd, s->hazard_seq) && !g_stop && wall_s() < t_wait_end) {
        (void)pump(b, 10);
    }
    faults |= b->step_faults;
    b->step_faults = 0u;
    boundary_site_give_up(&b->bnd, s->hazard_seq, &faults);
    const fsw_site_t site = boundary_site_take(&b->bnd, s->hazard_seq, &faults);
    fsw_input_t in;
    boundary_to_input(s, &site, &in);
    lander_command_t c;
    memset(&c, 0, sizeof c);
    if (target_step(b, s, &in, &faults)) {
        c.engine_on = b->out.engine_on;
        c.thrust_N = b->out.thrust_N;
        c.dir_mci[0] = b->out.dir_mci.x;
        c.dir_mci[1] = b->out.dir_mci.y;
        c.dir_mci[2] = b->out.dir_mci.z;
        c.phase = (int8_t)b->out.phase;
    } else {
        if (b->have_cmd) {
            c = b->last_cmd; /* safe substitute: the previous command (engine off before any), flagged */
        }
        c.safe = 1;
        b->safe_commands++;
        faults |= FSW_APP_FAULT_SAFE_CMD;
    }
    b->app_faults_latched |= faults;
    c.utime = s->utime;
    c.seq = ++b->cmd_seq;
    c.step = s->step;
    c.image_request_id = (int32_t)b->out.image_request_id;
    if (b->out.image_request_id != b->last_request_id && b->out.image_request_id != 0u) {
        b->last_request_id = b->out.image_request_id;
        publish_image_request(b, s);
    }
    publish_hk(b, s, faults);
    publish_command(b, &c);
    b->last_cmd = c;
    b->have_cmd = 1;
}

/* ------------------------------------------------------------------ reports */

static void write_timing(const bridge_t *b)
{
    FILE *f = b->opt.timing_json != NULL ? fopen(b->opt.timing_json, "w") : NULL;
    if (f == NULL) {
        return;
    }
    const double mean = b->all.n ? b->all.sum / b->all.n : 0.0;
    fprintf(f, "{\n  \"method\": \"QEMU mps2-an386 -icount shift=0 (1 instruction = 1 ns of virtual time); CMSDK TIMER0 "
               "at 25 MHz read before and after each fsw_step on the target\",\n");
    fprintf(f, "  \"ns_per_instruction_measured\": %.6f,\n  \"resolution_instructions\": %.0f,\n", b->ns_per_insn,
            b->ns_per_tick / b->ns_per_insn);
    fprintf(f, "  \"clock_hz\": %.0f,\n  \"frame_s\": %.3f,\n  \"steps\": %" PRIu32 ",\n", CLOCK_HZ, FRAME_S, b->all.n);
    fprintf(f, "  \"mean_instructions\": %.1f,\n  \"worst_instructions\": %.0f,\n  \"worst_step\": %" PRId64 ",\n", mean,
            b->all.worst, b->all.worst_step);
    fprintf(f, "  \"mean_ms_at_clock\": %.4f,\n  \"worst_ms_at_clock\": %.4f,\n  \"worst_fraction_of_frame\": %.5f,\n",
            1e3 * mean / CLOCK_HZ, 1e3 * b->all.worst / CLOCK_HZ, b->all.worst / CLOCK_HZ / FRAME_S);
    fprintf(f, "  \"phases\": [");
    const char *sep = "";
    for (int p = 0; p < N_PHASES; ++p) {
        const stat_t *s = &b->phase[p];
        if (s->n == 0u) {
            continue;
        }
        fprintf(f, "%s\n    {\"name\": \"%s\", \"steps\": %" PRIu32 ", \"mean_instructions\": %.1f, \"worst_instructions\": %.0f, "
                   "\"worst_step\": %" PRId64 ", \"worst_ms_at_clock\": %.4f}",
                sep, phase_name((fsw_phase_t)p), s->n, s->sum / s->n, s->worst, s->worst_step, 1e3 * s->worst / CLOCK_HZ);
        sep = ",";
    }
    fprintf(f, "\n  ]\n}\n");
    fclose(f);
}

static void write_link(const bridge_t *b)
{
    FILE *f = b->opt.link_json != NULL ? fopen(b->opt.link_json, "w") : NULL;
    if (f == NULL) {
        return;
    }
    const pil_host_t *h = &b->link;
    fprintf(f, "{\n  \"host\": {\"frames_sent\": %" PRIu32 ", \"answers\": %" PRIu32 ", \"timeouts\": %" PRIu32
               ", \"resent\": %" PRIu32 ", \"crc_errors\": %" PRIu32 ", \"bytes_skipped\": %" PRIu32 ", \"stale_answers\": %" PRIu32
               ", \"unexpected\": %" PRIu32 ", \"gave_up\": %" PRIu32 ", \"faults_injected\": %" PRIu32 "},\n",
            h->seq, h->rx.frames, h->timeouts, h->resent, h->rx.crc_errors, h->rx.skipped, h->stale, h->unexpected,
            h->gave_up, h->injected);
    fprintf(f, "  \"target\": {\"crc_errors\": %" PRIu32 ", \"bytes_skipped\": %" PRIu32 ", \"repeats\": %" PRIu32
               ", \"gaps\": %" PRIu32 ", \"out_of_order\": %" PRIu32 ", \"bad_payloads\": %" PRIu32 ", \"steps\": %" PRIu32 "},\n",
            tgt_u32(b, PIL_OUT_RX_CRC), tgt_u32(b, PIL_OUT_RX_SKIPPED), tgt_u32(b, PIL_OUT_RX_REPEATS),
            tgt_u32(b, PIL_OUT_RX_GAPS), tgt_u32(b, PIL_OUT_RX_OLD), tgt_u32(b, PIL_OUT_RX_BAD), tgt_u32(b, PIL_OUT_STEPS));
    fprintf(f, "  \"lcm\": {\"gaps\": %" PRIu32 ", \"repeats\": %" PRIu32 ", \"out_of_order\": %" PRIu32 ", \"malformed\": %" PRIu32
               ", \"late_sites\": %" PRIu32 "},\n  \"safe_commands\": %" PRIu32 ",\n  \"link_safe_commands\": %" PRIu32
               ",\n  \"steps_answered\": %" PRIu32 "\n}\n",
            b->bnd.gaps, b->bnd.repeats, b->bnd.out_of_order, b->bnd.malformed, b->bnd.late_sites, b->safe_commands,
            b->link_safe, b->all.n);
    fclose(f);
}

/* ------------------------------------------------------------------ start-up */

static void usage(void)
{
    fprintf(stderr,
            "usage: pil-bridge --socket PATH [--url URL] [--link-timeout-ms MS] [--link-tries N] [--link-fault SPEC]\n"
            "                  [--boot-timeout-s S] [--site-wait-s S] [--idle-exit-s S] [--timing-json FILE]\n"
            "                  [--link-json FILE] [--steps-csv FILE] [--quiet]\n"
            "  The flight app's place on LCM; the flight library runs on the PIL target behind the UART socket PATH\n"
            "  (QEMU -serial unix:PATH,server=on). SPEC: fault injection, e.g. drop-up:100,corrupt-down:200 (tools/pil/host.h).\n");
}

static int parse_args(int argc, char **argv, options_t *o)
{
    o->url = getenv("LCM_DEFAULT_URL") != NULL ? getenv("LCM_DEFAULT_URL") : DEFAULT_URL;
    o->timeout_ms = 1000; /* 3 tries x 1 s < the plant's 5 s silent-fsw timeout */
    o->tries = 3;
    o->site_wait_s = 2.0;
    o->idle_exit_s = 30.0;
    o->boot_timeout_s = 20.0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        double x = 0.0;
        int ok = v != NULL;
        if (!strcmp(a, "--quiet")) {
            o->quiet = 1;
            continue;
        } else if (!strcmp(a, "--socket")) {
            o->socket = v;
        } else if (!strcmp(a, "--url")) {
            o->url = v;
        } else if (!strcmp(a, "--link-fault")) {
            o->faults = v;
        } else if (!strcmp(a, "--timing-json")) {
            o->timing_json = v;
        } else if (!strcmp(a, "--link-json")) {
            o->link_json = v;
        } else if (!strcmp(a, "--steps-csv")) {
            o->steps_csv = v;
        } else if (!strcmp(a, "--link-timeout-ms") && (ok = ok && app_parse_double(v, 1, 60000, &x))) {
            o->timeout_ms = (int)x;
        } else if (!strcmp(a, "--link-tries") && (ok = ok && app_parse_double(v, 1, 100, &x))) {
            o->tries = (int)x;
        } else if (!strcmp(a, "--boot-timeout-s")) {
            ok = ok && app_parse_double(v, 0.1, 600, &o->boot_timeout_s);
        } else if (!strcmp(a, "--site-wait-s")) {
            ok = ok && app_parse_double(v, 0, 600, &o->site_wait_s);
        } else if (!strcmp(a, "--idle-exit-s")) {
            ok = ok && app_parse_double(v, 0, 1e6, &o->idle_exit_s);
        } else {
            ok = 0;
        }
        if (!ok) {
            fprintf(stderr, "pil-bridge: bad or incomplete option %s\n", a);
            usage();
            return 0;
        }
        i++;
    }
    if (o->socket == NULL) {
        usage();
        return 0;
    }
    return 1;
}

/* Connect, wait for BOOT, check that the image speaks this bridge's frames. */
static int link_up(bridge_t *b)
{
    char err[200];
    if (b->opt.faults != NULL && !pil_host_parse_faults(&b->link, b->opt.faults, err, sizeof err)) {
        fprintf(stderr, "pil-bridge: --link-fault: %s\n", err);
        return 0;
    }
    b->link.log_timeouts = true;
    const int fd = pil_host_connect(b->opt.socket, b->opt.boot_timeout_s);
    if (fd < 0) {
        fprintf(stderr, "pil-bridge: cannot connect to the target's UART at %s (is QEMU running?)\n", b->opt.socket);
        return 0;
    }
    pil_host_init(&b->link, fd, b->opt.timeout_ms, b->opt.tries);
    uint8_t f[PIL_DOWN_FRAME];
    if (!pil_host_boot(&b->link, (int)(1000.0 * b->opt.boot_timeout_s), f)) {
        fprintf(stderr, "pil-bridge: no BOOT frame from the target within %.0f s\n", b->opt.boot_timeout_s);
        return 0;
    }
    const uint8_t *p = f + PIL_HDR_SIZE;
    const uint32_t layout = wire_get_u32(p + PIL_BOOT_LAYOUT);
    if (layout != PIL_LAYOUT_ID || wire_get_u16(p + PIL_BOOT_UP_FRAME) != PIL_UP_FRAME ||
        wire_get_u16(p + PIL_BOOT_DOWN_FRAME) != PIL_DOWN_FRAME || wire_get_u16(p + PIL_BOOT_PARAMS) != fsw_param_count()) {
        fprintf(stderr, "pil-bridge: the image was built from other flight headers (layout %08" PRIX32 ", frames %u/%u, %u params; "
                        "bridge: %08X, %u/%u, %u): rebuild both (make pil)\n", layout, wire_get_u16(p + PIL_BOOT_UP_FRAME),
                wire_get_u16(p + PIL_BOOT_DOWN_FRAME), wire_get_u16(p + PIL_BOOT_PARAMS), PIL_LAYOUT_ID, PIL_UP_FRAME,
                PIL_DOWN_FRAME, fsw_param_count());
        return 0;
    }
    const uint32_t hz = wire_get_u32(p + PIL_BOOT_TICK_HZ), ci = wire_get_u32(p + PIL_BOOT_CAL_INSNS),
                   ct = wire_get_u32(p + PIL_BOOT_CAL_TICKS);
    if (hz == 0u || ci == 0u || ct == 0u || p[PIL_BOOT_FPU] != 1u) {
        fprintf(stderr, "pil-bridge: target boot report unusable (timer %" PRIu32 " Hz, calibration %" PRIu32 "/%" PRIu32
                        ", fpu %u)\n", hz, ci, ct, p[PIL_BOOT_FPU]);
        return 0;
    }
    b->ns_per_tick = 1e9 / hz;
    b->ns_per_insn = (double)ct * b->ns_per_tick / (double)ci;
    if (!b->opt.quiet) {
        printf("pil-bridge: target up (layout %08" PRIX32 ", FPU on, %.4f ns of virtual time per instruction: "
               "%" PRIu32 " instructions in %" PRIu32 " ticks of %" PRIu32 " Hz)\n", layout, b->ns_per_insn, ci, ct, hz);
    }
    return 1;
}

static int run(bridge_t *b)
{
    while (!g_stop) {
        if (pump(b, 100) < 0) {
            return 1;
        }
        if (b->have_sensors) {
            const app_sensors_t s = b->sensors;
            b->have_sensors = 0;
            step_once(b, &s);
        }
        if (b->link.eof) {
            fprintf(stderr, "pil-bridge: the target's UART closed (QEMU stopped)\n");
            return 3;
        }
        if (b->opt.idle_exit_s > 0.0 && b->bnd.have_last && wall_s() - b->last_msg_wall_s > b->opt.idle_exit_s) {
            fprintf(stderr, "pil-bridge: no message for %.0f s after flying: the plant is gone, exiting\n", b->opt.idle_exit_s);
            return 3;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    static bridge_t b;
    memset(&b, 0, sizeof b);
    if (!parse_args(argc, argv, &b.opt)) {
        return 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    if (sigaction(SIGINT, &sa, NULL) != 0 || sigaction(SIGTERM, &sa, NULL) != 0) {
        return 1;
    }
    signal(SIGPIPE, SIG_IGN);
    if (!link_up(&b)) {
        return 2;
    }
    b.lcm = lcm_create(b.opt.url);
    if (b.lcm == NULL) {
        fprintf(stderr, "pil-bridge: cannot open LCM at %s\n", b.opt.url);
        return 1;
    }
    boundary_init(&b.bnd, 0.02);
    if (lcm_subscribe(b.lcm, "SIL_SENSORS", on_sensors, &b) == NULL || lcm_subscribe(b.lcm, "HAZARD_SITE", on_site, &b) == NULL ||
        lcm_subscribe(b.lcm, "SIL_FSW_PARAMS", on_params, &b) == NULL) {
        fprintf(stderr, "pil-bridge: cannot subscribe\n");
        return 1;
    }
    if (b.opt.steps_csv != NULL && (b.csv = fopen(b.opt.steps_csv, "w")) != NULL) {
        fprintf(b.csv, "step,t_s,phase,ticks,instructions\n");
    }
    printf("pil-bridge: ready on %s\n", b.opt.url);
    fflush(stdout);
    b.last_msg_wall_s = wall_s();
    const int rc = run(&b);
    if (b.csv != NULL) {
        fclose(b.csv);
    }
    write_timing(&b);
    write_link(&b);
    printf("pil-bridge: stopped after %" PRIu32 " target steps (phase %s); link: %" PRIu32 " frames, %" PRIu32 " timeouts, %" PRIu32
           " resent, %" PRIu32 " CRC errors (host) + %" PRIu32 " (target), %" PRIu32 " repeats answered by the target, %" PRIu32
           " stale answers, %" PRIu32 " gave up; %" PRIu32 " safe commands\n",
           b.all.n, phase_name(b.out.phase), b.link.seq, b.link.timeouts, b.link.resent, b.link.rx.crc_errors,
           tgt_u32(&b, PIL_OUT_RX_CRC), tgt_u32(&b, PIL_OUT_RX_REPEATS), b.link.stale, b.link.gave_up, b.safe_commands);
    lcm_destroy(b.lcm);
    return rc;
}
