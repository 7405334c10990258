/* verbs_serve.c - serve: a live LCM node.  subscribes to joint states (DHSOLVE_STATE, or
 * --listen) and answers each with the result of VERB on VERB's channel (DHSOLVE_<VERB>,
 * or --channel), carrying the request's utime and seq.  a packet that fails the checks
 * of dhl_check_state is counted and reported, never decoded; serve goes on.  it stops on
 * SIGINT or SIGTERM, or after --count answered requests. */
#include "cli.h"
#include "lcmio.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SHOW_REJECTS 10     /* rejected packets reported one by one; then only counted */

static volatile sig_atomic_t stop_signal;

static void on_signal(int sig) { stop_signal = sig; }

typedef struct {
    ctx *c;
    const char *channel;
    double *rec;
    int fd;                 /* the third vector is tau (fd), not qdd */
    long answered, failed, rejected;
} serve_state;

static void on_state(void *user, const dhl_state *s)
{
    serve_state *st = user;
    ctx *c = st->c;
    int n = c->m->nq, groups = c->target->groups;
    memcpy(st->rec, s->q, (size_t)n * sizeof *st->rec);
    if (groups >= 2) memcpy(st->rec + n, s->qd, (size_t)n * sizeof *st->rec);
    if (groups >= 3) memcpy(st->rec + 2 * n, st->fd ? s->tau : s->qdd, (size_t)n * sizeof *st->rec);
    dhl_stamp(c->lcm, s->utime, s->seq);
    char where[160];
    snprintf(where, sizeof where, "%s seq %lld", st->channel, (long long)s->seq);
    if (c->record(c, c->target, st->rec, where)) st->failed++;
    else st->answered++;
}

static void on_reject(void *user, int why, const char *msg)
{
    serve_state *st = user;
    char b[400];
    st->rejected++;
    if (st->rejected > SHOW_REJECTS) return;
    snprintf(b, sizeof b, "serve: warning: %s: rejected a packet (%s): %s%s", st->channel,
             dhl_reject_name(why), msg,
             st->rejected == SHOW_REJECTS ? " (further rejected packets are only counted)" : "");
    st->c->warn(st->c, b);
}

static int setup_serve(ctx *c)
{
    if (!c->target || !c->target->eval) {
        snprintf(c->err, sizeof c->err, "serve needs a verb that answers records");
        return 1;
    }
    const char *listen = c->o->listen ? c->o->listen : DHL_STATE_CHANNEL;
    char ch[128];
    if (c->o->channel) snprintf(ch, sizeof ch, "%s", c->o->channel);
    else dhl_default_channel(c->target->name, ch, sizeof ch);
    if (!strcmp(ch, listen)) {
        snprintf(c->err, sizeof c->err, "serve: the answers (--channel) need a channel other than the "
                 "requests' (%s)", listen);
        return 1;
    }
    if (c->target->setup && c->target->setup(c)) return 1;
    if (c->target->groups < 1) {
        snprintf(c->err, sizeof c->err, "serve answers joint states; %s's records are not joint values",
                 c->target->name);
        return 1;
    }
    return 0;
}

static int run_serve(ctx *c)
{
    const options *o = c->o;
    dhl *l = c->lcm;
    const verb *t = c->target;
    serve_state st = { .c = c, .channel = o->listen ? o->listen : DHL_STATE_CHANNEL,
                       .fd = !strcmp(t->name, "fd") };
    int need = (t->groups >= 2 ? DHL_NEED_QD : 0) | (t->groups >= 3 ? (st.fd ? DHL_NEED_TAU : DHL_NEED_QDD) : 0);
    st.rec = calloc((size_t)(t->groups > 0 ? t->groups : 1) * c->m->nq, sizeof *st.rec);
    if (!st.rec) {
        errno = 0;
        snprintf(c->err, sizeof c->err, "out of memory");
        return EXIT_USAGE;
    }
    if (dhl_subscribe(l, st.channel, c->m->nq, c->m->name, need, on_state, on_reject, &st)) {
        errno = 0;
        snprintf(c->err, sizeof c->err, "serve: %s", dhl_error(l));
        free(st.rec);
        return EXIT_USAGE;
    }
    struct sigaction sa, old_int, old_term;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;      /* no SA_RESTART: a wait ends at once */
    sigemptyset(&sa.sa_mask);
    stop_signal = 0;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);

    char b[400], ch[128];
    if (o->channel) snprintf(ch, sizeof ch, "%s", o->channel);
    else dhl_default_channel(t->name, ch, sizeof ch);
    snprintf(b, sizeof b, "serve: %s answers %s on %s", t->name, st.channel, ch);
    c->warn(c, b);
    int status = 0;
    while (!stop_signal && !(o->count > 0 && st.answered + st.failed >= o->count)) {
        int r = dhl_handle(l, 100);
        if (r < 0 && !stop_signal) {
            snprintf(c->err, sizeof c->err, "serve: %s", dhl_error(l));
            status = EXIT_USAGE;
            break;
        }
    }
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);

    /* the closing count, on stderr */
    int k = snprintf(b, sizeof b, "serve: %ld answered, %ld failed, %ld rejected", st.answered,
                     st.failed, st.rejected);
    for (int i = 0; i < DHL_NBAD && k < (int)sizeof b; i++)
        if (dhl_rejected(l, i))
            k += snprintf(b + k, sizeof b - (size_t)k, " %s=%ld", dhl_reject_name(i), dhl_rejected(l, i));
    if (stop_signal && k < (int)sizeof b)
        snprintf(b + k, sizeof b - (size_t)k, "; stopped by %s", stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
    c->warn(c, b);
    free(st.rec);
    errno = 0;
    if (!status && st.failed) {
        snprintf(c->err, sizeof c->err, "serve: %ld requests failed", st.failed);
        status = EXIT_RECORD;
    }
    return status;
}

const verb verb_serve = { "serve", 0, NULL, setup_serve, run_serve,
                          "serve ROBOT VERB: answer LCM joint states with VERB's results", .opts = OPT_SERVE };
