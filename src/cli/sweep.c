/* spintol sweep: a speed range, one CSV row per speed.  Each speed continues from the
 * last good equilibrium (the library's sweep point: the stable equilibrium and the
 * branch continued from rest); a failure at one speed fills that row's status and the
 * sweep goes on.  -o FILE is complete or untouched (src/cli/output.h). */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "src/cli/cli.h"
#include "src/cli/output.h"
#include "src/cli/parallel.h"

static const char help_columns[] =
    "usage: spintol sweep MODEL --omega A:B:STEP [--tol P=T[%][:dist]]... [--set P=V]...\n"
    "                    [--mc N [--seed S] [--threads K]] [--quadrature K]\n"
    "                    [--problem full|undamped] [--track] [-o FILE]\n"
    "\n"
    "Speeds Omega = A + i*STEP, i = 0..round((B-A)/STEP) (A:A:1 is one speed), each solved\n"
    "from the previous equilibrium.  CSV on stdout (or FILE), one row per speed:\n"
    "  Omega, q:<joint> (each free joint; with closed loops the dependent ones too; one\n"
    "  lambda<j>, freq<j> per degree of freedom), lambda<j> (the stiffness eigenvalues of\n"
    "  K^ phi = lambda M^ phi), freq<j> (rad/s), dfreq<j>/d<P> (each design variable P,\n"
    "  the tolerances), [full problem: zeta<j> (damping ratio -Re s/|s|), growth<j>\n"
    "  (Re s, 1/s: > 0 grows), dzeta<j>/d<P>], mean<j>, std<j> (first order, all\n"
    "  tolerances together), lambda_std<j> (first-order std of lambda_j, finite where\n"
    "  dfreq/dP is not), p_crossed<j> (first-order fraction of parts past their own\n"
    "  critical speed for mode j: lambda_j < 0), share<j>/<P> (part of the variance of\n"
    "  freq_j due to P), [Monte Carlo: mc_mean<j>, mc_std<j>, mc_se_std<j> (standard\n"
    "  error of mc_std), mc_crossed<j> (fraction of parts past their own critical\n"
    "  speed, counting for mode 1 the parts with no equilibrium at all)],\n"
    "  [quadrature: quad_mean<j>, quad_std<j>]; mc_ and quad_ moments are over the\n"
    "  parts that have an equilibrium, [--track: sorted<j> (the place of tracked mode j\n"
    "  among this speed's ascending frequencies)], gyro (|C^|/sqrt(|K^||M^|)), status\n"
    "With --problem full (the default) freq<j> is the damped frequency Im s_j of the\n"
    "full problem (s^2 M^ + s C^ + K^) x = 0, 0 for a real root, and dfreq, mean, std,\n"
    "share, mc_ and quad_ are its derivatives and statistics; lambda<j>, lambda_std<j>\n"
    "and p_crossed<j> stay those of the stiffness eigenvalues (divergence).  With\n"
    "--problem undamped freq<j> = sqrt(lambda_j) and the zeta, growth and dzeta columns\n"
    "are left out: the output of earlier versions.  Modes j = 1..n ascend by frequency\n"
    "at each speed (where two frequencies cross, the columns swap) unless --track: then\n"
    "mode j is followed by its shape from the first speed (spintol campbell's tracking)\n"
    "and its freq, dfreq, zeta, growth, dzeta, mean, std, share, mc_mean, mc_std,\n"
    "mc_se_std and quad_ columns are that mode's; lambda, lambda_std, p_crossed and\n"
    "mc_crossed stay the ascending stiffness eigenvalues' (they measure divergence).\n"
    "status is ok, ambiguous (--track: a mode's match to the previous speed stayed\n"
    "unclear, reason on stderr), unstable (a mode that grows: full, growth > 0, its freq still Im s;\n"
    "undamped, lambda < 0, its freq minus its growth rate), neutral (a mode with no\n"
    "restoring force, frequency 0: its derivatives are empty), defective (full: two\n"
    "roots meet, as at critical damping or the onset of flutter: that mode's\n"
    "derivatives, std and share are empty), or the failure; the columns a failure\n"
    "leaves undefined are empty, and the sweep goes on.\n";

