/* Model building, validation, introspection and every error path of the core's public
 * functions: status codes, messages that name what is at fault, source locations; the
 * simple pendulum's stable branch (DESIGN Sec. 2).  Every test frees what it makes (the
 * suite runs under ASan). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

#define G 9.80665

/* ------------------------------------------------------------ statuses ---- */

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

/* ----------------------------------------------------- building errors ---- */

START_TEST(expression_errors)
{
    /* no model */
    ck_assert_int_eq(spt_const(NULL, 2.385), -SPT_EINVAL);
    ck_assert_int_eq(spt_param(NULL, "L", 0.731), -SPT_EINVAL);
    ck_assert_int_eq(spt_param_ref(NULL, "L"), -SPT_EINVAL);
    ck_assert_int_eq(spt_omega(NULL), -SPT_EINVAL);
    ck_assert_int_eq(spt_unary(NULL, SPT_OP_SIN, SPT_ONE), -SPT_EINVAL);
    ck_assert_int_eq(spt_binary(NULL, SPT_OP_ADD, SPT_ONE, SPT_ONE), -SPT_EINVAL);
    ck_assert_int_lt(spt_parse(NULL, "1", NULL), 0);
    double v = 0;
    ck_assert_int_eq(spt_expr_value(NULL, SPT_ONE, 0, &v), SPT_EINVAL);
    ck_assert_message(spt_model_error(NULL), NULL);
    int line = 7, col = 7;
    spt_model_error_location(NULL, &line, &col);
    ck_assert_int_eq(line, 0);
    ck_assert_int_eq(col, 0);

    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr L = spt_param(m, "L", 0.731);
    ck_assert_int_ge(L, 0);
    /* constants and parameters */
    ck_assert_int_eq(spt_const(m, NAN), -SPT_EDOMAIN);
    ck_assert_message(spt_model_error(m), NULL);
    ck_assert_int_eq(spt_const(m, INFINITY), -SPT_EDOMAIN);
    ck_assert_int_eq(spt_param(m, NULL, 1), -SPT_EINVAL);
    ck_assert_int_eq(spt_param(m, "", 1), -SPT_EINVAL);
    ck_assert_int_eq(spt_param(m, "L", 2.385), -SPT_ENAME);
    ck_assert_message(spt_model_error(m), "'L'");
    ck_assert_int_eq(spt_param(m, "Omega", 2.385), -SPT_ENAME);
    ck_assert_message(spt_model_error(m), "Omega");
    ck_assert_int_eq(spt_param(m, "k", NAN), -SPT_EDOMAIN);
    ck_assert_message(spt_model_error(m), "'k'");
    ck_assert_int_eq(spt_param_index(m, "k"), -1); /* the failed one was not added */
    ck_assert_int_eq(spt_param_ref(m, "L2"), -SPT_ENAME);
    ck_assert_message(spt_model_error(m), "'L2'");
    ck_assert_int_eq(spt_param_ref(m, NULL), -SPT_EINVAL);
    ck_assert_int_ge(spt_param_ref(m, "L"), 0);
    ck_assert_int_ge(spt_param_ref(m, "Omega"), 0);
    /* operations: wrong kind of operator, operand handles out of range */
    const struct {
        int binary;
        spt_op op;
        spt_expr a, b;
    } bad[] = {
        {0, SPT_OP_ADD, SPT_ONE, 0},   {0, SPT_OP_ATAN2, SPT_ONE, 0}, {0, SPT_OP_SIN, -1, 0},
        {0, SPT_OP_NEG, 100000, 0},    {0, (spt_op)-1, SPT_ONE, 0},   {0, (spt_op)99, SPT_ONE, 0},
        {1, SPT_OP_SIN, SPT_ONE, L},   {1, SPT_OP_NEG, SPT_ONE, L},   {1, SPT_OP_ADD, -3, L},
        {1, SPT_OP_MUL, L, 100000},    {1, (spt_op)99, SPT_ONE, L},   {1, (spt_op)-1, SPT_ONE, L},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        spt_expr e = bad[i].binary ? spt_binary(m, bad[i].op, bad[i].a, bad[i].b)
                                   : spt_unary(m, bad[i].op, bad[i].a);
        ck_assert_msg(e == -SPT_EINVAL, "case %zu: %d", i, e);
        ck_assert_message(spt_model_error(m), NULL);
    }
    /* values */
    spt_expr inv = spt_binary(m, SPT_OP_DIV, SPT_ONE, spt_binary(m, SPT_OP_SUB, L, L));
    ck_assert_int_ge(inv, 0);
    ck_assert_int_eq(spt_expr_value(m, inv, 0, &v), SPT_EDOMAIN);
    ck_assert_message(spt_model_error(m), NULL);
    ck_assert_int_eq(spt_expr_value(m, -1, 0, &v), SPT_EINVAL);
    ck_assert_int_eq(spt_expr_value(m, 100000, 0, &v), SPT_EINVAL);
    ck_assert_int_eq(spt_expr_value(m, L, 0, NULL), SPT_EINVAL);
    spt_expr w = spt_parse(m, "0.1 + L/2 + 2*Omega", NULL);
    ck_assert_int_ge(w, 0);
    ck_assert_int_eq(spt_expr_value(m, w, 2.385, &v), SPT_OK);
    ck_assert_double_rel(v, 0.1 + 0.731 / 2 + 2 * 2.385, 1e-15);
    spt_model_free(m);
    spt_model_free(NULL);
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
        spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
        ck_assert_int_eq(spt_add_rod(m, 2, spt_const(m, 2.385), spt_const(m, 0.731), down, origin),
                         SPT_OK);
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
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    ck_assert_int_eq(spt_add_rod(m, 2, spt_const(m, 2.385), spt_const(m, 0.731), down, origin),
                     SPT_OK);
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

/* After finalize every building call fails with SPT_EINVAL and says why. */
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
        -spt_model_finalize(m),
    };
    for (size_t i = 0; i < sizeof r / sizeof *r; i++)
        ck_assert_msg(r[i] == -SPT_EINVAL, "call %zu returned %d", i, r[i]);
    ck_assert_message(spt_model_error(m), "finalized");
    ck_assert_int_lt(spt_parse(m, "1 + L", NULL), 0);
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
    ck_assert_int_eq(spt_param_index(m, "nope"), -1);
    ck_assert_int_eq(spt_param_index(m, NULL), -1);
    ck_assert_ptr_null(spt_param_name(m, 7));
    ck_assert_ptr_null(spt_param_name(m, -1));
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
    const int bad[] = {-1, 5, 1000};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        ck_assert_ptr_null(spt_body_name(m, bad[i]));
        ck_assert_ptr_null(spt_joint_name(m, bad[i]));
        ck_assert_int_eq(spt_body_parent(m, bad[i]), -1);
        ck_assert_int_eq(spt_joint_is_prescribed(m, bad[i]), 0);
    }
    ck_assert_ptr_null(spt_joint_name(m, SPT_GROUND));
    ck_assert_int_eq(spt_free_body(m, 3), -1);
    ck_assert_int_eq(spt_free_body(m, -1), -1);
    ck_assert_int_eq(spt_prescribed_body(m, 1), -1);
    /* no model */
    ck_assert_int_eq(spt_nbody(NULL), 0);
    ck_assert_int_eq(spt_nfree(NULL), 0);
    ck_assert_int_eq(spt_nprescribed(NULL), 0);
    ck_assert_int_eq(spt_nparam(NULL), 0);
    ck_assert_ptr_null(spt_param_name(NULL, 0));
    ck_assert_int_eq(spt_param_index(NULL, "Omega"), -1);
    ck_assert_ptr_null(spt_body_name(NULL, 0));
    ck_assert_int_eq(spt_free_body(NULL, 0), -1);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------- workspace errors ---- */

