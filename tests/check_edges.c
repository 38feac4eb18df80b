/* Right answers at the edges (issue: parts that lose their equilibrium, ...): models of
 * our own with closed forms, built through the public API. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/csv.h"
#include "tests/fixtures.h"
#include "testutil.h"

/* A centrifugal clutch shoe: mass m on a radial slider with a spring k (rest r0) on a
 * hub spinning about the vertical.  r* = k r0/(k - mΩ²), ω² = k/m - Ω², and no
 * equilibrium at all past √(k/m): the spring no longer holds the shoe. */
static spt_model *clutch(double m_, double k_, double r0_)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr mass = spt_param(m, "m", m_), k = spt_param(m, "k", k_), r0 = spt_param(m, "r0", r0_);
    spt_joint j;
    int hub = fx_shaft(m);
    spt_joint_init(&j);
    j.name = "r";
    j.type = SPT_PRISMATIC;
    j.parent = hub;
    j.axis[0] = SPT_ONE, j.axis[2] = SPT_ZERO;
    j.stiffness = k;
    j.rest = r0;
    j.initial = r0;
    int shoe = spt_body_add(m, "shoe", &j);
    spt_expr at[3] = {0};
    ck_assert_int_eq(spt_add_point(m, shoe, mass, at), SPT_OK);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    return m;
}

/* Exact moments of ω = √(k/m - Ω²) over the shoes that have an equilibrium (k > mΩ²),
 * k normal (k0, s): Simpson in u with k = mΩ² + u², which removes the square root at
 * the edge.  Also the probability of k < mΩ². */
static void clutch_exact(double m, double k0, double s, double W, double *mean, double *std,
                         double *p_lost)
{
    const int N = 20000;
    double kc = m * W * W, U = sqrt(k0 + 12 * s - kc), h = U / N, m0 = 0, m1 = 0, m2 = 0;
    for (int i = 0; i <= N; i++) {
        double u = i * h, k = kc + u * u, z = (k - k0) / s;
        double w = (i == 0 || i == N ? 1 : i % 2 ? 4 : 2) * h / 3 * 2 * u * exp(-0.5 * z * z);
        double om = sqrt(fmax(k / m - W * W, 0));
        m0 += w, m1 += w * om, m2 += w * om * om;
    }
    *mean = m1 / m0;
    *std = sqrt(m2 / m0 - *mean * *mean);
    *p_lost = 0.5 * erfc((k0 - kc) / s / sqrt(2.0));
}

/* 16 % of the shoes are past their own √(k/m): Monte Carlo counts them as crossed and
 * gives the moments over the others; the quadrature integrates over the k where the
 * equilibrium exists and matches the exact moments. */
START_TEST(clutch_parts_without_equilibrium)
{
    const double mass = 0.5, k0 = 200, r0 = 0.05, W = 19.9, sk = 0.03 * k0 / 3;
    spt_model *m = clutch(mass, k0, r0);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_set_omega(d, W);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_double_rel(spt_q(d)[0], k0 * r0 / (k0 - mass * W * W), 1e-12);
    ck_assert_double_rel(spt_omega_n(d)[0], sqrt(k0 / mass - W * W), 1e-10);
    double mu, sd, p;
    clutch_exact(mass, k0, sk, W, &mu, &sd, &p);
    spt_tolerance t = {.param = spt_param_index(m, "k"), .tol = 0.03, .relative = 1};

    double qm, qs;
    int conv = 0;
    ck_assert_int_eq(spt_quadrature(w, d, 1, &t, NULL, quad_nodes(12), &qm, &qs, &conv, NULL),
                     SPT_OK);
    ck_assert_int_eq(conv, 1);
    ck_assert_double_rel(qm, mu, 1e-7);
    ck_assert_double_rel(qs, sd, 1e-7);

    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = 4000;
    o.threads = 2;
    double mm, ms, se, cr;
    long lost = -1, failed = -1;
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &t, NULL, &o, &mm, &ms, &se, &cr, &lost, &failed),
                     SPT_OK);
    ck_assert_int_eq(failed, 0);
    ck_assert_int_gt(lost, 0);
    double se_p = sqrt(p * (1 - p) / o.samples);
    ck_assert_msg(fabs(cr - p) <= 4 * se_p, "crossed %g, P(k < m W^2) = %g", cr, p);
    ck_assert_msg(fabs((double)lost / o.samples - p) <= 4 * se_p, "lost %ld", lost);
    ck_assert_msg(fabs(mm - mu) <= 4 * sd / sqrt(o.samples - lost), "MC mean %g vs %g", mm, mu);
    ck_assert_msg(fabs(ms - sd) <= 4 * se, "MC std %g vs %g (se %g)", ms, sd, se);
    /* the lost parts in pieces: the same bits */
    o.samples = 500;
    ck_assert_int_gt(tu_assert_mc_blocks(w, d, 1, &t, NULL, &o), 0);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A disk (Ixx, Iyy, Izz about its centre) spinning at the leaf of a two-hinge gimbal fixed
 * to the ground, springs k on both hinges. */
