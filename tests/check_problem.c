/* The full (gyroscopic, damped) problem above the library's modes: --problem in the
 * command (modes, sens, sweep, critical), the statistics of the full frequencies (first
 * order with correlation, Monte Carlo within its standard errors, the quadrature against
 * exact moments) on the gyroscopic rotor, flutter and resonances on the full problem,
 * defective and unstable roots, and the two problems printing the same numbers for the
 * paper's planar pendulums (Ĉ = 0). */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/csv.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

#define PI 3.14159265358979323846

/* ------------------------------------------------------------ the command ---- */

/* A scratch directory per test (Check forks each test). */
static char scratch[64];

static void setup(void)
{
    fx_scratch(scratch);
}

static void teardown(void)
{
    fx_scratch_remove(scratch);
}

/* Run "spintol ARGS" expecting exit status want_rc; its stdout as CSV. */
static csv run_csv(const char *args, int want_rc)
{
    char *out, *err;
    int rc = fx_run(scratch, args, &out, &err);
    ck_assert_msg(rc == want_rc, "'%s': exit %d (want %d), stderr %s", args, rc, want_rc, err);
    free(err);
    return csv_parse(out);
}

static void write_model(const char *name, const char *text, char *path, size_t len)
{
    fx_write_file(scratch, name, text, path, len);
}

/* The cell of column `name` in data row r, or NULL when the header has no such column. */
static const char *cell_of(const csv *c, int r, const char *name)
{
    for (int k = 0; k < c->ncol; k++)
        if (!strcmp(c->cell[k], name))
            return csv_at(c, r, k);
    return NULL;
}

/* ------------------------------------------------------------- the models ---- */

/* The gyroscopic rotor of examples/gyroscopic_rotor.yaml: a disk on a gimbal whose
 * springs stay in space, so the tilts are inertial and the whirl roots are those of
 * Id w² ∓ Ip Ω w - k = 0. */
#define ROTOR "examples/gyroscopic_rotor.yaml"
#define ROTOR_K 500.0
#define ROTOR_ID 0.05
#define ROTOR_IP 0.08

/* Backward (j = 0) and forward (j = 1) whirl at speed W for the parameters k, Ip, and
 * their derivatives in k and Ip. */
static double whirl(int j, double W, double k, double Ip, double *d_k, double *d_Ip)
{
    double Id = ROTOR_ID, r = sqrt(Ip * Ip * W * W + 4 * Id * k), sg = j ? 1 : -1;
    if (d_k)
        *d_k = (2 * Id / r) / (2 * Id);
    if (d_Ip)
        *d_Ip = (Ip * W * W / r + sg * W) / (2 * Id);
    return (r + sg * Ip * W) / (2 * Id);
}

/* Exact mean and std of whirl j at W over normal tolerances σ_k, σ_Ip (either 0), by
 * Simpson's rule in the standard normals over |z| <= 10 (the integrand is analytic:
 * 400 intervals per variable are exact to round-off). */
static void whirl_moments(int j, double W, double sk, double sI, double *mean, double *std)
{
    const int N = 400;
    const double Z = 10, h = 2 * Z / N;
    double s0 = 0, s1 = 0, s2 = 0;
    int Nk = sk > 0 ? N : 0, NI = sI > 0 ? N : 0;
    for (int a = 0; a <= Nk; a++)
        for (int b = 0; b <= NI; b++) {
            double za = Nk ? -Z + h * a : 0, zb = NI ? -Z + h * b : 0;
            double wa = Nk ? (a == 0 || a == N ? 1 : a % 2 ? 4 : 2) * h / 3 : 1;
            double wb = NI ? (b == 0 || b == N ? 1 : b % 2 ? 4 : 2) * h / 3 : 1;
            double phi = (Nk ? exp(-0.5 * za * za) / sqrt(2 * PI) : 1) *
                         (NI ? exp(-0.5 * zb * zb) / sqrt(2 * PI) : 1);
            double f = whirl(j, W, ROTOR_K + sk * za, ROTOR_IP + sI * zb, NULL, NULL);
            s0 += wa * wb * phi;
            s1 += wa * wb * phi * f;
            s2 += wa * wb * phi * f * f;
        }
    *mean = s1 / s0;
    *std = sqrt(fmax(s2 / s0 - *mean * *mean, 0));
}

/* A wheel of inertia J on a torsion spring K and a damper c (1 DOF): s = -c/2J ±
 * i √(K/J - c²/4J²). */
static const char wheel_fmt[] =
    "gravity: [0, 0, 0]\n"
    "parameters: {J: 0.0371, K: 12.7, c: %s}\n"
    "bodies:\n"
    "  - name: wheel\n"
    "    joint: {name: q, parent: ground, axis: [0, 0, 1], stiffness: K, damping: %s}\n"
    "    inertia: {mass: 1.3, I: [0.02, 0.02, J]}\n";

static void write_wheel(const char *name, const char *c, const char *damping, char *path,
                        size_t len)
{
    char text[1024];
    snprintf(text, sizeof text, wheel_fmt, c, damping);
    write_model(name, text, path, len);
}

/* The rotor with a damper c0 - a Ω on each hinge (a damping that the speed erodes, as a
 * destabilizing aerodynamic or friction effect): every root's growth rate crosses 0 at
 * c = 0, Ω_f = c0/a, where P(s) = Id s² + (c + i Ip Ω) s + k has imaginary roots. */
static const char eroded[] =
    "gravity: [0, 0, 0]\n"
    "parameters: {k: 500, Id: 0.05, Ip: 0.08, c0: 0.5, a: 0.01}\n"
    "bodies:\n"
    "  - name: gimbal\n"
    "    joint: {name: tx, parent: ground, axis: [1, 0, 0], stiffness: k, damping: c0 - a*Omega}\n"
    "  - name: housing\n"
    "    joint: {name: ty, parent: gimbal, axis: [0, 1, 0], stiffness: k, damping: c0 - a*Omega}\n"
    "  - name: disk\n"
    "    joint: {name: spin, parent: housing, axis: [0, 0, 1], speed: Omega}\n"
    "    inertia: {mass: 3, I: [Id, Id, Ip]}\n"
    "tolerances: {c0: 6%}\n";

/* ------------------------------------------------------- --problem parsing ---- */

/* Every computing command takes --problem full|undamped and says so in --help; an
 * unknown value is a usage error (exit 1, nothing on stdout); check takes no --problem. */