START_TEST(workspace_errors)
{
    spt_model *m = fx_pendulum(2.385, 0.731), *m2 = fx_pendulum(3, 1);
    spt_data *d = fx_data_at(m, 2.1), *d2 = fx_data_at(m2, 2.1);
    int np = spt_nparam(m);
    /* no workspace */
    ck_assert_int_eq(spt_set_param(NULL, 0, 1), SPT_EINVAL);
    ck_assert_int_eq(spt_set_param_by_name(NULL, "L", 1), SPT_EINVAL);
    ck_assert_int_eq(spt_set_omega(NULL, 1), SPT_EINVAL);
    ck_assert_double_eq(spt_get_param(NULL, 0), 0);
    ck_assert_int_eq(spt_data_copy_state(NULL, d), SPT_EINVAL);
    ck_assert_int_eq(spt_data_copy_state(d, NULL), SPT_EINVAL);
    ck_assert_ptr_null(spt_q(NULL));
    spt_reset_q(NULL);
    spt_data_free(NULL);
    ck_assert_ptr_null(spt_data_model(NULL));
    ck_assert_message(spt_data_error(NULL), NULL);
    ck_assert_int_eq(spt_equilibrium(NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_iterations(NULL), 0);
    double q = 0.2, F = 0, T[1];
    ck_assert_int_eq(spt_residual(NULL, &q, &F), SPT_EINVAL);
    ck_assert_int_eq(spt_residual(d, NULL, &F), SPT_EINVAL);
    ck_assert_int_eq(spt_residual(d, &q, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_linearize(NULL), SPT_EINVAL);
    ck_assert_ptr_null(spt_mass_matrix(NULL));
    ck_assert_ptr_null(spt_stiffness_matrix(NULL));
    ck_assert_ptr_null(spt_gyro_matrix(NULL));
    ck_assert_ptr_null(spt_lambda(NULL));
    ck_assert_ptr_null(spt_omega_n(NULL));
    ck_assert_ptr_null(spt_modes(NULL));
    ck_assert_int_eq(spt_n_unstable(NULL), 0);
    ck_assert_double_eq(spt_gyro_norm(NULL), 0);
    ck_assert_double_eq(spt_gyro_ratio(NULL), 0);
    int p = 2;
    ck_assert_int_eq(spt_sensitivity(NULL, 1, &p, NULL, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_F(NULL, 1, T), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_K(NULL, 1, T), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_M(NULL, 1, T), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_K_q(NULL, T), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_M_q(NULL, T), SPT_EINVAL);
    ck_assert_int_eq(spt_total_K(NULL, 1, NULL, T), SPT_EINVAL);
    ck_assert_int_eq(spt_total_M(NULL, 1, NULL, T), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_F(d, 1, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_K(d, 1, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_M(d, 1, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_K_q(d, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_M_q(d, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_total_K(d, 1, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_total_M(d, 1, NULL, NULL), SPT_EINVAL);
    spt_tolerance tol = {.param = 2, .tol = 0.03, .relative = 1};
    double mean, std, dw = 1;
    ck_assert_double_eq(spt_tolerance_sigma(NULL, &tol), 0);
    ck_assert_double_eq(spt_tolerance_sigma(d, NULL), 0);
    ck_assert_double_rel(spt_tolerance_sigma(d, &tol), 0.03 * 0.731 / 3, 1e-15);
    ck_assert_int_eq(spt_first_order(NULL, 1, &tol, &dw, &mean, &std), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, -1, &tol, &dw, &mean, &std), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, 1, NULL, &dw, &mean, &std), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, 1, &tol, NULL, &mean, &std), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, 1, &tol, &dw, NULL, &std), SPT_EINVAL);
    ck_assert_int_eq(spt_first_order(d, 1, &tol, &dw, &mean, NULL), SPT_EINVAL);

    /* parameter values and indices (negative ones: partials_negative_index) */
    const int bad_index[] = {-1, np, 1000};
    for (size_t i = 0; i < sizeof bad_index / sizeof *bad_index; i++) {
        int b = bad_index[i];
        char num[16];
        snprintf(num, sizeof num, "%d", b);
        ck_assert_int_eq(spt_set_param(d, b, 1), SPT_EINVAL);
        ck_assert_message(spt_data_error(d), num);
        ck_assert_double_eq(spt_get_param(d, b), 0);
        if (b < 0)
            continue;
        ck_assert_int_eq(spt_partial_F(d, b, T), SPT_EINVAL);
        ck_assert_message(spt_data_error(d), num);
        ck_assert_int_eq(spt_partial_K(d, b, T), SPT_EINVAL);
        ck_assert_int_eq(spt_partial_M(d, b, T), SPT_EINVAL);
        ck_assert_int_eq(spt_total_K(d, b, NULL, T), SPT_EINVAL);
        ck_assert_int_eq(spt_total_M(d, b, NULL, T), SPT_EINVAL);
    }
    ck_assert_int_eq(spt_set_param(d, 2, NAN), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), "'L'");
    ck_assert_int_eq(spt_set_param(d, 0, INFINITY), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), "Omega");
    ck_assert_double_eq(spt_get_param(d, 0), 2.1); /* unchanged */
    ck_assert_double_eq(spt_get_param(d, 2), 0.731);
    ck_assert_int_eq(spt_set_param_by_name(d, "L3", 1), SPT_ENAME);
    ck_assert_message(spt_data_error(d), "'L3'");
    ck_assert_int_eq(spt_set_param_by_name(d, NULL, 1), SPT_EINVAL);
    ck_assert_int_eq(spt_set_param_by_name(d, "L", 0.813), SPT_OK);
    ck_assert_double_eq(spt_get_param(d, 2), 0.813);
    /* another model's workspace */
    ck_assert_int_eq(spt_data_copy_state(d, d2), SPT_EINVAL);
    ck_assert_ptr_eq(spt_data_model(d), m);

    /* sensitivities need a linearization: before any solve, after a parameter change */
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, NULL, NULL), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), NULL);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double dl;
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, &dl, NULL), SPT_OK);
    ck_assert_int_eq(spt_sensitivity(d, 0, NULL, NULL, NULL, NULL), SPT_OK);
    ck_assert_int_eq(spt_sensitivity(d, -1, &p, NULL, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_sensitivity(d, 1, NULL, NULL, NULL, NULL), SPT_EINVAL);
    for (size_t i = 0; i < sizeof bad_index / sizeof *bad_index; i++) {
        int two[2] = {2, bad_index[i]};
        ck_assert_int_eq(spt_sensitivity(d, 2, two, NULL, NULL, NULL), SPT_EINVAL);
        ck_assert_message(spt_data_error(d), NULL);
    }
    ck_assert_int_eq(spt_set_param(d, 2, 0.9), SPT_OK);
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, &dl, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_data_copy_state(d, d), SPT_OK);
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, &dl, NULL), SPT_EINVAL);

    /* copying and resetting the state */
    spt_data *d3 = fx_data_at(m, 0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_data_copy_state(d3, d), SPT_OK);
    ck_assert_double_eq(spt_get_param(d3, 2), 0.9);
    ck_assert_double_eq(spt_get_param(d3, 0), 2.1);
    spt_reset_q(d3);
    ck_assert_double_eq(spt_q(d3)[0], 0);
    spt_data_free(d3);
    spt_data_free(d);
    spt_data_free(d2);
    spt_model_free(m);
    spt_model_free(m2);
}
END_TEST

