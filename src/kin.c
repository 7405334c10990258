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
    /* everything is read into locals before anything is written (out may alias a or b), and
     * no temporary frame: copying one out of the stack stalled on store forwarding */
    const double b00 = b->R[0], b01 = b->R[1], b02 = b->R[2], b10 = b->R[3], b11 = b->R[4], b12 = b->R[5];
    const double b20 = b->R[6], b21 = b->R[7], b22 = b->R[8], bp0 = b->p[0], bp1 = b->p[1], bp2 = b->p[2];
    const double a00 = a->R[0], a01 = a->R[1], a02 = a->R[2], a10 = a->R[3], a11 = a->R[4], a12 = a->R[5];
    const double a20 = a->R[6], a21 = a->R[7], a22 = a->R[8], ap0 = a->p[0], ap1 = a->p[1], ap2 = a->p[2];
    out->R[0] = a00 * b00 + a01 * b10 + a02 * b20;
    out->R[1] = a00 * b01 + a01 * b11 + a02 * b21;
    out->R[2] = a00 * b02 + a01 * b12 + a02 * b22;
    out->R[3] = a10 * b00 + a11 * b10 + a12 * b20;
    out->R[4] = a10 * b01 + a11 * b11 + a12 * b21;
    out->R[5] = a10 * b02 + a11 * b12 + a12 * b22;
    out->R[6] = a20 * b00 + a21 * b10 + a22 * b20;
    out->R[7] = a20 * b01 + a21 * b11 + a22 * b21;
    out->R[8] = a20 * b02 + a21 * b12 + a22 * b22;
    out->p[0] = a00 * bp0 + a01 * bp1 + a02 * bp2 + ap0;
    out->p[1] = a10 * bp0 + a11 * bp1 + a12 * bp2 + ap1;
    out->p[2] = a20 * bp0 + a21 * bp1 + a22 * bp2 + ap2;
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

