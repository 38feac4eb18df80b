/* The statistics workspace (spt_stats) and the moments reducer shared by Monte Carlo
 * and the quadrature. */
#ifndef SPT_STATS_H
#define SPT_STATS_H

#include "src/stats/sampling.h"

struct spt_stats {
    const spt_model *m;
    spt_error err;           /* the last failure */
    /* per thread: a solver workspace and the sampling scratch (2 (ntol + 1) values) */
    spt_data **data;
    double **xi;
    int nthreads, xi_len;
    /* per sample or node: results, grown to the largest call so far */
    double *values;          /* cap x n: ω of each sample or node */
    double *weights;         /* cap: quadrature weights */
    unsigned char *crossed;  /* cap x n: past its own critical speed */
    int *status;             /* cap: the sample's solver status */
    long cap;
    double *moments;         /* 3 n: a reduction's mean, m2, m4 per mode */
    double *factor;          /* ntol x ntol: the correlation factor */
    double *predictor;       /* nfree x ntol: dq* / db_i at the nominal (Monte Carlo) */
    int cap_factor;
};

/* Record a failure in w (printf-style); returns status. */
int spti_stats_fail(spt_stats *w, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Make room: solver workspaces and sampling scratch for `threads` threads and ntol
 * tolerances, results for `count` samples or nodes, a correlation factor for ntol.
 * SPT_OK or SPT_ENOMEM (recorded in w). */
int spti_stats_reserve(spt_stats *w, int threads, int ntol, long count);

/* spti_tolerances_check with the error in w. */
int spti_stats_check(spt_stats *w, int ntol, const spt_tolerance *tol, const double *R);

/* Moments of count results of n values each (row k of val is result k), in result
 * order, so the same results give the same bits whatever computed them: for mode j,
 * mean[j] and the weighted sums of squared and fourth-power deviations m2[j], m4[j]
 * (m4 may be NULL).  wt NULL: weight 1 each; status not NULL: only results with
 * status[k] == SPT_OK count.  Returns the sum of the weights counted. */
double spti_moments(int n, long count, const double *val, const double *wt, const int *status,
                    double *mean, double *m2, double *m4);

#endif