START_TEST(problem_option)
{
    const char *cmds[] = {"modes " ROTOR " --omega 1", "sens " ROTOR " --omega 1",
                          "sweep " ROTOR " --omega 1:1:1", "critical " ROTOR " --omega 0:1"};
    const char *names[] = {"modes", "sens", "sweep", "critical"};
    for (int i = 0; i < 4; i++) {
        char args[256], *out, *err;
        snprintf(args, sizeof args, "%s --problem damped", cmds[i]);
        ck_assert_int_eq(fx_run(scratch, args, &out, &err), 1);
        ck_assert_msg(out[0] == '\0', "%s: stdout %s", args, out);
        ck_assert_msg(strstr(err, "--problem 'damped'") && strstr(err, "full or undamped") &&
                          strstr(err, "--help"),
                      "%s: %s", args, err);
        free(out), free(err);
        snprintf(args, sizeof args, "%s --problem", cmds[i]);
        ck_assert_int_eq(fx_run(scratch, args, NULL, NULL), 1);
        for (int p = 0; p < 2; p++) {
            snprintf(args, sizeof args, "%s --problem %s", cmds[i], p ? "full" : "undamped");
            ck_assert_msg(fx_run(scratch, args, NULL, &err) == 0, "%s: %s", args, err);
            free(err);
        }
        snprintf(args, sizeof args, "%s --help", names[i]);
        ck_assert_int_eq(fx_run(scratch, args, &out, NULL), 0);
        ck_assert_msg(strstr(out, "--problem P") && strstr(out, "full (default)") &&
                          strstr(out, "undamped"),
                      "%s: %s", args, out);
        if (i == 2) /* sweep documents the new columns */
            ck_assert(strstr(out, "zeta<j>") && strstr(out, "growth<j>") &&
                      strstr(out, "dzeta<j>/d<P>") && strstr(out, "defective"));
        if (i == 3)
            ck_assert_ptr_nonnull(strstr(out, "flutter"));
        free(out);
    }
    ck_assert_int_eq(fx_run(scratch, "check " ROTOR " --problem full", NULL, NULL), 1);
    char *out;
    ck_assert_int_eq(fx_run(scratch, "--help", &out, NULL), 0);
    ck_assert_ptr_nonnull(strstr(out, "--problem undamped"));
    free(out);
}
END_TEST

/* --problem undamped keeps the columns of earlier versions exactly (the values are the
 * *_undamped answers in tests/data/answers). */
START_TEST(undamped_columns)
{
    csv c = run_csv("sweep examples/double_pendulum.yaml --omega 0:1:1 --problem undamped", 0);
    const char *header[] = {"Omega",       "q:theta1",    "q:theta2",    "lambda1",
                            "lambda2",     "freq1",       "freq2",       "dfreq1/dL1",
                            "dfreq1/dL2",  "dfreq2/dL1",  "dfreq2/dL2",  "mean1",
                            "mean2",       "std1",        "std2",        "lambda_std1",
                            "lambda_std2", "p_crossed1",  "p_crossed2",  "share1/L1",
                            "share1/L2",   "share2/L1",   "share2/L2",   "gyro",
                            "status"};
    ck_assert_int_eq(c.ncol, (int)(sizeof header / sizeof *header));
    for (int k = 0; k < c.ncol; k++)
        ck_assert_str_eq(c.cell[k], header[k]);
    csv_free(&c);
    c = run_csv("modes examples/double_pendulum.yaml --omega 1 --csv --problem undamped", 0);
    const char *mh[] = {"Omega",  "mode",     "lambda",   "freq",       "status",    "q:theta1",
                        "q:theta2", "phi:theta1", "phi:theta2", "gyro_norm", "gyro"};
    ck_assert_int_eq(c.ncol, (int)(sizeof mh / sizeof *mh));
    for (int k = 0; k < c.ncol; k++)
        ck_assert_str_eq(c.cell[k], mh[k]);
    csv_free(&c);
    c = run_csv("sens examples/simple_pendulum.yaml --omega 2 --wrt L --csv --problem undamped",
                0);
    ck_assert_int_eq(c.ncol, 4);
    ck_assert_str_eq(c.cell[3], "dfreq1");
    csv_free(&c);
}
END_TEST

/* ------------------------------------------------ the paper's pendulums ---- */

/* Column classes when the two problems are compared on Ĉ = 0: the same computation
 * (exact), another formula for the same derivative (round-off), the full problem's own
 * columns (zero). */
static int same_bits(const char *h)
{
    static const char *const pre[] = {"Omega", "q:", "lambda", "freq", "mean", "lambda_std",
                                      "p_crossed", "mc_", "gyro", "status"};
    for (size_t i = 0; i < sizeof pre / sizeof *pre; i++)
        if (!strncmp(h, pre[i], strlen(pre[i])))
            return 1;
    return 0;
}

/* sweep, modes and critical on the planar pendulums (Ĉ = 0): the full problem prints
 * the undamped numbers.  The frequencies, λ, q, first-order means, lambda_std,
 * p_crossed and Monte Carlo are the same bits (s = iω exactly); the derivative columns
 * (d Im s/db from yᴴ Q' x / yᴴ Q_s x, not dλ/db / 2ω), std, share and the quadrature
 * (a node at λ = -1e-16 has ω = -1e-8, Im s = 0) agree to round-off; ζ, growth and
 * dζ are 0. */
