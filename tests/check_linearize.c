/* Linearization and modes (paper Eqs. 12-16, DESIGN Secs. 3-4): K̂ = ∂F/∂q_R against
 * central differences of the residual, M̂ symmetric positive definite and by hand, Ĉ
 * (skew gyroscopic part, damping, the Christoffel form from the whole tree's mass
 * matrix), the eigenproblem K̂ φ = λ M̂ φ and its conventions, and the errors of these
 * calls.  The non-planar 3-D mechanism is tests/fixtures.c's. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "src/solve/data.h"
#include "suites.h"
#include "tests/fdiff.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

#define N FX_MODEL3D_NFREE
#define NN (N * N)
#define NNN (N * N * N)
#define MAXN 4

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

/* ------------------------------------------------- 1. K̂ = ∂F/∂q_R ---- */

/* K̂ against central differences of the residual, column by column, at two
 * configurations that are not equilibria and at two speeds. */
START_TEST(stiffness_vs_residual)
{
    spt_model *m = fx_model3d(NULL);
    const double omegas[] = {FX_MODEL3D_OMEGA, 0.731};
    const double qs[2][N] = {{0.387, -0.291, 0.0731}, {-0.613, 0.842, -0.0519}};
    for (int s = 0; s < 2; s++)
        for (int c = 0; c < 2; c++) {
            spt_data *d = fx_data_at(m, omegas[s]);
            double K[NN], Kfd[NN], q[N], Fp[N], Fm[N];
            fx_stiffness_at(d, qs[c], K);
            for (int k = 0; k < N; k++) {
                memcpy(q, qs[c], sizeof q);
                q[k] = qs[c][k] + TU_FD_STEP;
                ck_assert_int_eq(spt_residual(d, q, Fp), SPT_OK);
                q[k] = qs[c][k] - TU_FD_STEP;
                ck_assert_int_eq(spt_residual(d, q, Fm), SPT_OK);
                for (int i = 0; i < N; i++)
                    Kfd[i + N * k] = (Fp[i] - Fm[i]) / (2 * TU_FD_STEP);
            }
            ck_assert_array_rel("K vs FD of F", K, Kfd, NN, TU_FD_TOL);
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
    spt_model *m = fx_model3d(NULL);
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

/* M̂ from the composite rigid bodies (spti_eval_mass) is, column by column, the inertial
 * inverse dynamics at q̈ = e_k (spti_eval_times 'M'): the 3-D tree with its slide,
 * placed joint and rigid bodies, with the shaft free and prescribed, and a chain. */
START_TEST(mass_crba_is_inverse_dynamics)
{
    fx_model3d_options free_shaft = {.shaft_free = 1, .damping = 0};
    spt_model *models[3] = {fx_model3d(NULL), fx_model3d(&free_shaft), fx_chain(7)};
    for (int c = 0; c < 3; c++) {
        spt_data *d = fx_data_at(models[c], FX_MODEL3D_OMEGA);
        int n = spt_nfree(models[c]);
        double q[8], M[64], e[8] = {0}, col[8];
        for (int i = 0; i < n; i++)
            q[i] = 0.387 - 0.291 * i + 0.0731 * i * i;
        ck_assert_int_eq(spti_data_prepare(d), SPT_OK);
        spti_eval_mass(d, q, M);
        ck_assert_msg(M[0] > 0 && M[n + 1] > 0, "M not positive: model %d, %g %g", c, M[0], M[n + 1]);
        for (int k = 0; k < n; k++) {
            e[k] = 1;
            spti_eval_times(d, 'M', q, e, col);
            e[k] = 0;
            ck_assert_array_rel("M column", &M[n * k], col, n, 1e-13);
        }
        spt_data_free(d);
        spt_model_free(models[c]);
    }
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

/* ------------------------------------------------------------ 3. Ĉ ---- */

/* Without dampers Ĉ = ∂F/∂q̇_R at q̇_R = 0 is the gyroscopic matrix G = Ω(∂M_ip/∂q_j -
 * ∂M_jp/∂q_i) (the Christoffel symbols with ∂M/∂q_p = 0 for the root shaft): skew at
 * every configuration, not only at an equilibrium, and linear in Ω. */
START_TEST(gyro_skew_without_damping)
{
    spt_model *m = fx_model3d(NULL);
    spt_data *d = fx_equilibrium_at(m, FX_MODEL3D_OMEGA);
    double C[NN], C2[NN];
    const double *qeq = spt_q(d);
    double qe[N];
    memcpy(qe, qeq, sizeof qe);
    for (int c = 0; c < 2; c++) {
        const double *q = c == 0 ? qe : fx_model3d_q;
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
    spt_model *m0 = fx_model3d(NULL), *m1 = fx_model3d(&(fx_model3d_options){.damping = c});
    spt_data *d0 = fx_data_at(m0, FX_MODEL3D_OMEGA), *d1 = fx_data_at(m1, FX_MODEL3D_OMEGA);
    fx_linearize_at(d0, fx_model3d_q);
    fx_linearize_at(d1, fx_model3d_q);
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
    spt_model *m = fx_model3d(NULL);
    fx_model3d_options o = {.shaft_free = 1, .damping = 0};
    spt_model *mf = fx_model3d(&o);
    spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA), *df = fx_data_at(mf, 0);
    const int NF = N + 1;
    double qf[N + 1] = {0, fx_model3d_q[0], fx_model3d_q[1], fx_model3d_q[2]};
    double T[(N + 1) * (N + 1) * (N + 1)], Tfd[(N + 1) * (N + 1) * (N + 1)];
    double Mf[(N + 1) * (N + 1)], G[NN], Msub[NN];
    fx_linearize_at(d, fx_model3d_q);
    memcpy(spt_q(df), qf, sizeof qf);
    ck_assert_int_eq(spt_partial_M_q(df, T), SPT_OK);
    /* ∂M/∂q of the 4-coordinate tree against FD as well (a fourth coordinate) */
    fd_matrix_in_q(df, qf, TU_FD_STEP, FD_MASS, Tfd);
    ck_assert_array_rel("dM/dq (free shaft) vs FD", T, Tfd, NF * NF * NF, TU_FD_TOL);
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

/* ---------------------------------------------------------- 4. modes ---- */

/* K̂ φ_j = λ_j M̂ φ_j at the 3-D model's equilibrium, with the header's conventions:
 * λ ascending, φ_jᵀ M̂ φ_j = 1, the largest component of φ_j positive, ω_j = √λ_j. */
START_TEST(modes_solve_the_eigenproblem)
{
    spt_model *m = fx_model3d(NULL);
    spt_data *d = fx_equilibrium_at(m, FX_MODEL3D_OMEGA);
    const double *K = spt_stiffness_matrix(d), *M = spt_mass_matrix(d);
    const double *phi = spt_modes(d), *lambda = spt_lambda(d), *omega = spt_omega_n(d);
    double scale = tu_max_abs(K, NN);
    for (int j = 0; j < N; j++) {
        const double *p = &phi[N * j];
        double Kp[N] = {0}, Mp[N] = {0}, mass = 0;
        for (int i = 0; i < N; i++)
            for (int k = 0; k < N; k++) {
                Kp[i] += K[i + N * k] * p[k];
                Mp[i] += M[i + N * k] * p[k];
            }
        for (int i = 0; i < N; i++) {
            ck_assert_msg(fabs(Kp[i] - lambda[j] * Mp[i]) <= 1e-12 * scale,
                          "mode %d: (K - lambda M) phi = %g at %d", j + 1,
                          Kp[i] - lambda[j] * Mp[i], i);
            mass += p[i] * Mp[i];
        }
        ck_assert_double_rel(mass, 1, 1e-13);
        int big = 0;
        for (int i = 1; i < N; i++)
            if (fabs(p[i]) > fabs(p[big]))
                big = i;
        ck_assert_double_gt(p[big], 0);
        ck_assert_double_gt(lambda[j], 0);
        ck_assert_double_rel(omega[j], sqrt(lambda[j]), 1e-15);
        if (j > 0)
            ck_assert_double_gt(lambda[j], lambda[j - 1]);
    }
    ck_assert_int_eq(spt_n_unstable(d), 0);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------------ errors ---- */

/* No workspace: every call says so, none dereferences it. */
START_TEST(linearize_errors)
{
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
}
END_TEST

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

/* a and b (count duals): the same value bits, and derivative parts both zero (one may be
 * -0, the negation of a constant's +0). */
static int same_constants(const ad_dual *a, const ad_dual *b, int count)
{
    for (int i = 0; i < count; i++)
        if (memcmp(&a[i].v, &b[i].v, sizeof a[i].v) != 0 || a[i].d != 0 || b[i].d != 0)
            return 0;
    return 1;
}

/* The constant duals of K̂'s and Ĉ's passes, converted from the double evaluation
 * (spti_mech_params_from_real), have the value bits of the dual tape and geometry of
 * constant parameters: on every example, the 3-D tree and a chain, at parameters off
 * their nominal values. */
START_TEST(constant_duals_from_real)
{
    const char *files[] = {"examples/simple_pendulum.yaml", "examples/double_pendulum.yaml",
                           "examples/rotor_blade.yaml",     "examples/rotor_blade_damped.yaml",
                           "examples/gyroscopic_rotor.yaml", "examples/porter_governor.yaml",
                           "examples/bifilar_absorber.yaml"};
    int nmodels = (int)(sizeof files / sizeof *files) + 2;
    for (int k = 0; k < nmodels; k++) {
        spt_model *m = k < nmodels - 2 ? fx_load_file(files[k]) : k == nmodels - 2 ? fx_model3d(NULL)
                                                                              : fx_chain(7);
        spt_data *d = spt_data_create(m);
        ck_assert_ptr_nonnull(d);
        for (int p = 0; p < spt_nparam(m); p++)
            ck_assert_int_eq(spt_set_param(d, p, spt_get_param(d, p) * 1.0137 + 0.011), SPT_OK);
        ck_assert_int_eq(spti_data_prepare(d), SPT_OK);
        params_dual ref;
        ck_assert_int_eq(spti_mech_params_alloc_dual(m, &ref), 0);
        spti_tape_dual(m, m->nnodes, d->param_d, ref.tape);
        spti_mech_geometry_dual(m, &ref);
        ck_assert_int_eq(ref.constant, d->pd.constant);
        ck_assert_msg(same_constants(ref.tape, d->pd.tape, m->nnodes), "model %d: the tape", k);
        ck_assert_msg(same_constants(ref.gravity, d->pd.gravity, 3), "model %d: gravity", k);
        for (int b = 1; b <= m->nbody; b++) {
            const geom_dual *x = &ref.geom[b], *y = &d->pd.geom[b];
            int same = x->placed == y->placed && same_constants(x->at, y->at, 3) &&
                       same_constants(x->place, y->place, 9) &&
                       same_constants(x->axis, y->axis, 3) && same_constants(x->uu, y->uu, 9) &&
                       same_constants(&x->mass, &y->mass, 1) &&
                       same_constants(x->moment, y->moment, 3) &&
                       same_constants(x->inertia, y->inertia, 9) &&
                       same_constants(&x->stiffness, &y->stiffness, 1) &&
                       same_constants(&x->rest, &y->rest, 1) &&
                       same_constants(&x->damping, &y->damping, 1) &&
                       same_constants(&x->force, &y->force, 1) &&
                       same_constants(&x->speed, &y->speed, 1);
            ck_assert_msg(same, "model %d body %d: the geometry differs", k, b);
        }
        spti_mech_params_free_dual(&ref);
        spt_data_free(d);
        spt_model_free(m);
    }
}
END_TEST

/* ------------------------------------------ 4. the lanes' hyper-dual pass ---- */

/* Lane k of spti_lanes_pass is, bit for bit, the scalar hyper-dual pass seeded as lane k
 * (ε₁ along q, q̇, q̈; ε₂ along q and a parameter, both of the lane's own): every lane of
 * a full and of a partial pass, on a spatial model with a damper, a free shaft and a
 * chain, with the lanes on different parameters of the geometry. */
START_TEST(lanes_are_scalar_passes)
{
    fx_model3d_options damped = {.damping = 0.3}, free_shaft = {.shaft_free = 1};
    spt_model *models[3] = {fx_model3d(&damped), fx_model3d(&free_shaft), fx_chain(7)};
    for (int c = 0; c < 3; c++) {
        spt_model *m = models[c];
        spt_data *d = fx_data_at(m, FX_MODEL3D_OMEGA);
        ck_assert_int_eq(spti_data_prepare(d), SPT_OK);
        int n = d->n, lane_param[AD_HDUALV_W];
        for (int i = 0; i < n; i++)
            d->q[i] = 0.1 + 0.05 * i; /* no equilibrium, no symmetry */
        for (int k = 0; k < AD_HDUALV_W; k++)
            lane_param[k] = m->nparam - 1 - k % 2; /* two parameters, alternating */
        double out[64];
        ck_assert_int_le(n, 64);
        for (int lanes = AD_HDUALV_W; lanes >= AD_HDUALV_W - 1; lanes--) {
            for (int k = 0; k < lanes; k++)
                for (int i = 0; i < n; i++) {
                    size_t at = i + (size_t)n * k;
                    d->lane_q[at] = cos(0.3 * i + k);
                    d->lane_v[at] = sin(0.7 * i - k);
                    d->lane_a[at] = cos(1.1 * i * k);
                    d->lane_e2[at] = sin(1.0 + i + 0.5 * k);
                }
            spti_data_seed_hdualv(d, lane_param);
            spti_lanes_pass(d, lanes, 1, 1);
            for (int k = 0; k < lanes; k++) {
                spti_data_seed_hdual(d, lane_param[k]);
                spti_mech_load_hdual(m, &d->ph_seed, d->q, d->pres_value, &d->sh);
                for (int i = 0; i < n; i++) {
                    int at = m->bodies[m->free_body[i]].coord;
                    d->sh.q[at].e1 = d->lane_q[i + (size_t)n * k];
                    d->sh.q[at].e2 = d->lane_e2[i + (size_t)n * k];
                    d->sh.qd[at].e1 = d->lane_v[i + (size_t)n * k];
                    d->sh.qdd[at].e1 = d->lane_a[i + (size_t)n * k];
                }
                spti_mech_inverse_hdual(m, &d->ph_seed, d->sh.q, d->sh.qd, d->sh.qdd, 0,
                                        d->sh.fr, d->sh.tau);
                for (int i = 0; i < n; i++)
                    out[i] = d->sh.tau[m->bodies[m->free_body[i]].coord].e12;
                ck_assert_msg(memcmp(out, &d->lane_out[(size_t)n * k], n * sizeof *out) == 0,
                              "model %d, lane %d of %d", c, k, lanes);
                double size = 0;
                for (int i = 0; i < n; i++)
                    size += fabs(out[i]);
                ck_assert(size > 0); /* a lane that carries something */
            }
        }
        spt_data_free(d);
        spt_model_free(m);
    }
}
END_TEST

/* ------------------------------------- 5. K̂ and Ĉ in vector-dual passes ---- */

/* Column k of ∂F/∂q (rate 0) or ∂F/∂q̇ (rate 1) at q from a scalar dual pass seeded
 * along coordinate k alone, as K̂ and Ĉ were formed before the vector duals; F (if not
 * NULL) gets the pass's value part. */
static void scalar_column(spt_data *d, const double *q, int rate, int k, double *col, double *F)
{
    const spt_model *m = d->m;
    spti_mech_load_dual(m, &d->pd, q, d->pres_value, &d->sd);
    int c = m->bodies[m->free_body[k]].coord;
    (rate ? d->sd.qd : d->sd.q)[c].d = 1.0;
    spti_mech_inverse_dual(m, &d->pd, d->sd.q, d->sd.qd, d->sd.qdd, 0, d->sd.fr, d->sd.tau);
    for (int i = 0; i < d->n; i++) {
        ad_dual t = d->sd.tau[m->bodies[m->free_body[i]].coord];
        col[i] = t.d;
        if (F)
            F[i] = t.v;
    }
}

/* K̂, Ĉ and F from the passes of 1, 2 and 4 tangents (spti_eval_stiffness,
 * spti_eval_gyro) are, byte for byte, the scalar dual's column passes: every lane is its
 * column's scalar pass, the shortcuts for constant parameters and exact zeros included.
 * n = 1 .. 8 and 13 (every split into fours, a pair and a single), planar pendulums
 * (Ĉ = 0), the 3-D tree with dampers, its free shaft, the spinning and the fixed gimbal
 * (gyroscopic), the rotor blade with dampers and the Porter governor (closed loops), at
 * rest and spinning, at an equilibrium, at q = 0 (exact zeros everywhere) and at a
 * configuration away from every symmetry. */
START_TEST(vector_duals_are_scalar_columns)
{
    fx_model3d_options damped = {0, 0.37}, free_shaft = {1, 0.37};
    spt_model *models[] = {
        fx_pendulum(2.385, 0.731),       fx_paper_pendulum(2),
        fx_paper_pendulum(3),            fx_chain(4),
        fx_chain(5),                     fx_chain(6),
        fx_chain(7),                     fx_chain(8),
        fx_chain(13),                    fx_model3d(&damped),
        fx_model3d(&free_shaft),         fx_load_text(FX_YAML_DISK_SPINNING),
        fx_load_text(FX_YAML_DISK_FIXED), fx_load_file("examples/rotor_blade_damped.yaml"),
        fx_porter(1, 4, 0.3),
    };
    int nmodels = (int)(sizeof models / sizeof *models);
    const double omegas[] = {0.0, 2.385};
    for (int k = 0; k < nmodels; k++) {
        const spt_model *m = models[k];
        int n = spt_nfree(m);
        size_t nn = (size_t)n * n;
        double *K = malloc(nn * sizeof *K), *C = malloc(nn * sizeof *C);
        double *Kref = malloc(nn * sizeof *Kref), *Cref = malloc(nn * sizeof *Cref);
        double *F = malloc((size_t)n * sizeof *F), *Fref = malloc((size_t)n * sizeof *Fref);
        double *q = malloc(3 * (size_t)n * sizeof *q);
        ck_assert_ptr_nonnull(q);
        for (int s = 0; s < 2; s++) {
            spt_data *d = fx_data_at(m, omegas[s]);
            ck_assert_int_eq(spti_data_prepare(d), SPT_OK);
            /* the joints' initial values (an equilibrium of the trees at rest, and where
             * the loops close), q = 0, and a configuration off every symmetry */
            for (int i = 0; i < n; i++) {
                q[i] = spt_q(d)[i];
                q[n + i] = 0.0;
                q[2 * n + i] = (i % 2 ? -0.0731 : 0.1387) * (1 + 0.29 * i);
            }
            for (int c = 0; c < 3; c++) {
                const double *qc = q + (size_t)n * c;
                spti_eval_stiffness(d, qc, F, K);
                spti_eval_gyro(d, qc, C);
                for (int j = 0; j < n; j++) {
                    scalar_column(d, qc, 0, j, Kref + (size_t)n * j, j == 0 ? Fref : NULL);
                    scalar_column(d, qc, 1, j, Cref + (size_t)n * j, NULL);
                }
                ck_assert_msg(memcmp(K, Kref, nn * sizeof *K) == 0,
                              "model %d (n = %d), Omega %g, q %d: K differs", k, n, omegas[s], c);
                ck_assert_msg(memcmp(C, Cref, nn * sizeof *C) == 0,
                              "model %d (n = %d), Omega %g, q %d: C differs", k, n, omegas[s], c);
                ck_assert_msg(memcmp(F, Fref, (size_t)n * sizeof *F) == 0,
                              "model %d (n = %d), Omega %g, q %d: F differs", k, n, omegas[s], c);
            }
            /* and at the equilibrium, when the model has one at this speed */
            if (spt_equilibrium(d, NULL) == SPT_OK) {
                memcpy(q, spt_q(d), (size_t)n * sizeof *q);
                spti_eval_stiffness(d, q, F, K);
                spti_eval_gyro(d, q, C);
                for (int j = 0; j < n; j++) {
                    scalar_column(d, q, 0, j, Kref + (size_t)n * j, NULL);
                    scalar_column(d, q, 1, j, Cref + (size_t)n * j, NULL);
                }
                ck_assert_msg(memcmp(K, Kref, nn * sizeof *K) == 0 &&
                                  memcmp(C, Cref, nn * sizeof *C) == 0,
                              "model %d (n = %d), Omega %g: K or C differs at the equilibrium",
                              k, n, omegas[s]);
            }
            spt_data_free(d);
        }
        free(K), free(C), free(Kref), free(Cref), free(F), free(Fref), free(q);
        spt_model_free(models[k]);
    }
}
END_TEST

Suite *linearize_suite(void)
{
    Suite *s = suite_create("linearize");
    TCase *tc = tcase_create("stiffness_mass");
    tcase_add_test(tc, stiffness_vs_residual);
    tcase_add_test(tc, mass_symmetric_positive_definite);
    tcase_add_test(tc, mass_rod_pendulum_hand_value);
    tcase_add_test(tc, mass_crba_is_inverse_dynamics);
    tcase_add_test(tc, constant_duals_from_real);
    tcase_add_test(tc, lanes_are_scalar_passes);
    tcase_add_test(tc, vector_duals_are_scalar_columns);
    suite_add_tcase(s, tc);

    tc = tcase_create("gyro");
    tcase_add_test(tc, gyro_skew_without_damping);
    tcase_add_test(tc, gyro_damping_is_symmetric_part);
    tcase_add_test(tc, gyro_from_christoffel_symbols);
    tcase_add_test(tc, gyro_zero_for_planar_pendulum);
    suite_add_tcase(s, tc);

    tc = tcase_create("modes");
    tcase_add_test(tc, modes_solve_the_eigenproblem);
    suite_add_tcase(s, tc);

    tc = tcase_create("modes_errors");
    tcase_add_test(tc, linearize_errors);
    tcase_add_test(tc, massless_body_emass);
    suite_add_tcase(s, tc);
    return s;
}