/* (two strings: C11 compilers need not take a literal longer than 4095 characters) */
static const char help_options[] =
    "\n"
    "options:\n"
    "  --omega A:B:STEP  speed range, rad/s (each part a number or a formula)\n"
    CLI_PROBLEM_HELP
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
    "                    speed; for several, split line by line along the gradient of\n"
    "                    lambda (K^(ntol-1) lines).  Where a critical speed lies within\n"
    "                    the tolerances, K and 2K-1 nodes must agree: otherwise empty\n"
    "                    cells, status 'quadrature not converged' and the reason on\n"
    "                    stderr\n"
    "  -o, --output FILE write the CSV to FILE (atomically: complete or not at all;\n"
    "                    through a symbolic link to its target; straight into a FIFO\n"
    "                    or device)\n"
    "  --track           follow each mode by its shape across the speeds (see above)\n"
    "  -h, --help        this text\n"
    "\n"
    "An existing FILE keeps its permission bits; the temporary file beside it is removed\n"
    "on every way out (errors, signals, an exit from inside a library).\n"
    "\n"
    "Many machines: build/spintol-mpi (make mpi) takes the same options under mpirun;\n"
    "the --mc samples are split over the ranks and the CSV is the same for any number\n"
    "of ranks (README, \"Many machines\").\n"
    "\n"
    "exit status: 0 ok, 1 usage or output error, 2 model error, 3 if any speed failed,\n"
    "4 out of memory\n";

/* --omega A:B:STEP: at most this many speeds (a longer sweep would run for months). */
#define MAX_SPEEDS 100000000L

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
    /* The branch continued from rest without the stable-branch escape: whether a part
     * is past its own critical speed is the sign of its λ there. */
    spt_branch *branch;
    int n, ntol;   /* n: the modes (degrees of freedom) */
    int nq;        /* the free joints' coordinates (more than n with closed loops) */
    spt_tolerance *tol;
    int *params;   /* ntol: the design variables */
    double *R;     /* ntol x ntol correlation */
    double *dl, *dw, *share; /* n x ntol */
    double *mean, *std, *lstd, *pcross; /* n each */
    /* the full problem (--problem full): its first order, and the first mode (0-based)
     * whose root is defective at this speed (-1: none) */
    int full;
    double *dfr, *dgr, *dze; /* n x ntol: dfreq, dgrowth, dzeta */
    double *dq;              /* nq x ntol: dq* / db of the point (both problems') */
    int defective;
    /* Monte Carlo and quadrature */
    spt_stats *stats;       /* Monte Carlo's and the quadrature's workspace, for every speed */
    long mc;
    spt_mc_options mco;
    double *mc_mean, *mc_std, *mc_se, *mc_cross; /* n each */
    int quad;
    spt_quad_options qo;
    double *q_mean, *q_std; /* n each */
    double *block;          /* owns all the arrays above */
    /* progress on a terminal (stderr), once the run has taken a second */
    int term;               /* stderr is a terminal */
    int tty;                /* a progress line has been drawn: messages start a new line */
    long index, count;      /* the speed under way (0-based), of count */
    int shown;
    double start, last;     /* seconds (monotonic): the run's start, the last drawing */
    double samples;         /* Monte-Carlo samples and quadrature solves of the speeds done */
    long speed_samples;     /* the speed under way: Monte-Carlo samples done */
    long solves;            /* its quadrature solves */
    int said_repeated;
    int said_lost;
    spt_error fo_error;     /* a first-order failure (only reads the workspace) */
    int said_neutral;
    int said_defective;
    /* --track: the tracker and, at every speed, the sorted place of tracked mode j
     * (the identity without --track) */
    spt_tracker *track;
    int *perm;
    int said_ambiguous;
} sweep;

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* "1:05" or "2:03:07". */
static void clock_text(char *buf, size_t len, double t)
{
    long v = t > 0 && t < 1e9 ? (long)(t + 0.5) : 0;
    if (v >= 3600)
        snprintf(buf, len, "%ld:%02ld:%02ld", v / 3600, v / 60 % 60, v % 60);
    else
        snprintf(buf, len, "%ld:%02ld", v / 60, v % 60);
}

