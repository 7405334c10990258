/* svd.c - one-sided (Hestenes) Jacobi SVD of a matrix of at most 6 x 8 in plain C.
 * the p rows of X (A, or A^T when A is tall, so p = min(m, n) <= q) are rotated in pairs
 * from the left, X <- G X, until every pair is orthogonal to q eps relative to their norms;
 * then sigma_i = |x_i|, one side's vectors are the rows of G and the other's the rows of X
 * over their norms, completed to a basis. no pass touches G when its side is not asked for,
 * and X's rotations are the same either way, so sigma's bits do not depend on the request. */
#include "svd.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

#define MAXSWEEP 40
#define ZERO_ROW 0x1p-200     /* a row this short (of the scaled matrix, max entry 1..2) is
                               * rounding alone: it rotates no more (the test below would
                               * underflow) and its direction comes from the completion */

static inline double dot(const double *a, const double *b, int q)
{
    /* two sums, odd and even terms: half the chain of dependent adds */
    double s0 = 0, s1 = 0;
    int k = 0;
    for (; k + 1 < q; k += 2) { s0 += a[k] * b[k]; s1 += a[k + 1] * b[k + 1]; }
    if (k < q) s0 += a[k] * b[k];
    return s0 + s1;
}

static inline void rot(double *a, double *b, int q, double c, double s)
{
    for (int k = 0; k < q; k++) {
        double x = a[k], y = b[k];
        a[k] = c * x - s * y;
        b[k] = s * x + c * y;
    }
}

/* the pairs of a sweep in round-robin order: each round's pairs share no row, so the
 * processor overlaps their rotations (a cyclic-by-rows sweep is one long chain) */
static int pairs(int p, int (*pr)[2])
{
    int pos[DHU_SVD_MAXM + 1], P = p + (p & 1), n = 0;
    for (int i = 0; i < P; i++) pos[i] = i;
    for (int r = 0; r < P - 1; r++) {
        for (int i = 0; i < P / 2; i++) {
            int a = pos[i], b = pos[P - 1 - i];
            if (a >= p || b >= p) continue;     /* the bye of an odd p */
            pr[n][0] = a < b ? a : b;
            pr[n][1] = a < b ? b : a;
            n++;
        }
        int last = pos[P - 1];
        for (int i = P - 1; i > 1; i--) pos[i] = pos[i - 1];
        pos[1] = last;
    }
    return n;
}

/* sweeps over the pairs of rows of X (p x q, rows w >= q apart) until none rotates; the
 * w - q entries after each row (G's, when asked for) take the same rotations. inlined with
 * constant sizes for the Jacobian shapes. */
static inline __attribute__((always_inline)) void jacobi(int p, int q, int w, double *X)
{
    const double tol2 = (q * DBL_EPSILON) * (q * DBL_EPSILON);
    double d[DHU_SVD_MAXM];
    int pr[DHU_SVD_MAXM * (DHU_SVD_MAXM - 1) / 2][2], np = pairs(p, pr);
    for (int sweep = 0; sweep < MAXSWEEP; sweep++) {
        /* the squared norms afresh each sweep: the updates below drift */
        for (int i = 0; i < p; i++) d[i] = dot(X + i * w, X + i * w, q);
        int rotated = 0;
        for (int e = 0; e < np; e++) {
            int i = pr[e][0], j = pr[e][1];
            double *xi = X + i * w, *xj = X + j * w;
            double g = dot(xi, xj, q), a = d[i], b = d[j];
            /* orthogonal enough: |g| <= tol |x_i| |x_j|, squared (the scaled norms neither
             * overflow nor, above ZERO_ROW, underflow) */
            if (a < ZERO_ROW * ZERO_ROW || b < ZERO_ROW * ZERO_ROW) continue;
            if (!(g * g > tol2 * a * b)) continue;
            /* the rotation by the smaller angle that makes x_i, x_j orthogonal
             * (Rutishauser): t = tan, zeta = cot(2 angle) */
            double zeta = (b - a) / (2 * g), t, c, s;
            if (fabs(zeta) > 0x1p500) { t = 0.5 / zeta; c = 1; s = t; }
            else {
                /* with r = sqrt(1 + zeta^2), D = |zeta| + r: t = 1/D and 1 + t^2 =
                 * 2 r / D, so s = 1 / sqrt(2 r D) and c = D s: one division fewer */
                double r = sqrt(1 + zeta * zeta), D = fabs(zeta) + r, is = 1 / sqrt(2 * r * D);
                s = copysign(is, zeta);
                c = D * is;
                t = copysign(2 * r * is * is, zeta);
            }
            rot(xi, xj, w, c, s);
            /* the norms move by t g; the one that shrinks loses digits when it shrinks
             * far, so that one is summed again */
            double na = a - t * g, nb = b + t * g;
            d[i] = na < 0.5 * a ? dot(xi, xi, q) : na;
            d[j] = nb < 0.5 * b ? dot(xj, xj, q) : nb;
            rotated++;
        }
        if (!rotated) break;
    }
}

/* v (d) orthogonalised against the columns of Q (d x d, row-major) flagged in have (passes
 * times), normalised, into column j */
static void put_orth(int d, double *Q, int *have, double *v, int j, int passes)
{
    for (int pass = 0; pass < passes; pass++)
        for (int c = 0; c < d; c++) {
            if (!have[c]) continue;
            double pr = 0;
            for (int l = 0; l < d; l++) pr += Q[l * d + c] * v[l];
            for (int l = 0; l < d; l++) v[l] -= pr * Q[l * d + c];
        }
    double nv = sqrt(dot(v, v, d));
    for (int l = 0; l < d; l++) Q[l * d + j] = v[l] / nv;
    have[j] = 1;
}

