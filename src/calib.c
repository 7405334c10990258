/* calib.c - calib: kinematic calibration of a robot file from measured tool poses (or
 * positions) by Levenberg-Marquardt over the link, base and tool error parameters, with
 * identifiability from a rank-revealing QR of the identification Jacobian. */
#include "cli.h"
#include "ik.h"
#include "la.h"
#include "numio.h"
#include "records.h"

#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define DHS_TERMS_MAX 8      /* joint variables in one expression (spec.h) */
#define HAYATI_SIN 0.05     /* |sin alpha| below this: consecutive z axes count as parallel */
#define UNIT_POS 1e-3       /* residual weights: 1 mm of position ... */
#define UNIT_ROT 1e-3       /* ... counts as 1 mrad of orientation */
#define RANK_TOL 1e-9       /* relative pivot threshold of the identifiability QR */
#define NCOR 5              /* correlations reported */

/* parameters: link i has 4 (d or beta, a, alpha, theta offset), then base and tool have 6
 * each (tx ty tz rx ry rz, applied after the nominal transform) */
typedef struct {
    const dh_model *m;
    int L, np, nq, first, last;     /* links first..last: the tool chain */
    int *hayati;                    /* (L) */
    double *nom;                    /* (np) nominal */
    double *v;                      /* (L) scratch: joint variables */
} cmodel;

static const char *const xyz[6] = { "x", "y", "z", "rx", "ry", "rz" };

static void param_name(const cmodel *c, int k, char *buf, size_t n)
{
    static const char *const ln[4] = { "d", "a", "alpha", "theta" };
    if (k < 4 * c->L) snprintf(buf, n, "%s%d", k % 4 == 0 && c->hayati[k / 4] ? "beta" : ln[k % 4], k / 4 + 1);
    else snprintf(buf, n, "%s.%s", k < 4 * c->L + 6 ? "base" : "tool", xyz[(k - 4 * c->L) % 6]);
}

static void delta(const double *x, dh_frame *f)
{
    dh_frame r, t;
    dhu_frame_identity(f);
    f->p[0] = x[0]; f->p[1] = x[1]; f->p[2] = x[2];
    for (int i = 0; i < 3; i++) {
        double cs = cos(x[3 + i]), sn = sin(x[3 + i]);
        dhu_frame_identity(&r);
        int a = (i + 1) % 3, b = (i + 2) % 3;
        r.R[3 * a + a] = cs; r.R[3 * a + b] = -sn; r.R[3 * b + a] = sn; r.R[3 * b + b] = cs;
        dhu_frame_mul(f, &r, &t);
        *f = t;
    }
}

/* tool pose at q for parameters p */
static void cfk(const cmodel *c, const double *p, const double *q, dh_frame *out)
{
    const dh_model *m = c->m;
    dh_frame T, A, t, D;
    dh_link_vars(m, q, c->v);
    delta(p + 4 * c->L, &D);
    dhu_frame_mul(&m->base, &D, &T);
    for (int i = c->first; i <= c->last; i++) {
        const double *l = p + 4 * i;
        double th = l[3] + (m->link_type[i] == DH_REVOLUTE ? c->v[i] : 0);
        if (c->hayati[i]) dhu_hayati(m->convention, l[1], l[2], l[0], th, &A);
        else dhu_dh(m->convention, l[1], l[2], l[0] + (m->link_type[i] == DH_PRISMATIC ? c->v[i] : 0), th, &A);
        dhu_frame_mul(&T, &A, &t);
        T = t;
    }
    dhu_frame_mul(&T, &m->tool, &t);
    delta(p + 4 * c->L + 6, &D);
    dhu_frame_mul(&t, &D, out);
}

typedef struct { int n, cap, pos; double *q, *y; } samples;   /* y: 12 (R p) or 3 per sample */

static int nres(const samples *s) { return s->pos ? 3 : 6; }

/* weighted residual (model - measured) of sample i */
static void residual(const cmodel *c, const double *p, const samples *s, int i, double *r)
{
    dh_frame T;
    cfk(c, p, s->q + (size_t)i * c->nq, &T);
    const double *y = s->y + (size_t)i * (s->pos ? 3 : 12);
    const double *yp = s->pos ? y : y + 9;
    if (s->pos) { for (int k = 0; k < 3; k++) r[k] = (T.p[k] - yp[k]) / UNIT_POS; return; }
    /* position and rotation vector of the model against the measured pose */
    dh_frame Y;
    memcpy(Y.R, y, sizeof Y.R);
    memcpy(Y.p, yp, sizeof Y.p);
    dhu_pose_error(&T, &Y, r);
    for (int k = 0; k < 6; k++) r[k] /= k < 3 ? UNIT_POS : UNIT_ROT;
}

/* errors of a data set: rms and max of position (m) and orientation (rad) */
typedef struct { double rp, ro, mp, mo; } errs;

