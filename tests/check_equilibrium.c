/* The dynamic equilibrium F(q_R*) = 0 (paper Eq. 10, DESIGN Sec. 2): the simple
 * pendulum's stable branch from any start, plain Newton on the unstable branch, and
 * every failure of the solve with its status and a message that names the culprit: no
 * steady state, no convergence, values that are not finite, bad arguments. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

/* spt_solve_default_options fills what the header documents. */
START_TEST(default_options)
{
    spt_solve_options o;
    memset(&o, 0x5a, sizeof o);
    spt_solve_default_options(&o);
    ck_assert_int_eq(o.max_iter, 100);
    ck_assert_double_eq(o.step_tol, 1e-12);
    ck_assert_double_eq(o.residual_tol, 1e-9);
    ck_assert_int_eq(o.stable_branch, 1);
    ck_assert_double_eq(o.escape_step, 0.5);
    ck_assert_double_eq(o.stability_tol, 1e-9);
    ck_assert_double_eq(o.steady_tol, 1e-9);
    ck_assert_int_eq(o.check_steady, 1);
    ck_assert_int_eq(o.gyro, 1);
}
END_TEST

/* At the equilibrium the residual vanishes (to the solver's tolerance), and a second
 * solve from there converges at once; the chain of 8 non-planar sprung links. */
