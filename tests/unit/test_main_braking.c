/** Unit tests of fsw/main_braking: the scheduled angle, its closed-loop correction, the terminal
 *  segment (its time to the gate against an independent integration of the dynamics). */
#include "test_util.h"

#include "fsw/main_braking.h"
#include "fsw/fsw.h"

#define ROW 50u /* a breakpoint well above the terminal speed (250 m/s) */
#define MASS 2000.0

static braking_config_t cfg(void)
{
    fsw_config_t c;
    fsw_config_default(&c);
    return c.braking;
}

/** On the reference at the default table's breakpoint `row`: up = +x, horizontal velocity along +y. */
static braking_input_t on_ref(uint32_t row)
{
    const btable_row_t *r = &btable_default.rows[row];
    braking_input_t in;
    in.alt_m = r->alt_m;
    in.vz_mps = r->vz_mps;
    in.speed_mps = r->speed_mps;
    in.up_mci = vec3_make(1.0, 0.0, 0.0);
    in.vh_mci_mps = vec3_make(0.0, sqrt((r->speed_mps * r->speed_mps) - (r->vz_mps * r->vz_mps)), 0.0);
    in.radius_m = TEST_MOON_RADIUS_M + r->alt_m;
    in.mass_kg = MASS;
    in.gravity_mps2 = 1.62;
    in.hump_m = 0.0;
    in.lat_acc_mci_mps2 = vec3_make(0.0, 0.0, 0.0);
    return in;
}

static void test_on_reference(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    const braking_input_t in = on_ref(ROW);
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out));
    const double p = btable_default.rows[ROW].pitch_deg;
    assert_near(out.thrust_N, c.thrust_N, 0.0);
    assert_near(out.thrust_N, 7500.0, 0.0);
    assert_near(tu_norm(out.dir_mci), 1.0, 1e-14);
    assert_near(out.pitch_deg, p, 1e-9);
    assert_near(out.pitch_nom_deg, p, 1e-9);
    assert_near(out.alt_ref_m, in.alt_m, 1e-9);
    assert_near(out.vz_ref_mps, in.vz_mps, 1e-12);
    /* direction = -y cos(p) + x sin(p): opposes the horizontal velocity, raised by p */
    assert_vec_near(out.dir_mci, vec3_make(sin(tu_deg2rad(p)), -cos(tu_deg2rad(p)), 0.0), 1e-12);
    assert_true(tu_dot(out.dir_mci, in.vh_mci_mps) < 0.0);
}

static void test_pitch_between_rows(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    const btable_row_t *a = &btable_default.rows[ROW];
    const btable_row_t *b = &btable_default.rows[ROW + 1u];
    braking_input_t in = on_ref(ROW);
    in.speed_mps = 0.5 * (a->speed_mps + b->speed_mps);
    in.alt_m = 0.5 * (a->alt_m + b->alt_m);
    in.vz_mps = 0.5 * (a->vz_mps + b->vz_mps);
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out));
    assert_near(out.pitch_deg, 0.5 * (a->pitch_deg + b->pitch_deg), 1e-9);
}

/** Entry on the reference, then a second step `dh` below it at the same speed. */
static double pitch_after_alt_error(double dh, double dvz)
{
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(ROW);
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out));
    in.alt_m -= dh;
    in.vz_mps -= dvz;
    assert_true(braking_step(&c, &st, &in, &out));
    return out.pitch_deg;
}

static void test_correction_closed_form(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    const double p = btable_default.rows[ROW].pitch_deg;
    const double w = c.loop_omega_radps;
    const double acc = c.thrust_N / MASS;
    /* 100 m low: dp = w^2 * 100 / (F/m) */
    assert_near(pitch_after_alt_error(100.0, 0.0), p + tu_rad2deg((w * w * 100.0) / acc), 1e-9);
    /* 2 m/s too fast downward: dp = 2 z w * 2 / (F/m) */
    assert_near(pitch_after_alt_error(0.0, 2.0), p + tu_rad2deg((2.0 * c.loop_zeta * w * 2.0) / acc), 1e-9);
}

static void test_correction_sign(void **s)
{
    (void)s;
    const double p = btable_default.rows[ROW].pitch_deg;
    assert_true(pitch_after_alt_error(50.0, 0.0) > p + 0.1);  /* low -> pitch up */
    assert_true(pitch_after_alt_error(-50.0, 0.0) < p - 0.1); /* high -> pitch down */
}

static void test_correction_saturates(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    const double p = btable_default.rows[ROW].pitch_deg;
    assert_near(pitch_after_alt_error(20000.0, 0.0), p + c.dpitch_max_deg, 1e-9);
    assert_near(pitch_after_alt_error(-20000.0, 0.0), p - c.dpitch_max_deg, 1e-9);
}

