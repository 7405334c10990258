/* test_svd.c - the plain C SVD (svd.h) against Eigen's JacobiSVD (la.h): sigma to 1e-14 of
 * sigma_max and the same singular subspaces on random matrices of every shape up to 6 x 8,
 * rank-deficient ones built from known factors, tiny and huge scales, and the Jacobians of
 * every shipped robot at every named configuration and at singular ones; and dh_rank's
 * decisions the same either way. */
#include "check.h"
#include "kin.h"
#include "la.h"
#include "model.h"
#include "rank.h"
#include "svd.h"

#include <dirent.h>
#include <float.h>
#include <stdlib.h>
#include <string.h>

enum { M = DHU_SVD_MAXM, N = DHU_SVD_MAXN };

static void random_matrix(int m, int n, double scale, unsigned long long *seed, double *A)
{
    for (int i = 0; i < m * n; i++) A[i] = scale * (2 * test_rand(seed) - 1);
}

/* |P_a - P_b| of the spans of columns c0..c1-1 of Qa and Qb (d x d, row-major) */
static double subspace_gap(int d, const double *Qa, const double *Qb, int c0, int c1)
{
    double worst = 0;
    for (int r = 0; r < d; r++)
        for (int s = 0; s < d; s++) {
            double pa = 0, pb = 0;
            for (int c = c0; c < c1; c++) { pa += Qa[r * d + c] * Qa[s * d + c]; pb += Qb[r * d + c] * Qb[s * d + c]; }
            worst = fmax(worst, fabs(pa - pb));
        }
    return worst;
}

/* Q^T Q = I (d x d) to tol */
static void check_orthogonal(int d, const double *Q, double tol, const char *what)
{
    for (int a = 0; a < d; a++)
        for (int b = 0; b < d; b++) {
            double s = 0;
            for (int r = 0; r < d; r++) s += Q[r * d + a] * Q[r * d + b];
            assert_near(s, a == b, tol, what);
        }
}

/* the plain SVD of A against Eigen's: sigma to 1e-14 sigma_max; U, V orthogonal;
 * A V = U Sigma; and the subspaces of each cluster of singular values (those apart by more
 * than 1e-3 sigma_max from the next), null spaces included, the same as Eigen's to
 * 1e-14 / the relative gap. returns the largest sigma difference over sigma_max. */
static double compare_with_eigen(int m, int n, const double *A, const char *what)
{
    double s1[M], s2[M], U1[M * M], U2[M * M], V1[N * N], V2[N * N];
    int k = m < n ? m : n;
    assert_int_equal(dhu_svd(m, n, A, s1, U1, V1), 0);
    dhe_ws *ws = dhe_ws_alloc(n, DHE_SVD);
    assert_int_equal(dhe_svd(m, n, A, s2, U2, V2, ws), 0);
    dhe_ws_free(ws);
    double smax = s2[0], worst = 0;
    for (int i = 0; i < k; i++) {
        assert_near(s1[i], s2[i], 1e-14 * smax, what);
        if (smax > 0) worst = fmax(worst, fabs(s1[i] - s2[i]) / smax);
        if (i) assert_true(s1[i] <= s1[i - 1]);
    }
    check_orthogonal(m, U1, 1e-14, what);
    check_orthogonal(n, V1, 1e-14, what);
    for (int r = 0; r < m; r++)
        for (int c = 0; c < n; c++) {
            double av = 0;
            for (int l = 0; l < n; l++) av += A[r * n + l] * V1[l * n + c];
            assert_near(av, c < k ? s1[c] * U1[r * m + c] : 0, 1e-14 * (smax > 0 ? smax : 1), what);
        }
    /* clusters: a gap above 1e-3 sigma_max closes one; sigma below 1e-12 sigma_max and the
     * columns beyond k belong to the null cluster */
    double sv[N];
    for (int i = 0; i < N; i++) sv[i] = i < k ? s1[i] : 0;
    if (smax == 0) return 0;
    for (int side = 0; side < 2; side++) {
        int d = side ? n : m;
        const double *Qa = side ? V1 : U1, *Qb = side ? V2 : U2;
        int c0 = 0;
        for (int c = 1; c <= d; c++) {
            double here = sv[c - 1] < 1e-12 * smax ? 0 : sv[c - 1];
            double next = c < d ? (sv[c] < 1e-12 * smax ? 0 : sv[c]) : -1;
            if (c < d && here - next <= 1e-3 * smax) continue;
            double gap = c < d ? (here - next) / smax : 1;
            if (c0 > 0) gap = fmin(gap, (sv[c0 - 1] - here) / smax);
            double got = subspace_gap(d, Qa, Qb, c0, c);
            if (!(got <= 1e-14 / gap + 1e-14)) {
                print_error("%s: %s columns %d..%d differ by %g (gap %g)\n", what, side ? "V" : "U", c0, c - 1, got, gap);
                fail();
            }
            c0 = c;
        }
    }
    return worst;
}

