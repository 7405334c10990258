/* verbs_serve.c - serve: a live LCM node.  subscribes to joint states (DHSOLVE_STATE, or
 * --listen) and answers each with the result of VERB on VERB's channel (DHSOLVE_<VERB>,
 * or --channel), carrying the request's utime and seq.  a packet that fails the checks
 * of dhl_check_state is counted and reported, never decoded; serve goes on.  it stops on
 * SIGINT or SIGTERM, or after --count answered requests, and always ends with its count
 * line: when standard output is blocked (a reader that does not read) a second after
 * the signal, what it still holds is given up, so serve never hangs and never dies by
 * EINTR. */
#include "cli.h"
#include "lcmio.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SHOW_REJECTS 10     /* rejected packets reported one by one; then only counted */

static volatile sig_atomic_t stop_signal, in_output, discarded;
static int devnull = -1;

/* SA_RESTART: a write to a slow stdout goes on (poll still ends at once).  a stop while
 * writing arms a one-second alarm; if the write still blocks then, stdout becomes
 * /dev/null and the restarted write returns */
static void on_signal(int sig)
{
    int e = errno;
    if (sig != SIGALRM) {
        stop_signal = sig;
        if (in_output) alarm(1);
    } else if (in_output && devnull >= 0 && dup2(devnull, STDOUT_FILENO) >= 0) {
        discarded = 1;
    }
    errno = e;
}

typedef struct {
    ctx *c;
    const char *channel;
    double *rec;
    int fd;                 /* the third vector is tau (fd), not qdd */
    int lead;               /* observe: the state's t before q qd tau */
    long answered, failed, rejected;
} serve_state;

static void on_state(void *user, const dhl_state *s)
{
    serve_state *st = user;
    ctx *c = st->c;
    int n = c->m->nq, groups = c->target->groups;
    double *rec = st->rec + st->lead;
    if (st->lead) st->rec[0] = s->t;
    memcpy(rec, s->q, (size_t)n * sizeof *st->rec);
    if (groups >= 2) memcpy(rec + n, s->qd, (size_t)n * sizeof *st->rec);
    if (groups >= 3) memcpy(rec + 2 * n, st->fd ? s->tau : s->qdd, (size_t)n * sizeof *st->rec);
    dhl_stamp(c->lcm, s->utime, s->seq);
    char where[160];
    snprintf(where, sizeof where, "%s seq %lld", st->channel, (long long)s->seq);
    in_output = 1;
    if (c->record(c, c->target, st->rec, where)) st->failed++;
    else st->answered++;
    in_output = 0;
    if (stop_signal) alarm(0);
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
    in_output = 1;
    st->c->warn(st->c, b);
    in_output = 0;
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
                       .fd = !strcmp(t->name, "fd") || !strcmp(t->name, "observe"), .lead = t->lead == 1 };
    int need = (t->groups >= 2 ? DHL_NEED_QD : 0) | (t->groups >= 3 ? (st.fd ? DHL_NEED_TAU : DHL_NEED_QDD) : 0);
    st.rec = calloc((size_t)(t->groups > 0 ? t->groups : 1) * c->m->nq + 1, sizeof *st.rec);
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
    struct sigaction sa, old_int, old_term, old_alrm;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    stop_signal = in_output = discarded = 0;
    devnull = open("/dev/null", O_WRONLY | O_CLOEXEC);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    sigaction(SIGALRM, &sa, &old_alrm);

    char b[600], ch[128];
    if (o->channel) snprintf(ch, sizeof ch, "%s", o->channel);
    else dhl_default_channel(t->name, ch, sizeof ch);
    snprintf(b, sizeof b, "serve: %s answers %s on %s", t->name, st.channel, ch);
    in_output = 1;
    c->warn(c, b);
    in_output = 0;
    int status = 0;
    while (!stop_signal && !(o->count > 0 && st.answered + st.failed >= o->count)) {
        int r = dhl_handle(l, 100);
        if (r < 0 && !stop_signal) {
            snprintf(c->err, sizeof c->err, "serve: %s", dhl_error(l));
            status = EXIT_USAGE;
            break;
        }
    }

    /* the closing count, on stderr: answers, failures, rejects and drops by reason */
    dhl_sync_dropped(l);
    int k = snprintf(b, sizeof b, "serve: %ld answered, %ld failed, %ld rejected", st.answered,
                     st.failed, st.rejected);
    for (int i = 0; i < DHL_NBAD && k < (int)sizeof b; i++)
        if (dhl_rejected(l, i))
            k += snprintf(b + k, sizeof b - (size_t)k, " %s=%ld", dhl_reject_name(i), dhl_rejected(l, i));
    if (k < (int)sizeof b)
        k += snprintf(b + k, sizeof b - (size_t)k, ", %ld dropped", dhl_dropped(l, -1));
    for (int i = 0; i < DHL_NDROP && k < (int)sizeof b; i++)
        if (dhl_dropped(l, i))
            k += snprintf(b + k, sizeof b - (size_t)k, " %s=%ld", dhl_drop_name(i), dhl_dropped(l, i));
    if (stop_signal && k < (int)sizeof b)
        k += snprintf(b + k, sizeof b - (size_t)k, "; stopped by %s", stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
    /* the answers before the line: after a stop, a blocked stdout gets one second */
    in_output = 1;
    if (stop_signal) alarm(1);
    fflush(stdout);
    alarm(0);
    if (discarded && k < (int)sizeof b)
        snprintf(b + k, sizeof b - (size_t)k, "; standard output was blocked: its last answers were not written");
    c->warn(c, b);
    in_output = 0;
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    sigaction(SIGALRM, &old_alrm, NULL);
    if (devnull >= 0) close(devnull);
    devnull = -1;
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