/* columns of Q (d x d, row-major) not flagged in have: each the e_l of least squared
 * projection on the columns already there (the first such l on a tie), orthogonalised twice
 * against them and normalised */
static void complete(int d, double *Q, int *have)
{
    for (int j = 0; j < d; j++) {
        if (have[j]) continue;
        int best = 0;
        double least = INFINITY;
        for (int l = 0; l < d; l++) {
            double pr = 0;
            for (int c = 0; c < d; c++) if (have[c]) pr += Q[l * d + c] * Q[l * d + c];
            if (pr < least) { least = pr; best = l; }
        }
        double v[DHU_SVD_MAXN] = { 0 };
        v[best] = 1;
        put_orth(d, Q, have, v, j, 2);
    }
}

/* X (scaled A, or A^T when tall) rotated to orthogonal rows, G's rows after them when
 * withg; sigma descending (equal ones keep their row order) */
static int run(int m, int n, const double *A, int withg, dhu_svd_state *st, double *sigma)
{
    if (m < 1 || m > DHU_SVD_MAXM || n < 1 || n > DHU_SVD_MAXN) return 1;
    double amax = 0;
    for (int i = 0; i < m * n; i++) {
        if (!isfinite(A[i])) return 1;
        if (fabs(A[i]) > amax) amax = fabs(A[i]);
    }
    /* scale by a power of two to a largest entry in [1, 2): exact, and the squares of the
     * norms neither overflow nor (above ZERO_ROW) underflow */
    double scale = amax > 0 ? ldexp(1.0, -ilogb(amax)) : 1;
    int tall = m > n, p = tall ? n : m, q = tall ? m : n;
    /* G's rows ride after X's (w apart), so one pass rotates both */
    int w = withg ? q + p : q;
    double *X = st->X;
    st->m = m; st->n = n; st->p = p; st->q = q; st->w = w; st->scale = scale;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < n; j++) {
            double v = A[i * n + j] * scale;
            if (tall) X[j * w + i] = v; else X[i * w + j] = v;
        }
    if (withg)
        for (int i = 0; i < p; i++)
            for (int j = 0; j < p; j++) X[i * w + q + j] = i == j;
    if (amax > 0) {
        if (p == 6 && q == 6) w == 6 ? jacobi(6, 6, 6, X) : jacobi(6, 6, 12, X);
        else if (p == 6 && q == 7) w == 7 ? jacobi(6, 7, 7, X) : jacobi(6, 7, 13, X);
        else jacobi(p, q, w, X);
    }
    for (int i = 0; i < p; i++) {
        st->s[i] = sqrt(dot(X + i * w, X + i * w, q));
        int k = i;
        while (k > 0 && st->s[st->perm[k - 1]] < st->s[i]) { st->perm[k] = st->perm[k - 1]; k--; }
        st->perm[k] = i;
    }
    for (int j = 0; j < p; j++) sigma[j] = st->s[st->perm[j]] / scale;
    return 0;
}

/* the side the rows of X give (q x q): V for a wide A, U for a tall one */
static void xside(const dhu_svd_state *st, double *out)
{
    int p = st->p, q = st->q, have[DHU_SVD_MAXN] = { 0 };
    for (int j = 0; j < p; j++) {
        const double *x = st->X + st->perm[j] * st->w;
        double sj = st->s[st->perm[j]];
        if (!(sj > ZERO_ROW)) continue;
        for (int r = 0; r < q; r++) out[r * q + j] = x[r] / sj;
        have[j] = 1;
    }
    complete(q, out, have);
}

int dhu_svd(int m, int n, const double *A, double *sigma, double *U, double *V)
{
    dhu_svd_state st;
    int tall = m > n;
    /* G is U^T for a wide A and V^T for a tall one */
    double *gout = tall ? V : U, *xout = tall ? U : V;
    if (run(m, n, A, gout != NULL, &st, sigma)) return 1;
    int p = st.p, q = st.q, w = st.w;
    if (gout)
        for (int j = 0; j < p; j++)
            for (int r = 0; r < p; r++) gout[r * p + j] = st.X[st.perm[j] * w + q + r];
    if (xout) xside(&st, xout);
    return 0;
}

int dhu_svd_values(int m, int n, const double *A, double *sigma, dhu_svd_state *st)
{
    return run(m, n, A, 0, st, sigma);
}

void dhu_svd_vectors(const dhu_svd_state *st, const double *A, int rank, double *U, double *V)
{
    int m = st->m, n = st->n, p = st->p, q = st->q, tall = m > n;
    double *gout = tall ? V : U, *xout = tall ? U : V, xbuf[DHU_SVD_MAXN * DHU_SVD_MAXN];
    if (!xout && !gout) return;
    if (!xout) xout = xbuf;
    xside(st, xout);
    if (!gout) return;
    /* the other side's first rank columns: (scaled A) times the x side's over sigma,
     * orthogonalised against those before (once: they are orthogonal to eps sigma_max /
     * sigma already, so one pass leaves rounding); the rest complete the basis */
    int have[DHU_SVD_MAXN] = { 0 };
    for (int j = 0; j < rank && j < p; j++) {
        double sj = st->s[st->perm[j]];
        if (!(sj > ZERO_ROW)) break;
        double g[DHU_SVD_MAXN];
        for (int r = 0; r < p; r++) {
            double sum = 0;
            for (int c = 0; c < q; c++) sum += (tall ? A[c * n + r] : A[r * n + c]) * xout[c * q + j];
            g[r] = sum * st->scale / sj;
        }
        put_orth(p, gout, have, g, j, 1);
    }
    complete(p, gout, have);
}