START_TEST(pendulums_both_problems)
{
    const char *runs[] = {
        "sweep examples/simple_pendulum.yaml --omega 0:6:0.5 --mc 40 --seed 3 --quadrature 8",
        "sweep examples/double_pendulum.yaml --omega 0:6:0.5 --mc 40 --seed 5 --quadrature 6",
    };
    for (int f = 0; f < 2; f++) {
        char args[512];
        snprintf(args, sizeof args, "%s --problem undamped", runs[f]);
        csv u = run_csv(args, 0), full = run_csv(runs[f], 0);
        ck_assert_int_eq(u.nrow, full.nrow);
        ck_assert_int_eq(full.ncol, u.ncol + (f ? 8 : 3));
        int compared = 0;
        for (int k = 0; k < u.ncol; k++) {
            const char *h = u.cell[k];
            for (int r = 0; r < u.nrow; r++) {
                const char *a = csv_at(&u, r, k), *b = cell_of(&full, r, h);
                ck_assert_msg(b != NULL, "no column %s in the full sweep", h);
                if (same_bits(h)) {
                    ck_assert_msg(!strcmp(a, b), "%s row %d: undamped %s, full %s", h, r, a, b);
                } else {
                    double x = csv_num(&u, r, h), y = csv_num(&full, r, h);
                    ck_assert_msg(fabs(x - y) <= 1e-12 * fabs(x) + 1e-14,
                                  "%s row %d: undamped %.17g, full %.17g", h, r, x, y);
                }
                compared++;
            }
        }
        ck_assert_int_gt(compared, 100);
        for (int k = 0; k < full.ncol; k++) {
            const char *h = full.cell[k];
            if (strncmp(h, "zeta", 4) && strncmp(h, "growth", 6) && strncmp(h, "dzeta", 5))
                continue;
            for (int r = 0; r < full.nrow; r++)
                ck_assert_msg(fabs(csv_num(&full, r, h)) <= 1e-15, "%s row %d: %s", h, r,
                              csv_at(&full, r, k));
        }
        csv_free(&u);
        csv_free(&full);
    }
    /* modes: λ, freq, status the same; the complex shapes are φ (phase 0 or π) */
    const char *speeds[] = {"1.25", "3", "5"};
    for (int t = 0; t < 3; t++) {
        char args[256];
        snprintf(args, sizeof args, "modes examples/double_pendulum.yaml --omega %s --csv",
                 speeds[t]);
        csv full = run_csv(args, 0);
        snprintf(args + strlen(args), sizeof args - strlen(args), " --problem undamped");
        csv u = run_csv(args, 0);
        for (int r = 0; r < 2; r++) {
            const char *same[] = {"lambda", "freq", "status", "q:theta1", "q:theta2", "gyro"};
            for (int k = 0; k < 6; k++)
                ck_assert_str_eq(cell_of(&full, r, same[k]), cell_of(&u, r, same[k]));
            ck_assert_str_eq(cell_of(&full, r, "kind"), "stable");
            const char *joints[] = {"theta1", "theta2"};
            for (int i = 0; i < 2; i++) {
                char mag[48], ph[48], phi[48];
                snprintf(mag, sizeof mag, "mag:%s", joints[i]);
                snprintf(ph, sizeof ph, "phase:%s", joints[i]);
                snprintf(phi, sizeof phi, "phi:%s", joints[i]);
                double p = csv_num(&full, r, ph), x = csv_num(&full, r, mag) * cos(p);
                ck_assert(p == 0 || p == PI);
                ck_assert_double_eq(x, csv_num(&u, r, phi));
            }
        }
        csv_free(&full);
        csv_free(&u);
    }
    /* critical: the same events (the resonance by Newton on freq - Ω instead of
     * λ - Ω², the same root to speed_tol) */
    csv full = run_csv("critical examples/double_pendulum.yaml --omega 0:6 --order 1 --order 2 "
                       "--csv", 0);
    csv u = run_csv("critical examples/double_pendulum.yaml --omega 0:6 --order 1 --order 2 "
                    "--csv --problem undamped", 0);
    ck_assert_int_eq(full.nrow, u.nrow);
    ck_assert_int_ge(u.nrow, 3);
    for (int r = 0; r < u.nrow; r++) {
        for (int k = 0; k < 3; k++)
            ck_assert_str_eq(csv_at(&full, r, k), csv_at(&u, r, k));
        ck_assert_double_rel(csv_num(&full, r, "Omega"), csv_num(&u, r, "Omega"), 1e-12);
        ck_assert_double_rel(csv_num(&full, r, "std"), csv_num(&u, r, "std"), 1e-9);
    }
    csv_free(&full);
    csv_free(&u);
}
END_TEST

/* ------------------------------------------------- the gyroscopic rotor ---- */

/* The example's sweep against the closed form: the whirl roots, their derivatives in k
 * and Ip, the first-order std of both tolerances (σ_k = 5, σ_Ip = 0.08 · 2 %/3), ζ and
 * growth 0 (Ĉ skew: no damping); at rest the repeated pair moves together with k, so its
 * first order is given.  The undamped problem says √(k/Id) = 100 at every speed. */
START_TEST(gyroscopic_rotor_sweep)
{
    csv c = run_csv("sweep " ROTOR " --omega 0:150:5", 0);
    csv u = run_csv("sweep " ROTOR " --omega 0:150:5 --problem undamped", 0);
    ck_assert_int_eq(c.nrow, 31);
    double sk = 0.03 * ROTOR_K / 3, sI = 0.02 * ROTOR_IP / 3;
    for (int r = 0; r < c.nrow; r++) {
        double W = csv_num(&c, r, "Omega");
        for (int j = 0; j < 2; j++) {
            char name[48];
            double dk, dI, w = whirl(j, W, ROTOR_K, ROTOR_IP, &dk, &dI);
            snprintf(name, sizeof name, "freq%d", j + 1);
            ck_assert_rel_at(csv_num(&c, r, name), w, 1e-12, name, W);
            ck_assert_rel_at(csv_num(&u, r, name), 100, 1e-12, "undamped freq", W);
            snprintf(name, sizeof name, "dfreq%d/dk", j + 1);
            ck_assert_rel_at(csv_num(&c, r, name), dk, 1e-10, name, W);
            snprintf(name, sizeof name, "dfreq%d/dIp", j + 1);
            ck_assert_msg(fabs(csv_num(&c, r, name) - dI) <= 1e-10 * (fabs(dI) + W),
                          "%s at %g: %.17g, closed form %.17g", name, W, csv_num(&c, r, name),
                          dI);
            snprintf(name, sizeof name, "std%d", j + 1);
            ck_assert_rel_at(csv_num(&c, r, name), hypot(dk * sk, dI * sI), 1e-10, name, W);
            char fname[48];
            snprintf(name, sizeof name, "mean%d", j + 1);
            snprintf(fname, sizeof fname, "freq%d", j + 1);
            ck_assert_double_eq(csv_num(&c, r, name), csv_num(&c, r, fname));
            const char *zero[] = {"zeta%d", "growth%d"};
            for (int z = 0; z < 2; z++) {
                snprintf(name, sizeof name, zero[z], j + 1);
                ck_assert_msg(fabs(csv_num(&c, r, name)) <= 1e-12, "%s at %g", name, W);
            }
            snprintf(name, sizeof name, "share%d/k", j + 1);
            ck_assert_rel_at(csv_num(&c, r, name), dk * dk * sk * sk /
                                                       (dk * dk * sk * sk + dI * dI * sI * sI),
                             1e-9, name, W);
        }
        ck_assert_str_eq(cell_of(&c, r, "status"), "ok");
        ck_assert(csv_num(&c, r, "gyro") > 0 || W == 0);
    }
    csv_free(&c);
    csv_free(&u);
}
END_TEST

