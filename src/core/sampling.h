/* Drawing parameters from their tolerances: correlation, random streams, the map from
 * standard-normal variables to parameter values (shared by Monte Carlo and
 * quadrature). */
#ifndef SPT_SAMPLING_H
#define SPT_SAMPLING_H

#include <stdint.h>

#include "src/core/data_internal.h"

/* Arguments every statistics call shares: tolerances on existing parameters with a
 * finite tol >= 0 and a known distribution, and (R not NULL) a correlation matrix with
 * a unit diagonal, symmetric, coefficients in [-1, 1].  SPT_EINVAL with a message in d. */
int statistics_check(const spt_data *d, int ntol, const spt_tolerance *tol, const double *R);

/* F with F Fᵀ = R (R NULL: identity), ntol x ntol, from R's eigen-decomposition so a
 * semi-definite R works.  SPT_EMODEL if R is not positive semi-definite. */
int sampling_factor(int ntol, const double *R, double *F);

/* Parameter values for the correlated standard normals z = F ξ (xi: ntol independent
 * standard normals): normal b = b₀ + σ z, uniform b = b₀ + T (2Φ(z) - 1). */
void sampling_apply(spt_data *d, const double *nominal_param, int ntol,
                    const spt_tolerance *tol, const double *F, const double *xi, double *z);

/* A counter-based stream: the state of sample i of seed s is independent of threads. */
typedef struct {
    uint64_t state;
} sampling_rng;

sampling_rng sampling_stream(uint64_t seed, uint64_t index);
/* A standard normal (Box-Muller on two uniforms in (0, 1)). */
double sampling_normal(sampling_rng *r);

/* Φ, the standard normal distribution function. */
double sampling_phi(double x);

#endif
