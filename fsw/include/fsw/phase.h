/**
 * @file phase.h
 * @brief The phase table of the powered descent: one descriptor per phase decides everything.
 *
 * The six phases of the brief plus two terminal states. Each phase has one descriptor
 * (phase.c, designated initialisers): its entry action, the law it flies (after an optional hold
 * stage, e.g. the hover of fine avoidance), the law's target, its end condition and gate
 * altitude, its safety net (altitude floor, timeout), the next phase, and its reaction to lost
 * navigation. The caller (fsw.c) evaluates the condition bits the descriptor names each step;
 * phase_next() and phase_hold_over() are pure functions of the descriptor and those bits, and
 * they are the only places a phase or a stage changes.
 *
 * Priorities, in every phase: contact (leg switches) -> touchdown, the engine off; then the
 * navigation-lost reaction; then the end condition and the safety net.
 */
#ifndef FSW_PHASE_H
#define FSW_PHASE_H

#include <stdint.h>

/**
 * The phases, once: FSW_PHASES(X) expands X(enumerator, "report_name", "summary") for each phase in
 * order (the enumerator's value is its position). This list is the only source of phase names: the
 * enum and phase_name() below, the plant's monitor (sil/src/monitor.cpp) and the Python tools and tests
 * (which parse these X(...) lines) all come from it. One entry per line, in this exact form.
 */
/* MISRA C:2012 rule 20.7 (macro parameters in parentheses) cannot hold for an X-macro: X names the
 * macro to apply; an accepted deviation (MISRA_ACCEPTED in mk/reliability.mk, docs/reliability.md). */
#define FSW_PHASES(X) \
    X(PHASE_MAIN_BRAKING,     "main_braking",     "1: perilune (15 km) -> 3 km, full thrust, table angle") \
    X(PHASE_FAST_ADJUSTMENT,  "fast_adjustment",  "2: 3 km -> 2.4 km, null horizontal speed, thrust vertical") \
    X(PHASE_COARSE_AVOIDANCE, "coarse_avoidance", "3: 2.4 km -> 100 m hover above the chosen site") \
    X(PHASE_FINE_AVOIDANCE,   "fine_avoidance",   "4: hover at 100 m, then -> 30 m above the fine site") \
    X(PHASE_SLOW_DESCENT,     "slow_descent",     "5: 30 m -> 4 m, speed 0 at 4 m") \
    X(PHASE_FREE_FALL,        "free_fall",        "6: engine off at 4 m -> surface") \
    X(PHASE_TOUCHDOWN,        "touchdown",        "terminal: contact") \
    X(PHASE_SAFE_HOLD,        "safe_hold",        "terminal: navigation lost; hover thrust along last known up")

#define FSW_PHASE_ENUMERATOR_(id, name, summary) id,
typedef enum {
    FSW_PHASES(FSW_PHASE_ENUMERATOR_)
    PHASE_COUNT
} fsw_phase_t;

/** Condition bits evaluated each step by the caller (fsw.c) for the current phase's descriptor. */
#define PHASE_COND_ALT_GATE   0x001u /**< altitude at or below the descriptor's gate altitude */
#define PHASE_COND_SPEED_GATE 0x002u /**< speed at or below the gate speed (main braking) */
#define PHASE_COND_ARRIVED    0x004u /**< the law's target is reached (position and rate inside tolerance) */
#define PHASE_COND_CONTACT    0x008u /**< touchdown sensed (leg switches), whatever the navigation */
#define PHASE_COND_NAV_LOST   0x010u /**< navigation invalid or stale past its timeout */
#define PHASE_COND_ALT_AHEAD  0x020u /**< the next step will be at or below the gate altitude (alt + vz dt) */
#define PHASE_COND_FLOOR      0x040u /**< safety net: altitude at or below the descriptor's floor */
#define PHASE_COND_TIMEOUT    0x080u /**< safety net: time in the phase above the descriptor's timeout */
#define PHASE_COND_NAV_GOOD   0x100u /**< navigation valid again for the recovery time (hysteresis) */
#define PHASE_COND_HOLD_DONE  0x200u /**< the hold stage's time is over and its site request answered or timed out */

