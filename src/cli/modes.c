/* spintol modes / spintol sens: one speed, the equilibrium, its modes and their total
 * derivatives. */
#include <stdio.h>
#include <stdlib.h>

#include "src/cli/cli.h"

static const char modes_help[] =
    "usage: spintol modes MODEL --omega W [--set P=V]... [--csv]\n"
    "\n"
    "At the spin speed W (rad/s): the dynamic equilibrium q*, the eigenvalues lambda_j of\n"
    "K^ phi = lambda M^ phi, the natural frequencies freq_j = sqrt(lambda_j) in rad/s\n"
    "(ascending; an unstable mode, lambda_j < 0, shows -sqrt(-lambda_j) and is marked),\n"
    "the mass-normalised mode shapes, and |C^|, the size of the gyroscopic/damping matrix\n"
    "the undamped frequencies leave out (gyro = |C^|/sqrt(|K^||M^|); 0: exact).\n"
    "\n"
    "options:\n"
    "  --omega W      spin speed, rad/s (a number or a formula such as 2*pi)\n"
    "  --set P=V      override the value of parameter P (repeatable)\n"
    "  --csv          CSV, one row per mode: Omega,mode,lambda,freq,status,q:<joint>...,\n"
    "                 phi:<joint>...,gyro_norm,gyro\n"
    "  -h, --help     this text\n"
    "\n"
    "exit status: 0 ok, 1 usage or output error, 2 model error, 3 numerical failure,\n"
    "4 out of memory\n";

static const char sens_help[] =
    "usage: spintol sens MODEL --omega W [--wrt P]... [--set P=V]... [--matrices] [--csv]\n"
    "\n"
    "Total derivatives at the equilibrium of speed W with respect to each design variable\n"
    "b = P, through the equilibrium that moves with b: dq*/db, dlambda_j/db and\n"
    "dfreq_j/db (rad/s per unit of P).\n"
    "\n"
    "options:\n"
    "  --omega W      spin speed, rad/s\n"
    "  --wrt P        a design variable (repeatable; Omega allowed); default: the\n"
    "                 parameters of the model's tolerances\n"
    "  --set P=V      override the value of parameter P (repeatable)\n"
    "  --matrices     also the partial derivatives dK^/db, dM^/db at fixed q and their\n"
    "                 totals through dq*/db (n x n, rows i, columns j)\n"
    "  --csv          CSV, one row per design variable: param,dq:<joint>...,\n"
    "                 dlambda<j>...,dfreq<j>... (with --matrices also partialK_i_j,\n"
    "                 totalK_i_j, partialM_i_j, totalM_i_j)\n"
    "  -h, --help     this text\n"
    "\n"
    "exit status: 0 ok, 1 usage or output error, 2 model error, 3 numerical failure (for\n"
    "example a singular K^ where the equilibrium must move), 4 out of memory\n";

/* Parse, load, apply --set and solve at --omega: the common start of both commands. */
static int setup(int argc, char **argv, unsigned allowed, const char *help, cli_opts *o,
                 spt_model **m, spt_data **d, double *omega)
{
    *m = NULL;
    *d = NULL;
    int rc = cli_parse(argc, argv, allowed, help, o);
    if (rc)
        return rc;
    if (cli_number(o->omega, "--omega", omega))
        return EXIT_USAGE;
    *m = cli_load(o, &rc);
    if (!*m)
        return rc;
    *d = cli_data(*m, o, &rc);
    if (!*d)
        return rc;
    return cli_solve(*d, *omega);
}

static void print_matrix(const char *title, const double *A, int n)
{
    printf("%s\n", title);
    for (int i = 0; i < n; i++) {
        printf(" ");
        for (int j = 0; j < n; j++) {
            printf("  ");
            cli_num(stdout, A[i + (size_t)n * j], "undefined");
        }
        printf("\n");
    }
}

static const char *free_joint(const spt_model *m, int i)
{
    return spt_joint_name(m, spt_free_body(m, i));
}

/* q: the equilibrium, spt_q(d) */
static void modes_csv(const spt_model *m, const spt_data *d, const double *q, double omega)
{
    int n = spt_nfree(m), nd = spt_ndof(d);
    printf("Omega,mode,lambda,freq,status");
    for (int i = 0; i < n; i++)
        printf(",q:%s", free_joint(m, i));
    for (int i = 0; i < n; i++)
        printf(",phi:%s", free_joint(m, i));
    printf(",gyro_norm,gyro\n");
    const double *lambda = spt_lambda(d), *w = spt_omega_n(d), *phi = spt_modes(d);
    for (int j = 0; j < nd; j++) {
        cli_num(stdout, omega, "");
        printf(",%d,", j + 1);
        cli_num(stdout, lambda[j], "");
        printf(",");
        cli_num(stdout, w[j], "");
        printf(",%s", lambda[j] < 0 ? "unstable" : "ok");
        for (int i = 0; i < n; i++) {
            printf(",");
            cli_num(stdout, q[i], "");
        }
        for (int i = 0; i < n; i++) {
            printf(",");
            cli_num(stdout, phi[i + (size_t)n * j], "");
        }
        printf(",");
        cli_num(stdout, spt_gyro_norm(d), "");
        printf(",");
        cli_num(stdout, spt_gyro_ratio(d), "");
        printf("\n");
    }
}

