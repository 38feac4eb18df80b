/* The command over MPI ranks (src/cli/parallel.h): the only file that calls MPI.  Built
 * with -DSPINTOL_MPI by make mpi (build/spintol-mpi); without it, the stubs at the end:
 * one process, the library's spt_monte_carlo. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/cli/cli.h"
#include "src/cli/parallel.h"

#ifdef SPINTOL_MPI

#include <limits.h>
#include <mpi.h>
#include <stdarg.h>
#include <stdint.h>
#include <unistd.h>

static int rank, size = 1;
static int fatal_fd = 2;        /* this rank's stderr from before /dev/null */
static long long handshakes;    /* handshakes so far: the same count on every rank */
static long long *heard;        /* size x H_LEN: every rank's last handshake */

/* Rank 0 holds the rows of all N samples of a call, the others those of their block;
 * then the reduced statistics sent back to every rank. */
static struct {
    double *values;         /* rows x n */
    unsigned char *crossed; /* rows x n */
    int *status;            /* rows */
    long cap;               /* rows x n held */
    int *counts, *firsts;   /* size: each rank's block */
    double *result;         /* 4 n + 3: status, lost, failed, mean, std, se_std, crossed */
    int cap_result;
} rows;

/* Say why on this rank's real stderr and stop every rank (mpirun exits with code). */
static _Noreturn void fatal(int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static _Noreturn void fatal(int code, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    dprintf(fatal_fd, "spintol: rank %d of %d: %s\n", rank, size, msg);
    MPI_Abort(MPI_COMM_WORLD, code);
    exit(code); /* MPI_Abort does not return */
}

/* Another rank is stopping the job (fatal): wait to be stopped, stop it if it does not. */
static _Noreturn void await_abort(int code)
{
    sleep(10);
    MPI_Abort(MPI_COMM_WORLD, code);
    exit(code);
}

/* An MPI call that failed stops the job (MPI_COMM_WORLD returns errors to us instead of
 * dying silently with MPI_ERRORS_ARE_FATAL). */
static void check(int rc, const char *call)
{
    if (rc == MPI_SUCCESS)
        return;
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    if (MPI_Error_string(rc, text, &len) != MPI_SUCCESS)
        snprintf(text, sizeof text, "MPI error %d", rc);
    fatal(EXIT_NUMERIC, "%s failed: %s", call, text);
}

void cli_parallel_init(int *argc, char ***argv)
{
    int provided = 0;
    /* OpenMP threads run inside a rank; only the main thread calls MPI */
    if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
        fputs("spintol: MPI_Init_thread failed\n", stderr);
        exit(EXIT_NUMERIC);
    }
    check(MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
    check(MPI_Comm_rank(MPI_COMM_WORLD, &rank), "MPI_Comm_rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &size), "MPI_Comm_size");
    if (rank != 0) {
        /* only rank 0 speaks; the others keep their stderr for fatal errors */
        int fd = dup(2);
        fatal_fd = fd >= 0 ? fd : 2;
        if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr))
            fatal(EXIT_USAGE, "cannot send the output to /dev/null");
    }
    heard = malloc((size_t)size * 6 * sizeof *heard);
    rows.counts = malloc((size_t)size * sizeof *rows.counts);
    rows.firsts = malloc((size_t)size * sizeof *rows.firsts);
    if (!heard || !rows.counts || !rows.firsts)
        fatal(EXIT_NOMEM, "out of memory for %d ranks", size);
}

int cli_parallel_rank(void)
{
    return rank;
}

int cli_parallel_size(void)
{
    return size;
}

/* --------------------------------------------------------------- handshake ---- */

/* A handshake: what the rank is at, how many handshakes came before, and for a Monte
 * Carlo call the fingerprint of its nominal point, its samples and its speed. */
enum { HS_AGREE = 1, HS_MC, HS_BLOCK, HS_DONE };
enum { H_KIND, H_SEQ, H_RC, H_HASH, H_N, H_OMEGA, H_LEN };

