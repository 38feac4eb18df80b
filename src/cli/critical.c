/* spintol critical: the speeds in a range where a mode goes unstable or resonates with
 * an engine order, each with its first-order scatter from the tolerances. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/cli/cli.h"

static const char help[] =
    "usage: spintol critical MODEL --omega A:B [--order K]... [--tol P=T[%][:dist]]...\n"
    "                        [--set P=V]... [--steps N] [--problem full|undamped] [--csv]\n"
    "\n"
    "Every speed in [A, B] (rad/s) where\n"
    "  instability  a stiffness eigenvalue of K^ phi = lambda M^ phi crosses 0 on the\n"
    "               branch continued from A (det K^ = 0: divergence; the mechanism leaves\n"
    "               its low-speed equilibrium at a pitchfork),\n"
    "  flutter      (full problem only) the growth rate Re s_j of a vibrating mode of\n"
    "               (s^2 M^ + s C^ + K^) x = 0 crosses 0 on the stable equilibrium, and\n"
    "  resonance    a frequency equals K times the speed, for each --order K (K = 1: the\n"
    "               Campbell diagram's line freq = Omega): with --problem full (the\n"
    "               default) the damped frequency Im s_j, with --problem undamped\n"
    "               sqrt(lambda_j);\n"
    "  tuned        a mode whose frequency is K times the speed at every speed (a tuned\n"
    "               absorber): its std is that of the order freq/Omega.\n"
    "Each is bracketed on a sweep of N steps (default 200), then found by Newton on the\n"
    "speed with exact AD derivatives.  std is the first-order standard deviation of the\n"
    "critical speed from the tolerances (the model's and --tol), by the implicit\n"
    "function theorem (dOmega_c/db = -(dg/db)/(dg/dOmega) with g = lambda_j, freq_j - K\n"
    "Omega or Re s_j); undefined where the derivative is not (repeated frequencies that\n"
    "the tolerances split, a defective root).  Modes are numbered in ascending order\n"
    "of frequency at the critical speed.\n"
    "\n"
    "options:\n"
    "  --omega A:B       speed range, rad/s\n"
    CLI_PROBLEM_HELP
    "  --order K         engine order for resonances (repeatable; any positive number)\n"
    "  --tol P=T         tolerance, as for sweep\n"
    "  --set P=V         override a parameter\n"
    "  --steps N         bracketing steps (default 200, at most 1000000)\n"
    "  --csv             CSV with columns kind,mode,order,Omega,std\n"
    "  -h, --help        this text\n"
    "\n"
    "A solver failure ends the search where it happens: the events below that speed are\n"
    "listed, the failure is said on stderr, and the exit status is 3.\n"
    "\n"
    "exit status: 0 ok, 1 usage or output error, 2 model error, 3 numerical failure\n"
    "(the search stopped early), 4 out of memory\n";

static int parse_interval(const char *text, double *a, double *b)
{
    char buf[256];
    if (strlen(text) >= sizeof buf)
        return cli_error(EXIT_USAGE, "--omega: too long");
    strcpy(buf, text);
    char *colon = strchr(buf, ':');
    if (!colon)
        return cli_error(EXIT_USAGE, "--omega '%s': expected A:B, e.g. 0:6", text);
    *colon = '\0';
    if (cli_number(buf, "--omega A", a) || cli_number(colon + 1, "--omega B", b))
        return EXIT_USAGE;
    if (!(*a < *b))
        return cli_error(EXIT_USAGE, "--omega '%s': need A < B", text);
    return EXIT_OK;
}

/* --steps: a million solves per branch is already hours for a large model. */
#define MAX_STEPS 1000000L

