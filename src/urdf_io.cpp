// urdf_io.cpp - the shim over urdfdom: URDF text -> dhu_urdf (urdf_io.h).  every
// exception is caught here; urdfdom's own console log is turned off (its errors come
// back as one message).
#include "urdf_io.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

namespace {

void copy(char *dst, size_t n, const std::string &s) { std::snprintf(dst, n, "%s", s.c_str()); }

void pose(const urdf::Pose &p, double xyz[3], double q[4])
{
    xyz[0] = p.position.x; xyz[1] = p.position.y; xyz[2] = p.position.z;
    q[0] = p.rotation.w; q[1] = p.rotation.x; q[2] = p.rotation.y; q[3] = p.rotation.z;
}

dhu_urdf *parse(const char *text, size_t len, char *err, size_t nerr)
{
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
    urdf::ModelInterfaceSharedPtr m = urdf::parseURDF(std::string(text, len));
    if (!m) { std::snprintf(err, nerr, "not a valid URDF (urdfdom could not read it)"); return nullptr; }
    dhu_urdf *u = static_cast<dhu_urdf *>(std::calloc(1, sizeof *u));
    if (!u) { std::snprintf(err, nerr, "out of memory"); return nullptr; }
    copy(u->name, sizeof u->name, m->getName());
    if (m->getRoot()) copy(u->root, sizeof u->root, m->getRoot()->name);
    u->joint = static_cast<dhu_urdf_joint *>(std::calloc(m->joints_.size() + 1, sizeof *u->joint));
    u->link = static_cast<dhu_urdf_link *>(std::calloc(m->links_.size() + 1, sizeof *u->link));
    if (!u->joint || !u->link) { dhu_urdf_free(u); std::snprintf(err, nerr, "out of memory"); return nullptr; }
    for (const auto &kv : m->joints_) {
        const urdf::Joint &j = *kv.second;
        dhu_urdf_joint *o = &u->joint[u->njoint++];
        copy(o->name, sizeof o->name, j.name);
        copy(o->parent, sizeof o->parent, j.parent_link_name);
        copy(o->child, sizeof o->child, j.child_link_name);
        o->type = j.type == urdf::Joint::FIXED ? DHU_J_FIXED : j.type == urdf::Joint::REVOLUTE ? DHU_J_REVOLUTE
                : j.type == urdf::Joint::CONTINUOUS ? DHU_J_CONTINUOUS : j.type == urdf::Joint::PRISMATIC ? DHU_J_PRISMATIC
                : DHU_J_OTHER;
        pose(j.parent_to_joint_origin_transform, o->xyz, o->quat);
        o->axis[0] = j.axis.x; o->axis[1] = j.axis.y; o->axis[2] = j.axis.z;
        if (j.limits && j.type != urdf::Joint::CONTINUOUS) { o->has_limit = 1; o->lo = j.limits->lower; o->hi = j.limits->upper; }
        if (j.mimic) {
            o->mimic = 1;
            copy(o->mimic_of, sizeof o->mimic_of, j.mimic->joint_name);
            o->mimic_mult = j.mimic->multiplier;
            o->mimic_offset = j.mimic->offset;
        }
    }
    for (const auto &kv : m->links_) {
        const urdf::Link &l = *kv.second;
        dhu_urdf_link *o = &u->link[u->nlink++];
        copy(o->name, sizeof o->name, l.name);
        if (!l.inertial) continue;
        o->has_inertial = 1;
        o->mass = l.inertial->mass;
        pose(l.inertial->origin, o->xyz, o->quat);
        o->ixx = l.inertial->ixx; o->ixy = l.inertial->ixy; o->ixz = l.inertial->ixz;
        o->iyy = l.inertial->iyy; o->iyz = l.inertial->iyz; o->izz = l.inertial->izz;
    }
    return u;
}

}  // namespace

extern "C" dhu_urdf *dhu_urdf_parse(const char *text, size_t len, char *err, size_t nerr)
{
    try {
        return parse(text, len, err, nerr);
    } catch (const std::exception &e) {
        std::snprintf(err, nerr, "not a valid URDF: %s", e.what());
    } catch (...) {
        std::snprintf(err, nerr, "not a valid URDF");
    }
    return nullptr;
}

extern "C" void dhu_urdf_free(dhu_urdf *u)
{
    if (!u) return;
    std::free(u->joint);
    std::free(u->link);
    std::free(u);
}