/* random m x n for every m <= 6, n <= 8, at scales 1, 1e-150, 1e150, 1e-300, 1e300 */
static void test_random_shapes(void **state)
{
    (void)state;
    unsigned long long seed = 16;
    static const double scales[] = { 1, 1e-150, 1e150, 1e-300, 1e300 };
    double A[M * N], worst = 0;
    char what[96];
    for (int m = 1; m <= M; m++)
        for (int n = 1; n <= N; n++)
            for (int sc = 0; sc < 5; sc++)
                for (int t = 0; t < 40; t++) {
                    random_matrix(m, n, scales[sc], &seed, A);
                    snprintf(what, sizeof what, "random %dx%d scale %g #%d", m, n, scales[sc], t);
                    /* scaled back to 1, the same matrix: the differences scale exactly */
                    worst = fmax(worst, compare_with_eigen(m, n, A, what));
                }
    print_message("random: largest |sigma - Eigen's| / sigma_max %.3g\n", worst);
}

/* A = Q1 diag(s) Q2^T from orthogonal factors (Eigen's SVD of random matrices), with s
 * holding zeros, repeats and a spread of 1e-12: rank, sigma and null spaces as built */
static void test_rank_deficient(void **state)
{
    (void)state;
    unsigned long long seed = 61;
    double R[N * N], s[M], Q1[M * M], Q2[N * N], tmpU[M * M], tmpV[N * N], A[M * N];
    char what[96];
    for (int m = 1; m <= M; m++)
        for (int n = 1; n <= N; n++)
            for (int t = 0; t < 30; t++) {
                int k = m < n ? m : n;
                /* orthogonal factors: U of a random m x m, V of a random n x n */
                dhe_ws *wm = dhe_ws_alloc(m, DHE_SVD), *wn = dhe_ws_alloc(n, DHE_SVD);
                random_matrix(m, m, 1, &seed, R);
                assert_int_equal(dhe_svd(m, m, R, s, Q1, tmpV, wm), 0);
                random_matrix(n, n, 1, &seed, R);
                double sn[M];
                if (n <= M) assert_int_equal(dhe_svd(n, n, R, sn, tmpU, Q2, wn), 0);
                else {
                    /* n > 6 rows do not fit the shim: V of a 6 x n has the same use */
                    assert_int_equal(dhe_svd(M, n, R, sn, tmpU, Q2, wn), 0);
                }
                dhe_ws_free(wm);
                dhe_ws_free(wn);
                double want[M];
                int zeros = k > 1 ? 1 + (int)(test_rand(&seed) * (k - 1)) : (t & 1);
                for (int i = 0; i < k; i++) {
                    int kind = t % 3;
                    want[i] = i >= k - zeros ? 0 : kind == 0 ? 1 + test_rand(&seed) : kind == 1 ? 1 : pow(1e-3, i);
                }
                /* descending */
                for (int i = 0; i < k; i++)
                    for (int j = i + 1; j < k; j++)
                        if (want[j] > want[i]) { double x = want[i]; want[i] = want[j]; want[j] = x; }
                for (int r = 0; r < m; r++)
                    for (int c = 0; c < n; c++) {
                        double v = 0;
                        for (int i = 0; i < k; i++) v += Q1[r * m + i] * want[i] * Q2[c * n + i];
                        A[r * n + c] = v;
                    }
                snprintf(what, sizeof what, "deficient %dx%d #%d (%d zero)", m, n, t, zeros);
                compare_with_eigen(m, n, A, what);
                double got[M], U[M * M], V[N * N];
                assert_int_equal(dhu_svd(m, n, A, got, U, V), 0);
                for (int i = 0; i < k; i++) assert_near(got[i], want[i], 1e-14 * want[0], what);
                /* the null space: the columns of Q2 beyond the nonzero ones */
                int r = 0;
                for (int i = 0; i < k; i++) r += want[i] > 1e-12 * want[0];
                /* built in rounding arithmetic, A's null space is Q2's to eps over the
                 * least nonzero sigma */
                if (want[0] > 0) {
                    double tol = 1e-14 * want[0] / want[r - 1] + 1e-13;
                    assert_near(subspace_gap(n, V, Q2, r, n), 0, tol, what);
                    assert_near(subspace_gap(m, U, Q1, r, m), 0, tol, what);
                }
            }
}

