/* test_robotfile.c - what the compiler makes of robot file text: expressions, couplings,
 * units, chains, transforms; and where it reports what is wrong. */
#include "check.h"
#include "kin.h"
#include "model.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static dh_model *from(const char *text, dh_diag *d)
{
    return dh_load_buffer("t.dh", text, strlen(text), d);
}

#define HEAD "robot t\nconvention standard\nangles deg\n"

static void test_affine_expressions(void **state)
{
    (void)state;
    dh_diag d;
    dh_model *m = from(HEAD "param l1 0.5\n"
                       "link l1 + q1 0 90 0\n"              /* prismatic, d = 0.5 + q1 */
                       "link 0 1 0 q3 - q2 + 180\n"          /* revolute, coupled, spaces */
                       "link 0 0 -90 -q2\n"
                       "link 0 2*l1 0 (q2+q3)/2-90\n", &d);
    if (!m) print_error("%d:%d: %s\n", d.line, d.col, d.msg);
    assert_non_null(m);
    assert_int_equal(m->nq, 3);
    assert_int_equal(m->nlink, 4);
    assert_int_equal(m->link_type[0], DH_PRISMATIC);
    assert_close(m->link_d0[0], 0.5, 0, 0);
    assert_int_equal(m->link_type[1], DH_REVOLUTE);
    assert_close(m->link_theta0[1], M_PI, 0, 1e-16);
    assert_int_equal(m->term_first[2] - m->term_first[1], 2);
    double q[3] = { 0.1, 0.2, 0.7 }, v[4];
    dh_link_vars(m, q, v);
    assert_close(v[0], 0.1, 0, 0);
    assert_close(v[1], 0.5, 1e-16, 0);
    assert_close(v[2], -0.2, 0, 0);
    assert_close(v[3], 0.45, 1e-16, 0);
    assert_close(m->link_theta0[3], -M_PI / 2, 0, 1e-16);
    assert_close(m->link_alpha[2], -M_PI / 2, 0, 1e-16);
    assert_close(m->link_a[3], 1, 0, 0);
    assert_int_equal(m->q_revolute[0], 0);
    assert_int_equal(m->q_revolute[1], 1);
    dh_free(m);
}

static void test_units_limits_configs(void **state)
{
    (void)state;
    dh_diag d;
    dh_model *m = from(HEAD "link 0.1 0 0 q1\nlink q2 0 0 0\n"
                       "limit q1 -90 90\nlimit q2 0 0.5\nconfig up 45 0.25\n"
                       "gravity 0 -9.81 0\ntask x y\n", &d);
    assert_non_null(m);
    assert_close(m->q_lo[0], -M_PI / 2, 0, 1e-16);
    assert_close(m->q_hi[1], 0.5, 0, 0);   /* prismatic: metres, not degrees */
    assert_int_equal(dh_config_find(m, "up"), 0);
    assert_close(m->config_q[0], M_PI / 4, 0, 1e-16);
    assert_close(m->config_q[1], 0.25, 0, 0);
    assert_close(m->gravity[1], -9.81, 0, 0);
    assert_int_equal(m->task, DH_TX | DH_TY);
    assert_int_equal(m->ntask, 2);
    dh_free(m);
}

/* two chains from a base transform, and a named tool with rotations */
static void test_chains_base_tool(void **state)
{
    (void)state;
    dh_diag d;
    dh_model *m = from(HEAD "base tz 1\nchain a\nlink 0 1 0 q1\ntool hand tx 0.5 rz 90\n"
                       "chain b\nlink 0 2 0 q2\n", &d);
    assert_non_null(m);
    assert_int_equal(m->nchain, 2);
    assert_int_equal(m->tool_chain, 0);
    assert_string_equal(m->tool_name, "hand");
    dh_kin *k = dh_kin_alloc(m);
    double q[2] = { M_PI / 2, 0 };
    dh_fk(m, q, k);
    /* link 1 along y, then 0.5 further along the link's x (now y), turned 90 deg more */
    assert_close(k->tool.p[0], 0, 1e-15, 0);
    assert_close(k->tool.p[1], 1.5, 1e-15, 0);
    assert_close(k->tool.p[2], 1, 0, 0);
    assert_close(k->tool.R[0], -1, 1e-15, 0);   /* x axis points to -x */
    assert_close(k->frame[1].p[0], 2, 1e-15, 0); /* chain b: its own link only */
    dh_kin_free(k);
    dh_free(m);
}

