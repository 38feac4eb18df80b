/* Building a model, validating it at finalize and reading it back: every error of the
 * building calls with its status, a message that names what is at fault and its source
 * location; finalize's checks (masses, lengths, axes, inertias, correlations); and the
 * introspection calls, on good and on bad indices.  Every test frees what it makes (the
 * suite runs under ASan). */
#include <math.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

/* ------------------------------------------------------------- building ---- */

/* spt_model_create's model and spt_joint_init's joint are the documented defaults. */
START_TEST(defaults)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    ck_assert_int_eq(spt_nparam(m), 1); /* Omega */
    ck_assert_int_eq(spt_nbody(m), 0);
    ck_assert_int_eq(spt_ntolerance(m), 0);
    ck_assert_str_eq(spt_model_error(m), "");
    spt_joint j;
    memset(&j, 0x5a, sizeof j);
    spt_joint_init(&j);
    ck_assert_ptr_null(j.name);
    ck_assert_int_eq(j.type, SPT_REVOLUTE);
    ck_assert_int_eq(j.parent, SPT_GROUND);
    for (int k = 0; k < 3; k++) {
        ck_assert_int_eq(j.at[k], SPT_ZERO);
        ck_assert_int_eq(j.rotation_axis[k], SPT_ZERO);
        ck_assert_int_eq(j.axis[k], k == 2 ? SPT_ONE : SPT_ZERO); /* about z */
    }
    const spt_expr scalars[] = {j.rotation_angle, j.speed, j.stiffness, j.rest,
                                j.damping, j.force, j.initial};
    for (size_t k = 0; k < sizeof scalars / sizeof *scalars; k++)
        ck_assert_int_eq(scalars[k], SPT_ZERO);
    ck_assert_int_eq(j.prescribed, 0);
    ck_assert_int_eq(j.line, 0);
    ck_assert_int_eq(j.col, 0);
    /* the setter replaces the whole axis: no z component is left from the default */
    spt_expr half = spt_const(m, 0.5);
    spt_joint_set_axis(&j, SPT_ONE, half, SPT_ZERO);
    ck_assert_int_eq(j.axis[0], SPT_ONE);
    ck_assert_int_eq(j.axis[1], half);
    ck_assert_int_eq(j.axis[2], SPT_ZERO);
    spt_joint_set_axis(NULL, SPT_ONE, SPT_ONE, SPT_ONE); /* ignored */
    spt_model_free(m);
}
END_TEST

/* -------------------------------------------------------- introspection ---- */

START_TEST(introspection)
{
    fx_model3d_options o = {0, 0};
    spt_model *m = fx_model3d(&o);
    ck_assert_int_eq(spt_nbody(m), 4);
    ck_assert_int_eq(spt_nfree(m), 3);
    ck_assert_int_eq(spt_nprescribed(m), 1);
    ck_assert_int_eq(spt_nparam(m), 7);
    ck_assert_str_eq(spt_param_name(m, 0), "Omega");
    ck_assert_double_eq(spt_param_nominal(m, 0), 0);
    ck_assert_int_eq(spt_param_index(m, "Omega"), 0);
    ck_assert_int_eq(spt_param_index(m, "L1"), 1);
    ck_assert_double_eq(spt_param_nominal(m, 1), 0.731);
    ck_assert_str_eq(spt_param_name(m, 5), "kp");
    ck_assert_str_eq(spt_body_name(m, SPT_GROUND), "ground");
    const char *bodies[] = {"shaft", "arm_a", "arm_b", "slider"};
    const char *joints[] = {"spin", "hinge_a", "hinge_b", "slider_c"};
    const spt_joint_type kinds[] = {SPT_REVOLUTE, SPT_REVOLUTE, SPT_REVOLUTE, SPT_PRISMATIC};
    for (int b = 1; b <= 4; b++) {
        ck_assert_str_eq(spt_body_name(m, b), bodies[b - 1]);
        ck_assert_str_eq(spt_joint_name(m, b), joints[b - 1]);
        ck_assert_int_eq(spt_joint_kind(m, b), kinds[b - 1]);
        ck_assert_int_eq(spt_body_parent(m, b), b - 1);
        ck_assert_int_eq(spt_joint_is_prescribed(m, b), b == 1);
    }
    for (int i = 0; i < 3; i++)
        ck_assert_int_eq(spt_free_body(m, i), i + 2);
    ck_assert_int_eq(spt_prescribed_body(m, 0), 1);
    spt_model_free(m);
}
END_TEST

