/* ident.c - base parameters by pivoted QR, and weighted least squares over records
 * (see ident.h for the method). */
#include "ident.h"
#include "la.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define BLOCK 64            /* records a normal-matrix update takes at once */

void dh_base_free(dh_base *b)
{
    free(b->col);
    free(b->K);
    b->col = NULL;
    b->K = NULL;
}

/* a fixed sequence in [0, 1) (64-bit lcg, the high bits) */
static double next01(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) * 0x1.0p-53;
}

int dh_base_find(const dh_model *m, dh_reg *reg, int samples, dh_base *b)
{
    int n = m->nq, p = dh_reg_count(reg), rows = samples * n;
    memset(b, 0, sizeof *b);
    if (rows < p) rows = p, samples = (p + n - 1) / n, rows = samples * n;
    double *W = calloc((size_t)rows * p, sizeof *W), *R = calloc((size_t)p * p, sizeof *R);
    double *d = calloc((size_t)p, sizeof *d);
    double q[DH_MAX_Q], qd[DH_MAX_Q], qdd[DH_MAX_Q];
    b->col = calloc((size_t)p, sizeof *b->col);
    if (!W || !R || !d || !b->col) goto fail;
    unsigned long long s = 12345;
    for (int k = 0; k < samples; k++) {
        for (int j = 0; j < n; j++) {
            double lo = m->q_revolute[j] ? -M_PI : -1, hi = -lo;
            if (m->has_limit[j]) { lo = m->q_lo[j]; hi = m->q_hi[j]; }
            q[j] = lo + (hi - lo) * next01(&s);
            qd[j] = 4 * next01(&s) - 2;
            qdd[j] = 4 * next01(&s) - 2;
        }
        dh_regressor(m, reg, q, qd, qdd, W + (size_t)k * n * p);
    }
    double dmax = 0;
    for (int c = 0; c < p; c++) {
        double ss = 0;
        for (int i = 0; i < rows; i++) ss += W[(size_t)i * p + c] * W[(size_t)i * p + c];
        d[c] = sqrt(ss);
        dmax = fmax(dmax, d[c]);
    }
    /* a column at rounding level (cos 90 deg is 6e-17, not 0) is a zero column */
    for (int c = 0; c < p; c++) {
        int zero = !(d[c] > 1e-10 * dmax);
        for (int i = 0; i < rows; i++) W[(size_t)i * p + c] = zero ? 0 : W[(size_t)i * p + c] / d[c];
        if (zero) d[c] = 1;
    }
    int r;
    if (dhe_qrcp(rows, p, W, DH_BASE_TOL, b->col, R, &r)) goto fail;
    b->p = p;
    b->r = r;
    int nd = p - r;
    b->K = calloc((size_t)r * nd + 1, sizeof *b->K);
    if (!b->K) goto fail;
    /* R11 K = R12 by back substitution, column by column, then unscaled */
    for (int j = 0; j < nd; j++) {
        for (int i = r - 1; i >= 0; i--) {
            double x = R[i * p + r + j];
            for (int k = i + 1; k < r; k++) x -= R[i * p + k] * b->K[(size_t)k * nd + j];
            b->K[(size_t)i * nd + j] = x / R[i * p + i];
        }
    }
    for (int i = 0; i < r; i++)
        for (int j = 0; j < nd; j++) {
            double *k = &b->K[(size_t)i * nd + j];
            *k = fabs(*k) < 1e-10 ? 0 : *k * d[b->col[r + j]] / d[b->col[i]];
        }
    /* base and dependent columns each in parameter order (names read as the file's) */
    int *ord = (int *)(void *)W, *tmp = ord + p;     /* W is free now: 2 p ints */
    double *K2 = R;                 /* and R: r x nd doubles */
    for (int half = 0; half < 2; half++) {
        int lo = half ? r : 0, cnt = half ? nd : r;
        for (int i = 0; i < cnt; i++) ord[i] = i;
        for (int i = 1; i < cnt; i++)
            for (int k = i; k > 0 && b->col[lo + ord[k - 1]] > b->col[lo + ord[k]]; k--) {
                int t = ord[k]; ord[k] = ord[k - 1]; ord[k - 1] = t;
            }
        for (int i = 0; i < cnt; i++) tmp[i] = b->col[lo + ord[i]];
        for (int i = 0; i < r; i++)
            for (int j = 0; j < nd; j++)
                K2[(size_t)i * nd + j] = half ? b->K[(size_t)i * nd + ord[j]] : b->K[(size_t)ord[i] * nd + j];
        memcpy(b->K, K2, sizeof(double) * (size_t)r * nd);
        memcpy(b->col + lo, tmp, sizeof(int) * cnt);
    }
    free(W); free(R); free(d);
    return 0;
fail:
    free(W); free(R); free(d);
    dh_base_free(b);
    return 1;
}

