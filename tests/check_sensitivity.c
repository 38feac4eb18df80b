/* Sensitivities (paper Eqs. 17-19, DESIGN Sec. 5): every AD derivative of the core
 * against central finite differences, through the public API only, on the non-planar
 * 3-D mechanism of tests/fixtures.c: ∂M̂/∂q_R and ∂K̂/∂q_R, the partials in the
 * parameters, the totals through the moving equilibrium, a step-size study, the
 * production dλ/db against the matrices, the unstable branch; repeated eigenvalues (two
 * identical pendulums), a singular K̂ where the equilibrium must move, and every error
 * of these calls. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fdiff.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

#define N FX_MODEL3D_NFREE
#define NN (N * N)
#define NNN (N * N * N)

static int param(const spt_model *m, const char *name)
{
    int i = spt_param_index(m, name);
    ck_assert_msg(i > 0, "no parameter '%s'", name);
    return i;
}

/* A parameter's finite-difference step: h relative to its value (Omega included). */
static double step_of(double value, double h)
{
    return h * fmax(fabs(value), 0.1);
}

/* The equilibrium of w with parameter p = value, Newton from ref's equilibrium (so the
 * same branch is followed). */
static void resolve(spt_data *w, const spt_data *ref, int p, double value)
{
    ck_assert_int_eq(spt_data_copy_state(w, ref), SPT_OK);
    ck_assert_int_eq(spt_set_param(w, p, value), SPT_OK);
    int status = spt_equilibrium(w, NULL);
    ck_assert_msg(status == SPT_OK, "re-solve at %s = %.17g: %s",
                  spt_param_name(spt_data_model(w), p), value, spt_data_error(w));
}

/* Print step-study curves when SPT_TEST_VERBOSE is set (the report's tables). */
static int verbose(void)
{
    const char *v = getenv("SPT_TEST_VERBOSE");
    return v && *v && strcmp(v, "0") != 0;
}

/* ------------------------------------------ 1. ∂M̂/∂q_R and ∂K̂/∂q_R ---- */

