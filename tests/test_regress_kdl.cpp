// test_regress_kdl.cpp - the regressor against Orocos KDL: Y(q, qd, qdd) pi (rigid, the
// file's own pi) equals ChainIdSolver_RNE's torques on the uncoupled shipped robots with
// inertia, at 50 fixed-seed random states, to 1e-12 of the size of the terms.
// the model -> KDL chain conversion, tap() and Rng are test_kdl.cpp's, included whole (its
// main renamed), so the two tests hold one conversion.
#define main test_kdl_main
#include "test_kdl.cpp"
#undef main

extern "C" {
#include "../src/regress.h"
}

int main()
{
    const char *robots[] = {"ur5", "puma560", "arm6", "stanford", "panda", "ur10", "ppp"};
    for (const char *robot : robots) {
        dh_model *m = load(robot);
        if (!m) continue;
        Converted c = convert(m);
        if (!c.reason.empty() || !m->has_dynamics) {
            tap(false, std::string("regress ") + robot + ": converts to a KDL chain with inertia", c.reason);
            dh_free(m);
            continue;
        }
        int n = m->nq;
        dh_reg *r = dh_reg_alloc(m, 1);
        int p = dh_reg_count(r);
        std::vector<double> Y((size_t)n * p), pi(p), q(n), qd(n), qdd(n), tau(n);
        dh_reg_params(m, r, pi.data());
        KDL::ChainIdSolver_RNE rne(c.chain, KDL::Vector(m->gravity[0], m->gravity[1], m->gravity[2]));
        KDL::JntArray qk(n), qdk(n), qddk(n), out(n);
        KDL::Wrenches fext(c.chain.getNrOfSegments(), KDL::Wrench::Zero());
        Rng rng(777);
        double worst = 0;
        for (int t = 0; t < 50; t++) {
            random_q(m, rng, q.data());
            for (int j = 0; j < n; j++) qd[j] = rng.uniform(-2, 2), qdd[j] = rng.uniform(-3, 3);
            for (int j = 0; j < n; j++) {
                int i = c.qidx[j];
                qk(j) = q[i], qdk(j) = qd[i], qddk(j) = qdd[i];
            }
            dh_regressor(m, r, q.data(), qd.data(), qdd.data(), Y.data());
            rne.CartToJnt(qk, qdk, qddk, fext, out);
            for (int j = 0; j < n; j++) tau[c.qidx[j]] = out(j);
            for (int i = 0; i < n; i++) {
                double y = 0, terms = 0;
                for (int k = 0; k < p; k++) y += Y[(size_t)i * p + k] * pi[k], terms += std::fabs(Y[(size_t)i * p + k] * pi[k]);
                worst = std::fmax(worst, std::fabs(y - tau[i]) / std::fmax(terms, 1e-300));
            }
        }
        char d[64];
        std::snprintf(d, sizeof d, "%.2g", worst);
        tap(worst <= 1e-12, std::string("regress ") + robot + ": Y pi (rigid) equals KDL ChainIdSolver_RNE at 50 random states, " + d + " of the terms", d);
        dh_reg_free(r);
        dh_free(m);
    }
    std::printf("1..%d\n", g_n);
    return g_failed ? 1 : 0;
}