static void modes_text(const spt_model *m, spt_data *d, double omega)
{
    int n = spt_nfree(m), nd = spt_ndof(d);
    const double *lambda = spt_lambda(d), *w = spt_omega_n(d), *phi = spt_modes(d);
    printf("Omega = ");
    cli_num(stdout, omega, "?");
    printf(" rad/s\nequilibrium q* (Newton iterations: %d):\n", spt_iterations(d));
    for (int i = 0; i < n; i++) {
        printf("  %s = ", free_joint(m, i));
        cli_num(stdout, spt_q(d)[i], "undefined");
        printf("\n");
    }
    printf("modes (ascending):\n  mode  lambda (1/s^2)  freq (rad/s)\n");
    for (int j = 0; j < nd; j++) {
        printf("  %d  ", j + 1);
        cli_num(stdout, lambda[j], "undefined");
        printf("  ");
        cli_num(stdout, w[j], "undefined");
        printf("%s\n", lambda[j] < 0 ? "  unstable: freq is minus the growth rate" : "");
    }
    printf("mode shapes (column j = phi_j, phi_j' M^ phi_j = 1):\n");
    for (int i = 0; i < n; i++) {
        printf("  %s", free_joint(m, i));
        for (int j = 0; j < nd; j++) {
            printf("  ");
            cli_num(stdout, phi[i + (size_t)n * j], "undefined");
        }
        printf("\n");
    }
    printf("|C^| = ");
    cli_num(stdout, spt_gyro_norm(d), "undefined");
    printf(", gyro = |C^|/sqrt(|K^||M^|) = ");
    cli_num(stdout, spt_gyro_ratio(d), "undefined");
    printf(spt_gyro_ratio(d) == 0 ? " (undamped frequencies are exact)\n"
                                  : " (undamped frequencies are approximate)\n");
}

int cmd_modes(int argc, char **argv)
{
    cli_opts o;
    spt_model *m;
    spt_data *d;
    double omega;
    int rc = setup(argc, argv, OPT_OMEGA | OPT_SET | OPT_CSV, modes_help, &o, &m, &d, &omega);
    if (!rc) {
        if (o.csv)
            modes_csv(m, d, spt_q(d), omega);
        else
            modes_text(m, d, omega);
        if (spt_n_unstable(d) > 0)
            fprintf(stderr, "spintol: at Omega = %.17g the equilibrium has %d unstable "
                    "mode(s)\n", omega, spt_n_unstable(d));
    }
    spt_data_free(d);
    spt_model_free(m);
    cli_opts_free(&o);
    return rc == CLI_HELP_DONE ? EXIT_OK : rc;
}

/* The design variables: --wrt, or the tolerances' parameters. */
static int design_variables(const spt_model *m, const cli_opts *o, int **params, int *count)
{
    int n = o->nwrts ? o->nwrts : spt_ntolerance(m);
    if (n == 0)
        return cli_error(EXIT_USAGE, "sens: no design variable: give --wrt P, or tolerances "
                         "in the model");
    *params = malloc((size_t)n * sizeof **params);
    if (!*params)
        return cli_error(EXIT_NOMEM, "out of memory");
    for (int i = 0; i < n; i++) {
        (*params)[i] = o->nwrts ? cli_param(m, o->wrts[i], "--wrt", 1)
                                : spt_tolerance_at(m, i)->param;
        if ((*params)[i] < 0) {
            free(*params);
            *params = NULL;
            return EXIT_USAGE;
        }
    }
    *count = n;
    return EXIT_OK;
}

/* The four matrices of --matrices for design variable p: partial and total dK^/db,
 * dM^/db (each n x n, in out[0..3]). */
static int sens_matrices(spt_data *d, int p, const double *dq, double *out[4])
{
    int rc = spt_partial_K(d, p, out[0]);
    if (!rc)
        rc = spt_total_K(d, p, dq, out[1]);
    if (!rc)
        rc = spt_partial_M(d, p, out[2]);
    if (!rc)
        rc = spt_total_M(d, p, dq, out[3]);
    return rc;
}

static void sens_csv_header(const spt_model *m, const spt_data *d, int matrices)
{
    static const char *const names[4] = {"partialK", "totalK", "partialM", "totalM"};
    int n = spt_nfree(m), nd = spt_ndof(d);
    printf("param");
    for (int i = 0; i < n; i++)
        printf(",dq:%s", free_joint(m, i));
    for (int j = 1; j <= nd; j++)
        printf(",dlambda%d", j);
    for (int j = 1; j <= nd; j++)
        printf(",dfreq%d", j);
    for (int k = 0; matrices && k < 4; k++)
        for (int i = 1; i <= n; i++)
            for (int j = 1; j <= n; j++)
                printf(",%s_%d_%d", names[k], i, j);
    printf("\n");
}

