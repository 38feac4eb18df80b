/* The paper's rotating pendulums built through the public C API (shared by suites). */
#include <stdio.h>

#include "paper_models.h"

/* A shaft spinning about z at Omega, then `nbars` uniform bars (3 kg, 1 m) hinged about
 * y, each at the tip of the previous one. */
spt_model *paper_pendulum(int nbars)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr mass = spt_param(m, "m", 3.0);
    spt_joint j;
    spt_joint_init(&j);
    j.name = "spin";
    j.prescribed = 1;
    j.speed = spt_omega(m);
    int parent = spt_body_add(m, "shaft", &j);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    spt_expr prev_length = SPT_ZERO;
    for (int i = 0; i < nbars; i++) {
        char pname[24], bname[24], jname[24];
        if (nbars == 1)
            snprintf(pname, sizeof pname, "L");
        else
            snprintf(pname, sizeof pname, "L%d", i + 1);
        snprintf(bname, sizeof bname, "bar%d", i + 1);
        snprintf(jname, sizeof jname, "theta%d", i + 1);
        if (nbars == 1) /* the simple pendulum's names, as in its model file */
            snprintf(bname, sizeof bname, "bar"), snprintf(jname, sizeof jname, "theta");
        spt_expr L = spt_param(m, pname, 1.0);
        spt_joint_init(&j);
        j.name = jname;
        j.parent = parent;
        j.at[2] = spt_unary(m, SPT_OP_NEG, prev_length);
        j.axis[1] = SPT_ONE, j.axis[2] = SPT_ZERO;
        parent = spt_body_add(m, bname, &j);
        ck_assert_int_gt(parent, 0);
        ck_assert_int_eq(spt_add_rod(m, parent, mass, L, down, origin), SPT_OK);
        prev_length = L;
    }
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    return m;
}