static errs errors(const cmodel *c, const double *p, const samples *s)
{
    errs e = { 0, 0, 0, 0 };
    double r[6];
    for (int i = 0; i < s->n; i++) {
        residual(c, p, s, i, r);
        double ep = UNIT_POS * sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        double eo = s->pos ? 0 : UNIT_ROT * sqrt(r[3] * r[3] + r[4] * r[4] + r[5] * r[5]);
        e.rp += ep * ep; e.ro += eo * eo;
        if (ep > e.mp) e.mp = ep;
        if (eo > e.mo) e.mo = eo;
    }
    if (s->n) { e.rp = sqrt(e.rp / s->n); e.ro = sqrt(e.ro / s->n); }
    return e;
}

static double cost(const cmodel *c, const double *p, const samples *s, double *r)
{
    int nr = nres(s);
    double f = 0;
    for (int i = 0; i < s->n; i++) {
        residual(c, p, s, i, r + (size_t)i * nr);
        for (int k = 0; k < nr; k++) f += r[(size_t)i * nr + k] * r[(size_t)i * nr + k];
    }
    return f;
}

/* J (M x nf, row-major) of the residuals over the free parameters idx, central differences */
static void jacobian(const cmodel *c, double *p, const samples *s, const int *idx, int nf, double *J)
{
    int nr = nres(s);
    double rp[6], rm[6];
    for (int j = 0; j < nf; j++) {
        int k = idx[j];
        double h = 1e-6, p0 = p[k];
        for (int i = 0; i < s->n; i++) {
            p[k] = p0 + h; residual(c, p, s, i, rp);
            p[k] = p0 - h; residual(c, p, s, i, rm);
            for (int t = 0; t < nr; t++) J[((size_t)i * nr + t) * nf + j] = (rp[t] - rm[t]) / (2 * h);
        }
        p[k] = p0;
    }
}

static void normal(int M, int nf, const double *J, const double *r, double *N, double *g)
{
    memset(N, 0, sizeof(double) * nf * nf);
    memset(g, 0, sizeof(double) * nf);
    for (int i = 0; i < M; i++) {
        const double *row = J + (size_t)i * nf;
        for (int a = 0; a < nf; a++) {
            if (row[a] == 0) continue;
            g[a] += row[a] * r[i];
            for (int b = a; b < nf; b++) N[a * nf + b] += row[a] * row[b];
        }
    }
    for (int a = 0; a < nf; a++) for (int b = 0; b < a; b++) N[a * nf + b] = N[b * nf + a];
}

/* ---- reading records ---- */

static int read_samples(ctx *cx, int fd, const char *name, samples *s)
{
    const dh_model *m = cx->m;
    int nq = m->nq, ny = s->pos ? 3 : 12, want = nq + (s->pos ? 3 : 16);
    unsigned char mask[DH_MAX_Q + 16] = { 0 };
    if (cx->o->deg) for (int i = 0; i < nq; i++) mask[i] = m->q_revolute[i];
    dh_reader rd;
    if (dh_reader_init(&rd, fd)) { snprintf(cx->err, sizeof cx->err, "out of memory"); return EXIT_SYSTEM; }
    double vals[DH_MAX_Q + 17];
    char msg[200];
    const char *line;
    size_t len;
    int r, status = 0;
    while ((r = dh_read_line(&rd, &line, &len)) != DH_READ_EOF) {
        if (r != DH_READ_LINE) {
            snprintf(cx->err, sizeof cx->err, "%s:%ld: %s", name, rd.line, r == DH_READ_TOOLONG ? "line too long" : "read error");
            status = EXIT_RECORD; break;
        }
        if (fd == STDIN_FILENO && cx->header && cx->header(cx, line, len)) continue;
        int blank = 0;
        int n = dh_parse_record(m, line, len, vals, want + 1, mask, &blank, msg, sizeof msg);
        if (n < 0) { snprintf(cx->err, sizeof cx->err, "%s:%ld: %s", name, rd.line, msg); status = EXIT_RECORD; break; }
        if (blank) continue;
        if (n != want) {
            snprintf(cx->err, sizeof cx->err, "%s:%ld: expected %d values (q%s), got %d", name, rd.line, want,
                     s->pos ? " x y z" : " and the 16 of T", n);
            status = EXIT_RECORD; break;
        }
        for (int i = 0; i < want; i++)
            if (!isfinite(vals[i])) { snprintf(cx->err, sizeof cx->err, "%s:%ld: value %d is not finite", name, rd.line, i + 1); status = EXIT_RECORD; break; }
        if (status) break;
        if (s->n == s->cap) {
            int nc = s->cap ? 2 * s->cap : 64;
            double *q = realloc(s->q, sizeof(double) * nc * nq), *y = q ? realloc(s->y, sizeof(double) * nc * ny) : NULL;
            if (q) s->q = q;
            if (!q || !y) { snprintf(cx->err, sizeof cx->err, "out of memory"); status = EXIT_SYSTEM; break; }
            s->y = y; s->cap = nc;
        }
        memcpy(s->q + (size_t)s->n * nq, vals, sizeof(double) * nq);
        double *y = s->y + (size_t)s->n * ny;
        if (s->pos) memcpy(y, vals + nq, sizeof(double) * 3);
        else {
            const double *T = vals + nq;   /* 4x4 row-major -> R (9) then p (3) */
            for (int a = 0; a < 3; a++) { for (int b = 0; b < 3; b++) y[3 * a + b] = T[4 * a + b]; y[9 + a] = T[4 * a + 3]; }
        }
        s->n++;
    }
    dh_reader_free(&rd);
    return status;
}

