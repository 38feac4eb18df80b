/* spintol sweep: a speed range, one CSV row per speed.  Each speed continues from the
 * last good equilibrium; a failure at one speed fills that row's status and the sweep
 * goes on.  -o FILE is written to a temporary file beside it and renamed at the end, so
 * FILE is either complete or untouched, also when the sweep is interrupted. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "src/cli/cli.h"

static const char help[] =
    "usage: spintol sweep MODEL --omega A:B:STEP [--tol P=T[%][:dist]]... [--set P=V]...\n"
    "                    [-o FILE]\n"
    "\n"
    "Speeds Omega = A + i*STEP, i = 0..round((B-A)/STEP) (A:A:1 is one speed), each solved\n"
    "from the previous equilibrium.  CSV on stdout (or FILE), one row per speed:\n"
    "  Omega, q:<joint> (each free joint), lambda<j>, freq<j> (rad/s),\n"
    "  dfreq<j>/d<P> (each design variable P, the tolerances), mean<j>, std<j> (first\n"
    "  order, all tolerances together), gyro (|C^|/sqrt(|K^||M^|)), status\n"
    "with modes j = 1..n in ascending order of frequency.  status is ok, unstable (a\n"
    "mode with lambda < 0; its freq is minus its growth rate), or the failure; the\n"
    "columns a failure leaves undefined are empty, and the sweep goes on.\n"
    "\n"
    "options:\n"
    "  --omega A:B:STEP  speed range, rad/s (each part a number or a formula)\n"
    "  --tol P=T         tolerance +-T on parameter P, absolute; P=T% relative to its\n"
    "                    value; append :uniform (sigma = T/sqrt 3) or :normal (default,\n"
    "                    sigma = T/3).  Adds to or overrides the model's tolerances\n"
    "  --set P=V         override the value of parameter P (repeatable)\n"
    "  -o, --output FILE write the CSV to FILE (atomically: complete or not at all)\n"
    "  -h, --help        this text\n"
    "\n"
    "exit status: 0 ok, 1 usage or output error, 2 model error, 3 if any speed failed\n";

/* The temporary output file, removed by the signal handler. */
static char *tmp_path;
static volatile sig_atomic_t tmp_live;

static void on_signal(int sig)
{
    if (tmp_live)
        unlink(tmp_path);
    /* Die of the signal, as the shell expects: default action, delivered on return. */
    struct sigaction dfl;
    memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(sig, &dfl, NULL);
    raise(sig);
}

/* The speeds A:B:STEP: count = round((B - A)/STEP) + 1, none beyond B. */
static int parse_range(const char *text, double *a, double *step, long *count)
{
    char buf[256];
    if (strlen(text) >= sizeof buf)
        return cli_error(EXIT_USAGE, "--omega: too long");
    strcpy(buf, text);
    char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    if (!c1 || !c2)
        return cli_error(EXIT_USAGE, "--omega '%s': expected A:B:STEP, e.g. 0:6:0.01", text);
    *c1 = *c2 = '\0';
    double b;
    if (cli_number(buf, "--omega A", a) || cli_number(c1 + 1, "--omega B", &b) ||
        cli_number(c2 + 1, "--omega STEP", step))
        return EXIT_USAGE;
    if (b == *a) {
        *count = 1;
        return EXIT_OK;
    }
    double steps = (b - *a) / *step;
    if (*step == 0 || !(steps >= 0) || !isfinite(steps))
        return cli_error(EXIT_USAGE, "--omega '%s': STEP must be non-zero and lead from A "
                         "to B", text);
    if (steps > 1e8)
        return cli_error(EXIT_USAGE, "--omega '%s': more than 1e8 speeds", text);
    /* round() for ranges that are whole multiples of STEP up to float noise; otherwise the
     * last speed stays at or below B */
    double r = round(steps);
    *count = (long)(fabs(steps - r) <= 1e-9 * (r > 1 ? r : 1) ? r : floor(steps)) + 1;
    return EXIT_OK;
}

/* Write the status text: the core's message, made safe for an unquoted CSV field. */
static void put_status(FILE *f, const char *text)
{
    for (const char *c = text; *c; c++)
        fputc(*c == ',' ? ';' : (*c == '\n' || *c == '\r' || *c == '"') ? ' ' : *c, f);
}

