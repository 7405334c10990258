/* records.h - the input side of the stream: lines from a file descriptor through one
 * fixed buffer, and a record line -> doubles (numbers or named configurations). */
#ifndef DH_RECORDS_H
#define DH_RECORDS_H

#include <stddef.h>
#include "model.h"

#define DH_LINE_MAX (1 << 20)   /* longest record line */

typedef struct {
    int fd;
    char *buf;              /* DH_LINE_MAX + chunk, allocated once */
    size_t cap, start, end;
    int eof;
    long line;              /* number of the line last returned */
} dh_reader;

enum { DH_READ_EOF = 0, DH_READ_LINE = 1, DH_READ_TOOLONG = -1, DH_READ_ERROR = -2 };

/* allocates */
int dh_reader_init(dh_reader *r, int fd);
void dh_reader_free(dh_reader *r);

/* next line without its '\n' (and '\r'); the pointer is valid until the next call.
 * a line longer than DH_LINE_MAX is skipped whole and reported as DH_READ_TOOLONG. */
int dh_read_line(dh_reader *r, const char **line, size_t *len);

/* parse a record: values separated by whitespace or commas, each a number, a constant
 * expression (pi, + - * /, parentheses: pi/2, -pi/4, 2*pi/3; plain numbers take a fast
 * path first), or the name of a configuration of m (it stands for nq values).
 * deg_mask[i] != 0 converts the value at position i from degrees: an expression is in the
 * record's unit, so pi/2 there is 1.5708 degrees.  returns the count of values (may differ
 * from want), or -1 with msg filled for a bad token (naming it).  a blank or comment line
 * returns 0 with *blank = 1.  on success msg is empty, or holds a warning (an expression
 * with pi at a degree position) that the caller prints once per stream. */
int dh_parse_record(const dh_model *m, const char *s, size_t len, double *out, int max,
                    const unsigned char *deg_mask, int *blank, char *msg, size_t msgsize);

/* 1 when a command-line argument reads as a record value (a number or an expression:
 * -1.5, -pi/2, -(1+2)), so the option parser must not take it for an option; "--..." is
 * always an option */
int dh_looks_like_value(const char *s);

/* the command-line values joined by spaces into one record line, sized to fit (a cut
 * number would read as another); *len its length.  allocates; NULL when out of memory */
char *dh_join_values(char *const *values, int n, size_t *len);

#endif
