/* Monte Carlo, the paper's baseline (DESIGN Sec. 6): each sample draws the parameters
 * and re-solves the equilibrium and the modes.
 *
 * Reproducible for any thread count: sample s uses its own random stream (seed, s),
 * writes its result into slot s, and the moments are reduced in sample order after
 * the parallel loop.  Threads share the read-only model and own their workspace. */
#include <limits.h>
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

/* The start of a sample's solve from the nominal equilibrium q*: q* + Σ_i (dq* / db_i) Δb_i,
 * nearer the part's equilibrium than q* itself; not where that first-order
 * move is large (near a critical speed dq* / db grows without bound), where q* is kept. */
static double move_of(const spt_data *d, const spt_data *nom, int ntol,
                      const spt_tolerance *tol, const double *pred, int k)
{
    double dq = 0;
    for (int i = 0; i < ntol; i++) {
        int p = tol[i].param;
        dq += pred[k + (size_t)d->n * i] * (d->param[p] - nom->param[p]);
    }
    return dq;
}

static void predict(spt_data *d, const spt_data *nom, int ntol, const spt_tolerance *tol,
                    const double *pred)
{
    int nq = d->n;
    double *q = d->q, big = 0, size = 0;
    for (int k = 0; k < nq; k++) {
        size = fmax(size, fabs(q[k]));
        big = fmax(big, fabs(move_of(d, nom, ntol, tol, pred, k)));
    }
    if (!(big <= 0.1 * (1 + size)))
        return;
    for (int k = 0; k < nq; k++)
        q[k] += move_of(d, nom, ntol, tol, pred, k);
}

/* One sample: the branch continued from branch_q tells whether mode j is past its own
 * critical speed (λ_j < 0 there); the stable equilibrium gives ω_j, or on the full
 * problem (full) Im s_j of spt_full_modes at it.  When neither
 * converges the part has no equilibrium: a branch of equilibria ends only where K̂ is
 * singular or at infinity, so its lowest stiffness eigenvalue has passed through 0
 * (the clutch shoe past √(k/m), whose spring no longer holds it): SPT_MC_LOST, crossed
 * for mode 1. */
static int run_sample(spt_data *d, const spt_data *nom, const double *branch_q, int ntol,
                      const spt_tolerance *tol, const double *F, const double *pred,
                      uint64_t seed, long s, int full, double *xi, double *z, double *omega,
                      unsigned char *crossed)
{
    int n = d->nd; /* the modes; q has d->n values */
    sampling_rng rng = spti_sampling_stream(seed, (uint64_t)s);
    for (int i = 0; i < ntol; i++)
        xi[i] = spti_sampling_normal(&rng);
    memcpy(d->param, nom->param, (size_t)d->m->nparam * sizeof *d->param);
    spti_sampling_apply(d, nom->param, ntol, tol, F, xi, z);
    memcpy(d->q, branch_q, (size_t)d->n * sizeof *d->q);
    if (pred && branch_q == nom->q)
        predict(d, nom, ntol, tol, pred);

    spt_solve_options plain, stable;
    spt_solve_default_options(&stable);
    /* the nominal model was checked for a steady state; Ĉ is in the statistics only on
     * the full problem (the branch's solution may be the part's stable one, kept below) */
    stable.check_steady = 0;
    stable.gyro = full;
    plain = stable;
    plain.stable_branch = 0;
    /* a branch that parted from the nominal only counts crossings (λ): no Ĉ there */
    plain.gyro = full && branch_q == nom->q;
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
        if (pred)
            predict(d, nom, ntol, tol, pred);
        status = spt_equilibrium(d, &stable);
    }
    if (status == SPT_OK && full)
        status = spt_full_modes(d);
    if (status == SPT_OK)
        memcpy(omega, full ? d->full.freq : d->omega, (size_t)n * sizeof *omega);
    if (status == SPT_ENOCONV && (plain_status == SPT_ENOCONV || any)) {
        memset(crossed, 0, (size_t)n);
        crossed[0] = 1;
        return SPT_MC_LOST;
    }
    return status;
}

/* dq* / db_i of the tolerances at the nominal equilibrium into w->predictor, in thread
 * 0's workspace (nom is read-only): 1, or 0 where they do not exist (the samples then
 * start from q*). */
