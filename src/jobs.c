/* jobs.c - --jobs N: reader, N workers, writer.  blocks live in a ring of slots; block
 * s is read into slot s % K, evaluated by whichever worker claims it, and written by the
 * writer when every block before it is written, so the output is in input order.  a
 * worker's stdout goes to the slot's own buffer (whole records, never written by it) and
 * its messages to the slot too, each with the place in the stdout bytes it follows. */
#define _GNU_SOURCE         /* pthread_timedjoin_np */
#include "jobs.h"

#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define BLOCK_LINES 256             /* records a block: large against the hand-over, small */
#define BLOCK_BYTES (256 << 10)     /* against the ring's memory; a long line ends a block */

enum { FREE, FILLED, DONE };

typedef struct {
    size_t at;              /* the stdout bytes of the block it follows */
    size_t off;             /* its text in the slot's msgs */
    unsigned once;          /* a "said once" warning (its bit), else 0 */
} jmsg;

typedef struct {
    int state;
    long long seq;
    /* in: lines (text, with their numbers), or samples first..first+count-1 */
    char *text;
    size_t tlen, tcap;
    size_t *off, *len;
    long *lineno;
    unsigned char *toolong;
    int n, cap;
    long long first, count;
    int read_errno;         /* the read after the lines failed */
    /* out */
    dh_out out;
    jmsg *msg;
    int nmsg, capmsg;
    char *mtext;
    size_t mlen, mcap;
    int bad;                /* a record failed (without --keep-going the stream ends here) */
    int soft;               /* a record was output but failed (ik: not reached) */
    int status;             /* samples: the exit status of the failing one */
    char err[256];
} slot;

typedef struct {
    ctx *main;
    int nslots;
    slot *slots;
    pthread_mutex_t mu;
    pthread_cond_t changed;
    long long filled;       /* blocks read */
    long long claimed;      /* blocks handed to workers */
    long long written;      /* blocks written */
    long long nblocks;      /* the count once the reader is done, else -1 */
    int stop;               /* the writer needs no more */
    int wake[2];            /* the writer wakes a reader that waits for input */
    int (*sample)(ctx *c, long long s);
} jobs;

static const jobs_api *api;

void jobs_init(const jobs_api *a) { api = a; }

int jobs_count(int jobs)
{
    if (jobs > 0) return jobs;
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)(n < 1024 ? n : 1024) : 1;
}

/* ---- a slot's messages ---- */

static int grow(void **p, size_t *cap, size_t need, size_t size)
{
    if (need <= *cap) return 0;
    size_t c = *cap ? *cap : 16;
    while (c < need) c *= 2;
    void *q = realloc(*p, c * size);
    if (!q) return -1;
    *p = q;
    *cap = c;
    return 0;
}

/* one message of the slot, after the stdout bytes so far */
static void add_msg(slot *s, const char *text, size_t len)
{
    size_t capmsg = (size_t)s->capmsg;
    if (grow((void **)&s->mtext, &s->mcap, s->mlen + len + 1, 1) ||
        grow((void **)&s->msg, &capmsg, (size_t)s->nmsg + 1, sizeof *s->msg))
        api->die(EXIT_SYSTEM, "out of memory");
    s->capmsg = (int)capmsg;
    memcpy(s->mtext + s->mlen, text, len);
    s->mtext[s->mlen + len] = 0;
    s->msg[s->nmsg++] = (jmsg){ .at = s->out.len, .off = s->mlen, .once = 0 };
    s->mlen += len + 1;
}

static void slot_msg(void *arg, const char *fmt, va_list ap)
{
    char buf[2048];
    int k = vsnprintf(buf, sizeof buf, fmt, ap);
    if (k >= 0) add_msg(arg, buf, (size_t)k < sizeof buf ? (size_t)k : sizeof buf - 1);
}

static void discard_msg(void *arg, const char *fmt, va_list ap) { (void)arg; (void)fmt; (void)ap; }

static void slot_reset(slot *s)
{
    s->n = 0;
    s->tlen = 0;
    s->read_errno = 0;
    s->out.len = s->out.done = s->out.nends = 0;
    s->out.header_done = 0;     /* each block's first record has the csv header; the writer keeps one */
    s->nmsg = 0;
    s->mlen = 0;
    s->bad = s->soft = s->status = 0;
    s->err[0] = 0;
}

/* ---- the workers ---- */

/* the messages of one record from index m0 on, tagged with the warnings said once a
 * stream that it said: the parser's first (before the record runs), then the angles' */
static void tag_once(slot *s, int m0, unsigned before, unsigned after)
{
    unsigned said = after & ~before;
    for (unsigned bit = 1; bit <= 2 && m0 < s->nmsg; bit <<= 1)
        if (said & bit) s->msg[m0++].once = bit;
}

