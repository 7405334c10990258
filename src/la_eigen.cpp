// la_eigen.cpp - the only user of Eigen; a C API that never throws.
#include "la.h"

#include <Eigen/Dense>

using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MapC = Eigen::Map<const Mat>;
using MapM = Eigen::Map<Mat>;

extern "C" int dhe_svd(int m, int n, const double *A, double *sigma, double *U, double *V)
{
    try {
        MapC a(A, m, n);
        Eigen::JacobiSVD<Mat> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
        int k = m < n ? m : n;
        for (int i = 0; i < k; i++) sigma[i] = svd.singularValues()(i);
        MapM(U, m, m) = svd.matrixU();
        MapM(V, n, n) = svd.matrixV();
        return 0;
    } catch (...) {
        return 1;
    }
}

extern "C" int dhe_spd_solve(int n, const double *A, const double *b, double *x)
{
    try {
        MapC a(A, n, n);
        Eigen::LDLT<Mat> ldlt(a);
        if (ldlt.info() != Eigen::Success || !ldlt.isPositive())
            return 1;
        // ldlt accepts semi-definite matrices: require a strictly positive pivot
        auto d = ldlt.vectorD();
        double dmax = d.cwiseAbs().maxCoeff();
        if (!(dmax > 0) || d.minCoeff() <= dmax * 1e-14)
            return 1;
        Eigen::Map<const Eigen::VectorXd> bb(b, n);
        Eigen::Map<Eigen::VectorXd>(x, n) = ldlt.solve(bb);
        return 0;
    } catch (...) {
        return 1;
    }
}

extern "C" int dhe_sym_eig(int n, const double *A, double *w)
{
    try {
        MapC a(A, n, n);
        Eigen::SelfAdjointEigenSolver<Mat> es(a, Eigen::EigenvaluesOnly);
        if (es.info() != Eigen::Success) return 1;
        for (int i = 0; i < n; i++) w[i] = es.eigenvalues()(i);
        return 0;
    } catch (...) {
        return 1;
    }
}
