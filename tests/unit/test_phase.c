/** Unit tests of fsw/phase: the transitions expected from the brief and from issue 11's safety
 *  reactions, written here independently of the table in phase.c (no row of the table is fed
 *  back into phase_next). */
#include "test_util.h"

#include "fsw/phase.h"

#define ALL_BITS 0x3FFu
#define NO_RESUME PHASE_MAIN_BRAKING

static fsw_phase_t next(fsw_phase_t p, uint32_t c) { return phase_next(p, c, 0, NO_RESUME); }

/* The brief's sequence and gates. */
static void test_expected_sequence(void **s)
{
    (void)s;
    /* main braking ends on its speed gate (issue 13 section 4), its altitude floor the safety net */
    assert_int_equal(next(PHASE_MAIN_BRAKING, PHASE_COND_ALT_GATE), PHASE_MAIN_BRAKING);
    assert_int_equal(next(PHASE_MAIN_BRAKING, PHASE_COND_SPEED_GATE), PHASE_FAST_ADJUSTMENT);
    assert_int_equal(next(PHASE_MAIN_BRAKING, PHASE_COND_FLOOR), PHASE_FAST_ADJUSTMENT);
    assert_int_equal(next(PHASE_FAST_ADJUSTMENT, PHASE_COND_ALT_GATE), PHASE_COARSE_AVOIDANCE);
    assert_int_equal(next(PHASE_COARSE_AVOIDANCE, PHASE_COND_ARRIVED), PHASE_FINE_AVOIDANCE);
    assert_int_equal(next(PHASE_FINE_AVOIDANCE, PHASE_COND_ARRIVED), PHASE_SLOW_DESCENT);
    assert_int_equal(next(PHASE_FINE_AVOIDANCE, PHASE_COND_ALT_AHEAD), PHASE_SLOW_DESCENT);
    assert_int_equal(next(PHASE_SLOW_DESCENT, PHASE_COND_ARRIVED), PHASE_FREE_FALL);
    assert_int_equal(next(PHASE_FREE_FALL, PHASE_COND_CONTACT), PHASE_TOUCHDOWN);
    assert_int_equal(next(PHASE_SAFE_HOLD, PHASE_COND_CONTACT), PHASE_TOUCHDOWN);
}

/* Conditions that are not a phase's gate do nothing there. */
static void test_foreign_conditions_do_nothing(void **s)
{
    (void)s;
    assert_int_equal(next(PHASE_MAIN_BRAKING, PHASE_COND_ARRIVED), PHASE_MAIN_BRAKING);
    assert_int_equal(next(PHASE_MAIN_BRAKING, PHASE_COND_ALT_AHEAD | PHASE_COND_ALT_GATE), PHASE_MAIN_BRAKING);
    assert_int_equal(next(PHASE_FAST_ADJUSTMENT, PHASE_COND_SPEED_GATE | PHASE_COND_ARRIVED), PHASE_FAST_ADJUSTMENT);
    assert_int_equal(next(PHASE_COARSE_AVOIDANCE, PHASE_COND_ALT_GATE | PHASE_COND_SPEED_GATE), PHASE_COARSE_AVOIDANCE);
    assert_int_equal(next(PHASE_SLOW_DESCENT, PHASE_COND_ALT_GATE), PHASE_SLOW_DESCENT);
    assert_int_equal(next(PHASE_FREE_FALL, PHASE_COND_NAV_LOST | PHASE_COND_ARRIVED), PHASE_FREE_FALL);
    assert_int_equal(next(PHASE_TOUCHDOWN, ALL_BITS), PHASE_TOUCHDOWN);
    for (int p = 0; p < (int)PHASE_COUNT; p++) {
        assert_int_equal(next((fsw_phase_t)p, 0u), (fsw_phase_t)p);
    }
}

