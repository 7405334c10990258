/* robotfile.c - robot file text -> spec (every field keeps its line and column); the
 * directives are a table.  model.c checks the spec and lays out the dh_model.  all errors
 * are values in a dh_diag. */
#include "spec.h"
#include "numio.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#define MAX_FILE_BYTES (16 << 20)
#define MAX_FIELDS 160       /* fields on one line: config of DH_MAX_Q values and more */
#define MAX_TERMS DHS_MAX_TERMS
#define MAX_OPS DHS_MAX_OPS

typedef dhs_spec spec;
typedef dhs_lin lin;
typedef dhs_field field;
typedef dhs_xform xform;

int dhs_fail(spec *s, int line, int col, const char *fmt, ...)
{
    dh_diag *d = s->diag;
    snprintf(d->file, sizeof d->file, "%s", s->file);
    d->line = line;
    d->col = col;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->msg, sizeof d->msg, fmt, ap);
    va_end(ap);
    return -1;
}
#define fail dhs_fail

/* grow a byte buffer to hold need more bytes (and a NUL); -1 when out of memory */
static int reserve(char **buf, size_t n, size_t *cap, size_t need)
{
    if (n + need + 1 <= *cap) return 0;
    size_t nc = *cap ? *cap : 256;
    while (nc < n + need + 1) nc *= 2;
    char *p = realloc(*buf, nc);
    if (!p) return -1;
    *buf = p;
    *cap = nc;
    return 0;
}

void dhs_warn(spec *s, int line, int col, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    int len = snprintf(NULL, 0, "%s:%d:%d: warning: %s\n", s->file, line, col, msg);
    if (len < 0 || reserve(&s->warnings, s->nwarn, &s->capwarn, (size_t)len)) { s->warn_oom = 1; return; }
    snprintf(s->warnings + s->nwarn, (size_t)len + 1, "%s:%d:%d: warning: %s\n", s->file, line, col, msg);
    s->nwarn += (size_t)len;
    s->nwarning++;
}

/* ---- names: open addressing on FNV-1a ---- */

/* FNV-1a, then mixed so that the low bits (the slot) depend on every byte */
static unsigned name_hash(const char *n)
{
    uint64_t h = 14695981039346656037ull;
    for (; *n; n++) h = (h ^ (unsigned char)*n) * 1099511628211ull;
    h ^= h >> 29;
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 32;
    return (unsigned)h;
}

#define NAME_AT(base, stride, i) ((const char *)(base) + (size_t)(i) * (stride))

/* the slot holding name (hash h), or the empty one where it would go */
static dhs_slot *names_probe(const dhs_names *t, const void *base, size_t stride, const char *name, unsigned h)
{
    for (size_t k = h & (t->cap - 1);; k = (k + 1) & (t->cap - 1)) {
        dhs_slot *sl = &t->slot[k];
        if (!sl->i || (sl->hash == h && strcmp(NAME_AT(base, stride, sl->i - 1), name) == 0)) return sl;
    }
}

int dhs_names_find(const dhs_names *t, const void *base, size_t stride, const char *name)
{
    return t->cap ? names_probe(t, base, stride, name, name_hash(name))->i - 1 : -1;
}

static void names_put(dhs_slot *slot, size_t cap, unsigned h, int i)
{
    size_t k = h & (cap - 1);
    while (slot[k].i) k = (k + 1) & (cap - 1);
    slot[k] = (dhs_slot){ h, i + 1 };
}

int dhs_names_add(dhs_names *t, const void *base, size_t stride, int i)
{
    if (2 * (t->n + 1) > t->cap) {
        size_t nc = t->cap ? 2 * t->cap : 64;
        dhs_slot *ns = calloc(nc, sizeof *ns);
        if (!ns) return -1;
        for (size_t k = 0; k < t->cap; k++)
            if (t->slot[k].i) names_put(ns, nc, t->slot[k].hash, t->slot[k].i - 1);
        free(t->slot);
        t->slot = ns;
        t->cap = nc;
    }
    const char *name = NAME_AT(base, stride, i);
    unsigned h = name_hash(name);
    dhs_slot *sl = names_probe(t, base, stride, name, h);
    if (sl->i) return sl->i - 1;
    *sl = (dhs_slot){ h, i + 1 };
    t->n++;
    return i;
}

/* grow a spec array by one element; returns the new element zeroed, or NULL */
static void *push(void **arr, int *n, int *cap, size_t size)
{
    if (*n == *cap) {
        int nc = *cap ? *cap * 2 : 8;
        void *p = realloc(*arr, (size_t)nc * size);
        if (!p) return NULL;
        *arr = p;
        *cap = nc;
    }
    void *e = (char *)*arr + (size_t)(*n)++ * size;
    memset(e, 0, size);
    return e;
}

/* ---- lexing one line into fields ---- */

typedef struct { const char *s; int len; int col; } slice;

