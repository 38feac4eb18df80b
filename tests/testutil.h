/* Small helpers shared by the Check suites: relative-tolerance assertions (Check's
 * ck_assert_double_eq_tol is absolute), scalar and normwise for arrays; assertions on
 * error messages and their source locations; the finite-difference settings that AD is
 * judged by; Monte Carlo in pieces against the whole. */
#ifndef SPT_TESTUTIL_H
#define SPT_TESTUTIL_H

#include <check.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"

/* Central differences: the step (relative to a parameter, absolute in q) and the
 * normwise tolerance of AD against them (truncation ~1e-10, round-off ~1e-11; the worst
 * measured is 6.7e-9, total dM/dk2: build with -DTU_FD_TOL=1e-8 to see the margins). */
#define TU_FD_STEP 1e-5
#ifndef TU_FD_TOL
#define TU_FD_TOL 1e-7
#endif

/* |got - want| / |want|; 0 when they are equal (zeros included), +inf for NaN or a
 * non-zero got against want = 0. */
static inline double tu_rel_err(double got, double want)
{
    if (isnan(got) || isnan(want))
        return INFINITY;
    if (got == want)
        return 0;
    return fabs(got - want) / fabs(want);
}

/* Normwise relative error of n values: max |got_i - want_i| / max |want_i|
 * (entries that should be 0 are judged against the array's scale). */
static inline double tu_max_rel_err(const double *got, const double *want, size_t n)
{
    double diff = 0, scale = 0;
    for (size_t i = 0; i < n; i++) {
        if (isnan(got[i]) || isnan(want[i]))
            return INFINITY;
        diff = fmax(diff, fabs(got[i] - want[i]));
        scale = fmax(scale, fabs(want[i]));
    }
    if (diff == 0)
        return 0;
    return scale > 0 ? diff / scale : INFINITY;
}

/* The largest |a_i| of n values. */
static inline double tu_max_abs(const double *a, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(a[i]));
    return m;
}

