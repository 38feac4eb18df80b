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
 * and for a skew matrix the left vectors are the right ones.
 *
 * The flops are fixed by the method; what the loops decide is how many instructions
 * carry them (SSE2, two doubles an instruction, no fused multiply-add: at best 4 flops
 * in 3 instructions).  Reference BLAS's dgemm spends 4 instructions a flop here, so
 * the products are loops of our own, written so that GCC vectorizes them:
 *  - step 1 reads and writes each entry of the trailing block once a step: the update
 *    by the previous reflector and the product A v for the next one in one pass;
 *  - step 3 applies the reflectors in blocks of BLOCK as I - V T Vᵀ (LAPACK's compact
 *    WY form, dlarft), each product taking twelve of them at once (from N = 4 BLOCK;
 *    below, one at a time).
 * The dot products of both are `omp simd` reductions: two partial sums (the vector's
 * lanes) instead of one, which is what lets them vectorize and moves their round-off. */
#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "src/base/skew.h"

/* Reflectors per block of step 3: Vᵀ z's twelve partial sums take twelve of SSE2's
 * sixteen registers and leave the operands four; larger blocks only add to T and V T,
 * quadratic in them (24 measured 3 % more instructions at N = 256). */
enum { BLOCK = 12 };

long spti_skew_scratch(int N)
{
    /* tau (N), d and e (n = N/2 each), dbdsdc's work (3n² + 4n) and iwork (8n ints);
     * steps 1 and 3 borrow the work area (3N, and BLOCK² + N BLOCK from N = 4 BLOCK) */
    long n = N / 2;
    return N + 2 * n + 3 * n * n + 4 * n + 4 * n + 1;
}

/* H = I - τ v vᵀ with H x = β e_0 and v_0 = 1 (LAPACK's dlarfg without its rescaling):
 * x[1..m) becomes v's tail; returns τ, 0 where x's tail is 0 (H = I). */
static double reflector(int m, double *x, double *beta)
{
    double ss = 0;
    for (int i = 1; i < m; i++)
        ss += x[i] * x[i];
    double xnorm = sqrt(ss), alpha = x[0];
    *beta = alpha;
    if (xnorm == 0)
        return 0;
    double b = -copysign(hypot(alpha, xnorm), alpha), scale = 1 / (alpha - b);
    for (int i = 1; i < m; i++)
        x[i] *= scale;
    *beta = b;
    return (b - alpha) / b;
}

/* Columns j..j+3 of the pass below: their 3 x 3 corner under the diagonal, then the
 * rows below it, where the four columns share the loads of a, b, w and y. */
static void four_columns(int m, int j, double *restrict B, int ld, const double *restrict a,
                         const double *restrict b, const double *restrict w,
                         double *restrict y)
{
    double *c0 = B + (size_t)ld * j, *c1 = c0 + ld, *c2 = c1 + ld, *c3 = c2 + ld;
    double *col[4] = {c0, c1, c2, c3};
    double b0 = b[j], b1 = b[j + 1], b2 = b[j + 2], b3 = b[j + 3];
    double a0 = a[j], a1 = a[j + 1], a2 = a[j + 2], a3 = a[j + 3];
    double w0 = w[j], w1 = w[j + 1], w2 = w[j + 2], w3 = w[j + 3];
    double s[4] = {0, 0, 0, 0};
    for (int c = 0; c < 3; c++)
        for (int i = j + c + 1; i < j + 4; i++) {
            double x = col[c][i] + a[i] * b[j + c] - b[i] * a[j + c];
            col[c][i] = x;
            y[i] += x * w[j + c];
            s[c] += x * w[i];
        }
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
#pragma omp simd reduction(+ : s0, s1, s2, s3)
    for (int i = j + 4; i < m; i++) {
        double x0 = c0[i] + a[i] * b0 - b[i] * a0;
        double x1 = c1[i] + a[i] * b1 - b[i] * a1;
        double x2 = c2[i] + a[i] * b2 - b[i] * a2;
        double x3 = c3[i] + a[i] * b3 - b[i] * a3;
        c0[i] = x0, c1[i] = x1, c2[i] = x2, c3[i] = x3;
        y[i] += x0 * w0 + x1 * w1 + x2 * w2 + x3 * w3;
        s0 += x0 * w[i], s1 += x1 * w[i], s2 += x2 * w[i], s3 += x3 * w[i];
    }
    y[j] -= s[0] + s0, y[j + 1] -= s[1] + s1, y[j + 2] -= s[2] + s2, y[j + 3] -= s3;
}

