/* fuzz_robotfile.c - libFuzzer target: robot file text -> dh_load_buffer (parser and
 * compiler), then every kernel once on what compiled.  besides ASan and UBSan it checks
 * the contract of a diagnostic: a rejected file names a position inside the text and a
 * message; an accepted one gives a model whose arrays hold what they claim.
 * build and run: make fuzz (tests/fuzz/run.sh). */
#include "kin.h"
#include "model.h"
#include "rank.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(c) do { if (!(c)) __builtin_trap(); } while (0)

/* length of line `line` (1-based) of the text, -1 when there is no such line */
static long line_length(const uint8_t *d, size_t n, int line)
{
    size_t i = 0;
    for (int l = 1; l < line; l++) {
        const uint8_t *nl = memchr(d + i, '\n', n - i);
        if (!nl) return -1;
        i = (size_t)(nl - d) + 1;
    }
    const uint8_t *nl = memchr(d + i, '\n', n - i);
    return (long)((nl ? (size_t)(nl - d) : n) - i);
}

static void evaluate(const dh_model *m)
{
    CHECK(m->nq >= 1 && m->nq <= DH_MAX_Q);
    CHECK(m->nlink >= 1 && m->nlink <= DH_MAX_LINKS);
    CHECK(m->nchain >= 1 && m->nchain <= DH_MAX_CHAINS);
    CHECK(m->tool_chain >= 0 && m->tool_chain < m->nchain);
    CHECK(m->chain_first[0] == 0 && m->chain_first[m->nchain] == m->nlink);
    CHECK(m->term_first[0] == 0 && m->term_first[m->nlink] == m->nterm);
    for (int t = 0; t < m->nterm; t++) CHECK(m->term_q[t] >= 0 && m->term_q[t] < m->nq);
    for (int i = 0; i < m->nlink; i++) {
        CHECK(m->link_chain[i] >= 0 && m->link_chain[i] < m->nchain);
        CHECK(isfinite(m->link_a[i]) && isfinite(m->link_alpha[i]));
        CHECK(isfinite(m->link_d0[i]) && isfinite(m->link_theta0[i]));
        CHECK(m->mass[i] >= 0);
    }
    for (int q = 0; q < m->nq; q++) CHECK(!m->has_limit[q] || m->q_lo[q] <= m->q_hi[q]);
    CHECK(strlen(m->name) > 0 && strlen(m->name) < DH_NAME_MAX);

    dh_kin *k = dh_kin_alloc(m);
    dh_rank *r = dh_rank_alloc(m->nq);
    double *J = calloc((size_t)6 * m->nq, sizeof *J);
    double *q = calloc((size_t)m->nq, sizeof *q);
    CHECK(k && r && J && q);
    /* the zero configuration and the named ones (a few: a file may hold many) */
    for (int c = -1; c < m->nconfig && c < 4; c++) {
        if (c >= 0) memcpy(q, m->config_q + (size_t)c * m->nq, sizeof *q * m->nq);
        dh_fk(m, q, k);
        dh_jac_tool(m, k, c & 1, J);
        if (dh_rank_eval(J, m->task, DH_RANK_TOL, r) == 0) {
            CHECK(r->rank >= 0 && r->rank <= r->full);
            CHECK(r->nlost == r->full - r->rank);
        }
        CHECK(dh_config_find(m, m->config_name[c < 0 ? 0 : c]) >= 0 || m->nconfig == 0);
    }
    free(q);
    free(J);
    dh_rank_free(r);
    dh_kin_free(k);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dh_diag d;
    dh_model *m = dh_load_buffer("fuzz.dh", (const char *)data, size, &d);
    if (!m) {
        CHECK(d.msg[0] != 0);
        CHECK(strcmp(d.file, "fuzz.dh") == 0);
        CHECK(d.line >= 1 && d.col >= 1);
        long len = line_length(data, size, d.line);
        CHECK(len >= 0 || (size == 0 && d.line == 1));
        CHECK(d.col <= len + 1 || (size == 0 && d.col == 1));
        return 0;
    }
    /* every warning whole: one line each, named after the file */
    int lines = 0;
    for (const char *w = m->warnings; *w; lines++) {
        CHECK(strncmp(w, "fuzz.dh:", 8) == 0);
        const char *nl = strchr(w, '\n');
        CHECK(nl != NULL);
        w = nl + 1;
    }
    CHECK(lines == m->nwarning);
    evaluate(m);
    dh_free(m);
    return 0;
}
