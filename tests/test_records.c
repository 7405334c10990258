/* test_records.c - record lines -> doubles: numbers, separators, configurations, constant
 * expressions, the --deg mask, and error messages that name the token. */
#include "check.h"
#include "records.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* a three-coordinate robot with two named configurations */
static const char ROBOT[] =
    "format 1\nrobot r3\nconvention standard\nangles rad\n"
    "link 0 1 0 q1\nlink 0 1 0 q2\nlink q3 0 0 0\n"
    "config home 0.5 -0.25 0.125\nconfig up 1 2 3\n";

static dh_model *model;

static int setup(void **st)
{
    (void)st;
    dh_diag d;
    model = dh_load_buffer("r3.dh", ROBOT, sizeof ROBOT - 1, &d);
    if (!model) print_error("%d:%d: %s\n", d.line, d.col, d.msg);
    return model ? 0 : -1;
}

static int teardown(void **st)
{
    (void)st;
    dh_free(model);
    return 0;
}

/* parse s into out (max 16), returning the count; msg and blank as the parser left them */
static int parse(const char *s, const unsigned char *deg, double *out, int *blank, char *msg)
{
    return dh_parse_record(model, s, strlen(s), out, 16, deg, blank, msg, 200);
}

static void expect_values(const char *s, const unsigned char *deg, int n, const double *want)
{
    double out[16];
    char msg[200];
    int blank;
    int got = parse(s, deg, out, &blank, msg);
    if (got != n) print_error("'%s': %d values (%s)\n", s, got, msg);
    assert_int_equal(got, n);
    assert_int_equal(blank, 0);
    for (int i = 0; i < n; i++) assert_close(out[i], want[i], 0, 1e-15);
}

static void expect_error(const char *s, const char *want)
{
    double out[16];
    char msg[200];
    int blank;
    int got = parse(s, NULL, out, &blank, msg);
    if (got != -1 || strcmp(msg, want)) print_error("'%s': got %d '%s'\n     want '%s'\n", s, got, msg, want);
    assert_int_equal(got, -1);
    assert_string_equal(msg, want);
}

static void test_numbers_and_separators(void **st)
{
    (void)st;
    expect_values("1 -2.5 3e-3", NULL, 3, (double[]){ 1, -2.5, 3e-3 });
    expect_values("  1,2\t,  3  ", NULL, 3, (double[]){ 1, 2, 3 });
    expect_values("+.5 -0 1E2 # a comment", NULL, 3, (double[]){ 0.5, -0.0, 100 });
    expect_values("0.1 0.2 0.3 0.4", NULL, 4, (double[]){ 0.1, 0.2, 0.3, 0.4 });
    double out[16];
    char msg[200];
    int blank;
    assert_int_equal(parse("   ", NULL, out, &blank, msg), 0);
    assert_int_equal(blank, 1);
    assert_int_equal(parse("# only a comment", NULL, out, &blank, msg), 0);
    assert_int_equal(blank, 1);
}

static void test_configurations(void **st)
{
    (void)st;
    expect_values("home", NULL, 3, (double[]){ 0.5, -0.25, 0.125 });
    expect_values("up,home", NULL, 6, (double[]){ 1, 2, 3, 0.5, -0.25, 0.125 });
    /* a configuration is radians already: --deg leaves it */
    unsigned char deg[16] = { 1, 1, 0, 1, 1, 0 };
    expect_values("home 90 -90 7", deg, 6, (double[]){ 0.5, -0.25, 0.125, M_PI / 2, -M_PI / 2, 7 });
}

static void test_expressions(void **st)
{
    (void)st;
    expect_values("pi/2 -pi/4 2*pi/3", NULL, 3, (double[]){ M_PI / 2, -M_PI / 4, 2 * M_PI / 3 });
    expect_values("-(1+2)*3 --1 1-2-3", NULL, 3, (double[]){ -9, 1, -4 });
    expect_values("8/2/2 2*3+4*5 ((pi))", NULL, 3, (double[]){ 2, 26, M_PI });
    expect_values("pi,-pi,+pi", NULL, 3, (double[]){ M_PI, -M_PI, M_PI });
    expect_values("1e-3*2 .5*4 home", NULL, 5, (double[]){ 2e-3, 2, 0.5, -0.25, 0.125 });
}

