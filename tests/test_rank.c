/* test_rank.c - dh_rank_eval on Jacobians whose SVD is known by hand: a planar two-link
 * arm (a1 = a2 = 1) stretched out (the elbow singularity) and bent at a right angle. */
#include "check.h"
#include "model.h"
#include "rank.h"

#include <string.h>

/* J (6 x 2, rows vx vy vz wx wy wz) of the planar arm at (q1, q2) = (0, q2):
 * joint 1 at the origin, joint 2 at (1, 0, 0), both about z */
static void planar_jac(double q2, double *J)
{
    memset(J, 0, 12 * sizeof *J);
    double s2 = sin(q2), c2 = cos(q2);
    J[0] = -s2; J[1] = -s2;               /* vx */
    J[2] = 1 + c2; J[3] = c2;             /* vy */
    J[10] = 1; J[11] = 1;                 /* wz */
}

/* stretched (q2 = 0): J_xy = [0 0; 2 1], sigma = (sqrt 5, 0); the tool cannot move along
 * the arm (lost x), and (-1, 2)/sqrt 5 leaves it still (null; largest entry positive) */
static void t_elbow(void **st)
{
    (void)st;
    double J[12];
    planar_jac(0, J);
    dh_rank *r = dh_rank_alloc(2);
    assert_int_equal(dh_rank_eval(J, DH_TX | DH_TY, DH_RANK_TOL, r), 0);
    assert_int_equal(r->m, 2);
    assert_int_equal(r->k, 2);
    assert_close(r->sigma[0], sqrt(5), 1e-15, 0);
    assert_close(r->sigma[1], 0, 1e-15, 0);
    assert_int_equal(r->rank, 1);
    assert_int_equal(r->full, 2);
    assert_true(r->singular);
    assert_close(r->manipulability, 0, 1e-15, 0);
    assert_true(isinf(r->condition));
    assert_int_equal(r->nlost, 1);
    assert_close(r->lost[0], 1, 1e-15, 0);
    assert_close(r->lost[1], 0, 1e-15, 0);
    assert_int_equal(r->nnull, 1);
    assert_close(r->null[0], -1 / sqrt(5), 1e-15, 0);
    assert_close(r->null[1], 2 / sqrt(5), 1e-15, 0);
    dh_rank_free(r);
}

/* bent (q2 = pi/2): J_xy = [-1 -1; 1 0], J J^T = [2 -1; -1 1], sigma = (sqrt 5 +- 1) / 2
 * (the golden ratio and its inverse), manipulability |det| = 1, condition phi^2 */
static void t_bent(void **st)
{
    (void)st;
    double J[12], phi = (1 + sqrt(5)) / 2;
    planar_jac(M_PI / 2, J);
    dh_rank *r = dh_rank_alloc(2);
    assert_int_equal(dh_rank_eval(J, DH_TX | DH_TY, DH_RANK_TOL, r), 0);
    assert_close(r->sigma[0], phi, 1e-15, 0);
    assert_close(r->sigma[1], 1 / phi, 1e-15, 0);
    assert_int_equal(r->rank, 2);
    assert_false(r->singular);
    assert_close(r->manipulability, 1, 1e-15, 0);
    assert_close(r->condition, phi * phi, 0, 1e-15);
    assert_int_equal(r->nlost, 0);
    assert_int_equal(r->nnull, 0);
    dh_rank_free(r);
}

/* all six task rows of a two-joint arm: k = 2, and the four rows it can never move are not
 * "lost" (rank = full); J^T J = [3 2; 2 2], sigma^2 = (5 +- sqrt 17) / 2 */
static void t_full_task(void **st)
{
    (void)st;
    double J[12];
    planar_jac(M_PI / 2, J);
    dh_rank *r = dh_rank_alloc(2);
    assert_int_equal(dh_rank_eval(J, DH_TASK_ALL, DH_RANK_TOL, r), 0);
    assert_int_equal(r->m, 6);
    assert_int_equal(r->k, 2);
    assert_close(r->sigma[0], sqrt((5 + sqrt(17)) / 2), 1e-15, 0);
    assert_close(r->sigma[1], sqrt((5 - sqrt(17)) / 2), 1e-15, 0);
    assert_int_equal(r->rank, 2);
    assert_int_equal(r->full, 2);
    assert_false(r->singular);
    assert_int_equal(r->nlost, 0);
    assert_int_equal(r->nnull, 0);
    dh_rank_free(r);
}

/* nearly stretched (q2 = 1e-6): sigma_2 / sigma_1 = sin q2 / 5 to first order, 2e-7: full
 * rank at the default tolerance, singular at --tol 1e-6 */
static void t_tolerance(void **st)
{
    (void)st;
    double J[12];
    planar_jac(1e-6, J);
    dh_rank *r = dh_rank_alloc(2);
    assert_int_equal(dh_rank_eval(J, DH_TX | DH_TY, DH_RANK_TOL, r), 0);
    assert_close(r->sigma[1] / r->sigma[0], 2e-7, 0, 1e-6);
    assert_close(r->manipulability, sin(1e-6), 0, 1e-9);
    assert_int_equal(r->rank, 2);
    assert_int_equal(dh_rank_eval(J, DH_TX | DH_TY, 1e-6, r), 0);
    assert_int_equal(r->rank, 1);
    assert_true(r->singular);
    assert_int_equal(r->nlost, 1);
    dh_rank_free(r);
}

static void t_nonfinite(void **st)
{
    (void)st;
    double J[12];
    planar_jac(0, J);
    J[2] = NAN;
    dh_rank *r = dh_rank_alloc(2);
    assert_int_equal(dh_rank_eval(J, DH_TX | DH_TY, DH_RANK_TOL, r), 1);
    dh_rank_free(r);
}

static void t_task_names(void **st)
{
    (void)st;
    char b[32];
    assert_int_equal(dh_task_parse("x,y"), DH_TX | DH_TY);
    assert_int_equal(dh_task_parse("x y z rx ry rz"), DH_TASK_ALL);
    assert_int_equal(dh_task_parse(" rz,x "), DH_TX | DH_RZ);
    assert_int_equal(dh_task_parse("x,x"), -1);
    assert_int_equal(dh_task_parse("q"), -1);
    assert_int_equal(dh_task_parse(""), -1);
    dh_task_name(DH_TX | DH_TY | DH_RZ, b);
    assert_string_equal(b, "x y rz");
    dh_task_name(DH_TASK_ALL, b);
    assert_string_equal(b, "x y z rx ry rz");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(t_elbow),
        cmocka_unit_test(t_bent),
        cmocka_unit_test(t_full_task),
        cmocka_unit_test(t_tolerance),
        cmocka_unit_test(t_nonfinite),
        cmocka_unit_test(t_task_names),
    };
    return cmocka_run_group_tests_name("rank", tests, NULL, NULL);
}