START_TEST(chain_residual_at_equilibrium)
{
    spt_model *m = fx_chain(8);
    spt_data *d = fx_equilibrium_at(m, 3.0);
    double F[8], q[8];
    memcpy(q, spt_q(d), sizeof q);
    ck_assert_double_gt(tu_max_abs(q, 8), 1e-3); /* the spin moves the chain */
    ck_assert_int_eq(spt_residual(d, q, F), SPT_OK);
    ck_assert_double_le(tu_max_abs(F, 8), 1e-9);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_le(spt_iterations(d), 1);
    ck_assert_array_rel("q* again", spt_q(d), q, 8, 1e-12);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* -------------------------------------- the simple pendulum's branches ---- */

/* From upside down (θ = 3 rad) at Ω = 5: the stable branch cos θ* = 3g/(2LΩ²). */
START_TEST(pendulum_from_upside_down)
{
    spt_model *m = fx_pendulum(3, 1);
    spt_data *d = fx_data_at(m, 5.0);
    spt_q(d)[0] = 3.0;
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double want = acos(3 * FX_G / (2 * 25.0));
    ck_assert_int_eq(spt_n_unstable(d), 0);
    ck_assert_double_rel(spt_lambda(d)[0], 25.0 * sin(want) * sin(want), 1e-10);
    ck_assert_double_rel(spt_omega_n(d)[0], 5.0 * sin(want), 1e-10);
    double theta = spt_q(d)[0];
    ck_assert_double_rel(fabs(theta), want, 1e-10); /* or its mirror image */
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* From exactly θ = 0 above the critical speed (Ω = 4.5 > 3.8354): the unstable θ = 0
 * (F = 0 there) is never returned; the solver escapes to the stable branch. */
START_TEST(pendulum_escapes_unstable_start)
{
    spt_model *m = fx_pendulum(3, 1);
    spt_data *d = fx_data_at(m, 4.5);
    double want = acos(3 * FX_G / (2 * 4.5 * 4.5));
    const double starts[] = {0.0, -0.0, 1e-14};
    for (size_t i = 0; i < sizeof starts / sizeof *starts; i++) {
        spt_q(d)[0] = starts[i];
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        ck_assert_int_eq(spt_n_unstable(d), 0);
        ck_assert_double_gt(spt_lambda(d)[0], 0);
        double theta = spt_q(d)[0];
        ck_assert_double_rel(fabs(theta), want, 1e-10);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Plain Newton (stable_branch = 0) stays on the unstable branch θ = 0: one unstable mode,
 * λ = 3g/(2L) - Ω² < 0, ω reported as -√(-λ), never NaN. */
START_TEST(pendulum_unstable_branch)
{
    spt_model *m = fx_pendulum(3, 1);
    spt_data *d = fx_data_at(m, 4.5);
    spt_solve_options o;
    spt_solve_default_options(&o);
    o.stable_branch = 0;
    spt_q(d)[0] = 0;
    ck_assert_int_eq(spt_equilibrium(d, &o), SPT_OK);
    ck_assert_int_eq(spt_n_unstable(d), 1);
    double lambda = 1.5 * FX_G - 4.5 * 4.5;
    ck_assert_double_rel(spt_lambda(d)[0], lambda, 1e-12);
    ck_assert(!isnan(spt_omega_n(d)[0]));
    ck_assert_double_rel(spt_omega_n(d)[0], -sqrt(-lambda), 1e-12);
    ck_assert_double_eq(spt_q(d)[0], 0);
    /* below the critical speed the same start is the stable equilibrium */
    ck_assert_int_eq(spt_set_omega(d, 2.1), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, &o), SPT_OK);
    ck_assert_int_eq(spt_n_unstable(d), 0);
    ck_assert_double_rel(spt_omega_n(d)[0], sqrt(1.5 * FX_G - 2.1 * 2.1), 1e-12);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------------ errors ---- */

START_TEST(equilibrium_errors)
{
    ck_assert_int_eq(spt_equilibrium(NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_iterations(NULL), 0);
    spt_model *m = fx_pendulum(2.385, 0.731);
    spt_data *d = fx_data_at(m, 2.1);
    double q = 0.2, F = 0;
    ck_assert_int_eq(spt_residual(NULL, &q, &F), SPT_EINVAL);
    ck_assert_int_eq(spt_residual(d, NULL, &F), SPT_EINVAL);
    ck_assert_int_eq(spt_residual(d, &q, NULL), SPT_EINVAL);
    q = NAN;
    ck_assert_int_eq(spt_residual(d, &q, &F), SPT_EDOMAIN);
    ck_assert_message(spt_data_error(d), "not finite");
    /* no iteration allowed: no convergence, q untouched */
    spt_solve_options o;
    spt_solve_default_options(&o);
    o.max_iter = 0;
    spt_q(d)[0] = 0.3;
    ck_assert_int_eq(spt_equilibrium(d, &o), SPT_ENOCONV);
    ck_assert_message(spt_data_error(d), "0 iterations");
    ck_assert_int_eq(spt_iterations(d), 0);
    ck_assert_double_eq(spt_q(d)[0], 0.3);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A shaft about x with gravity along -z, carrying a pendulum: the residual changes as
 * the shaft turns, no steady state. */
static spt_model *shaft_about_x_at(double hinge_tilt, double phi)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_joint j;
    fx_spin_joint(m, &j);
    j.name = "spin_x";
    j.axis[0] = SPT_ONE, j.axis[2] = SPT_ZERO;
    int s = spt_body_add(m, "shaft", &j);
    fx_hinge(&j, "theta", s);
    if (hinge_tilt != 0)
        j.axis[0] = spt_const(m, hinge_tilt);
    if (phi != 0) { /* the shaft frozen at the angle phi */
        j.rotation_axis[0] = SPT_ONE;
        j.rotation_angle = spt_const(m, phi);
    }
    int b = spt_body_add(m, "bar", &j);
    fx_hanging_rod(m, b, spt_const(m, 2.385), spt_const(m, 0.731));
    fx_finalize(m);
    return m;
}

static spt_model *shaft_about_x(double hinge_tilt)
{
    return shaft_about_x_at(hinge_tilt, 0);
}

START_TEST(no_steady_state)
{
    spt_model *m = shaft_about_x(0.3);
    spt_data *d = fx_data_at(m, 2.1);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_ENOSTEADY);
    ck_assert_message(spt_data_error(d), "steady");
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The same with the hinge about y, the bar hanging along -z: at the shaft angle 0 the
 * configuration is symmetric, ∂F/∂q_p = 0 there (F(θ=0, φ) = 0 for every shaft angle
 * φ), but K̂ = ∂F/∂θ varies as m g L/2 cos φ: the linearization is periodic, not a
 * steady state.  DEFECT: eval_steady_defect (src/core/evaluate.c) tests ∂F/∂q_p at
 * q_p = 0 only; it must also test ∂K̂/∂q_p (= ∂²F/∂q_R∂q_p, one dual-in-q_p pass per
 * column or a hyper-dual pass), or F at other shaft angles.  spt_equilibrium returns
 * SPT_OK with θ* = 0 and the frequencies of the frozen configuration. */
START_TEST(no_steady_state_symmetric_start)
{
    /* the premise: with the shaft frozen at φ (the hinge's placement turned about x),
     * F(θ = 0) = 0 at every φ but K̂ changes with φ */
    double K[2];
    const double phis[2] = {0, 1.1};
    for (int k = 0; k < 2; k++) {
        spt_model *mf = shaft_about_x_at(0, phis[k]);
        spt_data *df = fx_data_at(mf, 2.1);
        double q = 0, F = 1;
        ck_assert_int_eq(spt_residual(df, &q, &F), SPT_OK);
        ck_assert_double_le(fabs(F), 1e-12);
        ck_assert_int_eq(spt_linearize(df), SPT_OK);
        K[k] = spt_stiffness_matrix(df)[0];
        spt_data_free(df);
        spt_model_free(mf);
    }
    ck_assert_double_gt(fabs(K[0] - K[1]), 0.1 * fabs(K[0]));

    spt_model *m = shaft_about_x(0);
    spt_data *d = fx_data_at(m, 2.1);
    int status = spt_equilibrium(d, NULL);
    ck_assert_msg(status == SPT_ENOSTEADY,
                  "shaft about x, gravity -z: status %d (%s), expected SPT_ENOSTEADY", status,
                  spt_data_error(d));
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A bead that slides along a spinning radial arm without a spring: centrifugal force
 * pushes it out forever (only the bead on the axis, unstable, is an equilibrium). */
START_TEST(no_convergence)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    int s = fx_shaft(m);
    spt_joint j;
    spt_joint_init(&j);
    j.name = "slide";
    j.type = SPT_PRISMATIC;
    j.parent = s;
    j.at[0] = spt_const(m, 0.1);
    j.axis[0] = SPT_ONE, j.axis[2] = SPT_ZERO;
    int b = spt_body_add(m, "bead", &j);
    spt_expr origin[3] = {0};
    ck_assert_int_eq(spt_add_point(m, b, spt_const(m, 0.5), origin), SPT_OK);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    spt_data *d = fx_data_at(m, 3.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_ENOCONV);
    ck_assert_message(spt_data_error(d), NULL);
    ck_assert_msg(fabs(spt_q(d)[0]) > 1e3, "q left at the last iterate: %g", spt_q(d)[0]);
    int p = 0;
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, NULL, NULL), SPT_EINVAL);
    /* plain Newton finds the unstable equilibrium on the axis */
    spt_solve_options o;
    spt_solve_default_options(&o);
    o.stable_branch = 0;
    spt_q(d)[0] = 0.3;
    ck_assert_int_eq(spt_equilibrium(d, &o), SPT_OK);
    ck_assert_double_rel(spt_q(d)[0], -0.1, 1e-12);
    ck_assert_int_eq(spt_n_unstable(d), 1);
    ck_assert_double_lt(spt_omega_n(d)[0], 0);
    spt_data_free(d);
    spt_model_free(m);

    /* and a solvable problem with one iteration allowed */
    m = fx_pendulum(3, 1);
    d = fx_data_at(m, 5.0);
    spt_solve_default_options(&o);
    o.max_iter = 1;
    spt_q(d)[0] = 0.3;
    ck_assert_int_eq(spt_equilibrium(d, &o), SPT_ENOCONV);
    ck_assert_message(spt_data_error(d), "1 iteration");
    ck_assert_int_eq(spt_iterations(d), 1);
    ck_assert(isfinite(spt_q(d)[0]));
    o.max_iter = 100;
    ck_assert_int_eq(spt_equilibrium(d, &o), SPT_OK);
    ck_assert_int_gt(spt_iterations(d), 1);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A rod of length 1/(L - 1): not finite at L = 1, at finalize (nominal) or at solve
 * time (after spt_set_param). */
static spt_model *inverse_length(double L)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    ck_assert_int_ge(spt_param(m, "L", L), 0);
    int s = fx_shaft(m);
    spt_joint j;
    fx_hinge(&j, "theta", s);
    int b = spt_body_add(m, "bar", &j);
    spt_expr len = fx_expr(m, "1/(L-1)");
    spt_set_location(m, 12, 7);
    fx_hanging_rod(m, b, spt_const(m, 2.385), len);
    return m;
}

START_TEST(expression_not_finite)
{
    spt_model *m = inverse_length(1.0);
    ck_assert_int_eq(spt_model_finalize(m), SPT_EDOMAIN);
    ck_assert_message(spt_model_error(m), NULL);
    spt_model_free(m);

    m = inverse_length(2.0);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    spt_data *d = fx_data_at(m, 2.1);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_set_param_by_name(d, "L", 1.0), SPT_OK);
    const double q = 0.2;
    double F, out[1];
    int p = 1;
    const int r[] = {
        spt_equilibrium(d, NULL), spt_residual(d, &q, &F), spt_linearize(d),
        spt_partial_F(d, p, out), spt_partial_K(d, p, out), spt_partial_M(d, p, out),
        spt_partial_K_q(d, out),  spt_partial_M_q(d, out),  spt_total_K(d, p, NULL, out),
        spt_total_M(d, p, NULL, out),
    };
    for (size_t i = 0; i < sizeof r / sizeof *r; i++) {
        ck_assert_msg(r[i] == SPT_EDOMAIN, "call %zu: %d", i, r[i]);
        ck_assert_message(spt_data_error(d), NULL);
    }
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, NULL, NULL), SPT_EINVAL);
    /* back to a finite value: everything works again */
    ck_assert_int_eq(spt_set_param_by_name(d, "L", 1.7), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, out, NULL), SPT_OK);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The solver's messages name what is at fault where there is a thing to name.
 * DEFECT (messages): the non-finite expression at finalize says neither the element
 * ('bar', spt_set_location 12:7) nor the parameter; at solve time not the parameter L;
 * the singular mass matrix says "leading minor 1" but not the joint of that coordinate
 * ('ghost_hinge'); no steady state does not name the prescribed joint ('spin_x'). */
