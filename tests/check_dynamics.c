/* Every AD derivative of the core against central finite differences, through the
 * public API only, on a non-planar 3-D mechanism (tests/models.c): K̂ = ∂F/∂q_R, M̂ and
 * ∂M̂/∂q_R, Ĉ (skew gyroscopic part, damping, and the Christoffel form from the whole
 * tree's mass matrix), the partials in the parameters, the totals through the moving
 * equilibrium, a step-size study, the production dλ/db against the matrices, and a
 * repeated eigenvalue (two identical pendulums). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

#define N FX_MODEL3D_NFREE
#define NN (N * N)
#define NNN (N * N * N)
#define MAXN 4

#define H_FD TU_FD_STEP
#define FD_TOL TU_FD_TOL
#define Q_ARB fx_model3d_q

/* ------------------------------------------------------------ helpers ---- */

static spt_model *model3d(double damping)
{
    fx_model3d_options o = {.shaft_free = 0, .damping = damping};
    return fx_model3d(&o);
}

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

/* Cholesky succeeds: A (n x n) is positive definite. */
static int positive_definite(const double *A, int n)
{
    double L[MAXN * MAXN] = {0};
    for (int j = 0; j < n; j++) {
        double s = A[j + n * j];
        for (int k = 0; k < j; k++)
            s -= L[j + n * k] * L[j + n * k];
        if (!(s > 0))
            return 0;
        L[j + n * j] = sqrt(s);
        for (int i = j + 1; i < n; i++) {
            double t = A[i + n * j];
            for (int k = 0; k < j; k++)
                t -= L[i + n * k] * L[j + n * k];
            L[i + n * j] = t / L[j + n * j];
        }
    }
    return 1;
}

/* Print step-study curves when SPT_TEST_VERBOSE is set (the report's tables). */
static int verbose(void)
{
    const char *v = getenv("SPT_TEST_VERBOSE");
    return v && *v && strcmp(v, "0") != 0;
}

/* ------------------------------------------------- 1. K̂ = ∂F/∂q_R ---- */

/* K̂ against central differences of the residual, column by column, at two
 * configurations that are not equilibria and at two speeds. */