/* A negative parameter index is out of range for every function that takes one.
 * DEFECT: begin() in src/core/sensitivity.c treats p < 0 as "no parameter" (what
 * spt_partial_K_q / spt_partial_M_q pass internally), so spt_partial_F / _K / _M and
 * spt_total_K / _M with param = -1 return SPT_OK after data_seed_dual(d, -1)
 * or data_seed_hdual(d, -1) wrote d->param_d[-1] / d->param_h[-1]: a heap-buffer
 * underflow (ASan), and derivatives "with respect to" nothing. */
START_TEST(partials_negative_index)
{
    spt_model *m = fx_pendulum(2.385, 0.731);
    spt_data *d = fx_data_at(m, 2.1);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double T[1], dq = 0;
    const int bad[] = {-1, -2};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        int b = bad[i];
        ck_assert_int_eq(spt_partial_F(d, b, T), SPT_EINVAL);
        ck_assert_int_eq(spt_partial_K(d, b, T), SPT_EINVAL);
        ck_assert_int_eq(spt_partial_M(d, b, T), SPT_EINVAL);
        ck_assert_int_eq(spt_total_K(d, b, &dq, T), SPT_EINVAL);
        ck_assert_int_eq(spt_total_M(d, b, &dq, T), SPT_EINVAL);
        ck_assert_int_eq(spt_total_K(d, b, NULL, T), SPT_EINVAL);
        ck_assert_int_eq(spt_total_M(d, b, NULL, T), SPT_EINVAL);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Reading the equilibrium through spt_q() does not change it, so the sensitivities of
 * that equilibrium stay available; a write through the pointer is noticed.  (A
 * regression test: spt_q() used to drop the linearization on every call.) */
START_TEST(reading_q_keeps_the_linearization)
{
    spt_model *m = fx_pendulum(3, 1);
    spt_data *d = fx_data_at(m, 5.0);
    int p = spt_param_index(m, "L");
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double theta = spt_q(d)[0];
    ck_assert_double_gt(theta, 0.5);
    double dl = 0;
    int status = spt_sensitivity(d, 1, &p, NULL, &dl, NULL);
    ck_assert_msg(status == SPT_OK, "spt_sensitivity after reading spt_q: %d (%s)", status,
                  spt_data_error(d));
    spt_q(d)[0] = theta + 0.01;
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, &dl, NULL), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), NULL);
    spt_q(d)[0] = theta;
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, &dl, NULL), SPT_OK);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------ solver errors ---- */

