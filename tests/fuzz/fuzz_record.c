/* fuzz_record.c - libFuzzer target: a stream of record lines through the line reader
 * (dh_read_line, from a memory file) and the record parser (dh_parse_record) of a fixed
 * robot with named configurations (tests/fuzz/record.dh), then fk, jac and rank of every
 * record that holds n values.  checks: the parser yields only finite numbers, a bad token
 * always has a message, and finite joint values give finite poses, Jacobians and a sane
 * rank.  and the numbers themselves (numio): the fast path of a record's number reads what
 * the full parser reads, and every finite double (the tokens', and the input's first 256
 * bytes taken eight at a time) formats to text that reads back to the same bits.
 * build and run: make fuzz (tests/fuzz/run.sh, from the repository root). */
#define _GNU_SOURCE
#include "kin.h"
#include "model.h"
#include "numio.h"
#include "rank.h"
#include "records.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#define CHECK(c) do { if (!(c)) __builtin_trap(); } while (0)

static dh_model *m;
static dh_kin *k;
static dh_rank *r;
static double J[6 * 6], rec[2 * 6 + 1];
static unsigned char deg[2 * 6 + 1];
static int fd;
static dh_reader rd;     /* its 1 MiB buffer once, not per input */

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc; (void)argv;
    /* revolute joints only: any finite q gives a finite pose (run from the repository root) */
    dh_diag d;
    m = dh_load("tests/fuzz/record.dh", &d);
    if (!m) { fprintf(stderr, "%s:%d:%d: %s\n", d.file, d.line, d.col, d.msg); abort(); }
    CHECK(m->nq == 6);
    k = dh_kin_alloc(m);
    r = dh_rank_alloc(m->nq);
    CHECK(k && r);
    fd = memfd_create("records", 0);
    CHECK(fd >= 0 && dh_reader_init(&rd, fd) == 0);
    return 0;
}

static int is_sep(char c) { return c == ' ' || c == '\t' || c == ','; }

/* significant digits of a number's text: mantissa digits without leading/trailing zeros */
static int sig_digits(const char *b)
{
    char d[40];
    int n = 0;
    for (; *b && *b != 'e' && *b != 'E'; b++)
        if (*b >= '0' && *b <= '9' && (n || *b != '0')) d[n++] = *b;
    while (n > 1 && d[n - 1] == '0') n--;
    return n ? n : 1;
}

/* x formats to text that dhio_parse (and the fast path) read back to the same bits, with no
 * more significant digits than the C library's shortest %.*e that reads back (which rounds
 * correctly at each precision, so it can need one more: 6.518515124270356e+91 reads back,
 * %.15e gives ...355e+91), or as an integer no longer than that */
static void round_trip(double x)
{
    if (!isfinite(x)) return;
    char b[48];
    int n = dhio_format(x, b);
    CHECK(n > 0 && n <= 32 && (size_t)n == strlen(b));
    double y;
    int range = 0;
    CHECK(dhio_parse(b, b + n, &y, &range) == (size_t)n && !range);
    CHECK(memcmp(&x, &y, sizeof x) == 0 || (x == 0 && y == 0));
    if (dhio_parse_plain(b, b + n, &y)) CHECK(memcmp(&x, &y, sizeof x) == 0 || (x == 0 && y == 0));
    int p = 1;
    char c[48];
    for (; p <= 17; p++) {
        snprintf(c, sizeof c, "%.*e", p - 1, x);
        if (strtod(c, NULL) == x) break;
    }
    CHECK(p <= 17);
    CHECK(sig_digits(b) <= p || (!strpbrk(b, ".eE") && (size_t)n <= strlen(c)));
}

/* every token of a line: the fast path agrees with the full parser */
static void tokens(const char *s, size_t len)
{
    const char *p = s, *e = s + len;
    while (p < e) {
        while (p < e && is_sep(*p)) p++;
        const char *t = p;
        while (p < e && !is_sep(*p)) p++;
        if (t == p) break;
        double v, w;
        int range = 0;
        size_t fast = dhio_parse_plain(t, e, &v);
        if (fast && (t + fast == e || is_sep(t[fast]))) {
            CHECK(t + fast == p);
            CHECK(dhio_parse(t, p, &w, &range) == fast && !range);
            CHECK(memcmp(&v, &w, sizeof v) == 0 && isfinite(v));
        }
        if (dhio_parse(t, p, &w, &range) == (size_t)(p - t) && !range) round_trip(w);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (size_t i = 0; i + 8 <= size && i < 256; i += 8) {   /* the first 32 doubles */
        double x;
        memcpy(&x, data + i, sizeof x);
        round_trip(x);
    }
    CHECK(ftruncate(fd, 0) == 0 && pwrite(fd, data, size, 0) == (ssize_t)size);
    CHECK(lseek(fd, 0, SEEK_SET) == 0);
    /* a fresh reader on the same buffer */
    rd.start = rd.end = 0;
    rd.eof = 0;
    rd.line = 0;
    /* --deg or not, and q or q qd records, from the input's length */
    int want = (size & 2) ? 2 * m->nq : m->nq;
    for (int i = 0; i < want; i++) deg[i] = (unsigned char)(size & 1);
    const char *line;
    size_t len;
    long lines = 0;
    int st;
    while ((st = dh_read_line(&rd, &line, &len)) != DH_READ_EOF) {
        CHECK(st == DH_READ_LINE || st == DH_READ_TOOLONG);
        CHECK(rd.line == ++lines);
        if (st != DH_READ_LINE) continue;
        CHECK(len <= DH_LINE_MAX && memchr(line, '\n', len) == NULL);
        tokens(line, len);
        char msg[256] = "";
        int blank = 0;
        int got = dh_parse_record(m, line, len, rec, want, deg, &blank, msg, sizeof msg);
        if (got < 0) { CHECK(msg[0] != 0 && !blank); continue; }
        if (blank) { CHECK(got == 0); continue; }
        if (got != want) continue;
        for (int i = 0; i < want; i++) CHECK(isfinite(rec[i]));
        dh_fk(m, rec, k);
        for (int i = 0; i < 3; i++) CHECK(isfinite(k->tool.p[i]));
        for (int i = 0; i < 9; i++) CHECK(isfinite(k->tool.R[i]) && fabs(k->tool.R[i]) <= 1 + 1e-9);
        dh_jac_tool(m, k, 0, J);
        for (int i = 0; i < 6 * m->nq; i++) CHECK(isfinite(J[i]));
        CHECK(dh_rank_eval(J, m->task, DH_RANK_TOL, r) == 0);
        CHECK(r->rank >= 2 && r->rank <= r->full && r->full == 6);   /* z0 is never parallel to z1 */
        for (int i = 0; i < r->k; i++) CHECK(isfinite(r->sigma[i]) && r->sigma[i] >= 0);
    }
    return 0;
}