/* Assert got = want to relative tolerance rtol (exact equality always passes). */
#define ck_assert_double_rel(got, want, rtol)                                              \
    do {                                                                                   \
        double g_ = (got), w_ = (want), t_ = (rtol);                                       \
        ck_assert_msg(tu_rel_err(g_, w_) <= t_,                                            \
                      "%s = %.17g, expected %s = %.17g (rel err %.3g > %.3g)", #got, g_,   \
                      #want, w_, tu_rel_err(g_, w_), t_);                                  \
    } while (0)

/* Assert two arrays of n values agree normwise to rtol; `what` names them. */
#define ck_assert_array_rel(what, got, want, n, rtol)                                     \
    do {                                                                                   \
        double e_ = tu_max_rel_err((got), (want), (size_t)(n)), t_ = (rtol);               \
        ck_assert_msg(e_ <= t_, "%s: normwise rel err %.3g > %.3g", (what), e_, t_);       \
    } while (0)

/* Assert got = want to relative tolerance rel (absolute where want = 0) at a speed, for
 * sweeps: `what` names the quantity, `at` the speed in the message. */
#define ck_assert_rel_at(got, want, rel, what, at)                                        \
    do {                                                                                   \
        double g_ = (got), w_ = (want), r_ = (rel), s_ = fabs(w_) > 0 ? fabs(w_) : 1;      \
        ck_assert_msg(isfinite(g_) && fabs(g_ - w_) <= r_ * s_,                            \
                      "%s at Omega = %g: got %.17g, want %.17g (rel err %.3g > %.1g)",     \
                      (what), (double)(at), g_, w_, fabs(g_ - w_) / s_, r_);               \
    } while (0)

/* Quadrature options with `nodes` nodes and the defaults otherwise, for one call
 * (spt_quadrature copies them; the storage is reused by the next use). */
static inline const spt_quad_options *quad_nodes(int nodes)
{
    static spt_quad_options o;
    spt_quad_default_options(&o);
    o.nodes = nodes;
    return &o;
}

/* The message is non-empty and, when `name` is given, mentions it. */
#define ck_assert_message(msg, name)                                                       \
    do {                                                                                   \
        const char *m_ = (msg), *n_ = (name);                                              \
        ck_assert_ptr_nonnull(m_);                                                         \
        ck_assert_msg(m_[0] != '\0', "empty message");                                     \
        ck_assert_msg(!n_ || strstr(m_, n_), "message \"%s\" does not mention '%s'", m_,   \
                      n_);                                                                 \
    } while (0)

/* The model's last error is located at line:col. */
#define ck_assert_location(m, line, col)                                                   \
    do {                                                                                   \
        int l_ = -1, c_ = -1;                                                              \
        spt_model_error_location((m), &l_, &c_);                                           \
        ck_assert_msg(l_ == (line) && c_ == (col), "location %d:%d, expected %d:%d (%s)",  \
                      l_, c_, (line), (col), spt_model_error(m));                          \
    } while (0)

/* Monte Carlo computed in pieces gives spt_monte_carlo's bits: the samples in 1, 2 and 3
 * contiguous blocks (first = N k / K, as the command's MPI ranks split them) and in
 * uneven ones (1, 2, the rest), each block on 1 to 3 threads in the one workspace w,
 * reduced once, against spt_monte_carlo with o (mean, std, se_std, crossed, lost,
 * failed).  Returns the number of samples that were lost or failed, for the caller to
 * check that the case had some. */
static inline long tu_assert_mc_blocks(spt_stats *w, const spt_data *d, int ntol,
                                       const spt_tolerance *tol, const double *R,
                                       const spt_mc_options *o)
{
    int n = spt_ndof(d);
    long N = o->samples, want_lost = -1, want_failed = -1;
    double *want = malloc(8 * (size_t)n * sizeof *want), *got = want + 4 * n;
    double *values = malloc((size_t)N * n * sizeof *values);
    unsigned char *crossed = malloc((size_t)N * n);
    int *status = malloc((size_t)N * sizeof *status);
    ck_assert(want && values && crossed && status);
    ck_assert_msg(spt_monte_carlo(w, d, ntol, tol, R, o, want, want + n, want + 2 * n,
                                  want + 3 * n, &want_lost, &want_failed) == SPT_OK,
                  "%s", spt_stats_error(w)->text);
    const long uneven[] = {0, 1, 3, N};
    for (int K = 1; K <= 4; K++) {
        int pieces = K < 4 ? K : 3;
        memset(values, 0x5a, (size_t)N * n * sizeof *values);
        for (int k = 0; k < pieces; k++) {
            long first = K < 4 ? N * k / K : uneven[k];
            long last = K < 4 ? N * (k + 1) / K : uneven[k + 1];
            spt_mc_options ok = *o;
            ok.threads = 1 + (k + K) % 3;
            ok.samples = 0; /* not used by a block */
            ck_assert_msg(spt_monte_carlo_block(w, d, ntol, tol, R, &ok, first, last - first,
                                                values + (size_t)n * first,
                                                crossed + (size_t)n * first,
                                                status + first) == SPT_OK,
                          "block %ld..%ld: %s", first, last, spt_stats_error(w)->text);
        }
        long lost = -2, failed = -2;
        ck_assert_msg(spt_monte_carlo_reduce(w, n, N, values, crossed, status, got, got + n,
                                             got + 2 * n, got + 3 * n, &lost, &failed) == SPT_OK,
                      "%s", spt_stats_error(w)->text);
        ck_assert_msg(memcmp(got, want, 4 * (size_t)n * sizeof *got) == 0,
                      "%d pieces: %.17g, spt_monte_carlo %.17g", pieces, got[n], want[n]);
        ck_assert_int_eq(lost, want_lost);
        ck_assert_int_eq(failed, want_failed);
        /* a sample without ω is NaN in the rows, not what was there before */
        for (long s = 0; s < N; s++)
            for (int j = 0; j < n; j++)
                ck_assert(status[s] == SPT_OK ? isfinite(values[(size_t)n * s + j])
                                              : isnan(values[(size_t)n * s + j]));
    }
    free(want);
    free(values);
    free(crossed);
    free(status);
    return want_lost + want_failed;
}

#endif
