/* urdf_io.h - a URDF file read by urdfdom (urdf_io.cpp, the only file that includes its
 * headers), as plain C data: the links and joints with their origins, axes and limits.
 * no exception crosses into C; urdfdom's console messages are silenced. */
#ifndef DH_URDF_IO_H
#define DH_URDF_IO_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

enum { DHU_J_FIXED, DHU_J_REVOLUTE, DHU_J_CONTINUOUS, DHU_J_PRISMATIC, DHU_J_OTHER };

typedef struct {
    char name[128], parent[128], child[128];
    int type;               /* DHU_J_* */
    double xyz[3], quat[4]; /* origin in the parent link's frame (quat w x y z) */
    double axis[3];
    int has_limit;
    double lo, hi;
    int mimic;              /* a <mimic> joint: value = mult * mimic_of + offset */
    char mimic_of[128];
    double mimic_mult, mimic_offset;
} dhu_urdf_joint;

typedef struct {
    char name[128];
    int has_inertial;
    double mass, xyz[3], quat[4];   /* inertial origin in the link frame */
    double ixx, ixy, ixz, iyy, iyz, izz;
} dhu_urdf_link;

typedef struct {
    char name[128], root[128];
    int njoint, nlink;
    dhu_urdf_joint *joint;
    dhu_urdf_link *link;
} dhu_urdf;

/* parse URDF text; NULL with err filled on failure.  allocates */
dhu_urdf *dhu_urdf_parse(const char *text, size_t len, char *err, size_t nerr);
void dhu_urdf_free(dhu_urdf *u);

#ifdef __cplusplus
}
#endif

#endif
