/* spintol modes / spintol sens: one speed, the equilibrium, its modes and their total
 * derivatives; on the full problem (--problem full, the default) the roots s_j of
 * (s² M̂ + s Ĉ + K̂) x = 0 and their derivatives too. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/cli/cli.h"

static const char modes_help[] =
    "usage: spintol modes MODEL --omega W [--set P=V]... [--problem full|undamped] [--csv]\n"
    "\n"
    "At the spin speed W (rad/s): the dynamic equilibrium q*, the eigenvalues lambda_j of\n"
    "K^ phi = lambda M^ phi (ascending; lambda_j < 0: divergence), and |C^|, the size of\n"
    "the gyroscopic/damping matrix (gyro = |C^|/sqrt(|K^||M^|); 0: C^ = 0).\n"
    "With --problem full (the default) the modes are those of the full problem\n"
    "(s^2 M^ + s C^ + K^) x = 0: per mode the root s_j = growth + i freq (Im s_j >= 0, one\n"
    "of each conjugate pair), the damped frequency freq_j = Im s_j (rad/s, 0 for a real\n"
    "root), the damping ratio zeta_j = -Re s_j/|s_j|, the growth rate Re s_j (1/s, > 0:\n"
    "unstable), the kind (stable, overdamped, flutter, divergence), and the complex mode\n"
    "shapes x_j (x' M^ x = 1, largest component real positive) as a magnitude and a phase\n"
    "(rad, in (-pi, pi]) per joint; ascending by frequency.  With --problem undamped the\n"
    "natural frequencies freq_j = sqrt(lambda_j) (an unstable mode shows -sqrt(-lambda_j)\n"
    "and is marked) and the mass-normalised real mode shapes phi_j, C^ left out: the\n"
    "output of earlier versions.\n"
    "\n"
    "options:\n"
    "  --omega W      spin speed, rad/s (a number or a formula such as 2*pi)\n"
    "  --set P=V      override the value of parameter P (repeatable)\n"
    CLI_PROBLEM_HELP
    "  --csv          CSV, one row per mode: full: Omega,mode,lambda,freq,zeta,growth,\n"
    "                 kind,status,q:<joint>...,mag:<joint>...,phase:<joint>...,gyro_norm,\n"
    "                 gyro; undamped: Omega,mode,lambda,freq,status,q:<joint>...,\n"
    "                 phi:<joint>...,gyro_norm,gyro.  status: ok, unstable (the mode\n"
    "                 grows), defective (full: two roots meet; its derivatives do not\n"
    "                 exist)\n"
    "  -h, --help     this text\n"
    "\n"
    "exit status: 0 ok, 1 usage or output error, 2 model error, 3 numerical failure or\n"
    "(full) a root that grows: the modes are printed, and stderr says which, 4 out of\n"
    "memory\n";

static const char sens_help[] =
    "usage: spintol sens MODEL --omega W [--wrt P]... [--set P=V]... [--matrices] [--csv]\n"
    "                      [--problem full|undamped]\n"
    "\n"
    "Total derivatives at the equilibrium of speed W with respect to each design variable\n"
    "b = P, through the equilibrium that moves with b: dq*/db, dlambda_j/db and\n"
    "dfreq_j/db (rad/s per unit of P).  With --problem full (the default) freq_j is the\n"
    "full problem's damped frequency Im s_j, and dgrowth_j/db (d Re s_j/db) and\n"
    "dzeta_j/db follow; a defective root (two roots meet) has none (empty, said on\n"
    "stderr).  With --problem undamped freq_j = sqrt(lambda_j).\n"
    "\n"
    "options:\n"
    "  --omega W      spin speed, rad/s\n"
    CLI_PROBLEM_HELP
    "  --wrt P        a design variable (repeatable; Omega allowed); default: the\n"
    "                 parameters of the model's tolerances\n"
    "  --set P=V      override the value of parameter P (repeatable)\n"
    "  --matrices     also the partial derivatives dK^/db, dM^/db (full: and dC^/db) at\n"
    "                 fixed q and their totals through dq*/db (n x n, rows i, columns j)\n"
    "  --csv          CSV, one row per design variable: param,dq:<joint>...,\n"
    "                 dlambda<j>...,dfreq<j>... (full: then dgrowth<j>...,dzeta<j>...;\n"
    "                 with --matrices also partialK_i_j, totalK_i_j, partialM_i_j,\n"
    "                 totalM_i_j, full: partialC_i_j, totalC_i_j)\n"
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

/* ------------------------------------------------------- the full problem ---- */

static const char *const kind_names[] = {"stable", "overdamped", "flutter", "divergence"};

static const char *kind_name(const spt_data *d, int j)
{
    int k = spt_full_mode_kind(d, j + 1);
    return k >= 0 && k < 4 ? kind_names[k] : "?";
}

