/* check.h - the one tolerance rule and the one random generator of the C and C++ tests,
 * and the cmocka assertions built on them (cmocka 1.1.5 has no assert_double_equal).
 * the rule: |a - b| <= abs + rel * max(|a|, |b|); a failure prints both values. */
#ifndef DH_TEST_CHECK_H
#define DH_TEST_CHECK_H
#include <math.h>

static inline int test_near(double a, double b, double abs_tol, double rel_tol)
{
    return fabs(a - b) <= abs_tol + rel_tol * fmax(fabs(a), fabs(b));
}

/* a fixed-seed generator, the same on every machine: uniform in [0, 1), 53 bits */
static inline double test_rand(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

static inline double test_uniform(unsigned long long *s, double lo, double hi)
{
    return lo + (hi - lo) * test_rand(s);
}

#ifndef __cplusplus
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <cmocka.h>

#define assert_close(a, b, abs_tol, rel_tol) \
    assert_close_at((a), (b), (abs_tol), (rel_tol), #a, __FILE__, __LINE__)
/* absolute tolerance, a label made at run time (which robot, which entry) */
#define assert_near(got, want, tol, what) \
    assert_close_at((got), (want), (tol), 0, (what), __FILE__, __LINE__)

static inline void assert_close_at(double a, double b, double abs_tol, double rel_tol,
                                   const char *what, const char *file, int line)
{
    if (!test_near(a, b, abs_tol, rel_tol)) {
        print_error("%s: %.17g != %.17g (diff %.3g, tol %.3g + %.3g rel)\n", what, a, b,
                    fabs(a - b), abs_tol, rel_tol);
        _fail(file, line);
    }
}

/* one test per robot, so a failure names its robot and the other robots still run:
 * appends "NAME ROBOT" entries to tests[*n], each with its robot as *state.  run them with
 * test_run_group(name, tests, n) */
static inline void test_each_robot(struct CMUnitTest *tests, int *n, const char *name,
                                   CMUnitTestFunction f, const char *const *robots, int nrobots)
{
    static char names[512][96];
    static int used;
    for (int i = 0; i < nrobots && used < 512; i++, used++) {
        snprintf(names[used], sizeof names[0], "%s %s", name, robots[i]);
        tests[(*n)++] = (struct CMUnitTest){ names[used], f, NULL, NULL, (void *)robots[i] };
    }
}
#define test_run_group(name, tests, n) _cmocka_run_group_tests((name), (tests), (size_t)(n), NULL, NULL)
#endif
#endif
