/* verbs_ident.c - regress (the regressor Y, one record in, one out; --names a run) and
 * ident (all records in, one report out). */
#include "cli.h"
#include "ident.h"
#include "la.h"
#include "numio.h"
#include "records.h"
#include "regress.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct dh_ws_reg {
    dh_reg *r;
    double *Y;              /* (n x p) */
} reg_ws;

static void teardown_reg(ctx *c)
{
    reg_ws *w = c->reg;
    if (!w) return;
    dh_reg_free(w->r);
    free(w->Y);
    free(w);
    c->reg = NULL;
}

static int setup_reg(ctx *c)
{
    const dh_model *m = c->m;
    reg_ws *w = calloc(1, sizeof *w);
    if (w && (w->r = dh_reg_alloc(m, c->o->rigid)))
        w->Y = calloc((size_t)m->nq * dh_reg_count(w->r) + 1, sizeof *w->Y);
    c->reg = w;
    c->teardown = teardown_reg;
    if (!w || !w->r || !w->Y) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    return 0;
}

/* --names: one a line (json: {"names": [...], "pi": [...]}, pi the file's own values);
 * otherwise the records stream */
static int run_names(ctx *c)
{
    if (!c->o->names) return RUN_STREAM;
    if (c->o->nvalues) { snprintf(c->err, sizeof c->err, "regress --names takes no values"); return EXIT_USAGE; }
    const dh_reg *r = c->reg->r;
    int p = dh_reg_count(r), json = c->o->format == DH_JSON, st = 0;
    if (json) st |= dh_out_text(c->out, "{\"names\":[");
    for (int k = 0; k < p; k++) {
        if (json) {
            if (k) st |= dh_out_text(c->out, ",");
            st |= dh_out_json_string(c->out, dh_reg_name(r, k));
        } else st |= dh_out_printf(c->out, "%s\n", dh_reg_name(r, k));
    }
    if (json) {
        double *pi = c->reg->Y;     /* n x p >= p: free until the first record */
        dh_reg_params(c->m, r, pi);
        st |= dh_out_text(c->out, "],\"pi\":[");
        for (int k = 0; k < p; k++) {
            if (k) st |= dh_out_text(c->out, ",");
            st |= dh_out_number(c->out, pi[k]);
        }
        st |= dh_out_text(c->out, "]}\n");
    }
    st |= dh_out_end_record(c->out);
    if (st) { snprintf(c->err, sizeof c->err, "write error"); return EXIT_SYSTEM; }
    return 0;
}

static int eval_regress(ctx *c, const double *rec, dh_item *it)
{
    const dh_model *m = c->m;
    reg_ws *w = c->reg;
    int n = m->nq;
    dh_regressor(m, w->r, rec, rec + n, rec + 2 * n, w->Y);
    it[0] = (dh_item){ .key = "Y", .kind = DH_ITEM_MATRIX, .rows = n, .cols = dh_reg_count(w->r), .v = w->Y };
    return 1;
}

const verb verb_regress = { .name = "regress", .groups = 3, .eval = eval_regress, .setup = setup_reg,
    .run = run_names, .summary = "regressor Y (n x p) with tau = Y pi; --names the parameters",
    .opts = OPT_VALUES | OPT_RIGID | OPT_NAMES | OPT_LCM,
    .deg_groups = 3, .in = { "q", "qd", "qdd" }, .lcm_type = DHL_RECORD };

/* ---- ident ---- */

/* all records of stdin, each q qd qdd tau (4n values; --derive: t q tau, 1 + 2n): *out
 * (count x that), grown by doubling */
