/* spintol campbell: the Campbell diagram.  A sweep of the stable equilibrium (continued
 * from the previous speed), the full (gyroscopic, damped) modes at each speed, tracked
 * by shape (spt_tracker), their first-order std from the tolerances, the engine-order
 * lines kΩ and the speeds where a tracked frequency meets one.  -o FILE.csv writes the
 * tracked data; FILE.png and FILE.svg the picture, drawn by gnuplot from a script
 * written to a temporary folder. */
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "src/cli/cli.h"
#include "src/cli/output.h"

static const char help[] =
    "usage: spintol campbell MODEL --omega A:B:STEP [--orders K1,K2,...]\n"
    "                       [--tol P=T[%][:dist]]... [--set P=V]... [-o FILE]\n"
    "\n"
    "The Campbell diagram: the natural frequencies of the full (gyroscopic, damped)\n"
    "problem against the spin speed Omega = A + i*STEP, each mode tracked by its shape\n"
    "from one speed to the next (MAC matching with a slope predictor; steps are refined\n"
    "where a match is unclear, so crossings stay crossings at any STEP, and at a veering\n"
    "a curve keeps to its side while the shapes exchange), the engine-order lines\n"
    "K*Omega, the resonances where a tracked frequency meets one, and with tolerances\n"
    "(the model's and --tol) a band of +-2 first-order standard deviations around each\n"
    "curve.  Each speed solves the stable equilibrium from the previous one.\n"
    "\n"
    "options:\n"
    "  --omega A:B:STEP   speeds, rad/s (at most 10^6 of them)\n"
    "  --orders K1,K2,..  engine orders, positive numbers (default 1; at most 32)\n"
    "  --tol P=T          tolerance, as for sweep (repeatable)\n"
    "  --set P=V          override a parameter (repeatable)\n"
    "  -o, --output FILE  FILE.png or FILE.svg: the picture (gnuplot: Debian package\n"
    "                     gnuplot-nox); FILE.csv: the tracked data.  Written atomically.\n"
    "                     Without -o, the tracked data go to stdout\n"
    "  -h, --help         this text\n"
    "\n"
    "The tracked data (CSV): Omega, freq<j> (rad/s), growth<j> (1/s), zeta<j>,\n"
    "dfreq<j>/dOmega, std<j> (first-order std of freq<j>, with tolerances), sorted<j>\n"
    "(the place of tracked mode j among the frequencies sorted at that speed), status\n"
    "(ok, unstable, ambiguous: a match the tracker could not make clear, or the\n"
    "failure).  Modes j are numbered by ascending frequency at the first speed.  With -o,\n"
    "stdout lists the resonances: mode, order K, Omega, rpm, frequency, and the\n"
    "first-order std of the resonance speed from the tolerances.\n"
    "\n"
    "exit status: 0 ok, 1 usage, output error or no gnuplot, 2 model error, 3 if any\n"
    "speed failed (the picture is drawn without it), 4 out of memory\n";

#define MAX_SPEEDS 1000000L
/* The temporary folder's path, and a file's in it (a short name after the folder). */
#define DIR_LEN 3072
#define PATH_LEN 4096
#define MAX_ORDERS 32

enum { OUT_CSV, OUT_PNG, OUT_SVG };

/* A resonance: tracked mode `mode` (0-based) meets order K's line. */
typedef struct {
    int mode;
    double order, omega, freq, std;
    int side; /* in the picture, its label: 0 below the ring, 1 above */
} resonance;

typedef struct {
    const cli_opts *o;
    const spt_model *m;
    spt_data *d;
    spt_tracker *t;
    int n, nq, ntol, kind; /* modes, coordinates (more with closed loops) */
    spt_tolerance *tol;
    int *params;       /* 1 + ntol: Omega, then the tolerances' parameters */
    double *R;         /* ntol x ntol correlation */
    double *dg, *df;   /* n x (1 + ntol): d growth, d freq, sorted */
    double *sstd;      /* n: first-order std, sorted */
    double *good;      /* nq: the last equilibrium that solved */
    double *orders;
    int norders;
    /* the rows, tracked order: count x n, row i at [i n] */
    long count;
    double *W;
    unsigned char *ok; /* the frequencies of row i are defined */
    double *freq, *growth, *zeta, *slope, *std;
    int *place;
    unsigned char *mode_kind; /* count x n: spt_full_kind of each tracked mode */
    long failed;
    int unstable;      /* some row had a growing mode */
    resonance *res;
    int nres, max_res;
    void *block;
} campbell;

/* ---------------------------------------------------------------- options ---- */

/* "1,2,3.5" -> orders. */
static int parse_orders(const char *text, double *orders, int *count)
{
    char buf[512];
    if (strlen(text) >= sizeof buf)
        return cli_error(EXIT_USAGE, "--orders: too long");
    strcpy(buf, text);
    *count = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save)) {
        if (*count == MAX_ORDERS)
            return cli_error(EXIT_USAGE, "--orders '%s': at most %d orders", text, MAX_ORDERS);
        double k;
        if (cli_number(tok, "--orders", &k))
            return EXIT_USAGE;
        if (!(k > 0) || !isfinite(k))
            return cli_error(EXIT_USAGE, "--orders '%s': an order is a positive number", text);
        orders[(*count)++] = k;
    }
    if (*count == 0)
        return cli_error(EXIT_USAGE, "--orders '%s': expected K1,K2,..., e.g. 1,2", text);
    return EXIT_OK;
}

