/* observe.h - the generalized momentum observer (De Luca and Mattone, 2003):
 *   r = K (p(t) - p(0) - int_0^t (tau - f(qd) + C^T qd - phi + r) ds),   p = D(q) qd
 * whose residual r follows an external joint torque tau_ext through the first-order lag
 * dr/dt = K (tau_ext - r), per joint, without the accelerations.  friction f and the motor
 * inertia in D are those of dh_inverse (left out when rigid).
 *
 * discrete form over records at t_0 < t_1 < ...: the integral by the trapezoidal rule, r in
 * it taken implicitly (stable for any K dt):
 *   E   = p_k - p_0 - S_(k-1) - dt/2 (b_(k-1) + b_k) - dt/2 r_(k-1),   b = tau - f + C^T qd - phi
 *   r_k = K E / (1 + K dt / 2),   S_k = S_(k-1) + dt/2 (b_(k-1) + b_k + r_(k-1) + r_k)
 * r_0 = 0.  dh_observe_alloc allocates; dh_observe_step does not.
 */
#ifndef DH_OBSERVE_H
#define DH_OBSERVE_H

#include "model.h"

typedef struct dh_observe dh_observe;

/* gain (n) per joint, 1/s; NULL when out of memory */
dh_observe *dh_observe_alloc(const dh_model *m, const double *gain, int rigid);
void dh_observe_free(dh_observe *o);

/* one record: r (n); 0, or 1 when t does not increase, 2 when a value is not finite */
int dh_observe_step(const dh_model *m, dh_observe *o, double t, const double *q, const double *qd,
                    const double *tau, double *r);

#endif
