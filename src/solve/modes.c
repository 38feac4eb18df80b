/* The undamped modes (paper Eq. 16, DESIGN Sec. 4): K̂ φ = λ M̂ φ with LAPACK dsygv,
 * φᵀ M̂ φ = 1, ω = √λ (minus the growth rate for an unstable mode). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "src/solve/data.h"

int spti_modes_ws_alloc(spti_modes_ws *w, int n)
{
    w->B = calloc((size_t)n * (size_t)n + 1, sizeof *w->B);
    if (!w->B)
        return -1;
    /* dsygv's optimal work space for n, asked once */
    double opt = 0, lambda = 0;
    w->lwork = 3 * n > 1 ? 3 * n : 1;
    if (LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'U', n, w->B, n, w->B, n, &lambda, &opt,
                           -1) == 0 &&
        opt > w->lwork)
        w->lwork = (int)opt;
    w->work = malloc((size_t)w->lwork * sizeof *w->work);
    return w->work ? 0 : -1;
}

void spti_modes_ws_free(spti_modes_ws *w)
{
    free(w->B);
    free(w->work);
    w->B = w->work = NULL;
}

int spti_modes_solve(spt_data *d, const double *K, const double *M, double stability_tol)
{
    return spti_modes_solve_dim(d, d->n, K, M, stability_tol, d->phi);
}

int spti_modes_solve_dim(spt_data *d, int n, const double *K, const double *M,
                         double stability_tol, double *vec)
{
    size_t nn = (size_t)n * (size_t)n;
    memcpy(vec, K, nn * sizeof *K);
    memcpy(d->modes.B, M, nn * sizeof *M);
    int info = LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'U', n, vec, n, d->modes.B, n,
                                  d->lambda, d->modes.work, d->modes.lwork);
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
        return spti_data_fail(d, SPT_ELAPACK, "dsygv failed (info %d)", info);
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
