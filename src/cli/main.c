/* spintol: the command.  main() dispatches to a subcommand; the helpers here are what
 * the subcommands share (model loading, --set, --tol, numbers). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "src/cli/cli.h"
#include "src/cli/parallel.h"
#include "spintol_io.h"

static const char usage_text[] =
    "usage: spintol COMMAND [OPTIONS] MODEL\n"
    "\n"
    "Natural frequencies of a spinning mechanism described in a YAML model file, their\n"
    "sensitivities to any parameter, and their scatter under tolerances.\n"
    "\n"
    "commands:\n"
    "  check MODEL                      parse and validate; print the tree, joints,\n"
    "                                   parameters and tolerances\n"
    "  modes MODEL --omega W            equilibrium, eigenvalues, frequencies, damping\n"
    "                                   ratios, mode shapes\n"
    "  sens  MODEL --omega W [--wrt P]  total derivatives of q*, lambda_j, freq_j\n"
    "  sweep MODEL --omega A:B:STEP     CSV of frequencies, derivatives and their\n"
    "                                   statistics over a speed range (first order,\n"
    "                                   Monte Carlo, quadrature)\n"
    "  critical MODEL --omega A:B       speeds where a mode goes unstable or resonates\n"
    "                                   with an engine order, with their scatter\n"
    "  campbell MODEL --omega A:B:STEP  the Campbell diagram (PNG, SVG or CSV): tracked\n"
    "                                   frequencies, engine orders, resonances, +-2 sigma\n"
    "\n"
    "modes, sens, sweep and critical solve the full problem (s^2 M^ + s C^ + K^) x = 0\n"
    "with its gyroscopic and damping terms C^ (--problem full, the default), or the\n"
    "undamped K^ phi = lambda M^ phi (--problem undamped).\n"
    "\n"
    "'spintol COMMAND --help' describes each command.  Output (data) goes to stdout,\n"
    "messages to stderr.  Exit status: 0 ok, 1 usage, 2 model error, 3 numerical failure,\n"
    "4 out of memory; a write error on the output (a full disk) is 1.\n"
    "The model format and its limits: docs/model-format.md.\n";

int cli_exit_status(int status)
{
    return status == SPT_ENOMEM ? EXIT_NOMEM : EXIT_NUMERIC;
}

int cli_error(int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("spintol: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return status;
}

void cli_format_error(char *buf, size_t len, const spt_error *e)
{
    char where[SPT_ERROR_SOURCE + 32] = "";
    size_t used = 0;
    if (e->source[0])
        used += (size_t)snprintf(where, sizeof where, "%s:", e->source);
    if (e->line > 0 && used < sizeof where)
        used += (size_t)snprintf(where + used, sizeof where - used, "%d:", e->line);
    if (e->line > 0 && e->column > 0 && used < sizeof where)
        snprintf(where + used, sizeof where - used, "%d:", e->column);
    snprintf(buf, len, "%s%s%s", where, where[0] ? " " : "", e->text);
}

int cli_report(int status, const spt_error *e)
{
    char buf[SPT_ERROR_SOURCE + SPT_ERROR_TEXT + 64];
    cli_format_error(buf, sizeof buf, e);
    fprintf(stderr, "%s\n", buf);
    return status;
}

void cli_push(const char ***list, int *count, const char *arg)
{
    const char **nl = realloc(*list, (size_t)(*count + 1) * sizeof *nl);
    if (!nl) {
        cli_error(EXIT_NOMEM, "out of memory");
        exit(EXIT_NOMEM);
    }
    nl[(*count)++] = arg;
    *list = nl;
}

int cli_parse(int argc, char **argv, unsigned allowed, const char *help, cli_opts *o)
{
    static const struct option all[] = {
        {"omega", required_argument, NULL, OPT_OMEGA},
        {"set", required_argument, NULL, OPT_SET},
        {"tol", required_argument, NULL, OPT_TOL},
        {"wrt", required_argument, NULL, OPT_WRT},
        {"csv", no_argument, NULL, OPT_CSV},
        {"matrices", no_argument, NULL, OPT_MATRICES},
        {"output", required_argument, NULL, OPT_OUTPUT},
        {"mc", required_argument, NULL, OPT_MC},
        {"seed", required_argument, NULL, OPT_SEED},
        {"threads", required_argument, NULL, OPT_THREADS},
        {"quadrature", required_argument, NULL, OPT_QUAD},
        {"order", required_argument, NULL, OPT_ORDER},
        {"steps", required_argument, NULL, OPT_STEPS},
        {"problem", required_argument, NULL, OPT_PROBLEM},
        {"orders", required_argument, NULL, OPT_ORDERS},
        {"track", no_argument, NULL, OPT_TRACK},
    };
    struct option longopts[sizeof all / sizeof *all + 2];
    int n = 0;
    /* --seed and --threads come with --mc, --steps with --order */
    if (allowed & OPT_MC)
        allowed |= OPT_SEED | OPT_THREADS;
    if (allowed & OPT_ORDER)
        allowed |= OPT_STEPS;
    for (size_t i = 0; i < sizeof all / sizeof *all; i++)
        if (allowed & (unsigned)all[i].val)
            longopts[n++] = all[i];
    longopts[n++] = (struct option){"help", no_argument, NULL, 'h'};
    longopts[n] = (struct option){NULL, 0, NULL, 0};
    const char *shortopts = allowed & OPT_OUTPUT ? "ho:" : "h";
    memset(o, 0, sizeof *o);
    o->problem = SPT_PROBLEM_FULL;
    optind = 1;
    int c;
    while ((c = getopt_long(argc, argv, shortopts, longopts, NULL)) != -1) {
        switch (c) {
        case 'h':
            fputs(help, stdout);
            return CLI_HELP_DONE;
        case OPT_OMEGA:
            o->omega = optarg;
            break;
        case OPT_SET:
            cli_push(&o->sets, &o->nsets, optarg);
            break;
        case OPT_TOL:
            cli_push(&o->tols, &o->ntols, optarg);
            break;
        case OPT_WRT:
            cli_push(&o->wrts, &o->nwrts, optarg);
            break;
        case OPT_CSV:
            o->csv = 1;
            break;
        case OPT_MATRICES:
            o->matrices = 1;
            break;
        case 'o':
        case OPT_OUTPUT:
            o->output = optarg;
            break;
        case OPT_MC:
            o->mc = optarg;
            break;
        case OPT_SEED:
            o->seed = optarg;
            break;
        case OPT_THREADS:
            o->threads = optarg;
            break;
        case OPT_QUAD:
            o->quadrature = optarg;
            break;
        case OPT_ORDER:
            cli_push(&o->orders, &o->norders, optarg);
            break;
        case OPT_STEPS:
            o->steps = optarg;
            break;
        case OPT_PROBLEM:
            if (!strcmp(optarg, "full"))
                o->problem = SPT_PROBLEM_FULL;
            else if (!strcmp(optarg, "undamped"))
                o->problem = SPT_PROBLEM_UNDAMPED;
            else
                return cli_error(EXIT_USAGE, "%s: --problem '%s': expected full or undamped "
                                 "(see 'spintol %s --help')", argv[0], optarg, argv[0]);
            break;
        case OPT_ORDERS:
            o->order_list = optarg;
            break;
        case OPT_TRACK:
            o->track = 1;
            break;
        default: /* getopt_long has said what is wrong */
            fprintf(stderr, "see 'spintol %s --help'\n", argv[0]);
            return EXIT_USAGE;
        }
    }
    if (optind >= argc)
        return cli_error(EXIT_USAGE, "%s: no MODEL file (see 'spintol %s --help')", argv[0],
                         argv[0]);
    if (optind + 1 < argc)
        return cli_error(EXIT_USAGE, "%s: one MODEL file, not also '%s'", argv[0],
                         argv[optind + 1]);
    o->model = argv[optind];
    if ((allowed & OPT_OMEGA) && !o->omega)
        return cli_error(EXIT_USAGE, "%s: --omega is required (see 'spintol %s --help')",
                         argv[0], argv[0]);
    return EXIT_OK;
}

