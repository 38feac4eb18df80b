/* Every Check suite of the project; tests/main.c runs them all. */
#ifndef SPT_TEST_SUITES_H
#define SPT_TEST_SUITES_H
#include <check.h>

Suite *ad_suite(void);          /* tests/check_ad.c: dual and hyper-dual numbers */
Suite *model_suite(void);       /* tests/check_model.c: building, validation, errors */
Suite *dynamics_suite(void);    /* tests/check_dynamics.c: AD derivatives vs finite differences */
Suite *pendulum_suite(void);    /* tests/check_pendulum.c: closed forms, critical speeds */
Suite *statistics_suite(void);   /* tests/check_statistics.c: Monte Carlo, quadrature, first order */
Suite *parse_suite(void);       /* tests/check_parse.c: expressions */
Suite *loader_suite(void);      /* tests/check_loader.c: model files and their errors */
Suite *cli_suite(void);         /* tests/check_cli.c: the spintol command */
Suite *threads_suite(void);     /* tests/check_threads.c: workspaces on threads, one model */
Suite *full_suite(void);        /* tests/check_full.c: gyroscopic and damped modes, ds/db */

Suite *edges_suite(void);       /* tests/check_edges.c: parts that lose their equilibrium, ... */

#endif
