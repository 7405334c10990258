/* out.h - one output record in pretty, plain, csv or json.
 * a record is a list of items; it is composed whole in a buffer, then written with one
 * fwrite, so a reader never sees half a record.  the buffer grows only until it has held
 * the largest record once. */
#ifndef DH_OUT_H
#define DH_OUT_H

#include <stddef.h>
#include <stdio.h>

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
    DH_ITEM_STRING      /* json and pretty only */
};

typedef struct {
    const char *key;
    int kind;
    int rows, cols;
    const double *v;
    double x;
    long i;
    const char *s;
} dh_item;

typedef struct {
    int format;
    int header_done;    /* csv: header printed */
    char *buf;
    size_t len, cap;
    FILE *f;
} dh_out;

void dh_out_init(dh_out *o, FILE *f, int format);
void dh_out_free(dh_out *o);

/* compose and write one record (csv: the header first, once); returns 0, or -1 on a
 * write error (errno set) or when out of memory */
int dh_out_record(dh_out *o, const dh_item *items, int n);

/* append raw text to the record buffer / write the buffer */
int dh_out_text(dh_out *o, const char *s);
int dh_out_flush_record(dh_out *o);

#endif
