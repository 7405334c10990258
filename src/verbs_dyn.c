/* verbs_dyn.c - dyn, id, fd (one record in, one out) and sim (makes its own records). */
#include "cli.h"
#include "dyn.h"
#include "records.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* what the dynamics verbs keep for a stream (ctx.dyn) */
typedef struct dh_ws_dyn {
    dh_dyn *w;
    double *D, *C, *g, *cube, *v;         /* n*n, n*n, n, n^3, n */
    double *sim;                          /* 3n: q qd tau */
} dyn_ws;

static void teardown_dyn(ctx *c)
{
    dyn_ws *d = c->dyn;
    if (!d) return;
    dh_dyn_free(d->w);
    free(d->D);
    free(d);
    c->dyn = NULL;
}

/* fd and sim need D positive definite, so every coordinate must move some inertia; dyn and
 * id only need some inertial data (D of a toolbox's inertia-free UR5 prints, singular) */
static int setup_dyn(ctx *c)
{
    const dh_model *m = c->m;
    int n = m->nq;
    int strict = !strcmp(c->o->verb, "fd") || !strcmp(c->o->verb, "sim");
    char msg[200];
    if (!m->has_dynamics || (strict && dh_dyn_check(m, msg, sizeof msg))) {
        if (!m->has_dynamics) dh_dyn_check(m, msg, sizeof msg);
        snprintf(c->err, sizeof c->err, "%s: %s", c->o->verb, msg);
        return 1;
    }
    dyn_ws *d = calloc(1, sizeof *d);
    size_t nn = (size_t)n * n;
    if (d) {
        d->w = dh_dyn_alloc(m);
        d->D = calloc(2 * nn + nn * n + 5 * (size_t)n, sizeof(double));
    }
    if (!d || !d->w || !d->D) {
        if (d) { dh_dyn_free(d->w); free(d); }
        snprintf(c->err, sizeof c->err, "out of memory");
        return 1;
    }
    d->C = d->D + nn;
    d->cube = d->C + nn;
    d->g = d->cube + nn * n;
    d->v = d->g + n;
    d->sim = d->v + n;
    c->dyn = d;
    c->teardown = teardown_dyn;
    return 0;
}

static int fail(ctx *c, int err)
{
    snprintf(c->err, sizeof c->err, "%s", err == DH_DYN_SINGULAR
             ? "mass matrix is not positive definite at this configuration (no forward dynamics)"
             : "result is not finite");
    return -1;
}

static int eval_dyn(ctx *c, const double *rec, dh_item *it)
{
    const dh_model *m = c->m;
    dyn_ws *d = c->dyn;
    int n = m->nq, k = 0, st;
    const double *q = rec, *qd = rec + n;
    if ((st = dh_dyn_terms(m, q, qd, c->o->rigid, d->w, d->D, d->C, d->g))) return fail(c, st);
    it[k++] = (dh_item){ .key = "D", .kind = DH_ITEM_MATRIX, .rows = n, .cols = n, .v = d->D };
    it[k++] = (dh_item){ .key = "C", .kind = DH_ITEM_MATRIX, .rows = n, .cols = n, .v = d->C };
    it[k++] = (dh_item){ .key = "g", .kind = DH_ITEM_VECTOR, .cols = n, .v = d->g };
    if (c->o->christoffel) {
        dh_christoffel(m, q, d->w, d->cube);
        /* c_ijk as Spong writes it: i, j the velocities, k the equation (csv and pretty: c) */
        it[k++] = (dh_item){ .key = "christoffel", .kind = DH_ITEM_CUBE, .rows = n, .v = d->cube, .s = "c" };
    }
    return k;
}

static int eval_id(ctx *c, const double *rec, dh_item *it)
{
    const dh_model *m = c->m;
    dyn_ws *d = c->dyn;
    int n = m->nq;
    if (c->o->lagrange) dh_inverse_lagrange(m, rec, rec + n, rec + 2 * n, c->o->rigid, d->w, d->v);
    else dh_inverse(m, rec, rec + n, rec + 2 * n, c->o->rigid, d->w, d->v);
    for (int k = 0; k < n; k++)
        if (!isfinite(d->v[k])) return fail(c, DH_DYN_NONFINITE);
    it[0] = (dh_item){ .key = "tau", .kind = DH_ITEM_VECTOR, .cols = n, .v = d->v };
    return 1;
}