/* ---- masks ---- */

/* apply one --free/--fix list: names (d2, alpha3, base, tool, base.x, links 'link2', 'all') */
static int apply_mask(ctx *cx, const cmodel *c, const char *list, int val, int *free_, const char *opt)
{
    if (!list) return 0;
    char buf[256], nm[64];
    snprintf(buf, sizeof buf, "%s", list);
    for (char *t = strtok(buf, ","); t; t = strtok(NULL, ",")) {
        int hit = 0;
        size_t tl = strlen(t);
        for (int k = 0; k < c->np; k++) {
            param_name(c, k, nm, sizeof nm);
            int grp = strcmp(t, "all") == 0 || (strncmp(nm, t, tl) == 0 && nm[tl] == '.');
            if (!grp && strncmp(t, "link", 4) == 0 && k < 4 * c->L && atoi(t + 4) == k / 4 + 1) grp = 1;
            if (grp || strcmp(nm, t) == 0) { free_[k] = val; hit = 1; }
        }
        if (!hit) { snprintf(cx->err, sizeof cx->err, "%s: no parameter '%s' (names: d2, a2, alpha2, theta2, beta2, link2, base, tool, base.x ... tool.rz, all)", opt, t); return EXIT_USAGE; }
    }
    return 0;
}

/* ---- the corrected robot file ---- */

static void fmt_num(double x, char *b) { if (fabs(x) < 1e-15) x = 0; dhio_format(x, b); }

static int write_file(ctx *cx, const cmodel *c, const double *p, const int *switched, const int *moved, errs eb, errs ea, int nsamp)
{
    const dh_model *m = cx->m;
    const options *o = cx->o;
    double u = m->angles_deg ? M_PI / 180 : 1;
    FILE *in = fopen(o->robot, "r"), *out = fopen(o->write, "w");
    if (!in || !out) {
        snprintf(cx->err, sizeof cx->err, "--write: cannot %s", !in ? "read the robot file" : "create the file");
        if (in) fclose(in);
        if (out) fclose(out);
        return EXIT_SYSTEM;
    }
    char line[4096], b[4][48], nm[64];
    int li = 0, wrote_base = 0, wrote_tool = 0;
    int base_free = 0, tool_free = 0;
    for (int k = 0; k < 6; k++) { base_free |= moved[4 * c->L + k]; tool_free |= moved[4 * c->L + 6 + k]; }
    while (fgets(line, sizeof line, in)) {
        char w[5][256] = { { 0 } };
        int nw = sscanf(line, "%255s %255s %255s %255s %255s", w[0], w[1], w[2], w[3], w[4]);
        int is_link = nw >= 1 && (strcmp(w[0], "link") == 0 || strcmp(w[0], "hayati") == 0);
        if (is_link && li < c->L) {
            const double *l = p + 4 * li;
            int hay = c->hayati[li];
            int t = m->link_type[li];
            fmt_num(hay ? l[0] / u : l[0], b[0]);
            fmt_num(l[1], b[1]);
            fmt_num(l[2] / u, b[2]);
            /* the joint field: the new constant, then the coupling's terms, one token */
            char jf[64 + 48 * DHS_TERMS_MAX];
            double c0 = t == DH_PRISMATIC ? l[0] : l[3] / u;
            fmt_num(c0, b[3]);
            size_t jn = (size_t)snprintf(jf, sizeof jf, "%s", t == DH_FIXED || c0 != 0 ? b[3] : "");
            for (int x = m->term_first[li]; x < m->term_first[li + 1] && jn < sizeof jf - 48; x++) {
                double w = m->term_coef[x];
                char cb[40];
                fmt_num(fabs(w), cb);
                jn += (size_t)snprintf(jf + jn, sizeof jf - jn, "%s%s%sq%d", w < 0 ? "-" : jn ? "+" : "",
                                       fabs(w) == 1 ? "" : cb, fabs(w) == 1 ? "" : "*", m->term_q[x] + 1);
            }
            if (hay) fprintf(out, "hayati %s %s %s %s\n", b[0], b[1], b[2], jf);
            else if (t == DH_PRISMATIC) { fmt_num(l[3] / u, b[3]); fprintf(out, "link %s %s %s %s\n", jf, b[1], b[2], b[3]); }
            else fprintf(out, "link %s %s %s %s\n", b[0], b[1], b[2], jf);
            li++;
            continue;
        }
        int isb = nw >= 1 && strcmp(w[0], "base") == 0, ist = nw >= 1 && strcmp(w[0], "tool") == 0;
        if ((isb && base_free) || (ist && tool_free)) {
            line[strcspn(line, "#\n")] = 0;
            fputs(line, out);
            for (int k = 0; k < 6; k++) { fmt_num(p[4 * c->L + (ist ? 6 : 0) + k] / (k < 3 ? 1 : u), b[0]); fprintf(out, " %s%s %s", k < 3 ? "t" : "r", xyz[k] + (k < 3 ? 0 : 1), b[0]); }
            fputc('\n', out);
            if (isb) wrote_base = 1; else wrote_tool = 1;
            continue;
        }
        fputs(line, out);
    }
    for (int which = 0; which < 2; which++) {
        if (which == 0 ? !base_free || wrote_base : !tool_free || wrote_tool) continue;
        fputs(which == 0 ? "base" : "tool tool", out);
        for (int k = 0; k < 6; k++) { fmt_num(p[4 * c->L + 6 * which + k] / (k < 3 ? 1 : u), b[0]); fprintf(out, " %s%s %s", k < 3 ? "t" : "r", xyz[k] + (k < 3 ? 0 : 1), b[0]); }
        fputc('\n', out);
    }
    fprintf(out, "note calib: %d samples, rms position %.3g m -> %.3g m, orientation %.3g rad -> %.3g rad\n", nsamp, eb.rp, ea.rp, eb.ro, ea.ro);
    int any = 0;
    for (int i = 0; i < c->L; i++) if (switched[i]) { fprintf(out, "%s%d", any ? " " : "note calib: hayati links (parallel axes): ", i + 1); any = 1; }
    if (any) fputc('\n', out);
    any = 0;
    for (int k = 0; k < c->np; k++) {
        if (!moved[k]) continue;
        param_name(c, k, nm, sizeof nm);
        int ang = (k < 4 * c->L && (k % 4 >= 2 || (k % 4 == 0 && c->hayati[k / 4]))) || (k >= 4 * c->L && (k - 4 * c->L) % 6 >= 3);
        fmt_num((p[k] - c->nom[k]) / (ang ? u : 1), b[0]);
        fprintf(out, "%s%s %s", any ? ", " : "note calib: changed ", nm, b[0]);
        if (++any == 6) { fputc('\n', out); any = 0; }
    }
    if (any) fputc('\n', out);
    int bad = ferror(out) | fclose(out);
    fclose(in);
    if (bad) { snprintf(cx->err, sizeof cx->err, "--write: write error"); return EXIT_SYSTEM; }
    return 0;
}

