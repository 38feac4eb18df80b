/* The spintol command: shared pieces of its subcommands. */
#ifndef SPT_CLI_H
#define SPT_CLI_H

#include <stdio.h>

#include "spintol.h"

/* Exit statuses (README and --help say the same).  A failed write of the output is a
 * usage error (1), as a bad -o is. */
enum { EXIT_OK = 0, EXIT_USAGE = 1, EXIT_MODEL = 2, EXIT_NUMERIC = 3, EXIT_NOMEM = 4 };

/* The exit status for a library failure: out of memory (4) or numerical (3). */
int cli_exit_status(int status);

/* Options every computing subcommand takes. */
typedef struct {
    const char *model;   /* MODEL path */
    const char **sets;   /* --set P=V texts, in order */
    int nsets;
    const char **tols;   /* --tol P=T[%][:dist] texts */
    int ntols;
    const char **wrts;   /* --wrt P */
    int nwrts;
    const char *omega;   /* --omega text */
    const char *output;  /* -o FILE */
    int csv, matrices;
    const char *mc, *seed, *threads; /* --mc N --seed S --threads K */
    const char *quadrature;          /* --quadrature K */
    const char **orders;             /* --order K */
    int norders;
    const char *steps;               /* --steps N */
    spt_problem problem;             /* --problem full|undamped (default full) */
    const char *order_list;          /* --orders K1,K2,... */
    int track;                       /* --track */
} cli_opts;

/* The options a subcommand accepts (cli_parse). */
enum {
    OPT_OMEGA = 1 << 0,    /* --omega W */
    OPT_SET = 1 << 1,      /* --set P=V */
    OPT_TOL = 1 << 2,      /* --tol P=T[%][:dist] */
    OPT_WRT = 1 << 3,      /* --wrt P */
    OPT_CSV = 1 << 4,      /* --csv */
    OPT_MATRICES = 1 << 5, /* --matrices */
    OPT_OUTPUT = 1 << 6,   /* -o, --output FILE */
    OPT_MC = 1 << 7,       /* --mc N, --seed S, --threads K */
    OPT_QUAD = 1 << 8,     /* --quadrature K */
    OPT_ORDER = 1 << 9,    /* --order K, --steps N */
    OPT_SEED = 1 << 10,    /* (the values of --seed, --threads, --steps in getopt) */
    OPT_THREADS = 1 << 11,
    OPT_STEPS = 1 << 12,
    OPT_PROBLEM = 1 << 13, /* --problem full|undamped */
    OPT_ORDERS = 1 << 14,  /* --orders K1,K2,... */
    OPT_TRACK = 1 << 15    /* --track */
};

/* The help text of --problem, the same in every command that takes it. */
#define CLI_PROBLEM_HELP                                                                   \
    "  --problem P       full (default): the full linearized problem\n"                    \
    "                    (s^2 M^ + s C^ + K^) x = 0, with the gyroscopic and damping\n"      \
    "                    matrix C^; undamped: K^ phi = lambda M^ phi (the paper's Eq. 16,\n"  \
    "                    C^ ignored: the output of earlier versions)\n"

#define CLI_HELP_DONE (-1) /* cli_parse printed --help: exit 0 */

/* Parse argv (argv[0] = the subcommand) with getopt_long: the options in `allowed`,
 * --help (prints help to stdout) and one MODEL.  EXIT_OK, EXIT_USAGE or CLI_HELP_DONE. */
int cli_parse(int argc, char **argv, unsigned allowed, const char *help, cli_opts *o);
/* Free the lists cli_parse filled. */
void cli_opts_free(cli_opts *o);

/* One subcommand: parses its own options from argv (argv[0] = its name). */
int cmd_check(int argc, char **argv);
int cmd_modes(int argc, char **argv);
int cmd_sens(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_critical(int argc, char **argv);
int cmd_campbell(int argc, char **argv);

/* Print "spintol: message" to stderr; returns status. */
int cli_error(int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* An error record as "source:line:column: text" into buf (at most len bytes), leaving
 * out the line and column when 0 and the source when empty: the one place the command
 * formats a location. */
void cli_format_error(char *buf, size_t len, const spt_error *e);
/* Print it, and a newline, to stderr; returns status. */
int cli_report(int status, const spt_error *e);

/* Append an option argument to a growing list (exits on out of memory). */
void cli_push(const char ***list, int *count, const char *arg);

/* Load the model (errors: FILE:LINE:COL: text on stderr); NULL and *exit_status on
 * failure. */
spt_model *cli_load(const cli_opts *o, int *exit_status);

/* A workspace with the --set values applied; NULL and *exit_status on failure. */
spt_data *cli_data(const spt_model *m, const cli_opts *o, int *exit_status);

/* A constant from the command line (a number, or a formula of numbers, pi and
 * functions); what names the option in messages.  EXIT_OK or EXIT_USAGE. */
int cli_number(const char *text, const char *what, double *value);

/* Parameter index by name for option `what`; -1 (after a message) if unknown.
 * allow_omega: Omega (index 0) is accepted. */
int cli_param(const spt_model *m, const char *name, const char *what, int allow_omega);

/* The tolerances: the model's, then each --tol added or overriding by parameter.
 * *out: malloc'ed array (free it), *count its length.  EXIT_OK or EXIT_USAGE. */
int cli_tolerances(const spt_model *m, const cli_opts *o, spt_tolerance **out, int *count);

/* A number at full precision (%.17g); non-finite values print as `bad` (e.g. "" in
 * CSV): never NaN or inf. */
void cli_num(FILE *f, double v, const char *bad);
/* v as printf's "%.17g" writes it, into buf (CLI_NUM_LEN bytes, some beyond the text
 * written over); its length (src/cli/number.c: exact digits without printf). */
#define CLI_NUM_LEN 48
int cli_format(double v, char *buf);

/* A whole number >= lo from option `what`.  EXIT_OK or EXIT_USAGE. */
int cli_count(const char *text, const char *what, long lo, long *value);
/* The same in [lo, hi]: a value out of range is refused, never clamped. */
int cli_count_in(const char *text, const char *what, long lo, long hi, long *value);

/* Refuse (EXIT_MODEL, "FILE: message" with the estimate) a model whose workspace would
 * exceed SPT_MAX_WORKSPACE, before anything is allocated.  EXIT_OK otherwise. */
int cli_workspace(const spt_model *m, const char *path);
/* A byte count for people: "3.2 MiB". */
void cli_bytes(FILE *f, double bytes);

/* The correlation matrix (ntol x ntol, malloc'ed into *R) of these tolerances from the
 * model's `correlation:`; EXIT_MODEL (FILE:LINE:COL: text on stderr, FILE = path) if it
 * is not positive semi-definite. */
int cli_correlation(const spt_model *m, const char *path, int ntol, const spt_tolerance *tol,
                    double **R);

/* A number for people to read (%.15g), in summaries such as `check`. */
void cli_show(FILE *f, double v, const char *bad);

/* The speeds of --omega A:B:STEP: Omega = a + i step for i = 0 .. count - 1, count =
 * round((B - A)/STEP) + 1 (none beyond B; A:A:STEP is one speed), at most max_count.
 * EXIT_OK or EXIT_USAGE after a message. */
int cli_range(const char *text, long max_count, double *a, double *step, long *count);

/* Solve the equilibrium at the speed; prints the failure and returns EXIT_NUMERIC. */
int cli_solve(spt_data *d, double omega);

#endif
