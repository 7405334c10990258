/* test_dyn.c - dynamics kernels against closed forms, published values and their own
 * identities.  fixed seeds; run from the repo root (robots/ relative). */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dyn.h"
#include "kin.h"
#include "la.h"
#include "model.h"

#define NMAX 8

/* check.h's generator, one stream per test: rng_seed at the start of each */
static unsigned long long rng_state;
static void rng_seed(uint64_t s) { rng_state = s; }
static double urand(double lo, double hi) { return test_uniform(&rng_state, lo, hi); }

static dh_model *load(const char *name)
{
    char path[256];
    dh_diag dg;
    snprintf(path, sizeof path, "robots/%s.dh", name);
    dh_model *m = dh_load(path, &dg);
    if (!m) print_error("%s:%d:%d: %s\n", dg.file, dg.line, dg.col, dg.msg);
    assert_non_null(m);
    return m;
}

/* a state inside the limits (revolute +-pi, prismatic +-0.5 where the file has none) */
static void rand_q(const dh_model *m, double *q)
{
    for (int k = 0; k < m->nq; k++) {
        double lo = m->q_revolute[k] ? -M_PI : -0.5, hi = -lo;
        if (m->has_limit[k]) { lo = m->q_lo[k]; hi = m->q_hi[k]; }
        q[k] = urand(lo, hi);
    }
}

static void rand_v(int n, double amp, double *v)
{
    for (int k = 0; k < n; k++) v[k] = urand(-amp, amp);
}

static double maxabs(int len, const double *x)
{
    double s = 0;
    for (int i = 0; i < len; i++)
        if (fabs(x[i]) > s) s = fabs(x[i]);
    return s;
}

static char label[160];
static const char *lab(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(label, sizeof label, fmt, ap);
    va_end(ap);
    return label;
}

/* worst differences seen by the closed-form tests, reported as TAP comments */
static double worst_D, worst_c, worst_g;

/* ---- closed forms (derived by hand, Lagrange with absolute link velocities) ---- */

typedef struct { double D[4], c[8], g[2]; } closed2;

static void cset(closed2 *r, int i, int j, int k, double v) { r->c[(i * 2 + j) * 2 + k] = v; }

/* planar2: relative angles, com at mid-link (lc = l/2), gravity -9.81 y.
 * d11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 c2) + I1 + I2, d12 = m2 (lc2^2 + l1 lc2 c2) + I2,
 * d22 = m2 lc2^2 + I2; with h = -m2 l1 lc2 s2: c121 = c211 = c221 = h, c112 = -h (1-based);
 * phi1 = (m1 lc1 + m2 l1) g c1 + m2 lc2 g c12, phi2 = m2 lc2 g c12 */
static void closed_planar2(const double *q, closed2 *r)
{
    const double l1 = 1, m1 = 2, m2 = 1.5, I1 = 0.1, I2 = 0.05, lc1 = 0.5, lc2 = 0.4, g = 9.81;
    double c2 = cos(q[1]), s2 = sin(q[1]), h = -m2 * l1 * lc2 * s2;
    memset(r, 0, sizeof *r);
    r->D[0] = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I1 + I2;
    r->D[1] = r->D[2] = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2;
    r->D[3] = m2 * lc2 * lc2 + I2;
    cset(r, 0, 1, 0, h); cset(r, 1, 0, 0, h); cset(r, 1, 1, 0, h); cset(r, 0, 0, 1, -h);
    r->g[0] = (m1 * lc1 + m2 * l1) * g * cos(q[0]) + m2 * lc2 * g * cos(q[0] + q[1]);
    r->g[1] = m2 * lc2 * g * cos(q[0] + q[1]);
}

/* planar2-remote: absolute angles, theta2 = q2 - q1.
 * d11 = m1 lc1^2 + m2 l1^2 + I1, d12 = m2 l1 lc2 cos(q2 - q1), d22 = m2 lc2^2 + I2;
 * c112 = -c221 = m2 l1 lc2 sin(q2 - q1), all others 0; phi1 = (m1 lc1 + m2 l1) g c1,
 * phi2 = m2 lc2 g c2 */
static void closed_remote(const double *q, closed2 *r)
{
    const double l1 = 1, m1 = 2, m2 = 1.5, I1 = 0.1, I2 = 0.05, lc1 = 0.5, lc2 = 0.4, g = 9.81;
    double S = m2 * l1 * lc2 * sin(q[1] - q[0]);
    memset(r, 0, sizeof *r);
    r->D[0] = m1 * lc1 * lc1 + m2 * l1 * l1 + I1;
    r->D[1] = r->D[2] = m2 * l1 * lc2 * cos(q[1] - q[0]);
    r->D[3] = m2 * lc2 * lc2 + I2;
    cset(r, 0, 0, 1, S); cset(r, 1, 1, 0, -S);
    r->g[0] = (m1 * lc1 + m2 * l1) * g * cos(q[0]);
    r->g[1] = m2 * lc2 * g * cos(q[1]);
}

/* Spong's five-bar, his link numbers (file links 1, 4 = chain A; 2, 3 = chain B reordered):
 * d11 = m1 lc1^2 + m3 lc3^2 + m4 l1^2 + I1 + I3, d22 = m2 lc2^2 + m3 l2^2 + m4 lc4^2 + I2 + I4,
 * d12 = K cos(q1 - q2), K = m3 l2 lc3 - m4 l1 lc4; c112 = -K sin(q1 - q2) = -c221, others 0;
 * phi1 = g c1 (m1 lc1 + m3 lc3 + m4 l1), phi2 = g c2 (m2 lc2 + m3 l2 - m4 lc4) */