/* A x = b in place for the normal matrices (n up to 4 per link + 12) by the shim's LDLT;
 * ws from spd_ws(n), made once for a run of solves of one size */
static dhe_ws *spd_ws(int n) { return n > DHE_SMALL ? dhe_ws_alloc(n, DHE_SPD) : NULL; }

static int spd_solve(int n, const double *A, double *b, dhe_ws *ws)
{
    if (n > DHE_SMALL && !ws) return 1;
    return dhe_spd_solve(n, A, b, b, ws);
}

/* levenberg-marquardt over the parameters idx (nf) from p; returns the cost at the end,
 * r holding its residuals */
static double lm(const cmodel *cm, double *p, double *pt, const samples *fit, const int *idx, int nf, int M,
                 double *J, double *r, double *N, double *A, double *g)
{
    const cmodel c = *cm;
    int np = c.np;
    double f = cost(&c, p, fit, r), lam = 1e-3;
    dhe_ws *ws = spd_ws(nf);
    for (int it = 0; it < 200 && f > 0; it++) {
        jacobian(&c, p, fit, idx, nf, J);
        normal(M, nf, J, r, N, g);
        int ok = 0;
        for (int tries = 0; tries < 30 && !ok; tries++) {
            memcpy(A, N, sizeof(double) * nf * nf);
            for (int a = 0; a < nf; a++) A[a * nf + a] += lam * (N[a * nf + a] > 0 ? N[a * nf + a] : 1);
            double st[4 * DH_MAX_LINKS + 12];
            for (int a = 0; a < nf; a++) st[a] = -g[a];
            if (spd_solve(nf, A, st, ws)) { lam *= 10; continue; }
            memcpy(pt, p, sizeof(double) * np);
            double dn = 0, pn = 0;
            for (int a = 0; a < nf; a++) { pt[idx[a]] += st[a]; dn += st[a] * st[a]; pn += p[idx[a]] * p[idx[a]]; }
            double ft = cost(&c, pt, fit, r);
            if (ft < f) {
                memcpy(p, pt, sizeof(double) * np);
                ok = 1; lam = lam / 5 > 1e-12 ? lam / 5 : 1e-12;
                int conv = sqrt(dn) < 1e-15 * (1 + sqrt(pn)) || f - ft < 1e-28 * (1 + f);
                f = ft;
                if (conv) it = 1 << 20;
            } else {
                lam *= 4;
                cost(&c, p, fit, r);
                if (sqrt(dn) < 1e-15 * (1 + sqrt(pn))) { ok = 1; it = 1 << 20; }
            }
        }
        if (!ok) break;
    }
    dhe_ws_free(ws);
    return f;
}

/* ---- --plan: configurations that condition the identification ---- */

/* N configurations inside the limits (rad or m; +-pi or +-0.5 m without one) that maximise
 * the smallest eigenvalue of J^T J over the identifiable parameters: the parameters a large
 * random set identifies, then N of C candidates by exchange (each slot takes the candidate
 * that raises the smallest eigenvalue most, two passes).  emits q records. */
