// test_kdl.cpp - dhsolve's kinematics and rigid-body dynamics against Orocos KDL.
//
// each robot file is loaded with dh_load, its compiled model converted to a KDL::Chain
// (uncoupled robots only: every link's variable is +-1 x one q and every q drives one link),
// and at fixed-seed random configurations:
//   fk   dh_fk tool frame            vs ChainFkSolverPos_recursive          1e-12 abs
//   jac  dh_jac_tool(base axes)      vs ChainJntToJacSolver                 1e-12 abs
//   dyn  dh_mass / dh_gravity / dh_inverse (rigid) vs ChainDynParam JntToMass, JntToGravity,
//        ChainIdSolver_RNE           1e-9 relative to the largest entry
//        dh_coriolis * qd            vs ChainDynParam JntToCoriolis         1e-8 relative
// the conversion:
//   standard DH  A = Rz(th0 + s q) Tz(d0) Tx(a) Rx(alpha): joint RotZ (scale s, offset th0),
//                tip Frame::DH(a, alpha, d0, 0);  prismatic A = Tz(d0 + s q) Rz(th0) Tx(a) Rx(alpha)
//                (Rz and Tz commute): joint TransZ (scale s, offset d0), tip Frame::DH(a, alpha, 0, th0)
//   modified DH  A = Rx(alpha) Tx(a) Rz(th) Tz(d): a fixed segment Frame::DH_Craig1989(a, alpha, 0, 0)
//                then the joint segment (RotZ, tip Tz(d0); or TransZ, tip Rz(th0))
//   base and tool transforms: fixed segments at the two ends.
//   inertia: KDL's segment inertia is expressed in the segment's tip frame (= link frame i)
//   about the tip origin; RigidBodyInertia(m, c, Ic) takes the rotational inertia about the
//   COM (rigidbodyinertia.hpp: "the rotational inertia in the cog") and shifts it itself, so
//   the model's tensor (about the com, link axes) is passed unchanged.
// frame conventions checked against KDL 1.5 (Debian): Frame::DH(a, alpha, d, theta) =
// Rz(theta) Tz(d) Tx(a) Rx(alpha); Frame::DH_Craig1989(a, alpha, d, theta) = Rx(alpha) Tx(a) Rz(theta) Tz(d).
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "check.h"

extern "C" {
#include "model.h"
#include "kin.h"
#if __has_include("../src/dyn.h")
#include "../src/dyn.h"
#define HAVE_DYN 1
#endif
}

namespace {

int g_n = 0, g_failed = 0;

void tap(bool ok, const std::string &desc, const std::string &detail = "")
{
    ++g_n;
    std::printf("%s %d - %s\n", ok ? "ok" : "not ok", g_n, desc.c_str());
    if (!ok) {
        ++g_failed;
        size_t a = 0;
        while (a < detail.size()) {
            size_t b = detail.find('\n', a);
            if (b == std::string::npos) b = detail.size();
            std::printf("#   %s\n", detail.substr(a, b - a).c_str());
            a = b + 1;
        }
    }
    std::fflush(stdout);
}

// check.h's generator behind the interface the tests use
struct Rng {
    unsigned long long s;
    explicit Rng(uint64_t seed) : s(seed) {}
    double uniform(double lo, double hi) { return test_uniform(&s, lo, hi); }
};

std::string vec(const double *v, int n)
{
    std::string s = "[";
    char buf[40];
    for (int i = 0; i < n; i++) {
        std::snprintf(buf, sizeof buf, "%s%.17g", i ? ", " : "", v[i]);
        s += buf;
    }
    return s + "]";
}

double maxabs(const std::vector<double> &v)
{
    double m = 0;
    for (double x : v) m = std::fmax(m, std::fabs(x));
    return m;
}

// max |got - want| <= tol (abs) or tol * max|want| (rel; scale at least floor)
bool close(const std::vector<double> &got, const std::vector<double> &want, double tol, bool rel,
           double floor, std::string &why)
{
    double err = 0;
    for (size_t i = 0; i < got.size(); i++) {
        double e = std::fabs(got[i] - want[i]);
        if (!(e <= err)) err = e;  // NaN sticks
    }
    double scale = rel ? std::fmax(maxabs(want), floor) : 1.0;
    if (test_near(err, 0, tol * scale, 0)) return true;
    char buf[128];
    std::snprintf(buf, sizeof buf, "max error %.3g > %.3g", err, tol * scale);
    why = buf;
    return false;
}

KDL::Frame kdl_frame(const dh_frame &f)
{
    const double *R = f.R;
    return KDL::Frame(KDL::Rotation(R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8]),
                      KDL::Vector(f.p[0], f.p[1], f.p[2]));
}

