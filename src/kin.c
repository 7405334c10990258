/* kin.c - DH link transforms, frames of every chain, geometric Jacobians. */
#include "kin.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void dhu_frame_identity(dh_frame *f)
{
    memset(f, 0, sizeof *f);
    f->R[0] = f->R[4] = f->R[8] = 1;
}

void dhu_frame_mul(const dh_frame *a, const dh_frame *b, dh_frame *out)
{
    dh_frame t;
    for (int i = 0; i < 3; i++) {
        const double *r = a->R + 3 * i;
        for (int j = 0; j < 3; j++)
            t.R[3 * i + j] = r[0] * b->R[j] + r[1] * b->R[3 + j] + r[2] * b->R[6 + j];
        t.p[i] = r[0] * b->p[0] + r[1] * b->p[1] + r[2] * b->p[2] + a->p[i];
    }
    *out = t;
}

void dhu_frame_to44(const dh_frame *f, double T[16])
{
    for (int i = 0; i < 3; i++) {
        T[4 * i + 0] = f->R[3 * i + 0];
        T[4 * i + 1] = f->R[3 * i + 1];
        T[4 * i + 2] = f->R[3 * i + 2];
        T[4 * i + 3] = f->p[i];
    }
    T[12] = T[13] = T[14] = 0;
    T[15] = 1;
}

void dhu_dh(int convention, double a, double alpha, double d, double theta, dh_frame *f)
{
    double ct = cos(theta), st = sin(theta), ca = cos(alpha), sa = sin(alpha);
    if (convention == DH_STANDARD) {
        /* Rz(theta) Tz(d) Tx(a) Rx(alpha) */
        double R[9] = { ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0, sa, ca };
        memcpy(f->R, R, sizeof R);
        f->p[0] = a * ct; f->p[1] = a * st; f->p[2] = d;
    } else {
        /* Rx(alpha) Tx(a) Rz(theta) Tz(d) */
        double R[9] = { ct, -st, 0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca };
        memcpy(f->R, R, sizeof R);
        f->p[0] = a; f->p[1] = -sa * d; f->p[2] = ca * d;
    }
}

dh_kin *dh_kin_alloc(const dh_model *m)
{
    dh_kin *k = calloc(1, sizeof *k);
    if (!k) return NULL;
    k->nlink = m->nlink;
    k->v = calloc((size_t)m->nlink, sizeof *k->v);
    k->frame = calloc((size_t)m->nlink, sizeof *k->frame);
    k->jl = calloc((size_t)6 * m->nlink, sizeof *k->jl);
    if (!k->v || !k->frame || !k->jl) { dh_kin_free(k); return NULL; }
    return k;
}

void dh_kin_free(dh_kin *k)
{
    if (!k) return;
    free(k->v); free(k->frame); free(k->jl); free(k);
}

void dh_link_vars(const dh_model *m, const double *q, double *v)
{
    for (int i = 0; i < m->nlink; i++) {
        double s = 0;
        for (int t = m->term_first[i]; t < m->term_first[i + 1]; t++)
            s += m->term_coef[t] * q[m->term_q[t]];
        v[i] = s;
    }
}

int dh_tool_link(const dh_model *m)
{
    return m->chain_first[m->tool_chain + 1] - 1;
}

void dh_fk(const dh_model *m, const double *q, dh_kin *k)
{
    dh_link_vars(m, q, k->v);
    for (int c = 0; c < m->nchain; c++) {
        const dh_frame *prev = &m->base;
        for (int i = m->chain_first[c]; i < m->chain_first[c + 1]; i++) {
            double th = m->link_theta0[i], d = m->link_d0[i];
            if (m->link_type[i] == DH_REVOLUTE) th += k->v[i];
            else if (m->link_type[i] == DH_PRISMATIC) d += k->v[i];
            dh_frame a;
            dhu_dh(m->convention, m->link_a[i], m->link_alpha[i], d, th, &a);
            dhu_frame_mul(prev, &a, &k->frame[i]);
            prev = &k->frame[i];
        }
    }
    dhu_frame_mul(&k->frame[dh_tool_link(m)], &m->tool, &k->tool);
}

void dh_jac_point(const dh_model *m, dh_kin *k, int link, const double p[3], double *J)
{
    int nq = m->nq;
    memset(J, 0, sizeof(double) * 6 * (size_t)nq);
    int c = m->link_chain[link];
    for (int j = m->chain_first[c]; j <= link; j++) {
        if (m->link_type[j] == DH_FIXED) continue;
        /* the joint axis is z of the frame before the link (standard) or of the link (modified) */
        const dh_frame *f = m->convention == DH_MODIFIED ? &k->frame[j]
                          : j == m->chain_first[c] ? &m->base : &k->frame[j - 1];
        double z[3] = { f->R[2], f->R[5], f->R[8] };
        double col[6];
        if (m->link_type[j] == DH_REVOLUTE) {
            double r[3] = { p[0] - f->p[0], p[1] - f->p[1], p[2] - f->p[2] };
            col[0] = z[1] * r[2] - z[2] * r[1];
            col[1] = z[2] * r[0] - z[0] * r[2];
            col[2] = z[0] * r[1] - z[1] * r[0];
            col[3] = z[0]; col[4] = z[1]; col[5] = z[2];
        } else {
            col[0] = z[0]; col[1] = z[1]; col[2] = z[2];
            col[3] = col[4] = col[5] = 0;
        }
        /* chain rule: the link variable is sum coef * q */
        for (int t = m->term_first[j]; t < m->term_first[j + 1]; t++) {
            int qi = m->term_q[t];
            double w = m->term_coef[t];
            for (int r = 0; r < 6; r++)
                J[r * nq + qi] += w * col[r];
        }
    }
}

void dh_jac_tool(const dh_model *m, dh_kin *k, int tool_axes, double *J)
{
    dh_jac_point(m, k, dh_tool_link(m), k->tool.p, J);
    if (!tool_axes) return;
    int nq = m->nq;
    const double *R = k->tool.R;
    for (int col = 0; col < nq; col++)
        for (int half = 0; half < 6; half += 3) {
            double x = J[(half + 0) * nq + col], y = J[(half + 1) * nq + col], z = J[(half + 2) * nq + col];
            for (int r = 0; r < 3; r++)   /* R^T v */
                J[(half + r) * nq + col] = R[r] * x + R[3 + r] * y + R[6 + r] * z;
        }
}
