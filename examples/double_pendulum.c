/* The paper's rotating double pendulum (Sec. 5.2) through the public API: two uniform
 * bars (3 kg, 1 m), θ1 from the spinning shaft, θ2 relative to bar 1.  Prints θ1*,
 * θ2*, ω1, ω2 and their derivatives with respect to both lengths at a few speeds. */
#include <stdio.h>

#include "spintol.h"

/* A bar hinged about y at `at` (in the parent frame), hanging along -z. */
static int add_bar(spt_model *m, const char *body, const char *joint, int parent,
                   spt_expr at_z, spt_expr mass, spt_expr length)
{
    spt_joint j;
    spt_joint_init(&j);
    j.name = joint;
    j.parent = parent;
    j.at[2] = at_z;
    spt_joint_set_axis(&j, SPT_ZERO, SPT_ONE, SPT_ZERO); /* about y */
    int b = spt_body_add(m, body, &j);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    if (b < 0 || spt_add_rod(m, b, mass, length, down, origin))
        return -1;
    return b;
}

int main(void)
{
    spt_model *m = spt_model_create();
    if (!m)
        return 1;
    spt_expr mass = spt_param(m, "m", 3.0);
    spt_expr L1 = spt_param(m, "L1", 1.0), L2 = spt_param(m, "L2", 1.0);

    spt_joint spin;
    spt_joint_init(&spin);
    spin.name = "spin";
    spin.prescribed = 1;
    spin.speed = spt_omega(m);
    int shaft = spt_body_add(m, "shaft", &spin);
    int bar1 = add_bar(m, "bar1", "theta1", shaft, SPT_ZERO, mass, L1);
    int bar2 = add_bar(m, "bar2", "theta2", bar1, spt_unary(m, SPT_OP_NEG, L1), mass, L2);
    if (bar2 < 0 || spt_model_finalize(m)) {
        fprintf(stderr, "double_pendulum: %s\n", spt_model_error(m));
        spt_model_free(m);
        return 1;
    }

    spt_data *d = spt_data_create(m);
    int vars[2] = {spt_param_index(m, "L1"), spt_param_index(m, "L2")};
    printf("%6s %11s %11s %11s %11s %11s %11s %11s %11s\n", "Omega", "theta1*", "theta2*",
           "omega1", "omega2", "dw1/dL1", "dw2/dL1", "dw1/dL2", "dw2/dL2");
    const double speeds[] = {0, 1, 1.8948, 2.5, 3, 4, 6};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double dw[4];
        spt_set_omega(d, speeds[k]);
        if (spt_equilibrium(d, NULL) || spt_sensitivity(d, 2, vars, NULL, NULL, dw)) {
            fprintf(stderr, "double_pendulum: %s\n", spt_data_error(d));
            continue;
        }
        const double *q = spt_q(d), *w = spt_omega_n(d);
        printf("%6.3f %11.7f %11.7f %11.7f %11.7f %11.7f %11.7f %11.7f %11.7f\n", speeds[k],
               q[0], q[1], w[0], w[1], dw[0], dw[1], dw[2], dw[3]);
    }
    spt_data_free(d);
    spt_model_free(m);
    return 0;
}