static void test_nonfinite_input_rejected(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    for (int k = 0; k < 6; k++) {
        braking_state_t st;
        braking_reset(&st);
        braking_input_t in = on_ref(ROW);
        switch (k) {
        case 0: in.alt_m = NAN; break;
        case 1: in.vz_mps = INFINITY; break;
        case 2: in.speed_mps = NAN; break;
        case 3: in.up_mci.y = NAN; break;
        case 4: in.vh_mci_mps.x = -INFINITY; break;
        default: in.mass_kg = 0.0; break;
        }
        braking_output_t out;
        memset(&out, 0, sizeof out);
        out.thrust_N = 123.0;
        assert_false(braking_step(&c, &st, &in, &out));
        assert_near(out.thrust_N, 123.0, 0.0); /* untouched */
    }
}

static void test_reset_gives_fresh_offset(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(ROW);
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out)); /* entry with offset 0 */
    assert_true(st.entered);
    braking_reset(&st);
    assert_false(st.entered);
    assert_near(st.alt_offset_m, 0.0, 0.0);
    in.alt_m += 500.0; /* a new entry 500 m above the table */
    assert_true(braking_step(&c, &st, &in, &out));
    assert_near(st.alt_offset_m, 500.0, 1e-9);
    assert_near(out.alt_ref_m, in.alt_m, 1e-9);
    assert_near(out.pitch_deg, btable_default.rows[ROW].pitch_deg, 1e-9); /* no correction */
}

static void test_without_reset_offset_is_kept(void **s)
{
    (void)s;
    /* Counter-check of the test above: no reset, the 500 m is an error to correct. */
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(ROW);
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out));
    in.alt_m += 500.0;
    assert_true(braking_step(&c, &st, &in, &out));
    assert_near(out.alt_ref_m, btable_default.rows[ROW].alt_m, 1e-9);
    assert_true(out.pitch_deg < btable_default.rows[ROW].pitch_deg - 1.0);
}

static braking_output_t terminal_out(double dh_m, double dvz_mps)
{
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(5u); /* below terminal_speed_mps */
    assert_true(in.speed_mps < c.terminal_speed_mps);
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out)); /* entry on the reference */
    in.alt_m += dh_m;
    in.vz_mps += dvz_mps;
    assert_true(braking_step(&c, &st, &in, &out));
    assert_finite(out.pitch_deg);
    assert_true((out.pitch_deg >= -30.0) && (out.pitch_deg <= 90.0));
    assert_near(tu_norm(out.dir_mci), 1.0, 1e-12);
    return out;
}

static void test_terminal_on_reference_flies_the_table(void **s)
{
    (void)s;
    const braking_output_t out = terminal_out(0.0, 0.0);
    assert_near(out.pitch_deg, btable_default.rows[5].pitch_deg, 1e-9); /* the optimum, unchanged */
    assert_true(out.tgo_s > 0.0);
}

static void test_terminal_gains_closed_form(void **s)
{
    (void)s;
    /* Off the reference by dh (altitude) or dvz: dp = (6/t^2 (-dh) + 4/t (-dvz)) / (F/m), with t the
     * time to the gate (output), when those gains exceed the loop's (t < ~50 s). */
    const braking_config_t c = cfg();
    const double acc = c.thrust_N / MASS;
    const double p = btable_default.rows[5].pitch_deg;
    const braking_output_t a = terminal_out(-20.0, 0.0);
    const double t = a.tgo_s;
    assert_true((t > c.terminal_tgo_min_s) && (6.0 / (t * t) > c.loop_omega_radps * c.loop_omega_radps));
    assert_near(a.pitch_deg, p + tu_rad2deg((6.0 / (t * t)) * 20.0 / acc), 1e-9);
    const braking_output_t b = terminal_out(0.0, -1.0);
    assert_near(b.pitch_deg, p + tu_rad2deg((4.0 / b.tgo_s) * 1.0 / acc), 1e-9);
    /* The time to the gate is the speed left over its present rate of change. The rate is measured
     * here by integrating the planar dynamics (thrust F/m at the table angle opposing the horizontal
     * velocity, gravity down) over 1 ms, not from the law's formula. */
    const braking_input_t in = on_ref(5u);
    const double pr = tu_deg2rad(p);
    double vh = tu_norm(in.vh_mci_mps);
    double vz = in.vz_mps;
    const double h = 1e-6;
    for (int k = 0; k < 1000; k++) {
        vh -= acc * cos(pr) * h;
        vz += ((acc * sin(pr)) - in.gravity_mps2) * h;
    }
    const double dvdt = (hypot(vh, vz) - in.speed_mps) / 1e-3;
    assert_true(dvdt < 0.0);
    assert_rel_near(a.tgo_s, (in.speed_mps - c.gate_speed_mps) / -dvdt, 1e-4);
}

