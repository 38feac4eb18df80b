/* The statistics workspace: solver workspaces per thread and result arrays, kept across
 * calls so that a sweep allocates them once, not once per speed. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/base/error.h"
#include "src/stats/stats.h"

spt_stats *spt_stats_create(const spt_model *m)
{
    if (!m || !m->finalized)
        return NULL;
    spt_stats *w = calloc(1, sizeof *w);
    if (!w)
        return NULL;
    w->m = m;
    w->moments = malloc(3 * (size_t)m->nfree * sizeof *w->moments);
    if (!w->moments) {
        free(w);
        return NULL;
    }
    return w;
}

void spt_stats_free(spt_stats *w)
{
    if (!w)
        return;
    for (int t = 0; t < w->nthreads; t++) {
        spt_data_free(w->data[t]);
        free(w->xi[t]);
    }
    free(w->data);
    free(w->xi);
    free(w->values);
    free(w->weights);
    free(w->crossed);
    free(w->status);
    free(w->factor);
    free(w->predictor);
    free(w->moments);
    free(w);
}

const spt_error *spt_stats_error(const spt_stats *w)
{
    return w ? &w->err : NULL;
}

int spti_stats_fail(spt_stats *w, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    w->err.status = status;
    w->err.line = w->err.column = 0;
    vsnprintf(w->err.text, sizeof w->err.text, fmt, ap);
    va_end(ap);
    return status;
}

int spti_stats_check(spt_stats *w, int ntol, const spt_tolerance *tol, const double *R)
{
    return spti_tolerances_check(w->m, ntol, tol, R, &w->err);
}

/* Grow *p to count elements of size bytes; 0, or -1 (then *p is unchanged). */
static int grow(void **p, size_t count, size_t size)
{
    void *np = realloc(*p, (count ? count : 1) * size);
    if (!np)
        return -1;
    *p = np;
    return 0;
}

static int reserve_threads(spt_stats *w, int threads, int xi_len)
{
    if (xi_len > w->xi_len) {
        /* every thread's sampling scratch grows together */
        for (int t = 0; t < w->nthreads; t++)
            if (grow((void **)&w->xi[t], (size_t)xi_len, sizeof **w->xi))
                return -1;
        w->xi_len = xi_len;
    }
    if (threads <= w->nthreads)
        return 0;
    if (grow((void **)&w->data, (size_t)threads, sizeof *w->data) ||
        grow((void **)&w->xi, (size_t)threads, sizeof *w->xi))
        return -1;
    for (; w->nthreads < threads; w->nthreads++) {
        int t = w->nthreads;
        w->data[t] = spt_data_create(w->m);
        w->xi[t] = malloc((size_t)w->xi_len * sizeof **w->xi);
        if (!w->data[t] || !w->xi[t]) {
            spt_data_free(w->data[t]);
            free(w->xi[t]);
            return -1;
        }
    }
    return 0;
}

int spti_stats_reserve(spt_stats *w, int threads, int ntol, long count)
{
    int xi_len = 2 * (ntol + 1);
    int bad = reserve_threads(w, threads, xi_len);
    size_t n = (size_t)w->m->nfree;
    if (!bad && count > w->cap) {
        bad = grow((void **)&w->values, (size_t)count * n, sizeof *w->values) ||
              grow((void **)&w->weights, (size_t)count, sizeof *w->weights) ||
              grow((void **)&w->crossed, (size_t)count * n, sizeof *w->crossed) ||
              grow((void **)&w->status, (size_t)count, sizeof *w->status);
        if (!bad)
            w->cap = count;
    }
    if (!bad && ntol > w->cap_factor) {
        bad = grow((void **)&w->factor, (size_t)ntol * ntol, sizeof *w->factor) ||
              grow((void **)&w->predictor, (size_t)ntol * n, sizeof *w->predictor);
        if (!bad)
            w->cap_factor = ntol;
    }
    return bad ? spti_stats_fail(w, SPT_ENOMEM, "statistics: out of memory for %d threads' "
                                                "workspaces and the results of %ld samples",
                                 threads, count)
               : SPT_OK;
}
