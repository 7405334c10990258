/* verbs_ik.c - ik: a target pose in, joint values out; scan: samples of the configuration
 * space with manipulability, sigma_min, rank, class of singularity and tool position. */
#include "cli.h"
#include "ik.h"
#include "numio.h"
#include "records.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---- ik ---- */

typedef struct {
    dh_ik *ik;
    dh_ik_opts io;
    int pose_n;             /* values of the target: 16, 7 or 3 */
    double *q, *seed;       /* (nq) */
} ik_ws;

static const int pose_values[3] = { 16, 7, 3 };

static void teardown_ik(ctx *c)
{
    ik_ws *w = c->ext;
    if (!w) return;
    dh_ik_free(w->ik);
    free(w->q);
    free(w);
    c->ext = NULL;
}

static int setup_ik(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    ik_ws *w = calloc(1, sizeof *w);
    if (!w) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    c->ext = w;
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
    if (o->iterations > 0) w->io.max_iter = o->iterations;
    if (o->restarts >= 0) w->io.restarts = o->restarts;
    if (o->residual > 0) w->io.tol = o->residual;
    if (o->seed >= 0) w->io.seed = (unsigned long long)o->seed;
    w->pose_n = pose_values[o->pose];
    /* a record: the target, then optionally a seed q */
    c->rec_min = w->pose_n;
    c->rec_max = w->pose_n + m->nq;
    c->rec_q = w->pose_n;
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
        if (dhu_quat_to_rot(v + 3, t->R)) { snprintf(c->err, sizeof c->err, "the quaternion is zero"); return 1; }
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
    ik_ws *w = c->ext;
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

/* ---- scan ---- */

typedef struct {
    int vary[DH_MAX_Q];     /* coordinates that vary */
    double lo[DH_MAX_Q], hi[DH_MAX_Q];
    double q[DH_MAX_Q], base[DH_MAX_Q];
    int nvary;
    long long total;
    double L;
} scan_ws;

/* "q2=-1:1" or "q2=0.5"; returns the coordinate (0-based) or -1 */
static int parse_range(const dh_model *m, const char *s, int deg, double *lo, double *hi)
{
    if (s[0] != 'q') return -1;
    char *end;
    long i = strtol(s + 1, &end, 10);
    if (end == s + 1 || *end != '=' || i < 1 || i > m->nq) return -1;
    const char *a = end + 1, *colon = strchr(a, ':');
    const char *aend = colon ? colon : a + strlen(a);
    int range = 0;
    size_t used = dhio_parse(a, aend, lo, &range);
    if (!used || a + used != aend || range) return -1;
    *hi = *lo;
    if (colon) {
        const char *b = colon + 1, *bend = b + strlen(b);
        used = dhio_parse(b, bend, hi, &range);
        if (!used || b + used != bend || range) return -1;
    }
    if (!isfinite(*lo) || !isfinite(*hi) || *lo > *hi) return -1;
    if (deg && m->q_revolute[i - 1]) { *lo *= M_PI / 180; *hi *= M_PI / 180; }
    return (int)i - 1;
}

static void teardown_scan(ctx *c)
{
    free(c->ext);
    c->ext = NULL;
}

static int setup_scan(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    scan_ws *w = calloc(1, sizeof *w);
    if (!w) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    c->ext = w;
    c->teardown = teardown_scan;
    w->L = dh_arm_length(m);
    int n = m->nq, have_base = o->nvalues > 0;
    if (have_base) {
        /* the values: one configuration, the centre of the scan */
        size_t len;
        char *line = dh_join_values(o->values, o->nvalues, &len);
        if (!line) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
        unsigned char deg[DH_MAX_Q];
        for (int i = 0; i < n; i++) deg[i] = (unsigned char)(o->deg && m->q_revolute[i]);
        char msg[200];
        int blank, got = dh_parse_record(m, line, len, w->base, n, deg, &blank, msg, sizeof msg);
        free(line);
        if (got < 0) { snprintf(c->err, sizeof c->err, "%s", msg); return 1; }
        if (got != n) { snprintf(c->err, sizeof c->err, "expected %d values (a configuration), got %d", n, got); return 1; }
    }
    for (int i = 0; i < n; i++) {
        w->vary[i] = !have_base;
        if (m->has_limit[i]) { w->lo[i] = m->q_lo[i]; w->hi[i] = m->q_hi[i]; }
        else if (m->q_revolute[i]) { w->lo[i] = -M_PI; w->hi[i] = M_PI; }
        else { w->lo[i] = -1; w->hi[i] = 1; }
    }
    for (int r = 0; r < o->nranges; r++) {
        double lo, hi;
        int i = parse_range(m, o->ranges[r], o->deg, &lo, &hi);
        if (i < 0) {
            snprintf(c->err, sizeof c->err, "bad --range '%s' (qI=LO:HI or qI=VALUE, I in 1..%d, LO <= HI)", o->ranges[r], n);
            return 1;
        }
        w->lo[i] = lo; w->hi[i] = hi;
        w->vary[i] = lo < hi;
        w->base[i] = lo;
    }
    w->nvary = 0;
    for (int i = 0; i < n; i++) w->nvary += w->vary[i];
    if (o->grid > 0) {
        double t = pow((double)o->grid, w->nvary);
        if (t > 1e12) { snprintf(c->err, sizeof c->err, "--grid %ld over %d coordinates is %.3g samples", o->grid, w->nvary, t); return 1; }
        w->total = (long long)llround(t);
    } else w->total = o->samples > 0 ? o->samples : 1000;
    if (w->nvary == 0) w->total = 1;    /* nothing varies: the one configuration */
    return 0;
}

static void progress(long long s, long long total, int *shown)
{
    int pct = (int)(100 * s / (total ? total : 1));
    if (pct == *shown) return;
    *shown = pct;
    char bar[41];
    for (int i = 0; i < 40; i++) bar[i] = i < pct * 40 / 100 ? '#' : '.';
    bar[40] = 0;
    fprintf(stderr, "\rscan [%s] %3d%% %lld/%lld", bar, pct, s, total);
    fflush(stderr);
}

static int run_scan(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    scan_ws *w = c->ext;
    int n = m->nq, task = o->task ? o->task : m->task;
    int classes = dh_sing_applies(m) && task == DH_TASK_ALL;
    unsigned long long rng = o->seed >= 0 ? (unsigned long long)o->seed : 1;
    int tty = isatty(STDERR_FILENO), shown = -1;
    for (long long s = 0; s < w->total; s++) {
        if (tty) progress(s, w->total, &shown);
        if (o->grid > 0) {
            /* the first varying coordinate changes slowest */
            long long idx = s;
            for (int i = n - 1; i >= 0; i--) {
                if (!w->vary[i]) { w->q[i] = w->base[i]; continue; }
                long g = o->grid;
                long k = (long)(idx % g);
                idx /= g;
                w->q[i] = g == 1 ? (w->lo[i] + w->hi[i]) / 2 : w->lo[i] + (w->hi[i] - w->lo[i]) * (double)k / (double)(g - 1);
            }
        } else
            for (int i = 0; i < n; i++)
                w->q[i] = w->vary[i] ? w->lo[i] + (w->hi[i] - w->lo[i]) * dhu_rand(&rng) : w->base[i];
        dh_fk(m, w->q, c->k);
        dh_jac_tool(m, c->k, 0, c->J);
        dh_rank *r = c->r;
        if (dh_rank_eval(c->J, task, o->tol, r)) {
            if (tty) fputs("\r\033[K", stderr);
            snprintf(c->err, sizeof c->err, "sample %lld: the Jacobian is not finite", s + 1);
            errno = 0;
            return EXIT_RECORD;
        }
        if (o->singular_only && !r->singular) continue;
        int bits = 0;
        if (r->singular) {
            if (classes) {
                double meas[3];
                dh_sing_measures(m, c->k, w->L, meas);
                bits = dh_sing_class(meas, r->full - r->rank);
            } else bits = DH_SING_OTHER;
        }
        dh_item it[8];
        int k = 0;
        it[k++] = (dh_item){ .key = "q", .kind = DH_ITEM_VECTOR, .cols = n, .v = w->q };
        it[k++] = (dh_item){ .key = "manipulability", .kind = DH_ITEM_NUMBER, .x = r->manipulability };
        it[k++] = (dh_item){ .key = "sigma_min", .kind = DH_ITEM_NUMBER, .x = r->k ? r->sigma[r->k - 1] : 0 };
        it[k++] = (dh_item){ .key = "rank", .kind = DH_ITEM_INT, .i = r->rank };
        it[k++] = (dh_item){ .key = "class", .kind = DH_ITEM_INT, .i = bits };
        it[k++] = (dh_item){ .key = "singularity", .kind = DH_ITEM_STRING, .s = dh_sing_name(bits) };
        it[k++] = (dh_item){ .key = "p", .kind = DH_ITEM_VECTOR, .cols = 3, .v = c->k->tool.p };
        if (c->emit(c, it, k)) {
            if (tty) fputs("\r\033[K", stderr);
            snprintf(c->err, sizeof c->err, "write error: %s", strerror(errno));
            return EXIT_USAGE;
        }
    }
    if (tty) fputs("\r\033[K", stderr);
    return 0;
}

const verb verb_ik = { "ik", 0, eval_ik, setup_ik, NULL,
                       "joint values for a tool pose (fk's 16 numbers [+ seed q]): q ok residual iterations" };
const verb verb_scan = { "scan", 0, NULL, setup_scan, run_scan,
                         "sample the joint space: q manipulability sigma_min rank class tool position" };
