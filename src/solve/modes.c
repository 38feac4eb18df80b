/* The undamped modes (paper Eq. 16, DESIGN Sec. 4): K̂ φ = λ M̂ φ with LAPACK dsygv,
 * φᵀ M̂ φ = 1, ω = √λ (minus the growth rate for an unstable mode). */
#include <math.h>
#include <string.h>

#include <lapacke.h>

#include "src/solve/data.h"

int spti_modes_solve(spt_data *d, const double *K, const double *M, double stability_tol)
{
    int n = d->n;
    size_t nn = (size_t)n * (size_t)n;
    memcpy(d->phi, K, nn * sizeof *K);
    memcpy(d->B, M, nn * sizeof *M);
    int info = LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'U', n, d->phi, n, d->B, n,
                                  d->lambda, d->work, d->lwork);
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
        double *p = &d->phi[(size_t)n * j];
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
