/* The command over MPI ranks (make mpi: build/spintol-mpi, src/cli/parallel.c): under
 * mpirun -np 1, 2, 3 the sweep's CSV is byte for byte build/spintol's with the same
 * arguments (Monte Carlo, quadrature, first order, OpenMP threads in the ranks, failing
 * speeds and samples, lost parts, a rank with no samples) and so is the exit status; a
 * rank that dies, an interrupted mpirun or ranks that disagree fail loudly and leave no
 * file.  Skipped, with the reason, when build/spintol-mpi or mpirun is not there. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "suites.h"
#include "tests/fixtures.h"

/* mpirun and its flags (make test-mpi passes the Makefile's MPIRUN). */
static const char *mpirun(void)
{
    const char *p = getenv("MPIRUN");
    return p && *p ? p
                   : "mpirun --oversubscribe --allow-run-as-root --mca "
                     "btl_vader_single_copy_mechanism none";
}

/* build/spintol-mpi: $SPINTOL_MPI, or beside $SPINTOL. */
static const char *spintol_mpi(void)
{
    static char path[512];
    const char *p = getenv("SPINTOL_MPI");
    if (p && *p)
        return p;
    const char *s = fx_spintol(), *slash = strrchr(s, '/');
    snprintf(path, sizeof path, "%.*sspintol-mpi", slash ? (int)(slash - s + 1) : 0, s);
    return path;
}

/* 1 if the MPI build and mpirun are there; else 0 after saying why. */
static int mpi_ready(const char *test)
{
    char cmd[600], first[256];
    if (access(spintol_mpi(), X_OK) != 0) {
        printf("%s: skipped: %s not built (make mpi)\n", test, spintol_mpi());
        return 0;
    }
    sscanf(mpirun(), "%255s", first);
    snprintf(cmd, sizeof cmd, "command -v '%s' >/dev/null 2>&1", first);
    if (system(cmd) != 0) {
        printf("%s: skipped: no %s (Debian: make deps)\n", test, first);
        return 0;
    }
    return 1;
}

static char scratch[64];

static void setup(void)
{
    fx_scratch(scratch);
}

static void teardown(void)
{
    fx_scratch_remove(scratch);
}

/* Run a shell command from the project root, stdin /dev/null, stdout and stderr into
 * *out and *err (if not NULL; free them).  The exit status, or 128 + signal. */
