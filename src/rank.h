/* rank.h - what the Jacobian says about a configuration: singular values of the task
 * rows, rank against a relative tolerance, manipulability, condition number, the lost
 * task directions and the joint motions that leave the tool still. */
#ifndef DH_RANK_H
#define DH_RANK_H

#include "la.h"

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
    double condition;       /* sigma_max / sigma_min; inf when sigma_min = 0 */
    int nlost, nnull;
    double *lost;           /* (nlost x m) unit task directions the tool cannot move in */
    double *null;           /* (nnull x nq) unit joint motions that leave the task still */
    dhe_ws *la;             /* the SVD's storage beyond DHE_SMALL coordinates */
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

#endif