// the chain, or an empty string -> reason when the model cannot be converted
struct Converted {
    KDL::Chain chain;
    std::vector<int> qidx;  // KDL joint j <-> q index
    std::string reason;
};

// motor: give each joint the reflected motor inertia G^2 Jm (KDL 1.5 adds a joint's inertia
// to the diagonal of JntToMass and inertia * qdd to the RNE torque)
Converted convert(const dh_model *m, bool motor = false)
{
    Converted c;
    if (m->nchain != 1) {
        c.reason = "more than one chain";
        return c;
    }
    std::vector<int> used(m->nq, 0);
    using KDL::Frame;
    using KDL::Joint;
    using KDL::Segment;
    c.chain.addSegment(Segment("base", Joint(Joint::None), kdl_frame(m->base)));
    for (int i = 0; i < m->nlink; i++) {
        int nt = m->term_first[i + 1] - m->term_first[i];
        double a = m->link_a[i], al = m->link_alpha[i], d0 = m->link_d0[i], th0 = m->link_theta0[i];
        KDL::RigidBodyInertia I = KDL::RigidBodyInertia::Zero();
        if (m->has_body && m->has_body[i]) {
            const double *J = m->inertia + 9 * i;
            const double *r = m->com + 3 * i;
            I = KDL::RigidBodyInertia(m->mass[i], KDL::Vector(r[0], r[1], r[2]),
                                      KDL::RotationalInertia(J[0], J[4], J[8], J[1], J[2], J[5]));
        }
        double s = 0;
        int qk = -1;
        if (m->link_type[i] != DH_FIXED) {
            if (nt != 1) {
                c.reason = "link " + std::to_string(i + 1) + " is coupled (several q)";
                return c;
            }
            s = m->term_coef[m->term_first[i]];
            qk = m->term_q[m->term_first[i]];
            if (std::fabs(s) != 1.0) {
                c.reason = "link " + std::to_string(i + 1) + " has coefficient " + std::to_string(s);
                return c;
            }
            if (used[qk]++) {
                c.reason = "q" + std::to_string(qk + 1) + " drives several links";
                return c;
            }
            c.qidx.push_back(qk);
        }
        double jm = 0;
        if (motor && qk >= 0 && m->has_drive_data && m->has_drive[qk]) {
            double G = m->drive_g[qk] != 0 ? m->drive_g[qk] : 1.0;
            jm = G * G * m->drive_jm[qk];
        }
        std::string name = "link" + std::to_string(i + 1);
        bool rev = m->link_type[i] == DH_REVOLUTE, pri = m->link_type[i] == DH_PRISMATIC;
        if (m->convention == DH_STANDARD) {
            if (rev)
                c.chain.addSegment(Segment(name, Joint(name, Joint::RotZ, s, th0, jm),
                                           Frame::DH(a, al, d0, 0.0), I));
            else if (pri)
                c.chain.addSegment(Segment(name, Joint(name, Joint::TransZ, s, d0, jm),
                                           Frame::DH(a, al, 0.0, th0), I));
            else
                c.chain.addSegment(Segment(name, Joint(Joint::None), Frame::DH(a, al, d0, th0), I));
        } else {
            c.chain.addSegment(Segment(name + "_pre", Joint(Joint::None),
                                       Frame::DH_Craig1989(a, al, 0.0, 0.0)));
            if (rev)
                c.chain.addSegment(Segment(name, Joint(name, Joint::RotZ, s, th0, jm),
                                           Frame(KDL::Vector(0, 0, d0)), I));
            else if (pri)
                c.chain.addSegment(Segment(name, Joint(name, Joint::TransZ, s, d0, jm),
                                           Frame(KDL::Rotation::RotZ(th0)), I));
            else
                c.chain.addSegment(Segment(name, Joint(Joint::None),
                                           Frame::DH_Craig1989(0.0, 0.0, d0, th0), I));
        }
    }
    for (int k = 0; k < m->nq; k++)
        if (used[k] != 1) {
            c.reason = "q" + std::to_string(k + 1) + " drives no link";
            return c;
        }
    c.chain.addSegment(Segment("tool", Joint(Joint::None), kdl_frame(m->tool)));
    return c;
}

