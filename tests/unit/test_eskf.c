/**
 * Unit tests of fsw/eskf: measurement Jacobians against central differences, gating, stale and
 * out-of-order refusal, exclusion of a lying range sensor and of a stuck beam with re-admission,
 * a full simulated powered descent (errors inside 3 sigma, NEES in its chi-square band, the
 * covariance symmetric and positive definite at the end), reset mid-run, and the fault cases of
 * issue 12 (range dropout 10 s, a lost beam, star outage 30 s, IMU spike, lying range 50 m step).
 *
 * The truth generator is the test's own: a point mass with thrust along the body +z axis,
 * attitude slewed toward the commanded thrust direction at a limited rate, integrated by RK4 with
 * the analytic attitude inside each step; IMU, star tracker, range and velocimeter measurements
 * with the errors of docs/sensors.md (per-beam velocimeter scale factors included) drawn from a seeded Gaussian generator.
 */
#include "test_util.h"

#include "fsw/eskf.h"

#define DT 0.02
#define R_DATUM (TEST_MOON_RADIUS_M - 2641.0)

/* ------------------------------------------------------------------ random numbers */
typedef struct {
    uint64_t s;
    bool has;
    double spare;
} rng_t;

static double rng_u(rng_t *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return ((double)((r->s * 2685821657736338717ull) >> 11) + 0.5) / 9007199254740992.0;
}

static double rng_n(rng_t *r)
{
    if (r->has) {
        r->has = false;
        return r->spare;
    }
    const double a = sqrt(-2.0 * log(rng_u(r)));
    const double b = 2.0 * TEST_PI * rng_u(r);
    r->spare = a * sin(b);
    r->has = true;
    return a * cos(b);
}

static vec3_t rng_v(rng_t *r, double sigma)
{
    const double x = rng_n(r);
    const double y = rng_n(r);
    const double z = rng_n(r);
    return vec3_make(sigma * x, sigma * y, sigma * z);
}

/* ------------------------------------------------------------------ truth generator */
typedef struct {
    vec3_t r, v;   /* MCI */
    quat_t q;      /* body to MCI */
    double t;
    vec3_t ba, bg; /* true IMU biases (body) */
    double sf;     /* accelerometer scale factor error */
    double vsf[ESKF_BEAMS]; /* velocimeter beam scale factor errors (turn-on constants) */
    rng_t rng;
    double star_period_s;
} truth_t;

static vec3_t t_grav(vec3_t r)
{
    const double n = tu_norm(r);
    return tu_scale(r, -TEST_MOON_GM / (n * n * n));
}

