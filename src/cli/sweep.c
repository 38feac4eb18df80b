/* spintol sweep: a speed range, one CSV row per speed.  Each speed continues from the
 * last good equilibrium; a failure at one speed fills that row's status and the sweep
 * goes on.  -o FILE is written to a temporary file beside it and renamed at the end, so
 * FILE is either complete or untouched, also when the sweep is interrupted. */
/* realpath() is XSI */
#define _XOPEN_SOURCE 700
#include <ctype.h>
#include <errno.h>
#include <limits.h>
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
    "                    [--mc N [--seed S] [--threads K]] [--quadrature K] [-o FILE]\n"
    "\n"
    "Speeds Omega = A + i*STEP, i = 0..round((B-A)/STEP) (A:A:1 is one speed), each solved\n"
    "from the previous equilibrium.  CSV on stdout (or FILE), one row per speed:\n"
    "  Omega, q:<joint> (each free joint), lambda<j>, freq<j> (rad/s),\n"
    "  dfreq<j>/d<P> (each design variable P, the tolerances), mean<j>, std<j> (first\n"
    "  order, all tolerances together), lambda_std<j> (first-order std of lambda_j,\n"
    "  finite where dfreq/dP is not), p_crossed<j> (first-order fraction of parts past\n"
    "  their own critical speed for mode j), share<j>/<P> (part of the variance of\n"
    "  freq_j due to P), [Monte Carlo: mc_mean<j>, mc_std<j>, mc_se_std<j> (standard\n"
    "  error of mc_std), mc_crossed<j>], [quadrature: quad_mean<j>, quad_std<j>],\n"
    "  gyro (|C^|/sqrt(|K^||M^|)), status\n"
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
    "  --mc N            Monte Carlo with N samples at each speed (a full equilibrium and\n"
    "                    eigen solve per sample; 2 <= N <= 10^9); the same --seed S\n"
    "                    (0 <= S < 2^64) gives the same output for any --threads K\n"
    "                    (0 = OpenMP's default, at most 1024); default seed 1, threads 1\n"
    "  --quadrature K    the quadrature reference: Gauss-Hermite with K nodes per\n"
    "                    tolerance (K^ntol solves); for one tolerance split at the part's\n"
    "                    critical value (about 10 K solves), exact across a critical\n"
    "                    speed.  Where a critical speed lies within the tolerances and\n"
    "                    the rule cannot be split there (several tolerances, or a\n"
    "                    critical value it cannot locate), K and 2K-1 nodes must agree:\n"
    "                    otherwise empty cells, status 'quadrature not converged' and\n"
    "                    the reason on stderr\n"
    "  -o, --output FILE write the CSV to FILE (atomically: complete or not at all;\n"
    "                    through a symbolic link to its target; straight into a FIFO\n"
    "                    or device)\n"
    "  -h, --help        this text\n"
    "\n"
    "An existing FILE keeps its permission bits; the temporary file beside it is removed\n"
    "on every way out (errors, signals, an exit from inside a library).\n"
    "\n"
    "exit status: 0 ok, 1 usage or output error, 2 model error, 3 if any speed failed,\n"
    "4 out of memory\n";

/* --mc: more samples than this would run for days and hold gigabytes per speed. */
#define MAX_SAMPLES 1000000000L

/* The temporary output file, removed by the signal handler and at exit (an exit from
 * inside a library, such as libgomp's when it cannot start a thread, included). */
static char *tmp_path;
static volatile sig_atomic_t tmp_live;

static void remove_temp(void)
{
    if (tmp_live && tmp_path) {
        unlink(tmp_path);
        tmp_live = 0;
    }
}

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

/* A crash is a way out too.  The temporary goes, then the handler there was before (a
 * sanitizer's, or the default core dump) gets the fault: returning re-executes the
 * faulting instruction; a signal sent by kill() is raised again instead. */
static const int crash_signal[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL};
#define NCRASH ((int)(sizeof crash_signal / sizeof *crash_signal))
static struct sigaction crash_before[NCRASH];