static int read_records(ctx *c, double **out, long *count)
{
    const dh_model *m = c->m;
    int n = m->nq, derive = c->o->derive, want = derive ? 1 + 2 * n : 4 * n, q0 = derive;
    dh_reader rd;
    if (dh_reader_init(&rd, STDIN_FILENO)) { snprintf(c->err, sizeof c->err, "out of memory"); return EXIT_SYSTEM; }
    unsigned char deg[4 * DH_MAX_Q];
    for (int i = 0; i < want; i++)
        deg[i] = (unsigned char)(c->o->deg && (derive ? i >= 1 && i <= n && m->q_revolute[i - 1] : i < 3 * n && m->q_revolute[i % n]));
    long cap = 0, k = 0;
    double *rec = NULL;
    int status = 0, warned = 0;
    for (;;) {
        const char *line;
        size_t len;
        int r = dh_read_line(&rd, &line, &len), blank;
        if (r == DH_READ_EOF) break;
        if (r != DH_READ_LINE) {
            snprintf(c->err, sizeof c->err, r == DH_READ_TOOLONG ? "<stdin>:%ld: line too long" : "<stdin>:%ld: read error", rd.line);
            status = r == DH_READ_TOOLONG ? EXIT_RECORD : EXIT_SYSTEM;
            break;
        }
        if (k == cap) {
            long nc = cap ? 2 * cap : 4096;
            double *x = realloc(rec, sizeof(double) * (size_t)nc * want);
            if (!x) { snprintf(c->err, sizeof c->err, "out of memory"); status = EXIT_SYSTEM; break; }
            rec = x;
            cap = nc;
        }
        char msg[200];
        double *x = rec + (size_t)k * want;
        int got = dh_parse_record(m, line, len, x, want, deg, &blank, msg, sizeof msg);
        if (blank) continue;
        if (got < 0 || got != want) {
            if (got < 0) snprintf(c->err, sizeof c->err, "<stdin>:%ld: %s", rd.line, msg);
            else snprintf(c->err, sizeof c->err, "<stdin>:%ld: expected %d values (%s), got %d", rd.line, want, derive ? "t q tau" : "q qd qdd tau", got);
            status = EXIT_RECORD;
            break;
        }
        int bad = 0;
        for (int i = 0; i < want; i++) bad |= !isfinite(x[i]);
        if (bad) { snprintf(c->err, sizeof c->err, "<stdin>:%ld: a value is not finite", rd.line); status = EXIT_RECORD; break; }
        for (int q = 0; q < n && c->o->limits != LIMITS_IGNORE; q++) {
            if (!m->has_limit[q] || (x[q0 + q] >= m->q_lo[q] && x[q0 + q] <= m->q_hi[q])) continue;
            snprintf(c->err, sizeof c->err, "<stdin>:%ld: q%d is outside its limits", rd.line, q + 1);
            if (c->o->limits == LIMITS_ERROR) { status = EXIT_RECORD; goto done; }
            if (!warned) { char w[300]; snprintf(w, sizeof w, "warning: %s (said once)", c->err); c->warn(c, w); }
            warned = 1;
        }
        if (derive && k && !(x[0] > x[-want])) {
            snprintf(c->err, sizeof c->err, "<stdin>:%ld: t does not increase", rd.line);
            status = EXIT_RECORD;
            break;
        }
        k++;
    }
done:
    dh_reader_free(&rd);
    *out = rec;
    *count = k;
    return status;
}

/* "Izz_2 + 0.18*m_3 - 0.425*mx_3": base parameter i as the combination it is */
static void combo_name(const dh_reg *r, const dh_base *b, int i, char *s, size_t size)
{
    int nd = b->p - b->r;
    size_t k = (size_t)snprintf(s, size, "%s", dh_reg_name(r, b->col[i]));
    for (int j = 0; j < nd && k < size; j++) {
        double x = b->K[(size_t)i * nd + j];
        if (x == 0) continue;
        const char *nm = dh_reg_name(r, b->col[b->r + j]);
        if (fabs(fabs(x) - 1) < 1e-12) k += (size_t)snprintf(s + k, size - k, " %c %s", x < 0 ? '-' : '+', nm);
        else k += (size_t)snprintf(s + k, size - k, " %c %.6g*%s", x < 0 ? '-' : '+', fabs(x), nm);
    }
}

static int put_vec(dh_out *o, const double *v, int n, int json)
{
    int st = 0;
    for (int j = 0; j < n; j++) {
        if (j) st |= dh_out_text(o, json ? "," : " ");
        st |= dh_out_number(o, v[j]);
    }
    return st;
}

