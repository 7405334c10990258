/* test_la.c - the Eigen shim: values against hand-made matrices on the stack path (n <=
 * DHE_SMALL) and the workspace path beyond, and no heap allocation per call on either
 * (the per-record loop relies on it). malloc is counted by wrapping glibc's. */
#include "check.h"
#include "la.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

static long nalloc;
#ifdef __SANITIZE_ADDRESS__
/* the sanitizer owns malloc: count through its hooks instead */
int __sanitizer_install_malloc_and_free_hooks(void (*)(const volatile void *, size_t),
                                              void (*)(const volatile void *));
static void on_malloc(const volatile void *p, size_t n) { (void)p; (void)n; nalloc++; }
static void on_free(const volatile void *p) { (void)p; }
#else
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
void *malloc(size_t n) { nalloc++; return __libc_malloc(n); }
void *calloc(size_t a, size_t b) { nalloc++; return __libc_calloc(a, b); }
void *realloc(void *p, size_t n) { nalloc++; return __libc_realloc(p, n); }
#endif

/* A = U diag(3, 2) V^T with U = rotation by 0.3 (2x2), V a 3x3 permutation with sign */
static void test_svd_values_and_vectors(void **state)
{
    (void)state;
    double c = cos(0.3), s = sin(0.3);
    /* rows of diag(3,2) V^T with V columns e2, -e1, e3: [[0,3,0],[-2,0,0]] then U * that */
    double A[6] = { c * 0 - s * -2, c * 3 - s * 0, 0, s * 0 + c * -2, s * 3 + c * 0, 0 };
    double sigma[2], U[4], V[9];
    dhe_ws *ws = dhe_ws_alloc(3, DHE_SVD);
    assert_non_null(ws);
    assert_int_equal(dhe_svd(2, 3, A, sigma, U, V, ws), 0);
    assert_close(sigma[0], 3, 1e-15, 0);
    assert_close(sigma[1], 2, 1e-15, 0);
    /* A v_i = sigma_i u_i, and the third right vector spans the null space e3 */
    for (int i = 0; i < 2; i++)
        for (int r = 0; r < 2; r++) {
            double av = 0;
            for (int k = 0; k < 3; k++) av += A[3 * r + k] * V[3 * k + i];
            assert_close(av, sigma[i] * U[2 * r + i], 1e-15, 0);
        }
    assert_close(fabs(V[3 * 2 + 2]), 1, 1e-15, 0);
    /* the SVD takes its workspace, made for this n */
    assert_int_equal(dhe_svd(2, 3, A, sigma, U, V, NULL), 1);
    dhe_ws *w4 = dhe_ws_alloc(4, DHE_SVD);
    assert_int_equal(dhe_svd(2, 3, A, sigma, U, V, w4), 1);
    dhe_ws_free(w4);
    dhe_ws_free(ws);
}

/* a symmetric positive definite n x n matrix B B^T / n + I, and b */
static void spd_matrix(int n, unsigned long long seed, double *A, double *b)
{
    static double B[128 * 128];
    for (int i = 0; i < n * n; i++) B[i] = test_rand(&seed) - 0.5;
    for (int i = 0; i < n; i++) {
        b[i] = test_rand(&seed) - 0.5;
        for (int j = 0; j < n; j++) {
            double s = 0;
            for (int k = 0; k < n; k++) s += B[i * n + k] * B[j * n + k];
            A[i * n + j] = s / n + (i == j);
        }
    }
}

static void check_solution(int n, const double *A, const double *b, const double *x)
{
    for (int r = 0; r < n; r++) {
        double s = 0;
        for (int k = 0; k < n; k++) s += A[r * n + k] * x[k];
        assert_close(s, b[r], 1e-13, 0);
    }
}

static void test_spd_solve(void **state)
{
    (void)state;
    double A[9] = { 4, 1, 0, 1, 3, 1, 0, 1, 2 }, b[3] = { 1, 2, 3 }, x[3];
    assert_int_equal(dhe_spd_solve(3, A, b, x, NULL), 0);
    check_solution(3, A, b, x);
    double S[4] = { 1, 1, 1, 1 };   /* singular */
    assert_int_equal(dhe_spd_solve(2, S, b, x, NULL), 1);
    double I[4] = { 1, 2, 2, 1 };   /* indefinite */
    assert_int_equal(dhe_spd_solve(2, I, b, x, NULL), 1);
}

