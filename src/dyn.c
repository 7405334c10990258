/* dyn.c - Lagrangian dynamics by numeric differentiation of D(q) and V(q), and an exact
 * recursive Newton-Euler path for tau.
 *
 * link variables and the coupling
 *   every moving link l (a "joint") has a variable v_l = sum_t coef_t q_(idx_t).  all work is
 *   done per chain in these variables, then carried to q by the chain rule, exactly:
 *     D_q = sum_chains M^T D_v M,   dD_q/dq_k = sum_l M_lk M^T (dD_v/dv_l) M,
 *     phi_q = M^T phi_v,   tau_q = M^T tau_v,   with M_lk = coefficient of q_k in v_l.
 *   in link variables a perturbation of v_l moves the links from l to the end of its chain
 *   rigidly: a turn (slide) about (along) joint l's axis at q.  no forward kinematics per
 *   sample, and nothing before l changes.
 *
 * mass matrix (exact, no differentiation): the sum over links of Jv^T m Jv + Jw^T R I R^T Jw,
 * grouped by the deepest link: d_ij (i <= j) = S_i . F_j, F_j = the momentum of the links that
 * joint j moves at unit rate of joint j (from their composite inertia), S_i joint i's unit
 * twist (its Jacobian column), both about one point O per chain: O(n^2) instead of O(n^3).
 * O is the centre of mass of the chain's moving links, which makes the parallel-axis terms
 * m |c - O|^2 that cancel in the entries smallest: D stays within a few ulp of max |D|.
 *
 * error of the derivatives (the man page repeats this)
 *   stencil  S(h) = [8 (f(x+h) - f(x-h)) - (f(x+2h) - f(x-2h))] / (12 h)
 *   truncation  S(h) - f'(x) = -h^4 f^(5)(xi) / 30 for some xi in [x-2h, x+2h]
 *   rounding    each sample carries an absolute error <= delta, so <= 18 delta / (12 h)
 *               = 1.5 delta / h.  the samples are taken by moving vectors and inertias, never
 *               by rounding x + h to a double, so no error from the argument.
 *   revolute v_l: D is a trigonometric polynomial of degree <= 2 in v_l (each link transform is
 *   linear in cos/sin of its angle, D is quadratic in the transforms), V of degree 1.  with
 *   h = 2^-10, |f^(5)| <= 2^5 A (A = sum of the absolute trigonometric coefficients), so
 *     truncation <= 32 2^-40 / 30 A ~ 9.7e-13 A,
 *     rounding   <= 1536 delta ~ 3.4e-12 max|D| for delta = 10 eps max|D|,
 *   and dD_q/dq_k carries at most sum_l |M_lk| times that.
 *   prismatic v_l: D is quadratic and V linear in it (d enters only translations), so the
 *   3-point central difference is exact up to rounding, delta / h with h = 2^-3 max(1,|v_l|).
 *
 * what a sample is: the parts of D (or V) that move with v_l, at v_l +- h, +- 2h: the
 * composite forces F_j (j >= l) turned about joint l's axis, and the composite inertia of the
 * links that l moves, turned; d_ij for i, j >= l are unchanged (everything there turns
 * together) and are not evaluated.  entries are linear in the moved forces and inertia, so
 * the stencil is taken on those and the (linear) products with the twists come after: the same
 * value as the stencil of the entries, in fewer operations.  C (dh_coriolis) takes no
 * stencil: the same derivatives exactly, as rigid-motion cross products, summed with qd in
 * O(n^2) (coriolis_terms).  forward dynamics from ABA_FROM coordinates: the articulated-body
 * algorithm (aba_of), O(n).
 *
 * tau (dh_inverse_rnea): newton-euler per chain in base axes, exact; dh_inverse_lagrange keeps
 * D qdd + C qd + phi from the derivatives above, and the tests hold the two together.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn.h"
#include "kin.h"
#include "la.h"
#include "vec.h"

/* doubles per joint in dh_coriolis's sums: F, V, T, A, X (6 each), dh (3), dJ (6) */
enum { CW = 39 };
/* doubles per joint in the articulated-body pass: IA 36, U, pA, c, V, A 6 each, u, d, vdd */
enum { AB = 69 };
/* dh_forward takes the articulated-body path from this many coordinates: make bench, quick,
 * LDLT / ABA ns: n = 6 700 / 750, 7 875 / 884, 12 1650 / 1520, 50 14400 / 6400 */
enum { ABA_FROM = 8 };

struct dh_dyn {
    int n, nlink, nchain, nj;
    int simple;             /* one chain whose joints are q_0 .. q_(n-1) in order, coefficient 1 */
    dh_kin *kin;            /* frames at q */
    /* joints (links with a variable), chain by chain in file order */
    int *jlink;             /* (nj) link of joint j */
    int *jfirst;            /* (nchain + 1) joints of chain c: jfirst[c] .. jfirst[c+1]-1 */
    int *jof;               /* (nlink) joint of link l, -1 when it has no variable */
    int *jaxis;             /* (nj) frame that carries joint j's axis, -1 for the base */
    unsigned char *jpri;    /* (nj) prismatic */
    unsigned char *body;    /* (nlink) carries mass or inertia and moves with some joint */
    /* per link at q, base axes */
    double *lc;             /* (nlink x 3) centre of mass */
    double *lI;             /* (nlink x 6) inertia about the com: xx yy zz xy xz yz */
    double *lf, *ln;        /* (nlink x 3) newton-euler: force, moment about the com */
    /* per joint at q */
    double *jz, *jp;        /* (nj x 3) axis, its point (origin of the frame that carries it) */
    double *tw;             /* (nj x 6) unit twist: angular, velocity of the chain's point O */
    double *O;              /* (nchain x 3) the chain's reference point */
    double *cm;             /* (nj) mass the joint moves */
    double *ch;             /* (nj x 3) its first moment about O */
    double *cJ;             /* (nj x 6) its inertia about O */
    double *Fn, *Ff;        /* (nj x 3) its momentum at unit joint rate: moment about O, force */
    double *vd, *vdd, *tv;  /* (nj) link-variable rates; torques / forces per joint */
    double *S;              /* (nj x 6) twists of the earlier joints at the perturbed point */
    double *dF;             /* (nj x 6) stencil of the moved momenta */
    double *Dd, *Pv;        /* (nj x nj) link variables: Ddot, P_ij = sum_l dd_il/dv_j vd_l */
    double *cw;             /* (nj x CW) per-joint sums of dh_coriolis's O(n^2) path */
    double *ab;             /* (nj x AB) articulated-body data of dh_forward_aba */
    int aba;                /* every coordinate drives one joint, alone: qdd by dh_forward_aba */
    double *J;              /* (6 x n) point Jacobian */
    /* generalized coordinates */
    double *dD;             /* (n x n x n) derivative of D */
    double *D, *C;          /* (n x n) for inverse/forward/energy */
    double *g, *b, *f;      /* (n) gravity, right-hand side, friction */
    double *qs, *vs, *a, *accq, *accv;  /* (n) runge-kutta stages */
    double h, sv[4];        /* revolute step 2^-10; sin h, 1 - cos h, sin 2h, 1 - cos 2h */
    dhe_ws *la;             /* the LDLT's storage beyond DHE_SMALL coordinates */
};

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
    dhe_ws_free(w->la);
    free(w->jlink);
    free(w->jpri);
    free(w->lc);
    free(w);
}

/* a link is a joint when it has a variable (a fixed link or a constant angle is not) */
static int is_joint(const dh_model *m, int l)
{
    return m->link_type[l] != DH_FIXED && m->term_first[l + 1] > m->term_first[l];
}

