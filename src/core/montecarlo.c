/* Monte Carlo, the paper's baseline (DESIGN Sec. 6): each sample draws the parameters
 * and re-solves the equilibrium and the modes.
 *
 * Reproducible for any thread count: sample s uses its own random stream (seed, s),
 * writes its result into slot s, and the moments are reduced in sample order after
 * the parallel loop.  Threads share the read-only model and own their workspace. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "src/core/sampling.h"

void spt_mc_default_options(spt_mc_options *o)
{
    o->samples = 3000;
    o->seed = 1;
    o->threads = 1;
    o->branch_q = NULL;
    o->progress = NULL;
    o->progress_ctx = NULL;
}

/* One sample: the branch continued from branch_q tells whether mode j is past its own
 * critical speed (λ_j < 0 there); the stable equilibrium gives ω_j. */
static int run_sample(spt_data *d, const spt_data *nom, const double *branch_q, int ntol,
                      const spt_tolerance *tol, const double *F, uint64_t seed, long s,
                      double *xi, double *z, double *omega, unsigned char *crossed)
{
    int n = d->n;
    sampling_rng rng = sampling_stream(seed, (uint64_t)s);
    for (int i = 0; i < ntol; i++)
        xi[i] = sampling_normal(&rng);
    memcpy(d->param, nom->param, (size_t)d->m->nparam * sizeof *d->param);
    sampling_apply(d, nom->param, ntol, tol, F, xi, z);
    memcpy(d->q, branch_q, (size_t)n * sizeof *d->q);

    spt_solve_options plain, stable;
    spt_solve_default_options(&stable);
    /* the nominal model was checked for a steady state; Ĉ is not in the statistics */
    stable.check_steady = stable.gyro = 0;
    plain = stable;
    plain.stable_branch = 0;
    int status = spt_equilibrium(d, &plain);
    int any = 0;
    for (int j = 0; j < n; j++) {
        crossed[j] = status == SPT_OK && d->lambda[j] < 0;
        any |= crossed[j];
    }
    /* the part's own stable equilibrium, from the nominal one unless the branch
     * solution already is it */
    if (status != SPT_OK || any || d->n_unstable > 0 || branch_q != nom->q) {
        memcpy(d->q, nom->q, (size_t)n * sizeof *d->q);
        status = spt_equilibrium(d, &stable);
    }
    if (status == SPT_OK)
        memcpy(omega, d->omega, (size_t)n * sizeof *omega);
    return status;
}

static int first_failure(const int *stat, long N)
{
    for (long s = 0; s < N; s++)
        if (stat[s] != SPT_OK)
            return stat[s];
    return SPT_OK;
}

