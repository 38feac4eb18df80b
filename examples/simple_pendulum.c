/* The paper's rotating simple pendulum (Sec. 5.1) through the public API: a uniform
 * bar (3 kg, 1 m) hinged to a vertical shaft spinning at Omega.  Prints θ*, ω and
 * dω/dL at a few speeds, below and above the critical speed √(3g/2L) = 3.8354 rad/s. */
#include <stdio.h>

#include "spintol.h"

int main(void)
{
    spt_model *m = spt_model_create();
    if (!m)
        return 1;
    spt_expr mass = spt_param(m, "m", 3.0), L = spt_param(m, "L", 1.0);

    spt_joint spin;
    spt_joint_init(&spin); /* revolute about z, on the ground */
    spin.name = "spin";
    spin.prescribed = 1;
    spin.speed = spt_omega(m);
    int shaft = spt_body_add(m, "shaft", &spin);

    spt_joint hinge;
    spt_joint_init(&hinge);
    hinge.name = "theta";
    hinge.parent = shaft;
    spt_joint_set_axis(&hinge, SPT_ZERO, SPT_ONE, SPT_ZERO); /* about y */
    int bar = spt_body_add(m, "bar", &hinge);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    if (bar < 0 || spt_add_rod(m, bar, mass, L, down, origin) || spt_model_finalize(m)) {
        fprintf(stderr, "simple_pendulum: %s\n", spt_model_error(m));
        spt_model_free(m);
        return 1;
    }

    spt_data *d = spt_data_create(m);
    int iL = spt_param_index(m, "L");
    printf("%8s %12s %12s %12s\n", "Omega", "theta*", "omega", "domega/dL");
    const double speeds[] = {0, 1, 2, 3, 3.5, 4, 5, 6};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double dw;
        spt_set_omega(d, speeds[k]);
        if (spt_equilibrium(d, NULL) || spt_sensitivity(d, 1, &iL, NULL, NULL, &dw)) {
            fprintf(stderr, "simple_pendulum: %s\n", spt_data_error(d));
            continue;
        }
        printf("%8.3f %12.8f %12.8f %12.8f\n", speeds[k], spt_q(d)[0], spt_omega_n(d)[0], dw);
    }
    spt_data_free(d);
    spt_model_free(m);
    return 0;
}