/* One numeric cell, empty when the failure left it undefined; *finite goes to 0 at a
 * non-finite value (also printed empty). */
static void cell(FILE *f, int defined, double v, int *finite)
{
    fputc(',', f);
    if (!defined)
        return;
    if (!isfinite(v))
        *finite = 0;
    cli_num(f, v, "");
}

typedef struct {
    const spt_model *m;
    spt_data *d;
    int n, ntol;
    spt_tolerance *tol;
    int *params;   /* ntol: the design variables */
    double *dw;    /* n x ntol */
    double *mean, *std; /* n each */
} sweep;

static void header(FILE *f, const sweep *s)
{
    fprintf(f, "Omega");
    for (int i = 0; i < s->n; i++)
        fprintf(f, ",q:%s", spt_joint_name(s->m, spt_free_body(s->m, i)));
    for (int j = 1; j <= s->n; j++)
        fprintf(f, ",lambda%d", j);
    for (int j = 1; j <= s->n; j++)
        fprintf(f, ",freq%d", j);
    for (int j = 1; j <= s->n; j++)
        for (int v = 0; v < s->ntol; v++)
            fprintf(f, ",dfreq%d/d%s", j, spt_param_name(s->m, s->params[v]));
    for (int j = 1; j <= s->n; j++)
        fprintf(f, ",mean%d", j);
    for (int j = 1; j <= s->n; j++)
        fprintf(f, ",std%d", j);
    fprintf(f, ",gyro,status\n");
}

/* One speed: solve, differentiate, write the row.  Returns 0 or the failing status. */
static int row(FILE *f, sweep *s, double omega)
{
    int n = s->n, nv = s->ntol, finite = 1;
    int solved = spt_set_omega(s->d, omega);
    if (!solved)
        solved = spt_equilibrium(s->d, NULL);
    int sens = solved ? solved : spt_sensitivity(s->d, nv, s->params, NULL, NULL, s->dw);
    if (!sens)
        sens = spt_first_order(s->d, nv, s->tol, s->dw, s->mean, s->std);
    const char *why = NULL;
    if (sens) {
        why = spt_data_error(s->d);
        if (!why || !*why)
            why = spt_strerror(sens);
    }

    cli_num(f, omega, "");
    /* After a failed solve nothing of the row is defined; after a failed sensitivity the
     * equilibrium and frequencies are. */
    for (int i = 0; i < n; i++)
        cell(f, !solved, spt_q(s->d)[i], &finite);
    for (int j = 0; j < n; j++)
        cell(f, !solved, spt_lambda(s->d)[j], &finite);
    for (int j = 0; j < n; j++)
        cell(f, !solved, spt_omega_n(s->d)[j], &finite);
    for (int j = 0; j < n; j++)
        for (int v = 0; v < nv; v++)
            cell(f, !sens, s->dw[j + (size_t)n * v], &finite);
    for (int j = 0; j < n; j++)
        cell(f, !sens, s->mean[j], &finite);
    for (int j = 0; j < n; j++)
        cell(f, !sens, s->std[j], &finite);
    cell(f, !solved, spt_gyro_ratio(s->d), &finite);
    fputc(',', f);
    if (why) {
        put_status(f, why);
        fprintf(stderr, "spintol: at Omega = %.17g: %s\n", omega, why);
    } else if (!finite) {
        /* e.g. dfreq/db at a zero frequency (exactly at a critical speed) */
        why = "not finite";
        fputs("not finite (zero frequency?)", f);
        fprintf(stderr, "spintol: at Omega = %.17g: a result is not finite (empty in the "
                "row)\n", omega);
    } else {
        fputs(spt_n_unstable(s->d) > 0 ? "unstable" : "ok", f);
    }
    fputc('\n', f);
    return why ? (sens ? sens : SPT_EDOMAIN) : 0;
}

