/* out.c - the four output formats, and whole records to a file descriptor. */
#include "out.h"
#include "numio.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void dh_out_init(dh_out *o, int fd, int format)
{
    memset(o, 0, sizeof *o);
    o->fd = fd;
    o->format = format;
}

void dh_out_free(dh_out *o)
{
    free(o->buf);
    free(o->ends);
    o->buf = NULL;
    o->ends = NULL;
}

size_t dh_item_size(const dh_item *it)
{
    size_t r = it->rows > 0 ? (size_t)it->rows : 0, c = it->cols > 0 ? (size_t)it->cols : 0;
    switch (it->kind) {
    case DH_ITEM_MATRIX: case DH_ITEM_LIST: return r * c;
    case DH_ITEM_VECTOR: return c;
    case DH_ITEM_MATRICES: return r * 16;
    case DH_ITEM_CUBE: return r * r * r;
    case DH_ITEM_NUMBER: case DH_ITEM_INT: case DH_ITEM_BOOL: return 1;
    default: return 0;
    }
}

static int reserve(dh_out *o, size_t more)
{
    if (o->len + more + 1 <= o->cap) return 0;
    size_t cap = o->cap ? o->cap : 4096;
    while (cap < o->len + more + 1) cap *= 2;
    char *p = realloc(o->buf, cap);
    if (!p) return -1;
    o->buf = p;
    o->cap = cap;
    return 0;
}

static int put(dh_out *o, const char *s, size_t n)
{
    if (reserve(o, n)) return -1;
    memcpy(o->buf + o->len, s, n);
    o->len += n;
    o->buf[o->len] = 0;
    return 0;
}

static int puts_(dh_out *o, const char *s) { return put(o, s, strlen(s)); }

int dh_out_text(dh_out *o, const char *s) { return puts_(o, s) ? DH_OUT_NOMEM : 0; }
int dh_out_bytes(dh_out *o, const char *s, size_t n) { return put(o, s, n) ? DH_OUT_NOMEM : 0; }

int dh_out_printf(dh_out *o, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0 || reserve(o, (size_t)n)) return DH_OUT_NOMEM;
    va_start(ap, fmt);
    vsnprintf(o->buf + o->len, (size_t)n + 1, fmt, ap);
    va_end(ap);
    o->len += (size_t)n;
    return 0;
}

/* a number, formatted in place (dhio_format writes at most 32 chars and a NUL) */
static int num(dh_out *o, double x)
{
    if (reserve(o, 40)) return -1;
    char *b = o->buf + o->len;
    int n;
    if (o->format == DH_JSON && !isfinite(x)) { memcpy(b, "null", 5); n = 4; }
    else n = dhio_format(x, b);
    o->len += (size_t)n;
    return 0;
}

int dh_out_number(dh_out *o, double x) { return num(o, x) ? DH_OUT_NOMEM : 0; }

int dh_out_json_string(dh_out *o, const char *s)
{
    if (put(o, "\"", 1)) return -1;
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        char e[8];
        if (c == '"' || c == '\\') { e[0] = '\\'; e[1] = (char)c; e[2] = 0; }
        else if (c == '\n') strcpy(e, "\\n");
        else if (c == '\t') strcpy(e, "\\t");
        else if (c < 0x20) snprintf(e, sizeof e, "\\u%04x", c);
        else { e[0] = (char)c; e[1] = 0; }
        if (puts_(o, e)) return -1;
    }
    return put(o, "\"", 1);
}

/* numbers of an item in plain/csv order (which skips lists) */
static int flat_count(const dh_item *it)
{
    return it->kind == DH_ITEM_LIST ? 0 : (int)dh_item_size(it);
}

static int pretty_num(double x, double scale, char *b);

static int scalar(dh_out *o, const dh_item *it)
{
    char b[40];
    if (it->kind == DH_ITEM_NUMBER && o->format == DH_PRETTY) { pretty_num(it->x, 0, b); return puts_(o, b); }
    if (it->kind == DH_ITEM_NUMBER) return num(o, it->x);
    if (it->kind == DH_ITEM_INT) { snprintf(b, sizeof b, "%ld", it->i); return puts_(o, b); }
    if (o->format == DH_JSON || o->format == DH_PRETTY) return puts_(o, it->i ? "true" : "false");
    return puts_(o, it->i ? "1" : "0");
}

