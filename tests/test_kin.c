/* test_kin.c - every robot in robots/ loads, every named configuration evaluates, the
 * geometric Jacobian agrees with a central difference of forward kinematics, and the
 * six-joint arms name their singularities. */
#include "check.h"
#include "ik.h"
#include "kin.h"
#include "model.h"
#include "rank.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>

static char robots[64][256];
static const char *robot_list[64];
static int nrobots;

static int by_name(const void *a, const void *b) { return strcmp(a, b); }

static void list_robots(void)
{
    DIR *d = opendir("robots");
    struct dirent *e;
    while (d && (e = readdir(d)) && nrobots < 64) {
        size_t n = strlen(e->d_name);
        if (n > 3 && strcmp(e->d_name + n - 3, ".dh") == 0)
            snprintf(robots[nrobots++], sizeof robots[0], "robots/%s", e->d_name);
    }
    if (d) closedir(d);
    /* in name order, so the test names come out the same everywhere */
    qsort(robots, (size_t)nrobots, sizeof robots[0], by_name);
    for (int i = 0; i < nrobots; i++) robot_list[i] = robots[i];
}

static dh_model *load(const char *path)
{
    dh_diag d;
    dh_model *m = dh_load(path, &d);
    if (!m) print_error("%s:%d:%d: %s\n", d.file, d.line, d.col, d.msg);
    return m;
}

static void test_robots_found(void **state)
{
    (void)state;
    assert_true(nrobots >= 12);
}

/* one test per robot (*state) */
static void test_every_robot_loads(void **state)
{
    {
        dh_model *m = load(*state);
        assert_non_null(m);
        assert_true(m->nconfig >= 1);
        dh_kin *k = dh_kin_alloc(m);
        for (int c = 0; c < m->nconfig; c++) {
            dh_fk(m, m->config_q + c * m->nq, k);
            /* the tool rotation stays orthonormal and the pose finite */
            const double *R = k->tool.R;
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++) {
                    double dot = R[a] * R[b] + R[3 + a] * R[3 + b] + R[6 + a] * R[6 + b];
                    assert_close(dot, a == b, 1e-14, 0);
                }
            for (int j = 0; j < 3; j++) assert_true(isfinite(k->tool.p[j]));
        }
        dh_kin_free(k);
        dh_free(m);
    }
}

/* J column j against (FK(q + h e_j) - FK(q - h e_j)) / 2h: position directly, rotation
 * through the skew part of dR R^T */
static void check_jacobian(const dh_model *m, const double *q0)
{
    int n = m->nq;
    dh_kin *k = dh_kin_alloc(m);
    double *J = calloc((size_t)6 * n, sizeof *J), q[DH_MAX_Q];
    dh_fk(m, q0, k);
    dh_jac_tool(m, k, 0, J);
    dh_frame R0 = k->tool;
    const double h = 1e-6;
    for (int j = 0; j < n; j++) {
        dh_frame fp, fm;
        memcpy(q, q0, sizeof(double) * n);
        q[j] += h; dh_fk(m, q, k); fp = k->tool;
        q[j] -= 2 * h; dh_fk(m, q, k); fm = k->tool;
        double dR[9], W[9];
        for (int i = 0; i < 9; i++) dR[i] = (fp.R[i] - fm.R[i]) / (2 * h);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                W[3 * a + b] = dR[3 * a] * R0.R[3 * b] + dR[3 * a + 1] * R0.R[3 * b + 1] + dR[3 * a + 2] * R0.R[3 * b + 2];
        double fd[6] = { (fp.p[0] - fm.p[0]) / (2 * h), (fp.p[1] - fm.p[1]) / (2 * h), (fp.p[2] - fm.p[2]) / (2 * h),
                         W[7], W[2], W[3] };
        for (int r = 0; r < 6; r++) assert_close(J[r * n + j], fd[r], 1e-8, 1e-8);
    }
    free(J);
    dh_kin_free(k);
}