/* the zero matrix: sigma 0, U and V the identity (each e_j completes the basis); a
 * singular value of zero takes the least-projected e_j; one row [0 3 4]: V = (0 .6 .8),
 * then e1, then the rest orthogonalised */
static void test_completion(void **state)
{
    (void)state;
    double Z[36] = { 0 }, s[6], U[36], V[64];
    assert_int_equal(dhu_svd(6, 6, Z, s, U, V), 0);
    for (int i = 0; i < 36; i++) assert_true(U[i] == (i % 7 == 0) && V[i] == (i % 7 == 0));
    for (int i = 0; i < 6; i++) assert_true(s[i] == 0);
    double A[3] = { 0, 3, 4 };
    assert_int_equal(dhu_svd(1, 3, A, s, U, V), 0);
    assert_close(s[0], 5, 0, 1e-15);
    assert_close(fabs(U[0]), 1, 0, 0);
    double sg = U[0];
    assert_close(V[0 * 3 + 0], 0, 0, 0);
    assert_close(V[1 * 3 + 0], sg * 0.6, 2e-16, 0);
    assert_close(V[2 * 3 + 0], sg * 0.8, 2e-16, 0);
    /* e1 has no projection on (0 .6 .8): it is the second column, exactly */
    assert_true(V[0 * 3 + 1] == 1 && V[1 * 3 + 1] == 0 && V[2 * 3 + 1] == 0);
    /* the third: e2 (projection .36) orthogonalised, (0 .8 -.6) */
    assert_close(V[0 * 3 + 2], 0, 2e-16, 0);
    assert_close(V[1 * 3 + 2], 0.8, 2e-16, 0);
    assert_close(V[2 * 3 + 2], -0.6, 2e-16, 0);
}

/* sizes out of range and non-finite entries fail; sigma's bits do not depend on which
 * vectors are asked for */
static void test_contract(void **state)
{
    (void)state;
    double A[6 * 9], s[6], s2[6], U[36], V[81];
    unsigned long long seed = 5;
    random_matrix(6, 9, 1, &seed, A);
    assert_int_equal(dhu_svd(7, 2, A, s, NULL, NULL), 1);
    assert_int_equal(dhu_svd(6, 9, A, s, NULL, NULL), 1);
    assert_int_equal(dhu_svd(0, 3, A, s, NULL, NULL), 1);
    for (int m = 1; m <= 6; m++)
        for (int n = 1; n <= 8; n++) {
            int k = m < n ? m : n;
            assert_int_equal(dhu_svd(m, n, A, s, NULL, NULL), 0);
            for (int ask = 1; ask < 4; ask++) {
                assert_int_equal(dhu_svd(m, n, A, s2, ask & 1 ? U : NULL, ask & 2 ? V : NULL), 0);
                assert_memory_equal(s, s2, sizeof(double) * k);
            }
        }
    A[4] = NAN;
    assert_int_equal(dhu_svd(2, 3, A, s, U, V), 1);
    A[4] = INFINITY;
    assert_int_equal(dhu_svd(2, 3, A, s, NULL, NULL), 1);
}

/* dh_rank_eval of J's task rows against Eigen's SVD: the SVDs agree; rank and counts at the
 * default tolerance; the lost directions and null motions orthonormal and in Eigen's
 * subspaces. returns 1 when singular */
static int check_rank(const double *J, int n, int task, dh_rank *r, dhe_ws *ws, const char *what)
{
    double s2[M], U2[M * M], V2[N * N];
    assert_int_equal(dh_rank_eval(J, task, DH_RANK_TOL, r), 0);
    compare_with_eigen(r->m, n, r->Jt, what);
    assert_int_equal(dhe_svd(r->m, n, r->Jt, s2, U2, V2, ws), 0);
    int rank = 0;
    for (int i = 0; i < r->k; i++) rank += s2[i] > DH_RANK_TOL * s2[0] && s2[i] > 0;
    assert_int_equal(r->rank, rank);
    assert_int_equal(r->nlost, r->full - rank);
    assert_int_equal(r->nnull, n - rank);
    /* the lost directions and null motions: orthonormal, in Eigen's subspace
     * of the columns from rank on (which they span, but for the lost ones of
     * a tall J: those are full - rank of its m - rank, a choice) */
    double gap = 1;
    if (rank > 0 && rank < r->k) gap = (s2[rank - 1] - s2[rank]) / s2[0];
    else if (rank > 0) gap = s2[rank - 1] / s2[0];
    for (int side = 0; side < 2; side++) {
        int dd = side ? n : r->m, cnt = side ? r->nnull : r->nlost;
        const double *vec = side ? r->null : r->lost, *Q = side ? V2 : U2;
        for (int v = 0; v < cnt; v++) {
            for (int w = 0; w < cnt; w++) {
                double dv = 0;
                for (int a = 0; a < dd; a++) dv += vec[v * dd + a] * vec[w * dd + a];
                assert_near(dv, v == w, 1e-14, what);
            }
            double out = 0;
            for (int a = 0; a < dd; a++) {
                double pv = 0;
                for (int c2 = rank; c2 < dd; c2++) {
                    double pr = 0;
                    for (int b = 0; b < dd; b++) pr += Q[b * dd + c2] * vec[v * dd + b];
                    pv += Q[a * dd + c2] * pr;
                }
                out = fmax(out, fabs(vec[v * dd + a] - pv));
            }
            if (!(out <= 1e-14 / gap + 1e-13)) {
                print_error("%s: %s %d leaves Eigen's subspace by %g\n", what, side ? "null" : "lost", v, out);
                fail();
            }
        }
    }
    return r->singular;
}