/* What -o asks for, from FILE's extension. */
static int output_kind(const char *path, int *kind)
{
    *kind = OUT_CSV;
    if (!path || !strcmp(path, "-"))
        return EXIT_OK;
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    char ext[8] = "";
    if (dot && (!slash || dot > slash) && strlen(dot) < sizeof ext)
        for (int i = 0; dot[i]; i++)
            ext[i] = (char)tolower((unsigned char)dot[i]);
    if (!strcmp(ext, ".png"))
        *kind = OUT_PNG;
    else if (!strcmp(ext, ".svg"))
        *kind = OUT_SVG;
    else if (strcmp(ext, ".csv"))
        return cli_error(EXIT_USAGE, "campbell: -o '%s': the extension says what to write: "
                         ".png or .svg (the picture) or .csv (the tracked data)", path);
    return EXIT_OK;
}

/* gnuplot on PATH, before anything is computed. */
static int have_gnuplot(void)
{
    const char *path = getenv("PATH");
    char buf[4096];
    for (const char *p = path ? path : ""; *p;) {
        const char *end = strchr(p, ':');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        if (len > 0 && len < sizeof buf - 16) {
            memcpy(buf, p, len);
            strcpy(buf + len, "/gnuplot");
            if (access(buf, X_OK) == 0)
                return 1;
        }
        p += len + (end ? 1 : 0);
    }
    return 0;
}

/* ------------------------------------------------------------------ memory ---- */

/* The rows are kept for the resonances and the picture: at most this many values of a
 * kind (speeds x modes), 80 MB each. */
#define MAX_VALUES 10000000.0

static int allocate(campbell *c)
{
    size_t n = (size_t)c->n, nv = (size_t)c->ntol + 1, rows = (size_t)c->count;
    if ((double)rows * (double)n > MAX_VALUES)
        return cli_error(EXIT_USAGE, "--omega: %ld speeds of %d modes are more than the %.0e "
                         "values a diagram keeps: use a larger STEP", c->count, c->n, MAX_VALUES);
    size_t doubles = 2 * n * nv + n + (size_t)c->nq + rows + 5 * rows * n;
    size_t bytes = doubles * sizeof(double) + rows * n * sizeof(int) + rows * (n + 1) + 1;
    char *b = calloc(1, bytes);
    c->params = malloc(nv * sizeof *c->params);
    c->max_res = 64;
    c->res = malloc((size_t)c->max_res * sizeof *c->res);
    if (!b || !c->params || !c->res) {
        free(b);
        return cli_error(EXIT_NOMEM, "out of memory");
    }
    c->block = b;
    double *d = (double *)b;
    c->dg = d, d += n * nv;
    c->df = d, d += n * nv;
    c->sstd = d, d += n;
    c->good = d, d += c->nq;
    c->W = d, d += rows;
    double **per_row[] = {&c->freq, &c->growth, &c->zeta, &c->slope, &c->std};
    for (size_t k = 0; k < sizeof per_row / sizeof *per_row; k++)
        *per_row[k] = d, d += rows * n;
    c->place = (int *)d;
    c->ok = (unsigned char *)(c->place + rows * n);
    c->mode_kind = c->ok + rows;
    c->params[0] = 0;
    for (int i = 0; i < c->ntol; i++)
        c->params[i + 1] = c->tol[i].param;
    return EXIT_OK;
}

static void release(campbell *c)
{
    free(c->block);
    free(c->params);
    free(c->res);
    free(c->R);
    free(c->tol);
    spt_tracker_free(c->t);
    spt_data_free(c->d);
}

/* ------------------------------------------------------------------ a row ---- */

/* Sorted mode k (0-based) is one of repeated roots whose derivatives differ for some
 * tolerance: the sorted frequencies have a kink, first order has no std there. */
static int splits(const campbell *c, int k)
{
    if (!spt_full_mode_repeated(c->d, k + 1))
        return 0;
    const double *s = spt_full_s(c->d);
    double scale = fmax(hypot(s[2 * k], s[2 * k + 1]), fabs(spt_get_param(c->d, 0)));
    for (int l = 0; l < c->n; l++) {
        if (l == k || !spt_full_mode_repeated(c->d, l + 1) ||
            hypot(s[2 * l] - s[2 * k], s[2 * l + 1] - s[2 * k + 1]) > 1e-6 * scale)
            continue;
        for (int v = 1; v <= c->ntol; v++) {
            double a = c->df[k + (size_t)c->n * v], b = c->df[l + (size_t)c->n * v];
            if (fabs(a - b) > 1e-9 * fmax(fabs(a), fabs(b)))
                return 1;
        }
    }
    return 0;
}