/* The progress line on a terminal: speeds done, Monte-Carlo samples (or quadrature
 * solves) per second, time left.  Nothing until the run has taken a second, then at most
 * ten drawings a second.  speeds: the speeds done, a fraction of the one under way
 * included; samples: those done since the start. */
static void show_progress(sweep *s, double speeds, double samples)
{
    double now = seconds(), t = now - s->start;
    if (!s->term || t < 1 || (now - s->last < 0.1 && speeds < s->count))
        return;
    s->last = now;
    s->tty = 1;
    double frac = speeds / s->count;
    int pct = (int)(100 * frac);
    char bar[11], clock[32];
    for (int i = 0; i < 10; i++)
        bar[i] = i < pct / 10 ? '#' : '.';
    bar[10] = '\0';
    clock_text(clock, sizeof clock, frac < 1 ? t * (1 - frac) / frac : t);
    /* short enough for 80 columns, where \r redraws it in place */
    fprintf(stderr, "\r%s [%s] %3d%%  speeds %ld/%ld  %.0f %s/s  %s %s ",
            s->mc && s->quad ? "MC + quadrature" : s->mc ? "Monte Carlo" : "quadrature", bar,
            pct, (long)speeds, s->count, samples / t, s->mc ? "samples" : "solves",
            frac < 1 ? clock : "done in", frac < 1 ? "left" : clock);
    s->shown = pct;
}

/* Monte Carlo's progress within the speed under way. */
static void progress(void *ctx, long done, long total)
{
    sweep *s = ctx;
    s->speed_samples = done;
    show_progress(s, (double)s->index + (double)done / (double)total, s->samples + done);
}

/* A speed is done: count its samples and solves. */
static void speed_done(sweep *s)
{
    s->samples += (double)(s->speed_samples > 0 ? s->mc : 0) + (double)s->solves;
    s->speed_samples = s->solves = 0;
    show_progress(s, (double)s->index + 1, s->samples);
}

static void header(FILE *f, const sweep *s)
{
    fprintf(f, "Omega");
    for (int i = 0; i < s->nq; i++)
        fprintf(f, ",q:%s", spt_joint_name(s->m, spt_free_body(s->m, i)));
    for (int j = 1; j <= s->n; j++)
        fprintf(f, ",lambda%d", j);
    for (int j = 1; j <= s->n; j++)
        fprintf(f, ",freq%d", j);
    for (int j = 1; j <= s->n; j++)
        for (int v = 0; v < s->ntol; v++)
            fprintf(f, ",dfreq%d/d%s", j, spt_param_name(s->m, s->params[v]));
    for (int j = 1; s->full && j <= s->n; j++)
        fprintf(f, ",zeta%d", j);
    for (int j = 1; s->full && j <= s->n; j++)
        fprintf(f, ",growth%d", j);
    for (int j = 1; s->full && j <= s->n; j++)
        for (int v = 0; v < s->ntol; v++)
            fprintf(f, ",dzeta%d/d%s", j, spt_param_name(s->m, s->params[v]));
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
    for (int j = 1; s->track && j <= s->n; j++)
        fprintf(f, ",sorted%d", j);
    fprintf(f, ",gyro,status\n");
}

/* The branch continued from rest is apart from the stable equilibrium and holds this
 * speed: p_crossed and Monte Carlo's crossing count are measured on it. */
static int on_branch(const sweep *s)
{
    return spt_branch_parted(s->branch) && spt_branch_status(s->branch) == SPT_OK;
}