static vec3_t t_cross(vec3_t a, vec3_t b)
{
    return vec3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

static vec3_t t_acc(quat_t q_tau, double f_mps2, vec3_t r)
{
    return vec3_add(quat_rotate(q_tau, vec3_make(0, 0, f_mps2)), t_grav(r));
}

/* Integrates one step with the specific force f along body +z and the body rate w_b. */
static void t_integrate(truth_t *t, double f, vec3_t w_b)
{
    const int nsub = 4;
    const double h = DT / nsub;
    for (int k = 0; k < nsub; k++) {
        const quat_t q0 = quat_mul(t->q, quat_from_rotvec(tu_scale(w_b, k * h)));
        const quat_t qm = quat_mul(t->q, quat_from_rotvec(tu_scale(w_b, (k + 0.5) * h)));
        const quat_t q1 = quat_mul(t->q, quat_from_rotvec(tu_scale(w_b, (k + 1) * h)));
        const vec3_t r = t->r;
        const vec3_t v = t->v;
        const vec3_t a1 = t_acc(q0, f, r);
        const vec3_t r2 = vec3_add(r, tu_scale(v, h / 2));
        const vec3_t v2 = vec3_add(v, tu_scale(a1, h / 2));
        const vec3_t a2 = t_acc(qm, f, r2);
        const vec3_t r3 = vec3_add(r, tu_scale(v2, h / 2));
        const vec3_t v3 = vec3_add(v, tu_scale(a2, h / 2));
        const vec3_t a3 = t_acc(qm, f, r3);
        const vec3_t r4 = vec3_add(r, tu_scale(v3, h));
        const vec3_t v4 = vec3_add(v, tu_scale(a3, h));
        const vec3_t a4 = t_acc(q1, f, r4);
        t->r = vec3_add(r, tu_scale(vec3_add(vec3_add(v, tu_scale(v2, 2)), vec3_add(tu_scale(v3, 2), v4)), h / 6));
        t->v = vec3_add(v, tu_scale(vec3_add(vec3_add(a1, tu_scale(a2, 2)), vec3_add(tu_scale(a3, 2), a4)), h / 6));
    }
    t->q = quat_mul(t->q, quat_from_rotvec(tu_scale(w_b, DT)));
    t->t += DT;
}

/* Body rate [rad/s] that turns +z_B toward the unit direction d at most 5 deg/s (minimal rotation). */
static vec3_t t_slew_rate(const truth_t *t, vec3_t d)
{
    const vec3_t z = quat_rotate(t->q, vec3_make(0, 0, 1));
    const vec3_t ax = t_cross(z, d);
    const double s = tu_norm(ax);
    const double ang = atan2(s, tu_dot(z, d));
    if (s < 1e-12) {
        return vec3_make(0, 0, 0);
    }
    const double rate = fmin(ang / DT, tu_deg2rad(5.0));
    return quat_rotate(quat_conj(t->q), tu_scale(ax, rate / s));
}

static double t_slant(vec3_t r, vec3_t u)
{
    const double b = tu_dot(r, u);
    const double c = tu_dot(r, r) - R_DATUM * R_DATUM;
    const double disc = b * b - c;
    return (disc > 0 && b < 0) ? (-b - sqrt(disc)) : INFINITY;
}

/* One step of truth and the sensors' measurements at its end, per docs/sensors.md. */
static void t_step(truth_t *t, const eskf_config_t *c, vec3_t a_cmd_mci, eskf_input_t *in)
{
    const double f = fmin(tu_norm(a_cmd_mci), 6.0);
    const vec3_t w_b = (f > 1e-9) ? t_slew_rate(t, tu_scale(a_cmd_mci, 1.0 / tu_norm(a_cmd_mci))) : vec3_make(0, 0, 0);
    t_integrate(t, f, w_b);
    memset(in, 0, sizeof *in);
    in->t_s = t->t;
    /* IMU: scale factor on z, bias, white noise (VRW / ARW), bias random walk */
    in->dv_b_mps = vec3_add(vec3_add(vec3_make(0, 0, (1.0 + t->sf) * f * DT), tu_scale(t->ba, DT)),
                            rng_v(&t->rng, c->vrw_mps_rts * sqrt(DT)));
    in->dtheta_b_rad = vec3_add(vec3_add(tu_scale(w_b, DT), tu_scale(t->bg, DT)), rng_v(&t->rng, c->arw_rad_rts * sqrt(DT)));
    in->imu_valid = true;
    t->ba = vec3_add(t->ba, rng_v(&t->rng, c->ba_rw_mps2_rts * sqrt(DT)));
    t->bg = vec3_add(t->bg, rng_v(&t->rng, c->bg_rw_radps_rts * sqrt(DT)));
    const long k = lround(t->t / DT);
    const long per = lround(t->star_period_s / DT);
    in->star_valid = (k % per) == 0;
    in->star_t_s = t->t;
    in->star_q_mci_b = quat_mul(quat_from_rotvec(rng_v(&t->rng, c->star_sigma_rad)), t->q);
    const double rho = t_slant(t->r, quat_rotate(t->q, c->range_beam_b));
    in->range.t_s = t->t;
    in->range.valid = (rho >= 1.0) && (rho <= 20000.0);
    in->range.value = in->range.valid ? rho + rng_n(&t->rng) * (0.1 + 1e-3 * rho) : 0.0;
    const vec3_t w = {0, 0, c->omega_moon_radps};
    const vec3_t v_rel = vec3_sub(t->v, t_cross(w, t->r));
    for (size_t i = 0; i < ESKF_BEAMS; i++) {
        const vec3_t e = quat_rotate(t->q, c->beam_b[i]);
        const double m = tu_dot(e, v_rel);
        in->beam[i].t_s = t->t;
        in->beam[i].valid = t_slant(t->r, e) < 5000.0;
        in->beam[i].value = (1.0 + t->vsf[i]) * m + rng_n(&t->rng) * (0.02 + 1e-3 * fabs(m));
    }
}

/* Truth attitude with +z_B along d and +x_B toward the nadir (as far as it can be). */
static quat_t t_attitude(vec3_t d, vec3_t r)
{
    const vec3_t z = tu_scale(d, 1.0 / tu_norm(d));
    const vec3_t nadir = tu_scale(r, -1.0 / tu_norm(r));
    vec3_t x = vec3_sub(nadir, tu_scale(z, tu_dot(nadir, z)));
    if (tu_norm(x) < 1e-6) {
        x = vec3_sub(vec3_make(1, 0, 0), tu_scale(z, z.x));
    }
    x = tu_scale(x, 1.0 / tu_norm(x));
    const vec3_t y = t_cross(z, x);
    mat33_t m = {{{x.x, y.x, z.x}, {x.y, y.y, z.y}, {x.z, y.z, z.z}}};
    return quat_from_dcm(&m);
}

/* ------------------------------------------------------------------ filter set-up */
static eskf_config_t test_cfg(void)
{
    eskf_config_t c;
    eskf_config_default(&c);
    c.datum_radius_m = R_DATUM;
    return c;
}

/* Uplinked state: the truth with an error drawn from the docs/sensors.md covariance (30 m, 0.03 m/s). */
static eskf_init_t make_init(truth_t *t, const eskf_config_t *c)
{
    eskf_init_t in;
    memset(&in, 0, sizeof in);
    in.t_s = t->t;
    in.r0_mci_m = vec3_add(t->r, rng_v(&t->rng, 30.0));
    in.v0_mci_mps = vec3_add(t->v, rng_v(&t->rng, 0.03));
    for (size_t i = 0; i < 3; i++) {
        in.p0_rv[i][i] = 900.0;
        in.p0_rv[i + 3][i + 3] = 9e-4;
    }
    in.q0_mci_b = quat_mul(quat_from_rotvec(rng_v(&t->rng, c->star_sigma_rad)), t->q);
    return in;
}

static void truth_init(truth_t *t, uint64_t seed, vec3_t r, vec3_t v, vec3_t thrust_dir, const eskf_config_t *c)
{
    memset(t, 0, sizeof *t);
    t->rng.s = seed;
    t->r = r;
    t->v = v;
    t->q = t_attitude(thrust_dir, r);
    t->ba = rng_v(&t->rng, c->ba_sigma0_mps2);
    t->bg = rng_v(&t->rng, c->bg_sigma0_radps);
    t->sf = 100e-6;
    for (size_t i = 0; i < ESKF_BEAMS; i++) {
        t->vsf[i] = c->vel_scale_sigma_frac * rng_n(&t->rng);
    }
    t->star_period_s = 0.2; /* 5 Hz */
}

/* Error state estimate - truth, in the filter's convention (eskf.h). */
static void err_state(const eskf_state_t *st, const truth_t *t, double e[MAT_N])
{
    const vec3_t dr = vec3_sub(st->nom.r_mci_m, t->r);
    const vec3_t dv = vec3_sub(st->nom.v_mci_mps, t->v);
    const vec3_t dth = quat_to_rotvec(quat_mul(st->nom.q_mci_b, quat_conj(t->q)));
    const vec3_t dba = vec3_sub(st->nom.ba_b_mps2, t->ba);
    const vec3_t dbg = vec3_sub(st->nom.bg_b_radps, t->bg);
    const vec3_t all[5] = {dr, dv, dth, dba, dbg};
    for (size_t b = 0; b < 5; b++) {
        e[3 * b] = all[b].x;
        e[3 * b + 1] = all[b].y;
        e[3 * b + 2] = all[b].z;
    }
    for (size_t i = 0; i < ESKF_BEAMS; i++) {
        e[ESKF_ISV + i] = st->vel_sf[i] - t->vsf[i];
    }
    e[ESKF_ISA] = st->accel_sfz - t->sf;
}

/* e^T P^-1 e by the Cholesky factor (forward substitution). */
static double nees(const mat_nn_t *p, const double e[MAT_N])
{
    mat_nn_t l;
    assert_true(mat_nn_cholesky(p, MAT_N, &l));
    double y[MAT_N];
    double s = 0;
    for (size_t i = 0; i < MAT_N; i++) {
        double a = e[i];
        for (size_t k = 0; k < i; k++) {
            a -= l.a[i][k] * y[k];
        }
        y[i] = a / l.a[i][i];
        s += y[i] * y[i];
    }
    return s;
}

static void assert_cov_healthy(const mat_nn_t *p)
{
    mat_nn_t l;
    for (size_t i = 0; i < MAT_N; i++) {
        for (size_t j = 0; j < MAT_N; j++) {
            assert_true(p->a[i][j] == p->a[j][i]);
        }
    }
    assert_true(mat_nn_cholesky(p, MAT_N, &l));
}

/* ------------------------------------------------------------------ Jacobians */
typedef double (*model_fn)(const eskf_config_t *c, const ins_state_t *n, double h[MAT_N]);

static quat_t g_q_star_meas; /* the fixed star measurement of the star model (test data only) */
static size_t g_star_axis;

static double m_range(const eskf_config_t *c, const ins_state_t *n, double h[MAT_N])
{
    double rho = 0;
    double ci = 0;
    assert_true(eskf_h_range(c, n, &rho, &ci, h));
    return rho;
}

static double m_beam(const eskf_config_t *c, const ins_state_t *n, double h[MAT_N])
{
    double m = 0;
    eskf_h_beam(c, n, c->beam_b[1], &m, h);
    return m;
}

static double g_beam_sf; /* the scale factor of the scaled beam model (test data only) */

static double m_beam_scaled(const eskf_config_t *c, const ins_state_t *n, double h[MAT_N])
{
    double m = 0;
    eskf_h_beam_scaled(c, n, g_beam_sf, 1u, &m, h);
    return m;
}

/* The star tracker "measures" the attitude error: the predicted value is -residual. */
static double m_star(const eskf_config_t *c, const ins_state_t *n, double h[MAT_N])
{
    (void)c;
    memset(h, 0, MAT_N * sizeof h[0]);
    h[ESKF_ITH + g_star_axis] = 1.0;
    const vec3_t y = eskf_star_residual(n, g_q_star_meas);
    const double yy[3] = {y.x, y.y, y.z};
    return -yy[g_star_axis];
}

static ins_state_t jac_nominal(void)
{
    ins_state_t n;
    memset(&n, 0, sizeof n);
    /* 3 km above the datum, tilted, moving over a rotating Moon */
    n.r_mci_m = tu_scale(tu_up_at(44.1, -19.5), R_DATUM + 3000.0);
    n.v_mci_mps = vec3_make(-120.0, 45.0, -30.0);
    n.q_mci_b = t_attitude(vec3_add(tu_up_at(44.1, -19.5), vec3_make(0.4, -0.3, 0.1)), n.r_mci_m);
    n.t_s = 100.0;
    return n;
}

static void check_jacobian(model_fn f, const eskf_config_t *c, const ins_state_t *n, double tol_rel, double tol_abs)
{
    double h[MAT_N];
    double hh[MAT_N];
    (void)f(c, n, h);
    const double eps_blk[5] = {1.0, 1e-2, 1e-6, 1e-3, 1e-3};
    for (size_t j = 0; j < ESKF_ISV; j++) { /* the nominal state's 15; the beam scale: its own test */
        double dx[MAT_N] = {0};
        ins_state_t np = *n;
        ins_state_t nm = *n;
        const double eps = eps_blk[j / 3];
        dx[j] = eps;
        eskf_inject(&np, dx);
        dx[j] = -eps;
        eskf_inject(&nm, dx);
        const double fd = (f(c, &np, hh) - f(c, &nm, hh)) / (2.0 * eps);
        assert_near(h[j], fd, (tol_rel * fabs(fd)) + tol_abs);
    }
}

static void test_jacobian_range(void **s)
{
    (void)s;
    eskf_config_t c = test_cfg();
    const ins_state_t n = jac_nominal();
    check_jacobian(m_range, &c, &n, 1e-5, 1e-9);
    double h[MAT_N];
    double rho = 0;
    double ci = 0;
    assert_true(eskf_h_range(&c, &n, &rho, &ci, h));
    assert_true(rho > 3000.0 && rho < 6000.0);
    assert_true(ci > 0.3 && ci <= 1.0);
    /* a beam pointing up misses the datum */
    c.range_beam_b = vec3_make(0, 0, 1);
    ins_state_t up = n;
    up.q_mci_b = t_attitude(n.r_mci_m, n.r_mci_m);
    assert_false(eskf_h_range(&c, &up, &rho, &ci, h));
}

static void test_jacobian_beam(void **s)
{
    (void)s;
    eskf_config_t c = test_cfg();
    const ins_state_t n = jac_nominal();
    check_jacobian(m_beam, &c, &n, 1e-5, 1e-9);
    c.omega_moon_radps = 1e-3; /* large, so that the position column is significant */
    check_jacobian(m_beam, &c, &n, 1e-5, 1e-9);
    c.omega_moon_radps = 0.0;
    check_jacobian(m_beam, &c, &n, 1e-5, 1e-9);
    /* with the beam's scale factor: the geometric columns, and the scale column by differences */
    g_beam_sf = 3e-3;
    check_jacobian(m_beam_scaled, &c, &n, 1e-5, 1e-9);
    double hs[MAT_N];
    double hh[MAT_N];
    double m0 = 0;
    double m_p = 0;
    double m_m = 0;
    eskf_h_beam(&c, &n, c.beam_b[1], &m0, hh);
    eskf_h_beam_scaled(&c, &n, g_beam_sf, 1u, &m_p, hs);
    assert_near(m_p, (1.0 + g_beam_sf) * m0, 1e-12 * fabs(m0));
    eskf_h_beam_scaled(&c, &n, g_beam_sf + 1e-4, 1u, &m_p, hh);
    eskf_h_beam_scaled(&c, &n, g_beam_sf - 1e-4, 1u, &m_m, hh);
    assert_near(hs[ESKF_ISV + 1u], (m_p - m_m) / 2e-4, 1e-9 * fabs(m0));
    for (size_t i = 0; i < ESKF_BEAMS; i++) { /* the other beams' scale factors do not enter */
        assert_true((i == 1u) || (hs[ESKF_ISV + i] == 0.0));
    }
    /* docs/sensors.md sign: positive when moving along the beam, relative to the rotating ground */
    c.omega_moon_radps = 2.6617e-6;
    ins_state_t still = n;
    const vec3_t w = {0, 0, c.omega_moon_radps};
    still.v_mci_mps = t_cross(w, n.r_mci_m); /* at rest on the rotating ground */
    double h[MAT_N];
    double m = 1;
    eskf_h_beam(&c, &still, c.beam_b[0], &m, h);
    assert_near(m, 0.0, 1e-9);
    still.v_mci_mps = vec3_add(still.v_mci_mps, quat_rotate(still.q_mci_b, tu_scale(c.beam_b[0], 2.0)));
    eskf_h_beam(&c, &still, c.beam_b[0], &m, h);
    assert_near(m, 2.0, 1e-9);
}

static void test_jacobian_star(void **s)
{
    (void)s;
    const eskf_config_t c = test_cfg();
    const ins_state_t n = jac_nominal();
    g_q_star_meas = quat_mul(quat_from_rotvec(vec3_make(3e-5, -2e-5, 4e-5)), n.q_mci_b);
    for (g_star_axis = 0; g_star_axis < 3; g_star_axis++) {
        /* H = I drops the second-order term of log(exp(y) exp(-dtheta)), |y|/2 = 3e-5 here */
        check_jacobian(m_star, &c, &n, 1e-4, 4e-5);
    }
}

/* ------------------------------------------------------------------ a terminal descent bench */
typedef struct {
    truth_t t;
    eskf_config_t c;
    eskf_state_t st;
    eskf_input_t in;
} sim_t;

/* Vertical powered descent from 2 km at 30 m/s, decelerating at 0.6 m/s^2 (z_B up). */
static void sim_terminal(sim_t *s, uint64_t seed)
{
    s->c = test_cfg();
    const vec3_t up = tu_up_at(44.1, -19.5);
    const vec3_t r = tu_scale(up, R_DATUM + 2000.0);
    const vec3_t w = {0, 0, s->c.omega_moon_radps};
    truth_init(&s->t, seed, r, vec3_add(t_cross(w, r), tu_scale(up, -30.0)), up, &s->c);
    const eskf_init_t in = make_init(&s->t, &s->c);
    assert_true(eskf_init(&s->c, &s->st, &in));
}

static vec3_t terminal_cmd(const truth_t *t)
{
    const vec3_t up = tu_scale(t->r, 1.0 / tu_norm(t->r));
    return tu_scale(up, tu_norm(t_grav(t->r)) + 0.6);
}

/* Truth and measurements of the next step into s->in (the test may then corrupt them). */
static void sim_measure(sim_t *s) { t_step(&s->t, &s->c, terminal_cmd(&s->t), &s->in); }

static void sim_run(sim_t *s, int n)
{
    for (int i = 0; i < n; i++) {
        sim_measure(s);
        assert_true(eskf_step(&s->c, &s->st, &s->in));
    }
}

static double alt_err(const sim_t *s) { return tu_norm(s->st.nom.r_mci_m) - tu_norm(s->t.r); }

/* 1-sigma of the altitude: u^T P_rr u with u the local vertical. */
static double alt_sigma(const sim_t *s)
{
    const vec3_t u = tu_scale(s->st.nom.r_mci_m, 1.0 / tu_norm(s->st.nom.r_mci_m));
    const double uu[3] = {u.x, u.y, u.z};
    double v = 0;
    for (size_t i = 0; i < 3; i++) {
        for (size_t j = 0; j < 3; j++) {
            v += uu[i] * s->st.p.a[i][j] * uu[j];
        }
    }
    return sqrt(v);
}

static void test_gating_outlier_and_rim(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 11u);
    sim_run(&s, 500);
    const eskf_channel_t *rc = &s.st.ch[ESKF_CH_RANGE];
    assert_true((rc->status & ESKF_CS_FUSED) != 0u); /* good measurements are accepted */
    const uint32_t fused0 = rc->n_fused;
    assert_int_equal(rc->n_gated, 0);
    /* one outlier */
    sim_measure(&s);
    s.in.range.value += 100.0;
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    assert_true((rc->status & ESKF_CS_GATED) != 0u);
    assert_true((rc->status & ESKF_CS_FUSED) == 0u);
    assert_int_equal(rc->n_gated, 1);
    assert_true(rc->nis[0] > s.c.gate_chi2);
    sim_run(&s, 1);
    assert_true((rc->status & ESKF_CS_FUSED) != 0u);
    assert_int_equal(rc->consec_reject, 0);
    assert_int_equal(rc->n_fused, fused0 + 1u);
    /* a crater rim under the beam: 60 m shorter for 5 steps (0.1 s): refused, not excluded */
    for (int i = 0; i < 5; i++) {
        sim_measure(&s);
        s.in.range.value -= 60.0;
        assert_true(eskf_step(&s.c, &s.st, &s.in));
        assert_true((rc->status & ESKF_CS_GATED) != 0u);
    }
    assert_false(rc->excluded);
    assert_true(fabs(alt_err(&s)) < 3.0);
    sim_run(&s, 1);
    assert_true((rc->status & ESKF_CS_FUSED) != 0u);
}