/* The slopes dfreq/dΩ and the first-order std of the sorted modes at d's point into
 * c->df (column 0) and c->sstd; NaN where they are not defined (a defective root, a
 * cluster the tolerances split).  SPT_OK, or the failure with its text in why. */
static int slopes_and_std(campbell *c, char *why, size_t len)
{
    int n = c->n;
    for (int k = 0; k < n; k++)
        c->sstd[k] = NAN;
    /* a defective root's derivatives are NaN, the others valid */
    int sens = spt_full_sensitivity(c->d, 1 + c->ntol, c->params, NULL, c->dg, c->df, NULL);
    if (sens == SPT_EDEFECTIVE)
        sens = SPT_OK;
    if (sens)
        snprintf(why, len, "%s", spt_data_error(c->d));
    spt_error err = {0};
    /* lambda_std is the first-order std of whatever per-mode derivative it is given:
     * with dfreq/db, the std of the frequency (with the model's correlations) */
    int fo = sens || c->ntol == 0 ? sens
             : spt_first_order_stats(c->d, c->ntol, c->tol, c->R, c->df + n, NULL, NULL,
                                     c->sstd, NULL, NULL, &err);
    if (fo && !sens)
        snprintf(why, len, "%s", err.text);
    for (int k = 0; k < n; k++) {
        int defined = !fo;
        for (int v = 1; v <= c->ntol; v++)
            defined &= isfinite(c->df[k + (size_t)n * v]);
        if (!defined || splits(c, k))
            c->sstd[k] = NAN;
        if (sens)
            c->df[k] = NAN;
    }
    return sens ? sens : fo;
}

/* Solve, track, differentiate row i at speed W; the failure's text into why.  After a
 * failed sensitivity the row's frequencies are defined (c->ok[i]) and the rest empty. */
static int solve_row(campbell *c, long i, double W, char *why, size_t len)
{
    int n = c->n;
    spt_data *d = c->d;
    int status = spt_set_omega(d, W);
    if (!status)
        status = spt_equilibrium(d, NULL);
    if (!status)
        status = spt_full_modes(d);
    if (!status)
        status = spt_tracker_step(c->t, d);
    if (status) {
        snprintf(why, len, "%s", *spt_data_error(d) ? spt_data_error(d) : spt_strerror(status));
        return status;
    }
    size_t at = (size_t)i * n;
    spt_tracker_apply(c->t, 1, spt_full_freq(d), &c->freq[at]);
    spt_tracker_apply(c->t, 1, spt_full_growth(d), &c->growth[at]);
    spt_tracker_apply(c->t, 1, spt_full_zeta(d), &c->zeta[at]);
    for (int j = 0; j < n; j++) {
        c->place[at + j] = spt_tracker_perm(c->t)[j];
        c->mode_kind[at + j] = (unsigned char)spt_full_mode_kind(d, c->place[at + j] + 1);
    }
    c->unstable |= spt_full_n_unstable(d) > 0;
    c->ok[i] = 1;
    status = slopes_and_std(c, why, len);
    spt_tracker_apply(c->t, 1, c->df, &c->slope[at]);
    spt_tracker_apply(c->t, 1, c->sstd, &c->std[at]);
    return status;
}

/* ------------------------------------------------------------------- CSV ---- */

static void header(FILE *f, const campbell *c)
{
    fputs("Omega", f);
    static const char *const cols[] = {"freq", "growth", "zeta"};
    for (int k = 0; k < 3; k++)
        for (int j = 1; j <= c->n; j++)
            fprintf(f, ",%s%d", cols[k], j);
    for (int j = 1; j <= c->n; j++)
        fprintf(f, ",dfreq%d/dOmega", j);
    for (int j = 1; c->ntol > 0 && j <= c->n; j++)
        fprintf(f, ",std%d", j);
    for (int j = 1; j <= c->n; j++)
        fprintf(f, ",sorted%d", j);
    for (int j = 1; j <= c->n; j++)
        fprintf(f, ",kind%d", j);
    fputs(",status\n", f);
}

/* A status for an unquoted CSV field. */
static void put_status(FILE *f, const char *text)
{
    for (const char *p = text; *p; p++)
        fputc(*p == ',' ? ';' : (*p == '\n' || *p == '\r' || *p == '"') ? ' ' : *p, f);
}