static void on_crash(int sig, siginfo_t *info, void *context)
{
    (void)context;
    if (tmp_live)
        unlink(tmp_path);
    tmp_live = 0;
    for (int k = 0; k < NCRASH; k++)
        if (crash_signal[k] == sig)
            sigaction(sig, &crash_before[k], NULL);
    if (info->si_code <= 0) /* SI_USER, SI_TKILL: not a fault */
        raise(sig);
}

static void catch_crashes(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = on_crash;
    sa.sa_flags = SA_SIGINFO;
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < NCRASH; k++)
        sigaction(crash_signal[k], &sa, &crash_before[k]);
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
    spt_data *d;   /* the stable equilibrium, continued along the sweep */
    /* The branch continued from the lowest speed without the stable-branch escape:
     * whether a part is past its own critical speed is the sign of its λ there. */
    spt_data *low;
    int low_same;  /* so far the low branch is the stable one (no escape yet) */
    int low_ok;    /* low holds this speed's solution */
    int n, ntol;
    spt_tolerance *tol;
    int *params;   /* ntol: the design variables */
    double *R;     /* ntol x ntol correlation */
    double *dl, *dw, *share; /* n x ntol */
    double *prev;  /* n: the stable q of the previous speed */
    double *mean, *std, *lstd, *pcross; /* n each */
    /* Monte Carlo and quadrature */
    long mc;
    spt_mc_options mco;
    double *mc_mean, *mc_std, *mc_se, *mc_cross; /* n each */
    int quad;
    double *q_mean, *q_std; /* n each */
    double *block;          /* owns all the arrays above */
    /* progress on a terminal */
    int tty;
    long index, count;
    int shown;
    int said_repeated;
} sweep;

static void progress(void *ctx, long done, long total)
{
    sweep *s = ctx;
    int pct = (int)(100.0 * ((double)s->index + (double)done / total) / s->count);
    if (pct == s->shown)
        return;
    s->shown = pct;
    char bar[41];
    for (int i = 0; i < 40; i++)
        bar[i] = i < pct * 40 / 100 ? '#' : '.';
    bar[40] = '\0';
    fprintf(stderr, "\rMonte Carlo [%s] %3d%%  speed %ld/%ld", bar, pct, s->index + 1,
            s->count);
}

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
    for (int j = 1; j <= s->n; j++)
        fprintf(f, ",lambda_std%d", j);
    for (int j = 1; j <= s->n; j++)
        fprintf(f, ",p_crossed%d", j);
    for (int j = 1; j <= s->n; j++)
        for (int v = 0; v < s->ntol; v++)
            fprintf(f, ",share%d/%s", j, spt_param_name(s->m, s->params[v]));
    static const char *const mc_cols[] = {"mc_mean", "mc_std", "mc_se_std", "mc_crossed"};
    for (int c = 0; s->mc && c < 4; c++)
        for (int j = 1; j <= s->n; j++)
            fprintf(f, ",%s%d", mc_cols[c], j);
    for (int c = 0; s->quad && c < 2; c++)
        for (int j = 1; j <= s->n; j++)
            fprintf(f, ",%s%d", c ? "quad_std" : "quad_mean", j);
    fprintf(f, ",gyro,status\n");
}

/* The low-speed branch at the sweep's first speed: the stable equilibrium at rest
 * (Ω = 0), continued to `omega` without the stable-branch escape, so that where a part
 * is past its own critical speed does not depend on where the sweep starts, on its
 * step or on the joints' initial values. */
static int start_low_branch(sweep *s, double omega, const spt_solve_options *plain)
{
    int status = spt_set_omega(s->low, 0);
    if (!status)
        status = spt_equilibrium(s->low, NULL);
    int steps = (int)ceil(fabs(omega) / 0.02);
    steps = steps < 20 ? 20 : steps > 2000 ? 2000 : steps;
    for (int k = 1; k <= steps && !status && omega != 0; k++) {
        status = spt_set_omega(s->low, omega * k / steps);
        if (!status)
            status = spt_equilibrium(s->low, plain);
    }
    return status;
}