/* Open FILE's temporary sibling, with the permissions a new FILE would get. */
static FILE *open_temp(const char *path)
{
    size_t len = strlen(path) + 16;
    tmp_path = malloc(len);
    if (!tmp_path)
        return NULL;
    snprintf(tmp_path, len, "%s.tmpXXXXXX", path);
    int fd = mkstemp(tmp_path);
    if (fd < 0)
        return NULL;
    tmp_live = 1;
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, 0666 & ~mask) != 0) {
        /* not fatal: the file stays private */
    }
    FILE *f = fdopen(fd, "w");
    if (!f) {
        close(fd);
        unlink(tmp_path);
        tmp_live = 0;
    }
    return f;
}

static int run(sweep *s, const cli_opts *o, double a, double step, long count)
{
    FILE *f = stdout;
    if (o->output && strcmp(o->output, "-") != 0) {
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, NULL);
        sigaction(SIGTERM, &sa, NULL);
        sigaction(SIGHUP, &sa, NULL);
        f = open_temp(o->output);
        if (!f)
            return cli_error(EXIT_USAGE, "-o %s: cannot create a file there", o->output);
    }
    double *good = malloc((size_t)s->n * sizeof *good);
    if (!good) {
        if (f != stdout) {
            fclose(f);
            unlink(tmp_path);
        }
        return cli_error(EXIT_NUMERIC, "out of memory");
    }
    int have_good = 0;
    long failed = 0;
    header(f, s);
    for (long i = 0; i < count; i++) {
        double omega = a + (double)i * step;
        if (row(f, s, omega)) {
            failed++;
            /* Restart the next speed from the last good equilibrium, not from the wreck. */
            if (have_good)
                memcpy(spt_q(s->d), good, (size_t)s->n * sizeof *good);
            else
                spt_reset_q(s->d);
        } else {
            memcpy(good, spt_q(s->d), (size_t)s->n * sizeof *good);
            have_good = 1;
        }
    }
    free(good);
    int rc = failed ? EXIT_NUMERIC : EXIT_OK;
    if (failed)
        cli_error(0, "%ld of %ld speeds failed (see the status column)", failed, count);
    if (f == stdout) {
        if (fflush(stdout) != 0)
            return cli_error(EXIT_USAGE, "cannot write the output");
        return rc;
    }
    int bad = fflush(f) != 0 || fsync(fileno(f)) != 0;
    bad = fclose(f) != 0 || bad;
    if (bad || rename(tmp_path, o->output) != 0) {
        unlink(tmp_path);
        tmp_live = 0;
        return cli_error(EXIT_USAGE, "-o %s: cannot write the file", o->output);
    }
    tmp_live = 0;
    return rc;
}

int cmd_sweep(int argc, char **argv)
{
    cli_opts o;
    sweep s = {0};
    spt_model *m = NULL;
    double a = 0, step = 0;
    long count = 0;
    int rc = cli_parse(argc, argv, OPT_OMEGA | OPT_SET | OPT_TOL | OPT_OUTPUT, help, &o);
    if (!rc)
        rc = parse_range(o.omega, &a, &step, &count);
    if (!rc && !(m = cli_load(&o, &rc)))
        goto done;
    if (!rc && !(s.d = cli_data(m, &o, &rc)))
        goto done;
    if (!rc)
        rc = cli_tolerances(m, &o, &s.tol, &s.ntol);
    if (rc)
        goto done;
    s.m = m;
    s.n = spt_nfree(m);
    s.params = malloc((size_t)(s.ntol + 1) * sizeof *s.params);
    s.dw = malloc(((size_t)s.n * s.ntol + 1) * sizeof *s.dw);
    s.mean = malloc((size_t)s.n * sizeof *s.mean);
    s.std = malloc((size_t)s.n * sizeof *s.std);
    if (!s.params || !s.dw || !s.mean || !s.std) {
        rc = cli_error(EXIT_NUMERIC, "out of memory");
        goto done;
    }
    for (int v = 0; v < s.ntol; v++)
        s.params[v] = s.tol[v].param;
    rc = run(&s, &o, a, step, count);
done:
    free(s.params);
    free(s.dw);
    free(s.mean);
    free(s.std);
    free(s.tol);
    free(tmp_path);
    spt_data_free(s.d);
    spt_model_free(m);
    cli_opts_free(&o);
    return rc == CLI_HELP_DONE ? EXIT_OK : rc;
}
