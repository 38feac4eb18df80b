/* Drawing parameters from their tolerances (DESIGN Sec. 6). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "src/stats/sampling.h"

double spti_sampling_phi(double x)
{
    return 0.5 * erfc(-x / sqrt(2.0));
}

void spti_sampling_apply(spt_data *d, const double *nominal_param, int ntol,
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
        double b = tol[i].dist == SPT_DIST_UNIFORM ? b0 + T * (2 * spti_sampling_phi(z[i]) - 1)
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

sampling_rng spti_sampling_stream(uint64_t seed, uint64_t index)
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

double spti_sampling_normal(sampling_rng *r)
{
    double u = uniform01(r), v = uniform01(r);
    return sqrt(-2 * log(u)) * cos(2 * 3.14159265358979323846 * v);
}