void cli_opts_free(cli_opts *o)
{
    free(o->sets);
    free(o->tols);
    free(o->wrts);
    free(o->orders);
    memset(o, 0, sizeof *o);
}

spt_model *cli_load(const cli_opts *o, int *exit_status)
{
    spt_error err;
    spt_model *m = spt_load_model(o->model, &err);
    if (!m) {
        *exit_status = cli_report(err.status == SPT_ENOMEM ? EXIT_NOMEM : EXIT_MODEL, &err);
        return NULL;
    }
    return m;
}

int cli_number(const char *text, const char *what, double *value)
{
    char msg[512];
    int col = 0;
    if (spt_io_constant(text, value, &col, msg, sizeof msg))
        return cli_error(EXIT_USAGE, "%s '%s': %s", what, text, msg);
    return EXIT_OK;
}

/* "m, L1, L2": the parameter names, for messages. */
static void param_list(const spt_model *m, char *buf, size_t len)
{
    buf[0] = '\0';
    for (int i = 1; i < spt_nparam(m); i++) {
        size_t used = strlen(buf);
        snprintf(buf + used, len - used, "%s%s", i > 1 ? ", " : "", spt_param_name(m, i));
    }
    if (!buf[0])
        snprintf(buf, len, "none");
}

int cli_param(const spt_model *m, const char *name, const char *what, int allow_omega)
{
    int p = spt_param_index(m, name);
    if (p > 0 || (p == 0 && allow_omega))
        return p;
    char names[512];
    param_list(m, names, sizeof names);
    if (p == 0)
        cli_error(EXIT_USAGE, "%s: Omega is the speed: set it with --omega", what);
    else
        cli_error(EXIT_USAGE, "%s: unknown parameter '%s' (the model's parameters: %s)", what,
                  name, names);
    return -1;
}