/** Entry actions (fsw.c enter_phase). */
typedef enum {
    PHASE_ENTRY_NONE = 0,     /**< nothing (the target and the law's state carry over) */
    PHASE_ENTRY_FRAME_BELOW,  /**< target frame at the point below (fast adjustment's fallback) */
    PHASE_ENTRY_COARSE_IMAGE, /**< target frame at the point below, coarse image requested there */
    PHASE_ENTRY_FINE_IMAGE,   /**< fine image requested over the current target (the coarse site) */
    PHASE_ENTRY_END_IMAGING   /**< any outstanding request dropped */
} phase_entry_t;

/** The laws (one module each, see fsw.h). */
typedef enum {
    PHASE_LAW_NONE = 0,        /**< no hold stage */
    PHASE_LAW_MAIN_BRAKING,    /**< main_braking.h */
    PHASE_LAW_FAST_ADJUSTMENT, /**< fast_adjustment.h, the quintic velocity targeting as its fallback */
    PHASE_LAW_DESCENT,         /**< the descent law of the configuration (descent_law): the quintic law
                                *   (quintic_law.h, PLAN mode, default) or the coast-brake law
                                *   (coast_brake.h), to the descriptor's target above the target point */
    PHASE_LAW_QUINTIC_HOLD,    /**< quintic_law.h in HOLD mode: station keeping at the target */
    PHASE_LAW_ENGINE_OFF,      /**< engine off, axis vertical */
    PHASE_LAW_SAFE_HOLD,       /**< thrust at the estimated weight along the last known up */
    PHASE_LAW_IGNITION_COAST   /**< engine off, axis at the braking law's entry direction, while the
                                *   targeting chooses the ignition time (main braking's hold stage) */
} phase_law_t;

/**
 * The law that flies a step, as the output and housekeeping report it: FSW_LAWS(X) expands
 * X(enumerator, "report_name", "summary") for each, in order (the value is its position). The
 * plant's monitor and the Python tools parse these X(...) lines (report.json phases[].law). The
 * law flown is what runs, fallbacks included: the fast-adjustment law's velocity targeting and the
 * coast-brake law's capture are "quintic".
 */
#define FSW_LAWS(X) \
    X(FSW_LAW_NONE,            "none",            "no law has run yet") \
    X(FSW_LAW_TABLE,           "table",           "main braking: the thrust-angle table and its altitude/rate loop") \
    X(FSW_LAW_FAST_ADJUSTMENT, "fast_adjustment", "the nulling-rotation law of fast adjustment") \
    X(FSW_LAW_QUINTIC,         "quintic",         "the quintic throttle law, re-solved each step") \
    X(FSW_LAW_COAST_BRAKE,     "coast_brake",     "coast at minimum thrust, then a constant-deceleration burn") \
    X(FSW_LAW_HOLD,            "hold",            "the quintic station keeping (the hover)") \
    X(FSW_LAW_ENGINE_OFF,      "engine_off",      "engine off, axis vertical") \
    X(FSW_LAW_SAFE_HOLD,       "safe_hold",       "thrust at the estimated weight along the last known up") \
    X(FSW_LAW_COAST,           "coast",           "engine off before ignition, the predictor choosing the ignition time")

#define FSW_LAW_ENUMERATOR_(id, name, summary) id,
typedef enum {
    FSW_LAWS(FSW_LAW_ENUMERATOR_)
    FSW_LAW_COUNT
} fsw_law_t;

