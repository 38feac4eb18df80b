/* Test models built through the public API only (tests/models.c). */
#ifndef SPT_TEST_MODELS_H
#define SPT_TEST_MODELS_H

#include "spintol.h"

/* The non-planar 3-D mechanism of the derivative tests: a shaft spinning about z at
 * Omega (gravity -z), then a chain of three bodies:
 *   A  revolute about [0.3, 1, 0.2] of a turned joint frame, torsional spring k1
 *      (rest 0.117); a rod of length L1 and a rigid body with a full inertia tensor;
 *   B  revolute about [1, -0.4, 0.5], hinged near A's tip at [0.1 + a/2, ...L1...],
 *      spring k2 (rest -0.083); a point mass mB, a rod and a rigid body;
 *   C  prismatic along [0.2, 0.5, -1], linear spring kp (rest 0.043); a point mass
 *      and a rigid body.
 * Named parameters: L1, mB, k2, a, kp, c (a damper c on A and C; nominal `damping`).
 * shaft_free: the shaft joint is a free coordinate (free index 0) instead of moving
 * at Omega, so that the joint-space mass matrix of the whole tree is available.
 * Returns a finalized model (the test fails if it cannot be built). */
typedef struct {
    int shaft_free;
    double damping;
} model3d_options;

spt_model *model3d_create(const model3d_options *o);

/* Free coordinates of model3d (prescribed shaft), and a nominal speed at which the
 * equilibrium is stable and off-axis. */
#define MODEL3D_NFREE 3
#define MODEL3D_OMEGA 2.385

/* A uniform rod of mass `mass` and length `L` (parameters "m", "L") hanging from a
 * hinge about y on a shaft that spins about z at Omega: the paper's simple pendulum. */
spt_model *rod_pendulum_create(double mass, double L);

/* An expression from text; the test fails on a parse error. */
spt_expr tm_expr(spt_model *m, const char *text);

#endif