/* "P=VALUE": the name (copied into name) and the value text. */
static const char *split_assignment(const char *arg, char *name, size_t len)
{
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || (size_t)(eq - arg) >= len)
        return NULL;
    memcpy(name, arg, (size_t)(eq - arg));
    name[eq - arg] = '\0';
    return eq + 1;
}

void cli_bytes(FILE *f, double bytes)
{
    static const char *const unit[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int u = 0;
    while (bytes >= 1024 && u < 6)
        bytes /= 1024, u++;
    fprintf(f, u ? "%.1f %s" : "%.0f %s", bytes, unit[u]);
}

int cli_workspace(const spt_model *m, const char *path)
{
    double bytes = spt_workspace_bytes(m);
    if (bytes <= (double)SPT_MAX_WORKSPACE)
        return EXIT_OK;
    int n = spt_nfree(m);
    fprintf(stderr, "%s: too large for the dense solvers: %d free joints need a workspace of "
            "about ", path, n);
    cli_bytes(stderr, bytes);
    fprintf(stderr, " (dense %d x %d matrices of doubles and the full problem's %d x %d "
            "ones), more than the limit of 4 GiB\n", n, n, 2 * n, 2 * n);
    return EXIT_MODEL;
}

spt_data *cli_data(const spt_model *m, const cli_opts *o, int *exit_status)
{
    if ((*exit_status = cli_workspace(m, o->model)))
        return NULL;
    spt_data *d = spt_data_create(m);
    if (!d) {
        *exit_status = cli_error(EXIT_NOMEM, "out of memory");
        return NULL;
    }
    for (int i = 0; i < o->nsets; i++) {
        char name[256], what[300];
        const char *value = split_assignment(o->sets[i], name, sizeof name);
        double v;
        if (!value) {
            *exit_status = cli_error(EXIT_USAGE, "--set '%s': expected P=VALUE", o->sets[i]);
            goto fail;
        }
        snprintf(what, sizeof what, "--set %s", name);
        int p = cli_param(m, name, what, 0);
        if (p < 0 || cli_number(value, what, &v)) {
            *exit_status = EXIT_USAGE;
            goto fail;
        }
        if (spt_set_param(d, p, v)) {
            *exit_status = cli_error(EXIT_USAGE, "%s: %s", what, spt_data_error(d));
            goto fail;
        }
    }
    /* the values must make a valid model, as in the file; the file's own values are
     * checked again for what the loader does not compute (overflowing mass properties) */
    if (spt_validate(d)) {
        /* the record has the joint's or body's place in the file */
        static const char what[] = "with the --set values: ";
        spt_error e = *spt_data_last_error(d);
        snprintf(e.source, sizeof e.source, "%s", o->model);
        snprintf(e.text, sizeof e.text, "%s%.*s", o->nsets > 0 ? what : "",
                 (int)(sizeof e.text - sizeof what), spt_data_last_error(d)->text);
        *exit_status = cli_report(EXIT_MODEL, &e);
        goto fail;
    }
    return d;
fail:
    spt_data_free(d);
    return NULL;
}

/* "T", "T%", "T:uniform", "T%:normal" -> tol, relative, dist. */
static int parse_tolerance(const char *text, const char *what, spt_tolerance *t)
{
    char buf[256];
    if (strlen(text) >= sizeof buf)
        return cli_error(EXIT_USAGE, "%s: too long", what);
    strcpy(buf, text);
    t->dist = SPT_DIST_NORMAL;
    char *colon = strchr(buf, ':');
    if (colon) {
        *colon = '\0';
        if (strcmp(colon + 1, "uniform") == 0)
            t->dist = SPT_DIST_UNIFORM;
        else if (strcmp(colon + 1, "normal") != 0)
            return cli_error(EXIT_USAGE, "%s: unknown distribution '%s' (normal or uniform)",
                             what, colon + 1);
    }
    size_t len = strlen(buf);
    t->relative = len > 0 && buf[len - 1] == '%';
    if (t->relative)
        buf[len - 1] = '\0';
    if (cli_number(buf, what, &t->tol))
        return EXIT_USAGE;
    if (t->tol < 0)
        return cli_error(EXIT_USAGE, "%s: a tolerance is a half-width T >= 0", what);
    if (t->relative)
        t->tol /= 100;
    return EXIT_OK;
}

int cli_tolerances(const spt_model *m, const cli_opts *o, spt_tolerance **out, int *count)
{
    int nfile = spt_ntolerance(m), n = 0;
    spt_tolerance *t = malloc((size_t)(nfile + o->ntols + 1) * sizeof *t);
    if (!t)
        return cli_error(EXIT_NOMEM, "out of memory");
    for (int i = 0; i < nfile; i++)
        t[n++] = *spt_tolerance_at(m, i);
    for (int i = 0; i < o->ntols; i++) {
        char name[256], what[300];
        const char *value = split_assignment(o->tols[i], name, sizeof name);
        if (!value) {
            free(t);
            return cli_error(EXIT_USAGE, "--tol '%s': expected P=T, P=T%% or P=T:uniform",
                             o->tols[i]);
        }
        snprintf(what, sizeof what, "--tol %s", name);
        spt_tolerance tol;
        tol.param = cli_param(m, name, what, 0);
        if (tol.param < 0 || parse_tolerance(value, what, &tol)) {
            free(t);
            return EXIT_USAGE;
        }
        /* The command line overrides the file's tolerance on the same parameter. */
        int k = 0;
        while (k < n && t[k].param != tol.param)
            k++;
        t[k] = tol;
        if (k == n)
            n++;
    }
    *out = t;
    *count = n;
    return EXIT_OK;
}

void cli_num(FILE *f, double v, const char *bad)
{
    if (!isfinite(v)) {
        fputs(bad, f);
        return;
    }
    /* full precision (%.17g): reads back as the same double */
    char buf[CLI_NUM_LEN];
    fwrite(buf, 1, (size_t)cli_format(v, buf), f);
}

void cli_show(FILE *f, double v, const char *bad)
{
    if (!isfinite(v))
        fputs(bad, f);
    else
        fprintf(f, "%.15g", v); /* for people: 0.03, not 0.029999999999999999 */
}

int cli_count(const char *text, const char *what, long lo, long *value)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end || errno || v < lo)
        return cli_error(EXIT_USAGE, "%s '%s': expected a whole number >= %ld", what, text,
                         lo);
    *value = v;
    return EXIT_OK;
}

