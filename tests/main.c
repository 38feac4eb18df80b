/* Runs every suite; exit status 0 only if all tests pass. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "suites.h"
#include "tests/fixtures.h"

/* A fixture that cannot be built fails the test that asked for it, at the fixture's
 * line. */
void fx_fail(const char *file, int line, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    ck_abort_msg("fixture %s:%d: %s", file, line, msg);
}

int main(void)
{
    /* in the order of the method: below the model, the model, its stages, above them */
    SRunner *sr = srunner_create(ad_suite());
    srunner_add_suite(sr, parse_suite());
    srunner_add_suite(sr, model_suite());
    srunner_add_suite(sr, workspace_suite());
    srunner_add_suite(sr, equilibrium_suite());
    srunner_add_suite(sr, linearize_suite());
    srunner_add_suite(sr, sensitivity_suite());
    srunner_add_suite(sr, pendulum_suite());
    srunner_add_suite(sr, critical_suite());
    srunner_add_suite(sr, first_order_suite());
    srunner_add_suite(sr, montecarlo_suite());
    srunner_add_suite(sr, quadrature_suite());
    srunner_add_suite(sr, loader_suite());
    srunner_add_suite(sr, cli_suite());
    srunner_add_suite(sr, full_suite());
    srunner_add_suite(sr, problem_suite());
    srunner_add_suite(sr, edges_suite());
    srunner_add_suite(sr, threads_suite());
    srunner_add_suite(sr, branch_suite());
    srunner_add_suite(sr, hostile_suite());
    srunner_add_suite(sr, loops_suite());
    srunner_add_suite(sr, track_suite());
    srunner_add_suite(sr, mpi_suite());
    srunner_run_all(sr, CK_NORMAL);
    int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
