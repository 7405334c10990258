/* urdf_in.c - URDF chain -> DH table.  every joint axis becomes a line in the world at
 * q = 0; the DH frames are put on the common normals of consecutive lines; the table is
 * read off the frames and checked against them.  free choices (each said in a note):
 *   standard: frame 0 on the first axis at the foot of the world origin, x0 = x1;
 *   modified: frame 0 = frame 1 at q1 = 0;
 *   parallel axes: the normal through the previous frame's origin (d = 0);
 *   intersecting axes: x = +-(z_prev x z_next), the sign nearer the previous x (the
 *   root's x for the first), the origin at the intersection;
 *   coincident axes: x as the previous frame's, made perpendicular (a = 0, d = 0);
 *   the last frame: on the last axis at the foot of the tip's origin, x as the frame before;
 *   a joint's z points along its URDF axis, so each DH coordinate is the URDF joint value.
 * fixed joints fold in: before the first joint into 'base', after the last into 'tool',
 * between joints into the link's constants; inertias of the links a joint moves are
 * summed and re-expressed about their common centre of mass in the DH link frame. */
#include "urdf_in.h"
#include "kin.h"
#include "la.h"
#include "model.h"
#include "numio.h"
#include "urdf_out.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EPS 1e-9

typedef struct { double R[9], p[3]; } fr;

static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross(const double *a, const double *b, double *c)
{
    double t[3] = { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
    memcpy(c, t, sizeof t);
}
static double norm(const double *a) { return sqrt(dot(a, a)); }
static void sub(const double *a, const double *b, double *c) { for (int i = 0; i < 3; i++) c[i] = a[i] - b[i]; }
static void scale(double *a, double s) { for (int i = 0; i < 3; i++) a[i] *= s; }

static void quat_R(const double q[4], double R[9])
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    double r[9] = { 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                    2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                    2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y) };
    memcpy(R, r, sizeof r);
}

static void mul(const dh_frame *a, const dh_frame *b, dh_frame *c) { dhu_frame_mul(a, b, c); }

static void inv(const dh_frame *a, dh_frame *b)
{
    dh_frame t;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) t.R[3 * i + j] = a->R[3 * j + i];
    for (int i = 0; i < 3; i++) t.p[i] = -(t.R[3 * i] * a->p[0] + t.R[3 * i + 1] * a->p[1] + t.R[3 * i + 2] * a->p[2]);
    *b = t;
}

static void pose_frame(const double xyz[3], const double q[4], dh_frame *f)
{
    quat_R(q, f->R);
    memcpy(f->p, xyz, sizeof f->p);
}

/* a unit vector perpendicular to u: the world axis least along u, made perpendicular */
static void perp(const double *u, double *x)
{
    int k = fabs(u[0]) <= fabs(u[1]) && fabs(u[0]) <= fabs(u[2]) ? 0 : fabs(u[1]) <= fabs(u[2]) ? 1 : 2;
    double e[3] = { 0, 0, 0 };
    e[k] = 1;
    double d = dot(e, u);
    for (int i = 0; i < 3; i++) x[i] = e[i] - d * u[i];
    scale(x, 1 / norm(x));
}

/* ref made perpendicular to u and unit; perp(u) when ref is along u */
static void perp_to(const double *u, const double *ref, double *x)
{
    double d = dot(ref, u);
    for (int i = 0; i < 3; i++) x[i] = ref[i] - d * u[i];
    double l = norm(x);
    if (l < 1e-6) perp(u, x);
    else scale(x, 1 / l);
}

/* foot of point p on the line (a, u) */
static void foot(const double *p, const double *a, const double *u, double *f)
{
    double d[3];
    sub(p, a, d);
    double t = dot(d, u);
    for (int i = 0; i < 3; i++) f[i] = a[i] + t * u[i];
}

enum { SKEW, CROSSING, PARALLEL, COINCIDENT };

/* common normal of lines (a1, u1), (a2, u2): feet f1, f2 and x from line 1 to 2.  parallel:
 * through the point h of line 1 */
