/* The workspace (spt_data): parameter values by index and by name, copying another
 * workspace's state, resetting the coordinates, spt_validate at values set by hand, and
 * every error of those calls. */
#include <math.h>
#include <stdio.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

/* spt_data_copy_state takes the parameters and q; spt_reset_q goes back to the joints'
 * initial values. */
START_TEST(copy_and_reset_state)
{
    spt_model *m = fx_pendulum(2.385, 0.731);
    spt_data *d = fx_data_at(m, 2.1), *d3 = fx_data_at(m, 0);
    ck_assert_int_eq(spt_set_param(d, 2, 0.9), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    spt_q(d)[0] = 0.25; /* off the equilibrium, so that a copy of q shows */
    ck_assert_int_eq(spt_data_copy_state(d3, d), SPT_OK);
    ck_assert_double_eq(spt_get_param(d3, 2), 0.9);
    ck_assert_double_eq(spt_get_param(d3, 0), 2.1);
    ck_assert_double_eq(spt_q(d3)[0], 0.25);
    spt_reset_q(d3);
    ck_assert_double_eq(spt_q(d3)[0], 0);
    spt_data_free(d3);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* spt_validate repeats finalize's checks at the workspace's values: a length or a mass
 * set to a value that is not physical is found, and the message names the body. */
START_TEST(validate_at_set_values)
{
    spt_model *m = fx_pendulum(2.385, 0.731);
    spt_data *d = fx_data_at(m, 2.1);
    ck_assert_int_eq(spt_validate(d), SPT_OK);
    const struct {
        const char *param;
        double value, nominal;
    } bad[] = {{"L", -0.731, 0.731}, {"L", 0, 0.731}, {"m", 0, 2.385}, {"m", -2.385, 2.385}};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        ck_assert_int_eq(spt_set_param_by_name(d, bad[i].param, bad[i].value), SPT_OK);
        ck_assert_msg(spt_validate(d) == SPT_EMODEL, "%s = %g accepted", bad[i].param,
                      bad[i].value);
        ck_assert_message(spt_data_error(d), "'bar'");
        ck_assert_int_eq(spt_set_param_by_name(d, bad[i].param, bad[i].nominal), SPT_OK);
        ck_assert_int_eq(spt_validate(d), SPT_OK);
    }
    ck_assert_int_eq(spt_validate(NULL), SPT_EINVAL);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(workspace_errors)
{
    spt_model *m = fx_pendulum(2.385, 0.731), *m2 = fx_pendulum(3, 1);
    spt_data *d = fx_data_at(m, 2.1), *d2 = fx_data_at(m2, 2.1);
    int np = spt_nparam(m);
    /* no workspace */
    ck_assert_int_eq(spt_set_param(NULL, 0, 1), SPT_EINVAL);
    ck_assert_int_eq(spt_set_param_by_name(NULL, "L", 1), SPT_EINVAL);
    ck_assert_int_eq(spt_set_omega(NULL, 1), SPT_EINVAL);
    ck_assert_double_eq(spt_get_param(NULL, 0), 0);
    ck_assert_int_eq(spt_data_copy_state(NULL, d), SPT_EINVAL);
    ck_assert_int_eq(spt_data_copy_state(d, NULL), SPT_EINVAL);
    ck_assert_ptr_null(spt_q(NULL));
    spt_reset_q(NULL);
    spt_data_free(NULL);
    ck_assert_ptr_null(spt_data_model(NULL));
    ck_assert_message(spt_data_error(NULL), NULL);
    /* no model */
    ck_assert_ptr_null(spt_data_create(NULL));

    /* parameter values and indices */
    const int bad_index[] = {-1, np, 1000};
    for (size_t i = 0; i < sizeof bad_index / sizeof *bad_index; i++) {
        int b = bad_index[i];
        char num[16];
        snprintf(num, sizeof num, "%d", b);
        ck_assert_int_eq(spt_set_param(d, b, 1), SPT_EINVAL);
        ck_assert_message(spt_data_error(d), num);
        ck_assert_double_eq(spt_get_param(d, b), 0);
    }
    ck_assert_int_eq(spt_set_param(d, 2, NAN), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), "'L'");
    ck_assert_int_eq(spt_set_param(d, 0, INFINITY), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), "Omega");
    ck_assert_int_eq(spt_set_omega(d, NAN), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), "Omega");
    ck_assert_double_eq(spt_get_param(d, 0), 2.1); /* unchanged */
    ck_assert_double_eq(spt_get_param(d, 2), 0.731);
    ck_assert_int_eq(spt_set_param_by_name(d, "L3", 1), SPT_ENAME);
    ck_assert_message(spt_data_error(d), "'L3'");
    ck_assert_int_eq(spt_set_param_by_name(d, NULL, 1), SPT_EINVAL);
    ck_assert_int_eq(spt_set_param_by_name(d, "L", 0.813), SPT_OK);
    ck_assert_double_eq(spt_get_param(d, 2), 0.813);
    /* another model's workspace */
    ck_assert_int_eq(spt_data_copy_state(d, d2), SPT_EINVAL);
    ck_assert_double_eq(spt_get_param(d, 2), 0.813); /* nothing copied */
    ck_assert_ptr_eq(spt_data_model(d), m);
    spt_data_free(d);
    spt_data_free(d2);
    spt_model_free(m);
    spt_model_free(m2);
}
END_TEST

Suite *workspace_suite(void)
{
    Suite *s = suite_create("workspace");
    TCase *tc = tcase_create("workspace");
    tcase_add_test(tc, copy_and_reset_state);
    tcase_add_test(tc, validate_at_set_values);
    suite_add_tcase(s, tc);

    tc = tcase_create("workspace_errors");
    tcase_add_test(tc, workspace_errors);
    suite_add_tcase(s, tc);
    return s;
}
