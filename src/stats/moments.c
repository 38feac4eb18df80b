/* The moments reducer of Monte Carlo (equal weights) and the quadrature (Gauss
 * weights): two passes in result order, mean first, then the central sums, which keeps
 * the variance accurate where the spread is small against the mean. */
#include "src/stats/stats.h"

double spti_moments(int n, long count, const double *val, const double *wt, const int *status,
                    double *mean, double *m2, double *m4)
{
    double W = 0;
    for (int j = 0; j < n; j++) {
        double s = 0;
        W = 0;
        for (long k = 0; k < count; k++)
            if (!status || status[k] == SPT_OK) {
                double w = wt ? wt[k] : 1.0;
                s += w * val[(size_t)n * k + j];
                W += w;
            }
        double mu = s / W, s2 = 0, s4 = 0;
        for (long k = 0; k < count; k++)
            if (!status || status[k] == SPT_OK) {
                double w = wt ? wt[k] : 1.0, e = val[(size_t)n * k + j] - mu;
                s2 += w * e * e;
                s4 += w * e * e * e * e;
            }
        mean[j] = mu;
        m2[j] = s2;
        if (m4)
            m4[j] = s4;
    }
    return W;
}
