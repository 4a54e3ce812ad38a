/**
 * @file phase.c
 * @brief The phase table and the pure next-phase function (see phase.h).
 */
#include "fsw/phase.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

const phase_desc_t *phase_desc(fsw_phase_t p)
{
    /* The phase table. The gates are the brief's; fine avoidance and slow descent end on arrival
     * (their altitude floors sit a margin below the target as a safety net only). Main braking ends
     * on its speed gate: its law brings the altitude to the gate's at that speed, and the beam's
     * altitude, which reads tens of metres low over crater rims, would end it early and fast (issue
     * 13 section 4); its floor, braking_floor_margin_m below, is the safety net. */
    static const phase_desc_t k_phases[PHASE_COUNT] = {
        [PHASE_MAIN_BRAKING] = {.entry = PHASE_ENTRY_NONE, .hold_law = PHASE_LAW_IGNITION_COAST, .hold_target = PHASE_ALT_NONE, .law = PHASE_LAW_MAIN_BRAKING,
                                .target = PHASE_ALT_NONE, .end_when = PHASE_COND_SPEED_GATE,
                                .gate_alt = PHASE_ALT_BRAKING_END, .floor_alt = PHASE_ALT_BRAKING_FLOOR,
                                .timeout = PHASE_TIMEOUT_NONE, .next = PHASE_FAST_ADJUSTMENT,
                                .nav_lost = PHASE_NAV_LOST_DEAD_RECKON, .terminal = 0u},
        [PHASE_FAST_ADJUSTMENT] = {.entry = PHASE_ENTRY_FRAME_BELOW, .hold_law = PHASE_LAW_NONE, .hold_target = PHASE_ALT_NONE,
                                   .law = PHASE_LAW_FAST_ADJUSTMENT, .target = PHASE_ALT_FAST_END,
                                   .end_when = PHASE_COND_ALT_GATE, .gate_alt = PHASE_ALT_FAST_END,
                                   .floor_alt = PHASE_ALT_NONE, .timeout = PHASE_TIMEOUT_NONE,
                                   .next = PHASE_COARSE_AVOIDANCE, .nav_lost = PHASE_NAV_LOST_DEAD_RECKON,
                                   .terminal = 0u},
        [PHASE_COARSE_AVOIDANCE] = {.entry = PHASE_ENTRY_COARSE_IMAGE, .hold_law = PHASE_LAW_NONE, .hold_target = PHASE_ALT_NONE,
                                    .law = PHASE_LAW_DESCENT, .target = PHASE_ALT_HOVER,
                                    .end_when = PHASE_COND_ARRIVED, .gate_alt = PHASE_ALT_NONE,
                                    .floor_alt = PHASE_ALT_HOVER_FLOOR, .timeout = PHASE_TIMEOUT_COARSE,
                                    .next = PHASE_FINE_AVOIDANCE, .nav_lost = PHASE_NAV_LOST_SAFE_HOLD,
                                    .terminal = 0u},
        [PHASE_FINE_AVOIDANCE] = {.entry = PHASE_ENTRY_FINE_IMAGE, .hold_law = PHASE_LAW_QUINTIC_HOLD, .hold_target = PHASE_ALT_HOVER,
                                  .law = PHASE_LAW_DESCENT, .target = PHASE_ALT_FINE_END,
                                  .end_when = PHASE_COND_ARRIVED | PHASE_COND_ALT_AHEAD, .gate_alt = PHASE_ALT_FINE_END,
                                  .floor_alt = PHASE_ALT_FINE_FLOOR, .timeout = PHASE_TIMEOUT_NONE,
                                  .next = PHASE_SLOW_DESCENT, .nav_lost = PHASE_NAV_LOST_SAFE_HOLD, .terminal = 0u},
        [PHASE_SLOW_DESCENT] = {.entry = PHASE_ENTRY_NONE, .hold_law = PHASE_LAW_NONE, .hold_target = PHASE_ALT_NONE, .law = PHASE_LAW_DESCENT,
                                .target = PHASE_ALT_CUTOFF, .end_when = PHASE_COND_ARRIVED, .gate_alt = PHASE_ALT_NONE,
                                .floor_alt = PHASE_ALT_CUTOFF_FLOOR, .timeout = PHASE_TIMEOUT_NONE,
                                .next = PHASE_FREE_FALL, .nav_lost = PHASE_NAV_LOST_SAFE_HOLD, .terminal = 0u},
        [PHASE_FREE_FALL] = {.entry = PHASE_ENTRY_END_IMAGING, .hold_law = PHASE_LAW_NONE, .hold_target = PHASE_ALT_NONE, .law = PHASE_LAW_ENGINE_OFF,
                             .target = PHASE_ALT_NONE, .end_when = PHASE_COND_CONTACT, .gate_alt = PHASE_ALT_NONE,
                             .floor_alt = PHASE_ALT_NONE, .timeout = PHASE_TIMEOUT_FREE_FALL, .next = PHASE_TOUCHDOWN,
                             .nav_lost = PHASE_NAV_LOST_CONTINUE, .terminal = 0u},
        [PHASE_TOUCHDOWN] = {.entry = PHASE_ENTRY_END_IMAGING, .hold_law = PHASE_LAW_NONE, .hold_target = PHASE_ALT_NONE, .law = PHASE_LAW_ENGINE_OFF,
                             .target = PHASE_ALT_NONE, .end_when = 0u, .gate_alt = PHASE_ALT_NONE,
                             .floor_alt = PHASE_ALT_NONE, .timeout = PHASE_TIMEOUT_NONE, .next = PHASE_TOUCHDOWN,
                             .nav_lost = PHASE_NAV_LOST_CONTINUE, .terminal = 1u},
        [PHASE_SAFE_HOLD] = {.entry = PHASE_ENTRY_NONE, .hold_law = PHASE_LAW_NONE, .hold_target = PHASE_ALT_NONE, .law = PHASE_LAW_SAFE_HOLD,
                             .target = PHASE_ALT_NONE, .end_when = PHASE_COND_NAV_GOOD, .gate_alt = PHASE_ALT_NONE,
                             .floor_alt = PHASE_ALT_NONE, .timeout = PHASE_TIMEOUT_NONE, .next = PHASE_RESUME,
                             .nav_lost = PHASE_NAV_LOST_CONTINUE, .terminal = 1u},
    };
    const uint32_t i = (uint32_t)p;
    return (i < (uint32_t)PHASE_COUNT) ? &k_phases[i] : NULL;
}

