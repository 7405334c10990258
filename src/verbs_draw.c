/* verbs_draw.c - draw: an svg of the arm at one configuration, or with --html one page
 * that plays the records on stdin (sim's, traj's, or plain q); the frames are computed
 * here and embedded, the page only draws them (draw.h). */
#include "cli.h"
#include "draw.h"
#include "records.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* the records: t (NAN when none) and q, (nrec x (1 + nq)) */
typedef struct {
    double *v;
    long n, cap;
    int qoff, toff;         /* columns of q1 and t from a csv header; -1 none */
    int header;
} recs;

static int recs_add(recs *r, int nq, double t, const double *q)
{
    if (r->n == r->cap) {
        long cap = r->cap ? 2 * r->cap : 64;
        double *p = realloc(r->v, sizeof(double) * (size_t)cap * (nq + 1));
        if (!p) return -1;
        r->v = p;
        r->cap = cap;
    }
    double *row = r->v + (size_t)r->n * (nq + 1);
    row[0] = t;
    memcpy(row + 1, q, sizeof(double) * nq);
    r->n++;
    return 0;
}

/* a csv header (t,q1,...,qn,...): the columns of t and q1; 0 when the line is none */
static int read_header(const char *s, size_t len, int nq, recs *r)
{
    char name[DH_NAME_MAX];
    int col = 0, q1 = -1, t = -1, named = 0;
    const char *p = s, *e = s + len;
    for (;;) {
        while (p < e && (*p == ',' || *p == ' ' || *p == '\t')) p++;
        if (p == e) break;
        const char *b = p;
        if (!isalpha((unsigned char)*p) && *p != '_') return 0;
        while (p < e && (isalnum((unsigned char)*p) || *p == '_')) p++;
        if (p < e && *p != ',' && *p != ' ' && *p != '\t') return 0;
        size_t l = (size_t)(p - b);
        if (l >= sizeof name) return 0;
        memcpy(name, b, l);
        name[l] = 0;
        if (!strcmp(name, "t")) t = col;
        if (!strcmp(name, "q1")) q1 = col;
        /* q1..qn next to each other */
        if (q1 >= 0 && col > q1 && col - q1 < nq) {
            char want[16];
            snprintf(want, sizeof want, "q%d", col - q1 + 1);
            named += !strcmp(name, want);
        }
        col++;
    }
    if (q1 < 0 || named != nq - 1) return 0;
    r->qoff = q1;
    r->toff = t;
    r->header = 1;
    return 1;
}

/* where q and t are in a record of got values (no header): q; q qd qdd (traj);
 * t q qd energy drift (sim); t q qd qdd.  0, or -1 when no layout has that many */
static int layout(int got, int nq, int *qoff, int *toff)
{
    if (got == nq) { *qoff = 0; *toff = -1; return 0; }
    if (got == 3 * nq) { *qoff = 0; *toff = -1; return 0; }
    if (got == 2 * nq + 3 || got == 3 * nq + 1) { *qoff = 1; *toff = 0; return 0; }
    return -1;
}

/* one record line into r; 0, 1 when blank, -1 with c->err */
static int read_record(ctx *c, const char *s, size_t len, const char *where, double *buf, int max,
                       unsigned char *mask, recs *r)
{
    const dh_model *m = c->m;
    int nq = m->nq, blank = 0, qoff, toff;
    char msg[200];
    int got = dh_parse_record(m, s, len, buf, max, NULL, &blank, msg, sizeof msg);
    if (blank) return 1;
    if (got < 0) { snprintf(c->err, sizeof c->err, "%s: %s", where, msg); return -1; }
    if (r->header) {
        qoff = r->qoff; toff = r->toff;
        if (got < qoff + nq || got <= toff) {
            snprintf(c->err, sizeof c->err, "%s: expected the header's columns, got %d values", where, got);
            return -1;
        }
    } else if (layout(got, nq, &qoff, &toff)) {
        snprintf(c->err, sizeof c->err, "%s: expected n = %d values (q), 3n (q qd qdd), 2n+3 (sim's t q qd energy drift)"
                 " or 3n+1 (t q qd qdd), got %d", where, nq, got);
        return -1;
    }
    if (c->o->deg) {
        /* revolute q in degrees: the numbers typed, not configuration names */
        memset(mask, 0, (size_t)max);
        for (int q = 0; q < nq; q++) mask[qoff + q] = (unsigned char)m->q_revolute[q];
        dh_parse_record(m, s, len, buf, max, mask, &blank, msg, sizeof msg);
    }
    for (int q = 0; q < nq; q++)
        if (!isfinite(buf[qoff + q])) { snprintf(c->err, sizeof c->err, "%s: q%d is not finite", where, q + 1); return -1; }
    if (recs_add(r, nq, toff >= 0 ? buf[toff] : NAN, buf + qoff)) { snprintf(c->err, sizeof c->err, "out of memory"); return -1; }
    return 0;
}

/* --size W or WxH: pixels, 64 to 8192 each; 0 or 1 with c->err */
static int parse_size(ctx *c, int *w, int *h)
{
    int all = c->o->view == DH_VIEW_ALL;
    *w = all ? 1000 : 640;
    *h = all ? 760 : 480;
    const char *s = c->o->size;
    if (!s) return 0;
    char *e;
    errno = 0;
    long a = strtol(s, &e, 10), b = -1;
    if (e != s && (*e == 'x' || *e == 'X')) {
        const char *f = e + 1;
        b = strtol(f, &e, 10);
        if (e == f) b = 0;
    }
    if (e == s || *e || errno || a < 64 || a > 8192 || (b != -1 && (b < 64 || b > 8192))) {
        snprintf(c->err, sizeof c->err, "--size needs W or WxH in pixels (64 to 8192), not '%s'", s);
        return 1;
    }
    *w = (int)a;
    *h = b > 0 ? (int)b : (int)(a * 3 / 4);
    return 0;
}