static spt_model *gimbal_disk(double ixx, double iyy)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr g[3] = {SPT_ZERO, SPT_ZERO, SPT_ZERO};
    ck_assert_int_eq(spt_set_gravity(m, g), SPT_OK);
    spt_joint j;
    spt_joint_init(&j);
    j.name = "tx";
    j.axis[0] = SPT_ONE, j.axis[2] = SPT_ZERO;
    j.stiffness = spt_const(m, 500);
    int gimbal = spt_body_add(m, "gimbal", &j);
    spt_joint_init(&j);
    j.name = "ty";
    j.parent = gimbal;
    j.axis[1] = SPT_ONE, j.axis[2] = SPT_ZERO;
    j.stiffness = spt_const(m, 500);
    int housing = spt_body_add(m, "housing", &j);
    fx_spin_joint(m, &j);
    j.parent = housing;
    int disk = spt_body_add(m, "disk", &j);
    spt_expr com[3] = {0}, I[6] = {spt_const(m, ixx), spt_const(m, iyy), spt_const(m, 0.08)};
    ck_assert_int_eq(spt_add_inertia(m, disk, spt_const(m, 3), com, I), SPT_OK);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    return m;
}

/* An asymmetric disk turns its inertia with the spin: M̂ depends on the spin angle and
 * the linearized system is periodic.  Refused by the solve and by the test alone,
 * naming the mass matrix with its units; the symmetric twin is accepted, with its
 * undamped frequency √(k/Id). */
START_TEST(periodic_system_refused)
{
    spt_model *m = gimbal_disk(0.04, 0.06);
    spt_data *d = spt_data_create(m);
    spt_set_omega(d, 50);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_ENOSTEADY);
    ck_assert_ptr_nonnull(strstr(spt_data_error(d), "mass matrix"));
    ck_assert_ptr_nonnull(strstr(spt_data_error(d), "kg m^2"));
    ck_assert_ptr_nonnull(strstr(spt_data_error(d), "'spin'"));
    spt_set_omega(d, 1);
    spt_reset_q(d);
    ck_assert_int_eq(spt_steady_state(d), SPT_ENOSTEADY);
    ck_assert_ptr_nonnull(strstr(spt_data_error(d), "periodic"));
    spt_data_free(d);
    spt_model_free(m);

    m = gimbal_disk(0.05, 0.05);
    d = spt_data_create(m);
    spt_set_omega(d, 50);
    ck_assert_int_eq(spt_steady_state(d), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_double_rel(spt_omega_n(d)[0], sqrt(500 / 0.05), 1e-12);
    ck_assert_int_eq(spt_steady_state(NULL), SPT_EINVAL);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* spintol check refuses a model with no steady state (exit 2, the defect and its units
 * on stderr) and accepts the symmetric twin. */
START_TEST(check_refuses_periodic_model)
{
    const char *model = "gravity: [0, 0, 0]\n"
                        "bodies:\n"
                        "  - name: gimbal\n"
                        "    joint: {name: tx, type: revolute, parent: ground, axis: [1, 0, 0], "
                        "stiffness: 500}\n"
                        "  - name: housing\n"
                        "    joint: {name: ty, type: revolute, parent: gimbal, axis: [0, 1, 0], "
                        "stiffness: 500}\n"
                        "  - name: disk\n"
                        "    joint: {name: spin, type: revolute, parent: housing, axis: [0, 0, 1], "
                        "speed: Omega}\n"
                        "    inertia: {mass: 3, com: [0, 0, 0], I: [%s, 0.08, 0, 0, 0]}\n";
    const char *inertias[] = {"0.04, 0.06", "0.05, 0.05"};
    char dir[64];
    fx_scratch(dir);
    for (int k = 0; k < 2; k++) {
        char text[1024], path[128], args[256], *err = NULL;
        snprintf(text, sizeof text, model, inertias[k]);
        fx_write_file(dir, "disk.yaml", text, path, sizeof path);
        snprintf(args, sizeof args, "check %s", path);
        int rc = fx_run(dir, args, NULL, &err);
        if (k == 0) {
            ck_assert_int_eq(rc, 2);
            ck_assert_ptr_nonnull(strstr(err, "no steady state"));
            ck_assert_ptr_nonnull(strstr(err, "kg m^2"));
        } else {
            ck_assert_int_eq(rc, 0);
        }
        free(err);
    }
    fx_scratch_remove(dir);
}
END_TEST

/* Two identical arms (uniform bars, 3 kg, 1 m) hinged on a vertical shaft on opposite
 * sides: every frequency twice.  shared: one length L for both (one drawing dimension);
 * else La and Lb, toleranced apart. */
static spt_model *two_arms(int shared)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr mass = spt_param(m, "m", 3.0);
    spt_expr La = spt_param(m, shared ? "L" : "La", 1.0);
    spt_expr Lb = shared ? La : spt_param(m, "Lb", 1.0);
    spt_joint j;
    int shaft = fx_shaft(m);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, at[3] = {0};
    const char *names[2][2] = {{"arm1", "a1"}, {"arm2", "a2"}};
    for (int k = 0; k < 2; k++) {
        spt_joint_init(&j);
        j.name = names[k][1];
        j.parent = shaft;
        j.axis[1] = k ? spt_const(m, -1) : SPT_ONE, j.axis[2] = SPT_ZERO;
        int arm = spt_body_add(m, names[k][0], &j);
        ck_assert_int_eq(spt_add_rod(m, arm, mass, k ? Lb : La, down, at), SPT_OK);
    }
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    return m;
}

