/* make bench: the cost of spintol's stages (issue: core engine, performance).
 *
 *   bench_spintol residual TYPE N COUNT   COUNT residual evaluations in TYPE (real,
 *                                         dual, hdual) on a chain of N bodies (N = 0:
 *                                         the paper's double pendulum); run under
 *                                         callgrind, bench_residual_* is what counts
 *   bench_spintol point N                 time of one warm-started point (equilibrium
 *                                         + modes) and of the sensitivities of all
 *                                         modes for one design variable
 *   bench_spintol full N [damped]         the full problem's point (equilibrium +
 *                                         spt_full_modes) against the undamped one, and
 *                                         the full sensitivities of all modes for one
 *                                         design variable (damped: the double pendulum
 *                                         with joint dampers, so that Ĉ ≠ 0)
 *   bench_spintol point -1, full -1       the same for the Porter governor (closed
 *                                         loops, at 20 rad/s)
 *   bench_spintol scale N [W]             the stages of one warm point of the chain of
 *                                         N, each timed alone (the scaling table)
 *   bench_spintol once N                  one warm-started point of the chain of N (N = 0:
 *                                         the double pendulum) at 3 rad/s, for callgrind
 *                                         (--toggle-collect=bench_once_*): the equilibrium
 *                                         (Newton, M̂ K̂ Ĉ, undamped modes), the
 *                                         undamped sensitivities of all modes for a length,
 *                                         and the full modes with their sensitivities
 *   bench_spintol mc-sample SAMPLES       SAMPLES Monte-Carlo samples of the double
 *                                         pendulum (examples/double_pendulum.yaml) at each
 *                                         of 13 speeds 0..6 rad/s, for callgrind
 *                                         (--toggle-collect=bench_mc_sample): parameters,
 *                                         spt_equilibrium from the nominal q as
 *                                         src/stats/montecarlo.c does, the modes
 *   bench_spintol mc-library SAMPLES      the same through spt_monte_carlo (what the
 *                                         command runs; --toggle-collect=bench_mc_library)
 *   bench_spintol skew N                  the skew-symmetric eigensolver (src/base/skew.c,
 *                                         what the full problem runs without dampers) on a
 *                                         random N x N skew matrix, for callgrind
 *                                         (--toggle-collect=bench_skew_eigen); prints N and
 *                                         the sum of the σ
 *   bench_spintol matrices N COUNT        COUNT formations of K̂ and of Ĉ at the
 *                                         equilibrium of the chain of N (N = 0: the
 *                                         double pendulum) at 3 rad/s, for callgrind
 *                                         (--toggle-collect=bench_stiffness, bench_gyro)
 *   bench_spintol paper MODEL P SAMPLES   the paper's sweep (0-6 rad/s, 601 speeds,
 *                                         P ±3 %): first order vs Monte Carlo on 1 and
 *                                         2 threads vs quadrature, times and errors
 *                                         against the quadrature reference
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "spintol.h"
#include "src/base/skew.h"
#include "src/solve/data.h"
#include "tests/fixtures.h"

/* The models are the test suite's fixtures (tests/fixtures.c); one that cannot be
 * built ends the run. */
void fx_fail(const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "bench: fixture %s:%d: ", file, line);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    exit(1);
}

/* N = 0: the paper's double pendulum (two bars about y, no springs); N = -1: the Porter
 * governor (5 joints, two closed loops); otherwise a chain of N sprung links, axes
 * alternating between y and x so that it is not planar. */
static spt_model *chain(int N)
{
    return N < 0 ? fx_porter(1, 4, 0.3) : N ? fx_chain(N) : fx_paper_pendulum(2);
}

/* The loops callgrind counts (--toggle-collect=bench_residual_*). */
__attribute__((noinline)) void bench_residual_real(spt_data *d, long count)
{
    for (long i = 0; i < count; i++) {
        spti_mech_load_real(d->m, &d->pr, d->q, d->pres_value, &d->sr);
        spti_mech_inverse_real(d->m, &d->pr, d->sr.q, d->sr.qd, d->sr.qdd, 0, d->sr.fr, d->sr.tau);
    }
}

