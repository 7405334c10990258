/* test_la.c - the Eigen shim: values against hand-made matrices, and no heap allocation
 * per call (the per-record loop relies on it). malloc is counted by wrapping glibc's. */
#include "check.h"
#include "la.h"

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
    assert_int_equal(dhe_svd(2, 3, A, sigma, U, V), 0);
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
}

static void test_spd_solve(void **state)
{
    (void)state;
    double A[9] = { 4, 1, 0, 1, 3, 1, 0, 1, 2 }, b[3] = { 1, 2, 3 }, x[3];
    assert_int_equal(dhe_spd_solve(3, A, b, x), 0);
    for (int r = 0; r < 3; r++) assert_close(A[3 * r] * x[0] + A[3 * r + 1] * x[1] + A[3 * r + 2] * x[2], b[r], 1e-15, 0);
    double S[4] = { 1, 1, 1, 1 };   /* singular */
    assert_int_equal(dhe_spd_solve(2, S, b, x), 1);
    double I[4] = { 1, 2, 2, 1 };   /* indefinite */
    assert_int_equal(dhe_spd_solve(2, I, b, x), 1);
}

static void test_no_allocation_per_call(void **state)
{
    (void)state;
#ifdef __SANITIZE_ADDRESS__
    __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
#endif
    static double J[6 * 128], sigma[6], U[36], V[128 * 128], D[128 * 128], b[128], x[128];
    unsigned long long seed = 7;
    for (int i = 0; i < 6 * 128; i++) J[i] = test_rand(&seed) - 0.5;
    for (int i = 0; i < 128; i++) b[i] = 1;
    long before = nalloc;
    for (int n = 1; n <= 128; n *= 2) {
        memset(D, 0, sizeof D);
        for (int i = 0; i < n; i++) D[(n + 1) * i] = 2 + i;
        assert_int_equal(dhe_svd(6, n, J, sigma, U, V), 0);
        assert_int_equal(dhe_svd(2, n, J, sigma, U, V), 0);
        assert_int_equal(dhe_spd_solve(n, D, b, x), 0);
    }
    assert_int_equal(nalloc - before, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_svd_values_and_vectors),
        cmocka_unit_test(test_spd_solve),
        cmocka_unit_test(test_no_allocation_per_call),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
