/* The quadrature reference (DESIGN Sec. 6) on the paper's pendulums against exact
 * moments: Gauss-Hermite where the response is smooth, the split rule across the
 * critical speed, Gauss-Legendre for a uniform tolerance, a reported non-convergence,
 * and every error of the call. */
#include <math.h>

#include "spintol.h"
#include "suites.h"
#include "tests/closed_form.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

START_TEST(quadrature_smooth)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_tolerance t = fx_tolerance(m, "L", 0.03);
    const double speeds[] = {0.5, 2.0, 3.5, 4.5, 6.0};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double W = speeds[k], mu, sd, qm, qs;
        int conv = 0;
        long solves = 0;
        cf_pendulum_moments(W, 0.01, &mu, &sd);
        spt_set_omega(d, W);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        ck_assert_int_eq(spt_quadrature(w, d, 1, &t, NULL, quad_nodes(12), &qm, &qs, &conv, &solves), SPT_OK);
        ck_assert_int_eq(conv, 1);
        ck_assert_int_eq(solves, 12); /* smooth: plain Gauss-Hermite, one solve a node */
        ck_assert_rel_at(qm, mu, 1e-10, "quad mean", W);
        ck_assert_rel_at(qs, sd, 1e-10, "quad std", W);
    }
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(quadrature_across_critical)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_tolerance t = fx_tolerance(m, "L", 0.03);
    double wc = sqrt(1.5 * FX_G);
    const double offsets[] = {-0.05, -0.02, -0.004, 0.0, 0.003, 0.02, 0.05};
    for (size_t k = 0; k < sizeof offsets / sizeof *offsets; k++) {
        double W = wc + offsets[k], mu, sd, qm, qs;
        int conv = 0;
        cf_pendulum_moments(W, 0.01, &mu, &sd);
        spt_set_omega(d, W);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        ck_assert_int_eq(spt_quadrature(w, d, 1, &t, NULL, quad_nodes(20), &qm, &qs, &conv, NULL), SPT_OK);
        ck_assert_int_eq(conv, 1);
        ck_assert_rel_at(qm, mu, 1e-6, "split-rule mean", W);
        ck_assert_rel_at(qs, sd, 1e-6, "split-rule std", W);
    }
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Two tolerances across a critical speed: the split rule along the gradient of λ, line
 * by line, against a reference the test builds from the one-variable split rule
 * (validated against exact moments above) at fixed L2 and Simpson's rule over L2; with
 * too few nodes it says it has not converged instead of returning a number; where the
 * response is smooth, plain Gauss-Hermite (K² solves). */
START_TEST(quadrature_two_tolerances_across_critical)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    int i2 = spt_param_index(m, "L2");
    spt_tolerance t[2] = {{.param = spt_param_index(m, "L1"), .tol = 0.03, .relative = 1},
                          {.param = i2, .tol = 0.03, .relative = 1}};
    const double W = 2.68;
    double mean[2], std[2];
    int conv = -1;
    long solves = 0;
    spt_set_omega(d, W);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_quadrature(w, d, 2, t, NULL, quad_nodes(8), mean, std, &conv, &solves),
                     SPT_OK);
    ck_assert_int_eq(conv, 1);
    /* the reference: E over z2 of the one-variable moments over L1 */
    const int M = 200;
    double h = 16.0 / M, s0 = 0, s1[2] = {0}, s2[2] = {0};
    for (int k = 0; k <= M; k++) {
        double z = -8 + k * h;
        double c = (k == 0 || k == M ? 1 : k % 2 ? 4 : 2) * h / 3 * exp(-0.5 * z * z);
        spt_set_param(d, i2, 1 + 0.01 * z);
        spt_reset_q(d);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        double mu[2], sd[2];
        int cv = 0;
        ck_assert_int_eq(spt_quadrature(w, d, 1, t, NULL, quad_nodes(12), mu, sd, &cv, NULL),
                         SPT_OK);
        ck_assert_int_eq(cv, 1);
        s0 += c;
        for (int j = 0; j < 2; j++)
            s1[j] += c * mu[j], s2[j] += c * (sd[j] * sd[j] + mu[j] * mu[j]);
    }
    for (int j = 0; j < 2; j++) {
        double rm = s1[j] / s0, rs = sqrt(s2[j] / s0 - rm * rm);
        ck_assert_rel_at(mean[j], rm, 1e-8, "2-D split mean", W);
        ck_assert_rel_at(std[j], rs, 1e-7, "2-D split std", W);
    }
    /* too few nodes to converge: said so */
    spt_set_param(d, i2, 1.0);
    spt_reset_q(d);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_quadrature(w, d, 2, t, NULL, quad_nodes(3), mean, std, &conv, &solves),
                     SPT_OK);
    ck_assert_int_eq(conv, 0);
    spt_set_omega(d, 1.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_quadrature(w, d, 2, t, NULL, quad_nodes(8), mean, std, &conv, &solves), SPT_OK);
    ck_assert_int_eq(conv, 1);
    ck_assert_int_eq(solves, 64);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A uniform tolerance: Gauss-Legendre in the uniform variable converges as fast as
 * Gauss-Hermite does for a normal one.  Exact moments by Simpson over L in [L0 - T,
 * L0 + T] (smooth at Ω = 2). */