/* Bad indices and names, and no model: the documented "nothing" of each call. */
START_TEST(introspection_errors)
{
    fx_model3d_options o = {0, 0};
    spt_model *m = fx_model3d(&o);
    ck_assert_int_eq(spt_param_index(m, "nope"), -1);
    ck_assert_int_eq(spt_param_index(m, NULL), -1);
    ck_assert_ptr_null(spt_param_name(m, 7));
    ck_assert_ptr_null(spt_param_name(m, -1));
    ck_assert_double_eq(spt_param_nominal(m, 7), 0);
    ck_assert_double_eq(spt_param_nominal(m, -1), 0);
    const int bad[] = {-1, 5, 1000};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        ck_assert_ptr_null(spt_body_name(m, bad[i]));
        ck_assert_ptr_null(spt_joint_name(m, bad[i]));
        ck_assert_int_eq(spt_body_parent(m, bad[i]), -1);
        ck_assert_int_eq(spt_joint_is_prescribed(m, bad[i]), 0);
        ck_assert_int_eq(spt_joint_kind(m, bad[i]), SPT_FIXED);
    }
    /* the ground has a name but no joint */
    ck_assert_ptr_null(spt_joint_name(m, SPT_GROUND));
    ck_assert_int_eq(spt_body_parent(m, SPT_GROUND), -1);
    ck_assert_int_eq(spt_free_body(m, 3), -1);
    ck_assert_int_eq(spt_free_body(m, -1), -1);
    ck_assert_int_eq(spt_prescribed_body(m, 1), -1);
    ck_assert_int_eq(spt_prescribed_body(m, -1), -1);
    /* no model */
    ck_assert_int_eq(spt_nbody(NULL), 0);
    ck_assert_int_eq(spt_nfree(NULL), 0);
    ck_assert_int_eq(spt_nprescribed(NULL), 0);
    ck_assert_int_eq(spt_nparam(NULL), 0);
    ck_assert_ptr_null(spt_param_name(NULL, 0));
    ck_assert_double_eq(spt_param_nominal(NULL, 0), 0);
    ck_assert_int_eq(spt_param_index(NULL, "Omega"), -1);
    ck_assert_ptr_null(spt_body_name(NULL, 0));
    ck_assert_int_eq(spt_body_parent(NULL, 1), -1);
    ck_assert_ptr_null(spt_joint_name(NULL, 1));
    ck_assert_int_eq(spt_joint_kind(NULL, 1), SPT_FIXED);
    ck_assert_int_eq(spt_joint_is_prescribed(NULL, 1), 0);
    ck_assert_int_eq(spt_free_body(NULL, 0), -1);
    ck_assert_int_eq(spt_prescribed_body(NULL, 0), -1);
    spt_model_free(m);

    /* before finalize the coordinates are not numbered yet */
    m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    ck_assert_int_eq(fx_shaft(m), 1);
    ck_assert_int_eq(spt_joint_is_prescribed(m, 1), 1);
    ck_assert_int_eq(spt_prescribed_body(m, 0), -1);
    spt_model_free(m);
}
END_TEST

/* ---------------------------------------------------- building errors ---- */

START_TEST(strerror_every_code)
{
    const int last = SPT_ELAPACK;
    for (int a = SPT_OK; a <= last; a++) {
        const char *s = spt_strerror(a);
        ck_assert_message(s, NULL);
        ck_assert_str_eq(spt_strerror(-a), s); /* negated handles map to the same text */
        for (int b = SPT_OK; b < a; b++)
            ck_assert_msg(strcmp(s, spt_strerror(b)) != 0, "codes %d and %d share \"%s\"", a, b,
                          s);
    }
    const char *unknown = spt_strerror(last + 1);
    ck_assert_message(unknown, NULL);
    for (int a = SPT_OK; a <= last; a++)
        ck_assert_str_ne(spt_strerror(a), unknown);
    ck_assert_message(spt_strerror(1000), NULL);
}
END_TEST

/* spt_body_add: each bad joint gives its status, names the joint or body, and carries
 * the joint's source location. */
