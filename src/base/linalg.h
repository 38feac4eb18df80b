/* The LAPACK calls that more than one stage needs, behind internal names. */
#ifndef SPT_BASE_LINALG_H
#define SPT_BASE_LINALG_H

/* Eigenvalues (ascending) of the symmetric n x n matrix A (column-major, upper
 * triangle read; A is overwritten).  0 on success, nonzero if LAPACK failed. */
int spti_sym_eigenvalues(int n, double *A, double *w);

/* F with F Fᵀ = R for a symmetric positive semi-definite R (n x n; NULL: identity),
 * from R's eigen-decomposition so that a semi-definite R works.  SPT_OK, SPT_EMODEL if
 * an eigenvalue is below -1e-10 (R is not semi-definite), SPT_ENOMEM, SPT_ELAPACK. */
int spti_psd_factor(int n, const double *R, double *F);

#endif