/** Altitudes of the configuration a descriptor refers to (fsw.c phase_altitude). */
typedef enum {
    PHASE_ALT_NONE = 0,   /**< none */
    PHASE_ALT_BRAKING_END,/**< braking_end_alt_m (3 km) */
    PHASE_ALT_FAST_END,   /**< fast_end_alt_m (2.4 km) */
    PHASE_ALT_HOVER,      /**< hover_alt_m (100 m, rate 0) */
    PHASE_ALT_HOVER_FLOOR,/**< hover_alt_m - coarse_floor_margin_m */
    PHASE_ALT_FINE_END,   /**< fine_end_alt_m (30 m, at most fine_end_vz_mps) */
    PHASE_ALT_FINE_FLOOR, /**< fine_end_alt_m - gate_margin_m */
    PHASE_ALT_CUTOFF,     /**< cutoff_alt_m (4 m, rate 0) */
    PHASE_ALT_CUTOFF_FLOOR,/**< cutoff_alt_m - gate_margin_m / 2 */
    PHASE_ALT_BRAKING_FLOOR/**< braking_end_alt_m - braking_floor_margin_m (main braking's safety net) */
} phase_alt_t;

/** Timeouts of the configuration a descriptor refers to. */
typedef enum {
    PHASE_TIMEOUT_NONE = 0,
    PHASE_TIMEOUT_COARSE,   /**< coarse_timeout_s */
    PHASE_TIMEOUT_FREE_FALL /**< freefall_timeout_s (no contact signal: counts as touchdown) */
} phase_timeout_t;

/** Reaction to lost navigation. */
typedef enum {
    PHASE_NAV_LOST_SAFE_HOLD = 0, /**< go to safe hold (and back when navigation is good again) */
    PHASE_NAV_LOST_DEAD_RECKON,   /**< keep flying the law on the last good state propagated with the
                                   *   flight software's own commands, until navigation returns */
    PHASE_NAV_LOST_CONTINUE       /**< nothing to do (engine off, terminal, or safe hold itself) */
} phase_nav_lost_t;

/** The next phase of safe hold: the phase navigation was lost in. */
#define PHASE_RESUME PHASE_COUNT

typedef struct {
    phase_entry_t entry;       /**< entry action */
    phase_law_t hold_law;      /**< law of the hold stage (PHASE_LAW_NONE: none); it ends on HOLD_DONE */
    phase_alt_t hold_target;   /**< the hold stage's target (quintic hold: altitude, rate 0) */
    phase_law_t law;           /**< law of the phase (after the hold stage) */
    phase_alt_t target;        /**< the law's vertical target (coast-brake, quintic hold) */
    uint32_t end_when;         /**< condition bits, any of which ends the phase (after the hold stage) */
    phase_alt_t gate_alt;      /**< altitude of PHASE_COND_ALT_GATE and PHASE_COND_ALT_AHEAD */
    phase_alt_t floor_alt;     /**< safety net: altitude of PHASE_COND_FLOOR */
    phase_timeout_t timeout;   /**< safety net: PHASE_COND_TIMEOUT */
    fsw_phase_t next;          /**< phase after the end condition or the safety net (PHASE_RESUME: back) */
    phase_nav_lost_t nav_lost; /**< reaction to PHASE_COND_NAV_LOST */
    uint8_t terminal;          /**< 1: no way out but contact (touchdown, safe hold), 0 otherwise */
} phase_desc_t;

/** The descriptor of phase p (NULL when p is not a phase). */
const phase_desc_t *phase_desc(fsw_phase_t p);
/**
 * Next phase from the current one, this step's condition bits, and the phase safe hold resumes
 * (the phase navigation was lost in). Pure. In the hold stage (in_hold = 1) the end condition
 * does not fire (contact, navigation loss and the safety net do).
 */
fsw_phase_t phase_next(fsw_phase_t current, uint32_t conditions, int in_hold, fsw_phase_t resume);
/** 1 when the hold stage of phase p is over under these conditions (it has one and HOLD_DONE holds). */
int phase_hold_over(fsw_phase_t p, uint32_t conditions);
/** Short snake_case name of a phase, as used in reports ("main_braking", ...). */
const char *phase_name(fsw_phase_t p);
/** Short snake_case name of a law flown, as used in reports ("quintic", ...; "invalid" if not a law). */
const char *fsw_law_name(fsw_law_t law);
/** 1 for terminal states (touchdown, safe hold), else 0. */
int phase_is_terminal(fsw_phase_t p);

#endif /* FSW_PHASE_H */