/* The gate speed is the configuration's one value (braking_end_speed_mps), read, never written. */
static void test_gate_speed_from_the_configuration(void **s)
{
    (void)s;
    braking_config_t c = cfg();
    assert_near(c.gate_speed_mps, 57.0, 0.0);
    const double t57 = terminal_out(-20.0, 0.0).tgo_s;
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(5u);
    braking_output_t out;
    c.gate_speed_mps = 80.0;
    assert_true(braking_step(&c, &st, &in, &out));
    in.alt_m -= 20.0;
    assert_true(braking_step(&c, &st, &in, &out));
    assert_true(out.tgo_s < t57); /* a faster gate is nearer */
}

static void test_terminal_segment(void **s)
{
    (void)s;
    const double p0 = terminal_out(0.0, 0.0).pitch_deg;
    assert_true(terminal_out(500.0, 0.0).pitch_deg < p0 - 0.5); /* high -> pitch down */
    assert_true(terminal_out(-300.0, 0.0).pitch_deg > p0 + 0.5); /* low -> pitch up */
}

static void test_no_horizontal_speed_thrusts_up(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(ROW);
    in.vh_mci_mps = vec3_make(0.0, 0.1, 0.0); /* below min_hspeed_mps */
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out));
    assert_vec_near(out.dir_mci, in.up_mci, 1e-12);
}

/** The targeting's lateral acceleration turns the thrust toward it (magnitude unchanged). */
static void test_lateral_acceleration_tilts_the_thrust(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(ROW);
    in.lat_acc_mci_mps2 = vec3_make(0.0, 0.0, 0.3);
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out));
    assert_true(out.dir_mci.z > 0.05);
    assert_near(vec3_norm(out.dir_mci), 1.0, 1e-12);
    assert_near(out.thrust_N, c.thrust_N, 1e-9);
}

/** The hump raises the altitude reference between entry and the terminal speed, not at entry. */
static void test_hump_raises_the_reference(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(ROW);
    in.hump_m = 1000.0;
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out)); /* entry: weight 1, hump 0 */
    assert_near(out.alt_ref_m, btable_default.rows[ROW].alt_m, 1e-9);
    st.speed_entry_mps = btable_default.rows[ROW].speed_mps + 500.0; /* as if entered faster */
    assert_true(braking_step(&c, &st, &in, &out));
    assert_true(out.alt_ref_m > btable_default.rows[ROW].alt_m + 100.0);
    in.hump_m = NAN;
    assert_false(braking_step(&c, &st, &in, &out));
}

/** The hump's shape, 16 q^2 (1 - q)^2 with q = (v - v_terminal) / (v_entry - v_terminal): its value
 *  at a speed, and the reference rate it adds (independently: the finite difference of the altitude
 *  reference over the speed times the speed's rate from integrating the planar dynamics). */
static void test_hump_shape_and_its_rate(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    const double a_m = 1500.0;
    braking_input_t in = on_ref(ROW);
    const double v0 = in.speed_mps;
    const double entry = v0 + 400.0;
    const double q = (v0 - c.terminal_speed_mps) / (entry - c.terminal_speed_mps);
    braking_state_t st;
    braking_reset(&st);
    braking_output_t flat;
    braking_output_t hump;
    assert_true(braking_step(&c, &st, &in, &flat));
    st.speed_entry_mps = entry;
    st.alt_offset_m = 0.0;
    in.hump_m = a_m;
    assert_true(braking_step(&c, &st, &in, &hump));
    assert_near(hump.alt_ref_m - flat.alt_ref_m, a_m * 4.0 * q * (1.0 - q), 1e-6);
    /* the rate: d(hump term)/dv by central difference at the same table point, times dv/dt */
    const double dv = 1e-3;
    double h_of_v[2];
    for (int k = 0; k < 2; k++) {
        braking_input_t x = in;
        x.speed_mps = v0 + ((k == 0) ? -dv : dv);
        braking_output_t o1;
        braking_output_t o0;
        assert_true(braking_step(&c, &st, &x, &o1));
        x.hump_m = 0.0;
        assert_true(braking_step(&c, &st, &x, &o0));
        h_of_v[k] = o1.alt_ref_m - o0.alt_ref_m;
    }
    const double dh_dv = (h_of_v[1] - h_of_v[0]) / (2.0 * dv);
    const double acc = c.thrust_N / MASS;
    const double pr = tu_deg2rad(btable_default.rows[ROW].pitch_deg);
    double vh = tu_norm(in.vh_mci_mps);
    double vz = in.vz_mps;
    const double h = 1e-6;
    for (int k = 0; k < 1000; k++) {
        vh -= acc * cos(pr) * h;
        vz += ((acc * sin(pr)) - in.gravity_mps2) * h;
    }
    const double dvdt = (hypot(vh, vz) - in.speed_mps) / 1e-3;
    assert_true(fabs(dh_dv * dvdt) > 1.0); /* a rate that matters */
    assert_rel_near(hump.vz_ref_mps - flat.vz_ref_mps, dh_dv * dvdt, 1e-4);
}

