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
 *   test_lcm flood URL CHANNEL N [good]     N crafted datagrams of every kind (raw socket)
 *   test_lcm bigpub URL CHANNEL N SIZE RATE N messages of SIZE bytes through liblcm
 *   test_lcm bigsub URL CHANNEL N SIZE READY  the same through serve's receiver, whole
 *   test_lcm logcount LOG CHANNEL          events on CHANNEL in an LCM log
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/mman.h>
#include <sys/socket.h>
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
    /* a bad URL is refused before LCM (or a socket) sees it, with what is wrong */
    assert_int_equal(sh("%s serve robots/ur5.dh fk --lcm 'udpm://not-an-ip' 2>'%s'", d, err), 2);
    assert_int_equal(sh("grep -q \"LCM: bad URL udpm://not-an-ip: 'not-an-ip' is not an IPv4 address\" '%s'", err), 0);
    /* (udpm options: tests/test_lcm_netns.sh, where a socket can do no harm) */
    assert_int_equal(sh("%s fk robots/ur5.dh qz --lcm 'memq://?queue=5' > '%s.out' 2>'%s'", d, err, err), 2);
    assert_int_equal(sh("test ! -s '%s.out' && grep -q 'LCM: bad URL memq://?queue=5: memq:// takes no address' '%s'", err, err), 0);
    assert_int_equal(sh("%s fk robots/ur5.dh qz --lcm 'file://%s/x.lcmlog?mode=w&sped=0' > '%s.out' 2>'%s'", d, tmpdir, err, err), 2);
    assert_int_equal(sh("test ! -s '%s.out' && grep -q \"unknown file:// option 'sped'\" '%s'", err, err), 0);
    /* F17: a channel LCM cannot publish on fails before the first record, not after it */
    assert_int_equal(sh("%s fk robots/ur5.dh qz --lcm=memq:// --channel=%s > '%s.out' 2>'%s'", d,
                        "C123456789C123456789C123456789C123456789C123456789C123456789ABCD", err, err), 2);
    assert_int_equal(sh("test ! -s '%s.out' && grep -q 'LCM: the channel name has 64 characters; LCM takes 1 to 63' '%s'", err, err), 0);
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

/* F2: a length is trusted only up to the robot's largest joint state.  liblcm 1.3.1
 * hands over 0xFFFFFFFF for an LC02 channel without a NUL; the bytes after the packet
 * are a guard page here, so any read past the real 200 bytes is a crash */