/* the report: json, or text (plain and pretty) */
static int report(ctx *c, const dh_base *b, const double *beta, const double *sigma, double cond,
                  long samples, long held, const double *rms, const double *hrms)
{
    const dh_reg *r = c->reg->r;
    dh_out *o = c->out;
    int n = c->m->nq, json = c->o->format == DH_JSON, st = 0, nd = b->p - b->r;
    size_t size = (size_t)(b->p + 1) * 48;
    char *name = malloc(size);
    if (!name) { snprintf(c->err, sizeof c->err, "out of memory"); return EXIT_SYSTEM; }
    if (json) st |= dh_out_printf(o, "{\"samples\":%ld,\"holdout\":%ld,\"rank\":%d,\"parameters\":%d,\"condition\":", samples, held, b->r, b->p);
    else st |= dh_out_printf(o, "samples    %ld (holdout %ld)\nrank       %d base parameters of %d (pivoted QR, tolerance %g)\ncondition  ",
                             samples, held, b->r, b->p, DH_BASE_TOL);
    st |= dh_out_number(o, cond);
    st |= dh_out_text(o, json ? ",\"base\":[" : "  (stacked base regressor, unit-norm columns)\n\n"
                      "            value            sigma   %sigma  base parameter\n");
    for (int i = 0; i < b->r; i++) {
        combo_name(r, b, i, name, size);
        double pct = beta[i] != 0 ? 100 * sigma[i] / fabs(beta[i]) : INFINITY;
        if (json) {
            st |= dh_out_text(o, i ? ",{\"name\":" : "{\"name\":");
            st |= dh_out_json_string(o, name);
            st |= dh_out_text(o, ",\"value\":"); st |= dh_out_number(o, beta[i]);
            st |= dh_out_text(o, ",\"sigma\":"); st |= dh_out_number(o, sigma[i]);
            st |= dh_out_text(o, ",\"sigma_pct\":"); st |= dh_out_number(o, pct);
            /* the combination exactly, for scripts */
            st |= dh_out_text(o, ",\"terms\":{");
            st |= dh_out_json_string(o, dh_reg_name(r, b->col[i]));
            st |= dh_out_text(o, ":1");
            for (int j = 0; j < nd; j++) {
                double x = b->K[(size_t)i * nd + j];
                if (x == 0) continue;
                st |= dh_out_text(o, ",");
                st |= dh_out_json_string(o, dh_reg_name(r, b->col[b->r + j]));
                st |= dh_out_text(o, ":");
                st |= dh_out_number(o, x);
            }
            st |= dh_out_text(o, "}}");
        } else st |= dh_out_printf(o, "%17.9e %16.6e %8.3g  %s\n", beta[i], sigma[i], pct, name);
    }
    st |= dh_out_text(o, json ? "],\"residual_rms\":[" : "\nresidual_rms ");
    st |= put_vec(o, rms, n, json);
    st |= dh_out_text(o, json ? "],\"holdout_rms\":[" : "\nholdout_rms  ");
    if (held) st |= put_vec(o, hrms, n, json);
    st |= dh_out_text(o, json ? "]}\n" : "\n");
    st |= dh_out_end_record(o);
    free(name);
    if (st) { snprintf(c->err, sizeof c->err, "write error"); return EXIT_SYSTEM; }
    return 0;
}

/* --derive: records t q tau (1 + 2n) into q qd qdd tau (4n): q and tau through the
 * zero-phase filter, qd and qdd central differences of the filtered q; E = 2 ceil(fs / fc)
 * records at each end are dropped (the padding's transient: measured on a UR5 excitation,
 * qdd errors fall from 1.3 rad/s^2 at the ends to 1e-4 beyond E).  t must be evenly
 * spaced (1e-6 relative). */
static int derive(ctx *c, double **rec, long *N)
{
    int n = c->m->nq, win = 1 + 2 * n, w4 = 4 * n;
    long M = *N;
    double *in = *rec;
    if (M < 3) { snprintf(c->err, sizeof c->err, "--derive needs 3 records at least, got %ld", M); return EXIT_RECORD; }
    double h = (in[(M - 1) * win] - in[0]) / (M - 1);
    for (long k = 1; k < M; k++)
        if (fabs(in[k * win] - in[(k - 1) * win] - h) > 1e-6 * h) {
            snprintf(c->err, sizeof c->err, "<stdin>: --derive: record %ld: t is not evenly spaced (step %g, mean %g)", k + 1,
                     in[k * win] - in[(k - 1) * win], h);
            return EXIT_RECORD;
        }
    double fs = 1 / h, fc = c->o->cutoff > 0 ? c->o->cutoff : fs / 10;
    if (!(fc < 0.5 * fs)) { snprintf(c->err, sizeof c->err, "--cutoff %g Hz is not below half the sampling rate %g Hz", fc, fs); return EXIT_USAGE; }
    long E = 2 * (long)ceil(fs / fc);
    if (M - 2 * E < 3) {
        snprintf(c->err, sizeof c->err, "--derive drops %ld records at each end (2 fs / fc): %ld records are too few", E, M);
        return EXIT_RECORD;
    }
    double *scratch = malloc(sizeof(double) * (size_t)(3 * M));
    double *out = malloc(sizeof(double) * (size_t)(M - 2 * E) * w4 + 1);
    if (!scratch || !out) { free(scratch); free(out); snprintf(c->err, sizeof c->err, "out of memory"); return EXIT_SYSTEM; }
    for (int col = 1; col < win; col++) dh_filtfilt(in + col, M, win, fc / fs, scratch);
    for (long k = E; k < M - E; k++) {
        double *o = out + (k - E) * w4;
        const double *a = in + (k - 1) * win, *b = in + k * win, *d = in + (k + 1) * win;
        for (int j = 0; j < n; j++) {
            o[j] = b[1 + j];
            o[n + j] = (d[1 + j] - a[1 + j]) / (2 * h);
            o[2 * n + j] = (d[1 + j] - 2 * b[1 + j] + a[1 + j]) / (h * h);
            o[3 * n + j] = b[1 + n + j];
        }
    }
    free(scratch);
    free(in);
    *rec = out;
    *N = M - 2 * E;
    return 0;
}