/* The full problem's roots at the equilibrium just solved; prints the failure. */
static int full_solve(spt_data *d, double omega)
{
    int rc = spt_full_modes(d);
    if (rc)
        return cli_error(cli_exit_status(rc), "full problem at Omega = %.17g: %s", omega,
                         *spt_data_error(d) ? spt_data_error(d) : spt_strerror(rc));
    return EXIT_OK;
}

/* Component i of the complex right vector x_j: its magnitude and phase in (-π, π] (+0.0:
 * a negative zero imaginary part would make a real negative component -π). */
static void component(const spt_data *d, int i, int j, double *mag, double *phase)
{
    int n = spt_nfree(spt_data_model(d));
    const double *X = spt_full_vectors(d, 0);
    double re = X[2 * (i + (size_t)n * j)], im = X[2 * (i + (size_t)n * j) + 1] + 0.0;
    *mag = hypot(re, im);
    *phase = *mag > 0 ? atan2(im, re) : 0;
}

static const char *full_status(const spt_data *d, int j)
{
    int k = spt_full_mode_kind(d, j + 1);
    if (k == SPT_FULL_FLUTTER || k == SPT_FULL_DIVERGENCE)
        return "unstable";
    return spt_full_mode_defective(d, j + 1) ? "defective" : "ok";
}

static void modes_full_csv(const spt_model *m, const spt_data *d, double omega)
{
    int n = spt_nfree(m), nd = spt_ndof(d); /* coordinates, modes (fewer with loops) */
    printf("Omega,mode,lambda,freq,zeta,growth,kind,status");
    for (int i = 0; i < n; i++)
        printf(",q:%s", free_joint(m, i));
    for (int i = 0; i < n; i++)
        printf(",mag:%s", free_joint(m, i));
    for (int i = 0; i < n; i++)
        printf(",phase:%s", free_joint(m, i));
    printf(",gyro_norm,gyro\n");
    const double *q = spt_q((spt_data *)d);
    for (int j = 0; j < nd; j++) {
        const double *cols[] = {spt_lambda(d), spt_full_freq(d), spt_full_zeta(d),
                                spt_full_growth(d)};
        cli_num(stdout, omega, "");
        printf(",%d", j + 1);
        for (int c = 0; c < 4; c++) {
            printf(",");
            cli_num(stdout, cols[c][j], "");
        }
        printf(",%s,%s", kind_name(d, j), full_status(d, j));
        for (int i = 0; i < n; i++) {
            printf(",");
            cli_num(stdout, q[i], "");
        }
        double mag[2];
        for (int part = 0; part < 2; part++)
            for (int i = 0; i < n; i++) {
                component(d, i, j, &mag[0], &mag[1]);
                printf(",");
                cli_num(stdout, mag[part], "");
            }
        printf(",");
        cli_num(stdout, spt_gyro_norm(d), "");
        printf(",");
        cli_num(stdout, spt_gyro_ratio(d), "");
        printf("\n");
    }
}

static void modes_full_text(const spt_model *m, spt_data *d, double omega)
{
    int n = spt_nfree(m), nd = spt_ndof(d); /* coordinates, modes (fewer with loops) */
    const double *lambda = spt_lambda(d), *f = spt_full_freq(d), *g = spt_full_growth(d);
    printf("Omega = ");
    cli_num(stdout, omega, "?");
    printf(" rad/s\nequilibrium q* (Newton iterations: %d):\n", spt_iterations(d));
    for (int i = 0; i < n; i++) {
        printf("  %s = ", free_joint(m, i));
        cli_num(stdout, spt_q(d)[i], "undefined");
        printf("\n");
    }
    printf("stiffness eigenvalues of K^ phi = lambda M^ phi (ascending):\n  mode  lambda "
           "(1/s^2)\n");
    for (int j = 0; j < nd; j++) {
        printf("  %d  ", j + 1);
        cli_num(stdout, lambda[j], "undefined");
        printf("%s\n", lambda[j] < 0 ? "  negative: divergence" : "");
    }
    printf("modes of the full problem (s^2 M^ + s C^ + K^) x = 0 (ascending by frequency):\n"
           "  mode  s = growth + i freq (1/s, rad/s)  freq (rad/s)  zeta  kind\n");
    for (int j = 0; j < nd; j++) {
        printf("  %d  ", j + 1);
        cli_num(stdout, g[j], "undefined");
        printf(" + ");
        cli_num(stdout, f[j], "undefined");
        printf("i  ");
        cli_num(stdout, f[j], "undefined");
        printf("  ");
        cli_num(stdout, spt_full_zeta(d)[j], "undefined");
        printf("  %s%s\n", kind_name(d, j),
               spt_full_mode_defective(d, j + 1) ? " (defective: two roots meet)" : "");
    }
    printf("mode shapes (column j = x_j, x_j' M^ x_j = 1): magnitude, phase (rad)\n");
    for (int i = 0; i < n; i++) {
        printf("  %s", free_joint(m, i));
        for (int j = 0; j < nd; j++) {
            double mag, phase;
            component(d, i, j, &mag, &phase);
            printf("  ");
            cli_num(stdout, mag, "undefined");
            printf(" ");
            cli_num(stdout, phase, "undefined");
        }
        printf("\n");
    }
    printf("|C^| = ");
    cli_num(stdout, spt_gyro_norm(d), "undefined");
    printf(", gyro = |C^|/sqrt(|K^||M^|) = ");
    cli_num(stdout, spt_gyro_ratio(d), "undefined");
    printf(spt_gyro_ratio(d) == 0 ? " (the full modes are the undamped ones)\n"
                                  : " (in the full modes above)\n");
}

