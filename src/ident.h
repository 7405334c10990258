/* ident.h - dynamic identification: base parameters of the regressor, and weighted least
 * squares over records q qd qdd tau.
 *
 * contract
 *   dh_base_find and dh_ident_alloc allocate (once a run); dh_ident_add does not (one
 *   record: the regressor, its base columns, the normal equations of each joint).
 *
 * base parameters (dh_base_find): the regressor at 'samples' random states (fixed seed:
 *   q uniform in the limits, else in [-pi, pi] or [-1, 1] m; qd, qdd uniform in [-2, 2]),
 *   stacked, columns scaled to unit norm, QR with column pivoting (la.h); the columns whose
 *   pivot |R_kk| > DH_BASE_TOL |R_00| are the base columns, every other column is their
 *   combination Y_dep = Y_base K (K = R11^-1 R12, scaled back, entries below 1e-10 of
 *   their column's scale zeroed), so tau = Y_base beta with beta = pi_base + K pi_dep.
 *   a column that is zero at every state (a parameter the dynamics never see) is in no
 *   combination.
 * identification (dh_ident_*): ordinary least squares, then per-joint noise variances
 *   s_j^2 = RSS_j / (N - r / n) from its residuals, then weighted least squares with weights
 *   1 / s_j^2 (4 rounds, each s_j from the residuals of the last), each a refinement step
 *   from the ordinary solution x0 with the residuals of a second pass over the records
 *   (x = x0 + A_w^-1 Y^T W (tau - Y x0)), so the normal equations' squared condition number
 *   bounds only the correction.  covariance (Y^T W Y)^-1.  the condition number is that of
 *   the stacked base regressor with unit-norm columns (unweighted).  the normal matrices
 *   are accumulated per joint in blocks of 64 records (la.h's dhe_syrk).
 */
#ifndef DH_IDENT_H
#define DH_IDENT_H

#include "model.h"
#include "regress.h"

#define DH_BASE_TOL 1e-9
#define DH_EXCITE_COND 1e8     /* a larger condition number: too little excitation */

typedef struct {
    int p, r;               /* parameters, base parameters */
    int *col;               /* (p) base columns first (r), then the dependent ones */
    double *K;              /* (r x (p - r)) beta = pi[col[0..r)] + K pi[col[r..p)] */
} dh_base;

int dh_base_find(const dh_model *m, dh_reg *reg, int samples, dh_base *b);
void dh_base_free(dh_base *b);
/* beta (r) of parameters pi (p) */
void dh_base_of(const dh_base *b, const double *pi, double *beta);

typedef struct dh_ident dh_ident;

dh_ident *dh_ident_alloc(const dh_model *m, dh_reg *reg, const dh_base *b);
void dh_ident_free(dh_ident *id);
/* pass 1: the normal equations of one record */
void dh_ident_add(const dh_model *m, dh_ident *id, const double *q, const double *qd, const double *qdd, const double *tau);
/* ordinary solution; 0, or 1 when too little excitation (then *weak lists up to 8 base
 * parameters, by index, most invisible first, -1 ended) */
int dh_ident_solve_ols(dh_ident *id, double *cond, int weak[9]);
/* pass 2: the residual of one record at the ordinary solution */
void dh_ident_residual(const dh_model *m, dh_ident *id, const double *q, const double *qd, const double *qdd, const double *tau);
/* the weighted solution: beta (r), sigma (r), residual rms per joint (n) at beta */
int dh_ident_solve(dh_ident *id, double *beta, double *sigma, double *rms);
/* tau predicted by beta at a state, into tau (n) */
void dh_ident_predict(const dh_model *m, dh_ident *id, const double *beta, const double *q, const double *qd,
                      const double *qdd, double *tau);

/* --derive: a zero-phase low-pass, the 2nd-order butterworth (bilinear, prewarped to the
 * cut-off fc) run forwards and then backwards (4th order in magnitude, no phase), over
 * x[0], x[stride], ... (N values) in place; the ends padded by odd reflection of
 * min(N - 1, 6 ceil(fs / fc)) values, the filter started at rest on the first value.
 * wc = fc / fs in (0, 0.5).  scratch: N + 2 (N - 1) doubles */
void dh_filtfilt(double *x, long N, long stride, double wc, double *scratch);

#endif