static void test_check_state_bounded(void **st)
{
    (void)st;
    char err[256], why[256];
    dhl *l = dhl_open("memq://", err, sizeof err);
    long pg = sysconf(_SC_PAGESIZE);
    unsigned char *map = mmap(NULL, (size_t)pg * 2, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    assert_true(map != MAP_FAILED);
    assert_int_equal(mprotect(map + pg, (size_t)pg, PROT_NONE), 0);
    unsigned char good[4096];
    int len = good_packet(l, good, "ur5", 6);
    /* the robot name declares 1000 bytes: unbounded, the check's NUL search would run on */
    put32(good + 24, 1000);
    unsigned char *p = map + pg - len;
    memcpy(p, good, (size_t)len);
    dhl_state s;
    double buf[24];
    assert_int_equal(dhl_check_state(p, 0xFFFFFFFFu, 6, "ur5", 0, &s, buf, why, sizeof why), DHL_BAD_SIZE);
    assert_non_null(strstr(why, "4294967295 bytes: longer than the largest joint state of this robot (308 bytes)"));
    assert_int_equal(dhl_state_max_size(6), 308);
    assert_int_equal(dhl_state_max_size(1), 148);
    /* the largest one is taken: a 63-character name and all four vectors */
    char name[64];
    memset(name, 'r', 63);
    name[63] = 0;
    dhl_state big;
    memset(&big, 0, sizeof big);
    snprintf(big.robot, sizeof big.robot, "%s", name);
    big.n = big.nqd = big.nqdd = big.ntau = 6;
    big.q = big.qd = big.qdd = big.tau = qv;
    const void *data;
    int blen = dhl_encode_state(l, &big, &data);
    assert_int_equal(blen, 308);
    assert_int_equal(dhl_check_state(data, (size_t)blen, 6, name, 0, &s, buf, why, sizeof why), -1);
    assert_int_equal(dhl_check_state(data, (size_t)blen + 1, 6, name, 0, &s, buf, why, sizeof why), DHL_BAD_SIZE);
    munmap(map, (size_t)pg * 2);
    dhl_close(l);
}

/* F10: a robot name from a packet is printed escaped, never raw */
static void test_check_state_escaped(void **st)
{
    (void)st;
    char err[256], why[400];
    dhl *l = dhl_open("memq://", err, sizeof err);
    unsigned char p[4096];
    int len = good_packet(l, p, "x\n\033[2Jserve: 0 answered\\'", 0);
    dhl_state s;
    double buf[24];
    assert_int_equal(dhl_check_state(p, (size_t)len, 6, "ur5", 0, &s, buf, why, sizeof why), DHL_BAD_ROBOT);
    assert_string_equal(why, "for robot 'x\\x0a\\x1b[2Jserve: 0 answered\\x5c\\x27', this is 'ur5'");
    for (const char *c = why; *c; c++) assert_true(*c >= ' ' && *c <= '~');
    dhl_close(l);
}

/* F11, F17: URL options and the channel are checked before LCM sees them */
static void test_url_checks(void **st)
{
    (void)st;
    static const struct { const char *url, *msg; } bad[] = {
        { "udpm://239.255.76.67:7667?ttl=-1", "ttl '-1' is not a number from 0 to 255" },
        { "udpm://239.255.76.67:7667?ttl=99999", "ttl '99999' is not a number from 0 to 255" },
        { "udpm://239.255.76.67:7667?ttl=", "ttl '' is not a number from 0 to 255" },
        { "udpm://239.255.76.67:7667?ttl=1x", "ttl '1x' is not a number" },
        { "udpm://239.255.76.67:0", "the port '0' is not a number from 1 to 65535" },
        { "udpm://239.255.76.67:65536", "the port '65536' is not" },
        { "udpm://239.255.76.67:-5", "the port '-5' is not" },
        { "udpm://239.255.76.67:7667?recv_buf_size=0", "recv_buf_size '0' is not a number of bytes from 1 to 1073741824" },
        { "udpm://239.255.76.67:7667?recv_buf_size=-1", "recv_buf_size '-1'" },
        { "udpm://239.255.76.67:7667?recv_buf_size=1073741825", "recv_buf_size '1073741825'" },
        { "udpm://239.255.76.67:7667?recv_buffer_size=4096", "unknown udpm option 'recv_buffer_size'" },
        { "udpm://239.255.76.67:7667?ttl=0&bogus", "unknown udpm option 'bogus'" },
        { "udpm://239.255.76.67:7667?transmit_only=2", "transmit_only '2' is not 0 or 1" },
        { "udpm://not-an-ip", "'not-an-ip' is not an IPv4 address" },
        { "udpm://10.1.2.3:7667", "10.1.2.3 is not a multicast group" },
        { "memq://?x=1", "memq:// takes no address and no options" },
        { "file:///tmp/x.lcmlog?mode=rw", "file:// mode must be r, w or a" },
        { "file:///tmp/x.lcmlog?speed=-1", "file:// speed must be a number >= 0" },
        { "file:///tmp/x.lcmlog?spede=0", "unknown file:// option 'spede'" },
    };
    char err[300];
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_null(dhl_open(bad[i].url, err, sizeof err));
        if (!strstr(err, bad[i].msg) || strncmp(err, "bad URL ", 8)) {
            print_error("%s: '%s'\n", bad[i].url, err);
            fail();
        }
    }
    setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7667?ttl=256", 1);
    assert_null(dhl_open(NULL, err, sizeof err));
    unsetenv("LCM_DEFAULT_URL");
    assert_string_equal(err, "bad URL udpm://239.255.76.67:7667?ttl=256: ttl '256' is not a number from 0 to 255");
    /* good ones parse to LCM's meaning (not opened: that would join the group here) */
    dhl_udpm_params p;
    assert_int_equal(dhl_udpm_parse("udpm://", &p, err, sizeof err), 0);
    assert_true(p.group == 0xEFFF4C43u && p.port == 7667 && p.ttl == 0 && p.recv_buf_size == 0);
    assert_int_equal(dhl_udpm_parse("udpm://239.1.2.3:65535?ttl=255&recv_buf_size=1073741824&transmit_only=1",
                                     &p, err, sizeof err), 0);
    assert_true(p.group == 0xEF010203u && p.port == 65535 && p.ttl == 255 && p.recv_buf_size == 1L << 30 && p.transmit_only);
    assert_int_equal(dhl_udpm_parse("udpm://224.0.0.251", &p, err, sizeof err), 0);
    assert_int_equal(p.port, 7667);
    dhl *l = dhl_open("file:///nonexistent-dir/x.lcmlog?mode=r&speed=0&start_timestamp=5", err, sizeof err);
    assert_null(l);
    assert_non_null(strstr(err, "cannot start LCM at file://"));
    /* a channel LCM would refuse at the first udpm publish is refused at once */
    l = dhl_open("memq://", err, sizeof err);
    assert_non_null(l);
    char ch[80];
    memset(ch, 'C', 64);
    ch[64] = 0;
    assert_int_equal(dhl_publisher(l, ch, "ur5", 6, "fk", 0), -1);
    assert_string_equal(dhl_error(l), "the channel name has 64 characters; LCM takes 1 to 63");
    assert_int_equal(dhl_publisher(l, "", "ur5", 6, "fk", 0), -1);
    ch[63] = 0;
    assert_int_equal(dhl_publisher(l, ch, "ur5", 6, "fk", 0), 0);
    dhl_close(l);
}

