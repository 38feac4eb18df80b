/* Tolerance statistics (DESIGN Sec. 6) on the simple pendulum, whose exact moments the
 * test computes itself: adaptive Simpson on the closed form, split at the part's
 * critical value and mapped by z = z_c ± u², an integrator independent of the
 * library's Gauss rules. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tests/fixtures.h"
#include "suites.h"
#include "testutil.h"

#define G 9.80665
#define PI 3.14159265358979323846

/* the closed form (DESIGN Sec. 7) */
static double omega_exact(double L, double W)
{
    double a = 1.5 * G / L;
    if (W * W < a)
        return sqrt(a - W * W);
    double c = a / (W * W);
    return W * sqrt(1 - c * c);
}

typedef struct {
    double W, L0, s, zc, mu;
    int side, power; /* power 1: ω, 2: (ω - mu)² */
} integrand;

/* the integrand in u on one side of the cusp: f(z) φ(z) dz/du with z = zc ± u² */
static double f_u(const integrand *I, double u)
{
    double z = I->zc + (I->side ? u * u : -u * u);
    double w = omega_exact(I->L0 * (1 + I->s * z), I->W);
    double v = I->power == 1 ? w : (w - I->mu) * (w - I->mu);
    return v * exp(-0.5 * z * z) / sqrt(2 * PI) * 2 * u;
}

static double simpson(const integrand *I, double a, double b, double fa, double fm, double fb,
                      double whole, double eps, int depth)
{
    double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
    double flm = f_u(I, lm), frm = f_u(I, rm);
    double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
    if (depth <= 0 || fabs(left + right - whole) <= 15 * eps)
        return left + right + (left + right - whole) / 15;
    return simpson(I, a, m, fa, flm, fm, left, eps / 2, depth - 1) +
           simpson(I, m, b, fm, frm, fb, right, eps / 2, depth - 1);
}

static double integrate(integrand *I, int power)
{
    double sum = 0;
    I->power = power;
    for (I->side = 0; I->side < 2; I->side++) {
        double span = I->side ? 9 - I->zc : I->zc + 9;
        if (span <= 0)
            continue;
        double b = sqrt(span), fa = f_u(I, 0), fm = f_u(I, b / 2), fb = f_u(I, b);
        sum += simpson(I, 0, b, fa, fm, fb, b / 6 * (fa + 4 * fm + fb), 1e-15, 40);
    }
    return sum;
}

/* exact mean and std of ω for L = L0 (1 + s z), z standard normal */
static void exact_moments(double W, double s, double *mean, double *std)
{
    integrand I = {.W = W, .L0 = 1, .s = s, .zc = (1.5 * G / (W * W) - 1) / s};
    if (I.zc < -9 || I.zc > 9)
        I.zc = I.zc < 0 ? -9 : 9; /* no cusp inside: one side covers [-9, 9] */
    *mean = I.mu = integrate(&I, 1);
    *std = sqrt(integrate(&I, 2));
}

static spt_tolerance tol_L(const spt_model *m, double T)
{
    return (spt_tolerance){.param = spt_param_index(m, "L"), .tol = T, .relative = 1,
                           .dist = SPT_DIST_NORMAL};
}