/* a body's parameters x (m, h, I_O) <-> y, the entries of its pseudo-inertia
 * J = [[tr(I_O)/2 1 - I_O, h], [h^T, m]] in an orthonormal basis of symmetric 4 x 4
 * matrices (off-diagonal entries times sqrt 2): J >= 0 is physical consistency (mass,
 * positive tensor, triangle inequality: Wensing, Kim and Slotine 2017), and the basis makes
 * the frobenius norm of J the euclidean one of y */
static void body_to_y(const double *x, double *y)
{
    const double r2 = sqrt(2.0);
    y[0] = 0.5 * (-x[4] + x[5] + x[6]); y[1] = 0.5 * (x[4] - x[5] + x[6]); y[2] = 0.5 * (x[4] + x[5] - x[6]);
    y[3] = x[0];
    y[4] = -r2 * x[7]; y[5] = -r2 * x[8]; y[6] = -r2 * x[9];
    y[7] = r2 * x[1]; y[8] = r2 * x[2]; y[9] = r2 * x[3];
}

static void body_from_y(const double *y, double *x)
{
    const double r2 = sqrt(2.0);
    x[4] = y[1] + y[2]; x[5] = y[0] + y[2]; x[6] = y[0] + y[1];
    x[0] = y[3];
    x[7] = -y[4] / r2; x[8] = -y[5] / r2; x[9] = -y[6] / r2;
    x[1] = y[7] / r2; x[2] = y[8] / r2; x[3] = y[9] / r2;
}

/* J of y, and back */
static void y_to_J(const double *y, double *J)
{
    const double r2 = sqrt(2.0);
    double t[16] = { y[0], y[4] / r2, y[5] / r2, y[7] / r2,
                     y[4] / r2, y[1], y[6] / r2, y[8] / r2,
                     y[5] / r2, y[6] / r2, y[2], y[9] / r2,
                     y[7] / r2, y[8] / r2, y[9] / r2, y[3] };
    memcpy(J, t, sizeof t);
}

static void J_to_y(const double *J, double *y)
{
    const double r2 = sqrt(2.0);
    y[0] = J[0]; y[1] = J[5]; y[2] = J[10]; y[3] = J[15];
    y[4] = r2 * J[1]; y[5] = r2 * J[2]; y[6] = r2 * J[6];
    y[7] = r2 * J[3]; y[8] = r2 * J[7]; y[9] = r2 * J[11];
}

/* a point of {B pi = beta} whose bodies are physically consistent (pseudo-inertia >= 0;
 * bodies seen only about z, a planar arm's, are left to the checks) and whose Jm, fv, fc
 * are >= 0, by alternating projections in y from pi (at most 20000 rounds); 0, or 1 when
 * none was found (pi then as found, the checks name the links).  allocates (--write only). */
