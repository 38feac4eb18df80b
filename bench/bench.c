/* make bench: the cost of spintol's stages (issue: core engine, performance).
 *
 *   bench_spintol residual TYPE N COUNT   COUNT residual evaluations in TYPE (real,
 *                                         dual, hdual) on a chain of N bodies (N = 0:
 *                                         the paper's double pendulum); run under
 *                                         callgrind, bench_residual_* is what counts
 *   bench_spintol point N                 time of one warm-started point (equilibrium
 *                                         + modes) and of the sensitivities of all
 *                                         modes for one design variable
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "spintol.h"
#include "src/core/data_internal.h"

/* A spinning shaft, then N links hinged end to end, axes alternating between y and x
 * so the chain is not planar, each with a torsional spring; N = 0: the paper's double
 * pendulum (two bars about y, no springs). */
static spt_model *chain(int N)
{
    spt_model *m = spt_model_create();
    spt_expr mass = spt_param(m, "m", N ? 0.731 : 3.0);
    spt_expr L = spt_param(m, "L", N ? 0.5 : 1.0);
    spt_expr k = spt_param(m, "k", 25.0);
    spt_joint j;
    spt_joint_init(&j);
    j.name = "spin";
    j.prescribed = 1;
    j.speed = spt_omega(m);
    int parent = spt_body_add(m, "shaft", &j);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    int links = N ? N : 2;
    for (int i = 0; i < links; i++) {
        char name[32], jname[32];
        snprintf(name, sizeof name, "link%d", i + 1);
        snprintf(jname, sizeof jname, "q%d", i + 1);
        spt_joint_init(&j);
        j.name = jname;
        j.parent = parent;
        j.at[2] = i ? spt_unary(m, SPT_OP_NEG, L) : SPT_ZERO;
        j.axis[2] = SPT_ZERO;
        j.axis[i % 2 && N ? 0 : 1] = SPT_ONE;
        if (N)
            j.stiffness = k;
        parent = spt_body_add(m, name, &j);
        spt_add_rod(m, parent, mass, L, down, origin);
    }
    if (spt_model_finalize(m)) {
        fprintf(stderr, "bench: %s\n", spt_model_error(m));
        exit(1);
    }
    return m;
}

/* The loops callgrind counts (--toggle-collect=bench_residual_*). */
__attribute__((noinline)) void bench_residual_real(spt_data *d, long count)
{
    for (long i = 0; i < count; i++) {
        data_load_real(d, &d->pr, d->q);
        mech_inverse_real(d->m, &d->pr, d->q_r, d->qd_r, d->qdd_r, 0, d->fr_r, d->tau_r);
    }
}

__attribute__((noinline)) void bench_residual_dual(spt_data *d, long count)
{
    for (long i = 0; i < count; i++) {
        data_load_dual(d, &d->pd, d->q);
        d->q_d[1].d = 1;
        mech_inverse_dual(d->m, &d->pd, d->q_d, d->qd_d, d->qdd_d, 0, d->fr_d, d->tau_d);
    }
}

__attribute__((noinline)) void bench_residual_hdual(spt_data *d, long count)
{
    for (long i = 0; i < count; i++) {
        data_load_hdual(d, &d->ph, d->q);
        d->q_h[1].e1 = 1;
        d->q_h[1].e2 = 1;
        mech_inverse_hdual(d->m, &d->ph, d->q_h, d->qd_h, d->qdd_h, 0, d->fr_h, d->tau_h);
    }
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void check(int status, spt_data *d)
{
    if (status) {
        fprintf(stderr, "bench: %s\n", spt_data_error(d));
        exit(1);
    }
}

int main(int argc, char **argv)
{
    if (argc >= 5 && strcmp(argv[1], "residual") == 0) {
        spt_model *m = chain(atoi(argv[3]));
        spt_data *d = spt_data_create(m);
        spt_set_omega(d, 2.0);
        for (int i = 0; i < spt_nfree(m); i++)
            spt_q(d)[i] = 0.1 + 0.01 * i;
        data_prepare(d);
        long count = atol(argv[4]);
        if (strcmp(argv[2], "real") == 0)
            bench_residual_real(d, count);
        else if (strcmp(argv[2], "dual") == 0)
            bench_residual_dual(d, count);
        else
            bench_residual_hdual(d, count);
        spt_data_free(d);
        spt_model_free(m);
        return 0;
    }
    if (argc >= 3 && strcmp(argv[1], "point") == 0) {
        int N = atoi(argv[2]);
        spt_model *m = chain(N);
        spt_data *d = spt_data_create(m);
        int iL = spt_param_index(m, "L");
        int n = spt_nfree(m);
        double *dw = malloc((size_t)n * sizeof *dw);
        double W = 3.0;
        spt_set_omega(d, W);
        check(spt_equilibrium(d, NULL), d);
        /* warm-started points: a small speed step from the previous solution */
        long reps = 0;
        double t0 = now(), t_point = 0, t_sens = 0;
        while (now() - t0 < 0.5 || reps < 3) {
            spt_set_omega(d, W + (reps % 2 ? 1e-3 : 0));
            double a = now();
            check(spt_equilibrium(d, NULL), d);
            double b = now();
            check(spt_sensitivity(d, 1, &iL, NULL, NULL, dw), d);
            double c = now();
            t_point += b - a;
            t_sens += c - b;
            reps++;
        }
        printf("%d %d %.6g %.6g %.6g %d\n", N, n, t_point / reps, t_sens / reps,
               (t_point + t_sens) / reps, spt_iterations(d));
        free(dw);
        spt_data_free(d);
        spt_model_free(m);
        return 0;
    }
    fprintf(stderr, "usage: bench_spintol residual real|dual|hdual N COUNT | point N\n");
    return 1;
}
