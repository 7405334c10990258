/* lcmio.c - output items -> dhsolve LCM messages; joint-state requests checked byte by
 * byte before anything decodes them.  see lcmio.h. */
#include "lcmio.h"

#include <lcm/lcm.h>
#include <math.h>
#include <regex.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dhsolve_dynamics_t.h"
#include "dhsolve_item_t.h"
#include "dhsolve_jacobian_t.h"
#include "dhsolve_joint_state_t.h"
#include "dhsolve_pose_t.h"
#include "dhsolve_record_t.h"
#include "model.h"
#include "udpm_recv.h"

struct dhl {
    lcm_t *lc;
    char err[256];
    char *url;              /* as given, or $LCM_DEFAULT_URL, or LCM's default */
    /* publisher */
    char *channel, *robot, *verb;
    int nq;
    double rate, due;       /* pacing: the time the next message is due, monotonic s */
    long npub;
    int stamped;
    int64_t utime, seq;
    unsigned char *buf;     /* encode buffer, grows to the largest message once */
    size_t cap;
    void **pool;            /* row pointers of the generated structs' 2-d and 3-d arrays */
    size_t npool, used;
    dhsolve_item_t *rec_items;
    double *scalars;
    int nrec_items;
    /* subscriber */
    lcm_subscription_t *sub;
    int rx_ok;
    int sub_nq, sub_need;
    char sub_robot[DH_NAME_MAX];
    double *sbuf;           /* 4 x nq */
    dhl_state_fn on_state;
    dhl_reject_fn on_reject;
    void *user;
    long rejected[DHL_NBAD];
    /* udpm: serve's own receiver (udpm_recv.c), never liblcm's */
    dhl_udpm *udpm;
    regex_t listen;
    int have_listen;
    const char *selftest;   /* the self-test's channel while it runs */
};

static void seterr(dhl *l, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(l->err, sizeof l->err, fmt, ap);
    va_end(ap);
}

int64_t dhl_now_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_REALTIME, &t);
    return (int64_t)t.tv_sec * 1000000 + t.tv_nsec / 1000;
}

static double mono_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static char *dupstr(const char *s)
{
    size_t n = strlen(s ? s : "") + 1;
    char *p = malloc(n);
    if (p) memcpy(p, s ? s : "", n);
    return p;
}

#define DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"

/* the options of file:// (mode, speed, start_timestamp): LCM 1.3.1 warns about an unknown
 * one and ignores it, and reads numbers with strtol */
static int check_file_options(const char *q, char *err, size_t es)
{
    for (const char *o = q; o && *o; ) {
        const char *end = strchr(o, '&');
        size_t olen = end ? (size_t)(end - o) : strlen(o);
        char opt[128];
        snprintf(opt, sizeof opt, "%.*s", (int)(olen < sizeof opt ? olen : sizeof opt - 1), o);
        char *val = strchr(opt, '=');
        if (val) *val++ = 0;
        char *e = NULL;
        if (!strcmp(opt, "mode")) {
            if (!val || (strcmp(val, "r") && strcmp(val, "w") && strcmp(val, "a"))) {
                snprintf(err, es, "file:// mode must be r, w or a");
                return -1;
            }
        } else if (!strcmp(opt, "speed")) {
            double v = val ? strtod(val, &e) : NAN;
            if (!val || !*val || *e || !isfinite(v) || v < 0) {
                snprintf(err, es, "file:// speed must be a number >= 0 (0: as fast as possible)");
                return -1;
            }
        } else if (!strcmp(opt, "start_timestamp")) {
            if (val) strtoll(val, &e, 10);
            if (!val || !*val || *e) {
                snprintf(err, es, "file:// start_timestamp must be an integer (microseconds)");
                return -1;
            }
        } else {
            snprintf(err, es, "unknown file:// option '%s' (file takes mode, speed, start_timestamp)", opt);
            return -1;
        }
        o = end ? end + 1 : NULL;
    }
    return 0;
}

/* the URL's options, checked before LCM sees them (LCM 1.3.1 takes ttl=-1 as 255 and
 * ttl=99999 as 159, and ignores an unknown option) */
static int check_url(const char *url, char *err, size_t es)
{
    dhl_udpm_params p;
    if (!strncmp(url, "udpm://", 7)) return dhl_udpm_parse(url, &p, err, es);
    if (!strncmp(url, "memq://", 7) && url[7]) {
        snprintf(err, es, "memq:// takes no address and no options");
        return -1;
    }
    if (!strncmp(url, "file://", 7)) return check_file_options(strchr(url, '?') ? strchr(url, '?') + 1 : NULL, err, es);
    return 0;
}

