/* The paper's two systems against their closed forms (DESIGN Sec. 7): equilibrium,
 * frequency and dω/dL below and above the critical speed, the stable branch, and a
 * sweep's continuation across the critical speed and back. */
#include <math.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

START_TEST(simple_closed_form)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    int iL = spt_param_index(m, "L");
    double L = 1, wc = sqrt(1.5 * FX_G / L);
    /* below, through and above the critical speed 3.8354 rad/s */
    const double speeds[] = {0, 0.731, 2.385, 3.7, 3.83, 3.84, 3.9, 4.4, 5.5, 6, 9.5};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double W = speeds[k], dw = 0, dq = 0, theta, w, dwdL;
        ck_assert_int_eq(spt_set_omega(d, W), SPT_OK);
        ck_assert_msg(spt_equilibrium(d, NULL) == SPT_OK, "%s", spt_data_error(d));
        ck_assert_int_eq(spt_sensitivity(d, 1, &iL, &dq, NULL, &dw), SPT_OK);
        if (W < wc) {
            theta = 0;
            w = sqrt(1.5 * FX_G / L - W * W);
            dwdL = -3 * FX_G / (4 * L * L * w);
        } else {
            double c = 1.5 * FX_G / (L * W * W);
            theta = acos(c);
            w = W * sqrt(1 - c * c);
            dwdL = W * c * c / (L * sqrt(1 - c * c));
            /* dθ* / dL from cos θ = 3g/(2LΩ²): dθ/dL = c / (L sin θ) */
            ck_assert_rel_at(dq, c / (L * sin(theta)), 1e-12, "dtheta/dL", W);
        }
        ck_assert_int_eq(spt_n_unstable(d), 0);
        /* the stable branch: never the straight-down θ = 0 above Ω_c; θ > 0 chosen */
        if (theta == 0)
            ck_assert_msg(fabs(spt_q(d)[0]) < 1e-12, "theta = %g", spt_q(d)[0]);
        else
            ck_assert_rel_at(spt_q(d)[0], theta, 1e-12, "theta*", W);
        ck_assert_rel_at(spt_omega_n(d)[0], w, 1e-12, "omega", W);
        ck_assert_rel_at(spt_lambda(d)[0], w * w, 1e-12, "lambda", W);
        ck_assert_rel_at(dw, dwdL, 1e-11, "domega/dL", W);
        ck_assert(spt_gyro_norm(d) < 1e-12); /* planar pendulum: Ĉ = 0 */
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Continuation along a sweep that crosses the critical speed upward and back down. */
START_TEST(simple_sweep_continuation)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    for (int k = 0; k <= 120; k++) {
        double W = k <= 60 ? 0.1 * k : 0.1 * (120 - k);
        spt_set_omega(d, W);
        ck_assert_msg(spt_equilibrium(d, NULL) == SPT_OK, "%s", spt_data_error(d));
        double c = 1.5 * FX_G / (W * W);
        double theta = c < 1 ? acos(c) : 0;
        ck_assert_msg(fabs(spt_q(d)[0] - theta) < 1e-9, "Omega %g: theta %g want %g", W,
                      spt_q(d)[0], theta);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Below Ω_c the double pendulum hangs straight and ω_j² = μ_j - Ω², with μ the
 * gravity eigenvalues (42 ∓ √1008) g / 14 of two uniform 1 m bars. */
START_TEST(double_below_critical)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m);
    double mu[2] = {(42 - sqrt(1008)) / 14 * FX_G, (42 + sqrt(1008)) / 14 * FX_G};
    for (double W = 0; W < 2.6; W += 0.4321) {
        spt_set_omega(d, W);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        for (int j = 0; j < 2; j++)
            ck_assert_rel_at(spt_omega_n(d)[j], sqrt(mu[j] - W * W), 1e-12, "omega_j", W);
    }
    /* above: both angles leave 0 and grow toward π/2, the first more */
    spt_set_omega(d, 6);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    const double *q = spt_q(d);
    ck_assert(q[0] > 1.2 && q[0] < 1.5707963267948966 && q[0] + q[1] > q[0] && q[0] + q[1] < 1.5707963267948966);
    ck_assert_int_eq(spt_n_unstable(d), 0);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

Suite *pendulum_suite(void)
{
    Suite *s = suite_create("pendulum");
    TCase *tc = tcase_create("closed form");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, simple_closed_form);
    tcase_add_test(tc, simple_sweep_continuation);
    tcase_add_test(tc, double_below_critical);
    suite_add_tcase(s, tc);
    return s;
}
