/* verbs_observe.c - observe: the momentum observer's external torque estimate r, one
 * record t q qd tau in, one out (the observer's state runs through the stream). */
#include "cli.h"
#include "dyn.h"
#include "observe.h"
#include "records.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define OBSERVE_GAIN 10.0       /* 1/s: a lag of 0.1 s */

typedef struct dh_ws_obs {
    dh_observe *o;
    double r[DH_MAX_Q];
} obs_ws;

static void teardown_obs(ctx *c)
{
    obs_ws *w = c->obs;
    if (!w) return;
    dh_observe_free(w->o);
    free(w);
    c->obs = NULL;
}

static int setup_obs(ctx *c)
{
    const dh_model *m = c->m;
    int n = m->nq;
    char msg[200];
    if (dh_dyn_check(m, msg, sizeof msg)) {
        snprintf(c->err, sizeof c->err, "observe: %s", msg);
        return 1;
    }
    double K[DH_MAX_Q];
    for (int k = 0; k < n; k++) K[k] = OBSERVE_GAIN;
    if (c->o->gain) {
        double v[DH_MAX_Q + 1];
        int blank, got = dh_parse_record(m, c->o->gain, strlen(c->o->gain), v, DH_MAX_Q + 1, NULL, &blank, msg, sizeof msg);
        int ok = got == 1 || got == n;
        for (int k = 0; k < got && ok; k++) ok = v[k] > 0 && isfinite(v[k]);
        if (!ok) {
            snprintf(c->err, sizeof c->err, "--gain needs one positive number or %d ('10' or '10,10,...'), not '%s'", n, c->o->gain);
            return 1;
        }
        for (int k = 0; k < n; k++) K[k] = v[got == 1 ? 0 : k];
    }
    obs_ws *w = calloc(1, sizeof *w);
    c->obs = w;
    c->teardown = teardown_obs;
    if (!w || !(w->o = dh_observe_alloc(m, K, c->o->rigid))) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    return 0;
}

static int eval_observe(ctx *c, const double *rec, dh_item *it)
{
    const dh_model *m = c->m;
    obs_ws *w = c->obs;
    int n = m->nq, k = 0;
    int st = dh_observe_step(m, w->o, rec[0], rec + 1, rec + 1 + n, rec + 1 + 2 * n, w->r);
    if (st) {
        snprintf(c->err, sizeof c->err, st == 1 ? "t does not increase" : "result is not finite");
        return -1;
    }
    /* plain: r alone */
    if (c->o->format != DH_PLAIN) it[k++] = (dh_item){ .key = "t", .kind = DH_ITEM_NUMBER, .x = rec[0] };
    it[k++] = (dh_item){ .key = "r", .kind = DH_ITEM_VECTOR, .cols = n, .v = w->r };
    return k;
}

const verb verb_observe = { .name = "observe", .groups = 3, .eval = eval_observe, .setup = setup_obs,
    .summary = "momentum observer: external torque estimate r from records t q qd tau",
    .opts = OPT_VALUES | OPT_RIGID | OPT_GAIN | OPT_LCM, .lead = 1,
    .deg_groups = 2, .lcm_type = DHL_RECORD };
