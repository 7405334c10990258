/* records.c - record lines in, doubles out; no allocation per line. */
#include "records.h"
#include "numio.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define CHUNK (1 << 16)

int dh_reader_init(dh_reader *r, int fd)
{
    memset(r, 0, sizeof *r);
    r->fd = fd;
    r->cap = DH_LINE_MAX + CHUNK + 2;
    r->buf = malloc(r->cap);
    return r->buf ? 0 : -1;
}

void dh_reader_free(dh_reader *r)
{
    free(r->buf);
    r->buf = NULL;
}

static int fill(dh_reader *r)
{
    if (r->start > 0 && (r->cap - r->end) < CHUNK) {
        memmove(r->buf, r->buf + r->start, r->end - r->start);
        r->end -= r->start;
        r->start = 0;
    }
    size_t room = r->cap - r->end - 1;
    if (room == 0) return 0;
    ssize_t n;
    do n = read(r->fd, r->buf + r->end, room > CHUNK ? CHUNK : room);
    while (n < 0 && errno == EINTR);
    if (n < 0) return -1;
    if (n == 0) r->eof = 1;
    r->end += (size_t)n;
    return 0;
}

int dh_read_line(dh_reader *r, const char **line, size_t *len)
{
    size_t scanned = 0;
    int toolong = 0;
    for (;;) {
        char *s = r->buf + r->start;
        char *nl = memchr(s + scanned, '\n', r->end - r->start - scanned);
        if (nl || (r->eof && r->end > r->start)) {
            size_t n = nl ? (size_t)(nl - s) : r->end - r->start;
            r->start += n + (nl ? 1 : 0);
            r->line++;
            if (toolong || n > DH_LINE_MAX) return DH_READ_TOOLONG;
            if (n && s[n - 1] == '\r') n--;
            *line = s;
            *len = n;
            return DH_READ_LINE;
        }
        if (r->eof) return DH_READ_EOF;
        scanned = r->end - r->start;
        if (scanned > DH_LINE_MAX) {
            /* too long: drop what we hold and keep looking for the end of the line */
            toolong = 1;
            r->start = r->end = 0;
            scanned = 0;
        }
        if (fill(r)) return DH_READ_ERROR;
    }
}

static int is_sep(char c) { return c == ' ' || c == '\t' || c == ','; }

int dh_parse_record(const dh_model *m, const char *s, size_t len, double *out, int max,
                    const unsigned char *deg_mask, int *blank, char *msg, size_t msgsize)
{
    const char *p = s, *e = s + len;
    int n = 0;
    *blank = 0;
    while (p < e && is_sep(*p)) p++;
    if (p == e || *p == '#') { *blank = 1; return 0; }
    while (p < e) {
        while (p < e && is_sep(*p)) p++;
        if (p == e) break;
        const char *t = p;
        /* fast path: a plain number ending at a separator or the end of the line, read in one
         * pass; anything else (names, comments, bad bytes, range errors) takes the full path */
        double v;
        size_t used = dhio_parse_plain(t, e, &v);
        if (used && (t + used == e || is_sep(t[used]))) {
            if (n < max) out[n] = deg_mask && deg_mask[n] ? v * (M_PI / 180) : v;
            n++;
            p = t + used;
            continue;
        }
        while (p < e && !is_sep(*p)) p++;
        int tl = (int)(p - t);
        int shown = tl > 40 ? 40 : tl;
        const char *dots = tl > 40 ? "..." : "";
        if (*t == '#') break;   /* trailing comment */
        /* a record is printable ASCII: name a NUL, a stray CR or a non-UTF-8 byte by position */
        for (const char *b = t; b < p; b++) {
            unsigned char c = (unsigned char)*b;
            if (c < 0x20 || c >= 0x7f) {
                snprintf(msg, msgsize, "invalid byte 0x%02x at column %d", c, (int)(b - s) + 1);
                return -1;
            }
        }
        int range = 0;
        used = dhio_parse(t, p, &v, &range);
        if (used == (size_t)tl) {
            if (range) { snprintf(msg, msgsize, "number out of range '%.*s%s'", shown, t, dots); return -1; }
            if (n < max) out[n] = deg_mask && deg_mask[n] ? v * (M_PI / 180) : v;
            n++;
            continue;
        }
        char name[DH_NAME_MAX];
        int ci = -1;
        if (tl < DH_NAME_MAX) {
            memcpy(name, t, (size_t)tl);
            name[tl] = 0;
            ci = dh_config_find(m, name);
        }
        if (ci < 0) {
            snprintf(msg, msgsize, "not a number or a configuration of %s: '%.*s%s'", m->name, shown, t, dots);
            return -1;
        }
        for (int i = 0; i < m->nq; i++, n++)
            if (n < max) out[n] = m->config_q[ci * m->nq + i];
    }
    return n;
}

char *dh_join_values(char *const *values, int n, size_t *len)
{
    size_t size = 1, k = 0;
    for (int i = 0; i < n; i++) size += strlen(values[i]) + 1;
    char *line = malloc(size);
    if (!line) return NULL;
    for (int i = 0; i < n; i++) {
        size_t l = strlen(values[i]);
        if (i) line[k++] = ' ';
        memcpy(line + k, values[i], l);
        k += l;
    }
    line[k] = 0;
    *len = k;
    return line;
}