static int normal(const double *a1, const double *u1, const double *a2, const double *u2, const double *h,
                  double *f1, double *f2, double *x)
{
    double w[3], d[3];
    cross(u1, u2, w);
    double s = norm(w);
    if (s < EPS) {
        memcpy(f1, h, 3 * sizeof *h);
        foot(h, a2, u2, f2);
        sub(f2, f1, d);
        double l = norm(d);
        if (l < EPS) { memcpy(f2, f1, 3 * sizeof *f1); return COINCIDENT; }
        for (int i = 0; i < 3; i++) x[i] = d[i] / l;
        return PARALLEL;
    }
    /* closest points: solve for t1, t2 in a1 + t1 u1 - (a2 + t2 u2) perpendicular to both */
    sub(a2, a1, d);
    double b = dot(u1, u2), e1 = dot(d, u1), e2 = dot(d, u2), den = 1 - b * b;
    double t1 = (e1 - b * e2) / den, t2 = (b * e1 - e2) / den;
    for (int i = 0; i < 3; i++) { f1[i] = a1[i] + t1 * u1[i]; f2[i] = a2[i] + t2 * u2[i]; }
    sub(f2, f1, d);
    double l = norm(d);
    if (l < EPS) {
        for (int i = 0; i < 3; i++) x[i] = w[i] / s;
        memcpy(f2, f1, 3 * sizeof *f1);
        return CROSSING;
    }
    for (int i = 0; i < 3; i++) x[i] = d[i] / l;
    return SKEW;
}

static void set_frame(dh_frame *f, const double *x, const double *z, const double *o)
{
    double y[3];
    cross(z, x, y);
    for (int i = 0; i < 3; i++) { f->R[3 * i] = x[i]; f->R[3 * i + 1] = y[i]; f->R[3 * i + 2] = z[i]; f->p[i] = o[i]; }
}

static const dhu_urdf_joint *joint_to(const dhu_urdf *u, const char *child)
{
    for (int i = 0; i < u->njoint; i++)
        if (!strcmp(u->joint[i].child, child)) return &u->joint[i];
    return NULL;
}

static int is_parent(const dhu_urdf *u, const char *link)
{
    for (int i = 0; i < u->njoint; i++)
        if (!strcmp(u->joint[i].parent, link)) return 1;
    return 0;
}

/* round-off below 1e-15 (m, rad) is written as 0: a table reads as the textbook's */
static int numtext(dh_out *o, const char *pre, double x)
{
    char b[40];
    dhio_format(fabs(x) < 1e-15 ? 0 : x, b);
    return dh_out_printf(o, "%s%s", pre, b);
}

/* "tx X ty Y tz Z rz Y ry P rx R" (ops left to right, as the loader multiplies them) */
static int xform(dh_out *o, const dh_frame *f)
{
    double rpy[3];
    dhu_rpy(f->R, rpy);
    return numtext(o, " tx ", f->p[0]) || numtext(o, " ty ", f->p[1]) || numtext(o, " tz ", f->p[2]) ||
           numtext(o, " rz ", rpy[2]) || numtext(o, " ry ", rpy[1]) || numtext(o, " rx ", rpy[0]);
}

static int isalnum_c(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); }

/* a name the robot file takes (robotfile.c): a letter or _ first, then letters, digits and
 * _, at most 63 bytes; every other byte as _, and not an xform word (tool tz ...) */
static void clean(const char *s, char *d, size_t n)
{
    size_t k = 0;
    if (*s >= '0' && *s <= '9') d[k++] = '_';
    for (; *s && k + 1 < n; s++) d[k++] = (isalnum_c(*s) || *s == '_') ? *s : '_';
    d[k] = 0;
    if (!k) snprintf(d, n, "robot");
    if (k == 2 && strchr("tr", d[0]) && strchr("xyz", d[1])) { d[2] = '_'; d[3] = 0; }
}

/* s as one line of a robot file: ASCII, a control byte or any other as '?' (a name may
 * hold a newline, or bytes that are not UTF-8) */
static const char *shown(const char *s, char *b, size_t n)
{
    size_t k = 0;
    for (; *s && k + 1 < n; s++) b[k++] = (unsigned char)*s < 0x20 || (unsigned char)*s >= 0x7f ? '?' : *s;
    b[k] = 0;
    return b;
}

