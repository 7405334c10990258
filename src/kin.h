/* kin.h - forward kinematics and geometric Jacobians.
 * every function reads the model and writes only the workspace or caller arrays;
 * no allocation after dh_kin_alloc.
 */
#ifndef DH_KIN_H
#define DH_KIN_H

#include "model.h"

typedef struct {
    int nlink;
    double *v;              /* (nlink) joint variable per link */
    dh_frame *frame;        /* (nlink) T_0^i, base transform included */
    dh_frame tool;          /* T_0^tool */
    double *jl;             /* (6 x nlink) scratch: link-joint Jacobian, row-major */
    double *csa;            /* (nlink x 2) cos, sin of alpha of each link of the model the
                             * workspace was allocated for (a workspace serves that model only) */
    double *cst;            /* (nlink x 2) scratch: cos, sin of theta at the last dh_fk */
    double *csb;            /* (nlink x 2) cos, sin of beta of each link (1, 0 for a DH link) */
} dh_kin;

/* allocates */
dh_kin *dh_kin_alloc(const dh_model *m);
void dh_kin_free(dh_kin *k);

/* all link frames and the tool frame at q */
void dh_fk(const dh_model *m, const double *q, dh_kin *k);

/* geometric Jacobian (6 x nq, row-major, rows vx vy vz wx wy wz, base axes) of the point p
 * (base coordinates) rigidly attached to link `link` (0-based), with respect to q
 * (chain rule through the coupling). needs dh_fk first. */
void dh_jac_point(const dh_model *m, dh_kin *k, int link, const double p[3], double *J);

/* Jacobian at the tool origin; tool_axes != 0 expresses both halves in tool axes */
void dh_jac_tool(const dh_model *m, dh_kin *k, int tool_axes, double *J);

/* last link of the tool chain (0-based) */
int dh_tool_link(const dh_model *m);

/* the frame that carries the axis of link l's joint (z its direction, its origin a point on
 * it): the frame before the link in standard DH (-1: the base, for a chain's first link),
 * the link's own in modified DH */
static inline int dh_axis_frame(const dh_model *m, int l)
{
    if (m->convention == DH_MODIFIED) return l;
    return l == m->chain_first[m->link_chain[l]] ? -1 : l - 1;
}

/* that frame at the last dh_fk */
static inline const dh_frame *dh_axis(const dh_model *m, const dh_kin *k, int l)
{
    int f = dh_axis_frame(m, l);
    return f < 0 ? &m->base : &k->frame[f];
}

/* frame helpers */
void dhu_frame_identity(dh_frame *f);
void dhu_frame_mul(const dh_frame *a, const dh_frame *b, dh_frame *out);
void dhu_frame_to44(const dh_frame *f, double T[16]);
/* one DH link transform */
void dhu_dh(int convention, double a, double alpha, double d, double theta, dh_frame *out);
/* one Hayati link transform: Rz(theta) Tx(a) Rx(alpha) Ry(beta) (standard) or
 * Rx(alpha) Tx(a) Ry(beta) Rz(theta) (modified); beta = 0 is the DH link with d = 0 */
void dhu_hayati(int convention, double a, double alpha, double beta, double theta, dh_frame *out);

#endif