/* critical --order 1 --order 3: the backward whirl (Id w² + Ip Ω w - k = 0) meets w = KΩ
 * at Ω² = k/(K² Id + K Ip), the forward one (Id w² - Ip Ω w - k = 0) only where K > Ip/Id
 * = 1.6, at Ω² = k/(K² Id - K Ip); each with the std of the implicit function theorem
 * (order 1: dΩ/dk = Ω/2k, dΩ/dIp = -Ω/2(Id + Ip)); no flutter (no damping).  The
 * undamped problem puts the resonance of order 1 at 100 rad/s. */
START_TEST(gyroscopic_rotor_critical)
{
    csv c = run_csv("critical " ROTOR " --omega 0:150 --order 1 --order 3 --csv", 0);
    double Id = ROTOR_ID, Ip = ROTOR_IP, k = ROTOR_K;
    double Wc = sqrt(k / (Id + Ip));
    double sd = hypot(Wc / (2 * k) * 0.03 * k / 3, Wc / (2 * (Id + Ip)) * 0.02 * Ip / 3);
    const struct {
        int mode;
        double order, omega;
    } want[] = {{1, 3, sqrt(k / (9 * Id + 3 * Ip))}, {2, 3, sqrt(k / (9 * Id - 3 * Ip))},
                {1, 1, Wc}};
    ck_assert_int_eq(c.nrow, 3);
    for (int r = 0; r < 3; r++) {
        ck_assert_str_eq(csv_at(&c, r, 0), "resonance");
        ck_assert_int_eq(atoi(csv_at(&c, r, 1)), want[r].mode);
        ck_assert_double_rel(csv_num(&c, r, "order"), want[r].order, 0);
        ck_assert_double_rel(csv_num(&c, r, "Omega"), want[r].omega, 1e-11);
        ck_assert(csv_num(&c, r, "std") > 0);
    }
    ck_assert_double_rel(csv_num(&c, 2, "std"), sd, 1e-8);
    csv_free(&c);
    c = run_csv("critical " ROTOR " --omega 0:150 --order 1 --csv --problem undamped", 0);
    for (int r = 0; r < c.nrow; r++)
        ck_assert_double_rel(csv_num(&c, r, "Omega"), 100, 1e-10);
    csv_free(&c);
}
END_TEST

/* modes: the whirl roots, ζ = 0, circular whirl shapes (equal magnitudes, phases ±π/2:
 * backward and forward turn opposite ways), x' M^ x = 1 with M^ = Id I; sens: d Im s/dIp
 * and dgrowth = 0. */
START_TEST(gyroscopic_rotor_modes)
{
    csv c = run_csv("modes " ROTOR " --omega 50 --csv", 0);
    ck_assert_int_eq(c.nrow, 2);
    double ph[2];
    for (int j = 0; j < 2; j++) {
        ck_assert_double_rel(csv_num(&c, j, "freq"), whirl(j, 50, ROTOR_K, ROTOR_IP, NULL, NULL),
                             1e-12);
        ck_assert_str_eq(cell_of(&c, j, "kind"), "stable");
        ck_assert_str_eq(cell_of(&c, j, "status"), "ok");
        double a = csv_num(&c, j, "mag:tx"), b = csv_num(&c, j, "mag:ty");
        ck_assert_double_rel(a, b, 1e-12);
        ck_assert_double_rel(ROTOR_ID * (a * a + b * b), 1, 1e-12);
        ck_assert_double_eq(csv_num(&c, j, "phase:tx"), 0); /* the largest: real positive */
        ph[j] = csv_num(&c, j, "phase:ty");
        ck_assert_double_rel(fabs(ph[j]), PI / 2, 1e-12);
    }
    ck_assert(ph[0] * ph[1] < 0);
    csv_free(&c);
    c = run_csv("sens " ROTOR " --omega 50 --wrt Ip --wrt Omega --csv", 0);
    double dI, dW;
    for (int j = 0; j < 2; j++) {
        char name[48];
        whirl(j, 50, ROTOR_K, ROTOR_IP, NULL, &dI);
        snprintf(name, sizeof name, "dfreq%d", j + 1);
        ck_assert_double_rel(csv_num(&c, 0, name), dI, 1e-10);
        double r = sqrt(ROTOR_IP * ROTOR_IP * 2500 + 4 * ROTOR_ID * ROTOR_K);
        dW = (ROTOR_IP * ROTOR_IP * 50 / r + (j ? 1 : -1) * ROTOR_IP) / (2 * ROTOR_ID);
        ck_assert_double_rel(csv_num(&c, 1, name), dW, 1e-10);
        snprintf(name, sizeof name, "dgrowth%d", j + 1);
        ck_assert(fabs(csv_num(&c, 0, name)) <= 1e-9 * fabs(dI));
    }
    csv_free(&c);
}
END_TEST

/* Monte Carlo and the quadrature of the full frequencies in the command: within 4
 * standard errors and 1e-9 of the exact moments (both tolerances); the same bits for 1
 * and 2 threads. */
START_TEST(gyroscopic_rotor_statistics_cli)
{
    const char *base = "sweep " ROTOR " --omega 50:50:1 --mc 600 --seed 17 --quadrature 10";
    char args[256], *one, *two;
    snprintf(args, sizeof args, "%s --threads 1", base);
    ck_assert_int_eq(fx_run(scratch, args, &one, NULL), 0);
    snprintf(args, sizeof args, "%s --threads 2", base);
    ck_assert_int_eq(fx_run(scratch, args, &two, NULL), 0);
    ck_assert_str_eq(one, two);
    free(two);
    csv c = csv_parse(one);
    for (int j = 0; j < 2; j++) {
        double mean, std;
        whirl_moments(j, 50, 0.03 * ROTOR_K / 3, 0.02 * ROTOR_IP / 3, &mean, &std);
        char name[48];
        snprintf(name, sizeof name, "quad_mean%d", j + 1);
        ck_assert_double_rel(csv_num(&c, 0, name), mean, 1e-10);
        snprintf(name, sizeof name, "quad_std%d", j + 1);
        ck_assert_double_rel(csv_num(&c, 0, name), std, 1e-8);
        snprintf(name, sizeof name, "mc_mean%d", j + 1);
        double mm = csv_num(&c, 0, name);
        snprintf(name, sizeof name, "mc_std%d", j + 1);
        double ms = csv_num(&c, 0, name);
        snprintf(name, sizeof name, "mc_se_std%d", j + 1);
        double se = csv_num(&c, 0, name);
        ck_assert_msg(fabs(mm - mean) <= 4 * std / sqrt(600), "mode %d: MC mean %g, exact %g",
                      j + 1, mm, mean);
        ck_assert_msg(fabs(ms - std) <= 4 * se, "mode %d: MC std %g, exact %g (se %g)", j + 1,
                      ms, std, se);
        /* first order is close too: the response is nearly linear over ±3 % */
        snprintf(name, sizeof name, "std%d", j + 1);
        ck_assert_double_rel(csv_num(&c, 0, name), std, 1e-3);
    }
    csv_free(&c);
}
END_TEST