dh_dyn *dh_dyn_alloc(const dh_model *m)
{
    int n = m->nq, L = m->nlink, nc = m->nchain, nj = 0;
    for (int l = 0; l < L; l++) nj += is_joint(m, l);
    size_t nn = (size_t)n * n;
    dh_dyn *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    w->n = n;
    w->nlink = L;
    w->nchain = nc;
    w->nj = nj;
    w->kin = dh_kin_alloc(m);
    w->jlink = calloc(2 * (size_t)nj + nc + 1 + L + 1, sizeof(int));
    w->jpri = calloc((size_t)nj + L + 1, 1);
    /* one block for the doubles */
    size_t nd = 15 * (size_t)L + 3 * (size_t)nc + (43 + CW + AB) * (size_t)nj + 2 * (size_t)nj * nj + nn * n + 2 * nn + 14 * (size_t)n;
    w->lc = calloc(nd ? nd : 1, sizeof(double));
    w->la = dhe_ws_alloc(n, DHE_SPD);
    if (!w->kin || !w->jlink || !w->jpri || !w->lc || !w->la) {
        dh_dyn_free(w);
        return NULL;
    }
    w->jfirst = w->jlink + nj;
    w->jof = w->jfirst + nc + 1;
    w->jaxis = w->jof + L;
    w->body = w->jpri + nj;
    double *p = w->lc + 3 * (size_t)L;
    w->lI = p; p += 6 * (size_t)L;
    w->lf = p; p += 3 * (size_t)L;
    w->ln = p; p += 3 * (size_t)L;
    w->jz = p; p += 3 * (size_t)nj;
    w->jp = p; p += 3 * (size_t)nj;
    w->tw = p; p += 6 * (size_t)nj;
    w->O = p; p += 3 * (size_t)nc;
    w->cm = p; p += nj;
    w->ch = p; p += 3 * (size_t)nj;
    w->cJ = p; p += 6 * (size_t)nj;
    w->Fn = p; p += 3 * (size_t)nj;
    w->Ff = p; p += 3 * (size_t)nj;
    w->vd = p; p += nj;
    w->vdd = p; p += nj;
    w->tv = p; p += nj;
    w->S = p; p += 6 * (size_t)nj;
    w->dF = p; p += 6 * (size_t)nj;
    w->J = p; p += 6 * (size_t)n;
    w->Dd = p; p += (size_t)nj * nj;
    w->Pv = p; p += (size_t)nj * nj;
    w->cw = p; p += CW * (size_t)nj;
    w->ab = p; p += AB * (size_t)nj;
    w->dD = p; p += nn * n;
    w->D = p; p += nn;
    w->C = p; p += nn;
    w->g = p; p += n;
    w->b = p; p += n;
    w->f = p; p += n;
    w->qs = p; p += n;
    w->vs = p; p += n;
    w->a = p; p += n;
    w->accq = p; p += n;
    w->accv = p; p += n;

    int j = 0;
    for (int c = 0; c < nc; c++) {
        w->jfirst[c] = j;
        int moved = 0;
        for (int l = m->chain_first[c]; l < m->chain_first[c + 1]; l++) {
            w->jof[l] = -1;
            if (is_joint(m, l)) {
                w->jof[l] = j;
                w->jlink[j] = l;
                w->jpri[j] = m->link_type[l] == DH_PRISMATIC;
                w->jaxis[j] = dh_axis_frame(m, l);
                j++;
                moved = 1;
            }
            /* links before the first joint of their chain never move: no part in anything */
            w->body[l] = moved && link_has_inertia(m, l);
        }
    }
    w->jfirst[nc] = j;
    w->simple = nc == 1 && nj == n;
    for (int i = 0; i < nj && w->simple; i++) {
        int l = w->jlink[i], t = m->term_first[l];
        w->simple = m->term_first[l + 1] == t + 1 && m->term_q[t] == i && m->term_coef[t] == 1;
    }
    /* the articulated-body algorithm runs in link variables: each joint one term, each
     * coordinate in exactly one joint (a permutation with scale), so D_q = M^T D_v M is
     * as sparse as D_v and the motor inertia stays on the diagonal */
    w->aba = nj == n;
    for (int i = 0; i < nj && w->aba; i++) {
        int l = w->jlink[i], t = m->term_first[l];
        w->aba = m->term_first[l + 1] == t + 1 && m->term_coef[t] != 0;
        for (int i2 = 0; i2 < i && w->aba; i2++) w->aba = m->term_q[m->term_first[w->jlink[i2]]] != m->term_q[t];
    }
    w->h = ldexp(1.0, -10);
    w->sv[0] = sin(w->h);
    w->sv[1] = 2 * sin(0.5 * w->h) * sin(0.5 * w->h);
    w->sv[2] = sin(2 * w->h);
    w->sv[3] = 2 * sin(w->h) * sin(w->h);
    return w;
}

/* the twist of joint j seen at the point X for a unit joint rate: (axis, velocity of X);
 * a prismatic joint only translates */
static inline void joint_twist(const dh_dyn *w, int j, const double X[3], double t[6])
{
    const double *z = w->jz + 3 * j, *P = w->jp + 3 * j;
    if (w->jpri[j]) {
        t[0] = t[1] = t[2] = 0;
        memcpy(t + 3, z, 3 * sizeof(double));
    } else {
        double r[3] = { X[0] - P[0], X[1] - P[1], X[2] - P[2] };
        memcpy(t, z, 3 * sizeof(double));
        dhu_cross3(z, r, t + 3);
    }
}

/* y = S x for a symmetric S stored xx yy zz xy xz yz */
static inline void symv(const double *S, const double *x, double *restrict y)
{
    y[0] = S[0] * x[0] + S[3] * x[1] + S[4] * x[2];
    y[1] = S[3] * x[0] + S[1] * x[1] + S[5] * x[2];
    y[2] = S[4] * x[0] + S[5] * x[1] + S[2] * x[2];
}

/* S = R I R^T for a symmetric I (3 x 3 row-major), S stored xx yy zz xy xz yz */
static inline void rot_inertia(const double *R, const double *I, double *restrict S)
{
    const double a = I[0], b = I[4], c = I[8], d = I[1], e = I[2], f = I[5];
    const double r0 = R[0], r1 = R[1], r2 = R[2], r3 = R[3], r4 = R[4], r5 = R[5];
    const double r6 = R[6], r7 = R[7], r8 = R[8];
    /* rows of R I */
    const double A0 = r0 * a + r1 * d + r2 * e, A1 = r0 * d + r1 * b + r2 * f, A2 = r0 * e + r1 * f + r2 * c;
    const double A3 = r3 * a + r4 * d + r5 * e, A4 = r3 * d + r4 * b + r5 * f, A5 = r3 * e + r4 * f + r5 * c;
    const double A6 = r6 * a + r7 * d + r8 * e, A7 = r6 * d + r7 * b + r8 * f, A8 = r6 * e + r7 * f + r8 * c;
    S[0] = A0 * r0 + A1 * r1 + A2 * r2;
    S[1] = A3 * r3 + A4 * r4 + A5 * r5;
    S[2] = A6 * r6 + A7 * r7 + A8 * r8;
    S[3] = A0 * r3 + A1 * r4 + A2 * r5;
    S[4] = A0 * r6 + A1 * r7 + A2 * r8;
    S[5] = A3 * r6 + A4 * r7 + A5 * r8;
}

/* ---- what every kernel needs at q ---- */

/* frames at q, the com (and, with inertia, R I R^T) of every moving body, every joint axis */
static void link_data(const dh_model *m, const double *q, dh_dyn *w, int inertia)
{
    dh_kin *k = w->kin;
    dh_fk(m, q, k);
    for (int l = 0; l < m->nlink; l++) {
        if (!w->body[l]) continue;
        const dh_frame *fr = &k->frame[l];
        const double *R = fr->R, *c = m->com + 3 * l;
        double *o = w->lc + 3 * l;
        o[0] = R[0] * c[0] + R[1] * c[1] + R[2] * c[2] + fr->p[0];
        o[1] = R[3] * c[0] + R[4] * c[1] + R[5] * c[2] + fr->p[1];
        o[2] = R[6] * c[0] + R[7] * c[1] + R[8] * c[2] + fr->p[2];
        if (inertia) rot_inertia(R, m->inertia + 9 * l, w->lI + 6 * l);
    }
    for (int j = 0; j < w->nj; j++) {
        const dh_frame *f = w->jaxis[j] < 0 ? &m->base : &k->frame[w->jaxis[j]];
        double *z = w->jz + 3 * j, *P = w->jp + 3 * j;
        z[0] = f->R[2]; z[1] = f->R[5]; z[2] = f->R[8];
        P[0] = f->p[0]; P[1] = f->p[1]; P[2] = f->p[2];
    }
    for (int c = 0; c < w->nchain; c++) {
        int j1 = w->jfirst[c], j2 = w->jfirst[c + 1];
        if (j1 == j2) continue;
        /* O: the centre of mass of the chain's moving links (else its first joint point).
         * composites about O carry m |c - O|^2 terms that cancel in the entries, and this O
         * makes their sum smallest */
        double *O = w->O + 3 * c, M = 0, s0 = 0, s1 = 0, s2 = 0;
        for (int l = w->jlink[j1]; l < m->chain_first[c + 1]; l++) {
            if (!w->body[l]) continue;
            const double ml = m->mass[l], *cl = w->lc + 3 * l;
            M += ml;
            s0 += ml * cl[0]; s1 += ml * cl[1]; s2 += ml * cl[2];
        }
        if (M > 0) { O[0] = s0 / M; O[1] = s1 / M; O[2] = s2 / M; }
        else memcpy(O, w->jp + 3 * j1, 3 * sizeof(double));
        for (int j = j1; j < j2; j++) joint_twist(w, j, O, w->tw + 6 * j);
    }
}