static void run_lines(ctx *c, slot *s)
{
    const options *o = c->o;
    char where[64];
    for (int i = 0; i < s->n; i++) {
        api->where(where, s->lineno[i]);
        int bad, blank = 0, m0 = s->nmsg;
        if (s->toolong[i]) {
            char m[128];
            int k = snprintf(m, sizeof m, "%s: line longer than %d bytes\n", where, DH_LINE_MAX);
            add_msg(s, m, (size_t)k);
            bad = 1;
        } else {
            unsigned before = api->once();
            bad = api->line(c, s->text + s->off[i], s->len[i], where, &blank);
            tag_once(s, m0, before, api->once());
        }
        if (bad) {
            s->bad = 1;
            if (!o->keep_going) break;
        }
    }
}

static void run_samples(jobs *J, ctx *c, slot *s)
{
    for (long long k = 0; k < s->count; k++) {
        int st = J->sample(c, s->first + k);
        /* a stop is the writer's to see, at a block's end */
        if (st && st < EXIT_SIGNAL) {
            s->bad = 1;
            s->status = st;
            snprintf(s->err, sizeof s->err, "%s", c->err);
            break;
        }
    }
}

static void *worker(void *arg)
{
    jobs *J = arg;
    ctx w = { .m = J->main->m, .o = J->main->o };
    api->sink(discard_msg, NULL);       /* the main setup said what setup says */
    api->setup(&w, api->v);
    for (;;) {
        pthread_mutex_lock(&J->mu);
        while (!J->stop && !(J->claimed < J->filled && J->claimed < J->written + J->nslots))
            pthread_cond_wait(&J->changed, &J->mu);
        if (J->stop) { pthread_mutex_unlock(&J->mu); break; }
        slot *s = &J->slots[J->claimed % J->nslots];
        J->claimed++;
        pthread_mutex_unlock(&J->mu);

        w.out = &s->out;
        w.soft_fail = w.soft_failed = 0;
        api->clear_once();
        api->sink(slot_msg, s);
        if (J->sample) run_samples(J, &w, s);
        else run_lines(&w, s);
        s->soft = w.soft_failed;
        api->sink(discard_msg, NULL);

        pthread_mutex_lock(&J->mu);
        s->state = DONE;
        pthread_cond_broadcast(&J->changed);
        pthread_mutex_unlock(&J->mu);
    }
    w.out = NULL;
    api->teardown(&w);
    return NULL;
}

/* ---- the reader ---- */

static int add_line(slot *s, const char *line, size_t len, long lineno, int toolong)
{
    size_t cap = (size_t)s->cap;
    if ((size_t)s->n + 1 > cap) {
        size_t c2 = cap;
        if (grow((void **)&s->off, &c2, (size_t)s->n + 1, sizeof *s->off)) return -1;
        c2 = cap;
        if (grow((void **)&s->len, &c2, (size_t)s->n + 1, sizeof *s->len)) return -1;
        c2 = cap;
        if (grow((void **)&s->lineno, &c2, (size_t)s->n + 1, sizeof *s->lineno)) return -1;
        c2 = cap;
        if (grow((void **)&s->toolong, &c2, (size_t)s->n + 1, 1)) return -1;
        s->cap = (int)c2;
    }
    if (grow((void **)&s->text, &s->tcap, s->tlen + len + 1, 1)) return -1;
    if (len) memcpy(s->text + s->tlen, line, len);
    s->text[s->tlen + len] = 0;
    s->off[s->n] = s->tlen;
    s->len[s->n] = len;
    s->lineno[s->n] = lineno;
    s->toolong[s->n] = (unsigned char)toolong;
    s->n++;
    s->tlen += len + 1;
    return 0;
}

/* 1 when a whole line waits in the buffer or the input ended; else waits for input or
 * the writer's wake (0: stop) */
static int have_input(jobs *J, const dh_reader *rd, int wait)
{
    if (rd->eof || memchr(rd->buf + rd->start, '\n', rd->end - rd->start)) return 1;
    if (!wait) return 0;
    struct pollfd p[2] = { { .fd = rd->fd, .events = POLLIN }, { .fd = J->wake[0], .events = POLLIN } };
    while (poll(p, 2, -1) < 0 && errno == EINTR) {}
    return !(p[1].revents & POLLIN);
}

static void publish(jobs *J, slot *s, long long seq, int last)
{
    pthread_mutex_lock(&J->mu);
    s->seq = seq;
    s->state = FILLED;
    J->filled = seq + 1;
    if (last) J->nblocks = seq + 1;
    pthread_cond_broadcast(&J->changed);
    pthread_mutex_unlock(&J->mu);
}

