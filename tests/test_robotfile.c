/* test_robotfile.c - what the compiler makes of robot file text: expressions, couplings,
 * units, chains, transforms; and where it reports what is wrong. */
#include "check.h"
#include "kin.h"
#include "model.h"

#include <string.h>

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_affine_expressions),
        cmocka_unit_test(test_units_limits_configs),
        cmocka_unit_test(test_chains_base_tool),
        cmocka_unit_test(test_modified_convention),
        cmocka_unit_test(test_errors_name_their_position),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
