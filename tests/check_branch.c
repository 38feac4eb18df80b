/* Branch continuation (src/solve/branch.c): the simple pendulum's straight branch past
 * its critical speed, adaptive steps, agreement with the stable equilibrium below it,
 * the sweep pair and its parting, the errors, and a sweep row of the command
 * reproduced through the library. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "fixtures.h"
#include "suites.h"
#include "testutil.h"

#define G 9.80665
#define OMEGA_C 3.8353636 /* √(3g/2L) of the 1 m bar, to 1e-7 */

static spt_model *load_text(const char *text)
{
    return fx_load_text(text);
}

static spt_model *simple_pendulum(void)
{
    return fx_load_file("examples/simple_pendulum.yaml");
}

/* Two arms on hinges offset from the shaft, of different lengths: no pitchfork, so the
 * branch continued from rest bends smoothly and stays the stable equilibrium. */
static const char governor[] =
    "parameters: {m: 1.5, r1: 0.3, r2: 0.35, e: 0.04}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, speed: Omega}\n"
    "  - name: arm1\n"
    "    joint: {name: a1, parent: shaft, at: [e, 0, 0], axis: [0, -1, 0]}\n"
    "    point: {mass: m, at: [0, 0, -r1]}\n"
    "  - name: arm2\n"
    "    joint: {name: a2, parent: shaft, at: [-e, 0, 0], axis: [0, 1, 0]}\n"
    "    point: {mass: m, at: [0, 0, -r2]}\n";

/* A spring-restrained slider on a spinning arm: K̂ = k - m Ω² is singular at 10 rad/s. */
static const char slider[] =
    "parameters: {m: 2, k: 200, r0: 0.1, e: 0.05}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, speed: Omega}\n"
    "  - name: slide\n"
    "    joint: {name: x, type: prismatic, parent: shaft, at: [e, 0, 0], axis: [1, 0, 0],\n"
    "            stiffness: k, rest: r0}\n"
    "    point: {mass: m}\n";

/* The straight-down pendulum stays an equilibrium at every speed: continued without the
 * escape it goes unstable at Ω_c, λ = 3g/2L - Ω² on both sides, q = 0 throughout. */
START_TEST(test_straight_branch)
{
    spt_model *m = simple_pendulum();
    spt_branch *b = spt_branch_create(m);
    ck_assert_ptr_nonnull(b);
    ck_assert_int_eq(spt_branch_set_rest(b, NULL), SPT_OK);
    ck_assert_int_eq(spt_branch_status(b), SPT_OK);
    ck_assert(spt_branch_omega(b) == 0);
    const double speeds[] = {2.385, 3.7, 3.83, 3.84, 4.4, 6, 9.5, 5.5, 3.9, 0.731};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double W = speeds[k];
        ck_assert_msg(spt_branch_step_to(b, W) == SPT_OK, "%s", spt_branch_error(b));
        ck_assert(spt_branch_omega(b) == W);
        ck_assert_msg(fabs(spt_branch_q(b)[0]) < 1e-12, "theta %g at %g", spt_branch_q(b)[0], W);
        ck_assert_rel_at(spt_branch_lambda(b)[0], 1.5 * G - W * W, 1e-12, "lambda", W);
        ck_assert_int_eq(spt_n_unstable(spt_branch_data(b)), W > OMEGA_C);
    }
    /* above Ω_c it is unstable: its growth rate, as for any unstable mode */
    ck_assert_int_eq(spt_branch_step_to(b, 6), SPT_OK);
    ck_assert(spt_branch_lambda(b)[0] < 0);
    ck_assert_rel_at(spt_omega_n(spt_branch_data(b))[0], -sqrt(36 - 1.5 * G), 1e-12, "freq", 6);
    spt_branch_free(b);
    spt_model_free(m);
}
END_TEST

