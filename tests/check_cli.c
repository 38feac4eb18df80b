/* The spintol command, run as a user would: exit statuses, messages, the exact CSV of
 * sweep, --tol and --set, -o that is complete or absent, also when interrupted, and the
 * output of the examples against their stored answers. */
#include <dirent.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "src/cli/cli.h"
#include "suites.h"
#include "tests/csv.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

static const char *spintol(void)
{
    return fx_spintol();
}

/* A scratch directory per test (Check forks each test, so a static is per test). */
static char scratch[64];

static void setup(void)
{
    fx_scratch(scratch);
}

static void teardown(void)
{
    fx_scratch_remove(scratch);
}

/* Run "spintol ARGS" in this test's scratch directory (fx_run). */
static int run(const char *args, char **out, char **err)
{
    return fx_run(scratch, args, out, err);
}

START_TEST(test_binary)
{
    ck_assert_msg(access(spintol(), X_OK) == 0, "%s not built (run make)", spintol());
}
END_TEST

START_TEST(test_help)
{
    const char *cmds[] = {"check", "modes", "sens", "sweep"};
    for (size_t i = 0; i < sizeof cmds / sizeof *cmds; i++) {
        char args[64], want[64], *out;
        snprintf(args, sizeof args, "%s --help", cmds[i]);
        snprintf(want, sizeof want, "usage: spintol %s", cmds[i]);
        ck_assert_int_eq(run(args, &out, NULL), 0);
        ck_assert_msg(strstr(out, want), "%s: %s", args, out);
        free(out);
        snprintf(args, sizeof args, "help %s", cmds[i]);
        ck_assert_int_eq(run(args, &out, NULL), 0);
        ck_assert_ptr_nonnull(strstr(out, want));
        free(out);
    }
    char *out;
    ck_assert_int_eq(run("--help", &out, NULL), 0);
    ck_assert_ptr_nonnull(strstr(out, "Exit status: 0 ok, 1 usage, 2 model error"));
    free(out);
}
END_TEST

/* Usage errors: exit 1, a message on stderr, nothing on stdout. */
START_TEST(test_usage_errors)
{
    const char *bad[] = {
        "",
        "frobnicate examples/simple_pendulum.yaml",
        "check",
        "check examples/simple_pendulum.yaml examples/double_pendulum.yaml",
        "check --bogus examples/simple_pendulum.yaml",
        "modes examples/simple_pendulum.yaml",
        "modes examples/simple_pendulum.yaml --omega fast",
        "modes examples/simple_pendulum.yaml --omega 1 --set q=2",
        "modes examples/simple_pendulum.yaml --omega 1 --set L",
        "modes examples/simple_pendulum.yaml --omega 1 --set Omega=2",
        "modes examples/simple_pendulum.yaml --omega 1 --set L=abc",
        "sens examples/simple_pendulum.yaml --omega 1 --wrt nothing",
        "sweep examples/simple_pendulum.yaml --omega 0:1",
        "sweep examples/simple_pendulum.yaml --omega 1:0:0.1",
        "sweep examples/simple_pendulum.yaml --omega 0:1:0",
        "sweep examples/simple_pendulum.yaml --omega 0:1:0.5 --tol L=-1%",
        "sweep examples/simple_pendulum.yaml --omega 0:1:0.5 --tol L=3%:gauss",
        "sweep examples/simple_pendulum.yaml --omega 0:1:0.5 --tol X=3%",
        "sweep examples/simple_pendulum.yaml --omega 0:1:0.5 -o /nonexistent/dir/out.csv",
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        char *out, *err;
        int rc = run(bad[i], &out, &err);
        ck_assert_msg(rc == 1, "'%s': exit %d, stderr %s", bad[i], rc, err);
        ck_assert_msg(out[0] == '\0', "'%s': stdout is not empty: %s", bad[i], out);
        ck_assert_msg(err[0] != '\0', "'%s': no message", bad[i]);
        free(out);
        free(err);
    }
}
END_TEST

START_TEST(test_check)
{
    char *out;
    ck_assert_int_eq(run("check examples/double_pendulum.yaml", &out, NULL), 0);
    const char *want[] = {"valid",
                          "bar2  <- joint theta2 (revolute, free, q2)",
                          "free joints (2): theta1 theta2",
                          "prescribed joints (1): spin",
                          "L1 = 1",
                          "L1  +-3 %, normal, sigma = 0.01",
                          "L2  +-0.03, uniform, sigma = 0.01732050807568"};
    for (size_t i = 0; i < sizeof want / sizeof *want; i++)
        ck_assert_msg(strstr(out, want[i]), "no '%s' in:\n%s", want[i], out);
    free(out);
}
END_TEST

/* Every invalid model: exit 2 and "FILE:LINE:COL: message" on stderr, as the loader
 * test expects it. */
START_TEST(test_invalid_models)
{
    DIR *dir = opendir("tests/data/invalid");
    ck_assert_ptr_nonnull(dir);
    struct dirent *e;
    int cases = 0;
    while ((e = readdir(dir))) {
        if (e->d_name[0] == '.')
            continue;
        char path[512], args[600], loc[64] = "", want[600], *out, *err;
        snprintf(path, sizeof path, "tests/data/invalid/%s/expected", e->d_name);
        FILE *f = fopen(path, "r");
        ck_assert_ptr_nonnull(f);
        ck_assert_ptr_nonnull(fgets(loc, sizeof loc, f));
        fclose(f);
        loc[strcspn(loc, "\n")] = '\0';
        snprintf(path, sizeof path, "tests/data/invalid/%s/model.yaml", e->d_name);
        snprintf(args, sizeof args, "check %s", path);
        snprintf(want, sizeof want, "%s:%s: ", path, loc);
        int rc = run(args, &out, &err);
        ck_assert_msg(rc == 2, "%s: exit %d", e->d_name, rc);
        ck_assert_msg(strncmp(err, want, strlen(want)) == 0, "%s: stderr '%s', expected '%s'",
                      e->d_name, err, want);
        ck_assert_msg(out[0] == '\0', "%s: stdout '%s'", e->d_name, out);
        free(out);
        free(err);
        cases++;
    }
    closedir(dir);
    ck_assert_int_ge(cases, 40);
    char *err;
    ck_assert_int_eq(run("check no/such/model.yaml", NULL, &err), 2);
    ck_assert_ptr_nonnull(strstr(err, "no/such/model.yaml: cannot open"));
    free(err);
}
END_TEST