void random_q(const dh_model *m, Rng &rng, double *q)
{
    for (int k = 0; k < m->nq; k++) {
        double lo = -M_PI, hi = M_PI;
        if (!m->q_revolute[k]) lo = 0.0, hi = 1.0;
        if (m->has_limit && m->has_limit[k]) lo = m->q_lo[k], hi = m->q_hi[k];
        q[k] = rng.uniform(lo, hi);
    }
}

const int NCONF = 100;

void test_kinematics(const char *robot, const dh_model *m, const Converted &c, uint64_t seed)
{
    int n = m->nq;
    KDL::ChainFkSolverPos_recursive fks(c.chain);
    KDL::ChainJntToJacSolver jacs(c.chain);
    dh_kin *k = dh_kin_alloc(m);
    KDL::JntArray qk(n);
    KDL::Frame F;
    KDL::Jacobian Jk(n);
    std::vector<double> q(n), J(6 * n), Jw(6 * n), T(16), Tw(16);
    std::string fk_fail, jac_fail;
    Rng rng(seed);
    for (int t = 0; t < NCONF; t++) {
        random_q(m, rng, q.data());
        for (int j = 0; j < n; j++) qk(j) = q[c.qidx[j]];
        dh_fk(m, q.data(), k);
        dhu_frame_to44(&k->tool, T.data());
        int rc = fks.JntToCart(qk, F);
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) Tw[4 * i + j] = F.M(i, j);
            Tw[4 * i + 3] = F.p(i);
        }
        Tw[12] = Tw[13] = Tw[14] = 0, Tw[15] = 1;
        std::string why;
        if (fk_fail.empty() && (rc < 0 || !close(T, Tw, 1e-12, false, 0, why)))
            fk_fail = "q = " + vec(q.data(), n) + "\nwhy: " + (rc < 0 ? "KDL failed" : why) +
                      "\nexpected (KDL): " + vec(Tw.data(), 16) + "\ngot (dh_fk): " + vec(T.data(), 16);
        dh_jac_tool(m, k, 0, J.data());
        rc = jacs.JntToJac(qk, Jk);
        for (int r = 0; r < 6; r++)
            for (int j = 0; j < n; j++) Jw[r * n + c.qidx[j]] = Jk(r, j);
        if (jac_fail.empty() && (rc < 0 || !close(J, Jw, 1e-12, false, 0, why)))
            jac_fail = "q = " + vec(q.data(), n) + "\nwhy: " + (rc < 0 ? "KDL failed" : why) +
                       "\nexpected (KDL): " + vec(Jw.data(), 6 * n) +
                       "\ngot (dh_jac_tool): " + vec(J.data(), 6 * n);
    }
    dh_kin_free(k);
    std::string r = robot;
    tap(fk_fail.empty(), "fk " + r + ": dh_fk tool frame equals KDL ChainFkSolverPos_recursive at "
                             "100 random q (1e-12 abs)", fk_fail);
    tap(jac_fail.empty(), "jac " + r + ": dh_jac_tool (base axes) equals KDL ChainJntToJacSolver at "
                              "100 random q (1e-12 abs)", jac_fail);
}