/* ∂M̂/∂q_R (n x n x n) against central differences of M̂. */
START_TEST(partial_M_q_vs_fd)
{
    spt_model *m = fx_model3d(NULL);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
    double T[NNN], Tfd[NNN];
    memcpy(spt_q(d), fx_model3d_q, sizeof fx_model3d_q);
    ck_assert_int_eq(spt_partial_M_q(d, T), SPT_OK);
    fd_matrix_in_q(d, fx_model3d_q, TU_FD_STEP, FD_MASS, Tfd);
    ck_assert_array_rel("dM/dq vs FD", T, Tfd, NNN, TU_FD_TOL);
    ck_assert_double_gt(tu_max_abs(T, NNN), 1e-3);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ∂K̂/∂q_R against central differences of K̂; also symmetric in its first two indices
 * (K̂ is) and in the last two (second derivatives of F commute). */
START_TEST(partial_K_q_vs_fd)
{
    spt_model *m = fx_model3d(NULL);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
    double T[NNN], Tfd[NNN];
    memcpy(spt_q(d), fx_model3d_q, sizeof fx_model3d_q);
    ck_assert_int_eq(spt_partial_K_q(d, T), SPT_OK);
    fd_matrix_in_q(d, fx_model3d_q, TU_FD_STEP, FD_STIFFNESS, Tfd);
    ck_assert_array_rel("dK/dq vs FD", T, Tfd, NNN, TU_FD_TOL);
    double scale = tu_max_abs(T, NNN);
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++)
            for (int k = 0; k < N; k++) {
                double t = T[i + N * j + NN * k];
                ck_assert_double_le(fabs(t - T[j + N * i + NN * k]), 1e-12 * scale);
                ck_assert_double_le(fabs(t - T[i + N * k + NN * j]), 1e-12 * scale);
            }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------- 2. partials in the parameters ---- */

static const char *const PARAMS3D[] = {"Omega", "L1", "mB", "k2", "a", "kp"};

#define NPARAMS3D 6

/* ∂F/∂b, ∂K̂/∂b, ∂M̂/∂b at fixed q against central differences in b. */
START_TEST(partials_in_parameters_vs_fd)
{
    spt_model *m = fx_model3d(NULL);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
    for (int t = 0; t < NPARAMS3D; t++) {
        int p = spt_param_index(m, PARAMS3D[t]);
        ck_assert_int_ge(p, 0);
        double b = spt_get_param(d, p), h = step_of(b, TU_FD_STEP);
        double dF[N], dK[NN], dM[NN], Fp[N], Fm[N], Kp[NN], Km[NN], Mp[NN], Mm[NN];
        double dFfd[N], dKfd[NN], dMfd[NN];
        memcpy(spt_q(d), fx_model3d_q, sizeof fx_model3d_q);
        ck_assert_int_eq(spt_partial_F(d, p, dF), SPT_OK);
        ck_assert_int_eq(spt_partial_K(d, p, dK), SPT_OK);
        ck_assert_int_eq(spt_partial_M(d, p, dM), SPT_OK);
        ck_assert_int_eq(spt_set_param(d, p, b + h), SPT_OK);
        ck_assert_int_eq(spt_residual(d, fx_model3d_q, Fp), SPT_OK);
        fx_stiffness_at(d, fx_model3d_q, Kp);
        fx_mass_at(d, fx_model3d_q, Mp);
        ck_assert_int_eq(spt_set_param(d, p, b - h), SPT_OK);
        ck_assert_int_eq(spt_residual(d, fx_model3d_q, Fm), SPT_OK);
        fx_stiffness_at(d, fx_model3d_q, Km);
        fx_mass_at(d, fx_model3d_q, Mm);
        ck_assert_int_eq(spt_set_param(d, p, b), SPT_OK);
        for (int i = 0; i < N; i++)
            dFfd[i] = (Fp[i] - Fm[i]) / (2 * h);
        for (int i = 0; i < NN; i++) {
            dKfd[i] = (Kp[i] - Km[i]) / (2 * h);
            dMfd[i] = (Mp[i] - Mm[i]) / (2 * h);
        }
        char what[64];
        snprintf(what, sizeof what, "dF/d%s", PARAMS3D[t]);
        ck_assert_array_rel(what, dF, dFfd, N, TU_FD_TOL);
        snprintf(what, sizeof what, "dK/d%s", PARAMS3D[t]);
        ck_assert_array_rel(what, dK, dKfd, NN, TU_FD_TOL);
        snprintf(what, sizeof what, "dM/d%s", PARAMS3D[t]);
        ck_assert_array_rel(what, dM, dMfd, NN, TU_FD_TOL);
        /* every parameter moves F; the mass ones move M, the springs do not */
        ck_assert_double_gt(tu_max_abs(dF, N), 1e-6);
        if (strcmp(PARAMS3D[t], "k2") == 0 || strcmp(PARAMS3D[t], "kp") == 0 ||
            strcmp(PARAMS3D[t], "Omega") == 0)
            ck_assert_double_eq(tu_max_abs(dM, NN), 0);
        else
            ck_assert_double_gt(tu_max_abs(dM, NN), 1e-6);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A model whose joint axis, joint-frame turn and position each depend on their own
 * parameter (tilt, turn, off): seeding one of them leaves the others' geometry
 * constant, which the mechanics' mixed products take as such. */
static const char MODEL_AXIS_PARAMS[] =
    "parameters: {m: 1.237, L: 0.731, tilt: 0.213, turn: 0.37, off: 0.087, k: 7.913}\n"
    "bodies:\n" FX_YAML_SHAFT
    "  - name: arm\n"
    "    joint: {name: a, parent: shaft, at: [off, 0, 0], axis: [tilt, 1, 0.2], stiffness: k}\n"
    "    rod: {mass: m, length: L, direction: [0.1, 0, -1]}\n"
    "  - name: tip\n"
    "    joint: {name: b, parent: arm, at: [0, 0.05, -L], rotation: {axis: [1, 0.3, 0], angle: turn},\n"
    "            axis: [0, 1, 0], stiffness: k}\n"
    "    rod: {mass: m, length: L, direction: [0, 0.2, -1]}\n";

/* ∂F/∂b (dual passes, b seeded) and ∂K̂/∂b (hyper-dual passes) for parameters in a joint
 * axis, a joint-frame rotation and a joint position, against central differences. */
START_TEST(partials_in_axis_and_frame_vs_fd)
{
    static const char *const names[] = {"tilt", "turn", "off", "L"};
    spt_model *m = fx_load_text(MODEL_AXIS_PARAMS);
    spt_data *d = fx_data_at(m, 2.385);
    ck_assert_int_eq(spt_nfree(m), 2);
    const double q[2] = {0.291, -0.387};
    for (int t = 0; t < 4; t++) {
        int p = param(m, names[t]);
        double b = spt_get_param(d, p), h = step_of(b, TU_FD_STEP);
        double dF[2], dK[4], Fp[2], Fm[2], Kp[4], Km[4], dFfd[2], dKfd[4];
        memcpy(spt_q(d), q, sizeof q);
        ck_assert_int_eq(spt_partial_F(d, p, dF), SPT_OK);
        ck_assert_int_eq(spt_partial_K(d, p, dK), SPT_OK);
        ck_assert_int_eq(spt_set_param(d, p, b + h), SPT_OK);
        ck_assert_int_eq(spt_residual(d, q, Fp), SPT_OK);
        fx_stiffness_at(d, q, Kp);
        ck_assert_int_eq(spt_set_param(d, p, b - h), SPT_OK);
        ck_assert_int_eq(spt_residual(d, q, Fm), SPT_OK);
        fx_stiffness_at(d, q, Km);
        ck_assert_int_eq(spt_set_param(d, p, b), SPT_OK);
        for (int i = 0; i < 2; i++)
            dFfd[i] = (Fp[i] - Fm[i]) / (2 * h);
        for (int i = 0; i < 4; i++)
            dKfd[i] = (Kp[i] - Km[i]) / (2 * h);
        char what[64];
        snprintf(what, sizeof what, "dF/d%s", names[t]);
        ck_assert_array_rel(what, dF, dFfd, 2, TU_FD_TOL);
        snprintf(what, sizeof what, "dK/d%s", names[t]);
        ck_assert_array_rel(what, dK, dKfd, 4, TU_FD_TOL);
        ck_assert_double_gt(tu_max_abs(dF, 2), 1e-3);
        ck_assert_double_gt(tu_max_abs(dK, 4), 1e-3);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* -------------------------------------- 3. totals at an equilibrium ---- */

/* dq* / db, dK̂/db, dM̂/db (spt_total_K/M with dq given and computed), dλ/db and dω/db
 * against central differences of re-solved equilibria, three parameters at a time. */
static void check_totals(const char *const *names, int nvar)
{
    spt_model *m = fx_model3d(NULL);
    spt_data *d = fx_equilibrium_at(m, FX_MODEL3D_OMEGA), *w = spt_data_create(m);
    ck_assert_ptr_nonnull(w);
    int params[3];
    for (int i = 0; i < nvar; i++)
        params[i] = spt_param_index(m, names[i]);
    double dq[N * 3], dl[N * 3], dw[N * 3];
    ck_assert_int_eq(spt_sensitivity(d, nvar, params, dq, dl, dw), SPT_OK);
    /* the same with only some outputs */
    double dl_only[N * 3];
    ck_assert_int_eq(spt_sensitivity(d, nvar, params, NULL, dl_only, NULL), SPT_OK);
    ck_assert_array_rel("dlambda alone", dl_only, dl, N * nvar, 0);
    for (int i = 0; i < nvar; i++) {
        int p = params[i];
        double b = spt_get_param(d, p), h = step_of(b, TU_FD_STEP);
        double dK[NN], dK2[NN], dM[NN], dM2[NN];
        ck_assert_int_eq(spt_total_K(d, p, &dq[N * i], dK), SPT_OK);
        ck_assert_int_eq(spt_total_K(d, p, NULL, dK2), SPT_OK);
        ck_assert_int_eq(spt_total_M(d, p, &dq[N * i], dM), SPT_OK);
        ck_assert_int_eq(spt_total_M(d, p, NULL, dM2), SPT_OK);
        ck_assert_array_rel("total K: dq given vs computed", dK2, dK, NN, 1e-12);
        ck_assert_array_rel("total M: dq given vs computed", dM2, dM, NN, 1e-12);

        double qp[N], qm[N], Kp[NN], Km[NN], Mp[NN], Mm[NN], lp[N], lm[N], wp[N], wm[N];
        resolve(w, d, p, b + h);
        memcpy(qp, spt_q(w), sizeof qp);
        memcpy(Kp, spt_stiffness_matrix(w), sizeof Kp);
        memcpy(Mp, spt_mass_matrix(w), sizeof Mp);
        memcpy(lp, spt_lambda(w), sizeof lp);
        memcpy(wp, spt_omega_n(w), sizeof wp);
        resolve(w, d, p, b - h);
        memcpy(qm, spt_q(w), sizeof qm);
        memcpy(Km, spt_stiffness_matrix(w), sizeof Km);
        memcpy(Mm, spt_mass_matrix(w), sizeof Mm);
        memcpy(lm, spt_lambda(w), sizeof lm);
        memcpy(wm, spt_omega_n(w), sizeof wm);
        double fq[N], fK[NN], fM[NN], fl[N], fw[N];
        for (int k = 0; k < N; k++) {
            fq[k] = (qp[k] - qm[k]) / (2 * h);
            fl[k] = (lp[k] - lm[k]) / (2 * h);
            fw[k] = (wp[k] - wm[k]) / (2 * h);
        }
        for (int k = 0; k < NN; k++) {
            fK[k] = (Kp[k] - Km[k]) / (2 * h);
            fM[k] = (Mp[k] - Mm[k]) / (2 * h);
        }
        char what[64];
        snprintf(what, sizeof what, "dq*/d%s", names[i]);
        ck_assert_array_rel(what, &dq[N * i], fq, N, TU_FD_TOL);
        snprintf(what, sizeof what, "total dK/d%s", names[i]);
        ck_assert_array_rel(what, dK, fK, NN, TU_FD_TOL);
        snprintf(what, sizeof what, "total dM/d%s", names[i]);
        ck_assert_array_rel(what, dM, fM, NN, TU_FD_TOL);
        for (int j = 0; j < N; j++) {
            /* per mode (each λ_j has its own scale), but not below 1e-2 of the largest
             * mode's: the FD of a derivative that is nearly 0 is all round-off */
            double sl = fmax(fabs(fl[j]), 1e-2 * tu_max_abs(fl, N));
            double sw = fmax(fabs(fw[j]), 1e-2 * tu_max_abs(fw, N));
            ck_assert_msg(fabs(dl[j + N * i] - fl[j]) <= TU_FD_TOL * sl,
                          "dlambda_%d/d%s = %.12g, FD %.12g", j, names[i], dl[j + N * i], fl[j]);
            ck_assert_msg(fabs(dw[j + N * i] - fw[j]) <= TU_FD_TOL * sw,
                          "domega_%d/d%s = %.12g, FD %.12g", j, names[i], dw[j + N * i], fw[j]);
            ck_assert_double_rel(dw[j + N * i],
                                 dl[j + N * i] / (2 * spt_omega_n(d)[j]), 1e-14);
        }
        /* the equilibrium really moves with b: the totals differ from the partials */
        double pK[NN];
        ck_assert_int_eq(spt_partial_K(d, p, pK), SPT_OK);
        ck_assert_double_gt(tu_max_abs(&dq[N * i], N), 1e-4);
        ck_assert_double_gt(tu_max_rel_err(pK, dK, NN), 1e-4);
    }
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}

START_TEST(totals_geometry_vs_fd)
{
    const char *const names[] = {"L1", "mB", "a"};
    check_totals(names, 3);
}
END_TEST

START_TEST(totals_springs_and_speed_vs_fd)
{
    const char *const names[] = {"k2", "kp", "Omega"};
    check_totals(names, 3);
}
END_TEST

/* ----------------------- 4. production dλ/db against the matrices ---- */

/* spt_sensitivity forms φᵀ(dK̂/db - λ dM̂/db)φ from hyper-dual passes along φ; here the
 * matrices from spt_total_K / spt_total_M and the modes give the same numbers. */
START_TEST(dlambda_matches_matrix_form)
{
    spt_model *m = fx_model3d(NULL);
    spt_data *d = fx_equilibrium_at(m, FX_MODEL3D_OMEGA);
    const char *const names[] = {"Omega", "L1", "mB", "k2", "a", "kp"};
    int params[NPARAMS3D];
    for (int i = 0; i < NPARAMS3D; i++)
        params[i] = spt_param_index(m, names[i]);
    double dq[N * NPARAMS3D], dl[N * NPARAMS3D];
    ck_assert_int_eq(spt_sensitivity(d, NPARAMS3D, params, dq, dl, NULL), SPT_OK);
    const double *phi = spt_modes(d), *lambda = spt_lambda(d), *M = spt_mass_matrix(d);
    /* the modes are M-orthonormal */
    for (int a = 0; a < N; a++)
        for (int b = 0; b < N; b++) {
            double s = 0;
            for (int i = 0; i < N; i++)
                for (int k = 0; k < N; k++)
                    s += phi[i + N * a] * M[i + N * k] * phi[k + N * b];
            ck_assert_double_le(fabs(s - (a == b)), 1e-13);
        }
    for (int v = 0; v < NPARAMS3D; v++) {
        double dK[NN], dM[NN];
        ck_assert_int_eq(spt_total_K(d, params[v], &dq[N * v], dK), SPT_OK);
        ck_assert_int_eq(spt_total_M(d, params[v], &dq[N * v], dM), SPT_OK);
        for (int j = 0; j < N; j++) {
            const double *p = &phi[N * j];
            double s = 0;
            for (int i = 0; i < N; i++)
                for (int k = 0; k < N; k++)
                    s += p[i] * (dK[i + N * k] - lambda[j] * dM[i + N * k]) * p[k];
            ck_assert_msg(tu_rel_err(dl[j + N * v], s) <= 1e-11,
                          "dlambda_%d/d%s: production %.17g, matrix form %.17g", j, names[v],
                          dl[j + N * v], s);
        }
    }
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
    ck_assert_double_rel(dl, -1.5 * FX_G, 1e-10); /* dλ/dL = -3g/(2L²) */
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

/* ------------------------------------------------ 5. step-size study ---- */

#define NSTEP 9 /* h = 1e-1 ... 1e-9 */

#define MAXOUT 64

/* A finite-difference estimate of nout values with step h. */
typedef void (*fd_eval)(void *ctx, double h, double *out);

/* The error curve err[s] = normwise rel error of the FD at h = 10^-(s+1) against the
 * AD values, and its shape: in the truncation regime the error falls as h² (two
 * consecutive ratios err(h)/err(h/10) in [30, 300]), it reaches <= 1e-6 at the best
 * step, then round-off makes it rise again (the last error is >= 10x the best). */
static void step_study(const char *what, fd_eval f, void *ctx, const double *exact, int nout,
                       double err[NSTEP])
{
    double out[MAXOUT];
    ck_assert_int_le(nout, MAXOUT);
    double h = 1e-1;
    int best = 0;
    for (int s = 0; s < NSTEP; s++, h /= 10) {
        f(ctx, h, out);
        err[s] = tu_max_rel_err(out, exact, (size_t)nout);
        if (err[s] < err[best])
            best = s;
    }
    if (verbose()) {
        printf("step study %s\n%8s %12s %10s\n", what, "h", "rel err", "ratio");
        h = 1e-1;
        for (int s = 0; s < NSTEP; s++, h /= 10)
            printf("%8.0e %12.3e %10.3g\n", h, err[s], s ? err[s - 1] / err[s] : NAN);
    }
    ck_assert_msg(err[best] <= 1e-6, "%s: best FD error %.3g > 1e-6", what, err[best]);
    int quadratic = 0;
    for (int s = 0; s + 2 <= best; s++) {
        double r1 = err[s] / err[s + 1], r2 = err[s + 1] / err[s + 2];
        if (r1 >= 30 && r1 <= 300 && r2 >= 30 && r2 <= 300)
            quadratic = 1;
    }
    ck_assert_msg(quadratic, "%s: no h^2 regime (two ratios in [30, 300]) before the best "
                             "step 1e-%d", what, best + 1);
    ck_assert_msg(best < NSTEP - 1 && err[NSTEP - 1] >= 10 * err[best],
                  "%s: no round-off regime (err(1e-9) = %.3g, best %.3g)", what,
                  err[NSTEP - 1], err[best]);
}

typedef struct {
    spt_data *d, *w;
    int p;
} lambda_ctx;

/* Central FD of the eigenvalues through re-solved equilibria, step h relative. */
static void fd_lambda(void *vctx, double h, double *out)
{
    lambda_ctx *c = vctx;
    double b = spt_get_param(c->d, c->p), hb = step_of(b, h), lp[N];
    resolve(c->w, c->d, c->p, b + hb);
    memcpy(lp, spt_lambda(c->w), sizeof lp);
    resolve(c->w, c->d, c->p, b - hb);
    for (int j = 0; j < N; j++)
        out[j] = (lp[j] - spt_lambda(c->w)[j]) / (2 * hb);
}

typedef struct {
    spt_data *d;
    const double *q;
} kq_ctx;

/* Central FD of K̂ in each coordinate (the tensor ∂K̂/∂q_R), step h absolute. */
static void fd_K_q(void *vctx, double h, double *out)
{
    kq_ctx *c = vctx;
    fd_matrix_in_q(c->d, c->q, h, FD_STIFFNESS, out);
}

START_TEST(step_study_dlambda)
{
    spt_model *m = fx_model3d(NULL);
    spt_data *d = fx_equilibrium_at(m, FX_MODEL3D_OMEGA), *w = spt_data_create(m);
    ck_assert_ptr_nonnull(w);
    const char *const names[] = {"L1", "k2"};
    for (int t = 0; t < 2; t++) {
        int p = param(m, names[t]);
        double dl[N], err[NSTEP];
        ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, dl, NULL), SPT_OK);
        lambda_ctx c = {d, w, p};
        char what[32];
        snprintf(what, sizeof what, "dlambda/d%s", names[t]);
        step_study(what, fd_lambda, &c, dl, N, err);
    }
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(step_study_dK_dq)
{
    spt_model *m = fx_model3d(NULL);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
    double T[NNN], err[NSTEP];
    memcpy(spt_q(d), fx_model3d_q, sizeof fx_model3d_q);
    ck_assert_int_eq(spt_partial_K_q(d, T), SPT_OK);
    kq_ctx c = {d, fx_model3d_q};
    step_study("dK/dq", fd_K_q, &c, T, NNN, err);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------ 6. repeated eigenvalues ---- */

/* Two identical rods (mass m, lengths La and Lb, or one shared L) hinged at [±r, 0, 0]
 * on the spinning shaft, each about y (perpendicular to its radial offset: both swing
 * radially).  They are mirror images under the half turn about z: λ₁ = λ₂.  Below
 * their critical speed the offset r only tilts them outwards a little. */
#define TWIN_OMEGA 2.1

#define TWIN_L 0.813

static spt_model *twin_pendulums(int shared, int only_a)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr mass = spt_param(m, "m", 1.373);
    ck_assert_int_ge(spt_param(m, "r", 0.157), 0);
    spt_expr La, Lb;
    if (shared) {
        La = Lb = spt_param(m, "L", TWIN_L);
    } else {
        La = spt_param(m, "La", TWIN_L);
        Lb = spt_param(m, "Lb", TWIN_L);
    }
    ck_assert_int_ge(La, 0);
    ck_assert_int_ge(Lb, 0);
    int shaft = fx_shaft(m);
    for (int side = 0; side < (only_a ? 1 : 2); side++) {
        spt_joint j;
        fx_hinge(&j, side == 0 ? "theta_a" : "theta_b", shaft);
        j.at[0] = fx_expr(m, side == 0 ? "r" : "-r");
        int bar = spt_body_add(m, side == 0 ? "bar_a" : "bar_b", &j);
        ck_assert_int_gt(bar, 0);
        fx_hanging_rod(m, bar, mass, side == 0 ? La : Lb);
    }
    fx_finalize(m);
    return m;
}

/* dλ/dL of one pendulum alone (the same pendulum a). */
static double single_dlambda_dL(void)
{
    spt_model *m = twin_pendulums(0, 1);
    spt_data *d = fx_data_at(m, TWIN_OMEGA);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    int p = param(m, "La");
    double dl;
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, &dl, NULL), SPT_OK);
    spt_data_free(d);
    spt_model_free(m);
    return dl;
}

START_TEST(repeated_eigenvalue_own_length)
{
    double s = single_dlambda_dL();
    ck_assert_double_gt(fabs(s), 1e-3);
    spt_model *m = twin_pendulums(0, 0);
    spt_data *d = fx_data_at(m, TWIN_OMEGA), *w = spt_data_create(m);
    ck_assert_ptr_nonnull(w);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    const double *lambda = spt_lambda(d);
    double l0[2] = {lambda[0], lambda[1]};
    ck_assert_double_gt(l0[0], 0);
    ck_assert_double_rel(l0[1], l0[0], 1e-10);
    /* the two pendulums lean outwards, in mirror image */
    double q0 = spt_q(d)[0], q1 = spt_q(d)[1];
    ck_assert_double_gt(fabs(q0), 1e-3);
    ck_assert_double_rel(q1, -q0, 1e-10);

    /* each pendulum's own length: the modes of the cluster are any basis of it, so the
     * production path must not take them one by one */
    const char *const names[] = {"La", "Lb"};
    for (int t = 0; t < 2; t++) {
        int p = param(m, names[t]);
        double dl[2], dq[2];
        ck_assert_int_eq(spt_sensitivity(d, 1, &p, dq, dl, NULL), SPT_OK);
        /* the cluster's derivatives, ascending: {s, 0} sorted */
        double lo = fmin(s, 0), hi = fmax(s, 0);
        ck_assert_msg(fabs(dl[0] - lo) <= 1e-9 * fabs(s) && fabs(dl[1] - hi) <= 1e-9 * fabs(s),
                      "cluster dlambda/d%s = {%.15g, %.15g}, want {%.15g, %.15g}", names[t],
                      dl[0], dl[1], lo, hi);
        /* only the pendulum whose length changes moves */
        ck_assert_double_le(fabs(dq[1 - t]), 1e-12 * fabs(dq[t]));

        /* one-sided FDs of the sorted eigenvalues: from +h the ascending assignment,
         * from -h the other one (the kink of sorting). */
        double b = spt_get_param(d, p), h = 1e-7 * b, fp[2], fm[2];
        resolve(w, d, p, b + h);
        for (int j = 0; j < 2; j++)
            fp[j] = (spt_lambda(w)[j] - l0[j]) / h;
        resolve(w, d, p, b - h);
        for (int j = 0; j < 2; j++)
            fm[j] = (l0[j] - spt_lambda(w)[j]) / h;
        for (int j = 0; j < 2; j++) {
            ck_assert_msg(fabs(fp[j] - dl[j]) <= 1e-5 * fabs(s),
                          "d%s: forward FD %d: %.12g vs %.12g", names[t], j, fp[j], dl[j]);
            ck_assert_msg(fabs(fm[j] - dl[1 - j]) <= 1e-5 * fabs(s),
                          "d%s: backward FD %d: %.12g vs %.12g", names[t], j, fm[j], dl[1 - j]);
        }
    }
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(repeated_eigenvalue_shared_length)
{
    double s = single_dlambda_dL();
    spt_model *m = twin_pendulums(1, 0);
    spt_data *d = fx_data_at(m, TWIN_OMEGA), *w = spt_data_create(m);
    ck_assert_ptr_nonnull(w);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_double_rel(spt_lambda(d)[1], spt_lambda(d)[0], 1e-10);
    int p = param(m, "L");
    double dl[2];
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, dl, NULL), SPT_OK);
    ck_assert_double_rel(dl[0], s, 1e-9);
    ck_assert_double_rel(dl[1], s, 1e-9);
    double b = spt_get_param(d, p), h = step_of(b, TU_FD_STEP), lp[2];
    resolve(w, d, p, b + h);
    memcpy(lp, spt_lambda(w), sizeof lp);
    resolve(w, d, p, b - h);
    for (int j = 0; j < 2; j++)
        ck_assert_double_rel((lp[j] - spt_lambda(w)[j]) / (2 * h), dl[j], TU_FD_TOL);
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* spt_mode_repeated flags both modes of the twins' cluster, no mode of a lone pendulum,
 * and nothing for a mode that does not exist or before a linearization. */
START_TEST(mode_repeated_flags_the_cluster)
{
    spt_model *m = twin_pendulums(0, 0);
    spt_data *d = fx_data_at(m, TWIN_OMEGA);
    ck_assert_int_eq(spt_mode_repeated(d, 1), 0); /* not linearized yet */
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_mode_repeated(d, 1), 1);
    ck_assert_int_eq(spt_mode_repeated(d, 2), 1);
    const int bad[] = {0, 3, -1};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++)
        ck_assert_int_eq(spt_mode_repeated(d, bad[i]), 0);
    ck_assert_int_eq(spt_mode_repeated(NULL, 1), 0);
    spt_data_free(d);
    spt_model_free(m);

    m = fx_paper_pendulum(2);
    d = fx_equilibrium_at(m, 1.3);
    ck_assert_int_eq(spt_mode_repeated(d, 1), 0);
    ck_assert_int_eq(spt_mode_repeated(d, 2), 0);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------ 7. singular K̂ ---- */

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
    fx_hanging_rod(m, b, mass, L);
    if (second) {
        fx_hinge(&j, "stiff", s);
        j.at[0] = spt_const(m, -0.2);
        j.axis[0] = SPT_ONE, j.axis[1] = SPT_ZERO; /* tangential: no centrifugal torque */
        j.stiffness = spt_const(m, 50);
        int c = spt_body_add(m, "bar2", &j);
        fx_hanging_rod(m, c, mass, L);
    }
    fx_finalize(m);
    return m;
}

static void check_singular(int second)
{
    spt_model *m = offset_pendulum(second);
    spt_data *d = fx_data_at(m, sqrt(1.5 * FX_G)); /* Ω_c = √(3g/2L) */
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

/* ------------------------------------------------------------ errors ---- */

/* No workspace, no output, a parameter index out of range, and sensitivities without a
 * linearization of the current state: before any solve, after a parameter change, after
 * a copy of the state. */
START_TEST(sensitivity_errors)
{
    spt_model *m = fx_pendulum(2.385, 0.731);
    spt_data *d = fx_data_at(m, 2.1);
    int np = spt_nparam(m);
    double T[1];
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

    /* indices past the end (negative ones: partials_negative_index) */
    const int bad_index[] = {-1, np, 1000};
    for (size_t i = 0; i < sizeof bad_index / sizeof *bad_index; i++) {
        int b = bad_index[i];
        if (b < 0)
            continue;
        char num[16];
        snprintf(num, sizeof num, "%d", b);
        ck_assert_int_eq(spt_partial_F(d, b, T), SPT_EINVAL);
        ck_assert_message(spt_data_error(d), num);
        ck_assert_int_eq(spt_partial_K(d, b, T), SPT_EINVAL);
        ck_assert_int_eq(spt_partial_M(d, b, T), SPT_EINVAL);
        ck_assert_int_eq(spt_total_K(d, b, NULL, T), SPT_EINVAL);
        ck_assert_int_eq(spt_total_M(d, b, NULL, T), SPT_EINVAL);
    }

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
    ck_assert_message(spt_data_error(d), "spt_equilibrium");
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_data_copy_state(d, d), SPT_OK);
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, &dl, NULL), SPT_EINVAL);
    spt_data_free(d);
    spt_model_free(m);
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

