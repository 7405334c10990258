/* verbs_scan.c - scan: samples of the configuration space with manipulability,
 * sigma_min, rank, class of singularity and tool position. */
#include "cli.h"
#include "jobs.h"
#include "ik.h"
#include "numio.h"
#include "records.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct dh_ws_scan {
    int vary[DH_MAX_Q];     /* coordinates that vary */
    double lo[DH_MAX_Q], hi[DH_MAX_Q];
    double q[DH_MAX_Q], base[DH_MAX_Q];
    int nvary;
    long long total;
    double L;
    int classes, task;
    /* the random sequence: its state before sample `at` (a --jobs worker skips ahead) */
    unsigned long long rng;
    long long at;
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
    free(c->scan);
    c->scan = NULL;
}

static int setup_scan(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    scan_ws *w = calloc(1, sizeof *w);
    if (!w) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    c->scan = w;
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
        if (c->angles) c->angles(c, w->base, "command line");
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
    w->task = o->task ? o->task : m->task;
    w->classes = dh_sing_applies(m) && w->task == DH_TASK_ALL;
    w->rng = o->seed >= 0 ? (unsigned long long)o->seed : 1;
    w->at = 0;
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

/* sample s (0-based) and its record through c->emit; 0, or an exit status with c->err */
static int scan_sample(ctx *c, long long s)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    scan_ws *w = c->scan;
    int n = m->nq, task = w->task;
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
    } else {
        /* nvary numbers a sample, so sample s starts after s * nvary of them whatever
         * the thread: the samples do not depend on --jobs */
        if (w->at > s) { w->rng = o->seed >= 0 ? (unsigned long long)o->seed : 1; w->at = 0; }
        for (; w->at < s; w->at++)
            for (int i = 0; i < w->nvary; i++) dhu_rand(&w->rng);
        for (int i = 0; i < n; i++)
            w->q[i] = w->vary[i] ? w->lo[i] + (w->hi[i] - w->lo[i]) * dhu_rand(&w->rng) : w->base[i];
        w->at = s + 1;
    }
    dh_fk(m, w->q, c->k);
    dh_jac_tool(m, c->k, 0, c->J);
    dh_rank *r = c->r;
    if (dh_rank_eval(c->J, task, o->tol, r)) {
        snprintf(c->err, sizeof c->err, "sample %lld: the Jacobian is not finite", s + 1);
        return EXIT_RECORD;
    }
    if (o->singular_only && !r->singular) return 0;
    int bits = 0;
    if (r->singular) {
        if (w->classes) {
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
    char where[40];
    snprintf(where, sizeof where, "sample %lld", s + 1);
    return c->emit(c, it, k, where);
}

static int run_scan(ctx *c)
{
    scan_ws *w = c->scan;
    /* --jobs: blocks of samples on the workers, no progress bar */
    if (c->o->jobs > 1) return jobs_samples(c, c->o->jobs, w->total, scan_sample);
    int tty = isatty(STDERR_FILENO), shown = -1;
    for (long long s = 0; s < w->total; s++) {
        if (tty) progress(s, w->total, &shown);
        int st = scan_sample(c, s);
        if (st) {
            if (tty) fputs("\r\033[K", stderr);
            return st;
        }
    }
    if (tty) fputs("\r\033[K", stderr);
    return 0;
}

const verb verb_scan = { .name = "scan", .setup = setup_scan, .run = run_scan,
    .summary = "sample the joint space: q manipulability sigma_min rank class tool position",
    .opts = OPT_VALUES | OPT_TASK | OPT_TOL | OPT_SEED | OPT_SCAN | OPT_LCM, .deg_out = { "q" },
    .lcm_type = DHL_RECORD };