enum joint_defect {
    JD_NULL_JOINT, JD_NO_BODY_NAME, JD_EMPTY_BODY_NAME, JD_NO_JOINT_NAME, JD_EMPTY_JOINT_NAME,
    JD_DUP_BODY, JD_GROUND_BODY, JD_DUP_JOINT, JD_NEG_PARENT, JD_LATER_PARENT, JD_BAD_TYPE,
    JD_BAD_AT, JD_BAD_AXIS, JD_BAD_ROTATION, JD_BAD_STIFFNESS, JD_BAD_INITIAL, JD_BAD_SPEED
};

START_TEST(body_add_errors)
{
    static const struct {
        enum joint_defect defect;
        int status;
        const char *name; /* what the message must mention, NULL: nothing */
        int located;      /* the joint's line/col are reported */
    } cases[] = {
        {JD_NULL_JOINT, SPT_EINVAL, NULL, 0},
        {JD_NO_BODY_NAME, SPT_EINVAL, NULL, 1},
        {JD_EMPTY_BODY_NAME, SPT_EINVAL, NULL, 1},
        {JD_NO_JOINT_NAME, SPT_EINVAL, NULL, 1},
        {JD_EMPTY_JOINT_NAME, SPT_EINVAL, NULL, 1},
        {JD_DUP_BODY, SPT_ENAME, "'arm'", 1},
        {JD_GROUND_BODY, SPT_ENAME, "'ground'", 1},
        {JD_DUP_JOINT, SPT_ENAME, "'hinge'", 1},
        {JD_NEG_PARENT, SPT_EINVAL, "'elbow'", 1},
        {JD_LATER_PARENT, SPT_EINVAL, "'elbow'", 1},
        {JD_BAD_TYPE, SPT_EINVAL, "'elbow'", 1},
        {JD_BAD_AT, SPT_EINVAL, "'elbow'", 1},
        {JD_BAD_AXIS, SPT_EINVAL, "'elbow'", 1},
        {JD_BAD_ROTATION, SPT_EINVAL, "'elbow'", 1},
        {JD_BAD_STIFFNESS, SPT_EINVAL, "'elbow'", 1},
        {JD_BAD_INITIAL, SPT_EINVAL, "'elbow'", 1},
        {JD_BAD_SPEED, SPT_EINVAL, "'elbow'", 1},
    };
    ck_assert_int_eq(spt_body_add(NULL, "b", NULL), -SPT_EINVAL);
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        spt_model *m = spt_model_create();
        ck_assert_ptr_nonnull(m);
        int s = fx_shaft(m);
        spt_joint j;
        fx_hinge(&j, "hinge", s);
        ck_assert_int_eq(spt_body_add(m, "arm", &j), 2);
        /* the candidate: joint "elbow" of body "forearm" on arm, at line 31 col 4 */
        const char *body = "forearm";
        fx_hinge(&j, "elbow", 2);
        j.line = 31, j.col = 4;
        const spt_joint *jp = &j;
        switch (cases[i].defect) {
        case JD_NULL_JOINT: jp = NULL; break;
        case JD_NO_BODY_NAME: body = NULL; break;
        case JD_EMPTY_BODY_NAME: body = ""; break;
        case JD_NO_JOINT_NAME: j.name = NULL; break;
        case JD_EMPTY_JOINT_NAME: j.name = ""; break;
        case JD_DUP_BODY: body = "arm"; break;
        case JD_GROUND_BODY: body = "ground"; break;
        case JD_DUP_JOINT: j.name = "hinge"; break;
        case JD_NEG_PARENT: j.parent = -1; break;
        case JD_LATER_PARENT: j.parent = 3; break; /* the body being added */
        case JD_BAD_TYPE: j.type = (spt_joint_type)7; break;
        case JD_BAD_AT: j.at[1] = 100000; break;
        case JD_BAD_AXIS: j.axis[0] = -2; break;
        case JD_BAD_ROTATION: j.rotation_axis[2] = 100000, j.rotation_angle = SPT_ONE; break;
        case JD_BAD_STIFFNESS: j.stiffness = -1; break;
        case JD_BAD_INITIAL: j.initial = 100000; break;
        case JD_BAD_SPEED: j.prescribed = 1, j.speed = -5; break;
        }
        int r = spt_body_add(m, body, jp);
        ck_assert_msg(r == -cases[i].status, "case %zu: returned %d, expected %d", i, r,
                      -cases[i].status);
        ck_assert_message(spt_model_error(m), cases[i].name);
        if (cases[i].located)
            ck_assert_location(m, 31, 4);
        /* nothing was added: the model is still the valid two-body one */
        ck_assert_int_eq(spt_nbody(m), 2);
        fx_hanging_rod(m, 2, spt_const(m, 2.385), spt_const(m, 0.731));
        ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
        spt_model_free(m);
    }
}
END_TEST