typedef struct { double m1, m2, m3, m4, lc1, lc2, lc3, lc4, I1, I2, I3, I4; } fivebar_par;
static const double fb_l1 = 1, fb_l2 = 0.3;
static const fivebar_par fb_coupled = { 2, 0.5, 0.8, 1.2, 0.5, 0.15, 0.5, 0.45, 0.17, 0.004, 0.07, 0.08 };
static const fivebar_par fb_decoupled = { 2, 0.5, 2, 0.9, 0.5, 0.15, 0.6, 0.4, 0.17, 0.004, 0.07, 0.08 };

static void closed_fivebar(const fivebar_par *p, const double *q, closed2 *r)
{
    const double g = 9.81, l1 = fb_l1, l2 = fb_l2;
    double K = p->m3 * l2 * p->lc3 - p->m4 * l1 * p->lc4, s = sin(q[0] - q[1]);
    memset(r, 0, sizeof *r);
    r->D[0] = p->m1 * p->lc1 * p->lc1 + p->m3 * p->lc3 * p->lc3 + p->m4 * l1 * l1 + p->I1 + p->I3;
    r->D[3] = p->m2 * p->lc2 * p->lc2 + p->m3 * l2 * l2 + p->m4 * p->lc4 * p->lc4 + p->I2 + p->I4;
    r->D[1] = r->D[2] = K * cos(q[0] - q[1]);
    cset(r, 0, 0, 1, -K * s); cset(r, 1, 1, 0, K * s);
    r->g[0] = g * cos(q[0]) * (p->m1 * p->lc1 + p->m3 * p->lc3 + p->m4 * l1);
    r->g[1] = g * cos(q[1]) * (p->m2 * p->lc2 + p->m3 * l2 - p->m4 * p->lc4);
}

/* compare every kernel with a closed form at 25 random states */
static void check_closed2(const char *robot, void (*ref)(const double *, closed2 *),
                          const fivebar_par *fb)
{
    dh_model *m = load(robot);
    assert_int_equal(m->nq, 2);
    dh_dyn *w = dh_dyn_alloc(m);
    assert_non_null(w);
    rng_seed(2);
    for (int it = 0; it < 25; it++) {
        double q[2], qd[2], qdd[2], D[4], c[8], C[4], g[2], tau[2];
        closed2 r;
        rand_q(m, q);
        rand_v(2, 2, qd);
        rand_v(2, 3, qdd);
        if (fb) closed_fivebar(fb, q, &r);
        else ref(q, &r);
        assert_int_equal(dh_mass(m, q, 1, w, D), DH_DYN_OK);
        dh_christoffel(m, q, w, c);
        dh_coriolis(m, q, qd, w, C);
        dh_gravity(m, q, w, g);
        dh_inverse(m, q, qd, qdd, 1, w, tau);
        double sD = maxabs(4, r.D), sg = fmax(1, maxabs(2, r.g));
        for (int i = 0; i < 4; i++) {
            assert_near(D[i], r.D[i], 1e-9 * sD, lab("%s D[%d] it %d", robot, i, it));
            worst_D = fmax(worst_D, fabs(D[i] - r.D[i]) / sD);
        }
        for (int i = 0; i < 8; i++) {
            assert_near(c[i], r.c[i], 1e-8 * sD, lab("%s c[%d] it %d", robot, i, it));
            worst_c = fmax(worst_c, fabs(c[i] - r.c[i]) / sD);
        }
        double tref[2];
        for (int k = 0; k < 2; k++) {
            double Ck[2];
            for (int j = 0; j < 2; j++) {
                Ck[j] = 0;
                for (int i = 0; i < 2; i++) Ck[j] += r.c[(i * 2 + j) * 2 + k] * qd[i];
                assert_near(C[k * 2 + j], Ck[j], 1e-8 * sD * maxabs(2, qd), lab("%s C[%d][%d]", robot, k, j));
            }
            assert_near(g[k], r.g[k], 1e-9 * sg, lab("%s phi[%d] it %d", robot, k, it));
            worst_g = fmax(worst_g, fabs(g[k] - r.g[k]) / sg);
            tref[k] = r.D[2 * k] * qdd[0] + r.D[2 * k + 1] * qdd[1] + Ck[0] * qd[0] + Ck[1] * qd[1] + r.g[k];
        }
        double st = fmax(1, maxabs(2, tref));
        for (int k = 0; k < 2; k++)
            assert_near(tau[k], tref[k], 1e-9 * st, lab("%s tau[%d] it %d", robot, k, it));
    }
    dh_dyn_free(w);
    dh_free(m);
}

static void t_planar2_closed(void **st) { (void)st; check_closed2("planar2", closed_planar2, NULL); }
static void t_remote_closed(void **st) { (void)st; check_closed2("planar2-remote", closed_remote, NULL); }
static void t_fivebar_closed(void **st) { (void)st; check_closed2("fivebar", NULL, &fb_coupled); }
static void t_fivebar_decoupled(void **st)
{
    (void)st;
    check_closed2("fivebar-decoupled", NULL, &fb_decoupled);
    /* the point of the design: D diagonal and constant, all c_ijk zero */
    dh_model *m = load("fivebar-decoupled");
    dh_dyn *w = dh_dyn_alloc(m);
    double q[2] = { 0.3, 1.1 }, D[4], c[8], D0[4], q0[2] = { 0, 0 };
    dh_mass(m, q, 1, w, D);
    dh_mass(m, q0, 1, w, D0);
    dh_christoffel(m, q, w, c);
    assert_near(D[1], 0, 1e-15, "fivebar-decoupled d12");
    assert_near(D[0], D0[0], 1e-15, "fivebar-decoupled d11 constant");
    assert_near(D[3], D0[3], 1e-15, "fivebar-decoupled d22 constant");
    assert_true(maxabs(8, c) < 1e-10);
    dh_dyn_free(w);
    dh_free(m);
}

