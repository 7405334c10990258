/* urdf_in.h - a serial chain of a URDF (read by urdf_io.cpp) as DH frames and a robot
 * file's text.  the frames follow the standard algorithm: each x on the common normal of
 * consecutive joint axes; urdf_in.c and dhsolve(1) say every free choice. */
#ifndef DH_URDF_IN_H
#define DH_URDF_IN_H

#include "out.h"
#include "urdf_io.h"

/* the robot file of u's chain from its root to tip (NULL: the only leaf) into o, in
 * convention (enum dh_convention); file names the URDF in the file's source line.
 * 0, or -1 with err a message that names the joint or link ("joint 'elbow': ...").
 * allocates */
int dh_urdf_import(const dhu_urdf *u, const char *file, const char *tip, int convention, dh_out *o,
                   char *err, size_t nerr);

#endif