/* for every joint: mass, first moment and (with inertia) inertia about the chain's point O of
 * the links it moves, and (with inertia) their momentum F (moment about O, force) at unit
 * joint rate.  needs link_data.  built from the chain end backwards. */
static void composites(const dh_model *m, dh_dyn *w, int inertia)
{
    for (int c = 0; c < w->nchain; c++) {
        int j1 = w->jfirst[c], j2 = w->jfirst[c + 1];
        if (j1 == j2) continue;
        const double *O = w->O + 3 * c;
        const double O0 = O[0], O1 = O[1], O2 = O[2];
        double M = 0, h0 = 0, h1 = 0, h2 = 0, J0 = 0, J1 = 0, J2 = 0, J3 = 0, J4 = 0, J5 = 0;
        for (int l = m->chain_first[c + 1] - 1; l >= w->jlink[j1]; l--) {
            if (w->body[l]) {
                const double *cl = w->lc + 3 * l, ml = m->mass[l];
                double r0 = cl[0] - O0, r1 = cl[1] - O1, r2 = cl[2] - O2;
                M += ml;
                h0 += ml * r0; h1 += ml * r1; h2 += ml * r2;
                if (inertia) {
                    const double *I = w->lI + 6 * l;
                    double rr = r0 * r0 + r1 * r1 + r2 * r2;
                    J0 += I[0] + ml * (rr - r0 * r0);
                    J1 += I[1] + ml * (rr - r1 * r1);
                    J2 += I[2] + ml * (rr - r2 * r2);
                    J3 += I[3] - ml * r0 * r1;
                    J4 += I[4] - ml * r0 * r2;
                    J5 += I[5] - ml * r1 * r2;
                }
            }
            int j = w->jof[l];
            if (j < 0) continue;
            double *ch = w->ch + 3 * j;
            w->cm[j] = M;
            ch[0] = h0; ch[1] = h1; ch[2] = h2;
            if (!inertia) continue;
            double *cJ = w->cJ + 6 * j;
            cJ[0] = J0; cJ[1] = J1; cJ[2] = J2; cJ[3] = J3; cJ[4] = J4; cJ[5] = J5;
            /* the momentum of the twist (a, v) (angular, velocity at O): linear M v + a x h,
             * angular J a + h x v */
            const double *t = w->tw + 6 * j;
            const double a0 = t[0], a1 = t[1], a2 = t[2], v0 = t[3], v1 = t[4], v2 = t[5];
            double *Fn = w->Fn + 3 * j, *Ff = w->Ff + 3 * j;
            Ff[0] = M * v0 + a1 * h2 - a2 * h1;
            Ff[1] = M * v1 + a2 * h0 - a0 * h2;
            Ff[2] = M * v2 + a0 * h1 - a1 * h0;
            Fn[0] = J0 * a0 + J3 * a1 + J4 * a2 + h1 * v2 - h2 * v1;
            Fn[1] = J3 * a0 + J1 * a1 + J5 * a2 + h2 * v0 - h0 * v2;
            Fn[2] = J4 * a0 + J5 * a1 + J2 * a2 + h0 * v1 - h1 * v0;
        }
    }
}

/* ---- from link variables to q ---- */

/* U (n x n, upper triangle) += the part of M^T A M that the link-variable entry a_il = a_li
 * = val (i <= l, joints of one chain) gives */
static void couple_pair(const dh_model *m, const dh_dyn *w, int i, int l, double val, double *U)
{
    int n = w->n, li = w->jlink[i], ll = w->jlink[l];
    for (int t = m->term_first[li]; t < m->term_first[li + 1]; t++)
        for (int u = i == l ? t : m->term_first[ll]; u < m->term_first[ll + 1]; u++) {
            int a = m->term_q[t], b = m->term_q[u];
            double x = m->term_coef[t] * m->term_coef[u] * val;
            /* an off-diagonal link entry (or two terms of one link) lands twice on a diagonal */
            if (a == b && (i != l || t != u)) x *= 2;
            if (a > b) { int s = a; a = b; b = s; }
            U[a * n + b] += x;
        }
}

/* v (n) += M^T x for a link-variable vector x (nj) */
static void couple_vec(const dh_model *m, const dh_dyn *w, const double *x, double *v)
{
    for (int j = 0; j < w->nj; j++) {
        int l = w->jlink[j];
        for (int t = m->term_first[l]; t < m->term_first[l + 1]; t++)
            v[m->term_q[t]] += m->term_coef[t] * x[j];
    }
}

/* link-variable rates x (nj) = M r for coordinate rates r (n) */
static void link_rates(const dh_model *m, const dh_dyn *w, const double *r, double *x)
{
    for (int j = 0; j < w->nj; j++) {
        int l = w->jlink[j];
        double s = 0;
        for (int t = m->term_first[l]; t < m->term_first[l + 1]; t++)
            s += m->term_coef[t] * r[m->term_q[t]];
        x[j] = s;
    }
}

static void mirror(int n, double *D)
{
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) D[j * n + i] = D[i * n + j];
}

static int all_finite(int len, const double *x)
{
    /* x * 0 is nan for an infinite or nan x; no early exit, so it vectorises */
    double s = 0;
    for (int i = 0; i < len; i++) s += x[i] * 0;
    return s == 0;
}

/* ---- mass matrix ---- */

/* D (n x n, full) from the composites; needs link_data and composites with inertia */
static void mass_of(const dh_model *m, dh_dyn *w, int rigid, double *D)
{
    int n = w->n;
    if (w->simple) {
        /* joint j is q_j: row j of the lower triangle, d_ji = S_i . F_j, then mirrored */
        for (int j = 0; j < n; j++) {
            const double *Fn = w->Fn + 3 * j, *Ff = w->Ff + 3 * j, *t = w->tw;
            const double n0 = Fn[0], n1 = Fn[1], n2 = Fn[2], f0 = Ff[0], f1 = Ff[1], f2 = Ff[2];
            double *row = D + j * n;
            for (int i = 0; i <= j; i++, t += 6)
                row[i] = t[0] * n0 + t[1] * n1 + t[2] * n2 + t[3] * f0 + t[4] * f1 + t[5] * f2;
        }
        for (int i = 0; i < n; i++)
            for (int j = i + 1; j < n; j++) D[i * n + j] = D[j * n + i];
    } else {
        memset(D, 0, sizeof(double) * (size_t)n * n);
        for (int c = 0; c < w->nchain; c++)
            for (int j = w->jfirst[c]; j < w->jfirst[c + 1]; j++) {
                /* d_ij = S_i . F_j for i <= j, both about O */
                const double *Fn = w->Fn + 3 * j, *Ff = w->Ff + 3 * j;
                for (int i = w->jfirst[c]; i <= j; i++)
                    couple_pair(m, w, i, j, dhu_dot3(w->tw + 6 * i, Fn) + dhu_dot3(w->tw + 6 * i + 3, Ff), D);
            }
        mirror(n, D);
    }
    if (!rigid)
        for (int k = 0; k < n; k++) D[k * n + k] += motor_inertia(m, k);
}

