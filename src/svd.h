/* svd.h - the SVD of a small matrix (the task rows of a Jacobian) in plain C, by one-sided
 * (Hestenes) Jacobi: the rows of A (m <= n), or of A^T (m > n), are rotated until every
 * pair is orthogonal to q eps relative to their norms (q = max(m, n)). no allocation, no
 * workspace. matrices are row-major. sigma agrees with Eigen's JacobiSVD to a few ulps of
 * sigma_max; a singular vector's sign is arbitrary (callers that print one fix it), and so is the
 * basis of a subspace of repeated or zero singular values. */
#ifndef DH_SVD_H
#define DH_SVD_H

#define DHU_SVD_MAXM 6      /* rows, the twist's */
#define DHU_SVD_MAXN 8      /* columns; larger n goes to the Eigen shim (la.h) */

/* sigma (min(m, n), descending) of A (m x n, 1 <= m <= DHU_SVD_MAXM, 1 <= n <=
 * DHU_SVD_MAXN); U (m x m) and V (n x n), columns the singular vectors, when not NULL
 * (either, both or neither: sigma's bits do not depend on it). columns of a singular value
 * of rounding alone (below 2^-200 of the largest entry of A), and those beyond min(m, n),
 * complete the basis: each the unit vector e_j
 * with the least projection on those before it, orthogonalised (twice) against them.
 * returns 0, or 1 for a size out of range or a non-finite entry. */
int dhu_svd(int m, int n, const double *A, double *sigma, double *U, double *V);

/* the same sigma (to the bit) in two steps, for a caller that decides on sigma whether it
 * needs vectors at all: the rotated rows stay in st (private: sizes and the rows) */
typedef struct {
    int m, n, p, q, w;
    double scale;
    double X[DHU_SVD_MAXM * (DHU_SVD_MAXN + DHU_SVD_MAXM)];
    double s[DHU_SVD_MAXM];
    int perm[DHU_SVD_MAXM];
} dhu_svd_state;
int dhu_svd_values(int m, int n, const double *A, double *sigma, dhu_svd_state *st);

/* then U and V from st and the same A without another sweep: the side of the rotated
 * rows (V of a wide A, U of a tall one) as dhu_svd gives it; on the other side the
 * columns of the first rank singular values are A v_i / sigma_i (A^T u_i / sigma_i),
 * orthogonalised, and the rest complete the basis. the columns from rank on are as
 * accurate as dhu_svd's (to eps sigma_max / sigma_rank-1: both are the complement of the
 * rows' span); those before rank lose digits as sigma_i / sigma_max falls. U or V may be
 * NULL. */
void dhu_svd_vectors(const dhu_svd_state *st, const double *A, int rank, double *U, double *V);

#endif
