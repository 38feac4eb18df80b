/* The simple pendulum's closed form and its exact moments (see tests/closed_form.h):
 * adaptive Simpson on the closed form, split at the part's critical value and mapped by
 * z = z_c ± u², which absorbs the square-root cusp there. */
#include <math.h>

#include "tests/closed_form.h"
#include "tests/fixtures.h"

#define PI 3.14159265358979323846

double cf_pendulum_omega(double L, double W)
{
    double a = 1.5 * FX_G / L;
    if (W * W < a)
        return sqrt(a - W * W);
    double c = a / (W * W);
    return W * sqrt(1 - c * c);
}

typedef struct {
    double W, L0, s, zc, mu;
    int side, power; /* power 1: ω, 2: (ω - mu)² */
} integrand;

/* the integrand in u on one side of the cusp: f(z) φ(z) dz/du with z = zc ± u² */
static double f_u(const integrand *I, double u)
{
    double z = I->zc + (I->side ? u * u : -u * u);
    double w = cf_pendulum_omega(I->L0 * (1 + I->s * z), I->W);
    double v = I->power == 1 ? w : (w - I->mu) * (w - I->mu);
    return v * exp(-0.5 * z * z) / sqrt(2 * PI) * 2 * u;
}

static double simpson(const integrand *I, double a, double b, double fa, double fm, double fb,
                      double whole, double eps, int depth)
{
    double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
    double flm = f_u(I, lm), frm = f_u(I, rm);
    double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
    if (depth <= 0 || fabs(left + right - whole) <= 15 * eps)
        return left + right + (left + right - whole) / 15;
    return simpson(I, a, m, fa, flm, fm, left, eps / 2, depth - 1) +
           simpson(I, m, b, fm, frm, fb, right, eps / 2, depth - 1);
}

static double integrate(integrand *I, int power)
{
    double sum = 0;
    I->power = power;
    for (I->side = 0; I->side < 2; I->side++) {
        double span = I->side ? 9 - I->zc : I->zc + 9;
        if (span <= 0)
            continue;
        double b = sqrt(span), fa = f_u(I, 0), fm = f_u(I, b / 2), fb = f_u(I, b);
        sum += simpson(I, 0, b, fa, fm, fb, b / 6 * (fa + 4 * fm + fb), 1e-15, 40);
    }
    return sum;
}

void cf_pendulum_moments(double W, double s, double *mean, double *std)
{
    integrand I = {.W = W, .L0 = 1, .s = s, .zc = (1.5 * FX_G / (W * W) - 1) / s};
    if (I.zc < -9 || I.zc > 9)
        I.zc = I.zc < 0 ? -9 : 9; /* no cusp inside: one side covers [-9, 9] */
    *mean = I.mu = integrate(&I, 1);
    *std = sqrt(integrate(&I, 2));
}
