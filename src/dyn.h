/* dyn.h - Lagrangian dynamics: D(q), its numeric derivatives, Christoffel symbols,
 * C(q, qd), gravity phi(q), inverse and forward dynamics, fixed-step simulation.
 *
 * contract
 *   every function reads the model and writes only the workspace and the caller's
 *   arrays; dh_dyn_alloc is the only call that allocates. a workspace serves one stream
 *   at a time (it is scratch, not a cache: no result depends on an earlier call).
 *   arrays are row-major, sized by n = m->nq; q in rad / m as in the model.
 *   none of these print; failures are return values (enum dh_dyn_err).
 *
 * the equations (Spong, Robot Modeling and Control, ch. 7), 0-based indices:
 *   D(q)   = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i   (Jv_i at the com of link i,
 *            with respect to q through the coupling) + diag(G_k^2 Jm_k) unless rigid
 *   V(q)   = -sum_i m_i g . p_ci,  phi_k = dV/dq_k
 *   c_ijk  = 1/2 (dd_kj/dq_i + dd_ki/dq_j - dd_ij/dq_k),  C_kj = sum_i c_ijk qd_i
 *   tau    = D qdd + C qd + phi + f(qd),  f_k = G_k^2 B_k qd_k + |G_k| Tc_k(sign qd_k)
 *            (Tc+ when qd_k > 0, Tc- when qd_k < 0, 0 at rest; friction and motor data are
 *            motor side, as Robotics Toolbox for Python's rne; f and Jm are left out when rigid)
 *   a drive without a gear ratio has G = 1.
 *
 * numeric derivatives (dhd_*, dh_gravity, dh_christoffel): central differences
 * with one Richardson step, i.e. the 5-point stencil
 *   f'(x) ~ [8 (f(x+h) - f(x-h)) - (f(x+2h) - f(x-2h))] / (12 h),  error -h^4 f^(5)(xi) / 30
 * taken in the variable v_l of each moving link (h = 2^-10 rad when revolute; when prismatic
 * D is quadratic and V linear in it, so the plain central difference is exact and
 * h = 2^-3 max(1, |v_l|) only bounds rounding), then carried to q by the chain rule through
 * the coupling (d/dq_k = sum_l coef_lk d/dv_l, exact).  the error analysis is in dyn.c and in
 * the man page; measured errors are below 1e-11 relative to max |D|.
 *
 * tau has two paths that are tested to agree: dh_inverse_lagrange (D qdd + C qd + phi with
 * the numeric C and phi above) and dh_inverse_rnea (recursive newton-euler per chain,
 * tau_q = M^T tau_links through the coupling, exact); dh_inverse is the second.
 */
#ifndef DH_DYN_H
#define DH_DYN_H

#include <stddef.h>
#include "model.h"

typedef struct dh_dyn dh_dyn;

enum dh_dyn_err {
    DH_DYN_OK = 0,
    DH_DYN_SINGULAR = 1,    /* D(q) is not positive definite: no forward dynamics */
    DH_DYN_NONFINITE = 2,   /* an input or a result is NaN or infinite */
    DH_DYN_NODATA = 3       /* the model lacks inertial data (dh_dyn_check says what) */
};

/* 0 when the model has what dynamics needs; otherwise DH_DYN_NODATA and msg names what is
 * missing (no body lines at all, or the coordinates that move no mass, no inertia and no
 * motor inertia, so that D would be singular at every q). msg may be NULL. */
int dh_dyn_check(const dh_model *m, char *msg, size_t len);

/* allocates the workspace for m (also when m has no inertial data: check with
 * dh_dyn_check first). NULL when out of memory. */
dh_dyn *dh_dyn_alloc(const dh_model *m);
void dh_dyn_free(dh_dyn *w);

/* mass matrix D (n x n), exactly symmetric; motor inertia G^2 Jm on the diagonal unless
 * rigid. DH_DYN_NONFINITE when q or D is not finite. */
int dh_mass(const dh_model *m, const double *q, int rigid, dh_dyn *w, double *D);

/* potential energy V(q) = -sum_i m_i g . p_ci */
double dh_potential(const dh_model *m, const double *q, dh_dyn *w);

/* gravity vector phi (n) = dV/dq by the numeric scheme above */
void dh_gravity(const dh_model *m, const double *q, dh_dyn *w, double *g);