static csv run_csv(const char *args, int want_rc)
{
    char *out, *err;
    int rc = run(args, &out, &err);
    ck_assert_msg(rc == want_rc, "'%s': exit %d, stderr %s", args, rc, err);
    free(err);
    return csv_parse(out);
}

/* modes --csv of the double pendulum below its critical speed: straight down, and
 * omega_j^2 = (gravity eigenvalue)_j - Omega^2 with (42 -+ sqrt 1008)/14 g for two
 * uniform 1 m bars (the full problem, the default; --problem undamped's columns are in
 * check_problem.c). */
START_TEST(test_modes_csv)
{
    csv c = run_csv("modes examples/double_pendulum.yaml --omega 1.25 --csv", 0);
    const char *header[] = {"Omega",      "mode",       "lambda",       "freq",
                            "zeta",       "growth",     "kind",         "status",
                            "q:theta1",   "q:theta2",   "mag:theta1",   "mag:theta2",
                            "phase:theta1", "phase:theta2", "gyro_norm", "gyro"};
    ck_assert_int_eq(c.ncol, (int)(sizeof header / sizeof *header));
    for (int k = 0; k < c.ncol; k++)
        ck_assert_str_eq(c.cell[k], header[k]);
    ck_assert_int_eq(c.nrow, 2);
    for (int j = 0; j < 2; j++) {
        double lam = (42 + (j ? 1 : -1) * sqrt(1008.0)) / 14 * FX_G - 1.25 * 1.25;
        ck_assert_double_rel(csv_num(&c, j, "lambda"), lam, 1e-10);
        ck_assert_double_rel(csv_num(&c, j, "freq"), sqrt(lam), 1e-10);
        ck_assert_str_eq(csv_at(&c, j, csv_col(&c, "status")), "ok");
        ck_assert_double_eq(csv_num(&c, j, "q:theta1"), 0);
    }
    csv_free(&c);
    /* --set: the simple pendulum with L = 2 */
    c = run_csv("modes examples/simple_pendulum.yaml --omega 1 --set L=2 --csv", 0);
    ck_assert_double_rel(csv_num(&c, 0, "freq"), sqrt(0.75 * FX_G - 1), 1e-10);
    csv_free(&c);
}
END_TEST

/* The text output names what it shows. */
START_TEST(test_modes_text)
{
    char *out;
    ck_assert_int_eq(run("modes examples/double_pendulum.yaml --omega 3", &out, NULL), 0);
    const char *want[] = {"theta1 = 0.577", "freq (rad/s)", "mode shapes", "|C^| = 0"};
    for (size_t i = 0; i < sizeof want / sizeof *want; i++)
        ck_assert_msg(strstr(out, want[i]), "no '%s' in:\n%s", want[i], out);
    free(out);
}
END_TEST

/* sens of the simple pendulum below its critical speed: omega^2 = 3g/(2L) - Omega^2, so
 * domega/dL = -3g/(4 L^2 omega); the equilibrium stays at q = 0. */
START_TEST(test_sens)
{
    csv c = run_csv("sens examples/simple_pendulum.yaml --omega 2 --wrt L --wrt m --csv", 0);
    const char *header[] = {"param", "dq:theta", "dlambda1", "dfreq1", "dgrowth1", "dzeta1"};
    ck_assert_int_eq(c.ncol, 6);
    for (int k = 0; k < 6; k++)
        ck_assert_str_eq(c.cell[k], header[k]);
    ck_assert_int_eq(c.nrow, 2);
    ck_assert_str_eq(csv_at(&c, 0, 0), "L");
    double w = sqrt(1.5 * FX_G - 4);
    ck_assert_double_rel(csv_num(&c, 0, "dfreq1"), -3 * FX_G / (4 * w), 1e-10);
    ck_assert_double_rel(csv_num(&c, 0, "dlambda1"), -1.5 * FX_G, 1e-10);
    ck_assert_str_eq(csv_at(&c, 1, 0), "m");
    ck_assert(fabs(csv_num(&c, 1, "dfreq1")) < 1e-12); /* the mass cancels */
    csv_free(&c);
    /* default: the tolerances' parameters; --matrices adds the six matrices (the full
     * problem: K^, M^ and C^) */
    c = run_csv("sens examples/double_pendulum.yaml --omega 3 --matrices --csv", 0);
    ck_assert_int_eq(c.nrow, 2);
    ck_assert_str_eq(csv_at(&c, 0, 0), "L1");
    ck_assert_str_eq(csv_at(&c, 1, 0), "L2");
    ck_assert_int_eq(c.ncol, 1 + 5 * 2 + 6 * 4);
    csv_num(&c, 1, "totalM_2_1");
    csv_free(&c);
    char *out;
    ck_assert_int_eq(run("sens examples/double_pendulum.yaml --omega 3 --matrices", &out, NULL), 0);
    ck_assert_ptr_nonnull(strstr(out, "total dK^/db"));
    ck_assert_ptr_nonnull(strstr(out, "dfreq2/dL2 = "));
    free(out);
}
END_TEST

/* The sweep's columns (the full problem, the default; --problem undamped's are in
 * check_problem.c), exactly, and 601 rows for 0:6:0.01 without float drift. */