/* stopped: the search ended early (a solver failure), so an empty list is no answer. */
static void print(const spt_critical *c, int count, int csv, int stopped)
{
    if (csv)
        puts("kind,mode,order,Omega,std");
    else
        printf("%-12s %4s %6s %22s %22s\n", "kind", "mode", "order", "Omega (rad/s)",
               "std (rad/s)");
    for (int i = 0; i < count; i++) {
        const char *kind = c[i].kind == SPT_CRIT_INSTABILITY ? "instability"
                           : c[i].kind == SPT_CRIT_TUNED     ? "tuned"
                           : c[i].kind == SPT_CRIT_FLUTTER   ? "flutter"
                                                             : "resonance";
        if (csv) {
            printf("%s,%d,", kind, c[i].mode);
            cli_num(stdout, c[i].order, "");
            putchar(',');
            cli_num(stdout, c[i].omega, "");
            putchar(',');
            cli_num(stdout, c[i].std, "");
            putchar('\n');
        } else {
            printf("%-12s %4d ", kind, c[i].mode);
            if (c[i].kind != SPT_CRIT_INSTABILITY && c[i].kind != SPT_CRIT_FLUTTER)
                printf("%6g ", c[i].order);
            else
                printf("%6s ", "-");
            if (c[i].kind == SPT_CRIT_TUNED) /* at every speed: its std is the order's */
                printf("%22s ", "(every speed)");
            else
                printf("%22.15g ", c[i].omega);
            if (isfinite(c[i].std))
                printf("%22.6g\n", c[i].std);
            else
                printf("%22s\n", "undefined");
        }
    }
    if (!csv && count == 0)
        puts(stopped ? "(none found before the search stopped: see the message)"
                     : "(none in this range)");
}

int cmd_critical(int argc, char **argv)
{
    cli_opts o;
    spt_model *m = NULL;
    spt_data *d = NULL;
    spt_tolerance *tol = NULL;
    double *orders = NULL, a = 0, b = 0;
    spt_critical *found = NULL;
    int ntol = 0;
    int rc = cli_parse(argc, argv, OPT_OMEGA | OPT_SET | OPT_TOL | OPT_ORDER | OPT_CSV | OPT_PROBLEM,
                       help, &o);
    if (!rc)
        rc = parse_interval(o.omega, &a, &b);
    spt_critical_options co;
    spt_critical_default_options(&co);
    if (!rc && o.steps) {
        long steps = 0;
        rc = cli_count_in(o.steps, "--steps", 1, MAX_STEPS, &steps);
        co.steps = (int)steps;
    }
    if (!rc && !(orders = malloc(((size_t)o.norders + 1) * sizeof *orders)))
        rc = cli_error(EXIT_NOMEM, "out of memory");
    for (int i = 0; !rc && i < o.norders; i++) {
        rc = cli_number(o.orders[i], "--order", &orders[i]);
        if (!rc && !(orders[i] > 0))
            rc = cli_error(EXIT_USAGE, "--order '%s': must be positive", o.orders[i]);
    }
    if (!rc && !(m = cli_load(&o, &rc)))
        goto done;
    co.problem = o.problem;
    if (!rc && !(d = cli_data(m, &o, &rc)))
        goto done;
    if (!rc)
        rc = cli_tolerances(m, &o, &tol, &ntol);
    if (rc)
        goto done;
    int max = 256, count = 0;
    found = malloc((size_t)max * sizeof *found);
    if (!found) {
        rc = cli_error(EXIT_NOMEM, "out of memory");
        goto done;
    }
    int status = spt_critical_speeds(d, a, b, o.norders, orders, ntol, tol, &co, found, max,
                                     &count);
    if (count > max) {
        cli_error(0, "%d critical speeds found, the first %d listed", count, max);
        count = max;
    }
    /* a search that stopped early still has its events below the stop */
    print(found, count, o.csv, status != SPT_OK);
    if (status)
        rc = cli_error(cli_exit_status(status), "%s", spt_data_error(d));
done:
    free(found);
    free(orders);
    free(tol);
    spt_data_free(d);
    spt_model_free(m);
    cli_opts_free(&o);
    return rc == CLI_HELP_DONE ? EXIT_OK : rc;
}
