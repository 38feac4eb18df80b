/* The undamped modes (paper Eq. 16, DESIGN Sec. 4): K̂ φ = λ M̂ φ, φᵀ M̂ φ = 1, ω = √λ
 * (minus the growth rate for an unstable mode).
 *
 * Two LAPACK paths to the same reduction M̂ = UᵀU, A = U⁻ᵀ K̂ U⁻¹, φ = U⁻¹ z: dsygv
 * (tridiagonal QL, dsteqr) below MRRR_FROM joints, and from there dsyevr (MRRR,
 * dstemr), which needs O(n²) instead of O(n³) for the tridiagonal eigenvectors: at n =
 * 128 it takes half of dsygv's instructions (39 M against 78 M, callgrind), while below
 * 32 its fixed cost loses (8.2 k against 6.7 k at n = 2).  The examples all stay on
 * dsygv. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>
#include <lapacke.h>

#include "src/solve/data.h"

enum { MRRR_FROM = 32 };

int spti_modes_ws_alloc(spti_modes_ws *w, int n)
{
    w->B = calloc((size_t)n * (size_t)n + 1, sizeof *w->B);
    w->A = n >= MRRR_FROM ? calloc((size_t)n * (size_t)n, sizeof *w->A) : NULL;
    if (!w->B || (n >= MRRR_FROM && !w->A))
        return -1;
    /* the optimal work space for n, asked once */
    double opt = 0, lambda = 0;
    int iopt = 0, found = 0;
    w->lwork = 3 * n > 1 ? 3 * n : 1;
    w->liwork = 0;
    if (n < MRRR_FROM) {
        if (LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'U', n, w->B, n, w->B, n, &lambda,
                               &opt, -1) == 0 &&
            opt > w->lwork)
            w->lwork = (int)opt;
    } else {
        w->lwork = 26 * n;
        w->liwork = 10 * n;
        if (LAPACKE_dsyevr_work(LAPACK_COL_MAJOR, 'V', 'A', 'U', n, w->A, n, 0, 0, 0, 0, 0,
                                &found, &lambda, w->B, n, &iopt, &opt, -1, &iopt, -1) == 0) {
            if (opt > w->lwork)
                w->lwork = (int)opt;
            if (iopt > w->liwork)
                w->liwork = iopt;
        }
        w->liwork += 2 * n; /* the support indices */
    }
    w->work = malloc((size_t)w->lwork * sizeof *w->work);
    w->iwork = w->liwork ? malloc((size_t)w->liwork * sizeof *w->iwork) : NULL;
    return w->work && (!w->liwork || w->iwork) ? 0 : -1;
}

void spti_modes_ws_free(spti_modes_ws *w)
{
    free(w->B);
    free(w->A);
    free(w->work);
    free(w->iwork);
    w->B = w->A = w->work = NULL;
    w->iwork = NULL;
}

/* K̂ φ = λ M̂ φ by MRRR (dsyevr): LAPACK's dsygv with the tridiagonal solver swapped.
 * info as dsygv's: n + i when M̂'s leading minor i is not positive definite. */
static int generalized_mrrr(spti_modes_ws *w, int n, const double *K, double *lambda,
                            double *vec)
{
    memcpy(w->A, K, (size_t)n * (size_t)n * sizeof *K);
    int info = LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', n, w->B, n);
    if (info > 0)
        return n + info;
    if (info || (info = LAPACKE_dsygst_work(LAPACK_COL_MAJOR, 1, 'U', n, w->A, n, w->B, n)))
        return info;
    int found = 0, *support = w->iwork + (w->liwork - 2 * n);
    info = LAPACKE_dsyevr_work(LAPACK_COL_MAJOR, 'V', 'A', 'U', n, w->A, n, 0, 0, 0, 0, 0,
                               &found, lambda, vec, n, support, w->work, w->lwork, w->iwork,
                               w->liwork - 2 * n);
    if (info)
        return info;
    if (found != n)
        return -1;
    cblas_dtrsm(CblasColMajor, CblasLeft, CblasUpper, CblasNoTrans, CblasNonUnit, n, n, 1.0,
                w->B, n, vec, n);
    return 0;
}

int spti_modes_solve(spt_data *d, const double *K, const double *M, double stability_tol)
{
    return spti_modes_solve_dim(d, d->n, K, M, stability_tol, d->phi);
}

int spti_modes_solve_dim(spt_data *d, int n, const double *K, const double *M,
                         double stability_tol, double *vec)
{
    size_t nn = (size_t)n * (size_t)n;
    memcpy(d->modes.B, M, nn * sizeof *M);
    int info;
    if (n >= MRRR_FROM) {
        info = generalized_mrrr(&d->modes, n, K, d->lambda, vec);
    } else {
        memcpy(vec, K, nn * sizeof *K);
        info = LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'U', n, vec, n, d->modes.B, n,
                                  d->lambda, d->modes.work, d->modes.lwork);
    }
    if (info > n && n < d->n)
        /* the reduced problem of a model with closed loops */
        return spti_data_fail(d, SPT_EMASS,
                              "the mass matrix on the loops' independent directions is not "
                              "positive definite (leading minor %d): does every motion the "
                              "loops allow move some mass?",
                              info - n);
    if (info > n) {
        const spt_model *m = d->m;
        return spti_data_fail(d, SPT_EMASS,
                         "mass matrix is not positive definite at joint '%s' (leading minor "
                         "%d): does every free joint move some mass?",
                         m->bodies[m->free_body[info - n - 1]].joint.name, info - n);
    }
    if (info != 0)
        return spti_data_fail(d, SPT_ELAPACK, "%s failed (info %d)", n >= MRRR_FROM ? "dsyevr" : "dsygv", info);
    /* Deterministic mode shapes: the largest component of each is positive. */
    for (int j = 0; j < n; j++) {
        double *p = &vec[(size_t)n * j];
        int imax = 0;
        for (int i = 1; i < n; i++)
            if (fabs(p[i]) > fabs(p[imax]) * (1 + 1e-12))
                imax = i;
        if (p[imax] < 0)
            for (int i = 0; i < n; i++)
                p[i] = -p[i];
    }
    double scale = d->param[0] * d->param[0];
    for (int j = 0; j < n; j++)
        scale = fmax(scale, fabs(d->lambda[j]));
    d->n_unstable = 0;
    for (int j = 0; j < n; j++) {
        double l = d->lambda[j];
        d->omega[j] = l >= 0 ? sqrt(l) : -sqrt(-l);
        if (l < -stability_tol * scale)
            d->n_unstable++;
    }
    return SPT_OK;
}
