/* verbs_pose.c - what fk --rot, fk --links and jac --analytic add to the records of fk
 * and jac (verbs_kin.c): the orientation in a named form, the link transforms A_i, the
 * analytic Jacobian.  the conventions are pose.h's. */
#include "cli.h"
#include "pose.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct dh_ws_pose {
    double rot[4];          /* the --rot form of the tool's R */
    double phi[3];          /* the --analytic angles */
    double *A;              /* (nlink x 16) link transforms */
    double *Jb;             /* (6 x nq) J in base axes, when --frame tool */
    double *Ja;             /* (6 x nq) analytic Jacobian */
};

static void pose_teardown(ctx *c)
{
    if (!c->pose) return;
    free(c->pose->A); free(c->pose->Jb); free(c->pose->Ja); free(c->pose);
    c->pose = NULL;
}

int pose_setup(ctx *c)
{
    const dh_model *m = c->m;
    struct dh_ws_pose *p = calloc(1, sizeof *p);
    c->pose = p;
    c->teardown = pose_teardown;
    if (!p || !(p->A = calloc((size_t)16 * m->nlink + 1, sizeof *p->A)) ||
        !(p->Jb = calloc((size_t)6 * m->nq + 1, sizeof *p->Jb)) ||
        !(p->Ja = calloc((size_t)6 * m->nq + 1, sizeof *p->Ja))) {
        snprintf(c->err, sizeof c->err, "out of memory");
        return 1;
    }
    return 0;
}

/* --rot and --links after fk's items (dh_fk done): how many items */
int pose_fk_items(ctx *c, dh_item *it)
{
    const dh_model *m = c->m;
    struct dh_ws_pose *p = c->pose;
    int n = 0, form = c->o->rot;
    const double *R = c->k->tool.R;
    switch (form) {
    case DH_ROT_RPY: dhu_rot_rpy(R, p->rot); break;
    case DH_ROT_ZYZ: dhu_rot_zyz(R, p->rot); break;
    case DH_ROT_QUAT: dhu_rot_quat(R, p->rot); break;
    case DH_ROT_AXIS: dhu_rot_axis(R, p->rot); break;
    }
    if (form) it[n++] = (dh_item){ .key = dh_rot_key(form), .kind = DH_ITEM_VECTOR, .cols = dh_rot_size(form), .v = p->rot };
    if (c->o->links) {
        /* A_i = T_(i-1)^i of link i alone, its joint variable from dh_fk (k->v) */
        for (int i = 0; i < m->nlink; i++) {
            double th = m->link_theta0[i], d = m->link_d0[i];
            if (m->link_type[i] == DH_REVOLUTE) th += c->k->v[i];
            if (m->link_type[i] == DH_PRISMATIC) d += c->k->v[i];
            dh_frame f;
            dhu_dh(m->convention, m->link_a[i], m->link_alpha[i], d, th, &f);
            dhu_frame_to44(&f, p->A + 16 * i);
        }
        it[n++] = (dh_item){ .key = "A", .kind = DH_ITEM_MATRICES, .rows = m->nlink, .v = p->A };
    }
    return n;
}

/* --analytic after jac's J (dh_fk done): Ja = blkdiag(I, E) J in base axes; 0 items
 * without it, -1 with c->err where the angles are singular */
int pose_jac_items(ctx *c, dh_item *it)
{
    const dh_model *m = c->m;
    struct dh_ws_pose *p = c->pose;
    int form = c->o->analytic, nq = m->nq;
    if (!form) return 0;
    const double *J = c->J;
    if (c->o->tool_axes) {
        dh_jac_tool(m, c->k, 0, p->Jb);
        J = p->Jb;
    }
    double E[9];
    const double *R = c->k->tool.R;
    int bad;
    if (form == DH_ROT_RPY) {
        dhu_rot_rpy(R, p->phi);
        bad = dhu_rate_rpy(p->phi, E);
    } else {
        dhu_rot_zyz(R, p->phi);
        bad = dhu_rate_zyz(p->phi, E);
    }
    if (bad) {
        char x[40];
        snprintf(x, sizeof x, "%.3g", form == DH_ROT_RPY ? cos(p->phi[1]) : sin(p->phi[1]));
        snprintf(c->err, sizeof c->err, "the analytic Jacobian (%s) is singular here: %s = %s (%s)",
                 dh_rot_key(form), form == DH_ROT_RPY ? "cos(pitch)" : "sin(b)", x,
                 form == DH_ROT_RPY ? "gimbal lock: pitch = +-90 deg" : "b = 0 or 180 deg");
        return -1;
    }
    memcpy(p->Ja, J, sizeof(double) * 3 * nq);
    for (int r = 0; r < 3; r++)
        for (int j = 0; j < nq; j++)
            p->Ja[(3 + r) * nq + j] = E[3 * r] * J[3 * nq + j] + E[3 * r + 1] * J[4 * nq + j] + E[3 * r + 2] * J[5 * nq + j];
    it[0] = (dh_item){ .key = "Ja", .kind = DH_ITEM_MATRIX, .rows = 6, .cols = nq, .v = p->Ja };
    return 1;
}