START_TEST(test_sweep_columns)
{
    csv c = run_csv("sweep examples/double_pendulum.yaml --omega 0:6:0.01", 0);
    const char *header[] = {"Omega",       "q:theta1",    "q:theta2",    "lambda1",
                            "lambda2",     "freq1",       "freq2",       "dfreq1/dL1",
                            "dfreq1/dL2",  "dfreq2/dL1",  "dfreq2/dL2",  "zeta1",
                            "zeta2",       "growth1",     "growth2",     "dzeta1/dL1",
                            "dzeta1/dL2",  "dzeta2/dL1",  "dzeta2/dL2",  "mean1",
                            "mean2",       "std1",        "std2",        "lambda_std1",
                            "lambda_std2", "p_crossed1",  "p_crossed2",  "share1/L1",
                            "share1/L2",   "share2/L1",   "share2/L2",   "gyro",
                            "status"};
    ck_assert_int_eq(c.ncol, (int)(sizeof header / sizeof *header));
    for (int k = 0; k < c.ncol; k++)
        ck_assert_str_eq(c.cell[k], header[k]);
    ck_assert_int_eq(c.nrow, 601);
    ck_assert_double_eq(csv_num(&c, 600, "Omega"), 6);
    for (int r = 0; r < c.nrow; r++) {
        ck_assert_str_eq(csv_at(&c, r, c.ncol - 1), "ok");
        ck_assert_double_rel(csv_num(&c, r, "Omega"), 0.01 * r, 1e-15);
        for (int k = 1; k < c.ncol - 1; k++) /* every numeric cell is a finite number */
            csv_num(&c, r, header[k]);
        ck_assert(csv_num(&c, r, "freq1") <= csv_num(&c, r, "freq2"));
        ck_assert_double_eq(csv_num(&c, r, "mean1"), csv_num(&c, r, "freq1"));
    }
    /* --tol on a parameter the file already has replaces that tolerance in place: with
     * L2 = 0 only L1 (3 %, sigma = 0.01) is left in std */
    csv z = run_csv("sweep examples/double_pendulum.yaml --omega 0:6:0.5 --tol L2=0", 0);
    ck_assert_int_eq(z.ncol, c.ncol);
    for (int k = 0; k < c.ncol; k++)
        ck_assert_str_eq(z.cell[k], header[k]);
    for (int r = 0; r < z.nrow; r++) {
        ck_assert_double_rel(csv_num(&z, r, "std1"), fabs(csv_num(&z, r, "dfreq1/dL1")) * 0.01,
                             1e-14);
        ck_assert_double_rel(csv_num(&z, r, "std2"), fabs(csv_num(&z, r, "dfreq2/dL1")) * 0.01,
                             1e-14);
        /* the same speeds, reached by other steps: the same frequencies to Newton's tolerance */
        ck_assert_double_rel(csv_num(&z, r, "freq1"), csv_num(&c, 50 * r, "freq1"), 1e-12);
    }
    csv_free(&z);
    csv_free(&c);
    c = run_csv("sweep examples/simple_pendulum.yaml --omega 2.5:2.5:1", 0);
    ck_assert_int_eq(c.nrow, 1);
    ck_assert_double_eq(csv_num(&c, 0, "Omega"), 2.5);
    csv_free(&c);
}
END_TEST

/* The simple pendulum across its critical speed against the closed form, with the
 * first-order std of T = 3 % (sigma = 0.01 L). */
START_TEST(test_sweep_closed_form)
{
    csv c = run_csv("sweep examples/simple_pendulum.yaml --omega 0.5:6:0.5", 0);
    ck_assert_int_eq(c.nrow, 12);
    for (int r = 0; r < c.nrow; r++) {
        double W = csv_num(&c, r, "Omega"), k = 1.5 * FX_G, w, d;
        if (W * W < k) {
            w = sqrt(k - W * W);
            d = -3 * FX_G / (4 * w);
        } else {
            double cs = k / (W * W);
            w = W * sqrt(1 - cs * cs);
            d = W * cs * cs / sqrt(1 - cs * cs);
        }
        ck_assert_double_rel(csv_num(&c, r, "freq1"), w, 1e-9);
        ck_assert_double_rel(csv_num(&c, r, "dfreq1/dL"), d, 1e-7);
        ck_assert_double_rel(csv_num(&c, r, "std1"), fabs(d) * 0.01, 1e-7);
    }
    csv_free(&c);
}
END_TEST

/* Write a model file in the scratch directory. */
static void write_file(const char *name, const char *text, char *path, size_t len)
{
    snprintf(path, len, "%s/%s", scratch, name);
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs(text, f);
    fclose(f);
}

/* The double pendulum with a spring on theta1 (so that the mass matters) and no
 * tolerances of its own. */
static const char sprung[] =
    "parameters: {m: 3, L1: 1, L2: 1}\n"
    "bodies:\n" FX_YAML_SHAFT
    "  - name: bar1\n"
    "    joint: {name: theta1, parent: shaft, axis: [0, 1, 0], stiffness: 20}\n"
    "    rod: {mass: m, length: L1, direction: [0, 0, -1]}\n"
    "  - name: bar2\n"
    "    joint: {name: theta2, parent: bar1, at: [0, 0, -L1], axis: [0, 1, 0]}\n"
    "    rod: {mass: m, length: L2, direction: [0, 0, -1]}\n";

/* --tol L1=3% and --tol m=1%: the same sweep but for the derivative column, which is
 * d/dm and agrees with a central difference through --set m=... */
