/* ik.h - inverse kinematics and the singularity classes of six-joint arms.
 *
 * contract
 *   dh_ik_alloc is the only call that allocates; one workspace serves one stream.
 *   the functions read the model, write the workspace and the caller's arrays, never print.
 *   every solve starts the random generator afresh from opts.seed, so an answer depends on
 *   the target, the seed q and the options only, never on the records before it.
 *
 * the solver: Levenberg-Marquardt (damped least squares) on the pose error
 *   e = (p_target - p(q), log(R_target R(q)^T))   (metres, radians; base axes)
 * restricted to the task rows; step dq = J^T (J J^T + lambda I)^-1 e (or the n x n form when
 * the task has more rows than joints); lambda falls by 10 after a step that lowers |e| and
 * rises by 10 after one that does not. steps are clamped to the joint limits; a joint at a
 * limit that the step pushes outward is frozen for that step (an active set), so the others
 * move along the boundary. a start ends when |e| <= tol (success), after max_iter
 * iterations, or when it stalls (lambda beyond reach, or |e| stops falling: a local minimum,
 * a joint limit, or a singular configuration at the edge of the workspace).
 * starts, in order: the seed q (if any), the robot's named configurations in file order,
 * then `restarts` uniform random configurations inside the limits (unlimited revolute
 * coordinates in [-pi, pi], unlimited prismatic ones in [-1, 1] m).
 * the first start that succeeds wins; otherwise the best one (least residual) is returned.
 */
#ifndef DH_IK_H
#define DH_IK_H

#include "kin.h"
#include "model.h"

#define DH_IK_TOL       1e-10   /* residual (norm of e over the task rows) */
#define DH_IK_ITER      200     /* iterations per start */
#define DH_IK_RESTARTS  50      /* random starts */

typedef struct {
    int task;               /* DH_T* rows of e that count */
    int max_iter;           /* per start */
    int restarts;           /* random starts after the seed and the named configurations */
    int configs;            /* try the named configurations (1) or not (0) */
    double tol;
    unsigned long long seed;
} dh_ik_opts;

typedef struct {
    int ok;                 /* residual <= tol */
    int iterations;         /* over every start tried */
    int starts;             /* starts tried */
    double residual;        /* norm of e over the task rows at the returned q */
    double sigma_ratio;     /* sigma_min / sigma_max of the task Jacobian at the returned q */
} dh_ik_result;

typedef struct dh_ik dh_ik;

/* allocates */
dh_ik *dh_ik_alloc(const dh_model *m);
void dh_ik_free(dh_ik *w);

/* default options for m: the task rows dh_ik_task(m, 0), DH_IK_* numbers, seed 1 */
void dh_ik_defaults(const dh_model *m, dh_ik_opts *o);

/* the task rows ik uses: `task` when nonzero; else the robot file's task line when it is
 * not all six rows; else x y z for arms with fewer than six coordinates; else all six */
int dh_ik_task(const dh_model *m, int task);

/* q (nq) that puts the tool at target, starting from seed (nq, may be NULL).
 * revolute coordinates that are free to turn are returned in (-pi, pi] when that stays
 * inside their limits. returns res->ok. */
int dh_ik_solve(const dh_model *m, const dh_frame *target, const double *seed,
                const dh_ik_opts *o, dh_ik *w, double *q, dh_ik_result *res);

/* pose error e (6) of the tool of k (after dh_fk) against target: position, rotation vector */
void dhu_pose_error(const dh_frame *target, const dh_frame *f, double e[6]);

/* A (n x n, symmetric positive definite) x = b by Cholesky, in place: A is overwritten by
 * its factor, b by x. returns 1 when A is not positive definite (ik.c; calib.c uses it too) */
int dhu_chol_solve(int n, double *A, double *b);

/* rotation vector (axis * angle, angle in [0, pi]) of the rotation matrix R (row-major) */
void dhu_rot_log(const double R[9], double w[3]);

/* rotation matrix (row-major) of the unit quaternion w x y z; returns 1 when |quat| = 0 */
int dhu_quat_to_rot(const double quat[4], double R[9]);

/* a small random generator (splitmix64): a state, and a double in [0, 1) */
double dhu_rand(unsigned long long *state);

/* a length scale of the arm: the sum of |a| and |d| over the links, and the tool offset */
double dh_arm_length(const dh_model *m);

/* ---- singularity classes of six-joint arms ----
 * an arm qualifies when it has six revolute coordinates, one chain of six links and link i
 * driven by q_i alone (ur5, ur10, puma560, arm6, ur5-seed). with axis i the axis of joint
 * i (z of frame i-1, standard DH) the measures below are dimensionless and vanish on the
 * singular set of their family:
 *   wrist     |z4 x z6|: the axes of joints 4 and 6 are parallel (the wrist loses a turn);
 *   elbow     axes 2 and 3 parallel; E = the point of axis 4 nearest axis 5 (the wrist
 *             centre of a spherical wrist; a point of axis 4 on a UR arm): the sine of the
 *             angle at axis 3 between axis 2 and E, seen along axis 2 (arm stretched or
 *             folded); not defined when axes 2 and 3 are not parallel;
 *   shoulder  W = the point of axis 6 nearest axis 5 (the wrist centre; on a UR arm the
 *             point where axes 5 and 6 meet): its distance from the plane through axis 1
 *             parallel to axis 2, over the arm length (W above the shoulder).
 * for the UR5 these are |s5|, |s3| and |a2 c2 + a3 c23 + d5 s234| / L, the factors of
 * det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234); for the Puma 560 |s5|,
 * |d4 c3 - a3 s3| / sqrt(a3^2 + d4^2) and |a2 c2 + a3 c23 + d4 s23| / L. */
enum { DH_SING_WRIST = 1, DH_SING_ELBOW = 2, DH_SING_SHOULDER = 4, DH_SING_OTHER = 8 };

/* 1 when m qualifies */
int dh_sing_applies(const dh_model *m);

/* the measures wrist, elbow, shoulder at the frames of k (after dh_fk); NAN where not
 * defined. L is dh_arm_length(m). */
void dh_sing_measures(const dh_model *m, const dh_kin *k, double L, double meas[3]);

/* the class bits of a configuration already known to be singular, with corank = full - rank
 * singular values at or below the tolerance: the corank families of least measure, and
 * any other whose measure vanishes too (<= DH_SING_ZERO); families of measure DH_SING_NEAR
 * or more are never named, and a configuration with none below it is DH_SING_OTHER */
#define DH_SING_NEAR 0.2
#define DH_SING_ZERO 1e-9
int dh_sing_class(const double meas[3], int corank);

/* "wrist", "elbow+wrist", "other", "none" ... for the bits */
const char *dh_sing_name(int bits);

#endif
