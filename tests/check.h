/* check.h - tolerance assertions for cmocka 1.1.5 (no assert_double_equal there):
 * pass when |a - b| <= abs + rel * max(|a|, |b|), and print both values otherwise. */
#ifndef DH_TEST_CHECK_H
#define DH_TEST_CHECK_H
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <cmocka.h>

#define assert_close(a, b, abs_tol, rel_tol) \
    assert_close_at((a), (b), (abs_tol), (rel_tol), #a, __FILE__, __LINE__)

static inline void assert_close_at(double a, double b, double abs_tol, double rel_tol,
                                   const char *what, const char *file, int line)
{
    double d = fabs(a - b), s = fmax(fabs(a), fabs(b));
    if (!(d <= abs_tol + rel_tol * s)) {
        print_error("%s: %.17g != %.17g (diff %.3g)\n", what, a, b, d);
        _fail(file, line);
    }
}

/* a fixed-seed generator, the same on every machine */
static inline double test_rand(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}
#endif