/* ------------------------------------------------- statistics, library ---- */

/* The rotor at 50 rad/s and its nominal solve. */
static spt_data *rotor_at(const spt_model *m, double W)
{
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(spt_set_omega(d, W), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    return d;
}

/* Monte Carlo on the full problem within 4 standard errors of the exact moments of the
 * whirl roots (a tolerance on Ip alone: 1-D integration); the library's default is the
 * undamped problem, whose √(k/Id) does not move with Ip. */
START_TEST(monte_carlo_full)
{
    spt_model *m = fx_load_file(ROTOR);
    spt_data *d = rotor_at(m, 50);
    spt_stats *w = spt_stats_create(m);
    spt_tolerance t = fx_tolerance(m, "Ip", 0.03);
    spt_mc_options o;
    spt_mc_default_options(&o);
    ck_assert_int_eq(o.problem, SPT_PROBLEM_UNDAMPED);
    o.samples = 2000;
    o.seed = 424242;
    double mean[2], std[2], se[2], cr[2];
    long lost = -1, failed = -1;
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &t, NULL, &o, mean, std, se, cr, &lost, &failed),
                     SPT_OK);
    for (int j = 0; j < 2; j++) {
        ck_assert_double_rel(mean[j], 100, 1e-12);
        ck_assert(std[j] <= 1e-12);
    }
    o.problem = SPT_PROBLEM_FULL;
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &t, NULL, &o, mean, std, se, cr, &lost, &failed),
                     SPT_OK);
    ck_assert_int_eq(lost, 0);
    ck_assert_int_eq(failed, 0);
    for (int j = 0; j < 2; j++) {
        double em, es;
        whirl_moments(j, 50, 0, 0.03 * ROTOR_IP / 3, &em, &es);
        ck_assert_msg(fabs(mean[j] - em) <= 4 * es / sqrt(o.samples), "mode %d: %g vs %g", j + 1,
                      mean[j], em);
        ck_assert_msg(se[j] > 0 && fabs(std[j] - es) <= 4 * se[j], "mode %d: std %g vs %g (se %g)",
                      j + 1, std[j], es, se[j]);
        ck_assert_double_eq(cr[j], 0);
    }
    /* a problem that is neither */
    o.problem = (spt_problem)7;
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &t, NULL, &o, mean, std, se, cr, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_message(spt_stats_error(w)->text, "problem");
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The quadrature of the full frequencies against the exact moments: one tolerance (Ip)
 * and two (k and Ip, a tensor product); no tolerance at all is the nominal part's
 * frequencies, also when the nominal workspace never solved its full modes. */