/* A free joint that moves no mass: M̂ is singular. */
START_TEST(massless_body_emass)
{
    for (int spring = 0; spring < 2; spring++) {
        spt_model *m = spt_model_create();
        ck_assert_ptr_nonnull(m);
        int s = fx_shaft(m);
        spt_joint j;
        fx_hinge(&j, "ghost_hinge", s);
        if (spring)
            j.stiffness = spt_const(m, 3.7);
        ck_assert_int_eq(spt_body_add(m, "ghost", &j), 2);
        ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
        spt_data *d = fx_data_at(m, 2.1);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_EMASS);
        ck_assert_message(spt_data_error(d), NULL);
        ck_assert_int_eq(spt_linearize(d), SPT_EMASS);
        ck_assert_message(spt_data_error(d), NULL);
        int p = 0;
        ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, NULL, NULL), SPT_EINVAL);
        spt_data_free(d);
        spt_model_free(m);
    }
}
END_TEST

/* A shaft about x with gravity along -z, carrying a pendulum: the residual changes as
 * the shaft turns, no steady state. */
static spt_model *shaft_about_x_at(double hinge_tilt, double phi)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_joint j;
    spt_joint_init(&j);
    j.name = "spin_x";
    j.prescribed = 1;
    j.speed = spt_omega(m);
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
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    ck_assert_int_eq(spt_add_rod(m, b, spt_const(m, 2.385), spt_const(m, 0.731), down, origin),
                     SPT_OK);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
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
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    int col = 0;
    spt_expr len = spt_parse(m, "1/(L-1)", &col);
    ck_assert_int_ge(len, 0);
    spt_set_location(m, 12, 7);
    ck_assert_int_eq(spt_add_rod(m, b, spt_const(m, 2.385), len, down, origin), SPT_OK);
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