/* ---- serve's udpm receiver, without a socket ---- */

static size_t lc02(unsigned char *p, uint32_t seq, const char *ch, const void *data, size_t n)
{
    put32(p, 0x4c433032); put32(p + 4, seq);
    size_t cl = strlen(ch) + 1;
    memcpy(p + 8, ch, cl);
    memcpy(p + 8 + cl, data, n);
    return 8 + cl + n;
}

static size_t lc03(unsigned char *p, uint32_t seq, uint32_t size, uint32_t off, uint16_t no, uint16_t nfrag,
                   const char *ch, const void *data, size_t n)
{
    put32(p, 0x4c433033); put32(p + 4, seq); put32(p + 8, size); put32(p + 12, off);
    p[16] = (unsigned char)(no >> 8); p[17] = (unsigned char)no;
    p[18] = (unsigned char)(nfrag >> 8); p[19] = (unsigned char)nfrag;
    size_t h = 20;
    if (ch) { memcpy(p + h, ch, strlen(ch) + 1); h += strlen(ch) + 1; }
    memcpy(p + h, data, n);
    return h + n;
}

static int want_state(void *user, const char *ch) { (void)user; return !strcmp(ch, "DHSOLVE_STATE"); }

typedef struct { const char *ch; const void *data; size_t size; } rxmsg;

static int feed(dhl_rx *r, const void *pkt, size_t len, uint64_t sender, rxmsg *m)
{
    memset(m, 0, sizeof *m);
    return dhl_rx_datagram(r, pkt, len, sender, &m->ch, &m->data, &m->size);
}

