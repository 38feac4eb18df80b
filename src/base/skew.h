/* The eigenproblem of a real skew-symmetric matrix (Aᵀ = -A): its roots are ±iσ in
 * pairs (and 0), found by a structure-preserving reduction instead of the general
 * nonsymmetric solver (skew.c says how and what it costs). */
#ifndef SPT_BASE_SKEW_H
#define SPT_BASE_SKEW_H

/* Doubles of scratch spti_skew_eigen needs for an N x N matrix. */
long spti_skew_scratch(int N);

/* The N x N skew-symmetric A (N even, column-major, both triangles stored; only the
 * strict lower triangle is read and A is overwritten) into sigma (N/2 values, descending,
 * >= 0) and Z (N x N, leading dimension N): for pair k the root is +i sigma_k with the
 * unit vector Z[:, 2k] + i Z[:, 2k + 1] (its conjugate belongs to -i sigma_k); where
 * sigma_k = 0 the two columns are two real vectors of the root 0.  UV holds N²/2
 * doubles and scratch spti_skew_scratch(N).  0 on success, nonzero if LAPACK's
 * bidiagonal SVD did not converge. */
int spti_skew_eigen(int N, double *A, double *sigma, double *Z, double *UV, double *scratch);

#endif
