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

/* ---- constant expressions: the robot file's grammar with pi as its only name ----
 *   expr = term { ("+" | "-") term }    term = unary { ("*" | "/") unary }
 *   unary = { "+" | "-" } atom          atom = number | "pi" | "(" expr ")"
 * a token holds no space (spaces and commas end a value).  errors say what and where. */

#define MAX_NEST 64          /* parentheses in one value, as in a robot file */

typedef struct {
    const char *p, *e;
    int depth, pi;           /* pi: the value names pi */
    const char *why, *at;    /* the error and where it is */
} cexpr;

static int is_name_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || (c >= '0' && c <= '9');
}

static int cx_fail(cexpr *x, const char *at, const char *why)
{
    x->why = why;
    x->at = at;
    return -1;
}

static int cx_sum(cexpr *x, double *v);

static int cx_atom(cexpr *x, double *v)
{
    const char *at = x->p;
    if (at == x->e) return cx_fail(x, at, "expected a number, pi or '('");
    if (*at == '(') {
        /* the grammar recurses on '(': bound it, or a token of '(' overflows the stack */
        if (x->depth == MAX_NEST) return cx_fail(x, at, "parentheses nested too deeply (max 64)");
        x->p++;
        x->depth++;
        int r = cx_sum(x, v);
        x->depth--;
        if (r) return -1;
        if (x->p == x->e || *x->p != ')') return cx_fail(x, x->p, "expected ')'");
        x->p++;
        return 0;
    }
    if ((*at >= '0' && *at <= '9') || *at == '.') {
        int range = 0;
        size_t used = dhio_parse(at, x->e, v, &range);
        if (!used) return cx_fail(x, at, "bad number");
        if (range) return cx_fail(x, at, "number out of range");
        x->p += used;
        if (x->p < x->e && (is_name_char(*x->p) || *x->p == '.'))
            return *x->p == '.' || (*x->p >= '0' && *x->p <= '9') ? cx_fail(x, at, "bad number")
                   : cx_fail(x, x->p, "a product needs '*' (2*pi)");
        return 0;
    }
    const char *q = at;
    while (q < x->e && is_name_char(*q)) q++;
    if (q == at) return cx_fail(x, at, *at == ')' ? "unbalanced ')'" : "expected a number, pi or '('");
    if (q - at != 2 || at[0] != 'p' || at[1] != 'i') return cx_fail(x, at, "pi is the only name in a value");
    x->p = q;
    x->pi = 1;
    *v = M_PI;
    return 0;
}

/* the signs as a loop: a long run of them must not recurse */
static int cx_unary(cexpr *x, double *v)
{
    int neg = 0;
    while (x->p < x->e && (*x->p == '-' || *x->p == '+')) neg ^= *x->p++ == '-';
    if (cx_atom(x, v)) return -1;
    if (neg) *v = -*v;
    return 0;
}

static int cx_term(cexpr *x, double *v)
{
    if (cx_unary(x, v)) return -1;
    while (x->p < x->e && (*x->p == '*' || *x->p == '/')) {
        const char *at = x->p;
        char op = *x->p++;
        double r;
        if (cx_unary(x, &r)) return -1;
        if (op == '/' && r == 0) return cx_fail(x, at, "division by zero");
        *v = op == '*' ? *v * r : *v / r;
    }
    return 0;
}

static int cx_sum(cexpr *x, double *v)
{
    if (cx_term(x, v)) return -1;
    while (x->p < x->e && (*x->p == '+' || *x->p == '-')) {
        double sgn = *x->p++ == '-' ? -1 : 1, r;
        if (cx_term(x, &r)) return -1;
        *v += sgn * r;
    }
    return 0;
}

/* the whole of [s, e) as one constant expression; 0, or -1 with x->why and x->at */
static int cx_parse(cexpr *x, const char *s, const char *e, double *v)
{
    memset(x, 0, sizeof *x);
    x->p = s;
    x->e = e;
    if (cx_sum(x, v)) return -1;
    if (x->p < x->e) return cx_fail(x, x->p, *x->p == ')' ? "unbalanced ')'" : "unexpected character");
    if (!isfinite(*v)) return cx_fail(x, s, "value is not finite");
    return 0;
}

/* a token meant as an expression: an operator of a product or a group, or the name pi
 * (then a failure says "bad value"; a token like '1x' or 'nan' stays "not a number") */
static int looks_like_expr(const char *t, const char *e)
{
    for (const char *c = t; c < e; c++) {
        if (*c == '*' || *c == '/' || *c == '(' || *c == ')') return 1;
        if (c[0] == 'p' && c + 1 < e && c[1] == 'i' && (c == t || !is_name_char(c[-1]) || (c[-1] >= '0' && c[-1] <= '9')) &&
            (c + 2 == e || !is_name_char(c[2]))) return 1;
    }
    return 0;
}

int dh_looks_like_value(const char *s)
{
    /* "--name" is always an option; then signs, and what an atom starts with */
    if (s[0] == '-' && s[1] == '-') return 0;
    while (*s == '-' || *s == '+') s++;
    return (*s >= '0' && *s <= '9') || *s == '.' || *s == '(' ||
           (s[0] == 'p' && s[1] == 'i' && !is_name_char(s[2]));
}


int dh_parse_record(const dh_model *m, const char *s, size_t len, double *out, int max,
                    const unsigned char *deg_mask, int *blank, char *msg, size_t msgsize)
{
    const char *p = s, *e = s + len;
    int n = 0;
    *blank = 0;
    msg[0] = 0;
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
            /* not a number nor a name: a constant expression, in the record's unit */
            cexpr x;
            if (cx_parse(&x, t, p, &v) == 0) {
                int deg = n < max && deg_mask && deg_mask[n];   /* the mask holds max */
                if (x.pi && deg && !msg[0])
                    snprintf(msg, msgsize, "warning: --deg reads '%.*s%s' as %.6g degrees; for %.*s%s rad write %.6g",
                             shown, t, dots, v, shown, t, dots, v * (180 / M_PI));
                if (n < max) out[n] = deg ? v * (M_PI / 180) : v;
                n++;
                continue;
            }
            if (looks_like_expr(t, p))
                snprintf(msg, msgsize, "bad value '%.*s%s': %s at column %d", shown, t, dots, x.why, (int)(x.at - s) + 1);
            else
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