START_TEST(quadrature_full)
{
    spt_model *m = fx_load_file(ROTOR);
    spt_data *d = rotor_at(m, 50);
    spt_stats *w = spt_stats_create(m);
    spt_tolerance t[2] = {fx_tolerance(m, "Ip", 0.03), fx_tolerance(m, "k", 0.05)};
    spt_quad_options o;
    spt_quad_default_options(&o);
    ck_assert_int_eq(o.problem, SPT_PROBLEM_UNDAMPED);
    o.problem = SPT_PROBLEM_FULL;
    o.nodes = 12;
    for (int ntol = 1; ntol <= 2; ntol++) {
        double mean[2], std[2];
        int conv = 0;
        long solves = 0;
        ck_assert_int_eq(spt_quadrature(w, d, ntol, t, NULL, &o, mean, std, &conv, &solves),
                         SPT_OK);
        ck_assert_int_eq(conv, 1);
        ck_assert_int_eq(solves, ntol == 1 ? 12 : 144);
        for (int j = 0; j < 2; j++) {
            double em, es;
            whirl_moments(j, 50, ntol == 2 ? 0.05 * ROTOR_K / 3 : 0, 0.03 * ROTOR_IP / 3, &em,
                          &es);
            ck_assert_double_rel(mean[j], em, 1e-12);
            ck_assert_double_rel(std[j], es, 1e-9);
        }
    }
    spt_tolerance zero = fx_tolerance(m, "Ip", 0);
    double mean[2], std[2];
    ck_assert_int_eq(spt_quadrature(w, d, 1, &zero, NULL, &o, mean, std, NULL, NULL), SPT_OK);
    for (int j = 0; j < 2; j++) {
        ck_assert_double_rel(mean[j], whirl(j, 50, ROTOR_K, ROTOR_IP, NULL, NULL), 1e-12);
        ck_assert_double_eq(std[j], 0);
    }
    o.problem = SPT_PROBLEM_UNDAMPED;
    ck_assert_int_eq(spt_quadrature(w, d, 1, t, NULL, &o, mean, std, NULL, NULL), SPT_OK);
    ck_assert_double_rel(mean[0], 100, 1e-12);
    o.problem = (spt_problem)-1;
    ck_assert_int_eq(spt_quadrature(w, d, 1, t, NULL, &o, mean, std, NULL, NULL), SPT_EINVAL);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* spt_first_order_std: the std of the full frequencies from dfreq with correlated
 * tolerances, std² = s_k² + s_Ip² + 2ρ s_k s_Ip, shares summing to 1; a NaN derivative
 * (a defective root) gives NaN, not 0; bad tolerances are refused. */
START_TEST(first_order_full)
{
    spt_model *m = fx_load_file(ROTOR);
    spt_data *d = rotor_at(m, 50);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    spt_tolerance t[2] = {fx_tolerance(m, "k", 0.03), fx_tolerance(m, "Ip", 0.02)};
    int params[2] = {t[0].param, t[1].param};
    double dg[4], df[4], dz[4], std[2], share[4];
    ck_assert_int_eq(spt_full_sensitivity(d, 2, params, NULL, dg, df, dz), SPT_OK);
    double rho = 0.6, R[4] = {1, rho, rho, 1};
    ck_assert_int_eq(spt_first_order_std(d, 2, t, R, df, std, share, NULL), SPT_OK);
    double sk = 0.03 * ROTOR_K / 3, sI = 0.02 * ROTOR_IP / 3;
    for (int j = 0; j < 2; j++) {
        double dk, dI;
        whirl(j, 50, ROTOR_K, ROTOR_IP, &dk, &dI);
        double a = dk * sk, b = dI * sI;
        ck_assert_double_rel(std[j], sqrt(a * a + b * b + 2 * rho * a * b), 1e-10);
        ck_assert_double_rel(share[j] + share[j + 2], 1, 1e-12);
        ck_assert_double_rel(share[j], (a * a + rho * a * b) / (a * a + b * b + 2 * rho * a * b),
                             1e-9);
    }
    /* independent: NULL R; a row with NaN */
    df[1] = NAN;
    ck_assert_int_eq(spt_first_order_std(d, 2, t, NULL, df, std, share, NULL), SPT_OK);
    ck_assert(isfinite(std[0]) && isnan(std[1]) && isnan(share[1]) && isnan(share[3]));
    spt_tolerance bad = t[0];
    bad.tol = -1;
    spt_error e;
    ck_assert_int_eq(spt_first_order_std(d, 1, &bad, NULL, df, std, NULL, &e), SPT_EINVAL);
    ck_assert_message(e.text, NULL);
    ck_assert_int_eq(spt_first_order_std(NULL, 1, t, NULL, df, std, NULL, NULL), SPT_EINVAL);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The rotor at rest: the two tilt modes are one repeated root.  A tolerance on k moves
 * both alike (the cluster does not split: first order is valid); Omega splits them
 * (dfreq/dΩ = ∓Ip/2Id): the cluster splits.  Before any sensitivity: repeated says. */
START_TEST(full_cluster_splits)
{
    spt_model *m = fx_load_file(ROTOR);
    spt_data *d = rotor_at(m, 0);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    for (int j = 1; j <= 2; j++) {
        ck_assert_int_eq(spt_full_mode_repeated(d, j), 1);
        ck_assert_int_eq(spt_full_mode_splits(d, j), 1);
    }
    int k = spt_param_index(m, "k"), om = 0;
    double dg[2], df[2];
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &k, NULL, dg, df, NULL), SPT_OK);
    for (int j = 1; j <= 2; j++)
        ck_assert_int_eq(spt_full_mode_splits(d, j), 0);
    ck_assert_double_rel(df[0], df[1], 1e-12);
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &om, NULL, dg, df, NULL), SPT_OK);
    for (int j = 1; j <= 2; j++)
        ck_assert_int_eq(spt_full_mode_splits(d, j), 1);
    ck_assert_double_rel(df[0], -ROTOR_IP / (2 * ROTOR_ID), 1e-10);
    ck_assert_double_rel(df[1], ROTOR_IP / (2 * ROTOR_ID), 1e-10);
    /* a simple root never splits; a bad index says 0 */
    spt_set_omega(d, 50);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    ck_assert_int_eq(spt_full_mode_splits(d, 1), 0);
    ck_assert_int_eq(spt_full_mode_splits(d, 3), 0);
    ck_assert_int_eq(spt_full_mode_splits(NULL, 1), 0);
    spt_data_free(d);
    spt_model_free(m);
    /* the command at rest: std given (k, Ip move the pair alike at Ω = 0) */
    fx_scratch(scratch);
    csv c = run_csv("sweep " ROTOR " --omega 0:0:1", 0);
    ck_assert_double_rel(csv_num(&c, 0, "std1"), 0.1 * 0.03 * ROTOR_K / 3, 1e-10);
    ck_assert_str_eq(cell_of(&c, 0, "status"), "ok");
    csv_free(&c);
    fx_scratch_remove(scratch);
}
END_TEST

/* ------------------------------------------------------ critical speeds ---- */

/* Flutter where the eroded damper c0 - aΩ crosses 0: both roots at Ω_f = c0/a with
 * std = σ_c0 / a (implicit function theorem on Re s(Ω, c0) = 0; σ_c0 = 6 % c0 / 3);
 * library and command; none on the undamped problem. */
START_TEST(critical_flutter)
{
    spt_model *m = fx_load_text(eroded);
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    spt_critical_options o;
    spt_critical_default_options(&o);
    ck_assert_int_eq(o.problem, SPT_PROBLEM_UNDAMPED);
    o.problem = SPT_PROBLEM_FULL;
    spt_tolerance t = *spt_tolerance_at(m, 0);
    spt_critical out[8];
    int count = -1;
    double sd = 0.06 * 0.5 / 3 / 0.01;
    ck_assert_int_eq(spt_critical_speeds(d, 0, 80, 0, NULL, 1, &t, &o, out, 8, &count), SPT_OK);
    ck_assert_int_eq(count, 2);
    for (int e = 0; e < 2; e++) {
        ck_assert_int_eq(out[e].kind, SPT_CRIT_FLUTTER);
        ck_assert_double_eq(out[e].order, 0);
        ck_assert_double_rel(out[e].omega, 50, 1e-10);
        ck_assert_double_rel(out[e].std, sd, 1e-8);
    }
    ck_assert(out[0].mode != out[1].mode);
    /* the undamped problem has no flutter (and no event here at all) */
    o.problem = SPT_PROBLEM_UNDAMPED;
    ck_assert_int_eq(spt_critical_speeds(d, 0, 80, 0, NULL, 1, &t, &o, out, 8, &count), SPT_OK);
    ck_assert_int_eq(count, 0);
    o.problem = (spt_problem)3;
    ck_assert_int_eq(spt_critical_speeds(d, 0, 80, 0, NULL, 1, &t, &o, out, 8, &count),
                     SPT_EINVAL);
    spt_data_free(d);
    spt_model_free(m);
    char path[256], args[512];
    write_model("eroded.yaml", eroded, path, sizeof path);
    snprintf(args, sizeof args, "critical %s --omega 0:80 --csv", path);
    csv c = run_csv(args, 0);
    ck_assert_int_eq(c.nrow, 2);
    for (int r = 0; r < 2; r++) {
        ck_assert_str_eq(csv_at(&c, r, 0), "flutter");
        ck_assert_double_rel(csv_num(&c, r, "Omega"), 50, 1e-10);
        ck_assert_double_rel(csv_num(&c, r, "std"), sd, 1e-8);
    }
    csv_free(&c);
    /* past Ω_f the rotor whirls unstably: modes says so and exits 3, sweep says unstable */
    snprintf(args, sizeof args, "modes %s --omega 60 --csv", path);
    c = run_csv(args, 3);
    for (int r = 0; r < 2; r++) {
        ck_assert_str_eq(cell_of(&c, r, "kind"), "flutter");
        ck_assert_str_eq(cell_of(&c, r, "status"), "unstable");
        ck_assert(csv_num(&c, r, "growth") > 0 && csv_num(&c, r, "freq") > 0);
    }
    csv_free(&c);
    snprintf(args, sizeof args, "sweep %s --omega 40:60:10", path);
    c = run_csv(args, 0);
    ck_assert_str_eq(cell_of(&c, 0, "status"), "ok");
    ck_assert_str_eq(cell_of(&c, 2, "status"), "unstable");
    ck_assert(csv_num(&c, 2, "growth1") > 0 && csv_num(&c, 2, "zeta1") < 0);
    csv_free(&c);
    snprintf(args, sizeof args, "modes %s --omega 60", path);
    char *text, *err;
    ck_assert_int_eq(fx_run(scratch, args, &text, &err), 3);
    ck_assert_msg(strstr(text, "flutter") && strstr(err, "mode 1 grows"), "%s\n%s", text, err);
    free(text);
    free(err);
}
END_TEST