static int make_consistent(const dh_reg *reg, const dh_base *b, const double *beta, const unsigned char *planar,
                           int nb, double *pi)
{
    int p = b->p, r = b->r, nd = p - r, ok = 0;
    double *C = calloc((size_t)r * p, sizeof *C), *G = calloc((size_t)r * r, sizeof *G);
    double *V = calloc((size_t)r * r, sizeof *V), *w = calloc((size_t)r, sizeof *w);
    double *y = calloc((size_t)p, sizeof *y), *res = calloc(2 * (size_t)r, sizeof *res);
    if (!C || !G || !V || !w || !y || !res) goto out;
    /* C = B L^-1: beta of the parameters of each unit y */
    for (int k = 0; k < p; k++) {
        double e[10] = { 0 }, x[10];
        const double *col = NULL;
        int bi = k / 10;
        if (bi < nb) { e[k % 10] = 1; body_from_y(e, x); col = x; }
        for (int i = 0; i < r; i++) {
            double s = 0;
            for (int t = 0; t < (bi < nb ? 10 : 1); t++) {
                int c = bi < nb ? 10 * bi + t : k;
                double xv = bi < nb ? col[t] : 1, bij = b->col[i] == c;
                for (int j = 0; j < nd && !bij; j++) if (b->col[r + j] == c) bij = b->K[(size_t)i * nd + j];
                s += bij * xv;
            }
            C[(size_t)i * p + k] = s;
        }
    }
    for (int i = 0; i < r; i++)
        for (int k = 0; k < r; k++) {
            double s = 0;
            for (int t = 0; t < p; t++) s += C[(size_t)i * p + t] * C[(size_t)k * p + t];
            G[i * r + k] = s;
        }
    if (dhe_sym_eigv(r, G, w, V)) goto out;
    for (int bi = 0; bi < nb; bi++) body_to_y(pi + 10 * bi, y + 10 * bi);
    for (int k = 10 * nb; k < p; k++) y[k] = pi[k];
    for (int it = 0; it < 20000 && !ok; it++) {
        /* onto the affine set: y -= C^T G^-1 (C y - beta) */
        for (int i = 0; i < r; i++) {
            double s = -beta[i];
            for (int t = 0; t < p; t++) s += C[(size_t)i * p + t] * y[t];
            res[i] = s;
        }
        for (int k = 0; k < r; k++) {
            double s = 0;
            for (int i = 0; i < r; i++) s += V[i * r + k] * res[i];
            res[r + k] = w[k] > 0 ? s / w[k] : 0;
        }
        for (int i = 0; i < r; i++) {
            double s = 0;
            for (int k = 0; k < r; k++) s += V[i * r + k] * res[r + k];
            res[i] = s;
        }
        for (int t = 0; t < p; t++) {
            double s = 0;
            for (int i = 0; i < r; i++) s += C[(size_t)i * p + t] * res[i];
            y[t] -= s;
        }
        /* consistent here?  else onto the cones */
        ok = 1;
        for (int bi = 0; bi < nb; bi++) {
            if (planar[bi]) continue;
            double J[16], Q[16], e[4];
            y_to_J(y + 10 * bi, J);
            if (dhe_sym_eigv(4, J, e, Q)) goto out;
            double big = fmax(fabs(e[3]), 1e-300);
            if (e[0] >= -1e-12 * big) continue;
            ok = 0;
            for (int k = 0; k < 4; k++) e[k] = fmax(e[k], 1e-9 * big);
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++) {
                    double s = 0;
                    for (int k = 0; k < 4; k++) s += Q[i * 4 + k] * e[k] * Q[j * 4 + k];
                    J[i * 4 + j] = s;
                }
            J_to_y(J, y + 10 * bi);
        }
        for (int k = 10 * nb; k < p; k++) {
            int kind;
            dh_reg_link(reg, k, &kind);
            if (kind < 3 && y[k] < 0) { ok = 0; y[k] = 0; }
        }
    }
    for (int bi = 0; bi < nb; bi++) body_from_y(y + 10 * bi, pi + 10 * bi);
    for (int k = 10 * nb; k < p; k++) pi[k] = y[k];
out:
    free(C); free(G); free(V); free(w); free(y); free(res);
    return !ok;
}

/* --write: the parameters nearest the file's own pi0 that give the identified beta,
 * pi = pi0 + S^2 B^T (B S^2 B^T)^-1 (beta - B pi0) with beta = B pi and S the parameters'
 * sizes (below); a parameter that no record
 * sees (in no combination) keeps its body's nominal value about the centre of mass; then
 * every body checked (mass >= 0, tensor about the com positive semi-definite: else nothing
 * is written; the triangle inequality: a warning) and the file copied with new body and
 * drive lines.  0, or a status with
 * c->err (nothing written) */
