/* test_regress.c - the regressor against both inverse-dynamics paths of dyn.c (newton-euler
 * and the lagrangian D qdd + C qd + phi) on every shipped robot with inertia, and the
 * trajectory profiles' boundary conditions and derivatives.  fixed seeds; run from the
 * repo root (robots/ relative). */
#include <dirent.h>
#include <string.h>
#include <stdlib.h>

#include "check.h"
#include "dyn.h"
#include "model.h"
#include "regress.h"
#include "traj.h"

/* max |Y pi - tau| over random states, relative to the size of the record's terms
 * max_i sum_k |Y_ik pi_k| (>= max |tau|), for one path */
static double regress_error(const dh_model *m, int rigid, int lagrange, unsigned long long seed)
{
    int n = m->nq;
    dh_reg *r = dh_reg_alloc(m, rigid);
    dh_dyn *w = dh_dyn_alloc(m);
    assert_non_null(r);
    assert_non_null(w);
    int p = dh_reg_count(r);
    double *Y = malloc(sizeof(double) * n * p), *pi = malloc(sizeof(double) * p);
    double q[DH_MAX_Q], qd[DH_MAX_Q], qdd[DH_MAX_Q], tau[DH_MAX_Q];
    dh_reg_params(m, r, pi);
    double worst = 0;
    for (int s = 0; s < 20; s++) {
        for (int k = 0; k < n; k++) {
            q[k] = 4 * test_rand(&seed) - 2;
            qd[k] = 4 * test_rand(&seed) - 2;
            qdd[k] = 10 * test_rand(&seed) - 5;
        }
        if (s == 0) qd[0] = 0;      /* at rest: no coulomb term */
        dh_regressor(m, r, q, qd, qdd, Y);
        if (lagrange) dh_inverse_lagrange(m, q, qd, qdd, rigid, w, tau);
        else dh_inverse_rnea(m, q, qd, qdd, rigid, w, tau);
        double big = 0, err = 0;
        for (int i = 0; i < n; i++) {
            double y = 0, terms = 0;
            for (int k = 0; k < p; k++) { y += Y[i * p + k] * pi[k]; terms += fabs(Y[i * p + k] * pi[k]); }
            /* the scale: the terms' sizes (a torque near 0 is a cancellation of large ones) */
            big = fmax(big, fmax(fabs(tau[i]), terms));
            err = fmax(err, fabs(y - tau[i]));
        }
        worst = fmax(worst, err / fmax(big, 1e-300));
    }
    free(Y); free(pi);
    dh_reg_free(r);
    dh_dyn_free(w);
    return worst;
}

static void test_every_robot(void **state)
{
    (void)state;
    DIR *d = opendir("robots");
    assert_non_null(d);
    struct dirent *e;
    int checked = 0;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 4 || strcmp(e->d_name + len - 3, ".dh")) continue;
        char path[512];
        snprintf(path, sizeof path, "robots/%s", e->d_name);
        dh_diag dg;
        dh_model *m = dh_load(path, &dg);
        assert_non_null(m);
        if (m->has_dynamics) {
            for (int rigid = 0; rigid < 2; rigid++) {
                double ne = regress_error(m, rigid, 0, 7), lg = regress_error(m, rigid, 1, 7);
                printf("# %-22s rigid %d: |Y pi - tau| / terms: newton-euler %.2g, lagrange %.2g\n", e->d_name, rigid, ne, lg);
                /* measured: newton-euler <= 5e-16, lagrange (numeric derivatives of D) <= 6e-13 */
                if (ne > 1e-12 || lg > 1e-12) fail_msg("%s: regressor off (%g, %g)", path, ne, lg);
            }
            checked++;
        }
        dh_free(m);
    }
    closedir(d);
    assert_true(checked >= 8);
}