void dhu_hayati(int convention, double a, double alpha, double beta, double theta, dh_frame *f)
{
    double ct = cos(theta), st = sin(theta), ca = cos(alpha), sa = sin(alpha), cb = cos(beta), sb = sin(beta);
    if (convention == DH_STANDARD) {
        double R[9] = { ct * cb - st * sa * sb, -st * ca, ct * sb + st * sa * cb,
                        st * cb + ct * sa * sb, ct * ca, st * sb - ct * sa * cb,
                        -ca * sb, sa, ca * cb };
        memcpy(f->R, R, sizeof R);
        f->p[0] = a * ct; f->p[1] = a * st; f->p[2] = 0;
    } else {
        double R[9] = { cb * ct, -cb * st, sb,
                        sa * sb * ct + ca * st, ca * ct - sa * sb * st, -sa * cb,
                        sa * st - ca * sb * ct, ca * sb * st + sa * ct, ca * cb };
        memcpy(f->R, R, sizeof R);
        f->p[0] = a; f->p[1] = 0; f->p[2] = 0;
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
    k->csa = calloc((size_t)2 * m->nlink + 1, sizeof *k->csa);
    k->cst = calloc((size_t)2 * m->nlink + 1, sizeof *k->cst);
    k->csb = calloc((size_t)2 * m->nlink + 1, sizeof *k->csb);
    if (!k->v || !k->frame || !k->jl || !k->csa || !k->cst || !k->csb) { dh_kin_free(k); return NULL; }
    /* alpha is constant: its cosine and sine once, not once per call */
    for (int i = 0; i < m->nlink; i++) {
        k->csa[2 * i] = cos(m->link_alpha[i]);
        k->csa[2 * i + 1] = sin(m->link_alpha[i]);
        k->csb[2 * i] = cos(m->link_beta[i]);
        k->csb[2 * i + 1] = sin(m->link_beta[i]);
    }
    return k;
}

void dh_kin_free(dh_kin *k)
{
    if (!k) return;
    free(k->v); free(k->frame); free(k->jl); free(k->csa); free(k->cst); free(k->csb); free(k);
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

/* the link frames of one chain, T_i = T_(i-1) A_i, from the joint variables v and the
 * cosines and sines of theta in k->cst.  the running frame stays in registers (no call in
 * the loop) and A_i is never stored: its zero and constant entries follow from the
 * convention.  the products and sums are those of dhu_frame_mul(prev, dhu_dh(...)) in the
 * same order (the "* 0" terms included), so the frames are the same bits as that
 * composition gives. */
static void chain_frames(const dh_model *m, const dh_kin *k, int first, int end, dh_frame *out)
{
    const dh_frame *b = &m->base;
    const double *v = k->v, *csa = k->csa, *cst = k->cst;
    double r00 = b->R[0], r01 = b->R[1], r02 = b->R[2], r10 = b->R[3], r11 = b->R[4], r12 = b->R[5];
    double r20 = b->R[6], r21 = b->R[7], r22 = b->R[8], p0 = b->p[0], p1 = b->p[1], p2 = b->p[2];
    const int modified = m->convention == DH_MODIFIED;
    for (int i = first; i < end; i++) {
        double d = m->link_d0[i], a = m->link_a[i];
        if (m->link_type[i] == DH_PRISMATIC) d += v[i];
        double ct = cst[2 * i], st = cst[2 * i + 1], ca = csa[2 * i], sa = csa[2 * i + 1];
        /* A = [A0 A1 A2 | A9; A3 A4 A5 | A10; A6 A7 A8 | A11] */
        double A0, A1, A2, A3, A4, A5, A6, A7, A8, A9, A10, A11;
        if (m->link_hayati[i]) {
            /* as dhu_hayati */
            const double cb = k->csb[2 * i], sb = k->csb[2 * i + 1];
            if (!modified) {    /* Rz(theta) Tx(a) Rx(alpha) Ry(beta) */
                A0 = ct * cb - st * sa * sb; A1 = -st * ca; A2 = ct * sb + st * sa * cb;
                A3 = st * cb + ct * sa * sb; A4 = ct * ca;  A5 = st * sb - ct * sa * cb;
                A6 = -ca * sb;               A7 = sa;       A8 = ca * cb;
                A9 = a * ct; A10 = a * st; A11 = 0;
            } else {            /* Rx(alpha) Tx(a) Ry(beta) Rz(theta) */
                A0 = cb * ct;                A1 = -cb * st;               A2 = sb;
                A3 = sa * sb * ct + ca * st; A4 = ca * ct - sa * sb * st; A5 = -sa * cb;
                A6 = sa * st - ca * sb * ct; A7 = ca * sb * st + sa * ct; A8 = ca * cb;
                A9 = a; A10 = 0; A11 = 0;
            }
        } else if (!modified) {    /* Rz(theta) Tz(d) Tx(a) Rx(alpha) */
            A0 = ct; A1 = -st * ca; A2 = st * sa;
            A3 = st; A4 = ct * ca;  A5 = -ct * sa;
            A6 = 0;  A7 = sa;       A8 = ca;
            A9 = a * ct; A10 = a * st; A11 = d;
        } else {            /* Rx(alpha) Tx(a) Rz(theta) Tz(d) */
            A0 = ct;      A1 = -st;     A2 = 0;
            A3 = st * ca; A4 = ct * ca; A5 = -sa;
            A6 = st * sa; A7 = ct * sa; A8 = ca;
            A9 = a; A10 = -sa * d; A11 = ca * d;
        }
        double t00 = r00 * A0 + r01 * A3 + r02 * A6, t01 = r00 * A1 + r01 * A4 + r02 * A7, t02 = r00 * A2 + r01 * A5 + r02 * A8;
        double q0 = r00 * A9 + r01 * A10 + r02 * A11 + p0;
        double t10 = r10 * A0 + r11 * A3 + r12 * A6, t11 = r10 * A1 + r11 * A4 + r12 * A7, t12 = r10 * A2 + r11 * A5 + r12 * A8;
        double q1 = r10 * A9 + r11 * A10 + r12 * A11 + p1;
        double t20 = r20 * A0 + r21 * A3 + r22 * A6, t21 = r20 * A1 + r21 * A4 + r22 * A7, t22 = r20 * A2 + r21 * A5 + r22 * A8;
        double q2 = r20 * A9 + r21 * A10 + r22 * A11 + p2;
        r00 = t00; r01 = t01; r02 = t02; r10 = t10; r11 = t11; r12 = t12; r20 = t20; r21 = t21; r22 = t22;
        p0 = q0; p1 = q1; p2 = q2;
        dh_frame *f = &out[i];
        f->R[0] = r00; f->R[1] = r01; f->R[2] = r02;
        f->R[3] = r10; f->R[4] = r11; f->R[5] = r12;
        f->R[6] = r20; f->R[7] = r21; f->R[8] = r22;
        f->p[0] = p0; f->p[1] = p1; f->p[2] = p2;
    }
}

void dh_fk(const dh_model *m, const double *q, dh_kin *k)
{
    dh_link_vars(m, q, k->v);
    /* one sincos per link first: a call in the product loop would spill the running frame */
    for (int i = 0; i < m->nlink; i++) {
        double th = m->link_theta0[i];
        if (m->link_type[i] == DH_REVOLUTE) th += k->v[i];
        k->cst[2 * i] = cos(th);
        k->cst[2 * i + 1] = sin(th);
    }
    for (int c = 0; c < m->nchain; c++)
        chain_frames(m, k, m->chain_first[c], m->chain_first[c + 1], k->frame);
    dhu_frame_mul(&k->frame[dh_tool_link(m)], &m->tool, &k->tool);
}

void dh_jac_point(const dh_model *m, dh_kin *k, int link, const double p[3], double *J)
{
    const int nq = m->nq;
    double *restrict J0 = J, *restrict J1 = J + nq, *restrict J2 = J + 2 * nq;
    double *restrict J3 = J + 3 * nq, *restrict J4 = J + 4 * nq, *restrict J5 = J + 5 * nq;
    memset(J, 0, sizeof(double) * 6 * (size_t)nq);
    const int c = m->link_chain[link], first = m->chain_first[c];
    const double px = p[0], py = p[1], pz = p[2];
    for (int j = first; j <= link; j++) {
        if (m->link_type[j] == DH_FIXED) continue;
        const dh_frame *f = dh_axis(m, k, j);
        const double z0 = f->R[2], z1 = f->R[5], z2 = f->R[8];
        double c0, c1, c2, c3, c4, c5;
        if (m->link_type[j] == DH_REVOLUTE) {
            const double r0 = px - f->p[0], r1 = py - f->p[1], r2 = pz - f->p[2];
            c0 = z1 * r2 - z2 * r1;
            c1 = z2 * r0 - z0 * r2;
            c2 = z0 * r1 - z1 * r0;
            c3 = z0; c4 = z1; c5 = z2;
        } else {
            c0 = z0; c1 = z1; c2 = z2;
            c3 = c4 = c5 = 0;
        }
        /* chain rule: the link variable is sum coef * q */
        for (int t = m->term_first[j]; t < m->term_first[j + 1]; t++) {
            const int qi = m->term_q[t];
            const double w = m->term_coef[t];
            J0[qi] += w * c0; J1[qi] += w * c1; J2[qi] += w * c2;
            J3[qi] += w * c3; J4[qi] += w * c4; J5[qi] += w * c5;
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