/* ppp: three orthogonal prismatic axes, D = diag(6, 3, 1), phi = (58.86, 0, 0), C = 0 */
static void t_ppp_closed(void **st)
{
    (void)st;
    dh_model *m = load("ppp");
    dh_dyn *w = dh_dyn_alloc(m);
    rng_seed(3);
    for (int it = 0; it < 10; it++) {
        double q[3], qd[3], D[9], c[27], g[3];
        const double Dr[9] = { 6, 0, 0, 0, 3, 0, 0, 0, 1 }, gr[3] = { 6 * 9.81, 0, 0 };
        rand_q(m, q);
        rand_v(3, 2, qd);
        dh_mass(m, q, 1, w, D);
        dh_christoffel(m, q, w, c);
        dh_gravity(m, q, w, g);
        for (int i = 0; i < 9; i++) assert_near(D[i], Dr[i], 6e-9, lab("ppp D[%d]", i));
        for (int i = 0; i < 27; i++) assert_near(c[i], 0, 6e-8, lab("ppp c[%d]", i));
        for (int i = 0; i < 3; i++) assert_near(g[i], gr[i], 6e-8, lab("ppp phi[%d]", i));
    }
    dh_dyn_free(w);
    dh_free(m);
}

static const char *const dyn_robots[] = {
    "ur5", "puma560", "arm6", "planar2", "planar2-remote", "fivebar", "fivebar-decoupled",
    "ppp", "stanford", "panda", "ur10",
};
#define NROBOTS (sizeof dyn_robots / sizeof dyn_robots[0])

/* run check at `iters` random states of the test's robot (*st, one test per robot); seeds
 * fixed */
typedef void state_check(const dh_model *m, dh_dyn *w, const char *name);
static void each_robot(void **st, uint64_t seed, int iters, state_check *check)
{
    const char *robot = *st;
    size_t r = 0;
    while (r < NROBOTS && dyn_robots[r] != robot) r++;
    dh_model *m = load(robot);
    dh_dyn *w = dh_dyn_alloc(m);
    assert_non_null(w);
    assert_int_equal(dh_dyn_check(m, NULL, 0), DH_DYN_OK);
    rng_seed(seed + r);
    for (int it = 0; it < iters; it++) check(m, w, robot);
    dh_dyn_free(w);
    dh_free(m);
}

/* D symmetric positive definite, rigid and with motor inertia */
static void spd_at(const dh_model *m, dh_dyn *w, const char *name)
{
    int n = m->nq;
    double q[NMAX], D[NMAX * NMAX], ev[NMAX];
    rand_q(m, q);
    for (int rigid = 0; rigid < 2; rigid++) {
        assert_int_equal(dh_mass(m, q, rigid, w, D), DH_DYN_OK);
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) assert_true(D[i * n + j] == D[j * n + i]);
        assert_int_equal(dhe_sym_eig(n, D, ev), 0);   /* n <= NMAX = DHE_SMALL */
        if (!(ev[0] > 0)) print_error("%s: min eigenvalue %g\n", name, ev[0]);
        assert_true(ev[0] > 0);
    }
}
static void t_spd(void **st) { each_robot(st, 10, 25, spd_at); }

/* 5-point stencil of the whole D along direction u: independent of dhd_mass's bookkeeping */
static void dir_deriv(const dh_model *m, dh_dyn *w, const double *q, const double *u, double h,
                      double *out)
{
    int n = m->nq;
    double qp[NMAX], a[NMAX * NMAX], b[NMAX * NMAX];
    for (int i = 0; i < n * n; i++) out[i] = 0;
    for (int j = 1; j <= 2; j++) {
        for (int i = 0; i < n; i++) qp[i] = q[i] + j * h * u[i];
        dh_mass(m, qp, 1, w, a);
        for (int i = 0; i < n; i++) qp[i] = q[i] - j * h * u[i];
        dh_mass(m, qp, 1, w, b);
        for (int i = 0; i < n * n; i++) out[i] += (j == 1 ? 8 : -1) * (a[i] - b[i]);
    }
    for (int i = 0; i < n * n; i++) out[i] /= 12 * h;
}

/* dD/dq_k against a plain stencil of the full D (checks the skipped and cancelled links and
 * the moved frames), and Ddot - 2C skew-symmetric with Ddot the derivative of D along qd */
static void skew_at(const dh_model *m, dh_dyn *w, const char *name)
{
    int n = m->nq;
    double q[NMAX], qd[NMAX], D[NMAX * NMAX], dD[NMAX * NMAX * NMAX], ref[NMAX * NMAX];
    double Dd[NMAX * NMAX], C[NMAX * NMAX], e[NMAX] = { 0 };
    rand_q(m, q);
    rand_v(n, 2, qd);
    dh_mass(m, q, 1, w, D);
    double sD = maxabs(n * n, D), sv = maxabs(n, qd);
    dhd_mass(m, q, 1, w, dD);
    for (int k = 0; k < n; k++) {
        e[k] = 1;
        dir_deriv(m, w, q, e, 1.0 / 1024, ref);
        e[k] = 0;
        for (int i = 0; i < n * n; i++)
            assert_near(dD[k * n * n + i], ref[i], 1e-9 * sD, lab("%s dD[%d][%d]", name, k, i));
    }
    dir_deriv(m, w, q, qd, 1.0 / 1024 / sv, Dd);
    dh_coriolis(m, q, qd, w, C);
    for (int i = 0; i < n; i++)
        for (int j = 0; j <= i; j++) {
            double nij = Dd[i * n + j] - 2 * C[i * n + j], nji = Dd[j * n + i] - 2 * C[j * n + i];
            assert_near(nij + nji, 0, 1e-8 * sD * sv, lab("%s (Ddot-2C) sym part [%d][%d]", name, i, j));
        }
}
static void t_dD_and_skew(void **st) { each_robot(st, 20, 10, skew_at); }