/* One shared length tolerance moves both arms alike: the repeated frequency stays
 * differentiable, and first order gives |dω/dL| σ_L (ω² = 3g/2L - Ω²), close to the
 * quadrature reference.  Tolerances on each arm split the pair: no first order. */
START_TEST(symmetric_design_first_order)
{
    const double g = 9.80665, W = 2.0, sL = 0.01;
    spt_model *m = two_arms(1);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_set_omega(d, W);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_mode_repeated(d, 1), 1);
    ck_assert_int_eq(spt_mode_splits(d, 1), 1); /* nothing known before a sensitivity */
    spt_tolerance t = {.param = spt_param_index(m, "L"), .tol = 0.03, .relative = 1};
    double dl[2], mean[2], std[2], lstd[2], pc[2], share[2];
    ck_assert_int_eq(spt_sensitivity(d, 1, &t.param, NULL, dl, NULL), SPT_OK);
    ck_assert_int_eq(spt_mode_splits(d, 1), 0);
    ck_assert_int_eq(spt_mode_splits(d, 2), 0);
    ck_assert_int_eq(spt_first_order_stats(d, 1, &t, NULL, dl, mean, std, lstd, pc, share, NULL),
                     SPT_OK);
    double om = sqrt(1.5 * g - W * W), dwdL = -3 * g / (4 * om);
    double qm[2], qs[2];
    int conv = 0;
    ck_assert_int_eq(spt_quadrature(w, d, 1, &t, NULL, quad_nodes(12), qm, qs, &conv, NULL),
                     SPT_OK);
    for (int k = 0; k < 2; k++) {
        ck_assert_double_rel(dl[k], 2 * om * dwdL, 1e-9);
        ck_assert_double_rel(std[k], fabs(dwdL) * sL, 1e-9);
        ck_assert_double_rel(share[k], 1.0, 1e-12);
        ck_assert_double_rel(std[k], qs[k], 2e-3); /* first order: O(σ²) off */
    }
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);

    m = two_arms(0);
    d = spt_data_create(m);
    spt_set_omega(d, W);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    int p[2] = {spt_param_index(m, "La"), spt_param_index(m, "Lb")};
    double dl2[4];
    ck_assert_int_eq(spt_sensitivity(d, 2, p, NULL, dl2, NULL), SPT_OK);
    ck_assert_int_eq(spt_mode_splits(d, 1), 1);
    ck_assert_int_eq(spt_mode_splits(d, 2), 1);
    /* one arm's length alone moves one of the pair: the cluster's derivatives are
     * 2ω dω/dL (< 0) and 0, ascending */
    ck_assert_double_rel(dl2[0], 2 * om * dwdL, 1e-9);
    ck_assert(fabs(dl2[1]) < 1e-9 * fabs(dl2[0]));
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The same through the command: the repeated frequency of two identical arms with one
 * shared length tolerance gets its first-order columns (empty before). */