__attribute__((noinline)) void bench_residual_dual(spt_data *d, long count)
{
    for (long i = 0; i < count; i++) {
        spti_mech_load_dual(d->m, &d->pd, d->q, d->pres_value, &d->sd);
        d->sd.q[1].d = 1;
        spti_mech_inverse_dual(d->m, &d->pd, d->sd.q, d->sd.qd, d->sd.qdd, 0, d->sd.fr, d->sd.tau);
    }
}

__attribute__((noinline)) void bench_residual_hdual(spt_data *d, long count)
{
    for (long i = 0; i < count; i++) {
        spti_mech_load_hdual(d->m, &d->ph_seed, d->q, d->pres_value, &d->sh);
        d->sh.q[1].e1 = 1;
        d->sh.q[1].e2 = 1;
        spti_mech_inverse_hdual(d->m, &d->ph_seed, d->sh.q, d->sh.qd, d->sh.qdd, 0, d->sh.fr,
                           d->sh.tau);
    }
}

/* The formations of K̂ and Ĉ callgrind counts in `matrices`. */
__attribute__((noinline)) void bench_stiffness(spt_data *d, long count)
{
    for (long i = 0; i < count; i++)
        spti_eval_stiffness(d, d->q, d->F, d->K);
}

__attribute__((noinline)) void bench_gyro(spt_data *d, long count)
{
    for (long i = 0; i < count; i++)
        spti_eval_gyro(d, d->q, d->C);
}

/* One warm point and its sensitivities, what callgrind counts in `once`. */
__attribute__((noinline)) void bench_once_point(spt_data *d)
{
    if (spt_equilibrium(d, NULL)) {
        fprintf(stderr, "bench: %s\n", spt_data_error(d));
        exit(1);
    }
}

__attribute__((noinline)) void bench_once_sens(spt_data *d, int p, double *domega)
{
    if (spt_sensitivity(d, 1, &p, NULL, NULL, domega)) {
        fprintf(stderr, "bench: %s\n", spt_data_error(d));
        exit(1);
    }
}

/* The default problem's rest of the point: the full modes and their sensitivities for
 * one length (into three n-vectors of out). */
__attribute__((noinline)) void bench_once_full(spt_data *d, int p, double *out)
{
    int n = spt_nfree(spt_data_model(d));
    int status = spt_full_modes(d);
    if (!status)
        status = spt_full_sensitivity(d, 1, &p, NULL, out, out + n, out + 2 * n);
    if (status && status != SPT_EDEFECTIVE) {
        fprintf(stderr, "bench: %s\n", spt_data_error(d));
        exit(1);
    }
}

/* One Monte-Carlo sample as run_sample (src/stats/montecarlo.c) solves it: the drawn
 * parameters, the branch continued from the nominal q (check_steady and Ĉ off), and the
 * part's stable equilibrium from the nominal q when that one is not it; the modes come
 * with the equilibrium.  Returns the status. */