void dh_base_of(const dh_base *b, const double *pi, double *beta)
{
    int r = b->r, nd = b->p - b->r;
    for (int i = 0; i < r; i++) {
        double s = pi[b->col[i]];
        for (int j = 0; j < nd; j++) s += b->K[(size_t)i * nd + j] * pi[b->col[r + j]];
        beta[i] = s;
    }
}

struct dh_ident {
    int n, p, r, nblk;
    long N;
    dh_reg *reg;
    const dh_base *b;
    double *Y, *Yb;         /* (n x p), (n x r) */
    double *A, *bv, *g;     /* per joint: (n x r x r), (n x r), (n x r) */
    double *tt, *rss;       /* (n) */
    double *blk;            /* (n x BLOCK x r) rows waiting for the normal matrices */
    double *x0, *sc, *w, *M, *V, *t;    /* (r), (r), (r), (r x r), (r x r), (r) */
};

void dh_ident_free(dh_ident *id)
{
    if (!id) return;
    free(id->Y);
    free(id);
}

dh_ident *dh_ident_alloc(const dh_model *m, dh_reg *reg, const dh_base *b)
{
    int n = m->nq, p = b->p, r = b->r;
    dh_ident *id = calloc(1, sizeof *id);
    if (!id) return NULL;
    id->n = n; id->p = p; id->r = r;
    id->reg = reg;
    id->b = b;
    size_t rr = (size_t)r * r;
    size_t total = (size_t)n * p + (size_t)n * r + n * rr + 2 * (size_t)n * r + 2 * (size_t)n
                 + (size_t)n * BLOCK * r + 4 * (size_t)r + 2 * rr + 1;
    if (!(id->Y = calloc(total, sizeof(double)))) { free(id); return NULL; }
    double *x = id->Y + (size_t)n * p;
    id->Yb = x; x += (size_t)n * r;
    id->A = x; x += n * rr;
    id->bv = x; x += (size_t)n * r;
    id->g = x; x += (size_t)n * r;
    id->tt = x; x += n;
    id->rss = x; x += n;
    id->blk = x; x += (size_t)n * BLOCK * r;
    id->x0 = x; x += r;
    id->sc = x; x += r;
    id->w = x; x += r;
    id->t = x; x += r;
    id->M = x; x += rr;
    id->V = x;
    return id;
}

/* the base columns of the regressor at a state, into Yb */
static void base_rows(const dh_model *m, dh_ident *id, const double *q, const double *qd, const double *qdd)
{
    int n = id->n, p = id->p, r = id->r;
    dh_regressor(m, id->reg, q, qd, qdd, id->Y);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < r; i++) id->Yb[j * r + i] = id->Y[(size_t)j * p + id->b->col[i]];
}

static void flush(dh_ident *id)
{
    int r = id->r;
    for (int j = 0; j < id->n && id->nblk; j++)
        dhe_syrk(id->nblk, r, id->blk + (size_t)j * BLOCK * r, id->A + (size_t)j * r * r);
    id->nblk = 0;
}

void dh_ident_add(const dh_model *m, dh_ident *id, const double *q, const double *qd, const double *qdd, const double *tau)
{
    int n = id->n, r = id->r;
    base_rows(m, id, q, qd, qdd);
    for (int j = 0; j < n; j++) {
        const double *y = id->Yb + j * r;
        double *bv = id->bv + j * r;
        memcpy(id->blk + ((size_t)j * BLOCK + id->nblk) * r, y, sizeof(double) * r);
        for (int i = 0; i < r; i++) bv[i] += tau[j] * y[i];
        id->tt[j] += tau[j] * tau[j];
    }
    id->N++;
    if (++id->nblk == BLOCK) flush(id);
}