static void describe(const long long *h, char *buf, size_t len)
{
    double omega;
    memcpy(&omega, &h[H_OMEGA], sizeof omega);
    switch (h[H_KIND]) {
    case HS_AGREE:
        snprintf(buf, len, "opening the output (handshake %lld)", h[H_SEQ]);
        break;
    case HS_MC:
        snprintf(buf, len, "a Monte Carlo of %lld samples at Omega = %.17g (handshake %lld)",
                 h[H_N], omega, h[H_SEQ]);
        break;
    case HS_BLOCK:
        snprintf(buf, len, "the end of its Monte-Carlo block (handshake %lld)", h[H_SEQ]);
        break;
    case HS_DONE:
        snprintf(buf, len, "the end of the command (exit status %lld)", h[H_RC]);
        break;
    default:
        snprintf(buf, len, "nowhere known");
    }
}

/* Every rank tells the others where it is (h: H_LEN values, kind and the kind's fields
 * set); on return `heard` holds every rank's.  Ranks at different places (a rank that
 * left the command early, a rank that skipped a Monte Carlo its peers ran, nominal
 * points that differ) stop the job: rank 0 says so, with the exit status of a rank that
 * ended with one. */
static void handshake(long long *h)
{
    h[H_SEQ] = handshakes++;
    check(MPI_Allgather(h, H_LEN, MPI_LONG_LONG, heard, H_LEN, MPI_LONG_LONG, MPI_COMM_WORLD),
          "MPI_Allgather");
    const long long *a = heard;
    for (int r = 1; r < size; r++) {
        const long long *b = heard + (size_t)H_LEN * r;
        if (a[H_KIND] == b[H_KIND] && a[H_SEQ] == b[H_SEQ] && a[H_HASH] == b[H_HASH] &&
            a[H_N] == b[H_N] && a[H_OMEGA] == b[H_OMEGA])
            continue;
        int code = EXIT_NUMERIC;
        for (int k = 0; k < size; k++)
            if (heard[(size_t)H_LEN * k + H_KIND] == HS_DONE && heard[(size_t)H_LEN * k + H_RC])
                code = (int)heard[(size_t)H_LEN * k + H_RC];
        if (rank != 0)
            await_abort(code);
        char wa[160], wb[160];
        describe(a, wa, sizeof wa);
        describe(b, wb, sizeof wb);
        fatal(code, "the ranks disagree: rank 0 is at %s, rank %d at %s (%s); stopping every "
              "rank", wa, r, wb, a[H_KIND] == b[H_KIND] && a[H_SEQ] == b[H_SEQ]
              ? "their nominal points differ: nodes with other CPUs or libraries?"
              : "a rank left the command early or took another way");
    }
}

int cli_parallel_agree(int rc)
{
    long long h[H_LEN] = {HS_AGREE, 0, rc, 0, 0, 0};
    handshake(h);
    for (int r = 0; r < size; r++)
        if (heard[(size_t)H_LEN * r + H_RC] > rc)
            rc = (int)heard[(size_t)H_LEN * r + H_RC];
    return rc;
}

int cli_parallel_finalize(int rc)
{
    long long h[H_LEN] = {HS_DONE, 0, rc, 0, 0, 0};
    handshake(h);
    free(rows.values);
    free(rows.crossed);
    free(rows.status);
    free(rows.counts);
    free(rows.firsts);
    free(rows.result);
    free(heard);
    memset(&rows, 0, sizeof rows);
    heard = NULL;
    check(MPI_Finalize(), "MPI_Finalize");
    return rc;
}

/* ------------------------------------------------------------- Monte Carlo ---- */

/* FNV-1a, 64 bits. */
static uint64_t fnv(uint64_t h, const void *p, size_t len)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < len; i++)
        h = (h ^ c[i]) * 0x100000001b3ull;
    return h;
}

/* What the samples are drawn around, as bits: the parameters, the nominal λ (which
 * depends on q*), the branch, the seed, the tolerances and their correlation. */
static long long fingerprint(const spt_data *nom, int ntol, const spt_tolerance *tol,
                             const double *R, const spt_mc_options *o)
{
    const spt_model *m = spt_data_model(nom);
    uint64_t h = 0xcbf29ce484222325ull;
    for (int i = 0; i < spt_nparam(m); i++) {
        double v = spt_get_param(nom, i);
        h = fnv(h, &v, sizeof v);
    }
    if (spt_lambda(nom))
        h = fnv(h, spt_lambda(nom), (size_t)spt_ndof(nom) * sizeof(double));
    if (o->branch_q)
        h = fnv(h, o->branch_q, (size_t)spt_nfree(m) * sizeof *o->branch_q);
    h = fnv(h, &o->seed, sizeof o->seed);
    for (int i = 0; i < ntol && tol; i++) {
        h = fnv(h, &tol[i].param, sizeof tol[i].param);
        h = fnv(h, &tol[i].tol, sizeof tol[i].tol);
        h = fnv(h, &tol[i].relative, sizeof tol[i].relative);
        h = fnv(h, &tol[i].dist, sizeof tol[i].dist);
    }
    if (R && ntol > 0)
        h = fnv(h, R, (size_t)ntol * ntol * sizeof *R);
    long long out;
    memcpy(&out, &h, sizeof out);
    return out;
}