/* The full problem's first order: dfreq, dgrowth, dzeta (a defective root's entries NaN,
 * s->defective its mode), mean = freq and std, share from dfreq. */
static int full_first_order(sweep *s)
{
    int n = s->n, nv = s->ntol;
    int status = spt_full_sensitivity_given(s->d, nv, s->params, s->dq, s->dgr, s->dfr, s->dze);
    if (status == SPT_EDEFECTIVE)
        status = SPT_OK;
    if (status)
        return status;
    for (int j = n - 1; j >= 0; j--)
        if (spt_full_mode_defective(s->d, j + 1))
            s->defective = j;
    for (int j = 0; j < n; j++)
        s->mean[j] = spt_full_freq(s->d)[j];
    return spt_first_order_std(s->d, nv, s->tol, s->R, s->dfr, s->std, s->share, &s->fo_error);
}

/* First-order statistics; p_crossed on the branch continued from rest when it parted.
 * On the full problem lambda_std and p_crossed stay the stiffness eigenvalues', the rest
 * is the full problem's. */
static int first_order(sweep *s)
{
    int nv = s->ntol, full = s->full;
    s->fo_error.status = SPT_OK;
    int status = spt_sensitivity(s->d, nv, s->params, s->dq, s->dl, full ? NULL : s->dw);
    if (!status)
        status = spt_first_order_stats(s->d, nv, s->tol, s->R, s->dl, full ? NULL : s->mean,
                                       full ? NULL : s->std, s->lstd, s->pcross,
                                       full ? NULL : s->share, &s->fo_error);
    if (!status && full)
        status = full_first_order(s);
    if (status || !on_branch(s))
        return status;
    /* the branch's dλ/db: the room after share in the block */
    double *dl_branch = s->share + (size_t)s->n * nv;
    if (spt_branch_sensitivity(s->branch, nv, s->params, NULL, dl_branch, NULL) == SPT_OK)
        spt_first_order_stats(spt_branch_data(s->branch), nv, s->tol, s->R, dl_branch, NULL,
                              NULL, NULL, s->pcross, NULL, NULL);
    return SPT_OK;
}

/* Mode j (0-based) is one of repeated eigenvalues (stiffness: lambda, else the sweep's
 * frequencies: the full problem's roots on --problem full) that the tolerances split (a
 * cluster that moves together keeps its first order); says so on stderr once a sweep. */
static int repeated_of(sweep *s, int j, int stiffness)
{
    if (!(s->full && !stiffness ? spt_full_mode_splits(s->d, j + 1)
                                : spt_mode_splits(s->d, j + 1)))
        return 0;
    if (!s->said_repeated) {
        s->said_repeated = 1;
        fprintf(stderr, "%sspintol: at Omega = %.17g: repeated natural frequencies (mode %d) "
                "that the tolerances split: first-order std, lambda_std, p_crossed and share "
                "are not defined there (left empty); use --mc or --quadrature\n",
                s->tty ? "\n" : "", spt_get_param(s->d, 0), j + 1);
    }
    return 1;
}

static int repeated(sweep *s, int j)
{
    return repeated_of(s, j, 0);
}

/* Mode j's derivatives in the sweep's frequency do not exist (a defective root of the
 * full problem). */
static int no_derivative(const sweep *s, int j)
{
    return s->full && spt_full_mode_defective(s->d, j + 1);
}

/* The first mode (0-based) with a zero frequency to round-off (λ_j = 0 against the
 * largest |λ| and Ω²), or -1. */
static int neutral_mode(const sweep *s)
{
    const double *lam = spt_lambda(s->d);
    double W = spt_get_param(s->d, 0), scale = W * W;
    for (int j = 0; j < s->n; j++)
        scale = fmax(scale, fabs(lam[j]));
    for (int j = 0; j < s->n; j++)
        if (fabs(lam[j]) <= 1e-12 * scale)
            return j;
    return -1;
}

/* One speed: solve, differentiate, sample, write the row.  Returns 0 or the failing
 * status. */