static void test_udpm_rx(void **st)
{
    (void)st;
    static unsigned char p[70000], msg[70000];
    for (size_t i = 0; i < sizeof msg; i++) msg[i] = (unsigned char)(i * 7 + 3);
    dhl_rx *r = dhl_rx_new(10000, want_state, NULL);
    rxmsg m;
    size_t n;
    /* LC02: the payload after the channel, as it is in the datagram */
    n = lc02(p, 1, "DHSOLVE_STATE", msg, 200);
    assert_int_equal(feed(r, p, n, 1, &m), 1);
    assert_string_equal(m.ch, "DHSOLVE_STATE");
    assert_int_equal(m.size, 200);
    assert_memory_equal(m.data, msg, 200);
    n = lc02(p, 1, "DHSOLVE_STATE", msg, 0);
    assert_int_equal(feed(r, p, n, 1, &m), 1);
    assert_int_equal(m.size, 0);
    /* another channel: ignored, not dropped */
    n = lc02(p, 2, "DHSOLVE_FK", msg, 200);
    assert_int_equal(feed(r, p, n, 1, &m), 0);
    assert_int_equal(dhl_rx_ignored(r), 1);
    assert_int_equal(dhl_rx_dropped(r, -1), 0);
    /* F2: a channel without a NUL (the exact 21-byte packet), and one of 64 bytes */
    n = lc02(p, 2, "DHSOLVE_STATE", "", 0) - 1;
    assert_int_equal(n, 21);
    assert_int_equal(feed(r, p, n, 1, &m), 0);
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_MALFORMED), 1);
    char ch64[65];
    memset(ch64, 'A', 64);
    ch64[64] = 0;
    n = lc02(p, 2, ch64, msg, 10);
    assert_int_equal(feed(r, p, n, 1, &m), 0);
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_MALFORMED), 2);
    /* cut headers and bad magic */
    for (size_t cut = 0; cut < 8; cut++) assert_int_equal(feed(r, p, cut, 1, &m), 0);
    put32(p, 0x4c433031);
    assert_int_equal(feed(r, p, 100, 1, &m), 0);
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_MALFORMED), 11);
    /* oversize: longer than the store takes */
    n = lc02(p, 3, "DHSOLVE_STATE", msg, 10001);
    assert_int_equal(feed(r, p, n, 1, &m), 0);
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_OVERSIZE), 1);

    /* LC03 as liblcm sends it: fragment 0 with the channel, then in order */
    const uint32_t total = 9000;
    n = lc03(p, 7, total, 0, 0, 3, "DHSOLVE_STATE", msg, 4000);
    assert_int_equal(feed(r, p, n, 5, &m), 0);
    n = lc03(p, 7, total, 4000, 1, 3, NULL, msg + 4000, 4000);
    assert_int_equal(feed(r, p, n, 5, &m), 0);
    n = lc03(p, 7, total, 8000, 2, 3, NULL, msg + 8000, 1000);
    assert_int_equal(feed(r, p, n, 5, &m), 1);
    assert_string_equal(m.ch, "DHSOLVE_STATE");
    assert_int_equal(m.size, total);
    assert_memory_equal(m.data, msg, total);
    long drops = dhl_rx_dropped(r, -1);

    /* F1: the exact packet (offset 0xFFFFFFF0 in fragment 0 of a 1000-byte message) */
    n = lc03(p, 0, 1000, 0xFFFFFFF0u, 0, 2, "DHSOLVE_STATE", msg, 32);
    assert_int_equal(n, 66);
    assert_int_equal(feed(r, p, n, 1, &m), 0);
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_MALFORMED), 12);
    /* and its wrap in a later fragment: offset + size wraps past 2^32 */
    n = lc03(p, 8, 1000, 0, 0, 2, "DHSOLVE_STATE", msg, 100);
    assert_int_equal(feed(r, p, n, 1, &m), 0);
    n = lc03(p, 8, 1000, 0xFFFFFFF0u, 1, 2, NULL, msg, 32);
    assert_int_equal(feed(r, p, n, 1, &m), 0);
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_MALFORMED), 13);
    /* a fragment past the end, a hole, a repeat, a change of size: dropped, never copied out */
    struct { uint32_t off; uint16_t no; size_t len; uint32_t size; } badf[] = {
        { 100, 1, 901, 1000 },      /* past the end */
        { 200, 1, 100, 1000 },      /* a hole */
        { 0, 0, 100, 1000 },        /* fragment 0 again: a new start, the old one incomplete */
        { 100, 1, 100, 999 },       /* another size */
        { 100, 2, 100, 1000 },      /* fragment 2 of 2 */
    };
    for (size_t i = 0; i < sizeof badf / sizeof badf[0]; i++) {
        n = lc03(p, 9, 1000, 0, 0, 2, "DHSOLVE_STATE", msg, 100);
        assert_int_equal(feed(r, p, n, 2, &m), 0);
        n = lc03(p, 9, badf[i].size, badf[i].off, badf[i].no, 2, badf[i].no ? NULL : "DHSOLVE_STATE", msg, badf[i].len);
        assert_int_equal(feed(r, p, n, 2, &m), 0);
    }
    /* the message of the last case is still whole after the malformed fragment 2 of 2 */
    n = lc03(p, 9, 1000, 100, 1, 2, NULL, msg + 100, 900);
    assert_int_equal(feed(r, p, n, 2, &m), 1);
    assert_memory_equal(m.data, msg, 1000);
    /* the last one of 2 fragments that does not fill the message */
    n = lc03(p, 10, 1000, 0, 0, 2, "DHSOLVE_STATE", msg, 100);
    assert_int_equal(feed(r, p, n, 3, &m), 0);
    n = lc03(p, 10, 1000, 100, 1, 2, NULL, msg, 800);
    assert_int_equal(feed(r, p, n, 3, &m), 0);
    /* past the end, the hole, the size and the short last one; fragment 2 of 2 is malformed */
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_FRAGMENT), 4);
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_MALFORMED), 14);
    /* the two restarts of sender 2 */
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_INCOMPLETE), 2);
    /* F14: a 256 MiB message announced is dropped at its first fragment */
    n = lc03(p, 11, 256u << 20, 0, 0, 4104, "DHSOLVE_STATE", msg, 65000);
    assert_int_equal(feed(r, p, n, 4, &m), 0);
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_OVERSIZE), 2);
    n = lc03(p, 11, 256u << 20, 65000, 1, 4104, NULL, msg, 65000);
    assert_int_equal(feed(r, p, n, 4, &m), 0);     /* no message in the store: ignored */
    /* fragments of other channels cost nothing: dropped at fragment 0, the rest ignored */
    long ign = dhl_rx_ignored(r);
    n = lc03(p, 12, 5000, 0, 0, 2, "CAMERA", msg, 3000);
    assert_int_equal(feed(r, p, n, 6, &m), 0);
    n = lc03(p, 12, 5000, 3000, 1, 2, NULL, msg, 2000);
    assert_int_equal(feed(r, p, n, 6, &m), 0);
    assert_int_equal(dhl_rx_ignored(r), ign + 2);
    assert_true(dhl_rx_dropped(r, -1) > drops);
    dhl_rx_free(r);
    /* five senders, four slots: the oldest message in progress gives way */
    r = dhl_rx_new(10000, want_state, NULL);
    long inc = 0;
    for (uint64_t s = 100; s < 105; s++) {
        n = lc03(p, 1, 2000, 0, 0, 2, "DHSOLVE_STATE", msg, 1000);
        assert_int_equal(feed(r, p, n, s, &m), 0);
    }
    assert_int_equal(dhl_rx_dropped(r, DHL_DROP_INCOMPLETE), inc + 1);
    for (uint64_t s = 101; s < 105; s++) {
        n = lc03(p, 1, 2000, 1000, 1, 2, NULL, msg + 1000, 1000);
        assert_int_equal(feed(r, p, n, s, &m), 1);
        assert_memory_equal(m.data, msg, 2000);
    }
    n = lc03(p, 1, 2000, 1000, 1, 2, NULL, msg + 1000, 1000);
    assert_int_equal(feed(r, p, n, 100, &m), 0);
    assert_int_equal(dhl_rx_ignored(r), 1);
    dhl_rx_free(r);
}