static void test_range_step_excluded_and_readmitted(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 12u);
    sim_run(&s, 500);
    const eskf_channel_t *rc = &s.st.ch[ESKF_CH_RANGE];
    int fused_during = 0;
    for (int i = 0; i < 250; i++) { /* the sensor lies by +50 m for 5 s */
        sim_measure(&s);
        s.in.range.value += 50.0;
        assert_true(eskf_step(&s.c, &s.st, &s.in));
        fused_during += ((rc->status & ESKF_CS_FUSED) != 0u) ? 1 : 0;
        if (i >= (int)s.c.exclude_after) {
            assert_true((rc->status & ESKF_CS_EXCLUDED) != 0u);
        }
        assert_true(fabs(alt_err(&s)) < 5.0);
    }
    assert_int_equal(fused_during, 0);
    assert_int_equal(rc->n_exclusions, 1);
    assert_int_equal(rc->n_readmits, 0);
    int readmit_step = -1;
    for (int i = 0; i < 200 && readmit_step < 0; i++) { /* it tells the truth again */
        sim_run(&s, 1);
        readmit_step = (rc->n_readmits == 1u) ? i : -1;
    }
    assert_true(readmit_step >= (int)s.c.readmit_after - 1);
    assert_true(readmit_step < 60);
    assert_false(rc->excluded);
    sim_run(&s, 10);
    assert_true((rc->status & ESKF_CS_FUSED) != 0u);
    assert_true(fabs(alt_err(&s)) < 3.0 * alt_sigma(&s));
}

