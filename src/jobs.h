/* jobs.h - --jobs N: the stream on N worker threads.  a reader cuts stdin into blocks of
 * lines (scan: of sample numbers), each block is evaluated whole by one worker with its
 * own ctx (the verb's setup run once a worker), and the writer (the calling thread)
 * writes the blocks in input order: stdout and stderr byte for byte those of --jobs 1. */
#ifndef DH_JOBS_H
#define DH_JOBS_H

#include "cli.h"
#include "records.h"

#include <stdarg.h>

/* the pieces of main.c's stream a worker runs */
typedef struct {
    const verb *v;
    /* a worker's ctx and stream, as the main one's (no LCM); its teardown */
    void (*setup)(ctx *c, const verb *v);
    void (*teardown)(ctx *c);
    /* one record line parsed and run, messages through the thread's sink; 1 when it failed */
    int (*line)(ctx *c, const char *line, size_t len, const char *where, int *blank);
    int (*header)(ctx *c, const char *line, size_t len);
    void (*where)(char *w, long line);
    /* the thread's message sink (NULL: stderr); the "said once" warnings so far, as bits */
    void (*sink)(void (*fn)(void *arg, const char *fmt, va_list ap), void *arg);
    unsigned (*once)(void);
    void (*clear_once)(void);
    /* write the whole records so far (exits on a stop or a failed write); a fatal error */
    void (*flush)(dh_out *out);
    void (*die)(int status, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
    const volatile sig_atomic_t *stop;
} jobs_api;

/* once, before a stream or a run */
void jobs_init(const jobs_api *api);

/* --jobs 0: the cores online */
int jobs_count(int jobs);

/* stdin to the end, as main.c's stream loop; the exit status */
int jobs_stream(ctx *c, int njobs);

/* scan: samples 0..total-1, each by sample(c, s) (0, or an exit status with c->err; it
 * emits its record through c->emit); the exit status of the first failing sample with
 * c->err set and its message not printed, as run_scan returns it */
int jobs_samples(ctx *c, int njobs, long long total, int (*sample)(ctx *c, long long s));

#endif