int spt_monte_carlo(const spt_data *nom, int ntol, const spt_tolerance *tol, const double *R,
                    const spt_mc_options *opts, double *mean, double *std, double *se_std,
                    double *crossed, long *failed)
{
    if (!nom)
        return SPT_EINVAL;
    int status = statistics_check(nom, ntol, tol, R);
    if (status)
        return status;
    spt_mc_options o;
    if (opts)
        o = *opts;
    else
        spt_mc_default_options(&o);
    if (o.samples < 2 || o.threads < 0 || o.threads > SPT_MAX_THREADS)
        return data_fail((spt_data *)nom, SPT_EINVAL,
                         "Monte Carlo: need at least 2 samples and 0 <= threads <= %d",
                         SPT_MAX_THREADS);
    const spt_model *m = nom->m;
    int n = nom->n;
    long N = o.samples;
    /* the results of every sample are kept (samples x n doubles): a count whose bytes
     * wrap around size_t would be a heap overflow */
    if ((double)N * ((double)n * sizeof(double) + sizeof(int) + n) > (double)SIZE_MAX / 2)
        return data_fail((spt_data *)nom, SPT_EINVAL,
                         "Monte Carlo: %ld samples of %d modes cannot be held in memory", N,
                         n);
    double *F = malloc(((size_t)ntol * ntol + 1) * sizeof *F);
    double *w = malloc((size_t)N * n * sizeof *w);
    unsigned char *cross = malloc((size_t)N * n);
    int *stat = malloc((size_t)N * sizeof *stat);
    if (!F || !w || !cross || !stat) {
        status = data_fail((spt_data *)nom, SPT_ENOMEM, "Monte Carlo: out of memory for the "
                           "results of %ld samples", N);
        goto done;
    }
    if ((status = sampling_factor(ntol, R, F))) {
        data_fail((spt_data *)nom, status, "Monte Carlo: the correlation matrix is not "
                                           "positive semi-definite");
        goto done;
    }

    long done_count = 0;
    int threads = o.threads;
#ifdef _OPENMP
    if (threads <= 0)
        threads = omp_get_max_threads();
#else
    threads = 1;
#endif
    if (threads > N) /* idle threads would only hold workspaces */
        threads = (int)N;
    int alloc_failed = 0;
#pragma omp parallel num_threads(threads)
    {
        spt_data *d = spt_data_create(m);
        double *xi = malloc(2 * ((size_t)ntol + 1) * sizeof *xi);
        if (!d || !xi) {
#pragma omp atomic write
            alloc_failed = 1;
        }
#pragma omp for schedule(dynamic, 8)
        for (long s = 0; s < N; s++) {
            if (!d || !xi) {
                stat[s] = SPT_ENOMEM;
                continue;
            }
            stat[s] = run_sample(d, nom, o.branch_q ? o.branch_q : nom->q, ntol, tol, F,
                                 o.seed, s, xi, xi + ntol + 1,
                                 &w[(size_t)n * s], &cross[(size_t)n * s]);
            long now;
#pragma omp atomic capture
            now = ++done_count;
            int master = 1;
#ifdef _OPENMP
            master = omp_get_thread_num() == 0;
#endif
            if (o.progress && master && (now % 16 == 0 || now == N))
                o.progress(o.progress_ctx, now, N);
        }
        spt_data_free(d);
        free(xi);
    }
    if (alloc_failed) {
        status = data_fail((spt_data *)nom, SPT_ENOMEM, "Monte Carlo: out of memory");
        goto done;
    }

    /* moments, in sample order */
    long good = 0;
    for (long s = 0; s < N; s++)
        good += stat[s] == SPT_OK;
    if (failed)
        *failed = N - good;
    if (good < 2) {
        status = data_fail((spt_data *)nom, SPT_ENOCONV,
                           "Monte Carlo: %ld of %ld samples failed to solve (first: %s)",
                           N - good, N, spt_strerror(first_failure(stat, N)));
        goto done;
    }
    for (int j = 0; j < n; j++) {
        double sum = 0, c = 0;
        for (long s = 0; s < N; s++)
            if (stat[s] == SPT_OK) {
                sum += w[(size_t)n * s + j];
                c += cross[(size_t)n * s + j];
            }
        double mu = sum / good, m2 = 0, m4 = 0;
        for (long s = 0; s < N; s++)
            if (stat[s] == SPT_OK) {
                double e = w[(size_t)n * s + j] - mu;
                m2 += e * e;
                m4 += e * e * e * e;
            }
        double var = m2 / (good - 1);
        m4 /= good;
        /* Var(s²) ≈ (μ₄ - (N-3)/(N-1) σ⁴) / N, and se(s) = se(s²) / (2s) */
        double v4 = (m4 - (double)(good - 3) / (good - 1) * var * var) / good;
        double sd = sqrt(var);
        if (mean)
            mean[j] = mu;
        if (std)
            std[j] = sd;
        if (se_std)
            se_std[j] = sd > 0 ? sqrt(fmax(v4, 0)) / (2 * sd) : 0;
        if (crossed)
            crossed[j] = c / good;
    }
done:
    free(F);
    free(w);
    free(cross);
    free(stat);
    return status;
}