static int sens_run(const spt_model *m, spt_data *d, const cli_opts *o, double omega,
                    const int *params, int nvar)
{
    /* q has n values, the modes nd (fewer with closed loops) */
    int n = spt_nfree(m), nd = spt_ndof(d);
    size_t nn = (size_t)n * n;
    double *buf = malloc((3 * (size_t)n * nvar + 4 * nn) * sizeof *buf);
    if (!buf)
        return cli_error(EXIT_NOMEM, "out of memory");
    double *dq = buf, *dl = dq + (size_t)n * nvar, *dw = dl + (size_t)n * nvar;
    double *mat[4] = {dw + (size_t)n * nvar, dw + (size_t)n * nvar + nn,
                      dw + (size_t)n * nvar + 2 * nn, dw + (size_t)n * nvar + 3 * nn};
    int rc = spt_sensitivity(d, nvar, params, dq, dl, dw);
    if (rc) {
        const char *msg = spt_data_error(d);
        free(buf);
        return cli_error(cli_exit_status(rc), "sensitivity at Omega = %.17g: %s", omega,
                         msg && *msg ? msg : spt_strerror(rc));
    }
    if (o->csv)
        sens_csv_header(m, d, o->matrices);
    else {
        printf("Omega = ");
        cli_num(stdout, omega, "?");
        printf(" rad/s\n");
        for (int i = 0; i < n; i++) {
            printf("  %s = ", free_joint(m, i));
            cli_num(stdout, spt_q(d)[i], "undefined");
            printf("\n");
        }
        for (int j = 0; j < nd; j++) {
            printf("  freq%d = ", j + 1);
            cli_num(stdout, spt_omega_n(d)[j], "undefined");
            printf(" rad/s%s\n", spt_lambda(d)[j] < 0 ? " (unstable)" : "");
        }
    }
    for (int v = 0; v < nvar; v++) {
        const char *pname = spt_param_name(m, params[v]);
        const double *q = dq + (size_t)n * v, *l = dl + (size_t)nd * v, *w = dw + (size_t)nd * v;
        if (o->matrices && (rc = sens_matrices(d, params[v], q, mat))) {
            const char *msg = spt_data_error(d);
            cli_error(cli_exit_status(rc), "matrices for %s: %s", pname,
                      msg && *msg ? msg : spt_strerror(rc));
            free(buf);
            return cli_exit_status(rc);
        }
        if (o->csv) {
            printf("%s", pname);
            const double *cols[3] = {q, l, w};
            for (int k = 0; k < 3; k++)
                for (int i = 0; i < (k ? nd : n); i++) {
                    printf(",");
                    cli_num(stdout, cols[k][i], "");
                }
            for (int k = 0; o->matrices && k < 4; k++)
                for (int i = 0; i < n; i++)
                    for (int j = 0; j < n; j++) {
                        printf(",");
                        cli_num(stdout, mat[k][i + (size_t)n * j], "");
                    }
            printf("\n");
            continue;
        }
        printf("with respect to %s (value ", pname);
        cli_num(stdout, spt_get_param(d, params[v]), "?");
        printf("):\n");
        for (int i = 0; i < n; i++) {
            printf("  dq:%s/d%s = ", free_joint(m, i), pname);
            cli_num(stdout, q[i], "undefined");
            printf("\n");
        }
        for (int j = 0; j < nd; j++) {
            printf("  dlambda%d/d%s = ", j + 1, pname);
            cli_num(stdout, l[j], "undefined");
            printf("  dfreq%d/d%s = ", j + 1, pname);
            cli_num(stdout, w[j], "undefined (zero frequency)");
            printf("\n");
        }
        if (o->matrices) {
            print_matrix("  partial dK^/db (fixed q):", mat[0], n);
            print_matrix("  total dK^/db:", mat[1], n);
            print_matrix("  partial dM^/db (fixed q):", mat[2], n);
            print_matrix("  total dM^/db:", mat[3], n);
        }
    }
    free(buf);
    return EXIT_OK;
}

int cmd_sens(int argc, char **argv)
{
    cli_opts o;
    spt_model *m;
    spt_data *d;
    double omega;
    int *params = NULL, nvar = 0;
    int rc = setup(argc, argv, OPT_OMEGA | OPT_SET | OPT_WRT | OPT_CSV | OPT_MATRICES,
                   sens_help, &o, &m, &d, &omega);
    if (!rc)
        rc = design_variables(m, &o, &params, &nvar);
    if (!rc)
        rc = sens_run(m, d, &o, omega, params, nvar);
    free(params);
    spt_data_free(d);
    spt_model_free(m);
    cli_opts_free(&o);
    return rc == CLI_HELP_DONE ? EXIT_OK : rc;
}