START_TEST(quadrature_uniform)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_tolerance t = {.param = spt_param_index(m, "L"), .tol = 0.03, .relative = 1,
                       .dist = SPT_DIST_UNIFORM};
    const int N = 20000;
    double s1 = 0, s2 = 0, h = 0.06 / N;
    for (int pass = 0; pass < 2; pass++)
        for (int i = 0; i <= N; i++) {
            double w = cf_pendulum_omega(0.97 + i * h, 2.0), c = (i == 0 || i == N) ? 1 : i % 2 ? 4 : 2;
            if (pass == 0)
                s1 += c * w * h / 3 / 0.06;
            else
                s2 += c * (w - s1) * (w - s1) * h / 3 / 0.06;
        }
    spt_set_omega(d, 2.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double mean, std;
    int conv = 0;
    ck_assert_int_eq(spt_quadrature(w, d, 1, &t, NULL, quad_nodes(6), &mean, &std, &conv, NULL), SPT_OK);
    ck_assert_int_eq(conv, 1);
    ck_assert_rel_at(mean, s1, 1e-12, "uniform quad mean", 2.0);
    ck_assert_rel_at(std, sqrt(s2), 1e-9, "uniform quad std", 2.0);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------------ errors ---- */

START_TEST(quadrature_errors)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = fx_equilibrium_at(m, 2);
    spt_stats *w = spt_stats_create(m);
    fx_bad_tolerance bad[FX_NBAD_TOLERANCES];
    fx_bad_tolerances(m, "L", bad);
    double mean, std, R4 = 4;
    for (int k = 0; k < FX_NBAD_TOLERANCES; k++) {
        ck_assert_int_eq(spt_quadrature(w, d, 1, &bad[k].t, NULL, quad_nodes(4), &mean, &std, NULL, NULL),
                         SPT_EINVAL);
        ck_assert_message(spt_stats_error(w)->text, bad[k].named);
    }
    spt_tolerance good = fx_tolerance(m, "L", 0.03);
    ck_assert_int_eq(spt_quadrature(w, d, 1, &good, &R4, quad_nodes(4), &mean, &std, NULL, NULL), SPT_EINVAL);
    ck_assert_message(spt_stats_error(w)->text, "correlation matrix");
    /* arguments checked before anything else */
    ck_assert_int_eq(spt_quadrature(w, NULL, 1, &good, NULL, quad_nodes(4), &mean, &std, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_quadrature(w, d, 0, &good, NULL, quad_nodes(4), &mean, &std, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_quadrature(w, d, 1, NULL, NULL, quad_nodes(4), &mean, &std, NULL, NULL), SPT_EINVAL);
    const int nodes[] = {0, -3, 201};
    for (size_t k = 0; k < sizeof nodes / sizeof *nodes; k++)
        ck_assert_int_eq(spt_quadrature(w, d, 1, &good, NULL, quad_nodes(nodes[k]), &mean, &std, NULL, NULL),
                         SPT_EINVAL);
    ck_assert_int_eq(spt_quadrature(w, d, 1, &good, NULL, quad_nodes(4), NULL, &std, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_quadrature(w, d, 1, &good, NULL, quad_nodes(4), &mean, NULL, NULL, NULL), SPT_EINVAL);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);

    /* a tensor product too large to be the cheaper reference: 3 tolerances, 199^3 solves */
    m = fx_paper_pendulum(2);
    d = fx_equilibrium_at(m, 1);
    w = spt_stats_create(m);
    spt_tolerance t[3] = {fx_tolerance(m, "m", 0.03), fx_tolerance(m, "L1", 0.03),
                          fx_tolerance(m, "L2", 0.03)};
    double mean2[2], std2[2];
    long solves = -1;
    ck_assert_int_eq(spt_quadrature(w, d, 3, t, NULL, quad_nodes(100), mean2, std2, NULL, &solves), SPT_EINVAL);
    ck_assert_message(spt_stats_error(w)->text, "Monte Carlo");
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

Suite *quadrature_suite(void)
{
    Suite *s = suite_create("quadrature");
    TCase *tc = tcase_create("quadrature");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, quadrature_smooth);
    tcase_add_test(tc, quadrature_across_critical);
    tcase_add_test(tc, quadrature_two_tolerances_across_critical);
    tcase_add_test(tc, quadrature_uniform);
    suite_add_tcase(s, tc);

    tc = tcase_create("quadrature_errors");
    tcase_add_test(tc, quadrature_errors);
    suite_add_tcase(s, tc);
    return s;
}