static int plan(ctx *cx, const cmodel *c, const int *free_)
{
    const dh_model *m = cx->m;
    int nq = m->nq, N = (int)cx->o->plan, np = c->np, status = 0;
    int C = N * 20 < 400 ? 400 : N * 20, nr = cx->o->measure ? 3 : 6;
    if (N > 100000) { snprintf(cx->err, sizeof cx->err, "--plan: at most 100000 configurations"); return EXIT_USAGE; }
    samples s = { .n = C, .pos = cx->o->measure };
    int *idx = calloc(np, sizeof *idx), *perm = calloc(np, sizeof *perm), *sel = calloc(N, sizeof *sel);
    double *p = malloc(sizeof(double) * np);
    s.q = malloc(sizeof(double) * C * nq);
    s.y = calloc((size_t)C * 12, sizeof(double));
    double *J = NULL, *G = NULL, *S = NULL, *T = NULL, *w = NULL;
    if (!idx || !perm || !sel || !p || !s.q || !s.y) goto nomem;
    memcpy(p, c->nom, sizeof(double) * np);
    unsigned long long rng = cx->o->seed >= 0 ? (unsigned long long)cx->o->seed : 1;
    for (int i = 0; i < C; i++)
        for (int k = 0; k < nq; k++) {
            double lo = m->q_revolute[k] ? -M_PI : -0.5, hi = -lo;
            if (m->has_limit[k]) { lo = m->q_lo[k] > lo || !m->q_revolute[k] ? m->q_lo[k] : lo; hi = m->q_hi[k] < hi || !m->q_revolute[k] ? m->q_hi[k] : hi; }
            s.q[(size_t)i * nq + k] = lo + (hi - lo) * dhu_rand(&rng);
        }
    /* the measurements are the nominal's own poses: J does not depend on them */
    for (int i = 0; i < C; i++) {
        dh_frame F;
        cfk(c, p, s.q + (size_t)i * nq, &F);
        double *y = s.y + (size_t)i * (s.pos ? 3 : 12);
        if (s.pos) memcpy(y, F.p, sizeof F.p); else { memcpy(y, F.R, sizeof F.R); memcpy(y + 9, F.p, sizeof F.p); }
    }
    int nf = 0;
    for (int k = 0; k < np; k++) if (free_[k]) idx[nf++] = k;
    int M = C * nr;
    J = malloc(sizeof(double) * M * (nf ? nf : 1));
    if (!J) goto nomem;
    jacobian(c, p, &s, idx, nf, J);
    int rank = dhe_colpiv_rank(M, nf, J, RANK_TOL, perm);
    if (rank < 0) goto nomem;
    /* keep the identifiable columns, in place */
    int keep[4 * DH_MAX_LINKS + 12], nk = 0;
    for (int t = 0; t < rank; t++) keep[nk++] = perm[t];
    G = malloc(sizeof(double) * C * nk * nk + 1);
    S = malloc(sizeof(double) * nk * nk + 1);
    T = malloc(sizeof(double) * nk * nk + 1);
    w = malloc(sizeof(double) * nk + 1);
    if (!G || !S || !T || !w) goto nomem;
    for (int i = 0; i < C; i++) {
        double *g = G + (size_t)i * nk * nk;
        for (int a = 0; a < nk; a++)
            for (int b = 0; b < nk; b++) {
                double v = 0;
                for (int t = 0; t < nr; t++) v += J[((size_t)i * nr + t) * nf + keep[a]] * J[((size_t)i * nr + t) * nf + keep[b]];
                g[a * nk + b] = v;
            }
    }
    memset(S, 0, sizeof(double) * nk * nk);
    for (int j = 0; j < N; j++) {
        sel[j] = j % C;
        for (int e = 0; e < nk * nk; e++) S[e] += G[(size_t)sel[j] * nk * nk + e];
    }
    double best = 0;
    if (nk && dhe_sym_eig_any(nk, S, w) == 0) best = w[0];
    for (int pass = 0; pass < 2; pass++)
        for (int j = 0; j < N; j++) {
            int bi = -1;
            for (int i = 0; i < C; i++) {
                if (i == sel[j]) continue;
                for (int e = 0; e < nk * nk; e++) T[e] = S[e] - G[(size_t)sel[j] * nk * nk + e] + G[(size_t)i * nk * nk + e];
                if (dhe_sym_eig_any(nk, T, w)) goto nomem;
                if (w[0] > best * (1 + 1e-12)) { best = w[0]; bi = i; }
            }
            if (bi < 0) continue;
            for (int e = 0; e < nk * nk; e++) S[e] += G[(size_t)bi * nk * nk + e] - G[(size_t)sel[j] * nk * nk + e];
            sel[j] = bi;
        }
    for (int j = 0; j < N && !status; j++) {
        char where[32];
        snprintf(where, sizeof where, "configuration %d", j + 1);
        dh_item it = { .key = "q", .kind = DH_ITEM_VECTOR, .cols = nq, .v = s.q + (size_t)sel[j] * nq };
        status = cx->emit(cx, &it, 1, where);
    }
    goto done;
nomem:
    snprintf(cx->err, sizeof cx->err, "out of memory");
    status = EXIT_SYSTEM;
done:
    free(idx); free(perm); free(sel); free(p); free(s.q); free(s.y); free(J); free(G); free(S); free(T); free(w);
    return status;
}

/* ---- the verb ---- */

