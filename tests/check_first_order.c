/* First-order tolerance statistics (paper Eq. 20, DESIGN Sec. 6) on the paper's
 * pendulums: accuracy O(T²) against the quadrature, λ statistics and the crossing
 * probability near the critical speed, shares and correlations, and every error of
 * spt_tolerance_sigma, spt_first_order, spt_first_order_stats and
 * spt_correlation_matrix. */
#include <math.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

/* First order misses the O(σ²) terms: its error against the exact std grows as T². */
START_TEST(first_order_is_second_order_accurate)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    int iL = spt_param_index(m, "L");
    double err[2];
    spt_set_omega(d, 2.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    for (int k = 0; k < 2; k++) {
        double T = 0.03 * (k + 1), dl, fm, fs, qm, qs;
        spt_tolerance t = fx_tolerance(m, "L", T);
        ck_assert_int_eq(spt_sensitivity(d, 1, &iL, NULL, &dl, NULL), SPT_OK);
        ck_assert_int_eq(
            spt_first_order_stats(d, 1, &t, NULL, &dl, &fm, &fs, NULL, NULL, NULL, NULL), SPT_OK);
        ck_assert_int_eq(spt_quadrature(w, d, 1, &t, NULL, quad_nodes(12), &qm, &qs, NULL, NULL), SPT_OK);
        err[k] = fabs(fs - qs) / qs;
        ck_assert(err[k] < 0.01);
        ck_assert(fabs(fm - qm) / qm < (T / 3) * (T / 3) * 10);
    }
    ck_assert_msg(err[1] / err[0] > 3 && err[1] / err[0] < 5, "error ratio %g", err[1] / err[0]);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(first_order_near_critical)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    int iL = spt_param_index(m, "L");
    spt_tolerance t = fx_tolerance(m, "L", 0.03);
    double wc = sqrt(1.5 * FX_G);
    spt_set_omega(d, wc - 0.01);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double dl, fm, fs, ls, pc;
    ck_assert_int_eq(spt_sensitivity(d, 1, &iL, NULL, &dl, NULL), SPT_OK);
    ck_assert_int_eq(spt_first_order_stats(d, 1, &t, NULL, &dl, &fm, &fs, &ls, &pc, NULL, NULL),
                     SPT_OK);
    /* λ = 3g/(2L) - Ω² is linear in 1/L: σ_λ = 3g/(2L²) σ_L, p = Φ(-λ/σ_λ) */
    double lam = 1.5 * FX_G - (wc - 0.01) * (wc - 0.01), sl = 1.5 * FX_G * 0.01;
    ck_assert_rel_at(ls, sl, 1e-12, "lambda_std", wc - 0.01);
    ck_assert_rel_at(pc, 0.5 * erfc(lam / sl / sqrt(2.0)), 1e-10, "p_crossed", wc - 0.01);
    ck_assert_rel_at(fs, sl / (2 * sqrt(lam)), 1e-12, "std", wc - 0.01);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(shares_and_correlation)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m);
    int p[3] = {spt_param_index(m, "L1"), spt_param_index(m, "L2"), spt_param_index(m, "m")};
    spt_tolerance t[3] = {{.param = p[0], .tol = 0.03, .relative = 1},
                          {.param = p[1], .tol = 0.05, .relative = 1},
                          {.param = p[2], .tol = 0.1, .relative = 1}};
    spt_set_omega(d, 3.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double dl[6], std[2], share[6];
    ck_assert_int_eq(spt_sensitivity(d, 3, p, NULL, dl, NULL), SPT_OK);
    ck_assert_int_eq(spt_first_order_stats(d, 3, t, NULL, dl, NULL, std, NULL, NULL, share, NULL),
                     SPT_OK);
    for (int j = 0; j < 2; j++) {
        double w = spt_omega_n(d)[j], s1 = dl[j] / (2 * w) * 0.01, s2 = dl[2 + j] / (2 * w) * 0.05 / 3;
        ck_assert_rel_at(std[j], sqrt(s1 * s1 + s2 * s2), 1e-9, "std", 3.0);
        ck_assert_rel_at(share[j] + share[2 + j] + share[4 + j], 1, 1e-12, "shares", 3.0);
        ck_assert_rel_at(share[j], s1 * s1 / (std[j] * std[j]), 1e-9, "share L1", 3.0);
        ck_assert(fabs(share[4 + j]) < 1e-12); /* equal masses scale out of ω */
        /* fully correlated: σ = |s1 + s2|; anti-correlated: |s1 - s2| */
        for (int sign = -1; sign <= 1; sign += 2) {
            double R[9] = {1, sign, 0, sign, 1, 0, 0, 0, 1}, sc[2];
            ck_assert_int_eq(spt_first_order_stats(d, 3, t, R, dl, NULL, sc, NULL, NULL, NULL, NULL),
                             SPT_OK);
            ck_assert_rel_at(sc[j], fabs(s1 + sign * s2), 1e-9, "correlated std", 3.0);
        }
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* spt_first_order from dω/db is spt_first_order_stats from dλ/db, and both are
 * |dω/dL| σ_L for one tolerance. */
START_TEST(first_order_matches_stats)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = fx_equilibrium_at(m, 2.0);
    spt_tolerance t = fx_tolerance(m, "L", 0.03);
    double dl, dw, mean, std, mean2, std2;
    ck_assert_int_eq(spt_sensitivity(d, 1, &t.param, NULL, &dl, &dw), SPT_OK);
    ck_assert_int_eq(spt_first_order(d, 1, &t, &dw, &mean, &std, NULL), SPT_OK);
    ck_assert_int_eq(spt_first_order_stats(d, 1, &t, NULL, &dl, &mean2, &std2, NULL, NULL, NULL, NULL),
                     SPT_OK);
    ck_assert_double_eq(mean, spt_omega_n(d)[0]);
    ck_assert_double_eq(mean2, mean);
    ck_assert_double_rel(std, fabs(dw) * 0.01, 1e-14);
    ck_assert_double_rel(std2, std, 1e-14);
    /* no tolerance at all: no scatter */
    ck_assert_int_eq(spt_first_order(d, 0, NULL, NULL, &mean, &std, NULL), SPT_OK);
    ck_assert_double_eq(std, 0);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------------ errors ---- */

START_TEST(first_order_errors)
{
    spt_model *m = fx_pendulum(2.385, 0.731);
    spt_data *d = fx_data_at(m, 2.1);
    spt_tolerance tol = {.param = 2, .tol = 0.03, .relative = 1};
    double mean, std, dw = 1;
    ck_assert_double_eq(spt_tolerance_sigma(NULL, &tol), 0);
    ck_assert_double_eq(spt_tolerance_sigma(d, NULL), 0);
    ck_assert_double_rel(spt_tolerance_sigma(d, &tol), 0.03 * 0.731 / 3, 1e-15);
    ck_assert_int_eq(spt_first_order(NULL, 1, &tol, &dw, &mean, &std, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, -1, &tol, &dw, &mean, &std, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, 1, NULL, &dw, &mean, &std, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, 1, &tol, NULL, &mean, &std, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, 1, &tol, &dw, NULL, &std, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, 1, &tol, &dw, &mean, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order_stats(NULL, 1, &tol, NULL, &dw, &mean, &std, NULL, NULL,
                                           NULL, NULL),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_first_order_stats(d, 1, &tol, NULL, NULL, &mean, &std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    spt_error err = {.status = SPT_OK};
    ck_assert_int_eq(spt_first_order_stats(d, -1, &tol, NULL, &dw, &mean, &std, NULL, NULL, NULL,
                                           &err),
                     SPT_EINVAL);
    ck_assert_int_eq(err.status, SPT_EINVAL);
    ck_assert_message(err.text, "bad count");
    ck_assert_str_eq(spt_data_error(d), ""); /* d is only read */
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A tolerance on a parameter that does not exist, a negative tolerance, an unknown
 * distribution, and matrices that are no correlation matrix: SPT_EINVAL, and the
 * message names the parameter or the matrix. */
START_TEST(first_order_bad_tolerances)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = fx_equilibrium_at(m, 2);
    fx_bad_tolerance bad[FX_NBAD_TOLERANCES];
    fx_bad_tolerances(m, "L", bad);
    double mean, std, dl = 1;
    spt_error err;
    for (int k = 0; k < FX_NBAD_TOLERANCES; k++) {
        ck_assert_int_eq(spt_first_order_stats(d, 1, &bad[k].t, NULL, &dl, &mean, &std, NULL,
                                               NULL, NULL, &err),
                         SPT_EINVAL);
        ck_assert_message(err.text, bad[k].named);
        ck_assert_int_eq(spt_first_order(d, 1, &bad[k].t, &dl, &mean, &std, &err), SPT_EINVAL);
        ck_assert_message(err.text, bad[k].named);
    }
    spt_tolerance t[2] = {fx_tolerance(m, "L", 0.03), fx_tolerance(m, "m", 0.01)};
    double dl2[2] = {1, 1};
    const double R_bad[][4] = {{1, 0.5, 0.4, 1}, {2, 0, 0, 1}, {1, 1.5, 1.5, 1}, {1, NAN, NAN, 1}};
    for (size_t k = 0; k < sizeof R_bad / sizeof *R_bad; k++) {
        ck_assert_int_eq(spt_first_order_stats(d, 2, t, R_bad[k], dl2, &mean, &std, NULL, NULL,
                                               NULL, &err),
                         SPT_EINVAL);
        ck_assert_message(err.text, "correlation matrix");
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(correlation_matrix_errors)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_tolerance t[2] = {fx_tolerance(m, "L1", 0.03), fx_tolerance(m, "L2", 0.03)};
    double R[4];
    ck_assert_int_eq(spt_correlation_matrix(NULL, 2, t, R, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_correlation_matrix(m, -1, t, R, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_correlation_matrix(m, 2, NULL, R, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_correlation_matrix(m, 2, t, NULL, NULL), SPT_EINVAL);
    /* no pairs in the model: the identity */
    ck_assert_int_eq(spt_correlation_matrix(m, 2, t, R, NULL), SPT_OK);
    const double identity[4] = {1, 0, 0, 1};
    for (int k = 0; k < 4; k++)
        ck_assert_double_eq(R[k], identity[k]);
    ck_assert_int_eq(spt_correlation_matrix(m, 0, NULL, NULL, NULL), SPT_OK);
    spt_model_free(m);
}
END_TEST

Suite *first_order_suite(void)
{
    Suite *s = suite_create("first_order");
    TCase *tc = tcase_create("first_order");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, first_order_is_second_order_accurate);
    tcase_add_test(tc, first_order_near_critical);
    tcase_add_test(tc, shares_and_correlation);
    tcase_add_test(tc, first_order_matches_stats);
    suite_add_tcase(s, tc);

    tc = tcase_create("first_order_errors");
    tcase_add_test(tc, first_order_errors);
    tcase_add_test(tc, first_order_bad_tolerances);
    tcase_add_test(tc, correlation_matrix_errors);
    suite_add_tcase(s, tc);
    return s;
}
