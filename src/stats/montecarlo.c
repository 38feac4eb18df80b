/* Monte Carlo, the paper's baseline (DESIGN Sec. 6): each sample draws the parameters
 * and re-solves the equilibrium and the modes.
 *
 * Reproducible for any thread count: sample s uses its own random stream (seed, s),
 * writes its result into slot s, and the moments are reduced in sample order after
 * the parallel loop.  Threads share the read-only model and own their workspace. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "src/stats/stats.h"

void spt_mc_default_options(spt_mc_options *o)
{
    o->samples = 3000;
    o->seed = 1;
    o->threads = 1;
    o->branch_q = NULL;
    o->progress = NULL;
    o->progress_ctx = NULL;
    o->problem = SPT_PROBLEM_UNDAMPED;
}

/* A sample's status when the part has no equilibrium at all (beside the spt_status
 * codes, which are >= 0). */
#define SAMPLE_LOST (-1)

/* One sample: the branch continued from branch_q tells whether mode j is past its own
 * critical speed (λ_j < 0 there); the stable equilibrium gives ω_j, or on the full
 * problem (full) Im s_j of spt_full_modes at it.  When neither
 * converges the part has no equilibrium: a branch of equilibria ends only where K̂ is
 * singular or at infinity, so its lowest stiffness eigenvalue has passed through 0
 * (the clutch shoe past √(k/m), whose spring no longer holds it): SAMPLE_LOST, crossed
 * for mode 1. */
static int run_sample(spt_data *d, const spt_data *nom, const double *branch_q, int ntol,
                      const spt_tolerance *tol, const double *F, uint64_t seed, long s,
                      int full, double *xi, double *z, double *omega, unsigned char *crossed)
{
    int n = d->nd; /* the modes; q has d->n values */
    sampling_rng rng = spti_sampling_stream(seed, (uint64_t)s);
    for (int i = 0; i < ntol; i++)
        xi[i] = spti_sampling_normal(&rng);
    memcpy(d->param, nom->param, (size_t)d->m->nparam * sizeof *d->param);
    spti_sampling_apply(d, nom->param, ntol, tol, F, xi, z);
    memcpy(d->q, branch_q, (size_t)d->n * sizeof *d->q);

    spt_solve_options plain, stable;
    spt_solve_default_options(&stable);
    /* the nominal model was checked for a steady state; Ĉ is in the statistics only on
     * the full problem (the branch's solution may be the part's stable one, kept below) */
    stable.check_steady = 0;
    stable.gyro = full;
    plain = stable;
    plain.stable_branch = 0;
    int status = spt_equilibrium(d, &plain), plain_status = status;
    int any = 0;
    for (int j = 0; j < n; j++) {
        crossed[j] = status == SPT_OK && d->lambda[j] < 0;
        any |= crossed[j];
    }
    /* the part's own stable equilibrium, from the nominal one unless the branch
     * solution already is it */
    if (status != SPT_OK || any || d->n_unstable > 0 || branch_q != nom->q) {
        memcpy(d->q, nom->q, (size_t)d->n * sizeof *d->q);
        status = spt_equilibrium(d, &stable);
    }
    if (status == SPT_OK && full)
        status = spt_full_modes(d);
    if (status == SPT_OK)
        memcpy(omega, full ? d->full.freq : d->omega, (size_t)n * sizeof *omega);
    if (status == SPT_ENOCONV && (plain_status == SPT_ENOCONV || any)) {
        memset(crossed, 0, (size_t)n);
        crossed[0] = 1;
        return SAMPLE_LOST;
    }
    return status;
}

static int first_failure(const int *stat, long N)
{
    for (long s = 0; s < N; s++)
        if (stat[s] != SPT_OK && stat[s] != SAMPLE_LOST)
            return stat[s];
    return SAMPLE_LOST;
}

/* The sampling loop: sample s into slot s of w's result arrays, on `threads` threads,
 * each with its own solver workspace from w. */
static void sampling_loop(spt_stats *w, const spt_data *nom, int ntol,
                          const spt_tolerance *tol, const spt_mc_options *o, int threads)
{
    int n = nom->nd;
    long N = o->samples, done_count = 0;
    const double *branch_q = o->branch_q ? o->branch_q : nom->q;
#pragma omp parallel num_threads(threads)
    {
        int t = 0;
#ifdef _OPENMP
        t = omp_get_thread_num();
#endif
        spt_data *d = w->data[t];
        double *xi = w->xi[t];
#pragma omp for schedule(dynamic, 8)
        for (long s = 0; s < N; s++) {
            w->status[s] = run_sample(d, nom, branch_q, ntol, tol, w->factor, o->seed, s,
                                      o->problem == SPT_PROBLEM_FULL, xi, xi + ntol + 1,
                                      &w->values[(size_t)n * s],
                                      &w->crossed[(size_t)n * s]);
            long now;
#pragma omp atomic capture
            now = ++done_count;
            if (o->progress && t == 0 && (now % 16 == 0 || now == N))
                o->progress(o->progress_ctx, now, N);
        }
    }
}

