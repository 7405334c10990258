/* test_lcm.c - LCM without a network: memq:// and file:// providers.
 *
 * the decoding side here is the generated code (lcm-gen), flattened in the order the
 * plain output prints, so "publish -> decode == the stdout record parsed back" compares
 * the two paths bit for bit.  packets for serve are checked against hand-made malformed
 * ones and a fixed-seed fuzz.
 *
 * the same program is the C peer of tests/test_lcm_netns.sh (no cmocka there):
 *   test_lcm gen N SEED [GROUPS]            N lines of GROUPS x 6 UR5 values (%.17g)
 *   test_lcm sub URL CHANNEL N REF READY    receive N results, compare with REF (plain)
 *   test_lcm req URL LISTEN REPLY N RATE QFILE REF READY
 *                                           N joint states from QFILE, the answers vs REF
 *   test_lcm inject URL CHANNEL             malformed joint states; prints how many
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>
#include <lcm/eventlog.h>

#include "check.h"
#include "cli.h"
#include "lcmio.h"
#include "model.h"

#include "dhsolve_dynamics_t.h"
#include "dhsolve_item_t.h"
#include "dhsolve_jacobian_t.h"
#include "dhsolve_joint_state_t.h"
#include "dhsolve_pose_t.h"
#include "dhsolve_record_t.h"

/* ---- decoded message -> numbers in plain order ---- */

#define MAXV 4096

typedef struct {
    int type;               /* enum dhl_type, -1 unknown */
    int64_t utime, seq;
    char robot[64];
    int n;                  /* numbers in v */
    double v[MAXV];
} flat;

static void put(flat *f, double x) { if (f->n < MAXV) f->v[f->n++] = x; }
static void put_rows(flat *f, double **r, int rows, int cols)
{
    for (int i = 0; i < rows; i++) for (int j = 0; j < cols; j++) put(f, r[i][j]);
}

/* decode with the generated code; 0, or -1 when the data is no dhsolve message */
static int decode_flat(const void *data, int len, flat *f)
{
    memset(f, 0, sizeof *f);
    f->type = -1;
    if (len < 8) return -1;
    const unsigned char *p = data;
    int64_t h = 0;
    for (int i = 0; i < 8; i++) h = (int64_t)((uint64_t)h << 8 | p[i]);
#define META(m) do { f->utime = (m).utime; f->seq = (m).seq; snprintf(f->robot, sizeof f->robot, "%s", (m).robot); } while (0)
    if (h == __dhsolve_pose_t_get_hash()) {
        dhsolve_pose_t m;
        memset(&m, 0, sizeof m);
        if (dhsolve_pose_t_decode(data, 0, len, &m) < 0) return -1;
        META(m); f->type = DHL_POSE;
        put_rows(f, m.frames, m.nframes, 16);
        for (int i = 0; i < 16; i++) put(f, m.T[i / 4][i % 4]);
        dhsolve_pose_t_decode_cleanup(&m);
    } else if (h == __dhsolve_jacobian_t_get_hash()) {
        dhsolve_jacobian_t m;
        memset(&m, 0, sizeof m);
        if (dhsolve_jacobian_t_decode(data, 0, len, &m) < 0) return -1;
        META(m); f->type = DHL_JACOBIAN;
        put_rows(f, m.J, m.rows, m.cols);
        if (m.rank >= 0) {
            put(f, m.rank); put(f, m.full); put(f, m.singular); put(f, m.manipulability); put(f, m.condition);
            for (int i = 0; i < m.nsigma; i++) put(f, m.sigma[i]);
        }
        dhsolve_jacobian_t_decode_cleanup(&m);
    } else if (h == __dhsolve_dynamics_t_get_hash()) {
        dhsolve_dynamics_t m;
        memset(&m, 0, sizeof m);
        if (dhsolve_dynamics_t_decode(data, 0, len, &m) < 0) return -1;
        META(m); f->type = DHL_DYNAMICS;
        put_rows(f, m.D, m.nD, m.nD);
        put_rows(f, m.C, m.nC, m.nC);
        for (int i = 0; i < m.ng; i++) put(f, m.g[i]);
        for (int i = 0; i < m.nchristoffel; i++) put_rows(f, m.christoffel[i], m.nchristoffel, m.nchristoffel);
        for (int i = 0; i < m.ntau; i++) put(f, m.tau[i]);
        for (int i = 0; i < m.nqdd; i++) put(f, m.qdd[i]);
        dhsolve_dynamics_t_decode_cleanup(&m);
    } else if (h == __dhsolve_joint_state_t_get_hash()) {
        dhsolve_joint_state_t m;
        memset(&m, 0, sizeof m);
        if (dhsolve_joint_state_t_decode(data, 0, len, &m) < 0) return -1;
        META(m); f->type = DHL_JOINT_STATE;
        for (int i = 0; i < m.n; i++) put(f, m.q[i]);
        for (int i = 0; i < m.nqd; i++) put(f, m.qd[i]);
        for (int i = 0; i < m.nqdd; i++) put(f, m.qdd[i]);
        for (int i = 0; i < m.ntau; i++) put(f, m.tau[i]);
        dhsolve_joint_state_t_decode_cleanup(&m);
    } else if (h == __dhsolve_record_t_get_hash()) {
        dhsolve_record_t m;
        memset(&m, 0, sizeof m);
        if (dhsolve_record_t_decode(data, 0, len, &m) < 0) return -1;
        META(m); f->type = DHL_RECORD;
        for (int i = 0; i < m.nitems; i++)
            if (m.items[i].kind != DH_ITEM_LIST && m.items[i].kind != DH_ITEM_STRING)
                for (int k = 0; k < m.items[i].nv; k++) put(f, m.items[i].v[k]);
        dhsolve_record_t_decode_cleanup(&m);
    } else return -1;
#undef META
    return 0;
}

/* the same double: NaN is NaN, and -0 is not 0 */
static int same(double a, double b)
{
    if (isnan(a) || isnan(b)) return isnan(a) && isnan(b);
    return a == b && signbit(a) == signbit(b);
}

/* ---- reference files: lines of numbers (dhsolve's plain output) ---- */

typedef struct {
    long nlines;
    long *first;            /* (nlines + 1) offsets into v */
    double *v;
} ref;

static int ref_load(ref *r, const char *path)
{
    memset(r, 0, sizeof *r);
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    size_t cap = 1 << 16, n = 0, lcap = 1024;
    r->v = malloc(cap * sizeof *r->v);
    r->first = malloc(lcap * sizeof *r->first);
    char *line = NULL;
    size_t lsize = 0;
    while (getline(&line, &lsize, f) > 0) {
        if ((size_t)r->nlines + 2 > lcap) { lcap *= 2; r->first = realloc(r->first, lcap * sizeof *r->first); }
        r->first[r->nlines++] = (long)n;
        char *s = line, *e;
        for (;;) {
            double x = strtod(s, &e);
            if (e == s) break;
            if (n == cap) { cap *= 2; r->v = realloc(r->v, cap * sizeof *r->v); }
            r->v[n++] = x;
            s = e;
        }
    }
    r->first[r->nlines] = (long)n;
    free(line);
    fclose(f);
    return 0;
}

