/* urdf_out.h - a compiled robot as URDF text (plain C: the writer needs no XML library).
 *
 * the URDF tree: root link "world", fixed joint "base_joint" (the file's base) to "link0"
 * (DH frame 0), one URDF link "linkI" per DH link I, the tool link last.  link I's URDF
 * frame is T_0^{I-1} P_I M(v_I) where the DH transform is A_I = P_I M(v_I) S_I and M is
 * Rz (revolute) or Tz (prismatic): standard DH has P = I, S = Rz(theta0) Tz(d0) Tx(a)
 * Rx(alpha); modified has P = Rx(alpha) Tx(a) Rz(theta0) Tz(d0), S = I.  so every joint
 * turns or slides on its URDF frame's z, and a joint's origin is S_{I-1} P_I.  the
 * first link that a coordinate qK moves (by q or -q) is the joint "qK"; every other link
 * it moves (by c q) is a <mimic> of it (multiplier c, offset 0: constant parts are in the
 * origins).  bodies are re-expressed in the URDF link frames (origin at the centre of
 * mass, the URDF frame's axes). */
#ifndef DH_URDF_OUT_H
#define DH_URDF_OUT_H

#include "model.h"
#include "out.h"

enum { DH_URDF_OK = 0, DH_URDF_NOMEM = -1, DH_URDF_REFUSED = 1 };

typedef struct {
    int link;               /* refused: the 0-based link URDF cannot express */
    char msg[256];          /* refused: why */
    char *dropped;          /* tree: what it dropped, one line each, "" when nothing; allocates */
} dh_urdf_report;

/* the URDF of m into o (one record).  tree: links whose joint couples several coordinates
 * become independent joints and the report lists them, instead of a refusal.
 * DH_URDF_REFUSED with r->link and r->msg when URDF cannot express m; the caller frees
 * r->dropped.  allocates */
int dh_urdf_write(const dh_model *m, int tree, dh_out *o, dh_urdf_report *r);

/* rpy (URDF's R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation, row-major */
void dhu_rpy(const double R[9], double rpy[3]);

#endif