/* random damage to a stream of good datagrams: under ASan nothing reads or writes out of
 * bounds; every message out is on the wanted channel and within the store's size */
static void test_udpm_rx_fuzz(void **st)
{
    (void)st;
    static unsigned char good[8][2100], p[2200], msg[4000];
    size_t glen[8];
    for (size_t i = 0; i < sizeof msg; i++) msg[i] = (unsigned char)(i * 13 + 1);
    glen[0] = lc02(good[0], 1, "DHSOLVE_STATE", msg, 300);
    glen[1] = lc03(good[1], 2, 3000, 0, 0, 3, "DHSOLVE_STATE", msg, 1000);
    glen[2] = lc03(good[2], 2, 3000, 1000, 1, 3, NULL, msg + 1000, 1000);
    glen[3] = lc03(good[3], 2, 3000, 2000, 2, 3, NULL, msg + 2000, 1000);
    glen[4] = lc02(good[4], 3, "OTHER", msg, 100);
    glen[5] = lc03(good[5], 4, 2000, 0, 0, 2, "OTHER", msg, 1000);
    glen[6] = lc03(good[6], 4, 2000, 1000, 1, 2, NULL, msg, 1000);
    glen[7] = lc03(good[7], 5, 0xFFFFFFFFu, 0, 0, 65535, "DHSOLVE_STATE", msg, 2000);
    dhl_rx *r = dhl_rx_new(3000, want_state, NULL);
    unsigned long long seed = 11;
    long out = 0, whole = 0;
    for (int rep = 0; rep < 200000; rep++) {
        int k = (int)(test_rand(&seed) * 8);
        size_t len = glen[k];
        memcpy(p, good[k], len);
        int kind = (int)(test_rand(&seed) * 6);
        size_t at = (size_t)(test_rand(&seed) * (double)len);
        if (kind == 0) p[at] ^= (unsigned char)(1 + test_rand(&seed) * 255);
        else if (kind == 1 && at + 4 <= len) put32(p + at, (uint32_t)(test_rand(&seed) * 4294967295.0));
        else if (kind == 2) len = at;
        /* a heap copy of exactly len bytes: a read past the datagram is an ASan error */
        unsigned char *d = malloc(len ? len : 1);
        memcpy(d, p, len);
        rxmsg m;
        if (feed(r, d, len, (uint64_t)(test_rand(&seed) * 3), &m)) {
            out++;
            assert_string_equal(m.ch, "DHSOLVE_STATE");
            assert_true(m.size <= 3000);
            if (m.size == 3000 && !memcmp(m.data, msg, 3000)) whole++;
        }
        free(d);
    }
    assert_true(out > 1000);
    assert_true(whole > 100);
    dhl_rx_free(r);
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
    /* robot (first, so it is among the ten reported): another one's, with a name that
     * would move the cursor and forge a line if printed raw */
    len = good_packet(l, p, "ur10\033[31m\nserve: forged", 6); SEND(len);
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
#undef SEND
    printf("inject: sent=%d\n", sent);
    fflush(stdout);
    dhl_close(l);
    return sent == 12 ? 0 : 1;
}