__attribute__((noinline)) int bench_mc_sample(spt_data *d, const spt_data *nom, int ntol,
                                              const int *param, const double *value)
{
    memcpy(d->param, nom->param, (size_t)d->m->nparam * sizeof *d->param);
    for (int i = 0; i < ntol; i++)
        d->param[param[i]] = value[i];
    memcpy(d->q, nom->q, (size_t)d->n * sizeof *d->q);
    spt_solve_options plain, stable;
    spt_solve_default_options(&stable);
    stable.check_steady = 0;
    stable.gyro = 0;
    plain = stable;
    plain.stable_branch = 0;
    int status = spt_equilibrium(d, &plain), any = 0;
    for (int j = 0; j < d->nd; j++)
        any |= status == SPT_OK && d->lambda[j] < 0;
    if (status != SPT_OK || any || d->n_unstable > 0) {
        memcpy(d->q, nom->q, (size_t)d->n * sizeof *d->q);
        status = spt_equilibrium(d, &stable);
    }
    return status;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void check(int status, spt_data *d)
{
    if (status) {
        fprintf(stderr, "bench: %s\n", spt_data_error(d));
        exit(1);
    }
}

static void check_stats(int status, const spt_stats *w)
{
    if (status) {
        fprintf(stderr, "bench: %s\n", spt_stats_error(w)->text);
        exit(1);
    }
}

/* Largest |x - ref| over the speeds, away from the critical speeds and near them. */
typedef struct {
    double far, near;
} errors;

static void track(errors *e, double x, double ref, int near)
{
    double d = fabs(x - ref);
    if (near)
        e->near = fmax(e->near, d);
    else
        e->far = fmax(e->far, d);
}

static int paper(const char *path, const char *param, long samples)
{
    spt_error err;
    spt_model *m = spt_load_model(path, &err);
    if (!m) {
        fprintf(stderr, "bench: %s:%d:%d: %s\n", err.source, err.line, err.column, err.text);
        return 1;
    }
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_quad_options qo;
    spt_quad_default_options(&qo);
    qo.nodes = 20;
    int n = spt_nfree(m), p = spt_param_index(m, param);
    spt_tolerance t = {.param = p, .tol = 0.03, .relative = 1, .dist = SPT_DIST_NORMAL};
    enum { SPEEDS = 601 };
    double *fo = malloc(2 * (size_t)n * SPEEDS * sizeof *fo), *mc1 = malloc(2 * (size_t)n * SPEEDS * sizeof *mc1);
    double *mc2 = malloc(2 * (size_t)n * SPEEDS * sizeof *mc2), *qd = malloc(2 * (size_t)n * SPEEDS * sizeof *qd);
    double *dl = malloc((size_t)n * sizeof *dl);
    int *conv = calloc(SPEEDS, sizeof *conv);
    double one = 1;
    spt_critical crit[16];
    int ncrit = 0;
    check(spt_critical_speeds(d, 0, 6, 1, &one, 0, NULL, NULL, crit, 16, &ncrit), d);
    double t_fo = 0, t_mc1 = 0, t_mc2 = 0, t_q = 0;
    long solves = 0;
    /* four passes over the sweep, each continuing from the previous speed; the
     * millisecond-long first-order pass is repeated and its fastest run counts */
    for (int pass = 0; pass < 4; pass++) {
        double best = HUGE_VAL;
        for (int rep = 0; rep < (pass == 0 ? 20 : 1); rep++) {
            spt_reset_q(d);
            double t0 = now();
            for (int k = 0; k < SPEEDS; k++) {
                double *out = pass == 0 ? fo : pass == 1 ? mc1 : pass == 2 ? mc2 : qd;
                double *mean = out + 2 * (size_t)n * k, *std = mean + n;
                spt_set_omega(d, 0.01 * k);
                check(spt_equilibrium(d, NULL), d);
                if (pass == 0) {
                    check(spt_sensitivity(d, 1, &p, NULL, dl, NULL), d);
                    check(spt_first_order_stats(d, 1, &t, NULL, dl, mean, std, NULL, NULL,
                                                NULL, NULL),
                          d);
                } else if (pass < 3) {
                    spt_mc_options o;
                    spt_mc_default_options(&o);
                    o.samples = samples;
                    o.threads = pass;
                    check_stats(spt_monte_carlo(w, d, 1, &t, NULL, &o, mean, std, NULL, NULL, NULL, NULL), w);
                } else {
                    long ns = 0;
                    check_stats(spt_quadrature(w, d, 1, &t, NULL, &qo, mean, std, &conv[k], &ns), w);
                    solves += ns;
                }
            }
            best = fmin(best, now() - t0);
        }
        *(pass == 0 ? &t_fo : pass == 1 ? &t_mc1 : pass == 2 ? &t_mc2 : &t_q) = best;
    }
    int identical = memcmp(mc1, mc2, 2 * (size_t)n * SPEEDS * sizeof *mc1) == 0;
    errors e[2][2][8] = {{{{0}}}}; /* [fo|mc][mean|std][mode] */
    for (int k = 0; k < SPEEDS; k++) {
        double W = 0.01 * k;
        int near = 0;
        for (int c = 0; c < ncrit && c < 16; c++)
            near |= fabs(W - crit[c].omega) <= 0.1;
        for (int j = 0; j < n && j < 8; j++)
            for (int s = 0; s < 2; s++) {
                size_t at = 2 * (size_t)n * k + (size_t)s * n + j;
                track(&e[0][s][j], fo[at], qd[at], near);
                track(&e[1][s][j], mc1[at], qd[at], near);
            }
    }
    printf("%s, design variable %s +-3 %% (normal), 601 speeds 0..6 rad/s, critical speeds:", path, param);
    for (int c = 0; c < ncrit && c < 16; c++)
        printf(" %.4f", crit[c].omega);
    printf("\n  first order (fastest of 20) %9.4f s\n", t_fo);
    printf("  Monte Carlo %5ld, 1 thread %10.4f s   ratio to first order %8.0f\n", samples, t_mc1, t_mc1 / t_fo);
    printf("  Monte Carlo %5ld, 2 threads%10.4f s   speed-up %.2f, output identical: %s\n", samples, t_mc2, t_mc1 / t_mc2, identical ? "yes" : "NO");
    printf("  quadrature (20 nodes)      %10.4f s   %ld solves\n", t_q, solves);
    printf("  largest error against quadrature: |x - quad| away from / within 0.1 rad/s of a critical speed\n");
    for (int j = 0; j < n && j < 8; j++)
        printf("    mode %d  mean: first order %.2e / %.2e, MC %.2e / %.2e;  std: first order %.2e / %.2e, MC %.2e / %.2e\n",
               j + 1, e[0][0][j].far, e[0][0][j].near, e[1][0][j].far, e[1][0][j].near,
               e[0][1][j].far, e[0][1][j].near, e[1][1][j].far, e[1][1][j].near);
    free(fo), free(mc1), free(mc2), free(qd), free(dl), free(conv);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
    return 0;
}

/* The paper's double pendulum with a damper on each joint: its Ĉ is not 0, so the full
 * problem goes through dgeev (the plain one has Ĉ = 0 and costs nothing more). */
static spt_model *damped_double_pendulum(void)
{
    static const char text[] =
        "parameters: {m: 3, L: 1, c: 0.7}\n"
        "bodies:\n"
        "  - name: shaft\n"
        "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
        "  - name: bar1\n"
        "    joint: {name: theta1, parent: shaft, axis: [0, 1, 0], damping: c}\n"
        "    rod: {mass: m, length: L, direction: [0, 0, -1]}\n"
        "  - name: bar2\n"
        "    joint: {name: theta2, parent: bar1, at: [0, 0, -L], axis: [0, 1, 0], damping: c}\n"
        "    rod: {mass: m, length: L, direction: [0, 0, -1]}\n";
    spt_error err;
    spt_model *m = spt_load_model_text(text, sizeof text - 1, "damped double pendulum", &err);
    if (!m) {
        fprintf(stderr, "bench: %s\n", err.text);
        exit(1);
    }
    return m;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *t, int count)
{
    qsort(t, (size_t)count, sizeof *t, by_value);
    return count % 2 ? t[count / 2] : 0.5 * (t[count / 2 - 1] + t[count / 2]);
}

/* Warm-started points as in `point`, each timed in its stages: the equilibrium (the
 * undamped point: Newton, M̂ K̂ Ĉ, the undamped modes), spt_full_modes, then the full
 * and the undamped sensitivities of all modes for one length; medians over the reps. */
static int full_point(int N, int damped)
{
    spt_model *m = damped ? damped_double_pendulum() : chain(N);
    spt_data *d = spt_data_create(m);
    int iL = spt_param_index(m, N < 0 ? "l" : "L"); /* a length */
    if (iL < 0)
        iL = spt_param_index(m, "L1");
    int n = spt_nfree(m);
    double *out = malloc(4 * (size_t)n * sizeof *out);
    double W = N < 0 ? 20.0 : 3.0;
    spt_set_omega(d, W);
    check(spt_equilibrium(d, NULL), d);
    enum { MAXREP = 20000 };
    double *t = malloc(4 * (size_t)MAXREP * sizeof *t);
    int reps = 0;
    double t0 = now();
    while (reps < MAXREP && (now() - t0 < 1.0 || reps < 5)) {
        spt_set_omega(d, W + (reps % 2 ? 1e-3 : 0));
        double a = now();
        check(spt_equilibrium(d, NULL), d);
        double b = now();
        check(spt_full_modes(d), d);
        double c = now();
        int status = spt_full_sensitivity(d, 1, &iL, NULL, out, out + n, out + 2 * n);
        check(status == SPT_EDEFECTIVE ? SPT_OK : status, d);
        double e = now();
        check(spt_sensitivity(d, 1, &iL, NULL, NULL, out + 3 * n), d);
        double f = now();
        t[reps] = b - a, t[MAXREP + reps] = c - b;
        t[2 * MAXREP + reps] = e - c, t[3 * MAXREP + reps] = f - e;
        reps++;
    }
    double point = median(t, reps), modes = median(t + MAXREP, reps);
    double sens = median(t + 2 * MAXREP, reps), usens = median(t + 3 * MAXREP, reps);
    printf("%d %d %.6g %.6g %.6g %.6g %.6g %d %.3g\n", N, n, point, modes, sens, usens,
           spt_gyro_ratio(d), reps, spt_full_freq(d)[0]);
    free(t);
    free(out);
    spt_data_free(d);
    spt_model_free(m);
    return 0;
}

/* The median time of `reps` calls of one stage (at least 3, until 0.3 s). */
#define STAGE(out, call)                                                                   \
    do {                                                                                   \
        double t_[200];                                                                    \
        int r_ = 0;                                                                        \
        double s_ = now();                                                                 \
        while (r_ < 200 && (r_ < 3 || now() - s_ < 0.3)) {                                 \
            double a_ = now();                                                             \
            call;                                                                          \
            t_[r_++] = now() - a_;                                                         \
        }                                                                                  \
        (out) = median(t_, r_);                                                            \
    } while (0)

/* The stages of one warm point of the chain of N (at W rad/s, the default problem):
 * K̂, M̂, Ĉ, the undamped eigen-solve, the full one, the sensitivities of all modes for
 * one length (undamped and full), and the whole point (equilibrium + full modes + full
 * sensitivities), each a median of repeated calls at the same state. */
static int scale(int N, double W)
{
    spt_model *m = fx_chain(N);
    spt_data *d = spt_data_create(m);
    int n = spt_nfree(m), iL = spt_param_index(m, "L");
    double *out = malloc(4 * (size_t)n * sizeof *out);
    spt_set_omega(d, W);
    check(spt_equilibrium(d, NULL), d);
    check(spt_full_modes(d), d);
    double tK, tM, tC, tE, tF, tS, tU, tP;
    STAGE(tK, spti_eval_stiffness(d, d->q, d->F, d->K));
    STAGE(tM, spti_eval_mass(d, d->q, d->M));
    STAGE(tC, spti_eval_gyro(d, d->q, d->C));
    check(spt_equilibrium(d, NULL), d); /* the matrices of the linearization again */
    STAGE(tE, check(spti_modes_solve(d, d->K, d->M, d->opts.stability_tol), d));
    STAGE(tF, check(spt_full_modes(d), d));
    STAGE(tS, check(spt_full_sensitivity(d, 1, &iL, NULL, out, out + n, out + 2 * n), d));
    STAGE(tU, check(spt_sensitivity(d, 1, &iL, NULL, NULL, out), d));
    int reps = 0;
    STAGE(tP, {
        spt_set_omega(d, W + (reps++ % 2 ? 1e-3 : 0));
        check(spt_equilibrium(d, NULL), d);
        check(spt_full_modes(d), d);
        check(spt_full_sensitivity(d, 1, &iL, NULL, out, out + n, out + 2 * n), d);
    });
    printf("%d %d %.4g %.4g %.4g %.4g %.4g %.4g %.4g %.4g\n", N, n, tK, tM, tC, tE, tF, tS,
           tU, tP);
    free(out);
    spt_data_free(d);
    spt_model_free(m);
    return 0;
}

/* `once`: a solve at 3 rad/s, then the counted warm point at 3.001 rad/s (a small step
 * from the previous solution, as in `point`); prints the iterations and ω₁. */
static int once(int N)
{
    spt_model *m = chain(N);
    spt_data *d = spt_data_create(m);
    int iL = spt_param_index(m, N ? "L" : "L1");
    double *dw = malloc(3 * (size_t)spt_nfree(m) * sizeof *dw);
    spt_set_omega(d, 3.0);
    check(spt_equilibrium(d, NULL), d);
    spt_set_omega(d, 3.001);
    bench_once_point(d);
    bench_once_sens(d, iL, dw);
    bench_once_full(d, iL, dw);
    printf("%d %d %d %.17g %.17g\n", N, spt_nfree(m), spt_iterations(d), spt_omega_n(d)[0],
           dw[0]);
    free(dw);
    spt_data_free(d);
    spt_model_free(m);
    return 0;
}

/* What callgrind counts in `skew`. */
__attribute__((noinline)) int bench_skew_eigen(int N, double *A, double *sigma, double *Z,
                                               double *UV, double *scratch)
{
    return spti_skew_eigen(N, A, sigma, Z, UV, scratch);
}

/* `skew`: a random skew matrix (entries uniform in (-1/2, 1/2), a fixed sequence). */
static int skew(int N)
{
    if (N < 2 || N % 2) {
        fprintf(stderr, "bench: skew N needs an even N >= 2\n");
        return 1;
    }
    size_t NN = (size_t)N * N;
    double *A = malloc(NN * sizeof *A), *Z = malloc(NN * sizeof *Z);
    double *UV = malloc(NN / 2 * sizeof *UV), *sigma = malloc((size_t)N / 2 * sizeof *sigma);
    double *scratch = malloc((size_t)spti_skew_scratch(N) * sizeof *scratch);
    unsigned long long x = 88172645463325252ull; /* xorshift64 */
    for (int j = 0; j < N; j++) {
        A[j + (size_t)N * j] = 0;
        for (int i = j + 1; i < N; i++) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            double a = (double)(x >> 11) / 9007199254740992.0 - 0.5;
            A[i + (size_t)N * j] = a, A[j + (size_t)N * i] = -a;
        }
    }
    int info = bench_skew_eigen(N, A, sigma, Z, UV, scratch);
    double sum = 0;
    for (int k = 0; k < N / 2; k++)
        sum += sigma[k];
    printf("%d %d %.17g\n", N, info, sum);
    free(A), free(Z), free(UV), free(sigma), free(scratch);
    return info != 0;
}

