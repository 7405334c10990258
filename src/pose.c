/* pose.c - rpy, zyz, quaternion and axis-angle of a rotation matrix; rate matrices. */
#include "pose.h"

#include <math.h>

int dhu_rot_rpy(const double R[9], double rpy[3])
{
    /* R = [cy cp, ., .; sy cp, ., .; -sp, cp sr, cp cr] */
    double cp = hypot(R[0], R[3]);
    rpy[1] = atan2(-R[6], cp);
    if (cp < DH_ROT_SINGULAR) {
        /* Rz(yaw) Ry(+-pi/2): only yaw -+ roll is defined; roll = 0 */
        rpy[0] = 0;
        rpy[2] = atan2(-R[1], R[4]);
        return 1;
    }
    double y = atan2(R[3], R[0]), cy = cos(y), sy = sin(y);
    rpy[2] = y;
    /* roll from row 2 of Rz(-yaw) R = Ry(pitch) Rx(roll) = [0, cr, -sr]: entries that do
     * not shrink with cos pitch, so it agrees with yaw even near the lock */
    rpy[0] = atan2(sy * R[2] - cy * R[5], cy * R[4] - sy * R[1]);
    return 0;
}

int dhu_rot_zyz(const double R[9], double zyz[3])
{
    /* R = [., ., ca sb; ., ., sa sb; -sb cc, sb sc, cb] */
    double sb = hypot(R[2], R[5]);
    zyz[1] = atan2(sb, R[8]);
    double a = sb < DH_ROT_SINGULAR ? 0 : atan2(R[5], R[2]), ca = cos(a), sa = sin(a);
    zyz[0] = a;
    /* c from row 2 of Rz(-a) R = Ry(b) Rz(c) = [sc, cc, 0] (at b = 0 or pi too, a = 0) */
    zyz[2] = atan2(ca * R[3] - sa * R[0], ca * R[4] - sa * R[1]);
    return sb < DH_ROT_SINGULAR;
}

void dhu_rot_quat(const double R[9], double q[4])
{
    /* Shepperd: divide by the largest of 4w^2, 4x^2, 4y^2, 4z^2 */
    double t = R[0] + R[4] + R[8], s, w, x, y, z;
    if (t > 0) {
        s = 2 * sqrt(t + 1);
        w = s / 4; x = (R[7] - R[5]) / s; y = (R[2] - R[6]) / s; z = (R[3] - R[1]) / s;
    } else if (R[0] > R[4] && R[0] > R[8]) {
        s = 2 * sqrt(1 + R[0] - R[4] - R[8]);
        w = (R[7] - R[5]) / s; x = s / 4; y = (R[1] + R[3]) / s; z = (R[2] + R[6]) / s;
    } else if (R[4] > R[8]) {
        s = 2 * sqrt(1 + R[4] - R[0] - R[8]);
        w = (R[2] - R[6]) / s; x = (R[1] + R[3]) / s; y = s / 4; z = (R[5] + R[7]) / s;
    } else {
        s = 2 * sqrt(1 + R[8] - R[0] - R[4]);
        w = (R[3] - R[1]) / s; x = (R[2] + R[6]) / s; y = (R[5] + R[7]) / s; z = s / 4;
    }
    double n = sqrt(w * w + x * x + y * y + z * z);
    q[0] = w / n; q[1] = x / n; q[2] = y / n; q[3] = z / n;
    int big = 1;
    for (int i = 2; i < 4; i++) if (fabs(q[i]) > fabs(q[big])) big = i;
    /* q and -q are one rotation: w >= 0, and at a half turn the largest of x y z > 0 */
    if (q[0] < 0 || (q[0] == 0 && q[big] < 0))
        for (int i = 0; i < 4; i++) q[i] = -q[i];
    if (q[0] == 0) q[0] = 0;    /* no -0 */
}

void dhu_rot_axis(const double R[9], double axis[4])
{
    double q[4];
    dhu_rot_quat(R, q);
    double s = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(s > 0)) { axis[0] = 0; axis[1] = 0; axis[2] = 1; axis[3] = 0; return; }
    for (int i = 0; i < 3; i++) axis[i] = q[i + 1] / s;
    /* w >= 0 puts the angle in [0, pi] */
    axis[3] = 2 * atan2(s, q[0]);
}

int dhu_rate_rpy(const double rpy[3], double E[9])
{
    /* w = B rpy_dot, B = [cy cp, -sy, 0; sy cp, cy, 0; -sp, 0, 1], det B = cos pitch */
    double cp = cos(rpy[1]), sp = sin(rpy[1]), cy = cos(rpy[2]), sy = sin(rpy[2]);
    if (fabs(cp) < DH_ROT_SINGULAR) return 1;
    E[0] = cy / cp;      E[1] = sy / cp;      E[2] = 0;
    E[3] = -sy;          E[4] = cy;           E[5] = 0;
    E[6] = sp * cy / cp; E[7] = sp * sy / cp; E[8] = 1;
    return 0;
}

int dhu_rate_zyz(const double zyz[3], double E[9])
{
    /* w = B zyz_dot, B = [0, -sa, ca sb; 0, ca, sa sb; 1, 0, cb], det B = -sin b */
    double sa = sin(zyz[0]), ca = cos(zyz[0]), sb = sin(zyz[1]), cb = cos(zyz[1]);
    if (fabs(sb) < DH_ROT_SINGULAR) return 1;
    E[0] = -cb * ca / sb; E[1] = -cb * sa / sb; E[2] = 1;
    E[3] = -sa;           E[4] = ca;            E[5] = 0;
    E[6] = ca / sb;       E[7] = sa / sb;       E[8] = 0;
    return 0;
}

const char *dh_rot_key(int form)
{
    static const char *keys[] = { "", "rpy", "zyz", "quat", "axis" };
    return form > 0 && form <= DH_ROT_AXIS ? keys[form] : "";
}

int dh_rot_size(int form) { return form == DH_ROT_QUAT || form == DH_ROT_AXIS ? 4 : 3; }