static void write_row(FILE *f, const campbell *c, long i, const char *why)
{
    size_t at = (size_t)i * c->n;
    int ok = c->ok[i];
    cli_num(f, c->W[i], "");
    const double *cols[] = {c->freq, c->growth, c->zeta, c->slope, c->ntol ? c->std : NULL};
    for (int k = 0; k < 5; k++)
        for (int j = 0; cols[k] && j < c->n; j++) {
            fputc(',', f);
            if (ok)
                cli_num(f, cols[k][at + j], "");
        }
    for (int j = 0; j < c->n; j++) {
        fputc(',', f);
        if (ok)
            fprintf(f, "%d", c->place[at + j] + 1);
    }
    static const char *const kinds[] = {"stable", "overdamped", "flutter", "divergence"};
    for (int j = 0; j < c->n; j++) {
        fputc(',', f);
        if (ok && c->mode_kind[at + j] < 4)
            fputs(kinds[c->mode_kind[at + j]], f);
    }
    fputc(',', f);
    int ambiguous = 0;
    for (int j = 0; ok && j < c->n; j++)
        ambiguous |= (spt_tracker_flags(c->t, j) & SPT_TRACK_AMBIGUOUS) != 0;
    if (why)
        put_status(f, why);
    else if (ambiguous)
        fputs("ambiguous", f);
    else
        fputs(spt_full_n_unstable(c->d) > 0 ? "unstable" : "ok", f);
    fputc('\n', f);
}

/* The sweep, writing the CSV to f as it goes. */
static void sweep(campbell *c, FILE *f, double a, double step)
{
    int n = c->n, nq = c->nq, have_good = 0, said = 0;
    header(f, c);
    for (long i = 0; i < c->count; i++) {
        double W = a + (double)i * step;
        char why[SPT_ERROR_TEXT + 64];
        c->W[i] = W;
        int status = solve_row(c, i, W, why, sizeof why);
        write_row(f, c, i, status ? why : NULL);
        if (status) {
            c->failed++;
            fprintf(stderr, "spintol: at Omega = %.17g: %s\n", W, why);
            /* the next speed starts from the last good equilibrium, not the wreck */
            if (have_good)
                memcpy(spt_q(c->d), c->good, (size_t)nq * sizeof *c->good);
            else
                spt_reset_q(c->d);
        } else {
            memcpy(c->good, spt_q(c->d), (size_t)nq * sizeof *c->good);
            have_good = 1;
        }
        for (int j = 0; !status && !said && j < n; j++)
            if (spt_tracker_flags(c->t, j) & SPT_TRACK_AMBIGUOUS) {
                said = 1;
                fprintf(stderr, "spintol: at Omega = %.17g: mode tracking: %s (said once)\n", W,
                        spt_tracker_error(c->t));
            }
    }
}

/* ------------------------------------------------------------ resonances ---- */

/* The root in t ∈ [0, 1] of the cubic Hermite interpolant of g (values g0, g1, slopes
 * m0, m1 times the step), g0 and g1 of opposite signs: bisection. */
static double hermite_root(double g0, double g1, double m0, double m1)
{
    double lo = 0, hi = 1;
    for (int it = 0; it < 80; it++) {
        double t = 0.5 * (lo + hi), t2 = t * t, t3 = t2 * t;
        double g = (2 * t3 - 3 * t2 + 1) * g0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * g1 +
                   (t3 - t2) * m1;
        if ((g < 0) == (g0 < 0))
            lo = t;
        else
            hi = t;
    }
    return 0.5 * (lo + hi);
}

static void add_resonance(campbell *c, resonance r)
{
    if (c->nres == c->max_res) {
        resonance *more = realloc(c->res, 2 * (size_t)c->max_res * sizeof *more);
        if (!more)
            return; /* the list is for reading: a long one is cut */
        c->res = more;
        c->max_res *= 2;
    }
    c->res[c->nres++] = r;
}

/* Where tracked frequency j meets K Ω between rows i and i + 1 (both defined). */
static void resonances_between(campbell *c, int j, double K, long i)
{
    size_t a = (size_t)i * c->n + j, b = a + c->n;
    double W0 = c->W[i], W1 = c->W[i + 1], h = W1 - W0;
    double g0 = c->freq[a] - K * W0, g1 = c->freq[b] - K * W1;
    if (c->freq[a] == 0 && c->freq[b] == 0) /* a real root: no frequency to meet */
        return;
    if (!(g1 == 0 || (g0 < 0) != (g1 < 0)) || g0 == 0)
        return;
    double m0 = (c->slope[a] - K) * h, m1 = (c->slope[b] - K) * h;
    double t = g1 == 0 ? 1
               : isfinite(m0) && isfinite(m1) ? hermite_root(g0, g1, m0, m1)
                                              : g0 / (g0 - g1);
    resonance r = {j, K, W0 + t * h, K * (W0 + t * h), NAN, 0};
    /* the speed's std: the frequency's over the relative slope d(f - KΩ)/dΩ */
    double sf = (1 - t) * c->std[a] + t * c->std[b];
    double rel = (1 - t) * c->slope[a] + t * c->slope[b] - K;
    if (c->ntol > 0 && isfinite(sf) && isfinite(rel) && rel != 0)
        r.std = sf / fabs(rel);
    add_resonance(c, r);
}

static int by_speed(const void *pa, const void *pb)
{
    const resonance *a = pa, *b = pb;
    return (a->omega > b->omega) - (a->omega < b->omega);
}

static void find_resonances(campbell *c)
{
    for (int j = 0; j < c->n; j++)
        for (int k = 0; k < c->norders; k++)
            for (long i = 0; i + 1 < c->count; i++)
                if (c->ok[i] && c->ok[i + 1])
                    resonances_between(c, j, c->orders[k], i);
    qsort(c->res, (size_t)c->nres, sizeof *c->res, by_speed);
}