/* profiles: the points exactly, rest at both ends, qd and qdd central differences of q */
static void test_profiles(void **state)
{
    (void)state;
    double pts[3 * 2] = { 0.1, -0.5, 1.2, 0.4, 2.0, -0.3 }, vel[6];
    for (int prof = 0; prof < 3; prof++) {
        dh_traj t;
        dh_traj_points(&t, 2, prof, pts, 3, 2.0, vel);
        double q[2], qd[2], qdd[2];
        for (int k = 0; k < 3; k++) {
            dh_traj_at(&t, k * 1.0, q, qd, qdd);
            for (int j = 0; j < 2; j++) {
                assert_true(q[j] == pts[2 * k + j]);
                if (k == 0 || k == 2) assert_true(qd[j] == 0);
                if (prof == DH_QUINTIC) assert_true(qdd[j] == 0);
            }
        }
        /* via point velocity: the mean slope where both segments go one way (q1: up, up) */
        dh_traj_at(&t, 1.0, q, qd, qdd);
        assert_close(qd[0], prof == DH_TRAPEZOID ? 0 : 0.5 * (1.1 + 0.8), 0, 1e-15);
        assert_true(prof == DH_TRAPEZOID || qd[1] == 0);
        /* continuity of q and qd across the via point, and derivatives */
        double h = 1e-5, a[2], ad[2], add[2], b[2], bd[2], bdd[2];
        for (double tm = 0.013; tm < 2; tm += 0.0631) {
            dh_traj_at(&t, tm + h, a, ad, add);
            dh_traj_at(&t, tm - h, b, bd, bdd);
            dh_traj_at(&t, tm, q, qd, qdd);
            for (int j = 0; j < 2; j++) {
                assert_close((a[j] - b[j]) / (2 * h), qd[j], 1e-8, 1e-8);
                /* the trapezoid's acceleration jumps at its blends: skip samples near them */
                double s = fmod(tm, 1.0);
                if (prof == DH_TRAPEZOID && (fabs(s - 1.0 / 3) < 2 * h || fabs(s - 2.0 / 3) < 2 * h)) continue;
                assert_close((ad[j] - bd[j]) / (2 * h), qdd[j], 1e-6, 1e-7);
            }
        }
        dh_traj_at(&t, 1.0 - 1e-12, a, ad, add);
        dh_traj_at(&t, 1.0 + 1e-12, b, bd, bdd);
        for (int j = 0; j < 2; j++) {
            assert_close(a[j], b[j], 1e-10, 0);
            assert_close(ad[j], bd[j], 1e-9, 0);
        }
    }
}

/* fourier: inside the limits and the rates, derivatives by differences */
static void test_fourier(void **state)
{
    (void)state;
    dh_diag dg;
    dh_model *m = dh_load("robots/panda.dh", &dg);
    assert_non_null(m);
    int n = m->nq, H = 5;
    double c[7], a[7 * 5], b[7 * 5], q[7], qd[7], qdd[7], x[7], xd[7], xdd[7], y[7], yd[7], ydd[7];
    dh_traj t;
    dh_traj_fourier(&t, m, H, 8.0, 3, c, a, b);
    double h = 1e-5;
    for (int i = 0; i <= 4000; i++) {
        double tm = 8.0 * i / 4000;
        dh_traj_at(&t, tm, q, qd, qdd);
        dh_traj_at(&t, tm + h, x, xd, xdd);
        dh_traj_at(&t, tm - h, y, yd, ydd);
        for (int j = 0; j < n; j++) {
            assert_true(q[j] >= m->q_lo[j] && q[j] <= m->q_hi[j]);
            assert_true(fabs(qd[j]) <= DH_FOURIER_VMAX_R * 1.01);
            assert_true(fabs(qdd[j]) <= DH_FOURIER_AMAX_R * 1.01);
            assert_close((x[j] - y[j]) / (2 * h), qd[j], 1e-8, 1e-8);
            assert_close((xd[j] - yd[j]) / (2 * h), qdd[j], 1e-7, 1e-7);
        }
    }
    /* periodic */
    dh_traj_at(&t, 0, q, qd, qdd);
    dh_traj_at(&t, 8.0, x, xd, xdd);
    for (int j = 0; j < n; j++) { assert_close(q[j], x[j], 1e-12, 0); assert_close(qd[j], xd[j], 1e-12, 0); }
    dh_free(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_robot),
        cmocka_unit_test(test_profiles),
        cmocka_unit_test(test_fourier),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