static void test_stuck_beam_excluded_and_readmitted(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 13u);
    sim_run(&s, 500);
    const eskf_channel_t *bc = &s.st.ch[ESKF_CH_BEAM0];
    sim_measure(&s);
    const double frozen = s.in.beam[0].value;
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    int stuck_at = -1;
    for (int i = 0; i < 250; i++) { /* beam 0 repeats one value while the vehicle decelerates */
        sim_measure(&s);
        s.in.beam[0].value = frozen;
        assert_true(eskf_step(&s.c, &s.st, &s.in));
        if (stuck_at < 0 && bc->stuck) {
            stuck_at = i;
        }
        if (stuck_at >= 0) {
            assert_true((bc->status & (ESKF_CS_STUCK | ESKF_CS_EXCLUDED)) == (ESKF_CS_STUCK | ESKF_CS_EXCLUDED));
            assert_true((bc->status & ESKF_CS_FUSED) == 0u);
        }
    }
    assert_true(stuck_at >= (int)s.c.stuck_after - 2 && stuck_at < 60);
    assert_int_equal(bc->n_exclusions, 1);
    sim_run(&s, 1); /* it moves again: no longer stuck, still excluded until it agrees */
    assert_false(bc->stuck);
    assert_true(bc->excluded);
    sim_run(&s, (int)s.c.readmit_after + 5);
    assert_false(bc->excluded);
    assert_int_equal(bc->n_readmits, 1);
    assert_true((bc->status & ESKF_CS_FUSED) != 0u);
    /* the other beams were never affected */
    assert_int_equal(s.st.ch[ESKF_CH_BEAM0 + 1u].n_exclusions, 0);
}

static void test_stale_and_out_of_order(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 14u);
    sim_run(&s, 100);
    eskf_channel_t *rc = &s.st.ch[ESKF_CH_RANGE];
    const double t_last = rc->last_t_s;
    sim_measure(&s);
    s.in.range.t_s -= 0.5; /* stale */
    s.in.beam[2].t_s = t_last - 0.02; /* older than the last one (and not stale): out of order */
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    assert_true((rc->status & ESKF_CS_STALE) != 0u);
    assert_int_equal(rc->n_stale, 1);
    assert_true((s.st.ch[ESKF_CH_BEAM0 + 2u].status & ESKF_CS_ORDER) != 0u);
    const double t_prev = s.in.t_s;
    sim_measure(&s);
    s.in.range.t_s = rc->last_t_s; /* a repeat of the last time tag */
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    assert_true((rc->status & ESKF_CS_ORDER) != 0u);
    sim_measure(&s);
    s.in.range.t_s += 0.1; /* from the future */
    s.in.star_valid = true;
    s.in.star_t_s = t_prev - 0.3; /* stale star */
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    assert_true((rc->status & ESKF_CS_ORDER) != 0u);
    assert_int_equal(rc->n_order, 2);
    assert_true((s.st.ch[ESKF_CH_STAR].status & ESKF_CS_STALE) != 0u);
    /* a measurement 40 ms old (inside max_age) is accepted, compared at its own time */
    sim_measure(&s);
    const eskf_input_t late = s.in;
    sim_measure(&s);
    const eskf_input_t mid = s.in;
    sim_measure(&s);
    eskf_input_t now = s.in;
    now.range = late.range;
    now.dv_b_mps = vec3_add(vec3_add(late.dv_b_mps, mid.dv_b_mps), now.dv_b_mps);
    now.dtheta_b_rad = vec3_add(vec3_add(late.dtheta_b_rad, mid.dtheta_b_rad), now.dtheta_b_rad);
    assert_true(eskf_step(&s.c, &s.st, &now)); /* two IMU steps skipped: dt 0.06 s */
    assert_true((rc->status & ESKF_CS_FUSED) != 0u);
    assert_true(rc->nis[0] < 9.0);
    /* the IMU: an invalid sample is replaced by the last good one; a repeated time is refused */
    sim_measure(&s);
    s.in.imu_valid = false;
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    assert_true((s.st.status & ESKF_FS_IMU_HELD) != 0u);
    assert_int_equal(s.st.n_imu_held, 1);
    assert_false(eskf_step(&s.c, &s.st, &s.in));
    assert_true((s.st.status & ESKF_FS_TIME) != 0u);
    eskf_hk_t hk;
    eskf_hk(&s.st, &hk);
    assert_int_equal(hk.n_time_refused, 1);
    assert_int_equal(hk.ch[ESKF_CH_RANGE].n_stale, 1);
    assert_near(hk.p_diag[4], s.st.p.a[4][4], 0);
}

/* Cost probes: `valgrind --tool=callgrind --toggle-collect=cost_probe_step build/tests/unit/test_eskf`
 * counts exactly one flight step with every sensor valid and fused (docs/navigation.md). */
__attribute__((noinline)) static bool cost_probe_step(sim_t *s) { return eskf_step(&s->c, &s->st, &s->in); }

__attribute__((noinline)) static bool cost_probe_propagate(sim_t *s)
{
    return eskf_propagate(&s->c, &s->st, s->in.t_s, s->in.dv_b_mps, s->in.dtheta_b_rad, true);
}

