/* rank.c - SVD of the task rows of J and what it means; the singularity classes of
 * six-joint arms. */
#include "rank.h"
#include "svd.h"
#include "vec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *row_name[6] = { "x", "y", "z", "rx", "ry", "rz" };

dh_rank *dh_rank_alloc(int nq)
{
    dh_rank *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->nq = nq;
    size_t n = (size_t)nq;
    r->Jt = calloc(6 * n, sizeof(double));
    r->sigma = calloc(6, sizeof(double));
    r->U = calloc(36, sizeof(double));
    r->V = calloc(n * n, sizeof(double));
    r->lost = calloc(36, sizeof(double));
    r->null = calloc(n * n, sizeof(double));
    /* Eigen's SVD only beyond the plain C one's columns */
    r->la = nq > DHU_SVD_MAXN ? dhe_ws_alloc(nq, DHE_SVD) : NULL;
    if (!r->Jt || !r->sigma || !r->U || !r->V || !r->lost || !r->null || (nq > DHU_SVD_MAXN && !r->la)) { dh_rank_free(r); return NULL; }
    return r;
}

void dh_rank_free(dh_rank *r)
{
    if (!r) return;
    free(r->Jt); free(r->sigma); free(r->U); free(r->V); free(r->lost); free(r->null);
    dhe_ws_free(r->la);
    free(r);
}

/* a singular vector's sign is arbitrary: make its largest entry positive so output is stable
 * (the first of those within 1e-12 of the largest, so rounding cannot flip it) */
static void fix_sign(double *v, int n)
{
    int big = 0;
    for (int i = 1; i < n; i++) if (fabs(v[i]) > fabs(v[big]) + 1e-12) big = i;
    if (v[big] < 0) for (int i = 0; i < n; i++) v[i] = -v[i];
    for (int i = 0; i < n; i++) if (v[i] == 0) v[i] = 0;   /* no -0 */
}

int dh_rank_eval(const double *J, int task, double tol, dh_rank *r)
{
    int nq = r->nq, m = 0;
    for (int row = 0; row < 6; row++)
        if (task & (1 << row)) {
            r->rows[m] = row;
            memcpy(r->Jt + (size_t)m * nq, J + (size_t)row * nq, sizeof(double) * nq);
            m++;
        }
    r->m = m;
    r->k = m < nq ? m : nq;
    r->full = r->k;
    r->nlost = r->nnull = 0;
    for (int i = 0; i < m * nq; i++)
        if (!isfinite(r->Jt[i])) return 1;
    /* the small SVD: sigma first; the vectors from its rotated rows only when some are
     * printed (null motions of a wide J, anything below full rank) */
    dhu_svd_state st;
    int small = nq <= DHU_SVD_MAXN;
    if (small ? dhu_svd_values(m, nq, r->Jt, r->sigma, &st)
              : dhe_svd(m, nq, r->Jt, r->sigma, r->U, r->V, r->la)) return 1;
    double smax = r->k ? r->sigma[0] : 0;
    int rank = 0;
    r->manipulability = 1;
    for (int i = 0; i < r->k; i++) {
        if (r->sigma[i] > tol * smax && r->sigma[i] > 0) rank++;
        r->manipulability *= r->sigma[i];
    }
    r->rank = rank;
    r->singular = rank < r->full;
    /* below full rank sigma_min is at or under the tolerance, rounding rather than J: so
     * would be the ratio (it printed 5e16 beside a sigma pretty shows as 0) */
    double smin = r->k ? r->sigma[r->k - 1] : 0;
    r->condition = rank < r->full ? INFINITY : smax / smin;
    if (small && (rank < r->full || nq > m))
        dhu_svd_vectors(&st, r->Jt, rank, rank < r->full ? r->U : NULL, r->V);
    for (int i = rank; i < r->full; i++) {
        double *d = r->lost + (size_t)r->nlost++ * m;
        for (int j = 0; j < m; j++) d[j] = r->U[j * m + i];
        fix_sign(d, m);
    }
    for (int i = rank; i < nq; i++) {
        double *d = r->null + (size_t)r->nnull++ * nq;
        for (int j = 0; j < nq; j++) d[j] = r->V[j * nq + i];
        fix_sign(d, nq);
    }
    return 0;
}

void dh_task_name(int task, char *buf)
{
    buf[0] = 0;
    for (int r = 0; r < 6; r++)
        if (task & (1 << r)) {
            if (buf[0]) strcat(buf, " ");
            strcat(buf, row_name[r]);
        }
}

int dh_task_parse(const char *s)
{
    int mask = 0;
    while (*s) {
        while (*s == ' ' || *s == ',') s++;
        if (!*s) break;
        size_t len = strcspn(s, " ,");
        int hit = -1;
        for (int r = 0; r < 6; r++)
            if (strlen(row_name[r]) == len && strncmp(s, row_name[r], len) == 0) hit = r;
        if (hit < 0 || (mask & (1 << hit))) return -1;
        mask |= 1 << hit;
        s += len;
    }
    return mask ? mask : -1;
}

