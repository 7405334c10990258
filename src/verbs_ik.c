/* verbs_ik.c - ik: a target pose in, joint values out. */
#include "cli.h"
#include "ik.h"
#include "numio.h"
#include "records.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---- ik ---- */

typedef struct dh_ws_ik {
    dh_ik *ik;
    dh_ik_opts io;
    int pose_n;             /* values of the target: 16, 7 or 3 */
    double *q, *seed;       /* (nq) */
} ik_ws;

static void teardown_ik(ctx *c)
{
    ik_ws *w = c->ik;
    if (!w) return;
    dh_ik_free(w->ik);
    free(w->q);
    free(w);
    c->ik = NULL;
}

static int setup_ik(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    ik_ws *w = calloc(1, sizeof *w);
    if (!w) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    c->ik = w;
    c->teardown = teardown_ik;
    w->ik = dh_ik_alloc(m);
    w->q = calloc(2 * (size_t)m->nq, sizeof(double));
    if (!w->ik || !w->q) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    w->seed = w->q + m->nq;
    dh_ik_defaults(m, &w->io);
    w->io.task = dh_ik_task(m, o->task);
    if (o->pose == POSE_POSITION) w->io.task &= DH_TX | DH_TY | DH_TZ;
    if (!w->io.task) {
        snprintf(c->err, sizeof c->err, "--pose position leaves none of the task rows");
        return 1;
    }
    dh_task_name(w->io.task, c->task_name);
    if (o->iterations > 0) w->io.max_iter = o->iterations;
    if (o->restarts >= 0) w->io.restarts = o->restarts;
    if (o->residual > 0) w->io.tol = o->residual;
    if (o->seed >= 0) w->io.seed = (unsigned long long)o->seed;
    w->pose_n = pose_values(o->pose);
    /* --all and --track refuse what they cannot solve before anything is said */
    if (setup_ik_all(c)) return 1;
    /* a pose target whose rows the task leaves out is not matched there, and ok does not
     * cover them: say so once a stream, unless the rows were chosen (--task, --pose position) */
    if (w->io.task != DH_TASK_ALL && !o->task && o->pose != POSE_POSITION && c->warn) {
        char rows[24], msg[256];
        dh_task_name(DH_TASK_ALL & ~w->io.task, rows);
        snprintf(msg, sizeof msg, "ik: warning: %s solves only the task rows %s; the target's %s %s not "
                 "matched (--task chooses the rows and silences this)", m->name, c->task_name, rows,
                 strchr(rows, ' ') ? "are" : "is");
        c->warn(c, msg);
    }
    return 0;
}

/* the target of a record; nonzero with c->err when it is not a pose */
static int read_target(ctx *c, const ik_ws *w, const double *v, dh_frame *t)
{
    for (int i = 0; i < w->pose_n; i++)
        if (!isfinite(v[i])) { snprintf(c->err, sizeof c->err, "the target is not finite"); return 1; }
    dhu_frame_identity(t);
    if (w->pose_n == 3) {
        memcpy(t->p, v, sizeof t->p);
        return 0;
    }
    if (w->pose_n == 7) {
        memcpy(t->p, v, sizeof t->p);
        /* scaled by its largest component first: 1e300 squared is no zero */
        double big = 0, qn[4];
        for (int k = 0; k < 4; k++) big = fmax(big, fabs(v[3 + k]));
        for (int k = 0; k < 4; k++) qn[k] = big > 0 ? v[3 + k] / big : 0;
        if (dhu_quat_to_rot(qn, t->R)) { snprintf(c->err, sizeof c->err, "the quaternion is zero"); return 1; }
        return 0;
    }
    for (int i = 0; i < 3; i++) {
        memcpy(t->R + 3 * i, v + 4 * i, 3 * sizeof(double));
        t->p[i] = v[4 * i + 3];
    }
    if (v[12] != 0 || v[13] != 0 || v[14] != 0 || v[15] != 1) {
        snprintf(c->err, sizeof c->err, "the last row of T is not 0 0 0 1");
        return 1;
    }
    /* a rotation: R R^T = I and det R = 1, to the rounding of printed matrices */
    double worst = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            const double *a = t->R + 3 * i, *b = t->R + 3 * j;
            double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] - (i == j);
            if (fabs(d) > worst) worst = fabs(d);
        }
    const double *R = t->R;
    double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) + R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (!(worst <= 1e-6) || det < 0) {
        snprintf(c->err, sizeof c->err, "the rotation part of T is not a rotation (|R R^T - I| = %.3g, det %.3g)", worst, det);
        return 1;
    }
    return 0;
}