static void test_all_sensors_step(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 15u);
    sim_run(&s, 499);
    sim_measure(&s); /* step 500: a star tracker step too */
    assert_true(s.in.star_valid && s.in.range.valid);
    assert_true(cost_probe_step(&s));
    for (size_t c = 0; c < ESKF_CHANNELS; c++) {
        assert_true((s.st.ch[c].status & ESKF_CS_FUSED) != 0u);
    }
    sim_measure(&s);
    assert_true(cost_probe_propagate(&s));
}


/* The covariance propagation accumulated over IMU steps (nav_filter's cov_every): one step is
 * eskf_propagate bit for bit; two steps give the same nominal state and the covariance to first
 * order in dt (the neglected products F2 F1 dt^2 are below 1e-6 of the correlation scale). */
static void test_cov_accumulated(void **st)
{
    (void)st;
    sim_t a;
    sim_terminal(&a, 16u);
    sim_run(&a, 300);
    sim_t b = a;
    sim_measure(&a);
    sim_measure(&b);
    assert_true(eskf_propagate(&a.c, &a.st, a.in.t_s, a.in.dv_b_mps, a.in.dtheta_b_rad, true));
    assert_true(eskf_propagate_nominal(&b.c, &b.st, b.in.t_s, b.in.dv_b_mps, b.in.dtheta_b_rad, true));
    assert_int_equal(b.st.acc.n, 1);
    eskf_propagate_cov(&b.c, &b.st);
    assert_int_equal(b.st.acc.n, 0);
    assert_memory_equal(&a.st.p, &b.st.p, sizeof a.st.p);
    for (int k = 0; k < 2; k++) {
        sim_measure(&a);
        sim_measure(&b);
        assert_true(eskf_propagate(&a.c, &a.st, a.in.t_s, a.in.dv_b_mps, a.in.dtheta_b_rad, true));
        assert_true(eskf_propagate_nominal(&b.c, &b.st, b.in.t_s, b.in.dv_b_mps, b.in.dtheta_b_rad, true));
    }
    assert_memory_equal(&a.st.nom, &b.st.nom, sizeof a.st.nom);
    assert_int_equal(b.st.acc.n, 2);
    eskf_propagate_cov(&b.c, &b.st);
    double worst = 0.0;
    for (size_t i = 0; i < MAT_N; i++) {
        for (size_t j = 0; j < MAT_N; j++) {
            const double scale = sqrt(a.st.p.a[i][i] * a.st.p.a[j][j]);
            worst = fmax(worst, fabs(a.st.p.a[i][j] - b.st.p.a[i][j]) / scale);
            assert_true(b.st.p.a[i][j] == b.st.p.a[j][i]);
        }
    }
    print_message("two accumulated steps: largest covariance difference %.2e of sqrt(P_ii P_jj)\n", worst);
    assert_true(worst < 1e-6);
    assert_cov_healthy(&b.st.p);
    eskf_propagate_cov(&b.c, &b.st); /* nothing accumulated: nothing changes */
    sim_t c = b;
    eskf_propagate_cov(&c.c, &c.st);
    assert_memory_equal(&c.st.p, &b.st.p, sizeof c.st.p);
}

/* ------------------------------------------------------------------ the fault cases of issue 12 */
/* Each fault on the terminal descent bench, with its expected outcome: excluded or refused where it
 * lies, visible in the housekeeping counters, the estimate's errors bounded by its own sigmas. */

/* |estimate - truth| < k sigma on every position, velocity, attitude and beam scale component. */
static void assert_errors_within(const sim_t *s, double k)
{
    double e[MAT_N];
    err_state(&s->st, &s->t, e);
    for (size_t i = 0; i < MAT_N; i++) {
        if ((i < ESKF_IBA) || (i >= ESKF_ISV)) {
            assert_true(fabs(e[i]) < k * sqrt(s->st.p.a[i][i]));
        }
    }
}

static double vel_err(const sim_t *s) { return tu_norm(vec3_sub(s->st.nom.v_mci_mps, s->t.v)); }

static void test_fault_range_dropout_10s(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 21u);
    sim_run(&s, 500);
    const eskf_channel_t *rc = &s.st.ch[ESKF_CH_RANGE];
    const uint32_t fused0 = rc->n_fused;
    const double sig0 = alt_sigma(&s);
    for (int i = 0; i < 500; i++) { /* no range for 10 s: the measurement is absent, not refused */
        sim_measure(&s);
        s.in.range.valid = false;
        assert_true(eskf_step(&s.c, &s.st, &s.in));
        assert_int_equal(rc->status, 0u);
        assert_errors_within(&s, 4.0);
    }
    eskf_hk_t hk;
    eskf_hk(&s.st, &hk);
    assert_int_equal(hk.ch[ESKF_CH_RANGE].n_fused, fused0); /* visible: the count stood still */
    assert_int_equal(hk.ch[ESKF_CH_RANGE].n_gated, 0);
    assert_int_equal(hk.ch[ESKF_CH_RANGE].n_exclusions, 0);
    /* the altitude drifts on the velocimeter-aided inertial solution: its sigma grows, and bounds it */
    assert_true(alt_sigma(&s) > sig0);
    assert_true(alt_sigma(&s) < 1.0);
    sim_run(&s, 1); /* back: fused at once (no exclusion to recover from) */
    assert_true((rc->status & ESKF_CS_FUSED) != 0u);
    sim_run(&s, 50);
    assert_true(fabs(alt_err(&s)) < 3.0 * alt_sigma(&s));
}

static void test_fault_velocimeter_beam_lost(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 22u);
    sim_run(&s, 500);
    const uint32_t fused2 = s.st.ch[ESKF_CH_BEAM0 + 2u].n_fused;
    const uint32_t fused0 = s.st.ch[ESKF_CH_BEAM0].n_fused;
    for (int i = 0; i < 1000; i++) { /* beam 2 lost (invalid) for the rest of the descent: 20 s */
        sim_measure(&s);
        s.in.beam[2].valid = false;
        assert_true(eskf_step(&s.c, &s.st, &s.in));
        assert_errors_within(&s, 4.0);
    }
    eskf_hk_t hk;
    eskf_hk(&s.st, &hk);
    assert_int_equal(hk.ch[ESKF_CH_BEAM0 + 2u].n_fused, fused2);
    assert_int_equal(hk.ch[ESKF_CH_BEAM0 + 2u].status, 0u);
    assert_int_equal(hk.ch[ESKF_CH_BEAM0].n_fused, fused0 + 1000u); /* the other three carry on */
    for (size_t c = 0; c < ESKF_CHANNELS; c++) {
        assert_int_equal(hk.ch[c].n_exclusions, 0);
    }
    /* three beams still see the whole velocity: the error stays at the centimetre per second level */
    assert_true(vel_err(&s) < 0.03);
    assert_true(sqrt(hk.p_diag[ESKF_IV] + hk.p_diag[ESKF_IV + 1u] + hk.p_diag[ESKF_IV + 2u]) < 0.03);
}

static void test_fault_star_outage_30s(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 23u);
    sim_run(&s, 300);
    const eskf_channel_t *sc = &s.st.ch[ESKF_CH_STAR];
    const uint32_t fused0 = sc->n_fused;
    const double sth0 = sqrt(s.st.p.a[ESKF_ITH][ESKF_ITH]);
    for (int i = 0; i < 1500; i++) { /* no star tracker for 30 s: the gyros hold the attitude */
        sim_measure(&s);
        s.in.star_valid = false;
        assert_true(eskf_step(&s.c, &s.st, &s.in));
        assert_errors_within(&s, 4.0);
    }
    assert_int_equal(sc->n_fused, fused0);
    const double sth = sqrt(s.st.p.a[ESKF_ITH][ESKF_ITH]);
    assert_true(sth > sth0);
    assert_true(sth < 1e-4); /* ARW and gyro bias over 30 s: a few arcsec more */
    int back = -1;
    for (int i = 0; i < 20 && back < 0; i++) { /* the next 5 Hz sample is fused, not gated */
        sim_run(&s, 1);
        back = ((sc->status & ESKF_CS_FUSED) != 0u) ? i : -1;
    }
    assert_true(back >= 0);
    assert_int_equal(sc->n_gated, 0);
    assert_int_equal(sc->n_exclusions, 0);
}