START_TEST(solver_messages_name_the_culprit)
{
    char report[2048] = "";
    size_t used = 0;
#define EXPECT_NAME(what, msg, name)                                                       \
    do {                                                                                   \
        const char *s_ = (msg);                                                            \
        if (!s_ || !strstr(s_, (name)))                                                    \
            used += (size_t)snprintf(report + used, sizeof report - used,                  \
                                     "\n  %s: \"%s\" lacks '%s'", (what), s_ ? s_ : "",   \
                                     (name));                                              \
    } while (0)

    spt_model *m = inverse_length(1.0);
    ck_assert_int_eq(spt_model_finalize(m), SPT_EDOMAIN);
    EXPECT_NAME("finalize EDOMAIN", spt_model_error(m), "bar");
    int line, col;
    spt_model_error_location(m, &line, &col);
    if (line != 12 || col != 7)
        used += (size_t)snprintf(report + used, sizeof report - used,
                                 "\n  finalize EDOMAIN: location %d:%d, expected 12:7", line,
                                 col);
    spt_model_free(m);

    m = inverse_length(2.0);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    spt_data *d = fx_data_at(m, 2.1);
    ck_assert_int_eq(spt_set_param_by_name(d, "L", 1.0), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_EDOMAIN);
    EXPECT_NAME("solve EDOMAIN", spt_data_error(d), "L");
    spt_data_free(d);
    spt_model_free(m);

    m = spt_model_create();
    int s = fx_shaft(m);
    spt_joint j;
    fx_hinge(&j, "ghost_hinge", s);
    ck_assert_int_eq(spt_body_add(m, "ghost", &j), 2);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    d = fx_data_at(m, 2.1);
    ck_assert_int_eq(spt_linearize(d), SPT_EMASS);
    EXPECT_NAME("EMASS", spt_data_error(d), "ghost_hinge");
    spt_data_free(d);
    spt_model_free(m);

    m = shaft_about_x(0.3);
    d = fx_data_at(m, 2.1);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_ENOSTEADY);
    EXPECT_NAME("ENOSTEADY", spt_data_error(d), "spin_x");
    spt_data_free(d);
    spt_model_free(m);
#undef EXPECT_NAME
    ck_assert_msg(used == 0, "messages without their culprit:%s", report);
}
END_TEST

Suite *equilibrium_suite(void)
{
    Suite *s = suite_create("equilibrium");
    TCase *tc = tcase_create("equilibrium");
    tcase_add_test(tc, default_options);
    tcase_add_test(tc, chain_residual_at_equilibrium);
    tcase_add_test(tc, pendulum_from_upside_down);
    tcase_add_test(tc, pendulum_escapes_unstable_start);
    tcase_add_test(tc, pendulum_unstable_branch);
    suite_add_tcase(s, tc);

    tc = tcase_create("equilibrium_errors");
    tcase_add_test(tc, equilibrium_errors);
    tcase_add_test(tc, no_steady_state);
    tcase_add_test(tc, no_steady_state_symmetric_start);
    tcase_add_test(tc, no_convergence);
    tcase_add_test(tc, expression_not_finite);
    tcase_add_test(tc, solver_messages_name_the_culprit);
    suite_add_tcase(s, tc);
    return s;
}
