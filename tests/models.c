/* Test models built through the public API only (see tests/models.h). */
#include <check.h>
#include <stddef.h>

#include "tests/models.h"

spt_expr tm_expr(spt_model *m, const char *text)
{
    int col = 0;
    spt_expr e = spt_parse(m, text, &col);
    ck_assert_msg(e >= 0, "spt_parse(\"%s\"): %s (column %d)", text, spt_model_error(m), col);
    return e;
}

/* Three expressions from text. */
static void vec3(spt_model *m, spt_expr v[3], const char *x, const char *y, const char *z)
{
    v[0] = tm_expr(m, x);
    v[1] = tm_expr(m, y);
    v[2] = tm_expr(m, z);
}

/* A rigid body with the inertia tensor [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about its centre of
 * mass.  The tensors below are physical: their principal moments (shaft 0.02121,
 * 0.02876, 0.03213; A 0.002203, 0.003538, 0.004359; B 0.00169, 0.002608, 0.003302;
 * C 0.00078, 0.001064, 0.001357) are positive and obey the triangle inequality. */
static void inertia(spt_model *m, int body, const char *mass, const char *com[3],
                    const double I[6])
{
    spt_expr c[3], J[6];
    vec3(m, c, com[0], com[1], com[2]);
    for (int k = 0; k < 6; k++)
        J[k] = spt_const(m, I[k]);
    ck_assert_int_eq(spt_add_inertia(m, body, tm_expr(m, mass), c, J), SPT_OK);
}