static void test_fault_imu_spike(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 24u);
    sim_run(&s, 500);
    /* an implausible spike (5 m/s in one 20 ms sample): refused, the previous sample is held */
    sim_measure(&s);
    s.in.dv_b_mps.x += 5.0;
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    assert_true((s.st.status & ESKF_FS_IMU_HELD) != 0u);
    assert_int_equal(s.st.n_imu_held, 1);
    assert_true(vel_err(&s) < 0.05);
    sim_run(&s, 1);
    assert_true((s.st.status & ESKF_FS_IMU_HELD) == 0u);
    /* a plausible spike (0.45 m/s along the thrust axis, under the 0.5 m/s check): integrated; every
     * beam sees it at once, outside its gate, so the velocity covariance is widened (housekeeping:
     * ESKF_FS_VEL_WIDENED, n_vel_widened) and the next step's beams correct it, none excluded */
    sim_measure(&s);
    s.in.dv_b_mps.z += 0.45;
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    assert_int_equal(s.st.n_imu_held, 1);
    assert_true((s.st.status & ESKF_FS_VEL_WIDENED) != 0u);
    assert_int_equal(s.st.n_vel_widened, 1);
    assert_true(vel_err(&s) > 0.3);
    sim_run(&s, 5);
    assert_true(vel_err(&s) < 0.2); /* a tenth of a second later: less than half the step */
    sim_run(&s, 495);
    assert_true(vel_err(&s) < 0.03); /* 10 s later */
    assert_int_equal(s.st.n_vel_widened, 1);
    assert_errors_within(&s, 4.0);
    for (size_t c = 0; c < ESKF_CHANNELS; c++) {
        assert_int_equal(s.st.ch[c].n_exclusions, 0);
    }
}

/* The velocity 1-sigma after 500 good steps and 150 with the IMU invalid, and the worst error ratio. */
static double imu_outage_sigma(double hold_frac, sim_t *s)
{
    sim_terminal(s, 25u);
    s->c.imu_hold_sigma_frac = hold_frac;
    sim_run(s, 500);
    for (int i = 0; i < 150; i++) {
        sim_measure(s);
        s->in.imu_valid = false;
        assert_true(eskf_step(&s->c, &s->st, &s->in));
        assert_true((s->st.status & ESKF_FS_IMU_HELD) != 0u);
    }
    assert_int_equal(s->st.imu_held_run, 150);
    return sqrt(s->st.p.a[ESKF_IV][ESKF_IV]);
}

static void test_fault_imu_outage_3s(void **st)
{
    (void)st;
    sim_t s;
    /* 3 s without the IMU (every sample invalid, the other sensors measuring): the filter flies the
     * last good sample, and its velocity covariance grows as that sample's error (linearly in time);
     * with the growth switched off it stays that of a measured IMU */
    const double sv_off = imu_outage_sigma(0.0, &s);
    const double sv = imu_outage_sigma(0.5, &s);
    assert_true(sv > 2.0 * sv_off);
    assert_errors_within(&s, 4.0);
    sim_run(&s, 1);
    assert_int_equal(s.st.imu_held_run, 0);
    sim_run(&s, 499);
    assert_true(vel_err(&s) < 0.05); /* 10 s after the IMU is back */
    assert_errors_within(&s, 4.0);
}

static void test_fault_lying_range_50m_step(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 25u);
    sim_run(&s, 500);
    const eskf_channel_t *rc = &s.st.ch[ESKF_CH_RANGE];
    const uint32_t fused0 = rc->n_fused;
    for (int i = 0; i < 1500; i++) { /* from now on it reads 50 m long, to the end (30 s) */
        sim_measure(&s);
        s.in.range.value += 50.0;
        assert_true(eskf_step(&s.c, &s.st, &s.in));
        if (i >= (int)s.c.exclude_after) {
            assert_true((rc->status & ESKF_CS_EXCLUDED) != 0u);
        }
        assert_true(fabs(alt_err(&s)) < 1.0);
        assert_errors_within(&s, 4.0);
    }
    eskf_hk_t hk;
    eskf_hk(&s.st, &hk);
    assert_int_equal(hk.ch[ESKF_CH_RANGE].n_fused, fused0);     /* never fused */
    assert_int_equal(hk.ch[ESKF_CH_RANGE].n_exclusions, 1);     /* excluded once, */
    assert_int_equal(hk.ch[ESKF_CH_RANGE].n_readmits, 0);       /* never re-admitted */
    assert_int_equal(hk.ch[ESKF_CH_RANGE].n_gated, 1500u);
    assert_true(hk.ch[ESKF_CH_RANGE].excluded);
}

/* ------------------------------------------------------------------ a full powered descent */
#define DESCENT_S 600.0

/* The test's own guidance of the truth: null the ground-relative horizontal velocity by the end,
 * follow a smooth altitude profile 15 km -> 100 m (zero rate at both ends). */
static vec3_t descent_cmd(const truth_t *t, const eskf_config_t *c)
{
    const vec3_t up = tu_scale(t->r, 1.0 / tu_norm(t->r));
    const vec3_t w = {0, 0, c->omega_moon_radps};
    const vec3_t v_rel = vec3_sub(t->v, t_cross(w, t->r));
    const double hdot = tu_dot(v_rel, up);
    const vec3_t vh = vec3_sub(v_rel, tu_scale(up, hdot));
    const double tau = fmin(t->t / DESCENT_S, 1.0);
    const double dh = 14900.0;
    const double h_ref = 100.0 + dh * (1.0 - 3.0 * tau * tau + 2.0 * tau * tau * tau);
    const double hdot_ref = dh * (-6.0 * tau + 6.0 * tau * tau) / DESCENT_S;
    const double h = tu_norm(t->r) - R_DATUM;
    const double vh_in = tu_norm(vec3_sub(t->v, tu_scale(up, tu_dot(t->v, up))));
    const double a_up = tu_norm(t_grav(t->r)) - vh_in * vh_in / tu_norm(t->r) + 0.01 * (h_ref - h) +
                        0.3 * (hdot_ref - hdot);
    const vec3_t a_h = tu_scale(vh, -1.0 / (DESCENT_S - t->t + 20.0));
    return vec3_add(a_h, tu_scale(up, a_up));
}

typedef struct {
    double nees_mean;
    double frac_out;     /* fraction of (step, component) outside 3 sigma, r v theta */
    int steps;
    double final_alt_err_m;
} descent_result_t;

static void descent_start(sim_t *s, uint64_t seed)
{
    s->c = test_cfg();
    s->c.terrain_sigma_m = 0.0; /* the truth's terrain is the datum itself */
    s->c.terrain_sigma_frac = 0.0;
    const double rp = R_DATUM + 15000.0;
    const double vp = sqrt(TEST_MOON_GM * (2.0 / rp - 1.0 / (rp + 42500.0)));
    const double inc = tu_deg2rad(30.0);
    truth_t t0;
    truth_init(&t0, seed, vec3_make(rp, 0, 0), vec3_make(0, vp * cos(inc), vp * sin(inc)), vec3_make(1, 0, 0), &s->c);
    const vec3_t d = descent_cmd(&t0, &s->c);
    truth_init(&s->t, seed, t0.r, t0.v, d, &s->c);
    const eskf_init_t in = make_init(&s->t, &s->c);
    assert_true(eskf_init(&s->c, &s->st, &in));
}