dhl *dhl_open(const char *url, char *err, size_t errsize)
{
    const char *env = getenv("LCM_DEFAULT_URL");
    const char *u = url ? url : env && env[0] ? env : DEFAULT_URL;
    char why[200];
    if (check_url(u, why, sizeof why)) {
        snprintf(err, errsize, "bad URL %s: %s", u, why);
        return NULL;
    }
    dhl *l = calloc(1, sizeof *l);
    if (!l || !(l->url = dupstr(u))) { free(l); snprintf(err, errsize, "out of memory"); return NULL; }
    l->lc = lcm_create(u);
    if (!l->lc) {
        snprintf(err, errsize, "cannot start LCM at %s%s: a bad URL, or no route for multicast "
                 "(see LCM in dhsolve(1))", u, url || (env && env[0]) ? "" : " (LCM's default)");
        free(l->url);
        free(l);
        return NULL;
    }
    return l;
}

void dhl_close(dhl *l)
{
    if (!l) return;
    if (l->sub) lcm_unsubscribe(l->lc, l->sub);
    dhl_udpm_close(l->udpm);
    if (l->have_listen) regfree(&l->listen);
    lcm_destroy(l->lc);
    free(l->url); free(l->channel); free(l->robot); free(l->verb);
    free(l->buf); free(l->pool); free(l->rec_items); free(l->scalars); free(l->sbuf);
    free(l);
}

const char *dhl_error(const dhl *l) { return l->err; }
void *dhl_lcm(dhl *l) { return l->lc; }

void dhl_default_channel(const char *verb, char *out, size_t size)
{
    int n = snprintf(out, size, "DHSOLVE_%s", verb);
    for (int i = 8; i < n && (size_t)i < size; i++)
        if (out[i] >= 'a' && out[i] <= 'z') out[i] = (char)(out[i] - 'a' + 'A');
}
long dhl_published(const dhl *l) { return l->npub; }

int dhl_publisher(dhl *l, const char *channel, const char *robot, int nq, const char *verb, double rate)
{
    /* LCM refuses a longer channel only at the first udpm publish, after a record is out */
    size_t cl = strlen(channel ? channel : "");
    if (cl > DHL_CHANNEL_MAX || cl == 0) {
        seterr(l, "the channel name has %zu characters; LCM takes 1 to %d", cl, DHL_CHANNEL_MAX);
        return -1;
    }
    free(l->channel); free(l->robot); free(l->verb);
    l->channel = dupstr(channel);
    l->robot = dupstr(robot);
    l->verb = dupstr(verb);
    if (!l->channel || !l->robot || !l->verb) { seterr(l, "out of memory"); return -1; }
    l->nq = nq;
    l->rate = rate;
    l->due = 0;
    return 0;
}

void dhl_stamp(dhl *l, int64_t utime, int64_t seq)
{
    l->stamped = 1;
    l->utime = utime;
    l->seq = seq;
}

/* ---- items -> message type ---- */

enum { ANY = -1, NQ = -2 };
typedef struct { const char *key; int kind; int rows, cols; } spec;

static const spec pose_spec[] = {
    { "T", DH_ITEM_MATRIX, 4, 4 }, { "frames", DH_ITEM_MATRICES, ANY, 0 }, { NULL, 0, 0, 0 } };
static const spec jac_spec[] = {
    { "J", DH_ITEM_MATRIX, ANY, NQ }, { "rank", DH_ITEM_INT, 0, 0 }, { "full", DH_ITEM_INT, 0, 0 },
    { "singular", DH_ITEM_BOOL, 0, 0 }, { "manipulability", DH_ITEM_NUMBER, 0, 0 },
    { "condition", DH_ITEM_NUMBER, 0, 0 }, { "sigma", DH_ITEM_VECTOR, 0, ANY },
    { "lost", DH_ITEM_LIST, ANY, ANY }, { "null", DH_ITEM_LIST, ANY, NQ },
    { "task", DH_ITEM_STRING, 0, 0 }, { "singularity", DH_ITEM_STRING, 0, 0 }, { NULL, 0, 0, 0 } };