static void test_jacobian_vs_central_difference(void **state)
{
    unsigned long long seed = 12345;
    {
        dh_model *m = load(*state);
        assert_non_null(m);
        double q[DH_MAX_Q];
        for (int t = 0; t < 20; t++) {
            for (int j = 0; j < m->nq; j++) {
                double lo = m->has_limit[j] ? m->q_lo[j] : -3, hi = m->has_limit[j] ? m->q_hi[j] : 3;
                q[j] = lo + (hi - lo) * test_rand(&seed);
            }
            check_jacobian(m, q);
        }
        dh_free(m);
    }
}

/* tool axes: J_tool = blockdiag(R^T, R^T) J_base */
static void test_jacobian_tool_axes(void **state)
{
    (void)state;
    dh_model *m = load("robots/ur5.dh");
    assert_non_null(m);
    dh_kin *k = dh_kin_alloc(m);
    double q[6] = { 0.3, -1.2, 1, 0.4, 0.5, 0.7 }, Jb[36], Jt[36];
    dh_fk(m, q, k);
    dh_jac_tool(m, k, 0, Jb);
    dh_jac_tool(m, k, 1, Jt);
    for (int c = 0; c < 6; c++)
        for (int h = 0; h < 6; h += 3)
            for (int r = 0; r < 3; r++) {
                double x = 0;
                for (int s = 0; s < 3; s++) x += k->tool.R[3 * s + r] * Jb[(h + s) * 6 + c];
                assert_close(Jt[(h + r) * 6 + c], x, 1e-15, 1e-14);
            }
    dh_kin_free(k);
    dh_free(m);
}

/* the singularity families of the six-joint arms, each on its own: q_k = 0 on a random q
 * inside the limits (fixed seed) is singular, of corank 1, and classed as the family
 * whose factor q_k zeroes; a configuration where the other measures stay away from zero
 * gets that family alone. the Stanford arm (joint 3 prismatic) has a spherical wrist and
 * a shoulder at q2 = 0; the panda (seven joints) is not classed. every robot is reported. */
static void test_singularity_classes(void **state)
{
    (void)state;
    static const struct { const char *robot; int k, want; } cases[] = {
        { "stanford", 4, DH_SING_WRIST }, { "stanford", 1, DH_SING_SHOULDER },
        { "puma560", 4, DH_SING_WRIST }, { "ur5", 4, DH_SING_WRIST }, { "ur5", 2, DH_SING_ELBOW },
        { "ur10", 4, DH_SING_WRIST }, { "ur10", 2, DH_SING_ELBOW }, { "arm6", 4, DH_SING_WRIST },
        { "ur5-seed", 4, DH_SING_WRIST },
    };
    int bad = 0;
    unsigned long long seed = 17;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char path[64];
        snprintf(path, sizeof path, "robots/%s.dh", cases[c].robot);
        dh_model *m = load(path);
        assert_non_null(m);
        if (!dh_sing_applies(m)) {
            print_error("%s: not a classed six-joint arm\n", cases[c].robot);
            bad++;
            dh_free(m);
            continue;
        }
        dh_kin *k = dh_kin_alloc(m);
        dh_rank *r = dh_rank_alloc(6);
        double J[36], q[6], meas[3], L = dh_arm_length(m);
        int alone = 0, wrong = 0;
        for (int t = 0; t < 20; t++) {
            for (int i = 0; i < 6; i++) {
                double lo = m->has_limit[i] ? m->q_lo[i] : -M_PI, hi = m->has_limit[i] ? m->q_hi[i] : M_PI;
                q[i] = lo + (hi - lo) * test_rand(&seed);
            }
            q[cases[c].k] = 0;
            dh_fk(m, q, k);
            dh_jac_tool(m, k, 0, J);
            assert_int_equal(dh_rank_eval(J, DH_TASK_ALL, DH_RANK_TOL, r), 0);
            dh_sing_measures(m, k, L, meas);
            int bits = dh_sing_class(meas, r->full - r->rank), others = 1;
            for (int i = 0; i < 3; i++)
                if ((1 << i) != cases[c].want && !(isnan(meas[i]) || meas[i] >= DH_SING_NEAR)) others = 0;
            if (r->rank != 5 || !(bits & cases[c].want) || (others && bits != cases[c].want)) {
                if (!wrong++)
                    print_error("%s, q%d = 0: rank %d, class %s (measures %g %g %g)\n", cases[c].robot,
                                cases[c].k + 1, r->rank, dh_sing_name(bits), meas[0], meas[1], meas[2]);
            }
            alone += others;
        }
        if (alone < 5) { print_error("%s, q%d = 0: only %d samples away from the other families\n", cases[c].robot, cases[c].k + 1, alone); wrong++; }
        bad += wrong > 0;
        dh_rank_free(r);
        dh_kin_free(k);
        dh_free(m);
    }
    dh_model *panda = load("robots/panda.dh");
    assert_non_null(panda);
    if (dh_sing_applies(panda)) { print_error("panda: classed, but it has seven joints\n"); bad++; }
    dh_free(panda);
    assert_int_equal(bad, 0);
}

