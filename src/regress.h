/* regress.h - the inverse-dynamics regressor: tau = Y(q, qd, qdd) pi, linear in the
 * inertial and drive parameters pi.
 *
 * contract
 *   dh_reg_alloc lays the parameters out once for a model (the only call that allocates);
 *   dh_regressor writes Y (n x p, row-major) from the model and the workspace only.
 *   tau = Y pi equals dh_inverse's tau (newton-euler) to rounding, for the file's own pi
 *   (dh_reg_params), coupled coordinates and several chains included.
 *
 * parameters, in this order
 *   per moving link i (a link after the first joint of its chain; 1-based as in body
 *   lines), in link frame i:  m_i  mx_i my_i mz_i (= m c, c the centre of mass)  Ixx_i Iyy_i
 *   Izz_i Ixy_i Ixz_i Iyz_i, the entries of the inertia tensor about the frame's origin
 *   (I_O = I_c + m (|c|^2 1 - c c^T), the tensor entries as body lines write them);
 *   then per drive line of coordinate k, unless rigid:  Jm_k = G^2 Jm (reflected motor
 *   inertia, column qdd_k), fv_k = G^2 B (viscous, column qd_k), fc_k = |G| (Tc+ - Tc-) / 2
 *   (Coulomb, column sign qd_k), fo_k = |G| (Tc+ + Tc-) / 2 (Coulomb asymmetry, column 1
 *   when qd_k != 0, else 0; files such as the Puma 560's have Tc- != -Tc+).
 *
 * the pass: velocities and accelerations of every link frame outwards (newton-euler, the
 * base accelerating by -g), each in its link frame; the wrench of each parameter at the
 * frame origin, linear in it:
 *   f = m a + alpha x h + w x (w x h),   n_O = I_O alpha + w x (I_O w) + h x a,   h = m c
 * and each joint's torque the projection of the wrenches of the links it moves (its axis
 * against the moment about its point, or the force for a slide), carried to q through
 * the coupling, tau_q = M^T tau_v.
 */
#ifndef DH_REGRESS_H
#define DH_REGRESS_H

#include "model.h"

typedef struct dh_reg dh_reg;

#define DH_PARAM_NAME 16

/* NULL when out of memory */
dh_reg *dh_reg_alloc(const dh_model *m, int rigid);
void dh_reg_free(dh_reg *r);

/* number of parameters p */
int dh_reg_count(const dh_reg *r);
/* name of parameter k ("m_3", "Ixy_2", "fv_1") */
const char *dh_reg_name(const dh_reg *r, int k);
/* link (0-based) of body parameter k, or -1 for a drive parameter; kind: its offset in
 * the group (0..9 body, 0..3 drive) */
int dh_reg_link(const dh_reg *r, int k, int *kind);

/* the file's own parameters pi (p) */
void dh_reg_params(const dh_model *m, const dh_reg *r, double *pi);

/* Y (n x p, row-major) at (q, qd, qdd) */
void dh_regressor(const dh_model *m, dh_reg *r, const double *q, const double *qd, const double *qdd, double *Y);

#endif
