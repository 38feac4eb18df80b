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
 *     Its singular values are the σ (LAPACK dbdsdc, divide and conquer: at n = 128 a
 *     quarter of dbdsqr's instructions, both to high relative accuracy), and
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
    /* tau (N), d and e (n = N/2 each), dbdsdc's work (3n² + 4n) and iwork (8n ints) */
    long n = N / 2;
    return N + 2 * n + 3 * n * n + 4 * n + 4 * n + 1;
}

/* y += a x (x and y do not overlap: vectorizable). */
static void axpy(int n, double a, const double *restrict x, double *restrict y)
{
    for (int i = 0; i < n; i++)
        y[i] += a * x[i];
}

static double dot(int n, const double *restrict x, const double *restrict y)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += x[i] * y[i];
    return s;
}

/* Step 1 on the strict lower triangle L (the upper one is -Lᵀ and never touched): it
 * becomes t_k on the subdiagonal and the reflectors' vectors below it (v_0 = 1 implied,
 * as dsytrd stores them), tau their τ; p is m doubles of scratch. */
static void tridiagonalize(int N, double *A, double *tau, double *restrict p)
{
    for (int k = 0; k + 2 < N; k++) {
        double *x = &A[(k + 1) + (size_t)N * k];
        int m = N - k - 1;
        double xnorm = sqrt(dot(m - 1, x + 1, x + 1));
        tau[k] = 0;
        if (xnorm == 0)
            continue;
        double alpha = x[0], beta = -copysign(hypot(alpha, xnorm), alpha);
        tau[k] = (beta - alpha) / beta;
        double scale = 1 / (alpha - beta);
        for (int i = 1; i < m; i++)
            x[i] *= scale;
        x[0] = 1; /* v, for the update; t_k is put back below */
        /* p = τ A22 v with A22 = L - Lᵀ (L its strict lower triangle): column j of L adds
         * L_ij v_j to p_i (i > j) and takes Σ_i L_ij v_i from p_j */
        double *A22 = &A[(k + 1) + (size_t)N * (k + 1)];
        for (int i = 0; i < m; i++)
            p[i] = 0;
        for (int j = 0; j < m; j++) {
            const double *col = &A22[(size_t)N * j];
            int below = m - j - 1;
            axpy(below, x[j], col + j + 1, p + j + 1);
            p[j] -= dot(below, col + j + 1, x + j + 1);
        }
        for (int i = 0; i < m; i++)
            p[i] *= tau[k];
        /* A22 + v pᵀ - p vᵀ, its strict lower triangle */
        for (int j = 0; j < m; j++) {
            double *col = &A22[(size_t)N * j] + j + 1;
            int below = m - j - 1;
            axpy(below, p[j], x + j + 1, col);
            axpy(below, -x[j], p + j + 1, col);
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
            double s = tau[k] * (z[0] + dot(m - 1, v + 1, z + 1));
            z[0] -= s;
            axpy(m - 1, -s, v + 1, z + 1);
        }
    }
}

int spti_skew_eigen(int N, double *A, double *sigma, double *Z, double *UV, double *scratch)
{
    int n = N / 2;
    double *tau = scratch, *d = tau + N, *e = d + n, *work = e + n;
    int *iwork = (int *)(work + 3 * (size_t)n * n + 4 * (size_t)n);
    double *U = UV, *VT = UV + (size_t)n * n;
    /* the update's p lives in d.. (N doubles free until step 2) */
    tridiagonalize(N, A, tau, d);
    for (int i = 0; i < n; i++) {
        d[i] = -A[(2 * i + 1) + (size_t)N * (2 * i)];
        if (i > 0)
            e[i - 1] = A[(2 * i) + (size_t)N * (2 * i - 1)];
    }
    int info = LAPACKE_dbdsdc_work(LAPACK_COL_MAJOR, 'L', 'I', n, d, e, U, n, VT, n, NULL, NULL,
                                   work, iwork);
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
