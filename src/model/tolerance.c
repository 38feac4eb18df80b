/* Tolerances and their correlation (DESIGN Sec. 6): the checks every statistics call
 * and the critical-speed scatter share, σ of a tolerance, the correlation matrix. */
#include <math.h>
#include <stdlib.h>

#include "src/base/error.h"
#include "src/base/linalg.h"
#include "src/model/model.h"

int spti_tolerances_check(const spt_model *m, int ntol, const spt_tolerance *tol,
                          const double *R, spt_error *err)
{
    if (ntol < 0 || (ntol > 0 && !tol))
        return spti_error_set(err, SPT_EINVAL, 0, 0, "tolerances: bad count or NULL");
    for (int i = 0; i < ntol; i++) {
        const spt_tolerance *t = &tol[i];
        if (t->param < 0 || t->param >= m->nparam)
            return spti_error_set(err, SPT_EINVAL, 0, 0,
                                  "tolerance %d: parameter index %d out of range", i, t->param);
        if (!(t->tol >= 0) || !isfinite(t->tol) ||
            (t->dist != SPT_DIST_NORMAL && t->dist != SPT_DIST_UNIFORM))
            return spti_error_set(err, SPT_EINVAL, 0, 0,
                                  "tolerance on '%s': tol must be finite and >= 0, dist normal "
                                  "or uniform",
                                  m->param_names[t->param]);
    }
    for (int i = 0; R && i < ntol; i++)
        for (int k = 0; k < ntol; k++) {
            double r = R[i + ntol * k];
            if ((i == k && r != 1) || r != R[k + ntol * i] || !(fabs(r) <= 1))
                return spti_error_set(err, SPT_EINVAL, 0, 0,
                                      "the correlation matrix needs a unit diagonal, symmetry "
                                      "and coefficients in [-1, 1]");
        }
    return SPT_OK;
}

double spti_tolerance_sigma(const spt_tolerance *t, double value)
{
    double T = t->relative ? t->tol * fabs(value) : t->tol;
    /* normal: ±T holds 99.73 % of parts (3σ); uniform on [-T, T]: σ = T/√3 */
    return t->dist == SPT_DIST_UNIFORM ? T / sqrt(3.0) : T / 3.0;
}

int spt_correlation_matrix(const spt_model *m, int ntol, const spt_tolerance *tol, double *R,
                           spt_error *err)
{
    if (!m || ntol < 0 || (ntol > 0 && (!tol || !R)))
        return spti_error_set(err, SPT_EINVAL, 0, 0, "spt_correlation_matrix: bad arguments");
    for (int j = 0; j < ntol; j++)
        for (int i = 0; i < ntol; i++)
            R[i + ntol * j] = i == j;
    for (int c = 0; c < m->ncorr; c++) {
        int ia = -1, ib = -1;
        for (int i = 0; i < ntol; i++) {
            if (tol[i].param == m->corr[c].a)
                ia = i;
            if (tol[i].param == m->corr[c].b)
                ib = i;
        }
        if (ia >= 0 && ib >= 0)
            R[ia + ntol * ib] = R[ib + ntol * ia] = m->corr[c].rho;
    }
    if (ntol == 0)
        return SPT_OK;
    double *F = malloc((size_t)ntol * ntol * sizeof *F);
    if (!F)
        return spti_error_set(err, SPT_ENOMEM, 0, 0, "out of memory");
    int status = spti_psd_factor(ntol, R, F);
    free(F);
    if (status)
        return spti_error_set(err, SPT_EMODEL, m->corr_line, m->corr_col,
                              "the correlation matrix of the tolerances is not positive "
                              "semi-definite");
    return SPT_OK;
}

int spti_correlation_validate(spt_model *m)
{
    if (m->ncorr == 0 || m->ntol == 0)
        return SPT_OK;
    double *R = malloc((size_t)m->ntol * m->ntol * sizeof *R);
    if (!R)
        return spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    int status = spt_correlation_matrix(m, m->ntol, m->tols, R, &m->err);
    free(R);
    return status;
}
