/* dyn.c - Lagrangian dynamics by numeric differentiation of D(q) and V(q).
 *
 * error of the derivatives (the man page repeats this)
 *   stencil  S(h) = [8 (f(x+h) - f(x-h)) - (f(x+2h) - f(x-2h))] / (12 h)
 *   truncation  S(h) - f'(x) = -h^4 f^(5)(xi) / 30 for some xi in [x-2h, x+2h]
 *   rounding    each sample carries an absolute error <= delta, so <= 18 delta / (12 h)
 *               = 1.5 delta / h; the perturbed argument x + jh is itself rounded, which
 *               adds <= 1.5 (ulp(x)/2) |f'| / h
 *   revolute: D is a trigonometric polynomial of degree <= 2 p_k in q_k (each link transform
 *   is linear in cos/sin of its angle, D is quadratic in the transforms; p_k = sum of
 *   |coefficient| of q_k over the links of one chain, max over chains), V of degree <= p_k.
 *   with c_k = the power of two >= p_k and h = 2^-10 / c_k, |f^(5)| <= (2 c_k)^5 A
 *   (A = sum of the absolute trigonometric coefficients of the entry), so
 *     truncation <= 32 c_k 2^-40 / 30 A ~ 9.7e-13 c_k A,
 *     rounding   <= 1536 c_k delta ~ 3.4e-12 c_k max|D| for delta = 10 eps max|D|.
 *   h = 2^-10 is near the minimiser of the sum (h^5 = 45 delta / (4 max|f^(5)|)).
 *   prismatic: D is quadratic and V linear in q_k (d enters only translations), so the
 *   3-point central difference is exact up to rounding, delta / h with h = 2^-3 max(1,|q_k|).
 *
 * cost: perturbing q_k changes only the links from the first link that uses q_k to the end
 * of each chain; the contributions of the other links cancel in f(x+h) - f(x-h), so they are
 * not evaluated. the perturbed frames need no forward kinematics: a change delta of the
 * variable of link l turns (slides) every later frame of its chain about (along) joint l's
 * axis, so T_i(q + delta e_k) = M_l1 M_l2 ... T_i(q) with the rigid motions M of the links
 * l1 < l2 < ... <= i that use q_k, all built from the frames at q.  when q_k enters a chain
 * only at its first moving link the whole chain moves rigidly and D (inner products of
 * Jacobian columns, rotated together) does not change: dD/dq_k = 0 exactly, no sample.
 * likewise the entries d_ab whose columns a, b both turn with the last link that uses q_k
 * keep their value; they are not evaluated and their derivative is exactly 0.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn.h"
#include "kin.h"
#include "la.h"

struct dh_dyn {
    int n, nlink, nchain;
    dh_kin *kin;        /* frames at q */
    dh_kin *kp;         /* frames at q + delta e_k (the unaffected ones copied from kin) */
    double *J;          /* (6 x n) point Jacobian */
    double *s1, *s2;    /* (n x n) stencil samples */
    double *dD;         /* (n x n x n) derivative of D */
    double *D, *C;      /* (n x n) for inverse/forward/energy */
    double *g, *b, *f;  /* (n) gravity, right-hand side, friction */
    double *qs, *vs, *a, *accq, *accv;  /* (n) runge-kutta stages */
    int *aff;           /* (n x nchain) first link of chain c that moves with q_k, else chain end */
    int *dzero;         /* (n) D does not depend on q_k */
    unsigned char *rot; /* (n x nchain x n) coordinate a turns rigidly with the last link of
                         * chain c that uses q_k: entries (a, b) both marked do not change */
    double *hrev;       /* (n) revolute step 2^-10 / c_k */
    int *col_first;     /* (nlink + 1) coordinates that move link i: col[col_first[i] ..) */
    int *col;           /* ascending within a link */
    unsigned char *mark;    /* (n) scratch for alloc */
};

const char *dh_dyn_strerror(int err)
{
    switch (err) {
    case DH_DYN_OK: return "ok";
    case DH_DYN_SINGULAR: return "mass matrix is not positive definite";
    case DH_DYN_NONFINITE: return "result is not finite";
    case DH_DYN_NODATA: return "no inertial data";
    }
    return "unknown error";
}