static int eval_ik(ctx *c, const double *rec, dh_item *it)
{
    const dh_model *m = c->m;
    ik_ws *w = c->ik;
    dh_frame t;
    if (read_target(c, w, rec, &t)) return -1;
    const double *seed = NULL;
    if (c->nvals > w->pose_n) {
        for (int i = 0; i < m->nq; i++) {
            w->seed[i] = rec[w->pose_n + i];
            if (!isfinite(w->seed[i])) { snprintf(c->err, sizeof c->err, "the seed q%d is not finite", i + 1); return -1; }
        }
        seed = w->seed;
    }
    if (c->ika) return eval_ik_all(c, &t, seed, it);
    dh_ik_result r;
    dh_ik_solve(m, &t, seed, &w->io, w->ik, w->q, &r);
    if (!r.ok) {
        c->soft_fail = 1;
        int n = snprintf(c->err, sizeof c->err, "target not reached: residual %.3g after %d iterations from %d starts; ",
                         r.residual, r.iterations, r.starts);
        if (r.sigma_ratio < 1e-3)
            snprintf(c->err + n, sizeof c->err - n, "the nearest configuration found is singular "
                     "(sigma_min/sigma_max %.2g): the target is out of reach", r.sigma_ratio);
        else {
            /* name the coordinates the limits stopped */
            char at[96] = "";
            size_t k = 0;
            for (int i = 0; i < m->nq && k + 8 < sizeof at; i++)
                if (m->has_limit[i] && (w->q[i] <= m->q_lo[i] || w->q[i] >= m->q_hi[i]))
                    k += (size_t)snprintf(at + k, sizeof at - k, "%sq%d", k ? " " : "", i + 1);
            if (k) snprintf(c->err + n, sizeof c->err - n, "the nearest configuration found is not singular "
                            "(sigma_min/sigma_max %.2g) and has %s at a limit: out of reach inside the joint limits",
                            r.sigma_ratio, at);
            else snprintf(c->err + n, sizeof c->err - n, "the nearest configuration found is not singular "
                          "(sigma_min/sigma_max %.2g): a local minimum", r.sigma_ratio);
        }
    }
    int n = 0;
    it[n++] = (dh_item){ .key = "q", .kind = DH_ITEM_VECTOR, .cols = m->nq, .v = w->q };
    it[n++] = (dh_item){ .key = "ok", .kind = DH_ITEM_BOOL, .i = r.ok };
    it[n++] = (dh_item){ .key = "residual", .kind = DH_ITEM_NUMBER, .x = r.residual };
    it[n++] = (dh_item){ .key = "iterations", .kind = DH_ITEM_INT, .i = r.iterations };
    /* the rows ok and residual speak of (json and pretty; plain and csv carry numbers only) */
    it[n++] = (dh_item){ .key = "task", .kind = DH_ITEM_STRING, .s = c->task_name };
    return n;
}

/* a record: the target, then optionally a seed q */
const verb verb_ik = { .name = "ik", .groups = 1, .eval = eval_ik, .setup = setup_ik,
    .summary = "joint values for a tool pose (fk's 16 numbers [+ seed q]): q ok residual iterations",
    .opts = OPT_VALUES | OPT_TASK | OPT_IK | OPT_SEED | OPT_LCM | OPT_ALL, .lead = LEAD_POSE, .optional = 1,
    .deg_groups = 1, .in = { "q" }, .deg_out = { "q" }, .lcm_type = DHL_RECORD };
