/* Tolerance statistics to first order (paper Eq. 20, DESIGN Sec. 6), with the λ
 * statistics and the crossing probability that stay meaningful near critical speeds. */
#include <math.h>

#include "src/stats/sampling.h"

double spt_tolerance_sigma(const spt_data *d, const spt_tolerance *t)
{
    if (!d || !t || t->param < 0 || t->param >= d->m->nparam)
        return 0;
    return spti_tolerance_sigma(t, d->param[t->param]);
}

/* The correlation of two parameters whose normal scores have correlation rho (the
 * meaning of `correlation:`, the Gaussian copula Monte Carlo and quadrature sample):
 * the same for two normals, ρ√(3/π) for a normal and a uniform, (6/π) asin(ρ/2) for two
 * uniforms. */
static double parameter_correlation(double rho, spt_dist a, spt_dist b)
{
    const double pi = 3.14159265358979323846;
    if (a == SPT_DIST_NORMAL && b == SPT_DIST_NORMAL)
        return rho;
    if (a == SPT_DIST_UNIFORM && b == SPT_DIST_UNIFORM)
        return rho == 1 || rho == -1 ? rho : 6 / pi * asin(rho / 2);
    return rho * sqrt(3 / pi);
}

/* √(xᵀ R x) for x_i = g_i σ_i, and the share of each i in xᵀ R x (Euler allocation;
 * 0 where the variance is 0).  Computed in x scaled by the power of 2 of its largest
 * entry (exact), so that a std of 1e200 does not overflow through its square. */
static double quadratic(const spt_data *d, int ntol, const spt_tolerance *tol, const double *R,
                        const double *g, size_t stride, double *share)
{
    double big = 0;
    for (int i = 0; i < ntol; i++)
        big = fmax(big, fabs(g[stride * i] * spt_tolerance_sigma(d, &tol[i])));
    int e = 0;
    if (big > 0 && isfinite(big))
        frexp(big, &e);
    double var = 0;
    for (int i = 0; i < ntol; i++) {
        double xi = ldexp(g[stride * i] * spt_tolerance_sigma(d, &tol[i]), -e), pi = 0;
        for (int k = 0; k < ntol; k++) {
            double rho = i == k ? 1
                         : R   ? parameter_correlation(R[i + ntol * k], tol[i].dist, tol[k].dist)
                               : 0;
            /* the products in the order they always had, then scaled: the same bits
             * as unscaled wherever that did not overflow */
            if (rho != 0)
                pi += ldexp(rho * xi * g[stride * k] * spt_tolerance_sigma(d, &tol[k]), -e);
        }
        if (share)
            share[stride * i] = pi;
        var += pi;
    }
    for (int i = 0; share && i < ntol; i++)
        share[stride * i] = var > 0 ? share[stride * i] / var : 0;
    return var > 0 ? ldexp(sqrt(var), e) : 0;
}

int spt_first_order_stats(const spt_data *d, int ntol, const spt_tolerance *tol,
                          const double *R, const double *dlambda, double *mean, double *std,
                          double *lambda_std, double *p_crossed, double *share,
                          spt_error *err)
{
    if (!d || (ntol > 0 && !dlambda))
        return SPT_EINVAL;
    int status = spti_tolerances_check(d->m, ntol, tol, R, err);
    if (status)
        return status;
    int n = d->nd; /* the modes (fewer than the coordinates with closed loops) */
    for (int j = 0; j < n; j++) {
        double lam = d->lambda[j];
        /* dω/db = dλ/db / (2ω): the ω statistics are those of λ scaled by 1/(2ω) */
        double sl = quadratic(d, ntol, tol, R, &dlambda[j], (size_t)n,
                              share ? &share[j] : NULL);
        double w = d->omega[j];
        if (mean)
            mean[j] = w;
        if (std)
            std[j] = sl / (2 * fabs(w));
        if (lambda_std)
            lambda_std[j] = sl;
        if (p_crossed)
            p_crossed[j] = sl > 0 ? spti_sampling_phi(-lam / sl) : lam < 0;
    }
    return SPT_OK;
}

int spt_first_order_std(const spt_data *d, int ntol, const spt_tolerance *tol, const double *R,
                        const double *dy, double *std, double *share, spt_error *err)
{
    if (!d || (ntol > 0 && !dy))
        return SPT_EINVAL;
    int status = spti_tolerances_check(d->m, ntol, tol, R, err);
    if (status)
        return status;
    int n = d->nd; /* the modes (fewer than the coordinates with closed loops) */
    for (int j = 0; j < n; j++) {
        /* a derivative that does not exist (a defective root's NaN) has no std: the
         * quadratic form would drop it (fmax ignores NaN, and NaN > 0 is false) */
        int defined = 1;
        for (int i = 0; i < ntol; i++)
            defined &= isfinite(dy[j + (size_t)n * i]);
        double sd = defined ? quadratic(d, ntol, tol, R, &dy[j], (size_t)n,
                                        share ? &share[j] : NULL)
                            : NAN;
        if (std)
            std[j] = sd;
        for (int i = 0; share && !defined && i < ntol; i++)
            share[j + (size_t)n * i] = NAN;
    }
    return SPT_OK;
}

int spt_first_order(const spt_data *d, int ntol, const spt_tolerance *tol,
                    const double *domega, double *mean, double *std, spt_error *err)
{
    if (!d || (ntol > 0 && !domega) || !mean || !std)
        return SPT_EINVAL;
    int status = spti_tolerances_check(d->m, ntol, tol, NULL, err);
    if (status)
        return status;
    int n = d->nd; /* the modes (fewer than the coordinates with closed loops) */
    for (int j = 0; j < n; j++) {
        mean[j] = d->omega[j];
        std[j] = quadratic(d, ntol, tol, NULL, &domega[j], (size_t)n, NULL);
    }
    return SPT_OK;
}