static int write_robot(ctx *c, const dh_base *b, const double *beta, const double *sigma, long samples)
{
    const dh_model *m = c->m;
    const dh_reg *reg = c->reg->r;
    int p = b->p, r = b->r, nd = p - r, st = 0;
    double *pi = calloc((size_t)p + (size_t)r * r + 3 * (size_t)r + 1, sizeof *pi);
    dhe_ws *ws = dhe_ws_alloc(r, DHE_SPD);
    FILE *in = NULL, *out = NULL;
    if (!pi || !ws) { snprintf(c->err, sizeof c->err, "out of memory"); st = EXIT_SYSTEM; goto done; }
    double *BB = pi + p, *rhs = BB + (size_t)r * r, *y = rhs + r, *dsc = y + r;
    dh_reg_params(m, reg, pi);
    dh_base_of(b, pi, rhs);
    /* weights: each parameter moves in proportion to its size (a wrist's 1e-4 kg m^2 less
     * than an upper arm's 0.3), floored at 1 % of the largest of its kind */
    double *s2 = malloc(sizeof(double) * (size_t)p), big[14] = { 0 };
    if (!s2) { snprintf(c->err, sizeof c->err, "out of memory"); st = EXIT_SYSTEM; goto done; }
    for (int k = 0; k < p; k++) {
        int kind, l = dh_reg_link(reg, k, &kind);
        kind += l < 0 ? 10 : 0;
        big[kind] = fmax(big[kind], fabs(pi[k]));
    }
    for (int k = 0; k < p; k++) {
        int kind, l = dh_reg_link(reg, k, &kind);
        kind += l < 0 ? 10 : 0;
        double sk = fmax(fabs(pi[k]), 0.01 * big[kind]);
        s2[k] = sk > 0 ? sk * sk : 1;
    }
    /* B S^2 B^T, B = [1 K] on the columns col */
    for (int i = 0; i < r; i++) {
        rhs[i] = beta[i] - rhs[i];
        for (int k = 0; k < r; k++) {
            double s = i == k ? s2[b->col[i]] : 0;
            for (int j = 0; j < nd; j++) s += b->K[(size_t)i * nd + j] * b->K[(size_t)k * nd + j] * s2[b->col[r + j]];
            BB[i * r + k] = s;
        }
    }
    /* unit diagonal first: the sizes span ten decades */
    for (int i = 0; i < r; i++) dsc[i] = sqrt(BB[i * r + i]);
    for (int i = 0; i < r; i++) {
        rhs[i] /= dsc[i];
        for (int k = 0; k < r; k++) BB[i * r + k] /= dsc[i] * dsc[k];
    }
    if (dhe_spd_solve(r, BB, rhs, y, ws)) { free(s2); snprintf(c->err, sizeof c->err, "--write: B B^T is singular"); st = EXIT_SYSTEM; goto done; }
    for (int i = 0; i < r; i++) y[i] /= dsc[i];
    unsigned char *seen = calloc((size_t)p, 1);
    if (!seen) { snprintf(c->err, sizeof c->err, "out of memory"); st = EXIT_SYSTEM; goto done; }
    for (int i = 0; i < r; i++) {
        pi[b->col[i]] += s2[b->col[i]] * y[i];
        seen[b->col[i]] = 1;
        for (int j = 0; j < nd; j++)
            if (b->K[(size_t)i * nd + j] != 0) {
                pi[b->col[r + j]] += s2[b->col[r + j]] * b->K[(size_t)i * nd + j] * y[i];
                seen[b->col[r + j]] = 1;
            }
    }
    free(s2);
    int nb = 0;
    size_t at = 0;
    for (int k = 0; k < p; k++) if (dh_reg_link(reg, k, NULL) >= 0) nb = k / 10 + 1;
    double *bodies = calloc((size_t)nb * 11 + 1, sizeof *bodies);
    if (!bodies) { free(seen); snprintf(c->err, sizeof c->err, "out of memory"); st = EXIT_SYSTEM; goto done; }
    unsigned char *planar = (unsigned char *)(bodies + 10 * nb);
    static const int rc[6] = { 0, 4, 8, 1, 2, 5 };
    /* never seen: the file's own tensor entry about the com, carried to the origin with the
     * new mass and centre (B pi = beta does not involve it) */
    for (int bi = 0; bi < nb; bi++) {
        double *x = pi + 10 * bi, M = x[0], cc[3] = { 0, 0, 0 };
        int l = dh_reg_link(reg, 10 * bi, NULL);
        if (M > 0) for (int e = 0; e < 3; e++) cc[e] = x[1 + e] / M;
        double c2 = cc[0] * cc[0] + cc[1] * cc[1] + cc[2] * cc[2];
        double par[6] = { c2 - cc[0] * cc[0], c2 - cc[1] * cc[1], c2 - cc[2] * cc[2], -cc[0] * cc[1], -cc[0] * cc[2], -cc[1] * cc[2] };
        for (int e = 0; e < 6; e++)
            if (!seen[10 * bi + 4 + e]) x[4 + e] = m->inertia[9 * l + rc[e]] + M * par[e];
        /* seen about z alone: a planar arm's body, a plane's tensor, not a solid's */
        planar[bi] = !seen[10 * bi + 4] && !seen[10 * bi + 5];
    }
    if (make_consistent(reg, b, beta, planar, nb, pi)) {
        /* no consistent bodies give beta exactly: the data (their noise) force otherwise.
         * the bodies found are consistent: say how far their beta is, in sigma */
        double *bw = calloc((size_t)r + 1, sizeof *bw), worst = 0;
        int wi = 0;
        if (bw) {
            dh_base_of(b, pi, bw);
            for (int i = 0; i < r; i++) {
                double d = fabs(bw[i] - beta[i]) / fmax(sigma[i], 1e-300);
                if (d > worst) { worst = d; wi = i; }
            }
            free(bw);
            /* within 3 sigma the noise explains it: written, said; beyond, the data disagree */
            snprintf(c->err, sizeof c->err, "%s--write: no physically consistent bodies give the identified base "
                     "parameters exactly; the nearest found are %.3g sigma off (the farthest: base parameter %d, "
                     "%s ...)%s", worst <= 3 ? "warning: " : "", worst, wi + 1, dh_reg_name(reg, b->col[wi]),
                     worst <= 3 ? "; written" : "; nothing written");
            if (worst > 3) {
                free(bodies);
                free(seen);
                st = EXIT_RECORD;
                goto done;
            }
            c->warn(c, c->err);
            c->err[0] = 0;
        }
    }
    /* bodies back about their centres of mass, and checked */
    for (int bi = 0; bi < nb; bi++) {
        const double *x = pi + 10 * bi;
        int l = dh_reg_link(reg, 10 * bi, NULL);
        double *o = bodies + 10 * bi, M = x[0];
        double cc[3] = { 0, 0, 0 };
        if (M > 0) for (int e = 0; e < 3; e++) cc[e] = x[1 + e] / M;
        double c2 = cc[0] * cc[0] + cc[1] * cc[1] + cc[2] * cc[2];
        double par[6] = { c2 - cc[0] * cc[0], c2 - cc[1] * cc[1], c2 - cc[2] * cc[2], -cc[0] * cc[1], -cc[0] * cc[2], -cc[1] * cc[2] };
        o[0] = M;
        memcpy(o + 1, cc, sizeof cc);
        /* a planar body's unseen entries: the file's, exactly (its zeros stay zeros) */
        for (int e = 0; e < 6; e++)
            o[4 + e] = planar[bi] && !seen[10 * bi + 4 + e] ? m->inertia[9 * l + rc[e]] : x[4 + e] - M * par[e];
        double I[9] = { o[4], o[7], o[8], o[7], o[5], o[9], o[8], o[9], o[6] }, w[3] = { 0, 0, 0 };
        dhe_sym_eig(3, I, w);
        double tol = 1e-9 * fmax(1e-12, fabs(w[2]));
        const char *why = M < 0 ? "a negative mass" : M == 0 && (x[1] != 0 || x[2] != 0 || x[3] != 0) ? "a first moment without mass"
                        : w[0] < -tol ? "an inertia tensor that is not positive semi-definite" : NULL;
        if (why && at < sizeof c->err)
            at += (size_t)snprintf(c->err + at, sizeof c->err - at, "%slink %d: %s", at ? "; " : "--write: the data give ", l + 1, why);
        /* a tensor no solid has, yet a valid file (the loader warns too): said, written */
        if (!why && w[0] + w[1] < w[2] - tol && !(o[4] == 0 && o[5] == 0)) {
            char msg[200];
            snprintf(msg, sizeof msg, "warning: --write: link %d: principal moments %.3g %.3g %.3g break the triangle inequality",
                     l + 1, w[0], w[1], w[2]);
            c->warn(c, msg);
        }
    }
    free(seen);
    if (at) {
        if (at < sizeof c->err) snprintf(c->err + at, sizeof c->err - at, " (nothing written)");
        free(bodies);
        st = EXIT_RECORD;
        goto done;
    }
    /* the file: every line but body and drive lines, then the new ones */
    if (!(in = fopen(c->o->robot, "r"))) {
        snprintf(c->err, sizeof c->err, "--write: cannot read %s to copy it", c->o->robot);
        free(bodies);
        st = EXIT_SYSTEM;
        goto done;
    }
    if (!(out = fopen(c->o->write, "w"))) {
        snprintf(c->err, sizeof c->err, "--write: cannot write %s", c->o->write);
        free(bodies);
        st = EXIT_SYSTEM;
        goto done;
    }
    char line[4096];
    while (fgets(line, sizeof line, in)) {
        const char *t = line + strspn(line, " \t");
        if ((!strncmp(t, "body", 4) || !strncmp(t, "drive", 5)) && strchr(" \t", t[t[0] == 'b' ? 4 : 5])) continue;
        fputs(line, out);
    }
    fprintf(out, "\n# identified by dhsolve ident from %ld records: bodies about the centre of mass in link frames\n", samples);
    fprintf(out, "note Inertial and drive data identified by dhsolve ident from %ld records.\n", samples);
    for (int bi = 0; bi < nb; bi++) {
        const double *o = bodies + 10 * bi;
        int l = dh_reg_link(reg, 10 * bi, NULL), planar = o[3] == 0 && o[4] == 0 && o[5] == 0 && o[7] == 0 && o[8] == 0 && o[9] == 0;
        if (o[0] == 0 && o[6] == 0 && (planar || (o[4] == 0 && o[5] == 0))) continue;
        char v[10][40];
        for (int e = 0; e < 10; e++) dhio_format(o[e], v[e]);
        if (planar) fprintf(out, "body  %d planar %s %s %s %s\n", l + 1, v[0], v[1], v[2], v[6]);
        else fprintf(out, "body  %d %s %s %s %s %s %s %s %s %s %s\n", l + 1, v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9]);
    }
    free(bodies);
    for (int k = 10 * nb; k + 3 < p; k += 4) {
        const char *nm = dh_reg_name(reg, k);      /* "Jm_K" */
        int q = atoi(strchr(nm, '_') + 1) - 1;
        double G = m->drive_g[q] != 0 ? m->drive_g[q] : 1, aG = fabs(G);
        char jm[40], gg[40], bb[40], tp[40], tn[40];
        dhio_format(pi[k] / (G * G), jm); dhio_format(G, gg); dhio_format(pi[k + 1] / (G * G), bb);
        dhio_format((pi[k + 3] + pi[k + 2]) / aG, tp); dhio_format((pi[k + 3] - pi[k + 2]) / aG, tn);
        fprintf(out, "drive q%d jm %s g %s b %s tc %s %s\n", q + 1, jm, gg, bb, tp, tn);
    }
    if (fclose(out)) { out = NULL; snprintf(c->err, sizeof c->err, "--write: cannot write %s", c->o->write); st = EXIT_SYSTEM; goto done; }
    out = NULL;