/* M = sum_j wt_j A_j, scaled to a unit diagonal (sc), its eigen decomposition into w, V;
 * the condition number of the scaled Y (sqrt of M's) */
static int decompose(dh_ident *id, const double *wt, double *cond)
{
    int r = id->r;
    memset(id->M, 0, sizeof(double) * r * r);
    for (int j = 0; j < id->n; j++)
        for (size_t k = 0; k < (size_t)r * r; k++) id->M[k] += wt[j] * id->A[(size_t)j * r * r + k];
    for (int i = 0; i < r; i++) id->sc[i] = id->M[i * r + i] > 0 ? sqrt(id->M[i * r + i]) : 1;
    for (int i = 0; i < r; i++)
        for (int k = 0; k < r; k++) id->M[i * r + k] /= id->sc[i] * id->sc[k];
    if (dhe_sym_eigv(r, id->M, id->w, id->V)) return 1;
    double lmax = id->w[r - 1], lmin = id->w[0];
    *cond = lmin > 0 ? sqrt(lmax / lmin) : INFINITY;
    return 0;
}

/* x = M^-1 v in the unscaled parameters, from decompose's factors */
static void solve_with(dh_ident *id, const double *v, double *x)
{
    int r = id->r;
    for (int k = 0; k < r; k++) {
        double s = 0;
        for (int i = 0; i < r; i++) s += id->V[i * r + k] * v[i] / id->sc[i];
        id->t[k] = s / id->w[k];
    }
    for (int i = 0; i < r; i++) {
        double s = 0;
        for (int k = 0; k < r; k++) s += id->V[i * r + k] * id->t[k];
        x[i] = s / id->sc[i];
    }
}

int dh_ident_solve_ols(dh_ident *id, double *cond, int weak[9])
{
    int r = id->r, n = id->n;
    double one[DH_MAX_Q] = { 0 };
    flush(id);
    for (int j = 0; j < n; j++) one[j] = 1;
    weak[0] = -1;
    if (decompose(id, one, cond)) { *cond = INFINITY; return 1; }
    if (!(*cond <= DH_EXCITE_COND)) {
        /* the direction seen least: its largest components, in order */
        const double *V = id->V;
        int nw = 0;
        unsigned char used[4096] = { 0 };
        while (nw < 8 && nw < r) {
            int best = -1;
            for (int i = 0; i < r && i < 4096; i++)
                if (!used[i] && (best < 0 || fabs(V[i * r]) > fabs(V[best * r]))) best = i;
            if (best < 0 || fabs(V[best * r]) < 0.1) break;
            used[best] = 1;
            weak[nw++] = best;
        }
        weak[nw] = -1;
        return 1;
    }
    double *b = id->g;      /* sum_j b_j, before pass 2 fills g */
    memset(b, 0, sizeof(double) * r);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < r; i++) b[i] += id->bv[j * r + i];
    solve_with(id, b, id->x0);
    memset(id->g, 0, sizeof(double) * (size_t)n * r);
    return 0;
}

void dh_ident_residual(const dh_model *m, dh_ident *id, const double *q, const double *qd, const double *qdd, const double *tau)
{
    int n = id->n, r = id->r;
    base_rows(m, id, q, qd, qdd);
    for (int j = 0; j < n; j++) {
        const double *y = id->Yb + j * r;
        double e = tau[j];
        for (int i = 0; i < r; i++) e -= y[i] * id->x0[i];
        id->rss[j] += e * e;
        double *g = id->g + j * r;
        for (int i = 0; i < r; i++) g[i] += e * y[i];
    }
}