/* dh_coriolis contracts with qd as it goes; it must equal sum_i c_ijk qd_i of the symbols */
static void contract_at(const dh_model *m, dh_dyn *w, const char *name)
{
    int n = m->nq;
    double q[NMAX], qd[NMAX], D[NMAX * NMAX], c[NMAX * NMAX * NMAX], C[NMAX * NMAX];
    rand_q(m, q);
    rand_v(n, 2, qd);
    dh_mass(m, q, 1, w, D);
    dh_christoffel(m, q, w, c);
    dh_coriolis(m, q, qd, w, C);
    double s = maxabs(n * n, D) * maxabs(n, qd);
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++) {
            double ref = 0;
            for (int i = 0; i < n; i++) ref += c[(i * n + j) * n + k] * qd[i];
            assert_near(C[k * n + j], ref, 1e-12 * s, lab("%s C[%d][%d] vs sum_i c_ijk qd_i", name, k, j));
        }
}
static void t_coriolis_contraction(void **st) { each_robot(st, 60, 10, contract_at); }

/* tau from dh_inverse fed to dh_forward gives qdd back, with and without drives */
static void roundtrip_at(const dh_model *m, dh_dyn *w, const char *name)
{
    int n = m->nq;
    double q[NMAX], qd[NMAX], qdd[NMAX], tau[NMAX], back[NMAX];
    rand_q(m, q);
    rand_v(n, 2, qd);
    rand_v(n, 3, qdd);
    for (int rigid = 0; rigid < 2; rigid++) {
        dh_inverse(m, q, qd, qdd, rigid, w, tau);
        assert_int_equal(dh_forward(m, q, qd, tau, rigid, w, back), DH_DYN_OK);
        for (int k = 0; k < n; k++)
            assert_near(back[k], qdd[k], 1e-8 * fmax(1, maxabs(n, qdd)), lab("%s qdd[%d] rigid %d", name, k, rigid));
    }
}
static void t_inverse_forward(void **st) { each_robot(st, 30, 10, roundtrip_at); }

/* the two tau paths: newton-euler (exact, through the coupling) and D qdd + C qd + phi from
 * the numeric derivatives, with and without drives; 1e-9 relative to the largest entry */
static double worst_tau;
static void rnea_lagrange_at(const dh_model *m, dh_dyn *w, const char *name)
{
    int n = m->nq;
    double q[NMAX], qd[NMAX], qdd[NMAX], tr[NMAX], tl[NMAX], ti[NMAX];
    rand_q(m, q);
    rand_v(n, 2, qd);
    rand_v(n, 3, qdd);
    for (int rigid = 0; rigid < 2; rigid++) {
        dh_inverse_rnea(m, q, qd, qdd, rigid, w, tr);
        dh_inverse_lagrange(m, q, qd, qdd, rigid, w, tl);
        dh_inverse(m, q, qd, qdd, rigid, w, ti);
        double s = maxabs(n, tl);
        for (int k = 0; k < n; k++) {
            assert_near(tr[k], tl[k], 1e-9 * s, lab("%s tau rnea vs lagrange [%d] rigid %d", name, k, rigid));
            assert_true(ti[k] == tr[k]);
            worst_tau = fmax(worst_tau, fabs(tr[k] - tl[k]) / s);
        }
    }
}
static void t_rnea_lagrange(void **st)
{
    each_robot(st, 50, 25, rnea_lagrange_at);
}

/* phi by differentiating V equals J_vc^T (-m g) */
static void gravity_at(const dh_model *m, dh_dyn *w, const char *name)
{
    int n = m->nq;
    double q[NMAX], g[NMAX], ge[NMAX];
    rand_q(m, q);
    dh_gravity(m, q, w, g);
    dh_gravity_exact(m, q, w, ge);
    for (int k = 0; k < n; k++)
        assert_near(g[k], ge[k], 1e-9 * fmax(1, maxabs(n, ge)), lab("%s phi[%d]", name, k));
}
static void t_gravity_exact(void **st) { each_robot(st, 40, 25, gravity_at); }

/* Puma 560: the toolbox's golden gravity torques at qn, and its rne (Robotics Toolbox for
 * Python 1.5.0, Puma560().rne, C implementation) with and without motor inertia and friction */