/* The full problem's modes; EXIT_NUMERIC (after printing them) when a root grows. */
static int modes_full(const spt_model *m, spt_data *d, const cli_opts *o, double omega)
{
    int rc = full_solve(d, omega);
    if (rc)
        return rc;
    if (o->csv)
        modes_full_csv(m, d, omega);
    else
        modes_full_text(m, d, omega);
    int unstable = spt_full_n_unstable(d);
    if (unstable == 0)
        return EXIT_OK;
    for (int j = 0; j < spt_ndof(d); j++)
        if (!strcmp(full_status(d, j), "unstable"))
            fprintf(stderr, "spintol: at Omega = %.17g mode %d grows (%s, growth rate %.6g "
                    "1/s): the equilibrium is unstable\n", omega, j + 1, kind_name(d, j),
                    spt_full_growth(d)[j]);
    return EXIT_NUMERIC;
}

int cmd_modes(int argc, char **argv)
{
    cli_opts o;
    spt_model *m;
    spt_data *d;
    double omega;
    int rc = setup(argc, argv, OPT_OMEGA | OPT_SET | OPT_CSV | OPT_PROBLEM, modes_help, &o, &m,
                   &d, &omega);
    if (!rc && o.problem == SPT_PROBLEM_FULL) {
        rc = modes_full(m, d, &o, omega);
    } else if (!rc) {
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

/* The matrices of --matrices for design variable p: partial and total dK^/db, dM^/db,
 * and on the full problem dC^/db (each n x n, in out[0..count)). */
static int sens_matrices(spt_data *d, int p, const double *dq, double *out[6], int count)
{
    int rc = spt_partial_K(d, p, out[0]);
    if (!rc)
        rc = spt_total_K(d, p, dq, out[1]);
    if (!rc)
        rc = spt_partial_M(d, p, out[2]);
    if (!rc)
        rc = spt_total_M(d, p, dq, out[3]);
    if (!rc && count > 4)
        rc = spt_partial_C(d, p, out[4]);
    if (!rc && count > 4)
        rc = spt_total_C(d, p, dq, out[5]);
    return rc;
}

static const char *const matrix_names[6] = {"partialK", "totalK", "partialM",
                                            "totalM",   "partialC", "totalC"};

static void sens_csv_header(const spt_model *m, const spt_data *d, int matrices, int full)
{
    int n = spt_nfree(m), nd = spt_ndof(d);
    printf("param");
    for (int i = 0; i < n; i++)
        printf(",dq:%s", free_joint(m, i));
    for (int j = 1; j <= nd; j++)
        printf(",dlambda%d", j);
    for (int j = 1; j <= nd; j++)
        printf(",dfreq%d", j);
    for (int j = 1; full && j <= nd; j++)
        printf(",dgrowth%d", j);
    for (int j = 1; full && j <= nd; j++)
        printf(",dzeta%d", j);
    for (int k = 0; matrices && k < (full ? 6 : 4); k++)
        for (int i = 1; i <= n; i++)
            for (int j = 1; j <= n; j++)
                printf(",%s_%d_%d", matrix_names[k], i, j);
    printf("\n");
}

/* The full problem's derivatives (dgrowth, dfreq, dzeta, n x nvar each) after the
 * undamped ones; a defective root's entries stay NaN (printed empty) and stderr says
 * which. */
static int sens_full(spt_data *d, double omega, const int *params, int nvar, double *dg,
                     double *df, double *dz)
{
    int rc = full_solve(d, omega);
    if (rc)
        return rc;
    rc = spt_full_sensitivity(d, nvar, params, NULL, dg, df, dz);
    if (rc == SPT_EDEFECTIVE) {
        for (int j = 1; j <= spt_ndof(d); j++)
            if (spt_full_mode_defective(d, j))
                fprintf(stderr, "spintol: at Omega = %.17g the root of mode %d is defective "
                        "(two roots meet): its derivatives do not exist (left empty)\n",
                        omega, j);
        return EXIT_OK;
    }
    if (rc) {
        const char *msg = spt_data_error(d);
        return cli_error(cli_exit_status(rc), "sensitivity at Omega = %.17g: %s", omega,
                         msg && *msg ? msg : spt_strerror(rc));
    }
    return EXIT_OK;
}

static int sens_run(const spt_model *m, spt_data *d, const cli_opts *o, double omega,
                    const int *params, int nvar)
{
    /* q has n values, the modes nd (fewer with closed loops) */
    int n = spt_nfree(m), nd = spt_ndof(d), full = o->problem == SPT_PROBLEM_FULL;
    int nmat = full ? 6 : 4;
    size_t nn = (size_t)n * n, nv = (size_t)n * nvar;
    double *buf = malloc((6 * nv + 6 * nn + 1) * sizeof *buf);
    if (!buf)
        return cli_error(EXIT_NOMEM, "out of memory");
    double *dq = buf, *dl = dq + nv, *dw = dl + nv, *dg = dw + nv, *df = dg + nv, *dz = df + nv;
    double *mat[6];
    for (int k = 0; k < 6; k++)
        mat[k] = dz + nv + (size_t)k * nn;
    int rc = spt_sensitivity(d, nvar, params, dq, dl, dw);
    if (rc) {
        const char *msg = spt_data_error(d);
        free(buf);
        return cli_error(cli_exit_status(rc), "sensitivity at Omega = %.17g: %s", omega,
                         msg && *msg ? msg : spt_strerror(rc));
    }
    if (full && (rc = sens_full(d, omega, params, nvar, dg, df, dz))) {
        free(buf);
        return rc;
    }
    /* the printed frequency and its derivative: ω_j, or on the full problem Im s_j */
    const double *freq = full ? spt_full_freq(d) : spt_omega_n(d), *dfreq = full ? df : dw;
    const char *no_derivative = full ? "undefined (defective root)" : "undefined (zero frequency)";
    if (o->csv)
        sens_csv_header(m, d, o->matrices, full);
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
            int unstable = full ? !strcmp(full_status(d, j), "unstable") : spt_lambda(d)[j] < 0;
            printf("  freq%d = ", j + 1);
            cli_num(stdout, freq[j], "undefined");
            if (full) {
                printf(" rad/s, zeta%d = ", j + 1);
                cli_num(stdout, spt_full_zeta(d)[j], "undefined");
                printf(", growth%d = ", j + 1);
                cli_num(stdout, spt_full_growth(d)[j], "undefined");
                printf(" 1/s%s\n", unstable ? " (unstable)" : "");
            } else {
                printf(" rad/s%s\n", unstable ? " (unstable)" : "");
            }
        }
    }
    for (int v = 0; v < nvar; v++) {
        const char *pname = spt_param_name(m, params[v]);
        const double *q = dq + (size_t)n * v, *l = dl + (size_t)nd * v;
        const double *w = dfreq + (size_t)nd * v, *g = dg + (size_t)nd * v, *z = dz + (size_t)nd * v;
        if (o->matrices && (rc = sens_matrices(d, params[v], q, mat, nmat))) {
            const char *msg = spt_data_error(d);
            cli_error(cli_exit_status(rc), "matrices for %s: %s", pname,
                      msg && *msg ? msg : spt_strerror(rc));
            free(buf);
            return cli_exit_status(rc);
        }
        if (o->csv) {
            printf("%s", pname);
            const double *cols[5] = {q, l, w, g, z};
            for (int k = 0; k < (full ? 5 : 3); k++)
                for (int i = 0; i < (k ? nd : n); i++) {
                    printf(",");
                    cli_num(stdout, cols[k][i], "");
                }
            for (int k = 0; o->matrices && k < nmat; k++)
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
            cli_num(stdout, w[j], no_derivative);
            if (full) {
                printf("  dgrowth%d/d%s = ", j + 1, pname);
                cli_num(stdout, g[j], no_derivative);
                printf("  dzeta%d/d%s = ", j + 1, pname);
                cli_num(stdout, z[j], no_derivative);
            }
            printf("\n");
        }
        if (o->matrices) {
            print_matrix("  partial dK^/db (fixed q):", mat[0], n);
            print_matrix("  total dK^/db:", mat[1], n);
            print_matrix("  partial dM^/db (fixed q):", mat[2], n);
            print_matrix("  total dM^/db:", mat[3], n);
            if (full) {
                print_matrix("  partial dC^/db (fixed q):", mat[4], n);
                print_matrix("  total dC^/db:", mat[5], n);
            }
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
    int rc = setup(argc, argv, OPT_OMEGA | OPT_SET | OPT_WRT | OPT_CSV | OPT_MATRICES | OPT_PROBLEM,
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
