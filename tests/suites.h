/* Every Check suite of the project, one per stage of the method; tests/main.c runs them
 * all. */
#ifndef SPT_TEST_SUITES_H
#define SPT_TEST_SUITES_H
#include <check.h>

Suite *ad_suite(void);          /* tests/check_ad.c: dual and hyper-dual numbers */
Suite *parse_suite(void);       /* tests/check_parse.c: expressions */
Suite *model_suite(void);       /* tests/check_model.c: building, validation, introspection */
Suite *workspace_suite(void);   /* tests/check_workspace.c: parameter values, state */
Suite *equilibrium_suite(void); /* tests/check_equilibrium.c: the solve and its failures */
Suite *linearize_suite(void);   /* tests/check_linearize.c: M̂, K̂, Ĉ and the modes */
Suite *sensitivity_suite(void); /* tests/check_sensitivity.c: AD vs finite differences */
Suite *pendulum_suite(void);    /* tests/check_pendulum.c: the paper's closed forms */
Suite *critical_suite(void);    /* tests/check_critical.c: critical speeds */
Suite *first_order_suite(void); /* tests/check_first_order.c: first-order statistics */
Suite *montecarlo_suite(void);  /* tests/check_montecarlo.c: Monte Carlo */
Suite *quadrature_suite(void);  /* tests/check_quadrature.c: the quadrature reference */
Suite *loader_suite(void);      /* tests/check_loader.c: model files and their errors */
Suite *cli_suite(void);         /* tests/check_cli.c: the spintol command */
Suite *threads_suite(void);     /* tests/check_threads.c: workspaces on threads, one model */
Suite *full_suite(void);        /* tests/check_full.c: gyroscopic and damped modes, ds/db */
Suite *problem_suite(void);     /* tests/check_problem.c: --problem, the full problem's statistics */

Suite *edges_suite(void);       /* tests/check_edges.c: parts that lose their equilibrium, ... */
Suite *branch_suite(void);      /* tests/check_branch.c: branch continuation, the sweep pair */
Suite *hostile_suite(void);     /* tests/check_hostile.c: limits, big models, careless input */
Suite *loops_suite(void);       /* tests/check_loops.c: closed kinematic loops */
Suite *track_suite(void);       /* tests/check_track.c: mode tracking along a sweep */
Suite *mpi_suite(void);         /* tests/check_mpi.c: the command over MPI ranks */

#endif
