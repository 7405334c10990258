/* verbs_ik_all.c - ik --all (every closed-form solution of a pose) and ik --track (along
 * a stream of poses, the solution nearest the previous answer).  ik's setup and eval in
 * verbs_ik.c hand over here once the target is read. */
#include "cli.h"
#include "ik.h"
#include "ik_analytic.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TRACK_JUMP 0.5      /* rad: a larger step between answers is reported */
#define WRAP_MAX 4096       /* --wrap: turns of one pose at most */

typedef struct dh_ws_ika {
    dh_ika *a;
    dh_ika_sol s;
    double tol, jump;
    long cap;                   /* rows of sol */
    double *sol;                /* (cap x 6) the solutions shown */
    const char **branch, **sing;    /* (cap) */
    char names[DH_IKA_MAX][96]; /* label of each raw solution */
    double prev[6], q[6];
    int have_prev;              /* --track: an answer (or a start) to stay near */
    void (*next_teardown)(ctx *c);
} ika_ws;

static void teardown_ik_all(ctx *c)
{
    ika_ws *w = c->ika;
    if (!w) return;
    void (*next)(ctx *) = w->next_teardown;
    dh_ika_free(w->a);
    free(w->sol);
    free(w->branch);
    free(w->sing);
    free(w);
    c->ika = NULL;
    if (next) next(c);
}

/* nothing for the numeric ik (c->ika stays NULL) */
int setup_ik_all(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    const char *mode = o->all ? "--all" : "--track";
    if (o->all && o->track) { snprintf(c->err, sizeof c->err, "give ik --all or ik --track, not both"); return 1; }
    if (o->wrap && !o->all) { snprintf(c->err, sizeof c->err, "--wrap applies to ik --all"); return 1; }
    if ((o->jump > 0 || o->from) && !o->track) { snprintf(c->err, sizeof c->err, "--jump and --from apply to ik --track"); return 1; }
    if (!o->all && !o->track) return 0;     /* the numeric ik */
    if (o->pose == POSE_POSITION) { snprintf(c->err, sizeof c->err, "ik %s needs a whole pose (--pose matrix or quat)", mode); return 1; }
    if (o->task && o->task != DH_TASK_ALL) { snprintf(c->err, sizeof c->err, "ik %s solves the six task rows only", mode); return 1; }
    if (o->all && o->format == DH_CSV) {
        snprintf(c->err, sizeof c->err, "ik --all: the count of columns changes with the record; use plain or json");
        return 1;
    }
    ika_ws *w = calloc(1, sizeof *w);
    if (!w) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    w->next_teardown = c->teardown;
    c->teardown = teardown_ik_all;
    c->ika = w;
    char why[200];
    if (!(w->a = dh_ika_alloc(m, why, sizeof why))) { snprintf(c->err, sizeof c->err, "ik %s: %s", mode, why); return 1; }
    w->tol = o->residual > 0 ? o->residual : DH_IK_TOL;
    w->jump = o->jump > 0 ? o->jump : TRACK_JUMP;
    if (o->from) {
        int k = dh_config_find(m, o->from);
        if (k < 0) { snprintf(c->err, sizeof c->err, "--from: no configuration '%s' in the robot file", o->from); return 1; }
        memcpy(w->prev, m->config_q + (size_t)k * m->nq, sizeof w->prev);
    }
    /* --wrap: every turn inside the limits, 8 branches of them at most */
    w->cap = DH_IKA_MAX;
    if (o->wrap) {
        double zero[6] = { 0 };
        long turns = dh_ika_turns(m, zero, NULL, 0);
        if (turns > WRAP_MAX) {
            snprintf(c->err, sizeof c->err, "ik --all --wrap: the limits hold %ld turns of a solution (%d at most)", turns, WRAP_MAX);
            return 1;
        }
        w->cap = DH_IKA_MAX * (turns > 0 ? turns : 1);
    }
    w->sol = malloc((size_t)w->cap * 6 * sizeof *w->sol);
    w->branch = malloc((size_t)w->cap * sizeof *w->branch);
    w->sing = malloc((size_t)w->cap * sizeof *w->sing);
    if (!w->sol || !w->branch || !w->sing) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    return 0;
}

/* q moved by whole turns to the one nearest near inside the limits (--limits ignore: the
 * limits left out); 0, or 1 when no turn is inside */
static int fit(const ctx *c, double *q, const double *near)
{
    if (c->o->limits != LIMITS_IGNORE) return dh_ika_fit_limits(c->m, q, near);
    for (int i = 0; i < 6; i++)
        if (c->m->q_revolute[i]) {
            double z = near ? near[i] : 0;
            q[i] = z + remainder(q[i] - z, 2 * M_PI);
        }
    return 0;
}