static int predictor(spt_stats *w, const spt_data *nom, int ntol, const spt_tolerance *tol)
{
    spt_data *d = w->data[0];
    int nq = nom->n;
    if (spt_data_copy_state(d, nom) != SPT_OK || spt_linearize(d) != SPT_OK)
        return 0;
    for (int i = 0; i < ntol; i++) {
        double *col = &w->predictor[(size_t)nq * i];
        if (spt_sensitivity(d, 1, &tol[i].param, col, NULL, NULL) != SPT_OK)
            return 0;
        for (int k = 0; k < nq; k++)
            if (!isfinite(col[k]))
                return 0;
    }
    return 1;
}

static int first_failure(const int *stat, long N)
{
    for (long s = 0; s < N; s++)
        if (stat[s] != SPT_OK && stat[s] != SPT_MC_LOST)
            return stat[s];
    return SPT_MC_LOST;
}

/* The sampling loop: samples first .. first + count - 1 into rows 0 .. count - 1 of
 * values, crossed and status, on `threads` threads, each with its own solver workspace
 * from w.  A sample without ω (lost or failed) gets NaN there, so that every row the
 * caller sees is defined. */
static void sampling_loop(spt_stats *w, const spt_data *nom, int ntol,
                          const spt_tolerance *tol, const spt_mc_options *o, int threads,
                          long first, long count, double *values, unsigned char *crossed,
                          int *status)
{
    int n = nom->nd;
    long done_count = 0;
    const double *branch_q = o->branch_q ? o->branch_q : nom->q;
    /* the solves that start at the nominal equilibrium start at its first-order move */
    const double *pred = predictor(w, nom, ntol, tol) ? w->predictor : NULL;
#pragma omp parallel num_threads(threads)
    {
        int t = 0;
#ifdef _OPENMP
        t = omp_get_thread_num();
#endif
        spt_data *d = w->data[t];
        double *xi = w->xi[t];
#pragma omp for schedule(dynamic, 8)
        for (long k = 0; k < count; k++) {
            double *omega = &values[(size_t)n * k];
            status[k] = run_sample(d, nom, branch_q, ntol, tol, w->factor, pred, o->seed,
                                   first + k, o->problem == SPT_PROBLEM_FULL, xi, xi + ntol + 1,
                                   omega, &crossed[(size_t)n * k]);
            if (status[k] != SPT_OK)
                for (int j = 0; j < n; j++)
                    omega[j] = NAN;
            long now;
#pragma omp atomic capture
            now = ++done_count;
            if (o->progress && t == 0 && (now % 16 == 0 || now == count))
                o->progress(o->progress_ctx, now, count);
        }
    }
}

int spt_monte_carlo_reduce(spt_stats *w, int n, long N, const double *values,
                           const unsigned char *crossed, const int *status, double *mean,
                           double *std, double *se_std, double *crossed_out, long *lost,
                           long *failed)
{
    if (!w)
        return SPT_EINVAL;
    if (n < 1 || n > w->m->nfree || N < 2 || !values || !crossed || !status)
        return spti_stats_fail(w, SPT_EINVAL, "Monte Carlo: the reduction needs 1 <= n <= %d "
                                              "modes, at least 2 samples and their arrays",
                               w->m->nfree);
    long good = 0, nlost = 0;
    for (long s = 0; s < N; s++) {
        good += status[s] == SPT_OK;
        nlost += status[s] == SPT_MC_LOST;
    }
    if (failed)
        *failed = N - good - nlost;
    if (lost)
        *lost = nlost;
    if (good < 2) {
        int why = first_failure(status, N);
        return spti_stats_fail(w, SPT_ENOCONV,
                               "Monte Carlo: %ld of %ld samples have no equilibrium and %ld "
                               "failed to solve%s%s%s",
                               nlost, N, N - good - nlost, why == SPT_MC_LOST ? "" : " (first: ",
                               why == SPT_MC_LOST ? "" : spt_strerror(why),
                               why == SPT_MC_LOST ? "" : ")");
    }
    double *mu = w->moments, *m2 = mu + n, *m4 = m2 + n;
    spti_moments(n, N, values, NULL, status, mu, m2, m4);
    for (int j = 0; j < n; j++) {
        double c = 0;
        for (long s = 0; s < N; s++)
            if (status[s] == SPT_OK || status[s] == SPT_MC_LOST)
                c += crossed[(size_t)n * s + j];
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
        if (crossed_out)
            crossed_out[j] = c / (double)(good + nlost);
    }
    return SPT_OK;
}