/* a raw UDP socket to the group of a udpm URL (ttl 0, looped back): for datagrams no LCM
 * publisher would send */
static int raw_sender(const char *url, struct sockaddr_in *to)
{
    dhl_udpm_params p;
    char err[200];
    if (dhl_udpm_parse(url, &p, err, sizeof err)) { fprintf(stderr, "test_lcm: %s\n", err); return -1; }
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    unsigned char ttl = (unsigned char)p.ttl, loop = 1;
    setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
    setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop);
    memset(to, 0, sizeof *to);
    to->sin_family = AF_INET;
    to->sin_addr.s_addr = htonl(p.group);
    to->sin_port = htons((uint16_t)p.port);
    return fd;
}

/* flood URL CHANNEL N [good]: N crafted datagrams of every kind serve must survive, as
 * fast as the socket takes them: the F1 and F2 packets, a 256 MiB message announced
 * (F14) and its next fragments, cut headers, bad magic, bad fragment fields, wrapping
 * offsets, 64-byte channels, oversize messages, other channels, orphan fragments, random
 * bytes and malformed joint states; with "good" every datagram is a valid request
 * instead (faster than serve answers) */
static int mode_flood(int argc, char **argv)
{
    if (argc < 3) return 2;
    struct sockaddr_in to;
    int fd = raw_sender(argv[0], &to);
    if (fd < 0) return 2;
    const char *ch = argv[1];
    long n = atol(argv[2]);
    int good = argc > 3 && !strcmp(argv[3], "good");
    char err[256];
    dhl *l = dhl_open("memq://", err, sizeof err);
    static unsigned char p[66000], state[4096], junk[66000];
    int slen = good_packet(l, state, "ur5", 0);
    for (size_t k = 0; k < sizeof junk; k++) junk[k] = (unsigned char)(k * 7);
    unsigned long long seed = 20240617;
    long sent = 0;
    char ch64[65];
    memset(ch64, 'D', 64);
    ch64[64] = 0;
    double t0 = mono();
    for (long i = 0; i < n; i++) {
        size_t len;
        int kind = good ? -1 : (int)(i % 16);
        uint32_t seq = (uint32_t)i;
        switch (kind) {
        case 0: len = lc03(p, 0, 1000, 0xFFFFFFF0u, 0, 2, ch, "", 0); memset(p + len, 'A', 32); len += 32; break;
        case 1: len = lc02(p, seq, ch, "", 0) - 1; break;                       /* no NUL */
        case 2: len = lc03(p, seq, 256u << 20, 0, 0, 4104, ch, junk, 1400); break;
        case 3: len = lc03(p, seq - 2, 256u << 20, 1400, 1, 4104, NULL, junk, 1400); break;
        case 4: len = (size_t)(test_rand(&seed) * 20); put32(p, 0x4c433033); break;   /* cut */
        case 5: len = lc02(p, seq, ch, state, (size_t)slen); p[1] ^= 0x20; break;    /* magic */
        case 6: len = lc03(p, seq, 1000, 0, 3, 2, NULL, state, 100); break;         /* no >= n */
        case 7: len = lc03(p, seq, 1000, 0, 0, 2, ch, state, 100);                 /* then a wrap */
                sendto(fd, p, len, 0, (struct sockaddr *)&to, sizeof to);
                len = lc03(p, seq, 1000, 0xFFFFFFF0u, 1, 2, NULL, state, 32); break;
        case 8: len = lc02(p, seq, ch64, state, (size_t)slen); break;
        case 9: len = lc02(p, seq, ch, junk, 60000); break;                        /* oversize */
        case 10: len = lc02(p, seq, "DHSOLVE_OTHER", state, (size_t)slen); break;
        case 11: len = lc03(p, seq + 7, 5000, 1000, 1, 5, NULL, state, 1000); break;  /* orphan */
        case 12:
            len = 1 + (size_t)(test_rand(&seed) * 1400);
            for (size_t k = 0; k < len; k++) p[k] = (unsigned char)(test_rand(&seed) * 256);
            break;
        case 13: len = lc02(p, seq, ch, state, (size_t)slen); put32(p + 8 + strlen(ch) + 1 + 40, 0x7fffffff); break;
        case 14: len = lc02(p, seq, ch, state, (size_t)slen - 3); break;            /* cut state */
        case 15: len = lc03(p, seq, 0, 0, 0, 0, ch, "", 0); break;                  /* zeros */
        default: put32(state + 16, (uint32_t)(i >> 32)); put32(state + 20, (uint32_t)i);
                 len = lc02(p, seq, ch, state, (size_t)slen); break;
        }
        if (sendto(fd, p, len, 0, (struct sockaddr *)&to, sizeof to) >= 0) sent++;
    }
    double dt = mono() - t0;
    printf("flood: sent=%ld elapsed_s=%.3f rate_per_s=%.0f\n", sent, dt, dt > 0 ? sent / dt : 0.0);
    fflush(stdout);
    close(fd);
    dhl_close(l);
    return sent == n ? 0 : 1;
}

