/* verbs_traj.c - traj: joint trajectories through configurations, or fourier excitation
 * (makes its own records). */
#include "cli.h"
#include "numio.h"
#include "records.h"
#include "traj.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct dh_ws_traj {
    dh_traj t;
    double *pts, *vel;      /* (npts x n) */
    double *coef;           /* fourier: centre (n), a, b (n x H) */
    double *out;            /* (3n) q qd qdd */
} traj_ws;

static void teardown_traj(ctx *c)
{
    traj_ws *w = c->traj;
    if (!w) return;
    free(w->pts); free(w->vel); free(w->coef); free(w->out);
    free(w);
    c->traj = NULL;
}

static int nomem(ctx *c)
{
    snprintf(c->err, sizeof c->err, "out of memory");
    return 1;
}

static int setup_traj(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    int n = m->nq;
    traj_ws *w = calloc(1, sizeof *w);
    if (!w) return nomem(c);
    c->traj = w;
    c->teardown = teardown_traj;
    if (!(w->out = calloc(3 * (size_t)n, sizeof *w->out))) return nomem(c);
    if (o->fourier) {
        if (o->nvalues) {
            snprintf(c->err, sizeof c->err, "traj --fourier takes no configurations");
            return 1;
        }
        int H = o->harmonics ? o->harmonics : 5;
        double period = o->period > 0 ? o->period : 10;
        if (!(w->coef = calloc((size_t)n * (1 + 2 * (size_t)H), sizeof *w->coef))) return nomem(c);
        dh_traj_fourier(&w->t, m, H, period, (unsigned long long)(o->seed < 0 ? 1 : o->seed),
                        w->coef, w->coef + n, w->coef + n + (size_t)n * H);
        if (o->time > 0) w->t.duration = o->time;
        return 0;
    }
    if (o->harmonics || o->period > 0) {
        snprintf(c->err, sizeof c->err, "--harmonics and --period apply with --fourier");
        return 1;
    }
    if (o->seed >= 0) {
        snprintf(c->err, sizeof c->err, "--seed applies with --fourier");
        return 1;
    }
    return 0;
}

/* the points of the command line: 0, or EXIT_RECORD with c->err ("command line: ...") */
static int points(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    traj_ws *w = c->traj;
    int n = m->nq;
    /* the points: configuration names or numbers, nq values each, two at least */
    size_t len;
    char *line = o->nvalues ? dh_join_values(o->values, o->nvalues, &len) : NULL;
    if (!line && o->nvalues) { nomem(c); return EXIT_SYSTEM; }
    int max = o->nvalues * n + 1;
    unsigned char *deg = calloc((size_t)max, 1);
    w->pts = calloc((size_t)max, sizeof *w->pts);
    if (!deg || !w->pts) { free(line); free(deg); { nomem(c); return EXIT_SYSTEM; } }
    for (int i = 0; i < max; i++) deg[i] = (unsigned char)(o->deg && m->q_revolute[i % n]);
    char msg[200];
    int blank = 1, got = line ? dh_parse_record(m, line, len, w->pts, max, deg, &blank, msg, sizeof msg) : 0;
    free(line);
    free(deg);
    if (got < 0) { snprintf(c->err, sizeof c->err, "command line: %s", msg); return EXIT_RECORD; }
    if (got % n || got < 2 * n) {
        snprintf(c->err, sizeof c->err, "command line: traj needs two configurations at least (names or %d numbers each), got %d values", n, got);
        return EXIT_RECORD;
    }
    int npts = got / n;
    for (int k = 0; k < npts; k++)
        for (int q = 0; q < n; q++) {
            double x = w->pts[(size_t)k * n + q];
            if (!isfinite(x)) { snprintf(c->err, sizeof c->err, "command line: point %d: q%d is not finite", k + 1, q + 1); return EXIT_RECORD; }
            if (o->limits == LIMITS_IGNORE || !m->has_limit[q] || (x >= m->q_lo[q] && x <= m->q_hi[q])) continue;
            double u = m->q_revolute[q] && o->deg ? 180 / M_PI : 1;
            char xs[40], lo[40], hi[40];
            dhio_format(x * u, xs); dhio_format(m->q_lo[q] * u, lo); dhio_format(m->q_hi[q] * u, hi);
            snprintf(c->err, sizeof c->err, "command line: point %d: q%d = %s is outside its limits [%s, %s]", k + 1, q + 1, xs, lo, hi);
            if (o->limits == LIMITS_ERROR) return EXIT_RECORD;
            char wmsg[300];
            snprintf(wmsg, sizeof wmsg, "warning: %s", c->err);
            c->warn(c, wmsg);
        }
    if (!(w->vel = calloc((size_t)npts * n, sizeof *w->vel))) { nomem(c); return EXIT_SYSTEM; }
    dh_traj_points(&w->t, n, o->profile, w->pts, npts, o->time > 0 ? o->time : npts - 1, w->vel);
    return 0;
}

/* samples at t_i = i dt (i < N) and t_N = T, or N = --steps equal steps */
static int run_traj(ctx *c)
{
    const options *o = c->o;
    traj_ws *w = c->traj;
    int n = c->m->nq, st;
    if (!o->fourier && (st = points(c))) return st;
    double T = w->t.duration;
    long N;
    double dt;
    if (o->steps > 0) { N = o->steps; dt = T / N; }
    else {
        dt = o->dt > 0 ? o->dt : 0.01;
        N = (long)ceil(T / dt - 1e-9);
        if (N < 1) N = 1;
        if (N > 100000000) { snprintf(c->err, sizeof c->err, "more than 1e8 samples: a larger --dt"); return EXIT_USAGE; }
    }
    double *q = w->out, *qd = q + n, *qdd = qd + n;
    int plain = o->format == DH_PLAIN;
    for (long i = 0; i <= N; i++) {
        double t = i == N ? T : o->steps > 0 ? T * (double)i / N : i * dt;
        dh_traj_at(&w->t, t, q, qd, qdd);
        dh_item it[4] = {
            { .key = "t", .kind = DH_ITEM_NUMBER, .x = t },
            { .key = "q", .kind = DH_ITEM_VECTOR, .cols = n, .v = q },
            { .key = "qd", .kind = DH_ITEM_VECTOR, .cols = n, .v = qd },
            { .key = "qdd", .kind = DH_ITEM_VECTOR, .cols = n, .v = qdd },
        };
        char where[48];
        snprintf(where, sizeof where, "t = %g", t);
        /* plain is exactly id's record q qd qdd */
        int st = c->emit(c, plain ? it + 1 : it, plain ? 3 : 4, where);
        if (st) return st;
    }
    return 0;
}

const verb verb_traj = { .name = "traj", .groups = 1, .setup = setup_traj, .run = run_traj,
    .summary = "joint trajectory q qd qdd through configurations, or --fourier excitation",
    .opts = OPT_VALUES | OPT_TRAJ | OPT_SEED | OPT_LCM, .deg_groups = 1, .in = { "q" },
    .deg_out = { "q", "qd", "qdd" }, .lcm_type = DHL_RECORD };
