/* Central differences of a workspace's matrices, the reference the AD derivatives are
 * judged by (tests/fdiff.c). */
#ifndef SPT_TEST_FDIFF_H
#define SPT_TEST_FDIFF_H

#include "spintol.h"

typedef enum { FD_STIFFNESS, FD_MASS } fd_matrix;

/* ∂K̂/∂q_R or ∂M̂/∂q_R at q by central differences of step h (absolute), linearizing d
 * at q ± h e_k: n x n x n, T[i + n*j + n*n*k] = ∂A_ij/∂q_k, as spt_partial_K_q /
 * spt_partial_M_q lay it out (n = spt_nfree, at most FD_MAXN). */
#define FD_MAXN 8
void fd_matrix_in_q(spt_data *d, const double *q, double h, fd_matrix which, double *T);

#endif