static int eval_fd(ctx *c, const double *rec, dh_item *it)
{
    const dh_model *m = c->m;
    dyn_ws *d = c->dyn;
    int n = m->nq, st;
    if ((st = dh_forward(m, rec, rec + n, rec + 2 * n, c->o->rigid, d->w, d->v))) return fail(c, st);
    it[0] = (dh_item){ .key = "qdd", .kind = DH_ITEM_VECTOR, .cols = n, .v = d->v };
    return 1;
}

/* ---- sim ---- */

/* the record t q qd energy drift (SI units and radians, as every output) */
static int sim_emit(ctx *c, double t, const double *q, const double *qd, double E, double E0)
{
    int n = c->m->nq;
    dh_item it[5] = {
        { .key = "t", .kind = DH_ITEM_NUMBER, .x = t },
        { .key = "q", .kind = DH_ITEM_VECTOR, .cols = n, .v = q },
        { .key = "qd", .kind = DH_ITEM_VECTOR, .cols = n, .v = qd },
        { .key = "energy", .kind = DH_ITEM_NUMBER, .x = E },
        { .key = "drift", .kind = DH_ITEM_NUMBER, .x = E - E0 },
    };
    char where[48];
    snprintf(where, sizeof where, "t = %g", t);
    return c->emit(c, it, 5, where);
}

/* a state or torque record: numbers or configuration names, exactly want values */
static int sim_parse(ctx *c, const char *s, size_t len, double *out, int want, int deg_groups,
                     const char *where, int *blank)
{
    const dh_model *m = c->m;
    unsigned char mask[2 * DH_MAX_Q];
    char msg[200];
    for (int i = 0; i < want; i++)
        mask[i] = (unsigned char)(c->o->deg && i / m->nq < deg_groups && m->q_revolute[i % m->nq]);
    int got = dh_parse_record(m, s, len, out, want, mask, blank, msg, sizeof msg);
    if (*blank) return 0;
    if (got < 0) snprintf(c->err, sizeof c->err, "%s: %s", where, msg);
    else if (got != want) snprintf(c->err, sizeof c->err, "%s: expected %d values, got %d", where, want, got);
    return got == want ? 0 : -1;
}

/* integrate from the initial state (command line, else the first stdin record) with RK4;
 * torque zero, constant (--torque), or one stdin record per step (--torque -) */