/* Room for `count` rows of n values and the 4 n + 3 values of a result, or a fatal
 * error (the job stops: a rank cannot take part with fewer rows). */
static void reserve_rows(long count, int n)
{
    long need = count * n;
    if (need > rows.cap) {
        double *v = realloc(rows.values, (size_t)need * sizeof *v);
        if (v)
            rows.values = v;
        unsigned char *c = v ? realloc(rows.crossed, (size_t)need) : NULL;
        if (c)
            rows.crossed = c;
        int *s = c ? realloc(rows.status, (size_t)count * sizeof *s) : NULL;
        if (!s)
            fatal(EXIT_NOMEM, "out of memory for the rows of %ld Monte-Carlo samples", count);
        rows.status = s;
        rows.cap = need;
    }
    if (4 * n + 3 > rows.cap_result) {
        double *r = realloc(rows.result, (size_t)(4 * n + 3) * sizeof *r);
        if (!r)
            fatal(EXIT_NOMEM, "out of memory");
        rows.result = r;
        rows.cap_result = 4 * n + 3;
    }
}

/* A block's progress as the whole call's: done of count is done N / count of N. */
typedef struct {
    void (*progress)(void *ctx, long done, long total);
    void *ctx;
    long N;
} scaled_progress;

static void scale_progress(void *ctx, long done, long count)
{
    scaled_progress *p = ctx;
    p->progress(p->ctx, (long)((long long)done * p->N / count), p->N);
}

/* Rank 0 gathers every rank's rows into its own, in sample order (rows of n values:
 * one MPI datatype per row, so counts stay within an int up to INT_MAX samples). */
static void gather_rows(int n, long count)
{
    MPI_Datatype vrow, crow;
    check(MPI_Type_contiguous(n, MPI_DOUBLE, &vrow), "MPI_Type_contiguous");
    check(MPI_Type_contiguous(n, MPI_UNSIGNED_CHAR, &crow), "MPI_Type_contiguous");
    check(MPI_Type_commit(&vrow), "MPI_Type_commit");
    check(MPI_Type_commit(&crow), "MPI_Type_commit");
    int c = (int)count;
    if (rank == 0) {
        check(MPI_Gatherv(MPI_IN_PLACE, 0, vrow, rows.values, rows.counts, rows.firsts, vrow,
                          0, MPI_COMM_WORLD),
              "MPI_Gatherv");
        check(MPI_Gatherv(MPI_IN_PLACE, 0, crow, rows.crossed, rows.counts, rows.firsts, crow,
                          0, MPI_COMM_WORLD),
              "MPI_Gatherv");
        check(MPI_Gatherv(MPI_IN_PLACE, 0, MPI_INT, rows.status, rows.counts, rows.firsts,
                          MPI_INT, 0, MPI_COMM_WORLD),
              "MPI_Gatherv");
    } else {
        check(MPI_Gatherv(rows.values, c, vrow, NULL, NULL, NULL, vrow, 0, MPI_COMM_WORLD),
              "MPI_Gatherv");
        check(MPI_Gatherv(rows.crossed, c, crow, NULL, NULL, NULL, crow, 0, MPI_COMM_WORLD),
              "MPI_Gatherv");
        check(MPI_Gatherv(rows.status, c, MPI_INT, NULL, NULL, NULL, MPI_INT, 0,
                          MPI_COMM_WORLD),
              "MPI_Gatherv");
    }
    check(MPI_Type_free(&vrow), "MPI_Type_free");
    check(MPI_Type_free(&crow), "MPI_Type_free");
}

/* Rank 0's reduction, sent to every rank: status, lost, failed, then the n values of
 * mean, std, se_std and crossed (whole numbers below 2^53 travel exactly as doubles). */
