/* The command over MPI ranks: every MPI call of spintol is in src/cli/parallel.c.
 *
 * make mpi compiles the command with mpicc -DSPINTOL_MPI into build/spintol-mpi, against
 * the same libspintol.a (the library knows nothing of MPI); the default build gets the
 * stubs at the end of parallel.c (one process, rank 0 of 1), so build/spintol does not
 * depend on MPI.
 *
 * Every rank runs the same command: the same sweep, speed by speed, with the same
 * continuation (a nominal point is cheap and deterministic).  At each speed the Monte
 * Carlo samples 0 .. N - 1 are cut into one contiguous block per rank
 * (spt_monte_carlo_block), rank 0 gathers the blocks in sample order, reduces them
 * (spt_monte_carlo_reduce: spt_monte_carlo's bits for any number of ranks) and sends
 * the statistics and the status back, so that every rank's sweep goes on the same way.
 * Only rank 0 writes: the others send stdout and stderr to /dev/null and -o to
 * /dev/null (cli_output_open).
 *
 * Each collective call starts with a handshake (what it is, how many came before, a
 * fingerprint of the nominal point): ranks that disagree (one left early with an error,
 * ranks whose nominal sweeps differ) stop the job with MPI_Abort and a message, as does
 * a failing MPI call, so mpirun exits non-zero rather than hang or write a short CSV. */
#ifndef SPT_CLI_PARALLEL_H
#define SPT_CLI_PARALLEL_H

#include "spintol.h"

/* Start (MPI_Init_thread, funneled: OpenMP threads inside a rank, MPI calls from the
 * main thread only).  Ranks other than 0 write stdout and stderr to /dev/null from here
 * on (their fatal errors still reach the terminal). */
void cli_parallel_init(int *argc, char ***argv);

/* Finish with the command's exit status rc: a last handshake (a rank still in a Monte
 * Carlo call, or one that left the command early, aborts the job), MPI_Finalize.
 * Returns rc. */
int cli_parallel_finalize(int rc);

/* This process's rank (0 .. size - 1) and the number of ranks (1 without MPI). */
int cli_parallel_rank(void);
int cli_parallel_size(void);

/* Every rank's rc, agreed: the largest of them on every rank (an output that rank 0
 * cannot open stops them all the same way). */
int cli_parallel_agree(int rc);

/* spt_monte_carlo over the ranks: the same arguments, outputs and returns, the same bits
 * as spt_monte_carlo in one process, on every rank; the message of a failure is in
 * spt_stats_error(w) on rank 0.  Every rank must call it at the same speeds.  o->progress
 * is called on each rank with its own block's progress scaled to N samples.  A rank whose
 * block fails alone (out of memory there) prints why and stops the job (MPI_Abort with
 * exit status 4). */
int cli_monte_carlo(spt_stats *w, const spt_data *nominal, int ntol, const spt_tolerance *tol,
                    const double *R, const spt_mc_options *o, double *mean, double *std,
                    double *se_std, double *crossed, long *lost, long *failed);

#endif