/* bigpub URL CHANNEL N SIZE RATE: N messages of SIZE bytes through liblcm (fragmented
 * above 64 KiB), byte k of message i = (i * 31 + k) & 255 */
static int mode_bigpub(int argc, char **argv)
{
    if (argc < 5) return 2;
    lcm_t *lc = lcm_create(argv[0]);
    if (!lc) return 2;
    long n = atol(argv[2]), size = atol(argv[3]);
    double rate = atof(argv[4]), due = mono();
    unsigned char *b = malloc((size_t)size);
    long sent = 0;
    for (long i = 0; i < n; i++) {
        while (rate > 0 && due > mono()) { struct timespec d = { 0, 1000000L }; nanosleep(&d, NULL); }
        due += rate > 0 ? 1 / rate : 0;
        for (long k = 0; k < size; k++) b[k] = (unsigned char)((i * 31 + k) & 255);
        if (lcm_publish(lc, argv[1], b, (unsigned)size) == 0) sent++;
    }
    printf("bigpub: sent=%ld size=%ld\n", sent, size);
    free(b);
    lcm_destroy(lc);
    return sent == n ? 0 : 1;
}

static int want_one(void *user, const char *ch) { return !strcmp(ch, (const char *)user); }

/* bigsub URL CHANNEL N SIZE READY: serve's receiver (udpm_recv.c) with a store of SIZE
 * bytes takes N messages of bigpub; each must be whole */