START_TEST(mass_element_errors)
{
    spt_expr v[3] = {SPT_ZERO, SPT_ZERO, SPT_ONE}, I[6] = {SPT_ONE, SPT_ONE, SPT_ONE};
    ck_assert_int_eq(spt_add_point(NULL, 1, SPT_ONE, v), SPT_EINVAL);
    ck_assert_int_eq(spt_add_rod(NULL, 1, SPT_ONE, SPT_ONE, v, v), SPT_EINVAL);
    ck_assert_int_eq(spt_add_inertia(NULL, 1, SPT_ONE, v, I), SPT_EINVAL);
    ck_assert_int_eq(spt_set_gravity(NULL, v), SPT_EINVAL);
    spt_set_location(NULL, 1, 1);

    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    int s = fx_shaft(m);
    spt_joint j;
    fx_hinge(&j, "hinge", s);
    ck_assert_int_eq(spt_body_add(m, "arm", &j), 2);
    spt_set_location(m, 44, 6);
    /* missing arrays */
    ck_assert_int_eq(spt_add_point(m, 2, SPT_ONE, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_add_rod(m, 2, SPT_ONE, SPT_ONE, NULL, v), SPT_EINVAL);
    ck_assert_int_eq(spt_add_rod(m, 2, SPT_ONE, SPT_ONE, v, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_add_inertia(m, 2, SPT_ONE, NULL, I), SPT_EINVAL);
    ck_assert_int_eq(spt_add_inertia(m, 2, SPT_ONE, v, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_set_gravity(m, NULL), SPT_EINVAL);
    /* bodies that do not exist: the ground carries no mass */
    const int bodies[] = {SPT_GROUND, -1, 3, 1000};
    for (size_t i = 0; i < sizeof bodies / sizeof *bodies; i++) {
        ck_assert_int_eq(spt_add_point(m, bodies[i], SPT_ONE, v), SPT_EINVAL);
        ck_assert_message(spt_model_error(m), NULL);
        ck_assert_location(m, 44, 6);
        ck_assert_int_eq(spt_add_rod(m, bodies[i], SPT_ONE, SPT_ONE, v, v), SPT_EINVAL);
        ck_assert_int_eq(spt_add_inertia(m, bodies[i], SPT_ONE, v, I), SPT_EINVAL);
    }
    /* bad expression handles in each slot */
    spt_expr badv[3] = {SPT_ZERO, 100000, SPT_ZERO};
    spt_expr badI[6] = {SPT_ONE, SPT_ONE, SPT_ONE, SPT_ZERO, -2, SPT_ZERO};
    ck_assert_int_eq(spt_add_point(m, 2, -1, v), SPT_EINVAL);
    ck_assert_location(m, 44, 6);
    ck_assert_int_eq(spt_add_point(m, 2, SPT_ONE, badv), SPT_EINVAL);
    ck_assert_int_eq(spt_add_rod(m, 2, SPT_ONE, 100000, v, v), SPT_EINVAL);
    ck_assert_int_eq(spt_add_rod(m, 2, SPT_ONE, SPT_ONE, badv, v), SPT_EINVAL);
    ck_assert_int_eq(spt_add_rod(m, 2, SPT_ONE, SPT_ONE, v, badv), SPT_EINVAL);
    ck_assert_int_eq(spt_add_inertia(m, 2, SPT_ONE, badv, I), SPT_EINVAL);
    ck_assert_int_eq(spt_add_inertia(m, 2, SPT_ONE, v, badI), SPT_EINVAL);
    ck_assert_int_eq(spt_set_gravity(m, badv), SPT_EINVAL);
    ck_assert_message(spt_model_error(m), "gravity");
    /* none of them was added: one good rod makes a valid model */
    fx_hanging_rod(m, 2, spt_const(m, 2.385), spt_const(m, 0.731));
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    spt_data *d = fx_data_at(m, 0);
    ck_assert_int_eq(spt_nfree(m), 1);
    double q = 0.3;
    memcpy(spt_q(d), &q, sizeof q);
    ck_assert_int_eq(spt_linearize(d), SPT_OK);
    ck_assert_double_rel(spt_mass_matrix(d)[0], 2.385 * 0.731 * 0.731 / 3, 1e-14);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(tolerance_errors)
{
    spt_tolerance t = {.param = 1, .tol = 0.03, .relative = 1, .dist = SPT_DIST_NORMAL};
    ck_assert_int_eq(spt_add_tolerance(NULL, &t), SPT_EINVAL);
    ck_assert_int_eq(spt_ntolerance(NULL), 0);
    ck_assert_ptr_null(spt_tolerance_at(NULL, 0));
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    ck_assert_int_ge(spt_param(m, "L", 0.731), 0);
    ck_assert_int_eq(spt_add_tolerance(m, NULL), SPT_EINVAL);
    const spt_tolerance bad[] = {
        {.param = 0, .tol = 0.03},  /* Omega is not a manufacturing tolerance */
        {.param = 2, .tol = 0.03},  /* no such parameter */
        {.param = -1, .tol = 0.03},
        {.param = 1, .tol = -0.01},
        {.param = 1, .tol = NAN},
        {.param = 1, .tol = INFINITY},
        {.param = 1, .tol = 0.03, .dist = (spt_dist)5},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        ck_assert_msg(spt_add_tolerance(m, &bad[i]) == SPT_EINVAL, "case %zu", i);
        ck_assert_message(spt_model_error(m), bad[i].param == 1 ? "'L'" : NULL);
    }
    ck_assert_int_eq(spt_ntolerance(m), 0);
    ck_assert_int_eq(spt_add_tolerance(m, &t), SPT_OK);
    t.tol = 0.05; /* the same parameter again: replaced, not added */
    ck_assert_int_eq(spt_add_tolerance(m, &t), SPT_OK);
    ck_assert_int_eq(spt_ntolerance(m), 1);
    ck_assert_double_eq(spt_tolerance_at(m, 0)->tol, 0.05);
    ck_assert_ptr_null(spt_tolerance_at(m, 1));
    ck_assert_ptr_null(spt_tolerance_at(m, -1));
    spt_model_free(m);
}
END_TEST

/* spt_add_correlation: unknown parameters, a parameter with itself, |rho| > 1 or NaN;
 * each error names the parameters where it can and carries the location set before. */
START_TEST(correlation_errors)
{
    ck_assert_int_eq(spt_add_correlation(NULL, 1, 2, 0.5), SPT_EINVAL);
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    int a = spt_param(m, "a", 1.0), b = spt_param(m, "b", 2.0);
    ck_assert(a >= 0 && b >= 0);
    int pa = spt_param_index(m, "a"), pb = spt_param_index(m, "b");
    spt_set_location(m, 8, 4);
    const int unknown[][2] = {{0, pb}, {pa, 0}, {pa, 3}, {-1, pb}, {pa, 1000}};
    for (size_t i = 0; i < sizeof unknown / sizeof *unknown; i++) {
        ck_assert_msg(spt_add_correlation(m, unknown[i][0], unknown[i][1], 0.5) == SPT_EINVAL,
                      "case %zu", i);
        ck_assert_message(spt_model_error(m), "unknown parameter");
        ck_assert_location(m, 8, 4);
    }
    ck_assert_int_eq(spt_add_correlation(m, pa, pa, 0.5), SPT_EMODEL);
    ck_assert_message(spt_model_error(m), "'a' with itself");
    const double bad_rho[] = {1.5, -1.0001, NAN, INFINITY};
    for (size_t i = 0; i < sizeof bad_rho / sizeof *bad_rho; i++) {
        ck_assert_msg(spt_add_correlation(m, pa, pb, bad_rho[i]) == SPT_EMODEL, "rho %g",
                      bad_rho[i]);
        ck_assert_message(spt_model_error(m), "'a' and 'b'");
        ck_assert_location(m, 8, 4);
    }
    /* the limits are allowed, and a pair given again replaces its coefficient */
    ck_assert_int_eq(spt_add_correlation(m, pa, pb, -1), SPT_OK);
    ck_assert_int_eq(spt_add_correlation(m, pb, pa, 0.25), SPT_OK);
    spt_tolerance t[2] = {{.param = pa, .tol = 0.1}, {.param = pb, .tol = 0.1}};
    double R[4];
    ck_assert_int_eq(spt_correlation_matrix(m, 2, t, R, NULL), SPT_OK);
    ck_assert_double_eq(R[1], 0.25);
    ck_assert_double_eq(R[2], 0.25);
    spt_model_free(m);
}
END_TEST

/* After finalize every building call fails with SPT_EINVAL and writes nothing, not even
 * the model's error record: threads may share the model. */
START_TEST(building_after_finalize)
{
    spt_model *m = fx_pendulum(2.385, 0.731);
    spt_expr v[3] = {SPT_ZERO, SPT_ZERO, SPT_ONE}, I[6] = {SPT_ONE, SPT_ONE, SPT_ONE};
    spt_joint j;
    fx_hinge(&j, "late", 2);
    spt_tolerance t = {.param = 2, .tol = 0.03};
    const int r[] = {
        spt_const(m, 2.385),
        spt_param(m, "k", 1),
        spt_param_ref(m, "L"),
        spt_omega(m),
        spt_unary(m, SPT_OP_SIN, SPT_ONE),
        spt_binary(m, SPT_OP_ADD, SPT_ONE, SPT_ONE),
        spt_body_add(m, "late_body", &j),
        -spt_add_point(m, 2, SPT_ONE, v),
        -spt_add_rod(m, 2, SPT_ONE, SPT_ONE, v, v),
        -spt_add_inertia(m, 2, SPT_ONE, v, I),
        -spt_set_gravity(m, v),
        -spt_add_tolerance(m, &t),
        -spt_add_correlation(m, 1, 2, 0.5),
        -spt_model_finalize(m),
    };
    for (size_t i = 0; i < sizeof r / sizeof *r; i++)
        ck_assert_msg(r[i] == -SPT_EINVAL, "call %zu returned %d", i, r[i]);
    ck_assert_int_lt(spt_parse(m, "1 + L", NULL), 0);
    ck_assert_int_lt(spt_parse(m, "1 +", NULL), 0);
    ck_assert_int_lt(spt_parse(m, NULL, NULL), 0);
    spt_set_location(m, 23, 9);
    const spt_error *e = spt_model_last_error(m);
    ck_assert_int_eq(e->status, SPT_OK);
    ck_assert_int_eq(e->line, 0);
    ck_assert_int_eq(e->column, 0);
    ck_assert_str_eq(e->text, "");
    /* unchanged and still usable */
    ck_assert_int_eq(spt_nbody(m), 2);
    ck_assert_int_eq(spt_nparam(m), 3);
    ck_assert_int_eq(spt_ntolerance(m), 0);
    spt_data *d = fx_data_at(m, 2.1);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ---------------------------------------------------------- validation ---- */

/* A valid pendulum (body "arm" on joint "hinge") plus one element that may be bad: a
 * mass element on "arm" added at line 17 col 5, or a second body "tip" on joint "wrist"
 * declared at line 23 col 9. */
enum defect {
    D_NONE, D_ZERO_MASS, D_NEG_MASS, D_ZERO_MASS_PARAM, D_ZERO_ROD, D_NEG_ROD, D_ZERO_ROD_DIR,
    D_NEG_INERTIA, D_TRIANGLE_INERTIA, D_ZERO_AXIS, D_ZERO_AXIS_PRISMATIC, D_ZERO_ROT_AXIS,
    D_FIXED_PRESCRIBED, D_NO_FREE, D_EMPTY, D_NOT_FINITE
};

static spt_model *model_with(enum defect defect)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr L = spt_param(m, "L", 0.731), mp = spt_param(m, "mp", 0);
    ck_assert_int_ge(L, 0);
    ck_assert_int_ge(mp, 0);
    if (defect == D_EMPTY)
        return m;
    int s = fx_shaft(m);
    if (defect == D_NO_FREE) {
        spt_joint j;
        spt_joint_init(&j);
        j.name = "weld";
        j.type = SPT_FIXED;
        j.parent = s;
        int b = spt_body_add(m, "lump", &j);
        spt_expr at[3] = {spt_const(m, 0.2), SPT_ZERO, SPT_ZERO};
        ck_assert_int_eq(spt_add_point(m, b, spt_const(m, 1.3), at), SPT_OK);
        return m;
    }
    spt_joint j;
    fx_hinge(&j, "hinge", s);
    j.line = 2, j.col = 3;
    int arm = spt_body_add(m, "arm", &j);
    ck_assert_int_eq(arm, 2);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    spt_set_location(m, 3, 5);
    ck_assert_int_eq(spt_add_rod(m, arm, spt_const(m, 2.385), L, down, origin), SPT_OK);

    spt_set_location(m, 17, 5);
    spt_expr c[3] = {spt_const(m, 0.013), spt_const(m, -0.021), spt_const(m, -0.3)};
    spt_expr dir0[3] = {SPT_ZERO, SPT_ZERO, SPT_ZERO};
    spt_expr I[6];
    double Iv[6] = {0.031, 0.027, 0.019, 0.001, -0.002, 0.0015};
    if (defect == D_NEG_INERTIA)
        Iv[1] = -0.027;
    if (defect == D_TRIANGLE_INERTIA)
        Iv[0] = 0.061; /* > 0.027 + 0.019 */
    for (int k = 0; k < 6; k++)
        I[k] = spt_const(m, Iv[k]);
    int r = SPT_OK;
    switch (defect) {
    case D_ZERO_MASS: r = spt_add_point(m, arm, SPT_ZERO, c); break;
    case D_NEG_MASS: r = spt_add_point(m, arm, spt_const(m, -0.5), c); break;
    case D_ZERO_MASS_PARAM: r = spt_add_point(m, arm, mp, c); break;
    case D_ZERO_ROD: r = spt_add_rod(m, arm, SPT_ONE, SPT_ZERO, down, c); break;
    case D_NEG_ROD: r = spt_add_rod(m, arm, SPT_ONE, fx_expr(m, "0.2 - L"), down, c); break;
    case D_ZERO_ROD_DIR: r = spt_add_rod(m, arm, SPT_ONE, L, dir0, c); break;
    case D_NEG_INERTIA:
    case D_TRIANGLE_INERTIA:
    case D_NONE: r = spt_add_inertia(m, arm, spt_const(m, 0.4), c, I); break;
    case D_NOT_FINITE: r = spt_add_rod(m, arm, SPT_ONE, fx_expr(m, "1/(L - 0.731)"), down, c); break;
    default: break;
    }
    ck_assert_int_eq(r, SPT_OK); /* values are checked at finalize */

    if (defect == D_ZERO_AXIS || defect == D_ZERO_AXIS_PRISMATIC || defect == D_ZERO_ROT_AXIS ||
        defect == D_FIXED_PRESCRIBED) {
        fx_hinge(&j, "wrist", arm);
        j.line = 23, j.col = 9;
        j.at[2] = fx_expr(m, "-L");
        if (defect == D_ZERO_AXIS || defect == D_ZERO_AXIS_PRISMATIC)
            j.axis[1] = fx_expr(m, "L - 0.731"); /* zero only by value */
        if (defect == D_ZERO_AXIS_PRISMATIC)
            j.type = SPT_PRISMATIC;
        if (defect == D_ZERO_ROT_AXIS)
            j.rotation_angle = spt_const(m, 0.3); /* about the zero vector */
        if (defect == D_FIXED_PRESCRIBED) {
            j.type = SPT_FIXED;
            j.prescribed = 1;
            j.speed = spt_omega(m);
        }
        int tip = spt_body_add(m, "tip", &j);
        ck_assert_int_eq(tip, 3);
        spt_set_location(m, 24, 11);
        ck_assert_int_eq(spt_add_point(m, tip, spt_const(m, 0.3), origin), SPT_OK);
    }
    return m;
}

START_TEST(finalize_validation)
{
    static const struct {
        enum defect defect;
        int status;
        const char *name; /* mentioned by the message */
        int line, col;
    } cases[] = {
        {D_ZERO_MASS, SPT_EMODEL, "'arm'", 17, 5},
        {D_NEG_MASS, SPT_EMODEL, "'arm'", 17, 5},
        {D_ZERO_MASS_PARAM, SPT_EMODEL, "'arm'", 17, 5},
        {D_ZERO_ROD, SPT_EMODEL, "'arm'", 17, 5},
        {D_NEG_ROD, SPT_EMODEL, "'arm'", 17, 5},
        {D_ZERO_ROD_DIR, SPT_EMODEL, "'arm'", 17, 5},
        {D_NEG_INERTIA, SPT_EMODEL, "'arm'", 17, 5},
        {D_TRIANGLE_INERTIA, SPT_EMODEL, "'arm'", 17, 5},
        {D_ZERO_AXIS, SPT_EMODEL, "'wrist'", 23, 9},
        {D_ZERO_AXIS_PRISMATIC, SPT_EMODEL, "'wrist'", 23, 9},
        {D_ZERO_ROT_AXIS, SPT_EMODEL, "'wrist'", 23, 9},
        {D_FIXED_PRESCRIBED, SPT_EMODEL, "'wrist'", 23, 9},
        {D_NO_FREE, SPT_EMODEL, "free joint", 0, 0},
        {D_EMPTY, SPT_EMODEL, "free joint", 0, 0},
        {D_NOT_FINITE, SPT_EDOMAIN, NULL, -1, -1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        spt_model *m = model_with(cases[i].defect);
        int status = spt_model_finalize(m);
        ck_assert_msg(status == cases[i].status, "case %zu: %d (%s), expected %d", i, status,
                      spt_model_error(m), cases[i].status);
        ck_assert_message(spt_model_error(m), cases[i].name);
        if (cases[i].line >= 0)
            ck_assert_location(m, cases[i].line, cases[i].col);
        ck_assert_ptr_null(spt_data_create(m)); /* not finalized */
        ck_assert_int_eq(spt_free_body(m, 0), -1);
        spt_model_free(m);
    }
    /* the same model without a defect is fine, and its message is cleared */
    spt_model *m = model_with(D_NONE);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    ck_assert_str_eq(spt_model_error(m), "");
    ck_assert_location(m, 0, 0);
    spt_model_free(m);
    ck_assert_int_eq(spt_model_finalize(NULL), SPT_EINVAL);
    ck_assert_ptr_null(spt_data_create(NULL));
}
END_TEST

/* A rigid body's inertia tensor must be positive semi-definite with principal moments
 * obeying the triangle inequality.  Diagonals alone do not tell: [1, 1, 1] with Ixy = 2
 * has principal moments -1, 1, 3 (not physical), and with Ixy = 0.9 has 0.1, 1, 1.9
 * (1.9 > 0.1 + 1).  DEFECT: check_masses (src/core/model.c) tests only the diagonal. */
START_TEST(finalize_inertia_products)
{
    const double Ixy[] = {2.0, 0.9};
    for (int c = 0; c < 2; c++) {
        spt_model *m = spt_model_create();
        ck_assert_ptr_nonnull(m);
        int s = fx_shaft(m);
        spt_joint j;
        fx_hinge(&j, "hinge", s);
        int arm = spt_body_add(m, "arm", &j);
        spt_expr c3[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -0.4)};
        spt_expr I[6] = {SPT_ONE, SPT_ONE, SPT_ONE, spt_const(m, Ixy[c]), SPT_ZERO, SPT_ZERO};
        spt_set_location(m, 9, 13);
        ck_assert_int_eq(spt_add_inertia(m, arm, spt_const(m, 1.7), c3, I), SPT_OK);
        int status = spt_model_finalize(m);
        ck_assert_msg(status == SPT_EMODEL,
                      "inertia [1, 1, 1] with Ixy = %g accepted (status %d): principal "
                      "moments are not physical", Ixy[c], status);
        ck_assert_message(spt_model_error(m), "'arm'");
        ck_assert_location(m, 9, 13);
        spt_model_free(m);
    }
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
    fx_hinge(&j, "theta", fx_shaft(m));
    int bar = spt_body_add(m, "bar", &j);
    fx_hanging_rod(m, bar, a, b);
    ck_assert_int_eq(spt_model_finalize(m), SPT_EMODEL);
    int line, col;
    spt_model_error_location(m, &line, &col);
    ck_assert_int_eq(line, 17);
    ck_assert_int_eq(col, 3);
    ck_assert_ptr_nonnull(strstr(spt_model_error(m), "semi-definite"));
    spt_model_free(m);
}
END_TEST

Suite *model_suite(void)
{
    Suite *s = suite_create("model");
    TCase *tc = tcase_create("building");
    tcase_add_test(tc, defaults);
    tcase_add_test(tc, introspection);
    suite_add_tcase(s, tc);

    tc = tcase_create("model_errors");
    tcase_add_test(tc, strerror_every_code);
    tcase_add_test(tc, body_add_errors);
    tcase_add_test(tc, mass_element_errors);
    tcase_add_test(tc, tolerance_errors);
    tcase_add_test(tc, correlation_errors);
    tcase_add_test(tc, building_after_finalize);
    suite_add_tcase(s, tc);

    tc = tcase_create("validation");
    tcase_add_test(tc, finalize_validation);
    tcase_add_test(tc, finalize_inertia_products);
    tcase_add_test(tc, correlation_not_psd);
    suite_add_tcase(s, tc);

    tc = tcase_create("introspection_errors");
    tcase_add_test(tc, introspection_errors);
    suite_add_tcase(s, tc);
    return s;
}
