/* The full linearized problem (DESIGN Sec. 8): Q(s) x = (s² M̂ + s Ĉ + K̂) x = 0 with
 * Ĉ = gyroscopic + damping, at the current linearization.
 *
 * Written in the undamped modes' basis x = Φ u (ΦᵀM̂Φ = I, ΦᵀK̂Φ = Λ from modes.c), Q
 * becomes s² I + s G + Λ with G = ΦᵀĈΦ, and with the state z = [D u; s u],
 * D = diag(√|λ_j|), the first-order matrix
 *     A = [[0, D], [-Λ D⁻¹, -G]],   A z = s z,
 * whose two off-diagonal blocks have entries of the same size (±√|λ_j|): a standard
 * eigenproblem for LAPACK dgeev (right and left vectors), half the work of the QZ
 * algorithm (dggev) on the pencil [[0, I], [-K̂, -Ĉ]] - s diag(I, M̂), and no new
 * factorization: the reduction by M̂ is the one the undamped modes already did (dsygv,
 * M̂'s Cholesky factor), so the full problem is as accurate as they are.  For Ĉ skew
 * and K̂ positive definite A is skew-symmetric, its roots imaginary to round-off and
 * its left vectors its right ones.  The right vector is u (from whichever half of z is
 * larger), the left one the lower half of A's left vector (wᴴA = s wᴴ gives
 * w_2ᴴ Q̃(s) = 0).  With Ĉ = 0 exactly (planar mechanisms, gyro = 0) there is nothing to
 * solve: s = iω_j or √(-λ_j), x = y = φ_j, bit for bit the undamped modes. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef CMPLX /* C11, but glibc defines it for GCC only (not for clang) */
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif

#include <lapacke.h>

#include "src/base/skew.h"
#include "src/solve/data.h"

double spti_full_ws_bytes(int n)
{
    /* the sizes of spti_full_ws_alloc's two big blocks and of the skew solver's work, in
     * double */
    double nn = (double)n * n, N = 2.0 * n, n1 = n + 1.0;
    return (3 * N * N + nn + 2 * N + 9 * n1 + 3 * nn) * sizeof(double) +
           (7 * nn + 3 * n1) * sizeof(double _Complex);
}

int spti_full_ws_alloc(spti_full_ws *w, int n)
{
    size_t nn = (size_t)n * (size_t)n, N = 2 * (size_t)n, n1 = (size_t)n + 1;
    memset(w, 0, sizeof *w);
    w->A = calloc(3 * N * N + nn + 2 * N + 9 * n1, sizeof *w->A);
    w->s = calloc(7 * nn + 3 * n1, sizeof *w->s);
    w->pick = calloc(N + 1, sizeof *w->pick);
    w->kind = calloc(n1, sizeof *w->kind);
    w->cluster = calloc(n1, sizeof *w->cluster);
    w->ipiv = calloc(n1, sizeof *w->ipiv);
    w->defective = calloc(2 * n1, 1);
    w->rwork = calloc(2 * n1, sizeof *w->rwork);
    if (!w->A || !w->s || !w->pick || !w->kind || !w->cluster || !w->ipiv || !w->defective ||
        !w->rwork)
        return -1;
    w->splits = w->defective + n1;
    w->VL = w->A + N * N, w->VR = w->VL + N * N, w->G = w->VR + N * N;
    w->wr = w->G + nn, w->wi = w->wr + N;
    double *v = w->wi + N;
    double **vecs[] = {&w->freq,  &w->growth, &w->zeta,  &w->dscale,
                       &w->shift, &w->dir_q,  &w->dir_v, &w->dir_a,  &w->out};
    for (size_t k = 0; k < sizeof vecs / sizeof *vecs; k++, v += n1)
        *vecs[k] = v;
    w->den = w->s + n1, w->ds = w->den + n1, w->X = w->ds + n1;
    w->Y = w->X + nn, w->U = w->Y + nn, w->V = w->U + nn;
    w->dQx = w->V + nn, w->P = w->dQx + nn, w->R = w->P + nn;
    /* dgeev on 2n and zgeev on a cluster of at most n roots: optimal work, asked once */
    int Ni = 2 * n;
    double opt = 0;
    w->lwork = 4 * Ni > 1 ? 4 * Ni : 1;
    if (spti_skew_scratch(Ni) > w->lwork) /* the skew solver's, 3n² + 12n */
        w->lwork = (int)spti_skew_scratch(Ni);
    if (LAPACKE_dgeev_work(LAPACK_COL_MAJOR, 'V', 'V', Ni, w->A, Ni, w->wr, w->wi, w->VL, Ni,
                           w->VR, Ni, &opt, -1) == 0 &&
        opt > w->lwork)
        w->lwork = (int)opt;
    double complex zopt = 0, none = 0;
    w->lzwork = 2 * n > 1 ? 2 * n : 1;
    if (LAPACKE_zgeev_work(LAPACK_COL_MAJOR, 'N', 'N', n, w->P, n, w->ds, &none, 1, &none, 1,
                           &zopt, -1, w->rwork) == 0 &&
        creal(zopt) > w->lzwork)
        w->lzwork = (int)creal(zopt);
    w->work = malloc((size_t)w->lwork * sizeof *w->work);
    w->zwork = malloc((size_t)w->lzwork * sizeof *w->zwork);
    return w->work && w->zwork ? 0 : -1;
}