/* The step grows: 0 -> 3 rad/s in a handful of steps, not 150 of 0.02; a small step
 * is one; a smooth bent branch (the governor) is followed to 8 rad/s in few steps. */
START_TEST(test_adaptive_steps)
{
    spt_model *m = simple_pendulum();
    spt_branch *b = spt_branch_create(m);
    ck_assert_int_eq(spt_branch_set_rest(b, NULL), SPT_OK);
    ck_assert_int_eq(spt_branch_step_to(b, 3), SPT_OK);
    ck_assert_msg(spt_branch_steps(b) >= 1 && spt_branch_steps(b) <= 5, "%d steps",
                  spt_branch_steps(b));
    ck_assert_int_eq(spt_branch_step_to(b, 3.01), SPT_OK);
    ck_assert_int_eq(spt_branch_steps(b), 1);
    ck_assert_int_eq(spt_branch_step_to(b, 3.01), SPT_OK); /* already there */
    ck_assert_int_eq(spt_branch_steps(b), 0);
    /* a step limit is kept */
    spt_branch_options o;
    spt_branch_default_options(&o);
    o.max_step = 0.25;
    ck_assert_int_eq(spt_branch_set_options(b, &o), SPT_OK);
    ck_assert_int_eq(spt_branch_step_to(b, 1.01), SPT_OK);
    ck_assert_int_eq(spt_branch_steps(b), 8);
    spt_branch_free(b);
    spt_model_free(m);

    m = load_text(governor);
    b = spt_branch_create(m);
    ck_assert_int_eq(spt_branch_set_rest(b, NULL), SPT_OK);
    ck_assert_msg(spt_branch_step_to(b, 8) == SPT_OK, "%s", spt_branch_error(b));
    ck_assert_msg(spt_branch_steps(b) <= 12, "%d steps", spt_branch_steps(b));
    ck_assert(spt_branch_q(b)[0] > 0.5); /* the arms are well out */
    spt_branch_free(b);
    spt_model_free(m);
}
END_TEST

/* Below the first critical speed the branch continued from rest is the stable
 * equilibrium: the same q and λ as spt_equilibrium from the initial values, at speeds
 * reached upward and downward. */
START_TEST(test_agrees_with_stable)
{
    const char *models[] = {NULL, governor};
    const double speeds[2][6] = {{0.731, 2.385, 3.7, 3.83, 1.5, 0},
                                 {0.731, 2.385, 5.5, 8, 12, 4.4}};
    for (int k = 0; k < 2; k++) {
        spt_model *m = models[k] ? load_text(models[k]) : simple_pendulum();
        spt_branch *b = spt_branch_create(m);
        spt_data *d = spt_data_create(m);
        int n = spt_nfree(m);
        ck_assert_int_eq(spt_branch_set_rest(b, NULL), SPT_OK);
        for (int i = 0; i < 6; i++) {
            double W = speeds[k][i];
            ck_assert_msg(spt_branch_step_to(b, W) == SPT_OK, "%s", spt_branch_error(b));
            spt_reset_q(d);
            spt_set_omega(d, W);
            ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
            ck_assert_int_eq(spt_n_unstable(spt_branch_data(b)), 0);
            ck_assert_array_rel("q", spt_branch_q(b), spt_q(d), n, 1e-10);
            for (int j = 0; j < n; j++)
                ck_assert_rel_at(spt_branch_lambda(b)[j], spt_lambda(d)[j], 1e-10, "lambda", W);
            /* the workspace is linearized there: sensitivities work */
            int omega = 0;
            double dq[2], dl[2];
            ck_assert_int_eq(spt_branch_sensitivity(b, 1, &omega, dq, dl, NULL), SPT_OK);
        }
        spt_data_free(d);
        spt_branch_free(b);
        spt_model_free(m);
    }
}
END_TEST

/* A start at a given state: the stable equilibrium at 5 rad/s, continued without the
 * escape down and up, stays on the bent branch (cos θ = 3g/(2LΩ²)). */