static int finite_frames(const dh_model *m, const dh_kin *k)
{
    for (int i = 0; i < m->nlink; i++)
        for (int j = 0; j < 3; j++) if (!isfinite(k->frame[i].p[j])) return 0;
    return isfinite(k->tool.p[0]) && isfinite(k->tool.p[1]) && isfinite(k->tool.p[2]);
}

static void describe(const dh_model *m, const double *q, char *b, size_t size)
{
    size_t k = (size_t)snprintf(b, size, "%s at q =", m->name);
    for (int i = 0; i < m->nq && k < size; i++) k += (size_t)snprintf(b + k, size - k, " %.4g", q[i]);
}

static int run_draw(ctx *c)
{
    const dh_model *m = c->m;
    const options *o = c->o;
    int nq = m->nq, max = 3 * nq + 4, status = 0, w, h;
    recs r = { .qoff = -1, .toff = -1 };
    double *buf = calloc((size_t)max + 1, sizeof *buf);
    unsigned char *mask = calloc((size_t)max + 1, 1);
    dh_draw *d = NULL;
    if (!buf || !mask) { snprintf(c->err, sizeof c->err, "out of memory"); status = EXIT_SYSTEM; goto done; }
    if (parse_size(c, &w, &h)) { status = EXIT_USAGE; goto done; }
    if (o->nvalues) {
        size_t len;
        char *line = dh_join_values(o->values, o->nvalues, &len);
        if (!line) { snprintf(c->err, sizeof c->err, "out of memory"); status = EXIT_SYSTEM; goto done; }
        int k = read_record(c, line, len, "command line", buf, max, mask, &r);
        free(line);
        if (k) {
            if (k > 0) snprintf(c->err, sizeof c->err, "command line: no joint values");
            status = EXIT_RECORD;
            goto done;
        }
    } else {
        dh_reader rd;
        if (dh_reader_init(&rd, STDIN_FILENO)) { snprintf(c->err, sizeof c->err, "out of memory"); status = EXIT_SYSTEM; goto done; }
        char where[64];
        int first = 1;
        for (;;) {
            const char *s;
            size_t len;
            int k = dh_read_line(&rd, &s, &len);
            if (k == DH_READ_EOF) break;
            snprintf(where, sizeof where, "<stdin>:%ld", rd.line);
            if (k != DH_READ_LINE) {
                snprintf(c->err, sizeof c->err, k == DH_READ_TOOLONG ? "%s: line longer than %d bytes" : "%s: read error",
                         where, DH_LINE_MAX);
                status = k == DH_READ_TOOLONG ? EXIT_RECORD : EXIT_SYSTEM;
                break;
            }
            if (first && read_header(s, len, nq, &r)) { first = 0; continue; }
            k = read_record(c, s, len, where, buf, max, mask, &r);
            if (k < 0) { status = EXIT_RECORD; break; }
            if (k == 0) first = 0;
        }
        dh_reader_free(&rd);
        if (status) goto done;
        if (r.n == 0) { snprintf(c->err, sizeof c->err, "draw: no joint values (give q, or records on stdin)"); status = EXIT_USAGE; goto done; }
    }
    if (!o->html && r.n != 1) {
        snprintf(c->err, sizeof c->err, "draw: %ld records on stdin: an svg draws one, --html plays them", r.n);
        status = EXIT_USAGE;
        goto done;
    }
    if (!(d = dh_draw_alloc(m, o->view, w, h))) { snprintf(c->err, sizeof c->err, "out of memory"); status = EXIT_SYSTEM; goto done; }
    /* one fit over every record, so the arm keeps its scale through the motion */
    for (long i = 0; i < r.n; i++) {
        dh_fk(m, r.v + (size_t)i * (nq + 1) + 1, c->k);
        if (!finite_frames(m, c->k)) {
            snprintf(c->err, sizeof c->err, "record %ld: the frames are not finite: the robot's numbers overflow a double here", i + 1);
            status = EXIT_RECORD;
            goto done;
        }
        dh_draw_scene(d, m, c->k);
    }
    dh_draw_fit(d);
    char title[256];
    int e = 0;
    if (!o->html) {
        describe(m, r.v + 1, title, sizeof title);
        e = dh_draw_svg(d, c->out, title);
    } else {
        snprintf(title, sizeof title, "%s: dhsolve draw", m->name);
        e = dh_draw_html_begin(d, c->out, title);
        for (long i = 0; i < r.n && !e; i++) {
            const double *row = r.v + (size_t)i * (nq + 1);
            dh_fk(m, row + 1, c->k);
            dh_draw_scene(d, m, c->k);
            describe(m, row + 1, title, sizeof title);
            e = dh_draw_html_frame(d, c->out, row[0], title);
        }
        if (!e) e = dh_draw_html_end(d, c->out);
    }
    if (e) { dh_out_drop_record(c->out); snprintf(c->err, sizeof c->err, "out of memory"); status = EXIT_SYSTEM; goto done; }
    e = dh_out_end_record(c->out);
    if (e) {
        snprintf(c->err, sizeof c->err, e == DH_OUT_NOMEM ? "out of memory" : "write error: %s", strerror(errno));
        status = EXIT_SYSTEM;
    }
done:
    dh_draw_free(d);
    free(r.v); free(buf); free(mask);
    return status;
}

const verb verb_draw = { .name = "draw", .groups = 1, .run = run_draw,
    .summary = "an svg of the arm at q; --html a page that plays the records on stdin",
    .opts = OPT_VALUES | OPT_DRAW, .deg_groups = 1, .in = { "q" }, .lcm_type = DHL_RECORD };
