/* Runs every suite; exit status 0 only if all tests pass. */
#include <stdlib.h>

#include "suites.h"

int main(void)
{
    SRunner *sr = srunner_create(ad_suite());
    srunner_add_suite(sr, model_suite());
    srunner_add_suite(sr, dynamics_suite());
    srunner_add_suite(sr, pendulum_suite());
    srunner_add_suite(sr, statistics_suite());
    srunner_add_suite(sr, parse_suite());
    srunner_add_suite(sr, loader_suite());
    srunner_add_suite(sr, cli_suite());
    srunner_add_suite(sr, full_suite());
    srunner_add_suite(sr, edges_suite());
    srunner_add_suite(sr, threads_suite());
    srunner_run_all(sr, CK_NORMAL);
    int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