START_TEST(test_sweep_switch_tolerance)
{
    char model[256], args[512];
    write_file("sprung.yaml", sprung, model, sizeof model);
    snprintf(args, sizeof args, "sweep %s --omega 0:4:0.5 --tol L1=3%%", model);
    csv a = run_csv(args, 0);
    snprintf(args, sizeof args, "sweep %s --omega 0:4:0.5 --tol m=1%%", model);
    csv b = run_csv(args, 0);
    ck_assert_int_eq(a.ncol, b.ncol);
    ck_assert_int_eq(a.nrow, b.nrow);
    for (int k = 0; k < a.ncol; k++) {
        const char *na = a.cell[k], *nb = b.cell[k];
        if (strncmp(na, "dfreq", 5) == 0 || strncmp(na, "dzeta", 5) == 0 ||
            strncmp(na, "share", 5) == 0) {
            ck_assert_ptr_nonnull(strstr(na, "/dL1") ? strstr(na, "/dL1") : strstr(na, "/L1"));
            ck_assert_ptr_nonnull(strstr(nb, "/dm") ? strstr(nb, "/dm") : strstr(nb, "/m"));
            ck_assert_int_eq(strcspn(na, "/"), strcspn(nb, "/"));
            continue;
        }
        ck_assert_str_eq(na, nb);
        /* the statistics depend on the tolerance, nothing else does */
        if (strncmp(na, "std", 3) == 0 || strncmp(na, "lambda_std", 10) == 0 ||
            strncmp(na, "p_crossed", 9) == 0)
            continue;
        for (int r = 0; r < a.nrow; r++) /* everything else is the same, digit for digit */
            ck_assert_str_eq(csv_at(&a, r, k), csv_at(&b, r, k));
    }
    const double h = 1e-4;
    snprintf(args, sizeof args, "sweep %s --omega 0:4:0.5 --set m=%.17g", model, 3 + h);
    csv up = run_csv(args, 0);
    snprintf(args, sizeof args, "sweep %s --omega 0:4:0.5 --set m=%.17g", model, 3 - h);
    csv down = run_csv(args, 0);
    for (int r = 0; r < b.nrow; r++)
        for (int j = 1; j <= 2; j++) {
            char f[16], df[32], sd[16];
            snprintf(f, sizeof f, "freq%d", j);
            snprintf(df, sizeof df, "dfreq%d/dm", j);
            snprintf(sd, sizeof sd, "std%d", j);
            double fd = (csv_num(&up, r, f) - csv_num(&down, r, f)) / (2 * h);
            double ad = csv_num(&b, r, df);
            ck_assert_msg(fabs(ad - fd) <= 1e-6 * fabs(ad) + 1e-9, "row %d %s: %.17g, FD %.17g",
                          r, df, ad, fd);
            ck_assert_double_rel(csv_num(&b, r, sd), fabs(ad) * 0.01, 1e-12);
        }
    csv_free(&a);
    csv_free(&b);
    csv_free(&up);
    csv_free(&down);
}
END_TEST

/* A failure at one speed: its row has the status and empty numbers, stderr says so, the
 * next speeds are computed, and the exit status is 3. */
START_TEST(test_sweep_failure_goes_on)
{
    char model[256], args[512], *out, *err;
    write_file("fail.yaml",
               "parameters: {m: 3, L: 1}\n"
               "bodies:\n" FX_YAML_SHAFT
               "  - name: bar\n"
               "    joint: {name: theta, parent: shaft, axis: [0, 1, 0],\n"
               "            stiffness: 1/(Omega - 2)}\n"
               "    rod: {mass: m, length: L, direction: [0, 0, -1]}\n",
               model, sizeof model);
    snprintf(args, sizeof args, "sweep %s --omega 1:3:0.5 --tol L=1%%", model);
    ck_assert_int_eq(run(args, &out, &err), 3);
    ck_assert_ptr_nonnull(strstr(err, "Omega = 2"));
    csv c = csv_parse(out);
    ck_assert_int_eq(c.nrow, 5);
    int status = csv_col(&c, "status");
    for (int r = 0; r < 5; r++) {
        if (r == 2) {
            ck_assert_str_ne(csv_at(&c, r, status), "ok");
            ck_assert_str_eq(csv_at(&c, r, csv_col(&c, "freq1")), "");
            ck_assert_str_eq(csv_at(&c, r, csv_col(&c, "std1")), "");
            continue;
        }
        ck_assert_str_eq(csv_at(&c, r, status), "ok");
        csv_num(&c, r, "std1");
    }
    csv_free(&c);
    free(err);
}
END_TEST

/* Never NaN or inf, whatever the speed (exactly at the critical speed omega = 0). */
START_TEST(test_sweep_no_nan)
{
    char *out;
    int rc = run("sweep examples/simple_pendulum.yaml --omega 3.8:3.9:0.0001", &out, NULL);
    ck_assert(rc == 0 || rc == 3);
    for (char *p = out; *p; p++)
        *p = (char)(*p >= 'A' && *p <= 'Z' ? *p - 'A' + 'a' : *p);
    ck_assert_ptr_null(strstr(out, "nan"));
    ck_assert_ptr_null(strstr(out, "inf"));
    free(out);
}
END_TEST