START_TEST(stiffness_vs_residual)
{
    spt_model *m = model3d(0);
    const double omegas[] = {FX_MODEL3D_OMEGA, 0.731};
    const double qs[2][N] = {{0.387, -0.291, 0.0731}, {-0.613, 0.842, -0.0519}};
    for (int s = 0; s < 2; s++)
        for (int c = 0; c < 2; c++) {
            spt_data *d = fx_data_at(m, omegas[s]);
            double K[NN], Kfd[NN], q[N], Fp[N], Fm[N];
            fx_stiffness_at(d, qs[c], K);
            for (int k = 0; k < N; k++) {
                memcpy(q, qs[c], sizeof q);
                q[k] = qs[c][k] + H_FD;
                ck_assert_int_eq(spt_residual(d, q, Fp), SPT_OK);
                q[k] = qs[c][k] - H_FD;
                ck_assert_int_eq(spt_residual(d, q, Fm), SPT_OK);
                for (int i = 0; i < N; i++)
                    Kfd[i + N * k] = (Fp[i] - Fm[i]) / (2 * H_FD);
            }
            ck_assert_array_rel("K vs FD of F", K, Kfd, NN, FD_TOL);
            /* the fixture is not degenerate: off-diagonal coupling everywhere */
            for (int i = 0; i < NN; i++)
                ck_assert_double_gt(fabs(K[i]), 1e-3 * tu_max_abs(K, NN));
            spt_data_free(d);
        }
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------------ 2. M̂ ---- */

START_TEST(mass_symmetric_positive_definite)
{
    spt_model *m = model3d(0);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
    const double qs[3][N] = {{0.387, -0.291, 0.0731}, {-2.613, 1.842, -0.219}, {0, 0, 0}};
    for (int c = 0; c < 3; c++) {
        double M[NN], Mt[NN];
        fx_mass_at(d, qs[c], M);
        for (int i = 0; i < N; i++)
            for (int j = 0; j < N; j++)
                Mt[i + N * j] = M[j + N * i];
        ck_assert_array_rel("M symmetric", M, Mt, NN, 1e-13);
        ck_assert_msg(positive_definite(M, N), "M not positive definite at q %d", c);
        /* coupled: the chain is not decoupled by the fixture */
        ck_assert_double_gt(fabs(M[0 + N * 1]), 1e-3 * tu_max_abs(M, NN));
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A uniform rod about its end: M̂ = m L²/3, whatever θ and Ω. */
START_TEST(mass_rod_pendulum_hand_value)
{
    const double mass = 2.385, L = 0.731;
    spt_model *m = fx_pendulum(mass, L);
    const double omegas[] = {0, 1.713, 6.28};
    const double thetas[] = {0, 0.3817, -2.2};
    for (int s = 0; s < 3; s++) {
        spt_data *d = fx_data_at(m, omegas[s]);
        fx_linearize_at(d, &thetas[s]);
        ck_assert_double_rel(spt_mass_matrix(d)[0], mass * L * L / 3, 1e-13);
        spt_data_free(d);
    }
    spt_model_free(m);
}
END_TEST

/* ∂M̂/∂q_R (n x n x n) against central differences of M̂. */
START_TEST(partial_M_q_vs_fd)
{
    spt_model *m = model3d(0);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
    double T[NNN], Tfd[NNN], Mp[NN], Mm[NN], q[N];
    memcpy(spt_q(d), Q_ARB, sizeof Q_ARB);
    ck_assert_int_eq(spt_partial_M_q(d, T), SPT_OK);
    for (int k = 0; k < N; k++) {
        memcpy(q, Q_ARB, sizeof q);
        q[k] += H_FD;
        fx_mass_at(d, q, Mp);
        q[k] -= 2 * H_FD;
        fx_mass_at(d, q, Mm);
        for (int i = 0; i < NN; i++)
            Tfd[i + NN * k] = (Mp[i] - Mm[i]) / (2 * H_FD);
    }
    ck_assert_array_rel("dM/dq vs FD", T, Tfd, NNN, FD_TOL);
    ck_assert_double_gt(tu_max_abs(T, NNN), 1e-3);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ∂K̂/∂q_R against central differences of K̂; also symmetric in its first two indices
 * (K̂ is) and in the last two (second derivatives of F commute). */
START_TEST(partial_K_q_vs_fd)
{
    spt_model *m = model3d(0);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
    double T[NNN], Tfd[NNN], Kp[NN], Km[NN], q[N];
    memcpy(spt_q(d), Q_ARB, sizeof Q_ARB);
    ck_assert_int_eq(spt_partial_K_q(d, T), SPT_OK);
    for (int k = 0; k < N; k++) {
        memcpy(q, Q_ARB, sizeof q);
        q[k] += H_FD;
        fx_stiffness_at(d, q, Kp);
        q[k] -= 2 * H_FD;
        fx_stiffness_at(d, q, Km);
        for (int i = 0; i < NN; i++)
            Tfd[i + NN * k] = (Kp[i] - Km[i]) / (2 * H_FD);
    }
    ck_assert_array_rel("dK/dq vs FD", T, Tfd, NNN, FD_TOL);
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

/* ------------------------------------------------------------ 3. Ĉ ---- */

/* Without dampers Ĉ = ∂F/∂q̇_R at q̇_R = 0 is the gyroscopic matrix G = Ω(∂M_ip/∂q_j -
 * ∂M_jp/∂q_i) (the Christoffel symbols with ∂M/∂q_p = 0 for the root shaft): skew at
 * every configuration, not only at an equilibrium, and linear in Ω. */
START_TEST(gyro_skew_without_damping)
{
    spt_model *m = model3d(0);
    spt_data *d = fx_equilibrium_at(m, FX_MODEL3D_OMEGA);
    double C[NN], C2[NN];
    const double *qeq = spt_q(d);
    double qe[N];
    memcpy(qe, qeq, sizeof qe);
    for (int c = 0; c < 2; c++) {
        const double *q = c == 0 ? qe : Q_ARB;
        fx_linearize_at(d, q);
        memcpy(C, spt_gyro_matrix(d), sizeof C);
        double scale = tu_max_abs(C, NN);
        ck_assert_double_gt(scale, 0.1); /* the 3-D model is gyroscopic */
        for (int i = 0; i < N; i++)
            for (int j = 0; j < N; j++)
                ck_assert_msg(fabs(C[i + N * j] + C[j + N * i]) <= 1e-13 * scale,
                              "C + C^T (%d,%d) = %g (max |C| %g)", i, j,
                              C[i + N * j] + C[j + N * i], scale);
        double fro = 0;
        for (int i = 0; i < NN; i++)
            fro += C[i] * C[i];
        ck_assert_double_rel(spt_gyro_norm(d), sqrt(fro), 1e-12);
        /* twice the speed, twice the gyroscopic matrix */
        ck_assert_int_eq(spt_set_omega(d, 2 * FX_MODEL3D_OMEGA), SPT_OK);
        fx_linearize_at(d, q);
        for (int i = 0; i < NN; i++)
            C2[i] = 0.5 * spt_gyro_matrix(d)[i];
        ck_assert_array_rel("C(2 Omega) / 2", C2, C, NN, 1e-12);
        ck_assert_int_eq(spt_set_omega(d, FX_MODEL3D_OMEGA), SPT_OK);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* With dampers c on A and c/2 on C the symmetric part of Ĉ is the damping, the skew part
 * the undamped gyroscopic matrix. */
START_TEST(gyro_damping_is_symmetric_part)
{
    const double c = 0.613;
    spt_model *m0 = model3d(0), *m1 = model3d(c);
    spt_data *d0 = fx_data_at(m0, FX_MODEL3D_OMEGA), *d1 = fx_data_at(m1, FX_MODEL3D_OMEGA);
    fx_linearize_at(d0, Q_ARB);
    fx_linearize_at(d1, Q_ARB);
    const double *G = spt_gyro_matrix(d0), *C = spt_gyro_matrix(d1);
    const double damp[N] = {c, 0, 0.5 * c};
    double sym[NN], skew[NN], want[NN] = {0};
    for (int i = 0; i < N; i++) {
        want[i + N * i] = damp[i];
        for (int j = 0; j < N; j++) {
            sym[i + N * j] = 0.5 * (C[i + N * j] + C[j + N * i]);
            skew[i + N * j] = 0.5 * (C[i + N * j] - C[j + N * i]);
        }
    }
    ck_assert_array_rel("sym(C) = damping", sym, want, NN, 1e-13);
    ck_assert_array_rel("skew(C) = G", skew, G, NN, 1e-13);
    /* the damper is invisible to K̂ and M̂ */
    ck_assert_array_rel("K with damper", spt_stiffness_matrix(d1), spt_stiffness_matrix(d0), NN,
                        1e-15);
    ck_assert_array_rel("M with damper", spt_mass_matrix(d1), spt_mass_matrix(d0), NN, 1e-15);
    spt_data_free(d0);
    spt_data_free(d1);
    spt_model_free(m0);
    spt_model_free(m1);
}
END_TEST

/* Ĉ's values, independently: the same tree with the shaft as a free coordinate (index
 * 0) has the full joint-space mass matrix M(q); then Ĉ_ij = Ω(∂M_{i0}/∂q_j - ∂M_{j0}/∂q_i)
 * over the free coordinates i, j of the spinning model (shifted by one). */
START_TEST(gyro_from_christoffel_symbols)
{
    spt_model *m = model3d(0);
    fx_model3d_options o = {.shaft_free = 1, .damping = 0};
    spt_model *mf = fx_model3d(&o);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA), *df = fx_data_at(mf, 0);
    const int NF = N + 1;
    double qf[N + 1] = {0, Q_ARB[0], Q_ARB[1], Q_ARB[2]};
    double T[(N + 1) * (N + 1) * (N + 1)], Tfd[(N + 1) * (N + 1) * (N + 1)];
    double Mp[(N + 1) * (N + 1)], Mm[(N + 1) * (N + 1)], Mf[(N + 1) * (N + 1)];
    double q[N + 1], G[NN], Msub[NN];
    fx_linearize_at(d, Q_ARB);
    memcpy(spt_q(df), qf, sizeof qf);
    ck_assert_int_eq(spt_partial_M_q(df, T), SPT_OK);
    /* ∂M/∂q of the 4-coordinate tree against FD as well (a fourth coordinate) */
    for (int k = 0; k < NF; k++) {
        memcpy(q, qf, sizeof q);
        q[k] += H_FD;
        fx_mass_at(df, q, Mp);
        q[k] -= 2 * H_FD;
        fx_mass_at(df, q, Mm);
        for (int i = 0; i < NF * NF; i++)
            Tfd[i + NF * NF * k] = (Mp[i] - Mm[i]) / (2 * H_FD);
    }
    ck_assert_array_rel("dM/dq (free shaft) vs FD", T, Tfd, NF * NF * NF, FD_TOL);
    /* M does not depend on the shaft angle: what makes a steady state */
    ck_assert_double_le(tu_max_abs(&T[0], NF * NF), 1e-13 * tu_max_abs(T, NF * NF * NF));
    fx_mass_at(df, qf, Mf);
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            double dMi0_dqj = T[(i + 1) + NF * 0 + NF * NF * (j + 1)];
            double dMj0_dqi = T[(j + 1) + NF * 0 + NF * NF * (i + 1)];
            G[i + N * j] = FX_MODEL3D_OMEGA * (dMi0_dqj - dMj0_dqi);
            Msub[i + N * j] = Mf[(i + 1) + NF * (j + 1)];
        }
    ck_assert_array_rel("C vs Christoffel", spt_gyro_matrix(d), G, NN, 1e-12);
    ck_assert_array_rel("M vs free-shaft M", spt_mass_matrix(d), Msub, NN, 1e-14);
    spt_data_free(d);
    spt_data_free(df);
    spt_model_free(m);
    spt_model_free(mf);
}
END_TEST

/* A planar pendulum on a spinning shaft: Ĉ = 0 exactly (DESIGN Sec. 3). */
START_TEST(gyro_zero_for_planar_pendulum)
{
    spt_model *m = fx_pendulum(3, 1);
    spt_data *d = fx_data_at(m, 5.0);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_double_eq(spt_gyro_matrix(d)[0], 0);
    ck_assert_double_eq(spt_gyro_norm(d), 0);
    ck_assert_double_eq(spt_gyro_ratio(d), 0);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------- 4. partials in the parameters ---- */

static const char *const PARAMS3D[] = {"Omega", "L1", "mB", "k2", "a", "kp"};
#define NPARAMS3D 6

/* ∂F/∂b, ∂K̂/∂b, ∂M̂/∂b at fixed q against central differences in b. */
START_TEST(partials_in_parameters_vs_fd)
{
    spt_model *m = model3d(0);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
    for (int t = 0; t < NPARAMS3D; t++) {
        int p = spt_param_index(m, PARAMS3D[t]);
        ck_assert_int_ge(p, 0);
        double b = spt_get_param(d, p), h = step_of(b, H_FD);
        double dF[N], dK[NN], dM[NN], Fp[N], Fm[N], Kp[NN], Km[NN], Mp[NN], Mm[NN];
        double dFfd[N], dKfd[NN], dMfd[NN];
        memcpy(spt_q(d), Q_ARB, sizeof Q_ARB);
        ck_assert_int_eq(spt_partial_F(d, p, dF), SPT_OK);
        ck_assert_int_eq(spt_partial_K(d, p, dK), SPT_OK);
        ck_assert_int_eq(spt_partial_M(d, p, dM), SPT_OK);
        ck_assert_int_eq(spt_set_param(d, p, b + h), SPT_OK);
        ck_assert_int_eq(spt_residual(d, Q_ARB, Fp), SPT_OK);
        fx_stiffness_at(d, Q_ARB, Kp);
        fx_mass_at(d, Q_ARB, Mp);
        ck_assert_int_eq(spt_set_param(d, p, b - h), SPT_OK);
        ck_assert_int_eq(spt_residual(d, Q_ARB, Fm), SPT_OK);
        fx_stiffness_at(d, Q_ARB, Km);
        fx_mass_at(d, Q_ARB, Mm);
        ck_assert_int_eq(spt_set_param(d, p, b), SPT_OK);
        for (int i = 0; i < N; i++)
            dFfd[i] = (Fp[i] - Fm[i]) / (2 * h);
        for (int i = 0; i < NN; i++) {
            dKfd[i] = (Kp[i] - Km[i]) / (2 * h);
            dMfd[i] = (Mp[i] - Mm[i]) / (2 * h);
        }
        char what[64];
        snprintf(what, sizeof what, "dF/d%s", PARAMS3D[t]);
        ck_assert_array_rel(what, dF, dFfd, N, FD_TOL);
        snprintf(what, sizeof what, "dK/d%s", PARAMS3D[t]);
        ck_assert_array_rel(what, dK, dKfd, NN, FD_TOL);
        snprintf(what, sizeof what, "dM/d%s", PARAMS3D[t]);
        ck_assert_array_rel(what, dM, dMfd, NN, FD_TOL);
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

/* -------------------------------------- 5. totals at an equilibrium ---- */

/* dq* / db, dK̂/db, dM̂/db (spt_total_K/M with dq given and computed), dλ/db and dω/db
 * against central differences of re-solved equilibria, three parameters at a time. */
static void check_totals(const char *const *names, int nvar)
{
    spt_model *m = model3d(0);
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
        double b = spt_get_param(d, p), h = step_of(b, H_FD);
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
        ck_assert_array_rel(what, &dq[N * i], fq, N, FD_TOL);
        snprintf(what, sizeof what, "total dK/d%s", names[i]);
        ck_assert_array_rel(what, dK, fK, NN, FD_TOL);
        snprintf(what, sizeof what, "total dM/d%s", names[i]);
        ck_assert_array_rel(what, dM, fM, NN, FD_TOL);
        for (int j = 0; j < N; j++) {
            /* per mode (each λ_j has its own scale), but not below 1e-2 of the largest
             * mode's: the FD of a derivative that is nearly 0 is all round-off */
            double sl = fmax(fabs(fl[j]), 1e-2 * tu_max_abs(fl, N));
            double sw = fmax(fabs(fw[j]), 1e-2 * tu_max_abs(fw, N));
            ck_assert_msg(fabs(dl[j + N * i] - fl[j]) <= FD_TOL * sl,
                          "dlambda_%d/d%s = %.12g, FD %.12g", j, names[i], dl[j + N * i], fl[j]);
            ck_assert_msg(fabs(dw[j + N * i] - fw[j]) <= FD_TOL * sw,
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

/* ----------------------- 7. production dλ/db against the matrices ---- */

/* spt_sensitivity forms φᵀ(dK̂/db - λ dM̂/db)φ from hyper-dual passes along φ; here the
 * matrices from spt_total_K / spt_total_M and the modes give the same numbers. */
START_TEST(dlambda_matches_matrix_form)
{
    spt_model *m = model3d(0);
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

/* ------------------------------------------------ 6. step-size study ---- */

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
    double q[N], Kp[NN], Km[NN];
    for (int k = 0; k < N; k++) {
        memcpy(q, c->q, sizeof q);
        q[k] += h;
        fx_stiffness_at(c->d, q, Kp);
        q[k] = c->q[k] - h;
        fx_stiffness_at(c->d, q, Km);
        for (int i = 0; i < NN; i++)
            out[i + NN * k] = (Kp[i] - Km[i]) / (2 * h);
    }
}

START_TEST(step_study_dlambda)
{
    spt_model *m = model3d(0);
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
    spt_model *m = model3d(0);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
    double T[NNN], err[NSTEP];
    memcpy(spt_q(d), Q_ARB, sizeof Q_ARB);
    ck_assert_int_eq(spt_partial_K_q(d, T), SPT_OK);
    kq_ctx c = {d, Q_ARB};
    step_study("dK/dq", fd_K_q, &c, T, NNN, err);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------ 8. repeated eigenvalues ---- */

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
    spt_joint j;
    spt_joint_init(&j);
    j.name = "spin";
    j.prescribed = 1;
    j.speed = spt_omega(m);
    int shaft = spt_body_add(m, "shaft", &j);
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, spt_const(m, -1)}, origin[3] = {0};
    for (int side = 0; side < (only_a ? 1 : 2); side++) {
        spt_joint_init(&j);
        j.name = side == 0 ? "theta_a" : "theta_b";
        j.parent = shaft;
        j.at[0] = fx_expr(m, side == 0 ? "r" : "-r");
        j.axis[1] = SPT_ONE, j.axis[2] = SPT_ZERO;
        int bar = spt_body_add(m, side == 0 ? "bar_a" : "bar_b", &j);
        ck_assert_int_gt(bar, 0);
        ck_assert_int_eq(spt_add_rod(m, bar, mass, side == 0 ? La : Lb, down, origin), SPT_OK);
    }
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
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
    double b = spt_get_param(d, p), h = step_of(b, H_FD), lp[2];
    resolve(w, d, p, b + h);
    memcpy(lp, spt_lambda(w), sizeof lp);
    resolve(w, d, p, b - h);
    for (int j = 0; j < 2; j++)
        ck_assert_double_rel((lp[j] - spt_lambda(w)[j]) / (2 * h), dl[j], FD_TOL);
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

Suite *dynamics_suite(void)
{
    Suite *s = suite_create("dynamics");
    TCase *tc = tcase_create("stiffness_mass");
    tcase_add_test(tc, stiffness_vs_residual);
    tcase_add_test(tc, mass_symmetric_positive_definite);
    tcase_add_test(tc, mass_rod_pendulum_hand_value);
    tcase_add_test(tc, partial_M_q_vs_fd);
    tcase_add_test(tc, partial_K_q_vs_fd);
    suite_add_tcase(s, tc);

    tc = tcase_create("gyro");
    tcase_add_test(tc, gyro_skew_without_damping);
    tcase_add_test(tc, gyro_damping_is_symmetric_part);
    tcase_add_test(tc, gyro_from_christoffel_symbols);
    tcase_add_test(tc, gyro_zero_for_planar_pendulum);
    suite_add_tcase(s, tc);

    tc = tcase_create("partials");
    tcase_add_test(tc, partials_in_parameters_vs_fd);
    suite_add_tcase(s, tc);

    tc = tcase_create("totals");
    tcase_add_test(tc, totals_geometry_vs_fd);
    tcase_add_test(tc, totals_springs_and_speed_vs_fd);
    tcase_add_test(tc, dlambda_matches_matrix_form);
    suite_add_tcase(s, tc);

    tc = tcase_create("step_study");
    tcase_add_test(tc, step_study_dlambda);
    tcase_add_test(tc, step_study_dK_dq);
    suite_add_tcase(s, tc);

    tc = tcase_create("repeated");
    tcase_add_test(tc, repeated_eigenvalue_own_length);
    tcase_add_test(tc, repeated_eigenvalue_shared_length);
    suite_add_tcase(s, tc);
    return s;
}