START_TEST(symmetric_design_cli)
{
    const char *model = "parameters: {m: 3, L: 1}\n"
                        "bodies:\n"
                        "  - name: shaft\n"
                        "    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], "
                        "speed: Omega}\n"
                        "  - name: arm1\n"
                        "    joint: {name: a1, type: revolute, parent: shaft, axis: [0, 1, 0]}\n"
                        "    rod: {mass: m, length: L, direction: [0, 0, -1]}\n"
                        "  - name: arm2\n"
                        "    joint: {name: a2, type: revolute, parent: shaft, axis: [0, -1, 0]}\n"
                        "    rod: {mass: m, length: L, direction: [0, 0, -1]}\n";
    char dir[64], path[128], args[256], *out = NULL;
    fx_scratch(dir);
    fx_write_file(dir, "arms.yaml", model, path, sizeof path);
    snprintf(args, sizeof args, "sweep %s --omega 1:3:1 --tol L=3%%", path);
    ck_assert_int_eq(fx_run(dir, args, &out, NULL), 0);
    csv c = csv_parse(out);
    ck_assert_int_eq(c.nrow, 3);
    for (int r = 0; r < 3; r++) {
        double W = 1 + r, om = sqrt(1.5 * 9.80665 - W * W), dwdL = -3 * 9.80665 / (4 * om);
        for (int j = 1; j <= 2; j++) {
            char name[32];
            snprintf(name, sizeof name, "std%d", j);
            ck_assert_double_rel(csv_num(&c, r, name), fabs(dwdL) * 0.01, 1e-9);
            snprintf(name, sizeof name, "share%d/L", j);
            ck_assert_double_rel(csv_num(&c, r, name), 1.0, 1e-12);
        }
        ck_assert_str_eq(csv_at(&c, r, csv_col(&c, "status")), "ok");
    }
    csv_free(&c);
    fx_scratch_remove(dir);
}
END_TEST

/* Critical speeds of the clutch shoe over 0:25: the loss of equilibrium at √(k/m) = 20
 * rad/s falls on a point of the default grid (200 steps) and is found there, with its
 * scatter σ_k / (2 m Ω); the resonance ω = Ω at √(k/2m), with σ_k / (4 m Ω). */
START_TEST(critical_on_the_grid)
{
    const double mass = 0.5, k0 = 200, sk = 0.03 * k0 / 3;
    spt_model *m = clutch(mass, k0, 0.05);
    spt_data *d = spt_data_create(m);
    spt_tolerance t = {.param = spt_param_index(m, "k"), .tol = 0.03, .relative = 1};
    double one = 1;
    spt_critical out[8];
    int count = 0;
    ck_assert_int_eq(spt_critical_speeds(d, 0, 25, 1, &one, 1, &t, NULL, out, 8, &count),
                     SPT_OK);
    ck_assert_int_eq(count, 2);
    double Wr = sqrt(k0 / (2 * mass)), Wc = sqrt(k0 / mass);
    ck_assert_int_eq(out[0].kind, SPT_CRIT_RESONANCE);
    ck_assert_double_rel(out[0].omega, Wr, 1e-10);
    ck_assert_double_rel(out[0].std, sk / (4 * mass * Wr), 1e-8);
    ck_assert_int_eq(out[1].kind, SPT_CRIT_INSTABILITY);
    ck_assert_int_eq(out[1].mode, 1);
    ck_assert_double_rel(out[1].omega, Wc, 1e-10);
    ck_assert_double_rel(out[1].std, sk / (2 * mass * Wc), 1e-6);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A centrifugal pendulum absorber: a point mass m on a pendulum of length r hinged at
 * radius R on the hub, swinging in the plane of rotation, ω = Ω √(R/r) at every speed. */
static spt_model *absorber(double R_, double r_)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr mass = spt_param(m, "m", 0.2), R = spt_param(m, "R", R_), r = spt_param(m, "r", r_);
    spt_expr g[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -9.80665)};
    ck_assert_int_eq(spt_set_gravity(m, g), SPT_OK);
    spt_joint j;
    int hub = fx_shaft(m);
    spt_joint_init(&j);
    j.name = "phi";
    j.parent = hub;
    j.at[0] = R;
    int pend = spt_body_add(m, "pendulum", &j);
    spt_expr at[3] = {r, SPT_ZERO, SPT_ZERO};
    ck_assert_int_eq(spt_add_point(m, pend, mass, at), SPT_OK);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    return m;
}