spt_model *model3d_create(const model3d_options *o)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    ck_assert_int_ge(spt_param(m, "L1", 0.731), 0);
    ck_assert_int_ge(spt_param(m, "mB", 1.237), 0);
    ck_assert_int_ge(spt_param(m, "k2", 11.37), 0);
    ck_assert_int_ge(spt_param(m, "a", 0.0837), 0);
    ck_assert_int_ge(spt_param(m, "kp", 83.1), 0);
    ck_assert_int_ge(spt_param(m, "c", o ? o->damping : 0), 0);
    int shaft_free = o && o->shaft_free;

    /* the shaft: spins about z; its own inertia matters only when it is free */
    spt_joint j;
    spt_joint_init(&j);
    j.name = "spin";
    j.line = 3, j.col = 5;
    if (!shaft_free) {
        j.prescribed = 1;
        j.speed = spt_omega(m);
    }
    int shaft = spt_body_add(m, "shaft", &j);
    ck_assert_int_eq(shaft, 1);
    const char *c0[3] = {"0.011", "-0.007", "0.153"};
    inertia(m, shaft, "2.113", c0, (const double[6]){0.0317, 0.0291, 0.0213, 0.0011, -0.0007, 0.0005});

    /* A: tilted revolute, placed off the axis in every direction, turned joint frame */
    spt_joint_init(&j);
    j.name = "hinge_a";
    j.line = 7, j.col = 9;
    j.parent = shaft;
    vec3(m, j.at, "0.213", "-0.087", "0.131");
    vec3(m, j.rotation_axis, "0.4", "-0.2", "1");
    j.rotation_angle = tm_expr(m, "0.37");
    vec3(m, j.axis, "0.3", "1", "0.2");
    j.stiffness = tm_expr(m, "7.913");
    j.rest = tm_expr(m, "0.117");
    j.damping = spt_param_ref(m, "c");
    j.initial = tm_expr(m, "0.05");
    int A = spt_body_add(m, "arm_a", &j);
    ck_assert_int_eq(A, 2);
    spt_expr dir[3], at[3];
    vec3(m, dir, "0.1", "-0.2", "-1");
    vec3(m, at, "0.05", "0.02", "-0.03");
    ck_assert_int_eq(spt_add_rod(m, A, tm_expr(m, "0.853"), spt_param_ref(m, "L1"), dir, at),
                     SPT_OK);
    const char *ca[3] = {"0.031", "-0.024", "-0.21"};
    inertia(m, A, "0.317", ca, (const double[6]){0.0041, 0.0037, 0.0023, 0.0004, -0.0003, 0.0002});

    /* B: revolute about a second, non-parallel axis, hinged near A's tip */
    spt_joint_init(&j);
    j.name = "hinge_b";
    j.line = 12, j.col = 9;
    j.parent = A;
    vec3(m, j.at, "0.1 + a/2", "0.02 - 0.1*L1", "-0.03 - 0.97*L1");
    vec3(m, j.rotation_axis, "1", "0.3", "-0.2");
    j.rotation_angle = tm_expr(m, "-0.52");
    vec3(m, j.axis, "1", "-0.4", "0.5");
    j.stiffness = spt_param_ref(m, "k2");
    j.rest = tm_expr(m, "-0.083");
    int B = spt_body_add(m, "arm_b", &j);
    ck_assert_int_eq(B, 3);
    spt_expr p[3];
    vec3(m, p, "0.043", "0.119", "-0.287");
    ck_assert_int_eq(spt_add_point(m, B, spt_param_ref(m, "mB"), p), SPT_OK);
    vec3(m, dir, "-0.3", "0.8", "-0.5");
    vec3(m, at, "0", "0", "0");
    ck_assert_int_eq(spt_add_rod(m, B, tm_expr(m, "0.291"), tm_expr(m, "0.412"), dir, at),
                     SPT_OK);
    const char *cb[3] = {"-0.017", "0.052", "-0.143"};
    inertia(m, B, "0.2", cb, (const double[6]){0.0026, 0.0031, 0.0019, -0.0003, 0.0002, 0.0004});

    /* C: a slider with a linear spring */
    spt_joint_init(&j);
    j.name = "slider_c";
    j.line = 18, j.col = 9;
    j.type = SPT_PRISMATIC;
    j.parent = B;
    vec3(m, j.at, "0.071", "-0.052", "-0.318");
    vec3(m, j.rotation_axis, "0.2", "1", "0.1");
    j.rotation_angle = tm_expr(m, "0.61");
    vec3(m, j.axis, "0.2", "0.5", "-1");
    j.stiffness = spt_param_ref(m, "kp");
    j.rest = tm_expr(m, "0.043");
    j.damping = tm_expr(m, "0.5*c");
    int C = spt_body_add(m, "slider", &j);
    ck_assert_int_eq(C, 4);
    vec3(m, p, "0.012", "-0.031", "-0.02");
    ck_assert_int_eq(spt_add_point(m, C, tm_expr(m, "0.419"), p), SPT_OK);
    const char *cc[3] = {"0.01", "0.02", "-0.015"};
    inertia(m, C, "0.15", cc, (const double[6]){0.0012, 0.0009, 0.0011, 0.0001, -0.0002, 0.0001});

    int status = spt_model_finalize(m);
    ck_assert_msg(status == SPT_OK, "model3d: %s", spt_model_error(m));
    ck_assert_int_eq(spt_nfree(m), shaft_free ? 4 : 3);
    return m;
}

spt_model *rod_pendulum_create(double mass, double L)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr em = spt_param(m, "m", mass), eL = spt_param(m, "L", L);
    ck_assert_int_ge(em, 0);
    ck_assert_int_ge(eL, 0);
    spt_joint j;
    spt_joint_init(&j);
    j.name = "spin";
    j.prescribed = 1;
    j.speed = spt_omega(m);
    int shaft = spt_body_add(m, "shaft", &j);
    spt_joint_init(&j);
    j.name = "theta";
    j.parent = shaft;
    j.axis[1] = SPT_ONE, j.axis[2] = SPT_ZERO;
    int bar = spt_body_add(m, "bar", &j);
    ck_assert_int_eq(bar, 2);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    ck_assert_int_eq(spt_add_rod(m, bar, em, eL, down, origin), SPT_OK);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    return m;
}