static void ref_free(ref *r) { free(r->first); free(r->v); }

/* 1 when message f equals line k of r, number for number */
static int ref_match(const ref *r, long k, const flat *f)
{
    if (k < 0 || k >= r->nlines) return 0;
    long a = r->first[k], b = r->first[k + 1];
    if (b - a != f->n) return 0;
    for (long i = a; i < b; i++) if (!same(r->v[i], f->v[i - a])) return 0;
    return 1;
}

/* ---- running dhsolve ---- */

static const char *dhsolve_bin(void)
{
    const char *b = getenv("DHSOLVE");
    return b && b[0] ? b : "./dhsolve";
}

static char tmpdir[256];

static void make_tmpdir(void)
{
    if (tmpdir[0]) return;
    snprintf(tmpdir, sizeof tmpdir, "%s/test_lcm.XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); exit(2); }
}

static void remove_tmpdir(void)
{
    if (!tmpdir[0]) return;
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd)) {}
}

/* run a shell command; its exit status */
static int sh(const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    int r = system(cmd);
    return WIFEXITED(r) ? WEXITSTATUS(r) : 128;
}

static unsigned long long seed = 12345;

static void write_q_file(const char *path, int lines, int groups, int nq)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    for (int i = 0; i < lines; i++) {
        for (int k = 0; k < groups * nq; k++)
            fprintf(f, "%s%.17g", k ? " " : "", (test_rand(&seed) * 2 - 1) * (k < nq ? 3.0 : 2.0));
        fputc('\n', f);
    }
    fclose(f);
}

