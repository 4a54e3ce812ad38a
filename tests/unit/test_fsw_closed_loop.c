/**
 * Closed-loop unit test of the flight library against an independent point-mass plant written
 * here (not the SIL plant of sil/): central gravity, the commanded thrust along the commanded
 * direction (no slew limit, no dispersion), mass flow F / ve, RK4 at the 50 Hz step; the
 * navigation is the truth and the hazard answers each imaging request with the image centre
 * after 1 s. From the perilune of the 15 x 100 km orbit to touchdown: every law runs on real
 * trajectories (the unit tests of each module pin the pieces; this pins them together, in under
 * a second). Checked: every output of every step (finite, thrust within the engine limits or 0,
 * unit direction), the phases in order, no fault, and every gate of the brief on the truth at the
 * step its phase ends, with the landing monitor's tolerances (sil/src/monitor.cpp, docs/architecture.md):
 * 57 +- 1 m/s at 3000 +- 30 m; horizontal < 0.5 m/s and thrust tilt < 1 deg at 2.4 km; the hover at
 * 100 +- 2 m with |v| < 0.2 m/s over the chosen site; horizontal < 0.1 m/s at 30 +- 1 m; |v| < 0.2 m/s
 * at 4 +- 0.5 m (engine cut); touchdown vertical < 4 m/s, horizontal < 0.5 m/s, tilt < 2 deg.
 */
#include "test_util.h"

#include "fsw/fsw.h"

#define DT 0.02
#define T_MAX_S 1500.0
#define SITE_LAT 44.12
#define SITE_LON (-19.51)
#define DOWNRANGE_DEG 12.73 /* perilune this far south of the site (sil/scenarios/default.toml) */

typedef struct {
    vec3_t r; /* [m] MCI */
    vec3_t v; /* [m/s] MCI */
    double m; /* [kg] */
} pm_state_t;

typedef struct {
    vec3_t dr;
    vec3_t dv;
    double dm;
} pm_rate_t;

static pm_rate_t rate(const pm_state_t *x, double thrust_N, vec3_t dir, double ve_mps)
{
    const double rn = tu_norm(x->r);
    const double k = -TEST_MOON_GM / (rn * rn * rn);
    pm_rate_t d;
    d.dr = x->v;
    d.dv = vec3_make((k * x->r.x) + (thrust_N * dir.x / x->m), (k * x->r.y) + (thrust_N * dir.y / x->m),
                     (k * x->r.z) + (thrust_N * dir.z / x->m));
    d.dm = -thrust_N / ve_mps;
    return d;
}

static pm_state_t advance(const pm_state_t *x, const pm_rate_t *d, double h)
{
    pm_state_t y;
    y.r = vec3_make(x->r.x + (h * d->dr.x), x->r.y + (h * d->dr.y), x->r.z + (h * d->dr.z));
    y.v = vec3_make(x->v.x + (h * d->dv.x), x->v.y + (h * d->dv.y), x->v.z + (h * d->dv.z));
    y.m = x->m + (h * d->dm);
    return y;
}

/** One RK4 step with the command held. */
static void rk4(pm_state_t *x, double thrust_N, vec3_t dir, double ve_mps, double h)
{
    const pm_rate_t k1 = rate(x, thrust_N, dir, ve_mps);
    const pm_state_t x2 = advance(x, &k1, 0.5 * h);
    const pm_rate_t k2 = rate(&x2, thrust_N, dir, ve_mps);
    const pm_state_t x3 = advance(x, &k2, 0.5 * h);
    const pm_rate_t k3 = rate(&x3, thrust_N, dir, ve_mps);
    const pm_state_t x4 = advance(x, &k3, h);
    const pm_rate_t k4 = rate(&x4, thrust_N, dir, ve_mps);
    pm_rate_t s;
    s.dr = vec3_make(k1.dr.x + (2.0 * k2.dr.x) + (2.0 * k3.dr.x) + k4.dr.x,
                     k1.dr.y + (2.0 * k2.dr.y) + (2.0 * k3.dr.y) + k4.dr.y,
                     k1.dr.z + (2.0 * k2.dr.z) + (2.0 * k3.dr.z) + k4.dr.z);
    s.dv = vec3_make(k1.dv.x + (2.0 * k2.dv.x) + (2.0 * k3.dv.x) + k4.dv.x,
                     k1.dv.y + (2.0 * k2.dv.y) + (2.0 * k3.dv.y) + k4.dv.y,
                     k1.dv.z + (2.0 * k2.dv.z) + (2.0 * k3.dv.z) + k4.dv.z);
    s.dm = k1.dm + (2.0 * k2.dm) + (2.0 * k3.dm) + k4.dm;
    *x = advance(x, &s, h / 6.0);
}

/** The truth at the step a phase ends (the state the flight software saw when it decided). */
typedef struct {
    double alt_m;
    double speed_mps;
    double vh_mps;
    double tilt_deg;  /**< [deg] of the command of the last step of the ending phase from the vertical */
    double site_m;    /**< [m] horizontal distance to the current target point */
} gate_t;