/* the condition number is sigma_max / sigma_min at full rank and inf below it: J = diag of
 * singular values 2 1 1 1 1 s; at s = 1e-11 rank 5 at the default tolerance (the ratio 2e11
 * is not reported), rank 6 at --tol 1e-12 with condition 2e11; at an exact UR5 wrist
 * singularity sigma_6 is rounding (about 1e-17) and the condition inf */
static void test_rank_condition(void **state)
{
    (void)state;
    dh_rank *r = dh_rank_alloc(6);
    double J[36] = { 0 };
    double sv[6] = { 2, 1, 1, 1, 1, 1e-11 };
    for (int i = 0; i < 6; i++) J[7 * i] = sv[i];
    assert_int_equal(dh_rank_eval(J, DH_TASK_ALL, DH_RANK_TOL, r), 0);
    assert_int_equal(r->rank, 5);
    assert_true(isinf(r->condition));
    assert_close(r->sigma[5], 1e-11, 0, 1e-15);
    assert_int_equal(dh_rank_eval(J, DH_TASK_ALL, 1e-12, r), 0);
    assert_int_equal(r->rank, 6);
    assert_close(r->condition, 2e11, 0, 1e-15);

    dh_model *m = load("robots/ur5.dh");
    assert_non_null(m);
    dh_kin *k = dh_kin_alloc(m);
    double q[6] = { 0.3, -1.2, 1, 0.4, 0, 0.7 };
    dh_fk(m, q, k);
    dh_jac_tool(m, k, 0, J);
    assert_int_equal(dh_rank_eval(J, DH_TASK_ALL, DH_RANK_TOL, r), 0);
    assert_int_equal(r->rank, 5);
    assert_true(r->sigma[5] < 1e-14 * r->sigma[0]);
    assert_true(isinf(r->condition));
    q[4] = 0.5;
    dh_fk(m, q, k);
    dh_jac_tool(m, k, 0, J);
    assert_int_equal(dh_rank_eval(J, DH_TASK_ALL, DH_RANK_TOL, r), 0);
    assert_int_equal(r->rank, 6);
    assert_close(r->condition, r->sigma[0] / r->sigma[5], 0, 0);
    dh_kin_free(k);
    dh_free(m);
    dh_rank_free(r);
}

int main(void)
{
    list_robots();
    struct CMUnitTest tests[2 * 64 + 2] = {
        cmocka_unit_test(test_robots_found),
        cmocka_unit_test(test_jacobian_tool_axes),
        cmocka_unit_test(test_singularity_classes),
        cmocka_unit_test(test_rank_condition),
    };
    int n = 2;
    test_each_robot(tests, &n, "test_every_robot_loads", test_every_robot_loads, robot_list, nrobots);
    test_each_robot(tests, &n, "test_jacobian_vs_central_difference", test_jacobian_vs_central_difference,
                    robot_list, nrobots);
    return test_run_group("kin", tests, n);
}