static int row(FILE *f, sweep *s, double omega)
{
    int n = s->n, nv = s->ntol, finite = 1;
    int solved = spt_branch_sweep_point(s->branch, s->d, omega);
    s->defective = -1;
    if (!solved && s->full)
        solved = spt_full_modes(s->d);
    int ambiguous = 0;
    if (!solved && s->track) {
        /* before first_order: the tracker's slopes overwrite the sensitivity scratch */
        solved = spt_tracker_step(s->track, s->d);
        memcpy(s->perm, spt_tracker_perm(s->track), (size_t)n * sizeof *s->perm);
        for (int j = 0; !solved && j < n; j++)
            ambiguous |= spt_tracker_flags(s->track, j) & SPT_TRACK_AMBIGUOUS;
    }
    const int *P = s->perm;
    int sens = solved ? solved : first_order(s);
    int mc = s->mc ? sens : 1, quad = s->quad ? sens : 1, quad_conv = 1;
    if (!sens && s->mc) {
        long failed = 0, lost = 0;
        s->mco.branch_q = on_branch(s) ? spt_branch_q(s->branch) : NULL;
        mc = cli_monte_carlo(s->stats, s->d, nv, s->tol, s->R, &s->mco, s->mc_mean, s->mc_std,
                             s->mc_se, s->mc_cross, &lost, &failed);
        if (lost && !s->said_lost) {
            s->said_lost = 1;
            fprintf(stderr, "%sspintol: at Omega = %.17g: %ld of %ld Monte-Carlo parts have no "
                    "equilibrium (past their critical speed): counted in mc_crossed1, not in "
                    "mc_mean and mc_std (said once)\n", s->tty ? "\n" : "", omega, lost, s->mc);
        }
        if (failed)
            fprintf(stderr, "%sspintol: at Omega = %.17g: %ld of %ld Monte-Carlo samples "
                    "failed to solve; left out\n", s->tty ? "\n" : "", omega, failed, s->mc);
    }
    if (!sens && s->quad)
        quad = spt_quadrature(s->stats, s->d, nv, s->tol, s->R, &s->qo, s->q_mean, s->q_std,
                              &quad_conv, &s->solves);
    const char *why = NULL;
    int failure = sens ? sens : mc > 0 && s->mc ? mc : quad > 0 && s->quad ? quad : 0;
    if (failure) {
        why = sens && s->fo_error.status ? s->fo_error.text
              : sens                     ? spt_data_error(s->d)
                                         : spt_stats_error(s->stats)->text;
        if (!why || !*why)
            why = spt_strerror(failure);
    }

    cli_num(f, omega, "");
    /* After a failed solve nothing of the row is defined; after a failed sensitivity the
     * equilibrium and frequencies are. */
    for (int i = 0; i < s->nq; i++)
        cell(f, !solved, spt_q(s->d)[i], &finite);
    for (int j = 0; j < n; j++)
        cell(f, !solved, spt_lambda(s->d)[j], &finite);
    /* the sweep's frequency: ω_j = √λ_j, or on the full problem Im s_j */
    const double *freq = s->full ? spt_full_freq(s->d) : spt_omega_n(s->d);
    const double *dfreq = s->full ? s->dfr : s->dw;
    /* tracked mode j is sorted mode P[j] (P[j] = j without --track); the stiffness
     * eigenvalues' columns (lambda, lambda_std, p_crossed, mc_crossed) stay ascending */
    for (int j = 0; j < n; j++)
        cell(f, !solved, freq[P[j]], &finite);
    /* a defective root has no derivative (its cells empty, the status says so) */
    for (int j = 0; j < n; j++)
        for (int v = 0; v < nv; v++)
            cell(f, !sens && !no_derivative(s, P[j]), dfreq[P[j] + (size_t)n * v], &finite);
    for (int j = 0; s->full && j < n; j++)
        cell(f, !solved, spt_full_zeta(s->d)[P[j]], &finite);
    for (int j = 0; s->full && j < n; j++)
        cell(f, !solved, spt_full_growth(s->d)[P[j]], &finite);
    for (int j = 0; s->full && j < n; j++)
        for (int v = 0; v < nv; v++)
            cell(f, !sens && !no_derivative(s, P[j]), s->dze[P[j] + (size_t)n * v], &finite);
    /* a repeated eigenvalue has a kink in the parameters: no first-order statistics
     * (lambda_std and p_crossed: of the stiffness eigenvalues) */
    const double *fo[] = {s->mean, s->std, s->lstd, s->pcross};
    for (int c = 0; c < 4; c++)
        for (int j = 0; j < n; j++) {
            int k = c >= 2 ? j : P[j];
            cell(f, !sens && (c == 0 || (!repeated_of(s, k, c >= 2) &&
                                         (c >= 2 || !no_derivative(s, k)))),
                 fo[c][k], &finite);
        }
    for (int j = 0; j < n; j++)
        for (int v = 0; v < nv; v++)
            cell(f, !sens && !repeated(s, P[j]) && !no_derivative(s, P[j]),
                 s->share[P[j] + (size_t)n * v], &finite);
    const double *mcv[] = {s->mc_mean, s->mc_std, s->mc_se, s->mc_cross};
    for (int c = 0; s->mc && c < 4; c++)
        for (int j = 0; j < n; j++)
            cell(f, !mc, mcv[c][c == 3 ? j : P[j]], &finite);
    for (int c = 0; s->quad && c < 2; c++)
        for (int j = 0; j < n; j++)
            cell(f, !quad && quad_conv, c ? s->q_std[P[j]] : s->q_mean[P[j]], &finite);
    for (int j = 0; s->track && j < n; j++)
        cell(f, !solved, P[j] + 1, &finite);
    cell(f, !solved, spt_gyro_ratio(s->d), &finite);
    fputc(',', f);
    if (why) {
        put_status(f, why);
        fprintf(stderr, "%sspintol: at Omega = %.17g: %s\n", s->tty ? "\n" : "", omega, why);
    } else if (!finite && neutral_mode(s) >= 0) {
        /* a mode without restoring force (an absorber at rest): frequency 0, its
         * derivatives undefined; the row is what the model is, not a failure */
        fputs("neutral", f);
        if (!s->said_neutral) {
            s->said_neutral = 1;
            fprintf(stderr, "%sspintol: at Omega = %.17g: mode %d has no restoring force "
                    "(frequency 0, status neutral): its derivatives and first-order statistics "
                    "are not defined there (left empty; said once)\n", s->tty ? "\n" : "",
                    omega, neutral_mode(s) + 1);
        }
    } else if (!finite) {
        /* dfreq/db at a zero frequency (exactly at a critical speed), or an overflow */
        int zero = 0;
        for (int j = 0; !s->full && j < n; j++)
            zero |= spt_omega_n(s->d)[j] == 0;
        why = zero ? "not finite (a zero frequency: dfreq/dP is infinite there)"
                   : "not finite (an overflow: a tolerance or a value too large?)";
        fputs(why, f);
        fprintf(stderr, "%sspintol: at Omega = %.17g: a result is %s: empty in the row\n",
                s->tty ? "\n" : "", omega, why);
    } else if (s->defective >= 0) {
        /* full: two roots meet (a zero root at λ = 0 is neutral, as undamped); the row
         * is what the model is, not a failure */
        int neutral = neutral_mode(s) >= 0;
        fputs(neutral ? "neutral" : "defective", f);
        if (!s->said_defective) {
            s->said_defective = 1;
            fprintf(stderr, "%sspintol: at Omega = %.17g: the root of mode %d is defective "
                    "(%s): its derivatives, std and share are not defined there (left empty; "
                    "said once)\n", s->tty ? "\n" : "", omega, s->defective + 1,
                    neutral ? "a zero root: no restoring force, status neutral"
                            : "two roots meet, as at critical damping or the onset of flutter");
        }
    } else if (ambiguous) {
        fputs("ambiguous", f);
        if (!s->said_ambiguous) {
            s->said_ambiguous = 1;
            fprintf(stderr, "%sspintol: at Omega = %.17g: a mode's match to the previous speed "
                    "stayed ambiguous (%s): from here its columns may follow another mode "
                    "(said once)\n", s->tty ? "\n" : "", omega, spt_tracker_error(s->track));
        }
    } else if (!quad_conv) {
        fputs("quadrature not converged", f);
        fprintf(stderr, "%sspintol: at Omega = %.17g: %s: quad_ cells left empty; use --mc\n",
                s->tty ? "\n" : "", omega, spt_stats_error(s->stats)->text);
    } else {
        int unstable = s->full ? spt_full_n_unstable(s->d) : spt_n_unstable(s->d);
        fputs(unstable > 0 ? "unstable" : "ok", f);
    }
    fputc('\n', f);
    return why ? (failure ? failure : SPT_EDOMAIN) : 0;
}

