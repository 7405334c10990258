/* robotfile.c - robot file text -> spec (every field keeps its line and column)
 * -> compiled, immutable dh_model.  all errors are values in a dh_diag. */
#include "model.h"
#include "kin.h"
#include "la.h"
#include "numio.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define MAX_FILE_BYTES (16 << 20)
#define MAX_TERMS 8          /* joint variables in one expression */
#define MAX_FIELDS 160       /* fields on one line: config of DH_MAX_Q values and more */
#define MAX_OPS 16           /* elementary ops in one transform */

/* ---- spec ---- */

/* an affine form c + sum a[t] q[idx[t]] */
typedef struct {
    double c;
    int nt;
    int q[MAX_TERMS];
    double a[MAX_TERMS];
} lin;

typedef struct { lin v; int line, col; } field;

typedef struct { int op; field x; } xop;   /* op: 0..2 translate x y z, 3..5 rotate x y z */
typedef struct { int n; xop op[MAX_OPS]; int line, col; } xform;

typedef struct { field f[4]; int chain; int line; } s_link;
typedef struct { field link; int nv; field v[10]; int line, col; } s_body;
typedef struct { int q; field lo, hi; int line, col; } s_limit;
typedef struct { char name[DH_NAME_MAX]; int nv; field *v; int line, col; } s_config;
typedef struct { int q; int set[5]; field v[5]; int line, col; } s_drive;  /* jm g b tc+ tc- */
typedef struct { char name[DH_NAME_MAX]; double v; } s_param;

typedef struct {
    const char *file;
    dh_diag *diag;
    char *warn; size_t warnsize;

    int seen_line[16];       /* line of the once-only directives, 0 = unseen */
    int ndirective;          /* directives so far ('format' must come first) */
    char robot[DH_NAME_MAX];
    int convention, angles_deg;
    field gravity[3];
    xform base, tool;
    char tool_name[DH_NAME_MAX];
    int tool_chain;
    int task, task_line, task_col;

    int nchain;
    char chain_name[DH_MAX_CHAINS][DH_NAME_MAX];
    int chain_line[DH_MAX_CHAINS], chain_col[DH_MAX_CHAINS];

    s_link *link; int nlink, caplink;
    s_body *body; int nbody, capbody;
    s_limit *limit; int nlimit, caplimit;
    s_config *config; int nconfig, capconfig;
    s_drive *drive; int ndrive, capdrive;
    s_param *param; int nparam, capparam;
    char *source; size_t nsource;
    char *notes; size_t nnotes;
} spec;

enum { ONCE_FORMAT, ONCE_ROBOT, ONCE_CONV, ONCE_ANGLES, ONCE_GRAVITY, ONCE_BASE, ONCE_TOOL, ONCE_TASK };

static int fail(spec *s, int line, int col, const char *fmt, ...)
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

static void warn(spec *s, int line, int col, const char *fmt, ...)
{
    if (!s->warn || s->warnsize == 0) return;
    size_t used = strlen(s->warn);
    if (used + 1 >= s->warnsize) return;
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(s->warn + used, s->warnsize - used, "%s:%d:%d: warning: %s\n", s->file, line, col, msg);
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
        if (used == 0) return xerr(x, at, "bad number%s", "");
        if (range) {
            char tok[48];
            snprintf(tok, sizeof tok, "%.*s%s", used > 40 ? 40 : (int)used, x->p, used > 40 ? "..." : "");
            return xerr(x, at, "number out of range '%s' (beyond a double)", tok);
        }
        x->p += used;
        if (x->p < x->e && (is_name_char(*x->p) || *x->p == '.')) return xerr(x, at, "bad number%s", "");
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
        if (strcmp(name, "pi") == 0) { out->c = M_PI; return 0; }
        for (int i = 0; i < x->sp->nparam; i++)
            if (strcmp(x->sp->param[i].name, name) == 0) { out->c = x->sp->param[i].v; return 0; }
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
        if (op == '*') {
            if (out->nt && r.nt) return xerr(x, at, "not affine in the joint variables%s", "");
            if (out->nt) lin_scale(out, r.c);
            else { lin_scale(&r, out->c); *out = r; }
        } else {
            if (r.nt) return xerr(x, at, "not affine in the joint variables%s", "");
            if (r.c == 0) return xerr(x, at, "division by zero%s", "");
            lin_scale(out, 1 / r.c);
        }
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
    }
}