static void test_modified_convention(void **state)
{
    (void)state;
    dh_diag d;
    /* Craig: A = Rx(alpha) Tx(a) Rz(theta) Tz(d): alpha -90 turns z onto y, then d moves along it */
    dh_model *m = from("robot t\nconvention modified\nangles deg\nlink 0.3 0.2 -90 q1\n", &d);
    assert_non_null(m);
    dh_kin *k = dh_kin_alloc(m);
    double q[1] = { 0 };
    dh_fk(m, q, k);
    assert_close(k->tool.p[0], 0.2, 0, 0);
    assert_close(k->tool.p[1], 0.3, 1e-16, 0);
    assert_close(k->tool.p[2], 0, 1e-16, 0);
    dh_kin_free(k);
    dh_free(m);
}

struct bad { const char *text; int line, col; const char *msg; };

static void test_errors_name_their_position(void **state)
{
    (void)state;
    static const struct bad cases[] = {
        { HEAD "link 0 0 0 q1*q2\n", 4, 14, "not affine in the joint variables" },
        { HEAD "link q1 0 0 q2\n", 4, 6, "joint variable in both theta and d" },
        { HEAD "link 0 0 0 q1 + l9\n", 4, 17, "undefined name 'l9'" },
        { HEAD "link 0 0 0\n", 4, 11, "link D A ALPHA THETA: expected 4 fields, got 3: '0' '0' '0'" },
        { HEAD "link 0 0 0 q1\nlnk 0 0 0 q2\n", 5, 1, "unknown directive 'lnk'" },
        { HEAD "link 0 0 0 q1\nbody 1 -2 0 0 0\n", 5, 8, "negative mass" },
        { HEAD "link 0 0 0 q1\nrobot u\n", 5, 1, "duplicate 'robot' (first at line 1)" },
        { HEAD "link 0 0 0 q2\n", 4, 12, "q2 is used, but q1 is never used" },
        { HEAD "link 0 0 1.2.3 q1\n", 4, 10, "bad number '1.2.3'" },
        { HEAD "link 0 0 0 q1\nconfig c 1 2\n", 5, 8, "config 'c' has 2 values, the robot has 1 coordinates" },
        { HEAD "link 0 a1 0 q1\n", 4, 8, "undefined name 'a1'" },
        { HEAD "link 0 q1 0 0\n", 4, 8, "joint variable not allowed in a (only theta or d may hold one)" },
        { HEAD "link 0 0 0 q1\nbody 1 1 0 0 0 1 1 1 2 0 0\n", 5, 16, "inertia tensor is not positive semi-definite (smallest eigenvalue -1)" },
        { "", 1, 1, "empty robot file: no 'robot' and no 'link'" },
        { HEAD "link 0 0 0 q1 \x01\n", 4, 15, "invalid control byte 0x01" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        dh_diag d;
        dh_model *m = from(cases[i].text, &d);
        if (m || d.line != cases[i].line || d.col != cases[i].col || strcmp(d.msg, cases[i].msg)) {
            print_error("case %zu: got %d:%d: %s\n", i, d.line, d.col, d.msg);
            dh_free(m);
            fail();
        }
    }
}

/* the number of lines of text holding needle */
static int count_lines(const char *text, const char *needle)
{
    int n = 0;
    for (const char *p = text; (p = strstr(p, needle)); p++) n++;
    return n;
}

/* 16 MiB of one directive: param and config names are hashed, so loading stays linear
 * (a list search took 35 s for 120k params).  the time is printed, not asserted */
static void test_big_files_load(void **state)
{
    (void)state;
    const size_t want = 16 << 20;
    const char *kinds[2] = { "param", "config" };
    for (int k = 0; k < 2; k++) {
        char *buf = malloc(want + 256);
        assert_non_null(buf);
        size_t n = (size_t)sprintf(buf, "robot big\nconvention standard\nangles deg\n");
        int count = 0;
        while (n + 64 < want - 64) {
            if (k == 0) n += (size_t)sprintf(buf + n, "param p%d %d\n", count, count % 7);
            else n += (size_t)sprintf(buf + n, "config c%d %d 1\n", count, count % 90);
            count++;
        }
        /* the last name is found, and a duplicate of the first one is still caught */
        if (k == 0) n += (size_t)sprintf(buf + n, "link 0 p%d 0 q1\nlink 0 1 0 q2\n", count - 1);
        else n += (size_t)sprintf(buf + n, "link 0 1 0 q1\nlink 0 1 0 q2\n");
        dh_diag d;
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        dh_model *m = dh_load_buffer("big.dh", buf, n, &d);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        if (!m) print_error("%d:%d: %s\n", d.line, d.col, d.msg);
        assert_non_null(m);
        printf("# %s: %d lines, %.1f MiB loaded in %.3f s\n", kinds[k], count, n / 1048576.0,
               (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
        if (k == 0) assert_close(m->link_a[0], (count - 1) % 7, 0, 0);
        else {
            assert_int_equal(m->nconfig, count);
            int last = dh_config_find(m, m->config_name[count - 1]);
            assert_int_equal(last, count - 1);
            assert_close(m->config_q[2 * last], ((count - 1) % 90) * M_PI / 180, 0, 1e-15);
        }
        dh_free(m);
        free(buf);
    }
}

static void test_duplicate_names_hashed(void **state)
{
    (void)state;
    dh_diag d;
    char text[1 << 16];
    size_t n = (size_t)sprintf(text, HEAD);
    for (int i = 0; i < 1000; i++) n += (size_t)sprintf(text + n, "param p%d 1\n", i);
    sprintf(text + n, "param p617 2\nlink 0 1 0 q1\n");
    assert_null(from(text, &d));
    assert_int_equal(d.line, 1004);
    assert_string_equal(d.msg, "duplicate param 'p617'");
    n = (size_t)sprintf(text, HEAD "link 0 1 0 q1\n");
    for (int i = 0; i < 1000; i++) n += (size_t)sprintf(text + n, "config c%d 1\n", i);
    sprintf(text + n, "config c998 2\n");
    assert_null(from(text, &d));
    assert_string_equal(d.msg, "duplicate config 'c998' (first at line 1003)");
}

/* more than 4 KiB of warnings: none is cut or lost (F15) */
static void test_warnings_unbounded(void **state)
{
    (void)state;
    char text[1 << 16];
    size_t n = (size_t)sprintf(text, HEAD "link 0 1 0 q1\nlimit q1 -10 10\n");
    for (int i = 0; i < 300; i++) n += (size_t)sprintf(text + n, "config out%d %d\n", i, 20 + i);
    dh_diag d;
    dh_model *m = from(text, &d);
    assert_non_null(m);
    assert_int_equal(m->nwarning, 300);
    assert_true(strlen(m->warnings) > 4096);
    assert_int_equal(count_lines(m->warnings, ": warning: config 'out"), 300);
    assert_non_null(strstr(m->warnings, "t.dh:305:15: warning: config 'out299': q1 is outside its limits\n"));
    dh_free(m);
    m = from(HEAD "link 0 1 0 q1\n", &d);
    assert_string_equal(m->warnings, "");
    assert_int_equal(m->nwarning, 0);
    dh_free(m);
}

/* an angle that looks like the other unit loads, with a warning that names the fix */
static void test_unit_warnings(void **state)
{
    (void)state;
    static const struct { const char *text; int n; const char *want; } cases[] = {
        { "robot t\nconvention standard\nlink 0 1 90 q1\n", 1,
          "t.dh:3:10: warning: alpha 90 is 90 rad: this file's angles are radians; did you mean 'angles deg'? (90 degrees is pi/2 in rad)\n" },
        { "robot t\nconvention standard\nangles rad\nlink 0 1 0 q1 - 180\n", 1,
          "t.dh:4:12: warning: theta offset -180 is -180 rad: this file's angles are radians; did you mean 'angles deg'? (-180 degrees is -pi in rad)\n" },
        { "robot t\nconvention standard\nlink 0 1 0 q1\nlimit q1 -170 170\n", 1,
          "t.dh:4:10: warning: limits of revolute q1 [-170, 170] go beyond 2*pi: this file's angles are radians; did you mean 'angles deg'?\n" },
        { HEAD "link 0 1 pi/2 q1\n", 1,
          "t.dh:4:10: warning: alpha uses pi, but this file's angles are degrees: it is 1.5708 degrees here; write 90 (degrees), or use 'angles rad'\n" },
        { HEAD "param h 2*pi/3\nlink 0 1 0 q1 + h\nconfig c -pi/4\n", 2,
          "t.dh:6:10: warning: this angle uses pi, but this file's angles are degrees: it is -0.785398 degrees here; write -45 (degrees), or use 'angles rad'\n" },
        /* no warning: radians with pi, small rad values, a prismatic limit, 180/pi in degrees */
        { "robot t\nconvention standard\nlink 0 1 pi/2 q1 + pi\nlink q2 0 0 0\nlimit q1 -3 3\nlimit q2 0 100\n", 0, "" },
        { HEAD "param rad 180/pi\nlink 0 1 90 q1\nlimit q1 -2.9*rad 2.9*rad\nconfig c 1*rad\n", 0, "" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        dh_diag d;
        dh_model *m = from(cases[i].text, &d);
        if (!m) print_error("case %zu: %d:%d: %s\n", i, d.line, d.col, d.msg);
        assert_non_null(m);
        if (m->nwarning != cases[i].n || !strstr(m->warnings, cases[i].want)) {
            print_error("case %zu: %d warnings:\n%s", i, m->nwarning, m->warnings);
            dh_free(m);
            fail();
        }
        dh_free(m);
    }
}

/* 'body N planar m cx cy Izz' is the full form with zeros, and does not warn */
static void test_planar_body(void **state)
{
    (void)state;
    dh_diag d;
    dh_model *a = from(HEAD "link 0 1 0 q1\nlink 0 1 0 q2\nbody 1 planar 2 -0.5 0.1 0.17\n"
                       "body 2 1.5 -0.4 0 0 0 0 0.05 0 0 0\n", &d);
    assert_non_null(a);
    assert_int_equal(a->nwarning, 1);   /* the full form with only Izz still warns */
    assert_non_null(strstr(a->warnings, "t.dh:7:21: warning: inertia of link 2 breaks the triangle inequality"));
    assert_close(a->mass[0], 2, 0, 0);
    double com[3] = { -0.5, 0.1, 0 }, I[9] = { 0, 0, 0, 0, 0, 0, 0, 0, 0.17 };
    for (int k = 0; k < 3; k++) assert_close(a->com[k], com[k], 0, 0);
    for (int k = 0; k < 9; k++) assert_close(a->inertia[k], I[k], 0, 0);
    dh_free(a);
    assert_null(from(HEAD "link 0 1 0 q1\nbody 1 planar 2 -0.5 0 -0.1\n", &d));
    assert_int_equal(d.col, 24);
    assert_string_equal(d.msg, "inertia tensor is not positive semi-definite (smallest eigenvalue -0.1)");
    assert_null(from(HEAD "link 0 1 0 q1\nbody 1 planar 2 -0.5 0 0 0\n", &d));
    assert_string_equal(d.msg, "body LINK planar MASS CX CY IZZ: unexpected field '0'");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_affine_expressions),
        cmocka_unit_test(test_units_limits_configs),
        cmocka_unit_test(test_chains_base_tool),
        cmocka_unit_test(test_modified_convention),
        cmocka_unit_test(test_errors_name_their_position),
        cmocka_unit_test(test_big_files_load),
        cmocka_unit_test(test_duplicate_names_hashed),
        cmocka_unit_test(test_warnings_unbounded),
        cmocka_unit_test(test_unit_warnings),
        cmocka_unit_test(test_planar_body),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