Suite *sensitivity_suite(void)
{
    Suite *s = suite_create("sensitivity");
    TCase *tc = tcase_create("partials");
    tcase_add_test(tc, partial_M_q_vs_fd);
    tcase_add_test(tc, partial_K_q_vs_fd);
    tcase_add_test(tc, partials_in_parameters_vs_fd);
    tcase_add_test(tc, partials_in_axis_and_frame_vs_fd);
    suite_add_tcase(s, tc);

    tc = tcase_create("totals");
    tcase_add_test(tc, totals_geometry_vs_fd);
    tcase_add_test(tc, totals_springs_and_speed_vs_fd);
    tcase_add_test(tc, dlambda_matches_matrix_form);
    tcase_add_test(tc, pendulum_unstable_domega_sign);
    suite_add_tcase(s, tc);

    tc = tcase_create("step_study");
    tcase_add_test(tc, step_study_dlambda);
    tcase_add_test(tc, step_study_dK_dq);
    suite_add_tcase(s, tc);

    tc = tcase_create("repeated");
    tcase_add_test(tc, repeated_eigenvalue_own_length);
    tcase_add_test(tc, repeated_eigenvalue_shared_length);
    tcase_add_test(tc, mode_repeated_flags_the_cluster);
    suite_add_tcase(s, tc);

    tc = tcase_create("singular");
    tcase_add_test(tc, singular_stiffness);
    tcase_add_test(tc, singular_stiffness_one_dof);
    suite_add_tcase(s, tc);

    tc = tcase_create("sensitivity_errors");
    tcase_add_test(tc, sensitivity_errors);
    tcase_add_test(tc, partials_negative_index);
    tcase_add_test(tc, reading_q_keeps_the_linearization);
    suite_add_tcase(s, tc);
    return s;
}
