/* model.h - the compiled robot: immutable after dh_load, read by every kernel.
 *
 * naming (written once, used everywhere):
 *   dh_   model + workspace functions        dhu_  pure math on small arrays
 *   dhd_  numeric derivatives                dhe_  the Eigen shim (la.h)
 *   dhl_  LCM                                dhio_ number parsing / formatting
 * units inside the model are SI and radians, whatever the file declared.
 */
#ifndef DH_MODEL_H
#define DH_MODEL_H

#include <stddef.h>

#define DH_MAX_Q      128   /* generalized coordinates */
#define DH_MAX_LINKS  1024
#define DH_MAX_CHAINS 16
#define DH_NAME_MAX   64

enum dh_convention { DH_STANDARD = 0, DH_MODIFIED = 1 };
enum dh_joint { DH_FIXED = 0, DH_REVOLUTE = 1, DH_PRISMATIC = 2 };

/* task rows of the twist, as bits */
enum { DH_TX = 1, DH_TY = 2, DH_TZ = 4, DH_RX = 8, DH_RY = 16, DH_RZ = 32, DH_TASK_ALL = 63 };

/* a rigid transform: rotation row-major, then translation */
typedef struct { double R[9]; double p[3]; } dh_frame;

/* status of any fallible call; the diagnostic says where and why */
typedef enum { DH_OK = 0, DH_EFILE = 3, DH_ESYS = 2 } dh_status;

typedef struct {
    char file[256];
    int line, col;          /* 0 when not applicable */
    char msg[256];
} dh_diag;

typedef struct dh_model {
    char name[DH_NAME_MAX];
    char tool_name[DH_NAME_MAX];
    int convention;         /* enum dh_convention */
    int angles_deg;         /* the file's unit for angle constants (info only) */
    int nq;                 /* generalized coordinates */
    int nlink;              /* links over all chains */
    int nchain;
    int tool_chain;         /* chain whose last link carries the tool */
    int task;               /* DH_T* bits */
    int ntask;              /* number of set bits in task */
    double gravity[3];
    dh_frame base, tool;

    /* chains: links chain_first[c] .. chain_first[c+1]-1, contiguous in file order */
    char chain_name[DH_MAX_CHAINS][DH_NAME_MAX];
    int chain_first[DH_MAX_CHAINS + 1];

    /* links (nlink x 1); theta0/d0 are the constant parts */
    int *link_type;         /* enum dh_joint */
    int *link_chain;
    double *link_a, *link_alpha, *link_d0, *link_theta0;
    /* joint variable of link i: v_i = sum_t coef[t] * q[qidx[t]], t in [term_first[i], term_first[i+1]) */
    int *term_first;        /* (nlink+1) */
    int *term_q;            /* (nterm) */
    double *term_coef;      /* (nterm) */
    int nterm;

    /* coordinates (nq x 1) */
    int *q_revolute;        /* 1 when q drives revolute joints (angle), 0 when prismatic */
    int *has_limit;
    double *q_lo, *q_hi;    /* radians / metres */

    /* named configurations: config_q is (nconfig x nq), radians / metres */
    int nconfig;
    char (*config_name)[DH_NAME_MAX];
    double *config_q;

    /* inertial data (nlink x ...), link frame; zero where absent */
    int has_dynamics;       /* at least one body line */
    int *has_body;
    double *mass;           /* (nlink) */
    double *com;            /* (nlink x 3) */
    double *inertia;        /* (nlink x 9) full tensor about the com, row-major */

    /* drives (nq x 1); zero where absent */
    int has_drive_data;
    double *drive_jm, *drive_g, *drive_b, *drive_tcp, *drive_tcn;
    int *has_drive;

    /* provenance */
    char *source;           /* lines joined by '\n', may be empty */
    char *notes;

    void *block_;           /* the one allocation behind the arrays */
} dh_model;

/* parse and compile a robot file; NULL on failure with *diag filled.
 * warnings (valid file, doubtful data) are written to warn (may be NULL) one per line,
 * each "file:line:col: warning: msg".  allocates. */
dh_model *dh_load(const char *path, dh_diag *diag, char *warn, size_t warnsize);

/* same from a memory buffer; name is used in diagnostics. allocates. */
dh_model *dh_load_buffer(const char *name, const char *text, size_t len,
                         dh_diag *diag, char *warn, size_t warnsize);

void dh_free(dh_model *m);

/* index of a named configuration, or -1 */
int dh_config_find(const dh_model *m, const char *name);

/* joint variable values of every link (nlink) from q (nq) */
void dh_link_vars(const dh_model *m, const double *q, double *v);

#endif
