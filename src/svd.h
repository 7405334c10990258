/* svd.h - the SVD of a small matrix (the task rows of a Jacobian) in plain C, by one-sided
 * (Hestenes) Jacobi: the rows of A (m <= n), or of A^T (m > n), are rotated until every
 * pair is orthogonal to q eps relative to their norms (q = max(m, n)). no allocation, no
 * workspace. matrices are row-major. sigma agrees with Eigen's JacobiSVD to a few ulps of sigma_max;
 * a singular vector's sign is arbitrary (callers that print one fix it), and so is the
 * basis of a subspace of repeated or zero singular values. */
#ifndef DH_SVD_H
#define DH_SVD_H

#define DHU_SVD_MAXM 6      /* rows, the twist's */
#define DHU_SVD_MAXN 8      /* columns; larger n goes to the Eigen shim (la.h) */

/* sigma (min(m, n), descending) of A (m x n, 1 <= m <= DHU_SVD_MAXM, 1 <= n <=
 * DHU_SVD_MAXN); U (m x m) and V (n x n), columns the singular vectors, when not NULL
 * (either, both or neither: sigma's bits do not depend on it). columns of a singular value
 * exactly zero, and those beyond min(m, n), complete the basis: each the unit vector e_j
 * with the least projection on those before it, orthogonalised (twice) against them.
 * returns 0, or 1 for a size out of range or a non-finite entry. */
int dhu_svd(int m, int n, const double *A, double *sigma, double *U, double *V);

#endif