/* ---------------------------------------------------- damped mechanisms ---- */

/* The damped rotor blade example: the command's roots are the library's, det Q(s) = 0
 * (n = 2: by hand), ζ of the lag mode near 10 %, the undamped frequency differs; dζ/dclag
 * against central differences through --set. */
START_TEST(damped_blade)
{
    csv c = run_csv("modes examples/rotor_blade_damped.yaml --omega 30 --csv", 0);
    spt_model *m = fx_load_file("examples/rotor_blade_damped.yaml");
    spt_data *d = rotor_at(m, 30);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    const double *M = spt_mass_matrix(d), *K = spt_stiffness_matrix(d), *C = spt_gyro_matrix(d);
    csv u = run_csv("modes examples/rotor_blade_damped.yaml --omega 30 --csv --problem undamped",
                    0);
    for (int j = 0; j < 2; j++) {
        double f = csv_num(&c, j, "freq"), g = csv_num(&c, j, "growth");
        ck_assert_double_eq(f, spt_full_freq(d)[j]);
        ck_assert_double_eq(g, spt_full_growth(d)[j]);
        double complex s = g + I * f, Q[4];
        double scale = 0;
        for (int i = 0; i < 4; i++) {
            Q[i] = s * s * M[i] + s * C[i] + K[i];
            scale = fmax(scale, cabs(s * s * M[i]) + cabs(s * C[i]) + fabs(K[i]));
        }
        ck_assert_msg(cabs(Q[0] * Q[3] - Q[1] * Q[2]) <= 1e-13 * scale * scale,
                      "mode %d: |det Q(s)| = %g", j + 1, cabs(Q[0] * Q[3] - Q[1] * Q[2]));
        ck_assert(g < 0);
        ck_assert_double_rel(csv_num(&c, j, "zeta"), -g / cabs(s), 1e-12);
        ck_assert(fabs(f - csv_num(&u, j, "freq")) > 1e-6 * f);
    }
    ck_assert_msg(fabs(csv_num(&c, 0, "zeta") - 0.1) < 0.01, "lag zeta %g", csv_num(&c, 0, "zeta"));
    csv_free(&c);
    csv_free(&u);
    spt_data_free(d);
    spt_model_free(m);
    /* dζ/dclag and dfreq/dclag by central differences of the sweep */
    const double h = 1e-3;
    char args[256];
    csv base = run_csv("sweep examples/rotor_blade_damped.yaml --omega 10:30:20", 0);
    snprintf(args, sizeof args, "sweep examples/rotor_blade_damped.yaml --omega 10:30:20 "
             "--set clag=%.17g", 450 + h);
    csv up = run_csv(args, 0);
    snprintf(args, sizeof args, "sweep examples/rotor_blade_damped.yaml --omega 10:30:20 "
             "--set clag=%.17g", 450 - h);
    csv dn = run_csv(args, 0);
    for (int r = 0; r < 2; r++)
        for (int j = 1; j <= 2; j++) {
            char q[48], dq[32];
            const char *what[] = {"zeta", "freq"};
            for (int w = 0; w < 2; w++) {
                snprintf(q, sizeof q, "%s%d", what[w], j);
                snprintf(dq, sizeof dq, "d%s%d/dclag", what[w], j);
                double fd = (csv_num(&up, r, q) - csv_num(&dn, r, q)) / (2 * h);
                double ad = csv_num(&base, r, dq);
                ck_assert_msg(fabs(ad - fd) <= 1e-6 * fabs(ad) + 1e-10,
                              "row %d %s: %.17g, FD %.17g", r, dq, ad, fd);
            }
        }
    csv_free(&base);
    csv_free(&up);
    csv_free(&dn);
}
END_TEST

/* One damped degree of freedom in the command: s = -c/2J ± i√(K/J - c²/4J²) and its
 * derivatives (sens); a negative damper grows (modes exit 3, sweep status unstable, its
 * freq Im s and growth > 0); critical damping 2√(KJ) is defective: its derivative cells
 * are empty and the status says so (exit 0), never NaN. */