static void print_resonances(const campbell *c)
{
    printf("%-5s %6s %22s %12s %22s %16s\n", "mode", "order", "Omega (rad/s)", "rpm",
           "freq (rad/s)", "std Omega (rad/s)");
    for (int i = 0; i < c->nres; i++) {
        const resonance *r = &c->res[i];
        printf("%-5d %6g %22.12g %12.1f %22.12g ", r->mode + 1, r->order, r->omega,
               r->omega * 30 / 3.14159265358979323846, r->freq);
        if (isfinite(r->std))
            printf("%16.4g\n", r->std);
        else
            printf("%16s\n", c->ntol ? "undefined" : "-");
    }
    if (c->nres == 0)
        puts("(no resonance with these orders in this range)");
}

/* --------------------------------------------------------------- gnuplot ---- */

/* A string for a gnuplot single-quoted literal ('' is a quote). */
static void gp_quoted(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'')
            fputc('\'', f);
        if (*s != '\n' && *s != '\r')
            fputc(*s, f);
    }
    fputc('\'', f);
}

/* Colours of the modes (a palette that stays apart in print and for colour-blind eyes). */
static const char *const colour[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                     "#e69f00", "#56b4e9", "#8c564b", "#444444"};
#define NCOLOUR ((int)(sizeof colour / sizeof *colour))

/* The tolerances, for the subtitle: "k ±10 %, Ip ±0.004 (uniform)". */
static void tolerance_text(const campbell *c, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < c->ntol && used < len; i++) {
        const spt_tolerance *t = &c->tol[i];
        used += (size_t)snprintf(buf + used, len - used, "%s%s ±%g%s%s", i ? ", " : "",
                                 spt_param_name(c->m, t->param),
                                 t->relative ? 100 * t->tol : t->tol, t->relative ? " %" : "",
                                 t->dist == SPT_DIST_UNIFORM ? " (uniform)" : "");
    }
}

/* The top of the frequency axis: the curves and their bands, with a margin. */
static double frequency_top(const campbell *c)
{
    double top = 0;
    for (long i = 0; i < c->count; i++)
        for (int j = 0; c->ok[i] && j < c->n; j++) {
            size_t at = (size_t)i * c->n + j;
            double f = c->freq[at] + (isfinite(c->std[at]) && c->ntol ? 2 * c->std[at] : 0);
            if (isfinite(f))
                top = fmax(top, f);
        }
    return top > 0 ? 1.08 * top : 1;
}

/* The resonances' labels go below their rings, or above where the one before (by speed)
 * labelled below would be in the way, or the axis is.  Returns how many go above. */
static int place_labels(campbell *c, double span, double top)
{
    int last_below = -1, above = 0;
    for (int i = 0; i < c->nres; i++) {
        resonance *r = &c->res[i];
        r->side = r->freq < 0.07 * top ||
                  (last_below >= 0 && r->omega - c->res[last_below].omega < 0.14 * span &&
                   fabs(r->freq - c->res[last_below].freq) < 0.08 * top);
        if (!r->side)
            last_below = i;
        above += r->side;
    }
    return above;
}

static void write_resonances(FILE *f, const campbell *c)
{
    fputs("Omega,freq,mode,order,std,side\n", f);
    for (int i = 0; i < c->nres; i++) {
        const resonance *r = &c->res[i];
        fprintf(f, "%.17g,%.17g,%d,%.17g,", r->omega, r->freq, r->mode + 1, r->order);
        cli_num(f, r->std, "");
        fprintf(f, ",%d\n", r->side);
    }
}

/* A text for a gnuplot double-quoted literal ("\n" is a new line). */
static void gp_text(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            fputc('\\', f);
        if (*s == '\n')
            fputs("\\n", f);
        else if (*s != '\r')
            fputc(*s, f);
    }
    fputc('"', f);
}

/* A tick step of 1, 2, 2.5 or 5 times a power of ten giving about `ticks` ticks. */
static double nice_step(double span, int ticks)
{
    double raw = span / ticks, p = pow(10, floor(log10(raw))), m = raw / p;
    return (m < 1.5 ? 1 : m < 2.2 ? 2 : m < 3.5 ? 2.5 : m < 7.5 ? 5 : 10) * p;
}

/* The engine-order lines' names, inside the plot where each line leaves it. */
static void write_orders(FILE *f, const campbell *c, double x0, double x1, double top)
{
    for (int k = 0; k < c->norders; k++) {
        double K = c->orders[k], xe = x1, ye = K * x1;
        int through_top = ye > 0.94 * top; /* (or so near the corner that its name would
                                              stand above the frame) */
        if (through_top)
            xe = fmin(top / K, x1), ye = top;
        if (xe <= x0 || ye <= 0)
            continue;
        fprintf(f, "set label %d '%g×' at %.17g, %.17g right offset %s font ',11' "
                "tc rgb '#444444' boxed front\n", 10 + k, K, xe, ye,
                through_top ? "-0.6, -0.9" : "-0.4, 0.8");
    }
}