/* does link l's joint variable contain q_k */
static int link_uses(const dh_model *m, int l, int k)
{
    for (int t = m->term_first[l]; t < m->term_first[l + 1]; t++)
        if (m->term_q[t] == k && m->term_coef[t] != 0) return 1;
    return 0;
}

/* first link of chain c that moves with q_k, or the chain end */
static int first_use(const dh_model *m, int c, int k)
{
    int end = m->chain_first[c + 1];
    for (int l = m->chain_first[c]; l < end; l++)
        if (link_uses(m, l, k)) return l;
    return end;
}

static int link_has_inertia(const dh_model *m, int l)
{
    if (m->mass[l] > 0) return 1;
    for (int r = 0; r < 9; r++)
        if (m->inertia[9 * l + r] != 0) return 1;
    return 0;
}

static double drive_gear(const dh_model *m, int k)
{
    double G = m->drive_g ? m->drive_g[k] : 0;
    return G != 0 ? G : 1;
}

/* reflected motor inertia of q_k */
static double motor_inertia(const dh_model *m, int k)
{
    if (!m->has_drive_data || !m->has_drive || !m->has_drive[k]) return 0;
    double G = drive_gear(m, k);
    return G * G * m->drive_jm[k];
}

static size_t put(char *msg, size_t len, size_t at, const char *s)
{
    if (!msg || len == 0) return at;
    size_t l = strlen(s);
    if (at + 1 >= len) return at;
    if (at + l >= len) l = len - 1 - at;
    memcpy(msg + at, s, l);
    msg[at + l] = 0;
    return at + l;
}

int dh_dyn_check(const dh_model *m, char *msg, size_t len)
{
    char buf[DH_NAME_MAX + 64];
    size_t at = 0;
    if (msg && len) msg[0] = 0;
    if (!m->has_dynamics) {
        snprintf(buf, sizeof buf, "robot %s has no inertial data (no body lines)", m->name);
        put(msg, len, 0, buf);
        return DH_DYN_NODATA;
    }
    /* a coordinate that moves nothing with mass, inertia or motor inertia makes D singular
     * at every q */
    int bad = 0;
    for (int k = 0; k < m->nq; k++) {
        int moves = motor_inertia(m, k) > 0;
        for (int c = 0; c < m->nchain && !moves; c++)
            for (int l = first_use(m, c, k); l < m->chain_first[c + 1] && !moves; l++)
                moves = link_has_inertia(m, l);
        if (moves) continue;
        snprintf(buf, sizeof buf, "%sq%d", bad ? ", " : "no mass, inertia or motor inertia moves with ",
                 k + 1);
        at = put(msg, len, at, buf);
        bad++;
    }
    if (!bad) return DH_DYN_OK;
    put(msg, len, at, bad > 1 ? " (their links need body lines)" : " (its links need body lines)");
    return DH_DYN_NODATA;
}

void dh_dyn_free(dh_dyn *w)
{
    if (!w) return;
    dh_kin_free(w->kin);
    dh_kin_free(w->kp);
    free(w->J);
    free(w->aff);
    free(w->col_first);
    free(w->col);
    free(w->rot);
    free(w);
}