static int eval_all(ctx *c, ika_ws *w, const dh_frame *t, const double *seed, dh_item *it)
{
    const dh_model *m = c->m;
    dh_ika_sol *s = &w->s;
    dh_ika_solve(m, w->a, t, seed, w->tol, s);
    long k = 0;
    for (int i = 0; i < s->count; i++) {
        double q[6];
        memcpy(q, s->q[i], sizeof q);
        if (fit(c, q, NULL)) continue;
        int sing = s->sing[i];
        dh_ika_label_name(s->label[i], w->names[i], sizeof w->names[i]);
        long n = 1;
        if (c->o->wrap && c->o->limits != LIMITS_IGNORE) n = dh_ika_turns(m, q, w->sol + k * 6, w->cap - k);
        else memcpy(w->sol + k * 6, q, sizeof q);
        for (long r = 0; r < n && k < w->cap; r++, k++) {
            w->branch[k] = w->names[i];
            w->sing[k] = dh_sing_name(sing);
        }
    }
    if (c->o->deg)
        for (long r = 0; r < k; r++)
            for (int j = 0; j < 6; j++) if (m->q_revolute[j]) w->sol[r * 6 + j] *= 180 / M_PI;
    if (k == 0) {
        c->soft_fail = 1;
        if (s->count) snprintf(c->err, sizeof c->err, "no solution inside the joint limits (%d outside)", s->count);
        else snprintf(c->err, sizeof c->err, "no solution: the pose is out of reach");
    }
    int n = 0;
    it[n++] = (dh_item){ .key = "count", .kind = DH_ITEM_INT, .i = k };
    it[n++] = (dh_item){ .key = "solutions", .kind = DH_ITEM_MATRIX, .rows = (int)k, .cols = 6, .v = w->sol };
    it[n++] = (dh_item){ .key = "branch", .kind = DH_ITEM_STRINGS, .rows = (int)k, .ss = w->branch };
    it[n++] = (dh_item){ .key = "structure", .kind = DH_ITEM_STRING, .s = dh_ika_structure(w->a) };
    it[n++] = (dh_item){ .key = "singularity", .kind = DH_ITEM_STRINGS, .rows = (int)k, .ss = w->sing };
    return n;
}

static int eval_track(ctx *c, ika_ws *w, const dh_frame *t, const double *seed, dh_item *it)
{
    const dh_model *m = c->m;
    dh_ika_sol *s = &w->s;
    /* a record's seed starts the track afresh */
    int first = !w->have_prev || seed;
    if (seed) memcpy(w->prev, seed, sizeof w->prev);
    dh_ika_solve(m, w->a, t, w->prev, w->tol, s);
    int best = -1;
    double dbest = INFINITY;
    for (int i = 0; i < s->count; i++) {
        double q[6];
        memcpy(q, s->q[i], sizeof q);
        if (fit(c, q, w->prev)) continue;
        double d = dhu_max_abs_diff(6, q, w->prev);
        if (d < dbest) { dbest = d; best = i; memcpy(w->q, q, sizeof q); }
    }
    int ok = best >= 0;
    double residual = 0;
    if (ok) residual = s->residual[best];
    else {
        /* out of reach: the previous answer again, marked */
        double e[6];
        memcpy(w->q, w->prev, sizeof w->q);
        dh_fk(m, w->q, c->k);
        dhu_pose_error(t, &c->k->tool, e);
        for (int i = 0; i < 6; i++) residual += e[i] * e[i];
        residual = sqrt(residual);
        c->soft_fail = 1;
        snprintf(c->err, sizeof c->err, s->count ? "no solution inside the joint limits: the previous answer repeated"
                 : "no solution: the pose is out of reach; the previous answer repeated");
    }
    if (ok && !first && dbest > w->jump) {
        int j = 0;
        for (int i = 1; i < 6; i++) if (fabs(w->q[i] - w->prev[i]) > fabs(w->q[j] - w->prev[j])) j = i;
        c->soft_fail = 1;
        snprintf(c->err, sizeof c->err, "jump of %.3g %s in q%d from the previous answer (beyond --jump %.3g): "
                 "a singularity or the edge of reach in between", dbest, m->q_revolute[j] ? "rad" : "m", j + 1, w->jump);
    }
    if (ok) { memcpy(w->prev, w->q, sizeof w->prev); w->have_prev = 1; }
    int n = 0;
    it[n++] = (dh_item){ .key = "q", .kind = DH_ITEM_VECTOR, .cols = m->nq, .v = w->q };
    it[n++] = (dh_item){ .key = "ok", .kind = DH_ITEM_BOOL, .i = ok };
    it[n++] = (dh_item){ .key = "residual", .kind = DH_ITEM_NUMBER, .x = residual };
    it[n++] = (dh_item){ .key = "iterations", .kind = DH_ITEM_INT, .i = s->steps };
    return n;
}

int eval_ik_all(ctx *c, const dh_frame *t, const double *seed, dh_item *it)
{
    ika_ws *w = c->ika;
    return c->o->track ? eval_track(c, w, t, seed, it) : eval_all(c, w, t, seed, it);
}