/* The gnuplot script: curves, bands, order lines, resonances, in rad/s and rpm, Hz. */
static void write_script(FILE *f, const campbell *c, const char *dir, const char *image,
                         double a, double b, int above)
{
    double x0 = fmin(a, b), x1 = fmax(a, b), top = frequency_top(c);
    if (x1 == x0)
        x1 = x0 + 1;
    const double pi = 3.14159265358979323846;
    char tols[1024], title[2048], path[PATH_LEN];
    tolerance_text(c, tols, sizeof tols);
    const char *model = strrchr(c->o->model, '/') ? strrchr(c->o->model, '/') + 1 : c->o->model;
    /* the legend below the plot, three entries a row: its rows make the picture taller */
    int entries = 1 + c->n + (c->ntol > 0) + (c->nres > 0) + c->unstable;
    int rows = (entries + 2) / 3, height = 780 + 24 * rows;
    fputs("set encoding utf8\n", f);
    if (c->kind == OUT_SVG)
        fprintf(f, "set terminal svg size 1200,%d dynamic noenhanced font 'Sans,14' "
                "linewidth 1.4 background rgb 'white'\n", height);
    else
        fprintf(f, "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
                "    set terminal pngcairo noenhanced size 1200,%d font 'Sans,12' linewidth 1.4\n"
                "} else {\n"
                "    set terminal png noenhanced size 1200,%d font 'DejaVuSans,11' linewidth 1.4\n"
                "}\n", height, height);
    fputs("set output ", f);
    gp_quoted(f, image);
    fputs("\nset datafile separator ','\nset datafile columnheaders\n"
          "set datafile missing ''\nDATA = ", f);
    snprintf(path, sizeof path, "%s/campbell.csv", dir);
    gp_quoted(f, path);
    fputs("\nRES = ", f);
    snprintf(path, sizeof path, "%s/resonances.csv", dir);
    gp_quoted(f, path);
    snprintf(title, sizeof title, "Campbell diagram: %s\n", model);
    fputs("\nset title ", f);
    gp_text(f, title);
    fputs(" font ',15'\nset label 1 ", f);
    snprintf(title, sizeof title, "modes of the full (gyroscopic, damped) problem, tracked by "
             "shape%s%s", c->ntol ? "; ±2σ bands from first order: " : "", tols);
    gp_text(f, title);
    fprintf(f, " at graph 0.5, graph 1 center offset 0, 4.1 font ',11' tc rgb '#333333'\n"
            "set xlabel 'spin speed Ω (rad/s)'\nset ylabel 'natural frequency (rad/s)'\n"
            "set x2label 'spin speed (rpm)' offset 0, -0.3\n"
            "set y2label 'natural frequency (Hz)'\n"
            "set xrange [%.17g:%.17g]\nset yrange [0:%.17g]\n"
            "set link x2 via x*30/pi inverse x*pi/30\n"
            "set link y2 via y/(2*pi) inverse y*2*pi\n"
            "set xtics nomirror %.17g\nset ytics nomirror %.17g\n"
            "set x2tics %.17g\nset y2tics %.17g\nset format x2 '%%g'\nset format y2 '%%g'\n"
            "set mxtics 2\nset mytics 2\n"
            "set grid xtics ytics mxtics mytics lc rgb '#dcdcdc' lw 0.8, lc rgb '#efefef' lw 0.6\n"
            "set border lw 1.2\n"
            "set key outside below center horizontal Left reverse samplen 2.5 spacing 1.2 "
            "width 2 maxcols 3\n"
            "set style fill transparent solid 0.22 noborder\n"
            "set style textbox opaque noborder margins 1, 1\n"
            "set tmargin 8\nset rmargin 10\nset bmargin %.1f\nset xlabel offset 0, 0.3\n",
            x0, x1, top, nice_step(x1 - x0, 10), nice_step(top, 8),
            nice_step((x1 - x0) * 30 / pi, 8), nice_step(top / (2 * pi), 8), 4.5 + 1.3 * rows);
    write_orders(f, c, x0, x1, top);
    fputs("plot \\\n", f);
    /* bands first (under the curves), one legend entry for them all */
    for (int j = 0; c->ntol > 0 && j < c->n; j++)
        fprintf(f, "  DATA using 'Omega':(column('freq%d') - 2*column('std%d')):"
                "(column('freq%d') + 2*column('std%d')) with filledcurves fc rgb '%s' "
                "notitle, \\\n", j + 1, j + 1, j + 1, j + 1, colour[j % NCOLOUR]);
    /* beyond the palette, the colours again with dashes */
    for (int k = 0; k < c->norders; k++)
        fprintf(f, "  %.17g*x with lines lc rgb '#777777' lw 1.1 dt (8,5) %s, \\\n",
                c->orders[k], k ? "notitle" : "title 'engine orders K×Ω'");
    for (int j = 0; j < c->n; j++)
        fprintf(f, "  DATA using 'Omega':'freq%d' with lines lc rgb '%s' lw 2.2 dt %s "
                "title 'mode %d', \\\n", j + 1, colour[j % NCOLOUR],
                j / NCOLOUR == 0 ? "1" : j / NCOLOUR == 1 ? "(12,4)" : "(3,3)", j + 1);
    if (c->ntol > 0)
        fputs("  NaN with filledcurves fc rgb '#777777' title '±2σ (first order)', \\\n", f);
    if (c->unstable)
        for (int j = 0; j < c->n; j++)
            fprintf(f, "  DATA using 'Omega':(strcol('kind%d') eq 'flutter' || strcol('kind%d') "
                    "eq 'divergence' ? column('freq%d') : NaN) with points pt 2 ps 0.8 "
                    "lc rgb '#cc0000' %s, \\\n", j + 1, j + 1, j + 1,
                    j ? "notitle" : "title 'unstable (flutter, divergence)'");
    /* resonances: a ring, ±2σ of the speed as a horizontal bar, the speed written */
    const char *label = c->ntol ? "column('std') == column('std') ? sprintf('%.4g ± %.2g', "
                                  "column('Omega'), 2*column('std')) : "
                                  "sprintf('%.4g', column('Omega'))"
                                : "sprintf('%.4g', column('Omega'))";
    if (c->nres > 0 && c->ntol > 0)
        fputs("  RES using 'Omega':'freq':(2*column('std')) with xerrorbars pt 0 lw 1.6 "
              "lc rgb 'black' notitle, \\\n", f);
    if (c->nres > 0)
        fprintf(f, "  RES using 'Omega':'freq' with points pt 7 ps 1.7 lc rgb 'white' notitle, \\\n"
                "  RES using 'Omega':'freq' with points pt 6 ps 1.7 lw 2 lc rgb 'black' "
                "title 'resonance (Ω%s, rad/s)', \\\n"
                "  RES using 'Omega':(column('side') == 0 ? column('freq') : NaN):(%s) "
                "with labels offset 0.6, -1.1 left font ',10' tc rgb '#222222' notitle, \\\n",
                c->ntol ? " ± 2σ" : "", label);
    /* (gnuplot 5.4 crashes on labels of which none is defined: only when there are) */
    if (above > 0)
        fprintf(f, "  RES using 'Omega':(column('side') == 1 ? column('freq') : NaN):(%s) "
                "with labels offset 0.6, 1.2 left font ',10' tc rgb '#222222' notitle, \\\n",
                label);
    fputs("  NaN notitle\n", f);
}