static void descent_run(sim_t *s, double t_end, descent_result_t *res)
{
    double nees_sum = 0;
    long out = 0;
    int n = 0;
    while (s->t.t < t_end - 1e-9) {
        t_step(&s->t, &s->c, descent_cmd(&s->t, &s->c), &s->in);
        assert_true(eskf_step(&s->c, &s->st, &s->in));
        double e[MAT_N];
        err_state(&s->st, &s->t, e);
        nees_sum += nees(&s->st.p, e);
        for (size_t i = 0; i < 9; i++) {
            out += (fabs(e[i]) > 3.0 * sqrt(s->st.p.a[i][i])) ? 1 : 0;
        }
        n++;
    }
    assert_int_equal(s->st.status & ESKF_FS_COV_BAD, 0);
    res->nees_mean = nees_sum / n;
    res->frac_out = (double)out / (9.0 * n);
    res->steps = n;
    res->final_alt_err_m = alt_err(s);
}

/* Wilson-Hilferty quantile of chi-square with k dof at the standard normal quantile z. */
static double chi2_q(double k, double z)
{
    const double a = 2.0 / (9.0 * k);
    return k * pow(1.0 - a + z * sqrt(a), 3.0);
}

static void test_full_descent_consistent(void **st)
{
    (void)st;
    enum { RUNS = 3 };
    double nees_all = 0;
    for (uint64_t run = 0; run < RUNS; run++) {
        sim_t s;
        descent_start(&s, 1000u + run);
        descent_result_t r;
        descent_run(&s, DESCENT_S, &r);
        print_message("descent seed %u: %d steps, NEES mean %.2f (20 states), outside 3-sigma %.3f %%, "
                      "final alt err %.3f m (1-sigma %.3f), final alt %.0f m, ground speed %.1f m/s\n",
                      (unsigned)(1000u + run), r.steps, r.nees_mean, 100.0 * r.frac_out, r.final_alt_err_m,
                      alt_sigma(&s), tu_norm(s.t.r) - R_DATUM, tu_norm(s.t.v));
        /* the accelerometer z scale factor (truth 100 ppm): within 3 sigma, its sigma below the 100 ppm prior
         * (weakly observable on this test's descent: ~85 ppm at the end) */
        print_message("  accel z scale factor %.1f ppm (truth 100, 1-sigma %.1f ppm)\n", 1e6 * s.st.accel_sfz,
                      1e6 * sqrt(s.st.p.a[ESKF_ISA][ESKF_ISA]));
        assert_true(fabs(s.st.accel_sfz - s.t.sf) < 3.0 * sqrt(s.st.p.a[ESKF_ISA][ESKF_ISA]));
        assert_true(sqrt(s.st.p.a[ESKF_ISA][ESKF_ISA]) < 0.95 * s.c.accel_sfz_sigma0);
        assert_int_equal(r.steps, 30000);
        assert_true(r.frac_out < 0.02);
        assert_cov_healthy(&s.st.p);
        /* every sensor was used, none excluded on good data */
        for (size_t c = 0; c < ESKF_CHANNELS; c++) {
            assert_true(s.st.ch[c].n_fused > 100u);
            assert_int_equal(s.st.ch[c].n_exclusions, 0);
        }
        nees_all += r.nees_mean;
    }
    /* Each run's time-averaged NEES counted as one chi-square(MAT_N) sample: a conservative band. */
    const double lo = chi2_q((double)MAT_N * RUNS, -1.96) / RUNS;
    const double hi = chi2_q((double)MAT_N * RUNS, 1.96) / RUNS;
    print_message("NEES mean over %d runs %.2f, 95 %% band [%.2f, %.2f]\n", RUNS, nees_all / RUNS, lo, hi);
    assert_true(nees_all / RUNS > lo);
    assert_true(nees_all / RUNS < hi);
}

static void test_reset_mid_run(void **st)
{
    (void)st;
    sim_t s;
    descent_start(&s, 77u);
    descent_result_t r;
    descent_run(&s, 200.0, &r);
    assert_true(s.st.ch[ESKF_CH_STAR].n_fused > 0u);
    const eskf_init_t in = make_init(&s.t, &s.c);
    assert_true(eskf_reset(&s.c, &s.st, &in));
    assert_int_equal(s.st.n_resets, 1);
    for (size_t c = 0; c < ESKF_CHANNELS; c++) {
        assert_int_equal(s.st.ch[c].n_fused, 0);
        assert_false(s.st.ch[c].has_last);
    }
    assert_near(s.st.p.a[0][0], 900.0, 0);
    assert_near(s.st.nom.ba_b_mps2.x, 0.0, 0);
    assert_near(s.st.nom.t_s, s.t.t, 0);
    descent_run(&s, 400.0, &r);
    assert_true(r.frac_out < 0.02);
    assert_cov_healthy(&s.st.p);
    double e[MAT_N];
    err_state(&s.st, &s.t, e);
    for (size_t i = 0; i < 9; i++) {
        assert_true(fabs(e[i]) < 4.0 * sqrt(s.st.p.a[i][i]));
    }
    /* a reset with a bad covariance is refused and leaves the filter uninitialised */
    eskf_init_t bad = in;
    bad.p0_rv[0][0] = -1.0;
    assert_false(eskf_reset(&s.c, &s.st, &bad));
    assert_int_equal(s.st.n_resets, 2);
    assert_false(eskf_step(&s.c, &s.st, &s.in));
}

static void test_config_and_init_refusals(void **st)
{
    (void)st;
    eskf_config_t c = test_cfg();
    assert_true(eskf_config_validate(&c));
    eskf_config_t b = c;
    b.vrw_mps_rts = NAN;
    assert_false(eskf_config_validate(&b));
    b = c;
    b.beam_b[3] = vec3_make(0, 0, 2);
    assert_false(eskf_config_validate(&b));
    b = c;
    b.range_max_m = 0.5;
    assert_false(eskf_config_validate(&b));
    b = c;
    b.exclude_after = 0;
    assert_false(eskf_config_validate(&b));
    b = c;
    b.omega_moon_radps = 0.0; /* allowed */
    assert_true(eskf_config_validate(&b));
    truth_t t;
    truth_init(&t, 5u, vec3_make(R_DATUM + 1000, 0, 0), vec3_make(0, 0, 0), vec3_make(0, 0, 1), &c);
    eskf_init_t in = make_init(&t, &c);
    eskf_state_t s;
    assert_true(eskf_init(&c, &s, &in));
    assert_true((s.status & ESKF_FS_INIT) != 0u);
    eskf_init_t bad = in;
    bad.q0_mci_b = quat_make(0, 0, 0, 0);
    assert_false(eskf_init(&c, &s, &bad));
    assert_false(eskf_propagate(&c, &s, in.t_s + DT, vec3_make(0, 0, 0), vec3_make(0, 0, 0), true));
    bad = in;
    bad.p0_rv[0][1] = 1.0; /* not symmetric */
    assert_false(eskf_init(&c, &s, &bad));
    bad = in;
    bad.r0_mci_m.x = INFINITY;
    assert_false(eskf_init(&c, &s, &bad));
    b = c;
    b.gate_chi2 = -1.0;
    assert_false(eskf_init(&b, &s, &in));
    /* an out-of-range beam index is ignored */
    assert_true(eskf_init(&c, &s, &in));
    eskf_scalar_t m = {1.0, in.t_s, true};
    assert_false(eskf_update_beam(&c, &s, ESKF_BEAMS, &m));
}

