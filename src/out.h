/* out.h - output records in pretty, plain, csv or json.
 * a record is a list of items (or, for info, text); it is composed whole in a buffer
 * after the whole records before it, and the buffer goes to the file descriptor with
 * write(2) only at a record's end (when it holds DH_OUT_CHUNK bytes, or after every
 * record when unbuffered), so a reader never sees half a record, and a stop (signal,
 * full disk) loses none that were finished.  the buffer grows only until it has held
 * the largest batch once. */
#ifndef DH_OUT_H
#define DH_OUT_H

#include <signal.h>
#include <stddef.h>

enum dh_format { DH_PRETTY, DH_PLAIN, DH_CSV, DH_JSON };

enum dh_item_kind {
    DH_ITEM_MATRIX,     /* rows x cols doubles, row-major */
    DH_ITEM_VECTOR,     /* cols doubles */
    DH_ITEM_LIST,       /* rows vectors of cols doubles (json: list of lists; plain/csv: skipped) */
    DH_ITEM_MATRICES,   /* rows matrices of 4 x 4 (json: list; plain/csv: flattened) */
    DH_ITEM_CUBE,       /* c[i][j][k], rows^3 (json: nested; plain/csv: flattened, csv names
                         * s_i_j_k 1-based; pretty: per k the matrix [c_ijk]_ij named s_ijk;
                         * s the symbol's name, NULL: key) */
    DH_ITEM_NUMBER,
    DH_ITEM_INT,
    DH_ITEM_BOOL,
    DH_ITEM_STRING,     /* json and pretty only */
    DH_ITEM_STRINGS     /* rows strings at ss (json: a list; pretty: one a line; plain, csv: none) */
};

typedef struct {
    const char *key;
    int kind;
    int rows, cols;
    const double *v;
    double x;
    long i;
    const char *s;
    const char *const *ss;  /* DH_ITEM_STRINGS */
} dh_item;

/* how many numbers an item holds (a list's too; a string none) */
size_t dh_item_size(const dh_item *it);

#define DH_OUT_CHUNK (1 << 16)

/* what a call returns: 0, or why it failed (errno says more for DH_OUT_WRITE);
 * DH_OUT_STOPPED: a signal (SIGINT, SIGTERM) ended a write that was blocked (a reader
 * that does not read), and what was not written is dropped */
enum { DH_OUT_OK = 0, DH_OUT_NOMEM = -1, DH_OUT_WRITE = -2, DH_OUT_STOPPED = -3 };

typedef struct {
    int format;
    int fd;
    int unbuffered;     /* write after every record */
    int header_done;    /* csv: header printed */
    char *buf;
    size_t len, cap;
    size_t done;        /* bytes of whole records in buf; a record in the making follows */
    size_t *ends;       /* ends of the whole records in buf (to truncate a regular file) */
    size_t nends, capends;
    int failed;         /* a write failed: nothing more is written */
    const volatile sig_atomic_t *stop;  /* nonzero: a stop was asked for */
} dh_out;

void dh_out_init(dh_out *o, int fd, int format);
void dh_out_free(dh_out *o);

/* compose one record (csv: the header first, once) and end it */
int dh_out_record(dh_out *o, const dh_item *items, int n);
/* --echo: the input items, then the answer's, as one record.  plain and csv: the input's
 * numbers first (csv columns q1.. qd1..); json: {"in":{"q":[..],"qd":[..]}, then the
 * answer's keys}; pretty: the input items, then the answer's */
int dh_out_record_echo(dh_out *o, const dh_item *in, int nin, const dh_item *items, int n);

/* text of a record in the making (info): raw, printf-like, a json string (escaped), a
 * number (json: null when not finite); then end it */
int dh_out_text(dh_out *o, const char *s);
int dh_out_bytes(dh_out *o, const char *s, size_t n);
int dh_out_printf(dh_out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
int dh_out_json_string(dh_out *o, const char *s);
int dh_out_number(dh_out *o, double x);
int dh_out_end_record(dh_out *o);
/* drop the record in the making (it failed) */
void dh_out_drop_record(dh_out *o);

/* write every whole record; on a failed write to a regular file, cut the file back to
 * the last whole record written.  DH_OUT_WRITE with errno set on failure */
int dh_out_flush(dh_out *o);

#endif