/* gravity vector phi (n) = sum_i Jv_ci^T (-m_i g), exact (for cross-checks) */
void dh_gravity_exact(const dh_model *m, const double *q, dh_dyn *w, double *g);

/* dD (n x n x n): dD[(k*n + i)*n + j] = d d_ij / d q_k, each slice exactly symmetric.
 * rigid makes no difference (motor inertia is constant); kept for symmetry of the API. */
void dhd_mass(const dh_model *m, const double *q, int rigid, dh_dyn *w, double *dD);

/* Christoffel symbols c (n^3): c[(i*n + j)*n + k] = c_ijk */
void dh_christoffel(const dh_model *m, const double *q, dh_dyn *w, double *c);

/* Coriolis / centrifugal matrix C (n x n): C[k*n + j] = sum_i c_ijk qd_i, computed as
 * 1/2 (Ddot_kj + d(D qd)_k/dq_j - d(D qd)_j/dq_k) with exact derivatives, O(n^2) */
void dh_coriolis(const dh_model *m, const double *q, const double *qd, dh_dyn *w, double *C);

/* D, C and phi at one (q, qd) from one pass over the frames: bit for bit dh_mass (its
 * return value; C and g are then unspecified on failure), dh_coriolis and dh_gravity */
int dh_dyn_terms(const dh_model *m, const double *q, const double *qd, int rigid, dh_dyn *w,
                 double *D, double *C, double *g);

/* joint friction f(qd) (n), zero for a model without drive data */
void dh_friction(const dh_model *m, const double *qd, double *f);

/* inverse dynamics tau (n) = D qdd + C qd + phi (+ f(qd) unless rigid), by dh_inverse_rnea */
void dh_inverse(const dh_model *m, const double *q, const double *qd, const double *qdd,
                int rigid, dh_dyn *w, double *tau);

/* the same tau by recursive newton-euler on each chain in base axes, exact (no derivatives);
 * motor inertia G^2 Jm qdd and friction added per coordinate unless rigid */
void dh_inverse_rnea(const dh_model *m, const double *q, const double *qd, const double *qdd,
                     int rigid, dh_dyn *w, double *tau);

/* the same tau from the Lagrangian terms: D qdd + C qd + phi with dh_coriolis and dh_gravity */
void dh_inverse_lagrange(const dh_model *m, const double *q, const double *qd, const double *qdd,
                         int rigid, dh_dyn *w, double *tau);

/* forward dynamics: solves D qdd = tau - C qd - phi (- f(qd) unless rigid) by LDLT, with
 * C qd + phi from newton-euler at qdd = 0 (exact) and D from dh_mass's sums, or from a
 * measured n on by the articulated-body algorithm (dh_forward_aba below).
 * tau may be NULL (zero). DH_DYN_SINGULAR when D is not positive definite,
 * DH_DYN_NONFINITE when the result is not finite; qdd is then unspecified. */
int dh_forward(const dh_model *m, const double *q, const double *qd, const double *tau,
               int rigid, dh_dyn *w, double *qdd);

/* dh_forward's two paths, the same contract (the tests hold them together).
 * _ldlt: D from dh_mass's sums and C qd + phi from newton-euler, then LDLT, O(n^3).
 * _aba: the articulated-body algorithm in link variables, O(n), when every coordinate drives
 *   exactly one joint (motor inertia as an armature); otherwise it is _ldlt.  its pivots take
 *   the LDLT's definiteness test.  dh_forward picks _aba from a measured n on. */
int dh_forward_ldlt(const dh_model *m, const double *q, const double *qd, const double *tau,
                    int rigid, dh_dyn *w, double *qdd);
int dh_forward_aba(const dh_model *m, const double *q, const double *qd, const double *tau,
                   int rigid, dh_dyn *w, double *qdd);

/* total energy T + V with T = 1/2 qd^T D qd (D with motor inertia unless rigid);
 * kinetic and potential may be NULL */
double dh_energy(const dh_model *m, const double *q, const double *qd, int rigid, dh_dyn *w,
                 double *kinetic, double *potential);

/* one step of the classical 4th-order Runge-Kutta method on x = (q, qd),
 * xdot = (qd, qdd(q, qd, tau)), tau (n, NULL = zero) held over the step.
 * updates q and qd in place; on failure (the code of dh_forward) both are left as they were. */
int dh_sim_step(const dh_model *m, double *q, double *qd, const double *tau, double dt,
                int rigid, dh_dyn *w);

#endif
