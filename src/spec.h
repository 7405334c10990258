/* spec.h - a parsed robot file, private to the loader: robotfile.c turns text into a spec
 * (every value keeps its line and column), model.c checks it and lays out the dh_model. */
#ifndef DH_SPEC_H
#define DH_SPEC_H

#include "model.h"

#define DHS_MAX_TERMS 8      /* joint variables in one expression */
#define DHS_MAX_OPS 16       /* elementary ops in one transform */

/* an affine form c + sum a[t] q[idx[t]]; pi is the power of pi in it (pi/2: 1, 180/pi: -1,
 * the largest over a sum), so an angle written in radians can be told in a degree file */
typedef struct {
    double c;
    int nt;
    int q[DHS_MAX_TERMS];
    double a[DHS_MAX_TERMS];
    int pi;
} dhs_lin;

/* src: the field's text (into the file's buffer, valid while loading; NULL when none) */
typedef struct { dhs_lin v; int line, col; const char *src; int srclen; } dhs_field;

typedef struct { int op; dhs_field x; } dhs_xop;   /* op: 0..2 translate x y z, 3..5 rotate x y z */
typedef struct { int n; dhs_xop op[DHS_MAX_OPS]; int line, col; } dhs_xform;

/* f: d a alpha theta; a Hayati link (hayati 1) holds beta in f[0], its d is 0 */
typedef struct { dhs_field f[4]; int chain; int line; int hayati; } dhs_link;
/* v: mass, com x y z, then Ixx Iyy Izz Ixy Ixz Iyz (nv 10) or nothing (nv 4) */
typedef struct { dhs_field link; int nv, planar; dhs_field v[10]; int line, col; } dhs_body;
typedef struct { int q; dhs_field lo, hi; int line, col; } dhs_limit;
/* a configuration's values are constants: kept small, for files of many of them */
typedef struct { double c; int pi, col; } dhs_value;
typedef struct { char name[DH_NAME_MAX]; int nv, first; int line, col; } dhs_config;  /* values cval[first..] */
typedef struct { int q; int set[5]; dhs_field v[5]; int line, col; } dhs_drive;  /* jm g b tc+ tc- */
typedef struct { char name[DH_NAME_MAX]; double v; int pi; } dhs_param;

/* names -> index into an array of structs whose first member is the name; open addressing
 * (a slot: the name's hash and index + 1, 0 when empty), grown at half load, per load */
typedef struct { unsigned hash; int i; } dhs_slot;
typedef struct { dhs_slot *slot; size_t cap, n; } dhs_names;

enum { DHS_FORMAT, DHS_ROBOT, DHS_CONV, DHS_ANGLES, DHS_GRAVITY, DHS_BASE, DHS_TOOL, DHS_TASK, DHS_NONCE };

typedef struct {
    const char *file;
    dh_diag *diag;
    char *warnings; size_t nwarn, capwarn;   /* warnings so far, one a line */
    int nwarning, warn_oom;                  /* warn_oom: one was lost, so the load fails */

    int seen_line[DHS_NONCE];  /* line of the once-only directives, 0 = unseen */
    int ndirective;            /* directives so far ('format' must come first) */
    char robot[DH_NAME_MAX];
    int convention, angles_deg;
    dhs_field gravity[3];
    dhs_xform base, tool;
    char tool_name[DH_NAME_MAX];
    int tool_chain;
    int task, task_line, task_col;

    int nchain;
    char chain_name[DH_MAX_CHAINS][DH_NAME_MAX];
    int chain_line[DH_MAX_CHAINS], chain_col[DH_MAX_CHAINS];

    dhs_link *link; int nlink, caplink;
    dhs_body *body; int nbody, capbody;
    dhs_limit *limit; int nlimit, caplimit;
    dhs_config *config; int nconfig, capconfig;
    dhs_value *cval; int ncval, capcval;
    dhs_drive *drive; int ndrive, capdrive;
    dhs_param *param; int nparam, capparam;
    dhs_names param_names, config_names;
    char *source; size_t nsource, capsource;
    char *notes; size_t nnotes, capnotes;
} dhs_spec;

/* fill the diagnostic; returns -1 */
int dhs_fail(dhs_spec *s, int line, int col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
/* add "file:line:col: warning: msg" to the spec's warnings; allocates */
void dhs_warn(dhs_spec *s, int line, int col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* index of name in names (base: the array, stride: its element size), or -1 */
int dhs_names_find(const dhs_names *t, const void *base, size_t stride, const char *name);
/* add index i (whose name is at base + i * stride) unless its name is there: returns i when
 * added, the index holding the name when not, -1 when out of memory.  allocates. */
int dhs_names_add(dhs_names *t, const void *base, size_t stride, int i);

/* check the spec and lay out the model (model.c); NULL with the diagnostic filled.  allocates. */
dh_model *dhs_compile(dhs_spec *s);

#endif
