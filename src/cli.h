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

typedef struct {
    const char *verb, *robot;
    int format;             /* -1 until chosen */
    int deg, all, tool_axes, christoffel, rigid, unbuffered, keep_going, limits;
    double tol;
    double dt, time;        /* sim: step and duration (0 = default) */
    long steps, every;      /* sim: step count (0 = from time), print every k-th step */
    const char *torque;     /* sim: "T1,...,Tn" held, "-" one stdin record per step, NULL zero */
    int task;               /* 0 = the robot file's */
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
    /* set by a verb's setup: frees what it allocated (main calls it at the end) */
    void (*teardown)(ctx *c);
};


/* the verbs, one module per family */
extern const verb verb_info, verb_fk, verb_jac, verb_rank;
extern const verb verb_dyn, verb_id, verb_fd, verb_sim;

#endif
