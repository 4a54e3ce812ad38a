/**
 * @file quintic.h
 * @brief Quintic polynomial between two boundary states (position, rate, acceleration).
 *
 * p(t) = c0 + c1 t + ... + c5 t^5 on t in [0, T]. Matching (p, p', p'') at both ends defines
 * it uniquely; it is the minimum-jerk-squared path between them. Used for the vertical throttle
 * law and the horizontal divert (re-solved every step from the current state).
 */
#ifndef FSW_QUINTIC_H
#define FSW_QUINTIC_H

#include <math.h>
#include <stdbool.h>

#define QUINTIC_NCOEF 6

/** Boundary conditions of one axis. Units are the caller's (here m, m/s, m/s^2). */
typedef struct {
    double p0; /**< position at t = 0 */
    double v0; /**< rate at t = 0 */
    double a0; /**< acceleration at t = 0 */
    double pf; /**< position at t = T */
    double vf; /**< rate at t = T */
    double af; /**< acceleration at t = T */
} quintic_bc_t;

typedef struct {
    double c[QUINTIC_NCOEF]; /**< coefficients, c[i] multiplies t^i */
    double T_s;              /**< [s] duration */
} quintic_t;

/* Inline (with the evaluators below): the time-to-go search solves 3 axes per candidate. */
static inline bool quintic_bc_finite(const quintic_bc_t *bc)
{
    return (isfinite(bc->p0) != 0) && (isfinite(bc->v0) != 0) && (isfinite(bc->a0) != 0) &&
           (isfinite(bc->pf) != 0) && (isfinite(bc->vf) != 0) && (isfinite(bc->af) != 0);
}

/**
 * Solve for the coefficients. Returns false (q untouched) when T_s is not a finite positive
 * number or any boundary value is not finite.
 */
static inline bool quintic_solve(const quintic_bc_t *bc, double T_s, quintic_t *q)
{
    bool ok = false;
    if ((isfinite(T_s) != 0) && (T_s > 0.0) && quintic_bc_finite(bc)) {
        const double T = T_s;
        const double T2 = T * T;
        const double T3 = T2 * T;
        const double dp = bc->pf - bc->p0;
        /* Closed form of the 3x3 system for c3..c5 (c0..c2 follow from the start state). */
        const double c3 = ((20.0 * dp) - (((8.0 * bc->vf) + (12.0 * bc->v0)) * T) -
                           (((3.0 * bc->a0) - bc->af) * T2)) / (2.0 * T3);
        const double c4 = ((-30.0 * dp) + (((14.0 * bc->vf) + (16.0 * bc->v0)) * T) +
                           (((3.0 * bc->a0) - (2.0 * bc->af)) * T2)) / (2.0 * T3 * T);
        const double c5 = ((12.0 * dp) - (((6.0 * bc->vf) + (6.0 * bc->v0)) * T) -
                           ((bc->a0 - bc->af) * T2)) / (2.0 * T3 * T2);
        if ((isfinite(c3) != 0) && (isfinite(c4) != 0) && (isfinite(c5) != 0)) {
            q->c[0] = bc->p0;
            q->c[1] = bc->v0;
            q->c[2] = 0.5 * bc->a0;
            q->c[3] = c3;
            q->c[4] = c4;
            q->c[5] = c5;
            q->T_s = T;
            ok = true;
        }
    }
    return ok;
}

/* Position, rate, acceleration, jerk at time t (t is not clamped to [0, T]). Inline: the
 * time-to-go search evaluates them 16 x 7 times per candidate (the call cost was most of it). */
double quintic_pos(const quintic_t *q, double t_s);
static inline double quintic_vel(const quintic_t *q, double t_s)
{
    const double *c = q->c;
    const double t = t_s;
    return c[1] + (t * ((2.0 * c[2]) + (t * ((3.0 * c[3]) + (t * ((4.0 * c[4]) + (t * 5.0 * c[5])))))));
}

static inline double quintic_acc(const quintic_t *q, double t_s)
{
    const double *c = q->c;
    const double t = t_s;
    return (2.0 * c[2]) + (t * ((6.0 * c[3]) + (t * ((12.0 * c[4]) + (t * 20.0 * c[5])))));
}

static inline double quintic_jerk(const quintic_t *q, double t_s)
{
    const double *c = q->c;
    const double t = t_s;
    return (6.0 * c[3]) + (t * ((24.0 * c[4]) + (t * 60.0 * c[5])));
}

#endif /* FSW_QUINTIC_H */
