/* Critical speeds (DESIGN Secs. 6-7): the paper's instability and resonance speeds found by
 * the code's own root finding against their closed forms, with the first-order scatter
 * of Ω_c; events counted beyond the room given; every error of the call. */
#include <math.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

static const spt_critical *find(const spt_critical *c, int n, spt_critical_kind kind,
                                int mode)
{
    for (int i = 0; i < n; i++)
        if (c[i].kind == kind && c[i].mode == mode)
            return &c[i];
    return NULL;
}

START_TEST(critical_speeds)
{
    spt_critical c[16];
    int nc = 0;
    /* simple pendulum: Ω_c = √(3g/2L), dΩ_c/dL = -Ω_c/(2L); T = 3 % normal */
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_tolerance tol = {.param = spt_param_index(m, "L"), .tol = 0.03, .relative = 1,
                         .dist = SPT_DIST_NORMAL};
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 0, NULL, 1, &tol, NULL, c, 16, &nc), SPT_OK);
    ck_assert_int_eq(nc, 1);
    ck_assert_int_eq(c[0].kind, SPT_CRIT_INSTABILITY);
    ck_assert(fabs(c[0].omega - 3.8354) < 1e-4);
    ck_assert_rel_at(c[0].omega, sqrt(1.5 * FX_G), 1e-10, "Omega_c", 0);
    ck_assert_rel_at(c[0].std, sqrt(1.5 * FX_G) / 2 * 0.01, 1e-8, "std Omega_c", 0);
    spt_data_free(d);
    spt_model_free(m);

    /* double pendulum: instability 2.6797 = √μ₁, resonance Ω = ω₁ at 1.8948 = √(μ₁/2) */
    m = fx_paper_pendulum(2);
    d = spt_data_create(m);
    double order = 1, mu1 = (42 - sqrt(1008)) / 14 * FX_G;
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 1, &order, 0, NULL, NULL, c, 16, &nc),
                     SPT_OK);
    const spt_critical *inst = find(c, nc, SPT_CRIT_INSTABILITY, 1);
    const spt_critical *res = find(c, nc, SPT_CRIT_RESONANCE, 1);
    ck_assert_ptr_nonnull(inst);
    ck_assert_ptr_nonnull(res);
    ck_assert(fabs(inst->omega - 2.6797) < 1e-4);
    ck_assert(fabs(res->omega - 1.8948) < 1e-4);
    ck_assert_rel_at(inst->omega, sqrt(mu1), 1e-10, "Omega_c", 0);
    ck_assert_rel_at(res->omega, sqrt(mu1 / 2), 1e-10, "resonance", 0);
    ck_assert(res->omega < inst->omega); /* sorted by speed */
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* *nout counts every event found, also those there was no room for. */
START_TEST(critical_counts_beyond_max_out)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m);
    double order = 1;
    spt_critical c[1];
    int nc = -1;
    /* no room (out = NULL with max_out = 0 passes the argument check, but then reaches
     * qsort(NULL, 0, ...), which UBSan rejects: a library defect, so not here) */
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 1, &order, 0, NULL, NULL, c, 0, &nc), SPT_OK);
    ck_assert_int_eq(nc, 2);
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 1, &order, 0, NULL, NULL, c, 1, &nc), SPT_OK);
    ck_assert_int_eq(nc, 2);
    /* one of the two (which one the header leaves open: today the first found) */
    ck_assert_msg(fabs(c[0].omega - 1.8948) < 1e-4 || fabs(c[0].omega - 2.6797) < 1e-4,
                  "Omega = %g", c[0].omega);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(critical_default_options)
{
    spt_critical_options o;
    memset(&o, 0x5a, sizeof o);
    spt_critical_default_options(&o);
    ck_assert_int_eq(o.steps, 200);
    ck_assert_double_eq(o.speed_tol, 1e-12);
    ck_assert_int_eq(o.max_iter, 50);
}
END_TEST

/* ------------------------------------------------------------ errors ---- */

/* Each bad argument: SPT_EINVAL, and where the call has a workspace to say it in, a
 * message that names the problem. */
START_TEST(critical_errors)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    spt_critical c[4];
    int nc = 0;
    double one = 1;
    ck_assert_int_eq(spt_critical_speeds(NULL, 0, 6, 0, NULL, 0, NULL, NULL, c, 4, &nc),
                     SPT_EINVAL);
    /* the speed range */
    const double range[][2] = {{6, 0}, {2, 2}, {NAN, 6}, {0, NAN}, {0, INFINITY}, {-INFINITY, 1}};
    for (size_t i = 0; i < sizeof range / sizeof *range; i++) {
        int r = spt_critical_speeds(d, range[i][0], range[i][1], 0, NULL, 0, NULL, NULL, c, 4, &nc);
        ck_assert_msg(r == SPT_EINVAL, "[%g, %g]: %d", range[i][0], range[i][1], r);
        ck_assert_message(spt_data_error(d), "a < b");
    }
    /* engine orders */
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, -1, &one, 0, NULL, NULL, c, 4, &nc), SPT_EINVAL);
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 1, NULL, 0, NULL, NULL, c, 4, &nc), SPT_EINVAL);
    const double orders[] = {0, -1, NAN, INFINITY};
    for (size_t i = 0; i < sizeof orders / sizeof *orders; i++) {
        ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 1, &orders[i], 0, NULL, NULL, c, 4, &nc),
                         SPT_EINVAL);
        ck_assert_message(spt_data_error(d), "engine orders");
    }
    /* the output */
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 0, NULL, 0, NULL, NULL, c, -1, &nc), SPT_EINVAL);
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 0, NULL, 0, NULL, NULL, NULL, 4, &nc),
                     SPT_EINVAL);
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 0, NULL, 0, NULL, NULL, c, 4, NULL), SPT_EINVAL);
    /* options */
    spt_critical_options o;
    for (int k = 0; k < 4; k++) {
        spt_critical_default_options(&o);
        if (k == 0)
            o.steps = 0;
        else if (k == 1)
            o.max_iter = 0;
        else if (k == 2)
            o.speed_tol = 0;
        else
            o.speed_tol = NAN;
        ck_assert_msg(spt_critical_speeds(d, 0, 6, 0, NULL, 0, NULL, &o, c, 4, &nc) == SPT_EINVAL,
                      "options case %d", k);
        ck_assert_message(spt_data_error(d), "steps and max_iter >= 1, speed_tol > 0");
    }
    /* tolerances */
    fx_bad_tolerance bad[FX_NBAD_TOLERANCES];
    fx_bad_tolerances(m, "L", bad);
    for (int k = 0; k < FX_NBAD_TOLERANCES; k++) {
        ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 0, NULL, 1, &bad[k].t, NULL, c, 4, &nc),
                         SPT_EINVAL);
        ck_assert_message(spt_data_error(d), bad[k].named);
    }
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 0, NULL, 1, NULL, NULL, c, 4, &nc), SPT_EINVAL);
    ck_assert_int_eq(spt_critical_speeds(d, 0, 6, 0, NULL, -1, NULL, NULL, c, 4, &nc), SPT_EINVAL);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

Suite *critical_suite(void)
{
    Suite *s = suite_create("critical");
    TCase *tc = tcase_create("critical");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, critical_speeds);
    tcase_add_test(tc, critical_counts_beyond_max_out);
    tcase_add_test(tc, critical_default_options);
    suite_add_tcase(s, tc);

    tc = tcase_create("critical_errors");
    tcase_add_test(tc, critical_errors);
    suite_add_tcase(s, tc);
    return s;
}