void spti_full_ws_free(spti_full_ws *w)
{
    void *blocks[] = {w->A,    w->s,         w->pick,  w->kind, w->cluster,
                      w->ipiv, w->defective, w->rwork, w->work, w->zwork};
    for (size_t i = 0; i < sizeof blocks / sizeof *blocks; i++)
        free(blocks[i]);
    memset(w, 0, sizeof *w);
}

/* ------------------------------------------------------------- the roots ---- */

/* Ĉ is exactly zero (planar mechanisms, or Ĉ not formed). */
static int gyro_is_zero(const spt_data *d)
{
    for (int i = 0; i < d->nd * d->nd; i++)
        if (d->C[i] != 0)
            return 0;
    return 1;
}

/* G = Φᵀ Ĉ Φ (m x m for m modes; scratch: A, at least 2 m x m).  With closed loops Ĉ
 * and the undamped modes Φ are those of the independent directions (kkt.c). */
static void modal_gyro(spt_data *d)
{
    int n = d->nd;
    double *CP = d->full.A, *Pt = d->full.A + (size_t)n * n, *G = d->full.G;
    const double *P = d->kkt.m ? d->kkt.phir : d->phi, *C = d->C;
    /* Both products by column updates (axpy), which the compiler vectorizes: CP = C P,
     * then G = Pᵀ (CP) with Pᵀ stored; each G_ij still sums over k in order, as a dot
     * would. */
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            Pt[j + (size_t)n * i] = P[i + (size_t)n * j];
    const double *A[2] = {C, Pt}, *B[2] = {P, CP};
    double *out[2] = {CP, G};
    for (int pass = 0; pass < 2; pass++)
        for (int j = 0; j < n; j++) {
            double *restrict o = &out[pass][(size_t)n * j];
            for (int i = 0; i < n; i++)
                o[i] = 0;
            for (int k = 0; k < n; k++) {
                const double *restrict a = &A[pass][(size_t)n * k];
                double b = B[pass][k + (size_t)n * j];
                for (int i = 0; i < n; i++)
                    o[i] += a[i] * b;
            }
        }
}

/* Root k of dgeev is kept before root l: ascending Im s, then descending Re s, then by
 * index (deterministic). */
static int before(const spti_full_ws *w, int k, int l)
{
    double fk = fmax(w->wi[k], 0), fl = fmax(w->wi[l], 0);
    if (fk != fl)
        return fk < fl;
    if (w->wr[k] != w->wr[l])
        return w->wr[k] > w->wr[l];
    return k < l;
}

static void sort_picks(spti_full_ws *w, int *p, int count)
{
    for (int a = 1; a < count; a++) {
        int k = p[a], b = a;
        for (; b > 0 && before(w, k, p[b - 1]); b--)
            p[b] = p[b - 1];
        p[b] = k;
    }
}

/* The n roots kept (DESIGN Sec. 8): every Im s > 0 of dgeev's output, and of the real
 * ones the half with the largest Re s; sorted by frequency, then growth. */
static void pick_roots(spti_full_ws *w, int n)
{
    int N = 2 * n, nc = 0, nr = 0;
    int *p = w->pick;
    for (int k = 0; k < N; k++)
        if (w->wi[k] > 0)
            p[nc++] = k;
    for (int k = 0; k < N; k++)
        if (w->wi[k] == 0)
            p[nc + nr++] = k;
    /* the reals by descending Re s (they all have Im s = 0), the first half kept */
    sort_picks(w, p + nc, nr);
    sort_picks(w, p, n);
}