/* The equilibrium must move where K̂ is singular: SPT_ESINGULAR.  The pendulum with a
 * radial hinge offset a (nominal 0) at exactly its critical speed sits at θ = 0 with
 * λ₁ = 0, and ∂F/∂a ≠ 0 pushes along that mode; a second, stiff pendulum gives the
 * problem a scale. */
static spt_model *offset_pendulum(int second)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr mass = spt_param(m, "m", 3), L = spt_param(m, "L", 1), a = spt_param(m, "a", 0);
    int s = fx_shaft(m);
    spt_joint j;
    fx_hinge(&j, "theta", s);
    j.at[0] = a;
    int b = spt_body_add(m, "bar", &j);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    ck_assert_int_eq(spt_add_rod(m, b, mass, L, down, origin), SPT_OK);
    if (second) {
        fx_hinge(&j, "stiff", s);
        j.at[0] = spt_const(m, -0.2);
        j.axis[0] = SPT_ONE, j.axis[1] = SPT_ZERO; /* tangential: no centrifugal torque */
        j.stiffness = spt_const(m, 50);
        int c = spt_body_add(m, "bar2", &j);
        ck_assert_int_eq(spt_add_rod(m, c, mass, L, down, origin), SPT_OK);
    }
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    return m;
}

static void check_singular(int second)
{
    spt_model *m = offset_pendulum(second);
    spt_data *d = fx_data_at(m, sqrt(1.5 * G)); /* Ω_c = √(3g/2L) */
    memset(spt_q(d), 0, (size_t)spt_nfree(m) * sizeof(double));
    ck_assert_int_eq(spt_linearize(d), SPT_OK); /* θ = 0 is the equilibrium at a = 0 */
    double F[2];
    ck_assert_int_eq(spt_residual(d, spt_q(d), F), SPT_OK);
    ck_assert_double_le(fabs(F[0]), 1e-12);
    ck_assert_int_eq(spt_linearize(d), SPT_OK);
    ck_assert_double_le(fabs(spt_lambda(d)[0]), 1e-12);
    int pa = spt_param_index(m, "a"), pL = spt_param_index(m, "L");
    double dq[2] = {0, 0}, dl[2];
    int status = spt_sensitivity(d, 1, &pa, dq, dl, NULL);
    ck_assert_msg(status == SPT_ESINGULAR, "%s: status %d, dq*/da = %g (%s)",
                  second ? "two pendulums" : "one pendulum", status, dq[0], spt_data_error(d));
    ck_assert_message(spt_data_error(d), "singular");
    /* L keeps the symmetry: ∂F/∂L = 0 along the singular mode, that is allowed */
    ck_assert_int_eq(spt_sensitivity(d, 1, &pL, dq, dl, NULL), SPT_OK);
    ck_assert_double_eq(dq[0], 0);
    spt_data_free(d);
    spt_model_free(m);
}