int cli_count_in(const char *text, const char *what, long lo, long hi, long *value)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end || (errno && errno != ERANGE))
        return cli_error(EXIT_USAGE, "%s '%s': expected a whole number from %ld to %ld", what,
                         text, lo, hi);
    if (errno == ERANGE || v < lo || v > hi)
        return cli_error(EXIT_USAGE, "%s '%s': out of range: from %ld to %ld", what, text, lo,
                         hi);
    *value = v;
    return EXIT_OK;
}

int cli_correlation(const spt_model *m, const char *path, int ntol, const spt_tolerance *tol,
                    double **R)
{
    *R = malloc(((size_t)ntol * ntol + 1) * sizeof **R);
    if (!*R)
        return cli_error(EXIT_NOMEM, "out of memory");
    spt_error e;
    if (spt_correlation_matrix(m, ntol, tol, *R, &e) != SPT_OK) {
        /* the record has the place of the model's correlations: in this file */
        size_t used = strlen(e.text);
        snprintf(e.source, sizeof e.source, "%s", path);
        snprintf(e.text + used, sizeof e.text - used, " (with the tolerances of this run)");
        return cli_report(EXIT_MODEL, &e);
    }
    return EXIT_OK;
}

int cli_range(const char *text, long max_count, double *a, double *step, long *count)
{
    char buf[256];
    if (strlen(text) >= sizeof buf)
        return cli_error(EXIT_USAGE, "--omega: too long");
    strcpy(buf, text);
    char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    if (!c1 || !c2)
        return cli_error(EXIT_USAGE, "--omega '%s': expected A:B:STEP, e.g. 0:6:0.01", text);
    *c1 = *c2 = '\0';
    double b;
    if (cli_number(buf, "--omega A", a) || cli_number(c1 + 1, "--omega B", &b) ||
        cli_number(c2 + 1, "--omega STEP", step))
        return EXIT_USAGE;
    if (b == *a) {
        *count = 1;
        return EXIT_OK;
    }
    double steps = (b - *a) / *step;
    if (*step == 0 || !(steps >= 0) || !isfinite(steps))
        return cli_error(EXIT_USAGE, "--omega '%s': STEP must be non-zero and lead from A "
                         "to B", text);
    if (steps >= (double)max_count)
        return cli_error(EXIT_USAGE, "--omega '%s': more than %ld speeds", text, max_count);
    /* round() for ranges that are whole multiples of STEP up to float noise; otherwise the
     * last speed stays at or below B */
    double r = round(steps);
    *count = (long)(fabs(steps - r) <= 1e-9 * (r > 1 ? r : 1) ? r : floor(steps)) + 1;
    return EXIT_OK;
}