/* The right and left modal vectors u, v of kept root k from dgeev's 2n-vectors. */
static void modal_vectors(spti_full_ws *w, int n, int k, double complex *u, double complex *v)
{
    int N = 2 * n;
    int pair = w->wi[k] > 0;
    const double *zr = &w->VR[(size_t)N * k], *zi = pair ? zr + N : NULL;
    const double *lr = &w->VL[(size_t)N * k], *li = pair ? lr + N : NULL;
    double top = 0, bot = 0;
    for (int i = 0; i < n; i++) {
        double a = pair ? zi[i] : 0, b = pair ? zi[n + i] : 0;
        top += zr[i] * zr[i] + a * a;
        bot += zr[n + i] * zr[n + i] + b * b;
    }
    /* z = [D u; s u]: u from the larger half (the lower one is 0 for s = 0) */
    for (int i = 0; i < n; i++) {
        if (bot >= top)
            u[i] = CMPLX(zr[n + i], pair ? zi[n + i] : 0);
        else
            u[i] = CMPLX(zr[i], pair ? zi[i] : 0) / w->dscale[i];
        v[i] = CMPLX(lr[n + i], pair ? li[n + i] : 0);
    }
}

/* Scale the modal vector u (m) and x = Φu (n) to uᴴu = xᴴM̂x = 1 with x's largest
 * component real positive (the first of equal ones, as the undamped φ_j). */
static void normalize(int m, int n, double complex *u, double complex *x)
{
    double nu = 0;
    int imax = 0;
    for (int i = 0; i < m; i++)
        nu += creal(u[i] * conj(u[i]));
    for (int i = 0; i < n; i++)
        if (cabs(x[i]) > cabs(x[imax]) * (1 + 1e-12))
            imax = i;
    double ax = cabs(x[imax]);
    double complex f = (ax > 0 ? conj(x[imax]) / ax : 1) / sqrt(nu);
    for (int i = 0; i < m; i++)
        u[i] *= f;
    for (int i = 0; i < n; i++)
        x[i] *= f;
    x[imax] = creal(x[imax]);
}

/* x = Φ u: the shapes of all n coordinates (with closed loops d->phi = N φ_r, n x nd,
 * so that the dependent joints move too); re, im: n doubles of scratch each.  Real
 * column updates (Φ is real), which the compiler can keep in registers and vectorize. */
static void physical(const spt_data *d, const double complex *u, double complex *x,
                     double *restrict re, double *restrict im)
{
    int n = d->n;
    for (int i = 0; i < n; i++)
        re[i] = im[i] = 0;
    /* four columns per sweep of re and im (each sum still in order of k): a quarter of
     * the loads and stores */
    int k = 0;
    for (; k + 4 <= d->nd; k += 4) {
        const double *restrict p0 = &d->phi[(size_t)n * k], *restrict p1 = p0 + n;
        const double *restrict p2 = p1 + n, *restrict p3 = p2 + n;
        double a0 = creal(u[k]), a1 = creal(u[k + 1]), a2 = creal(u[k + 2]), a3 = creal(u[k + 3]);
        double b0 = cimag(u[k]), b1 = cimag(u[k + 1]), b2 = cimag(u[k + 2]), b3 = cimag(u[k + 3]);
        for (int i = 0; i < n; i++) {
            re[i] = re[i] + p0[i] * a0 + p1[i] * a1 + p2[i] * a2 + p3[i] * a3;
            im[i] = im[i] + p0[i] * b0 + p1[i] * b1 + p2[i] * b2 + p3[i] * b3;
        }
    }
    for (; k < d->nd; k++) {
        const double *restrict p = &d->phi[(size_t)n * k];
        double a = creal(u[k]), b = cimag(u[k]);
        for (int i = 0; i < n; i++) {
            re[i] += p[i] * a;
            im[i] += p[i] * b;
        }
    }
    for (int i = 0; i < n; i++)
        x[i] = CMPLX(re[i], im[i]);
}

/* A is skew-symmetric when Ĉ is (no joint has a damper: Ĉ is then gyroscopic, skew in
 * exact arithmetic, and its symmetric part round-off, which is dropped) and K̂ is
 * positive definite with every λ_j above the floor of dscale (so that -λ_j / d_j =
 * -d_j): then skew.c solves it (at n = 32 in a quarter of dgeev's instructions). */