static void test_config_every_field_checked(void **st)
{
    (void)st;
    const eskf_config_t c = test_cfg();
    eskf_config_t b = c;
    double *must_pos[] = {&b.gm_m3ps2, &b.datum_radius_m, &b.dt_max_s, &b.vrw_mps_rts, &b.arw_rad_rts,
                          &b.ba_rw_mps2_rts, &b.bg_rw_radps_rts, &b.ba_sigma0_mps2, &b.bg_sigma0_radps,
                          &b.imu_dv_max_mps, &b.imu_dth_max_rad, &b.star_sigma_rad, &b.range_sigma_m,
                          &b.range_max_m, &b.range_incidence_max_rad, &b.vel_sigma_mps, &b.gate_chi2,
                          &b.max_age_s, &b.vel_scale_sigma_frac, &b.vel_jump_gain, &b.accel_sfz_sigma0};
    double *must_nonneg[] = {&b.accel_sf_frac, &b.accel_sf_tau_s, &b.range_sigma_frac, &b.range_bias_sigma_m,
                             &b.terrain_sigma_m, &b.terrain_sigma_frac, &b.range_min_m, &b.vel_sigma_frac,
                             &b.stuck_tol, &b.stuck_change_sigma, &b.omega_moon_radps};
    for (size_t i = 0; i < sizeof must_pos / sizeof must_pos[0]; i++) {
        const double keep = *must_pos[i];
        *must_pos[i] = NAN;
        assert_false(eskf_config_validate(&b));
        *must_pos[i] = 0.0;
        assert_false(eskf_config_validate(&b));
        *must_pos[i] = keep;
        assert_true(eskf_config_validate(&b));
    }
    for (size_t i = 0; i < sizeof must_nonneg / sizeof must_nonneg[0]; i++) {
        const double keep = *must_nonneg[i];
        *must_nonneg[i] = INFINITY;
        assert_false(eskf_config_validate(&b));
        *must_nonneg[i] = (must_nonneg[i] == &b.omega_moon_radps) ? -1e-3 : -1.0; /* a retrograde spin is allowed */
        assert_true(eskf_config_validate(&b) == (must_nonneg[i] == &b.omega_moon_radps));
        *must_nonneg[i] = keep;
    }
    b.range_incidence_max_rad = 1.6; /* beyond grazing */
    assert_false(eskf_config_validate(&b));
    b = c;
    b.range_beam_b = vec3_make(0, 0, 0);
    assert_false(eskf_config_validate(&b));
    b = c;
    b.readmit_after = 0;
    assert_false(eskf_config_validate(&b));
    b = c;
    b.stuck_after = 1;
    assert_false(eskf_config_validate(&b));
    b = c;
    b.vel_jump_beams = 1; /* one beam alone must not widen the velocity (a lying beam is excluded) */
    assert_false(eskf_config_validate(&b));
}

static void test_bad_measurements_refused(void **st)
{
    (void)st;
    sim_t s;
    sim_terminal(&s, 16u);
    sim_run(&s, 50);
    const eskf_channel_t *rc = &s.st.ch[ESKF_CH_RANGE];
    const double values[] = {NAN, INFINITY, 0.5, 25000.0}; /* not finite, below min, above max */
    for (size_t i = 0; i < 4; i++) {
        sim_measure(&s);
        s.in.range.value = values[i];
        s.in.beam[1].value = (i < 2) ? values[i] : 2e4;
        s.in.star_valid = true;
        s.in.star_q_mci_b = quat_make(0, 0, 0, 0);
        assert_true(eskf_step(&s.c, &s.st, &s.in));
        assert_true((rc->status & ESKF_CS_GEOMETRY) != 0u);
        assert_true((s.st.ch[ESKF_CH_BEAM0 + 1u].status & ESKF_CS_GEOMETRY) != 0u);
        assert_true((s.st.ch[ESKF_CH_STAR].status & ESKF_CS_GEOMETRY) != 0u);
    }
    assert_int_equal(rc->n_geometry, 4);
    /* a time tag that is not a number */
    sim_measure(&s);
    s.in.range.t_s = NAN;
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    assert_true((rc->status & ESKF_CS_ORDER) != 0u);
    /* implausible IMU samples are replaced by the last good one */
    const vec3_t bad_dv[] = {{NAN, 0, 0}, {0, 0, 1.0}};
    for (size_t i = 0; i < 2; i++) {
        sim_measure(&s);
        s.in.dv_b_mps = bad_dv[i];
        s.in.dtheta_b_rad = (i == 0) ? s.in.dtheta_b_rad : vec3_make(0.05, 0, 0);
        assert_true(eskf_step(&s.c, &s.st, &s.in));
        assert_true((s.st.status & ESKF_FS_IMU_HELD) != 0u);
    }
    assert_int_equal(s.st.n_imu_held, 2);
    /* a grazing beam (incidence beyond the limit) is refused: tilt the estimate until the beam is
     * 10 deg below the horizontal */
    sim_measure(&s);
    assert_true(eskf_propagate(&s.c, &s.st, s.in.t_s, s.in.dv_b_mps, s.in.dtheta_b_rad, true));
    s.st.nom.q_mci_b = quat_mul(quat_from_rotvec(tu_scale(t_cross(tu_scale(s.st.nom.r_mci_m, 1.0 / tu_norm(s.st.nom.r_mci_m)),
                                                                  quat_rotate(s.st.nom.q_mci_b, s.c.range_beam_b)),
                                                          -tu_deg2rad(35.0) / sin(tu_deg2rad(45.0)))),
                                s.st.nom.q_mci_b);
    double h[MAT_N];
    double rho = 0;
    double ci = 1;
    assert_true(eskf_h_range(&s.c, &s.st.nom, &rho, &ci, h)); /* it hits the datum, at about 80 deg */
    assert_true(ci < cos(s.c.range_incidence_max_rad));
    assert_true(ci > 0.0);
    const eskf_scalar_t m = {2500.0, s.st.nom.t_s, true};
    const uint32_t geo0 = rc->n_geometry;
    assert_false(eskf_update_range(&s.c, &s.st, &m));
    assert_int_equal(rc->n_geometry, geo0 + 1u);
    /* a corrupted covariance: the scalar is refused as numeric, the filter flags the covariance */
    sim_measure(&s);
    s.st.p.a[0][0] = NAN;
    assert_true(eskf_step(&s.c, &s.st, &s.in));
    assert_true((s.st.status & ESKF_FS_COV_BAD) != 0u);
    assert_true((s.st.ch[ESKF_CH_BEAM0].status & ESKF_CS_NUMERIC) != 0u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_jacobian_range),
        cmocka_unit_test(test_jacobian_beam),
        cmocka_unit_test(test_jacobian_star),
        cmocka_unit_test(test_gating_outlier_and_rim),
        cmocka_unit_test(test_range_step_excluded_and_readmitted),
        cmocka_unit_test(test_stuck_beam_excluded_and_readmitted),
        cmocka_unit_test(test_fault_range_dropout_10s),
        cmocka_unit_test(test_fault_velocimeter_beam_lost),
        cmocka_unit_test(test_fault_star_outage_30s),
        cmocka_unit_test(test_fault_imu_spike),
        cmocka_unit_test(test_fault_imu_outage_3s),
        cmocka_unit_test(test_fault_lying_range_50m_step),
        cmocka_unit_test(test_stale_and_out_of_order),
        cmocka_unit_test(test_all_sensors_step),
        cmocka_unit_test(test_cov_accumulated),
        cmocka_unit_test(test_config_and_init_refusals),
        cmocka_unit_test(test_config_every_field_checked),
        cmocka_unit_test(test_bad_measurements_refused),
        cmocka_unit_test(test_reset_mid_run),
        cmocka_unit_test(test_full_descent_consistent),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