static void t_puma_golden(void **st)
{
    (void)st;
    dh_model *m = load("puma560");
    dh_dyn *w = dh_dyn_alloc(m);
    int qn = dh_config_find(m, "qn");
    assert_true(qn >= 0);
    const double *q = m->config_q + 6 * qn, gold[6] = { 0, 31.6399, 6.0351, 0, 0.0283, 0 };
    double g[6], ge[6];
    dh_gravity(m, q, w, g);
    dh_gravity_exact(m, q, w, ge);
    for (int k = 0; k < 6; k++) {
        assert_near(g[k], gold[k], 5e-5, lab("puma qn phi[%d]", k));
        assert_near(ge[k], gold[k], 5e-5, lab("puma qn phi exact[%d]", k));
    }
    static const double state[2][18] = {
        { 0.1, 0.7, -0.4, 0.3, 0.9, -0.2, 0.5, -0.3, 0.2, -0.8, 0.4, 0.0, 0.3, 0.1, -0.2, 0.5, 0.0, 0.7 },
        { -1.2, 0.3, 2.1, -0.6, -0.5, 1.4, -0.7, 0.9, -1.1, 0.25, -0.6, 0.8, -0.4, 0.6, 0.2, -0.9, 1.3, -0.5 },
    };
    static const double full[2][6] = {
        { 28.730445821561737, 15.394503908480116, 5.419599798261505, -1.5161458454507666,
          0.8105320883350462, 0.1358945719320642 },
        { -32.748345520127216, 53.58924417518749, -16.16876058235664, 0.7870989186778214,
          -1.0993373023615252, 0.379241201423713 },
    };
    static const double rigid[2][6] = {
        { 8.6294144699373487e-01, 2.5665948016527615e+01, -2.3503423334253353e+00,
          2.7901852451150482e-03, -2.6388100039113720e-02, 4.9417964464184939e-05 },
        { -1.1376297951048595e+00, 3.0062483490544988e+01, -6.2665051593348204e+00,
          4.2914947648455401e-03, -2.2002168954385039e-02, -6.1708360847064007e-05 },
    };
    for (int s = 0; s < 2; s++) {
        double tau[6];
        dh_inverse(m, state[s], state[s] + 6, state[s] + 12, 0, w, tau);
        for (int k = 0; k < 6; k++)
            assert_near(tau[k], full[s][k], 1e-9 * maxabs(6, full[s]), lab("puma rne friction tau[%d] state %d", k, s));
        dh_inverse(m, state[s], state[s] + 6, state[s] + 12, 1, w, tau);
        for (int k = 0; k < 6; k++)
            assert_near(tau[k], rigid[s][k], 1e-9 * maxabs(6, rigid[s]), lab("puma rne rigid tau[%d] state %d", k, s));
    }
    dh_dyn_free(w);
    dh_free(m);
}

/* friction: viscous G^2 B qd, Coulomb |G| Tc+- by the sign of qd, none at rest */
static void t_friction(void **st)
{
    (void)st;
    dh_model *m = load("puma560");
    double qd[6] = { 1, -1, 0, 0.5, -0.5, 0 }, f[6];
    dh_friction(m, qd, f);
    assert_near(f[0], 62.6111 * 62.6111 * 1.48e-3 + 62.6111 * 0.395, 1e-12, "puma f1");
    assert_near(f[1], -107.815 * 107.815 * 8.17e-4 - 107.815 * 0.071, 1e-12, "puma f2");
    assert_near(f[2], 0, 0, "puma f3 at rest");
    assert_near(f[4], -71.923 * 71.923 * 8.26e-5 * 0.5 - 71.923 * 0.0145, 1e-12, "puma f5");
    dh_free(m);
}

/* unforced frictionless planar2 swinging for 10 s under RK4: max |E(t) - E(0)| over the run.
 * the drift is RK4's truncation (it falls ~16x when dt halves: order 4), not the numeric
 * derivatives (their force error ~1e-11 N m would add < 1e-9 J over 10 s).
 * measured: 3.9e-7 J at dt = 1e-3, 5.2e-6 J at dt = 2e-3, for E0 = -3.09 J (T0 2.24, V0 -5.33) */
static double swing(const dh_model *m, dh_dyn *w, double dt)
{
    double q[2] = { -0.4, 1.2 }, qd[2] = { 1.5, -2.0 }, E0 = dh_energy(m, q, qd, 1, w, NULL, NULL);
    double drift = 0;
    int steps = (int)lround(10 / dt);
    for (int s = 0; s < steps; s++) {
        assert_int_equal(dh_sim_step(m, q, qd, NULL, dt, 1, w), DH_DYN_OK);
        double E = dh_energy(m, q, qd, 1, w, NULL, NULL);
        if (fabs(E - E0) > drift) drift = fabs(E - E0);
    }
    return drift;
}

static void t_energy(void **st)
{
    (void)st;
    dh_model *m = load("planar2");
    dh_dyn *w = dh_dyn_alloc(m);
    double d1 = swing(m, w, 1e-3), d2 = swing(m, w, 2e-3);
    print_message("# planar2 RK4 over 10 s: max |E - E0| = %.3g J at dt 1e-3, %.3g J at dt 2e-3 (ratio %.3g)\n",
                  d1, d2, d2 / d1);
    assert_near(d1, 0, 1e-6, "planar2 energy drift over 10 s, dt 1e-3");
    assert_true(d2 / d1 > 10);
    /* order >= 4 on the state too: halving dt cuts the error at t = 1 s by about 16 */
    double err[2];
    for (int h = 0; h < 2; h++) {
        double dtt = h ? 0.01 : 0.02, qq[2] = { -0.4, 1.2 }, vv[2] = { 1.5, -2.0 };
        int steps = h ? 100 : 50;
        for (int s = 0; s < steps; s++) dh_sim_step(m, qq, vv, NULL, dtt, 1, w);
        double qr[2] = { -0.4, 1.2 }, vr[2] = { 1.5, -2.0 };
        for (int s = 0; s < 2000; s++) dh_sim_step(m, qr, vr, NULL, 5e-4, 1, w);
        err[h] = fabs(qq[0] - qr[0]) + fabs(qq[1] - qr[1]);
    }
    print_message("# RK4 state error at t = 1 s: dt 0.02 %.3g, dt 0.01 %.3g, ratio %.3g\n", err[0], err[1], err[0] / err[1]);
    assert_true(err[0] / err[1] > 12);
    dh_dyn_free(w);
    dh_free(m);
}