static int skew_structure(const spt_data *d, double lscale)
{
    for (int j = 0; j < d->nd; j++)
        if (!(d->lambda[j] > 1e-16 * lscale))
            return 0;
    for (int b = 1; b <= d->m->nbody; b++)
        if (d->pr.geom[b].damping != 0)
            return 0;
    return 1;
}

/* The first-order matrix A = [[0, D], [-Λ D⁻¹, -G]] into w->A (skew: G's skew part and
 * -D for -Λ D⁻¹, their round-off values). */
static void first_order_matrix(spt_data *d, int skew)
{
    int n = d->nd, N = 2 * n;
    spti_full_ws *w = &d->full;
    memset(w->A, 0, (size_t)N * N * sizeof *w->A);
    for (int j = 0; j < n; j++) {
        w->A[j + (size_t)N * (n + j)] = w->dscale[j];
        w->A[(n + j) + (size_t)N * j] = skew ? -w->dscale[j] : -d->lambda[j] / w->dscale[j];
        for (int i = 0; i < n; i++) {
            double g = w->G[i + n * j];
            w->A[(n + i) + (size_t)N * (n + j)] = skew ? -0.5 * (g - w->G[j + n * i]) : -g;
        }
    }
}

/* The skew case in dgeev's output format (wr, wi, VR; VL = VR). */
static int skew_roots(spt_data *d)
{
    int n = d->nd, N = 2 * n;
    spti_full_ws *w = &d->full;
    int info = spti_skew_eigen(N, w->A, w->wr, w->VR, w->VL, w->work);
    if (info != 0)
        return spti_data_fail(d, SPT_ELAPACK,
                              "the bidiagonal SVD of the full problem failed (info %d)", info);
    for (int k = n - 1; k >= 0; k--) {
        double sigma = w->wr[k];
        w->wr[2 * k] = w->wr[2 * k + 1] = 0;
        w->wi[2 * k] = sigma;
        w->wi[2 * k + 1] = -sigma;
    }
    memcpy(w->VL, w->VR, (size_t)N * N * sizeof *w->VL);
    return SPT_OK;
}

/* The general case: dgeev on A = [[0, D], [-Λ D⁻¹, -G]]. */
static int first_order_roots(spt_data *d, double lscale)
{
    int n = d->nd, N = 2 * n, ld = d->n; /* m = nd modes; u, v columns of length ld */
    spti_full_ws *w = &d->full;
    modal_gyro(d);
    for (int j = 0; j < n; j++) {
        double a = sqrt(fmax(fabs(d->lambda[j]), 1e-16 * lscale));
        w->dscale[j] = a > 0 ? a : 1;
    }
    int skew = skew_structure(d, lscale);
    first_order_matrix(d, skew);
    if (skew) {
        int status = skew_roots(d);
        if (status)
            return status;
    } else {
        int info = LAPACKE_dgeev_work(LAPACK_COL_MAJOR, 'V', 'V', N, w->A, N, w->wr, w->wi,
                                      w->VL, N, w->VR, N, w->work, w->lwork);
        if (info != 0)
            return spti_data_fail(d, SPT_ELAPACK, "dgeev failed on the full problem (info %d)",
                                  info);
    }
    pick_roots(w, n);
    for (int j = 0; j < n; j++) {
        int k = w->pick[j];
        w->s[j] = CMPLX(w->wr[k], fmax(w->wi[k], 0));
        modal_vectors(w, n, k, &w->U[(size_t)ld * j], &w->V[(size_t)ld * j]);
    }
    return SPT_OK;
}

/* Ĉ = 0: the undamped modes are the full ones, x = y = φ (already normalized). */
static void undamped_roots(spt_data *d)
{
    int n = d->n, m = d->nd;
    spti_full_ws *w = &d->full;
    memset(w->G, 0, (size_t)m * m * sizeof *w->G);
    for (int j = 0; j < m; j++) {
        double l = d->lambda[j];
        w->s[j] = l >= 0 ? CMPLX(0, d->omega[j]) : CMPLX(sqrt(-l), 0);
        for (int i = 0; i < n; i++) {
            size_t at = i + (size_t)n * j;
            w->U[at] = w->V[at] = i == j;
            w->X[at] = w->Y[at] = d->phi[at];
        }
    }
}