/* Run gnuplot on the script (its messages into log); 0 when it succeeded. */
static int run_gnuplot(const char *script, const char *log)
{
    pid_t pid = fork();
    if (pid < 0)
        return cli_error(EXIT_USAGE, "campbell: cannot start gnuplot: %s", strerror(errno));
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0600), in = open("/dev/null", O_RDONLY);
        if (fd >= 0)
            dup2(fd, STDOUT_FILENO), dup2(fd, STDERR_FILENO);
        if (in >= 0)
            dup2(in, STDIN_FILENO);
        execlp("gnuplot", "gnuplot", script, (char *)NULL);
        _exit(127);
    }
    int st = 0;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR)
            return cli_error(EXIT_USAGE, "campbell: gnuplot: %s", strerror(errno));
    return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? 0 : -1;
}

/* Copy a file into f; 0 on success. */
static int copy_into(FILE *f, const char *path)
{
    FILE *in = fopen(path, "rb");
    if (!in)
        return -1;
    char buf[65536];
    size_t got, total = 0;
    while ((got = fread(buf, 1, sizeof buf, in)) > 0) {
        total += got;
        if (fwrite(buf, 1, got, f) != got)
            break;
    }
    int bad = ferror(in) || ferror(f) || total == 0;
    fclose(in);
    return bad ? -1 : 0;
}

/* The last lines of gnuplot's messages, for the error. */
static void show_log(const char *log)
{
    FILE *f = fopen(log, "r");
    if (!f)
        return;
    char line[512];
    int shown = 0;
    while (fgets(line, sizeof line, f) && shown < 20) {
        fprintf(stderr, "  gnuplot: %s", line);
        shown++;
    }
    fclose(f);
}

/* Draw the picture into out from the data in dir. */
static int draw(campbell *c, const char *dir, cli_output *out, double a, double b)
{
    char script[PATH_LEN], image[PATH_LEN], log[PATH_LEN], path[PATH_LEN];
    snprintf(script, sizeof script, "%s/campbell.gp", dir);
    snprintf(image, sizeof image, "%s/campbell.%s", dir, c->kind == OUT_SVG ? "svg" : "png");
    snprintf(log, sizeof log, "%s/gnuplot.log", dir);
    snprintf(path, sizeof path, "%s/resonances.csv", dir);
    FILE *f = fopen(path, "w");
    if (!f)
        return cli_error(EXIT_USAGE, "campbell: cannot write %s: %s", path, strerror(errno));
    int above = place_labels(c, a != b ? fabs(b - a) : 1, frequency_top(c));
    write_resonances(f, c);
    int bad = fclose(f) != 0;
    if (!bad && (f = fopen(script, "w"))) {
        write_script(f, c, dir, image, a, b, above);
        bad = fclose(f) != 0;
    } else {
        bad = 1;
    }
    if (bad)
        return cli_error(EXIT_USAGE, "campbell: cannot write the gnuplot script in %s", dir);
    if (run_gnuplot(script, log)) {
        show_log(log);
        return cli_error(EXIT_USAGE, "campbell: gnuplot failed on %s", script);
    }
    if (copy_into(out->f, image))
        return cli_error(EXIT_USAGE, "campbell: gnuplot wrote no picture (%s)", image);
    return EXIT_OK;
}