/* missing inertial data is named, and a singular D is an error value, not a crash */
static void t_nodata(void **st)
{
    (void)st;
    char msg[256];
    dh_model *m = load("ur5-seed");
    assert_int_equal(dh_dyn_check(m, msg, sizeof msg), DH_DYN_NODATA);
    assert_non_null(strstr(msg, "no inertial data"));
    dh_free(m);

    static const char txt[] =
        "robot half\nconvention standard\ngravity 0 -9.81 0\n"
        "link 0 1 0 q1\nlink 0 0.8 0 q2\nbody 1 2 -0.5 0 0 0 0 0.1 0 0 0\n";
    dh_diag dg;
    m = dh_load_buffer("half", txt, sizeof txt - 1, &dg);
    if (!m) print_error("%s:%d:%d: %s\n", dg.file, dg.line, dg.col, dg.msg);
    assert_non_null(m);
    assert_int_equal(dh_dyn_check(m, msg, sizeof msg), DH_DYN_NODATA);
    assert_non_null(strstr(msg, "q2"));
    assert_null(strstr(msg, "q1"));
    dh_dyn *w = dh_dyn_alloc(m);
    double q[2] = { 0.1, 0.2 }, qd[2] = { 0, 0 }, qdd[2];
    assert_int_equal(dh_forward(m, q, qd, NULL, 1, w, qdd), DH_DYN_SINGULAR);
    double qn[2] = { NAN, 0.2 }, D[4];
    assert_int_equal(dh_mass(m, qn, 1, w, D), DH_DYN_NONFINITE);
    dh_dyn_free(w);
    dh_free(m);
}

/* forward dynamics on a planar arm whose masses and inertias are all scaled by s: at rest and
 * without torque D qdd = -phi, both linear in s, so qdd does not depend on s, down to tiny
 * normal numbers. when every entry of D is subnormal (s = 1e-310, 1e-320) the LDLT has no
 * pivot left (Eigen's solve took such rows as zero: qdd = 0, exit 0) and D is singular, for
 * fd and for a sim step; so is D at s = 1e-307, normal entries whose second pivot falls
 * below the smallest normal double */
static void t_forward_subnormal(void **st)
{
    (void)st;
    double ref[2] = { 0, 0 };
    static const double scales[] = { 1, 1e-300, 1e-307, 1e-310, 1e-320 };
    for (size_t t = 0; t < sizeof scales / sizeof scales[0]; t++) {
        char txt[512];
        int len = snprintf(txt, sizeof txt,
                           "robot scaled\nconvention standard\ngravity 0 -9.81 0\n"
                           "link 0 1 0 q1\nlink 0 0.8 0 q2\n"
                           "body 1 %.17g -0.5 0 0 0 0 %.17g 0 0 0\nbody 2 %.17g -0.4 0 0 0 0 %.17g 0 0 0\n",
                           2 * scales[t], 0.1 * scales[t], 1.5 * scales[t], 0.05 * scales[t]);
        dh_diag dg;
        dh_model *m = dh_load_buffer("scaled", txt, (size_t)len, &dg);
        if (!m) print_error("%s:%d:%d: %s\n", dg.file, dg.line, dg.col, dg.msg);
        assert_non_null(m);
        dh_dyn *w = dh_dyn_alloc(m);
        double q[2] = { 0.3, -0.7 }, qd[2] = { 0, 0 }, qdd[2] = { 7, 7 }, D[4];
        assert_int_equal(dh_mass(m, q, 1, w, D), DH_DYN_OK);
        int subnormal = 1;
        for (int i = 0; i < 4; i++) subnormal &= fabs(D[i]) < DBL_MIN;
        assert_int_equal(subnormal, scales[t] < 1e-308);
        int rc = dh_forward(m, q, qd, NULL, 1, w, qdd);
        if (scales[t] < 1e-306) {
            assert_int_equal(rc, DH_DYN_SINGULAR);
            double q0[2] = { q[0], q[1] }, v0[2] = { qd[0], qd[1] };
            assert_int_equal(dh_sim_step(m, q, qd, NULL, 1e-3, 1, w), DH_DYN_SINGULAR);
            assert_true(q[0] == q0[0] && q[1] == q0[1] && qd[0] == v0[0] && qd[1] == v0[1]);
        } else {
            assert_int_equal(rc, DH_DYN_OK);
            if (t == 0) { ref[0] = qdd[0]; ref[1] = qdd[1]; assert_true(fabs(ref[0]) > 1); }
            for (int i = 0; i < 2; i++) assert_near(qdd[i], ref[i], 1e-12 * fabs(ref[i]), "qdd at scale s");
        }
        dh_dyn_free(w);
        dh_free(m);
    }
}

/* ---- the O(n^2) C and the O(n) forward dynamics against the paths they replace ---- */

/* dh_forward_aba against dh_forward_ldlt (D, newton-euler, LDLT), rigid and with drives:
 * 1e-10 relative to max |qdd|; with a coupling that the articulated-body path cannot take
 * (fivebar) it is the LDLT itself, bit for bit */
static double worst_aba;
static void aba_at(const dh_model *m, dh_dyn *w, const char *name)
{
    int n = m->nq;
    double q[NMAX], qd[NMAX], tau[NMAX], a[NMAX], b[NMAX];
    rand_q(m, q);
    rand_v(n, 2, qd);
    rand_v(n, 20, tau);
    for (int rigid = 0; rigid < 2; rigid++) {
        assert_int_equal(dh_forward_ldlt(m, q, qd, tau, rigid, w, a), DH_DYN_OK);
        assert_int_equal(dh_forward_aba(m, q, qd, tau, rigid, w, b), DH_DYN_OK);
        double s = maxabs(n, a);
        for (int k = 0; k < n; k++) {
            assert_near(b[k], a[k], 1e-10 * s, lab("%s qdd[%d] aba vs ldlt (rigid %d)", name, k, rigid));
            if (fabs(b[k] - a[k]) / s > worst_aba) worst_aba = fabs(b[k] - a[k]) / s;
        }
        if (!strncmp(name, "fivebar", 7) && strcmp(name, "fivebar-decoupled"))
            for (int k = 0; k < n; k++) assert_true(a[k] == b[k]);
    }
}
static void t_aba_ldlt(void **st) { each_robot(st, 80, 20, aba_at); }

