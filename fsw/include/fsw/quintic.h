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

/**
 * Solve for the coefficients. Returns false (q untouched) when T_s is not a finite positive
 * number or any boundary value is not finite.
 */
bool quintic_solve(const quintic_bc_t *bc, double T_s, quintic_t *q);
/* Position, rate, acceleration, jerk at time t (t is not clamped to [0, T]). Inline: the
 * time-to-go search evaluates them 16 x 7 times per candidate (the call cost was most of it). */
static inline double quintic_pos(const quintic_t *q, double t_s)
{
    const double *c = q->c;
    const double t = t_s;
    return c[0] + (t * (c[1] + (t * (c[2] + (t * (c[3] + (t * (c[4] + (t * c[5])))))))));
}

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