#ifdef HAVE_DYN
// motor: the chain carries G^2 Jm as joint inertia; then D and tau are compared with
// dh_mass / dh_inverse not rigid (tau less dh_friction, which KDL does not model)
void test_dynamics(const char *robot, const dh_model *m, const Converted &c, uint64_t seed,
                   bool motor)
{
    int n = m->nq;
    int rigid = !motor;
    std::string r = robot;
    std::string mode = motor ? " with motor inertia G^2 Jm (not rigid)" : " (rigid)";
    char msg[256] = "";
    if (dh_dyn_check(m, msg, sizeof msg) != DH_DYN_OK) {
        tap(false, "dyn " + r + ": model has inertial data", msg);
        return;
    }
    KDL::Vector grav(m->gravity[0], m->gravity[1], m->gravity[2]);
    KDL::ChainDynParam dp(c.chain, grav);
    KDL::ChainIdSolver_RNE rne(c.chain, grav);
    dh_dyn *w = dh_dyn_alloc(m);
    KDL::JntArray qk(n), qdk(n), qddk(n), out(n);
    KDL::JntSpaceInertiaMatrix Mk(n);
    KDL::Wrenches fext(c.chain.getNrOfSegments(), KDL::Wrench::Zero());
    std::vector<double> q(n), qd(n), qdd(n), D(n * n), Dw(n * n), g(n), gw(n), C(n * n), Cq(n),
        Cqw(n), tau(n), tauw(n);
    std::string fail[4];
    Rng rng(seed);
    auto report = [&](std::string &f, const std::string &why, const std::vector<double> &want,
                      const std::vector<double> &got, const char *what) {
        if (!f.empty()) return;
        f = "q = " + vec(q.data(), n) + "\nqd = " + vec(qd.data(), n) + "\nqdd = " +
            vec(qdd.data(), n) + "\nwhy: " + why + "\nexpected (KDL): " +
            vec(want.data(), (int)want.size()) + "\ngot (" + what + "): " +
            vec(got.data(), (int)got.size());
    };
    for (int t = 0; t < NCONF; t++) {
        random_q(m, rng, q.data());
        for (int j = 0; j < n; j++) qd[j] = rng.uniform(-2, 2), qdd[j] = rng.uniform(-3, 3);
        for (int j = 0; j < n; j++) {
            int i = c.qidx[j];
            qk(j) = q[i], qdk(j) = qd[i], qddk(j) = qdd[i];
        }
        std::string why;
        // mass matrix
        dh_mass(m, q.data(), rigid, w, D.data());
        dp.JntToMass(qk, Mk);
        for (int a = 0; a < n; a++)
            for (int b = 0; b < n; b++) Dw[c.qidx[a] * n + c.qidx[b]] = Mk(a, b);
        if (!close(D, Dw, 1e-9, true, 1e-300, why)) report(fail[0], why, Dw, D, "dh_mass");
        // gravity
        dh_gravity(m, q.data(), w, g.data());
        dp.JntToGravity(qk, out);
        for (int j = 0; j < n; j++) gw[c.qidx[j]] = out(j);
        if (!close(g, gw, 1e-9, true, 1e-6, why)) report(fail[1], why, gw, g, "dh_gravity");
        // coriolis: KDL gives C(q, qd) qd
        dh_coriolis(m, q.data(), qd.data(), w, C.data());
        for (int a = 0; a < n; a++) {
            Cq[a] = 0;
            for (int b = 0; b < n; b++) Cq[a] += C[a * n + b] * qd[b];
        }
        dp.JntToCoriolis(qk, qdk, out);
        for (int j = 0; j < n; j++) Cqw[c.qidx[j]] = out(j);
        if (!close(Cq, Cqw, 1e-8, true, 1e-6, why)) report(fail[2], why, Cqw, Cq, "dh_coriolis * qd");
        // inverse dynamics
        dh_inverse(m, q.data(), qd.data(), qdd.data(), rigid, w, tau.data());
        if (motor) {
            std::vector<double> f(n);
            dh_friction(m, qd.data(), f.data());
            for (int j = 0; j < n; j++) tau[j] -= f[j];
        }
        int rc = rne.CartToJnt(qk, qdk, qddk, fext, out);
        for (int j = 0; j < n; j++) tauw[c.qidx[j]] = out(j);
        if (rc < 0) report(fail[3], "KDL RNE failed", tauw, tau, "dh_inverse");
        else if (!close(tau, tauw, 1e-9, true, 1e-6, why)) report(fail[3], why, tauw, tau, "dh_inverse");
    }
    dh_dyn_free(w);
    tap(fail[0].empty(), "dyn " + r + ": dh_mass" + mode + " equals KDL ChainDynParam::JntToMass "
                             "at 100 random q (1e-9 rel)", fail[0]);
    if (!motor) {
        tap(fail[1].empty(), "dyn " + r + ": dh_gravity equals KDL ChainDynParam::JntToGravity "
                                 "(1e-9 rel)", fail[1]);
        tap(fail[2].empty(), "dyn " + r + ": dh_coriolis * qd equals KDL "
                                 "ChainDynParam::JntToCoriolis (1e-8 rel)", fail[2]);
    }
    tap(fail[3].empty(), "dyn " + r + ": dh_inverse" + mode + (motor ? " - dh_friction" : "") +
                             " equals KDL ChainIdSolver_RNE at 100 random (q, qd, qdd) (1e-9 rel)",
        fail[3]);
}