/* The equilibria at one speed: the stable one in s->d and the low-speed branch in
 * s->low.  While they coincide one plain Newton solve serves both. */
static int solve(sweep *s, double omega)
{
    spt_solve_options plain;
    spt_solve_default_options(&plain);
    plain.stable_branch = 0;
    int n = s->n, status = spt_set_omega(s->d, omega);
    if (status)
        return status;
    if (s->index == 0) {
        status = spt_equilibrium(s->d, NULL);
        s->low_ok = start_low_branch(s, omega, &plain) == SPT_OK;
        const double *a = spt_q(s->d), *b = spt_q(s->low);
        s->low_same = s->low_ok && status == SPT_OK;
        for (int i = 0; i < n && s->low_same; i++)
            s->low_same = fabs(a[i] - b[i]) <= 1e-9 * (1 + fabs(a[i]));
        return status;
    }
    memcpy(s->prev, spt_q(s->d), (size_t)n * sizeof *s->prev);
    if (s->low_same) {
        status = spt_equilibrium(s->d, &plain);
        if (status == SPT_OK && spt_n_unstable(s->d) == 0) {
            s->low_ok = 1;
            return SPT_OK;
        }
        /* the continued branch has gone unstable (or failed): the branches part here */
        s->low_same = 0;
        s->low_ok = status == SPT_OK && spt_data_copy_state(s->low, s->d) == SPT_OK &&
                    spt_equilibrium(s->low, &plain) == SPT_OK;
        memcpy(spt_q(s->d), s->prev, (size_t)n * sizeof *s->prev);
        return spt_equilibrium(s->d, NULL);
    }
    status = spt_equilibrium(s->d, NULL);
    s->low_ok = spt_set_omega(s->low, omega) == SPT_OK &&
                spt_equilibrium(s->low, &plain) == SPT_OK;
    return status;
}

/* First-order statistics; p_crossed on the low-speed branch when it parted. */
static int first_order(sweep *s)
{
    int nv = s->ntol;
    int status = spt_sensitivity(s->d, nv, s->params, NULL, s->dl, s->dw);
    if (!status)
        status = spt_first_order_stats(s->d, nv, s->tol, s->R, s->dl, s->mean, s->std,
                                       s->lstd, s->pcross, s->share);
    if (status || s->low_same || !s->low_ok)
        return status;
    /* the low branch's dλ/db: the room after share in the block */
    double *dl_low = s->share + (size_t)s->n * nv;
    if (spt_sensitivity(s->low, nv, s->params, NULL, dl_low, NULL) == SPT_OK)
        spt_first_order_stats(s->low, nv, s->tol, s->R, dl_low, NULL, NULL, NULL, s->pcross,
                              NULL);
    return SPT_OK;
}

/* Mode j (0-based) is one of repeated eigenvalues; says so on stderr once a sweep. */
static int repeated(sweep *s, int j)
{
    if (!spt_mode_repeated(s->d, j + 1))
        return 0;
    if (!s->said_repeated) {
        s->said_repeated = 1;
        fprintf(stderr, "%sspintol: at Omega = %.17g: repeated natural frequencies (mode %d): "
                "first-order std, lambda_std, p_crossed and share are not defined there "
                "(left empty); use --mc or --quadrature\n", s->tty ? "\n" : "",
                spt_get_param(s->d, 0), j + 1);
    }
    return 1;
}

/* One speed: solve, differentiate, sample, write the row.  Returns 0 or the failing
 * status. */