/* A model file of the project, or NULL with the loader's message on stderr. */
static spt_model *load_example(const char *path)
{
    spt_error err;
    spt_model *m = spt_load_model(path, &err);
    if (!m)
        fprintf(stderr, "bench: %s:%d:%d: %s\n", err.source, err.line, err.column, err.text);
    return m;
}

/* `mc-sample`: at each of 13 speeds 0, 0.5, .., 6 rad/s the nominal equilibrium
 * (continued from the previous speed, not counted), then `samples` counted samples of
 * the tolerances L1 ±3 % (normal) and L2 ±0.03 (uniform) of examples/double_pendulum.yaml,
 * drawn from a fixed sequence; prints the samples solved and a checksum of ω. */
static int mc_sample(long samples)
{
    spt_model *m = load_example("examples/double_pendulum.yaml");
    if (!m)
        return 1;
    spt_data *nom = spt_data_create(m), *d = spt_data_create(m);
    int param[2] = {spt_param_index(m, "L1"), spt_param_index(m, "L2")};
    unsigned long long x = 88172645463325252ull; /* xorshift64: the same draws every run */
    long ok = 0, iterations = 0;
    double sum = 0;
    for (int k = 0; k <= 12; k++) {
        spt_set_omega(nom, 0.5 * k);
        check(spt_equilibrium(nom, NULL), nom);
        for (long s = 0; s < samples; s++) {
            double u[2];
            for (int i = 0; i < 2; i++) {
                x ^= x << 13, x ^= x >> 7, x ^= x << 17;
                u[i] = (double)(x >> 11) / 9007199254740992.0;
            }
            /* the sum of two uniforms: a bell-shaped draw in (-1, 1), scaled to ±3 σ */
            double value[2] = {spt_get_param(nom, param[0]) * (1 + 0.03 * (u[0] + u[1] - 1)),
                               spt_get_param(nom, param[1]) + 0.03 * (2 * u[1] - 1)};
            if (bench_mc_sample(d, nom, 2, param, value) == SPT_OK) {
                ok++;
                iterations += spt_iterations(d);
                sum += spt_omega_n(d)[0] + spt_omega_n(d)[1];
            }
        }
    }
    printf("%ld of %ld samples solved, %ld Newton iterations (of the last solve), sum of omega "
           "%.17g\n", ok, 13 * samples, iterations, sum);
    spt_data_free(d);
    spt_data_free(nom);
    spt_model_free(m);
    return 0;
}