/* Safety nets: altitude floors and timeouts (coarse avoidance has both since issue 11). */
static void test_safety_nets(void **s)
{
    (void)s;
    assert_int_equal(next(PHASE_COARSE_AVOIDANCE, PHASE_COND_FLOOR), PHASE_FINE_AVOIDANCE);
    assert_int_equal(next(PHASE_COARSE_AVOIDANCE, PHASE_COND_TIMEOUT), PHASE_FINE_AVOIDANCE);
    assert_int_equal(next(PHASE_FINE_AVOIDANCE, PHASE_COND_FLOOR), PHASE_SLOW_DESCENT);
    assert_int_equal(next(PHASE_SLOW_DESCENT, PHASE_COND_FLOOR), PHASE_FREE_FALL);
    assert_int_equal(next(PHASE_FREE_FALL, PHASE_COND_TIMEOUT), PHASE_TOUCHDOWN);
    /* main braking's net is its floor (no timeout); fast adjustment has none: its gate is the brief's */
    assert_int_equal(next(PHASE_MAIN_BRAKING, PHASE_COND_TIMEOUT), PHASE_MAIN_BRAKING);
    assert_int_equal(next(PHASE_FAST_ADJUSTMENT, PHASE_COND_FLOOR), PHASE_FAST_ADJUSTMENT);
}

/* The hover (hold stage) of fine avoidance: its end condition waits, the safety net does not. */
static void test_hold_stage(void **s)
{
    (void)s;
    assert_int_equal(phase_next(PHASE_FINE_AVOIDANCE, PHASE_COND_ARRIVED | PHASE_COND_ALT_AHEAD, 1, NO_RESUME),
                     PHASE_FINE_AVOIDANCE);
    assert_int_equal(phase_next(PHASE_FINE_AVOIDANCE, PHASE_COND_FLOOR, 1, NO_RESUME), PHASE_SLOW_DESCENT);
    assert_int_equal(phase_next(PHASE_FINE_AVOIDANCE, PHASE_COND_CONTACT, 1, NO_RESUME), PHASE_TOUCHDOWN);
    assert_int_equal(phase_hold_over(PHASE_FINE_AVOIDANCE, PHASE_COND_HOLD_DONE), 1);
    assert_int_equal(phase_hold_over(PHASE_FINE_AVOIDANCE, PHASE_COND_ARRIVED), 0);
    /* main braking's hold stage is the coast before ignition: the gates wait for it (issue 13) */
    assert_int_equal(phase_next(PHASE_MAIN_BRAKING, PHASE_COND_ALT_GATE | PHASE_COND_SPEED_GATE, 1, NO_RESUME),
                     PHASE_MAIN_BRAKING);
    assert_int_equal(phase_hold_over(PHASE_MAIN_BRAKING, PHASE_COND_HOLD_DONE), 1);
    assert_int_equal(phase_desc(PHASE_MAIN_BRAKING)->hold_law, PHASE_LAW_IGNITION_COAST);
    /* only fine avoidance and main braking have a hold stage */
    const fsw_phase_t others[] = {PHASE_FAST_ADJUSTMENT, PHASE_COARSE_AVOIDANCE,
                                  PHASE_SLOW_DESCENT, PHASE_FREE_FALL, PHASE_TOUCHDOWN, PHASE_SAFE_HOLD};
    for (size_t i = 0; i < sizeof others / sizeof others[0]; i++) {
        assert_int_equal(phase_hold_over(others[i], ALL_BITS), 0);
    }
}

/* Contact cuts the engine in every phase: it wins over every other condition. */
static void test_contact_in_every_phase(void **s)
{
    (void)s;
    for (int p = 0; p < (int)PHASE_COUNT; p++) {
        assert_int_equal(phase_next((fsw_phase_t)p, ALL_BITS, 0, PHASE_SLOW_DESCENT), PHASE_TOUCHDOWN);
        assert_int_equal(phase_next((fsw_phase_t)p, PHASE_COND_CONTACT | PHASE_COND_NAV_LOST, 1, NO_RESUME),
                         PHASE_TOUCHDOWN);
    }
}

/* Navigation loss: safe hold from the terminal descent; dead reckoning (no phase change) in the
 * braking phases, where "thrust at weight" is meaningless at 1.7 km/s. */