static int share_result(spt_stats *w, int n, long N, double *mean, double *std,
                        double *se_std, double *crossed, long *lost, long *failed)
{
    double *r = rows.result, *mu = r + 3;
    if (rank == 0) {
        long nlost = 0, nfailed = 0;
        int status = spt_monte_carlo_reduce(w, n, N, rows.values, rows.crossed, rows.status,
                                            mu, mu + n, mu + 2 * n, mu + 3 * n, &nlost,
                                            &nfailed);
        r[0] = status, r[1] = (double)nlost, r[2] = (double)nfailed;
        if (status)
            memset(mu, 0, 4 * (size_t)n * sizeof *mu);
    }
    check(MPI_Bcast(r, 4 * n + 3, MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Bcast");
    int status = (int)r[0];
    if (lost)
        *lost = (long)r[1];
    if (failed)
        *failed = (long)r[2];
    double *out[] = {mean, std, se_std, crossed};
    for (int k = 0; k < 4 && !status; k++)
        if (out[k])
            memcpy(out[k], mu + (size_t)k * n, (size_t)n * sizeof *mu);
    return status;
}

int cli_monte_carlo(spt_stats *w, const spt_data *nom, int ntol, const spt_tolerance *tol,
                    const double *R, const spt_mc_options *opts, double *mean, double *std,
                    double *se_std, double *crossed, long *lost, long *failed)
{
    spt_mc_options o;
    if (opts)
        o = *opts;
    else
        spt_mc_default_options(&o);
    long N = o.samples;
    /* what the library refuses it refuses on every rank alike; beyond what an MPI count
     * holds, every rank runs all of them */
    if (!w || !nom || N < 2 || N > INT_MAX)
        return spt_monte_carlo(w, nom, ntol, tol, R, &o, mean, std, se_std, crossed, lost,
                               failed);
    double omega = spt_get_param(nom, 0);
    long long h[H_LEN] = {HS_MC, 0, 0, fingerprint(nom, ntol, tol, R, &o), N, 0};
    memcpy(&h[H_OMEGA], &omega, sizeof omega);
    handshake(h);

    int n = spt_ndof(nom);
    for (int r = 0; r < size; r++) {
        rows.firsts[r] = (int)(N * r / size);
        rows.counts[r] = (int)(N * (r + 1) / size) - rows.firsts[r];
    }
    long first = rows.firsts[rank], count = rows.counts[rank];
    reserve_rows(rank == 0 ? N : count, n);
    scaled_progress sp = {o.progress, o.progress_ctx, N};
    if (o.progress) {
        o.progress = scale_progress;
        o.progress_ctx = &sp;
    }
    int status = spt_monte_carlo_block(w, nom, ntol, tol, R, &o, first, count, rows.values,
                                       rows.crossed, rows.status);

    long long b[H_LEN] = {HS_BLOCK, 0, status, 0, 0, 0};
    handshake(b);
    /* a failure on rank 0 is every rank's (its message is there); a block that failed
     * only elsewhere (out of memory there) stops the job */
    int status0 = (int)heard[H_RC];
    if (status0)
        return status0;
    for (int r = 1; r < size; r++)
        if (heard[(size_t)H_LEN * r + H_RC] != SPT_OK) {
            int code = cli_exit_status((int)heard[(size_t)H_LEN * r + H_RC]);
            if (r != rank)
                await_abort(code);
            fatal(code, "Monte Carlo at Omega = %.17g: %s", omega, spt_stats_error(w)->text);
        }
    gather_rows(n, count);
    return share_result(w, n, N, mean, std, se_std, crossed, lost, failed);
}

#else /* one process */

void cli_parallel_init(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
}

int cli_parallel_finalize(int rc)
{
    return rc;
}

int cli_parallel_rank(void)
{
    return 0;
}

int cli_parallel_size(void)
{
    return 1;
}

int cli_parallel_agree(int rc)
{
    return rc;
}

int cli_monte_carlo(spt_stats *w, const spt_data *nominal, int ntol, const spt_tolerance *tol,
                    const double *R, const spt_mc_options *o, double *mean, double *std,
                    double *se_std, double *crossed, long *lost, long *failed)
{
    return spt_monte_carlo(w, nominal, ntol, tol, R, o, mean, std, se_std, crossed, lost,
                           failed);
}

#endif