/* Tuned exactly to order 2 (R/r = 4): one event, kind tuned, with the std of the order
 * n = √(R/r) from the tolerance on r (n σ_r / 2r), not dozens of round-off resonances;
 * no event for another order; at rest the frequency is 0 and the solve succeeds. */
START_TEST(tuned_absorber)
{
    spt_model *m = absorber(0.2, 0.05);
    spt_data *d = spt_data_create(m);
    spt_set_omega(d, 0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_double_eq(spt_omega_n(d)[0], 0);
    spt_set_omega(d, 37.3);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_double_rel(spt_omega_n(d)[0], 2 * 37.3, 1e-12);
    spt_tolerance t = {.param = spt_param_index(m, "r"), .tol = 0.01, .relative = 1};
    double orders[2] = {2, 3};
    spt_critical out[8];
    int count = -1;
    ck_assert_int_eq(spt_critical_speeds(d, 0, 100, 2, orders, 1, &t, NULL, out, 8, &count),
                     SPT_OK);
    ck_assert_int_eq(count, 1);
    ck_assert_int_eq(out[0].kind, SPT_CRIT_TUNED);
    ck_assert_int_eq(out[0].mode, 1);
    ck_assert_double_eq(out[0].order, 2);
    ck_assert(isnan(out[0].omega));
    ck_assert_double_rel(out[0].std, 2 * (0.01 * 0.05 / 3) / (2 * 0.05), 1e-9);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The command: critical --order 2 prints the tuned mode once (empty Omega in the CSV),
 * and a sweep from rest reports frequency 0 at Ω = 0 as neutral, exit 0. */
START_TEST(tuned_absorber_cli)
{
    const char *model = "parameters: {m: 0.2, R: 0.2, r: 0.05}\n"
                        "bodies:\n"
                        "  - name: hub\n"
                        "    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], "
                        "speed: Omega}\n"
                        "  - name: pendulum\n"
                        "    joint: {name: phi, type: revolute, parent: hub, at: [R, 0, 0], "
                        "axis: [0, 0, 1]}\n"
                        "    point: {mass: m, at: [r, 0, 0]}\n";
    char dir[64], path[128], args[256], *out = NULL;
    fx_scratch(dir);
    fx_write_file(dir, "absorber.yaml", model, path, sizeof path);
    snprintf(args, sizeof args, "critical %s --omega 0:100 --order 2 --tol r=1%% --csv", path);
    ck_assert_int_eq(fx_run(dir, args, &out, NULL), 0);
    csv c = csv_parse(out);
    ck_assert_int_eq(c.nrow, 1);
    ck_assert_str_eq(csv_at(&c, 0, csv_col(&c, "kind")), "tuned");
    ck_assert_str_eq(csv_at(&c, 0, csv_col(&c, "Omega")), "");
    ck_assert_double_rel(csv_num(&c, 0, "order"), 2, 0);
    ck_assert_double_rel(csv_num(&c, 0, "std"), 0.01 / 3, 1e-9);
    csv_free(&c);
    snprintf(args, sizeof args, "sweep %s --omega 0:2:1 --tol r=1%%", path);
    ck_assert_int_eq(fx_run(dir, args, &out, NULL), 0);
    c = csv_parse(out);
    ck_assert_int_eq(c.nrow, 3);
    ck_assert_str_eq(csv_at(&c, 0, csv_col(&c, "status")), "neutral");
    ck_assert_double_eq(csv_num(&c, 0, "freq1"), 0);
    ck_assert_str_eq(csv_at(&c, 1, csv_col(&c, "status")), "ok");
    ck_assert_double_rel(csv_num(&c, 2, "freq1"), 4, 1e-12);
    csv_free(&c);
    fx_scratch_remove(dir);
}
END_TEST

Suite *edges_suite(void)
{
    Suite *s = suite_create("edges");
    TCase *tc = tcase_create("edges");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, clutch_parts_without_equilibrium);
    tcase_add_test(tc, periodic_system_refused);
    tcase_add_test(tc, check_refuses_periodic_model);
    tcase_add_test(tc, symmetric_design_first_order);
    tcase_add_test(tc, symmetric_design_cli);
    tcase_add_test(tc, critical_on_the_grid);
    tcase_add_test(tc, tuned_absorber);
    tcase_add_test(tc, tuned_absorber_cli);
    suite_add_tcase(s, tc);
    return s;
}