static const spec state_spec[] = {
    { "q", DH_ITEM_VECTOR, 0, NQ }, { "qd", DH_ITEM_VECTOR, 0, NQ }, { "qdd", DH_ITEM_VECTOR, 0, NQ },
    { "tau", DH_ITEM_VECTOR, 0, NQ }, { "t", DH_ITEM_NUMBER, 0, 0 }, { NULL, 0, 0, 0 } };
static const spec dyn_spec[] = {
    { "D", DH_ITEM_MATRIX, NQ, NQ }, { "C", DH_ITEM_MATRIX, NQ, NQ }, { "g", DH_ITEM_VECTOR, 0, NQ },
    { "christoffel", DH_ITEM_CUBE, NQ, 0 }, { "tau", DH_ITEM_VECTOR, 0, NQ },
    { "qdd", DH_ITEM_VECTOR, 0, NQ }, { NULL, 0, 0, 0 } };

static const dh_item *find(const dh_item *it, int n, const char *key)
{
    for (int i = 0; i < n; i++) if (!strcmp(it[i].key, key)) return &it[i];
    return NULL;
}

static int dim_ok(int want, int got, int nq) { return want == ANY || (want == NQ ? got == nq : got == want); }

/* every item is one of the spec's keys, with its kind and shape, and at most once */
static int fits(const spec *sp, const dh_item *it, int n, int nq)
{
    for (int i = 0; i < n; i++) {
        const spec *s = sp;
        while (s->key && strcmp(s->key, it[i].key)) s++;
        if (!s->key || s->kind != it[i].kind) return 0;
        if (find(it, i, it[i].key)) return 0;
        int k = it[i].kind;
        if (k == DH_ITEM_MATRIX || k == DH_ITEM_LIST || k == DH_ITEM_MATRICES || k == DH_ITEM_CUBE)
            if (!dim_ok(s->rows, it[i].rows, nq) || it[i].rows < 0) return 0;
        if ((k == DH_ITEM_MATRIX || k == DH_ITEM_LIST || k == DH_ITEM_VECTOR) &&
            (!dim_ok(s->cols, it[i].cols, nq) || it[i].cols < 0)) return 0;
    }
    return 1;
}

int dhl_type_of(const dhl *l, const dh_item *it, int n)
{
    int nq = l->nq;
    if (find(it, n, "T") && fits(pose_spec, it, n, nq)) return DHL_POSE;
    if ((find(it, n, "J") || find(it, n, "sigma")) && fits(jac_spec, it, n, nq)) return DHL_JACOBIAN;
    if (find(it, n, "q") && fits(state_spec, it, n, nq)) return DHL_JOINT_STATE;
    if (n > 0 && fits(dyn_spec, it, n, nq)) return DHL_DYNAMICS;
    return DHL_RECORD;
}

const char *dhl_type_name(int type)
{
    static const char *names[] = { "dhsolve.pose_t", "dhsolve.jacobian_t", "dhsolve.dynamics_t",
                                   "dhsolve.joint_state_t", "dhsolve.record_t" };
    return type >= 0 && type <= DHL_RECORD ? names[type] : "?";
}

/* ---- encoding ---- */

static int reserve_buf(dhl *l, int size)
{
    if (size < 0) { seterr(l, "message too large to encode"); return -1; }
    if ((size_t)size <= l->cap) return 0;
    unsigned char *p = realloc(l->buf, (size_t)size);
    if (!p) { seterr(l, "out of memory"); return -1; }
    l->buf = p;
    l->cap = (size_t)size;
    return 0;
}

/* room for the row pointers of one record, before any is handed out */
static int reserve_pool(dhl *l, const dh_item *it, int n)
{
    size_t need = 8;
    for (int i = 0; i < n; i++) {
        size_t r = it[i].rows > 0 ? (size_t)it[i].rows : 0;
        if (it[i].kind == DH_ITEM_CUBE) need += r + r * r;
        else need += r;
    }
    l->used = 0;
    if (need <= l->npool) return 0;
    void **p = realloc(l->pool, need * sizeof *p);
    if (!p) { seterr(l, "out of memory"); return -1; }
    l->pool = p;
    l->npool = need;
    return 0;
}

/* row pointers into a row-major rows x cols block */
static double **rows_of(dhl *l, const double *v, int rows, int cols)
{
    if (rows <= 0) return NULL;
    double **r = (double **)(l->pool + l->used);
    l->used += (size_t)rows;
    for (int i = 0; i < rows; i++) r[i] = (double *)v + (size_t)i * cols;
    return r;
}