static int flat_values(dh_out *o, const dh_item *it, const char *sep, int *first)
{
    int n = flat_count(it);
    if (it->kind < DH_ITEM_NUMBER) {
        /* an array: room for all of it at once, then each number formatted in place */
        size_t sl = strlen(sep);
        if (reserve(o, (size_t)n * (sl + 32))) return -1;
        char *b = o->buf + o->len;
        for (int k = 0; k < n; k++) {
            if (!*first) { memcpy(b, sep, sl); b += sl; }
            *first = 0;
            b += dhio_format(it->v[k], b);
        }
        o->len = (size_t)(b - o->buf);
        *b = 0;
        return 0;
    }
    for (int k = 0; k < n; k++) {
        if (!*first && puts_(o, sep)) return -1;
        *first = 0;
        if (it->kind >= DH_ITEM_NUMBER) { if (scalar(o, it)) return -1; }
        else if (num(o, it->v[k])) return -1;
    }
    return 0;
}

static int csv_header(dh_out *o, const dh_item *items, int n)
{
    int first = 1;
    char b[96];
    for (int i = 0; i < n; i++) {
        const dh_item *it = &items[i];
        int c = flat_count(it);
        for (int k = 0; k < c; k++) {
            switch (it->kind) {
            case DH_ITEM_MATRIX: snprintf(b, sizeof b, "%s%d_%d", it->key, k / it->cols + 1, k % it->cols + 1); break;
            case DH_ITEM_VECTOR: snprintf(b, sizeof b, "%s%d", it->key, k + 1); break;
            case DH_ITEM_MATRICES: snprintf(b, sizeof b, "%s%d_%d%d", it->key, k / 16 + 1, k % 16 / 4 + 1, k % 4 + 1); break;
            case DH_ITEM_CUBE: {
                /* c_i_j_k, 1-based as D, J, q and tau are (the json array stays 0-based) */
                int r = it->rows;
                snprintf(b, sizeof b, "%s_%d_%d_%d", it->s ? it->s : it->key, k / (r * r) + 1, k / r % r + 1, k % r + 1);
                break;
            }
            default: snprintf(b, sizeof b, "%s", it->key);
            }
            /* 4 x 4 and small matrices read better as T11 than T1_1 */
            if (it->kind == DH_ITEM_MATRIX && it->rows < 10 && it->cols < 10)
                snprintf(b, sizeof b, "%s%d%d", it->key, k / it->cols + 1, k % it->cols + 1);
            if ((!first && puts_(o, ",")) || puts_(o, b)) return -1;
            first = 0;
        }
    }
    return puts_(o, "\n");
}

static int json_rows(dh_out *o, const double *v, int rows, int cols)
{
    if (puts_(o, "[")) return -1;
    for (int r = 0; r < rows; r++) {
        if ((r && puts_(o, ",")) || puts_(o, "[")) return -1;
        for (int c = 0; c < cols; c++)
            if ((c && puts_(o, ",")) || num(o, v[r * cols + c])) return -1;
        if (puts_(o, "]")) return -1;
    }
    return puts_(o, "]");
}

static int json_item(dh_out *o, const dh_item *it)
{
    if (dh_out_json_string(o, it->key) || puts_(o, ":")) return -1;
    switch (it->kind) {
    case DH_ITEM_MATRIX: return json_rows(o, it->v, it->rows, it->cols);
    case DH_ITEM_LIST: return json_rows(o, it->v, it->rows, it->cols);
    case DH_ITEM_VECTOR:
        if (puts_(o, "[")) return -1;
        for (int c = 0; c < it->cols; c++) if ((c && puts_(o, ",")) || num(o, it->v[c])) return -1;
        return puts_(o, "]");
    case DH_ITEM_MATRICES:
        if (puts_(o, "[")) return -1;
        for (int k = 0; k < it->rows; k++)
            if ((k && puts_(o, ",")) || json_rows(o, it->v + 16 * k, 4, 4)) return -1;
        return puts_(o, "]");
    case DH_ITEM_CUBE: {
        int n = it->rows;
        if (puts_(o, "[")) return -1;
        for (int i = 0; i < n; i++)
            if ((i && puts_(o, ",")) || json_rows(o, it->v + (size_t)i * n * n, n, n)) return -1;
        return puts_(o, "]");
    }
    case DH_ITEM_STRING: return dh_out_json_string(o, it->s);
    case DH_ITEM_STRINGS:
        if (puts_(o, "[")) return -1;
        for (int k = 0; k < it->rows; k++) if ((k && puts_(o, ",")) || dh_out_json_string(o, it->ss[k])) return -1;
        return puts_(o, "]");
    default: return scalar(o, it);
    }
}

