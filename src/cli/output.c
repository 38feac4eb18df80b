/* -o FILE written atomically (src/cli/output.h): a temporary sibling renamed over FILE
 * at the end, removed by a signal handler when the command is killed; links followed,
 * FIFOs and devices written straight into. */
/* realpath() is XSI */
#define _XOPEN_SOURCE 700
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "src/cli/cli.h"
#include "src/cli/output.h"
#include "src/cli/parallel.h"

/* The temporary output file, removed by the signal handler and at exit (an exit from
 * inside a library, such as libgomp's when it cannot start a thread, included); one
 * per process. */
static char *tmp_path;
static volatile sig_atomic_t tmp_live;

static void remove_temp(void)
{
    if (tmp_live && tmp_path) {
        unlink(tmp_path);
        tmp_live = 0;
    }
}

static void on_signal(int sig)
{
    if (tmp_live)
        unlink(tmp_path);
    /* Die of the signal, as the shell expects: default action, delivered on return. */
    struct sigaction dfl;
    memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(sig, &dfl, NULL);
    raise(sig);
}

/* A crash is a way out too.  The temporary goes, then the handler there was before (a
 * sanitizer's, or the default core dump) gets the fault: returning re-executes the
 * faulting instruction; a signal sent by kill() is raised again instead. */
static const int crash_signal[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL};
#define NCRASH ((int)(sizeof crash_signal / sizeof *crash_signal))
static struct sigaction crash_before[NCRASH];

static void on_crash(int sig, siginfo_t *info, void *context)
{
    (void)context;
    if (tmp_live)
        unlink(tmp_path);
    tmp_live = 0;
    for (int k = 0; k < NCRASH; k++)
        if (crash_signal[k] == sig)
            sigaction(sig, &crash_before[k], NULL);
    if (info->si_code <= 0) /* SI_USER, SI_TKILL: not a fault */
        raise(sig);
}

static void catch_signals(void)
{
    /* SIGABRT: abort(), a library's last word */
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGXCPU, SIGXFSZ,
                               SIGABRT};
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    for (size_t i = 0; i < sizeof sigs / sizeof *sigs; i++)
        sigaction(sigs[i], &sa, NULL);
    struct sigaction crash;
    memset(&crash, 0, sizeof crash);
    crash.sa_sigaction = on_crash;
    crash.sa_flags = SA_SIGINFO;
    sigemptyset(&crash.sa_mask);
    for (int k = 0; k < NCRASH; k++)
        sigaction(crash_signal[k], &crash, &crash_before[k]);
    static int registered;
    if (!registered++)
        atexit(remove_temp);
}

/* Open FILE's temporary sibling, with the permissions of the FILE it replaces (600
 * stays 600), or those a new FILE would get. */
static FILE *open_temp(const char *path)
{
    struct stat old;
    int replaces = stat(path, &old) == 0 && S_ISREG(old.st_mode);
    size_t len = strlen(path) + 16;
    tmp_path = malloc(len);
    if (!tmp_path)
        return NULL;
    snprintf(tmp_path, len, "%s.tmpXXXXXX", path);
    /* no signal between the file's creation and tmp_live: the handler must know it */
    sigset_t all, before;
    sigfillset(&all);
    sigprocmask(SIG_BLOCK, &all, &before);
    int fd = mkstemp(tmp_path);
    if (fd >= 0)
        tmp_live = 1;
    sigprocmask(SIG_SETMASK, &before, NULL);
    if (fd < 0)
        return NULL;
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, replaces ? old.st_mode & 07777 : 0666 & ~mask) != 0) {
        /* not fatal: the file stays private */
    }
    FILE *f = fdopen(fd, "w");
    if (!f) {
        close(fd);
        unlink(tmp_path);
        tmp_live = 0;
    }
    return f;
}

/* The temporary file is gone (renamed or removed). */
static void temp_done(void)
{
    tmp_live = 0;
    free(tmp_path);
    tmp_path = NULL;
}

/* Where -o FILE really goes: through a symbolic link to its target (the link stays), and
 * straight into anything that is not a regular file (a FIFO, /dev/stdout), which a
 * rename would replace.  *resolved: malloc'ed path or NULL. */
static const char *output_target(const char *path, char **resolved, int *direct)
{
    struct stat st;
    *resolved = NULL;
    *direct = stat(path, &st) == 0 && !S_ISREG(st.st_mode); /* follows links */
    if (!*direct && lstat(path, &st) == 0 && S_ISLNK(st.st_mode)) {
        *resolved = realpath(path, NULL);
        if (!*resolved)
            return NULL; /* a dangling link */
        path = *resolved;
    }
    return path;
}

/* cli_output_open on this process. */
static int open_output(cli_output *out, const char *path)
{
    memset(out, 0, sizeof *out);
    out->f = stdout;
    out->name = path;
    if (!path || strcmp(path, "-") == 0)
        return EXIT_OK;
    out->target = output_target(path, &out->resolved, &out->direct);
    if (!out->target)
        return cli_error(EXIT_USAGE, "-o %s: a link to nowhere", path);
    if (out->direct) {
        out->f = fopen(out->target, "w");
        if (!out->f) {
            cli_output_abort(out);
            return cli_error(EXIT_USAGE, "-o %s: cannot write there", path);
        }
        return EXIT_OK;
    }
    catch_signals();
    out->f = open_temp(out->target);
    if (!out->f) {
        cli_output_abort(out);
        return cli_error(EXIT_USAGE, "-o %s: cannot create a file there", path);
    }
    return EXIT_OK;
}

/* Under MPI only rank 0 writes (the others write to /dev/null), and the ranks agree on
 * the result: an output rank 0 cannot open stops every rank alike. */
int cli_output_open(cli_output *out, const char *path)
{
    int rc = open_output(out, cli_parallel_rank() == 0 ? path : "/dev/null");
    int all = cli_parallel_agree(rc);
    if (all && !rc)
        cli_output_abort(out);
    return all;
}

void cli_output_abort(cli_output *out)
{
    if (out->f && out->f != stdout) {
        fclose(out->f);
        if (!out->direct)
            unlink(tmp_path);
    }
    if (!out->direct && out->target)
        temp_done();
    out->f = NULL;
    free(out->resolved);
    out->resolved = NULL;
}

int cli_output_commit(cli_output *out, int rc)
{
    FILE *f = out->f;
    if (f == stdout) { /* main() closes it and says so if a write failed */
        out->f = NULL;
        return rc;
    }
    int bad;
    if (out->direct) { /* a FIFO or a device: no fsync, no rename */
        bad = fclose(f) != 0;
    } else {
        bad = fflush(f) != 0 || fsync(fileno(f)) != 0;
        bad = fclose(f) != 0 || bad;
        if (bad || rename(tmp_path, out->target) != 0) {
            unlink(tmp_path);
            bad = 1;
        }
        temp_done();
    }
    out->f = NULL;
    free(out->resolved);
    out->resolved = NULL;
    if (bad)
        return cli_error(EXIT_USAGE, out->direct ? "-o %s: cannot write" : "-o %s: cannot "
                         "write the file", out->name);
    return rc;
}