START_TEST(test_set_at_state)
{
    spt_model *m = simple_pendulum();
    spt_data *d = spt_data_create(m);
    spt_branch *b = spt_branch_create(m);
    spt_set_omega(d, 5);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_branch_set(b, d), SPT_OK);
    ck_assert(spt_branch_omega(b) == 5);
    const double speeds[] = {4.4, 3.9, 6, 9.5};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double W = speeds[k];
        ck_assert_msg(spt_branch_step_to(b, W) == SPT_OK, "%s", spt_branch_error(b));
        ck_assert_rel_at(spt_branch_q(b)[0], acos(1.5 * G / (W * W)), 1e-12, "theta", W);
    }
    spt_branch_free(b);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The sweep pair: the same point below Ω_c (the stable workspace gets the branch's
 * solution), parted for good above it (stable: bent; the branch: straight, unstable). */
START_TEST(test_sweep_pair)
{
    spt_model *m = simple_pendulum();
    spt_data *d = spt_data_create(m);
    spt_branch *b = spt_branch_create(m);
    for (int k = 0; k <= 15; k++) {
        double W = 3.0 + 0.1 * k;
        ck_assert_msg(spt_branch_sweep_point(b, d, W) == SPT_OK, "%s", spt_data_error(d));
        ck_assert_int_eq(spt_branch_status(b), SPT_OK);
        ck_assert(spt_branch_omega(b) == W);
        ck_assert_int_eq(spt_n_unstable(d), 0);
        ck_assert_msg(spt_branch_parted(b) == (W > OMEGA_C), "parted %d at %g",
                      spt_branch_parted(b), W);
        ck_assert(fabs(spt_branch_q(b)[0]) < 1e-12);
        ck_assert_rel_at(spt_branch_lambda(b)[0], 1.5 * G - W * W, 1e-12, "branch lambda", W);
        if (W < OMEGA_C) {
            ck_assert(spt_q(d)[0] == spt_branch_q(b)[0]);
            ck_assert(spt_lambda(d)[0] == spt_branch_lambda(b)[0]);
        } else {
            ck_assert_rel_at(spt_q(d)[0], acos(1.5 * G / (W * W)), 1e-12, "theta", W);
            ck_assert(spt_lambda(d)[0] > 0);
        }
        /* the stable workspace is linearized: its sensitivities work */
        int iL = spt_param_index(m, "L");
        double dl;
        ck_assert_int_eq(spt_sensitivity(d, 1, &iL, NULL, &dl, NULL), SPT_OK);
    }
    /* back below Ω_c they stay apart (each continued on its own) but agree */
    ck_assert_int_eq(spt_branch_sweep_point(b, d, 3.5), SPT_OK);
    ck_assert_int_eq(spt_branch_parted(b), 1);
    ck_assert(fabs(spt_q(d)[0]) < 1e-9);
    /* a sweep that starts above Ω_c: apart from the first point; a new start compares
     * again */
    ck_assert_int_eq(spt_branch_set_rest(b, d), SPT_OK);
    ck_assert_int_eq(spt_branch_parted(b), 0);
    ck_assert_int_eq(spt_branch_sweep_point(b, d, 5), SPT_OK);
    ck_assert_int_eq(spt_branch_parted(b), 1);
    ck_assert_rel_at(spt_q(d)[0], acos(1.5 * G / 25), 1e-12, "theta", 5);
    ck_assert(spt_branch_lambda(b)[0] < 0);
    /* the parameters must stay the branch's */
    spt_set_param_by_name(d, "L", 1.1);
    ck_assert_int_eq(spt_branch_sweep_point(b, d, 5.1), SPT_EINVAL);
    ck_assert_ptr_nonnull(strstr(spt_data_error(d), "parameter"));
    spt_branch_free(b);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* NULL, an unfinalized model, no start, a speed that is not finite, bad options, a
 * workspace of another model, a speed where the model is undefined, a lost branch. */
START_TEST(test_errors)
{
    spt_model *raw = spt_model_create();
    ck_assert_ptr_null(spt_branch_create(raw)); /* not finalized */
    ck_assert_ptr_null(spt_branch_create(NULL));
    spt_model_free(raw);
    spt_branch_free(NULL);
    ck_assert_int_eq(spt_branch_step_to(NULL, 1), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_set_rest(NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_set(NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_set_options(NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_sweep_point(NULL, NULL, 1), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_sensitivity(NULL, 0, NULL, NULL, NULL, NULL), SPT_EINVAL);
    ck_assert_ptr_null(spt_branch_data(NULL));
    ck_assert_ptr_null(spt_branch_q(NULL));
    ck_assert_ptr_null(spt_branch_lambda(NULL));
    ck_assert_int_eq(spt_branch_status(NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_parted(NULL), 0);
    ck_assert_int_eq(spt_branch_steps(NULL), 0);
    ck_assert(isnan(spt_branch_omega(NULL)));
    ck_assert_ptr_nonnull(spt_branch_error(NULL));

    spt_model *m = simple_pendulum(), *other = load_text(governor);
    spt_branch *b = spt_branch_create(m);
    spt_data *d = spt_data_create(m), *od = spt_data_create(other);
    ck_assert_int_eq(spt_branch_status(b), SPT_EINVAL); /* no start yet */
    ck_assert_int_eq(spt_branch_step_to(b, 1), SPT_EINVAL);
    ck_assert_ptr_nonnull(strstr(spt_branch_error(b), "no start"));
    ck_assert_int_eq(spt_branch_set(b, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_set(b, od), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_set_rest(b, od), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_sweep_point(b, NULL, 1), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_sweep_point(b, od, 1), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_sweep_point(b, d, NAN), SPT_EINVAL);
    spt_branch_options o;
    spt_branch_default_options(&o);
    o.min_step = 0;
    ck_assert_int_eq(spt_branch_set_options(b, &o), SPT_EINVAL);
    spt_branch_default_options(&o);
    o.first_step = 1e-9;
    ck_assert_int_eq(spt_branch_set_options(b, &o), SPT_EINVAL);
    spt_branch_default_options(&o);
    o.max_iter = 0;
    ck_assert_int_eq(spt_branch_set_options(b, &o), SPT_EINVAL);
    ck_assert_ptr_nonnull(strstr(spt_branch_error(b), "options"));
    /* NaN: refused, the branch stays where it is and goes on from there */
    ck_assert_int_eq(spt_branch_set_rest(b, d), SPT_OK);
    ck_assert_int_eq(spt_branch_step_to(b, 2.385), SPT_OK);
    ck_assert_int_eq(spt_branch_step_to(b, NAN), SPT_EINVAL);
    ck_assert_ptr_nonnull(strstr(spt_branch_error(b), "not finite"));
    ck_assert_int_ne(spt_branch_status(b), SPT_OK);
    ck_assert(spt_branch_omega(b) == 2.385);
    ck_assert_int_eq(spt_branch_step_to(b, INFINITY), SPT_EINVAL);
    ck_assert_int_eq(spt_branch_step_to(b, 2.5), SPT_OK);
    spt_branch_free(b);
    spt_data_free(d);
    spt_data_free(od);
    spt_model_free(m);
    spt_model_free(other);

    /* a speed where an expression is not finite: refused at once, the branch stays */
    m = load_text("parameters: {m: 3, L: 1}\n"
                  "bodies:\n"
                  "  - name: shaft\n"
                  "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
                  "  - name: bar\n"
                  "    joint: {name: theta, parent: shaft, axis: [0, 1, 0],\n"
                  "            stiffness: 1/(Omega - 2)}\n"
                  "    rod: {mass: m, length: L, direction: [0, 0, -1]}\n");
    b = spt_branch_create(m);
    ck_assert_int_eq(spt_branch_set_rest(b, NULL), SPT_OK);
    ck_assert_int_eq(spt_branch_step_to(b, 1.5), SPT_OK);
    ck_assert_int_eq(spt_branch_step_to(b, 2), SPT_EDOMAIN);
    ck_assert_int_eq(spt_branch_steps(b), 0);
    ck_assert(spt_branch_omega(b) == 1.5);
    ck_assert_int_eq(spt_branch_step_to(b, 2.5), SPT_OK);
    ck_assert(fabs(spt_branch_q(b)[0]) < 1e-12);
    spt_branch_free(b);
    spt_model_free(m);

    /* K̂ singular at the speed: no step of min_step gets there, the branch is lost just
     * below it, said so, and holds its last point */
    m = load_text(slider);
    b = spt_branch_create(m);
    ck_assert_int_eq(spt_branch_set_rest(b, NULL), SPT_OK);
    ck_assert_int_eq(spt_branch_step_to(b, 9.5), SPT_OK);
    int status = spt_branch_step_to(b, 10);
    ck_assert_int_ne(status, SPT_OK);
    ck_assert_int_eq(spt_branch_status(b), status);
    ck_assert_msg(strstr(spt_branch_error(b), "lost") != NULL, "%s", spt_branch_error(b));
    double W = spt_branch_omega(b);
    ck_assert_msg(W > 9.9 && W < 10, "lost at %.17g", W);
    /* x* = (k r0 + m Ω² e) / (k - m Ω²) there */
    ck_assert_rel_at(spt_branch_q(b)[0], (20 + 2 * W * W * 0.05) / (200 - 2 * W * W), 1e-6, "x",
                     W);
    ck_assert_int_eq(spt_branch_step_to(b, 9), SPT_OK);
    ck_assert_rel_at(spt_branch_q(b)[0], (20 + 2 * 81 * 0.05) / (200 - 2 * 81.0), 1e-12, "x", 9);
    spt_branch_free(b);
    spt_model_free(m);
}
END_TEST

/* ---- a sweep row of the command, reproduced through the library ---- */

typedef struct {
    int nrow, ncol;
    char ***cell; /* nrow + 1 rows (the header first) */
} table;

static table read_csv(FILE *f)
{
    table t = {0};
    char line[1 << 15];
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = '\0';
        t.cell = realloc(t.cell, (size_t)(t.nrow + 1) * sizeof *t.cell);
        ck_assert_ptr_nonnull(t.cell);
        char **row = NULL;
        int nc = 0;
        for (char *p = line, *c; p; p = c ? c + 1 : NULL) {
            c = strchr(p, ',');
            if (c)
                *c = '\0';
            row = realloc(row, (size_t)(nc + 1) * sizeof *row);
            ck_assert_ptr_nonnull(row);
            row[nc++] = strdup(p);
        }
        if (t.nrow == 0)
            t.ncol = nc;
        ck_assert_int_eq(nc, t.ncol);
        t.cell[t.nrow++] = row;
    }
    t.nrow--; /* data rows */
    return t;
}

static double cell_num(const table *t, int r, const char *col)
{
    for (int c = 0; c < t->ncol; c++)
        if (strcmp(t->cell[0][c], col) == 0) {
            char *end;
            double v = strtod(t->cell[r + 1][c], &end);
            ck_assert_msg(end != t->cell[r + 1][c], "row %d %s: '%s'", r, col, t->cell[r + 1][c]);
            return v;
        }
    ck_abort_msg("no column %s", col);
    return NAN;
}

static void table_free(table *t)
{
    for (int r = 0; r <= t->nrow; r++) {
        for (int c = 0; c < t->ncol; c++)
            free(t->cell[r][c]);
        free(t->cell[r]);
    }
    free(t->cell);
}

/* spintol sweep across Ω_c, and the same rows from spt_branch_sweep_point, spt_sensitivity
 * and spt_first_order_stats (p_crossed on the branch once parted): the same numbers. */
START_TEST(test_sweep_row_reproduced)
{
    const char *bin = getenv("SPINTOL");
    char cmd[512];
    snprintf(cmd, sizeof cmd, "%s sweep examples/simple_pendulum.yaml --omega 3.6:4.2:0.2 "
             "2>/dev/null", bin && *bin ? bin : "build/spintol");
    FILE *p = popen(cmd, "r");
    ck_assert_ptr_nonnull(p);
    table t = read_csv(p);
    ck_assert_int_eq(pclose(p), 0);
    ck_assert_int_eq(t.nrow, 4);

    spt_model *m = simple_pendulum();
    spt_data *d = spt_data_create(m);
    spt_branch *b = spt_branch_create(m);
    ck_assert_int_eq(spt_ntolerance(m), 1);
    spt_tolerance tol = *spt_tolerance_at(m, 0);
    double R, dl, dw, mean, std, lstd, pc, share, dl_b;
    ck_assert_int_eq(spt_correlation_matrix(m, 1, &tol, &R, NULL), SPT_OK);
    for (int r = 0; r < t.nrow; r++) {
        double W = 3.6 + r * 0.2;
        ck_assert(cell_num(&t, r, "Omega") == W);
        ck_assert_int_eq(spt_branch_sweep_point(b, d, W), SPT_OK);
        ck_assert_int_eq(spt_sensitivity(d, 1, &tol.param, NULL, &dl, &dw), SPT_OK);
        ck_assert_int_eq(spt_first_order_stats(d, 1, &tol, &R, &dl, &mean, &std, &lstd, &pc,
                                               &share, NULL), SPT_OK);
        if (spt_branch_parted(b) && spt_branch_status(b) == SPT_OK) {
            ck_assert_int_eq(spt_branch_sensitivity(b, 1, &tol.param, NULL, &dl_b, NULL), SPT_OK);
            ck_assert_int_eq(spt_first_order_stats(spt_branch_data(b), 1, &tol, &R, &dl_b, NULL,
                                                   NULL, NULL, &pc, NULL, NULL), SPT_OK);
        }
        ck_assert_rel_at(cell_num(&t, r, "q:theta"), spt_q(d)[0], 1e-15, "q", W);
        ck_assert_rel_at(cell_num(&t, r, "lambda1"), spt_lambda(d)[0], 1e-15, "lambda", W);
        ck_assert_rel_at(cell_num(&t, r, "freq1"), spt_omega_n(d)[0], 1e-15, "freq", W);
        ck_assert_rel_at(cell_num(&t, r, "dfreq1/dL"), dw, 1e-15, "dfreq/dL", W);
        ck_assert_rel_at(cell_num(&t, r, "std1"), std, 1e-15, "std", W);
        ck_assert_rel_at(cell_num(&t, r, "lambda_std1"), lstd, 1e-15, "lambda_std", W);
        ck_assert_rel_at(cell_num(&t, r, "p_crossed1"), pc, 1e-15, "p_crossed", W);
    }
    /* 3.6 and 3.8 below Ω_c: hardly a part has crossed; 4.0 and 4.2: almost all */
    ck_assert(cell_num(&t, 0, "p_crossed1") < 1e-3 && cell_num(&t, 3, "p_crossed1") > 0.999);
    table_free(&t);
    spt_branch_free(b);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

Suite *branch_suite(void)
{
    Suite *s = suite_create("branch");
    TCase *tc = tcase_create("continuation");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_straight_branch);
    tcase_add_test(tc, test_adaptive_steps);
    tcase_add_test(tc, test_agrees_with_stable);
    tcase_add_test(tc, test_set_at_state);
    tcase_add_test(tc, test_sweep_pair);
    tcase_add_test(tc, test_errors);
    tcase_add_test(tc, test_sweep_row_reproduced);
    suite_add_tcase(s, tc);
    return s;
}