dh_dyn *dh_dyn_alloc(const dh_model *m)
{
    int n = m->nq, L = m->nlink, nc = m->nchain;
    size_t nn = (size_t)n * n;
    dh_dyn *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    w->n = n;
    w->nlink = L;
    w->nchain = nc;
    w->kin = dh_kin_alloc(m);
    w->kp = dh_kin_alloc(m);
    /* one block for the doubles */
    size_t nd = 6 * (size_t)n + 4 * nn + nn * n + 10 * (size_t)n;
    w->J = calloc(nd ? nd : 1, sizeof(double));
    w->aff = calloc((size_t)n * nc + n + n + 1, sizeof(int));
    w->col_first = calloc((size_t)L + 1, sizeof(int));
    w->col = calloc((size_t)L * n + 1, sizeof(int));
    w->rot = calloc((size_t)n * nc * n + 1, 1);
    if (!w->kin || !w->kp || !w->J || !w->aff || !w->col_first || !w->col || !w->rot) {
        dh_dyn_free(w);
        return NULL;
    }
    double *p = w->J + 6 * (size_t)n;
    w->s1 = p; p += nn;
    w->s2 = p; p += nn;
    w->D = p; p += nn;
    w->C = p; p += nn;
    w->dD = p; p += nn * n;
    w->g = p; p += n;
    w->b = p; p += n;
    w->f = p; p += n;
    w->qs = p; p += n;
    w->vs = p; p += n;
    w->a = p; p += n;
    w->accq = p; p += n;
    w->accv = p; p += n;
    w->hrev = p; p += n;
    w->mark = (unsigned char *)p;   /* n bytes fit in the last n doubles */

    w->dzero = w->aff + (size_t)n * nc;
    for (int k = 0; k < n; k++) {
        int zero = 1;
        double pk = 1;
        for (int c = 0; c < nc; c++) {
            int f = first_use(m, c, k), uses = 0;
            double sum = 0;
            w->aff[k * nc + c] = f;
            for (int l = m->chain_first[c]; l < m->chain_first[c + 1]; l++) {
                for (int t = m->term_first[l]; t < m->term_first[l + 1]; t++)
                    if (m->term_q[t] == k) sum += fabs(m->term_coef[t]);
                if (link_uses(m, l, k)) uses++;
                else if (l < f && m->term_first[l + 1] > m->term_first[l]) zero = 0;
            }
            /* rigid motion of the whole chain only when q_k moves just its first moving link */
            if (uses > 1) zero = 0;
            if (sum > pk) pk = sum;
        }
        w->dzero[k] = zero;
        /* columns of coordinates used only from the last link l that uses q_k on turn with
         * everything after l (joint l's own axis is fixed by its motion): their inner
         * products, and so those entries of D, stay as they are */
        for (int c = 0; c < nc; c++) {
            int last = -1;
            for (int l = m->chain_first[c]; l < m->chain_first[c + 1]; l++)
                if (link_uses(m, l, k)) last = l;
            if (last < 0) continue;
            for (int a = 0; a < n; a++) {
                int f = first_use(m, c, a);
                w->rot[((size_t)k * nc + c) * n + a] = f < m->chain_first[c + 1] && f >= last;
            }
        }
        double c = 1;
        while (c < pk) c *= 2;
        w->hrev[k] = ldexp(1.0, -10) / c;
    }

    /* coordinates that move each link: those used by the links up to it in its chain */
    int at = 0;
    for (int c = 0; c < nc; c++) {
        memset(w->mark, 0, (size_t)n);
        for (int l = m->chain_first[c]; l < m->chain_first[c + 1]; l++) {
            for (int t = m->term_first[l]; t < m->term_first[l + 1]; t++)
                if (m->term_coef[t] != 0) w->mark[m->term_q[t]] = 1;
            w->col_first[l] = at;
            for (int k = 0; k < n; k++)
                if (w->mark[k]) w->col[at++] = k;
        }
    }
    w->col_first[L] = at;
    return w;
}