/* every event of a log, decoded, against the plain lines of out; returns events seen */
static long log_matches(const char *log, const char *channel, const char *out, int want_type, const char *robot)
{
    ref r;
    assert_int_equal(ref_load(&r, out), 0);
    lcm_eventlog_t *lg = lcm_eventlog_create(log, "r");
    assert_non_null(lg);
    lcm_eventlog_event_t *ev;
    long k = 0;
    static flat f;
    while ((ev = lcm_eventlog_read_next_event(lg))) {
        assert_string_equal(ev->channel, channel);
        assert_int_equal(decode_flat(ev->data, (int)ev->datalen, &f), 0);
        assert_int_equal(f.type, want_type);
        assert_int_equal(f.seq, k);
        assert_string_equal(f.robot, robot);
        assert_true(f.utime > 1000000000000000LL);     /* after 2001, in microseconds */
        if (!ref_match(&r, k, &f)) {
            print_error("%s: event %ld differs from line %ld of stdout\n", log, k, k + 1);
            fail();
        }
        k++;
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(lg);
    assert_int_equal(k, r.nlines);
    ref_free(&r);
    return k;
}

/* dhsolve VERB ROBOT --lcm=file://LOG?mode=w < input: each event == its stdout line */
static void binary_case(const char *verb, const char *robot, const char *opts, int groups, int nq,
                        const char *channel, int type, const char *name)
{
    make_tmpdir();
    char in[300], out[300], log[300];
    snprintf(in, sizeof in, "%s/%s.in", tmpdir, verb);
    snprintf(out, sizeof out, "%s/%s.out", tmpdir, verb);
    snprintf(log, sizeof log, "%s/%s.lcmlog", tmpdir, verb);
    write_q_file(in, 200, groups, nq);
    int rc = sh("%s %s %s %s --lcm='file://%s?mode=w' < '%s' > '%s'", dhsolve_bin(), verb, robot, opts, log, in, out);
    assert_int_equal(rc, 0);
    assert_int_equal(log_matches(log, channel, out, type, name), 200);
}

static void test_binary_fk(void **st) { (void)st; binary_case("fk", "robots/ur5.dh", "", 1, 6, "DHSOLVE_FK", DHL_POSE, "ur5"); }
static void test_binary_fk_all(void **st) { (void)st; binary_case("fk", "robots/ur5.dh", "--all --channel=POSES", 1, 6, "POSES", DHL_POSE, "ur5"); }
static void test_binary_jac(void **st) { (void)st; binary_case("jac", "robots/puma560.dh", "--limits ignore", 1, 6, "DHSOLVE_JAC", DHL_JACOBIAN, "puma560"); }
static void test_binary_rank(void **st) { (void)st; binary_case("rank", "robots/ur5.dh", "", 1, 6, "DHSOLVE_RANK", DHL_JACOBIAN, "ur5"); }
static void test_binary_dyn(void **st) { (void)st; binary_case("dyn", "robots/ur5.dh", "--christoffel", 2, 6, "DHSOLVE_DYN", DHL_DYNAMICS, "ur5"); }
static void test_binary_id(void **st) { (void)st; binary_case("id", "robots/ur5.dh", "", 3, 6, "DHSOLVE_ID", DHL_DYNAMICS, "ur5"); }
static void test_binary_fd(void **st) { (void)st; binary_case("fd", "robots/ur5.dh", "", 3, 6, "DHSOLVE_FD", DHL_DYNAMICS, "ur5"); }

/* sim makes its own records (t q qd energy drift): the generic record_t carries them */
static void test_binary_sim(void **st)
{
    (void)st;
    make_tmpdir();
    char out[300], log[300];
    snprintf(out, sizeof out, "%s/sim.out", tmpdir);
    snprintf(log, sizeof log, "%s/sim.lcmlog", tmpdir);
    assert_int_equal(sh("%s sim robots/ur5.dh qz 0.1 0 0 0 0 0 --steps 50 --lcm='file://%s?mode=w' > '%s'",
                        dhsolve_bin(), log, out), 0);
    assert_int_equal(log_matches(log, "DHSOLVE_SIM", out, DHL_RECORD, "ur5"), 51);
}

/* --quiet: the records go to LCM only; stdout stays empty */
static void test_binary_quiet(void **st)
{
    (void)st;
    make_tmpdir();
    char in[300], out[300], quiet[300], log[300];
    snprintf(in, sizeof in, "%s/quiet.in", tmpdir);
    snprintf(out, sizeof out, "%s/quiet.out", tmpdir);
    snprintf(quiet, sizeof quiet, "%s/quiet.stdout", tmpdir);
    snprintf(log, sizeof log, "%s/quiet.lcmlog", tmpdir);
    write_q_file(in, 50, 1, 6);
    assert_int_equal(sh("%s fk robots/ur5.dh < '%s' > '%s'", dhsolve_bin(), in, out), 0);
    assert_int_equal(sh("%s fk robots/ur5.dh --quiet --lcm 'file://%s?mode=w' --rate 100000 < '%s' > '%s'",
                        dhsolve_bin(), log, in, quiet), 0);
    struct stat sb;
    assert_int_equal(stat(quiet, &sb), 0);
    assert_int_equal(sb.st_size, 0);
    assert_int_equal(log_matches(log, "DHSOLVE_FK", out, DHL_POSE, "ur5"), 50);
}

/* LCM_DEFAULT_URL is what a bare --lcm uses */
static void test_binary_default_url(void **st)
{
    (void)st;
    make_tmpdir();
    char out[300], log[300];
    snprintf(out, sizeof out, "%s/env.out", tmpdir);
    snprintf(log, sizeof log, "%s/env.lcmlog", tmpdir);
    assert_int_equal(sh("LCM_DEFAULT_URL='file://%s?mode=w' %s jac robots/planar2.dh 0.3 0.4 --lcm > '%s'",
                        log, dhsolve_bin(), out), 0);
    assert_int_equal(log_matches(log, "DHSOLVE_JAC", out, DHL_JACOBIAN, "planar2"), 1);
}

/* usage errors and an LCM that cannot start: exit status 2 and a message */
static void test_binary_errors(void **st)
{
    (void)st;
    make_tmpdir();
    char err[300];
    snprintf(err, sizeof err, "%s/err.txt", tmpdir);
    const char *d = dhsolve_bin();
    assert_int_equal(sh("%s fk robots/ur5.dh qz --rate 10 2>/dev/null", d), 2);
    assert_int_equal(sh("%s fk robots/ur5.dh qz --quiet 2>/dev/null", d), 2);
    assert_int_equal(sh("%s fk robots/ur5.dh qz --lcm=memq:// --rate 0 2>/dev/null", d), 2);
    assert_int_equal(sh("%s fk robots/ur5.dh qz --count 3 2>/dev/null", d), 2);
    assert_int_equal(sh("%s info robots/ur5.dh --lcm=memq:// 2>/dev/null", d), 2);
    assert_int_equal(sh("%s serve robots/ur5.dh 2>/dev/null", d), 2);
    assert_int_equal(sh("%s serve robots/ur5.dh info 2>/dev/null", d), 2);
    assert_int_equal(sh("%s serve robots/ur5.dh fk --deg --lcm=memq:// 2>/dev/null", d), 2);
    assert_int_equal(sh("%s fk robots/ur5.dh qz --lcm=bogus://x 2>'%s'", d, err), 2);
    assert_int_equal(sh("grep -q 'LCM: cannot start LCM at bogus://x' '%s'", err), 0);
    assert_int_equal(sh("%s serve robots/ur5.dh fk --lcm 'udpm://not-an-ip' 2>'%s'", d, err), 2);
    assert_int_equal(sh("grep -q 'cannot start LCM' '%s'", err), 0);
    /* publishing into a log opened for reading fails: exit 2 with the channel named */
    char log[300];
    snprintf(log, sizeof log, "%s/ro.lcmlog", tmpdir);
    assert_int_equal(sh("%s fk robots/ur5.dh qz --lcm='file://%s?mode=w' > /dev/null", d, log), 0);
    assert_int_equal(sh("%s fk robots/ur5.dh qz --lcm='file://%s' > /dev/null 2>'%s'", d, log, err), 2);
    assert_int_equal(sh("grep -q 'cannot publish on channel DHSOLVE_FK' '%s'", err), 0);
}

/* ---- in process: items -> message -> generated decoder ---- */

typedef struct {
    dh_model *m;
    options o;
    ctx c;
} env;

static void env_init(env *e, const char *path, const verb *v, void (*opt)(options *))
{
    memset(e, 0, sizeof *e);
    dh_diag d;
    e->m = dh_load(path, &d);
    assert_non_null(e->m);
    e->o.verb = v->name;
    e->o.robot = path;
    e->o.format = DH_PLAIN;
    e->o.tol = DH_RANK_TOL;
    e->o.limits = LIMITS_IGNORE;
    if (opt) opt(&e->o);
    e->c.m = e->m;
    e->c.o = &e->o;
    e->c.k = dh_kin_alloc(e->m);
    e->c.r = dh_rank_alloc(e->m->nq);
    e->c.J = calloc((size_t)6 * e->m->nq, sizeof *e->c.J);
    e->c.T = calloc((size_t)16 * (e->m->nlink + 1), sizeof *e->c.T);
    dh_task_name(e->m->task, e->c.task_name);
    if (v->setup) assert_int_equal(v->setup(&e->c), 0);
}

static void env_free(env *e)
{
    if (e->c.teardown) e->c.teardown(&e->c);
    dh_kin_free(e->c.k);
    dh_rank_free(e->c.r);
    free(e->c.J);
    free(e->c.T);
    dh_free(e->m);
}

static void assert_same_array(const double *a, const double *b, int n, const char *what)
{
    for (int i = 0; i < n; i++)
        if (!same(a[i], b[i])) {
            print_error("%s[%d]: %.17g != %.17g\n", what, i, a[i], b[i]);
            fail();
        }
}

static void assert_same_rows(double **r, const double *v, int rows, int cols, const char *what)
{
    for (int i = 0; i < rows; i++) assert_same_array(r[i], v + (size_t)i * cols, cols, what);
}

static const dh_item *item(const dh_item *it, int n, const char *key)
{
    for (int i = 0; i < n; i++) if (!strcmp(it[i].key, key)) return &it[i];
    return NULL;
}

static dhl *memq_publisher(const char *verb, const char *robot, int nq)
{
    char err[256];
    dhl *l = dhl_open("memq://", err, sizeof err);
    assert_non_null(l);
    char ch[64];
    dhl_default_channel(verb, ch, sizeof ch);
    assert_int_equal(dhl_publisher(l, ch, robot, nq, verb, 0), 0);
    return l;
}

static void all_frames(options *o) { o->all = 1; }

/* fk (--all) and rank: every field of the message is the item's number */
static void test_items_kin(void **st)
{
    (void)st;
    env e;
    dh_item it[DH_MAX_ITEMS];
    const void *data;
    double q[6];
    env_init(&e, "robots/ur5.dh", &verb_fk, all_frames);
    dhl *l = memq_publisher("fk", e.m->name, e.m->nq);
    for (int rep = 0; rep < 50; rep++) {
        for (int k = 0; k < 6; k++) q[k] = (test_rand(&seed) * 2 - 1) * 3;
        int n = verb_fk.eval(&e.c, q, it);
        assert_int_equal(dhl_type_of(l, it, n), DHL_POSE);
        int len = dhl_encode(l, it, n, &data);
        assert_true(len > 0);
        dhsolve_pose_t m;
        memset(&m, 0, sizeof m);
        assert_int_equal(dhsolve_pose_t_decode(data, 0, len, &m), len);
        assert_string_equal(m.robot, "ur5");
        assert_int_equal(m.seq, 0);
        assert_same_array(&m.T[0][0], item(it, n, "T")->v, 16, "T");
        assert_int_equal(m.nframes, e.m->nlink);
        assert_same_rows(m.frames, item(it, n, "frames")->v, m.nframes, 16, "frames");
        dhsolve_pose_t_decode_cleanup(&m);
    }
    dhl_close(l);
    env_free(&e);

    /* rank at singular and regular configurations: lost directions and null motions too */
    env_init(&e, "robots/planar2.dh", &verb_rank, NULL);
    l = memq_publisher("rank", e.m->name, e.m->nq);
    double qs[3][2] = { { 0, 0 }, { 0.3, 1.1 }, { 1, M_PI } };
    for (int c = 0; c < 3; c++) {
        int n = verb_rank.eval(&e.c, qs[c], it);
        assert_int_equal(dhl_type_of(l, it, n), DHL_JACOBIAN);
        int len = dhl_encode(l, it, n, &data);
        dhsolve_jacobian_t m;
        memset(&m, 0, sizeof m);
        assert_int_equal(dhsolve_jacobian_t_decode(data, 0, len, &m), len);
        assert_int_equal(m.rows, 0);
        assert_int_equal(m.cols, 2);
        assert_int_equal(m.rank, item(it, n, "rank")->i);
        assert_int_equal(m.full, item(it, n, "full")->i);
        assert_int_equal(m.singular, item(it, n, "singular")->i);
        assert_true(same(m.manipulability, item(it, n, "manipulability")->x));
        assert_true(same(m.condition, item(it, n, "condition")->x));
        const dh_item *s = item(it, n, "sigma"), *lo = item(it, n, "lost"), *nu = item(it, n, "null");
        assert_int_equal(m.nsigma, s->cols);
        assert_same_array(m.sigma, s->v, s->cols, "sigma");
        assert_int_equal(m.nlost, lo->rows);
        assert_int_equal(m.m, lo->cols);
        assert_same_rows(m.lost, lo->v, lo->rows, lo->cols, "lost");
        assert_int_equal(m.nnull, nu->rows);
        assert_same_rows(m.nullspace, nu->v, nu->rows, nu->cols, "null");
        assert_string_equal(m.task, item(it, n, "task")->s);
        assert_string_equal(m.singularity, item(it, n, "singularity")->s);
        if (c != 1) { assert_int_equal(m.singular, 1); assert_int_equal(m.nlost, 1); assert_int_equal(m.nnull, 1); }
        dhsolve_jacobian_t_decode_cleanup(&m);
    }
    dhl_close(l);
    env_free(&e);

    /* jac: J, and the rank fields say "not computed" */
    env_init(&e, "robots/ur5.dh", &verb_jac, NULL);
    l = memq_publisher("jac", e.m->name, e.m->nq);
    for (int k = 0; k < 6; k++) q[k] = 0.1 * k + 0.2;
    int n = verb_jac.eval(&e.c, q, it);
    int len = dhl_encode(l, it, n, &data);
    dhsolve_jacobian_t m;
    memset(&m, 0, sizeof m);
    assert_int_equal(dhsolve_jacobian_t_decode(data, 0, len, &m), len);
    assert_int_equal(m.rows, 6);
    assert_int_equal(m.cols, 6);
    assert_same_rows(m.J, item(it, n, "J")->v, 6, 6, "J");
    assert_int_equal(m.rank, -1);
    assert_int_equal(m.nsigma, 0);
    assert_true(isnan(m.condition));
    dhsolve_jacobian_t_decode_cleanup(&m);
    dhl_close(l);
    env_free(&e);
}

static void christoffel_on(options *o) { o->christoffel = 1; }

static void test_items_dyn(void **st)
{
    (void)st;
    env e;
    dh_item it[DH_MAX_ITEMS];
    const void *data;
    double rec[18];
    const verb *vs[3] = { &verb_dyn, &verb_id, &verb_fd };
    for (int w = 0; w < 3; w++) {
        env_init(&e, "robots/ur5.dh", vs[w], christoffel_on);
        dhl *l = memq_publisher(vs[w]->name, e.m->name, e.m->nq);
        for (int k = 0; k < 18; k++) rec[k] = test_rand(&seed) * 2 - 1;
        int n = vs[w]->eval(&e.c, rec, it);
        assert_true(n > 0);
        assert_int_equal(dhl_type_of(l, it, n), DHL_DYNAMICS);
        int len = dhl_encode(l, it, n, &data);
        dhsolve_dynamics_t m;
        memset(&m, 0, sizeof m);
        assert_int_equal(dhsolve_dynamics_t_decode(data, 0, len, &m), len);
        assert_int_equal(m.n, 6);
        const dh_item *x;
        if ((x = item(it, n, "D"))) { assert_int_equal(m.nD, 6); assert_same_rows(m.D, x->v, 6, 6, "D"); }
        else assert_int_equal(m.nD, 0);
        if ((x = item(it, n, "C"))) { assert_int_equal(m.nC, 6); assert_same_rows(m.C, x->v, 6, 6, "C"); }
        if ((x = item(it, n, "g"))) { assert_int_equal(m.ng, 6); assert_same_array(m.g, x->v, 6, "g"); }
        if ((x = item(it, n, "christoffel"))) {
            assert_int_equal(m.nchristoffel, 6);
            for (int i = 0; i < 6; i++) assert_same_rows(m.christoffel[i], x->v + 36 * i, 6, 6, "christoffel");
        }
        if ((x = item(it, n, "tau"))) { assert_int_equal(m.ntau, 6); assert_same_array(m.tau, x->v, 6, "tau"); }
        else assert_int_equal(m.ntau, 0);
        if ((x = item(it, n, "qdd"))) { assert_int_equal(m.nqdd, 6); assert_same_array(m.qdd, x->v, 6, "qdd"); }
        dhsolve_dynamics_t_decode_cleanup(&m);
        dhl_close(l);
        env_free(&e);
    }
}

/* items no specific type holds go out as record_t, one for one; q-only items as joint_state_t */
static void test_items_record_and_state(void **st)
{
    (void)st;
    char err[256];
    dhl *l = dhl_open("memq://", err, sizeof err);
    assert_non_null(l);
    assert_int_equal(dhl_publisher(l, "X", "arm", 3, "scan", 0), 0);
    double v[6] = { 1, -0.0, 1e-300, NAN, INFINITY, 0.1 };
    dh_item it[5] = {
        { .key = "w", .kind = DH_ITEM_NUMBER, .x = -2.5 },
        { .key = "grid", .kind = DH_ITEM_MATRIX, .rows = 2, .cols = 3, .v = v },
        { .key = "k", .kind = DH_ITEM_INT, .i = 42 },
        { .key = "name", .kind = DH_ITEM_STRING, .s = "x y" },
        { .key = "pts", .kind = DH_ITEM_LIST, .rows = 3, .cols = 2, .v = v },
    };
    assert_int_equal(dhl_type_of(l, it, 5), DHL_RECORD);
    const void *data;
    int len = dhl_encode(l, it, 5, &data);
    dhsolve_record_t m;
    memset(&m, 0, sizeof m);
    assert_int_equal(dhsolve_record_t_decode(data, 0, len, &m), len);
    assert_string_equal(m.verb, "scan");
    assert_string_equal(m.robot, "arm");
    assert_int_equal(m.nitems, 5);
    assert_string_equal(m.items[0].key, "w");
    assert_int_equal(m.items[0].nv, 1);
    assert_true(m.items[0].v[0] == -2.5);
    assert_int_equal(m.items[1].kind, DH_ITEM_MATRIX);
    assert_int_equal(m.items[1].nv, 6);
    assert_same_array(m.items[1].v, v, 6, "grid");
    assert_true(m.items[2].v[0] == 42);
    assert_string_equal(m.items[3].s, "x y");
    assert_int_equal(m.items[4].nv, 6);
    dhsolve_record_t_decode_cleanup(&m);

    /* the same key twice, or a shape that does not fit, is no pose */
    double T[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
    dh_item p2[2] = { { .key = "T", .kind = DH_ITEM_MATRIX, .rows = 4, .cols = 4, .v = T },
                      { .key = "T", .kind = DH_ITEM_MATRIX, .rows = 4, .cols = 4, .v = T } };
    assert_int_equal(dhl_type_of(l, p2, 1), DHL_POSE);
    assert_int_equal(dhl_type_of(l, p2, 2), DHL_RECORD);
    p2[0].rows = 3;
    assert_int_equal(dhl_type_of(l, p2, 1), DHL_RECORD);

    dh_item js[3] = { { .key = "t", .kind = DH_ITEM_NUMBER, .x = 0.25 },
                      { .key = "q", .kind = DH_ITEM_VECTOR, .cols = 3, .v = v },
                      { .key = "qd", .kind = DH_ITEM_VECTOR, .cols = 3, .v = v + 3 } };
    assert_int_equal(dhl_type_of(l, js, 3), DHL_JOINT_STATE);
    len = dhl_encode(l, js, 3, &data);
    dhsolve_joint_state_t s;
    memset(&s, 0, sizeof s);
    assert_int_equal(dhsolve_joint_state_t_decode(data, 0, len, &s), len);
    assert_true(s.t == 0.25);
    assert_int_equal(s.n, 3);
    assert_int_equal(s.nqd, 3);
    assert_int_equal(s.nqdd, 0);
    assert_same_array(s.q, v, 3, "q");
    assert_same_array(s.qd, v + 3, 3, "qd");
    dhsolve_joint_state_t_decode_cleanup(&s);
    js[2].cols = 2;     /* qd not n long: no joint state */
    assert_int_equal(dhl_type_of(l, js, 3), DHL_RECORD);
    dhl_close(l);
}

/* ---- memq publish / subscribe ---- */

typedef struct {
    long got, bad;
    int64_t want_seq;
    int64_t want_utime;     /* -1: any recent */
    double T[16];
} pose_sink;

static void on_pose(const lcm_recv_buf_t *rb, const char *ch, const dhsolve_pose_t *m, void *user)
{
    (void)rb; (void)ch;
    pose_sink *s = user;
    if (m->seq != s->want_seq || strcmp(m->robot, "ur5")) s->bad++;
    if (s->want_utime >= 0 && m->utime != s->want_utime) s->bad++;
    if (memcmp(&m->T[0][0], s->T, sizeof s->T)) s->bad++;
    s->got++;
    s->want_seq++;
}

static void test_memq_publish(void **st)
{
    (void)st;
    env e;
    dh_item it[DH_MAX_ITEMS];
    env_init(&e, "robots/ur5.dh", &verb_fk, NULL);
    dhl *l = memq_publisher("fk", e.m->name, e.m->nq);
    lcm_t *lc = dhl_lcm(l);
    pose_sink s = { .want_utime = -1 };
    dhsolve_pose_t_subscription_t *sub = dhsolve_pose_t_subscribe(lc, "DHSOLVE_FK", on_pose, &s);
    assert_non_null(sub);
    double q[6];
    for (int rep = 0; rep < 2000; rep++) {
        for (int k = 0; k < 6; k++) q[k] = (test_rand(&seed) * 2 - 1) * 3;
        int n = verb_fk.eval(&e.c, q, it);
        memcpy(s.T, item(it, n, "T")->v, sizeof s.T);
        /* serve's stamp: the record carries the request's utime and seq */
        if (rep == 1000) { s.want_seq = 123456; s.want_utime = 777; }
        if (rep >= 1000) dhl_stamp(l, 777, 123456 + rep - 1000);
        assert_int_equal(dhl_publish(l, it, n), 0);
        assert_int_equal(lcm_handle_timeout(lc, 1000), 1);
    }
    assert_int_equal(s.got, 2000);
    assert_int_equal(s.bad, 0);
    assert_int_equal(dhl_published(l), 2000);
    dhsolve_pose_t_unsubscribe(lc, sub);
    dhl_close(l);
    env_free(&e);
}

/* ---- untrusted joint states ---- */

static double qv[6] = { 0.1, -0.2, 0.3, -0.4, 0.5, -0.6 }, qdv[6] = { 1, 2, 3, 4, 5, 6 };

static int good_packet(dhl *l, unsigned char *out, const char *robot, int nqd)
{
    dhl_state s;
    memset(&s, 0, sizeof s);
    s.utime = 1700000000000000LL;
    s.seq = 99;
    snprintf(s.robot, sizeof s.robot, "%s", robot);
    s.t = 0.5;
    s.n = 6; s.nqd = nqd;
    s.q = qv; s.qd = qdv;
    const void *data;
    int len = dhl_encode_state(l, &s, &data);
    assert_true(len > 0 && len < 4096);
    memcpy(out, data, (size_t)len);
    return len;
}

static void put32(unsigned char *p, uint32_t v) { p[0] = v >> 24; p[1] = v >> 16; p[2] = v >> 8; p[3] = (unsigned char)v; }

static void test_check_state(void **st)
{
    (void)st;
    char err[256], why[256];
    dhl *l = dhl_open("memq://", err, sizeof err);
    unsigned char p[4096];
    double buf[24];
    dhl_state s;
    int len = good_packet(l, p, "ur5", 6);
    /* a good one, field by field */
    assert_int_equal(dhl_check_state(p, (size_t)len, 6, "ur5", DHL_NEED_QD, &s, buf, why, sizeof why), -1);
    assert_int_equal(s.seq, 99);
    assert_int_equal(s.utime, 1700000000000000LL);
    assert_string_equal(s.robot, "ur5");
    assert_true(s.t == 0.5);
    assert_same_array(s.q, qv, 6, "q");
    assert_same_array(s.qd, qdv, 6, "qd");
    assert_null(s.qdd);
    /* "" is any robot */
    int len0 = good_packet(l, p, "", 6);
    assert_int_equal(dhl_check_state(p, (size_t)len0, 6, "ur5", 0, &s, buf, why, sizeof why), -1);
    /* the offsets of this layout: hash 8, utime 8, seq 8, robot 4+4 ("ur5\0"), t 8, counts 16 */
    len = good_packet(l, p, "ur5", 6);
    const int ROBOT = 24, T = 32, N = 40, NQD = 44, Q = 56;
#define EXPECT(code) assert_int_equal(dhl_check_state(p, (size_t)len, 6, "ur5", DHL_NEED_QD, &s, buf, why, sizeof why), code)
#define RESET() (len = good_packet(l, p, "ur5", 6))
    p[0] ^= 1; EXPECT(DHL_BAD_TYPE); RESET();
    put32(p + N, 0x7fffffff); EXPECT(DHL_BAD_SIZE); RESET();        /* the generated decoder overflows here */
    put32(p + N, 0xffffffff); EXPECT(DHL_BAD_SIZE); RESET();
    put32(p + NQD, 0x80000000); EXPECT(DHL_BAD_SIZE); RESET();
    put32(p + ROBOT, 0x7fffffff); EXPECT(DHL_BAD_SIZE); RESET();
    put32(p + ROBOT, 0); EXPECT(DHL_BAD_SIZE); RESET();
    p[ROBOT + 4 + 3] = 'x'; EXPECT(DHL_BAD_SIZE); RESET();          /* no NUL */
    p[ROBOT + 4 + 1] = 0; EXPECT(DHL_BAD_SIZE); RESET();            /* NUL inside */
    p[len++] = 0; EXPECT(DHL_BAD_SIZE); RESET();                    /* a trailing byte */
    /* consistent sizes, wrong n: 5 values and 5 rates */
    put32(p + N, 5); put32(p + NQD, 5); len -= 16; EXPECT(DHL_BAD_N); RESET();
    put32(p + NQD, 3); len -= 24; EXPECT(DHL_BAD_N); RESET();
    put32(p + NQD, 0); len -= 48; EXPECT(DHL_BAD_MISSING); RESET();
    /* NaN and infinity, in q, qd and t */
    double bad[3] = { NAN, INFINITY, -INFINITY };
    int at[3] = { Q + 16, Q + 48 + 8, T };
    for (int b = 0; b < 3; b++) {
        uint64_t u;
        memcpy(&u, &bad[b], 8);
        for (int k = 0; k < 8; k++) p[at[b] + k] = (unsigned char)(u >> (56 - 8 * k));
        EXPECT(DHL_BAD_VALUE);
        RESET();
    }
    assert_non_null(strstr((dhl_check_state(p, 0, 6, "ur5", 0, &s, buf, why, sizeof why), why), "too short"));
    /* another robot's */
    len = good_packet(l, p, "ur10", 6);
    EXPECT(DHL_BAD_ROBOT);
    /* every cut of a good packet is too short, none is decoded */
    len = good_packet(l, p, "ur5", 6);
    for (int cut = 0; cut < len; cut++)
        assert_int_equal(dhl_check_state(p, (size_t)cut, 6, "ur5", 0, &s, buf, why, sizeof why), DHL_BAD_SIZE);
#undef EXPECT
#undef RESET
    dhl_close(l);
}

/* random damage to good packets: never a crash; what passes decodes (generated code) to
 * the same numbers, and what fails would have been unsafe or wrong */
static void test_check_state_fuzz(void **st)
{
    (void)st;
    char err[256], why[256];
    dhl *l = dhl_open("memq://", err, sizeof err);
    unsigned char good[4096], p[4200];
    double buf[24];
    dhl_state s;
    int glen = good_packet(l, good, "ur5", 6);
    unsigned long long r = 7;
    long passed = 0, rejected[DHL_NBAD] = { 0 };
    for (int rep = 0; rep < 20000; rep++) {
        memcpy(p, good, (size_t)glen);
        int len = glen;
        int kind = (int)(test_rand(&r) * 4);
        int at = (int)(test_rand(&r) * glen);
        if (kind == 0) p[at] ^= (unsigned char)(1 + test_rand(&r) * 255);
        else if (kind == 1 && at + 4 <= glen) put32(p + at, (uint32_t)(test_rand(&r) * 4294967295.0));
        else if (kind == 2) len = at;
        else { for (int k = 0; k < 3; k++) p[len++] = (unsigned char)(test_rand(&r) * 256); }
        int code = dhl_check_state(p, (size_t)len, 6, "ur5", 0, &s, buf, why, sizeof why);
        if (code >= 0) { assert_true(code < DHL_NBAD); rejected[code]++; continue; }
        passed++;
        dhsolve_joint_state_t m;
        memset(&m, 0, sizeof m);
        assert_int_equal(dhsolve_joint_state_t_decode(p, 0, len, &m), len);
        assert_int_equal(m.seq, s.seq);
        assert_int_equal(m.n, 6);
        assert_same_array(m.q, s.q, 6, "q");
        if (m.nqd) assert_same_array(m.qd, s.qd, 6, "qd");
        dhsolve_joint_state_t_decode_cleanup(&m);
    }
    assert_true(passed > 100);
    assert_true(rejected[DHL_BAD_SIZE] > 1000);
    assert_true(rejected[DHL_BAD_TYPE] > 100);
    dhl_close(l);
}

/* serve's path in process: joint states in, bad packets counted, answers carry the seq */
typedef struct {
    env *e;
    dhl *l;
    long states, rejects;
} serve_ctx;

static void serve_state(void *user, const dhl_state *s)
{
    serve_ctx *sc = user;
    dh_item it[DH_MAX_ITEMS];
    sc->states++;
    int n = verb_fk.eval(&sc->e->c, s->q, it);
    dhl_stamp(sc->l, s->utime, s->seq);
    assert_int_equal(dhl_publish(sc->l, it, n), 0);
}

static void serve_reject(void *user, int why, const char *msg)
{
    (void)why; (void)msg;
    ((serve_ctx *)user)->rejects++;
}

static void test_memq_serve(void **st)
{
    (void)st;
    env e;
    env_init(&e, "robots/ur5.dh", &verb_fk, NULL);
    dhl *l = memq_publisher("fk", e.m->name, e.m->nq);
    lcm_t *lc = dhl_lcm(l);
    serve_ctx sc = { &e, l, 0, 0 };
    assert_int_equal(dhl_handle(l, 0), -1);     /* not subscribed: an error, not LCM's abort */
    /* listening on everything: its own answers on DHSOLVE_FK must be ignored */
    assert_int_equal(dhl_subscribe(l, ".*", 6, "ur5", 0, serve_state, serve_reject, &sc), 0);
    pose_sink ps = { .want_seq = 1000, .want_utime = 1700000000000000LL };
    dhsolve_pose_t_subscription_t *sub = dhsolve_pose_t_subscribe(lc, "DHSOLVE_FK", on_pose, &ps);
    unsigned char p[4096];
    int len = good_packet(l, p, "ur5", 0);
    dhl_state s;
    double buf[24];
    char why[200];
    assert_int_equal(dhl_check_state(p, (size_t)len, 6, "ur5", 0, &s, buf, why, sizeof why), -1);
    dh_item it[DH_MAX_ITEMS];
    memcpy(ps.T, item(it, verb_fk.eval(&e.c, s.q, it), "T")->v, sizeof ps.T);
    for (int k = 0; k < 100; k++) {
        /* seq 1000 + k */
        for (int b = 0; b < 8; b++) p[16 + b] = (unsigned char)((uint64_t)(1000 + k) >> (56 - 8 * b));
        assert_int_equal(lcm_publish(lc, "DHSOLVE_STATE", p, (unsigned)len), 0);
        if (k % 10 == 0) {
            unsigned char junk[64] = { 1, 2, 3 };
            assert_int_equal(lcm_publish(lc, "DHSOLVE_STATE", junk, (unsigned)(k % 20 == 0 ? 3 : 64)), 0);
        }
    }
    while (dhl_handle(l, 50) > 0) {}
    assert_int_equal(sc.states, 100);
    assert_int_equal(sc.rejects, 10);
    assert_int_equal(dhl_rejected(l, -1), 10);
    assert_int_equal(dhl_rejected(l, DHL_BAD_SIZE) + dhl_rejected(l, DHL_BAD_TYPE), 10);
    assert_int_equal(ps.got, 100);
    assert_int_equal(ps.bad, 0);
    dhsolve_pose_t_unsubscribe(lc, sub);
    dhl_close(l);
    env_free(&e);
}

static void test_open(void **st)
{
    (void)st;
    char err[256];
    assert_null(dhl_open("nosuch://", err, sizeof err));
    assert_non_null(strstr(err, "cannot start LCM at nosuch://"));
    assert_null(dhl_open("file://", err, sizeof err));
    setenv("LCM_DEFAULT_URL", "memq://", 1);
    dhl *l = dhl_open(NULL, err, sizeof err);
    unsetenv("LCM_DEFAULT_URL");
    assert_non_null(l);
    dhl_close(l);
    char ch[64];
    dhl_default_channel("fk", ch, sizeof ch);
    assert_string_equal(ch, "DHSOLVE_FK");
    dhl_default_channel("rank", ch, sizeof ch);
    assert_string_equal(ch, "DHSOLVE_RANK");
}

/* ---- peer modes for tests/test_lcm_netns.sh ---- */

static double mono(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void touch(const char *path)
{
    FILE *f = fopen(path, "w");
    if (f) fclose(f);
}

static int mode_gen(int argc, char **argv)
{
    if (argc < 2) return 2;
    long n = atol(argv[0]);
    unsigned long long s = strtoull(argv[1], NULL, 10);
    int groups = argc > 2 ? atoi(argv[2]) : 1;
    for (long i = 0; i < n; i++) {
        for (int k = 0; k < 6 * groups; k++)
            printf("%s%.17g", k ? " " : "", (test_rand(&s) * 2 - 1) * (k < 6 ? 3.0 : 2.0));
        putchar('\n');
    }
    return fflush(stdout) ? 2 : 0;
}

typedef struct {
    ref r;
    long expect, received, unique, dup, bad, wrong_type;
    unsigned char *seen;
    double first, last;
    int64_t lat_sum, lat_max;
    double *lat;            /* req: per-answer latency, us */
    long nlat;
    flat f;
} rx;

static void rx_message(rx *x, const void *data, int len, int64_t recv_utime)
{
    double t = mono();
    if (!x->received) x->first = t;
    x->last = t;
    x->received++;
    if (decode_flat(data, len, &x->f)) { x->wrong_type++; return; }
    int64_t seq = x->f.seq;
    int64_t lat = recv_utime - x->f.utime;
    x->lat_sum += lat;
    if (lat > x->lat_max) x->lat_max = lat;
    if (x->lat && x->nlat < x->expect) x->lat[x->nlat++] = (double)lat;
    if (seq < 0 || seq >= x->expect) { x->bad++; return; }
    if (x->seen[seq]) { x->dup++; return; }
    x->seen[seq] = 1;
    x->unique++;
    if (!ref_match(&x->r, seq, &x->f)) x->bad++;
}

static void on_raw(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    rx_message(user, rb->data, (int)rb->data_size, rb->recv_utime);
}

static int rx_init(rx *x, long expect, const char *refpath)
{
    memset(x, 0, sizeof *x);
    x->expect = expect;
    x->seen = calloc((size_t)expect + 1, 1);
    if (ref_load(&x->r, refpath) || x->r.nlines < expect) {
        fprintf(stderr, "test_lcm: %s: cannot read %ld reference lines\n", refpath, expect);
        return -1;
    }
    return 0;
}

/* wait until all arrived, or idle_s passed since the last one, or total_s in all */
static void rx_loop(lcm_t *lc, rx *x, double idle_s, double total_s)
{
    double start = mono();
    while (x->unique < x->expect) {
        double now = mono();
        if (now - start > total_s) break;
        if (x->received && now - x->last > idle_s) break;
        if (lcm_handle_timeout(lc, 100) < 0) break;
    }
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void rx_print(const char *who, rx *x)
{
    double span = x->received > 1 ? x->last - x->first : 0;
    long lost = x->expect - x->unique;
    printf("%s: expect=%ld received=%ld unique=%ld lost=%ld loss_pct=%.3f dup=%ld bad=%ld wrong_type=%ld "
           "rx_rate_msgs_per_s=%.0f mean_latency_us=%.0f max_latency_us=%lld",
           who, x->expect, x->received, x->unique, lost, x->expect ? 100.0 * lost / x->expect : 0.0, x->dup,
           x->bad, x->wrong_type, span > 0 ? (x->received - 1) / span : 0.0,
           x->received ? (double)x->lat_sum / x->received : 0.0, (long long)x->lat_max);
    if (x->lat && x->nlat) {
        qsort(x->lat, (size_t)x->nlat, sizeof *x->lat, cmp_d);
        printf(" p50_latency_us=%.0f p99_latency_us=%.0f", x->lat[x->nlat / 2], x->lat[(long)(x->nlat * 0.99)]);
    }
    putchar('\n');
    fflush(stdout);
}

static int rx_ok(const rx *x) { return x->unique == x->expect && !x->dup && !x->bad && !x->wrong_type; }

/* sub URL CHANNEL N REF READY */
static int mode_sub(int argc, char **argv)
{
    if (argc < 5) return 2;
    static rx x;
    if (rx_init(&x, atol(argv[2]), argv[3])) return 2;
    lcm_t *lc = lcm_create(argv[0]);
    if (!lc) return 2;
    lcm_subscription_t *s = lcm_subscribe(lc, argv[1], on_raw, &x);
    if (!s || lcm_get_fileno(lc) < 0) { fprintf(stderr, "test_lcm sub: subscribe failed\n"); return 2; }
    lcm_subscription_set_queue_capacity(s, 0);
    touch(argv[4]);
    rx_loop(lc, &x, 3, 100);
    rx_print("sub", &x);
    lcm_unsubscribe(lc, s);
    lcm_destroy(lc);
    return rx_ok(&x) ? 0 : 1;
}

/* req URL LISTEN REPLY N RATE QFILE REF READY: joint states paced at RATE, then wait */
static int mode_req(int argc, char **argv)
{
    if (argc < 8) return 2;
    const char *url = argv[0], *listen = argv[1], *reply = argv[2];
    long n = atol(argv[3]);
    double rate = atof(argv[4]);
    static rx x;
    if (rx_init(&x, n, argv[6])) return 2;
    x.lat = calloc((size_t)n + 1, sizeof *x.lat);
    ref q;
    if (ref_load(&q, argv[5]) || q.nlines < n) { fprintf(stderr, "test_lcm req: %s: too few lines\n", argv[5]); return 2; }
    char err[256];
    dhl *l = dhl_open(url, err, sizeof err);
    if (!l) { fprintf(stderr, "test_lcm req: %s\n", err); return 2; }
    lcm_t *lc = dhl_lcm(l);
    lcm_subscription_t *s = lcm_subscribe(lc, reply, on_raw, &x);
    if (!s || lcm_get_fileno(lc) < 0) { fprintf(stderr, "test_lcm req: subscribe failed\n"); return 2; }
    lcm_subscription_set_queue_capacity(s, 0);
    touch(argv[7]);
    double t0 = mono(), due = t0;
    long sent = 0;
    for (long i = 0; i < n; i++) {
        if (rate > 0) {
            while (due > mono()) { struct timespec d = { 0, 1000000L }; nanosleep(&d, NULL); }
            due += 1 / rate;
        }
        long a = q.first[i], cnt = q.first[i + 1] - a;
        dhl_state st;
        memset(&st, 0, sizeof st);
        st.utime = dhl_now_us();
        st.seq = i;
        snprintf(st.robot, sizeof st.robot, "ur5");
        st.n = 6;
        st.q = q.v + a;
        if (cnt >= 12) { st.nqd = 6; st.qd = q.v + a + 6; }
        if (cnt >= 18) { st.nqdd = st.ntau = 6; st.qdd = st.tau = q.v + a + 12; }
        const void *data;
        int len = dhl_encode_state(l, &st, &data);
        if (len > 0 && lcm_publish(lc, listen, data, (unsigned)len) == 0) sent++;
        lcm_handle_timeout(lc, 0);
    }
    double dt = mono() - t0;
    rx_loop(lc, &x, 3, 100);
    printf("req: sent=%ld elapsed_s=%.3f tx_rate_msgs_per_s=%.0f ", sent, dt, dt > 0 ? sent / dt : 0.0);
    rx_print("answers", &x);
    lcm_unsubscribe(lc, s);
    dhl_close(l);
    ref_free(&q);
    return rx_ok(&x) && sent == n ? 0 : 1;
}

/* inject URL CHANNEL: malformed joint states of every kind serve rejects */
static int mode_inject(int argc, char **argv)
{
    if (argc < 2) return 2;
    char err[256];
    dhl *l = dhl_open(argv[0], err, sizeof err);
    if (!l) { fprintf(stderr, "test_lcm inject: %s\n", err); return 2; }
    lcm_t *lc = dhl_lcm(l);
    unsigned char p[4200];
    int sent = 0, len;
    const int ROBOT = 24, N = 40, NQD = 44, Q = 56;
#define SEND(l_) do { if (lcm_publish(lc, argv[1], p, (unsigned)(l_)) == 0) sent++; } while (0)
    len = good_packet(l, p, "ur5", 6); p[3] ^= 0x40; SEND(len);                     /* type */
    len = good_packet(l, p, "ur5", 6); put32(p + N, 0x7fffffff); SEND(len);        /* size: n overflow */
    len = good_packet(l, p, "ur5", 6); put32(p + NQD, 0xfffffff0); SEND(len);      /* size: negative */
    len = good_packet(l, p, "ur5", 6); put32(p + ROBOT, 0x7fffffff); SEND(len);    /* size: string */
    len = good_packet(l, p, "ur5", 6); p[ROBOT + 7] = 'x'; SEND(len);              /* size: no NUL */
    len = good_packet(l, p, "ur5", 6); SEND(len - 5);                              /* size: cut */
    len = good_packet(l, p, "ur5", 6); p[len] = 0; SEND(len + 1);                  /* size: trailing */
    p[0] = 1; SEND(1);                                                             /* size: tiny */
    len = good_packet(l, p, "ur5", 6); put32(p + N, 5); put32(p + NQD, 5); SEND(len - 16);   /* n */
    len = good_packet(l, p, "ur5", 6); put32(p + NQD, 2); SEND(len - 32);          /* n: qd */
    double nan = NAN;
    uint64_t u;
    memcpy(&u, &nan, 8);
    len = good_packet(l, p, "ur5", 6);
    for (int k = 0; k < 8; k++) p[Q + 8 + k] = (unsigned char)(u >> (56 - 8 * k));
    SEND(len);                                                                     /* value */
    len = good_packet(l, p, "ur10", 6); SEND(len);                                 /* robot */
#undef SEND
    printf("inject: sent=%d\n", sent);
    fflush(stdout);
    dhl_close(l);
    return sent == 12 ? 0 : 1;
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "gen")) return mode_gen(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "sub")) return mode_sub(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "req")) return mode_req(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "inject")) return mode_inject(argc - 2, argv + 2);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open),
        cmocka_unit_test(test_items_kin),
        cmocka_unit_test(test_items_dyn),
        cmocka_unit_test(test_items_record_and_state),
        cmocka_unit_test(test_memq_publish),
        cmocka_unit_test(test_check_state),
        cmocka_unit_test(test_check_state_fuzz),
        cmocka_unit_test(test_memq_serve),
        cmocka_unit_test(test_binary_fk),
        cmocka_unit_test(test_binary_fk_all),
        cmocka_unit_test(test_binary_jac),
        cmocka_unit_test(test_binary_rank),
        cmocka_unit_test(test_binary_dyn),
        cmocka_unit_test(test_binary_id),
        cmocka_unit_test(test_binary_fd),
        cmocka_unit_test(test_binary_sim),
        cmocka_unit_test(test_binary_quiet),
        cmocka_unit_test(test_binary_default_url),
        cmocka_unit_test(test_binary_errors),
    };
    int r = cmocka_run_group_tests(tests, NULL, NULL);
    remove_tmpdir();
    return r;
}