/* Step 1's pass over the trailing block B (m x m, its strict lower triangle, leading
 * dimension ld): B += a bᵀ - b aᵀ, the previous reflector's update (a its v, b its p),
 * and y = (B - Bᵀ) w with the updated B.  Column j of B adds B_ij w_j to y_i (i > j)
 * and takes Σ_i B_ij w_i from y_j. */
static void update_and_multiply(int m, double *restrict B, int ld, const double *restrict a,
                                const double *restrict b, const double *restrict w,
                                double *restrict y)
{
    for (int i = 0; i < m; i++)
        y[i] = 0;
    int j = 0;
    for (; j + 4 <= m; j += 4)
        four_columns(m, j, B, ld, a, b, w, y);
    /* the last (at most 3) columns, short: plain loops */
    for (; j < m; j++) {
        double *col = B + (size_t)ld * j, bj = b[j], aj = a[j], wj = w[j], s = 0;
        for (int i = j + 1; i < m; i++) {
            double x = col[i] + a[i] * bj - b[i] * aj;
            col[i] = x;
            y[i] += x * wj;
            s += x * w[i];
        }
        y[j] -= s;
    }
}

/* Step 1 on the strict lower triangle L (the upper one is -Lᵀ and never touched): it
 * becomes t_k on the subdiagonal and the reflectors' vectors below it (v_0 = 1 implied,
 * as dsytrd stores them), tau their τ.  Reflector k's update of the trailing block waits
 * for step k + 1's pass; work holds 3N doubles (its p, the pass's y, zeros). */
static void tridiagonalize(int N, double *A, double *tau, double *work)
{
    double *p = work, *y = p + N, *zero = y + N;
    memset(work, 0, 3 * (size_t)N * sizeof *work);
    for (int k = 0; k + 2 < N; k++) {
        double *x = &A[(k + 1) + (size_t)N * k];
        int m = N - k - 1;
        /* the previous reflector (v in column k - 1, 1 at row k) on column k */
        const double *v = k ? &A[(size_t)N * (k - 1)] : zero;
        for (int i = k + 1; i < N; i++)
            A[i + (size_t)N * k] += v[i] * p[k] - p[i];
        double beta;
        tau[k] = reflector(m, x, &beta);
        x[0] = 1; /* v, for the pass; t_k is put back below */
        double *B = &A[(k + 1) + (size_t)N * (k + 1)];
        update_and_multiply(m, B, N, v + k + 1, p + k + 1, x, y);
        for (int i = 0; i < m; i++)
            p[k + 1 + i] = tau[k] * y[i];
        x[0] = beta;
    }
    /* the last reflector's update of the last 2 x 2 block, its one entry below the
     * diagonal */
    if (N >= 4) {
        const double *v = &A[(size_t)N * (N - 3)];
        A[(N - 1) + (size_t)N * (N - 2)] += v[N - 1] * p[N - 2] - p[N - 1];
    }
}

/* W = Vᵀ Z for the block's V (m x kb, leading dimension m) and Z (m x N, leading
 * dimension ldz), W kb x N (leading dimension kb): column by column, twelve columns of V
 * at a time (twelve partial sums in registers) from the first row the first of them is
 * not zero on. */
static void project(int m, int kb, const double *V, int N, const double *Z, int ldz,
                    double *restrict W)
{
    for (int c = 0; c < N; c++) {
        const double *restrict z = Z + (size_t)ldz * c;
        double *w = W + (size_t)kb * c;
        int l = 0;
        for (; l + 12 <= kb; l += 12) {
            const double *v = V + (size_t)m * l;
            double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0, s6 = 0, s7 = 0, s8 = 0,
                   s9 = 0, s10 = 0, s11 = 0;
#pragma omp simd reduction(+ : s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, s10, s11)
            for (int i = l; i < m; i++) {
                const double *r = v + i;
                double x = z[i];
                s0 += r[0] * x, s1 += r[m] * x, s2 += r[2 * m] * x, s3 += r[3 * m] * x;
                s4 += r[4 * m] * x, s5 += r[5 * m] * x, s6 += r[6 * m] * x;
                s7 += r[7 * m] * x, s8 += r[8 * m] * x, s9 += r[9 * m] * x;
                s10 += r[10 * m] * x, s11 += r[11 * m] * x;
            }
            w[l] = s0, w[l + 1] = s1, w[l + 2] = s2, w[l + 3] = s3, w[l + 4] = s4;
            w[l + 5] = s5, w[l + 6] = s6, w[l + 7] = s7, w[l + 8] = s8, w[l + 9] = s9;
            w[l + 10] = s10, w[l + 11] = s11;
        }
        for (; l < kb; l++) {
            const double *v = V + (size_t)m * l;
            double s = 0;
#pragma omp simd reduction(+ : s)
            for (int i = l; i < m; i++)
                s += v[i] * z[i];
            w[l] = s;
        }
    }
}

