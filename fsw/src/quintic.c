/**
 * @file quintic.c
 * @brief Quintic boundary-value polynomial (see quintic.h).
 */
#include "fsw/quintic.h"

#include <math.h>

double quintic_pos(const quintic_t *q, double t_s)
{
    const double *c = q->c;
    const double t = t_s;
    return c[0] + (t * (c[1] + (t * (c[2] + (t * (c[3] + (t * (c[4] + (t * c[5])))))))));
}