/* beyond DHE_SMALL: the dynamic path in the workspace, the same answers */
static void test_spd_solve_large(void **state)
{
    (void)state;
    static double A[50 * 50], b[50], x[50];
    spd_matrix(50, 11, A, b);
    assert_int_equal(dhe_spd_solve(50, A, b, x, NULL), 1);   /* no workspace: refused */
    dhe_ws *ws = dhe_ws_alloc(50, DHE_SPD);
    assert_non_null(ws);
    assert_int_equal(dhe_spd_solve(50, A, b, x, ws), 0);
    check_solution(50, A, b, x);
    A[0] = -1;
    assert_int_equal(dhe_spd_solve(50, A, b, x, ws), 1);
    dhe_ws_free(ws);
}

/* a pivot below the smallest normal double is no pivot: an all-subnormal D is singular
 * (Eigen's solve would take every row as zero and give x = 0), on both paths; tiny normal
 * numbers still solve */
static void test_spd_subnormal(void **state)
{
    (void)state;
    static double A[50 * 50], b[50], x[50];
    dhe_ws *ws = dhe_ws_alloc(50, DHE_SPD);
    int sizes[2] = { 3, 50 };
    for (int t = 0; t < 2; t++) {
        int n = sizes[t];
        for (double scale = 1e-310; scale < 1e-290; scale *= 1e10) {
            spd_matrix(n, 5, A, b);
            for (int i = 0; i < n * n; i++) A[i] *= scale;
            for (int i = 0; i < n; i++) x[i] = 7;
            int rc = dhe_spd_solve(n, A, b, x, ws);
            if (scale < DBL_MIN) {
                assert_int_equal(rc, 1);
                for (int i = 0; i < n; i++) assert_true(x[i] == 7);   /* untouched */
            } else {
                assert_int_equal(rc, 0);
                for (int i = 0; i < n; i++) assert_true(isfinite(x[i]) && x[i] != 0);
                double s = 0;
                for (int k = 0; k < n; k++) s += A[k] / scale * x[k] * scale;
                assert_close(s, b[0], 1e-12, 1e-12);
            }
        }
    }
    dhe_ws_free(ws);
}

static void test_sym_eig(void **state)
{
    (void)state;
    /* eigenvalues of [[2,1,0],[1,2,0],[0,0,5]]: 1 3 5 */
    double A[9] = { 2, 1, 0, 1, 2, 0, 0, 0, 5 }, w[3];
    assert_int_equal(dhe_sym_eig(3, A, w), 0);
    assert_close(w[0], 1, 1e-15, 0);
    assert_close(w[1], 3, 1e-15, 0);
    assert_close(w[2], 5, 1e-15, 0);
    static double B[9 * 9], v[9];
    assert_int_equal(dhe_sym_eig(DHE_SMALL + 1, B, v), 1);   /* small matrices only */
}

/* no allocation per call on either path: n up to DHE_SMALL on the stack, beyond in the
 * workspace made once (the per-record loop relies on it) */
static void test_no_allocation_per_call(void **state)
{
    (void)state;
#ifdef __SANITIZE_ADDRESS__
    __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
#endif
    static double J[6 * 128], sigma[6], U[36], V[128 * 128], D[128 * 128], b[128], x[128], w[8];
    static const int sizes[] = { 1, 2, 3, 6, 7, 8, 9, 16, 50, 128 };
    enum { NS = sizeof sizes / sizeof sizes[0] };
    dhe_ws *ws[NS];
    for (int t = 0; t < NS; t++) ws[t] = dhe_ws_alloc(sizes[t], DHE_SVD | DHE_SPD);
    unsigned long long seed = 7;
    for (int i = 0; i < 6 * 128; i++) J[i] = test_rand(&seed) - 0.5;
    long before = nalloc;
    for (int rep = 0; rep < 3; rep++)
        for (int t = 0; t < NS; t++) {
            int n = sizes[t];
            spd_matrix(n, 3 + rep, D, b);
            for (int m = 1; m <= 6; m++) assert_int_equal(dhe_svd(m, n, J, sigma, U, V, ws[t]), 0);
            assert_int_equal(dhe_spd_solve(n, D, b, x, ws[t]), 0);
            if (rep == 0) check_solution(n, D, b, x);
            if (n <= DHE_SMALL) assert_int_equal(dhe_sym_eig(n, D, w), 0);
        }
    assert_int_equal(nalloc - before, 0);
    for (int t = 0; t < NS; t++) dhe_ws_free(ws[t]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_svd_values_and_vectors),
        cmocka_unit_test(test_spd_solve),
        cmocka_unit_test(test_spd_solve_large),
        cmocka_unit_test(test_spd_subnormal),
        cmocka_unit_test(test_sym_eig),
        cmocka_unit_test(test_no_allocation_per_call),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