/* pretty is for people: 6 significant digits, and what rounding left of a zero
 * (|x| below 1e-12 of the largest entry) shows as 0; plain, csv and json stay exact */
static int pretty_num(double x, double scale, char *b)
{
    if (isfinite(x) && fabs(x) <= 1e-12 * scale) x = 0;
    if (x == 0) x = 0;
    return snprintf(b, 40, "%.6g", x);
}

/* pretty: a label line, then matrices with right-aligned columns; entry (r, c) is
 * v[r * rs + c * cs] */
static int pretty_strided(dh_out *o, const double *v, int rows, int cols, size_t rs, size_t cs,
                          const char *indent)
{
    int w = 1;
    char b[40];
    double scale = 0;
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < cols; c++) if (isfinite(v[r * rs + c * cs])) scale = fmax(scale, fabs(v[r * rs + c * cs]));
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < cols; c++) { int n = pretty_num(v[r * rs + c * cs], scale, b); if (n > w) w = n; }
    for (int r = 0; r < rows; r++) {
        if (puts_(o, indent)) return -1;
        for (int c = 0; c < cols; c++) {
            int n = pretty_num(v[r * rs + c * cs], scale, b);
            for (int s = n; s < w + (c ? 2 : 0); s++) if (puts_(o, " ")) return -1;
            if (put(o, b, (size_t)n)) return -1;
        }
        if (puts_(o, "\n")) return -1;
    }
    return 0;
}

static int pretty_rows(dh_out *o, const double *v, int rows, int cols, const char *indent)
{
    return pretty_strided(o, v, rows, cols, (size_t)cols, 1, indent);
}

static int pretty_item(dh_out *o, const dh_item *it)
{
    char b[160];
    switch (it->kind) {
    case DH_ITEM_MATRIX:
        snprintf(b, sizeof b, "%s =\n", it->key);
        return puts_(o, b) || pretty_rows(o, it->v, it->rows, it->cols, "  ");
    case DH_ITEM_VECTOR:
        snprintf(b, sizeof b, "%s = ", it->key);
        return puts_(o, b) || pretty_rows(o, it->v, 1, it->cols, "");
    case DH_ITEM_LIST:
        if (it->rows == 0) { snprintf(b, sizeof b, "%s = none\n", it->key); return puts_(o, b); }
        snprintf(b, sizeof b, "%s =\n", it->key);
        return puts_(o, b) || pretty_rows(o, it->v, it->rows, it->cols, "  ");
    case DH_ITEM_MATRICES:
        for (int k = 0; k < it->rows; k++) {
            snprintf(b, sizeof b, "%s%d =\n", it->key, k + 1);
            if (puts_(o, b) || pretty_rows(o, it->v + 16 * k, 4, 4, "  ")) return -1;
        }
        return 0;
    case DH_ITEM_CUBE:
        /* as the textbook reads them: per equation k the symmetric matrix [c_ijk]_ij */
        for (int k = 0; k < it->rows; k++) {
            snprintf(b, sizeof b, "%s_ij%d =\n", it->s ? it->s : it->key, k + 1);
            size_t n = (size_t)it->rows;
            if (puts_(o, b) || pretty_strided(o, it->v + k, it->rows, it->rows, n * n, n, "  ")) return -1;
        }
        return 0;
    case DH_ITEM_STRING:
        snprintf(b, sizeof b, "%s = %s\n", it->key, it->s);
        return puts_(o, b);
    case DH_ITEM_STRINGS:
        snprintf(b, sizeof b, "%s =%s\n", it->key, it->rows ? "" : " none");
        if (puts_(o, b)) return -1;
        for (int k = 0; k < it->rows; k++)
            if (puts_(o, "  ") || puts_(o, it->ss[k]) || puts_(o, "\n")) return -1;
        return 0;
    default:
        snprintf(b, sizeof b, "%s = ", it->key);
        return puts_(o, b) || scalar(o, it) || puts_(o, "\n");
    }
}

/* the items of a record after first (plain, csv: the separator before the first number) */
static int flat_items(dh_out *o, const dh_item *items, int n, int *first)
{
    for (int i = 0; i < n; i++)
        if (flat_values(o, &items[i], o->format == DH_CSV ? "," : " ", first)) return -1;
    return 0;
}

static int json_items(dh_out *o, const dh_item *items, int n)
{
    for (int i = 0; i < n; i++)
        if ((i && puts_(o, ",")) || json_item(o, &items[i])) return -1;
    return 0;
}

static int pretty_items(dh_out *o, const dh_item *items, int n)
{
    for (int i = 0; i < n; i++)
        if (pretty_item(o, &items[i])) return -1;
    return 0;
}