/* every robot in robots/ at every named configuration and at random ones with one or two
 * joints at zero (the singular sets of the arms pass through such points), every task-row
 * count: the SVDs agree, and dh_rank's rank and counts match Eigen's sigma at the default
 * tolerance */
static void test_robots(void **state)
{
    (void)state;
    DIR *dir = opendir("robots");
    assert_non_null(dir);
    struct dirent *e;
    int robots = 0, singular = 0;
    unsigned long long seed = 9;
    while ((e = readdir(dir))) {
        size_t len = strlen(e->d_name);
        if (len < 4 || strcmp(e->d_name + len - 3, ".dh")) continue;
        char path[300];
        snprintf(path, sizeof path, "robots/%s", e->d_name);
        dh_diag d;
        dh_model *m = dh_load(path, &d);
        assert_non_null(m);
        int n = m->nq;
        if (n > N) { dh_free(m); continue; }
        robots++;
        dh_kin *k = dh_kin_alloc(m);
        dh_rank *r = dh_rank_alloc(n);
        dhe_ws *ws = dhe_ws_alloc(n, DHE_SVD);
        double J[6 * N], q[N];
        char what[400];
        for (int c = 0; c < m->nconfig + 120; c++) {
            if (c < m->nconfig) memcpy(q, m->config_q + (size_t)c * n, sizeof(double) * n);
            else {
                for (int i = 0; i < n; i++) q[i] = test_uniform(&seed, -M_PI, M_PI);
                /* one joint at zero, or two (the arms' double singularities, where two
                 * singular values are rounding) */
                q[(c - m->nconfig) % n] = 0;
                if (c & 1) q[(c - m->nconfig + 1 + c / 2) % n] = 0;
            }
            dh_fk(m, q, k);
            dh_jac_tool(m, k, 0, J);
            for (int task = 1; task < 64; task += task < 7 ? 1 : 8) {
                snprintf(what, sizeof what, "%s config %d task %d", path, c, task);
                singular += check_rank(J, n, task, r, ws, what);
            }
        }
        dhe_ws_free(ws);
        dh_rank_free(r);
        dh_kin_free(k);
        dh_free(m);
    }
    closedir(dir);
    assert_true(robots >= 10);
    assert_true(singular > 100);
}

/* arm6 at elbow+wrist singularities where two singular values are rounding of 1e-17 and
 * one was rotated on down to 1e-148: the test for a pair's orthogonality underflowed there,
 * and its null motion came out a copy of the other */
static void test_double_singular(void **state)
{
    (void)state;
    static const double qs[3][6] = {
        { 0.660, 1.644, 0, 0.543, 0, 2.651 },
        { -2.228, -0.986, 0, 2.574, 0, -3.064 },
        { 2.511, 2.382, 0, -0.844, 0, 1.827 },
    };
    dh_diag d;
    dh_model *m = dh_load("robots/arm6.dh", &d);
    assert_non_null(m);
    dh_kin *k = dh_kin_alloc(m);
    dh_rank *r = dh_rank_alloc(6);
    dhe_ws *ws = dhe_ws_alloc(6, DHE_SVD);
    double J[36];
    for (int i = 0; i < 3; i++) {
        dh_fk(m, qs[i], k);
        dh_jac_tool(m, k, 0, J);
        assert_int_equal(check_rank(J, 6, DH_TASK_ALL, r, ws, "arm6 elbow+wrist"), 1);
        assert_int_equal(r->nnull, 2);
    }
    dhe_ws_free(ws);
    dh_rank_free(r);
    dh_kin_free(k);
    dh_free(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_shapes),
        cmocka_unit_test(test_rank_deficient),
        cmocka_unit_test(test_completion),
        cmocka_unit_test(test_contract),
        cmocka_unit_test(test_robots),
        cmocka_unit_test(test_double_singular),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
