/* Drawing parameters from their tolerances: correlation, random streams, the map from
 * standard-normal variables to parameter values (shared by Monte Carlo and
 * quadrature). */
#ifndef SPT_SAMPLING_H
#define SPT_SAMPLING_H

#include <stdint.h>

#include "src/base/linalg.h"
#include "src/solve/data.h"

/* Parameter values for the correlated standard normals z = F ξ (xi: ntol independent
 * standard normals): normal b = b₀ + σ z, uniform b = b₀ + T (2Φ(z) - 1). */
void spti_sampling_apply(spt_data *d, const double *nominal_param, int ntol,
                    const spt_tolerance *tol, const double *F, const double *xi, double *z);

/* A counter-based stream: the state of sample i of seed s is independent of threads. */
typedef struct {
    uint64_t state;
} sampling_rng;

sampling_rng spti_sampling_stream(uint64_t seed, uint64_t index);
/* A standard normal (Box-Muller on two uniforms in (0, 1)). */
double spti_sampling_normal(sampling_rng *r);

/* Φ, the standard normal distribution function. */
double spti_sampling_phi(double x);

#endif