static void test_nav_lost_reactions(void **s)
{
    (void)s;
    const fsw_phase_t hold[] = {PHASE_COARSE_AVOIDANCE, PHASE_FINE_AVOIDANCE, PHASE_SLOW_DESCENT};
    for (size_t i = 0; i < 3; i++) {
        assert_int_equal(next(hold[i], PHASE_COND_NAV_LOST), PHASE_SAFE_HOLD);
        /* it overrides the gates of the same step */
        assert_int_equal(next(hold[i], PHASE_COND_NAV_LOST | PHASE_COND_ARRIVED | PHASE_COND_FLOOR), PHASE_SAFE_HOLD);
        assert_int_equal(phase_desc(hold[i])->nav_lost, PHASE_NAV_LOST_SAFE_HOLD);
    }
    assert_int_equal(next(PHASE_MAIN_BRAKING, PHASE_COND_NAV_LOST), PHASE_MAIN_BRAKING);
    assert_int_equal(next(PHASE_FAST_ADJUSTMENT, PHASE_COND_NAV_LOST), PHASE_FAST_ADJUSTMENT);
    assert_int_equal(phase_desc(PHASE_MAIN_BRAKING)->nav_lost, PHASE_NAV_LOST_DEAD_RECKON);
    assert_int_equal(phase_desc(PHASE_FAST_ADJUSTMENT)->nav_lost, PHASE_NAV_LOST_DEAD_RECKON);
    /* the gates still fire while dead reckoning */
    assert_int_equal(next(PHASE_MAIN_BRAKING, PHASE_COND_NAV_LOST | PHASE_COND_SPEED_GATE), PHASE_FAST_ADJUSTMENT);
    /* free fall and touchdown do not care */
    assert_int_equal(next(PHASE_FREE_FALL, PHASE_COND_NAV_LOST), PHASE_FREE_FALL);
    assert_int_equal(next(PHASE_TOUCHDOWN, PHASE_COND_NAV_LOST), PHASE_TOUCHDOWN);
}

/* Safe hold is left, back to the phase navigation was lost in, once navigation is good again. */
static void test_safe_hold_resumes(void **s)
{
    (void)s;
    const fsw_phase_t from[] = {PHASE_COARSE_AVOIDANCE, PHASE_FINE_AVOIDANCE, PHASE_SLOW_DESCENT};
    for (size_t i = 0; i < 3; i++) {
        assert_int_equal(phase_next(PHASE_SAFE_HOLD, PHASE_COND_NAV_GOOD, 0, from[i]), from[i]);
        assert_int_equal(phase_next(PHASE_SAFE_HOLD, 0u, 0, from[i]), PHASE_SAFE_HOLD);
        assert_int_equal(phase_next(PHASE_SAFE_HOLD, PHASE_COND_NAV_LOST, 0, from[i]), PHASE_SAFE_HOLD);
    }
    /* a resume phase that is not a powered one is refused: stay */
    assert_int_equal(phase_next(PHASE_SAFE_HOLD, PHASE_COND_NAV_GOOD, 0, PHASE_TOUCHDOWN), PHASE_SAFE_HOLD);
    assert_int_equal(phase_next(PHASE_SAFE_HOLD, PHASE_COND_NAV_GOOD, 0, PHASE_COUNT), PHASE_SAFE_HOLD);
    /* NAV_GOOD means nothing outside safe hold */
    assert_int_equal(next(PHASE_SLOW_DESCENT, PHASE_COND_NAV_GOOD), PHASE_SLOW_DESCENT);
}