static int mode_bigsub(int argc, char **argv)
{
    if (argc < 5) return 2;
    dhl_udpm_params p;
    char err[256];
    if (dhl_udpm_parse(argv[0], &p, err, sizeof err)) { fprintf(stderr, "%s\n", err); return 2; }
    long n = atol(argv[2]), size = atol(argv[3]);
    dhl_udpm *u = dhl_udpm_open(&p, (size_t)size, want_one, argv[1], err, sizeof err);
    if (!u) { fprintf(stderr, "test_lcm bigsub: %s\n", err); return 2; }
    touch(argv[4]);
    long got = 0, bad = 0;
    double last = mono();
    while (got + bad < n && mono() - last < 5) {
        const char *ch;
        const void *d;
        size_t sz;
        int r = dhl_udpm_recv(u, 100, &ch, &d, &sz, err, sizeof err);
        if (r < 0) break;
        if (!r) continue;
        last = mono();
        const unsigned char *m = d;
        int ok = (long)sz == size;
        /* message i starts with (31 i) & 255 and counts up from there */
        for (long k = 0; ok && k < size; k++) ok = m[k] == (unsigned char)((m[0] + k) & 255);
        if (ok) got++; else bad++;
    }
    printf("bigsub: whole=%ld bad=%ld dropped=%ld", got, bad, dhl_udpm_dropped(u, -1));
    for (int i = 0; i < DHL_NDROP; i++) printf(" %s=%ld", dhl_drop_name(i), dhl_udpm_dropped(u, i));
    putchar('\n');
    dhl_udpm_close(u);
    return got == n && !bad ? 0 : 1;
}

/* logcount LOG CHANNEL: events on CHANNEL in an LCM log */
static int mode_logcount(int argc, char **argv)
{
    if (argc < 2) return 2;
    lcm_eventlog_t *log = lcm_eventlog_create(argv[0], "r");
    if (!log) return 2;
    long n = 0;
    lcm_eventlog_event_t *e;
    while ((e = lcm_eventlog_read_next_event(log))) {
        if (!strcmp(e->channel, argv[1])) n++;
        lcm_eventlog_free_event(e);
    }
    lcm_eventlog_destroy(log);
    printf("%ld\n", n);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "gen")) return mode_gen(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "sub")) return mode_sub(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "req")) return mode_req(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "inject")) return mode_inject(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "flood")) return mode_flood(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "logcount")) return mode_logcount(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "bigpub")) return mode_bigpub(argc - 2, argv + 2);
    if (argc > 1 && !strcmp(argv[1], "bigsub")) return mode_bigsub(argc - 2, argv + 2);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open),
        cmocka_unit_test(test_items_kin),
        cmocka_unit_test(test_items_dyn),
        cmocka_unit_test(test_items_record_and_state),
        cmocka_unit_test(test_memq_publish),
        cmocka_unit_test(test_check_state),
        cmocka_unit_test(test_check_state_fuzz),
        cmocka_unit_test(test_check_state_bounded),
        cmocka_unit_test(test_check_state_escaped),
        cmocka_unit_test(test_url_checks),
        cmocka_unit_test(test_udpm_rx),
        cmocka_unit_test(test_udpm_rx_fuzz),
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