/* --mc: more samples than this would run for days and hold gigabytes per speed. */
#define MAX_SAMPLES 1000000000L

/* The rows, into -o FILE or stdout. */
static int run(sweep *s, const cli_opts *o, double a, double step, long count)
{
    cli_output out;
    int rc = cli_output_open(&out, o->output);
    if (rc)
        return rc;
    double *good = malloc((size_t)s->nq * sizeof *good);
    if (!good) {
        cli_output_abort(&out);
        return cli_error(EXIT_NOMEM, "out of memory");
    }
    int have_good = 0, nomem = 0;
    long failed = 0;
    header(out.f, s);
    s->count = count;
    s->shown = -1;
    s->start = s->last = seconds();
    for (long i = 0; i < count; i++) {
        double omega = a + (double)i * step;
        s->index = i;
        int status = row(out.f, s, omega);
        speed_done(s);
        if (status) {
            failed++;
            nomem |= status == SPT_ENOMEM;
            /* Restart the next speed from the last good equilibrium, not from the wreck. */
            if (have_good)
                memcpy(spt_q(s->d), good, (size_t)s->nq * sizeof *good);
            else
                spt_reset_q(s->d);
        } else {
            memcpy(good, spt_q(s->d), (size_t)s->nq * sizeof *good);
            have_good = 1;
        }
    }
    free(good);
    if (s->tty && s->shown >= 0)
        fputc('\n', stderr);
    rc = nomem ? EXIT_NOMEM : failed ? EXIT_NUMERIC : EXIT_OK;
    if (failed)
        cli_error(0, "%ld of %ld speeds failed (see the status column)", failed, count);
    return cli_output_commit(&out, rc);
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
        s->term = isatty(STDERR_FILENO);
        if (s->term) {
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
        s->term = isatty(STDERR_FILENO);
        spt_quad_default_options(&s->qo);
        s->qo.nodes = s->quad;
    }
    if (s->quad && s->ntol > 1 && pow(2.0 * s->quad - 1, s->ntol) > 1e6)
        return cli_error(EXIT_USAGE, "--quadrature %d with %d tolerances: up to %.3g solves "
                         "per speed; use fewer nodes, fewer tolerances or --mc",
                         s->quad, s->ntol, pow(2.0 * s->quad - 1, s->ntol));
    s->mco.problem = s->qo.problem = o->problem;
    if ((s->mc || s->quad) && s->ntol == 0)
        return cli_error(EXIT_USAGE, "--mc and --quadrature need tolerances (--tol P=T or "
                         "the model's tolerances:)");
    return EXIT_OK;
}