START_TEST(quadrature_smooth)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_tolerance t = tol_L(m, 0.03);
    const double speeds[] = {0.5, 2.0, 3.5, 4.5, 6.0};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double W = speeds[k], mu, sd, qm, qs;
        int conv = 0;
        long solves = 0;
        exact_moments(W, 0.01, &mu, &sd);
        spt_set_omega(d, W);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        ck_assert_int_eq(spt_quadrature(d, 1, &t, NULL, 12, &qm, &qs, &conv, &solves), SPT_OK);
        ck_assert_int_eq(conv, 1);
        ck_assert_int_eq(solves, 12); /* smooth: plain Gauss-Hermite, one solve a node */
        ck_assert_rel_at(qm, mu, 1e-10, "quad mean", W);
        ck_assert_rel_at(qs, sd, 1e-10, "quad std", W);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(quadrature_across_critical)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_tolerance t = tol_L(m, 0.03);
    double wc = sqrt(1.5 * G);
    const double offsets[] = {-0.05, -0.02, -0.004, 0.0, 0.003, 0.02, 0.05};
    for (size_t k = 0; k < sizeof offsets / sizeof *offsets; k++) {
        double W = wc + offsets[k], mu, sd, qm, qs;
        int conv = 0;
        exact_moments(W, 0.01, &mu, &sd);
        spt_set_omega(d, W);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        ck_assert_int_eq(spt_quadrature(d, 1, &t, NULL, 20, &qm, &qs, &conv, NULL), SPT_OK);
        ck_assert_int_eq(conv, 1);
        ck_assert_rel_at(qm, mu, 1e-6, "split-rule mean", W);
        ck_assert_rel_at(qs, sd, 1e-6, "split-rule std", W);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(monte_carlo_converges)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_tolerance t = tol_L(m, 0.03);
    const double speeds[] = {2.0, 3.81, 5.0};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double W = speeds[k], mu, sd, mm, ms, se, cr;
        long failed = -1;
        exact_moments(W, 0.01, &mu, &sd);
        spt_set_omega(d, W);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        spt_mc_options o;
        spt_mc_default_options(&o);
        o.samples = 3000;
        o.seed = 20261214;
        double straight = 0; /* the branch continued from low speeds: θ = 0 */
        o.branch_q = &straight;
        ck_assert_int_eq(spt_monte_carlo(d, 1, &t, NULL, &o, &mm, &ms, &se, &cr, &failed),
                         SPT_OK);
        ck_assert_int_eq(failed, 0);
        ck_assert_msg(fabs(mm - mu) <= 4 * sd / sqrt(o.samples), "MC mean %g vs %g", mm, mu);
        ck_assert_msg(se > 0 && fabs(ms - sd) <= 4 * se, "MC std %g vs %g (se %g)", ms, sd, se);
        /* past their own critical speed: L > L_c(Ω), probability 1 - Φ(z_c) */
        double zc = (1.5 * G / (W * W) - 1) / 0.01, p = 0.5 * erfc(zc / sqrt(2.0));
        double se_p = sqrt(p * (1 - p) / o.samples);
        ck_assert_msg(fabs(cr - p) <= 4 * se_p + 1e-12, "crossed %g vs %g", cr, p);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(monte_carlo_thread_independent)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m);
    spt_tolerance t[2] = {{.param = spt_param_index(m, "L1"), .tol = 0.06, .relative = 1},
                          {.param = spt_param_index(m, "L2"), .tol = 0.02,
                           .dist = SPT_DIST_UNIFORM}};
    spt_set_omega(d, 2.7);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double r[2][4][2];
    for (int threads = 1; threads <= 2; threads++) {
        spt_mc_options o;
        spt_mc_default_options(&o);
        o.samples = 400;
        o.seed = 7;
        o.threads = threads;
        ck_assert_int_eq(spt_monte_carlo(d, 2, t, NULL, &o, r[threads - 1][0],
                                         r[threads - 1][1], r[threads - 1][2],
                                         r[threads - 1][3], NULL),
                         SPT_OK);
    }
    ck_assert(memcmp(r[0], r[1], sizeof r[0]) == 0);
    /* and another seed gives other numbers */
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = 400;
    o.seed = 8;
    double other[4][2];
    ck_assert_int_eq(spt_monte_carlo(d, 2, t, NULL, &o, other[0], other[1], other[2], other[3],
                                     NULL),
                     SPT_OK);
    ck_assert(other[1][0] != r[0][1][0]);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* First order misses the O(σ²) terms: its error against the exact std grows as T². */