/* one record, the echoed input (nin items) first */
static int compose(dh_out *o, const dh_item *in, int nin, const dh_item *items, int n)
{
    int first = 1;
    switch (o->format) {
    case DH_PLAIN:
    case DH_CSV:
        if (o->format == DH_CSV && !o->header_done) {
            /* the header names the echoed columns too: one header of both lists */
            dh_item all[2 * 16];
            int k = 0;
            for (int i = 0; i < nin && k < 32; i++) all[k++] = in[i];
            for (int i = 0; i < n && k < 32; i++) all[k++] = items[i];
            if (csv_header(o, all, k)) return -1;
            o->header_done = 1;
        }
        return flat_items(o, in, nin, &first) || flat_items(o, items, n, &first) || puts_(o, "\n");
    case DH_JSON:
        if (puts_(o, "{")) return -1;
        if (nin && (puts_(o, "\"in\":{") || json_items(o, in, nin) || puts_(o, n ? "}," : "}"))) return -1;
        return json_items(o, items, n) || puts_(o, "}\n");
    default:
        return pretty_items(o, in, nin) || pretty_items(o, items, n) || puts_(o, "\n");
    }
}

void dh_out_drop_record(dh_out *o)
{
    o->len = o->done;
    if (o->buf) o->buf[o->len] = 0;
}

static int record(dh_out *o, const dh_item *in, int nin, const dh_item *items, int n)
{
    if (compose(o, in, nin, items, n)) { dh_out_drop_record(o); return DH_OUT_NOMEM; }
    return dh_out_end_record(o);
}

int dh_out_record(dh_out *o, const dh_item *items, int n) { return record(o, NULL, 0, items, n); }

int dh_out_record_echo(dh_out *o, const dh_item *in, int nin, const dh_item *items, int n)
{
    return record(o, in, nin, items, n);
}

int dh_out_end_record(dh_out *o)
{
    if (o->nends == o->capends) {
        size_t cap = o->capends ? 2 * o->capends : 256;
        size_t *p = realloc(o->ends, cap * sizeof *p);
        if (!p) { dh_out_drop_record(o); return DH_OUT_NOMEM; }
        o->ends = p;
        o->capends = cap;
    }
    o->done = o->len;
    o->ends[o->nends++] = o->done;
    /* fd < 0: a buffer of records that another writes (--jobs) */
    return o->fd >= 0 && (o->unbuffered || o->done >= DH_OUT_CHUNK) ? dh_out_flush(o) : 0;
}

/* a write that failed after `wrote` bytes of the whole records: a regular file is cut
 * back to the end of the last record written whole, so no reader finds half of one */
static void cut_back(dh_out *o, size_t wrote)
{
    struct stat st;
    if (fstat(o->fd, &st) || !S_ISREG(st.st_mode)) return;
    size_t whole = 0;
    for (size_t i = 0; i < o->nends && o->ends[i] <= wrote; i++) whole = o->ends[i];
    if (whole == wrote) return;
    off_t at = lseek(o->fd, 0, SEEK_CUR);
    if (at >= (off_t)(wrote - whole)) (void)!ftruncate(o->fd, at - (off_t)(wrote - whole));
}

int dh_out_flush(dh_out *o)
{
    if (o->failed) { errno = o->failed; return o->failed == EINTR ? DH_OUT_STOPPED : DH_OUT_WRITE; }
    size_t w = 0;
    while (w < o->done) {
        ssize_t k = write(o->fd, o->buf + w, o->done - w);
        /* a blocking write returns early only for a caught signal: one that asked to stop
         * ends it, rather than wait for a reader that does not read */
        if ((k < 0 && errno == EINTR) || (k > 0 && (size_t)k < o->done - w && o->stop && *o->stop)) {
            if (k > 0) w += (size_t)k;
            cut_back(o, w);
            o->failed = EINTR;
            return DH_OUT_STOPPED;
        }
        if (k <= 0) {
            int e = k < 0 ? errno : EIO;
            cut_back(o, w);
            o->failed = e;
            errno = e;
            return DH_OUT_WRITE;
        }
        w += (size_t)k;
    }
    /* the record in the making (none at a record's end) moves to the front; no buffer
     * before the first record (memmove of NULL is undefined even for 0 bytes) */
    if (o->buf && o->len > o->done) memmove(o->buf, o->buf + o->done, o->len - o->done);
    o->len -= o->done;
    o->done = 0;
    o->nends = 0;
    if (o->buf) o->buf[o->len] = 0;
    return 0;
}
