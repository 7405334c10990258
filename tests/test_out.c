/* test_out.c - the four output formats of one small item set, byte for byte: a 2 x 2
 * matrix, a vector with a rounding-level entry, a list, a number, an infinity, an int, a
 * bool and a string that needs escaping.  two records, so csv's header comes once. */
#include "check.h"
#include "out.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const double T[4] = { 1, -0.5, 0, 2 };
static const double q[3] = { 0.1, -2, 1e-20 };
static const double lost[4] = { 0, 1, 1, 0 };

/* both records in one format, as the bytes written */
static char *render(int format)
{
    FILE *f = tmpfile();
    assert_non_null(f);
    dh_out o;
    dh_out_init(&o, fileno(f), format);
    for (int rec = 0; rec < 2; rec++) {
        const dh_item items[] = {
            { .key = "T", .kind = DH_ITEM_MATRIX, .rows = 2, .cols = 2, .v = T },
            { .key = "q", .kind = DH_ITEM_VECTOR, .cols = 3, .v = q },
            { .key = "lost", .kind = DH_ITEM_LIST, .rows = 2, .cols = 2, .v = lost },
            { .key = "w", .kind = DH_ITEM_NUMBER, .x = rec ? 0.25 : 1.5 },
            { .key = "cond", .kind = DH_ITEM_NUMBER, .x = INFINITY },
            { .key = "rank", .kind = DH_ITEM_INT, .i = 2 - rec },
            { .key = "singular", .kind = DH_ITEM_BOOL, .i = rec },
            { .key = "class", .kind = DH_ITEM_STRING, .s = "a \"b\"\tc" },
        };
        assert_int_equal(dh_out_record(&o, items, (int)(sizeof items / sizeof *items)), 0);
    }
    assert_int_equal(dh_out_flush(&o), 0);
    dh_out_free(&o);
    /* dh_out writes the descriptor, not the stream: its end is the length */
    long len = lseek(fileno(f), 0, SEEK_END);
    assert_true(len >= 0);
    char *buf = calloc((size_t)len + 1, 1);
    assert_non_null(buf);
    rewind(f);
    assert_int_equal(fread(buf, 1, (size_t)len, f), (size_t)len);
    fclose(f);
    return buf;
}

static void expect(int format, const char *want)
{
    char *got = render(format);
    assert_string_equal(got, want);
    free(got);
}

/* plain: every number of the record on one line, shortest round trip; lists and strings
 * left out, bools as 0/1 */
static void t_plain(void **st)
{
    (void)st;
    expect(DH_PLAIN,
           "1 -0.5 0 2 0.1 -2 1e-20 1.5 inf 2 0\n"
           "1 -0.5 0 2 0.1 -2 1e-20 0.25 inf 1 1\n");
}

/* csv: the same numbers, the header once (T11 for small matrices, q1 for vectors) */
static void t_csv(void **st)
{
    (void)st;
    expect(DH_CSV,
           "T11,T12,T21,T22,q1,q2,q3,w,cond,rank,singular\n"
           "1,-0.5,0,2,0.1,-2,1e-20,1.5,inf,2,0\n"
           "1,-0.5,0,2,0.1,-2,1e-20,0.25,inf,1,1\n");
}

/* json: one object a line, matrices and lists as rows, infinity as null, the string escaped */
static void t_json(void **st)
{
    (void)st;
    expect(DH_JSON,
           "{\"T\":[[1,-0.5],[0,2]],\"q\":[0.1,-2,1e-20],\"lost\":[[0,1],[1,0]],\"w\":1.5,"
           "\"cond\":null,\"rank\":2,\"singular\":false,\"class\":\"a \\\"b\\\"\\tc\"}\n"
           "{\"T\":[[1,-0.5],[0,2]],\"q\":[0.1,-2,1e-20],\"lost\":[[0,1],[1,0]],\"w\":0.25,"
           "\"cond\":null,\"rank\":1,\"singular\":true,\"class\":\"a \\\"b\\\"\\tc\"}\n");
}

/* pretty: 6 digits, right-aligned columns, 1e-20 beside 2 shows as 0, a blank line after
 * each record */
static void t_pretty(void **st)
{
    (void)st;
    static const char rec[] =
        "T =\n"
        "     1  -0.5\n"
        "     0     2\n"
        "q = 0.1   -2    0\n"
        "lost =\n"
        "  0  1\n"
        "  1  0\n"
        "w = %s\n"
        "cond = inf\n"
        "rank = %d\n"
        "singular = %s\n"
        "class = a \"b\"\tc\n"
        "\n";
    char want[512];
    int n = snprintf(want, sizeof want, rec, "1.5", 2, "false");
    snprintf(want + n, sizeof want - (size_t)n, rec, "0.25", 1, "true");
    expect(DH_PRETTY, want);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(t_plain),
        cmocka_unit_test(t_csv),
        cmocka_unit_test(t_json),
        cmocka_unit_test(t_pretty),
    };
    return cmocka_run_group_tests_name("out", tests, NULL, NULL);
}