static int run_sim(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    dyn_ws *d = c->dyn;
    int n = m->nq, st, per_step = o->torque && !strcmp(o->torque, "-");
    double *q = d->sim, *qd = q + n, *tau = qd + n;
    dh_reader rd;
    int have_reader = 0, blank = 0;
    memset(tau, 0, sizeof(double) * n);

    if (o->nvalues) {
        size_t len;
        char *line = dh_join_values(o->values, o->nvalues, &len);
        if (!line) { snprintf(c->err, sizeof c->err, "out of memory"); return EXIT_SYSTEM; }
        int bad = sim_parse(c, line, len, q, 2 * n, 2, "command line", &blank);
        free(line);
        if (bad || blank) {
            if (blank) snprintf(c->err, sizeof c->err, "command line: no initial state");
            return EXIT_RECORD;
        }
        if (c->angles) c->angles(c, q, "command line");
    }
    if (!o->nvalues || per_step) {
        if (dh_reader_init(&rd, STDIN_FILENO)) { snprintf(c->err, sizeof c->err, "out of memory"); return EXIT_SYSTEM; }
        have_reader = 1;
    }
    int status = 0;
    const char *s;
    size_t len;
    char where[64];
    /* the initial state from stdin when the command line has none */
    while (!o->nvalues) {
        int r = dh_read_line(&rd, &s, &len);
        snprintf(where, sizeof where, "<stdin>:%ld", rd.line);
        if (r != DH_READ_LINE) {
            snprintf(c->err, sizeof c->err, r == DH_READ_EOF ? "<stdin>: no initial state (q qd)"
                     : r == DH_READ_TOOLONG ? "%s: line too long" : "<stdin>: read error", where);
            status = EXIT_RECORD;
            goto done;
        }
        if (c->header && c->header(c, s, len)) continue;
        if (sim_parse(c, s, len, q, 2 * n, 2, where, &blank)) { status = EXIT_RECORD; goto done; }
        if (!blank) { if (c->angles) c->angles(c, q, where); break; }
    }
    if (o->torque && !per_step) {
        size_t tl = strlen(o->torque);
        if (sim_parse(c, o->torque, tl, tau, n, 0, "--torque", &blank) || blank) {
            if (blank) snprintf(c->err, sizeof c->err, "--torque: expected %d values", n);
            status = EXIT_USAGE;
            goto done;
        }
    }

    double dt = o->dt > 0 ? o->dt : 1e-3;
    long steps = o->steps > 0 ? o->steps : (long)llround((o->time > 0 ? o->time : 1.0) / dt);
    if (o->steps == 0 && o->time == 0 && per_step) steps = -1;    /* until stdin ends */
    long every = o->every > 0 ? o->every : 1;
    double E0 = dh_energy(m, q, qd, o->rigid, d->w, NULL, NULL);
    if (!isfinite(E0)) { snprintf(c->err, sizeof c->err, "initial state: energy is not finite"); status = EXIT_RECORD; goto done; }
    if ((status = sim_emit(c, 0, q, qd, E0, E0))) goto done;
    for (long i = 1; steps < 0 || i <= steps; i++) {
        if (per_step) {
            int r;
            do {
                r = dh_read_line(&rd, &s, &len);
                snprintf(where, sizeof where, "<stdin>:%ld", rd.line);
                if (r == DH_READ_EOF) goto done;
                if (r != DH_READ_LINE) {
                    snprintf(c->err, sizeof c->err, r == DH_READ_TOOLONG ? "%s: line too long" : "%s: read error", where);
                    status = EXIT_RECORD;
                    goto done;
                }
                blank = c->header && c->header(c, s, len);
                if (!blank && sim_parse(c, s, len, tau, n, 0, where, &blank)) { status = EXIT_RECORD; goto done; }
            } while (blank);
        }
        if ((st = dh_sim_step(m, q, qd, tau, dt, o->rigid, d->w))) {
            snprintf(c->err, sizeof c->err, "t = %g: %s", i * dt, st == DH_DYN_SINGULAR
                     ? "mass matrix is not positive definite" : "state is not finite");
            status = EXIT_RECORD;
            goto done;
        }
        if (i % every && i != steps) continue;
        double E = dh_energy(m, q, qd, o->rigid, d->w, NULL, NULL);
        if ((status = sim_emit(c, i * dt, q, qd, E, E0))) goto done;
    }
done:
    if (have_reader) dh_reader_free(&rd);
    return status;
}

const verb verb_dyn = { .name = "dyn", .groups = 2, .eval = eval_dyn, .setup = setup_dyn,
    .summary = "mass matrix D, Coriolis matrix C, gravity g; --christoffel adds c[i][j][k]",
    .opts = OPT_VALUES | OPT_CHRISTOFFEL | OPT_RIGID | OPT_LCM | OPT_ECHO,
    .deg_groups = 2, .in = { "q", "qd" }, .lcm_type = DHL_DYNAMICS };
const verb verb_id = { .name = "id", .groups = 3, .eval = eval_id, .setup = setup_dyn,
    .summary = "inverse dynamics tau = D qdd + C qd + g (+ friction)",
    .opts = OPT_VALUES | OPT_METHOD | OPT_RIGID | OPT_LCM | OPT_ECHO,
    .deg_groups = 3, .in = { "q", "qd", "qdd" }, .lcm_type = DHL_DYNAMICS };
/* torques stay as they are under --deg */
const verb verb_fd = { .name = "fd", .groups = 3, .eval = eval_fd, .setup = setup_dyn,
    .summary = "forward dynamics qdd = D^-1 (tau - C qd - g - friction)",
    .opts = OPT_VALUES | OPT_RIGID | OPT_LCM | OPT_ECHO,
    .deg_groups = 2, .in = { "q", "qd", "tau" }, .lcm_type = DHL_DYNAMICS };
const verb verb_sim = { .name = "sim", .groups = 2, .setup = setup_dyn, .run = run_sim,
    .summary = "RK4 trajectory t q qd energy drift from a state q qd",
    .opts = OPT_VALUES | OPT_RIGID | OPT_SIM | OPT_LCM, .deg_groups = 2, .in = { "q", "qd" },
    .deg_out = { "q", "qd" }, .lcm_type = DHL_RECORD };