static int finite_n(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

#define MAXJ DH_MAX_Q

typedef struct {
    const dhu_urdf_joint *j;
    double a[3], u[3];      /* the axis line in the world at q = 0 */
    int type;               /* DH_REVOLUTE, DH_PRISMATIC */
    int q;                  /* 0-based coordinate: its own, or a mimic's source's */
    double mult, offset;    /* the joint value: mult q + offset */
} axis_line;

typedef struct { double m, c[3], I[9]; } body;   /* world: com, tensor about it */

static void body_add(body *b, double m, const double *c, const double *I)
{
    if (m <= 0) return;
    double M = b->m + m, cn[3];
    for (int i = 0; i < 3; i++) cn[i] = (b->m * b->c[i] + m * c[i]) / M;
    double J[9];
    /* both tensors moved to the new com (parallel axes) */
    for (int k = 0; k < 2; k++) {
        double mm = k ? m : b->m, r[3];
        const double *cc = k ? c : b->c, *II = k ? I : b->I;
        sub(cc, cn, r);
        double rr = dot(r, r);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double v = II[3 * i + j] + mm * ((i == j ? rr : 0) - r[i] * r[j]);
                J[3 * i + j] = k ? J[3 * i + j] + v : v;
            }
    }
    b->m = M;
    memcpy(b->c, cn, sizeof cn);
    memcpy(b->I, J, sizeof J);
}

/* " q3 + c", " 2*q3 - c": the link's joint variable and constant */
static int joint_expr(dh_out *o, const axis_line *a, double c)
{
    int r = a->mult == 1 ? dh_out_printf(o, " q%d", a->q + 1)
                         : numtext(o, " ", a->mult) || dh_out_printf(o, "*q%d", a->q + 1);
    return r || (fabs(c) < 1e-15 ? 0 : numtext(o, c < 0 ? " - " : " + ", fabs(c)));
}