/* --track: a tracker following the sweep's problem, solving its midpoints as the sweep
 * does; s->perm the identity until the first speed (and always without --track). */
static int tracking(sweep *s, const cli_opts *o)
{
    if (!(s->perm = malloc((size_t)s->n * sizeof *s->perm)))
        return cli_error(EXIT_NOMEM, "out of memory");
    for (int j = 0; j < s->n; j++)
        s->perm[j] = j;
    if (!o->track)
        return EXIT_OK;
    if (!(s->track = spt_tracker_create(s->m)))
        return cli_error(EXIT_NOMEM, "out of memory");
    spt_track_options to;
    spt_track_default_options(&to);
    to.undamped = !s->full; /* its midpoints solve with the defaults, as the sweep does */
    if (spt_tracker_set_options(s->track, &to))
        return cli_error(EXIT_NUMERIC, "--track: the tracker refused its default options");
    return EXIT_OK;
}

int cmd_sweep(int argc, char **argv)
{
    cli_opts o;
    sweep s = {0};
    spt_model *m = NULL;
    double a = 0, step = 0;
    long count = 0;
    char help[sizeof help_columns + sizeof help_options];
    snprintf(help, sizeof help, "%s%s", help_columns, help_options);
    int rc = cli_parse(argc, argv,
                       OPT_OMEGA | OPT_SET | OPT_TOL | OPT_OUTPUT | OPT_MC | OPT_QUAD | OPT_PROBLEM |
                           OPT_TRACK,
                       help, &o);
    if (!rc)
        rc = cli_range(o.omega, MAX_SPEEDS, &a, &step, &count);
    if (!rc && !(m = cli_load(&o, &rc)))
        goto done;
    if (!rc && !(s.d = cli_data(m, &o, &rc)))
        goto done;
    if (!rc)
        rc = cli_tolerances(m, &o, &s.tol, &s.ntol);
    if (rc)
        goto done;
    s.m = m;
    s.nq = spt_nfree(m);
    s.n = spt_ndof(s.d);
    s.full = o.problem == SPT_PROBLEM_FULL;
    if ((rc = options(&s, &o)) || (rc = cli_correlation(m, o.model, s.ntol, s.tol, &s.R)))
        goto done;
    if (!(s.branch = spt_branch_create(m))) {
        rc = cli_error(EXIT_NOMEM, "out of memory");
        goto done;
    }
    if ((s.mc || s.quad) && !(s.stats = spt_stats_create(m))) {
        rc = cli_error(EXIT_NOMEM, "out of memory");
        goto done;
    }
    if ((rc = tracking(&s, &o)))
        goto done;
    size_t n = (size_t)s.n, nv = (size_t)s.ntol;
    s.params = malloc((nv + 1) * sizeof *s.params);
    s.block = malloc((7 * n * nv + 10 * n + (size_t)s.nq * nv + 1) * sizeof *s.block);
    if (!s.params || !s.block) {
        rc = cli_error(EXIT_NOMEM, "out of memory");
        goto done;
    }
    /* one block: dl, dw, share (+ room for the branch's dl), dfreq, dgrowth, dzeta, the
     * n-vectors, then dq (nq x ntol) */
    s.dl = s.block, s.dw = s.dl + n * nv, s.share = s.dw + n * nv;
    s.dfr = s.share + 2 * n * nv, s.dgr = s.dfr + n * nv, s.dze = s.dgr + n * nv;
    double *v = s.dze + n * nv;
    double **vecs[] = {&s.mean, &s.std, &s.lstd, &s.pcross, &s.mc_mean,
                       &s.mc_std, &s.mc_se, &s.mc_cross, &s.q_mean, &s.q_std};
    for (size_t k = 0; k < sizeof vecs / sizeof *vecs; k++, v += n)
        *vecs[k] = v;
    s.dq = v;
    for (int i = 0; i < s.ntol; i++)
        s.params[i] = s.tol[i].param;
    rc = run(&s, &o, a, step, count);
done:
    free(s.perm);
    spt_tracker_free(s.track);
    free(s.params);
    free(s.block);
    free(s.R);
    free(s.tol);
    spt_branch_free(s.branch);
    spt_stats_free(s.stats);
    spt_data_free(s.d);
    spt_model_free(m);
    cli_opts_free(&o);
    return rc == CLI_HELP_DONE ? EXIT_OK : rc;
}
