/* pose.h - orientation forms of a rotation matrix (fk --rot) and the rate matrices of
 * the analytic Jacobian (jac --analytic).  pure math on small arrays, no model.
 *
 * conventions (dhsolve(1), fk --rot), R row-major:
 *   rpy  (roll, pitch, yaw): R = Rz(yaw) Ry(pitch) Rx(roll), as in ROS and URDF;
 *        roll, yaw in [-pi, pi], pitch in [-pi/2, pi/2].  gimbal lock (cos pitch below
 *        DH_ROT_SINGULAR): roll = 0 and yaw carries the turn about z.
 *   zyz  (a, b, c): R = Rz(a) Ry(b) Rz(c); b in [0, pi], a, c in [-pi, pi].  b = 0 or pi
 *        (sin b below DH_ROT_SINGULAR): a = 0 and c carries the turn.
 *   quat (w, x, y, z): unit, w >= 0; at a half turn (w = 0) the largest of |x|, |y|, |z|
 *        is positive.
 *   axis (x, y, z, angle): angle in [0, pi], the axis of quat; angle 0: axis (0, 0, 1).
 */
#ifndef DH_POSE_H
#define DH_POSE_H

enum dh_rot { DH_ROT_NONE, DH_ROT_RPY, DH_ROT_ZYZ, DH_ROT_QUAT, DH_ROT_AXIS };

/* below this, cos pitch (rpy) or sin b (zyz) is a singularity of the angles */
#define DH_ROT_SINGULAR 1e-12

/* the angles of R; each returns 1 at its singularity (the documented choice taken) */
int dhu_rot_rpy(const double R[9], double rpy[3]);
int dhu_rot_zyz(const double R[9], double zyz[3]);
void dhu_rot_quat(const double R[9], double q[4]);
void dhu_rot_axis(const double R[9], double axis[4]);

/* E (3 x 3, row-major) with phi_dot = E w for the angular velocity w (base axes) at the
 * angles phi: E = B(phi)^-1 for w = B(phi) phi_dot.  returns 1 where B is singular
 * (E untouched) */
int dhu_rate_rpy(const double rpy[3], double E[9]);
int dhu_rate_zyz(const double zyz[3], double E[9]);

/* the form's json key ("rpy", ...), and its count of values (3 or 4) */
const char *dh_rot_key(int form);
int dh_rot_size(int form);

#endif
