/* The eigenproblem of a real skew-symmetric matrix A (N x N, N = 2n even).
 *
 * The full problem of an undamped gyroscopic mechanism with K̂ positive definite is
 * such a matrix (full.c), and LAPACK's general dgeev with both vectors spends about
 * 25 N³ flops on it without knowing its roots are ±iσ.  The structure gives them for
 * about 2 N³ + (4/3) N³ flops, in three orthogonal steps:
 *  1. Householder reflectors H_k = I - τ v vᵀ reduce A to skew tridiagonal form
 *     T = Qᵀ A Q (the skew analogue of dsytrd).  Since vᵀ A v = 0 for skew A, each one
 *     updates the trailing block by the skew rank-2 change A + v pᵀ - p vᵀ, p = τ A v.
 *  2. With t_k = T[k+1, k], the perfect shuffle (even indices first) turns T into
 *     [[0, C], [-Cᵀ, 0]] with C lower bidiagonal: C[i, i] = -t_{2i}, C[i, i-1] = t_{2i-1}.
 *     Its singular values are the σ (LAPACK dbdsqr, to high relative accuracy), and
 *     C = U Σ Vᵀ gives the eigenvector [u_k; i v_k] for +iσ_k (C (i v) = iσ u and
 *     -Cᵀ u = -σ v = iσ (i v)).
 *  3. Shuffled back, the real part sits on the even rows and the imaginary part on the
 *     odd ones; Q = H_0 H_1 ... applied to both gives A's vectors.
 * Every step is orthogonal, so the roots are as accurate as dgeev's (backward stable),
 * and for a skew matrix the left vectors are the right ones. */
#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "src/base/skew.h"

long spti_skew_scratch(int N)
{
    /* tau (N), d and e (N/2 each), dbdsqr's work (2N) */
    return 4L * N;
}

/* Step 1: A's strict lower triangle becomes t_k on the subdiagonal and the reflectors'
 * vectors below it (v_0 = 1 implied, as dsytrd stores them), tau their τ. */
static void tridiagonalize(int N, double *A, double *tau)
{
    for (int k = 0; k + 2 < N; k++) {
        double *x = &A[(k + 1) + (size_t)N * k];
        int m = N - k - 1;
        double xnorm = 0;
        for (int i = 1; i < m; i++)
            xnorm += x[i] * x[i];
        xnorm = sqrt(xnorm);
        tau[k] = 0;
        if (xnorm == 0)
            continue;
        double alpha = x[0], beta = -copysign(hypot(alpha, xnorm), alpha);
        tau[k] = (beta - alpha) / beta;
        double scale = 1 / (alpha - beta);
        for (int i = 1; i < m; i++)
            x[i] *= scale;
        x[0] = 1; /* v, for the update; t_k is put back below */
        /* p = τ A22 v with A22 = A[k+1.., k+1..] (full storage, kept skew) */
        double *A22 = &A[(k + 1) + (size_t)N * (k + 1)], *p = tau + N; /* scratch after tau */
        for (int i = 0; i < m; i++)
            p[i] = 0;
        for (int j = 0; j < m; j++) {
            const double *col = &A22[(size_t)N * j];
            double vj = x[j];
            for (int i = 0; i < m; i++)
                p[i] += col[i] * vj;
        }
        for (int i = 0; i < m; i++)
            p[i] *= tau[k];
        for (int j = 0; j < m; j++) {
            double *col = &A22[(size_t)N * j];
            double pj = p[j], vj = x[j];
            for (int i = 0; i < m; i++)
                col[i] += x[i] * pj - p[i] * vj;
        }
        x[0] = beta;
    }
}

/* Step 3: Z = Q Z for Q = H_0 ... H_{N-3} (the last reflector first). */
static void apply_q(int N, const double *A, const double *tau, double *Z)
{
    for (int k = N - 3; k >= 0; k--) {
        if (tau[k] == 0)
            continue;
        const double *v = &A[(k + 1) + (size_t)N * k];
        int m = N - k - 1;
        for (int c = 0; c < N; c++) {
            double *z = &Z[(k + 1) + (size_t)N * c];
            double s = z[0];
            for (int i = 1; i < m; i++)
                s += v[i] * z[i];
            s *= tau[k];
            z[0] -= s;
            for (int i = 1; i < m; i++)
                z[i] -= s * v[i];
        }
    }
}

int spti_skew_eigen(int N, double *A, double *sigma, double *Z, double *UV, double *scratch)
{
    int n = N / 2;
    double *tau = scratch, *d = tau + N, *e = d + n, *work = e + n;
    double *U = UV, *VT = UV + (size_t)n * n;
    /* the update's p lives in d.. (N doubles free until step 2) */
    tridiagonalize(N, A, tau);
    for (int i = 0; i < n; i++) {
        d[i] = -A[(2 * i + 1) + (size_t)N * (2 * i)];
        if (i > 0)
            e[i - 1] = A[(2 * i) + (size_t)N * (2 * i - 1)];
    }
    memset(U, 0, 2 * (size_t)n * n * sizeof *U);
    for (int i = 0; i < n; i++)
        U[i + (size_t)n * i] = VT[i + (size_t)n * i] = 1;
    double none = 0;
    int info = LAPACKE_dbdsqr_work(LAPACK_COL_MAJOR, 'L', n, n, n, 0, d, e, VT, n, U, n, &none,
                                   1, work);
    if (info != 0)
        return info;
    /* the shuffled vectors, scaled to unit length (|u| = |v| = 1) */
    memset(Z, 0, (size_t)N * N * sizeof *Z);
    double h = sqrt(0.5);
    for (int k = 0; k < n; k++) {
        sigma[k] = d[k];
        double *re = &Z[(size_t)N * (2 * k)], *im = re + N;
        for (int i = 0; i < n; i++) {
            re[2 * i] = h * U[i + (size_t)n * k];
            im[2 * i + 1] = h * VT[k + (size_t)n * i];
        }
    }
    apply_q(N, A, tau, Z);
    return 0;
}
