/* verbs_ident.c - regress (the regressor Y, one record in, one out; --names a run). */
#include "cli.h"
#include "regress.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct dh_ws_reg {
    dh_reg *r;
    double *Y;              /* (n x p) */
} reg_ws;

static void teardown_reg(ctx *c)
{
    reg_ws *w = c->reg;
    if (!w) return;
    dh_reg_free(w->r);
    free(w->Y);
    free(w);
    c->reg = NULL;
}

static int setup_reg(ctx *c)
{
    const dh_model *m = c->m;
    reg_ws *w = calloc(1, sizeof *w);
    if (w && (w->r = dh_reg_alloc(m, c->o->rigid)))
        w->Y = calloc((size_t)m->nq * dh_reg_count(w->r) + 1, sizeof *w->Y);
    c->reg = w;
    c->teardown = teardown_reg;
    if (!w || !w->r || !w->Y) { snprintf(c->err, sizeof c->err, "out of memory"); return 1; }
    return 0;
}

/* --names: one a line (json: {"names": [...], "pi": [...]}, pi the file's own values);
 * otherwise the records stream */
static int run_names(ctx *c)
{
    if (!c->o->names) return RUN_STREAM;
    if (c->o->nvalues) { snprintf(c->err, sizeof c->err, "regress --names takes no values"); return EXIT_USAGE; }
    const dh_reg *r = c->reg->r;
    int p = dh_reg_count(r), json = c->o->format == DH_JSON, st = 0;
    if (json) st |= dh_out_text(c->out, "{\"names\":[");
    for (int k = 0; k < p; k++) {
        if (json) {
            if (k) st |= dh_out_text(c->out, ",");
            st |= dh_out_json_string(c->out, dh_reg_name(r, k));
        } else st |= dh_out_printf(c->out, "%s\n", dh_reg_name(r, k));
    }
    if (json) {
        double *pi = c->reg->Y;     /* n x p >= p: free until the first record */
        dh_reg_params(c->m, r, pi);
        st |= dh_out_text(c->out, "],\"pi\":[");
        for (int k = 0; k < p; k++) {
            if (k) st |= dh_out_text(c->out, ",");
            st |= dh_out_number(c->out, pi[k]);
        }
        st |= dh_out_text(c->out, "]}\n");
    }
    st |= dh_out_end_record(c->out);
    if (st) { snprintf(c->err, sizeof c->err, "write error"); return EXIT_SYSTEM; }
    return 0;
}

static int eval_regress(ctx *c, const double *rec, dh_item *it)
{
    const dh_model *m = c->m;
    reg_ws *w = c->reg;
    int n = m->nq;
    dh_regressor(m, w->r, rec, rec + n, rec + 2 * n, w->Y);
    it[0] = (dh_item){ .key = "Y", .kind = DH_ITEM_MATRIX, .rows = n, .cols = dh_reg_count(w->r), .v = w->Y };
    return 1;
}

const verb verb_regress = { .name = "regress", .groups = 3, .eval = eval_regress, .setup = setup_reg,
    .run = run_names, .summary = "regressor Y (n x p) with tau = Y pi; --names the parameters",
    .opts = OPT_VALUES | OPT_RIGID | OPT_NAMES | OPT_LCM | OPT_ECHO,
    .deg_groups = 3, .in = { "q", "qd", "qdd" }, .lcm_type = DHL_RECORD };