/* z -= Y w for one column. */
static void subtract_one(int m, int kb, const double *Y, const double *w, double *restrict z)
{
    for (int l = 0; l < kb; l++) {
        const double *y = Y + (size_t)m * l;
        double a = w[l];
#pragma omp simd
        for (int i = 0; i < m; i++)
            z[i] -= y[i] * a;
    }
}

/* Z -= Y W (Y m x kb, W kb x N as project's, Z m x N), two columns of Z and twelve of
 * Y at a time (an odd last column of Z alone). */
static void subtract(int m, int kb, const double *Y, const double *W, int N, double *Z,
                     int ldz)
{
    for (int c = 0; c < N; c += 2) {
        if (c + 1 == N) { /* one column left */
            subtract_one(m, kb, Y, W + (size_t)kb * c, Z + (size_t)ldz * c);
            break;
        }
        double *restrict z0 = Z + (size_t)ldz * c, *restrict z1 = z0 + ldz;
        const double *w0 = W + (size_t)kb * c, *w1 = w0 + kb;
        int l = 0;
        for (; l + 12 <= kb; l += 12) {
            const double *y = Y + (size_t)m * l, *a = w0 + l, *b = w1 + l;
            double a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3], a4 = a[4], a5 = a[5],
                   a6 = a[6], a7 = a[7], a8 = a[8], a9 = a[9], a10 = a[10], a11 = a[11];
            double b0 = b[0], b1 = b[1], b2 = b[2], b3 = b[3], b4 = b[4], b5 = b[5],
                   b6 = b[6], b7 = b[7], b8 = b[8], b9 = b[9], b10 = b[10], b11 = b[11];
#pragma omp simd
            for (int i = 0; i < m; i++) {
                const double *r = y + i;
                z0[i] -= r[0] * a0 + r[m] * a1 + r[2 * m] * a2 + r[3 * m] * a3 +
                         r[4 * m] * a4 + r[5 * m] * a5 + r[6 * m] * a6 + r[7 * m] * a7 +
                         r[8 * m] * a8 + r[9 * m] * a9 + r[10 * m] * a10 + r[11 * m] * a11;
                z1[i] -= r[0] * b0 + r[m] * b1 + r[2 * m] * b2 + r[3 * m] * b3 +
                         r[4 * m] * b4 + r[5 * m] * b5 + r[6 * m] * b6 + r[7 * m] * b7 +
                         r[8 * m] * b8 + r[9 * m] * b9 + r[10 * m] * b10 + r[11 * m] * b11;
            }
        }
        for (; l < kb; l++) {
            const double *y = Y + (size_t)m * l;
            double a = w0[l], b = w1[l];
#pragma omp simd
            for (int i = 0; i < m; i++)
                z0[i] -= y[i] * a, z1[i] -= y[i] * b;
        }
    }
}

/* The block's T (kb x kb, upper triangular, leading dimension kb) for V (m x kb, unit
 * lower trapezoidal, leading dimension m): H_0 ... H_{kb-1} = I - V T Vᵀ (dlarft, forward,
 * columnwise), then Y = V T (m x kb). */