/* Remove the temporary folder and what is in it. */
static void remove_dir(const char *dir)
{
    static const char *const names[] = {"campbell.csv", "resonances.csv", "campbell.gp",
                                        "campbell.png", "campbell.svg",   "gnuplot.log"};
    char path[PATH_LEN];
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        unlink(path);
    }
    rmdir(dir);
}

/* ------------------------------------------------------------------ main ---- */

/* The sweep into the output (CSV), or into the folder then drawn (PNG, SVG). */
static int run(campbell *c, double a, double step)
{
    cli_output out;
    int rc = cli_output_open(&out, c->o->output);
    if (rc)
        return rc;
    char dir[DIR_LEN] = "";
    FILE *data = out.f;
    if (c->kind != OUT_CSV) {
        const char *tmp = getenv("TMPDIR");
        tmp = tmp && *tmp && strlen(tmp) < DIR_LEN - 32 ? tmp : "/tmp";
        snprintf(dir, sizeof dir, "%s/spintol-campbell-XXXXXX", tmp);
        char path[PATH_LEN];
        if (!mkdtemp(dir)) {
            cli_output_abort(&out);
            return cli_error(EXIT_USAGE, "campbell: cannot make a temporary folder (%s): %s",
                             dir, strerror(errno));
        }
        snprintf(path, sizeof path, "%s/campbell.csv", dir);
        if (!(data = fopen(path, "w"))) {
            rmdir(dir);
            cli_output_abort(&out);
            return cli_error(EXIT_USAGE, "campbell: cannot write %s: %s", path, strerror(errno));
        }
    }
    sweep(c, data, a, step);
    find_resonances(c);
    rc = c->failed ? EXIT_NUMERIC : EXIT_OK;
    if (c->failed)
        cli_error(0, "%ld of %ld speeds failed (see the status column)", c->failed, c->count);
    if (c->kind != OUT_CSV) {
        int bad = fclose(data) != 0;
        int drawn = bad ? cli_error(EXIT_USAGE, "campbell: cannot write the data in %s", dir)
                        : draw(c, dir, &out, a, a + step * (double)(c->count - 1));
        remove_dir(dir);
        if (drawn) {
            cli_output_abort(&out);
            return drawn;
        }
    }
    if (c->o->output && strcmp(c->o->output, "-"))
        print_resonances(c);
    return cli_output_commit(&out, rc);
}

int cmd_campbell(int argc, char **argv)
{
    cli_opts o;
    campbell c = {0};
    spt_model *m = NULL;
    double a = 0, step = 0, orders[MAX_ORDERS] = {1};
    int rc = cli_parse(argc, argv, OPT_OMEGA | OPT_SET | OPT_TOL | OPT_OUTPUT | OPT_ORDERS,
                       help, &o);
    c.o = &o;
    c.orders = orders;
    c.norders = 1;
    if (!rc)
        rc = cli_range(o.omega, MAX_SPEEDS, &a, &step, &c.count);
    if (!rc && o.order_list)
        rc = parse_orders(o.order_list, orders, &c.norders);
    if (!rc)
        rc = output_kind(o.output, &c.kind);
    if (!rc && c.kind != OUT_CSV && !have_gnuplot())
        rc = cli_error(EXIT_USAGE, "campbell: gnuplot is not on PATH: it draws the picture "
                       "(Debian: apt-get install gnuplot-nox, or make deps); -o FILE.csv "
                       "writes the data without it");
    if (!rc && !(m = cli_load(&o, &rc)))
        goto done;
    if (!rc && !(c.d = cli_data(m, &o, &rc)))
        goto done;
    if (!rc)
        rc = cli_tolerances(m, &o, &c.tol, &c.ntol);
    if (rc)
        goto done;
    c.m = m;
    c.nq = spt_nfree(m);
    c.n = spt_ndof(c.d);
    if ((rc = cli_correlation(m, o.model, c.ntol, c.tol, &c.R)) || (rc = allocate(&c)))
        goto done;
    if (!(c.t = spt_tracker_create(m))) {
        rc = cli_error(EXIT_NOMEM, "out of memory");
        goto done;
    }
    rc = run(&c, a, step);
done:
    release(&c);
    spt_model_free(m);
    cli_opts_free(&o);
    return rc == CLI_HELP_DONE ? EXIT_OK : rc;
}