static int row(FILE *f, sweep *s, double omega)
{
    int n = s->n, nv = s->ntol, finite = 1;
    int solved = solve(s, omega);
    int sens = solved ? solved : first_order(s);
    int mc = s->mc ? sens : 1, quad = s->quad ? sens : 1, quad_conv = 1;
    if (!sens && s->mc) {
        long failed = 0;
        s->mco.branch_q = !s->low_same && s->low_ok ? spt_q(s->low) : NULL;
        mc = spt_monte_carlo(s->d, nv, s->tol, s->R, &s->mco, s->mc_mean, s->mc_std,
                             s->mc_se, s->mc_cross, &failed);
        if (failed)
            fprintf(stderr, "%sspintol: at Omega = %.17g: %ld of %ld Monte-Carlo samples "
                    "failed to solve; left out\n", s->tty ? "\n" : "", omega, failed, s->mc);
    }
    if (!sens && s->quad)
        quad = spt_quadrature(s->d, nv, s->tol, s->R, s->quad, s->q_mean, s->q_std,
                              &quad_conv, NULL);
    const char *why = NULL;
    int failure = sens ? sens : mc > 0 && s->mc ? mc : quad > 0 && s->quad ? quad : 0;
    if (failure) {
        why = spt_data_error(s->d);
        if (!why || !*why)
            why = spt_strerror(failure);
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
    /* a repeated eigenvalue has a kink in the parameters: no first-order statistics */
    const double *fo[] = {s->mean, s->std, s->lstd, s->pcross};
    for (int c = 0; c < 4; c++)
        for (int j = 0; j < n; j++)
            cell(f, !sens && (c == 0 || !repeated(s, j)), fo[c][j], &finite);
    for (int j = 0; j < n; j++)
        for (int v = 0; v < nv; v++)
            cell(f, !sens && !repeated(s, j), s->share[j + (size_t)n * v], &finite);
    const double *mcv[] = {s->mc_mean, s->mc_std, s->mc_se, s->mc_cross};
    for (int c = 0; s->mc && c < 4; c++)
        for (int j = 0; j < n; j++)
            cell(f, !mc, mcv[c][j], &finite);
    for (int c = 0; s->quad && c < 2; c++)
        for (int j = 0; j < n; j++)
            cell(f, !quad && quad_conv, c ? s->q_std[j] : s->q_mean[j], &finite);
    cell(f, !solved, spt_gyro_ratio(s->d), &finite);
    fputc(',', f);
    if (why) {
        put_status(f, why);
        fprintf(stderr, "%sspintol: at Omega = %.17g: %s\n", s->tty ? "\n" : "", omega, why);
    } else if (!finite) {
        /* dfreq/db at a zero frequency (exactly at a critical speed), or an overflow */
        int zero = 0;
        for (int j = 0; j < n; j++)
            zero |= spt_omega_n(s->d)[j] == 0;
        why = zero ? "not finite (a zero frequency: dfreq/dP is infinite there)"
                   : "not finite (an overflow: a tolerance or a value too large?)";
        fputs(why, f);
        fprintf(stderr, "%sspintol: at Omega = %.17g: a result is %s: empty in the row\n",
                s->tty ? "\n" : "", omega, why);
    } else if (!quad_conv) {
        fputs("quadrature not converged", f);
        fprintf(stderr, "%sspintol: at Omega = %.17g: %s: quad_ cells left empty; use --mc\n",
                s->tty ? "\n" : "", omega, spt_data_error(s->d));
    } else {
        fputs(spt_n_unstable(s->d) > 0 ? "unstable" : "ok", f);
    }
    fputc('\n', f);
    return why ? (failure ? failure : SPT_EDOMAIN) : 0;
}

/* Open FILE's temporary sibling, with the permissions of the FILE it replaces (600
 * stays 600), or those a new FILE would get. */
static FILE *open_temp(const char *path)
{
    struct stat old;
    int replaces = stat(path, &old) == 0 && S_ISREG(old.st_mode);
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
    if (fchmod(fd, replaces ? old.st_mode & 07777 : 0666 & ~mask) != 0) {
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

/* Where -o FILE really goes: through a symbolic link to its target (the link stays), and
 * straight into anything that is not a regular file (a FIFO, /dev/stdout), which a
 * rename would replace.  *resolved: malloc'ed path or NULL. */
static const char *output_target(const char *path, char **resolved, int *direct)
{
    struct stat st;
    *resolved = NULL;
    *direct = stat(path, &st) == 0 && !S_ISREG(st.st_mode); /* follows links */
    if (!*direct && lstat(path, &st) == 0 && S_ISLNK(st.st_mode)) {
        *resolved = realpath(path, NULL);
        if (!*resolved)
            return NULL; /* a dangling link */
        path = *resolved;
    }
    return path;
}

static int run(sweep *s, const cli_opts *o, double a, double step, long count)
{
    FILE *f = stdout;
    char *resolved = NULL;
    int direct = 0;
    const char *target = NULL;
    if (o->output && strcmp(o->output, "-") != 0) {
        target = output_target(o->output, &resolved, &direct);
        if (!target)
            return cli_error(EXIT_USAGE, "-o %s: a link to nowhere", o->output);
    }
    if (target && direct) {
        f = fopen(target, "w");
        if (!f) {
            free(resolved);
            return cli_error(EXIT_USAGE, "-o %s: cannot write there", o->output);
        }
    } else if (target) {
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, NULL);
        sigaction(SIGTERM, &sa, NULL);
        sigaction(SIGHUP, &sa, NULL);
        sigaction(SIGQUIT, &sa, NULL);
        sigaction(SIGPIPE, &sa, NULL);
        sigaction(SIGXCPU, &sa, NULL);
        sigaction(SIGXFSZ, &sa, NULL);
        sigaction(SIGABRT, &sa, NULL); /* abort(): a library's last word */
        catch_crashes();
        atexit(remove_temp);
        f = open_temp(target);
        if (!f) {
            free(resolved);
            return cli_error(EXIT_USAGE, "-o %s: cannot create a file there", o->output);
        }
    }
    double *good = malloc((size_t)s->n * sizeof *good);
    if (!good) {
        if (f != stdout) {
            fclose(f);
            if (!direct)
                remove_temp();
        }
        free(resolved);
        return cli_error(EXIT_NOMEM, "out of memory");
    }
    int have_good = 0, nomem = 0;
    long failed = 0;
    header(f, s);
    s->count = count;
    s->shown = -1;
    for (long i = 0; i < count; i++) {
        double omega = a + (double)i * step;
        s->index = i;
        int status = row(f, s, omega);
        if (status) {
            failed++;
            nomem |= status == SPT_ENOMEM;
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
    if (s->tty && s->shown >= 0)
        fputc('\n', stderr);
    int rc = nomem ? EXIT_NOMEM : failed ? EXIT_NUMERIC : EXIT_OK;
    if (failed)
        cli_error(0, "%ld of %ld speeds failed (see the status column)", failed, count);
    if (f == stdout) /* main() closes it and says so if a write failed */
        return rc;
    if (direct) { /* a FIFO or a device: no fsync, no rename */
        int bad = fclose(f) != 0;
        free(resolved);
        return bad ? cli_error(EXIT_USAGE, "-o %s: cannot write", o->output) : rc;
    }
    int bad = fflush(f) != 0 || fsync(fileno(f)) != 0;
    bad = fclose(f) != 0 || bad;
    if (bad || rename(tmp_path, target) != 0) {
        remove_temp();
        free(resolved);
        return cli_error(EXIT_USAGE, "-o %s: cannot write the file", o->output);
    }
    tmp_live = 0;
    free(resolved);
    return rc;
}

/* --mc, --seed, --threads, --quadrature. */
static int options(sweep *s, const cli_opts *o)
{
    long v;
    spt_mc_default_options(&s->mco);
    if (o->mc) {
        if (cli_count_in(o->mc, "--mc", 2, MAX_SAMPLES, &v))
            return EXIT_USAGE;
        s->mc = s->mco.samples = v;
        s->tty = isatty(STDERR_FILENO);
        if (s->tty) {
            s->mco.progress = progress;
            s->mco.progress_ctx = s;
        }
    }
    if (o->seed) {
        /* digits only: strtoull would take "-1" for 2^64 - 1 and saturate a long one */
        char *end;
        errno = 0;
        unsigned long long seed = strtoull(o->seed, &end, 10);
        if (!isdigit((unsigned char)o->seed[0]) || *end || errno == ERANGE)
            return cli_error(EXIT_USAGE, "--seed '%s': expected a whole number from 0 to %llu",
                             o->seed, ULLONG_MAX);
        s->mco.seed = seed;
    }
    if (o->threads) {
        if (cli_count_in(o->threads, "--threads", 0, SPT_MAX_THREADS, &v))
            return EXIT_USAGE;
        s->mco.threads = (int)v;
    }
    if ((o->seed || o->threads) && !o->mc)
        return cli_error(EXIT_USAGE, "--seed and --threads go with --mc N");
    if (o->quadrature) {
        if (cli_count(o->quadrature, "--quadrature", 1, &v))
            return EXIT_USAGE;
        if (v > 200)
            return cli_error(EXIT_USAGE, "--quadrature: at most 200 nodes");
        s->quad = (int)v;
    }
    if (s->quad && s->ntol > 1 && pow(2.0 * s->quad - 1, s->ntol) > 1e6)
        return cli_error(EXIT_USAGE, "--quadrature %d with %d tolerances: up to %.3g solves "
                         "per speed; use fewer nodes, fewer tolerances or --mc",
                         s->quad, s->ntol, pow(2.0 * s->quad - 1, s->ntol));
    if ((s->mc || s->quad) && s->ntol == 0)
        return cli_error(EXIT_USAGE, "--mc and --quadrature need tolerances (--tol P=T or "
                         "the model's tolerances:)");
    return EXIT_OK;
}

int cmd_sweep(int argc, char **argv)
{
    cli_opts o;
    sweep s = {0};
    spt_model *m = NULL;
    double a = 0, step = 0;
    long count = 0;
    int rc = cli_parse(argc, argv, OPT_OMEGA | OPT_SET | OPT_TOL | OPT_OUTPUT | OPT_MC | OPT_QUAD,
                       help, &o);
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
    if ((rc = options(&s, &o)) || (rc = cli_correlation(m, o.model, s.ntol, s.tol, &s.R)))
        goto done;
    if (!(s.low = cli_data(m, &o, &rc)))
        goto done;
    size_t n = (size_t)s.n, nv = (size_t)s.ntol;
    s.params = malloc((nv + 1) * sizeof *s.params);
    s.block = malloc((4 * n * nv + 15 * n + 1) * sizeof *s.block);
    if (!s.params || !s.block) {
        rc = cli_error(EXIT_NOMEM, "out of memory");
        goto done;
    }
    /* one block: dl, dw, share (+ room for the low branch's dl), then n-vectors */
    s.dl = s.block, s.dw = s.dl + n * nv, s.share = s.dw + n * nv;
    double *v = s.share + 2 * n * nv;
    double **vecs[] = {&s.prev, &s.mean, &s.std, &s.lstd, &s.pcross, &s.mc_mean,
                       &s.mc_std, &s.mc_se, &s.mc_cross, &s.q_mean, &s.q_std};
    for (size_t k = 0; k < sizeof vecs / sizeof *vecs; k++, v += n)
        *vecs[k] = v;
    for (int i = 0; i < s.ntol; i++)
        s.params[i] = s.tol[i].param;
    rc = run(&s, &o, a, step, count);
done:
    free(s.params);
    free(s.block);
    free(s.R);
    free(s.tol);
    spt_data_free(s.low);
    tmp_live = 0; /* every path of run() has renamed or removed it */
    free(tmp_path);
    tmp_path = NULL;
    spt_data_free(s.d);
    spt_model_free(m);
    cli_opts_free(&o);
    return rc == CLI_HELP_DONE ? EXIT_OK : rc;
}