/* add the (upper triangle) mass-matrix contribution of link l; needs dh_fk */
static void mass_link(const dh_model *m, dh_dyn *w, dh_kin *kin, int l, const unsigned char *rot,
                      double *D)
{
    if (!link_has_inertia(m, l)) return;
    int n = w->n;
    const dh_frame *fr = &kin->frame[l];
    const double *R = fr->R, *c = m->com + 3 * l, *I = m->inertia + 9 * l;
    double p[3], RI[9], Ib[9];
    for (int r = 0; r < 3; r++)
        p[r] = R[3 * r] * c[0] + R[3 * r + 1] * c[1] + R[3 * r + 2] * c[2] + fr->p[r];
    /* inertia about the com in base axes: R I R^T */
    for (int r = 0; r < 3; r++)
        for (int s = 0; s < 3; s++)
            RI[3 * r + s] = R[3 * r] * I[s] + R[3 * r + 1] * I[3 + s] + R[3 * r + 2] * I[6 + s];
    for (int r = 0; r < 3; r++)
        for (int s = 0; s < 3; s++)
            Ib[3 * r + s] = RI[3 * r] * R[3 * s] + RI[3 * r + 1] * R[3 * s + 1] + RI[3 * r + 2] * R[3 * s + 2];
    double *J = w->J;
    dh_jac_point(m, kin, l, p, J);
    double ml = m->mass[l];
    const int *col = w->col + w->col_first[l];
    int ncol = w->col_first[l + 1] - w->col_first[l];
    for (int x = 0; x < ncol; x++) {
        int a = col[x];
        double va0 = J[a], va1 = J[n + a], va2 = J[2 * n + a];
        double wa0 = J[3 * n + a], wa1 = J[4 * n + a], wa2 = J[5 * n + a];
        double u0 = Ib[0] * wa0 + Ib[1] * wa1 + Ib[2] * wa2;
        double u1 = Ib[3] * wa0 + Ib[4] * wa1 + Ib[5] * wa2;
        double u2 = Ib[6] * wa0 + Ib[7] * wa1 + Ib[8] * wa2;
        int ra = rot && rot[a];
        for (int y = x; y < ncol; y++) {
            int b = col[y];
            if (ra && rot[b]) continue;
            D[a * n + b] += ml * (va0 * J[b] + va1 * J[n + b] + va2 * J[2 * n + b])
                          + u0 * J[3 * n + b] + u1 * J[4 * n + b] + u2 * J[5 * n + b];
        }
    }
}

/* upper triangle of the links start[c] .. end of chain c (NULL: all), frames from kin;
 * rot (NULL: none) leaves out the entries that a perturbation cannot change */
static void mass_links(const dh_model *m, dh_kin *kin, const int *start, const unsigned char *rot,
                       dh_dyn *w, double *D)
{
    int n = w->n;
    memset(D, 0, sizeof(double) * (size_t)n * n);
    for (int c = 0; c < w->nchain; c++)
        for (int l = start ? start[c] : m->chain_first[c]; l < m->chain_first[c + 1]; l++)
            mass_link(m, w, kin, l, rot ? rot + (size_t)c * n : NULL, D);
}

static void mirror(int n, double *D)
{
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) D[j * n + i] = D[i * n + j];
}