static int count_entries(const char *path)
{
    DIR *d = opendir(path);
    ck_assert_ptr_nonnull(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0;
    closedir(d);
    return n;
}

/* -o FILE: the same bytes as stdout, and nothing else left in the directory. */
START_TEST(test_output_file)
{
    char dir[128], args[512], path[256], *out;
    snprintf(dir, sizeof dir, "%s/out", scratch);
    ck_assert_int_eq(mkdir(dir, 0755), 0);
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    snprintf(args, sizeof args, "sweep examples/double_pendulum.yaml --omega 0:3:0.5 -o %s", path);
    ck_assert_int_eq(run(args, &out, NULL), 0);
    ck_assert_str_eq(out, "");
    free(out);
    ck_assert_int_eq(count_entries(dir), 1);
    char *file = fx_read_file(path);
    ck_assert_ptr_nonnull(file);
    ck_assert_int_eq(run("sweep examples/double_pendulum.yaml --omega 0:3:0.5", &out, NULL), 0);
    ck_assert_str_eq(file, out);
    free(out);
    free(file);
    struct stat st;
    ck_assert_int_eq(stat(path, &st), 0);
    mode_t mask = umask(0);
    umask(mask);
    ck_assert_int_eq(st.st_mode & 0777, 0666 & ~mask); /* as a new file, not mkstemp's 0600 */
}
END_TEST

/* Start a long sweep with -o, interrupt it with sig once its temporary file exists, and
 * check that the directory is as before: empty, or holding only the old FILE. */
static void interrupt_sweep(int sig, const char *old)
{
    static int runs;
    char dir[128], path[256];
    snprintf(dir, sizeof dir, "%s/int%d", scratch, runs++);
    ck_assert_int_eq(mkdir(dir, 0755), 0);
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    if (old) {
        FILE *f = fopen(path, "w");
        ck_assert_ptr_nonnull(f);
        fputs(old, f);
        fclose(f);
    }
    int before = count_entries(dir);
    pid_t pid = fork();
    ck_assert_int_ge(pid, 0);
    if (pid == 0) {
        freopen("/dev/null", "w", stderr);
        execl(spintol(), "spintol", "sweep", "examples/double_pendulum.yaml", "--omega",
              "0:6:0.00001", "-o", path, (char *)NULL);
        _exit(127);
    }
    /* wait (at most 10 s) for the temporary file: the sweep is under way */
    for (int i = 0; i < 1000 && count_entries(dir) == before; i++) {
        struct timespec ts = {0, 10 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    ck_assert_int_eq(count_entries(dir), before + 1);
    struct timespec ts = {0, 200 * 1000 * 1000};
    nanosleep(&ts, NULL);
    ck_assert_int_eq(kill(pid, sig), 0);
    int st;
    ck_assert_int_eq(waitpid(pid, &st, 0), pid);
    ck_assert_msg(WIFSIGNALED(st) || (WIFEXITED(st) && WEXITSTATUS(st) != 0),
                  "the interrupted sweep exited with 0");
    ck_assert_int_eq(count_entries(dir), before);
    if (old) {
        char *now = fx_read_file(path);
        ck_assert_ptr_nonnull(now);
        ck_assert_str_eq(now, old);
        free(now);
    } else {
        ck_assert_int_ne(access(path, F_OK), 0);
    }
}

START_TEST(test_output_interrupted)
{
    interrupt_sweep(SIGINT, NULL);
    interrupt_sweep(SIGTERM, NULL);
    interrupt_sweep(SIGINT, "an older sweep\n");
}
END_TEST

/* critical --csv: the paper's three check values and the scatter of Ω_c = √(3g/2L)
 * (dΩ_c/dL = -Ω_c/(2L), σ_L = 0.01). */
START_TEST(test_critical)
{
    csv c = run_csv("critical examples/simple_pendulum.yaml --omega 0:6 --csv", 0);
    const char *header[] = {"kind", "mode", "order", "Omega", "std"};
    ck_assert_int_eq(c.ncol, 5);
    for (int k = 0; k < 5; k++)
        ck_assert_str_eq(c.cell[k], header[k]);
    ck_assert_int_eq(c.nrow, 1);
    ck_assert_str_eq(csv_at(&c, 0, 0), "instability");
    double wc = sqrt(1.5 * FX_G);
    ck_assert_double_rel(csv_num(&c, 0, "Omega"), wc, 1e-10);
    ck_assert_double_rel(csv_num(&c, 0, "std"), wc / 2 * 0.01, 1e-8);
    csv_free(&c);
    c = run_csv("critical examples/double_pendulum.yaml --omega 0:6 --order 1 --csv", 0);
    ck_assert_int_eq(c.nrow, 2);
    ck_assert_str_eq(csv_at(&c, 0, 0), "resonance");
    ck_assert(fabs(csv_num(&c, 0, "Omega") - 1.8948) < 1e-4);
    ck_assert_str_eq(csv_at(&c, 1, 0), "instability");
    ck_assert(fabs(csv_num(&c, 1, "Omega") - 2.6797) < 1e-4);
    csv_free(&c);
    char *out, *err;
    ck_assert_int_eq(run("critical examples/simple_pendulum.yaml --omega 6:0", &out, &err), 1);
    ck_assert_ptr_nonnull(strstr(err, "A < B"));
    free(out), free(err);
}
END_TEST

/* --mc and --quadrature: their columns, the same bits for 1 and 2 threads, Monte Carlo
 * within 4 standard errors of the quadrature reference, and the crossing fractions. */
START_TEST(test_sweep_mc_quadrature)
{
    const char *base = "sweep examples/simple_pendulum.yaml --omega 3.6:4:0.2 --tol L=3% "
                       "--mc 400 --seed 11 --quadrature 12";
    char args[512], *one, *two;
    snprintf(args, sizeof args, "%s --threads 1", base);
    ck_assert_int_eq(run(args, &one, NULL), 0);
    snprintf(args, sizeof args, "%s --threads 2", base);
    ck_assert_int_eq(run(args, &two, NULL), 0);
    ck_assert_str_eq(one, two);
    free(two);
    csv c = csv_parse(one);
    ck_assert_int_eq(c.nrow, 3);
    for (int r = 0; r < c.nrow; r++) {
        double se = csv_num(&c, r, "mc_se_std1"), q = csv_num(&c, r, "quad_std1");
        ck_assert_msg(fabs(csv_num(&c, r, "mc_std1") - q) <= 4 * se, "row %d", r);
        double pc = csv_num(&c, r, "p_crossed1"), mc = csv_num(&c, r, "mc_crossed1");
        ck_assert(pc >= 0 && pc <= 1 && mc >= 0 && mc <= 1);
        ck_assert_double_rel(csv_num(&c, r, "share1/L"), 1, 1e-12);
        ck_assert(csv_num(&c, r, "lambda_std1") > 0);
        ck_assert_str_eq(csv_at(&c, r, c.ncol - 1), "ok");
    }
    /* 3.6 is below Ω_c = 3.835, 4.0 above: almost no part has crossed at the first,
     * almost all at the last */
    ck_assert(csv_num(&c, 0, "p_crossed1") < 1e-3 && csv_num(&c, 2, "p_crossed1") > 0.999);
    ck_assert(csv_num(&c, 0, "mc_crossed1") < 0.01 && csv_num(&c, 2, "mc_crossed1") > 0.99);
    csv_free(&c);
    char *out, *err;
    ck_assert_int_eq(run("sweep examples/simple_pendulum.yaml --omega 1:1:1 --seed 3", &out, &err), 1);
    ck_assert_ptr_nonnull(strstr(err, "--mc"));
    free(out), free(err);
}
END_TEST

/* The rotor blade example: a coned blade couples flap and lag through Coriolis forces,
 * so Ĉ is not zero; the flap frequency is a little above the spin speed. */
START_TEST(test_rotor_blade)
{
    csv c = run_csv("modes examples/rotor_blade.yaml --omega 30 --csv", 0);
    ck_assert_int_eq(c.nrow, 2);
    ck_assert(csv_num(&c, 0, "gyro") > 1e-3);
    double flap = csv_num(&c, 1, "freq");
    ck_assert_msg(flap > 30 && flap < 1.1 * 30, "flap frequency %g", flap);
    ck_assert(csv_num(&c, 0, "q:flap") < 0); /* gravity cones it down */
    csv_free(&c);
}
END_TEST

/* A spring-restrained slider on a spinning arm: resonance at √(k/2m), and at √(k/m) the
 * spring gives up and the equilibrium runs away.  The search keeps what it found. */
static const char slider[] =
    "parameters: {m: 2, k: 200, r0: 0.1, e: 0.05}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, speed: Omega}\n"
    "  - name: slide\n"
    "    joint: {name: x, type: prismatic, parent: shaft, at: [e, 0, 0], axis: [1, 0, 0],\n"
    "            stiffness: k, rest: r0}\n"
    "    point: {mass: m}\n"
    "tolerances: {k: 5%}\n";

/* Two arms on hinges offset from the shaft: a governor, no pitchfork at all. */
static const char governor[] =
    "parameters: {m: 1.5, r1: 0.3, r2: 0.3, e: 0.04}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, speed: Omega}\n"
    "  - name: arm1\n"
    "    joint: {name: a1, parent: shaft, at: [e, 0, 0], axis: [0, -1, 0]}\n"
    "    point: {mass: m, at: [0, 0, -r1]}\n"
    "  - name: arm2\n"
    "    joint: {name: a2, parent: shaft, at: [-e, 0, 0], axis: [0, 1, 0]}\n"
    "    point: {mass: m, at: [0, 0, -r2]}\n"
    "tolerances: {r1: 3%, r2: 3%}\n";

START_TEST(test_critical_branch_lost)
{
    char model[256], args[512], *out, *err;
    write_file("slider.yaml", slider, model, sizeof model);
    snprintf(args, sizeof args, "critical %s --omega 0:12 --order 1 --csv", model);
    ck_assert_int_eq(run(args, &out, &err), 3);
    ck_assert_ptr_nonnull(strstr(err, "stopped"));
    csv c = csv_parse(out);
    ck_assert_int_eq(c.nrow, 2);
    ck_assert_double_rel(csv_num(&c, 0, "Omega"), 10 / sqrt(2.0), 1e-10);
    ck_assert_double_rel(csv_num(&c, 1, "Omega"), 10, 1e-10);
    /* Ω_c = √(k/m): dΩ_c/dk = Ω_c/(2k), σ_k = 0.05 k / 3 */
    ck_assert_double_rel(csv_num(&c, 1, "std"), 10 * 0.05 / 6, 1e-6);
    csv_free(&c);
    free(err);
}
END_TEST

/* Where a part is past its own critical speed must not depend on where the sweep
 * starts, on the joints' initial values, or on the step. */
START_TEST(test_p_crossed_from_rest)
{
    char model[256], args[512];
    write_file("governor.yaml", governor, model, sizeof model);
    snprintf(args, sizeof args, "sweep %s --omega 8:8:1 --mc 100", model);
    csv c = run_csv(args, 0);
    for (int j = 1; j <= 2; j++) {
        char pc[32], mc[32], sd[32];
        snprintf(pc, sizeof pc, "p_crossed%d", j);
        snprintf(mc, sizeof mc, "mc_crossed%d", j);
        snprintf(sd, sizeof sd, "std%d", j);
        ck_assert_str_eq(csv_at(&c, 0, csv_col(&c, pc)), ""); /* repeated: undefined */
        ck_assert(csv_num(&c, 0, mc) == 0);
        ck_assert_str_eq(csv_at(&c, 0, csv_col(&c, sd)), "");
    }
    csv_free(&c);
    /* the double pendulum started from its bent shape at 6 rad/s */
    char *text = fx_read_file("examples/double_pendulum.yaml");
    ck_assert_ptr_nonnull(text);
    char bent[8192];
    const char *t1 = strstr(text, "axis: [0, 1, 0]}"), *t2 = strstr(t1 + 1, "axis: [0, 1, 0]}");
    ck_assert(t1 && t2);
    snprintf(bent, sizeof bent, "%.*saxis: [0, 1, 0], initial: 1.3467}%.*saxis: [0, 1, 0], "
             "initial: 0.0587}%s", (int)(t1 - text), text, (int)(t2 - t1 - 16), t1 + 16, t2 + 16);
    free(text);
    write_file("bent.yaml", bent, model, sizeof model);
    snprintf(args, sizeof args, "sweep %s --omega 0:2:1", model);
    c = run_csv(args, 0);
    for (int r = 0; r < c.nrow; r++) {
        ck_assert(csv_num(&c, r, "p_crossed1") < 1e-9);
        ck_assert(fabs(csv_num(&c, r, "q:theta2")) < 1e-9); /* straight, not at 2π k */
    }
    csv_free(&c);
    snprintf(args, sizeof args, "critical %s --omega 0:6 --order 1 --csv", model);
    c = run_csv(args, 0);
    ck_assert_int_eq(c.nrow, 2);
    ck_assert(fabs(csv_num(&c, 1, "Omega") - 2.6797) < 1e-4);
    csv_free(&c);
}
END_TEST

/* A zero tolerance is no design variable for the quadrature (one tolerance left: the
 * split rule), and the split rule finds its critical value at every speed. */
START_TEST(test_quadrature_robust)
{
    csv c = run_csv("sweep examples/double_pendulum.yaml --omega 2.6797:2.6797:1 "
                    "--quadrature 8 --tol L2=0", 0);
    ck_assert_str_eq(csv_at(&c, 0, c.ncol - 1), "ok");
    ck_assert(csv_num(&c, 0, "quad_std1") > 0);
    csv_free(&c);
    c = run_csv("sweep examples/simple_pendulum.yaml --omega 3.8207:3.8327:0.001 "
                "--quadrature 16", 0);
    for (int r = 0; r < c.nrow; r++) {
        ck_assert_str_eq(csv_at(&c, r, c.ncol - 1), "ok");
        csv_num(&c, r, "quad_std1");
    }
    csv_free(&c);
}
END_TEST

/* -o through a symbolic link writes its target and keeps the link. */
START_TEST(test_output_link)
{
    char target[256], link[256], args[512], *out;
    snprintf(target, sizeof target, "%s/target.csv", scratch);
    snprintf(link, sizeof link, "%s/link.csv", scratch);
    FILE *f = fopen(target, "w");
    ck_assert_ptr_nonnull(f);
    fputs("old\n", f);
    fclose(f);
    ck_assert_int_eq(symlink("target.csv", link), 0);
    snprintf(args, sizeof args, "sweep examples/simple_pendulum.yaml --omega 0:1:1 -o %s", link);
    ck_assert_int_eq(run(args, &out, NULL), 0);
    free(out);
    struct stat st;
    ck_assert_int_eq(lstat(link, &st), 0);
    ck_assert(S_ISLNK(st.st_mode));
    char *text = fx_read_file(target);
    ck_assert_ptr_nonnull(text);
    ck_assert(strncmp(text, "Omega,", 6) == 0);
    free(text);
    unlink(link);
    unlink(target);
}
END_TEST

/* ------------------------------------------------------------ answers ---- */

/* Stored answers (tests/data/answers/README.md): NAME.args holds the arguments of a
 * spintol command, NAME.csv its output when it was last checked by hand.  The output of
 * today's build must match it cell by cell to ANSWER_RTOL relative, or ANSWER_ATOL for
 * values near 0 (cells that are 0 to round-off differ in every digit); non-numeric
 * cells exactly.  Not byte for byte: a last digit may move with the compiler. */
#define ANSWERS_DIR "tests/data/answers"
#define ANSWER_RTOL 1e-9
#define ANSWER_ATOL 1e-12

/* Compare one answer; returns 1 if it matches, with what differs on stderr if not. */
static int matches_answer(const char *name)
{
    char path[512], args[1024];
    snprintf(path, sizeof path, "%s/%s.args", ANSWERS_DIR, name);
    char *text = fx_read_file(path);
    ck_assert_msg(text != NULL, "no %s", path);
    text[strcspn(text, "\n")] = '\0';
    snprintf(args, sizeof args, "%s", text);
    free(text);
    snprintf(path, sizeof path, "%s/%s.csv", ANSWERS_DIR, name);
    char *stored = fx_read_file(path);
    ck_assert_msg(stored != NULL, "no %s (generate it: see %s/README.md)", path, ANSWERS_DIR);
    char *out, *err;
    int rc = run(args, &out, &err);
    ck_assert_msg(rc == 0, "spintol %s: exit %d, %s", args, rc, err);
    free(err);
    csv got = csv_parse(out), want = csv_parse(stored);
    char report[2048];
    int differ = csv_compare(&got, &want, ANSWER_RTOL, ANSWER_ATOL, report, sizeof report);
    if (differ)
        fprintf(stderr, "answer %s (spintol %s): %d cells differ:%s\n", name, args, differ,
                report);
    ck_assert_int_gt(want.nrow, 0);
    csv_free(&got);
    csv_free(&want);
    return differ == 0;
}

/* Every answer in the folder matches, and every example has one. */
START_TEST(test_answers)
{
    DIR *dir = opendir(ANSWERS_DIR);
    ck_assert_msg(dir != NULL, "no %s (run the tests from the project root)", ANSWERS_DIR);
    int cases = 0, failures = 0;
    struct dirent *e;
    while ((e = readdir(dir))) {
        size_t len = strlen(e->d_name);
        if (len <= 5 || strcmp(e->d_name + len - 5, ".args") != 0)
            continue;
        char name[256];
        snprintf(name, sizeof name, "%.*s", (int)(len - 5), e->d_name);
        failures += !matches_answer(name);
        cases++;
    }
    closedir(dir);
    ck_assert_msg(failures == 0, "%d of %d answers differ (see stderr)", failures, cases);
    dir = opendir("examples");
    ck_assert_ptr_nonnull(dir);
    int examples = 0;
    while ((e = readdir(dir))) {
        size_t len = strlen(e->d_name);
        if (len <= 5 || strcmp(e->d_name + len - 5, ".yaml") != 0)
            continue;
        char path[512];
        snprintf(path, sizeof path, "%s/%.*s.args", ANSWERS_DIR, (int)(len - 5), e->d_name);
        ck_assert_msg(access(path, R_OK) == 0, "example %s has no answer %s", e->d_name, path);
        examples++;
    }
    closedir(dir);
    ck_assert_int_ge(examples, 3);
    ck_assert_int_ge(cases, examples);
}
END_TEST

/* The comparison itself: a change in the 9th digit passes, one in the 8th does not; a
 * value near 0 is judged absolutely; a status or an empty cell must be the same. */
START_TEST(test_answer_comparison)
{
    static const struct {
        const char *got;
        int differ;
    } cases[] = {
        {"Omega,freq,status\n1.5,2.000000001,ok\n2,1e-13,ok\n", 0},
        {"Omega,freq,status\n1.5,2.00000001,ok\n2,1e-13,ok\n", 1},
        {"Omega,freq,status\n1.5,2,ok\n2,2e-12,ok\n", 1},
        {"Omega,freq,status\n1.5,2,failed\n2,0,ok\n", 1},
        {"Omega,freq,status\n1.5,,ok\n2,0,ok\n", 1},
        {"Omega,freq,state\n1.5,2,ok\n2,0,ok\n", 1},
        {"Omega,freq,status\n1.5,2,ok\n", 1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char *w = strdup("Omega,freq,status\n1.5,2,ok\n2,0,ok\n"), *g = strdup(cases[i].got);
        ck_assert(w && g);
        csv want = csv_parse(w), got = csv_parse(g);
        char report[512];
        int differ = csv_compare(&got, &want, ANSWER_RTOL, ANSWER_ATOL, report, sizeof report);
        ck_assert_msg(differ == cases[i].differ, "case %zu: %d cells differ:%s", i, differ,
                      report);
        csv_free(&got);
        csv_free(&want);
    }
}
END_TEST

/* Progress of a long sweep (more than a second): on a terminal (script(1) gives the
 * sweep one) stderr shows the speeds done, samples per second and time left, redrawn in
 * place; with stderr in a file, nothing; the CSV is the same either way. */
START_TEST(test_sweep_progress)
{
    /* long enough that both runs pass the second: with 3000 samples the faster code took
     * 1.2 s with stderr in a file and under a second on the terminal, which drew nothing */
    const char *args = "sweep examples/double_pendulum.yaml --omega 0:6:0.1 --mc 10000";
    char *quiet, *err, cmd[1024];
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    ck_assert_int_eq(run(args, &quiet, &err), 0);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double took = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    ck_assert_msg(!strchr(err, '\r') && !strstr(err, "samples/s") && !strstr(err, "left"),
                  "progress with stderr in a file: %s", err);
    free(err);
    if (system("command -v script >/dev/null 2>&1") != 0 || took < 1.2) {
        printf("test_sweep_progress: terminal case skipped: %s\n",
               took < 1.2 ? "the sweep took less than 1.2 s" : "no script(1) (util-linux)");
        free(quiet);
        return;
    }
    /* stdout to -o; the terminal gets stderr and script copies it to its stdout */
    snprintf(cmd, sizeof cmd, "script -qec '%s %s -o %s/tty.csv' /dev/null >%s/tty.txt "
             "</dev/null", spintol(), args, scratch, scratch);
    ck_assert_int_eq(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "%s/tty.txt", scratch);
    char *tty = fx_read_file(cmd);
    ck_assert_ptr_nonnull(tty);
    const char *want[] = {"\rMonte Carlo [", "samples/s", " left", "speeds 61/61",
                          "100%", "done in "};
    for (size_t i = 0; i < sizeof want / sizeof *want; i++)
        ck_assert_msg(strstr(tty, want[i]), "no '%s' on the terminal: %s", want[i], tty);
    free(tty);
    snprintf(cmd, sizeof cmd, "%s/tty.csv", scratch);
    char *csv = fx_read_file(cmd);
    ck_assert_ptr_nonnull(csv);
    ck_assert(strcmp(csv, quiet) == 0);
    free(csv);
    free(quiet);
}
END_TEST

/* cli_num's digits without printf (src/cli/number.c) are printf's "%.17g", byte for
 * byte: the CSV of every command depends on it.  Tricky values (powers of 10 and of 2
 * and their neighbours, the %g switch at 1e-5 and 1e17, ties of the 18th digit, which
 * round to even), then pseudo-random ones: any bit pattern, log-uniform in the exact
 * range, short binary fractions (ties), short decimals, integers. */
static uint64_t xorshift(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

static void check_format(double v)
{
    char want[64], got[64];
    if (!isfinite(v))
        return;
    snprintf(want, sizeof want, "%.17g", v);
    int n = cli_format(v, got);
    ck_assert_msg(strcmp(want, got) == 0 && n == (int)strlen(want),
                  "%a: printf writes %s, cli_format %s (%d)", v, want, got, n);
}

START_TEST(test_number_format)
{
    const double fixed[] = {0.0, -0.0, 1, -1, 6, 0.1, 0.30000000000000004, 1e-5, 1e-4,
                            9.99999999999999999e-5, 0.0001234, 1e16, 1e17, 123.456,
                            9007199254740991.0, 9007199254740992.0, 4.9e-324,
                            1.7976931348623157e308, 2.3967724381354265e-45,
                            3.118207544809286e-307, 1234567890123.03125,
                            1234567890124.03125, -2.5e-7};
    for (size_t i = 0; i < sizeof fixed / sizeof *fixed; i++)
        check_format(fixed[i]);
    for (int e = -330; e <= 310; e++) {
        double p = pow(10, e);
        check_format(p);
        check_format(nextafter(p, 0));
        check_format(nextafter(p, INFINITY));
        check_format(9.5 * p);
    }
    for (int e = -1075; e <= 1024; e++) {
        double p = ldexp(1, e);
        check_format(p);
        check_format(nextafter(p, 0));
        check_format(nextafter(p, INFINITY));
    }
    uint64_t s = 88172645463325252u;
    for (int i = 0; i < 40000; i++) {
        uint64_t u = xorshift(&s);
        double v;
        memcpy(&v, &u, sizeof v);
        check_format(v);
        v = ldexp((double)(xorshift(&s) >> 11), (int)(xorshift(&s) % 190) - 180);
        check_format(-v);
        int k = (int)(xorshift(&s) % 53);
        check_format(ldexp((double)(xorshift(&s) >> (11 + k)), -(int)(xorshift(&s) % 60)));
        check_format((double)((int64_t)(xorshift(&s) % 2000001) - 1000000) /
                       pow(10, (int)(xorshift(&s) % 25)));
        check_format((double)(xorshift(&s) >> (xorshift(&s) % 64)));
        k = 1 + (int)(xorshift(&s) % 10);
        check_format((double)(xorshift(&s) % 10000000000000u) +
                       ldexp((double)(xorshift(&s) % (1u << k)), -k));
    }
}
END_TEST

Suite *cli_suite(void)
{
    Suite *s = suite_create("cli");
    TCase *tc = tcase_create("spintol");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_binary);
    tcase_add_test(tc, test_help);
    tcase_add_test(tc, test_check);
    tcase_add_test(tc, test_modes_csv);
    tcase_add_test(tc, test_modes_text);
    tcase_add_test(tc, test_sens);
    tcase_add_test(tc, test_sweep_columns);
    tcase_add_test(tc, test_sweep_closed_form);
    tcase_add_test(tc, test_sweep_switch_tolerance);
    tcase_add_test(tc, test_sweep_failure_goes_on);
    tcase_add_test(tc, test_sweep_no_nan);
    tcase_add_test(tc, test_output_file);
    tcase_add_test(tc, test_output_interrupted);
    tcase_add_test(tc, test_critical);
    tcase_add_test(tc, test_sweep_mc_quadrature);
    tcase_add_test(tc, test_rotor_blade);
    tcase_add_test(tc, test_critical_branch_lost);
    tcase_add_test(tc, test_p_crossed_from_rest);
    tcase_add_test(tc, test_quadrature_robust);
    tcase_add_test(tc, test_output_link);
    suite_add_tcase(s, tc);

    tc = tcase_create("cli_errors");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_usage_errors);
    tcase_add_test(tc, test_invalid_models);
    suite_add_tcase(s, tc);

    tc = tcase_create("answers");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_answers);
    tcase_add_test(tc, test_answer_comparison);
    suite_add_tcase(s, tc);

    tc = tcase_create("number");
    tcase_add_test(tc, test_number_format);
    suite_add_tcase(s, tc);

    tc = tcase_create("progress");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_sweep_progress);
    suite_add_tcase(s, tc);
    return s;
}
