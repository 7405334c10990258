/* regress.c - the regressor by one newton-euler pass that is linear in the parameters
 * (see regress.h for the equations). */
#include "regress.h"
#include "kin.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct dh_reg {
    int n, p, nbody, ndrive;
    dh_kin *kin;
    int *blink;             /* (nbody) link of body group b */
    int *bof;               /* (nlink) body group of link l, -1 when it does not move */
    int *dq;                /* (ndrive) coordinate of drive group d */
    char (*names)[DH_PARAM_NAME];   /* (p) */
    double *om, *al, *ac;   /* (nlink x 3) angular velocity, acceleration, origin's acceleration: link axes */
    double *jz, *jp;        /* (nlink x 3) the axis of link l's joint and its point, base axes */
};

static int is_joint(const dh_model *m, int l)
{
    return m->link_type[l] != DH_FIXED && m->term_first[l + 1] > m->term_first[l];
}

void dh_reg_free(dh_reg *r)
{
    if (!r) return;
    dh_kin_free(r->kin);
    free(r->blink);
    free(r->names);
    free(r->om);
    free(r);
}

dh_reg *dh_reg_alloc(const dh_model *m, int rigid)
{
    int L = m->nlink, n = m->nq;
    dh_reg *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->n = n;
    r->kin = dh_kin_alloc(m);
    r->blink = calloc(2 * (size_t)L + n + 1, sizeof(int));
    r->om = calloc(15 * (size_t)L + 1, sizeof(double));
    if (!r->kin || !r->blink || !r->om) { dh_reg_free(r); return NULL; }
    r->bof = r->blink + L;
    r->dq = r->bof + L;
    r->al = r->om + 3 * (size_t)L;
    r->ac = r->al + 3 * (size_t)L;
    r->jz = r->ac + 3 * (size_t)L;
    r->jp = r->jz + 3 * (size_t)L;
    for (int c = 0; c < m->nchain; c++) {
        int moved = 0;
        for (int l = m->chain_first[c]; l < m->chain_first[c + 1]; l++) {
            moved |= is_joint(m, l);
            r->bof[l] = moved ? r->nbody : -1;
            if (moved) r->blink[r->nbody++] = l;
        }
    }
    for (int k = 0; k < n && !rigid; k++)
        if (m->has_drive_data && m->has_drive && m->has_drive[k]) r->dq[r->ndrive++] = k;
    r->p = 10 * r->nbody + 4 * r->ndrive;
    r->names = calloc((size_t)r->p + 1, sizeof *r->names);
    if (!r->names) { dh_reg_free(r); return NULL; }
    static const char *body[10] = { "m", "mx", "my", "mz", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz" };
    static const char *drive[4] = { "Jm", "fv", "fc", "fo" };
    for (int b = 0; b < r->nbody; b++)
        for (int k = 0; k < 10; k++) snprintf(r->names[10 * b + k], DH_PARAM_NAME, "%s_%d", body[k], r->blink[b] + 1);
    for (int d = 0; d < r->ndrive; d++)
        for (int k = 0; k < 4; k++) snprintf(r->names[10 * r->nbody + 4 * d + k], DH_PARAM_NAME, "%s_%d", drive[k], r->dq[d] + 1);
    return r;
}

int dh_reg_count(const dh_reg *r) { return r->p; }

const char *dh_reg_name(const dh_reg *r, int k) { return r->names[k]; }

int dh_reg_link(const dh_reg *r, int k, int *kind)
{
    if (k < 10 * r->nbody) { if (kind) *kind = k % 10; return r->blink[k / 10]; }
    if (kind) *kind = (k - 10 * r->nbody) % 4;
    return -1;
}

void dh_reg_params(const dh_model *m, const dh_reg *r, double *pi)
{
    for (int b = 0; b < r->nbody; b++) {
        int l = r->blink[b];
        const double M = m->mass[l], *c = m->com + 3 * l, *I = m->inertia + 9 * l;
        double *x = pi + 10 * b, cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        x[0] = M;
        x[1] = M * c[0]; x[2] = M * c[1]; x[3] = M * c[2];
        /* parallel axes: about the frame origin */
        x[4] = I[0] + M * (cc - c[0] * c[0]);
        x[5] = I[4] + M * (cc - c[1] * c[1]);
        x[6] = I[8] + M * (cc - c[2] * c[2]);
        x[7] = I[1] - M * c[0] * c[1];
        x[8] = I[2] - M * c[0] * c[2];
        x[9] = I[5] - M * c[1] * c[2];
    }
    for (int d = 0; d < r->ndrive; d++) {
        int k = r->dq[d];
        double G = m->drive_g[k] != 0 ? m->drive_g[k] : 1, aG = fabs(G);
        double *x = pi + 10 * r->nbody + 4 * d;
        x[0] = G * G * m->drive_jm[k];
        x[1] = G * G * m->drive_b[k];
        x[2] = aG * 0.5 * (m->drive_tcp[k] - m->drive_tcn[k]);
        x[3] = aG * 0.5 * (m->drive_tcp[k] + m->drive_tcn[k]);
    }
}

static inline void cross(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static inline void cross_add(const double *a, const double *b, double *o)
{
    o[0] += a[1] * b[2] - a[2] * b[1];
    o[1] += a[2] * b[0] - a[0] * b[2];
    o[2] += a[0] * b[1] - a[1] * b[0];
}

static inline double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* v in the axes of R (row-major): R^T v */
static inline void to_link(const double *R, const double *v, double *o)
{
    o[0] = R[0] * v[0] + R[3] * v[1] + R[6] * v[2];
    o[1] = R[1] * v[0] + R[4] * v[1] + R[7] * v[2];
    o[2] = R[2] * v[0] + R[5] * v[1] + R[8] * v[2];
}

static inline void to_base(const double *R, const double *v, double *o)
{
    o[0] = R[0] * v[0] + R[1] * v[1] + R[2] * v[2];
    o[1] = R[3] * v[0] + R[4] * v[1] + R[5] * v[2];
    o[2] = R[6] * v[0] + R[7] * v[1] + R[8] * v[2];
}

/* velocities and accelerations of every moving link frame (as dyn.c's newton-euler) */
static void outwards(const dh_model *m, dh_reg *r, const double *q, const double *qd, const double *qdd)
{
    dh_kin *k = r->kin;
    dh_fk(m, q, k);
    const double *gv = m->gravity;
    for (int c = 0; c < m->nchain; c++) {
        double om[3] = { 0, 0, 0 }, al[3] = { 0, 0, 0 }, a[3] = { -gv[0], -gv[1], -gv[2] }, X[3] = { 0, 0, 0 };
        for (int l = m->chain_first[c]; l < m->chain_first[c + 1]; l++) {
            if (is_joint(m, l)) {
                int ax = m->convention == DH_MODIFIED ? l : l == m->chain_first[c] ? -1 : l - 1;
                const dh_frame *f = ax < 0 ? &m->base : &k->frame[ax];
                double *z = r->jz + 3 * l, *P = r->jp + 3 * l;
                z[0] = f->R[2]; z[1] = f->R[5]; z[2] = f->R[8];
                memcpy(P, f->p, 3 * sizeof(double));
                double d[3] = { P[0] - X[0], P[1] - X[1], P[2] - X[2] }, wd[3], wz[3];
                cross_add(al, d, a);
                cross(om, d, wd);
                cross_add(om, wd, a);
                memcpy(X, P, sizeof X);
                double v = 0, acc = 0;
                for (int t = m->term_first[l]; t < m->term_first[l + 1]; t++) {
                    v += m->term_coef[t] * qd[m->term_q[t]];
                    acc += m->term_coef[t] * qdd[m->term_q[t]];
                }
                cross(om, z, wz);
                if (m->link_type[l] == DH_REVOLUTE)
                    for (int e = 0; e < 3; e++) { al[e] += z[e] * acc + wz[e] * v; om[e] += z[e] * v; }
                else
                    for (int e = 0; e < 3; e++) a[e] += z[e] * acc + 2 * v * wz[e];
            }
            if (r->bof[l] < 0) continue;
            const dh_frame *fr = &k->frame[l];
            double d[3] = { fr->p[0] - X[0], fr->p[1] - X[1], fr->p[2] - X[2] }, ao[3], wd[3];
            memcpy(ao, a, sizeof ao);
            cross_add(al, d, ao);
            cross(om, d, wd);
            cross_add(om, wd, ao);
            to_link(fr->R, om, r->om + 3 * l);
            to_link(fr->R, al, r->al + 3 * l);
            to_link(fr->R, ao, r->ac + 3 * l);
        }
    }
}

/* the wrenches (force, moment about the origin; link axes) of the 10 parameters of a body */
static void wrenches(const double *w, const double *al, const double *a, double W[10][6])
{
    memset(W, 0, sizeof(double) * 60);
    memcpy(W[0], a, 3 * sizeof(double));
    for (int e = 0; e < 3; e++) {
        double h[3] = { 0, 0, 0 }, wh[3];
        h[e] = 1;
        cross(al, h, W[1 + e]);
        cross(w, h, wh);
        cross_add(w, wh, W[1 + e]);
        cross(h, a, W[1 + e] + 3);
    }
    /* L(v): the tensor's entries as a linear map of v, entry by entry */
    static const int rc[6][2] = { { 0, 0 }, { 1, 1 }, { 2, 2 }, { 0, 1 }, { 0, 2 }, { 1, 2 } };
    for (int e = 0; e < 6; e++) {
        int i = rc[e][0], j = rc[e][1];
        double La[3] = { 0, 0, 0 }, Lw[3] = { 0, 0, 0 };
        La[i] += al[j]; Lw[i] += w[j];
        if (i != j) { La[j] += al[i]; Lw[j] += w[i]; }
        double *n = W[4 + e] + 3;
        memcpy(n, La, sizeof La);
        cross_add(w, Lw, n);
    }
}

void dh_regressor(const dh_model *m, dh_reg *r, const double *q, const double *qd, const double *qdd, double *Y)
{
    int n = r->n, p = r->p;
    memset(Y, 0, sizeof(double) * (size_t)n * p);
    outwards(m, r, q, qd, qdd);
    for (int b = 0; b < r->nbody; b++) {
        int l = r->blink[b], c = m->link_chain[l];
        const dh_frame *fr = &r->kin->frame[l];
        double W[10][6], F[10][3], N[10][3];
        wrenches(r->om + 3 * l, r->al + 3 * l, r->ac + 3 * l, W);
        for (int k = 0; k < 10; k++) { to_base(fr->R, W[k], F[k]); to_base(fr->R, W[k] + 3, N[k]); }
        for (int lj = m->chain_first[c]; lj <= l; lj++) {
            if (!is_joint(m, lj)) continue;
            const double *z = r->jz + 3 * lj, *P = r->jp + 3 * lj;
            double t[10], u[3] = { 0, 0, 0 };
            int rev = m->link_type[lj] == DH_REVOLUTE;
            if (rev) {
                double d[3] = { fr->p[0] - P[0], fr->p[1] - P[1], fr->p[2] - P[2] };
                cross(z, d, u);
            }
            /* revolute: z . (N + d x F) = z . N + (z x d) . F; a slide: z . F */
            for (int k = 0; k < 10; k++) t[k] = rev ? dot(z, N[k]) + dot(u, F[k]) : dot(z, F[k]);
            for (int tt = m->term_first[lj]; tt < m->term_first[lj + 1]; tt++) {
                double *row = Y + (size_t)m->term_q[tt] * p + 10 * b, cf = m->term_coef[tt];
                for (int k = 0; k < 10; k++) row[k] += cf * t[k];
            }
        }
    }
    for (int d = 0; d < r->ndrive; d++) {
        int k = r->dq[d];
        double *row = Y + (size_t)k * p + 10 * r->nbody + 4 * d;
        row[0] = qdd[k];
        row[1] = qd[k];
        row[2] = qd[k] > 0 ? 1 : qd[k] < 0 ? -1 : 0;
        row[3] = qd[k] != 0;
    }
}