/* ---- singularity classes ---- */

int dh_sing_applies(const dh_model *m)
{
    if (m->nq != 6 || m->nlink != 6 || m->nchain != 1) return 0;
    for (int i = 0; i < 6; i++) {
        if (m->link_type[i] == DH_FIXED) return 0;
        if (m->term_first[i + 1] - m->term_first[i] != 1) return 0;
        if (m->term_q[m->term_first[i]] != i) return 0;
    }
    return 1;
}

/* the point of line (p1, d1) nearest line (p2, d2); p1 itself when they are parallel */
static void nearest(const double p1[3], const double d1[3], const double p2[3], const double d2[3], double out[3])
{
    double r[3] = { p1[0] - p2[0], p1[1] - p2[1], p1[2] - p2[2] };
    double b = dhu_dot3(d1, d2), den = 1 - b * b, s = 0;
    if (den > 1e-12) s = (b * dhu_dot3(d2, r) - dhu_dot3(d1, r)) / den;
    for (int i = 0; i < 3; i++) out[i] = p1[i] + s * d1[i];
}

void dh_sing_measures(const dh_model *m, const dh_kin *k, double L, double meas[3])
{
    const double *p[6], *z[6];
    double zb[6][3], c[3];
    for (int j = 0; j < 6; j++) {
        const dh_frame *f = dh_axis(m, k, j);
        zb[j][0] = f->R[2]; zb[j][1] = f->R[5]; zb[j][2] = f->R[8];
        p[j] = f->p;
        z[j] = zb[j];
    }
    /* a family turns about its joints: none where one of them slides */
    int rev[6];
    for (int j = 0; j < 6; j++) rev[j] = m->link_type[j] == DH_REVOLUTE;
    /* wrist: axes 4 and 6 parallel */
    dhu_cross3(z[3], z[5], c);
    meas[0] = rev[3] && rev[5] ? dhu_norm3(c) : NAN;
    /* elbow: seen along axis 2, axis 2, axis 3 and E in a line */
    dhu_cross3(z[1], z[2], c);
    meas[1] = NAN;
    if (rev[1] && rev[2] && dhu_norm3(c) < 1e-9) {
        double E[3], a[3], b[3];
        nearest(p[3], z[3], p[4], z[4], E);
        for (int i = 0; i < 3; i++) { a[i] = p[2][i] - p[1][i]; b[i] = E[i] - p[2][i]; }
        double da = dhu_dot3(a, z[1]), db = dhu_dot3(b, z[1]);
        for (int i = 0; i < 3; i++) { a[i] -= da * z[1][i]; b[i] -= db * z[1][i]; }
        double na = dhu_norm3(a), nb = dhu_norm3(b);
        if (na > 1e-9 * L && nb > 1e-9 * L) {
            dhu_cross3(a, b, c);
            meas[1] = fabs(dhu_dot3(c, z[1])) / (na * nb);
        }
    }
    /* shoulder: W in the plane through axis 1 parallel to axis 2 */
    dhu_cross3(z[0], z[1], c);
    meas[2] = NAN;
    double nc = dhu_norm3(c);
    if (rev[0] && rev[1] && nc > 1e-9) {
        double W[3], r[3];
        nearest(p[5], z[5], p[4], z[4], W);
        for (int i = 0; i < 3; i++) r[i] = W[i] - p[0][i];
        meas[2] = fabs(dhu_dot3(r, c)) / (nc * L);
    }
}

int dh_sing_class(const double meas[3], int corank)
{
    /* the corank least measures (ascending), and any other that vanishes as well */
    double m[3];
    for (int i = 0; i < 3; i++) m[i] = isnan(meas[i]) ? INFINITY : meas[i];
    double sorted[3] = { m[0], m[1], m[2] };
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++)
            if (sorted[j] < sorted[i]) { double t = sorted[i]; sorted[i] = sorted[j]; sorted[j] = t; }
    if (corank < 1) corank = 1;
    if (corank > 3) corank = 3;
    double t = sorted[corank - 1];
    if (!(t < DH_SING_NEAR)) t = sorted[0];
    if (!(sorted[0] < DH_SING_NEAR)) return DH_SING_OTHER;
    if (t < DH_SING_ZERO) t = DH_SING_ZERO;
    int bits = 0;
    for (int i = 0; i < 3; i++) if (m[i] <= t && m[i] < DH_SING_NEAR) bits |= 1 << i;
    return bits;
}

const char *dh_sing_name(int bits)
{
    static const char *names[16] = {
        "none", "wrist", "elbow", "elbow+wrist", "shoulder", "shoulder+wrist", "shoulder+elbow",
        "shoulder+elbow+wrist", "other", "other", "other", "other", "other", "other", "other", "other"
    };
    return names[bits & 15];
}
