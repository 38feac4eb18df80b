/* The paper's simple pendulum in closed form (DESIGN Sec. 7), and its exact moments
 * under a normal length tolerance, computed independently of the library's Gauss rules
 * (tests/closed_form.c). */
#ifndef SPT_TEST_CLOSED_FORM_H
#define SPT_TEST_CLOSED_FORM_H

/* ω of a uniform rod of length L at the spin speed W, on the stable branch: √(3g/2L -
 * W²) below the critical speed, W √(1 - c²) with c = 3g/(2L W²) above it. */
double cf_pendulum_omega(double L, double W);

/* The exact mean and std of ω for L = 1 + s z, z standard normal (|z| <= 9), at W. */
void cf_pendulum_moments(double W, double s, double *mean, double *std);

#endif
