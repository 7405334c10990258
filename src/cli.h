/* cli.h - what main.c shares with the verb modules (verbs_*.c): the options, the
 * per-stream context and the verb table entry.  a verb evaluates one record into
 * output items and never prints; main.c owns the stream, stdout and stderr. */
#ifndef DH_CLI_H
#define DH_CLI_H

#include "kin.h"
#include "model.h"
#include "out.h"
#include "rank.h"

/* exit status, as dhsolve(1) documents it */
enum { EXIT_RECORD = 1, EXIT_USAGE = 2, EXIT_ROBOT = 3 };

enum { LIMITS_WARN, LIMITS_ERROR, LIMITS_IGNORE };
enum { POSE_MATRIX, POSE_QUAT, POSE_POSITION };    /* ik --pose */

typedef struct {
    const char *verb, *robot;
    int format;             /* -1 until chosen */
    int deg, all, tool_axes, christoffel, rigid, unbuffered, keep_going, limits;
    int lagrange;           /* id: tau by the Lagrangian path instead of newton-euler */
    double tol;
    double dt, time;        /* sim: step and duration (0 = default) */
    long steps, every;      /* sim: step count (0 = from time), print every k-th step */
    const char *torque;     /* sim: "T1,...,Tn" held, "-" one stdin record per step, NULL zero */
    int task;               /* 0 = the robot file's */
    /* ik, scan (verbs_ik.c) */
    int pose;               /* ik: the target's form, enum below */
    int iterations, restarts;   /* ik: per start (0: default), random starts (-1: default) */
    double residual;        /* ik: success threshold (0: default) */
    long long seed;         /* ik, scan: random generator seed (-1: default 1) */
    long grid, samples;     /* scan: points per coordinate, or random samples */
    int singular_only;      /* scan */
    char **ranges;          /* scan: the --range arguments, qI=LO:HI */
    int nranges;
    /* LCM (lcmio.c, verbs_serve.c) */
    int lcm, quiet;         /* --lcm: publish every record; --quiet: not on stdout */
    const char *lcm_url;    /* NULL: $LCM_DEFAULT_URL, else LCM's default */
    const char *channel;    /* results (NULL: DHSOLVE_<VERB>) */
    const char *listen;     /* serve: joint states (NULL: DHSOLVE_STATE) */
    double rate;            /* messages/s, 0 unpaced */
    long count;             /* serve: stop after this many requests (0: never) */
    char **values;
    int nvalues;
} options;

typedef struct ctx ctx;
/* fills items (at most DH_MAX_ITEMS) from one record, returns how many; < 0 when the
 * record fails, with ctx.err saying why */
typedef int (*verb_fn)(ctx *c, const double *rec, dh_item *items);
/* allocates what the verb needs in ctx once per stream; nonzero with ctx.err on failure */
typedef int (*verb_setup_fn)(ctx *c);
/* a verb that makes its own records (sim, scan): emits each through ctx.emit;
 * returns 0, or an exit status with ctx.err set */
typedef int (*verb_run_fn)(ctx *c);

#define DH_MAX_ITEMS 16

typedef struct {
    const char *name;
    int groups;             /* n-vectors per record: q | q qd | q qd qdd */
    verb_fn eval;           /* one output record per input record; NULL for info and run verbs */
    verb_setup_fn setup;    /* may be NULL */
    verb_run_fn run;        /* may be NULL */
    const char *summary;
} verb;

struct ctx {
    const dh_model *m;
    const options *o;
    dh_kin *k;
    dh_rank *r;
    double *J;              /* (6 x nq) */
    double *T;              /* (16 x (nlink + 1)) */
    char task_name[24];
    char err[256];          /* why a record failed */
    void *dyn;              /* dh_dyn workspace of the dynamics verbs */
    void *lcm;              /* LCM publisher, when --lcm */
    void *ext;              /* workspace of other verb modules */
    /* write one output record (run verbs); nonzero on failure, with errno set */
    int (*emit)(ctx *c, const dh_item *items, int n);
    void *emit_state;
    /* records that are not groups of nq values (ik: a pose, then optionally a seed q):
     * setup sets rec_min and rec_max values per record, and rec_q where a q starts (for
     * --deg); eval finds the count of the current record in nvals */
    int rec_min, rec_max, rec_q, nvals;
    /* set by eval: the record was output but counts as failed (ik: target not reached);
     * err says why; the stream goes on, and the exit status is 1 at the end (soft_failed) */
    int soft_fail, soft_failed;
    /* set by a verb's setup: frees what it allocated (main calls it at the end) */
    void (*teardown)(ctx *c);
    /* serve: the verb that answers; run one record through the stream as main does
     * (limits, eval, errors, emit), 1 when it failed (message printed); one line on stderr */
    const verb *target;
    int (*record)(ctx *c, const verb *v, const double *rec, const char *where);
    void (*warn)(ctx *c, const char *msg);
};


/* the verbs, one module per family */
extern const verb verb_info, verb_fk, verb_jac, verb_rank;
extern const verb verb_ik, verb_scan;
extern const verb verb_dyn, verb_id, verb_fd, verb_sim;
extern const verb verb_serve;

#endif