static int sh(const char *command, char **out, char **err)
{
    char cmd[4096], o[128], e[128];
    snprintf(o, sizeof o, "%s/stdout", scratch);
    snprintf(e, sizeof e, "%s/stderr", scratch);
    snprintf(cmd, sizeof cmd, "{ %s; } >'%s' 2>'%s' </dev/null", command, o, e);
    int st = system(cmd);
    ck_assert_int_ne(st, -1);
    if (out)
        *out = fx_read_file(o);
    if (err)
        *err = fx_read_file(e);
    unlink(o);
    unlink(e);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* `spintol ARGS` and `mpirun -np K spintol-mpi ARGS` for K = 1, 2, 3 (with extra mpirun
 * arguments): the same stdout, byte for byte, and the same exit status, which is
 * returned. */
static int same_for_any_ranks(const char *args)
{
    char cmd[2048], *want, *got, *err;
    snprintf(cmd, sizeof cmd, "%s %s", fx_spintol(), args);
    int want_rc = sh(cmd, &want, NULL);
    ck_assert_msg(strncmp(want, "Omega,", 6) == 0, "%s: no CSV:\n%s", cmd, want);
    for (int K = 1; K <= 3; K++) {
        snprintf(cmd, sizeof cmd, "%s -np %d %s %s", mpirun(), K, spintol_mpi(), args);
        int rc = sh(cmd, &got, &err);
        ck_assert_msg(rc == want_rc, "%s: exit %d, not %d; stderr:\n%s", cmd, rc, want_rc, err);
        ck_assert_msg(strcmp(got, want) == 0, "%s: another CSV (%zu bytes, not %zu)", cmd,
                      strlen(got), strlen(want));
        free(got);
        free(err);
    }
    free(want);
    return want_rc;
}

/* The command, then quadrature and first order beside Monte Carlo with OpenMP
 * threads in every rank. */
START_TEST(test_mpi_same_csv)
{
    if (!mpi_ready("test_mpi_same_csv"))
        return;
    ck_assert_int_eq(same_for_any_ranks("sweep examples/double_pendulum.yaml --omega 2:3:0.25 "
                                        "--tol L1=3% --mc 200 --seed 7"),
                     0);
    ck_assert_int_eq(same_for_any_ranks("sweep examples/double_pendulum.yaml --omega 2.5:2.8:0.1 "
                                        "--mc 100 --seed 12345678901234567890 --threads 2 "
                                        "--quadrature 5"),
                     0);
    ck_assert_int_eq(same_for_any_ranks("sweep examples/simple_pendulum.yaml --omega 3.7:3.9:0.05"),
                     0);
}
END_TEST

/* -o FILE under mpirun: the file rank 0 writes, alone in its folder (the other ranks
 * write to /dev/null, no temporary file is left). */
START_TEST(test_mpi_output_file)
{
    if (!mpi_ready("test_mpi_output_file"))
        return;
    const char *args = "sweep examples/double_pendulum.yaml --omega 2:3:0.25 --mc 200 --seed 7";
    char cmd[2048], dir[128], *want, *out;
    snprintf(cmd, sizeof cmd, "%s %s", fx_spintol(), args);
    ck_assert_int_eq(sh(cmd, &want, NULL), 0);
    snprintf(dir, sizeof dir, "%s/out", scratch);
    ck_assert_int_eq(mkdir(dir, 0755), 0);
    snprintf(cmd, sizeof cmd, "%s -np 3 %s %s -o %s/sweep.csv && ls -A %s", mpirun(),
             spintol_mpi(), args, dir, dir);
    ck_assert_int_eq(sh(cmd, &out, NULL), 0);
    ck_assert_str_eq(out, "sweep.csv\n");
    free(out);
    snprintf(cmd, sizeof cmd, "%s/sweep.csv", dir);
    char *got = fx_read_file(cmd);
    ck_assert_ptr_nonnull(got);
    ck_assert(strcmp(got, want) == 0);
    free(got);
    free(want);
}
END_TEST

/* A rod whose spring is not finite for L <= 0.99: a sixth of the samples fail (left out,
 * said on stderr), and with 2 samples and seed 2 too few solve at every speed (status
 * says so, exit 3; with 3 ranks rank 0 has no sample). */
static const char failing_spring[] =
    "parameters: {m: 3, L: 1}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: bar\n"
    "    joint: {name: theta, parent: shaft, axis: [0, 1, 0], stiffness: log(L - 0.99) + 10,\n"
    "            initial: 0.1}\n"
    "    rod: {mass: m, length: L, direction: [0, 0, -1]}\n"
    "tolerances: {L: 3%}\n";

/* A clutch shoe on a radial spring: past √(k/m) = 20 rad/s no equilibrium at all, for
 * the parts (lost, counted as crossed) and then for the nominal one (failed speeds). */
static const char clutch[] =
    "parameters: {m: 0.5, k: 200, r0: 0.05}\n"
    "bodies:\n"
    "  - name: hub\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: shoe\n"
    "    joint: {name: r, type: prismatic, parent: hub, axis: [1, 0, 0], stiffness: k,\n"
    "            rest: r0, initial: r0}\n"
    "    point: {mass: m, at: [0, 0, 0]}\n"
    "tolerances: {k: 6%}\n";

START_TEST(test_mpi_failures)
{
    if (!mpi_ready("test_mpi_failures"))
        return;
    char spring[256], shoe[256], args[600];
    fx_write_file(scratch, "spring.yaml", failing_spring, spring, sizeof spring);
    fx_write_file(scratch, "clutch.yaml", clutch, shoe, sizeof shoe);
    snprintf(args, sizeof args, "sweep %s --omega 2:2.5:0.25 --mc 300 --seed 3 --threads 2",
             spring);
    ck_assert_int_eq(same_for_any_ranks(args), 0);
    snprintf(args, sizeof args, "sweep %s --omega 2:2.5:0.25 --mc 2 --seed 2", spring);
    ck_assert_int_eq(same_for_any_ranks(args), 3);
    snprintf(args, sizeof args, "sweep %s --omega 19:21:0.25 --mc 300 --seed 3", shoe);
    ck_assert_int_eq(same_for_any_ranks(args), 3);
}
END_TEST

/* The number of entries in a folder. */
static int entries(const char *dir)
{
    char cmd[256], *out;
    snprintf(cmd, sizeof cmd, "ls -A '%s' | wc -l", dir);
    ck_assert_int_eq(sh(cmd, &out, NULL), 0);
    int n = atoi(out);
    free(out);
    return n;
}

/* A long sweep into dir/sweep.csv on 2 ranks, rank 1 killed with SIGKILL after `after`
 * seconds (rank_dies), or mpirun sent SIGINT once the temporary file is there.  Long:
 * mpirun may take seconds to pass an interrupt on (it did here, loaded), and a sweep that
 * ends first commits its file (3000 samples a speed took 4 s on two ranks). */
static const char long_sweep[] =
    "sweep examples/double_pendulum.yaml --omega 0:6:0.01 --mc 30000";

START_TEST(test_mpi_rank_dies)
{
    if (!mpi_ready("test_mpi_rank_dies"))
        return;
    char cmd[2048], dir[128], *err;
    snprintf(dir, sizeof dir, "%s/dies", scratch);
    ck_assert_int_eq(mkdir(dir, 0755), 0);
    snprintf(cmd, sizeof cmd,
             "%s -np 2 sh -c 'if [ \"${OMPI_COMM_WORLD_RANK:-$PMI_RANK}\" = 1 ]; then "
             "(sleep 1; kill -9 $$) & fi; exec %s %s -o %s/sweep.csv'",
             mpirun(), spintol_mpi(), long_sweep, dir);
    int rc = sh(cmd, NULL, &err);
    ck_assert_msg(rc != 0, "mpirun exited with 0 though a rank died");
    ck_assert_msg(err[0] != '\0', "mpirun said nothing");
    free(err);
    ck_assert_int_eq(entries(dir), 0);
}
END_TEST

/* Ctrl-C on mpirun: every rank stops, the old FILE stays as it was, nothing else. */
START_TEST(test_mpi_interrupted)
{
    if (!mpi_ready("test_mpi_interrupted"))
        return;
    char cmd[2048], dir[128], path[256];
    snprintf(dir, sizeof dir, "%s/int", scratch);
    ck_assert_int_eq(mkdir(dir, 0755), 0);
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs("an older sweep\n", f);
    fclose(f);
    /* odls_base_sigkill_timeout: mpirun follows its SIGTERM with SIGKILL after 1 s, and on
     * a loaded machine rank 0 can take longer to run its handler (the temporary file then
     * stays: 3 of 4 interrupted runs here with two other builds running); only here, since
     * every job that aborts waits that long */
    snprintf(cmd, sizeof cmd,
             "exec %s --mca odls_base_sigkill_timeout 10 -np 2 %s %s -o %s >/dev/null 2>&1 "
             "</dev/null",
             mpirun(), spintol_mpi(), long_sweep, path);
    pid_t pid = fork();
    ck_assert_int_ge(pid, 0);
    if (pid == 0) {
        setpgid(0, 0);
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    /* wait (at most 20 s) for the temporary file: the sweep is under way */
    for (int i = 0; i < 2000 && entries(dir) == 1; i++) {
        struct timespec ts = {0, 10 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    int under_way = entries(dir) == 2;
    if (!under_way)
        kill(pid, SIGKILL);
    ck_assert_msg(under_way, "no temporary file in 20 s");
    ck_assert_int_eq(kill(pid, SIGINT), 0);
    int st;
    ck_assert_int_eq(waitpid(pid, &st, 0), pid);
    ck_assert_msg(WIFSIGNALED(st) || (WIFEXITED(st) && WEXITSTATUS(st) != 0),
                  "the interrupted mpirun exited with 0");
    /* mpirun may return before its ranks have run their signal handlers (it signals them
     * and leaves): the temporary file goes within moments, not necessarily before */
    for (int i = 0; i < 500 && entries(dir) != 1; i++) {
        struct timespec ts = {0, 10 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    ck_assert_int_eq(entries(dir), 1);
    char *now = fx_read_file(path);
    ck_assert_str_eq(now, "an older sweep\n");
    free(now);
}
END_TEST

/* Ranks that do not run the same sweep stop the job with a message rather than hang or
 * write a wrong CSV: rank 1 with another model file (another nominal point at the first
 * Monte Carlo), rank 1 with no model (it leaves at once, exit 2). */
START_TEST(test_mpi_ranks_disagree)
{
    if (!mpi_ready("test_mpi_ranks_disagree"))
        return;
    char m0[256], m1[256], cmd[2048], *out, *err;
    fx_write_file(scratch, "rank0.yaml", clutch, m0, sizeof m0);
    char other[sizeof clutch + 8];
    snprintf(other, sizeof other, "%s", clutch);
    memcpy(strstr(other, "k: 200"), "k: 201", 6);
    fx_write_file(scratch, "rank1.yaml", other, m1, sizeof m1);
    const char *rank = "${OMPI_COMM_WORLD_RANK:-$PMI_RANK}";
    snprintf(cmd, sizeof cmd, "%s -np 2 sh -c 'exec %s sweep %s/rank%s.yaml --omega 10:12:1 "
             "--mc 50 -o %s/out.csv'", mpirun(), spintol_mpi(), scratch, rank, scratch);
    int rc = sh(cmd, &out, &err);
    ck_assert_int_ne(rc, 0);
    ck_assert_msg(strstr(err, "the ranks disagree") && strstr(err, "nominal points differ"),
                  "%s", err);
    snprintf(cmd, sizeof cmd, "%s/out.csv", scratch);
    ck_assert_int_ne(access(cmd, F_OK), 0);
    free(out);
    free(err);
    snprintf(cmd, sizeof cmd, "%s -np 2 sh -c 'if [ \"%s\" = 1 ]; then m=%s/none.yaml; else "
             "m=%s; fi; exec %s sweep $m --omega 10:12:1 --mc 50'", mpirun(), rank, scratch, m0,
             spintol_mpi());
    rc = sh(cmd, &out, &err);
    ck_assert_int_eq(rc, 2);
    ck_assert_msg(strstr(err, "left the command early") && strstr(err, "exit status 2"), "%s",
                  err);
    ck_assert_str_eq(out, "");
    free(out);
    free(err);
}
END_TEST

Suite *mpi_suite(void)
{
    Suite *s = suite_create("mpi");
    TCase *tc = tcase_create("mpi");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_mpi_same_csv);
    tcase_add_test(tc, test_mpi_output_file);
    tcase_add_test(tc, test_mpi_failures);
    tcase_add_test(tc, test_mpi_rank_dies);
    tcase_add_test(tc, test_mpi_interrupted);
    tcase_add_test(tc, test_mpi_ranks_disagree);
    suite_add_tcase(s, tc);
    return s;
}
