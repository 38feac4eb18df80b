/* Monte Carlo (DESIGN Sec. 6), the paper's baseline, on the paper's pendulums: within
 * its standard errors of the exact moments and crossing fractions, the same bits for
 * any number of threads, and every error of the call. */
#include <limits.h>
#include <math.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/closed_form.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

START_TEST(monte_carlo_converges)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_tolerance t = fx_tolerance(m, "L", 0.03);
    const double speeds[] = {2.0, 3.81, 5.0};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double W = speeds[k], mu, sd, mm, ms, se, cr;
        long failed = -1;
        cf_pendulum_moments(W, 0.01, &mu, &sd);
        spt_set_omega(d, W);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        spt_mc_options o;
        spt_mc_default_options(&o);
        o.samples = 3000;
        o.seed = 20261214;
        double straight = 0; /* the branch continued from low speeds: θ = 0 */
        o.branch_q = &straight;
        ck_assert_int_eq(spt_monte_carlo(w, d, 1, &t, NULL, &o, &mm, &ms, &se, &cr, NULL, &failed),
                         SPT_OK);
        ck_assert_int_eq(failed, 0);
        ck_assert_msg(fabs(mm - mu) <= 4 * sd / sqrt(o.samples), "MC mean %g vs %g", mm, mu);
        ck_assert_msg(se > 0 && fabs(ms - sd) <= 4 * se, "MC std %g vs %g (se %g)", ms, sd, se);
        /* past their own critical speed: L > L_c(Ω), probability 1 - Φ(z_c) */
        double zc = (1.5 * FX_G / (W * W) - 1) / 0.01, p = 0.5 * erfc(zc / sqrt(2.0));
        double se_p = sqrt(p * (1 - p) / o.samples);
        ck_assert_msg(fabs(cr - p) <= 4 * se_p + 1e-12, "crossed %g vs %g", cr, p);
    }
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(monte_carlo_thread_independent)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_tolerance t[2] = {{.param = spt_param_index(m, "L1"), .tol = 0.06, .relative = 1},
                          {.param = spt_param_index(m, "L2"), .tol = 0.02,
                           .dist = SPT_DIST_UNIFORM}};
    spt_set_omega(d, 2.7);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double r[2][4][2];
    for (int threads = 1; threads <= 2; threads++) {
        spt_mc_options o;
        spt_mc_default_options(&o);
        o.samples = 400;
        o.seed = 7;
        o.threads = threads;
        ck_assert_int_eq(spt_monte_carlo(w, d, 2, t, NULL, &o, r[threads - 1][0],
                                         r[threads - 1][1], r[threads - 1][2],
                                         r[threads - 1][3], NULL, NULL),
                         SPT_OK);
    }
    ck_assert(memcmp(r[0], r[1], sizeof r[0]) == 0);
    /* and another seed gives other numbers */
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = 400;
    o.seed = 8;
    double other[4][2];
    ck_assert_int_eq(spt_monte_carlo(w, d, 2, t, NULL, &o, other[0], other[1], other[2], other[3], NULL,
                                     NULL),
                     SPT_OK);
    ck_assert(other[1][0] != r[0][1][0]);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* spt_monte_carlo is a block of all the samples and its reduction: pieces computed
 * separately (1, 2, 3 of them, uneven ones, other thread counts) and reduced give the
 * same bits.  The single pendulum across its critical speed (parts past it, counted on
 * the straight branch) and the double pendulum with correlated tolerances. */
START_TEST(monte_carlo_blocks)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_tolerance t = fx_tolerance(m, "L", 0.03);
    spt_set_omega(d, 3.84);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = 301;
    o.seed = 20261215;
    double straight = 0, cr = 0;
    o.branch_q = &straight;
    tu_assert_mc_blocks(w, d, 1, &t, NULL, &o);
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &t, NULL, &o, NULL, NULL, NULL, &cr, NULL, NULL),
                     SPT_OK);
    ck_assert_msg(cr > 0.2 && cr < 0.8, "crossed %g: the case should have both kinds", cr);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);

    m = fx_paper_pendulum(2);
    d = spt_data_create(m);
    w = spt_stats_create(m);
    spt_tolerance t2[2] = {{.param = spt_param_index(m, "L1"), .tol = 0.06, .relative = 1},
                           {.param = spt_param_index(m, "L2"), .tol = 0.02,
                            .dist = SPT_DIST_UNIFORM}};
    const double R[4] = {1, 0.385, 0.385, 1};
    spt_set_omega(d, 2.7);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    o.branch_q = NULL;
    o.samples = 97;
    tu_assert_mc_blocks(w, d, 2, t2, R, &o);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(mc_default_options)
{
    spt_mc_options o;
    memset(&o, 0x5a, sizeof o);
    spt_mc_default_options(&o);
    ck_assert_int_eq(o.samples, 3000);
    ck_assert(o.seed == 1);
    ck_assert_int_eq(o.threads, 1);
    ck_assert_ptr_null(o.branch_q);
    ck_assert(o.progress == NULL);
    ck_assert_ptr_null(o.progress_ctx);
}
END_TEST