START_TEST(one_dof_cli)
{
    const double J = 0.0371, K = 12.7, c = 0.093;
    char path[256], args[512];
    write_wheel("wheel.yaml", "0.093", "c", path, sizeof path);
    snprintf(args, sizeof args, "sens %s --omega 0 --wrt c --wrt K --csv", path);
    csv t = run_csv(args, 0);
    double wd = sqrt(K / J - c * c / (4 * J * J));
    ck_assert_double_rel(csv_num(&t, 0, "dgrowth1"), -1 / (2 * J), 1e-10);
    ck_assert_double_rel(csv_num(&t, 0, "dfreq1"), -c / (4 * J * J) / wd, 1e-9);
    ck_assert_double_rel(csv_num(&t, 1, "dfreq1"), 1 / (2 * J * wd), 1e-10);
    ck_assert(fabs(csv_num(&t, 1, "dgrowth1")) <= 1e-12);
    csv_free(&t);
    snprintf(args, sizeof args, "sweep %s --omega 0:0:1 --tol c=5%%", path);
    t = run_csv(args, 0);
    ck_assert_double_rel(csv_num(&t, 0, "freq1"), wd, 1e-12);
    ck_assert_double_rel(csv_num(&t, 0, "growth1"), -c / (2 * J), 1e-12);
    ck_assert_double_rel(csv_num(&t, 0, "zeta1"), c / (2 * sqrt(K * J)), 1e-12);
    ck_assert_double_rel(csv_num(&t, 0, "std1"), c * 0.05 / 3 * c / (4 * J * J) / wd, 1e-8);
    csv_free(&t);

    write_wheel("negative.yaml", "-0.093", "c", path, sizeof path);
    snprintf(args, sizeof args, "modes %s --omega 0 --csv", path);
    t = run_csv(args, 3);
    ck_assert_str_eq(cell_of(&t, 0, "status"), "unstable");
    ck_assert_str_eq(cell_of(&t, 0, "kind"), "flutter");
    ck_assert_double_rel(csv_num(&t, 0, "growth"), c / (2 * J), 1e-12);
    csv_free(&t);
    snprintf(args, sizeof args, "sweep %s --omega 0:1:1 --tol K=1%%", path);
    t = run_csv(args, 0);
    for (int r = 0; r < 2; r++) {
        ck_assert_str_eq(cell_of(&t, r, "status"), "unstable");
        ck_assert_double_rel(csv_num(&t, r, "freq1"), wd, 1e-12);
        ck_assert(csv_num(&t, r, "growth1") > 0);
        csv_num(&t, r, "dfreq1/dK"); /* the derivative exists */
    }
    csv_free(&t);
    /* undamped: the damper is not seen at all */
    snprintf(args, sizeof args, "modes %s --omega 0 --csv --problem undamped", path);
    t = run_csv(args, 0);
    ck_assert_double_rel(csv_num(&t, 0, "freq"), sqrt(K / J), 1e-12);
    csv_free(&t);

    write_wheel("critical.yaml", "0", "2*sqrt(K*J)", path, sizeof path);
    snprintf(args, sizeof args, "sweep %s --omega 0:1:1 --tol K=1%%", path);
    char *out, *err;
    ck_assert_int_eq(fx_run(scratch, args, &out, &err), 0);
    ck_assert_msg(strstr(err, "defective"), "%s", err);
    ck_assert_msg(!strstr(out, "nan") && !strstr(out, "inf"), "%s", out);
    t = csv_parse(out);
    free(err);
    for (int r = 0; r < 2; r++) {
        ck_assert_str_eq(cell_of(&t, r, "status"), "defective");
        ck_assert_str_eq(cell_of(&t, r, "dfreq1/dK"), "");
        ck_assert_str_eq(cell_of(&t, r, "dzeta1/dK"), "");
        ck_assert_str_eq(cell_of(&t, r, "std1"), "");
        ck_assert_str_eq(cell_of(&t, r, "share1/K"), "");
        csv_num(&t, r, "lambda_std1"); /* the stiffness's statistics stay */
        ck_assert_double_rel(csv_num(&t, r, "zeta1"), 1, 1e-6);
    }
    csv_free(&t);
    snprintf(args, sizeof args, "modes %s --omega 0 --csv", path);
    t = run_csv(args, 0);
    ck_assert_str_eq(cell_of(&t, 0, "status"), "defective");
    /* a double root: real or a pair with Im s at round-off, either way ζ = 1 */
    ck_assert(!strcmp(cell_of(&t, 0, "kind"), "overdamped") ||
              !strcmp(cell_of(&t, 0, "kind"), "stable"));
    ck_assert_double_rel(csv_num(&t, 0, "zeta"), 1, 1e-6);
    csv_free(&t);
    snprintf(args, sizeof args, "sens %s --omega 0 --wrt K", path);
    ck_assert_int_eq(fx_run(scratch, args, &out, &err), 0);
    ck_assert_msg(strstr(out, "dfreq1/dK = undefined (defective root)"), "%s", out);
    ck_assert_msg(strstr(err, "defective"), "%s", err);
    free(out), free(err);
}
END_TEST

/* The absorber at rest on the full problem: a zero root, defective, status neutral as
 * on the undamped problem (exit 0); and the tuned mode is found on the full
 * frequencies. */
START_TEST(absorber_full)
{
    const char *model = "parameters: {m: 0.2, R: 0.2, r: 0.05}\n"
                        "bodies:\n"
                        "  - name: hub\n"
                        "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
                        "  - name: pendulum\n"
                        "    joint: {name: phi, parent: hub, at: [R, 0, 0], axis: [0, 0, 1]}\n"
                        "    point: {mass: m, at: [r, 0, 0]}\n";
    char path[256], args[512];
    write_model("absorber.yaml", model, path, sizeof path);
    snprintf(args, sizeof args, "sweep %s --omega 0:2:1 --tol r=1%%", path);
    csv c = run_csv(args, 0);
    ck_assert_str_eq(cell_of(&c, 0, "status"), "neutral");
    ck_assert_str_eq(cell_of(&c, 0, "dfreq1/dr"), "");
    ck_assert_str_eq(cell_of(&c, 1, "status"), "ok");
    ck_assert_double_rel(csv_num(&c, 2, "freq1"), 4, 1e-12);
    csv_free(&c);
    snprintf(args, sizeof args, "critical %s --omega 0:100 --order 2 --tol r=1%% --csv", path);
    c = run_csv(args, 0);
    ck_assert_int_eq(c.nrow, 1);
    ck_assert_str_eq(csv_at(&c, 0, 0), "tuned");
    ck_assert_double_rel(csv_num(&c, 0, "std"), 0.01 / 3, 1e-9);
    csv_free(&c);
}
END_TEST

Suite *problem_suite(void)
{
    Suite *s = suite_create("problem");
    TCase *tc = tcase_create("command");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, problem_option);
    tcase_add_test(tc, undamped_columns);
    tcase_add_test(tc, pendulums_both_problems);
    tcase_add_test(tc, gyroscopic_rotor_sweep);
    tcase_add_test(tc, gyroscopic_rotor_critical);
    tcase_add_test(tc, gyroscopic_rotor_modes);
    tcase_add_test(tc, gyroscopic_rotor_statistics_cli);
    tcase_add_test(tc, critical_flutter);
    tcase_add_test(tc, damped_blade);
    tcase_add_test(tc, one_dof_cli);
    tcase_add_test(tc, absorber_full);
    suite_add_tcase(s, tc);

    tc = tcase_create("statistics");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, monte_carlo_full);
    tcase_add_test(tc, quadrature_full);
    tcase_add_test(tc, first_order_full);
    tcase_add_test(tc, full_cluster_splits);
    suite_add_tcase(s, tc);
    return s;
}
