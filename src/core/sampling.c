/* Drawing parameters from their tolerances (DESIGN Sec. 6). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "src/core/sampling.h"

int spt_correlation_matrix(const spt_model *m, int ntol, const spt_tolerance *tol, double *R)
{
    if (!m || ntol < 0 || (ntol > 0 && (!tol || !R)))
        return SPT_EINVAL;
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
        return model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    int status = sampling_factor(ntol, R, F);
    free(F);
    if (status)
        return model_fail(m, SPT_EMODEL, m->corr_line, m->corr_col,
                          "the correlation matrix of the tolerances is not positive "
                          "semi-definite");
    return SPT_OK;
}

int correlation_validate(spt_model *m)
{
    if (m->ncorr == 0 || m->ntol == 0)
        return SPT_OK;
    double *R = malloc((size_t)m->ntol * m->ntol * sizeof *R);
    if (!R)
        return model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    int status = spt_correlation_matrix(m, m->ntol, m->tols, R);
    free(R);
    return status;
}

int statistics_check(const spt_data *cd, int ntol, const spt_tolerance *tol, const double *R)
{
    spt_data *d = (spt_data *)cd; /* only its error record */
    if (ntol < 0 || (ntol > 0 && !tol))
        return data_fail(d, SPT_EINVAL, "tolerances: bad count or NULL");
    for (int i = 0; i < ntol; i++) {
        const spt_tolerance *t = &tol[i];
        if (t->param < 0 || t->param >= d->m->nparam)
            return data_fail(d, SPT_EINVAL, "tolerance %d: parameter index %d out of range", i,
                             t->param);
        if (!(t->tol >= 0) || !isfinite(t->tol) ||
            (t->dist != SPT_DIST_NORMAL && t->dist != SPT_DIST_UNIFORM))
            return data_fail(d, SPT_EINVAL,
                             "tolerance on '%s': tol must be finite and >= 0, dist normal or "
                             "uniform",
                             d->m->param_names[t->param]);
    }
    for (int i = 0; R && i < ntol; i++)
        for (int k = 0; k < ntol; k++) {
            double r = R[i + ntol * k];
            if ((i == k && r != 1) || r != R[k + ntol * i] || !(fabs(r) <= 1))
                return data_fail(d, SPT_EINVAL,
                                 "the correlation matrix needs a unit diagonal, symmetry and "
                                 "coefficients in [-1, 1]");
        }
    return SPT_OK;
}

int sampling_factor(int ntol, const double *R, double *F)
{
    for (int j = 0; j < ntol; j++)
        for (int i = 0; i < ntol; i++)
            F[i + ntol * j] = R ? R[i + ntol * j] : i == j;
    if (!R || ntol == 0)
        return SPT_OK;
    double *w = malloc((size_t)ntol * sizeof *w);
    if (!w)
        return SPT_ENOMEM;
    int info = LAPACKE_dsyev(LAPACK_COL_MAJOR, 'V', 'U', ntol, F, ntol, w);
    int status = info ? SPT_ELAPACK : SPT_OK;
    /* semi-definite to round-off: eigenvalues below -1e-10 are a real violation */
    for (int j = 0; j < ntol && !status; j++) {
        if (w[j] < -1e-10)
            status = SPT_EMODEL;
        double s = sqrt(fmax(w[j], 0));
        for (int i = 0; i < ntol; i++)
            F[i + ntol * j] *= s;
    }
    free(w);
    return status;
}

double sampling_phi(double x)
{
    return 0.5 * erfc(-x / sqrt(2.0));
}

void sampling_apply(spt_data *d, const double *nominal_param, int ntol,
                    const spt_tolerance *tol, const double *F, const double *xi, double *z)
{
    for (int i = 0; i < ntol; i++) {
        double s = 0;
        for (int k = 0; k < ntol; k++)
            s += F[i + ntol * k] * xi[k];
        z[i] = s;
    }
    for (int i = 0; i < ntol; i++) {
        int p = tol[i].param;
        double b0 = nominal_param[p];
        double T = tol[i].relative ? tol[i].tol * fabs(b0) : tol[i].tol;
        double b = tol[i].dist == SPT_DIST_UNIFORM ? b0 + T * (2 * sampling_phi(z[i]) - 1)
                                                   : b0 + T / 3.0 * z[i];
        d->param[p] = b;
    }
    d->linearized = 0;
}

/* splitmix64: a full-period 64-bit generator whose seeding by (seed, index) gives
 * well-separated streams. */
static uint64_t splitmix(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

sampling_rng sampling_stream(uint64_t seed, uint64_t index)
{
    uint64_t s = seed;
    uint64_t a = splitmix(&s);
    uint64_t t = a ^ (index * 0xd1342543de82ef95ull + 0x632be59bd9b4e019ull);
    return (sampling_rng){splitmix(&t)};
}

static double uniform01(sampling_rng *r)
{
    /* 53 random bits, shifted off 0 */
    return ((double)(splitmix(&r->state) >> 11) + 0.5) * 0x1p-53;
}

double sampling_normal(sampling_rng *r)
{
    double u = uniform01(r), v = uniform01(r);
    return sqrt(-2 * log(u)) * cos(2 * 3.14159265358979323846 * v);
}
