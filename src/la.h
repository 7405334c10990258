/* la.h - the small C API over Eigen (la_eigen.cpp is its only user).
 * matrices are row-major double arrays. no exception crosses this boundary;
 * functions return 0 on success, nonzero on failure. they do not allocate on the heap
 * for sizes up to DH_MAX_Q beyond Eigen's own dynamic temporaries. */
#ifndef DH_LA_H
#define DH_LA_H
#ifdef __cplusplus
extern "C" {
#endif

/* full SVD of A (m x n): sigma (min(m,n), descending), U (m x m), V (n x n) */
int dhe_svd(int m, int n, const double *A, double *sigma, double *U, double *V);

/* solve A x = b for symmetric positive definite A (n x n) by LDLT; returns 1 when A is
 * not positive definite (then x is untouched) */
int dhe_spd_solve(int n, const double *A, const double *b, double *x);

/* symmetric eigenvalues, ascending */
int dhe_sym_eig(int n, const double *A, double *w);

#ifdef __cplusplus
}
#endif
#endif