START_TEST(singular_stiffness)
{
    check_singular(1);
}
END_TEST

/* DEFECT: equilibrium_shift (src/core/sensitivity.c) judges λ_j = 0 against
 * max_j |λ_j| alone; with one free coordinate that is λ itself, so a singular K̂ is never
 * detected: spt_sensitivity returns SPT_OK with dq* / da ≈ -1.2e16 (1/λ with λ ~ 1e-15).
 * The scale must not vanish with λ (e.g. max(max|λ|, Ω²) as in eigen_derivatives, or
 * ‖K̂‖ against ‖M̂‖ times the load scale). */
START_TEST(singular_stiffness_one_dof)
{
    check_singular(0);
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
    double want = acos(3 * G / (2 * 25.0));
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
    double want = acos(3 * G / (2 * 4.5 * 4.5));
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
    double lambda = 1.5 * G - 4.5 * 4.5;
    ck_assert_double_rel(spt_lambda(d)[0], lambda, 1e-12);
    ck_assert(!isnan(spt_omega_n(d)[0]));
    ck_assert_double_rel(spt_omega_n(d)[0], -sqrt(-lambda), 1e-12);
    ck_assert_double_eq(spt_q(d)[0], 0);
    /* below the critical speed the same start is the stable equilibrium */
    ck_assert_int_eq(spt_set_omega(d, 2.1), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, &o), SPT_OK);
    ck_assert_int_eq(spt_n_unstable(d), 0);
    ck_assert_double_rel(spt_omega_n(d)[0], sqrt(1.5 * G - 2.1 * 2.1), 1e-12);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* On the unstable branch spt_sensitivity's domega should be the derivative of the
 * reported spt_omega_n() = -√(-λ), i.e. -dλ/db / (2 ω) = dλ/db / (2√(-λ)).
 * DEFECT (or a documentation gap): spt_sensitivity (src/core/sensitivity.c) returns
 * dλ/db / (2 ω) with ω < 0, the opposite sign of the FD of spt_omega_n() (pendulum,
 * Ω = 4.5, θ = 0: +3.1248 against FD -3.1248 for d/dL); the header's "for unstable
 * modes with the sign of spt_omega_n()" does not say which. */
