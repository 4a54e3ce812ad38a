/** Unit tests of fsw/phase: every transition row, priorities, names, terminal states. */
#include "test_util.h"

#include "fsw/phase.h"

#define ALL_BITS (PHASE_COND_ALT_GATE | PHASE_COND_SPEED_GATE | PHASE_COND_ARRIVED | PHASE_COND_CONTACT | PHASE_COND_NAV_LOST)

static void test_every_row_fires_on_each_bit(void **s)
{
    (void)s;
    const uint32_t n = phase_table_size();
    assert_true(n > 0u);
    for (uint32_t i = 0; i < n; i++) {
        const phase_transition_t *t = phase_table_row(i);
        assert_non_null(t);
        assert_int_not_equal(t->any_of, 0u);
        for (uint32_t b = 0; b < 32u; b++) {
            const uint32_t bit = 1u << b;
            if ((t->any_of & bit) != 0u) {
                assert_int_equal(phase_next(t->from, bit), t->to);
            }
        }
    }
    assert_null(phase_table_row(n));
}

/* The expected table, written from the brief (independent of phase.c). */
static void test_expected_transitions(void **s)
{
    (void)s;
    assert_int_equal(phase_next(PHASE_MAIN_BRAKING, PHASE_COND_ALT_GATE), PHASE_FAST_ADJUSTMENT);
    assert_int_equal(phase_next(PHASE_MAIN_BRAKING, PHASE_COND_SPEED_GATE), PHASE_FAST_ADJUSTMENT);
    assert_int_equal(phase_next(PHASE_FAST_ADJUSTMENT, PHASE_COND_ALT_GATE), PHASE_COARSE_AVOIDANCE);
    assert_int_equal(phase_next(PHASE_COARSE_AVOIDANCE, PHASE_COND_ARRIVED), PHASE_FINE_AVOIDANCE);
    assert_int_equal(phase_next(PHASE_FINE_AVOIDANCE, PHASE_COND_ARRIVED), PHASE_SLOW_DESCENT);
    assert_int_equal(phase_next(PHASE_FINE_AVOIDANCE, PHASE_COND_ALT_GATE), PHASE_SLOW_DESCENT);
    assert_int_equal(phase_next(PHASE_SLOW_DESCENT, PHASE_COND_ARRIVED), PHASE_FREE_FALL);
    assert_int_equal(phase_next(PHASE_SLOW_DESCENT, PHASE_COND_ALT_GATE), PHASE_FREE_FALL);
    assert_int_equal(phase_next(PHASE_FREE_FALL, PHASE_COND_CONTACT), PHASE_TOUCHDOWN);
    assert_int_equal(phase_next(PHASE_SAFE_HOLD, PHASE_COND_CONTACT), PHASE_TOUCHDOWN);
    /* bits that do not belong to a phase do nothing */
    assert_int_equal(phase_next(PHASE_MAIN_BRAKING, PHASE_COND_ARRIVED), PHASE_MAIN_BRAKING);
    assert_int_equal(phase_next(PHASE_COARSE_AVOIDANCE, PHASE_COND_ALT_GATE), PHASE_COARSE_AVOIDANCE);
    assert_int_equal(phase_next(PHASE_FREE_FALL, PHASE_COND_NAV_LOST), PHASE_FREE_FALL);
}

static void test_no_conditions_no_transition(void **s)
{
    (void)s;
    for (int p = 0; p < (int)PHASE_COUNT; p++) {
        assert_int_equal(phase_next((fsw_phase_t)p, 0u), (fsw_phase_t)p);
    }
}

static void test_nav_lost_in_every_powered_phase(void **s)
{
    (void)s;
    const fsw_phase_t powered[] = {PHASE_MAIN_BRAKING, PHASE_FAST_ADJUSTMENT, PHASE_COARSE_AVOIDANCE,
                                   PHASE_FINE_AVOIDANCE, PHASE_SLOW_DESCENT};
    for (size_t i = 0; i < 5; i++) {
        assert_int_equal(phase_next(powered[i], PHASE_COND_NAV_LOST), PHASE_SAFE_HOLD);
        /* priority over every gate */
        assert_int_equal(phase_next(powered[i], ALL_BITS & ~PHASE_COND_CONTACT), PHASE_SAFE_HOLD);
    }
    assert_int_equal(phase_next(PHASE_MAIN_BRAKING, PHASE_COND_ALT_GATE | PHASE_COND_NAV_LOST), PHASE_SAFE_HOLD);
}

static void test_terminal_states_stay(void **s)
{
    (void)s;
    assert_int_equal(phase_next(PHASE_TOUCHDOWN, ALL_BITS), PHASE_TOUCHDOWN);
    assert_int_equal(phase_next(PHASE_TOUCHDOWN, 0xFFFFFFFFu), PHASE_TOUCHDOWN);
    assert_int_equal(phase_next(PHASE_SAFE_HOLD, ALL_BITS & ~PHASE_COND_CONTACT), PHASE_SAFE_HOLD);
}

static void test_names(void **s)
{
    (void)s;
    const char *expected[] = {"main_braking", "fast_adjustment", "coarse_avoidance", "fine_avoidance",
                              "slow_descent", "free_fall",       "touchdown",        "safe_hold"};
    for (int p = 0; p < (int)PHASE_COUNT; p++) {
        assert_string_equal(phase_name((fsw_phase_t)p), expected[p]);
    }
    assert_string_equal(phase_name(PHASE_COUNT), "invalid");
    assert_string_equal(phase_name((fsw_phase_t)1000), "invalid");
}

static void test_is_terminal(void **s)
{
    (void)s;
    for (int p = 0; p < (int)PHASE_COUNT; p++) {
        const int want = ((p == PHASE_TOUCHDOWN) || (p == PHASE_SAFE_HOLD)) ? 1 : 0;
        assert_int_equal(phase_is_terminal((fsw_phase_t)p), want);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_row_fires_on_each_bit),
        cmocka_unit_test(test_expected_transitions),
        cmocka_unit_test(test_no_conditions_no_transition),
        cmocka_unit_test(test_nav_lost_in_every_powered_phase),
        cmocka_unit_test(test_terminal_states_stay),
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_is_terminal),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