done:
    if (in) fclose(in);
    if (out) fclose(out);
    dhe_ws_free(ws);
    free(pi);
    return st;
}

static int run_ident(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    int n = m->nq, w4 = 4 * n;
    /* ident's --holdout is a fraction of the records (calib's is a file of them) */
    double hold = 0;
    if (o->holdout) {
        char *end;
        hold = strtod(o->holdout, &end);
        if (end == o->holdout || *end || !(hold > 0 && hold < 1)) {
            snprintf(c->err, sizeof c->err, "--holdout needs a fraction in (0, 1), not '%.64s'", o->holdout);
            return EXIT_USAGE;
        }
    }
    if (o->write && !o->write[0]) { snprintf(c->err, sizeof c->err, "--write needs a file name"); return EXIT_USAGE; }
    double *rec = NULL, *beta = NULL;
    long N = 0;
    int st = read_records(c, &rec, &N);
    if (!st && o->derive) st = derive(c, &rec, &N);
    dh_reg *r = c->reg->r;
    dh_base b = { 0 };
    dh_ident *id = NULL;
    if (st) goto done;
    long held = (long)floor(hold * N), Nt = N - held;
    int p = dh_reg_count(r);
    if (dh_base_find(m, r, 3 * p / n + 10, &b)) { snprintf(c->err, sizeof c->err, "out of memory"); st = EXIT_SYSTEM; goto done; }
    if (Nt * n < 2 * b.r) {
        snprintf(c->err, sizeof c->err, "<stdin>: %ld records for %d base parameters: %ld at least", Nt, b.r, (long)(2 * b.r + n - 1) / n);
        st = EXIT_RECORD;
        goto done;
    }
    id = dh_ident_alloc(m, r, &b);
    beta = calloc(2 * (size_t)b.r + 2 * (size_t)n + 1, sizeof *beta);
    if (!id || !beta) { snprintf(c->err, sizeof c->err, "out of memory"); st = EXIT_SYSTEM; goto done; }
    double *sigma = beta + b.r, *rms = sigma + b.r, *hrms = rms + n, tau[DH_MAX_Q], cond;
    for (long k = 0; k < Nt; k++) {
        const double *x = rec + (size_t)k * w4;
        dh_ident_add(m, id, x, x + n, x + 2 * n, x + 3 * n);
    }
    int weak[9];
    if (dh_ident_solve_ols(id, &cond, weak)) {
        size_t at = (size_t)snprintf(c->err, sizeof c->err, "too little excitation (condition %.3g > %g): the data do not separate", cond, DH_EXCITE_COND);
        for (int i = 0; weak[i] >= 0 && at < sizeof c->err; i++)
            at += (size_t)snprintf(c->err + at, sizeof c->err - at, "%s %s", i ? "," : "", dh_reg_name(r, b.col[weak[i]]));
        st = EXIT_RECORD;
        goto done;
    }
    for (long k = 0; k < Nt; k++) {
        const double *x = rec + (size_t)k * w4;
        dh_ident_residual(m, id, x, x + n, x + 2 * n, x + 3 * n);
    }
    if (dh_ident_solve(id, beta, sigma, rms)) { snprintf(c->err, sizeof c->err, "least squares failed"); st = EXIT_SYSTEM; goto done; }
    for (int j = 0; j < n; j++) hrms[j] = 0;
    for (long k = Nt; k < N; k++) {
        const double *x = rec + (size_t)k * w4;
        dh_ident_predict(m, id, beta, x, x + n, x + 2 * n, tau);
        for (int j = 0; j < n; j++) hrms[j] += (x[3 * n + j] - tau[j]) * (x[3 * n + j] - tau[j]);
    }
    for (int j = 0; j < n && held; j++) hrms[j] = sqrt(hrms[j] / held);
    st = report(c, &b, beta, sigma, cond, Nt, held, rms, hrms);
    if (!st && o->write) st = write_robot(c, &b, beta, sigma, Nt);
done:
    free(rec);
    free(beta);
    dh_ident_free(id);
    dh_base_free(&b);
    return st;
}

const verb verb_ident = { .name = "ident", .groups = 4, .setup = setup_reg, .run = run_ident,
    .summary = "base inertial and drive parameters from records q qd qdd tau (least squares)",
    .opts = OPT_RIGID | OPT_IDENT, .deg_groups = 3, .lcm_type = DHL_RECORD };
