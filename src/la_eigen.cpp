// la_eigen.cpp - the only user of Eigen; a C API that never throws.
// every matrix has a compile-time maximum size (6 task rows, DH_MAX_Q coordinates), so
// Eigen keeps it on the stack: no heap allocation per call, as the per-record loop needs.
#include "la.h"
#include "model.h"

#include <Eigen/Dense>

namespace {
constexpr int N = DH_MAX_Q;
using Task = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, 6, N>;
using Sq = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, N, N>;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, N, 1>;
using RowMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using RowMapM = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
}

extern "C" int dhe_svd(int m, int n, const double *A, double *sigma, double *U, double *V)
{
    if (m < 1 || m > 6 || n < 1 || n > N) return 1;
    try {
        Task a = RowMap(A, m, n);
        // full V is n x n: the right null space is what rank reports
        Eigen::JacobiSVD<Task> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
        int k = m < n ? m : n;
        for (int i = 0; i < k; i++) sigma[i] = svd.singularValues()(i);
        RowMapM(U, m, m) = svd.matrixU();
        RowMapM(V, n, n) = svd.matrixV();
        return 0;
    } catch (...) {
        return 1;
    }
}

extern "C" int dhe_spd_solve(int n, const double *A, const double *b, double *x)
{
    if (n < 1 || n > N) return 1;
    try {
        Sq a = RowMap(A, n, n);
        Eigen::LDLT<Sq> ldlt(a);
        if (ldlt.info() != Eigen::Success || !ldlt.isPositive())
            return 1;
        // ldlt accepts semi-definite matrices: require a strictly positive pivot
        auto d = ldlt.vectorD();
        double dmax = d.cwiseAbs().maxCoeff();
        if (!(dmax > 0) || d.minCoeff() <= dmax * 1e-14)
            return 1;
        Vec bb = Eigen::Map<const Eigen::VectorXd>(b, n);
        Vec xx = ldlt.solve(bb);
        Eigen::Map<Eigen::VectorXd>(x, n) = xx;
        return 0;
    } catch (...) {
        return 1;
    }
}

extern "C" int dhe_sym_eig(int n, const double *A, double *w)
{
    if (n < 1 || n > N) return 1;
    try {
        Sq a = RowMap(A, n, n);
        Eigen::SelfAdjointEigenSolver<Sq> es(a, Eigen::EigenvaluesOnly);
        if (es.info() != Eigen::Success) return 1;
        for (int i = 0; i < n; i++) w[i] = es.eigenvalues()(i);
        return 0;
    } catch (...) {
        return 1;
    }
}