static void *reader(void *arg)
{
    jobs *J = arg;
    ctx *c = J->main;
    dh_reader rd;
    if (dh_reader_init(&rd, STDIN_FILENO)) api->die(EXIT_SYSTEM, "out of memory");
    for (long long seq = 0;; seq++) {
        pthread_mutex_lock(&J->mu);
        while (!J->stop && seq >= J->written + J->nslots) pthread_cond_wait(&J->changed, &J->mu);
        int stop = J->stop;
        pthread_mutex_unlock(&J->mu);
        if (stop) break;
        slot *s = &J->slots[seq % J->nslots];
        slot_reset(s);
        int last = 0;
        while (s->n < BLOCK_LINES && s->tlen < BLOCK_BYTES) {
            /* what was read goes on before the reader waits (a pipe's reader sees it) */
            if (!have_input(J, &rd, s->n == 0)) {
                if (s->n) break;
                last = 1;       /* woken: the writer is done */
                break;
            }
            const char *line;
            size_t len;
            int r = dh_read_line(&rd, &line, &len);
            if (r == DH_READ_EOF) { last = 1; break; }
            if (r == DH_READ_ERROR) { s->read_errno = errno; last = 1; break; }
            if (r == DH_READ_LINE && api->header(c, line, len)) continue;
            if (add_line(s, line, r == DH_READ_LINE ? len : 0, rd.line, r == DH_READ_TOOLONG))
                api->die(EXIT_SYSTEM, "out of memory");
        }
        publish(J, s, seq, last);
        if (last) break;
    }
    dh_reader_free(&rd);
    return NULL;
}

/* ---- the writer ---- */

static void out_check(dh_out *out, int r)
{
    if (r == DH_OUT_STOPPED && *api->stop) exit(EXIT_SIGNAL + *api->stop);
    if (r == DH_OUT_NOMEM) api->die(EXIT_SYSTEM, "out of memory");
    if (r) { (void)out; api->die(EXIT_SYSTEM, "write error: %s", strerror(errno)); }
}

/* the slot's records from byte *pos up to byte end, each as a whole record of out */
static void put_records(dh_out *out, const slot *s, size_t *pos, size_t *ri, size_t end)
{
    while (*ri < s->out.nends && s->out.ends[*ri] <= end) {
        size_t e = s->out.ends[(*ri)++];
        if (e > *pos) out_check(out, dh_out_bytes(out, s->out.buf + *pos, e - *pos));
        out_check(out, dh_out_end_record(out));
        *pos = e;
    }
}

static void write_slot(dh_out *out, const slot *s, int *header_said, unsigned *said)
{
    size_t pos = 0, ri = 0;
    if (out->format == DH_CSV && s->out.nends) {
        if (*header_said) {
            const char *nl = memchr(s->out.buf, '\n', s->out.ends[0]);
            if (nl) pos = (size_t)(nl - s->out.buf) + 1;
        }
        *header_said = 1;
    }
    for (int i = 0; i < s->nmsg; i++) {
        const jmsg *m = &s->msg[i];
        put_records(out, s, &pos, &ri, m->at);
        if (m->once) {
            if (*said & m->once) continue;
            *said |= m->once;
        }
        api->flush(out);
        fputs(s->mtext + m->off, stderr);
    }
    put_records(out, s, &pos, &ri, s->out.len);
}

/* the next block to write, or NULL at the end or a stop; the records so far are
 * written before it waits */
static slot *next_done(jobs *J, dh_out *out)
{
    slot *s = &J->slots[J->written % J->nslots];
    pthread_mutex_lock(&J->mu);
    int flushed = 0;
    for (;;) {
        if (*api->stop || (J->nblocks >= 0 && J->written >= J->nblocks)) { s = NULL; break; }
        if (s->state == DONE && s->seq == J->written) break;
        if (!flushed) {
            pthread_mutex_unlock(&J->mu);
            api->flush(out);
            flushed = 1;
            pthread_mutex_lock(&J->mu);
            continue;
        }
        /* a signal comes to this thread: look at the flag every few ms */
        struct timespec t;
        clock_gettime(CLOCK_REALTIME, &t);
        t.tv_nsec += 5000000;
        if (t.tv_nsec >= 1000000000) { t.tv_sec++; t.tv_nsec -= 1000000000; }
        pthread_cond_timedwait(&J->changed, &J->mu, &t);
    }
    pthread_mutex_unlock(&J->mu);
    return s;
}