/* The laws flown have the report names of FSW_LAWS, in order; anything else is "invalid". */
static void test_law_names(void **s)
{
    (void)s;
    assert_string_equal(fsw_law_name(FSW_LAW_TABLE), "table");
    assert_string_equal(fsw_law_name(FSW_LAW_FAST_ADJUSTMENT), "fast_adjustment");
    assert_string_equal(fsw_law_name(FSW_LAW_QUINTIC), "quintic");
    assert_string_equal(fsw_law_name(FSW_LAW_COAST_BRAKE), "coast_brake");
    assert_string_equal(fsw_law_name(FSW_LAW_HOLD), "hold");
    assert_string_equal(fsw_law_name(FSW_LAW_SAFE_HOLD), "safe_hold");
    assert_string_equal(fsw_law_name(FSW_LAW_COUNT), "invalid");
    assert_string_equal(fsw_law_name((fsw_law_t)-1), "invalid");
}

/* Every phase has a descriptor, with the law the architecture names. */
static void test_descriptors(void **s)
{
    (void)s;
    assert_int_equal(phase_desc(PHASE_MAIN_BRAKING)->law, PHASE_LAW_MAIN_BRAKING);
    assert_int_equal(phase_desc(PHASE_FAST_ADJUSTMENT)->law, PHASE_LAW_FAST_ADJUSTMENT);
    assert_int_equal(phase_desc(PHASE_COARSE_AVOIDANCE)->law, PHASE_LAW_DESCENT);
    assert_int_equal(phase_desc(PHASE_FINE_AVOIDANCE)->hold_law, PHASE_LAW_QUINTIC_HOLD);
    assert_int_equal(phase_desc(PHASE_FINE_AVOIDANCE)->law, PHASE_LAW_DESCENT);
    assert_int_equal(phase_desc(PHASE_SLOW_DESCENT)->law, PHASE_LAW_DESCENT);
    assert_int_equal(phase_desc(PHASE_FREE_FALL)->law, PHASE_LAW_ENGINE_OFF);
    assert_int_equal(phase_desc(PHASE_TOUCHDOWN)->law, PHASE_LAW_ENGINE_OFF);
    assert_int_equal(phase_desc(PHASE_SAFE_HOLD)->law, PHASE_LAW_SAFE_HOLD);
    assert_int_equal(phase_desc(PHASE_COARSE_AVOIDANCE)->entry, PHASE_ENTRY_COARSE_IMAGE);
    assert_int_equal(phase_desc(PHASE_FINE_AVOIDANCE)->entry, PHASE_ENTRY_FINE_IMAGE);
    assert_null(phase_desc(PHASE_COUNT));
    assert_null(phase_desc((fsw_phase_t)-1));
    /* a corrupt phase goes to safe hold */
    assert_int_equal(next(PHASE_COUNT, 0u), PHASE_SAFE_HOLD);
}

static void test_names_and_terminal(void **s)
{
    (void)s;
    const char *expected[] = {"main_braking", "fast_adjustment", "coarse_avoidance", "fine_avoidance",
                              "slow_descent", "free_fall", "touchdown", "safe_hold"};
    assert_int_equal(PHASE_COUNT, 8);
    for (int p = 0; p < (int)PHASE_COUNT; p++) {
        assert_string_equal(phase_name((fsw_phase_t)p), expected[p]);
    }
    assert_string_equal(phase_name(PHASE_COUNT), "invalid");
    assert_int_equal(phase_is_terminal(PHASE_TOUCHDOWN), 1);
    assert_int_equal(phase_is_terminal(PHASE_SAFE_HOLD), 1);
    assert_int_equal(phase_is_terminal(PHASE_FREE_FALL), 0);
    assert_int_equal(phase_is_terminal(PHASE_MAIN_BRAKING), 0);
    assert_int_equal(phase_is_terminal(PHASE_COUNT), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_expected_sequence),      cmocka_unit_test(test_foreign_conditions_do_nothing),
        cmocka_unit_test(test_safety_nets),            cmocka_unit_test(test_hold_stage),
        cmocka_unit_test(test_contact_in_every_phase), cmocka_unit_test(test_nav_lost_reactions),
        cmocka_unit_test(test_safe_hold_resumes),      cmocka_unit_test(test_descriptors),
        cmocka_unit_test(test_names_and_terminal),     cmocka_unit_test(test_law_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
