/* Threads sharing one model: Monte Carlo on 4 threads over a model whose samples
 * sometimes fail.  The failures must stay in the workers' workspaces (a finalized model
 * is never written), the run must give the same bits as on 1 thread, and `make
 * test-tsan` must find no race. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/testutil.h"

#define OMEGA 2.385

static spt_expr expr(spt_model *m, const char *text)
{
    int col = 0;
    spt_expr e = spt_parse(m, text, &col);
    ck_assert_msg(e >= 0, "'%s': %s (column %d)", text, spt_model_error(m), col);
    return e;
}

/* A rod of mass m and length L (1 m) hinged about y on a shaft spinning about z, with a
 * torsional spring k = log(L - 0.99) + 10 on the hinge: not finite for L <= 0.99, one
 * sigma below the nominal L for L ± 3 % (σ = 1 %): Φ(-1), about 16 % of the samples. */
static spt_model *failing_spring_pendulum(void)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr mass = spt_param(m, "m", 3), L = spt_param(m, "L", 1);
    ck_assert(mass >= 0 && L >= 0);
    spt_joint j;
    spt_joint_init(&j);
    j.name = "spin";
    j.prescribed = 1;
    j.speed = spt_omega(m);
    int shaft = spt_body_add(m, "shaft", &j);
    ck_assert_int_gt(shaft, 0);
    spt_joint_init(&j);
    j.name = "theta";
    j.parent = shaft;
    j.axis[1] = SPT_ONE;
    j.axis[2] = SPT_ZERO;
    j.stiffness = expr(m, "log(L - 0.99) + 10");
    j.initial = expr(m, "0.1");
    j.line = 12, j.col = 7; /* as a loader would set them */
    int bar = spt_body_add(m, "bar", &j);
    ck_assert_int_gt(bar, 0);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, expr(m, "-1")};
    spt_expr origin[3] = {SPT_ZERO, SPT_ZERO, SPT_ZERO};
    ck_assert_int_eq(spt_add_rod(m, bar, mass, L, down, origin), SPT_OK);
    ck_assert_msg(spt_model_finalize(m) == SPT_OK, "%s", spt_model_error(m));
    return m;
}

/* The model's error record is empty: nothing wrote it since finalize. */
static void assert_model_error_empty(const spt_model *m)
{
    const spt_error *e = spt_model_last_error(m);
    ck_assert_ptr_nonnull(e);
    ck_assert_msg(e->status == SPT_OK && e->text[0] == '\0' && e->line == 0 && e->column == 0,
                  "the model's error record was written: status %d, '%s'", e->status, e->text);
    ck_assert_str_eq(spt_model_error(m), "");
}

START_TEST(monte_carlo_failing_samples_threads)
{
    spt_model *m = failing_spring_pendulum();
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    ck_assert_ptr_nonnull(d);
    ck_assert_ptr_nonnull(w);
    spt_set_omega(d, OMEGA);
    ck_assert_msg(spt_equilibrium(d, NULL) == SPT_OK, "%s", spt_data_error(d));
    assert_model_error_empty(m);
    spt_tolerance t = {.param = spt_param_index(m, "L"), .tol = 0.03, .relative = 1};
    const long N = 400;
    double r[2][4][1];
    long failed[2] = {-1, -1};
    for (int k = 0; k < 2; k++) {
        spt_mc_options o;
        spt_mc_default_options(&o);
        o.samples = N;
        o.seed = 11;
        o.threads = k == 0 ? 1 : 4;
        long lost = -1;
        int status = spt_monte_carlo(w, d, 1, &t, NULL, &o, r[k][0], r[k][1], r[k][2], r[k][3],
                                     &lost, &failed[k]);
        ck_assert_msg(status == SPT_OK, "%d threads: %s", o.threads, spt_stats_error(w)->text);
        ck_assert_int_eq(lost, 0); /* a value not finite is a failure, not a lost part */
        /* the nominal workspace is only read */
        ck_assert_str_eq(spt_data_error(d), "");
        ck_assert_msg(failed[k] > N / 20 && failed[k] < N / 3, "%d threads: %ld of %ld failed",
                      o.threads, failed[k], N);
        ck_assert(isfinite(r[k][0][0]) && r[k][1][0] > 0);
        assert_model_error_empty(m);
    }
    ck_assert_int_eq(failed[0], failed[1]);
    /* the failing samples in pieces, each on 1 to 3 threads: the same bits */
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = 120;
    o.seed = 11;
    ck_assert_int_gt(tu_assert_mc_blocks(w, d, 1, &t, NULL, &o), 0);
    assert_model_error_empty(m);
    ck_assert_msg(memcmp(r[0], r[1], sizeof r[0]) == 0, "1 and 4 threads differ: %.17g %.17g",
                  r[0][1][0], r[1][1][0]);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Workspaces of one model failing on their own threads keep their own records, with
 * the joint's place in the source. */
START_TEST(workspaces_fail_independently)
{
    spt_model *m = failing_spring_pendulum();
    enum { W = 4 };
    spt_data *d[W];
    int status[W];
    for (int i = 0; i < W; i++) {
        d[i] = spt_data_create(m);
        ck_assert_ptr_nonnull(d[i]);
        spt_set_omega(d[i], OMEGA);
        /* even workspaces fail: L below 0.99 */
        spt_set_param_by_name(d[i], "L", i % 2 ? 1.01 + 0.001 * i : 0.98 - 0.001 * i);
    }
#pragma omp parallel for num_threads(W)
    for (int i = 0; i < W; i++)
        status[i] = spt_equilibrium(d[i], NULL);
    for (int i = 0; i < W; i++) {
        if (i % 2) {
            ck_assert_msg(status[i] == SPT_OK, "workspace %d: %s", i, spt_data_error(d[i]));
        } else {
            ck_assert_int_eq(status[i], SPT_EDOMAIN);
            const spt_error *e = spt_data_last_error(d[i]);
            ck_assert_int_eq(e->status, SPT_EDOMAIN);
            ck_assert_int_eq(e->line, 12);
            ck_assert_int_eq(e->column, 7);
            ck_assert_ptr_nonnull(strstr(e->text, "joint 'theta'"));
            char L[32];
            snprintf(L, sizeof L, "L = %g", 0.98 - 0.001 * i);
            ck_assert_msg(strstr(e->text, L), "workspace %d: '%s' has not '%s'", i, e->text, L);
        }
        spt_data_free(d[i]);
    }
    assert_model_error_empty(m);
    spt_model_free(m);
}
END_TEST

Suite *threads_suite(void)
{
    Suite *s = suite_create("threads");
    TCase *tc = tcase_create("shared model");
    tcase_set_timeout(tc, 120); /* ThreadSanitizer is slow */
    tcase_add_test(tc, monte_carlo_failing_samples_threads);
    tcase_add_test(tc, workspaces_fail_independently);
    suite_add_tcase(s, tc);
    return s;
}