fsw_phase_t phase_next(fsw_phase_t current, uint32_t conditions, int in_hold, fsw_phase_t resume)
{
    const phase_desc_t *d = phase_desc(current);
    fsw_phase_t next = current;
    const bool nav_lost = (conditions & PHASE_COND_NAV_LOST) != 0u;
    if (((conditions & PHASE_COND_CONTACT) != 0u) && (current != PHASE_TOUCHDOWN)) {
        next = PHASE_TOUCHDOWN; /* in every phase, even a corrupt one */
    } else if ((d == NULL) || (nav_lost && (d->nav_lost == PHASE_NAV_LOST_SAFE_HOLD))) {
        next = PHASE_SAFE_HOLD; /* (not a phase: the state is corrupt) */
    } else {
        uint32_t net = 0u; /* the safety net the descriptor has */
        if (d->floor_alt != PHASE_ALT_NONE) {
            net |= PHASE_COND_FLOOR;
        }
        if (d->timeout != PHASE_TIMEOUT_NONE) {
            net |= PHASE_COND_TIMEOUT;
        }
        /* the end condition waits for the end of the hold stage; the safety net does not */
        const uint32_t fires = (((in_hold != 0) ? 0u : d->end_when) | net) & conditions;
        if (fires != 0u) {
            next = d->next;
        }
        if (next == PHASE_RESUME) {
            /* back to the powered phase navigation was lost in */
            next = ((uint32_t)resume < (uint32_t)PHASE_FREE_FALL) ? resume : current;
        }
    }
    return next;
}

int phase_hold_over(fsw_phase_t p, uint32_t conditions)
{
    const phase_desc_t *d = phase_desc(p);
    return ((d != NULL) && (d->hold_law != PHASE_LAW_NONE) && ((conditions & PHASE_COND_HOLD_DONE) != 0u)) ? 1 : 0;
}

const char *phase_name(fsw_phase_t p)
{
    /* A 2-D char array (not pointers) so that the table is pure read-only data; at block scope,
     * the only place it is used (MISRA C:2012 rule 8.9). */
#define FSW_PHASE_NAME_(id, name, summary) name,
    static const char k_names[][20] = {FSW_PHASES(FSW_PHASE_NAME_)};
    /* The name table must match the enum (compile-time check, as in the Crazyflie supervisor). */
    _Static_assert((sizeof(k_names) / sizeof(k_names[0])) == (size_t)PHASE_COUNT, "phase names do not match the enum");
    const uint32_t i = (uint32_t)p;
    return (i < (uint32_t)PHASE_COUNT) ? k_names[i] : "invalid";
}

const char *fsw_law_name(fsw_law_t law)
{
#define FSW_LAW_NAME_(id, name, summary) name,
    static const char k_names[][16] = {FSW_LAWS(FSW_LAW_NAME_)};
    _Static_assert((sizeof(k_names) / sizeof(k_names[0])) == (size_t)FSW_LAW_COUNT, "law names do not match the enum");
    const uint32_t i = (uint32_t)law;
    return (i < (uint32_t)FSW_LAW_COUNT) ? k_names[i] : "invalid";
}

int phase_is_terminal(fsw_phase_t p)
{
    const phase_desc_t *d = phase_desc(p);
    return ((d != NULL) && (d->terminal != 0u)) ? 1 : 0;
}
