/* rank.h - what the Jacobian says about a configuration: singular values of the task
 * rows, rank against a relative tolerance, manipulability, condition number, the lost
 * task directions and the joint motions that leave the tool still. */
#ifndef DH_RANK_H
#define DH_RANK_H

#include "kin.h"
#include "la.h"
#include "model.h"

#define DH_RANK_TOL 1e-10   /* sigma_i counts when sigma_i > tol * sigma_max */

typedef struct {
    int nq;
    int m, k;               /* task rows, min(m, nq) */
    int rows[6];            /* the twist rows used, 0..5 */
    double *Jt;             /* (m x nq) task rows of J */
    double *sigma;          /* (k) descending */
    double *U;              /* (m x m) left singular vectors, columns */
    double *V;              /* (nq x nq) right singular vectors, columns */
    int rank, full, singular;
    double manipulability;  /* product of the k singular values */
    double condition;       /* sigma_max / sigma_min; inf when rank < full */
    int nlost, nnull;
    double *lost;           /* (nlost x m) unit task directions the tool cannot move in */
    double *null;           /* (nnull x nq) unit joint motions that leave the task still */
    dhe_ws *la;             /* Eigen's SVD storage beyond DHU_SVD_MAXN coordinates */
} dh_rank;

/* allocates */
dh_rank *dh_rank_alloc(int nq);
void dh_rank_free(dh_rank *r);

/* J is 6 x nq (rows vx vy vz wx wy wz); task is a DH_T* bit mask.  returns 0, or 1 when the
 * SVD failed (non-finite input) */
int dh_rank_eval(const double *J, int task, double tol, dh_rank *r);

/* "x y z rx ry rz" for the bits of task, into buf (>= 20 chars) */
void dh_task_name(int task, char *buf);

/* parse "x,y" / "x y" / "x,y,z,rx,ry,rz"; returns the mask or -1 */
int dh_task_parse(const char *s);

/* ---- singularity classes of six-joint arms ----
 * an arm qualifies when it has six coordinates, one chain of six moving links and link i
 * driven by q_i alone (ur5, ur10, puma560, arm6, ur5-seed, stanford). with axis i the axis
 * of joint i (z of frame i-1, standard DH) the measures below are dimensionless and vanish
 * on the singular set of their family; a family is defined only where the joints it turns
 * about are revolute (wrist 4 and 6, elbow 2 and 3, shoulder 1 and 2: the Stanford arm's
 * sliding joint 3 has no elbow, its spherical wrist the wrist family):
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
 * defined. L is dh_arm_length(m) (ik.h). */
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