static void test_deg_mask(void **st)
{
    (void)st;
    unsigned char deg[16] = { 1, 0, 1 };
    expect_values("90 90 45*2", deg, 3, (double[]){ M_PI / 2, 90, M_PI / 2 });
    /* an expression is in the record's unit, so pi at a degree position is pi degrees,
     * and the parser says so in msg (a warning: the record is good) */
    double out[16];
    char msg[200];
    int blank;
    assert_int_equal(parse("pi/2 pi 0", deg, out, &blank, msg), 3);
    assert_close(out[0], M_PI / 2 * M_PI / 180, 0, 1e-15);
    assert_close(out[1], M_PI, 0, 1e-15);
    assert_string_equal(msg, "warning: --deg reads 'pi/2' as 1.5708 degrees; for pi/2 rad write 90");
    /* pi at a radian position only: no warning */
    assert_int_equal(parse("0 pi/2 0", deg, out, &blank, msg), 3);
    assert_string_equal(msg, "");
    assert_int_equal(parse("1 2 3", deg, out, &blank, msg), 3);
    assert_string_equal(msg, "");
    /* values beyond max are counted, never stored, and the mask (max long) is not read
     * there (found by fuzz_record under ASan: an expression past the end of the mask) */
    unsigned char *mask = malloc(2);
    mask[0] = mask[1] = 1;
    double two[2];
    assert_int_equal(dh_parse_record(model, "90 pi 2*pi pi/2", 15, two, 2, mask, &blank, msg, sizeof msg), 4);
    assert_close(two[0], M_PI / 2, 0, 1e-15);
    assert_close(two[1], M_PI * M_PI / 180, 0, 1e-15);
    free(mask);
}

static void test_errors_name_the_token(void **st)
{
    (void)st;
    expect_error("0 pi/ 1", "bad value 'pi/': expected a number, pi or '(' at column 6");
    expect_error("(1+2", "bad value '(1+2': expected ')' at column 5");
    expect_error("1 2*pi)", "bad value '2*pi)': unbalanced ')' at column 7");
    expect_error("1/0", "bad value '1/0': division by zero at column 2");
    expect_error("2*q1", "bad value '2*q1': pi is the only name in a value at column 3");
    expect_error("2*inf", "bad value '2*inf': pi is the only name in a value at column 3");
    expect_error("2pi", "bad value '2pi': a product needs '*' (2*pi) at column 2");
    expect_error("1.5.2*pi", "bad value '1.5.2*pi': bad number at column 1");
    expect_error("1e300*1e300", "bad value '1e300*1e300': value is not finite at column 1");
    expect_error("2*1e999", "bad value '2*1e999': number out of range at column 3");
    /* tokens that are no expression keep the message of a bad number */
    expect_error("x", "not a number or a configuration of r3: 'x'");
    expect_error("pie", "not a number or a configuration of r3: 'pie'");
    expect_error("1+", "not a number or a configuration of r3: '1+'");
    expect_error("-inf", "not a number or a configuration of r3: '-inf'");
    expect_error("1e999", "number out of range '1e999'");
    /* parentheses nested deeper than a robot file allows */
    char deep[200];
    memset(deep, '(', 65);
    strcpy(deep + 65, "1");
    memset(deep + 66, ')', 65);
    deep[131] = 0;
    double out[16];
    char msg[200];
    int blank;
    assert_int_equal(parse(deep, NULL, out, &blank, msg), -1);
    assert_non_null(strstr(msg, "parentheses nested too deeply (max 64) at column 65"));
    deep[0] = ' ';
    deep[130] = 0;
    assert_int_equal(parse(deep, NULL, out, &blank, msg), 1);
    assert_close(out[0], 1, 0, 0);
}

static void test_looks_like_value(void **st)
{
    (void)st;
    const char *values[] = { "-1", "-.5", "-pi", "-pi/2", "-(1+2)", "-2*pi/3", "-pi/", "-1x", "0", "pi" };
    const char *options[] = { "-f", "-h", "--deg", "--1", "--pi", "-pie", "-p", "-", "ur5", "-q1" };
    for (size_t i = 0; i < sizeof values / sizeof *values; i++)
        if (!dh_looks_like_value(values[i])) { print_error("'%s' is a value\n", values[i]); fail(); }
    for (size_t i = 0; i < sizeof options / sizeof *options; i++)
        if (dh_looks_like_value(options[i])) { print_error("'%s' is no value\n", options[i]); fail(); }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_numbers_and_separators),
        cmocka_unit_test(test_configurations),
        cmocka_unit_test(test_expressions),
        cmocka_unit_test(test_deg_mask),
        cmocka_unit_test(test_errors_name_the_token),
        cmocka_unit_test(test_looks_like_value),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