/* The nominal workspace belongs to w's model and the tolerances are valid. */
static int check_call(spt_stats *w, const spt_data *nom, int ntol, const spt_tolerance *tol,
                      const double *R)
{
    if (!w || !nom || w->m != nom->m)
        return w ? spti_stats_fail(w, SPT_EINVAL, "Monte Carlo: no nominal workspace of the "
                                                  "statistics workspace's model")
                 : SPT_EINVAL;
    return spti_stats_check(w, ntol, tol, R);
}

/* The results of count samples (count x n doubles, the crossings and the statuses) can
 * be addressed: a count whose bytes wrap around size_t would be a heap overflow. */
static int check_size(spt_stats *w, const spt_data *nom, long count)
{
    if ((double)count * ((double)nom->n * sizeof(double) + sizeof(int) + nom->n) >
        (double)SIZE_MAX / 2)
        return spti_stats_fail(w, SPT_EINVAL,
                               "Monte Carlo: %ld samples of %d modes cannot be held in memory",
                               count, nom->n);
    return SPT_OK;
}

int spt_monte_carlo_block(spt_stats *w, const spt_data *nom, int ntol, const spt_tolerance *tol,
                          const double *R, const spt_mc_options *opts, long first, long count,
                          double *values, unsigned char *crossed, int *status)
{
    int rc = check_call(w, nom, ntol, tol, R);
    if (rc)
        return rc;
    spt_mc_options o;
    if (opts)
        o = *opts;
    else
        spt_mc_default_options(&o);
    if (first < 0 || count < 0 || first > LONG_MAX - count || o.threads < 0 ||
        o.threads > SPT_MAX_THREADS || (count > 0 && (!values || !crossed || !status)) ||
        (o.problem != SPT_PROBLEM_UNDAMPED && o.problem != SPT_PROBLEM_FULL))
        return spti_stats_fail(w, SPT_EINVAL,
                               "Monte Carlo: a block needs first >= 0, count >= 0, its arrays, "
                               "0 <= threads <= %d and a known problem (undamped or full)",
                               SPT_MAX_THREADS);
    if ((rc = check_size(w, nom, count)))
        return rc;
    if (count == 0)
        return SPT_OK;
    int threads = o.threads;
#ifdef _OPENMP
    if (threads <= 0)
        threads = omp_get_max_threads();
#else
    threads = 1;
#endif
    if (threads > count) /* idle threads would only hold workspaces */
        threads = (int)count;
    if ((rc = spti_stats_reserve(w, threads, ntol, 0)))
        return rc;
    if ((rc = spti_psd_factor(ntol, R, w->factor)))
        return spti_stats_fail(w, rc, "Monte Carlo: the correlation matrix is not "
                                      "positive semi-definite");
    sampling_loop(w, nom, ntol, tol, &o, threads, first, count, values, crossed, status);
    return SPT_OK;
}

/* All the samples as one block into w's result arrays, then their reduction: a caller
 * that computes the block in pieces (spt_monte_carlo_block) and reduces them gets these
 * bits. */
int spt_monte_carlo(spt_stats *w, const spt_data *nom, int ntol, const spt_tolerance *tol,
                    const double *R, const spt_mc_options *opts, double *mean, double *std,
                    double *se_std, double *crossed, long *lost, long *failed)
{
    int status = check_call(w, nom, ntol, tol, R);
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
    if ((status = check_size(w, nom, o.samples)) ||
        (status = spti_stats_reserve(w, 1, ntol, o.samples)))
        return status;
    status = spt_monte_carlo_block(w, nom, ntol, tol, R, &o, 0, o.samples, w->values,
                                   w->crossed, w->status);
    if (status)
        return status;
    return spt_monte_carlo_reduce(w, nom->nd, o.samples, w->values, w->crossed, w->status,
                                  mean, std, se_std, crossed, lost, failed);
}