static int all_finite(int len, const double *x)
{
    for (int i = 0; i < len; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

int dh_mass(const dh_model *m, const double *q, int rigid, dh_dyn *w, double *D)
{
    int n = w->n;
    dh_fk(m, q, w->kin);
    mass_links(m, w->kin, NULL, NULL, w, D);
    mirror(n, D);
    if (!rigid)
        for (int k = 0; k < n; k++) D[k * n + k] += motor_inertia(m, k);
    return all_finite(n, q) && all_finite(n * n, D) ? DH_DYN_OK : DH_DYN_NONFINITE;
}

/* potential of the links start[c] .. end of chain c (NULL: all), frames from kin */
static double pot_links(const dh_model *m, const dh_kin *kin, const int *start, dh_dyn *w)
{
    double V = 0;
    const double *g = m->gravity;
    for (int c = 0; c < w->nchain; c++)
        for (int l = start ? start[c] : m->chain_first[c]; l < m->chain_first[c + 1]; l++) {
            if (m->mass[l] == 0) continue;
            const dh_frame *fr = &kin->frame[l];
            const double *R = fr->R, *cm = m->com + 3 * l;
            double gp = 0;
            for (int r = 0; r < 3; r++)
                gp += g[r] * (R[3 * r] * cm[0] + R[3 * r + 1] * cm[1] + R[3 * r + 2] * cm[2] + fr->p[r]);
            V -= m->mass[l] * gp;
        }
    return V;
}

double dh_potential(const dh_model *m, const double *q, dh_dyn *w)
{
    dh_fk(m, q, w->kin);
    return pot_links(m, w->kin, NULL, w);
}

/* step for q_k: see the error analysis at the top */
static double step_of(const dh_model *m, const dh_dyn *w, const double *q, int k)
{
    if (m->q_revolute[k]) return w->hrev[k];
    double s = fabs(q[k]);
    return 0.125 * (s > 1 ? s : 1);
}

/* coefficient of q_k in the variable of link l */
static double coef_of(const dh_model *m, int l, int k)
{
    double c = 0;
    for (int t = m->term_first[l]; t < m->term_first[l + 1]; t++)
        if (m->term_q[t] == k) c += m->term_coef[t];
    return c;
}

/* the rigid motion (base coordinates) that a change dv of link l's variable applies to
 * every later frame of its chain: a turn by dv about the joint axis (revolute) or a slide
 * by dv along it (prismatic); the axis is the one dh_jac_point uses */
static void joint_motion(const dh_model *m, const dh_kin *kin, int l, double dv, dh_frame *M)
{
    const dh_frame *f = m->convention == DH_MODIFIED ? &kin->frame[l]
                      : l == m->chain_first[m->link_chain[l]] ? &m->base : &kin->frame[l - 1];
    double z[3] = { f->R[2], f->R[5], f->R[8] };
    if (m->link_type[l] == DH_PRISMATIC) {
        dhu_frame_identity(M);
        for (int r = 0; r < 3; r++) M->p[r] = dv * z[r];
        return;
    }
    /* rodrigues, R = c I + s [z]x + (1 - c) z z^T, 1 - c = 2 sin^2(dv/2) keeps small angles exact */
    double s = sin(dv), h = sin(0.5 * dv), v = 2 * h * h, c = 1 - v;
    double *R = M->R;
    R[0] = c + v * z[0] * z[0];        R[1] = v * z[0] * z[1] - s * z[2]; R[2] = v * z[0] * z[2] + s * z[1];
    R[3] = v * z[1] * z[0] + s * z[2]; R[4] = c + v * z[1] * z[1];        R[5] = v * z[1] * z[2] - s * z[0];
    R[6] = v * z[2] * z[0] - s * z[1]; R[7] = v * z[2] * z[1] + s * z[0]; R[8] = c + v * z[2] * z[2];
    for (int r = 0; r < 3; r++)
        M->p[r] = f->p[r] - (R[3 * r] * f->p[0] + R[3 * r + 1] * f->p[1] + R[3 * r + 2] * f->p[2]);
}

/* frames of the links that move with q_k, at q + delta e_k, into w->kp (see the top) */
static void perturb(const dh_model *m, dh_dyn *w, int k, double delta)
{
    const dh_frame *F = w->kin->frame;
    dh_frame *P = w->kp->frame;
    for (int c = 0; c < w->nchain; c++) {
        dh_frame M, Ml;
        dhu_frame_identity(&M);
        for (int l = w->aff[k * w->nchain + c]; l < m->chain_first[c + 1]; l++) {
            double cf = coef_of(m, l, k);
            if (cf != 0) {
                joint_motion(m, w->kin, l, cf * delta, &Ml);
                dhu_frame_mul(&M, &Ml, &M);
            }
            dhu_frame_mul(&M, &F[l], &P[l]);
        }
    }
}

/* back to the frames at q for the links that moved with q_k */
static void unperturb(const dh_model *m, dh_dyn *w, int k)
{
    for (int c = 0; c < w->nchain; c++)
        for (int l = w->aff[k * w->nchain + c]; l < m->chain_first[c + 1]; l++)
            w->kp->frame[l] = w->kin->frame[l];
}

/* frames at q into kin, and a copy into kp for the perturbations */
static void frames_at(const dh_model *m, const double *q, dh_dyn *w)
{
    dh_fk(m, q, w->kin);
    memcpy(w->kp->frame, w->kin->frame, sizeof(dh_frame) * (size_t)w->nlink);
}

/* dF/dq_k of the part of F that moves with q_k: F = D (upper triangle, n*n values) or, when
 * pot, the potential (1 value). needs frames_at(q); writes out, uses s1, s2, kp. */
static void stencil(const dh_model *m, const double *q, int k, int pot, dh_dyn *w, double *out)
{
    int n = w->n, nf = pot ? 1 : n * n;
    const int *start = w->aff + k * w->nchain;
    const unsigned char *rot = w->rot + (size_t)k * w->nchain * n;
    double h = step_of(m, w, q, k), *s1 = w->s1, *s2 = w->s2;
    int npt = m->q_revolute[k] ? 2 : 1;
    for (int j = 1; j <= npt; j++) {
        perturb(m, w, k, j * h);
        if (pot) s1[0] = pot_links(m, w->kp, start, w);
        else mass_links(m, w->kp, start, rot, w, s1);
        perturb(m, w, k, -j * h);
        if (pot) s2[0] = pot_links(m, w->kp, start, w);
        else mass_links(m, w->kp, start, rot, w, s2);
        if (npt == 1) {
            for (int r = 0; r < nf; r++) out[r] = (s1[r] - s2[r]) / (2 * h);
        } else if (j == 1) {
            for (int r = 0; r < nf; r++) out[r] = 8 * (s1[r] - s2[r]);
        } else {
            for (int r = 0; r < nf; r++) out[r] = (out[r] - (s1[r] - s2[r])) / (12 * h);
        }
    }
    unperturb(m, w, k);
}

void dhd_mass(const dh_model *m, const double *q, int rigid, dh_dyn *w, double *dD)
{
    (void)rigid;    /* motor inertia is constant */
    int n = w->n;
    size_t nn = (size_t)n * n;
    frames_at(m, q, w);
    for (int k = 0; k < n; k++) {
        double *sl = dD + k * nn;
        if (w->dzero[k]) {
            memset(sl, 0, sizeof(double) * nn);
            continue;
        }
        stencil(m, q, k, 0, w, sl);
        mirror(n, sl);
    }
}

void dh_gravity(const dh_model *m, const double *q, dh_dyn *w, double *g)
{
    frames_at(m, q, w);
    for (int k = 0; k < w->n; k++) stencil(m, q, k, 1, w, g + k);
}

void dh_gravity_exact(const dh_model *m, const double *q, dh_dyn *w, double *g)
{
    int n = w->n;
    const double *gv = m->gravity;
    double *J = w->J;
    memset(g, 0, sizeof(double) * n);
    dh_fk(m, q, w->kin);
    for (int l = 0; l < m->nlink; l++) {
        if (m->mass[l] == 0) continue;
        const dh_frame *fr = &w->kin->frame[l];
        const double *R = fr->R, *cm = m->com + 3 * l;
        double p[3];
        for (int r = 0; r < 3; r++)
            p[r] = R[3 * r] * cm[0] + R[3 * r + 1] * cm[1] + R[3 * r + 2] * cm[2] + fr->p[r];
        dh_jac_point(m, w->kin, l, p, J);
        for (int k = 0; k < n; k++)
            g[k] -= m->mass[l] * (J[k] * gv[0] + J[n + k] * gv[1] + J[2 * n + k] * gv[2]);
    }
}

void dh_christoffel(const dh_model *m, const double *q, dh_dyn *w, double *c)
{
    int n = w->n;
    size_t nn = (size_t)n * n;
    const double *dD = w->dD;
    dhd_mass(m, q, 1, w, w->dD);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int k = 0; k < n; k++)
                c[((size_t)i * n + j) * n + k] =
                    0.5 * (dD[i * nn + k * n + j] + dD[j * nn + k * n + i] - dD[k * nn + i * n + j]);
}

void dh_coriolis(const dh_model *m, const double *q, const double *qd, dh_dyn *w, double *C)
{
    int n = w->n;
    size_t nn = (size_t)n * n;
    const double *dD = w->dD;
    dhd_mass(m, q, 1, w, w->dD);
    /* C_kj = 1/2 sum_i qd_i (dd_kj/dq_i + dd_ki/dq_j - dd_ij/dq_k) */
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++) {
            double s = 0;
            for (int i = 0; i < n; i++)
                s += qd[i] * (dD[i * nn + k * n + j] + dD[j * nn + k * n + i] - dD[k * nn + i * n + j]);
            C[k * n + j] = 0.5 * s;
        }
}

