/**
 * @file divert.c
 * @brief Horizontal divert geometry and boundary conditions (see divert.h).
 */
#include "fsw/divert.h"

#include <math.h>

bool divert_frame(vec3_t origin_mci_m, target_frame_t *f)
{
    vec3_t up;
    bool ok = vec3_unit(origin_mci_m, 1.0, &up);
    if (ok) {
        ok = vec3_enu_frame(up, &f->enu);
        f->origin_mci_m = origin_mci_m;
    }
    return ok;
}

bool divert_site_point(vec3_t anchor_mci_m, double east_m, double north_m, double max_offset_m,
                       vec3_t *site_mci_m)
{
    target_frame_t a;
    bool ok = (isfinite(east_m) != 0) && (isfinite(north_m) != 0) &&
              (hypot(east_m, north_m) <= max_offset_m) && divert_frame(anchor_mci_m, &a);
    if (ok) {
        const double radius_m = vec3_norm(anchor_mci_m);
        const vec3_t moved = vec3_add(anchor_mci_m, vec3_from_enu(&a.enu, vec3_make(east_m, north_m, 0.0)));
        vec3_t dir;
        ok = vec3_unit(moved, 1.0, &dir);
        if (ok) {
            *site_mci_m = vec3_scale(dir, radius_m);
        }
    }
    return ok;
}

void divert_to_frame(const target_frame_t *f, vec3_t r_mci_m, vec3_t v_mci_mps, vec3_t a_mci_mps2, vec3_t *p_enu_m,
                     vec3_t *v_enu_mps, vec3_t *a_enu_mps2)
{
    *p_enu_m = vec3_to_enu(&f->enu, vec3_sub(r_mci_m, f->origin_mci_m));
    *v_enu_mps = vec3_to_enu(&f->enu, v_mci_mps);
    *a_enu_mps2 = vec3_to_enu(&f->enu, a_mci_mps2);
}

static void set_axis(quintic_bc_t *b, double p0, double v0, double a0, double pf, double vf, double af)
{
    b->p0 = p0;
    b->v0 = v0;
    b->a0 = a0;
    b->pf = pf;
    b->vf = vf;
    b->af = af;
}

void divert_horizontal_bc(divert_mode_t mode, vec3_t p_enu_m, vec3_t v_enu_mps, vec3_t a_enu_mps2, plan_bc_t *bc)
{
    const plan_end_t end = (mode == DIVERT_NULL_VELOCITY) ? PLAN_END_FREE_POS : PLAN_END_FIXED;
    set_axis(&bc->axis[0], p_enu_m.x, v_enu_mps.x, a_enu_mps2.x, 0.0, 0.0, 0.0);
    set_axis(&bc->axis[1], p_enu_m.y, v_enu_mps.y, a_enu_mps2.y, 0.0, 0.0, 0.0);
    bc->end[0] = end;
    bc->end[1] = end;
}

void divert_vertical_bc(vec3_t p_enu_m, vec3_t v_enu_mps, vec3_t a_enu_mps2, double alt_m, double vz_mps,
                        double az_mps2, plan_end_t end, plan_bc_t *bc)
{
    set_axis(&bc->axis[PLAN_AXIS_UP], p_enu_m.z, v_enu_mps.z, a_enu_mps2.z, alt_m, vz_mps, az_mps2);
    bc->end[PLAN_AXIS_UP] = end;
}