// Robotics Toolbox for Python's golden value: Puma 560 rigid-body gravity torques at qn
void test_puma_golden(const dh_model *m, const Converted &c)
{
    const double want[6] = {0, 31.6399, 6.0351, 0, 0.0283, 0};
    int n = m->nq, ci = dh_config_find(m, "qn");
    if (ci < 0 || n != 6) {
        tap(false, "dyn puma560: gravity at qn equals the published golden value", "no config qn");
        return;
    }
    const double *q = m->config_q + ci * n;
    std::vector<double> g(n), gk(n);
    dh_dyn *w = dh_dyn_alloc(m);
    dh_gravity(m, q, w, g.data());
    dh_dyn_free(w);
    KDL::ChainDynParam dp(c.chain, KDL::Vector(m->gravity[0], m->gravity[1], m->gravity[2]));
    KDL::JntArray qk(n), out(n);
    for (int j = 0; j < n; j++) qk(j) = q[c.qidx[j]];
    dp.JntToGravity(qk, out);
    for (int j = 0; j < n; j++) gk[c.qidx[j]] = out(j);
    bool okd = true, okk = true;
    for (int j = 0; j < n; j++) {
        okd = okd && test_near(g[j], want[j], 5e-5, 0);
        okk = okk && test_near(gk[j], want[j], 5e-5, 0);
    }
    tap(okd && okk, "dyn puma560: dh_gravity and KDL at qn equal Robotics Toolbox's golden value "
                    "(0, 31.6399, 6.0351, 0, 0.0283, 0) to 5e-5 abs",
        "q = " + vec(q, n) + "\nexpected: " + vec(want, n) + "\ngot (dh_gravity): " +
            vec(g.data(), n) + "\ngot (KDL): " + vec(gk.data(), n));
}
#endif

dh_model *load(const char *robot)
{
    std::string path = std::string("robots/") + robot + ".dh";
    dh_diag diag;
    dh_model *m = dh_load(path.c_str(), &diag);
    if (!m) {
        char buf[600];
        std::snprintf(buf, sizeof buf, "%s:%d:%d: %s", diag.file, diag.line, diag.col, diag.msg);
        tap(false, std::string("load ") + path, buf);
    }
    return m;
}

}  // namespace

int main()
{
    const char *kin_robots[] = {"ur5", "puma560", "stanford", "panda", "arm6"};
    uint64_t seed = 20240601;
    for (const char *robot : kin_robots) {
        dh_model *m = load(robot);
        if (!m) continue;
        Converted c = convert(m);
        tap(c.reason.empty(), std::string("kdl ") + robot + ": converts to an uncoupled KDL chain", c.reason);
        if (c.reason.empty()) test_kinematics(robot, m, c, seed++);
        dh_free(m);
    }
#ifdef HAVE_DYN
    const char *dyn_robots[] = {"ur5", "puma560", "arm6", "stanford"};
    for (const char *robot : dyn_robots) {
        dh_model *m = load(robot);
        if (!m) continue;
        Converted c = convert(m);
        if (c.reason.empty()) test_dynamics(robot, m, c, seed++, false);
        else tap(false, std::string("dyn ") + robot + ": converts to KDL", c.reason);
        if (m->has_drive_data) {
            Converted cm = convert(m, true);
            if (cm.reason.empty()) test_dynamics(robot, m, cm, seed++, true);
        }
        if (std::string(robot) == "puma560") test_puma_golden(m, c);
        dh_free(m);
    }
#else
    tap(false, "dyn: src/dyn.h does not exist yet: KDL dynamics comparisons not built");
#endif
    std::printf("1..%d\n", g_n);
    return 0;
}