/* ------------------------------------------------------------ errors ---- */

/* A tolerance on a parameter that does not exist, a negative tolerance, an unknown
 * distribution, a matrix that is no correlation matrix, too few samples, a negative
 * thread count: SPT_EINVAL, with the reason in the statistics workspace (the nominal
 * workspace is only read). */
START_TEST(montecarlo_errors)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = fx_equilibrium_at(m, 2);
    spt_stats *w = spt_stats_create(m);
    fx_bad_tolerance bad[FX_NBAD_TOLERANCES];
    fx_bad_tolerances(m, "L", bad);
    double mean, std, R4 = 4;
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = 10;
    for (int k = 0; k < FX_NBAD_TOLERANCES; k++) {
        ck_assert_int_eq(spt_monte_carlo(w, d, 1, &bad[k].t, NULL, &o, &mean, &std, NULL, NULL, NULL, NULL),
                         SPT_EINVAL);
        ck_assert_message(spt_stats_error(w)->text, bad[k].named);
    }
    spt_tolerance good = fx_tolerance(m, "L", 0.03);
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &good, &R4, &o, &mean, &std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_message(spt_stats_error(w)->text, "correlation matrix");
    ck_assert_int_eq(spt_monte_carlo(w, d, -1, &good, NULL, &o, &mean, &std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, NULL, NULL, &o, &mean, &std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_monte_carlo(w, NULL, 1, &good, NULL, &o, &mean, &std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    o.samples = 1;
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &good, NULL, &o, &mean, &std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_message(spt_stats_error(w)->text, "at least 2 samples");
    o.samples = 10;
    o.threads = -3;
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &good, NULL, &o, &mean, &std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_message(spt_stats_error(w)->text, "0 <= threads <= 1024");
    /* the pieces: a block outside the samples or without its arrays, a reduction of too
     * few samples, of more modes than the model has, without its arrays */
    double v[20];
    unsigned char c[20];
    int st[20];
    o.threads = 1;
    const long bad_block[][2] = {{-1, 5}, {0, -1}, {LONG_MAX, 2}};
    for (size_t k = 0; k < sizeof bad_block / sizeof *bad_block; k++) {
        ck_assert_int_eq(spt_monte_carlo_block(w, d, 1, &good, NULL, &o, bad_block[k][0],
                                               bad_block[k][1], v, c, st),
                         SPT_EINVAL);
        ck_assert_message(spt_stats_error(w)->text, "first >= 0, count >= 0");
    }
    ck_assert_int_eq(spt_monte_carlo_block(w, d, 1, &good, NULL, &o, 0, 5, NULL, c, st),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_monte_carlo_block(w, d, 1, &bad[0].t, NULL, &o, 0, 5, v, c, st),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_monte_carlo_block(NULL, d, 1, &good, NULL, &o, 0, 5, v, c, st),
                     SPT_EINVAL);
    o.threads = SPT_MAX_THREADS + 1;
    ck_assert_int_eq(spt_monte_carlo_block(w, d, 1, &good, NULL, &o, 0, 5, v, c, st),
                     SPT_EINVAL);
    o.threads = 1;
    /* nothing to do is not an error, and writes nothing */
    st[0] = 12345;
    ck_assert_int_eq(spt_monte_carlo_block(w, d, 1, &good, NULL, &o, 3, 0, NULL, NULL, NULL),
                     SPT_OK);
    ck_assert_int_eq(spt_monte_carlo_block(w, d, 1, &good, NULL, &o, 7, 10, v, c, st), SPT_OK);
    ck_assert_int_eq(spt_monte_carlo_reduce(w, 1, 1, v, c, st, &mean, &std, NULL, NULL, NULL,
                                            NULL),
                     SPT_EINVAL);
    ck_assert_message(spt_stats_error(w)->text, "at least 2 samples");
    ck_assert_int_eq(spt_monte_carlo_reduce(w, 2, 10, v, c, st, &mean, &std, NULL, NULL, NULL,
                                            NULL),
                     SPT_EINVAL);
    ck_assert_message(spt_stats_error(w)->text, "1 <= n <= 1 modes");
    ck_assert_int_eq(spt_monte_carlo_reduce(w, 1, 10, v, NULL, st, &mean, &std, NULL, NULL,
                                            NULL, NULL),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_monte_carlo_reduce(NULL, 1, 10, v, c, st, &mean, &std, NULL, NULL,
                                            NULL, NULL),
                     SPT_EINVAL);
    /* fewer than two parts with an equilibrium */
    for (int k = 1; k < 10; k++)
        st[k] = k % 2 ? SPT_MC_LOST : SPT_EMASS;
    ck_assert_int_eq(spt_monte_carlo_reduce(w, 1, 10, v, c, st, &mean, &std, NULL, NULL, NULL,
                                            NULL),
                     SPT_ENOCONV);
    ck_assert_message(spt_stats_error(w)->text, "5 of 10 samples have no equilibrium and 4 "
                                                "failed to solve (first: ");
    ck_assert_str_eq(spt_data_error(d), "");
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* One statistics workspace for a whole sweep gives the bits that a new one per speed
 * gives (nothing of one call leaks into the next), writes nothing into the nominal
 * workspace, and refuses quadrature options out of range. */
START_TEST(stats_workspace_reused)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m);
    spt_stats *kept = spt_stats_create(m);
    spt_tolerance t = {.param = spt_param_index(m, "L1"), .tol = 0.03, .relative = 1};
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = 64;
    o.threads = 2;
    const double speeds[] = {1.3, 2.75, 0.4}; /* below, past the critical speed, back */
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        spt_set_omega(d, speeds[k]);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        double a[2][4], b[2][4];
        spt_stats *fresh = spt_stats_create(m);
        ck_assert_int_eq(spt_monte_carlo(kept, d, 1, &t, NULL, &o, a[0], a[0] + 2, a[1], a[1] + 2, NULL,
                                         NULL),
                         SPT_OK);
        ck_assert_int_eq(spt_monte_carlo(fresh, d, 1, &t, NULL, &o, b[0], b[0] + 2, b[1],
                                         b[1] + 2, NULL, NULL),
                         SPT_OK);
        ck_assert(memcmp(a, b, sizeof a) == 0);
        ck_assert_int_eq(spt_quadrature(kept, d, 1, &t, NULL, quad_nodes(7), a[0], a[0] + 2,
                                        NULL, NULL),
                         SPT_OK);
        ck_assert_int_eq(spt_quadrature(fresh, d, 1, &t, NULL, quad_nodes(7), b[0], b[0] + 2,
                                        NULL, NULL),
                         SPT_OK);
        ck_assert(memcmp(a[0], b[0], sizeof a[0]) == 0);
        spt_stats_free(fresh);
    }
    ck_assert_str_eq(spt_data_error(d), "");
    ck_assert_int_eq(spt_stats_error(kept)->status, SPT_OK);
    double mean[2], std[2];
    ck_assert_int_eq(spt_quadrature(kept, d, 1, &t, NULL, quad_nodes(0), mean, std, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_stats_error(kept)->status, SPT_EINVAL);
    ck_assert(strstr(spt_stats_error(kept)->text, "nodes") != NULL);
    ck_assert_int_eq(spt_quadrature(NULL, d, 1, &t, NULL, NULL, mean, std, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_monte_carlo(NULL, d, 1, &t, NULL, &o, mean, std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_ptr_null(spt_stats_create(NULL));
    spt_stats_free(kept);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

Suite *montecarlo_suite(void)
{
    Suite *s = suite_create("montecarlo");
    TCase *tc = tcase_create("montecarlo");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, monte_carlo_converges);
    tcase_add_test(tc, monte_carlo_thread_independent);
    tcase_add_test(tc, monte_carlo_blocks);
    tcase_add_test(tc, mc_default_options);
    tcase_add_test(tc, stats_workspace_reused);
    suite_add_tcase(s, tc);

    tc = tcase_create("montecarlo_errors");
    tcase_add_test(tc, montecarlo_errors);
    suite_add_tcase(s, tc);
    return s;
}