/* dh_dyn_terms (dyn's one pass) gives the bits of dh_mass, dh_coriolis and dh_gravity */
static void terms_match(const dh_model *m, dh_dyn *w, const double *q, const double *qd, const char *name)
{
    enum { NB = 50 };
    int n = m->nq;
    static double D1[NB * NB], C1[NB * NB], g1[NB], D2[NB * NB], C2[NB * NB], g2[NB];
    char what[160];
    snprintf(what, sizeof what, "%s", name);
    for (int rigid = 0; rigid < 2; rigid++) {
        assert_int_equal(dh_mass(m, q, rigid, w, D1), DH_DYN_OK);
        dh_coriolis(m, q, qd, w, C1);
        dh_gravity(m, q, w, g1);
        assert_int_equal(dh_dyn_terms(m, q, qd, rigid, w, D2, C2, g2), DH_DYN_OK);
        if (memcmp(D1, D2, sizeof(double) * n * n) || memcmp(C1, C2, sizeof(double) * n * n) ||
            memcmp(g1, g2, sizeof(double) * n))
            fail_msg("%s: dh_dyn_terms differs from dh_mass, dh_coriolis, dh_gravity (rigid %d)", what, rigid);
    }
    double qn[NB];
    memcpy(qn, q, sizeof(double) * n);
    qn[0] = NAN;
    assert_int_equal(dh_dyn_terms(m, qn, qd, 1, w, D2, C2, g2), DH_DYN_NONFINITE);
}
static void terms_at(const dh_model *m, dh_dyn *w, const char *name)
{
    double q[NMAX], qd[NMAX];
    rand_q(m, q);
    rand_v(m->nq, 2, qd);
    terms_match(m, w, q, qd, name);
}
static void t_dyn_terms(void **st) { each_robot(st, 90, 5, terms_at); }

/* a random serial chain of n links: revolute and prismatic, standard or modified DH, a few
 * constant links between, bodies on most links, drives on some coordinates */
static dh_model *random_chain(int n, int modified, int len_max, char *txt)
{
    int len = snprintf(txt, (size_t)len_max, "robot rnd%d\nconvention %s\nangles deg\ngravity %.3f %.3f -9.81\n",
                       n, modified ? "modified" : "standard", urand(-2, 2), urand(-2, 2));
    static const double alphas[5] = { 90, -90, 0, 90, 30 };
    int nb = 0, pri[64] = { 0 }, link_of[64];
    for (int k = 0, l = 0; k < n; l++) {
        double d = urand(0, 0.3), a = urand(0.05, 0.5), al = alphas[(int)urand(0, 4.999)];
        if (urand(0, 1) < 0.1) {    /* a constant link */
            len += snprintf(txt + len, (size_t)(len_max - len), "link %.6f %.6f %g %.3f\n", d, a, al, urand(-90, 90));
            continue;
        }
        pri[k] = urand(0, 1) < 0.2;
        link_of[k] = l + 1;
        if (pri[k]) len += snprintf(txt + len, (size_t)(len_max - len), "link %.4f + q%d %.6f %g %.3f\n", d, k + 1, a, al, urand(-90, 90));
        else len += snprintf(txt + len, (size_t)(len_max - len), "link %.6f %.6f %g q%d\n", d, a, al, k + 1);
        k++;
        nb = l + 1;
    }
    for (int l = 1; l <= nb; l++) {
        if (urand(0, 1) < 0.15 && l != link_of[n - 1]) continue;    /* a massless link */
        len += snprintf(txt + len, (size_t)(len_max - len), "body %d %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n",
                        l, urand(0.5, 5), urand(-0.05, 0.05), urand(-0.05, 0.05), urand(-0.05, 0.05),
                        urand(0.01, 0.06), urand(0.01, 0.06), urand(0.01, 0.06), urand(-0.001, 0.001),
                        urand(-0.001, 0.001), urand(-0.001, 0.001));
    }
    for (int k = 0; k < n; k++)
        if (urand(0, 1) < 0.5)
            len += snprintf(txt + len, (size_t)(len_max - len), "drive q%d jm %.3e g %.3f b %.3e tc %.3f %.3f\n", k + 1,
                            urand(1e-5, 1e-3), urand(-100, 100), urand(0, 1e-3), urand(0, 0.3), urand(-0.3, 0));
    assert_true(len < len_max);
    dh_diag dg;
    dh_model *m = dh_load_buffer("random chain", txt, (size_t)len, &dg);
    if (!m) print_error("%s:%d:%d: %s\n%s", dg.file, dg.line, dg.col, dg.msg, txt);
    assert_non_null(m);
    assert_int_equal(m->nq, n);
    return m;
}

/* random chains up to n = 50: the articulated-body qdd against the LDLT's (1e-10 relative)
 * and against the qdd that dh_inverse's tau came from; the O(n^2) C against the Christoffel
 * symbols' sum_i c_ijk qd_i (1e-12 relative to max|D| max|qd|, as on the shipped robots);
 * the symbols bit for bit the plain sums of dhd_mass's derivatives */
