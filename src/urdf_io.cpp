// urdf_io.cpp - the shim over urdfdom: URDF text -> dhu_urdf (urdf_io.h).  every
// exception is caught here; urdfdom's own console log is turned off (its errors come
// back as one message).
#include "urdf_io.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <string>

namespace {

void copy(char *dst, size_t n, const std::string &s) { std::snprintf(dst, n, "%s", s.c_str()); }

void pose(const urdf::Pose &p, double xyz[3], double q[4])
{
    xyz[0] = p.position.x; xyz[1] = p.position.y; xyz[2] = p.position.z;
    q[0] = p.rotation.w; q[1] = p.rotation.x; q[2] = p.rotation.y; q[3] = p.rotation.z;
}

// urdfdom says why it failed through console_bridge: keep its first error (not printed)
struct first_error : console_bridge::OutputHandler {
    std::string text;
    void log(const std::string &t, console_bridge::LogLevel level, const char *, int) override
    {
        if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && text.empty()) text = t;
    }
};

struct capture {
    first_error h;
    capture()
    {
        console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
        console_bridge::useOutputHandler(&h);
    }
    ~capture() { console_bridge::restorePreviousOutputHandler(); }
};

// a joint whose parent is its child makes a link its own child in urdfdom's tree: a
// cycle of shared pointers that would never be freed.  the guard cuts every link's child
// lists when the model goes, however the parse ends
struct cut_cycles {
    urdf::ModelInterfaceSharedPtr m;
    ~cut_cycles()
    {
        if (!m) return;
        for (auto &kv : m->links_) {
            kv.second->child_links.clear();
            kv.second->child_joints.clear();
        }
    }
};

// the joint graph before urdfdom builds its tree: a link that is the child of two joints
// or a loop of joints makes urdfdom 3's parser fail with its links holding each other
// (a leak), so say it here.  1 with err filled when the graph is not a tree
int graph_error(const std::string &text, char *err, size_t nerr)
{
    TiXmlDocument doc;
    doc.Parse(text.c_str());
    if (doc.Error()) return 0;      // urdfdom says what is wrong
    TiXmlElement *robot = doc.FirstChildElement("robot");
    if (!robot) return 0;
    std::map<std::string, std::pair<std::string, std::string>> up;    // child -> (parent, joint)
    for (TiXmlElement *j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
        TiXmlElement *p = j->FirstChildElement("parent"), *c = j->FirstChildElement("child");
        const char *name = j->Attribute("name");
        const char *pl = p ? p->Attribute("link") : nullptr, *cl = c ? c->Attribute("link") : nullptr;
        if (!pl || !cl || !name) continue;
        auto it = up.find(cl);
        if (it != up.end()) {
            std::snprintf(err, nerr, "joint '%.60s': link '%.60s' is already the child of joint '%.60s'", name, cl,
                          it->second.second.c_str());
            return 1;
        }
        up[cl] = { pl, name };
    }
    for (const auto &kv : up) {
        std::string l = kv.first;
        for (size_t k = 0; k <= up.size(); k++) {
            auto it = up.find(l);
            if (it == up.end()) break;
            if (k == up.size() || it->second.first == kv.first) {
                std::snprintf(err, nerr, "joint '%.60s': the joints form a loop through link '%.60s'",
                              kv.second.second.c_str(), kv.first.c_str());
                return 1;
            }
            l = it->second.first;
        }
    }
    return 0;
}

dhu_urdf *parse(const char *text, size_t len, char *err, size_t nerr)
{
    // TinyXML 2.6 (urdfdom's parser) steps over a UTF-8 sequence by its lead byte's length,
    // over the terminating NUL when the text ends inside one: NUL padding keeps it inside
    std::string xml(text, len);
    xml.append(8, '\0');
    if (graph_error(xml, err, nerr)) return nullptr;
    capture c;
    cut_cycles g{ urdf::parseURDF(xml) };
    const urdf::ModelInterfaceSharedPtr &m = g.m;
    if (!m) {
        // one line: urdfdom's messages may hold newlines
        std::string t = c.h.text.empty() ? "urdfdom could not read it" : c.h.text;
        for (char &ch : t)
            if (ch == '\n' || ch == '\r') ch = ' ';
        std::snprintf(err, nerr, "not a valid URDF: %.150s", t.c_str());
        return nullptr;
    }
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