static gate_t gate_at(const pm_state_t *x, double rs, vec3_t last_dir, vec3_t target_mci_m)
{
    gate_t g;
    const double rn = tu_norm(x->r);
    const vec3_t up = tu_scale(x->r, 1.0 / rn);
    const double vz = tu_dot(x->v, up);
    g.alt_m = rn - rs;
    g.speed_mps = tu_norm(x->v);
    g.vh_mps = tu_norm(vec3_make(x->v.x - (vz * up.x), x->v.y - (vz * up.y), x->v.z - (vz * up.z)));
    g.tilt_deg = acos(fmin(fmax(tu_dot(last_dir, up), -1.0), 1.0)) * 180.0 / TEST_PI;
    const vec3_t d = vec3_make(x->r.x - target_mci_m.x, x->r.y - target_mci_m.y, x->r.z - target_mci_m.z);
    const double dz = tu_dot(d, up);
    g.site_m = tu_norm(vec3_make(d.x - (dz * up.x), d.y - (dz * up.y), d.z - (dz * up.z)));
    return g;
}

static void check_gates(const gate_t g[PHASE_COUNT], double td_vz, double td_vh, double td_tilt)
{
    for (int p = 0; p < PHASE_FREE_FALL; p++) {
        print_message("end of %-16s alt %9.3f m  speed %8.4f m/s  vh %7.4f m/s  tilt %6.3f deg  to site %8.3f m\n",
                      phase_name((fsw_phase_t)p), g[p].alt_m, g[p].speed_mps, g[p].vh_mps, g[p].tilt_deg, g[p].site_m);
    }
    const gate_t *mb = &g[PHASE_MAIN_BRAKING];
    assert_near(mb->alt_m, 3000.0, 30.0); /* brief: 57 m/s at 3 km */
    assert_near(mb->speed_mps, 57.0, 1.0);
    const gate_t *fa = &g[PHASE_FAST_ADJUSTMENT];
    assert_near(fa->alt_m, 2400.0, 30.0); /* brief: horizontal 0, thrust vertical at 2.4 km */
    assert_true(fa->vh_mps < 0.5);
    assert_true(fa->tilt_deg < 1.0);
    const gate_t *ca = &g[PHASE_COARSE_AVOIDANCE];
    assert_near(ca->alt_m, 100.0, 2.0); /* brief: hover 100 m above the chosen site */
    assert_true(ca->speed_mps < 0.2);
    assert_true(ca->site_m < 2.0);
    const gate_t *fi = &g[PHASE_FINE_AVOIDANCE];
    assert_near(fi->alt_m, 30.0, 1.0); /* brief: horizontal speed 0 at 30 m above the site */
    assert_true(fi->vh_mps < 0.1);
    assert_true(fi->site_m < 1.0);
    const gate_t *sd = &g[PHASE_SLOW_DESCENT];
    assert_near(sd->alt_m, 4.0, 0.5); /* brief: speed 0 at 4 m */
    assert_true(sd->speed_mps < 0.2);
    assert_true(-td_vz < 4.0); /* brief: touchdown about 3.6 m/s */
    assert_true(td_vz < 0.0);
    assert_true(td_vh < 0.5);
    assert_true(td_tilt < 2.0);
}