static int jerrs(dh_out *o, const char *key, errs e)
{
    int r = dh_out_printf(o, "\"%s\":{\"position\":", key) || dh_out_number(o, e.rp);
    r |= dh_out_text(o, ",\"orientation\":") || dh_out_number(o, e.ro);
    r |= dh_out_text(o, ",\"max_position\":") || dh_out_number(o, e.mp);
    r |= dh_out_text(o, ",\"max_orientation\":") || dh_out_number(o, e.mo) || dh_out_text(o, "}");
    return r;
}

/* one line on stderr for each link calib switched to hayati */
static void say_hayati(ctx *cx, const int *switched)
{
    const dh_model *m = cx->m;
    for (int i = 0; i < m->nlink; i++)
        if (switched[i]) {
            char msg[160];
            int ax = m->convention == DH_STANDARD ? i + 1 : i;    /* joint axes ax and ax + 1 */
            snprintf(msg, sizeof msg, "link %d calibrated as a hayati link: |sin alpha| = %.3g < %g (joint axes %d and %d nearly parallel)",
                     i + 1, fabs(sin(m->link_alpha[i])), HAYATI_SIN, ax, ax + 1);
            if (cx->warn) cx->warn(cx, msg); else fprintf(stderr, "%s\n", msg);
        }
}