void dh_friction(const dh_model *m, const double *qd, double *f)
{
    for (int k = 0; k < m->nq; k++) {
        f[k] = 0;
        if (!m->has_drive_data || !m->has_drive || !m->has_drive[k]) continue;
        double G = drive_gear(m, k), aG = fabs(G);
        f[k] = G * G * m->drive_b[k] * qd[k];
        if (qd[k] > 0) f[k] += aG * m->drive_tcp[k];
        else if (qd[k] < 0) f[k] += aG * m->drive_tcn[k];
    }
}

/* b = C qd + phi (+ f unless rigid); D into w->D */
static void bias(const dh_model *m, const double *q, const double *qd, int rigid, dh_dyn *w)
{
    int n = w->n;
    dh_coriolis(m, q, qd, w, w->C);
    dh_gravity(m, q, w, w->g);
    if (rigid) memset(w->f, 0, sizeof(double) * n);
    else dh_friction(m, qd, w->f);
    for (int k = 0; k < n; k++) {
        double s = w->g[k] + w->f[k];
        for (int j = 0; j < n; j++) s += w->C[k * n + j] * qd[j];
        w->b[k] = s;
    }
}

void dh_inverse(const dh_model *m, const double *q, const double *qd, const double *qdd,
                int rigid, dh_dyn *w, double *tau)
{
    int n = w->n;
    bias(m, q, qd, rigid, w);
    dh_mass(m, q, rigid, w, w->D);
    for (int k = 0; k < n; k++) {
        double s = w->b[k];
        for (int j = 0; j < n; j++) s += w->D[k * n + j] * qdd[j];
        tau[k] = s;
    }
}