int dh_ident_solve(dh_ident *id, double *beta, double *sigma, double *rms)
{
    int n = id->n, r = id->r;
    double rss[DH_MAX_Q], wt[DH_MAX_Q] = { 0 }, cond, dof = id->N - (double)r / n, big = 0;
    if (dof < 1) dof = 1;
    for (int j = 0; j < n; j++) { rss[j] = id->rss[j]; big = fmax(big, id->tt[j] / id->N); }
    double *gw = beta, *dx = sigma;     /* scratch until they are written */
    /* the weights from the residuals of the last solution: the ordinary one leaves the noise
     * of the large joints in the small ones, so a few rounds (each O(n r^2 + r^3), no pass
     * over the data: rss_j(x0 + dx) = rss_j(x0) - 2 dx.g_j + dx' A_j dx) */
    for (int it = 0; it < 4; it++) {
        /* noiseless data: the variances are rounding; keep the weights finite and comparable */
        for (int j = 0; j < n; j++) wt[j] = 1 / fmax(rss[j] / dof, fmax(1e-30 * big, DBL_MIN));
        if (decompose(id, wt, &cond)) return 1;
        memset(gw, 0, sizeof(double) * r);
        for (int j = 0; j < n; j++)
            for (int i = 0; i < r; i++) gw[i] += wt[j] * id->g[j * r + i];
        solve_with(id, gw, dx);
        for (int j = 0; j < n; j++) {
            const double *A = id->A + (size_t)j * r * r, *g = id->g + j * r;
            double quad = 0, lin = 0;
            for (int i = 0; i < r; i++) {
                double s = 0;
                for (int k = 0; k < r; k++) s += A[i * r + k] * dx[k];
                quad += dx[i] * s;
                lin += dx[i] * g[i];
            }
            rss[j] = fmax(0, id->rss[j] - 2 * lin + quad);
        }
    }
    for (int j = 0; j < n; j++) rms[j] = sqrt(rss[j] / id->N);
    for (int i = 0; i < r; i++) beta[i] = id->x0[i] + dx[i];
    /* sigma_i = sqrt((A_w^-1)_ii) = sqrt(sum_k V_ik^2 / w_k) / sc_i */
    for (int i = 0; i < r; i++) {
        double s = 0;
        for (int k = 0; k < r; k++) s += id->V[i * r + k] * id->V[i * r + k] / id->w[k];
        sigma[i] = sqrt(s) / id->sc[i];
    }
    return 0;
}

void dh_ident_predict(const dh_model *m, dh_ident *id, const double *beta, const double *q, const double *qd,
                      const double *qdd, double *tau)
{
    int r = id->r;
    base_rows(m, id, q, qd, qdd);
    for (int j = 0; j < id->n; j++) {
        double s = 0;
        for (int i = 0; i < r; i++) s += id->Yb[j * r + i] * beta[i];
        tau[j] = s;
    }
}

/* one pass of the biquad over y (len), started at rest on y[0] */
static void biquad(double *y, long len, const double c[5], int backwards)
{
    long i0 = backwards ? len - 1 : 0, step = backwards ? -1 : 1;
    double x1 = y[i0], x2 = y[i0], y1 = y[i0], y2 = y[i0];
    for (long k = 0, i = i0; k < len; k++, i += step) {
        double x = y[i], v = c[0] * x + c[1] * x1 + c[2] * x2 - c[3] * y1 - c[4] * y2;
        x2 = x1; x1 = x; y2 = y1; y1 = v;
        y[i] = v;
    }
}

void dh_filtfilt(double *x, long N, long stride, double wc, double *scratch)
{
    if (N < 2) return;
    double K = tan(M_PI * wc), r2 = sqrt(2.0), nrm = 1 / (1 + r2 * K + K * K);
    double c[5] = { K * K * nrm, 2 * K * K * nrm, K * K * nrm, 2 * (K * K - 1) * nrm, (1 - r2 * K + K * K) * nrm };
    long P = (long)ceil(6 / wc);
    if (P > N - 1) P = N - 1;
    double *y = scratch;
    /* odd reflection about each end: 2 x_0 - x_k before, 2 x_(N-1) - x_(N-1-k) after */
    for (long k = 0; k < P; k++) y[k] = 2 * x[0] - x[(P - k) * stride];
    for (long i = 0; i < N; i++) y[P + i] = x[i * stride];
    for (long k = 0; k < P; k++) y[P + N + k] = 2 * x[(N - 1) * stride] - x[(N - 2 - k) * stride];
    biquad(y, N + 2 * P, c, 0);
    biquad(y, N + 2 * P, c, 1);
    for (long i = 0; i < N; i++) x[i * stride] = y[P + i];
}
