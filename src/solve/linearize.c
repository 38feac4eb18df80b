/* Linearization at a configuration (paper Eqs. 12-15): M̂, K̂, Ĉ, their checks, then
 * the modes (src/solve/modes.c). */
#include <math.h>
#include <string.h>

#include "src/solve/kkt.h"

static double frobenius(const double *A, int n)
{
    double s = 0;
    for (int i = 0; i < n * n; i++)
        s += A[i] * A[i];
    return sqrt(s);
}

/* K̂, M̂, Ĉ and the modes at d->q; assumes spti_data_prepare was called. */
int spti_linearize_prepared(spt_data *d, int gyro)
{
    if (d->kkt.m) /* closed loops: on the independent directions (DESIGN Sec. 9) */
        return spti_kkt_linearize(d, gyro);
    /* from here on K, M, C and the modes are new (or, after a failure, half new): what
     * was derived from the old ones is stale */
    d->linearization++;
    int n = d->n;
    d->full.solved = 0;
    /* the plain Newton's last trial formed K̂ and F at this very q (the same bits) */
    if (!d->K_fresh)
        spti_eval_stiffness(d, d->q, d->F, d->K);
    d->K_fresh = 0;
    spti_eval_mass(d, d->q, d->M);
    if (gyro)
        spti_eval_gyro(d, d->q, d->C);
    else
        memset(d->C, 0, (size_t)n * n * sizeof *d->C);
    for (int i = 0; i < n * n; i++)
        if (!isfinite(d->K[i]) || !isfinite(d->M[i]) || !isfinite(d->C[i]))
            return spti_data_fail(d, SPT_EDOMAIN, "the linearized matrices are not finite (an "
                                  "overflow: a value too large for the products in M^ and "
                                  "K^?)");
    /* K̂ is symmetric for conservative forces (gravity, springs, centrifugal); a large
     * asymmetry means forces the undamped eigenproblem cannot represent. */
    double kmax = 0, asym = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            kmax = fmax(kmax, fabs(d->K[i + n * j]));
            asym = fmax(asym, fabs(d->K[i + n * j] - d->K[j + n * i]));
        }
    if (asym > d->opts.symmetry_tol * fmax(kmax, spti_force_scale(d) * 1e-3))
        return spti_data_fail(d, SPT_EASYM,
                         "stiffness matrix is not symmetric (max |K - Kᵀ| = %g, max |K| = %g)",
                         asym, kmax);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < j; i++) {
            double s = 0.5 * (d->K[i + n * j] + d->K[j + n * i]);
            d->K[i + n * j] = d->K[j + n * i] = s;
        }
    int status = spti_modes_solve(d, d->K, d->M, d->opts.stability_tol);
    if (status)
        return status;
    d->gyro_norm = frobenius(d->C, n);
    double km = frobenius(d->K, n) * frobenius(d->M, n);
    d->gyro_ratio = km > 0 ? d->gyro_norm / sqrt(km) : 0;
    memcpy(d->q_lin, d->q, (size_t)n * sizeof *d->q);
    d->linearized = 1;
    d->sens.splits_known = 0;
    return SPT_OK;
}

int spt_linearize(spt_data *d)
{
    if (!d)
        return SPT_EINVAL;
    int status = spti_data_prepare(d);
    if (status)
        return status;
    return spti_linearize_prepared(d, 1);
}
