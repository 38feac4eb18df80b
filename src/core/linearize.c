/* Linearization at a configuration (paper Eqs. 12-15) and the modes (Eq. 16):
 * M̂, K̂, Ĉ, then K̂ φ = λ M̂ φ with LAPACK dsygv. */
#include <math.h>
#include <string.h>

#include <lapacke.h>

#include "src/core/data_internal.h"

int modes_solve(spt_data *d, const double *K, const double *M, double stability_tol)
{
    int n = d->n;
    size_t nn = (size_t)n * (size_t)n;
    memcpy(d->phi, K, nn * sizeof *K);
    memcpy(d->B, M, nn * sizeof *M);
    int info = LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'U', n, d->phi, n, d->B, n,
                                  d->lambda, d->work, d->lwork);
    if (info > n) {
        const spt_model *m = d->m;
        return data_fail(d, SPT_EMASS,
                         "mass matrix is not positive definite at joint '%s' (leading minor "
                         "%d): does every free joint move some mass?",
                         m->bodies[m->free_body[info - n - 1]].joint.name, info - n);
    }
    if (info != 0)
        return data_fail(d, SPT_ELAPACK, "dsygv failed (info %d)", info);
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

static double frobenius(const double *A, int n)
{
    double s = 0;
    for (int i = 0; i < n * n; i++)
        s += A[i] * A[i];
    return sqrt(s);
}

/* K̂, M̂, Ĉ and the modes at d->q; assumes data_prepare was called. */
int linearize_prepared(spt_data *d, double stability_tol, int gyro)
{
    int n = d->n;
    eval_stiffness(d, d->q, d->F, d->K);
    eval_mass(d, d->q, d->M);
    if (gyro)
        eval_gyro(d, d->q, d->C);
    else
        memset(d->C, 0, (size_t)n * n * sizeof *d->C);
    for (int i = 0; i < n * n; i++)
        if (!isfinite(d->K[i]) || !isfinite(d->M[i]) || !isfinite(d->C[i]))
            return data_fail(d, SPT_EDOMAIN, "the linearized matrices are not finite (an "
                             "overflow: a value too large for the products in M^ and K^?)");
    /* K̂ is symmetric for conservative forces (gravity, springs, centrifugal); a large
     * asymmetry means forces the undamped eigenproblem cannot represent. */
    double kmax = 0, asym = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            kmax = fmax(kmax, fabs(d->K[i + n * j]));
            asym = fmax(asym, fabs(d->K[i + n * j] - d->K[j + n * i]));
        }
    if (asym > 1e-8 * fmax(kmax, force_scale(d) * 1e-3))
        return data_fail(d, SPT_EASYM,
                         "stiffness matrix is not symmetric (max |K - Kᵀ| = %g, max |K| = %g)",
                         asym, kmax);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < j; i++) {
            double s = 0.5 * (d->K[i + n * j] + d->K[j + n * i]);
            d->K[i + n * j] = d->K[j + n * i] = s;
        }
    int status = modes_solve(d, d->K, d->M, stability_tol);
    if (status)
        return status;
    d->gyro_norm = frobenius(d->C, n);
    double km = frobenius(d->K, n) * frobenius(d->M, n);
    d->gyro_ratio = km > 0 ? d->gyro_norm / sqrt(km) : 0;
    memcpy(d->q_lin, d->q, (size_t)n * sizeof *d->q);
    d->linearized = 1;
    return SPT_OK;
}

int spt_linearize(spt_data *d)
{
    if (!d)
        return SPT_EINVAL;
    int status = data_prepare(d);
    if (status)
        return status;
    spt_solve_options o;
    spt_solve_default_options(&o);
    return linearize_prepared(d, o.stability_tol, 1);
}
