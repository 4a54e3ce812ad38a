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
/** Position, rate, acceleration, jerk at time t (t is not clamped to [0, T]). */
double quintic_pos(const quintic_t *q, double t_s);
double quintic_vel(const quintic_t *q, double t_s);
double quintic_acc(const quintic_t *q, double t_s);
double quintic_jerk(const quintic_t *q, double t_s);

#endif /* FSW_QUINTIC_H */