int dh_forward(const dh_model *m, const double *q, const double *qd, const double *tau,
               int rigid, dh_dyn *w, double *qdd)
{
    int n = w->n;
    bias(m, q, qd, rigid, w);
    int st = dh_mass(m, q, rigid, w, w->D);
    for (int k = 0; k < n; k++) w->b[k] = (tau ? tau[k] : 0) - w->b[k];
    if (st || !all_finite(n, qd) || !all_finite(n, w->b)) return DH_DYN_NONFINITE;
    if (dhe_spd_solve(n, w->D, w->b, qdd)) return DH_DYN_SINGULAR;
    return all_finite(n, qdd) ? DH_DYN_OK : DH_DYN_NONFINITE;
}

double dh_energy(const dh_model *m, const double *q, const double *qd, int rigid, dh_dyn *w,
                 double *kinetic, double *potential)
{
    int n = w->n;
    dh_mass(m, q, rigid, w, w->D);
    double T = 0;
    for (int i = 0; i < n; i++) {
        double s = 0;
        for (int j = 0; j < n; j++) s += w->D[i * n + j] * qd[j];
        T += qd[i] * s;
    }
    T *= 0.5;
    double V = dh_potential(m, q, w);
    if (kinetic) *kinetic = T;
    if (potential) *potential = V;
    return T + V;
}

int dh_sim_step(const dh_model *m, double *q, double *qd, const double *tau, double dt,
                int rigid, dh_dyn *w)
{
    int n = w->n, st;
    double *qs = w->qs, *vs = w->vs, *a = w->a, *accq = w->accq, *accv = w->accv;
    /* stage weights 1 2 2 1, stage offsets 0 1/2 1/2 1 */
    static const double wt[4] = { 1, 2, 2, 1 }, off[4] = { 0, 0.5, 0.5, 1 };
    memcpy(qs, q, sizeof(double) * n);
    memcpy(vs, qd, sizeof(double) * n);
    for (int s = 0; s < 4; s++) {
        if (s > 0)
            for (int k = 0; k < n; k++) {
                double vprev = vs[k];
                vs[k] = qd[k] + off[s] * dt * a[k];
                qs[k] = q[k] + off[s] * dt * vprev;
            }
        if ((st = dh_forward(m, qs, vs, tau, rigid, w, a))) return st;
        for (int k = 0; k < n; k++) {
            accq[k] = (s ? accq[k] : 0) + wt[s] * vs[k];
            accv[k] = (s ? accv[k] : 0) + wt[s] * a[k];
        }
    }
    for (int k = 0; k < n; k++) {
        q[k] += dt / 6 * accq[k];
        qd[k] += dt / 6 * accv[k];
    }
    return DH_DYN_OK;
}