static int run_calib(ctx *cx)
{
    const dh_model *m = cx->m;
    const options *o = cx->o;
    int L = m->nlink, np = 4 * L + 12, status = 0;
    cmodel c = { .m = m, .L = L, .np = np, .nq = m->nq, .first = m->chain_first[m->tool_chain], .last = dh_tool_link(m) };
    samples fit = { .pos = o->measure }, hold = { .pos = o->measure };
    int M = 0;
    c.hayati = calloc(L, sizeof *c.hayati);
    c.nom = calloc(np, sizeof *c.nom);
    c.v = calloc(L, sizeof *c.v);
    int *free_ = calloc(np, sizeof *free_), *idx = calloc(np, sizeof *idx), *perm = calloc(np, sizeof *perm);
    int *unid = calloc(np, sizeof *unid), *switched = calloc(L, sizeof *switched), *moved = calloc(np, sizeof *moved);
    double *p = calloc(np, sizeof *p), *pt = calloc(np, sizeof *pt), *sig = calloc(np, sizeof *sig);
    double *J = NULL, *r = NULL, *N = NULL, *A = NULL, *g = NULL;
    if (!c.hayati || !c.nom || !c.v || !free_ || !idx || !perm || !unid || !switched || !moved || !p || !pt || !sig) goto nomem;

    /* nominal parameters; links whose z axis is (nearly) parallel to the previous one become
     * hayati links (d moves to the next link when alpha is exactly 0 or pi) */
    for (int i = 0; i < L; i++) {
        c.hayati[i] = m->link_hayati[i];
        c.nom[4 * i] = m->link_hayati[i] ? m->link_beta[i] : m->link_d0[i];
        c.nom[4 * i + 1] = m->link_a[i];
        c.nom[4 * i + 2] = m->link_alpha[i];
        c.nom[4 * i + 3] = m->link_theta0[i];
    }
    for (int i = c.first; i <= c.last && !o->no_hayati; i++) {
        if (c.hayati[i] || m->link_type[i] != DH_REVOLUTE) continue;
        /* standard: alpha_i between z_(i-1) and z_i; modified: alpha of row i between z_(i-1) and z_i */
        if (fabs(sin(m->link_alpha[i])) >= HAYATI_SIN) continue;
        if (m->convention == DH_STANDARD && i == c.last) continue;
        if (m->convention == DH_MODIFIED && i == c.first) continue;
        int j = i;
        double d = c.nom[4 * j];
        if (d != 0) {
            int nx = j + 1;
            if (m->convention != DH_STANDARD || nx > c.last || m->link_hayati[nx] || m->link_type[nx] == DH_PRISMATIC || fabs(sin(m->link_alpha[j])) > 1e-15) continue;
            c.nom[4 * nx] += cos(m->link_alpha[j]) * d;   /* Tz(d) Tx(a) Rx(0 or pi) Rz(q) = Tx(a) Rx(..) Rz(q) Tz(+-d) */
        }
        c.nom[4 * j] = 0;
        c.hayati[j] = switched[j] = 1;
    }
    memcpy(p, c.nom, sizeof(double) * np);
    /* masks: every link parameter of the tool chain by default, base and tool fixed */
    for (int k = 0; k < 4 * L; k++) free_[k] = k / 4 >= c.first && k / 4 <= c.last;
    if ((status = apply_mask(cx, &c, o->free_list, 1, free_, "--free")) || (status = apply_mask(cx, &c, o->fix_list, 0, free_, "--fix"))) goto done;
    for (int k = 0; k < 4 * L; k++) if (k / 4 < c.first || k / 4 > c.last) free_[k] = 0;
    if (o->plan) { say_hayati(cx, switched); status = plan(cx, &c, free_); goto done; }

    if ((status = read_samples(cx, STDIN_FILENO, "<stdin>", &fit))) goto done;
    if (o->holdout) {
        int fd = open(o->holdout, O_RDONLY);
        if (fd < 0) { snprintf(cx->err, sizeof cx->err, "--holdout: cannot open '%s'", o->holdout); status = EXIT_USAGE; goto done; }
        status = read_samples(cx, fd, o->holdout, &hold);
        close(fd);
        if (status) goto done;
    }
    int nr = nres(&fit);
    M = fit.n * nr;
    int nf = 0;
    for (int k = 0; k < np; k++) if (free_[k]) idx[nf++] = k;
    if (M < nf || fit.n == 0) { snprintf(cx->err, sizeof cx->err, "<stdin>: %d samples give %d equations for %d free parameters", fit.n, M, nf); status = EXIT_RECORD; goto done; }
    say_hayati(cx, switched);
    J = malloc(sizeof(double) * M * (nf ? nf : 1));
    r = malloc(sizeof(double) * M);
    N = malloc(sizeof(double) * (nf * nf + 1));
    A = malloc(sizeof(double) * (nf * nf + 1));
    g = malloc(sizeof(double) * (nf + 1));
    if (!J || !r || !N || !A || !g) goto nomem;

    /* identifiability: rank-revealing QR of J with unit columns; the columns past the rank
     * (and zero columns) are held.  first at the nominal, then again at the estimate: a
     * direction the nominal could not see (DH's d at exactly parallel axes) is freed once
     * the estimate sees it, and LM goes on (this is how DH's d runs away) */
    int nall = nf, prev_rank = -1;
    errs eb = errors(&c, p, &fit), hb = errors(&c, p, &hold);
    double f = 0;
    for (int round = 0; round < 4; round++) {
        nf = 0;
        for (int k = 0; k < np; k++) if (free_[k]) idx[nf++] = k;
        jacobian(&c, p, &fit, idx, nf, J);
        for (int j = 0; j < nf; j++) {
            double s = 0;
            for (int i = 0; i < M; i++) s += J[(size_t)i * nf + j] * J[(size_t)i * nf + j];
            s = sqrt(s);
            for (int i = 0; i < M; i++) J[(size_t)i * nf + j] = s > 0 ? J[(size_t)i * nf + j] / s : 0;
        }
        int rank = dhe_colpiv_rank(M, nf, J, RANK_TOL, perm);
        if (rank < 0) goto nomem;
        if (rank <= prev_rank) { nf = 0; for (int k = 0; k < np; k++) if (free_[k] && !unid[k]) idx[nf++] = k; break; }
        prev_rank = rank;
        memset(unid, 0, sizeof(int) * np);
        for (int t = rank; t < nf; t++) unid[idx[perm[t]]] = 1;
        int nf2 = 0;
        for (int j = 0; j < nf; j++) if (!unid[idx[j]]) idx[nf2++] = idx[j];
        nf = nf2;
        for (int k = 0; k < np; k++) if (unid[k]) p[k] = c.nom[k];
        f = lm(&c, p, pt, &fit, idx, nf, M, J, r, N, A, g);
        if (rank == nall) break;
    }
    f = cost(&c, p, &fit, r);

    /* sigma: s^2 (J^T J)^-1 at the estimate, s^2 the weighted residual variance; the
     * residuals are in units of UNIT_POS and UNIT_ROT */
    jacobian(&c, p, &fit, idx, nf, J);
    normal(M, nf, J, r, N, g);
    double s2 = M > nf ? f / (M - nf) : 0;
    double cor[NCOR][3];             /* the strongest correlations: r, its two parameters */
    int ncor = 0;
    double *cov = malloc(sizeof(double) * (nf * nf + 1));
    if (!cov) goto nomem;
    int covok = 1;
    dhe_ws *ws = spd_ws(nf);
    for (int a = 0; a < nf && covok; a++) {
        double e[4 * DH_MAX_LINKS + 12] = { 0 };
        e[a] = 1;
        if (spd_solve(nf, N, e, ws)) covok = 0;
        for (int b = 0; b < nf; b++) cov[a * nf + b] = e[b];
    }
    dhe_ws_free(ws);
    for (int a = 0; a < nf && covok; a++) {
        sig[idx[a]] = sqrt(s2 * cov[a * nf + a]);
        for (int b = a + 1; b < nf; b++) {
            double rr = cov[a * nf + b] / sqrt(cov[a * nf + a] * cov[b * nf + b]);
            /* insert into the list sorted by |r|, dropping the weakest */
            int at = ncor < NCOR ? ncor++ : NCOR;
            while (at > 0 && fabs(rr) > fabs(cor[at - 1][0])) { if (at < NCOR) memcpy(cor[at], cor[at - 1], sizeof cor[0]); at--; }
            if (at < NCOR) { cor[at][0] = rr; cor[at][1] = idx[a]; cor[at][2] = idx[b]; }
        }
    }
    free(cov);
    /* a change below 1e-12 (m or rad) is rounding: the file keeps the nominal there */
    for (int a = 0; a < nf; a++) moved[idx[a]] = fabs(p[idx[a]] - c.nom[idx[a]]) > 1e-12;
    for (int a = 0; a < nf; a++) pt[idx[a]] = moved[idx[a]] ? p[idx[a]] : c.nom[idx[a]];
    for (int k = 0; k < np; k++) if (!free_[k] || unid[k]) pt[k] = p[k];
    errs ea = errors(&c, p, &fit), ha = errors(&c, p, &hold);

    /* the report */
    dh_out *out = cx->out;
    char nm[64], nm2[64];
    int w = 0;
    if (out->format == DH_JSON) {
        w |= dh_out_printf(out, "{\"samples\":%d,", fit.n) || jerrs(out, "rms_before", eb) || dh_out_text(out, ",") || jerrs(out, "rms_after", ea);
        w |= dh_out_text(out, ",\"holdout_rms\":");
        if (hold.n) w |= dh_out_printf(out, "{\"samples\":%d,", hold.n) || jerrs(out, "before", hb) || dh_out_text(out, ",") || jerrs(out, "after", ha) || dh_out_text(out, "}");
        else w |= dh_out_text(out, "null");
        w |= dh_out_text(out, ",\"params\":[");
        int first = 1;
        for (int k = 0; k < np; k++) {
            if (!free_[k]) continue;
            param_name(&c, k, nm, sizeof nm);
            w |= dh_out_printf(out, "%s{\"name\":\"%s\",\"nominal\":", first ? "" : ",", nm) || dh_out_number(out, c.nom[k]);
            w |= dh_out_text(out, ",\"value\":") || dh_out_number(out, p[k]) || dh_out_text(out, ",\"sigma\":");
            w |= unid[k] || !covok ? dh_out_text(out, "null") : dh_out_number(out, sig[k]);
            w |= dh_out_text(out, "}");
            first = 0;
        }
        w |= dh_out_text(out, "],\"unidentifiable\":[");
        first = 1;
        for (int k = 0; k < np; k++) if (unid[k]) { param_name(&c, k, nm, sizeof nm); w |= dh_out_printf(out, "%s\"%s\"", first ? "" : ",", nm); first = 0; }
        w |= dh_out_text(out, "],\"hayati\":[");
        first = 1;
        for (int i = 0; i < L; i++) if (c.hayati[i]) { w |= dh_out_printf(out, "%s%d", first ? "" : ",", i + 1); first = 0; }
        w |= dh_out_text(out, "],\"correlations\":[");
        for (int t = 0; t < ncor; t++) {
            param_name(&c, (int)cor[t][1], nm, sizeof nm); param_name(&c, (int)cor[t][2], nm2, sizeof nm2);
            w |= dh_out_printf(out, "%s{\"a\":\"%s\",\"b\":\"%s\",\"r\":", t ? "," : "", nm, nm2) || dh_out_number(out, cor[t][0]) || dh_out_text(out, "}");
        }
        w |= dh_out_text(out, "]}\n");
    } else {
        char b1[40], b2[40], b3[40], b4[40];
        w |= dh_out_printf(out, "samples %d\n", fit.n);
        const errs *E[4] = { &eb, &ea, &hb, &ha };
        const char *K[4] = { "before", "after", "holdout_before", "holdout_after" };
        for (int t = 0; t < (hold.n ? 4 : 2); t++) {
            dhio_format(E[t]->rp, b1); dhio_format(E[t]->ro, b2); dhio_format(E[t]->mp, b3); dhio_format(E[t]->mo, b4);
            w |= dh_out_printf(out, "%s rms %s m %s rad max %s m %s rad\n", K[t], b1, b2, b3, b4);
        }
        for (int k = 0; k < np; k++) {
            if (!free_[k]) continue;
            param_name(&c, k, nm, sizeof nm);
            dhio_format(c.nom[k], b1); dhio_format(p[k], b2);
            if (unid[k] || !covok) snprintf(b3, sizeof b3, "unidentifiable"); else dhio_format(sig[k], b3);
            w |= dh_out_printf(out, "%-8s %s %s %s\n", nm, b1, b2, b3);
        }
        for (int t = 0; t < ncor; t++) {
            param_name(&c, (int)cor[t][1], nm, sizeof nm); param_name(&c, (int)cor[t][2], nm2, sizeof nm2);
            dhio_format(cor[t][0], b1);
            w |= dh_out_printf(out, "correlation %s %s %s\n", nm, nm2, b1);
        }
    }
    if (w || dh_out_end_record(out) == DH_OUT_NOMEM) { snprintf(cx->err, sizeof cx->err, "out of memory"); status = EXIT_SYSTEM; goto done; }
    if (o->write) status = write_file(cx, &c, pt, switched, moved, eb, ea, fit.n);
    goto done;
nomem:
    snprintf(cx->err, sizeof cx->err, "out of memory");
    status = EXIT_SYSTEM;
done:
    free(c.hayati); free(c.nom); free(c.v); free(free_); free(idx); free(perm); free(unid); free(switched); free(moved);
    free(p); free(pt); free(sig); free(J); free(r); free(N); free(A); free(g);
    free(fit.q); free(fit.y); free(hold.q); free(hold.y);
    return status;
}

const verb verb_calib = { .name = "calib", .run = run_calib,
    .summary = "kinematic calibration from measured poses (q T16, or q x y z with --measure position)",
    .opts = OPT_CALIB | OPT_SEED, .deg_out = { "q" } };