int cli_solve(spt_data *d, double omega)
{
    int rc = spt_set_omega(d, omega);
    if (!rc)
        rc = spt_equilibrium(d, NULL);
    if (rc) {
        const char *msg = spt_data_error(d);
        return cli_error(cli_exit_status(rc), "at Omega = %.17g: %s", omega,
                         msg && *msg ? msg : spt_strerror(rc));
    }
    return EXIT_OK;
}

/* The data went to stdout: a write that failed (a full disk, a closed pipe's EPIPE is a
 * signal before this) must not end as success.  fclose flushes and reports it. */
static int close_stdout(int rc)
{
    int bad = ferror(stdout);
    errno = 0;
    if (fclose(stdout) != 0 || bad) {
        cli_error(EXIT_USAGE, "cannot write the output: %s",
                  errno ? strerror(errno) : "write error");
        return EXIT_USAGE;
    }
    return rc;
}

static int dispatch(int argc, char **argv);

/* Under mpirun (build/spintol-mpi) every rank runs the command; src/cli/parallel.h. */
int main(int argc, char **argv)
{
    cli_parallel_init(&argc, &argv);
    return cli_parallel_finalize(close_stdout(dispatch(argc, argv)));
}

static int dispatch(int argc, char **argv)
{
    static const struct {
        const char *name;
        int (*run)(int, char **);
    } commands[] = {
        {"check", cmd_check}, {"modes", cmd_modes},       {"sens", cmd_sens},
        {"sweep", cmd_sweep}, {"critical", cmd_critical}, {"campbell", cmd_campbell}};
    if (argc < 2)
        return cli_error(EXIT_USAGE, "no command\n%s", usage_text);
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        if (!strcmp(cmd, "help") && argc > 2) {
            /* "spintol help sweep" = "spintol sweep --help" */
            static char help[] = "--help";
            char *args[] = {argv[2], help, NULL};
            for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
                if (!strcmp(argv[2], commands[i].name))
                    return commands[i].run(2, args);
            return cli_error(EXIT_USAGE, "unknown command '%s'\n%s", argv[2], usage_text);
        }
        fputs(usage_text, stdout);
        return EXIT_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
        if (!strcmp(cmd, commands[i].name))
            return commands[i].run(argc - 1, argv + 1);
    return cli_error(EXIT_USAGE, "unknown command '%s'\n%s", cmd, usage_text);
}