static int run(ctx *c, int njobs, long long nblocks, int (*sample)(ctx *, long long), long long total)
{
    jobs J;
    memset(&J, 0, sizeof J);
    J.main = c;
    J.nslots = 4 * njobs;
    J.nblocks = nblocks;
    J.filled = nblocks >= 0 ? nblocks : 0;
    J.sample = sample;
    J.slots = calloc((size_t)J.nslots, sizeof *J.slots);
    if (!J.slots || pipe(J.wake)) api->die(EXIT_SYSTEM, "out of memory");
    for (int i = 0; i < J.nslots; i++) {
        dh_out_init(&J.slots[i].out, -1, c->o->format);
        J.slots[i].seq = -1;
    }
    if (sample)
        for (int i = 0; i < J.nslots && i < nblocks; i++) {
            slot *s = &J.slots[i];
            slot_reset(s);
            s->first = (long long)i * BLOCK_LINES;
            s->count = total - s->first < BLOCK_LINES ? total - s->first : BLOCK_LINES;
            s->seq = i;
            s->state = FILLED;
        }
    pthread_mutex_init(&J.mu, NULL);
    pthread_cond_init(&J.changed, NULL);

    /* the signals come to the writer (this thread): its blocked write ends on one */
    sigset_t stops, old;
    sigemptyset(&stops);
    sigaddset(&stops, SIGINT);
    sigaddset(&stops, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stops, &old);
    pthread_t *t = calloc((size_t)njobs + 1, sizeof *t);
    if (!t) api->die(EXIT_SYSTEM, "out of memory");
    int started = 0, have_reader = 0;
    for (int i = 0; i < njobs; i++)
        if (pthread_create(&t[i], NULL, worker, &J) == 0) started++;
    if (!sample && pthread_create(&t[njobs], NULL, reader, &J) == 0) have_reader = 1;
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (!started || (!sample && !have_reader)) api->die(EXIT_SYSTEM, "cannot start threads: %s", strerror(errno));

    int status = 0, header_said = 0;
    unsigned said = 0;
    slot *s;
    while ((s = next_done(&J, c->out))) {
        write_slot(c->out, s, &header_said, &said);
        c->soft_failed |= s->soft;
        int end = 0;
        if (s->bad) {
            status = sample ? s->status : EXIT_RECORD;
            if (sample) snprintf(c->err, sizeof c->err, "%s", s->err);
            end = sample || !c->o->keep_going;
        }
        /* a read error after a record that ends the stream is never met, as with one thread */
        if (s->read_errno && !end) {
            api->flush(c->out);
            errno = s->read_errno;
            api->die(EXIT_SYSTEM, "<stdin>: read error: %s", strerror(errno));
        }
        pthread_mutex_lock(&J.mu);
        long long next = J.written + 1;
        s->state = FREE;
        /* scan: the next block of samples into the slot just written */
        if (sample && next - 1 + J.nslots < nblocks) {
            long long seq = next - 1 + J.nslots;
            slot_reset(s);
            s->first = seq * BLOCK_LINES;
            s->count = total - s->first < BLOCK_LINES ? total - s->first : BLOCK_LINES;
            s->seq = seq;
            s->state = FILLED;
        }
        J.written = next;
        pthread_cond_broadcast(&J.changed);
        pthread_mutex_unlock(&J.mu);
        if (end) break;
    }
    pthread_mutex_lock(&J.mu);
    J.stop = 1;
    pthread_cond_broadcast(&J.changed);
    pthread_mutex_unlock(&J.mu);
    (void)!write(J.wake[1], "", 1);
    for (int i = 0; i < njobs; i++) pthread_join(t[i], NULL);
    /* a reader inside a line (the rest of it not yet typed) is left to the exit, with
     * the slots it may touch */
    int joined = 1;
    if (have_reader) {
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += 200000000;
        if (until.tv_nsec >= 1000000000) { until.tv_sec++; until.tv_nsec -= 1000000000; }
        joined = pthread_timedjoin_np(t[njobs], NULL, &until) == 0;
    }
    free(t);
    if (!joined) return status;
    for (int i = 0; i < J.nslots; i++) {
        slot *x = &J.slots[i];
        dh_out_free(&x->out);
        free(x->text); free(x->off); free(x->len); free(x->lineno); free(x->toolong);
        free(x->msg); free(x->mtext);
    }
    free(J.slots);
    close(J.wake[0]);
    close(J.wake[1]);
    pthread_cond_destroy(&J.changed);
    pthread_mutex_destroy(&J.mu);
    return status;
}

int jobs_stream(ctx *c, int njobs)
{
    return run(c, njobs, -1, NULL, 0);
}

int jobs_samples(ctx *c, int njobs, long long total, int (*sample)(ctx *c, long long s))
{
    return run(c, njobs, (total + BLOCK_LINES - 1) / BLOCK_LINES, sample, total);
}