/* The landing with a descent law (descent_law) whose output names the law `want` in phases 3-5. */
static void land_on_a_point_mass(double descent_law, fsw_law_t want)
{
    fsw_config_t cfg;
    fsw_config_default(&cfg);
    cfg.nav_filter_on = 0.0; /* guidance on the model state given in the input, not the filter */
    cfg.descent_law = descent_law;
    cfg.moon_rotation_radps = 0.0; /* the model Moon of the test does not rotate */
    long descent_steps = 0;
    long want_steps = 0;
    long main_table_steps = 0;
    fsw_state_t st;
    assert_int_equal(fsw_init(&cfg, &st), FSW_OK);
    const double rs = TEST_MOON_RADIUS_M + cfg.site_elevation_m; /* flat ground at the site elevation */
    /* Perilune of the 15 x 100 km orbit (above the mean radius), flying north. */
    const double rp = TEST_MOON_RADIUS_M + 15000.0;
    const double ra = TEST_MOON_RADIUS_M + 100000.0;
    const double vp = sqrt(TEST_MOON_GM * ((2.0 / rp) - (2.0 / (rp + ra))));
    const double lat0 = SITE_LAT - DOWNRANGE_DEG;
    pm_state_t x;
    x.r = tu_scale(tu_up_at(lat0, SITE_LON), rp);
    x.v = tu_scale(tu_north_at(lat0, SITE_LON), vp);
    x.m = cfg.mass0_kg;

    fsw_output_t out;
    memset(&out, 0, sizeof out);
    uint32_t answered = 0u;
    double answer_due_s = -1.0;
    int phases_seen[PHASE_COUNT] = {0};
    int last_phase = -1;
    int order_ok = 1;
    bool contact = false;
    double td_vz = 0.0;
    double td_vh = 0.0;
    double td_tilt = 90.0;
    gate_t gates[PHASE_COUNT];
    memset(gates, 0, sizeof gates);
    vec3_t last_dir = vec3_make(0.0, 0.0, 1.0);
    vec3_t last_target = vec3_make(0.0, 0.0, 0.0);
    const int n_max = (int)(T_MAX_S / DT);
    int k = 0;
    for (; k < n_max; k++) {
        const double t = k * DT;
        fsw_input_t in;
        memset(&in, 0, sizeof in);
        in.t_s = t;
        in.nav_t_s = t;
        in.r_mci_m = x.r;
        in.v_mci_mps = x.v;
        in.nav_valid = true;
        in.altimeter_m = tu_norm(x.r) - rs;
        in.altimeter_valid = in.altimeter_m < 20000.0;
        in.contact = contact;
        if ((out.image_request_id != answered) && (answer_due_s < 0.0)) {
            answer_due_s = t + 1.0; /* the hazard process takes 1 s */
        }
        if ((answer_due_s >= 0.0) && (t >= answer_due_s)) {
            in.site.valid = true;
            in.site.request_id = out.image_request_id;
            answered = out.image_request_id;
            answer_due_s = -1.0;
        }
        assert_int_equal(fsw_step(&cfg, &st, &in, &out), FSW_OK);
        assert_finite(out.thrust_N);
        if (out.engine_on) {
            assert_true((out.thrust_N >= cfg.thrust_min_N) && (out.thrust_N <= cfg.thrust_max_N));
        } else {
            assert_near(out.thrust_N, 0.0, 0.0);
        }
        assert_near(tu_norm(out.dir_mci), 1.0, 1e-9);
        if ((out.phase >= PHASE_COARSE_AVOIDANCE) && (out.phase <= PHASE_SLOW_DESCENT)) {
            descent_steps++;
            want_steps += (out.law == want) ? 1 : 0;
        }
        main_table_steps += ((out.phase == PHASE_MAIN_BRAKING) && (out.law == FSW_LAW_TABLE)) ? 1 : 0;
        if ((int)out.phase != last_phase) {
            if ((last_phase >= 0) && (last_phase < (int)PHASE_COUNT)) {
                gates[last_phase] = gate_at(&x, rs, last_dir, last_target);
            }
            order_ok = order_ok && ((int)out.phase > last_phase);
            last_phase = (int)out.phase;
            phases_seen[out.phase] = 1;
        }
        if (out.phase == PHASE_TOUCHDOWN) {
            break;
        }
        last_dir = out.dir_mci;
        last_target = out.target_mci_m;
        if (!contact) {
            rk4(&x, out.engine_on ? out.thrust_N : 0.0, out.dir_mci, cfg.exhaust_vel_mps, DT);
            if (tu_norm(x.r) <= rs) { /* touchdown inside the step: good enough at 2 cm a step */
                contact = true;
                const vec3_t up = tu_scale(x.r, 1.0 / tu_norm(x.r));
                td_vz = tu_dot(x.v, up);
                td_vh = tu_norm(vec3_make(x.v.x - (td_vz * up.x), x.v.y - (td_vz * up.y), x.v.z - (td_vz * up.z)));
                td_tilt = acos(fmin(fmax(tu_dot(out.dir_mci, up), -1.0), 1.0)) * 180.0 / TEST_PI;
                x.v = vec3_make(0.0, 0.0, 0.0);
            }
        }
    }
    print_message("closed loop: %s at t = %.2f s, vertical %.3f m/s, horizontal %.4f m/s, fuel %.1f kg, "
                  "faults 0x%x\n",
                  phase_name(out.phase), k * DT, td_vz, td_vh, cfg.mass0_kg - x.m, out.faults_latched);
    assert_int_equal(out.phase, PHASE_TOUCHDOWN);
    assert_true(order_ok);
    for (int p = PHASE_MAIN_BRAKING; p <= PHASE_TOUCHDOWN; p++) {
        assert_true(phases_seen[p]);
    }
    assert_false(phases_seen[PHASE_SAFE_HOLD]);
    assert_int_equal(out.faults_latched & ~(uint32_t)FSW_FAULT_ALT_INVALID, 0u); /* altimeter off above 20 km */
    check_gates(gates, td_vz, td_vh, td_tilt);
    assert_true(cfg.mass0_kg - x.m < 1400.0);
    /* the law reported: the descent law everywhere in phases 3-5 but the hover (10 s of ~80 s) */
    print_message("law %s: %ld of %ld descent steps\n", fsw_law_name(want), want_steps, descent_steps);
    assert_true(want_steps > (descent_steps * 2) / 3);
    assert_true(main_table_steps > 20000);
    assert_int_equal(out.law, FSW_LAW_ENGINE_OFF);
}

static void test_landing_on_a_point_mass(void **s)
{
    (void)s;
    land_on_a_point_mass(0.0, FSW_LAW_QUINTIC);
}

static void test_landing_coast_brake(void **s)
{
    (void)s;
    land_on_a_point_mass(1.0, FSW_LAW_COAST_BRAKE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_landing_on_a_point_mass),
        cmocka_unit_test(test_landing_coast_brake),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