/* The projection vᴴ (2 s I + G) u = yᴴ (2 s M̂ + Ĉ) x of modal vectors. */
static double complex derivative_of_q(const spt_data *d, double complex s,
                                       const double complex *v, const double complex *u)
{
    int n = d->nd;
    const double *G = d->full.G;
    /* vᴴ G u as Σ_k u_k (vᴴ G_k) over G's columns, which streams them */
    double complex r = 0;
    for (int i = 0; i < n; i++)
        r += conj(v[i]) * (2 * s * u[i]);
    for (int k = 0; k < n; k++) {
        const double *g = &G[(size_t)n * k];
        double re = 0, im = 0;
        for (int i = 0; i < n; i++)
            re += g[i] * creal(v[i]), im -= g[i] * cimag(v[i]);
        r += CMPLX(re, im) * u[k];
    }
    return r;
}

double spti_full_defect_scale(const spt_data *d)
{
    double g = 0;
    for (int i = 0; i < d->nd * d->nd; i++)
        g += d->full.G[i] * d->full.G[i];
    return 2 * d->full.sscale + sqrt(g);
}

/* A cluster's r x r matrix R_ab = v_aᴴ (2 s I + G) u_b at its mean root s, into R. */
void spti_full_cluster_matrix(const spt_data *d, int j0, int r, double complex *R)
{
    int n = d->n;
    const spti_full_ws *w = &d->full;
    double complex s = 0;
    for (int k = 0; k < r; k++)
        s += w->s[j0 + k] / r;
    for (int b = 0; b < r; b++)
        for (int a = 0; a < r; a++)
            R[a + r * b] = derivative_of_q(d, s, &w->V[(size_t)n * (j0 + a)],
                                           &w->U[(size_t)n * (j0 + b)]);
}

/* The smallest singular value of a cluster's R, estimated as ‖R‖₁ / cond₁(R) (zgetrf,
 * zgecon; R is overwritten by its LU factors).  0 if R is singular. */
static double smallest_singular(spt_data *d, int r, double complex *R)
{
    spti_full_ws *w = &d->full;
    double norm = 0;
    for (int b = 0; b < r; b++) {
        double col = 0;
        for (int a = 0; a < r; a++)
            col += cabs(R[a + r * b]);
        norm = fmax(norm, col);
    }
    if (LAPACKE_zgetrf_work(LAPACK_COL_MAJOR, r, r, R, r, w->ipiv) != 0)
        return 0;
    double rcond = 0;
    if (LAPACKE_zgecon_work(LAPACK_COL_MAJOR, '1', r, R, r, norm, &rcond, w->zwork,
                            w->rwork) != 0)
        return 0;
    return rcond * norm;
}

/* Clusters of repeated roots, and which of them are defective. */
static void classify_clusters(spt_data *d)
{
    int n = d->nd;
    spti_full_ws *w = &d->full;
    double tol = d->opts.cluster_tol * w->sscale, dscale = spti_full_defect_scale(d);
    for (int j0 = 0; j0 < n;) {
        int r = 1;
        while (j0 + r < n && cabs(w->s[j0 + r] - w->s[j0 + r - 1]) <= tol)
            r++;
        double smin;
        if (r == 1) {
            smin = cabs(w->den[j0]);
        } else {
            spti_full_cluster_matrix(d, j0, r, w->R);
            smin = smallest_singular(d, r, w->R);
        }
        for (int k = 0; k < r; k++) {
            w->cluster[j0 + k] = j0;
            w->defective[j0 + k] = !(smin > d->opts.defect_tol * dscale);
        }
        j0 += r;
    }
}

/* Frequencies, growth rates, damping ratios, kinds. */
static void classify_roots(spt_data *d)
{
    spti_full_ws *w = &d->full;
    double tol = d->opts.stability_tol * w->sscale;
    double real_tol = sqrt(d->opts.stability_tol) * w->sscale;
    w->n_unstable = 0;
    for (int j = 0; j < d->nd; j++) {
        double sr = creal(w->s[j]), si = cimag(w->s[j]), a = cabs(w->s[j]);
        /* + 0.0: no negative zeros (-0 / |s| for an undamped root) */
        w->freq[j] = si + 0.0;
        w->growth[j] = sr + 0.0;
        w->zeta[j] = a > 0 ? -sr / a + 0.0 : 0;
        if (si > 0)
            w->kind[j] = sr > tol ? SPT_FULL_FLUTTER : SPT_FULL_STABLE;
        else
            w->kind[j] = sr > real_tol ? SPT_FULL_DIVERGENCE : SPT_FULL_OVERDAMPED;
        w->n_unstable += w->kind[j] == SPT_FULL_FLUTTER || w->kind[j] == SPT_FULL_DIVERGENCE;
    }
}

