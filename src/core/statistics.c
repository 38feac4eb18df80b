/* Tolerance statistics, first order (paper Eq. 20, DESIGN Sec. 6). */
#include <math.h>

#include "src/core/data_internal.h"

double spt_tolerance_sigma(const spt_data *d, const spt_tolerance *t)
{
    if (!d || !t || t->param < 0 || t->param >= d->m->nparam)
        return 0;
    double T = t->relative ? t->tol * fabs(d->param[t->param]) : t->tol;
    /* normal: ±T holds 99.73 % of parts (3σ); uniform on [-T, T]: σ = T/√3 */
    return t->dist == SPT_DIST_UNIFORM ? T / sqrt(3.0) : T / 3.0;
}

int spt_first_order(const spt_data *d, int ntol, const spt_tolerance *tol,
                    const double *domega, double *mean, double *std)
{
    if (!d || ntol < 0 || (ntol > 0 && (!tol || !domega)) || !mean || !std)
        return SPT_EINVAL;
    int n = d->n;
    for (int j = 0; j < n; j++) {
        double var = 0;
        for (int i = 0; i < ntol; i++) {
            double s = spt_tolerance_sigma(d, &tol[i]) * domega[j + (size_t)n * i];
            var += s * s;
        }
        mean[j] = d->omega[j];
        std[j] = sqrt(var);
    }
    return SPT_OK;
}