static double ***cube_of(dhl *l, const double *v, int n)
{
    if (n <= 0) return NULL;
    double ***c = (double ***)(l->pool + l->used);
    l->used += (size_t)n;
    for (int i = 0; i < n; i++) c[i] = rows_of(l, v + (size_t)i * n * n, n, n);
    return c;
}

static const double *vec(const dh_item *it, int *len)
{
    *len = it ? it->cols : 0;
    return it ? it->v : NULL;
}

static int64_t next_utime(dhl *l) { return l->stamped ? l->utime : dhl_now_us(); }
static int64_t next_seq(dhl *l) { return l->stamped ? l->seq : l->npub; }

/* every message starts utime, seq, robot; the rest zero (empty arrays) */
#define HEADER(m) (memset(&(m), 0, sizeof (m)), (m).utime = next_utime(l), (m).seq = next_seq(l), \
                   (m).robot = l->robot)

#define ENCODE(type, msg, data) do {                                     \
        int size_ = type##_encoded_size(&(msg));                          \
        if (reserve_buf(l, size_)) return -1;                             \
        int len_ = type##_encode(l->buf, 0, size_, &(msg));               \
        if (len_ < 0) { seterr(l, "cannot encode a " #type); return -1; } \
        *(data) = l->buf;                                                 \
        return len_;                                                      \
    } while (0)

static int encode_pose(dhl *l, const dh_item *it, int n, const void **data)
{
    dhsolve_pose_t m;
    HEADER(m);
    const dh_item *T = find(it, n, "T"), *f = find(it, n, "frames");
    memcpy(m.T, T->v, sizeof m.T);
    if (f) {
        m.nframes = f->rows;
        m.frames = rows_of(l, f->v, f->rows, 16);
    }
    ENCODE(dhsolve_pose_t, m, data);
}

static int encode_jacobian(dhl *l, const dh_item *it, int n, const void **data)
{
    dhsolve_jacobian_t m;
    HEADER(m);
    m.cols = l->nq;
    m.rank = m.full = -1;
    m.manipulability = m.condition = NAN;
    m.task = m.singularity = "";
    const dh_item *x;
    if ((x = find(it, n, "J"))) { m.rows = x->rows; m.J = rows_of(l, x->v, x->rows, x->cols); }
    if ((x = find(it, n, "rank"))) m.rank = (int32_t)x->i;
    if ((x = find(it, n, "full"))) m.full = (int32_t)x->i;
    if ((x = find(it, n, "singular"))) m.singular = x->i != 0;
    if ((x = find(it, n, "manipulability"))) m.manipulability = x->x;
    if ((x = find(it, n, "condition"))) m.condition = x->x;
    if ((x = find(it, n, "sigma"))) { m.nsigma = x->cols; m.sigma = (double *)x->v; }
    if ((x = find(it, n, "lost"))) { m.m = x->cols; m.nlost = x->rows; m.lost = rows_of(l, x->v, x->rows, x->cols); }
    if ((x = find(it, n, "null"))) { m.nnull = x->rows; m.nullspace = rows_of(l, x->v, x->rows, x->cols); }
    if ((x = find(it, n, "task"))) m.task = (char *)(x->s ? x->s : "");
    if ((x = find(it, n, "singularity"))) m.singularity = (char *)(x->s ? x->s : "");
    ENCODE(dhsolve_jacobian_t, m, data);
}

static int encode_dynamics(dhl *l, const dh_item *it, int n, const void **data)
{
    dhsolve_dynamics_t m;
    HEADER(m);
    m.n = l->nq;
    const dh_item *x;
    if ((x = find(it, n, "D"))) { m.nD = x->rows; m.D = rows_of(l, x->v, x->rows, x->cols); }
    if ((x = find(it, n, "C"))) { m.nC = x->rows; m.C = rows_of(l, x->v, x->rows, x->cols); }
    if ((x = find(it, n, "christoffel"))) { m.nchristoffel = x->rows; m.christoffel = cube_of(l, x->v, x->rows); }
    m.g = (double *)vec(find(it, n, "g"), &m.ng);
    m.tau = (double *)vec(find(it, n, "tau"), &m.ntau);
    m.qdd = (double *)vec(find(it, n, "qdd"), &m.nqdd);
    ENCODE(dhsolve_dynamics_t, m, data);
}

static int encode_state_msg(dhl *l, dhsolve_joint_state_t *m, const void **data)
{
    ENCODE(dhsolve_joint_state_t, *m, data);
}

static int encode_joint_state(dhl *l, const dh_item *it, int n, const void **data)
{
    dhsolve_joint_state_t m;
    HEADER(m);
    const dh_item *t = find(it, n, "t");
    m.t = t ? t->x : 0;
    m.q = (double *)vec(find(it, n, "q"), &m.n);
    m.qd = (double *)vec(find(it, n, "qd"), &m.nqd);
    m.qdd = (double *)vec(find(it, n, "qdd"), &m.nqdd);
    m.tau = (double *)vec(find(it, n, "tau"), &m.ntau);
    return encode_state_msg(l, &m, data);
}

static int encode_record(dhl *l, const dh_item *it, int n, const void **data)
{
    if (n > l->nrec_items) {
        dhsolve_item_t *p = realloc(l->rec_items, (size_t)n * sizeof *p);
        if (!p) { seterr(l, "out of memory"); return -1; }
        l->rec_items = p;
        double *s = realloc(l->scalars, (size_t)n * sizeof *s);
        if (!s) { seterr(l, "out of memory"); return -1; }
        l->scalars = s;
        l->nrec_items = n;
    }
    dhsolve_record_t m;
    HEADER(m);
    m.verb = l->verb;
    m.nitems = n;
    m.items = l->rec_items;
    for (int i = 0; i < n; i++) {
        dhsolve_item_t *d = &l->rec_items[i];
        const dh_item *s = &it[i];
        d->key = (char *)s->key;
        d->kind = (int8_t)s->kind;
        d->rows = s->rows;
        d->cols = s->cols;
        d->nv = (int32_t)dh_item_size(s);
        d->s = (char *)(s->kind == DH_ITEM_STRING && s->s ? s->s : "");
        if (s->kind == DH_ITEM_NUMBER) { l->scalars[i] = s->x; d->v = &l->scalars[i]; }
        else if (s->kind == DH_ITEM_INT || s->kind == DH_ITEM_BOOL) { l->scalars[i] = (double)s->i; d->v = &l->scalars[i]; }
        else d->v = (double *)s->v;
    }
    ENCODE(dhsolve_record_t, m, data);
}

int dhl_encode(dhl *l, const dh_item *items, int n, const void **data)
{
    return dhl_encode_as(l, dhl_type_of(l, items, n), items, n, data);
}

int dhl_encode_as(dhl *l, int type, const dh_item *items, int n, const void **data)
{
    if (reserve_pool(l, items, n)) return -1;
    switch (type) {
    case DHL_POSE: return encode_pose(l, items, n, data);
    case DHL_JACOBIAN: return encode_jacobian(l, items, n, data);
    case DHL_DYNAMICS: return encode_dynamics(l, items, n, data);
    case DHL_JOINT_STATE: return encode_joint_state(l, items, n, data);
    default: return encode_record(l, items, n, data);
    }
}

/* publish until caught up with rate x elapsed time, then sleep 1 ms (a sleep per
 * message costs ~80 us on small VMs); no credit beyond 10 ms, so a stalled input does
 * not come out as a burst */
static void pace(dhl *l)
{
    if (!(l->rate > 0)) return;
    double now = mono_s();
    if (l->due < now - 0.01) l->due = now - 0.01;
    while (l->due > now) {
        struct timespec d = { 0, 1000000L };
        nanosleep(&d, NULL);
        now = mono_s();
    }
    l->due += 1 / l->rate;
}

int dhl_publish(dhl *l, const dh_item *items, int n)
{
    return dhl_publish_as(l, dhl_type_of(l, items, n), items, n);
}

int dhl_publish_as(dhl *l, int type, const dh_item *items, int n)
{
    const void *data;
    int len = dhl_encode_as(l, type, items, n, &data);
    if (len < 0) return -1;
    pace(l);
    if (lcm_publish(l->lc, l->channel, data, (unsigned)len) != 0) {
        seterr(l, "cannot publish on channel %s", l->channel);
        return -1;
    }
    l->npub++;
    return 0;
}

int dhl_encode_state(dhl *l, const dhl_state *s, const void **data)
{
    dhsolve_joint_state_t m;
    memset(&m, 0, sizeof m);
    m.utime = s->utime;
    m.seq = s->seq;
    m.robot = (char *)s->robot;
    m.t = s->t;
    m.n = s->n; m.nqd = s->nqd; m.nqdd = s->nqdd; m.ntau = s->ntau;
    m.q = (double *)s->q; m.qd = (double *)s->qd; m.qdd = (double *)s->qdd; m.tau = (double *)s->tau;
    return encode_state_msg(l, &m, data);
}

/* ---- checking joint states ---- */

const char *dhl_reject_name(int why)
{
    static const char *names[DHL_NBAD] = { "type", "size", "n", "missing", "value", "robot" };
    return why >= 0 && why < DHL_NBAD ? names[why] : "?";
}

static uint32_t rd32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static uint64_t rd64(const unsigned char *p) { return (uint64_t)rd32(p) << 32 | rd32(p + 4); }

static double rdd(const unsigned char *p)
{
    uint64_t u = rd64(p);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

static int reject(char *why, size_t ws, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, ws, fmt, ap);
    va_end(ap);
    return code;
}

size_t dhl_state_max_size(int nq)
{
    /* hash, utime, seq, the robot name (length and up to sizeof robot bytes), t, the four
     * lengths, and four vectors of nq doubles */
    return 8 + 8 + 8 + 4 + sizeof ((dhl_state *)0)->robot + 8 + 16 + (size_t)32 * (size_t)(nq > 0 ? nq : 0);
}

/* s as printable ASCII for a message: a byte outside ' '..'~', a backslash or a quote
 * as \xHH, so a name from a packet cannot forge a line or move a terminal's cursor */
static const char *escaped(const char *s, char *out, size_t size)
{
    static const char hex[] = "0123456789abcdef";
    size_t k = 0;
    for (const unsigned char *c = (const unsigned char *)s; *c && k + 5 < size; c++) {
        if (*c >= ' ' && *c <= '~' && *c != '\\' && *c != '\'') out[k++] = (char)*c;
        else {
            out[k++] = '\\'; out[k++] = 'x';
            out[k++] = hex[*c >> 4]; out[k++] = hex[*c & 15];
        }
    }
    out[k] = 0;
    return out;
}

int dhl_check_state(const void *data, size_t len, int nq, const char *robot, int need,
                    dhl_state *s, double *buf, char *why, size_t ws)
{
    const unsigned char *p = data;
    memset(s, 0, sizeof *s);
    /* before reading a byte: a length is only trusted up to the largest state */
    if (len > dhl_state_max_size(nq))
        return reject(why, ws, DHL_BAD_SIZE, "%zu bytes: longer than the largest joint state of "
                      "this robot (%zu bytes)", len, dhl_state_max_size(nq));
    if (len < 8)
        return reject(why, ws, DHL_BAD_SIZE, "%zu bytes: too short for a message", len);
    if ((int64_t)rd64(p) != __dhsolve_joint_state_t_get_hash())
        return reject(why, ws, DHL_BAD_TYPE, "not a dhsolve.joint_state_t (fingerprint %016llx)",
                      (unsigned long long)rd64(p));
    size_t off = 8;
    if (len - off < 8 + 8 + 4)
        return reject(why, ws, DHL_BAD_SIZE, "%zu bytes: too short for a joint_state_t", len);
    s->utime = (int64_t)rd64(p + off);
    s->seq = (int64_t)rd64(p + off + 8);
    int32_t slen = (int32_t)rd32(p + off + 16);
    off += 20;
    if (slen < 1 || (size_t)slen > len - off)
        return reject(why, ws, DHL_BAD_SIZE, "robot name of %ld bytes declared, %zu bytes left",
                      (long)slen, len - off);
    const char *name = (const char *)p + off;
    if (name[slen - 1] != 0 || memchr(name, 0, (size_t)slen) != name + slen - 1)
        return reject(why, ws, DHL_BAD_SIZE, "robot name is not one NUL-terminated string of %ld bytes", (long)slen);
    snprintf(s->robot, sizeof s->robot, "%s", name);
    int long_name = slen > (int32_t)sizeof s->robot;
    off += (size_t)slen;
    if (len - off < 8 + 16)
        return reject(why, ws, DHL_BAD_SIZE, "%zu bytes: the lengths are cut off", len);
    s->t = rdd(p + off);
    int32_t cnt[4];
    for (int i = 0; i < 4; i++) cnt[i] = (int32_t)rd32(p + off + 8 + 4 * i);
    off += 24;
    int64_t total = 0;
    for (int i = 0; i < 4; i++) {
        if (cnt[i] < 0)
            return reject(why, ws, DHL_BAD_SIZE, "negative length %ld", (long)cnt[i]);
        total += cnt[i];
    }
    /* at most 4 x INT32_MAX doubles: no overflow in 64 bits */
    if ((uint64_t)total * 8 != len - off)
        return reject(why, ws, DHL_BAD_SIZE, "declares n=%ld nqd=%ld nqdd=%ld ntau=%ld, %llu bytes of "
                      "doubles, the packet has %zu", (long)cnt[0], (long)cnt[1], (long)cnt[2], (long)cnt[3],
                      (unsigned long long)total * 8, len - off);
    s->n = cnt[0]; s->nqd = cnt[1]; s->nqdd = cnt[2]; s->ntau = cnt[3];
    if (s->n != nq)
        return reject(why, ws, DHL_BAD_N, "n = %d, the robot has %d coordinates", s->n, nq);
    static const char *vname[4] = { "q", "qd", "qdd", "tau" };
    for (int i = 1; i < 4; i++)
        if (cnt[i] != 0 && cnt[i] != s->n)
            return reject(why, ws, DHL_BAD_N, "%s has %ld values, not 0 or n = %d", vname[i], (long)cnt[i], s->n);
    if ((need & DHL_NEED_QD) && !s->nqd) return reject(why, ws, DHL_BAD_MISSING, "no qd");
    if ((need & DHL_NEED_QDD) && !s->nqdd) return reject(why, ws, DHL_BAD_MISSING, "no qdd");
    if ((need & DHL_NEED_TAU) && !s->ntau) return reject(why, ws, DHL_BAD_MISSING, "no tau");
    if (!isfinite(s->t)) return reject(why, ws, DHL_BAD_VALUE, "t is not finite");
    const double **dst[4] = { &s->q, &s->qd, &s->qdd, &s->tau };
    for (int i = 0; i < 4; i++) {
        double *v = buf + (size_t)i * nq;
        for (int k = 0; k < cnt[i]; k++, off += 8) {
            v[k] = rdd(p + off);
            if (!isfinite(v[k]))
                return reject(why, ws, DHL_BAD_VALUE, "%s%d is %s", vname[i], k + 1, isnan(v[k]) ? "NaN" : "infinite");
        }
        *dst[i] = cnt[i] ? v : NULL;
    }
    if (robot && s->robot[0] && (long_name || strcmp(s->robot, robot))) {
        char e1[4 * sizeof s->robot + 8], e2[4 * sizeof s->robot + 8];
        return reject(why, ws, DHL_BAD_ROBOT, "for robot '%s%s', this is '%s'", escaped(s->robot, e1, sizeof e1),
                      long_name ? "..." : "", escaped(robot, e2, sizeof e2));
    }
    return -1;
}

/* ---- subscribing ---- */

/* one message on a subscribed channel: checked, then answered or counted */
static void take_message(dhl *l, const void *data, size_t len)
{
    char why[400];
    dhl_state s;
    int r = dhl_check_state(data, len, l->sub_nq, l->sub_robot, l->sub_need, &s, l->sbuf, why, sizeof why);
    if (r >= 0) {
        l->rejected[r]++;
        if (l->on_reject) l->on_reject(l->user, r, why);
        return;
    }
    l->on_state(l->user, &s);
}

static void on_raw(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    dhl *l = user;
    if (l->channel && !strcmp(channel, l->channel)) return;     /* our own answers */
    take_message(l, rb->data, rb->data_size);
}

/* udpm: the channels serve takes, decided from the first datagram of a message */
static int udpm_want(void *user, const char *channel)
{
    dhl *l = user;
    if (l->selftest) return !strcmp(channel, l->selftest);
    if (l->channel && !strcmp(channel, l->channel)) return 0;
    return !regexec(&l->listen, channel, 0, NULL, 0);
}

/* liblcm's self-test, on serve's socket: a datagram to the group must come back (a
 * firewall or a missing route drops it) */
static int udpm_selftest(dhl *l)
{
    char token[64];
    int n = snprintf(token, sizeof token, "dhsolve self test %ld %lld", (long)getpid(), (long long)dhl_now_us());
    l->selftest = "LCM_SELF_TEST";
    int ok = 0;
    if (lcm_publish(l->lc, l->selftest, token, (unsigned)n) == 0) {
        double end = mono_s() + 3;
        while (!ok && mono_s() < end) {
            const char *ch;
            const void *d;
            size_t sz;
            int r = dhl_udpm_recv(l->udpm, 100, &ch, &d, &sz, l->err, sizeof l->err);
            if (r < 0) break;
            ok = r > 0 && sz == (size_t)n && !memcmp(d, token, sz);
        }
    }
    l->selftest = NULL;
    return ok ? 0 : -1;
}

static int subscribe_udpm(dhl *l, const char *channel)
{
    dhl_udpm_params p;
    char pat[300], e[256];
    if (dhl_udpm_parse(l->url, &p, e, sizeof e)) { seterr(l, "bad URL %s: %s", l->url, e); return -1; }
    if (p.transmit_only) { seterr(l, "cannot receive: the URL says transmit_only=1"); return -1; }
    /* LCM anchors a subscription's regex at both ends */
    snprintf(pat, sizeof pat, "^(%s)$", channel);
    int rc = regcomp(&l->listen, pat, REG_EXTENDED | REG_NOSUB);
    if (rc) {
        regerror(rc, &l->listen, e, sizeof e);
        seterr(l, "the channel pattern '%s' is not a regular expression: %s", channel, e);
        return -1;
    }
    l->have_listen = 1;
    l->udpm = dhl_udpm_open(&p, dhl_state_max_size(l->sub_nq), udpm_want, l, e, sizeof e);
    if (!l->udpm) { seterr(l, "cannot receive on channel %s: %s", channel, e); return -1; }
    if (udpm_selftest(l)) {
        seterr(l, "cannot receive on channel %s: the udpm self-test failed (a datagram to the group "
               "did not come back: check the multicast route and the firewall)", channel);
        return -1;
    }
    l->rx_ok = 1;
    return 0;
}

int dhl_subscribe(dhl *l, const char *channel, int nq, const char *robot, int need,
                  dhl_state_fn on_state, dhl_reject_fn on_reject, void *user)
{
    free(l->sbuf);
    l->sbuf = calloc((size_t)4 * (nq > 0 ? nq : 1), sizeof *l->sbuf);
    if (!l->sbuf) { seterr(l, "out of memory"); return -1; }
    l->sub_nq = nq;
    l->sub_need = need;
    snprintf(l->sub_robot, sizeof l->sub_robot, "%s", robot ? robot : "");
    l->on_state = on_state;
    l->on_reject = on_reject;
    l->user = user;
    if (!strncmp(l->url, "udpm://", 7)) return subscribe_udpm(l, channel);
    /* liblcm's receivers of the other network providers trust their packets as udpm's do */
    if (strncmp(l->url, "memq://", 7) && strncmp(l->url, "file://", 7)) {
        seterr(l, "cannot receive over %s: joint states come over udpm://, file:// or memq://", l->url);
        return -1;
    }
    l->sub = lcm_subscribe(l->lc, channel, on_raw, l);
    if (!l->sub || lcm_get_fileno(l->lc) < 0) {
        seterr(l, "cannot receive on channel %s: LCM's receive side did not start", channel);
        return -1;
    }
    /* in-process (memq) or read on demand (file): bounded by the publisher, none dropped */
    lcm_subscription_set_queue_capacity(l->sub, 0);
    l->rx_ok = 1;
    return 0;
}

int dhl_handle(dhl *l, int timeout_ms)
{
    /* LCM 1.3.1 aborts in lcm_handle_timeout when its receive side failed (FD_SET(-1)) */
    if (!l->rx_ok) { seterr(l, "not subscribed"); return -1; }
    if (l->udpm) {
        const char *ch;
        const void *d;
        size_t sz;
        int r = dhl_udpm_recv(l->udpm, timeout_ms, &ch, &d, &sz, l->err, sizeof l->err);
        if (r > 0) take_message(l, d, sz);
        return r;
    }
    int r = lcm_handle_timeout(l->lc, timeout_ms < 0 ? 0 : timeout_ms);
    if (r < 0) seterr(l, "LCM stopped (an error, or the end of a file:// log)");
    return r > 0 ? 1 : r;
}

long dhl_rejected(const dhl *l, int why)
{
    if (why >= 0) return why < DHL_NBAD ? l->rejected[why] : 0;
    long n = 0;
    for (int i = 0; i < DHL_NBAD; i++) n += l->rejected[i];
    return n;
}

void dhl_sync_dropped(dhl *l)
{
    if (l->udpm) dhl_udpm_sync(l->udpm);
}

long dhl_dropped(const dhl *l, int why)
{
    return l->udpm ? dhl_udpm_dropped(l->udpm, why) : 0;
}