/* The library's Monte Carlo as the command runs it (spt_monte_carlo, one thread): the
 * double pendulum's tolerances, `samples` samples at each of 13 speeds 0..6 rad/s, the
 * nominal solved first (not counted: bench_mc_library is); prints the std of mode 1. */
__attribute__((noinline)) int bench_mc_library(spt_stats *w, const spt_data *nom, int ntol,
                                               const spt_tolerance *tol,
                                               const spt_mc_options *o, double *mean,
                                               double *std)
{
    double se[2], crossed[2];
    long lost, failed;
    return spt_monte_carlo(w, nom, ntol, tol, NULL, o, mean, std, se, crossed, &lost, &failed);
}

static int mc_library(long samples)
{
    spt_model *m = load_example("examples/double_pendulum.yaml");
    if (!m)
        return 1;
    spt_data *nom = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    int ntol = spt_ntolerance(m);
    spt_tolerance tol[8];
    for (int i = 0; i < ntol && i < 8; i++)
        tol[i] = *spt_tolerance_at(m, i);
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = samples;
    o.threads = 1;
    double sum = 0;
    for (int k = 0; k <= 12; k++) {
        double mean[2], std[2];
        spt_set_omega(nom, 0.5 * k);
        check(spt_equilibrium(nom, NULL), nom);
        check_stats(bench_mc_library(w, nom, ntol, tol, &o, mean, std), w);
        sum += std[0];
    }
    printf("13 speeds x %ld samples, sum of std1 %.17g\n", samples, sum);
    spt_stats_free(w);
    spt_data_free(nom);
    spt_model_free(m);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 3 && strcmp(argv[1], "mc-library") == 0)
        return mc_library(atol(argv[2]));
    if (argc >= 3 && strcmp(argv[1], "scale") == 0)
        return scale(atoi(argv[2]), argc >= 4 ? atof(argv[3]) : 3.0);
    if (argc >= 3 && strcmp(argv[1], "full") == 0)
        return full_point(atoi(argv[2]), argc >= 4 && strcmp(argv[3], "damped") == 0);
    if (argc >= 5 && strcmp(argv[1], "paper") == 0)
        return paper(argv[2], argv[3], atol(argv[4]));
    if (argc >= 5 && strcmp(argv[1], "residual") == 0) {
        spt_model *m = chain(atoi(argv[3]));
        spt_data *d = spt_data_create(m);
        spt_set_omega(d, 2.0);
        for (int i = 0; i < spt_nfree(m); i++)
            spt_q(d)[i] = 0.1 + 0.01 * i;
        spti_data_prepare(d);
        spti_tape_hdual(m, m->nnodes, d->param_h, d->ph_seed.tape); /* constant hyper-duals */
        spti_mech_geometry_hdual(m, &d->ph_seed);
        long count = atol(argv[4]);
        if (strcmp(argv[2], "real") == 0)
            bench_residual_real(d, count);
        else if (strcmp(argv[2], "dual") == 0)
            bench_residual_dual(d, count);
        else
            bench_residual_hdual(d, count);
        spt_data_free(d);
        spt_model_free(m);
        return 0;
    }
    if (argc >= 4 && strcmp(argv[1], "matrices") == 0) {
        int N = atoi(argv[2]);
        spt_model *m = chain(N);
        spt_data *d = spt_data_create(m);
        spt_set_omega(d, 3.0);
        check(spt_equilibrium(d, NULL), d);
        long count = atol(argv[3]);
        bench_stiffness(d, count);
        bench_gyro(d, count);
        spt_data_free(d);
        spt_model_free(m);
        return 0;
    }
    if (argc >= 3 && strcmp(argv[1], "once") == 0)
        return once(atoi(argv[2]));
    if (argc >= 3 && strcmp(argv[1], "skew") == 0)
        return skew(atoi(argv[2]));
    if (argc >= 3 && strcmp(argv[1], "mc-sample") == 0)
        return mc_sample(atol(argv[2]));
    if (argc >= 3 && strcmp(argv[1], "point") == 0) {
        int N = atoi(argv[2]);
        spt_model *m = chain(N);
        spt_data *d = spt_data_create(m);
        int iL = spt_param_index(m, N < 0 ? "l" : N ? "L" : "L1"); /* a length */
        int n = spt_nfree(m);
        double *dw = malloc((size_t)n * sizeof *dw);
        double W = N < 0 ? 20.0 : 3.0;
        spt_set_omega(d, W);
        check(spt_equilibrium(d, NULL), d);
        /* warm-started points: a small speed step from the previous solution */
        long reps = 0;
        double t0 = now(), t_point = 0, t_sens = 0;
        while (now() - t0 < 0.5 || reps < 3) {
            spt_set_omega(d, W + (reps % 2 ? 1e-3 : 0));
            double a = now();
            check(spt_equilibrium(d, NULL), d);
            double b = now();
            check(spt_sensitivity(d, 1, &iL, NULL, NULL, dw), d);
            double c = now();
            t_point += b - a;
            t_sens += c - b;
            reps++;
        }
        printf("%d %d %.6g %.6g %.6g %d\n", N, n, t_point / reps, t_sens / reps,
               (t_point + t_sens) / reps, spt_iterations(d));
        free(dw);
        spt_data_free(d);
        spt_model_free(m);
        return 0;
    }
    fprintf(stderr, "usage: bench_spintol residual real|dual|hdual N COUNT | point N | "
                    "full N [damped] | scale N [W] | once N | skew N | matrices N COUNT | "
                    "mc-sample SAMPLES | mc-library SAMPLES | "
                    "paper MODEL P SAMPLES\n");
    return 1;
}
