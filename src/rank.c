/* rank.c - SVD of the task rows of J and what it means. */
#include "rank.h"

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
    r->la = dhe_ws_alloc(nq, DHE_SVD);
    if (!r->Jt || !r->sigma || !r->U || !r->V || !r->lost || !r->null || !r->la) { dh_rank_free(r); return NULL; }
    return r;
}

void dh_rank_free(dh_rank *r)
{
    if (!r) return;
    free(r->Jt); free(r->sigma); free(r->U); free(r->V); free(r->lost); free(r->null);
    dhe_ws_free(r->la);
    free(r);
}

/* a singular vector's sign is arbitrary: make its largest entry positive so output is stable */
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
    if (dhe_svd(m, nq, r->Jt, r->sigma, r->U, r->V, r->la)) return 1;
    double smax = r->k ? r->sigma[0] : 0;
    int rank = 0;
    r->manipulability = 1;
    for (int i = 0; i < r->k; i++) {
        if (r->sigma[i] > tol * smax && r->sigma[i] > 0) rank++;
        r->manipulability *= r->sigma[i];
    }
    r->rank = rank;
    r->singular = rank < r->full;
    double smin = r->k ? r->sigma[r->k - 1] : 0;
    r->condition = smin > 0 ? smax / smin : INFINITY;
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