/* The statistics of the N samples in w's result arrays, in sample order: moments over
 * the parts with an equilibrium, the crossing fraction over those and the ones without,
 * the standard error of the std. */
static int reduce(spt_stats *w, int n, long N, double *mean, double *std, double *se_std,
                  double *crossed, long *lost, long *failed)
{
    long good = 0, nlost = 0;
    for (long s = 0; s < N; s++) {
        good += w->status[s] == SPT_OK;
        nlost += w->status[s] == SAMPLE_LOST;
    }
    if (failed)
        *failed = N - good - nlost;
    if (lost)
        *lost = nlost;
    if (good < 2) {
        int why = first_failure(w->status, N);
        return spti_stats_fail(w, SPT_ENOCONV,
                               "Monte Carlo: %ld of %ld samples have no equilibrium and %ld "
                               "failed to solve%s%s%s",
                               nlost, N, N - good - nlost, why == SAMPLE_LOST ? "" : " (first: ",
                               why == SAMPLE_LOST ? "" : spt_strerror(why),
                               why == SAMPLE_LOST ? "" : ")");
    }
    double *mu = w->moments, *m2 = mu + n, *m4 = m2 + n;
    spti_moments(n, N, w->values, NULL, w->status, mu, m2, m4);
    for (int j = 0; j < n; j++) {
        double c = 0;
        for (long s = 0; s < N; s++)
            if (w->status[s] == SPT_OK || w->status[s] == SAMPLE_LOST)
                c += w->crossed[(size_t)n * s + j];
        double var = m2[j] / (good - 1), f4 = m4[j] / good;
        /* Var(s²) ≈ (μ₄ - (N-3)/(N-1) σ⁴) / N, and se(s) = se(s²) / (2s) */
        double v4 = (f4 - (double)(good - 3) / (good - 1) * var * var) / good;
        double sd = sqrt(var);
        if (mean)
            mean[j] = mu[j];
        if (std)
            std[j] = sd;
        if (se_std)
            se_std[j] = sd > 0 ? sqrt(fmax(v4, 0)) / (2 * sd) : 0;
        if (crossed)
            crossed[j] = c / (double)(good + nlost);
    }
    return SPT_OK;
}

int spt_monte_carlo(spt_stats *w, const spt_data *nom, int ntol, const spt_tolerance *tol,
                    const double *R, const spt_mc_options *opts, double *mean, double *std,
                    double *se_std, double *crossed, long *lost, long *failed)
{
    if (!w || !nom || w->m != nom->m)
        return w ? spti_stats_fail(w, SPT_EINVAL, "Monte Carlo: no nominal workspace of the "
                                                  "statistics workspace's model")
                 : SPT_EINVAL;
    int status = spti_stats_check(w, ntol, tol, R);
    if (status)
        return status;
    spt_mc_options o;
    if (opts)
        o = *opts;
    else
        spt_mc_default_options(&o);
    if (o.samples < 2 || o.threads < 0 || o.threads > SPT_MAX_THREADS ||
        (o.problem != SPT_PROBLEM_UNDAMPED && o.problem != SPT_PROBLEM_FULL))
        return spti_stats_fail(w, SPT_EINVAL,
                               "Monte Carlo: need at least 2 samples, 0 <= threads <= %d and "
                               "a known problem (undamped or full)",
                               SPT_MAX_THREADS);
    /* the results of every sample are kept (samples x n doubles): a count whose bytes
     * wrap around size_t would be a heap overflow */
    if ((double)o.samples * ((double)nom->n * sizeof(double) + sizeof(int) + nom->n) >
        (double)SIZE_MAX / 2)
        return spti_stats_fail(w, SPT_EINVAL,
                               "Monte Carlo: %ld samples of %d modes cannot be held in memory",
                               o.samples, nom->n);
    int threads = o.threads;
#ifdef _OPENMP
    if (threads <= 0)
        threads = omp_get_max_threads();
#else
    threads = 1;
#endif
    int n = nom->nd; /* the modes */
    long N = o.samples;
    if (threads > N) /* idle threads would only hold workspaces */
        threads = (int)N;
    if ((status = spti_stats_reserve(w, threads, ntol, N)))
        return status;
    if ((status = spti_psd_factor(ntol, R, w->factor)))
        return spti_stats_fail(w, status, "Monte Carlo: the correlation matrix is not "
                                          "positive semi-definite");
    sampling_loop(w, nom, ntol, tol, &o, threads);
    return reduce(w, n, N, mean, std, se_std, crossed, lost, failed);
}
