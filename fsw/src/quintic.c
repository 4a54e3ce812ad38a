/**
 * @file quintic.c
 * @brief Quintic boundary-value polynomial (see quintic.h).
 */
#include "fsw/quintic.h"

#include <math.h>

static bool all_finite(const quintic_bc_t *bc)
{
    return (isfinite(bc->p0) != 0) && (isfinite(bc->v0) != 0) && (isfinite(bc->a0) != 0) &&
           (isfinite(bc->pf) != 0) && (isfinite(bc->vf) != 0) && (isfinite(bc->af) != 0);
}

bool quintic_solve(const quintic_bc_t *bc, double T_s, quintic_t *q)
{
    bool ok = false;
    if ((isfinite(T_s) != 0) && (T_s > 0.0) && all_finite(bc)) {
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