START_TEST(pendulum_unstable_domega_sign)
{
    spt_model *m = fx_pendulum(3, 1);
    spt_data *d = fx_data_at(m, 4.5), *w = spt_data_create(m);
    ck_assert_ptr_nonnull(w);
    spt_solve_options o;
    spt_solve_default_options(&o);
    o.stable_branch = 0;
    spt_q(d)[0] = 0;
    ck_assert_int_eq(spt_equilibrium(d, &o), SPT_OK);
    int p = spt_param_index(m, "L");
    double dl, dw;
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, &dl, &dw), SPT_OK);
    ck_assert_double_rel(dl, -1.5 * G, 1e-10); /* dλ/dL = -3g/(2L²) */
    double h = 1e-6, wp, wm;
    ck_assert_int_eq(spt_data_copy_state(w, d), SPT_OK);
    ck_assert_int_eq(spt_set_param(w, p, 1 + h), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(w, &o), SPT_OK);
    wp = spt_omega_n(w)[0];
    ck_assert_int_eq(spt_data_copy_state(w, d), SPT_OK);
    ck_assert_int_eq(spt_set_param(w, p, 1 - h), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(w, &o), SPT_OK);
    wm = spt_omega_n(w)[0];
    double fd = (wp - wm) / (2 * h);
    ck_assert_msg(tu_rel_err(dw, fd) <= 1e-7,
                  "unstable mode: domega/dL = %.10g, FD of spt_omega_n %.10g", dw, fd);
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

Suite *model_suite(void)
{
    Suite *s = suite_create("model");
    TCase *tc = tcase_create("building");
    tcase_add_test(tc, strerror_every_code);
    tcase_add_test(tc, expression_errors);
    tcase_add_test(tc, body_add_errors);
    tcase_add_test(tc, mass_element_errors);
    tcase_add_test(tc, tolerance_errors);
    tcase_add_test(tc, building_after_finalize);
    tcase_add_test(tc, introspection);
    suite_add_tcase(s, tc);

    tc = tcase_create("validation");
    tcase_add_test(tc, finalize_validation);
    tcase_add_test(tc, finalize_inertia_products);
    suite_add_tcase(s, tc);

    tc = tcase_create("workspace");
    tcase_add_test(tc, workspace_errors);
    tcase_add_test(tc, partials_negative_index);
    tcase_add_test(tc, reading_q_keeps_the_linearization);
    suite_add_tcase(s, tc);

    tc = tcase_create("solver_errors");
    tcase_add_test(tc, massless_body_emass);
    tcase_add_test(tc, no_steady_state);
    tcase_add_test(tc, no_steady_state_symmetric_start);
    tcase_add_test(tc, no_convergence);
    tcase_add_test(tc, expression_not_finite);
    tcase_add_test(tc, solver_messages_name_the_culprit);
    tcase_add_test(tc, singular_stiffness);
    tcase_add_test(tc, singular_stiffness_one_dof);
    suite_add_tcase(s, tc);

    tc = tcase_create("pendulum_branches");
    tcase_add_test(tc, pendulum_from_upside_down);
    tcase_add_test(tc, pendulum_escapes_unstable_start);
    tcase_add_test(tc, pendulum_unstable_branch);
    tcase_add_test(tc, pendulum_unstable_domega_sign);
    suite_add_tcase(s, tc);
    return s;
}