int dh_mass(const dh_model *m, const double *q, int rigid, dh_dyn *w, double *D)
{
    int n = w->n;
    link_data(m, q, w, 1);
    composites(m, w, 1);
    mass_of(m, w, rigid, D);
    return all_finite(n, q) && all_finite(n * n, D) ? DH_DYN_OK : DH_DYN_NONFINITE;
}

/* potential of all links, frames from kin */
static double pot_links(const dh_model *m, const dh_kin *kin)
{
    double V = 0;
    const double *g = m->gravity;
    for (int l = 0; l < m->nlink; l++) {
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
    return pot_links(m, w->kin);
}

/* ---- numeric derivatives ---- */

/* prismatic step: see the top */
static double slide_step(const dh_model *m, const dh_dyn *w, int j)
{
    double s = fabs(w->kin->v[w->jlink[j]]);
    (void)m;
    return 0.125 * (s > 1 ? s : 1);
}

/* the 5-point stencil of four samples f(+h), f(-h), f(+2h), f(-2h) */
static inline double stencil5(const double *s, double h)
{
    return (8 * (s[0] - s[1]) - (s[2] - s[3])) / (12 * h);
}

/* the rotation by the angle of sample k (+h, -h, +2h, -2h) about the unit axis z:
 * R = (1 - v) I + s [z]x + v z z^T, v = 1 - cos = 2 sin^2(angle/2) keeps small angles exact */
static void sample_rot(const dh_dyn *w, int k, const double *z, double *R)
{
    double s = w->sv[k < 2 ? 0 : 2], v = w->sv[k < 2 ? 1 : 3], c = 1 - v;
    if (k & 1) s = -s;
    R[0] = c + v * z[0] * z[0];        R[1] = v * z[0] * z[1] - s * z[2]; R[2] = v * z[0] * z[2] + s * z[1];
    R[3] = v * z[1] * z[0] + s * z[2]; R[4] = c + v * z[1] * z[1];        R[5] = v * z[1] * z[2] - s * z[0];
    R[6] = v * z[2] * z[0] - s * z[1]; R[7] = v * z[2] * z[1] + s * z[0]; R[8] = c + v * z[2] * z[2];
}

/* dx = the stencil of x turned about z: the samples x(angle) = x + s (z x x) + v z x (z x x)
 * at the angles +h, -h, +2h, -2h (taken as samples, not as the closed form: the roundings
 * of the samples cancel where the symbols are exactly 0) */
static inline void stencil_turn(const dh_dyn *w, const double *z, const double *x, double *restrict dx)
{
    const double s1 = w->sv[0], v1 = w->sv[1], s2 = w->sv[2], v2 = w->sv[3], d = 12 * w->h;
    double a[3], b[3];
    dhu_cross3(z, x, a);
    dhu_cross3(z, a, b);
    for (int r = 0; r < 3; r++) {
        double p1 = x[r] + s1 * a[r] + v1 * b[r], m1 = x[r] - s1 * a[r] + v1 * b[r];
        double p2 = x[r] + s2 * a[r] + v2 * b[r], m2 = x[r] - s2 * a[r] + v2 * b[r];
        dx[r] = (8 * (p1 - m1) - (p2 - m2)) / d;
    }
}

/* dD/dv_j of one chain's link-variable D for joint j (not the chain's first): added through the
 * coupling into dD (n x n x n, upper triangles).  needs link_data and composites. */
static void dmass_joint(const dh_model *m, dh_dyn *w, int c, int j, double *dD)
{
    int n = w->n, j1 = w->jfirst[c], j2 = w->jfirst[c + 1];
    const double *z = w->jz + 3 * j, *P = w->jp + 3 * j;
    int pri = w->jpri[j];
    double hs = pri ? slide_step(m, w, j) : w->h;
    /* twists of the earlier joints at P: (axis, velocity of the point P) */
    for (int i = j1; i < j; i++) joint_twist(w, i, P, w->S + 6 * i);
    /* joints l >= j: their momentum F_l (about P) moves with the links; the sample is F_l
     * turned (slid) */
    const double *O = w->O + 3 * c;
    double OP[3] = { O[0] - P[0], O[1] - P[1], O[2] - P[2] };
    for (int l = j; l < j2; l++) {
        const double *Ff = w->Ff + 3 * l;
        double nP[3];
        memcpy(nP, w->Fn + 3 * l, sizeof nP);
        dhu_cross3_add(OP, Ff, nP);
        double *dF = w->dF + 6 * l;
        if (!pri) {
            stencil_turn(w, z, nP, dF);
            stencil_turn(w, z, Ff, dF + 3);
        } else {
            /* slid by t = +-hs z: the moment about P gains t x f, linear in t */
            double zf[3];
            dhu_cross3(z, Ff, zf);
            for (int r2 = 0; r2 < 3; r2++) {
                double sp = nP[r2] + hs * zf[r2], sm = nP[r2] - hs * zf[r2];
                dF[r2] = (sp - sm) / (2 * hs);
                dF[3 + r2] = 0;
            }
        }
    }
    /* joints l < j: the inertia of the links that j moves changes; its samples (same mass) */
    double dh[3], dJ[6];
    {
        /* about P: h + M d, J + 2 (h.d) 1 - (h d^T + d h^T) + M (|d|^2 1 - d d^T), d = O - P */
        double M = w->cm[j], h[3], J[6];
        {
            const double *hO = w->ch + 3 * j, *JO = w->cJ + 6 * j, *d = OP;
            double hd = 2 * dhu_dot3(hO, d), dd = dhu_dot3(d, d);
            J[0] = JO[0] + hd - 2 * hO[0] * d[0] + M * (dd - d[0] * d[0]);
            J[1] = JO[1] + hd - 2 * hO[1] * d[1] + M * (dd - d[1] * d[1]);
            J[2] = JO[2] + hd - 2 * hO[2] * d[2] + M * (dd - d[2] * d[2]);
            J[3] = JO[3] - (hO[0] * d[1] + d[0] * hO[1]) - M * d[0] * d[1];
            J[4] = JO[4] - (hO[0] * d[2] + d[0] * hO[2]) - M * d[0] * d[2];
            J[5] = JO[5] - (hO[1] * d[2] + d[1] * hO[2]) - M * d[1] * d[2];
            for (int r = 0; r < 3; r++) h[r] = hO[r] + M * d[r];
        }
        if (!pri) {
            double sh[3][4], sJ[6][4];
            for (int k = 0; k < 4; k++) {
                double R[9], RJ[9];
                sample_rot(w, k, z, R);
                for (int r = 0; r < 3; r++) {
                    sh[r][k] = R[3 * r] * h[0] + R[3 * r + 1] * h[1] + R[3 * r + 2] * h[2];
                    double Jx[3] = { R[3 * r], R[3 * r + 1], R[3 * r + 2] };
                    symv(J, Jx, RJ + 3 * r);   /* row r of R J (J symmetric) */
                }
                sJ[0][k] = dhu_dot3(RJ, R);
                sJ[1][k] = dhu_dot3(RJ + 3, R + 3);
                sJ[2][k] = dhu_dot3(RJ + 6, R + 6);
                sJ[3][k] = dhu_dot3(RJ, R + 3);
                sJ[4][k] = dhu_dot3(RJ, R + 6);
                sJ[5][k] = dhu_dot3(RJ + 3, R + 6);
            }
            for (int r = 0; r < 3; r++) dh[r] = stencil5(sh[r], w->h);
            for (int r = 0; r < 6; r++) dJ[r] = stencil5(sJ[r], w->h);
        } else {
            /* slid by t: h + M t, J + 2 (h.t) 1 - (h t^T + t h^T) + M (|t|^2 1 - t t^T) */
            for (int r = 0; r < 3; r++) {
                double sp = h[r] + M * hs * z[r], sm = h[r] - M * hs * z[r];
                dh[r] = (sp - sm) / (2 * hs);
            }
            static const int ia[6] = { 0, 1, 2, 0, 0, 1 }, ib[6] = { 0, 1, 2, 1, 2, 2 };
            for (int e = 0; e < 6; e++) {
                double smp[2];
                for (int k = 0; k < 2; k++) {
                    double t[3] = { (k ? -hs : hs) * z[0], (k ? -hs : hs) * z[1], (k ? -hs : hs) * z[2] };
                    double ht = 2 * dhu_dot3(h, t), tt = dhu_dot3(t, t);
                    int a = ia[e], b = ib[e];
                    smp[k] = J[e] + (a == b ? ht + M * tt : 0) - (h[a] * t[b] + t[a] * h[b]) - M * t[a] * t[b];
                }
                dJ[e] = (smp[0] - smp[1]) / (2 * hs);
            }
        }
    }
    for (int l = j1; l < j; l++) {
        const double *zl = w->jz + 3 * l, *ul = w->S + 6 * l + 3;
        double *dF = w->dF + 6 * l;
        if (!w->jpri[l]) {     /* twist (z_l, u_l) on the moved inertia: (J z + h x u, z x h) */
            symv(dJ, zl, dF);
            dhu_cross3_add(dh, ul, dF);
            dhu_cross3(zl, dh, dF + 3);
        } else {                /* twist (0, z_l): (h x z, M z), M does not change */
            dhu_cross3(dh, zl, dF);
            dF[3] = dF[4] = dF[5] = 0;
        }
    }
    /* entries d_il, i < j, i <= l: the twist of i at P on the change of F_l */
    if (w->simple) {
        /* slice j, both halves: the moved momenta by component (w->cw as scratch), so the
         * row runs over contiguous arrays */
        double *U = dD + (size_t)j * n * n, *X = w->cw;
        for (int l = 0; l < n; l++)
            for (int e = 0; e < 6; e++) X[e * n + l] = w->dF[6 * l + e];
        const double *X0 = X, *X1 = X + n, *X2 = X + 2 * n, *X3 = X + 3 * n, *X4 = X + 4 * n, *X5 = X + 5 * n;
        for (int i = 0; i < j; i++) {
            const double *S = w->S + 6 * i;
            const double s0 = S[0], s1 = S[1], s2 = S[2], s3 = S[3], s4 = S[4], s5 = S[5];
            double *row = U + (size_t)i * n, *col = U + i;
            for (int l = i; l < n; l++) {
                /* grouped as dhu_dot3 + dhu_dot3 below: the same bits on both paths */
                double v = (s0 * X0[l] + s1 * X1[l] + s2 * X2[l]) + (s3 * X3[l] + s4 * X4[l] + s5 * X5[l]);
                row[l] = v;
                col[(size_t)l * n] = v;
            }
        }
        return;
    }
    for (int t = m->term_first[w->jlink[j]]; t < m->term_first[w->jlink[j] + 1]; t++) {
        double cf = m->term_coef[t];
        double *U = dD + (size_t)m->term_q[t] * n * n;
        for (int i = j1; i < j; i++) {
            const double *S = w->S + 6 * i;
            for (int l = i; l < j2; l++) {
                const double *dF = w->dF + 6 * l;
                couple_pair(m, w, i, l, cf * (dhu_dot3(S, dF) + dhu_dot3(S + 3, dF + 3)), U);
            }
        }
    }
}

/* dD (n x n x n) at the frames of link_data + composites */
static void dmass_of(const dh_model *m, dh_dyn *w, double *dD)
{
    int n = w->n;
    size_t nn = (size_t)n * n;
    if (w->simple) {
        /* slice k has entries only where i < k or l < k (written whole by dmass_joint) */
        for (int k = 0; k < n; k++)
            for (int i = k; i < n; i++) memset(dD + k * nn + (size_t)i * n + k, 0, sizeof(double) * (n - k));
    } else {
        memset(dD, 0, sizeof(double) * nn * n);
    }
    for (int c = 0; c < w->nchain; c++)
        /* the first joint of a chain turns all of it rigidly: its derivative is exactly 0 */
        for (int j = w->jfirst[c] + 1; j < w->jfirst[c + 1]; j++) dmass_joint(m, w, c, j, dD);
    if (!w->simple)
        for (int k = 0; k < n; k++) mirror(n, dD + k * nn);
}

void dhd_mass(const dh_model *m, const double *q, int rigid, dh_dyn *w, double *dD)
{
    (void)rigid;    /* motor inertia is constant */
    link_data(m, q, w, 1);
    composites(m, w, 1);
    dmass_of(m, w, dD);
}

/* phi at the frames of link_data + composites (with or without inertia: the same bits) */
static void gravity_of(const dh_model *m, dh_dyn *w, double *g)
{
    const double *gv = m->gravity;
    /* V moved with v_j: -g . (h_j turned about joint j's axis), the rest of V is constant */
    for (int j = 0; j < w->nj; j++) {
        const double *z = w->jz + 3 * j, *hO = w->ch + 3 * j;
        if (!w->jpri[j]) {
            /* first moment about the joint's point: h_O + M (O - P) */
            const double *P = w->jp + 3 * j, *O = w->O + 3 * m->link_chain[w->jlink[j]], M = w->cm[j];
            double h[3] = { hO[0] + M * (O[0] - P[0]), hO[1] + M * (O[1] - P[1]), hO[2] + M * (O[2] - P[2]) };
            double a[3], b[3], smp[4];
            dhu_cross3(z, h, a);
            dhu_cross3(z, a, b);
            for (int k = 0; k < 4; k++) {
                double s = w->sv[k < 2 ? 0 : 2], v = w->sv[k < 2 ? 1 : 3];
                if (k & 1) s = -s;
                double x0 = h[0] + s * a[0] + v * b[0], x1 = h[1] + s * a[1] + v * b[1];
                double x2 = h[2] + s * a[2] + v * b[2];
                smp[k] = -(gv[0] * x0 + gv[1] * x1 + gv[2] * x2);
            }
            w->tv[j] = stencil5(smp, w->h);
        } else {
            /* slid by +-hs z: -g . (h + M t), linear */
            double hs = slide_step(m, w, j), M = w->cm[j], smp[2];
            for (int k = 0; k < 2; k++) {
                double t = k ? -hs : hs;
                smp[k] = -(gv[0] * (hO[0] + M * t * z[0]) + gv[1] * (hO[1] + M * t * z[1]) +
                           gv[2] * (hO[2] + M * t * z[2]));
            }
            w->tv[j] = (smp[0] - smp[1]) / (2 * hs);
        }
    }
    memset(g, 0, sizeof(double) * w->n);
    couple_vec(m, w, w->tv, g);
}

void dh_gravity(const dh_model *m, const double *q, dh_dyn *w, double *g)
{
    link_data(m, q, w, 0);
    composites(m, w, 0);
    gravity_of(m, w, g);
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

static void christoffel_of(int n, int simple, const double *dD, double *c)
{
    size_t nn = (size_t)n * n;
    /* c_ijk = c_jik (the slices of dD are exactly symmetric): half of them, then copied */
    for (int i = 0; i < n; i++)
        for (int j = i; j < n; j++) {
            double *cij = c + ((size_t)i * n + j) * n;
            /* dd_kj/dq_i and dd_ki/dq_j along k: rows of symmetric slices, contiguous */
            const double *di = dD + i * nn + (size_t)j * n, *dj = dD + j * nn + (size_t)i * n;
            const double *dk = dD + (size_t)i * n + j;
            if (!simple) {
                for (int k = 0; k < n; k++) cij[k] = 0.5 * (di[k] + dj[k] - dk[k * nn]);
            } else {
                /* a simple chain's dd_ab/dq_k is an exact +0 where a, b >= k (dmass_of): the
                 * same sums without reading those (dk strided is the costly read) */
                int k = 0;
                for (; k < i; k++) cij[k] = 0.5 * (di[k] + dj[k] - 0.0);
                if (i < j) {
                    cij[k] = 0.5 * (0.0 + dj[k] - 0.0);
                    for (k++; k < n; k++) cij[k] = 0.5 * (0.0 + dj[k] - dk[k * nn]);
                } else {
                    cij[k] = 0.5 * (0.0 + 0.0 - 0.0);
                    for (k++; k < n; k++) cij[k] = 0.5 * (0.0 + 0.0 - dk[k * nn]);
                }
            }
            if (j > i) memcpy(c + ((size_t)j * n + i) * n, cij, sizeof(double) * n);
        }
}

void dh_christoffel(const dh_model *m, const double *q, dh_dyn *w, double *c)
{
    dhd_mass(m, q, 1, w, w->dD);
    christoffel_of(w->n, w->simple, w->dD, c);
}

/* ---- C in O(n^2): spatial algebra about the chain's point O ----
 * twists s = (w, v) (angular, velocity of O), wrenches F = (n, f) (moment about O, force),
 * s . F = w.n + v.f.  motion cross a x b = (wa x wb, wa x vb + va x wb), force cross
 * a x* F = (wa x n + va x f, wa x f), and s . (a x* F) = -(a x s) . F. */

static inline double pair6(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5];
}

/* r = a x b (motion) */
static inline void mcross(const double *a, const double *b, double *restrict r)
{
    dhu_cross3(a, b, r);
    dhu_cross3(a, b + 3, r + 3);
    dhu_cross3_add(a + 3, b, r + 3);
}

/* r += a x* F (force) */
static inline void fcross_add(const double *a, const double *F, double *restrict r)
{
    dhu_cross3_add(a, F, r);
    dhu_cross3_add(a + 3, F + 3, r);
    dhu_cross3_add(a, F + 3, r + 3);
}

/* r += the momentum of twist s for a massless inertia (first moment h, J about O):
 * (J w + h x v, -h x w); the derivative of an inertia under a rigid motion has no mass */
static inline void dinertia_add(const double *h, const double *J, const double *s, double *restrict r)
{
    double Jw[3];
    symv(J, s, Jw);
    r[0] += Jw[0]; r[1] += Jw[1]; r[2] += Jw[2];
    dhu_cross3_add(h, s + 3, r);
    dhu_cross3_add(s, h, r + 3);
}

/* Ddot (upper triangle) and P of chain c in link variables, exactly, in O(n^2):
 *   d_il = S_i . F_l (i <= l), and a turn (slide) of joint j moves the links j.. rigidly with
 *   the twist S_j:  dS_i = S_j x S_i, dF_l = S_j x* F_l (i, l >= j), while for l < j only the
 *   composite inertia I_j in F_l changes: dF_l = dI_j S_l, dI_j = S_j x* I_j - I_j S_j x
 *   (massless: dh = w x h + M v, dJ = [w]J - J[w] + 2 (h.v) 1 - v h^T - h v^T).  with
 *   V_j = sum_(l<j) vd_l S_l, T_j = V_j x S_j, Phi_j = sum_(l>=j) vd_l F_l, Q_l = sum_(j>l) vd_j dI_j:
 *     P_kj  = S_k . (S_j x* Phi_j + dI_j V_j)  (k < j),   T_j . F_k  (k >= j)
 *     Ddot_il = S_i . ((V_l + vd_l S_l) x* F_l + Q_l S_l) + T_i . F_l  (i <= l)
 *   the sums make each entry O(1).  needs link_data, composites, link_rates into w->vd. */
static void coriolis_terms(dh_dyn *w, int c)
{
    int j1 = w->jfirst[c], j2 = w->jfirst[c + 1], nj = w->nj;
    const double *vd = w->vd;
    double *Dd = w->Dd, *Pv = w->Pv;
    /* per joint: F 0, V 6, T 12, A 18, X 24, dh 30, dJ 33 */
    double acc[6] = { 0, 0, 0, 0, 0, 0 };
    for (int j = j1; j < j2; j++) {
        double *cw = w->cw + CW * j, *F = cw, *V = cw + 6, *T = cw + 12, *dh = cw + 30, *dJ = cw + 33;
        const double *S = w->tw + 6 * j, *h = w->ch + 3 * j, *J = w->cJ + 6 * j, M = w->cm[j];
        memcpy(F, w->Fn + 3 * j, 3 * sizeof(double));
        memcpy(F + 3, w->Ff + 3 * j, 3 * sizeof(double));
        memcpy(V, acc, sizeof acc);
        mcross(V, S, T);
        for (int e = 0; e < 6; e++) acc[e] += vd[j] * S[e];
        /* dh = w x h + M v;  dJ = W + W^T with W = [w] J, + 2 (h.v) 1 - (v h^T + h v^T) */
        dhu_cross3(S, h, dh);
        for (int e = 0; e < 3; e++) dh[e] += M * S[3 + e];
        double Jf[9] = { J[0], J[3], J[4], J[3], J[1], J[5], J[4], J[5], J[2] }, W[9];
        for (int col = 0; col < 3; col++) {
            double Jc[3] = { Jf[col], Jf[3 + col], Jf[6 + col] }, Wc[3];
            dhu_cross3(S, Jc, Wc);
            W[col] = Wc[0]; W[3 + col] = Wc[1]; W[6 + col] = Wc[2];
        }
        const double *v = S + 3, hv2 = 2 * dhu_dot3(h, v);
        dJ[0] = 2 * W[0] + hv2 - 2 * v[0] * h[0];
        dJ[1] = 2 * W[4] + hv2 - 2 * v[1] * h[1];
        dJ[2] = 2 * W[8] + hv2 - 2 * v[2] * h[2];
        dJ[3] = W[1] + W[3] - (v[0] * h[1] + h[0] * v[1]);
        dJ[4] = W[2] + W[6] - (v[0] * h[2] + h[0] * v[2]);
        dJ[5] = W[5] + W[7] - (v[1] * h[2] + h[1] * v[2]);
    }
    /* backwards: Phi (into X, then X proper), Q, A */
    double phi[6] = { 0, 0, 0, 0, 0, 0 }, Qh[3] = { 0, 0, 0 }, QJ[6] = { 0, 0, 0, 0, 0, 0 };
    for (int l = j2 - 1; l >= j1; l--) {
        double *cw = w->cw + CW * l, *F = cw, *V = cw + 6, *A = cw + 18, *X = cw + 24;
        const double *S = w->tw + 6 * l, *dh = cw + 30, *dJ = cw + 33;
        double Vl[6];
        for (int e = 0; e < 6; e++) {
            phi[e] += vd[l] * F[e];
            Vl[e] = V[e] + vd[l] * S[e];
            A[e] = X[e] = 0;
        }
        fcross_add(Vl, F, A);
        dinertia_add(Qh, QJ, S, A);
        fcross_add(S, phi, X);
        dinertia_add(dh, dJ, V, X);
        for (int e = 0; e < 3; e++) Qh[e] += vd[l] * dh[e];
        for (int e = 0; e < 6; e++) QJ[e] += vd[l] * dJ[e];
    }
    for (int k = j1; k < j2; k++) {
        const double *ck = w->cw + CW * k, *S = w->tw + 6 * k, *F = ck, *T = ck + 12;
        double *P = Pv + k * nj, *Dr = Dd + k * nj;
        for (int j = j1; j <= k; j++) P[j] = pair6(w->cw + CW * j + 12, F);
        for (int j = k + 1; j < j2; j++) P[j] = pair6(S, w->cw + CW * j + 24);
        for (int l = k; l < j2; l++) {
            const double *cl = w->cw + CW * l;
            Dr[l] = pair6(S, cl + 18) + pair6(T, cl);
        }
    }
}

/* C (n x n) += the part of M^T A M that the link-variable entry a_il = val (any i, l of one
 * chain) gives: not symmetric, so every pair of terms lands once */
static void couple_full(const dh_model *m, const dh_dyn *w, int i, int l, double val, double *C)
{
    int n = w->n, li = w->jlink[i], ll = w->jlink[l];
    for (int t = m->term_first[li]; t < m->term_first[li + 1]; t++)
        for (int u = m->term_first[ll]; u < m->term_first[ll + 1]; u++)
            C[m->term_q[t] * n + m->term_q[u]] += m->term_coef[t] * m->term_coef[u] * val;
}

/* C_kj = sum_i c_ijk qd_i = 1/2 (Ddot_kj + d(D qd)_k/dq_j - d(D qd)_j/dq_k): the c_ijk's first
 * term summed with qd_i is Ddot, the second d(D qd)_k/dq_j and the third (D symmetric)
 * d(D qd)_j/dq_k.  in link variables (vd = M qd) C = 1/2 (Ddot + P - P^T) with
 * P_ij = sum_l dd_il/dv_j vd_l, then M^T . M; coriolis_terms gives Ddot and P exactly in
 * O(n^2), no n^3 array and no stencil (dh_christoffel keeps the numeric path, and the tests
 * hold the two together). */
/* C at the frames of link_data + composites with inertia */
static void coriolis_of(const dh_model *m, dh_dyn *w, const double *qd, double *C)
{
    int n = w->n, nj = w->nj;
    link_rates(m, w, qd, w->vd);
    double *Dd = w->Dd, *Pv = w->Pv;
    if (w->nchain > 1) {    /* entries across chains stay 0 */
        memset(Dd, 0, sizeof(double) * (size_t)nj * nj);
        memset(Pv, 0, sizeof(double) * (size_t)nj * nj);
    }
    for (int c = 0; c < w->nchain; c++) coriolis_terms(w, c);
    if (w->simple) {
        for (int i = 0; i < n; i++)
            for (int l = 0; l < n; l++) {
                double d = i <= l ? Dd[i * nj + l] : Dd[l * nj + i];
                C[i * n + l] = 0.5 * (d + Pv[i * nj + l] - Pv[l * nj + i]);
            }
        return;
    }
    memset(C, 0, sizeof(double) * (size_t)n * n);
    for (int c = 0; c < w->nchain; c++)
        for (int i = w->jfirst[c]; i < w->jfirst[c + 1]; i++)
            for (int l = w->jfirst[c]; l < w->jfirst[c + 1]; l++) {
                double d = i <= l ? Dd[i * nj + l] : Dd[l * nj + i];
                couple_full(m, w, i, l, 0.5 * (d + Pv[i * nj + l] - Pv[l * nj + i]), C);
            }
}

void dh_coriolis(const dh_model *m, const double *q, const double *qd, dh_dyn *w, double *C)
{
    link_data(m, q, w, 1);
    composites(m, w, 1);
    coriolis_of(m, w, qd, C);
}

int dh_dyn_terms(const dh_model *m, const double *q, const double *qd, int rigid, dh_dyn *w,
                 double *D, double *C, double *g)
{
    link_data(m, q, w, 1);
    composites(m, w, 1);
    mass_of(m, w, rigid, D);
    if (!all_finite(w->n, q) || !all_finite(w->n * w->n, D)) return DH_DYN_NONFINITE;
    coriolis_of(m, w, qd, C);
    gravity_of(m, w, g);
    return DH_DYN_OK;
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

/* ---- recursive newton-euler ---- */

/* tau (n) of the rigid bodies at (q, qd, qdd) (qdd NULL: zero), gravity included, no motor
 * inertia, no friction.  needs link_data with inertia.  per chain, base axes: velocities and
 * accelerations outwards (the base accelerates by -g), forces and moments inwards. */
static void rnea_of(const dh_model *m, dh_dyn *w, const double *qd, const double *qdd, double *tau)
{
    const double *gv = m->gravity;
    link_rates(m, w, qd, w->vd);
    if (qdd) link_rates(m, w, qdd, w->vdd);
    else memset(w->vdd, 0, sizeof(double) * w->nj);
    for (int c = 0; c < w->nchain; c++) {
        int j1 = w->jfirst[c], j2 = w->jfirst[c + 1], end = m->chain_first[c + 1];
        if (j1 == j2) continue;
        /* a: acceleration of the point X of the current body */
        double om[3] = { 0, 0, 0 }, al[3] = { 0, 0, 0 }, a[3] = { -gv[0], -gv[1], -gv[2] };
        double X[3] = { 0, 0, 0 };
        for (int l = w->jlink[j1]; l < end; l++) {
            int j = w->jof[l];
            if (j >= 0) {
                const double *z = w->jz + 3 * j, *P = w->jp + 3 * j;
                double r[3] = { P[0] - X[0], P[1] - X[1], P[2] - X[2] }, wr[3];
                dhu_cross3_add(al, r, a);
                dhu_cross3(om, r, wr);
                dhu_cross3_add(om, wr, a);
                memcpy(X, P, sizeof X);
                double v = w->vd[j], acc = w->vdd[j], wz[3];
                dhu_cross3(om, z, wz);
                if (!w->jpri[j]) {
                    for (int e = 0; e < 3; e++) {
                        al[e] += z[e] * acc + wz[e] * v;
                        om[e] += z[e] * v;
                    }
                } else {
                    for (int e = 0; e < 3; e++) a[e] += z[e] * acc + 2 * v * wz[e];
                }
            }
            if (!w->body[l]) continue;
            const double *cl = w->lc + 3 * l, *I = w->lI + 6 * l, ml = m->mass[l];
            double r[3] = { cl[0] - X[0], cl[1] - X[1], cl[2] - X[2] }, ac[3], wr[3], Iw[3];
            memcpy(ac, a, sizeof ac);
            dhu_cross3_add(al, r, ac);
            dhu_cross3(om, r, wr);
            dhu_cross3_add(om, wr, ac);
            double *fl = w->lf + 3 * l, *nl = w->ln + 3 * l;
            fl[0] = ml * ac[0]; fl[1] = ml * ac[1]; fl[2] = ml * ac[2];
            symv(I, al, nl);
            symv(I, om, Iw);
            dhu_cross3_add(om, Iw, nl);
        }
        /* inwards: F and N (about Y) of the links beyond */
        double F[3] = { 0, 0, 0 }, N[3] = { 0, 0, 0 }, Y[3];
        memcpy(Y, w->jp + 3 * (j2 - 1), sizeof Y);
        for (int l = end - 1; l >= w->jlink[j1]; l--) {
            if (w->body[l]) {
                const double *cl = w->lc + 3 * l, *fl = w->lf + 3 * l, *nl = w->ln + 3 * l;
                double r[3] = { cl[0] - Y[0], cl[1] - Y[1], cl[2] - Y[2] };
                for (int e = 0; e < 3; e++) { F[e] += fl[e]; N[e] += nl[e]; }
                dhu_cross3_add(r, fl, N);
            }
            int j = w->jof[l];
            if (j < 0) continue;
            const double *P = w->jp + 3 * j;
            double d[3] = { Y[0] - P[0], Y[1] - P[1], Y[2] - P[2] };
            dhu_cross3_add(d, F, N);
            memcpy(Y, P, sizeof Y);
            w->tv[j] = dhu_dot3(w->jz + 3 * j, w->jpri[j] ? F : N);
        }
    }
    memset(tau, 0, sizeof(double) * w->n);
    couple_vec(m, w, w->tv, tau);
}

void dh_inverse_rnea(const dh_model *m, const double *q, const double *qd, const double *qdd,
                     int rigid, dh_dyn *w, double *tau)
{
    int n = w->n;
    link_data(m, q, w, 1);
    rnea_of(m, w, qd, qdd, tau);
    if (rigid) return;
    dh_friction(m, qd, w->f);
    for (int k = 0; k < n; k++) tau[k] += motor_inertia(m, k) * qdd[k] + w->f[k];
}

/* b = C qd + phi (+ f unless rigid) by the numeric path */
static void bias_lagrange(const dh_model *m, const double *q, const double *qd, int rigid, dh_dyn *w)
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

void dh_inverse_lagrange(const dh_model *m, const double *q, const double *qd, const double *qdd,
                         int rigid, dh_dyn *w, double *tau)
{
    int n = w->n;
    bias_lagrange(m, q, qd, rigid, w);
    dh_mass(m, q, rigid, w, w->D);
    for (int k = 0; k < n; k++) {
        double s = w->b[k];
        for (int j = 0; j < n; j++) s += w->D[k * n + j] * qdd[j];
        tau[k] = s;
    }
}

void dh_inverse(const dh_model *m, const double *q, const double *qd, const double *qdd,
                int rigid, dh_dyn *w, double *tau)
{
    dh_inverse_rnea(m, q, qd, qdd, rigid, w, tau);
}

/* ---- forward dynamics by the articulated-body algorithm (featherstone), O(n) ----
 * in link variables per chain, spatial quantities about the chain's point O as in
 * coriolis_terms (inertia [J [h]x; -[h]x M 1] maps a twist to a momentum).  the base
 * accelerates by -g; body j is the links from joint j to the next joint. */

/* the 6 x 6 spatial inertia (row-major) of mass M, first moment h and J (xx yy zz xy xz yz)
 * about O */
static void spatial_inertia(double M, const double *h, const double *J, double *I)
{
    const double r[36] = {
        J[0], J[3], J[4], 0, -h[2], h[1],
        J[3], J[1], J[5], h[2], 0, -h[0],
        J[4], J[5], J[2], -h[1], h[0], 0,
        0, h[2], -h[1], M, 0, 0,
        -h[2], 0, h[0], 0, M, 0,
        h[1], -h[0], 0, 0, 0, M };
    memcpy(I, r, sizeof r);
}

static inline void mat6v(const double *A, const double *x, double *restrict y)
{
    for (int r = 0; r < 6; r++) y[r] = pair6(A + 6 * r, x);
}

/* qdd from b = tau - f (link variables' right-hand side built here from bq, per coordinate) */
static int aba_of(const dh_model *m, dh_dyn *w, int rigid, const double *bq, double *qdd)
{
    const double *gv = m->gravity;
    double dmax = 0, dmin = INFINITY;
    for (int c = 0; c < w->nchain; c++) {
        int j1 = w->jfirst[c], j2 = w->jfirst[c + 1], end = m->chain_first[c + 1];
        if (j1 == j2) continue;
        const double *O = w->O + 3 * c;
        /* outwards: velocities, the velocity-product accelerations c_j, body inertias and
         * their bias momenta rates V x* I V */
        for (int j = j1; j < j2; j++) {
            double *ab = w->ab + AB * j, *IA = ab, *pA = ab + 42, *cj = ab + 48, *V = ab + 54;
            const double *S = w->tw + 6 * j, vd = w->vd[j];
            double Vp[6] = { 0, 0, 0, 0, 0, 0 };
            if (j > j1) memcpy(Vp, w->ab + AB * (j - 1) + 54, sizeof Vp);
            mcross(Vp, S, cj);
            for (int e = 0; e < 6; e++) { cj[e] *= vd; V[e] = Vp[e] + vd * S[e]; }
            double M = 0, h[3] = { 0, 0, 0 }, J[6] = { 0, 0, 0, 0, 0, 0 };
            int lend = j + 1 < j2 ? w->jlink[j + 1] : end;
            for (int l = w->jlink[j]; l < lend; l++) {
                if (!w->body[l]) continue;
                const double *cl = w->lc + 3 * l, *I = w->lI + 6 * l, ml = m->mass[l];
                double r0 = cl[0] - O[0], r1 = cl[1] - O[1], r2 = cl[2] - O[2], rr = r0 * r0 + r1 * r1 + r2 * r2;
                M += ml;
                h[0] += ml * r0; h[1] += ml * r1; h[2] += ml * r2;
                J[0] += I[0] + ml * (rr - r0 * r0);
                J[1] += I[1] + ml * (rr - r1 * r1);
                J[2] += I[2] + ml * (rr - r2 * r2);
                J[3] += I[3] - ml * r0 * r1;
                J[4] += I[4] - ml * r0 * r2;
                J[5] += I[5] - ml * r1 * r2;
            }
            spatial_inertia(M, h, J, IA);
            double IV[6];
            mat6v(IA, V, IV);
            memset(pA, 0, 6 * sizeof(double));
            fcross_add(V, IV, pA);
        }
        /* inwards: articulated inertias and bias forces */
        for (int j = j2 - 1; j >= j1; j--) {
            double *ab = w->ab + AB * j, *IA = ab, *U = ab + 36, *pA = ab + 42, *cj = ab + 48;
            const double *S = w->tw + 6 * j;
            int t = m->term_first[w->jlink[j]], k = m->term_q[t];
            double cf = m->term_coef[t];
            mat6v(IA, S, U);
            double d = pair6(S, U) + (rigid ? 0 : motor_inertia(m, k) / (cf * cf));
            double u = bq[k] / cf - pair6(S, pA);
            ab[66] = u;
            ab[67] = d;
            if (!(d > 0)) return DH_DYN_SINGULAR;   /* also nan */
            if (d > dmax) dmax = d;
            if (d < dmin) dmin = d;
            if (j == j1) continue;
            /* Ia = IA - U (U/d)^T, pa = pA + Ia c + U u/d, onto the parent; U/d keeps tiny
             * inertias from underflowing */
            double Ud[6], Iac[6];
            for (int e = 0; e < 6; e++) Ud[e] = U[e] / d;
            for (int r = 0; r < 6; r++)
                for (int e = 0; e < 6; e++) IA[6 * r + e] -= U[r] * Ud[e];
            mat6v(IA, cj, Iac);
            double *pIA = w->ab + AB * (j - 1), *ppA = pIA + 42;
            for (int r = 0; r < 36; r++) pIA[r] += IA[r];
            for (int e = 0; e < 6; e++) ppA[e] += pA[e] + Iac[e] + Ud[e] * u;
        }
        /* outwards: accelerations */
        double A[6] = { 0, 0, 0, -gv[0], -gv[1], -gv[2] };
        for (int j = j1; j < j2; j++) {
            double *ab = w->ab + AB * j, *U = ab + 36, *cj = ab + 48;
            const double *S = w->tw + 6 * j;
            for (int e = 0; e < 6; e++) A[e] += cj[e];
            double a = (ab[66] - pair6(U, A)) / ab[67];
            for (int e = 0; e < 6; e++) A[e] += S[e] * a;
            int t = m->term_first[w->jlink[j]];
            qdd[m->term_q[t]] = a / m->term_coef[t];
        }
    }
    /* the definiteness test of the LDLT (dhe_spd_solve) on the pivots of this elimination */
    if (!(dmin > dmax * 1e-14 && dmin > DBL_MIN)) return DH_DYN_SINGULAR;
    return all_finite(w->n, qdd) ? DH_DYN_OK : DH_DYN_NONFINITE;
}

int dh_forward_aba(const dh_model *m, const double *q, const double *qd, const double *tau,
                   int rigid, dh_dyn *w, double *qdd)
{
    int n = w->n;
    if (!w->aba) return dh_forward_ldlt(m, q, qd, tau, rigid, w, qdd);
    link_data(m, q, w, 1);
    link_rates(m, w, qd, w->vd);
    if (rigid) memset(w->f, 0, sizeof(double) * n);
    else dh_friction(m, qd, w->f);
    for (int k = 0; k < n; k++) w->b[k] = (tau ? tau[k] : 0) - w->f[k];
    if (!all_finite(n, q) || !all_finite(n, qd) || !all_finite(n, w->b)) return DH_DYN_NONFINITE;
    return aba_of(m, w, rigid, w->b, qdd);
}

int dh_forward_ldlt(const dh_model *m, const double *q, const double *qd, const double *tau,
                    int rigid, dh_dyn *w, double *qdd)
{
    int n = w->n;
    /* one pass over the frames: D from the composites, C qd + phi = newton-euler at qdd = 0 */
    link_data(m, q, w, 1);
    composites(m, w, 1);
    mass_of(m, w, rigid, w->D);
    rnea_of(m, w, qd, NULL, w->b);
    if (!rigid) {
        dh_friction(m, qd, w->f);
        for (int k = 0; k < n; k++) w->b[k] += w->f[k];
    }
    for (int k = 0; k < n; k++) w->b[k] = (tau ? tau[k] : 0) - w->b[k];
    if (!all_finite(n, q) || !all_finite(n * n, w->D) || !all_finite(n, qd) || !all_finite(n, w->b))
        return DH_DYN_NONFINITE;
    if (dhe_spd_solve(n, w->D, w->b, qdd, w->la)) return DH_DYN_SINGULAR;
    return all_finite(n, qdd) ? DH_DYN_OK : DH_DYN_NONFINITE;
}

int dh_forward(const dh_model *m, const double *q, const double *qd, const double *tau,
               int rigid, dh_dyn *w, double *qdd)
{
    if (w->aba && w->n >= ABA_FROM) return dh_forward_aba(m, q, qd, tau, rigid, w, qdd);
    return dh_forward_ldlt(m, q, qd, tau, rigid, w, qdd);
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
    double V = pot_links(m, w->kin);    /* the frames of dh_mass */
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