int spt_full_modes(spt_data *d)
{
    if (!d)
        return SPT_EINVAL;
    /* n coordinates, m = nd modes (fewer with closed loops: M̂, K̂, Ĉ live on the
     * loops' independent directions) */
    int n = d->n, m = d->nd;
    spti_full_ws *w = &d->full;
    w->solved = 0;
    w->splits_known = 0;
    if (!d->linearized || memcmp(d->q, d->q_lin, (size_t)n * sizeof *d->q) != 0)
        return spti_data_fail(d, SPT_EINVAL,
                              "no linearization for the current state: call spt_equilibrium "
                              "or spt_linearize first");
    double lscale = d->param[0] * d->param[0];
    for (int j = 0; j < m; j++)
        lscale = fmax(lscale, fabs(d->lambda[j]));
    int undamped = w->undamped = gyro_is_zero(d);
    if (undamped) {
        undamped_roots(d);
    } else {
        int status = first_order_roots(d, lscale);
        if (status)
            return status;
    }
    w->sscale = fabs(d->param[0]);
    for (int j = 0; j < m; j++) {
        double complex *u = &w->U[(size_t)n * j], *v = &w->V[(size_t)n * j];
        double complex *x = &w->X[(size_t)n * j], *y = &w->Y[(size_t)n * j];
        if (!undamped) {
            physical(d, u, x, w->dir_q, w->dir_v);
            physical(d, v, y, w->dir_q, w->dir_v);
            normalize(m, n, u, x);
            normalize(m, n, v, y);
        }
        w->sscale = fmax(w->sscale, cabs(w->s[j]));
    }
    for (int j = 0; j < m; j++)
        w->den[j] = derivative_of_q(d, w->s[j], &w->V[(size_t)n * j], &w->U[(size_t)n * j]);
    for (int i = 0; i < n * m * 2; i++)
        if (!isfinite(((const double *)w->X)[i]) || !isfinite(((const double *)w->Y)[i]))
            return spti_data_fail(d, SPT_ELAPACK, "the full problem's vectors are not finite");
    classify_clusters(d);
    classify_roots(d);
    w->solved = 1;
    return SPT_OK;
}

/* ------------------------------------------------------------ accessors ---- */

const double *spt_full_s(const spt_data *d) { return d ? (const double *)d->full.s : NULL; }
const double *spt_full_freq(const spt_data *d) { return d ? d->full.freq : NULL; }
const double *spt_full_growth(const spt_data *d) { return d ? d->full.growth : NULL; }
const double *spt_full_zeta(const spt_data *d) { return d ? d->full.zeta : NULL; }
int spt_full_n_unstable(const spt_data *d) { return d ? d->full.n_unstable : 0; }

const double *spt_full_vectors(const spt_data *d, int left)
{
    if (!d)
        return NULL;
    return (const double *)(left ? d->full.Y : d->full.X);
}

static int mode_ok(const spt_data *d, int j)
{
    return d && j >= 1 && j <= d->nd && d->full.solved;
}

int spt_full_mode_kind(const spt_data *d, int j)
{
    return mode_ok(d, j) ? d->full.kind[j - 1] : -1;
}

int spt_full_mode_defective(const spt_data *d, int j)
{
    return mode_ok(d, j) ? d->full.defective[j - 1] : 0;
}

int spt_full_mode_repeated(const spt_data *d, int j)
{
    if (!mode_ok(d, j))
        return 0;
    const spti_full_ws *w = &d->full;
    j--;
    return w->cluster[j] != j || (j + 1 < d->nd && w->cluster[j + 1] == w->cluster[j]);
}

int spt_full_mode_splits(const spt_data *d, int j)
{
    if (!spt_full_mode_repeated(d, j))
        return 0;
    /* before any sensitivity at this solve nothing says the cluster moves together */
    return !d->full.splits_known || d->full.splits[j - 1];
}