START_TEST(first_order_is_second_order_accurate)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    int iL = spt_param_index(m, "L");
    double err[2];
    spt_set_omega(d, 2.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    for (int k = 0; k < 2; k++) {
        double T = 0.03 * (k + 1), dl, fm, fs, qm, qs;
        spt_tolerance t = tol_L(m, T);
        ck_assert_int_eq(spt_sensitivity(d, 1, &iL, NULL, &dl, NULL), SPT_OK);
        ck_assert_int_eq(
            spt_first_order_stats(d, 1, &t, NULL, &dl, &fm, &fs, NULL, NULL, NULL), SPT_OK);
        ck_assert_int_eq(spt_quadrature(d, 1, &t, NULL, 12, &qm, &qs, NULL, NULL), SPT_OK);
        err[k] = fabs(fs - qs) / qs;
        ck_assert(err[k] < 0.01);
        ck_assert(fabs(fm - qm) / qm < (T / 3) * (T / 3) * 10);
    }
    ck_assert_msg(err[1] / err[0] > 3 && err[1] / err[0] < 5, "error ratio %g", err[1] / err[0]);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(first_order_near_critical)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    int iL = spt_param_index(m, "L");
    spt_tolerance t = tol_L(m, 0.03);
    double wc = sqrt(1.5 * G);
    spt_set_omega(d, wc - 0.01);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double dl, fm, fs, ls, pc;
    ck_assert_int_eq(spt_sensitivity(d, 1, &iL, NULL, &dl, NULL), SPT_OK);
    ck_assert_int_eq(spt_first_order_stats(d, 1, &t, NULL, &dl, &fm, &fs, &ls, &pc, NULL),
                     SPT_OK);
    /* λ = 3g/(2L) - Ω² is linear in 1/L: σ_λ = 3g/(2L²) σ_L, p = Φ(-λ/σ_λ) */
    double lam = 1.5 * G - (wc - 0.01) * (wc - 0.01), sl = 1.5 * G * 0.01;
    ck_assert_rel_at(ls, sl, 1e-12, "lambda_std", wc - 0.01);
    ck_assert_rel_at(pc, 0.5 * erfc(lam / sl / sqrt(2.0)), 1e-10, "p_crossed", wc - 0.01);
    ck_assert_rel_at(fs, sl / (2 * sqrt(lam)), 1e-12, "std", wc - 0.01);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(shares_and_correlation)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m);
    int p[3] = {spt_param_index(m, "L1"), spt_param_index(m, "L2"), spt_param_index(m, "m")};
    spt_tolerance t[3] = {{.param = p[0], .tol = 0.03, .relative = 1},
                          {.param = p[1], .tol = 0.05, .relative = 1},
                          {.param = p[2], .tol = 0.1, .relative = 1}};
    spt_set_omega(d, 3.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double dl[6], std[2], share[6];
    ck_assert_int_eq(spt_sensitivity(d, 3, p, NULL, dl, NULL), SPT_OK);
    ck_assert_int_eq(spt_first_order_stats(d, 3, t, NULL, dl, NULL, std, NULL, NULL, share),
                     SPT_OK);
    for (int j = 0; j < 2; j++) {
        double w = spt_omega_n(d)[j], s1 = dl[j] / (2 * w) * 0.01, s2 = dl[2 + j] / (2 * w) * 0.05 / 3;
        ck_assert_rel_at(std[j], sqrt(s1 * s1 + s2 * s2), 1e-9, "std", 3.0);
        ck_assert_rel_at(share[j] + share[2 + j] + share[4 + j], 1, 1e-12, "shares", 3.0);
        ck_assert_rel_at(share[j], s1 * s1 / (std[j] * std[j]), 1e-9, "share L1", 3.0);
        ck_assert(fabs(share[4 + j]) < 1e-12); /* equal masses scale out of ω */
        /* fully correlated: σ = |s1 + s2|; anti-correlated: |s1 - s2| */
        for (int sign = -1; sign <= 1; sign += 2) {
            double R[9] = {1, sign, 0, sign, 1, 0, 0, 0, 1}, sc[2];
            ck_assert_int_eq(spt_first_order_stats(d, 3, t, R, dl, NULL, sc, NULL, NULL, NULL),
                             SPT_OK);
            ck_assert_rel_at(sc[j], fabs(s1 + sign * s2), 1e-9, "correlated std", 3.0);
        }
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(correlation_not_psd)
{
    spt_model *m = spt_model_create();
    int a = spt_param(m, "a", 1.0), b = spt_param(m, "b", 2.0), c = spt_param(m, "c", 3.0);
    ck_assert(a > 0 && b > 0 && c > 0);
    int pa = spt_param_index(m, "a"), pb = spt_param_index(m, "b"), pc = spt_param_index(m, "c");
    spt_tolerance t[3] = {{.param = pa, .tol = 0.1}, {.param = pb, .tol = 0.1}, {.param = pc, .tol = 0.1}};
    for (int i = 0; i < 3; i++)
        ck_assert_int_eq(spt_add_tolerance(m, &t[i]), SPT_OK);
    ck_assert_int_eq(spt_add_correlation(m, pa, pb, 1.5), SPT_EMODEL); /* |ρ| > 1 */
    spt_set_location(m, 17, 3);
    ck_assert_int_eq(spt_add_correlation(m, pa, pb, 0.9), SPT_OK);
    ck_assert_int_eq(spt_add_correlation(m, pa, pc, 0.9), SPT_OK);
    ck_assert_int_eq(spt_add_correlation(m, pb, pc, -0.9), SPT_OK);
    /* a rod on a spinning shaft, so that the model is otherwise valid */
    spt_joint j;
    spt_joint_init(&j);
    j.name = "spin";
    j.prescribed = 1;
    j.speed = spt_omega(m);
    int shaft = spt_body_add(m, "shaft", &j);
    spt_joint_init(&j);
    j.name = "theta", j.parent = shaft, j.axis[1] = SPT_ONE, j.axis[2] = SPT_ZERO;
    int bar = spt_body_add(m, "bar", &j);
    spt_expr down[3] = {0, 0, spt_const(m, -1)}, at[3] = {0};
    ck_assert_int_eq(spt_add_rod(m, bar, a, b, down, at), SPT_OK);
    ck_assert_int_eq(spt_model_finalize(m), SPT_EMODEL);
    int line, col;
    spt_model_error_location(m, &line, &col);
    ck_assert_int_eq(line, 17);
    ck_assert_int_eq(col, 3);
    ck_assert_ptr_nonnull(strstr(spt_model_error(m), "semi-definite"));
    spt_model_free(m);
}
END_TEST

/* Two tolerances across a critical speed: no split rule; the quadrature must say it has
 * not converged instead of returning a number, and converge where the response is
 * smooth. */
START_TEST(quadrature_reports_no_convergence)
{
    spt_model *m = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m);
    spt_tolerance t[2] = {{.param = spt_param_index(m, "L1"), .tol = 0.03, .relative = 1},
                          {.param = spt_param_index(m, "L2"), .tol = 0.03, .relative = 1}};
    double mean[2], std[2];
    int conv = -1;
    long solves = 0;
    spt_set_omega(d, 2.68);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_quadrature(d, 2, t, NULL, 8, mean, std, &conv, &solves), SPT_OK);
    ck_assert_int_eq(conv, 0);
    ck_assert_int_eq(solves, 8 * 8 + 15 * 15); /* K and 2K - 1 nodes per variable */
    spt_set_omega(d, 1.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_quadrature(d, 2, t, NULL, 8, mean, std, &conv, &solves), SPT_OK);
    ck_assert_int_eq(conv, 1);
    ck_assert_int_eq(solves, 64);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Every statistics call rejects a tolerance on a parameter that does not exist, a
 * negative tolerance and a matrix that is no correlation matrix. */
START_TEST(statistics_bad_arguments)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_set_omega(d, 2);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    spt_tolerance bad[3] = {{.param = 100, .tol = 0.03, .relative = 1},
                            {.param = spt_param_index(m, "L"), .tol = -0.1},
                            {.param = spt_param_index(m, "L"), .tol = 0.1, .dist = 7}};
    double mean, std, R4 = 4, dl = 1;
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = 10;
    for (int k = 0; k < 3; k++) {
        ck_assert_int_eq(spt_monte_carlo(d, 1, &bad[k], NULL, &o, &mean, &std, NULL, NULL, NULL),
                         SPT_EINVAL);
        ck_assert_int_eq(spt_quadrature(d, 1, &bad[k], NULL, 4, &mean, &std, NULL, NULL),
                         SPT_EINVAL);
        ck_assert_int_eq(spt_first_order_stats(d, 1, &bad[k], NULL, &dl, &mean, &std, NULL,
                                               NULL, NULL),
                         SPT_EINVAL);
        ck_assert(strlen(spt_data_error(d)) > 0);
    }
    spt_tolerance good = tol_L(m, 0.03);
    ck_assert_int_eq(spt_monte_carlo(d, 1, &good, &R4, &o, &mean, &std, NULL, NULL, NULL),
                     SPT_EINVAL);
    o.threads = -3;
    ck_assert_int_eq(spt_monte_carlo(d, 1, &good, NULL, &o, &mean, &std, NULL, NULL, NULL),
                     SPT_EINVAL);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A uniform tolerance: Gauss-Legendre in the uniform variable converges as fast as
 * Gauss-Hermite does for a normal one.  Exact moments by Simpson over L in [L0 - T,
 * L0 + T] (smooth at Ω = 2). */
START_TEST(quadrature_uniform)
{
    spt_model *m = fx_paper_pendulum(1);
    spt_data *d = spt_data_create(m);
    spt_tolerance t = {.param = spt_param_index(m, "L"), .tol = 0.03, .relative = 1,
                       .dist = SPT_DIST_UNIFORM};
    const int N = 20000;
    double s1 = 0, s2 = 0, h = 0.06 / N;
    for (int pass = 0; pass < 2; pass++)
        for (int i = 0; i <= N; i++) {
            double w = omega_exact(0.97 + i * h, 2.0), c = (i == 0 || i == N) ? 1 : i % 2 ? 4 : 2;
            if (pass == 0)
                s1 += c * w * h / 3 / 0.06;
            else
                s2 += c * (w - s1) * (w - s1) * h / 3 / 0.06;
        }
    spt_set_omega(d, 2.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double mean, std;
    int conv = 0;
    ck_assert_int_eq(spt_quadrature(d, 1, &t, NULL, 6, &mean, &std, &conv, NULL), SPT_OK);
    ck_assert_int_eq(conv, 1);
    ck_assert_rel_at(mean, s1, 1e-12, "uniform quad mean", 2.0);
    ck_assert_rel_at(std, sqrt(s2), 1e-9, "uniform quad std", 2.0);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

Suite *statistics_suite(void)
{
    Suite *s = suite_create("statistics");
    TCase *tc = tcase_create("moments");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, quadrature_smooth);
    tcase_add_test(tc, quadrature_across_critical);
    tcase_add_test(tc, monte_carlo_converges);
    tcase_add_test(tc, monte_carlo_thread_independent);
    tcase_add_test(tc, first_order_is_second_order_accurate);
    tcase_add_test(tc, first_order_near_critical);
    tcase_add_test(tc, shares_and_correlation);
    tcase_add_test(tc, correlation_not_psd);
    tcase_add_test(tc, quadrature_reports_no_convergence);
    tcase_add_test(tc, statistics_bad_arguments);
    tcase_add_test(tc, quadrature_uniform);
    suite_add_tcase(s, tc);
    return s;
}