/* parse one field; drop terms whose coefficient cancelled to zero */
static int parse_field(spec *s, int line, const slice *sl, field *f)
{
    xparser x = { s, sl->s, sl->s + sl->len, sl->s, line, sl->col, 0 };
    f->line = line;
    f->col = sl->col;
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

static int once(spec *s, int which, const char *kw, int line, int col)
{
    if (s->seen_line[which]) return fail(s, line, col, "duplicate '%s' (first at line %d)", kw, s->seen_line[which]);
    s->seen_line[which] = line;
    return 0;
}

static int want_fields(spec *s, int line, const slice *f, int n, int lo, int hi, const char *what, int endcol)
{
    if (n < lo) return fail(s, line, endcol, "%s: expected %s%d field%s, got %d", what,
                            lo == hi ? "" : "at least ", lo, lo == 1 ? "" : "s", n);
    if (n > hi) return fail(s, line, f[hi].col, "%s: unexpected field '%.*s'", what, f[hi].len, f[hi].s);
    return 0;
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

static int add_text(char **buf, size_t *n, const char *t, int len)
{
    char *p = realloc(*buf, *n + (size_t)len + 2);
    if (!p) return -1;
    if (*n) p[(*n)++] = '\n';
    memcpy(p + *n, t, (size_t)len);
    *n += (size_t)len;
    p[*n] = 0;
    *buf = p;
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
    slice kw = { text + k0, k1 - k0, k0 + 1 };
    for (int i = 0; i < kw.len; i++)
        if ((unsigned char)kw.s[i] >= 0x80) return fail(s, line, kw.col + i, "invalid byte 0x%02x (not ASCII)", (unsigned char)kw.s[i]);
    if (is_word(&kw, "format") && s->ndirective)
        return fail(s, line, kw.col, "'format' must be the first directive");
    s->ndirective++;

    /* provenance keeps the rest of the line verbatim (UTF-8 allowed) */
    if (is_word(&kw, "source") || is_word(&kw, "note")) {
        int a = k1;
        while (a < end && is_space(text[a])) a++;
        int b = end;
        while (b > a && is_space(text[b - 1])) b--;
        int bad = utf8_bad((const unsigned char *)text + a, b - a);
        if (bad >= 0) return fail(s, line, a + bad + 1, "invalid UTF-8 byte 0x%02x", (unsigned char)text[a + bad]);
        int r = is_word(&kw, "source") ? add_text(&s->source, &s->nsource, text + a, b - a)
                                        : add_text(&s->notes, &s->nnotes, text + a, b - a);
        return r ? fail(s, line, 1, "out of memory") : 0;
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
    int n = split_fields(text + k1, end - k1, k1 + 1, f, MAX_FIELDS);
    if (n < 0) return fail(s, line, k1 + 1, "too many fields (max %d)", MAX_FIELDS);
    int endcol = end + 1;

    if (is_word(&kw, "format")) {
        if (once(s, ONCE_FORMAT, "format", line, kw.col)) return -1;
        if (want_fields(s, line, f, n, 1, 1, "format", endcol)) return -1;
        if (!is_word(&f[0], "1")) return fail(s, line, f[0].col, "unsupported format version '%.*s' (this dhsolve reads 1)", f[0].len, f[0].s);
        return 0;
    }
    if (is_word(&kw, "robot")) {
        if (once(s, ONCE_ROBOT, "robot", line, kw.col) || want_fields(s, line, f, n, 1, 1, "robot", endcol)) return -1;
        return copy_name(s, line, &f[0], s->robot);
    }
    if (is_word(&kw, "convention")) {
        if (once(s, ONCE_CONV, "convention", line, kw.col) || want_fields(s, line, f, n, 1, 1, "convention", endcol)) return -1;
        if (is_word(&f[0], "standard")) s->convention = DH_STANDARD;
        else if (is_word(&f[0], "modified")) s->convention = DH_MODIFIED;
        else return fail(s, line, f[0].col, "convention must be 'standard' or 'modified', got '%.*s'", f[0].len, f[0].s);
        return 0;
    }
    if (is_word(&kw, "angles")) {
        if (once(s, ONCE_ANGLES, "angles", line, kw.col) || want_fields(s, line, f, n, 1, 1, "angles", endcol)) return -1;
        if (is_word(&f[0], "deg")) s->angles_deg = 1;
        else if (is_word(&f[0], "rad")) s->angles_deg = 0;
        else return fail(s, line, f[0].col, "angles must be 'deg' or 'rad', got '%.*s'", f[0].len, f[0].s);
        return 0;
    }
    if (is_word(&kw, "gravity")) {
        if (once(s, ONCE_GRAVITY, "gravity", line, kw.col) || want_fields(s, line, f, n, 3, 3, "gravity", endcol)) return -1;
        for (int i = 0; i < 3; i++) if (parse_const(s, line, &f[i], &s->gravity[i])) return -1;
        return 0;
    }
    if (is_word(&kw, "param")) {
        if (want_fields(s, line, f, n, 2, 2, "param NAME VALUE", endcol)) return -1;
        char name[DH_NAME_MAX];
        if (copy_name(s, line, &f[0], name)) return -1;
        if (looks_like_coord(name) || strcmp(name, "pi") == 0)
            return fail(s, line, f[0].col, "'%s' is reserved and cannot be a param", name);
        for (int i = 0; i < s->nparam; i++)
            if (strcmp(s->param[i].name, name) == 0) return fail(s, line, f[0].col, "duplicate param '%s'", name);
        field v;
        if (parse_const(s, line, &f[1], &v)) return -1;
        s_param *p = push((void **)&s->param, &s->nparam, &s->capparam, sizeof *p);
        if (!p) return fail(s, line, 1, "out of memory");
        snprintf(p->name, sizeof p->name, "%s", name);
        p->v = v.v.c;
        return 0;
    }
    if (is_word(&kw, "chain")) {
        if (want_fields(s, line, f, n, 1, 1, "chain NAME", endcol)) return -1;
        /* links already given belong to the implicit first chain */
        int implicit = s->nchain == 0 && s->nlink > 0;
        if (s->nchain + implicit >= DH_MAX_CHAINS) return fail(s, line, kw.col, "too many chains (max %d)", DH_MAX_CHAINS);
        if (implicit) {
            snprintf(s->chain_name[0], DH_NAME_MAX, "main");
            s->chain_line[0] = s->link[0].line;
            s->chain_col[0] = 1;
            s->nchain = 1;
        }
        char name[DH_NAME_MAX];
        if (copy_name(s, line, &f[0], name)) return -1;
        for (int i = 0; i < s->nchain; i++)
            if (strcmp(s->chain_name[i], name) == 0) return fail(s, line, f[0].col, "duplicate chain '%s'", name);
        snprintf(s->chain_name[s->nchain], DH_NAME_MAX, "%s", name);
        s->chain_line[s->nchain] = line;
        s->chain_col[s->nchain] = kw.col;
        s->nchain++;
        return 0;
    }
    if (is_word(&kw, "link")) {
        if (want_fields(s, line, f, n, 4, 4, "link D A ALPHA THETA", endcol)) return -1;
        if (s->nlink >= DH_MAX_LINKS) return fail(s, line, kw.col, "too many links (max %d)", DH_MAX_LINKS);
        s_link *l = push((void **)&s->link, &s->nlink, &s->caplink, sizeof *l);
        if (!l) return fail(s, line, 1, "out of memory");
        l->line = line;
        l->chain = current_chain(s);
        for (int i = 0; i < 4; i++) if (parse_field(s, line, &f[i], &l->f[i])) return -1;
        return 0;
    }
    if (is_word(&kw, "base")) {
        if (once(s, ONCE_BASE, "base", line, kw.col)) return -1;
        return parse_xform(s, line, f, n, &s->base);
    }
    if (is_word(&kw, "tool")) {
        if (once(s, ONCE_TOOL, "tool", line, kw.col)) return -1;
        if (want_fields(s, line, f, n, 1, MAX_FIELDS, "tool NAME [TRANSFORM]", endcol)) return -1;
        if (copy_name(s, line, &f[0], s->tool_name)) return -1;
        s->tool_chain = current_chain(s);
        return parse_xform(s, line, f + 1, n - 1, &s->tool);
    }
    if (is_word(&kw, "task")) {
        static const char *rows[6] = { "x", "y", "z", "rx", "ry", "rz" };
        if (once(s, ONCE_TASK, "task", line, kw.col) || want_fields(s, line, f, n, 1, 6, "task", endcol)) return -1;
        s->task = 0;
        for (int i = 0; i < n; i++) {
            int r = -1;
            for (int k = 0; k < 6; k++) if (is_word(&f[i], rows[k])) r = k;
            if (r < 0) return fail(s, line, f[i].col, "task row must be x, y, z, rx, ry or rz, got '%.*s'", f[i].len, f[i].s);
            if (s->task & (1 << r)) return fail(s, line, f[i].col, "duplicate task row '%s'", rows[r]);
            s->task |= 1 << r;
        }
        s->task_line = line;
        s->task_col = kw.col;
        return 0;
    }
    if (is_word(&kw, "limit")) {
        if (want_fields(s, line, f, n, 3, 3, "limit QNAME LO HI", endcol)) return -1;
        int q = coord_index(&f[0]);
        if (q < 0) return fail(s, line, f[0].col, "expected a joint variable (q1, q2, ...), got '%.*s'", f[0].len, f[0].s);
        for (int i = 0; i < s->nlimit; i++)
            if (s->limit[i].q == q) return fail(s, line, f[0].col, "duplicate limit for q%d (first at line %d)", q + 1, s->limit[i].line);
        s_limit *l = push((void **)&s->limit, &s->nlimit, &s->caplimit, sizeof *l);
        if (!l) return fail(s, line, 1, "out of memory");
        l->q = q; l->line = line; l->col = f[0].col;
        if (parse_const(s, line, &f[1], &l->lo) || parse_const(s, line, &f[2], &l->hi)) return -1;
        if (l->lo.v.c > l->hi.v.c) return fail(s, line, f[1].col, "lower limit above upper limit");
        return 0;
    }
    if (is_word(&kw, "config")) {
        if (want_fields(s, line, f, n, 2, MAX_FIELDS, "config NAME VALUES", endcol)) return -1;
        char name[DH_NAME_MAX];
        if (copy_name(s, line, &f[0], name)) return -1;
        if (looks_like_coord(name) || strcmp(name, "pi") == 0)
            return fail(s, line, f[0].col, "'%s' is reserved and cannot name a configuration", name);
        for (int i = 0; i < s->nconfig; i++)
            if (strcmp(s->config[i].name, name) == 0)
                return fail(s, line, f[0].col, "duplicate config '%s' (first at line %d)", name, s->config[i].line);
        s_config *c = push((void **)&s->config, &s->nconfig, &s->capconfig, sizeof *c);
        if (!c) return fail(s, line, 1, "out of memory");
        snprintf(c->name, sizeof c->name, "%s", name);
        c->line = line; c->col = f[0].col;
        c->nv = n - 1;
        c->v = calloc((size_t)c->nv, sizeof *c->v);
        if (!c->v) return fail(s, line, 1, "out of memory");
        for (int i = 0; i < c->nv; i++) if (parse_const(s, line, &f[i + 1], &c->v[i])) return -1;
        return 0;
    }
    if (is_word(&kw, "body")) {
        if (n != 5 && n != 11) {
            if (n > 11) return fail(s, line, f[11].col, "body: unexpected field '%.*s'", f[11].len, f[11].s);
            return fail(s, line, n ? f[n - 1].col : endcol,
                        "body needs LINK MASS CX CY CZ and optionally IXX IYY IZZ IXY IXZ IYZ (5 or 11 fields), got %d", n);
        }
        s_body *b = push((void **)&s->body, &s->nbody, &s->capbody, sizeof *b);
        if (!b) return fail(s, line, 1, "out of memory");
        b->line = line; b->col = kw.col;
        if (parse_const(s, line, &f[0], &b->link)) return -1;
        b->nv = n - 1;
        for (int i = 0; i < b->nv; i++) if (parse_const(s, line, &f[i + 1], &b->v[i])) return -1;
        return 0;
    }
    if (is_word(&kw, "drive")) {
        static const char *keys[4] = { "jm", "g", "b", "tc" };
        if (want_fields(s, line, f, n, 3, MAX_FIELDS, "drive QNAME KEY VALUE...", endcol)) return -1;
        int q = coord_index(&f[0]);
        if (q < 0) return fail(s, line, f[0].col, "expected a joint variable (q1, q2, ...), got '%.*s'", f[0].len, f[0].s);
        for (int i = 0; i < s->ndrive; i++)
            if (s->drive[i].q == q) return fail(s, line, f[0].col, "duplicate drive for q%d (first at line %d)", q + 1, s->drive[i].line);
        s_drive *d = push((void **)&s->drive, &s->ndrive, &s->capdrive, sizeof *d);
        if (!d) return fail(s, line, 1, "out of memory");
        d->q = q; d->line = line; d->col = f[0].col;
        for (int i = 1; i < n;) {
            int k = -1;
            for (int j = 0; j < 4; j++) if (is_word(&f[i], keys[j])) k = j;
            if (k < 0) return fail(s, line, f[i].col, "drive key must be jm, g, b or tc, got '%.*s'", f[i].len, f[i].s);
            int slot = k, nv = k == 3 ? 2 : 1;
            if (d->set[slot]) return fail(s, line, f[i].col, "duplicate drive key '%s'", keys[k]);
            if (i + nv >= n) return fail(s, line, f[i].col + f[i].len, "'%s' needs %s", keys[k], nv == 2 ? "two values (TC+ TC-)" : "a value");
            for (int j = 0; j < nv; j++) {
                if (parse_const(s, line, &f[i + 1 + j], &d->v[slot + j])) return -1;
                d->set[slot + j] = 1;
            }
            i += 1 + nv;
        }
        return 0;
    }
    return fail(s, line, kw.col, "unknown directive '%.*s'", kw.len, kw.s);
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

/* ---- compile: validate and lay out the model ---- */

typedef struct { char *p; } bump;

static void *take(bump *b, size_t n)
{
    n = (n + 15) & ~(size_t)15;
    void *r = b->p;
    b->p += n;
    return r;
}

static void xform_eval(const xform *x, double u, dh_frame *out)
{
    dhu_frame_identity(out);
    for (int i = 0; i < x->n; i++) {
        dh_frame s;
        dhu_frame_identity(&s);
        double v = x->op[i].x.v.c;
        int op = x->op[i].op;
        if (op < 3) s.p[op] = v;
        else {
            double c = cos(v * u), sn = sin(v * u);
            int a = (op - 3 + 1) % 3, b = (op - 3 + 2) % 3;   /* the plane the rotation turns */
            s.R[3 * a + a] = c; s.R[3 * a + b] = -sn;
            s.R[3 * b + a] = sn; s.R[3 * b + b] = c;
        }
        dhu_frame_mul(out, &s, out);
    }
}

static int nonconst(spec *s, const field *f, const char *what)
{
    if (f->v.nt) return fail(s, f->line, f->col, "joint variable not allowed in %s (only theta or d may hold one)", what);
    return 0;
}

static dh_model *compile(spec *s)
{
    int L = s->nlink;
    if (!s->seen_line[ONCE_ROBOT] && L == 0 && s->nparam == 0 && s->nconfig == 0)
        { fail(s, 1, 1, "empty robot file: no 'robot' and no 'link'"); return NULL; }
    if (!s->seen_line[ONCE_ROBOT]) { fail(s, 1, 1, "missing 'robot NAME'"); return NULL; }
    if (!s->seen_line[ONCE_CONV]) { fail(s, s->seen_line[ONCE_ROBOT], 1, "missing 'convention standard|modified'"); return NULL; }
    if (L == 0) { fail(s, s->seen_line[ONCE_ROBOT], 1, "robot '%s' has no links", s->robot); return NULL; }
    double u = s->angles_deg ? M_PI / 180 : 1;

    /* chains: implicit first chain when none was named */
    if (s->nchain == 0) {
        s->nchain = 1;
        snprintf(s->chain_name[0], DH_NAME_MAX, "main");
        s->chain_line[0] = s->link[0].line;
        s->chain_col[0] = 1;
    }
    int count[DH_MAX_CHAINS] = { 0 };
    for (int i = 0; i < L; i++) count[s->link[i].chain]++;
    for (int c = 0; c < s->nchain; c++)
        if (!count[c]) { fail(s, s->chain_line[c], s->chain_col[c], "chain '%s' has no links", s->chain_name[c]); return NULL; }

    /* joint types, coordinates */
    int nq = 0, nterm = 0;
    int qtype[DH_MAX_Q] = { 0 }, qline[DH_MAX_Q] = { 0 };
    int maxline = 0, maxcol = 0;
    for (int i = 0; i < L; i++) {
        s_link *l = &s->link[i];
        if (nonconst(s, &l->f[1], "a") || nonconst(s, &l->f[2], "alpha")) return NULL;
        if (l->f[0].v.nt && l->f[3].v.nt) { fail(s, l->line, l->f[0].col, "joint variable in both theta and d"); return NULL; }
        const field *jf = l->f[3].v.nt ? &l->f[3] : &l->f[0];
        int type = l->f[3].v.nt ? DH_REVOLUTE : l->f[0].v.nt ? DH_PRISMATIC : DH_FIXED;
        for (int t = 0; t < jf->v.nt; t++) {
            int q = jf->v.q[t];
            if (qtype[q] && qtype[q] != type) {
                fail(s, l->line, jf->col, "q%d drives a %s joint here but a %s joint at line %d", q + 1,
                     type == DH_REVOLUTE ? "revolute" : "prismatic", type == DH_REVOLUTE ? "prismatic" : "revolute", qline[q]);
                return NULL;
            }
            if (!qtype[q]) { qtype[q] = type; qline[q] = l->line; }
            if (q + 1 > nq) { nq = q + 1; maxline = l->line; maxcol = jf->col; }
            nterm++;
        }
    }
    if (nq == 0) { fail(s, s->link[0].line, 1, "no joint variable: every link is fixed"); return NULL; }
    for (int q = 0; q < nq; q++)
        if (!qtype[q]) { fail(s, maxline, maxcol, "q%d is used, but q%d is never used", nq, q + 1); return NULL; }

    /* limits and configurations in the file's units */
    for (int i = 0; i < s->nlimit; i++)
        if (s->limit[i].q >= nq) { fail(s, s->limit[i].line, s->limit[i].col, "limit for q%d, but the robot has %d coordinates", s->limit[i].q + 1, nq); return NULL; }
    for (int i = 0; i < s->ndrive; i++)
        if (s->drive[i].q >= nq) { fail(s, s->drive[i].line, s->drive[i].col, "drive for q%d, but the robot has %d coordinates", s->drive[i].q + 1, nq); return NULL; }
    for (int i = 0; i < s->nconfig; i++)
        if (s->config[i].nv != nq) {
            fail(s, s->config[i].line, s->config[i].col, "config '%s' has %d value%s, the robot has %d coordinates",
                 s->config[i].name, s->config[i].nv, s->config[i].nv == 1 ? "" : "s", nq);
            return NULL;
        }

    /* bodies */
    int body_of[DH_MAX_LINKS];
    for (int i = 0; i < L; i++) body_of[i] = -1;
    for (int b = 0; b < s->nbody; b++) {
        s_body *bd = &s->body[b];
        double lv = bd->link.v.c;
        if (lv != floor(lv) || lv < 1 || lv > L) { fail(s, bd->line, bd->link.col, "body: link number must be 1..%d", L); return NULL; }
        int li = (int)lv - 1;
        if (body_of[li] >= 0) { fail(s, bd->line, bd->link.col, "duplicate body for link %d (first at line %d)", li + 1, s->body[body_of[li]].line); return NULL; }
        body_of[li] = b;
        if (bd->v[0].v.c < 0) { fail(s, bd->line, bd->v[0].col, "negative mass"); return NULL; }
        if (bd->nv == 10) {
            double I[9] = { bd->v[4].v.c, bd->v[7].v.c, bd->v[8].v.c,
                            bd->v[7].v.c, bd->v[5].v.c, bd->v[9].v.c,
                            bd->v[8].v.c, bd->v[9].v.c, bd->v[6].v.c };
            double w[3], imax = 0;
            for (int k = 0; k < 9; k++) imax = fmax(imax, fabs(I[k]));
            if (dhe_sym_eig(3, I, w) || w[0] < -1e-12 * imax) {
                fail(s, bd->line, bd->v[4].col, "inertia tensor is not positive semi-definite (smallest eigenvalue %g)", w[0]);
                return NULL;
            }
            double t = 1e-12 * imax;
            if (w[0] + w[1] < w[2] - t)
                warn(s, bd->line, bd->v[4].col, "inertia of link %d breaks the triangle inequality (principal moments %g %g %g)", li + 1, w[0], w[1], w[2]);
        }
    }

    /* lay out the model in one block */
    size_t bytes = 4096 + sizeof(int) * (size_t)(L * 4 + 2 + nq * 3 + nterm)
                 + sizeof(double) * (size_t)(L * (4 + 1 + 3 + 9) + nterm + nq * (2 + 5) + s->nconfig * nq)
                 + (size_t)s->nconfig * DH_NAME_MAX + s->nsource + s->nnotes + 2;
    dh_model *m = calloc(1, sizeof *m);
    char *blk = calloc(1, bytes);
    if (!m || !blk) { free(m); free(blk); fail(s, 1, 1, "out of memory"); return NULL; }
    bump b = { blk };
    m->block_ = blk;
    snprintf(m->name, sizeof m->name, "%s", s->robot);
    snprintf(m->tool_name, sizeof m->tool_name, "%s", s->tool_name[0] ? s->tool_name : "tool");
    m->convention = s->convention;
    m->angles_deg = s->angles_deg;
    m->nq = nq;
    m->nlink = L;
    m->nchain = s->nchain;
    m->tool_chain = s->tool_chain;
    m->task = s->task ? s->task : DH_TASK_ALL;
    for (int r = 0; r < 6; r++) m->ntask += (m->task >> r) & 1;
    if (s->seen_line[ONCE_GRAVITY]) for (int i = 0; i < 3; i++) m->gravity[i] = s->gravity[i].v.c;
    else m->gravity[2] = -9.81;
    xform_eval(&s->base, u, &m->base);
    xform_eval(&s->tool, u, &m->tool);
    for (int c = 0; c < s->nchain; c++) snprintf(m->chain_name[c], DH_NAME_MAX, "%s", s->chain_name[c]);

    m->link_type = take(&b, sizeof(int) * L);
    m->link_chain = take(&b, sizeof(int) * L);
    m->term_first = take(&b, sizeof(int) * (L + 1));
    m->term_q = take(&b, sizeof(int) * (nterm + 1));
    m->link_a = take(&b, sizeof(double) * L);
    m->link_alpha = take(&b, sizeof(double) * L);
    m->link_d0 = take(&b, sizeof(double) * L);
    m->link_theta0 = take(&b, sizeof(double) * L);
    m->term_coef = take(&b, sizeof(double) * (nterm + 1));
    m->q_revolute = take(&b, sizeof(int) * nq);
    m->has_limit = take(&b, sizeof(int) * nq);
    m->has_drive = take(&b, sizeof(int) * nq);
    m->q_lo = take(&b, sizeof(double) * nq);
    m->q_hi = take(&b, sizeof(double) * nq);
    m->has_body = take(&b, sizeof(int) * L);
    m->mass = take(&b, sizeof(double) * L);
    m->com = take(&b, sizeof(double) * L * 3);
    m->inertia = take(&b, sizeof(double) * L * 9);
    m->drive_jm = take(&b, sizeof(double) * nq);
    m->drive_g = take(&b, sizeof(double) * nq);
    m->drive_b = take(&b, sizeof(double) * nq);
    m->drive_tcp = take(&b, sizeof(double) * nq);
    m->drive_tcn = take(&b, sizeof(double) * nq);
    m->nconfig = s->nconfig;
    m->config_name = take(&b, (size_t)DH_NAME_MAX * (s->nconfig + 1));
    m->config_q = take(&b, sizeof(double) * (size_t)(s->nconfig * nq + 1));
    m->source = take(&b, s->nsource + 1);
    m->notes = take(&b, s->nnotes + 1);

    /* a chain holds the links after its 'chain' line, so file order is chain order */
    for (int j = L - 1; j >= 0; j--) m->chain_first[s->link[j].chain] = j;
    m->chain_first[s->nchain] = L;
    int t = 0;
    for (int j = 0; j < L; j++) {
        s_link *l = &s->link[j];
        m->link_chain[j] = l->chain;
        m->link_d0[j] = l->f[0].v.c;
        m->link_a[j] = l->f[1].v.c;
        m->link_alpha[j] = l->f[2].v.c * u;
        m->link_theta0[j] = l->f[3].v.c * u;
        const field *jf = l->f[3].v.nt ? &l->f[3] : &l->f[0];
        m->link_type[j] = l->f[3].v.nt ? DH_REVOLUTE : l->f[0].v.nt ? DH_PRISMATIC : DH_FIXED;
        m->term_first[j] = t;
        for (int x = 0; x < jf->v.nt; x++) { m->term_q[t] = jf->v.q[x]; m->term_coef[t] = jf->v.a[x]; t++; }
        int bi = body_of[j];
        if (bi >= 0) {
            s_body *bd = &s->body[bi];
            m->has_body[j] = 1;
            m->has_dynamics = 1;
            m->mass[j] = bd->v[0].v.c;
            for (int i = 0; i < 3; i++) m->com[3 * j + i] = bd->v[1 + i].v.c;
            if (bd->nv == 10) {
                double I[9] = { bd->v[4].v.c, bd->v[7].v.c, bd->v[8].v.c,
                                bd->v[7].v.c, bd->v[5].v.c, bd->v[9].v.c,
                                bd->v[8].v.c, bd->v[9].v.c, bd->v[6].v.c };
                memcpy(m->inertia + 9 * j, I, sizeof I);
            }
        }
    }
    m->term_first[L] = t;
    m->nterm = t;
    for (int q = 0; q < nq; q++) m->q_revolute[q] = qtype[q] == DH_REVOLUTE;
    for (int i = 0; i < s->nlimit; i++) {
        int q = s->limit[i].q;
        double uq = m->q_revolute[q] ? u : 1;
        m->has_limit[q] = 1;
        m->q_lo[q] = s->limit[i].lo.v.c * uq;
        m->q_hi[q] = s->limit[i].hi.v.c * uq;
    }
    for (int i = 0; i < s->ndrive; i++) {
        s_drive *d = &s->drive[i];
        int q = d->q;
        m->has_drive[q] = 1;
        m->has_drive_data = 1;
        m->drive_g[q] = d->set[1] ? d->v[1].v.c : 1;
        m->drive_jm[q] = d->v[0].v.c;
        m->drive_b[q] = d->v[2].v.c;
        m->drive_tcp[q] = d->v[3].v.c;
        m->drive_tcn[q] = d->v[4].v.c;
        if (m->drive_jm[q] < 0) { fail(s, d->line, d->v[0].col, "negative motor inertia"); dh_free(m); return NULL; }
    }
    for (int c = 0; c < s->nconfig; c++) {
        snprintf(m->config_name[c], DH_NAME_MAX, "%s", s->config[c].name);
        for (int q = 0; q < nq; q++) {
            double x = s->config[c].v[q].v.c * (m->q_revolute[q] ? u : 1);
            m->config_q[c * nq + q] = x;
            if (m->has_limit[q] && (x < m->q_lo[q] || x > m->q_hi[q]))
                warn(s, s->config[c].line, s->config[c].v[q].col, "config '%s': q%d is outside its limits", s->config[c].name, q + 1);
        }
    }
    if (s->nsource) memcpy(m->source, s->source, s->nsource);
    if (s->nnotes) memcpy(m->notes, s->notes, s->nnotes);
    return m;
}

static void spec_free(spec *s)
{
    for (int i = 0; i < s->nconfig; i++) free(s->config[i].v);
    free(s->link); free(s->body); free(s->limit); free(s->config);
    free(s->drive); free(s->param); free(s->source); free(s->notes);
}

dh_model *dh_load_buffer(const char *name, const char *text, size_t len,
                         dh_diag *diag, char *warnbuf, size_t warnsize)
{
    spec s;
    memset(&s, 0, sizeof s);
    s.file = name;
    s.diag = diag;
    s.warn = warnbuf;
    s.warnsize = warnsize;
    if (warnbuf && warnsize) warnbuf[0] = 0;
    memset(diag, 0, sizeof *diag);
    dh_model *m = NULL;
    if (parse_text(&s, text, len) == 0) m = compile(&s);
    spec_free(&s);
    return m;
}

dh_model *dh_load(const char *path, dh_diag *diag, char *warnbuf, size_t warnsize)
{
    memset(diag, 0, sizeof *diag);
    snprintf(diag->file, sizeof diag->file, "%s", path);
    FILE *f = fopen(path, "rb");
    if (!f) { snprintf(diag->msg, sizeof diag->msg, "%s", strerror(errno)); return NULL; }
    char *buf = malloc(MAX_FILE_BYTES + 1);
    size_t n = buf ? fread(buf, 1, MAX_FILE_BYTES + 1, f) : 0;
    int err = ferror(f) ? errno : 0;
    fclose(f);
    if (!buf) { snprintf(diag->msg, sizeof diag->msg, "out of memory"); return NULL; }
    if (err) { free(buf); snprintf(diag->msg, sizeof diag->msg, "%s", strerror(err)); return NULL; }
    if (n > MAX_FILE_BYTES) {
        free(buf);
        diag->line = 1; diag->col = 1;
        snprintf(diag->msg, sizeof diag->msg, "file larger than %d MiB", MAX_FILE_BYTES >> 20);
        return NULL;
    }
    dh_model *m = dh_load_buffer(path, buf, n, diag, warnbuf, warnsize);
    free(buf);
    return m;
}

void dh_free(dh_model *m)
{
    if (!m) return;
    free(m->block_);
    free(m);
}

int dh_config_find(const dh_model *m, const char *name)
{
    for (int i = 0; i < m->nconfig; i++)
        if (strcmp(m->config_name[i], name) == 0) return i;
    return -1;
}