static void block_reflector(int m, int kb, const double *V, const double *tau, double *T,
                            double *Y)
{
    for (int l = 0; l < kb; l++) {
        double *t = T + (size_t)kb * l;
        const double *vl = V + (size_t)m * l;
        for (int q = 0; q < l; q++) {
            const double *vq = V + (size_t)m * q;
            double s = 0;
#pragma omp simd reduction(+ : s)
            for (int i = l; i < m; i++)
                s += vq[i] * vl[i];
            t[q] = -tau[l] * s;
        }
        /* t = T[0:l, 0:l] t, top down (T upper triangular) */
        for (int q = 0; q < l; q++) {
            double s = 0;
            for (int r = q; r < l; r++)
                s += T[q + (size_t)kb * r] * t[r];
            t[q] = s;
        }
        t[l] = tau[l];
        for (int q = l + 1; q < kb; q++)
            t[q] = 0;
    }
    /* Y = V T as 0 - V (-T) by subtract, T's zeros under the diagonal and V's above it
     * included: multiplying them costs less than the short loops that would skip them */
    for (int i = 0; i < kb * kb; i++)
        T[i] = -T[i];
    memset(Y, 0, (size_t)m * kb * sizeof *Y);
    subtract(m, kb, V, T, kb, Y, m);
}

/* Step 3 for small N: Z = Q Z for Q = H_0 ... H_{N-3}, one reflector at a time (the
 * last first), in plain loops: at these lengths a vectorized loop's set-up costs more
 * than it saves. */
static void apply_reflectors(int N, const double *A, const double *tau, double *Z)
{
    for (int k = N - 3; k >= 0; k--) {
        if (tau[k] == 0)
            continue;
        const double *v = &A[(k + 1) + (size_t)N * k];
        int m = N - k - 1;
        for (int c = 0; c < N; c++) {
            double *restrict z = &Z[(k + 1) + (size_t)N * c];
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

/* Step 3: Z = Q Z for Q = H_0 ... H_{N-3}, block by block (nb = BLOCK reflectors) from
 * the last one, each applied as Z -= (V T)(Vᵀ Z) on the rows it acts on.  VY: 2 N nb
 * doubles for V and V T; TW: nb² + N nb for T and Vᵀ Z. */
static void apply_blocks(int N, const double *A, const double *tau, double *Z, double *VY,
                         double *TW)
{
    int nref = N - 2, nb = BLOCK;
    double *V = VY, *Y = V + (size_t)N * nb, *T = TW, *W = T + nb * nb;
    for (int k0 = (nref - 1) / nb * nb; k0 >= 0; k0 -= nb) {
        int kb = nref - k0 < nb ? nref - k0 : nb, m = N - k0 - 1;
        /* V's column l: reflector k0 + l on rows k0 + 1.., 1 at row l of the block */
        for (int l = 0; l < kb; l++) {
            double *v = V + (size_t)m * l;
            const double *stored = &A[(k0 + 1) + (size_t)N * (k0 + l)];
            for (int i = 0; i < l; i++)
                v[i] = 0;
            v[l] = 1;
            for (int i = l + 1; i < m; i++)
                v[i] = stored[i];
        }
        block_reflector(m, kb, V, tau + k0, T, Y);
        project(m, kb, V, N, &Z[k0 + 1], N, W);
        subtract(m, kb, Y, W, N, &Z[k0 + 1], N);
    }
}

int spti_skew_eigen(int N, double *A, double *sigma, double *Z, double *UV, double *scratch)
{
    int n = N / 2;
    double *tau = scratch, *d = tau + N, *e = d + n, *work = e + n;
    int *iwork = (int *)(work + 3 * (size_t)n * n + 4 * (size_t)n);
    double *U = UV, *VT = UV + (size_t)n * n;
    tridiagonalize(N, A, tau, work);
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
    double h = sqrt(0.5);
    for (int k = 0; k < n; k++) {
        sigma[k] = d[k];
        double *re = &Z[(size_t)N * (2 * k)], *im = re + N;
        for (int i = 0; i < n; i++) {
            re[2 * i] = h * U[i + (size_t)n * k], re[2 * i + 1] = 0;
            im[2 * i] = 0, im[2 * i + 1] = h * VT[k + (size_t)n * i];
        }
    }
    /* U and VT are spent: step 3's blocks of reflectors live in UV (N²/2 doubles,
     * 2 N BLOCK of them from N = 4 BLOCK), their T and products in the work area; below
     * that the blocks' overhead outweighs what they save */
    if (N >= 4 * BLOCK)
        apply_blocks(N, A, tau, Z, UV, work);
    else
        apply_reflectors(N, A, tau, Z);
    return 0;
}