static void t_random_chains(void **st)
{
    (void)st;
    static const int sizes[] = { 2, 3, 5, 8, 13, 21, 34, 50 };
    enum { NB = 50, TXT = 16384 };
    char *txt = malloc(TXT);
    double *c = malloc(sizeof(double) * NB * NB * NB), *C = malloc(sizeof(double) * NB * NB);
    double *D = malloc(sizeof(double) * NB * NB), *dD = malloc(sizeof(double) * NB * NB * NB);
    double q[NB], qd[NB], qdd[NB], tau[NB], a[NB], b[NB];
    assert_true(txt && c && C && D && dD);
    rng_seed(16);
    double worst_c_rel = 0, worst_q = 0;
    for (size_t t = 0; t < 2 * sizeof sizes / sizeof sizes[0]; t++) {
        int n = sizes[t / 2];
        dh_model *m = random_chain(n, (int)(t & 1), TXT, txt);
        dh_dyn *w = dh_dyn_alloc(m);
        assert_non_null(w);
        assert_int_equal(dh_dyn_check(m, NULL, 0), DH_DYN_OK);
        for (int it = 0; it < 4; it++) {
            rand_q(m, q);
            rand_v(n, 2, qd);
            rand_v(n, 3, qdd);
            for (int rigid = 0; rigid < 2; rigid++) {
                dh_inverse(m, q, qd, qdd, rigid, w, tau);
                assert_int_equal(dh_forward_ldlt(m, q, qd, tau, rigid, w, a), DH_DYN_OK);
                assert_int_equal(dh_forward_aba(m, q, qd, tau, rigid, w, b), DH_DYN_OK);
                assert_int_equal(dh_forward(m, q, qd, tau, rigid, w, a), DH_DYN_OK);
                double s = maxabs(n, a);
                for (int k = 0; k < n; k++) {
                    assert_near(b[k], a[k], 1e-10 * s, lab("rnd%d qdd[%d] aba vs ldlt", n, k));
                    assert_near(b[k], qdd[k], 1e-9 * maxabs(n, qdd), lab("rnd%d qdd[%d] aba vs the state", n, k));
                    if (fabs(b[k] - a[k]) / s > worst_q) worst_q = fabs(b[k] - a[k]) / s;
                }
            }
            dh_mass(m, q, 1, w, D);
            dh_christoffel(m, q, w, c);
            /* the symbols skip the structural zeros of dD: the same bits as the plain sums */
            size_t nn = (size_t)n * n;
            dhd_mass(m, q, 1, w, dD);
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++)
                    for (int k = 0; k < n; k++) {
                        double v = 0.5 * (dD[i * nn + k * n + j] + dD[j * nn + k * n + i] - dD[k * nn + i * n + j]);
                        if (memcmp(&v, &c[(i * n + j) * n + k], sizeof v))
                            fail_msg("rnd%d c[%d][%d][%d] = %a, the sum %a", n, i, j, k, c[(i * n + j) * n + k], v);
                    }
            dh_coriolis(m, q, qd, w, C);
            terms_match(m, w, q, qd, lab("rnd%d", n));
            double sc = maxabs(n * n, D) * maxabs(n, qd);
            for (int k = 0; k < n; k++)
                for (int j = 0; j < n; j++) {
                    double ref = 0;
                    for (int i = 0; i < n; i++) ref += c[((size_t)i * n + j) * n + k] * qd[i];
                    assert_near(C[k * n + j], ref, 1e-12 * sc, lab("rnd%d C[%d][%d] vs sum_i c_ijk qd_i", n, k, j));
                    if (fabs(C[k * n + j] - ref) / sc > worst_c_rel) worst_c_rel = fabs(C[k * n + j] - ref) / sc;
                }
        }
        dh_dyn_free(w);
        dh_free(m);
    }
    printf("# random chains n <= 50: qdd aba vs ldlt %.3g (of max|qdd|), C vs Christoffel %.3g (of max|D| max|qd|)\n",
           worst_q, worst_c_rel);
    free(txt); free(c); free(C); free(D); free(dD);
}

/* not a test (the closed-form tests assert each entry): a TAP comment after the run */
static void report_closed(void)
{
    printf("# closed forms, worst |error| / max|D|: D %.3g, c_ijk %.3g; phi / max|phi| %.3g\n",
           worst_D, worst_c, worst_g);
    printf("# tau newton-euler vs lagrangian, worst |difference| / max|tau|: %.3g\n", worst_tau);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(t_planar2_closed),
        cmocka_unit_test(t_remote_closed),
        cmocka_unit_test(t_fivebar_closed),
        cmocka_unit_test(t_fivebar_decoupled),
        cmocka_unit_test(t_ppp_closed),
        cmocka_unit_test(t_forward_subnormal),
        cmocka_unit_test(t_puma_golden),
        cmocka_unit_test(t_friction),
        cmocka_unit_test(t_energy),
        cmocka_unit_test(t_nodata),
        cmocka_unit_test(t_random_chains),
    };
    /* the identities, one test per robot */
    struct CMUnitTest each[8 * NROBOTS];
    int n = 0;
    test_each_robot(each, &n, "t_spd", t_spd, dyn_robots, NROBOTS);
    test_each_robot(each, &n, "t_dD_and_skew", t_dD_and_skew, dyn_robots, NROBOTS);
    test_each_robot(each, &n, "t_coriolis_contraction", t_coriolis_contraction, dyn_robots, NROBOTS);
    test_each_robot(each, &n, "t_inverse_forward", t_inverse_forward, dyn_robots, NROBOTS);
    test_each_robot(each, &n, "t_rnea_lagrange", t_rnea_lagrange, dyn_robots, NROBOTS);
    test_each_robot(each, &n, "t_gravity_exact", t_gravity_exact, dyn_robots, NROBOTS);
    test_each_robot(each, &n, "t_aba_ldlt", t_aba_ldlt, dyn_robots, NROBOTS);
    test_each_robot(each, &n, "t_dyn_terms", t_dyn_terms, dyn_robots, NROBOTS);
    int rc = cmocka_run_group_tests_name("dyn", tests, NULL, NULL);
    rc |= test_run_group("dyn per robot", each, n);
    report_closed();
    printf("# shipped robots: qdd aba vs ldlt, worst |difference| / max|qdd|: %.3g\n", worst_aba);
    return rc;
}
