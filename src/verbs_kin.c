/* verbs_kin.c - fk, jac, rank: one record of q in, one record of items out. */
#include "cli.h"
#include "ik.h"

#include <stdio.h>

static int eval_fk(ctx *c, const double *q, dh_item *it)
{
    dh_fk(c->m, q, c->k);
    int n = 0;
    if (c->o->all) {
        for (int i = 0; i < c->m->nlink; i++) dhu_frame_to44(&c->k->frame[i], c->T + 16 * i);
        it[n++] = (dh_item){ .key = "frames", .kind = DH_ITEM_MATRICES, .rows = c->m->nlink, .v = c->T };
    }
    double *T = c->T + 16 * c->m->nlink;
    dhu_frame_to44(&c->k->tool, T);
    it[n++] = (dh_item){ .key = "T", .kind = DH_ITEM_MATRIX, .rows = 4, .cols = 4, .v = T };
    return n + pose_fk_items(c, it + n);
}

static int eval_jac(ctx *c, const double *q, dh_item *it)
{
    dh_fk(c->m, q, c->k);
    dh_jac_tool(c->m, c->k, c->o->tool_axes, c->J);
    it[0] = (dh_item){ .key = "J", .kind = DH_ITEM_MATRIX, .rows = 6, .cols = c->m->nq, .v = c->J };
    int a = pose_jac_items(c, it + 1);
    return a < 0 ? -1 : 1 + a;
}

static int eval_rank(ctx *c, const double *q, dh_item *it)
{
    dh_fk(c->m, q, c->k);
    dh_jac_tool(c->m, c->k, c->o->tool_axes, c->J);
    int task = c->o->task ? c->o->task : c->m->task;
    dh_rank *r = c->r;
    if (dh_rank_eval(c->J, task, c->o->tol, r)) {
        snprintf(c->err, sizeof c->err, "the Jacobian is not finite at this configuration");
        return -1;
    }
    int n = 0;
    it[n++] = (dh_item){ .key = "rank", .kind = DH_ITEM_INT, .i = r->rank };
    it[n++] = (dh_item){ .key = "full", .kind = DH_ITEM_INT, .i = r->full };
    it[n++] = (dh_item){ .key = "singular", .kind = DH_ITEM_BOOL, .i = r->singular };
    it[n++] = (dh_item){ .key = "manipulability", .kind = DH_ITEM_NUMBER, .x = r->manipulability };
    it[n++] = (dh_item){ .key = "condition", .kind = DH_ITEM_NUMBER, .x = r->condition };
    it[n++] = (dh_item){ .key = "sigma", .kind = DH_ITEM_VECTOR, .cols = r->k, .v = r->sigma };
    it[n++] = (dh_item){ .key = "lost", .kind = DH_ITEM_LIST, .rows = r->nlost, .cols = r->m, .v = r->lost };
    it[n++] = (dh_item){ .key = "null", .kind = DH_ITEM_LIST, .rows = r->nnull, .cols = c->m->nq, .v = r->null };
    it[n++] = (dh_item){ .key = "task", .kind = DH_ITEM_STRING, .s = c->task_name };
    /* a six-joint arm names its singularity from the geometry of its axes (rank.h) */
    int bits = r->singular ? DH_SING_OTHER : 0;
    if (r->singular && task == DH_TASK_ALL && dh_sing_applies(c->m)) {
        double meas[3];
        dh_sing_measures(c->m, c->k, dh_arm_length(c->m), meas);
        bits = dh_sing_class(meas, r->full - r->rank);
    }
    it[n++] = (dh_item){ .key = "singularity", .kind = DH_ITEM_STRING, .s = dh_sing_name(bits) };
    return n;
}

const verb verb_fk = { .name = "fk", .groups = 1, .eval = eval_fk, .setup = pose_setup,
    .summary = "tool pose T (4x4); --all adds every link frame, --rot the angles, --links the A_i",
    .opts = OPT_VALUES | OPT_ALL | OPT_ROT | OPT_LCM | OPT_ECHO, .deg_groups = 1, .in = { "q" }, .lcm_type = DHL_POSE };
const verb verb_jac = { .name = "jac", .groups = 1, .eval = eval_jac, .setup = pose_setup,
    .summary = "geometric Jacobian (6 x n) at the tool origin; --analytic adds Ja",
    .opts = OPT_VALUES | OPT_FRAME | OPT_ANALYTIC | OPT_LCM | OPT_ECHO, .deg_groups = 1, .in = { "q" }, .lcm_type = DHL_JACOBIAN };
const verb verb_rank = { .name = "rank", .groups = 1, .eval = eval_rank,
    .summary = "singular values, rank, manipulability, lost directions, null motions",
    .opts = OPT_VALUES | OPT_FRAME | OPT_TASK | OPT_TOL | OPT_LCM | OPT_ECHO, .deg_groups = 1, .in = { "q" },
    .lcm_type = DHL_JACOBIAN };