int dh_urdf_import(const dhu_urdf *u, const char *file, const char *tip, int conv, dh_out *o, char *err, size_t nerr)
{
    /* the chain: tip up to the root */
    const char *leaf = tip;
    if (!leaf) {
        int nleaf = 0;
        const char *other = "";
        for (int i = 0; i < u->nlink; i++)
            if (!is_parent(u, u->link[i].name)) { if (nleaf++) other = leaf; leaf = u->link[i].name; }
        if (nleaf != 1) {
            snprintf(err, nerr, "%d leaf links ('%.40s', '%.40s'%s): not a serial chain; --tip LINK names its end", nleaf,
                     other, leaf ? leaf : "", nleaf > 2 ? ", ..." : "");
            return -1;
        }
    } else {
        int found = 0;
        for (int i = 0; i < u->nlink; i++) found |= !strcmp(u->link[i].name, tip);
        if (!found) { snprintf(err, nerr, "link '%.100s' (--tip): no such link", tip); return -1; }
    }
    const dhu_urdf_joint *path[4 * MAXJ];
    int np = 0;
    for (const char *l = leaf; strcmp(l, u->root);) {
        const dhu_urdf_joint *j = joint_to(u, l);
        if (!j) { snprintf(err, nerr, "link '%.100s': no joint leads to it", l); return -1; }
        if (np == 4 * MAXJ) { snprintf(err, nerr, "link '%.100s': the chain is too long", leaf); return -1; }
        path[np++] = j;
        l = j->parent;
    }
    /* root to tip: world frames at q = 0, the axis lines, the bodies */
    axis_line ax[MAXJ];
    int n = 0, nfixed = 0;
    body bd[MAXJ + 1];
    memset(bd, 0, sizeof bd);
    dh_frame W, tipW;
    dhu_frame_identity(&W);
    for (int k = np - 1; k >= 0; k--) {
        const dhu_urdf_joint *j = path[k];
        dh_frame X;
        pose_frame(j->xyz, j->quat, &X);
        mul(&W, &X, &W);
        if (!finite_n(W.p, 3)) { snprintf(err, nerr, "joint '%.100s': the numbers overflow a double here", j->name); return -1; }
        if (!finite_n(j->xyz, 3) || !finite_n(j->quat, 4) || !finite_n(j->axis, 3) ||
            (j->has_limit && (!isfinite(j->lo) || !isfinite(j->hi))) || !finite_n(X.R, 9)) {
            snprintf(err, nerr, "joint '%.100s': a number is not finite", j->name);
            return -1;
        }
        if (j->type == DHU_J_OTHER) { snprintf(err, nerr, "joint '%.100s': a floating or planar joint is not a DH joint", j->name); return -1; }
        if (j->type == DHU_J_FIXED) nfixed++;
        else {
            if (n == MAXJ) { snprintf(err, nerr, "joint '%.100s': more than %d joints", j->name, MAXJ); return -1; }
            double l = norm(j->axis);
            if (!(l > 0) || !isfinite(l)) { snprintf(err, nerr, "joint '%.100s': the axis is zero", j->name); return -1; }
            axis_line *a = &ax[n++];
            a->j = j;
            a->type = j->type == DHU_J_PRISMATIC ? DH_PRISMATIC : DH_REVOLUTE;
            for (int i = 0; i < 3; i++) {
                a->a[i] = W.p[i];
                a->u[i] = (W.R[3 * i] * j->axis[0] + W.R[3 * i + 1] * j->axis[1] + W.R[3 * i + 2] * j->axis[2]) / l;
            }
            if (j->has_limit && !(j->lo <= j->hi)) { snprintf(err, nerr, "joint '%.100s': lower limit above upper", j->name); return -1; }
        }
        /* the child's inertial data, in the world, to the link the last joint moves */
        for (int i = 0; i < u->nlink; i++) {
            const dhu_urdf_link *L = &u->link[i];
            if (strcmp(L->name, j->child) || !L->has_inertial) continue;
            double iv[6] = { L->ixx, L->ixy, L->ixz, L->iyy, L->iyz, L->izz };
            if (!(L->mass >= 0) || !isfinite(L->mass) || !finite_n(iv, 6) || !finite_n(L->xyz, 3) || !finite_n(L->quat, 4)) {
                snprintf(err, nerr, "link '%.100s': the mass must be >= 0 and the inertial numbers finite", L->name);
                return -1;
            }
            /* as the loader will check it (model.c): no negative principal moment */
            double It[9] = { L->ixx, L->ixy, L->ixz, L->ixy, L->iyy, L->iyz, L->ixz, L->iyz, L->izz }, w[3], imax = 0;
            for (int k = 0; k < 9; k++) imax = fmax(imax, fabs(It[k]));
            if (dhe_sym_eig(3, It, w) || w[0] < -1e-12 * imax) {
                snprintf(err, nerr, "link '%.100s': the inertia tensor is not positive semi-definite (smallest moment %g)", L->name, w[0]);
                return -1;
            }
            dh_frame C, Wc;
            pose_frame(L->xyz, L->quat, &C);
            mul(&W, &C, &Wc);
            double Il[9] = { L->ixx, L->ixy, L->ixz, L->ixy, L->iyy, L->iyz, L->ixz, L->iyz, L->izz }, Iw[9];
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 3; c++) {
                    double s = 0;
                    for (int p = 0; p < 3; p++)
                        for (int q = 0; q < 3; q++) s += Wc.R[3 * r + p] * Il[3 * p + q] * Wc.R[3 * c + q];
                    Iw[3 * r + c] = s;
                }
            body_add(&bd[n], L->mass, Wc.p, Iw);
            if (!isfinite(bd[n].m) || !finite_n(bd[n].c, 3) || !finite_n(bd[n].I, 9)) {
                snprintf(err, nerr, "link '%.100s': the inertial numbers overflow a double here", L->name);
                return -1;
            }
        }
    }
    tipW = W;
    /* coordinates: one a joint that follows no other, in chain order */
    int nq = 0;
    for (int i = 0; i < n; i++) {
        axis_line *a = &ax[i];
        a->mult = 1;
        a->offset = 0;
        if (!a->j->mimic) { a->q = nq++; continue; }
        a->q = -1;
        for (int k = 0; k < n; k++)
            if (!strcmp(ax[k].j->name, a->j->mimic_of)) {
                if (ax[k].j->mimic) break;
                if (ax[k].type != a->type) {
                    snprintf(err, nerr, "joint '%.100s': follows '%.60s' of the other kind (revolute, prismatic)", a->j->name, a->j->mimic_of);
                    return -1;
                }
                a->q = k;   /* a joint index for now */
            }
        if (a->q < 0 || !isfinite(a->j->mimic_mult) || !isfinite(a->j->mimic_offset)) {
            snprintf(err, nerr, "joint '%.100s': <mimic> of '%.60s', which is not a joint of the chain that follows no other",
                     a->j->name, a->j->mimic_of);
            return -1;
        }
        a->mult = a->j->mimic_mult;
        a->offset = a->j->mimic_offset;
    }
    for (int i = 0; i < n; i++)
        if (ax[i].j->mimic) ax[i].q = ax[ax[i].q].q;
    if (n == 0) { snprintf(err, nerr, "link '%.100s': no moving joint between it and the root", leaf); return -1; }

    /* the DH frames in the world at q = 0 */
    dh_frame F[MAXJ + 1];
    double x[3], h[3], f1[3], f2[3], zero[3] = { 0, 0, 0 }, wx[3] = { 1, 0, 0 };
    int kinds[4] = { 0, 0, 0, 0 };
    if (conv == DH_STANDARD) {
        /* frame i-1 on axis i */
        foot(zero, ax[0].a, ax[0].u, h);
        double xs[MAXJ + 1][3], os[MAXJ + 1][3];
        memcpy(os[0], h, sizeof h);
        for (int i = 1; i < n; i++) {
            int k = normal(ax[i - 1].a, ax[i - 1].u, ax[i].a, ax[i].u, os[i - 1], f1, f2, x);
            kinds[k]++;
            const double *ref = i == 1 ? wx : xs[i - 1];
            if (k == COINCIDENT) perp_to(ax[i - 1].u, ref, x);
            if (k == CROSSING && dot(x, ref) < 0) scale(x, -1);
            memcpy(xs[i], x, sizeof x);
            memcpy(os[i], f2, sizeof f2);
        }
        if (n == 1) perp_to(ax[0].u, wx, xs[1]);
        memcpy(xs[0], xs[1], sizeof xs[0]);
        foot(tipW.p, ax[n - 1].a, ax[n - 1].u, os[n]);
        if (n > 1) memcpy(xs[n], xs[n - 1], sizeof xs[n]);
        for (int i = 0; i <= n; i++) set_frame(&F[i], xs[i], ax[i < n ? i : n - 1].u, os[i]);
        /* frame i's z is axis i+1 (0-based i), the last frame's the last axis */
    } else {
        /* frame i on axis i */
        double xs[MAXJ + 1][3], os[MAXJ + 1][3];
        foot(zero, ax[0].a, ax[0].u, h);
        for (int i = 1; i <= n; i++) {
            if (i == n) {
                memcpy(os[i], h, sizeof h);
                if (n == 1) perp_to(ax[0].u, wx, xs[1]);
                else {
                    double d = dot(xs[i - 1], ax[i - 1].u);
                    for (int c = 0; c < 3; c++) xs[i][c] = xs[i - 1][c] - d * ax[i - 1].u[c];
                    double l = norm(xs[i]);
                    if (l < EPS) perp(ax[i - 1].u, xs[i]); else scale(xs[i], 1 / l);
                }
                break;
            }
            int k = normal(ax[i - 1].a, ax[i - 1].u, ax[i].a, ax[i].u, h, f1, f2, x);
            kinds[k]++;
            const double *ref = i == 1 ? wx : xs[i - 1];
            if (k == COINCIDENT) perp_to(ax[i - 1].u, ref, x);
            if (k == CROSSING && dot(x, ref) < 0) scale(x, -1);
            memcpy(xs[i], x, sizeof x);
            memcpy(os[i], f1, sizeof f1);
            memcpy(h, f2, sizeof f2);
        }
        for (int i = 1; i <= n; i++) set_frame(&F[i], xs[i], ax[i - 1].u, os[i]);
        F[0] = F[1];
    }

    /* the table off the frames, checked against them */
    double dd[MAXJ + 1], aa[MAXJ + 1], al[MAXJ + 1], th[MAXJ + 1];
    for (int i = 1; i <= n; i++) {
        dh_frame Fi, A;
        inv(&F[i - 1], &Fi);
        mul(&Fi, &F[i], &A);
        /* A in frame i-1: x_i = A.R col 0, z_i = col 2, o_i = A.p */
        double xi[3] = { A.R[0], A.R[3], A.R[6] }, zi[3] = { A.R[2], A.R[5], A.R[8] };
        if (conv == DH_STANDARD) {
            dd[i] = A.p[2];
            th[i] = atan2(xi[1], xi[0]);
            aa[i] = dot(A.p, xi);
            double c[3], z0[3] = { 0, 0, 1 };
            cross(z0, zi, c);
            al[i] = atan2(dot(c, xi), zi[2]);
        } else {
            aa[i] = A.p[0];
            al[i] = atan2(-zi[1], zi[2]);
            dd[i] = dot(A.p, zi);
            double c[3], x0[3] = { 1, 0, 0 };
            cross(x0, xi, c);
            th[i] = atan2(dot(c, zi), xi[0]);
        }
        dh_frame B;
        dhu_dh(conv, aa[i], al[i], dd[i], th[i], &B);
        double e = 0;
        for (int k = 0; k < 9; k++) e = fmax(e, fabs(B.R[k] - A.R[k]));
        for (int k = 0; k < 3; k++) e = fmax(e, fabs(B.p[k] - A.p[k]));
        double scale_ = 1 + fabs(A.p[0]) + fabs(A.p[1]) + fabs(A.p[2]);
        if (!isfinite(aa[i] + al[i] + dd[i] + th[i])) {
            snprintf(err, nerr, "joint '%.100s': the numbers overflow a double here", ax[i - 1].j->name);
            return -1;
        }
        if (!(e < 1e-9 * scale_)) {
            snprintf(err, nerr, "joint '%.100s': internal error: the DH frames do not fit (%g)", ax[i - 1].j->name, e);
            return -1;
        }
    }

    /* the robot file */
    char name[DH_NAME_MAX], tool[DH_NAME_MAX];
    clean(u->name, name, sizeof name);
    clean(leaf, tool, sizeof tool);
    int r = dh_out_printf(o, "format 1\nrobot      %s\nconvention %s\nangles     rad\ngravity    0 0 -9.81\n\n", name,
                          conv == DH_STANDARD ? "standard" : "modified");
    char s1[300], s2[130];
    r = r || dh_out_printf(o, "source Imported by dhsolve import from %s (URDF robot '%s').\n", shown(file, s1, sizeof s1), name);
    r = r || dh_out_printf(o, "note   %d joints from '%s' to '%s'; %d fixed joints folded into base, tool and links.\n",
                           n, shown(u->root, s1, sizeof s1), shown(leaf, s2, sizeof s2), nfixed);
    r = r || dh_out_text(o, "note   Each qI is the value of the URDF joint named below; each DH z points along its joint's URDF axis.\n");
    r = r || dh_out_text(o, "note   Gravity is not in URDF: 0 0 -9.81 in the URDF root frame is assumed.\n");
    if (conv == DH_STANDARD) r = r || dh_out_text(o, "note   Frame 0: on axis 1 at the foot of the root origin, x0 = x1.\n");
    else r = r || dh_out_text(o, "note   Frame 0: frame 1 at q1 = 0.\n");
    if (kinds[PARALLEL]) r = r || dh_out_printf(o, "note   %d pair(s) of parallel axes: the common normal through the previous origin (d = 0).\n", kinds[PARALLEL]);
    if (kinds[CROSSING]) r = r || dh_out_printf(o, "note   %d pair(s) of intersecting axes: x = +-(z_prev x z_next) at the intersection, the sign nearer the previous x.\n", kinds[CROSSING]);
    if (kinds[COINCIDENT]) r = r || dh_out_printf(o, "note   %d pair(s) of coincident axes: x as the previous frame's (a = 0, d = 0).\n", kinds[COINCIDENT]);
    r = r || dh_out_text(o, "note   The last frame: on the last axis at the foot of the tip origin, x as the frame before.\n");
    if (u->nlink > np + 1)
        r = r || dh_out_printf(o, "note   %d links off the chain (and their joints) are left out.\n", u->nlink - np - 1);
    double fixed_mass = bd[0].m;
    for (int i = 0; i < u->nlink; i++)
        if (!strcmp(u->link[i].name, u->root) && u->link[i].has_inertial) fixed_mass += u->link[i].mass;
    if (fixed_mass > 0) r = r || numtext(o, "note   Mass fixed to the root (before joint 1) is left out: ", fixed_mass) || dh_out_text(o, " kg.\n");
    for (int i = 0; i < n; i++)
        if (ax[i].j->mimic)
            r = r || dh_out_printf(o, "note   link %d: URDF joint '%s', a <mimic> of '%s'.\n", i + 1,
                                   shown(ax[i].j->name, s1, sizeof s1), shown(ax[i].j->mimic_of, s2, sizeof s2));
        else r = r || dh_out_printf(o, "note   q%d: URDF joint '%s'.\n", ax[i].q + 1, shown(ax[i].j->name, s1, sizeof s1));
    r = r || dh_out_text(o, "\nbase ") || xform(o, &F[0]) || dh_out_text(o, "\n\n#     d  a  alpha  theta\n");
    for (int i = 1; i <= n && !r; i++) {
        int pr = ax[i - 1].type == DH_PRISMATIC;
        r = r || dh_out_text(o, "link ");
        const axis_line *a = &ax[i - 1];
        double d0 = dd[i] + (pr ? a->offset : 0), t0 = th[i] + (pr ? 0 : a->offset);
        if (pr) r = r || joint_expr(o, a, d0);
        else r = r || numtext(o, " ", dd[i]);
        r = r || numtext(o, "  ", aa[i]) || numtext(o, "  ", al[i]);
        if (!pr) r = r || dh_out_text(o, " ") || joint_expr(o, a, t0);
        else r = r || numtext(o, "  ", th[i]);
        r = r || dh_out_text(o, "\n");
    }
    for (int i = 1; i <= n && !r; i++)
        if (ax[i - 1].j->has_limit && !ax[i - 1].j->mimic)
            r = r || dh_out_printf(o, "limit q%d", ax[i - 1].q + 1) || numtext(o, " ", ax[i - 1].j->lo) || numtext(o, " ", ax[i - 1].j->hi) || dh_out_text(o, "\n");
    for (int i = 1; i <= n && !r; i++) {
        if (!(bd[i].m > 0)) continue;
        /* into DH frame i: com and tensor */
        dh_frame Fi;
        inv(&F[i], &Fi);
        double c[3], I[9];
        for (int a = 0; a < 3; a++) c[a] = dot(Fi.R + 3 * a, bd[i].c) + Fi.p[a];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double s = 0;
                for (int p = 0; p < 3; p++)
                    for (int q = 0; q < 3; q++) s += Fi.R[3 * a + p] * bd[i].I[3 * p + q] * Fi.R[3 * b + q];
                I[3 * a + b] = s;
            }
        r = r || dh_out_printf(o, "body  %d", i) || numtext(o, " ", bd[i].m);
        for (int a = 0; a < 3; a++) r = r || numtext(o, " ", c[a]);
        r = r || numtext(o, "  ", I[0]) || numtext(o, " ", I[4]) || numtext(o, " ", I[8]);
        r = r || numtext(o, " ", I[1]) || numtext(o, " ", I[2]) || numtext(o, " ", I[5]) || dh_out_text(o, "\n");
    }
    dh_frame Fn, T;
    inv(&F[n], &Fn);
    mul(&Fn, &tipW, &T);
    r = r || dh_out_printf(o, "tool %s", tool) || xform(o, &T) || dh_out_text(o, "\n");
    if (r) { snprintf(err, nerr, "out of memory"); return -1; }
    return 0;
}