/** At the terminal speed the hump has no value: the reference is the table's just above and just
 *  below; below it (the terminal part) the rate is the table's too. Above, the 4 q (1 - q) hump keeps
 *  a rate 4 A / (v_entry - v_terminal) dv/dt: the targeting's late authority (a 16 q^2 (1 - q)^2 shape
 *  without that rate step lost it: aim points 65..155 m off in tests/sil/test_targeting.py). */
static void test_hump_fades_to_the_table(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(5u);
    braking_output_t out;
    assert_true(braking_step(&c, &st, &in, &out));
    st.alt_offset_m = 0.0;
    st.speed_entry_mps = 1700.0;
    in.hump_m = -2500.0;
    for (int k = 0; k < 2; k++) {
        braking_input_t x = in;
        x.speed_mps = c.terminal_speed_mps + ((k == 0) ? -0.01 : 0.01);
        braking_output_t with;
        braking_output_t without;
        assert_true(braking_step(&c, &st, &x, &with));
        x.hump_m = 0.0;
        assert_true(braking_step(&c, &st, &x, &without));
        assert_near(with.alt_ref_m, without.alt_ref_m, 1e-1);
        if (k == 0) {
            assert_near(with.vz_ref_mps, without.vz_ref_mps, 1e-9);
        }
    }
}

/** The entry offset's rate: the offset fades linearly with the speed, so the reference rate gains
 *  offset / (v_entry - v_gate) times dv/dt (negative: a start above the table descends faster). */
static void test_entry_offset_adds_its_rate(void **s)
{
    (void)s;
    const braking_config_t c = cfg();
    braking_state_t st;
    braking_reset(&st);
    braking_input_t in = on_ref(ROW);
    in.alt_m += 500.0; /* entry 500 m above the table */
    braking_output_t first;
    assert_true(braking_step(&c, &st, &in, &first));
    assert_near(first.alt_ref_m, in.alt_m, 1e-9);
    st.speed_entry_mps = in.speed_mps + 500.0; /* as if entered faster: the offset now fades */
    braking_output_t later;
    assert_true(braking_step(&c, &st, &in, &later));
    const double v_end = btable_default.rows[0].speed_mps;
    assert_true(later.vz_ref_mps < btable_default.rows[ROW].vz_mps - 0.1);
    assert_near(later.alt_ref_m, btable_default.rows[ROW].alt_m + (500.0 * (in.speed_mps - v_end) / (st.speed_entry_mps - v_end)), 1e-6);
    st.alt_offset_m = 0.0;
    braking_output_t none;
    assert_true(braking_step(&c, &st, &in, &none));
    assert_near(none.vz_ref_mps, btable_default.rows[ROW].vz_mps, 1e-12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_on_reference),
        cmocka_unit_test(test_pitch_between_rows),
        cmocka_unit_test(test_correction_closed_form),
        cmocka_unit_test(test_correction_sign),
        cmocka_unit_test(test_correction_saturates),
        cmocka_unit_test(test_nonfinite_input_rejected),
        cmocka_unit_test(test_reset_gives_fresh_offset),
        cmocka_unit_test(test_without_reset_offset_is_kept),
        cmocka_unit_test(test_terminal_on_reference_flies_the_table),
        cmocka_unit_test(test_terminal_gains_closed_form),
        cmocka_unit_test(test_gate_speed_from_the_configuration),
        cmocka_unit_test(test_terminal_segment),
        cmocka_unit_test(test_no_horizontal_speed_thrusts_up),
        cmocka_unit_test(test_lateral_acceleration_tilts_the_thrust),
        cmocka_unit_test(test_hump_raises_the_reference),
        cmocka_unit_test(test_hump_shape_and_its_rate),
        cmocka_unit_test(test_hump_fades_to_the_table),
        cmocka_unit_test(test_entry_offset_adds_its_rate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