static int is_name_start(int c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
static int is_name_char(int c) { return is_name_start(c) || (c >= '0' && c <= '9'); }
static int is_space(int c) { return c == ' ' || c == '\t'; }

/* split [s, s+len) into fields: whitespace separates fields, except around binary
 * operators ("q2 - q1") and inside parentheses; a sign glued to what follows ("-q5")
 * after a space starts a new field */
static int split_fields(const char *s, int len, int col0, slice *out, int max)
{
    int n = 0, i = 0;
    while (i < len) {
        while (i < len && is_space(s[i])) i++;
        if (i >= len) break;
        int start = i, depth = 0;
        for (;;) {
            while (i < len && !is_space(s[i])) {
                if (s[i] == '(') depth++;
                else if (s[i] == ')') depth--;
                i++;
            }
            int j = i;
            while (j < len && is_space(s[j])) j++;
            if (j >= len) break;
            char prev = s[i - 1], next = s[j];
            int after_ws = j + 1 >= len || is_space(s[j + 1]);
            if (depth > 0 || strchr("+-*/(", prev) || strchr("*/)", next) ||
                ((next == '+' || next == '-') && after_ws)) {
                i = j;
                continue;
            }
            break;
        }
        if (n == max) return -1;
        out[n].s = s + start;
        out[n].len = i - start;
        out[n].col = col0 + start;
        n++;
    }
    return n;
}

/* ---- expressions ---- */

static int looks_like_coord(const char *name);

#define MAX_NEST 64          /* parentheses inside one expression */

typedef struct { spec *sp; const char *s, *e, *p; int line, col0, depth; } xparser;

static int xerr(xparser *x, const char *at, const char *fmt, const char *arg)
{
    return fail(x->sp, x->line, x->col0 + (int)(at - x->s), fmt, arg);
}

static void skipws(xparser *x) { while (x->p < x->e && is_space(*x->p)) x->p++; }

static int lin_add(xparser *x, const char *at, lin *a, const lin *b, double sb)
{
    a->c += sb * b->c;
    for (int t = 0; t < b->nt; t++) {
        int k = 0;
        while (k < a->nt && a->q[k] != b->q[t]) k++;
        if (k == a->nt) {
            if (a->nt == MAX_TERMS) return xerr(x, at, "too many joint variables in one expression (max 8)%s", "");
            a->q[k] = b->q[t];
            a->a[k] = 0;
            a->nt++;
        }
        a->a[k] += sb * b->a[t];
    }
    return 0;
}

static void lin_scale(lin *a, double k)
{
    a->c *= k;
    for (int t = 0; t < a->nt; t++) a->a[t] *= k;
}

static int x_expr(xparser *x, lin *out);

/* a number glued to what follows: name the token, and say how to write what was meant */
static int bad_number(xparser *x, const char *at)
{
    const char *e = at, *num = at;
    while (e < x->e && (is_name_char(*e) || *e == '.')) e++;
    while (num < e && ((*num >= '0' && *num <= '9') || *num == '.')) num++;
    int len = (int)(e - at), nlen = (int)(num - at);
    const char *cut = len > 40 ? "..." : "";
    if (len > 40) len = 40;
    spec *s = x->sp;
    int col = x->col0 + (int)(at - x->s);
    if (nlen > 0 && num < e && is_name_start(*num)) {
        char name[DH_NAME_MAX];
        int k = (int)(e - num) < DH_NAME_MAX ? (int)(e - num) : DH_NAME_MAX - 1;
        memcpy(name, num, (size_t)k);
        name[k] = 0;
        int known = strcmp(name, "pi") == 0 || looks_like_coord(name) ||
                    dhs_names_find(&s->param_names, s->param, sizeof *s->param, name) >= 0;
        if (known) return fail(s, x->line, col, "bad number '%.*s%s': write %.*s*%s for a product", len, at, cut, nlen, at, name);
        return fail(s, x->line, col, "bad number '%.*s%s': numbers take no unit (lengths in m, angles as the 'angles' line says)", len, at, cut);
    }
    return fail(s, x->line, col, "bad number '%.*s%s'", len, at, cut);
}

static int x_atom(xparser *x, lin *out)
{
    memset(out, 0, sizeof *out);
    skipws(x);
    const char *at = x->p;
    if (x->p >= x->e) return xerr(x, at, "expected a number or a name%s", "");
    char c = *x->p;
    if (c == '(') {
        /* the grammar recurses on '(': bound it, or a line of '(' overflows the stack */
        if (x->depth == MAX_NEST) return xerr(x, at, "parentheses nested too deeply (max 64)%s", "");
        x->p++;
        x->depth++;
        int r = x_expr(x, out);
        x->depth--;
        if (r) return -1;
        skipws(x);
        if (x->p >= x->e || *x->p != ')') return xerr(x, x->p, "expected ')'%s", "");
        x->p++;
        return 0;
    }
    if ((c >= '0' && c <= '9') || c == '.') {
        int range = 0;
        size_t used = dhio_parse(x->p, x->e, &out->c, &range);
        if (used == 0) return bad_number(x, at);
        if (range) {
            char tok[48];
            snprintf(tok, sizeof tok, "%.*s%s", used > 40 ? 40 : (int)used, x->p, used > 40 ? "..." : "");
            return xerr(x, at, "number out of range '%s' (beyond a double)", tok);
        }
        x->p += used;
        if (x->p < x->e && (is_name_char(*x->p) || *x->p == '.')) return bad_number(x, at);
        return 0;
    }
    if (is_name_start(c)) {
        const char *q = x->p;
        while (q < x->e && is_name_char(*q)) q++;
        char name[DH_NAME_MAX];
        int len = (int)(q - x->p);
        if (len >= DH_NAME_MAX) return xerr(x, at, "name too long%s", "");
        memcpy(name, x->p, (size_t)len);
        name[len] = 0;
        x->p = q;
        if (name[0] == 'q' && name[1] >= '1' && name[1] <= '9') {
            int k = 0, ok = 1;
            for (int i = 1; i < len; i++) {
                if (name[i] < '0' || name[i] > '9') { ok = 0; break; }
                if (k <= DH_MAX_Q) k = k * 10 + (name[i] - '0');
            }
            if (ok) {
                if (k > DH_MAX_Q) return xerr(x, at, "joint variable '%s' out of range (max q128)", name);
                out->nt = 1;
                out->q[0] = k - 1;
                out->a[0] = 1;
                return 0;
            }
        }
        if (strcmp(name, "pi") == 0) { out->c = M_PI; out->pi = 1; return 0; }
        int i = dhs_names_find(&x->sp->param_names, x->sp->param, sizeof *x->sp->param, name);
        if (i >= 0) { out->c = x->sp->param[i].v; out->pi = x->sp->param[i].pi; return 0; }
        if (!strcasecmp(name, "nan") || !strcasecmp(name, "inf") || !strcasecmp(name, "infinity"))
            return xerr(x, at, "'%s': numbers must be finite", name);
        return xerr(x, at, "undefined name '%s'", name);
    }
    if (c == ')') return xerr(x, at, "unbalanced ')'%s", "");
    return xerr(x, at, "expected a number or a name%s", "");
}

/* unary = { "+" | "-" } atom, as a loop: a long run of signs must not recurse */
static int x_unary(xparser *x, lin *out)
{
    int neg = 0;
    for (;;) {
        skipws(x);
        if (x->p >= x->e || (*x->p != '-' && *x->p != '+')) break;
        neg ^= *x->p == '-';
        x->p++;
    }
    if (x_atom(x, out)) return -1;
    if (neg) lin_scale(out, -1);
    return 0;
}

static int x_term(xparser *x, lin *out)
{
    if (x_unary(x, out)) return -1;
    for (;;) {
        skipws(x);
        if (x->p >= x->e || (*x->p != '*' && *x->p != '/')) return 0;
        const char *at = x->p;
        char op = *x->p++;
        lin r;
        if (x_unary(x, &r)) return -1;
        int pi = op == '*' ? out->pi + r.pi : out->pi - r.pi;
        if (op == '*') {
            if (out->nt && r.nt) return xerr(x, at, "not affine in the joint variables%s", "");
            if (out->nt) lin_scale(out, r.c);
            else { lin_scale(&r, out->c); *out = r; }
        } else {
            if (r.nt) return xerr(x, at, "not affine in the joint variables%s", "");
            if (r.c == 0) return xerr(x, at, "division by zero%s", "");
            lin_scale(out, 1 / r.c);
        }
        out->pi = pi;
    }
}

static int x_expr(xparser *x, lin *out)
{
    if (x_term(x, out)) return -1;
    for (;;) {
        skipws(x);
        if (x->p >= x->e || (*x->p != '+' && *x->p != '-')) return 0;
        const char *at = x->p;
        double sgn = *x->p++ == '-' ? -1 : 1;
        lin r;
        if (x_term(x, &r)) return -1;
        if (lin_add(x, at, out, &r, sgn)) return -1;
        if (r.pi > out->pi) out->pi = r.pi;
    }
}

/* parse one field; drop terms whose coefficient cancelled to zero */
static int parse_field(spec *s, int line, const slice *sl, field *f)
{
    xparser x = { s, sl->s, sl->s + sl->len, sl->s, line, sl->col, 0 };
    f->line = line;
    f->col = sl->col;
    f->src = sl->s;
    f->srclen = sl->len;
    if (x_expr(&x, &f->v)) return -1;
    skipws(&x);
    if (x.p < x.e) return xerr(&x, x.p, "unexpected '%.1s'", x.p);
    int k = 0;
    for (int t = 0; t < f->v.nt; t++)
        if (f->v.a[t] != 0) { f->v.q[k] = f->v.q[t]; f->v.a[k] = f->v.a[t]; k++; }
    f->v.nt = k;
    if (!isfinite(f->v.c)) return fail(s, line, sl->col, "value is not finite");
    for (int t = 0; t < k; t++)
        if (!isfinite(f->v.a[t])) return fail(s, line, sl->col, "value is not finite");
    return 0;
}

static int parse_const(spec *s, int line, const slice *sl, field *f)
{
    if (parse_field(s, line, sl, f)) return -1;
    if (f->v.nt) return fail(s, line, sl->col, "joint variable not allowed here");
    return 0;
}

static int copy_name(spec *s, int line, const slice *sl, char *out)
{
    if (!is_name_start((unsigned char)sl->s[0])) return fail(s, line, sl->col, "expected a name, got '%.*s'", sl->len, sl->s);
    for (int i = 0; i < sl->len; i++)
        if (!is_name_char((unsigned char)sl->s[i])) return fail(s, line, sl->col + i, "bad character in name '%.*s'", sl->len, sl->s);
    if (sl->len >= DH_NAME_MAX) return fail(s, line, sl->col, "name too long (max 63)");
    memcpy(out, sl->s, (size_t)sl->len);
    out[sl->len] = 0;
    return 0;
}

static int is_word(const slice *sl, const char *w)
{
    return (int)strlen(w) == sl->len && memcmp(sl->s, w, (size_t)sl->len) == 0;
}

/* q index of a coordinate name, -1 if the slice is not one */
static int coord_index(const slice *sl)
{
    if (sl->len < 2 || sl->s[0] != 'q' || sl->s[1] < '1' || sl->s[1] > '9' || sl->len > 4) return -1;
    int k = 0;
    for (int i = 1; i < sl->len; i++) {
        if (sl->s[i] < '0' || sl->s[i] > '9') return -1;
        k = k * 10 + sl->s[i] - '0';
    }
    return k <= DH_MAX_Q ? k - 1 : -1;
}

static int looks_like_coord(const char *name)
{
    if (name[0] != 'q' || name[1] < '0' || name[1] > '9') return 0;
    for (const char *p = name + 1; *p; p++) if (*p < '0' || *p > '9') return 0;
    return 1;
}

/* ---- directives ---- */

/* one directive line: its fields as split, and the raw rest for provenance lines */
typedef struct {
    int line, endcol;
    slice kw;
    const slice *f;
    int n;
    const char *rest; int nrest, restcol;
} dline;

/* "expected 4 fields, got 3: '0 - 0.425' '0' 'q1'", and a sign between spaces named as the
 * likely cause: it joins the fields on either side */
static int want_fields(spec *s, const dline *d, int lo, int hi, const char *what)
{
    const slice *f = d->f;
    int n = d->n;
    if (n > hi) {
        /* "2 q1": a number and a name apart were meant as a product */
        const slice *p = hi > 0 ? &f[hi - 1] : NULL;
        if (p && is_name_start((unsigned char)f[hi].s[0]) && p->s[p->len - 1] >= '0' && p->s[p->len - 1] <= '9' && p->len <= 24 && f[hi].len <= 24)
            return fail(s, d->line, f[hi].col, "%s: unexpected field '%.*s' (for a product write %.*s*%.*s)", what,
                        f[hi].len, f[hi].s, p->len, p->s, f[hi].len, f[hi].s);
        return fail(s, d->line, f[hi].col, "%s: unexpected field '%.*s'", what, f[hi].len, f[hi].s);
    }
    if (n >= lo) return 0;
    char got[200] = "", hint[80] = "";
    size_t used = 0;
    for (int i = 0; i < n && used < sizeof got; i++) {
        int len = f[i].len > 24 ? 21 : f[i].len;
        used += (size_t)snprintf(got + used, sizeof got - used, "%s'%.*s%s'", i ? " " : ": ", len, f[i].s,
                                 len < f[i].len ? "..." : "");
        for (int k = 1; k + 1 < f[i].len && !hint[0]; k++) {
            if (f[i].s[k] != '-' || !is_space(f[i].s[k - 1]) || !is_space(f[i].s[k + 1])) continue;
            int a = k + 1;
            while (a < f[i].len && is_space(f[i].s[a])) a++;
            int b = a;
            while (b < f[i].len && !is_space(f[i].s[b])) b++;
            snprintf(hint, sizeof hint, " (if '-' is a sign, write it without a space: '-%.*s')",
                     b - a > 24 ? 24 : b - a, f[i].s + a);
        }
    }
    return fail(s, d->line, d->endcol, "%s: expected %s%d field%s, got %d%s%s", what,
                lo == hi ? "" : "at least ", lo, lo == 1 ? "" : "s", n, got, hint);
}

static int parse_xform(spec *s, int line, const slice *f, int n, xform *x)
{
    static const char *ops[6] = { "tx", "ty", "tz", "rx", "ry", "rz" };
    x->n = 0;
    x->line = line;
    for (int i = 0; i < n; i += 2) {
        int op = -1;
        for (int k = 0; k < 6; k++) if (is_word(&f[i], ops[k])) op = k;
        if (op < 0) return fail(s, line, f[i].col, "expected tx, ty, tz, rx, ry or rz, got '%.*s'", f[i].len, f[i].s);
        if (i + 1 >= n) return fail(s, line, f[i].col + f[i].len, "'%s' needs a value", ops[op]);
        if (x->n == MAX_OPS) return fail(s, line, f[i].col, "too many transform steps (max %d)", MAX_OPS);
        x->op[x->n].op = op;
        if (parse_const(s, line, &f[i + 1], &x->op[x->n].x)) return -1;
        x->n++;
    }
    return 0;
}

static int add_text(char **buf, size_t *n, size_t *cap, const char *t, int len)
{
    if (reserve(buf, *n, cap, (size_t)len + 1)) return -1;
    char *p = *buf;
    if (*n) p[(*n)++] = '\n';
    memcpy(p + *n, t, (size_t)len);
    *n += (size_t)len;
    p[*n] = 0;
    return 0;
}

/* offset of the first byte of [s, s+n) that is not well-formed UTF-8 (overlong forms,
 * surrogates and code points above U+10FFFF included), or -1 */
static int utf8_bad(const unsigned char *s, int n)
{
    int i = 0;
    while (i < n) {
        unsigned c = s[i];
        int k;
        unsigned lo = 0x80, hi = 0xbf;   /* range of the first continuation byte */
        if (c < 0x80) { i++; continue; }
        else if (c >= 0xc2 && c <= 0xdf) k = 1;
        else if (c >= 0xe0 && c <= 0xef) { k = 2; if (c == 0xe0) lo = 0xa0; if (c == 0xed) hi = 0x9f; }
        else if (c >= 0xf0 && c <= 0xf4) { k = 3; if (c == 0xf0) lo = 0x90; if (c == 0xf4) hi = 0x8f; }
        else return i;
        if (i + k >= n) return i;   /* truncated sequence */
        for (int j = 1; j <= k; j++) {
            unsigned d = s[i + j];
            if (j == 1 ? (d < lo || d > hi) : (d < 0x80 || d > 0xbf)) return i;
        }
        i += k + 1;
    }
    return -1;
}

static int current_chain(spec *s)
{
    return s->nchain ? s->nchain - 1 : 0;
}

/* provenance keeps the rest of the line verbatim (UTF-8 allowed) */
static int provenance(spec *s, const dline *d, char **buf, size_t *n, size_t *cap)
{
    int bad = utf8_bad((const unsigned char *)d->rest, d->nrest);
    if (bad >= 0) return fail(s, d->line, d->restcol + bad, "invalid UTF-8 byte 0x%02x", (unsigned char)d->rest[bad]);
    return add_text(buf, n, cap, d->rest, d->nrest) ? fail(s, d->line, 1, "out of memory") : 0;
}

static int d_source(spec *s, const dline *d) { return provenance(s, d, &s->source, &s->nsource, &s->capsource); }
static int d_note(spec *s, const dline *d) { return provenance(s, d, &s->notes, &s->nnotes, &s->capnotes); }

static int d_format(spec *s, const dline *d)
{
    if (!is_word(&d->f[0], "1")) return fail(s, d->line, d->f[0].col, "unsupported format version '%.*s' (this dhsolve reads 1)", d->f[0].len, d->f[0].s);
    return 0;
}

static int d_robot(spec *s, const dline *d) { return copy_name(s, d->line, &d->f[0], s->robot); }

/* index of the slice in words (n of them), or -1 */
static int word_index(const slice *sl, const char *const *words, int n)
{
    for (int k = 0; k < n; k++) if (is_word(sl, words[k])) return k;
    return -1;
}

static int d_convention(spec *s, const dline *d)
{
    static const char *const names[2] = { "standard", "modified" };   /* enum dh_convention */
    int k = word_index(&d->f[0], names, 2);
    if (k < 0) return fail(s, d->line, d->f[0].col, "convention must be 'standard' or 'modified', got '%.*s'", d->f[0].len, d->f[0].s);
    s->convention = k;
    return 0;
}

static int d_angles(spec *s, const dline *d)
{
    static const char *const names[2] = { "rad", "deg" };
    int k = word_index(&d->f[0], names, 2);
    if (k < 0) return fail(s, d->line, d->f[0].col, "angles must be 'deg' or 'rad', got '%.*s'", d->f[0].len, d->f[0].s);
    s->angles_deg = k;
    return 0;
}

static int d_gravity(spec *s, const dline *d)
{
    for (int i = 0; i < 3; i++) if (parse_const(s, d->line, &d->f[i], &s->gravity[i])) return -1;
    return 0;
}

/* the name a param or config line gives in its first field: not q1.. nor pi */
static int new_name(spec *s, const dline *d, char *name, const char *role)
{
    if (copy_name(s, d->line, &d->f[0], name)) return -1;
    if (looks_like_coord(name) || strcmp(name, "pi") == 0)
        return fail(s, d->line, d->f[0].col, "'%s' is reserved and cannot %s", name, role);
    return 0;
}

static int d_param(spec *s, const dline *d)
{
    int line = d->line;
    const slice *f = d->f;
    char name[DH_NAME_MAX];
    if (new_name(s, d, name, "be a param")) return -1;
    if (dhs_names_find(&s->param_names, s->param, sizeof *s->param, name) >= 0)
        return fail(s, line, f[0].col, "duplicate param '%s'", name);
    /* valued before it is named: the value may not use the param itself */
    field v;
    if (parse_const(s, line, &f[1], &v)) return -1;
    dhs_param *p = push((void **)&s->param, &s->nparam, &s->capparam, sizeof *p);
    if (!p) return fail(s, line, 1, "out of memory");
    snprintf(p->name, sizeof p->name, "%s", name);
    p->v = v.v.c;
    p->pi = v.v.pi;
    if (dhs_names_add(&s->param_names, s->param, sizeof *s->param, s->nparam - 1) < 0) return fail(s, line, 1, "out of memory");
    return 0;
}

static int d_chain(spec *s, const dline *d)
{
    int line = d->line;
    /* links already given belong to the implicit first chain */
    int implicit = s->nchain == 0 && s->nlink > 0;
    if (s->nchain + implicit >= DH_MAX_CHAINS) return fail(s, line, d->kw.col, "too many chains (max %d)", DH_MAX_CHAINS);
    if (implicit) {
        snprintf(s->chain_name[0], DH_NAME_MAX, "main");
        s->chain_line[0] = s->link[0].line;
        s->chain_col[0] = 1;
        s->nchain = 1;
    }
    char name[DH_NAME_MAX];
    if (copy_name(s, line, &d->f[0], name)) return -1;
    for (int i = 0; i < s->nchain; i++)
        if (strcmp(s->chain_name[i], name) == 0) return fail(s, line, d->f[0].col, "duplicate chain '%s'", name);
    snprintf(s->chain_name[s->nchain], DH_NAME_MAX, "%s", name);
    s->chain_line[s->nchain] = line;
    s->chain_col[s->nchain] = d->kw.col;
    s->nchain++;
    return 0;
}

static int d_link(spec *s, const dline *d)
{
    if (s->nlink >= DH_MAX_LINKS) return fail(s, d->line, d->kw.col, "too many links (max %d)", DH_MAX_LINKS);
    dhs_link *l = push((void **)&s->link, &s->nlink, &s->caplink, sizeof *l);
    if (!l) return fail(s, d->line, 1, "out of memory");
    l->line = d->line;
    l->chain = current_chain(s);
    for (int i = 0; i < 4; i++) if (parse_field(s, d->line, &d->f[i], &l->f[i])) return -1;
    return 0;
}

/* hayati BETA A ALPHA THETA: the columns of 'link' with beta (an angle) in place of d */
static int d_hayati(spec *s, const dline *d)
{
    if (d_link(s, d)) return -1;
    s->link[s->nlink - 1].hayati = 1;
    return 0;
}

static int d_base(spec *s, const dline *d) { return parse_xform(s, d->line, d->f, d->n, &s->base); }

static int d_tool(spec *s, const dline *d)
{
    if (copy_name(s, d->line, &d->f[0], s->tool_name)) return -1;
    s->tool_chain = current_chain(s);
    return parse_xform(s, d->line, d->f + 1, d->n - 1, &s->tool);
}

static int d_task(spec *s, const dline *d)
{
    static const char *const rows[6] = { "x", "y", "z", "rx", "ry", "rz" };
    s->task = 0;
    for (int i = 0; i < d->n; i++) {
        int r = word_index(&d->f[i], rows, 6);
        if (r < 0) return fail(s, d->line, d->f[i].col, "task row must be x, y, z, rx, ry or rz, got '%.*s'", d->f[i].len, d->f[i].s);
        if (s->task & (1 << r)) return fail(s, d->line, d->f[i].col, "duplicate task row '%s'", rows[r]);
        s->task |= 1 << r;
    }
    s->task_line = d->line;
    s->task_col = d->kw.col;
    return 0;
}

/* the coordinate a limit or drive line names; -1 with the diagnostic filled */
static int coord_field(spec *s, const dline *d)
{
    int q = coord_index(&d->f[0]);
    if (q < 0) fail(s, d->line, d->f[0].col, "expected a joint variable (q1, q2, ...), got '%.*s'", d->f[0].len, d->f[0].s);
    return q;
}

static int d_limit(spec *s, const dline *d)
{
    int line = d->line, q = coord_field(s, d);
    if (q < 0) return -1;
    for (int i = 0; i < s->nlimit; i++)
        if (s->limit[i].q == q) return fail(s, line, d->f[0].col, "duplicate limit for q%d (first at line %d)", q + 1, s->limit[i].line);
    dhs_limit *l = push((void **)&s->limit, &s->nlimit, &s->caplimit, sizeof *l);
    if (!l) return fail(s, line, 1, "out of memory");
    l->q = q; l->line = line; l->col = d->f[0].col;
    if (parse_const(s, line, &d->f[1], &l->lo) || parse_const(s, line, &d->f[2], &l->hi)) return -1;
    if (l->lo.v.c > l->hi.v.c) return fail(s, line, d->f[1].col, "lower limit above upper limit");
    return 0;
}

static int d_config(spec *s, const dline *d)
{
    int line = d->line;
    const slice *f = d->f;
    char name[DH_NAME_MAX];
    if (new_name(s, d, name, "name a configuration")) return -1;
    dhs_config *c = push((void **)&s->config, &s->nconfig, &s->capconfig, sizeof *c);
    if (!c) return fail(s, line, 1, "out of memory");
    snprintf(c->name, sizeof c->name, "%s", name);
    c->line = line; c->col = f[0].col;
    c->nv = d->n - 1;
    c->first = s->ncval;
    int dup = dhs_names_add(&s->config_names, s->config, sizeof *s->config, s->nconfig - 1);
    if (dup < 0) return fail(s, line, 1, "out of memory");
    if (dup != s->nconfig - 1) return fail(s, line, f[0].col, "duplicate config '%s' (first at line %d)", name, s->config[dup].line);
    for (int i = 0; i < c->nv; i++) {
        field v;
        if (parse_const(s, line, &f[i + 1], &v)) return -1;
        dhs_value *x = push((void **)&s->cval, &s->ncval, &s->capcval, sizeof *x);
        if (!x) return fail(s, line, 1, "out of memory");
        *x = (dhs_value){ v.v.c, v.v.pi, v.col };
    }
    return 0;
}

/* body LINK MASS CX CY CZ [IXX IYY IZZ IXY IXZ IYZ], or body LINK planar MASS CX CY IZZ:
 * a body of a planar arm, moving in the x-y plane (cz and the other entries 0) */
static int d_body(spec *s, const dline *d)
{
    int line = d->line, n = d->n;
    const slice *f = d->f;
    int planar = n >= 2 && is_word(&f[1], "planar");
    if (planar) {
        if (want_fields(s, d, 6, 6, "body LINK planar MASS CX CY IZZ")) return -1;
    } else if (n != 5 && n != 11) {
        if (n > 11) return fail(s, line, f[11].col, "body: unexpected field '%.*s'", f[11].len, f[11].s);
        return fail(s, line, n ? f[n - 1].col : d->endcol,
                    "body needs LINK MASS CX CY CZ and optionally IXX IYY IZZ IXY IXZ IYZ (5 or 11 fields), got %d", n);
    }
    dhs_body *b = push((void **)&s->body, &s->nbody, &s->capbody, sizeof *b);
    if (!b) return fail(s, line, 1, "out of memory");
    b->line = line; b->col = d->kw.col;
    if (parse_const(s, line, &f[0], &b->link)) return -1;
    if (!planar) {
        b->nv = n - 1;
        for (int i = 0; i < b->nv; i++) if (parse_const(s, line, &f[i + 1], &b->v[i])) return -1;
        return 0;
    }
    /* mass cx cy -> v[0..2]; izz -> v[6]; the zeros point at izz, where a tensor error is */
    static const int slot[4] = { 0, 1, 2, 6 };
    b->nv = 10;
    b->planar = 1;
    for (int i = 0; i < 10; i++) { b->v[i].line = line; b->v[i].col = f[5].col; }
    for (int i = 0; i < 4; i++) if (parse_const(s, line, &f[i + 2], &b->v[slot[i]])) return -1;
    return 0;
}

static int d_drive(spec *s, const dline *d)
{
    static const char *const keys[4] = { "jm", "g", "b", "tc" };
    int line = d->line, n = d->n, q = coord_field(s, d);
    const slice *f = d->f;
    if (q < 0) return -1;
    for (int i = 0; i < s->ndrive; i++)
        if (s->drive[i].q == q) return fail(s, line, f[0].col, "duplicate drive for q%d (first at line %d)", q + 1, s->drive[i].line);
    dhs_drive *dr = push((void **)&s->drive, &s->ndrive, &s->capdrive, sizeof *dr);
    if (!dr) return fail(s, line, 1, "out of memory");
    dr->q = q; dr->line = line; dr->col = f[0].col;
    for (int i = 1; i < n;) {
        int k = word_index(&f[i], keys, 4);
        if (k < 0) return fail(s, line, f[i].col, "drive key must be jm, g, b or tc, got '%.*s'", f[i].len, f[i].s);
        int slot = k, nv = k == 3 ? 2 : 1;
        if (dr->set[slot]) return fail(s, line, f[i].col, "duplicate drive key '%s'", keys[k]);
        if (i + nv >= n) return fail(s, line, f[i].col + f[i].len, "'%s' needs %s", keys[k], nv == 2 ? "two values (TC+ TC-)" : "a value");
        for (int j = 0; j < nv; j++) {
            if (parse_const(s, line, &f[i + 1 + j], &dr->v[slot + j])) return -1;
            dr->set[slot + j] = 1;
        }
        i += 1 + nv;
    }
    return 0;
}

enum { RAW = 1, FIRST = 2, COUNTS = 4 };   /* rest kept verbatim; must be first; handler counts */

typedef struct {
    const char *kw;
    int flags;
    int min, max;           /* fields after the keyword */
    int once;               /* DHS_* of a once-only directive, or -1 */
    const char *usage;      /* names the fields in a count error */
    int (*fn)(spec *s, const dline *d);
} directive;

static const directive directives[] = {
    { "format",     FIRST,  1, 1,          DHS_FORMAT,  "format",                   d_format },
    { "robot",      0,      1, 1,          DHS_ROBOT,   "robot",                    d_robot },
    { "convention", 0,      1, 1,          DHS_CONV,    "convention",               d_convention },
    { "angles",     0,      1, 1,          DHS_ANGLES,  "angles",                   d_angles },
    { "gravity",    0,      3, 3,          DHS_GRAVITY, "gravity",                  d_gravity },
    { "source",     RAW,    0, 0,          -1,          "source",                   d_source },
    { "note",       RAW,    0, 0,          -1,          "note",                     d_note },
    { "param",      0,      2, 2,          -1,          "param NAME VALUE",         d_param },
    { "chain",      0,      1, 1,          -1,          "chain NAME",               d_chain },
    { "link",       0,      4, 4,          -1,          "link D A ALPHA THETA",     d_link },
    { "hayati",     0,      4, 4,          -1,          "hayati BETA A ALPHA THETA", d_hayati },
    { "base",       0,      0, MAX_FIELDS, DHS_BASE,    "base",                     d_base },
    { "tool",       0,      1, MAX_FIELDS, DHS_TOOL,    "tool NAME [TRANSFORM]",    d_tool },
    { "task",       0,      1, 6,          DHS_TASK,    "task",                     d_task },
    { "limit",      0,      3, 3,          -1,          "limit QNAME LO HI",        d_limit },
    { "config",     0,      2, MAX_FIELDS, -1,          "config NAME VALUES",       d_config },
    { "body",       COUNTS, 0, MAX_FIELDS, -1,          "body",                     d_body },
    { "drive",      0,      3, MAX_FIELDS, -1,          "drive QNAME KEY VALUE...", d_drive },
};

static int parse_line(spec *s, int line, const char *text, int len)
{
    /* strip the comment, check bytes */
    int end = 0;
    while (end < len && text[end] != '#') end++;
    for (int i = 0; i < end; i++) {
        unsigned char c = (unsigned char)text[i];
        if (c == '\t') continue;
        if (c < 0x20 || c == 0x7f) return fail(s, line, i + 1, "invalid control byte 0x%02x", c);
    }
    int k0 = 0;
    while (k0 < end && is_space(text[k0])) k0++;
    if (k0 == end) return 0;
    int k1 = k0;
    while (k1 < end && !is_space(text[k1])) k1++;
    dline d = { .line = line, .endcol = end + 1, .kw = { text + k0, k1 - k0, k0 + 1 } };
    for (int i = 0; i < d.kw.len; i++)
        if ((unsigned char)d.kw.s[i] >= 0x80) return fail(s, line, d.kw.col + i, "invalid byte 0x%02x (not ASCII)", (unsigned char)d.kw.s[i]);
    const directive *dir = NULL;
    for (size_t i = 0; i < sizeof directives / sizeof directives[0] && !dir; i++)
        if (is_word(&d.kw, directives[i].kw)) dir = &directives[i];
    if (dir && (dir->flags & FIRST) && s->ndirective)
        return fail(s, line, d.kw.col, "'%s' must be the first directive", dir->kw);
    s->ndirective++;

    if (dir && (dir->flags & RAW)) {
        int a = k1;
        while (a < end && is_space(text[a])) a++;
        int b = end;
        while (b > a && is_space(text[b - 1])) b--;
        d.rest = text + a;
        d.nrest = b - a;
        d.restcol = a + 1;
        return dir->fn(s, &d);
    }
    for (int i = k1; i < end; i++)
        if ((unsigned char)text[i] >= 0x80) return fail(s, line, i + 1, "invalid byte 0x%02x (not ASCII)", (unsigned char)text[i]);
    /* parentheses balance on the line, so the message names the bracket, not a field count */
    int depth = 0, open_at = 0;
    for (int i = k1; i < end; i++) {
        if (text[i] == '(' && depth++ == 0) open_at = i;
        if (text[i] == ')' && --depth < 0) return fail(s, line, i + 1, "unbalanced ')'");
    }
    if (depth > 0) return fail(s, line, open_at + 1, "unclosed '('");

    slice f[MAX_FIELDS];
    d.n = split_fields(text + k1, end - k1, k1 + 1, f, MAX_FIELDS);
    if (d.n < 0) return fail(s, line, k1 + 1, "too many fields (max %d)", MAX_FIELDS);
    d.f = f;
    if (!dir) return fail(s, line, d.kw.col, "unknown directive '%.*s'", d.kw.len, d.kw.s);
    if (dir->once >= 0) {
        if (s->seen_line[dir->once]) return fail(s, line, d.kw.col, "duplicate '%s' (first at line %d)", dir->kw, s->seen_line[dir->once]);
        s->seen_line[dir->once] = line;
    }
    if (!(dir->flags & COUNTS) && want_fields(s, &d, dir->min, dir->max, dir->usage)) return -1;
    return dir->fn(s, &d);
}

static int parse_text(spec *s, const char *text, size_t len)
{
    int line = 1;
    size_t i = 0;
    /* a UTF-8 byte order mark, as some editors write it */
    if (len >= 3 && memcmp(text, "\xef\xbb\xbf", 3) == 0) i = 3;
    while (i < len) {
        size_t j = i;
        while (j < len && text[j] != '\n') {
            if (text[j] == 0) {
                /* a binary file: name its first control byte on this line */
                size_t k = i;
                while (k < j && !(((unsigned char)text[k] < 0x20 && text[k] != '\t') || text[k] == 0x7f)) k++;
                return fail(s, line, (int)(k - i) + 1, "invalid control byte 0x%02x (binary file?)", (unsigned char)text[k]);
            }
            j++;
        }
        size_t e = j;
        if (e > i && text[e - 1] == '\r') e--;   /* CRLF files */
        if (e - i > (1 << 20)) return fail(s, line, 1, "line longer than 1 MiB");
        if (parse_line(s, line, text + i, (int)(e - i))) return -1;
        i = j + 1;
        line++;
    }
    return 0;
}

static void spec_free(spec *s)
{
    free(s->link); free(s->body); free(s->limit); free(s->config); free(s->cval);
    free(s->drive); free(s->param); free(s->source); free(s->notes); free(s->warnings);
    free(s->param_names.slot); free(s->config_names.slot);
}

dh_model *dh_load_buffer(const char *name, const char *text, size_t len, dh_diag *diag)
{
    spec s;
    memset(&s, 0, sizeof s);
    s.file = name;
    s.diag = diag;
    memset(diag, 0, sizeof *diag);
    dh_model *m = NULL;
    if (parse_text(&s, text, len) == 0) m = dhs_compile(&s);
    spec_free(&s);
    return m;
}

static char *too_big(dh_diag *diag)
{
    diag->line = 1; diag->col = 1;
    snprintf(diag->msg, sizeof diag->msg, "file larger than %d MiB", MAX_FILE_BYTES >> 20);
    return NULL;
}

/* the whole file at its real size: fstat's size when it has one, else grown as it is read;
 * past MAX_FILE_BYTES an error, not a cut */
static char *read_file(int fd, size_t *len, dh_diag *diag)
{
    struct stat st;
    size_t cap = 1 << 16;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
        if (st.st_size > MAX_FILE_BYTES) return too_big(diag);
        cap = (size_t)st.st_size + 1;   /* +1: EOF is seen without a regrow */
    }
    char *buf = NULL;
    size_t n = 0;
    for (;;) {
        if (n == cap || !buf) {
            if (buf) cap = cap * 2 > MAX_FILE_BYTES + 1 ? MAX_FILE_BYTES + 2 : cap * 2;
            char *p = realloc(buf, cap);
            if (!p) { free(buf); snprintf(diag->msg, sizeof diag->msg, "out of memory"); return NULL; }
            buf = p;
        }
        ssize_t r = read(fd, buf + n, cap - n);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) { free(buf); snprintf(diag->msg, sizeof diag->msg, "%s", strerror(errno)); return NULL; }
        if (r == 0) break;
        n += (size_t)r;
        if (n > MAX_FILE_BYTES) { free(buf); return too_big(diag); }
    }
    *len = n;
    return buf;
}

dh_model *dh_load(const char *path, dh_diag *diag)
{
    memset(diag, 0, sizeof *diag);
    snprintf(diag->file, sizeof diag->file, "%s", path);
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) { snprintf(diag->msg, sizeof diag->msg, "%s", strerror(errno)); return NULL; }
    size_t n = 0;
    char *buf = read_file(fd, &n, diag);
    close(fd);
    if (!buf) return NULL;
    dh_model *m = dh_load_buffer(path, buf, n, diag);
    free(buf);
    return m;
}
