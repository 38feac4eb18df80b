/* The full linearized problem Q(s) x = (s² M̂ + s Ĉ + K̂) x = 0 (DESIGN Sec. 8) through
 * the public API: the gyroscopic disk on a gimbal against its closed form in both frames
 * (with the resonance of order 1 and the repeated roots at rest), one damped degree of
 * freedom against its closed form (under-, near-critically, critically and over-damped,
 * negative damping, a negative spring), ds/db against central finite differences of the
 * re-solved full problem on a non-planar 3-D model with dampers and a prismatic joint
 * (with a step study), ∂Ĉ/∂b and dĈ/db against finite differences, the left/right
 * vector identities (damped, gyroscopic only, overdamped), a chain of 12 links, the
 * paper's pendulums (Ĉ = 0: exactly the undamped modes; a zero root at the critical
 * speed is defective; the roots' derivatives from the undamped record, the same bits as
 * without it, never from a stale one or for another shift, and not where a damper moves
 * or Ĉ' splits a cluster), and bad input.  The models are built here, from text. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef CMPLX /* C11, but glibc defines it for GCC only (not for clang) */
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif

#include <lapacke.h>

#include "fixtures.h"
#include "src/base/skew.h"
#include "spintol.h"
#include "suites.h"
#include "tests/testutil.h"

#define MAXN 4
#define MAXNN (MAXN * MAXN)

/* ------------------------------------------------------------ models ---- */

/* The disk on a gimbal of tests/fixtures.h, springs turning with the shaft or fixed. */
static const char DISK_SPINNING[] = FX_YAML_DISK_SPINNING;
static const char DISK_FIXED[] = FX_YAML_DISK_FIXED;

/* One damped degree of freedom: a wheel of inertia J on a torsion spring K and a
 * damper c. */
static const char ONE_DOF[] =
    "gravity: [0, 0, 0]\n"
    "parameters: {J: 0.0371, K: 12.7, c: 0.093}\n"
    "bodies:\n"
    "  - name: wheel\n"
    "    joint: {name: q, parent: ground, axis: [0, 0, 1], stiffness: K, damping: c}\n"
    "    inertia: {mass: 1.3, I: [0.02, 0.02, J]}\n";

/* A non-planar 3-D mechanism on a shaft spinning about z (gravity -z): a tilted hinge A
 * with a damper c, a second hinge B about another axis, a slider C with a damper c/2;
 * rods, point masses and full inertia tensors off every axis (physical: positive
 * principal moments obeying the triangle inequality). */
static const char MECH3D[] =
    "parameters: {L1: 0.731, mB: 1.237, k2: 11.37, a: 0.0837, kp: 83.1, c: 0.0913}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "    inertia: {mass: 2.113, com: [0.011, -0.007, 0.153],\n"
    "              I: [0.0317, 0.0291, 0.0213, 0.0011, -0.0007, 0.0005]}\n"
    "  - name: arm_a\n"
    "    joint: {name: hinge_a, parent: shaft, at: [0.213, -0.087, 0.131],\n"
    "            rotation: {axis: [0.4, -0.2, 1], angle: 0.37}, axis: [0.3, 1, 0.2],\n"
    "            stiffness: 7.913, rest: 0.117, damping: c, initial: 0.05}\n"
    "    mass:\n"
    "      - rod: {mass: 0.853, length: L1, direction: [0.1, -0.2, -1], at: [0.05, 0.02, -0.03]}\n"
    "      - inertia: {mass: 0.317, com: [0.031, -0.024, -0.21],\n"
    "                  I: [0.0041, 0.0037, 0.0023, 0.0004, -0.0003, 0.0002]}\n"
    "  - name: arm_b\n"
    "    joint: {name: hinge_b, parent: arm_a, at: [0.1 + a/2, 0.02 - 0.1*L1, -0.03 - 0.97*L1],\n"
    "            rotation: {axis: [1, 0.3, -0.2], angle: -0.52}, axis: [1, -0.4, 0.5],\n"
    "            stiffness: k2, rest: -0.083}\n"
    "    mass:\n"
    "      - point: {mass: mB, at: [0.043, 0.119, -0.287]}\n"
    "      - rod: {mass: 0.291, length: 0.412, direction: [-0.3, 0.8, -0.5]}\n"
    "      - inertia: {mass: 0.2, com: [-0.017, 0.052, -0.143],\n"
    "                  I: [0.0026, 0.0031, 0.0019, -0.0003, 0.0002, 0.0004]}\n"
    "  - name: slider\n"
    "    joint: {name: slider_c, type: prismatic, parent: arm_b, at: [0.071, -0.052, -0.318],\n"
    "            rotation: {axis: [0.2, 1, 0.1], angle: 0.61}, axis: [0.2, 0.5, -1],\n"
    "            stiffness: kp, rest: 0.043, damping: 0.5*c}\n"
    "    mass:\n"
    "      - point: {mass: 0.419, at: [0.012, -0.031, -0.02]}\n"
    "      - inertia: {mass: 0.15, com: [0.01, 0.02, -0.015],\n"
    "                  I: [0.0012, 0.0009, 0.0011, 0.0001, -0.0002, 0.0001]}\n";
#define MECH3D_OMEGA 2.385

static spt_model *load(const char *text, const char *name)
{
    spt_error err;
    spt_model *m = spt_load_model_text(text, strlen(text), name, &err);
    ck_assert_msg(m != NULL, "%s:%d:%d: %s", name, err.line, err.column, err.text);
    return m;
}

static int param(const spt_model *m, const char *name)
{
    int i = spt_param_index(m, name);
    ck_assert_msg(i >= 0, "no parameter '%s'", name);
    return i;
}

/* The equilibrium and the full modes of d at its parameters. */
static void solve_full(spt_data *d)
{
    int status = spt_equilibrium(d, NULL);
    ck_assert_msg(status == SPT_OK, "equilibrium at Omega = %g: %s", spt_get_param(d, 0),
                  spt_data_error(d));
    status = spt_full_modes(d);
    ck_assert_msg(status == SPT_OK, "full modes: %s", spt_data_error(d));
}

static spt_data *full_at(const spt_model *m, double omega)
{
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(spt_set_omega(d, omega), SPT_OK);
    solve_full(d);
    return d;
}

static double complex root(const spt_data *d, int j)
{
    const double *s = spt_full_s(d);
    return CMPLX(s[2 * j], s[2 * j + 1]);
}

/* Column j of the right (left = 0) or left vectors. */
static void vector(const spt_data *d, int left, int j, double complex *x)
{
    int n = spt_nfree(spt_data_model(d));
    const double *v = spt_full_vectors(d, left);
    for (int i = 0; i < n; i++)
        x[i] = CMPLX(v[2 * (i + n * j)], v[2 * (i + n * j) + 1]);
}

/* out = A x for a real n x n A. */
static void matvec(int n, const double *A, const double complex *x, double complex *out)
{
    for (int i = 0; i < n; i++) {
        out[i] = 0;
        for (int k = 0; k < n; k++)
            out[i] += A[i + n * k] * x[k];
    }
}

/* yᴴ A x for a real A. */
static double complex form(int n, const double complex *y, const double *A,
                           const double complex *x)
{
    double complex Ax[MAXN], r = 0;
    matvec(n, A, x, Ax);
    for (int i = 0; i < n; i++)
        r += conj(y[i]) * Ax[i];
    return r;
}

static double norm_of(const double *A, int n)
{
    double s = 0;
    for (int i = 0; i < n * n; i++)
        s += A[i] * A[i];
    return sqrt(s);
}

/* ------------------------------------------------ the gyroscopic disk ---- */

#define K_DISK 500.0
#define ID_DISK 0.05
#define IP_DISK 0.08

/* Inertial whirl: Id w² ∓ Ip Ω w - k = 0, forward w_f and backward w_b (> 0), and
 * their derivatives in Omega, Ip and k. */
typedef struct {
    double f, b, f_W, b_W, f_Ip, b_Ip, f_k, b_k;
} whirl;

static whirl whirl_of(double W)
{
    double Id = ID_DISK, Ip = IP_DISK, k = K_DISK;
    double r = sqrt(Ip * Ip * W * W + 4 * Id * k);
    double r_W = Ip * Ip * W / r, r_Ip = Ip * W * W / r, r_k = 2 * Id / r;
    whirl w = {
        .f = (r + Ip * W) / (2 * Id),
        .b = (r - Ip * W) / (2 * Id),
        .f_W = (r_W + Ip) / (2 * Id),
        .b_W = (r_W - Ip) / (2 * Id),
        .f_Ip = (r_Ip + W) / (2 * Id),
        .b_Ip = (r_Ip - W) / (2 * Id),
        .f_k = r_k / (2 * Id),
        .b_k = r_k / (2 * Id),
    };
    return w;
}

/* The speeds: rest, two ordinary ones, and the resonances of order 1 (freq_1 = Ω): in
 * the spinning frame w_f - Ω = Ω, Ω² = k/(4Id - 2Ip); in the fixed one w_b = Ω,
 * Ω² = k/(Id + Ip). */
static const double DISK_SPEEDS[] = {0, 20, 50, 111.80339887498948, 62.017367294604227, 200};
#define NDISK (sizeof DISK_SPEEDS / sizeof *DISK_SPEEDS)

/* Frequencies (sorted) and their derivatives in Omega, Ip, k against the closed form;
 * the frame: spinning (the springs turn with the shaft: |w_f - Ω|, w_b + Ω) or fixed
 * (w_b, w_f). */
static void check_disk(const char *text, int spinning)
{
    spt_model *m = load(text, spinning ? "disk_spinning" : "disk_fixed");
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    int params[3] = {0, param(m, "Ip"), param(m, "k")};
    for (size_t t = 0; t < NDISK; t++) {
        double W = DISK_SPEEDS[t];
        whirl w = whirl_of(W);
        ck_assert_int_eq(spt_set_omega(d, W), SPT_OK);
        solve_full(d);
        /* the two frequencies, sorted, with their derivatives (Omega, Ip, k) */
        double f[2], df[2][3];
        if (spinning) {
            double lo[4] = {w.f - W, w.f_W - 1, w.f_Ip, w.f_k};
            double hi[4] = {w.b + W, w.b_W + 1, w.b_Ip, w.b_k};
            f[0] = lo[0], f[1] = hi[0];
            for (int v = 0; v < 3; v++)
                df[0][v] = lo[v + 1], df[1][v] = hi[v + 1];
        } else {
            double lo[4] = {w.b, w.b_W, w.b_Ip, w.b_k};
            double hi[4] = {w.f, w.f_W, w.f_Ip, w.f_k};
            f[0] = lo[0], f[1] = hi[0];
            for (int v = 0; v < 3; v++)
                df[0][v] = lo[v + 1], df[1][v] = hi[v + 1];
        }
        const double *freq = spt_full_freq(d), *growth = spt_full_growth(d);
        for (int j = 0; j < 2; j++) {
            ck_assert_rel_at(freq[j], f[j], 1e-10, "disk frequency", W);
            ck_assert_msg(fabs(growth[j]) <= 1e-12 * f[j], "growth %g at Omega = %g",
                          growth[j], W);
            ck_assert_msg(fabs(spt_full_zeta(d)[j]) <= 1e-12, "zeta %g", spt_full_zeta(d)[j]);
            ck_assert_int_eq(spt_full_mode_kind(d, j + 1), SPT_FULL_STABLE);
            ck_assert_int_eq(spt_full_mode_defective(d, j + 1), 0);
            ck_assert_int_eq(spt_full_mode_repeated(d, j + 1), W == 0);
        }
        ck_assert_int_eq(spt_full_n_unstable(d), 0);
        /* the resonance of order 1 */
        if (t == (spinning ? 3 : 4))
            ck_assert_rel_at(freq[0], W, 1e-10, "resonance of order 1", W);
        /* derivatives: at rest the pair is repeated, and its directional derivatives in
         * Omega are the Campbell diagram's slopes ∓Ip/2Id (+ the frame's ±1) */
        double dgrowth[6], dfreq[6], dzeta[6];
        ck_assert_int_eq(spt_full_sensitivity(d, 3, params, NULL, dgrowth, dfreq, dzeta), SPT_OK);
        for (int v = 0; v < 3; v++)
            for (int j = 0; j < 2; j++) {
                double scale = fmax(fabs(df[0][v]), fabs(df[1][v]));
                ck_assert_msg(fabs(dfreq[j + 2 * v] - df[j][v]) <= 1e-9 * scale,
                              "dfreq%d/d%s at Omega = %g: %.15g, closed form %.15g", j + 1,
                              spt_param_name(m, params[v]), W, dfreq[j + 2 * v], df[j][v]);
                ck_assert_msg(fabs(dgrowth[j + 2 * v]) <= 1e-9 * scale, "dgrowth %g",
                              dgrowth[j + 2 * v]);
                ck_assert_msg(fabs(dzeta[j + 2 * v]) <= 1e-9 * scale / f[j], "dzeta %g",
                              dzeta[j + 2 * v]);
            }
    }
    spt_data_free(d);
    spt_model_free(m);
}

START_TEST(disk_spinning_frame)
{
    check_disk(DISK_SPINNING, 1);
}
END_TEST

START_TEST(disk_fixed_frame)
{
    check_disk(DISK_FIXED, 0);
}
END_TEST

/* The fixed-frame gimbal with a damper c on each hinge: in z = θx + iθy the whirl obeys
 * P(s) = Id s² + (c + i Ip Ω) s + k = 0, whose roots and their conjugates are the four
 * roots of the real problem.  The kept two (Im s > 0), with ds/db = -(∂P/∂b) / P'(s)
 * (conjugated with the root): gyroscopic and damped at once.  At rest the pair is a
 * repeated, semi-simple root, and the derivatives in Omega are the directional ones
 * ∓Ip s / (2 Id ω_d). */
static const char DISK_FIXED_DAMPED[] =
    "gravity: [0, 0, 0]\n"
    "parameters: {k: 500, Id: 0.05, Ip: 0.08, c: 0.37}\n"
    "bodies:\n"
    "  - name: gimbal\n"
    "    joint: {name: tx, parent: ground, axis: [1, 0, 0], stiffness: k, damping: c}\n"
    "  - name: housing\n"
    "    joint: {name: ty, parent: gimbal, axis: [0, 1, 0], stiffness: k, damping: c}\n"
    "  - name: disk\n"
    "    joint: {name: spin, parent: housing, axis: [0, 0, 1], speed: Omega}\n"
    "    inertia: {mass: 3, com: [0, 0, 0], I: [Id, Id, Ip, 0, 0, 0]}\n";

START_TEST(disk_fixed_damped)
{
    const double c = 0.37, Id = ID_DISK, Ip = IP_DISK, k = K_DISK;
    spt_model *m = load(DISK_FIXED_DAMPED, "disk_fixed_damped");
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    int params[3] = {0, param(m, "k"), param(m, "c")};
    const double speeds[] = {0, 20, 50, 62.017367294604227, 200};
    for (int t = 0; t < 5; t++) {
        double W = speeds[t];
        ck_assert_int_eq(spt_set_omega(d, W), SPT_OK);
        solve_full(d);
        /* the closed form: both roots of P, moved to Im s > 0, with their derivatives */
        double complex b = c + I * Ip * W, sq = csqrt(b * b - 4 * Id * k);
        double complex r[2] = {(-b + sq) / (2 * Id), (-b - sq) / (2 * Id)}, dr[2][3];
        for (int a = 0; a < 2; a++) {
            double complex dP = 2 * Id * r[a] + b;
            double complex partial[3] = {I * Ip * r[a], 1, r[a]}; /* ∂P/∂Ω, ∂P/∂k, ∂P/∂c */
            int flip = cimag(r[a]) < 0;
            for (int v = 0; v < 3; v++)
                dr[a][v] = flip ? conj(-partial[v] / dP) : -partial[v] / dP;
            if (flip)
                r[a] = conj(r[a]);
        }
        /* sorted: by frequency; at rest (equal roots) by the derivative in Omega */
        int lo = cimag(r[0]) < cimag(r[1]) || (W == 0 && cimag(dr[0][0]) < cimag(dr[1][0])) ? 0 : 1;
        double dg[6], df[6];
        ck_assert_int_eq(spt_full_sensitivity(d, 3, params, NULL, dg, df, NULL), SPT_OK);
        for (int j = 0; j < 2; j++) {
            int a = j ? 1 - lo : lo;
            ck_assert_msg(cabs(root(d, j) - r[a]) <= 1e-10 * cabs(r[a]),
                          "Omega = %g: s%d = %.15g%+.15gi, closed form %.15g%+.15gi", W, j + 1,
                          creal(root(d, j)), cimag(root(d, j)), creal(r[a]), cimag(r[a]));
            ck_assert_int_eq(spt_full_mode_kind(d, j + 1), SPT_FULL_STABLE);
            ck_assert_int_eq(spt_full_mode_repeated(d, j + 1), W == 0);
            ck_assert_int_eq(spt_full_mode_defective(d, j + 1), 0);
            for (int v = 0; v < 3; v++) {
                double complex got = CMPLX(dg[j + 2 * v], df[j + 2 * v]);
                ck_assert_msg(cabs(got - dr[a][v]) <= 1e-9 * cabs(dr[a][v]),
                              "Omega = %g: ds%d/d%s = %.15g%+.15gi, closed form %.15g%+.15gi", W,
                              j + 1, spt_param_name(m, params[v]), creal(got), cimag(got),
                              creal(dr[a][v]), cimag(dr[a][v]));
            }
        }
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The undamped frequencies of the spinning disk ignore Ĉ and are wrong by tens of per
 * cent (DESIGN Sec. 3): √((k + (Ip - Id)Ω²)/Id) against the whirl. */
START_TEST(disk_undamped_is_wrong)
{
    spt_model *m = load(DISK_SPINNING, "disk_spinning");
    spt_data *d = full_at(m, 50);
    double wu = sqrt((K_DISK + (IP_DISK - ID_DISK) * 2500) / ID_DISK);
    ck_assert_double_rel(spt_omega_n(d)[0], wu, 1e-10);
    ck_assert_double_gt(spt_gyro_ratio(d), 0.1);
    ck_assert_double_gt(fabs(spt_full_freq(d)[0] - wu), 0.08 * wu);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------- one damped degree of freedom ---- */

#define J1 0.0371
#define K1 12.7

/* s = -c/2J ± i√(K/J - c²/4J²), ζ = c / 2√(KJ), and the derivatives of the kept root
 * (Im s > 0; overdamped: the slower real root) in c, K, J. */
typedef struct {
    double complex s, s_c, s_K, s_J;
    double zeta, zeta_c, zeta_K, zeta_J;
} one_dof;

static one_dof one_dof_of(double c, double K)
{
    double J = J1, disc = K / J - c * c / (4 * J * J);
    one_dof r;
    double sig = -c / (2 * J), sig_c = -1 / (2 * J), sig_J = c / (2 * J * J);
    double disc_c = -c / (2 * J * J), disc_K = 1 / J, disc_J = -K / (J * J) + c * c / (2 * J * J * J);
    if (disc > 0) {
        double w = sqrt(disc);
        r.s = CMPLX(sig, w);
        r.s_c = CMPLX(sig_c, disc_c / (2 * w));
        r.s_K = CMPLX(0, disc_K / (2 * w));
        r.s_J = CMPLX(sig_J, disc_J / (2 * w));
    } else {
        double e = sqrt(-disc);
        r.s = sig + e;
        r.s_c = sig_c - disc_c / (2 * e);
        r.s_K = -disc_K / (2 * e);
        r.s_J = sig_J - disc_J / (2 * e);
    }
    r.zeta = disc > 0 ? c / (2 * sqrt(K * J)) : (creal(r.s) < 0 ? 1 : -1);
    r.zeta_c = disc > 0 ? 1 / (2 * sqrt(K * J)) : 0;
    r.zeta_K = disc > 0 ? -r.zeta / (2 * K) : 0;
    r.zeta_J = disc > 0 ? -r.zeta / (2 * J) : 0;
    return r;
}

/* The roots and derivatives at damping c and spring K (at q = 0, the equilibrium),
 * against the closed form; returns the kind. */
static int check_one_dof(double c, double K, double rtol)
{
    spt_model *m = load(ONE_DOF, "one_dof");
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(spt_set_param_by_name(d, "c", c), SPT_OK);
    ck_assert_int_eq(spt_set_param_by_name(d, "K", K), SPT_OK);
    ck_assert_int_eq(spt_linearize(d), SPT_OK);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    one_dof r = one_dof_of(c, K);
    ck_assert_msg(cabs(root(d, 0) - r.s) <= 1e-12 * cabs(r.s), "c = %g: s = %.17g%+.17gi, closed form %.17g%+.17gi", c,
                  creal(root(d, 0)), cimag(root(d, 0)), creal(r.s), cimag(r.s));
    ck_assert_double_eq(spt_full_freq(d)[0], cimag(root(d, 0)));
    ck_assert_double_eq(spt_full_growth(d)[0], creal(root(d, 0)));
    ck_assert_msg(fabs(spt_full_zeta(d)[0] - r.zeta) <= 1e-12, "zeta %.17g, closed form %.17g",
                  spt_full_zeta(d)[0], r.zeta);
    int params[3] = {param(m, "c"), param(m, "K"), param(m, "J")};
    double dg[3], df[3], dz[3];
    ck_assert_int_eq(spt_full_sensitivity(d, 3, params, NULL, dg, df, dz), SPT_OK);
    double complex want[3] = {r.s_c, r.s_K, r.s_J};
    double wz[3] = {r.zeta_c, r.zeta_K, r.zeta_J};
    for (int v = 0; v < 3; v++) {
        double complex got = CMPLX(dg[v], df[v]);
        ck_assert_msg(cabs(got - want[v]) <= rtol * cabs(want[v]),
                      "c = %g: ds/d%s = %.15g%+.15gi, closed form %.15g%+.15gi", c,
                      spt_param_name(m, params[v]), dg[v], df[v], creal(want[v]),
                      cimag(want[v]));
        ck_assert_msg(fabs(dz[v] - wz[v]) <= rtol * fmax(fabs(wz[v]), 1e-3 * r.zeta_c + 1e-300),
                      "dzeta/d%s = %.15g, closed form %.15g", spt_param_name(m, params[v]),
                      dz[v], wz[v]);
    }
    /* the vectors: x = y = 1/√J (xᴴ M x = 1), real positive */
    double complex x[1], y[1];
    vector(d, 0, 0, x);
    vector(d, 1, 0, y);
    ck_assert_double_rel(creal(x[0]), 1 / sqrt(J1), 1e-14);
    ck_assert_double_eq(cimag(x[0]), 0);
    ck_assert_double_rel(creal(y[0]), 1 / sqrt(J1), 1e-14);
    ck_assert_double_eq(cimag(y[0]), 0);
    ck_assert_int_eq(spt_full_mode_defective(d, 1), 0);
    int kind = spt_full_mode_kind(d, 1);
    spt_data_free(d);
    spt_model_free(m);
    return kind;
}

START_TEST(one_dof_underdamped)
{
    ck_assert_int_eq(check_one_dof(0.093, K1, 1e-12), SPT_FULL_STABLE);
    ck_assert_int_eq(check_one_dof(0.6213, K1, 1e-12), SPT_FULL_STABLE);
    /* 1e-4 below critical damping the derivative is large (ds/dc ~ 1/√(c_crit - c)) but
     * it exists */
    ck_assert_int_eq(check_one_dof(2 * sqrt(K1 * J1) * (1 - 1e-4), K1, 1e-9), SPT_FULL_STABLE);
}
END_TEST

START_TEST(one_dof_overdamped)
{
    ck_assert_int_eq(check_one_dof(3.0, K1, 1e-12), SPT_FULL_OVERDAMPED);
    ck_assert_int_eq(check_one_dof(2 * sqrt(K1 * J1) * (1 + 1e-3), K1, 1e-9),
                     SPT_FULL_OVERDAMPED);
}
END_TEST

/* Negative damping: flutter; a negative spring: divergence (its growing real root). */
START_TEST(one_dof_unstable)
{
    ck_assert_int_eq(check_one_dof(-0.093, K1, 1e-12), SPT_FULL_FLUTTER);
    ck_assert_int_eq(check_one_dof(0.093, -K1, 1e-12), SPT_FULL_DIVERGENCE);
    ck_assert_int_eq(check_one_dof(0, -K1, 1e-12), SPT_FULL_DIVERGENCE);
}
END_TEST

/* Critical damping: the two roots meet, the root is defective and its derivative does
 * not exist: SPT_EDEFECTIVE and NaN, not a number. */
START_TEST(one_dof_critical_is_defective)
{
    spt_model *m = load(ONE_DOF, "one_dof");
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    double c = 2 * sqrt(K1 * J1);
    ck_assert_int_eq(spt_set_param_by_name(d, "c", c), SPT_OK);
    ck_assert_int_eq(spt_linearize(d), SPT_OK);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    ck_assert_double_rel(creal(root(d, 0)), -c / (2 * J1), 1e-7);
    ck_assert_double_le(cimag(root(d, 0)), 1e-6 * c / J1);
    ck_assert_int_eq(spt_full_mode_defective(d, 1), 1);
    ck_assert_int_ne(spt_full_mode_kind(d, 1), SPT_FULL_FLUTTER);
    ck_assert_int_eq(spt_full_n_unstable(d), 0);
    int p = param(m, "c");
    double dq = 1, dg = 1, df = 1, dz = 1;
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, &dq, &dg, &df, &dz), SPT_EDEFECTIVE);
    ck_assert_msg(isnan(dg) && isnan(df) && isnan(dz), "defective root: %g %g %g", dg, df, dz);
    ck_assert_double_eq(dq, 0); /* the equilibrium does not move with c */
    ck_assert_ptr_nonnull(strstr(spt_data_error(d), "defective"));
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------ the 3-D model: ds/db against re-solved FD ---- */

/* Central FD of the roots of the re-solved full problem (Newton from ref's equilibrium,
 * the same branch; the modes are simple and well apart, so the sorted order holds). */
static void fd_roots(spt_data *w, const spt_data *ref, int p, double h, double complex *ds,
                     double *dzeta, double *dq)
{
    int n = spt_nfree(spt_data_model(ref));
    double b = spt_get_param(ref, p), qp[MAXN], zp[MAXN];
    double complex sp[MAXN];
    for (int sign = 1; sign >= -1; sign -= 2) {
        ck_assert_int_eq(spt_data_copy_state(w, ref), SPT_OK);
        ck_assert_int_eq(spt_set_param(w, p, b + sign * h), SPT_OK);
        solve_full(w);
        for (int j = 0; j < n; j++) {
            if (sign > 0) {
                sp[j] = root(w, j);
                zp[j] = spt_full_zeta(w)[j];
                qp[j] = spt_q(w)[j];
            } else {
                ds[j] = (sp[j] - root(w, j)) / (2 * h);
                if (dzeta)
                    dzeta[j] = (zp[j] - spt_full_zeta(w)[j]) / (2 * h);
                if (dq)
                    dq[j] = (qp[j] - spt_q(w)[j]) / (2 * h);
            }
        }
    }
}

static double step_of(double value, double h)
{
    return h * fmax(fabs(value), 0.1);
}

/* max_j |a_j - b_j| / max_j |b_j| for complex arrays. */
static double complex_rel_err(const double complex *a, const double complex *b, int n)
{
    double diff = 0, scale = 0;
    for (int j = 0; j < n; j++) {
        diff = fmax(diff, cabs(a[j] - b[j]));
        scale = fmax(scale, cabs(b[j]));
    }
    return diff / scale;
}

/* Print what the tests measure when SPT_TEST_VERBOSE is set. */
static int verbose(void)
{
    const char *v = getenv("SPT_TEST_VERBOSE");
    return v && *v && strcmp(v, "0") != 0;
}

static spt_data *mech3d(const spt_model *m)
{
    spt_data *d = full_at(m, MECH3D_OMEGA);
    ck_assert_int_eq(spt_n_unstable(d), 0);
    ck_assert_int_eq(spt_full_n_unstable(d), 0);
    /* damped and gyroscopic: Ĉ is neither 0 nor symmetric nor skew */
    const double *C = spt_gyro_matrix(d);
    int n = spt_nfree(m);
    double sym = 0, skew = 0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < n; k++) {
            sym = fmax(sym, fabs(C[i + n * k] + C[k + n * i]));
            skew = fmax(skew, fabs(C[i + n * k] - C[k + n * i]));
        }
    ck_assert_double_gt(sym, 1e-3);
    ck_assert_double_gt(skew, 1e-3);
    for (int j = 0; j < n; j++) {
        ck_assert_int_eq(spt_full_mode_kind(d, j + 1), SPT_FULL_STABLE);
        ck_assert_double_gt(spt_full_zeta(d)[j], 1e-4);
        if (verbose())
            printf("mech3d mode %d: s = %.10g%+.10gi, zeta %.6g, undamped omega %.10g\n", j + 1,
                   spt_full_growth(d)[j], spt_full_freq(d)[j], spt_full_zeta(d)[j],
                   spt_omega_n(d)[j]);
    }
    return d;
}

#define FD_TOL 1e-7

START_TEST(mech3d_sensitivity_vs_fd)
{
    spt_model *m = load(MECH3D, "mech3d");
    spt_data *d = mech3d(m), *w = spt_data_create(m);
    ck_assert_ptr_nonnull(w);
    int n = spt_nfree(m);
    ck_assert_int_eq(n, 3);
    const char *const names[] = {"Omega", "L1", "mB", "k2", "a", "kp", "c"};
    enum { NV = sizeof names / sizeof *names };
    int params[NV];
    for (int v = 0; v < NV; v++)
        params[v] = param(m, names[v]);
    double dq[3 * NV], dg[3 * NV], df[3 * NV], dz[3 * NV], dq_u[3 * NV];
    ck_assert_int_eq(spt_full_sensitivity(d, NV, params, dq, dg, df, dz), SPT_OK);
    /* the same equilibrium shift as the undamped sensitivities */
    ck_assert_int_eq(spt_sensitivity(d, NV, params, dq_u, NULL, NULL), SPT_OK);
    for (int i = 0; i < 3 * NV; i++)
        ck_assert_double_eq(dq[i], dq_u[i]);
    for (int v = 0; v < NV; v++) {
        double h = step_of(spt_get_param(d, params[v]), 1e-5);
        double complex fs[MAXN], ad[MAXN];
        double fz[MAXN], fq[MAXN];
        fd_roots(w, d, params[v], h, fs, fz, fq);
        for (int j = 0; j < n; j++)
            ad[j] = CMPLX(dg[j + n * v], df[j + n * v]);
        double e = complex_rel_err(ad, fs, n);
        if (verbose())
            printf("ds/d%-5s = [%.6g%+.6gi, %.6g%+.6gi, %.6g%+.6gi]  rel err against FD %.2e\n",
                   names[v], creal(ad[0]), cimag(ad[0]), creal(ad[1]), cimag(ad[1]),
                   creal(ad[2]), cimag(ad[2]), e);
        ck_assert_msg(e <= FD_TOL, "ds/d%s: normwise rel err %.3g against FD", names[v], e);
        /* the growth rates' derivatives on their own scale (1e-3 of the frequencies') */
        double fg[MAXN];
        for (int j = 0; j < n; j++)
            fg[j] = creal(fs[j]);
        ck_assert_array_rel("dgrowth", &dg[n * v], fg, n, 10 * FD_TOL);
        ck_assert_array_rel("dzeta", &dz[n * v], fz, n, 10 * FD_TOL);
        if (v != NV - 1) /* the equilibrium does not move with the damping */
            ck_assert_array_rel("dq", &dq[n * v], fq, n, FD_TOL);
        /* the growth rates move too (not only the frequencies) */
        ck_assert_double_gt(fabs(dg[n * v]) + fabs(dg[n * v + 1]) + fabs(dg[n * v + 2]), 0);
    }
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The FD error against h: it falls as h² (two consecutive ratios in [30, 300]), reaches
 * 1e-6 or better, then rises with round-off (as the undamped totals' step study).  In a
 * length (through the equilibrium), the speed (the gyroscopic Ĉ' ∝ Ω) and a spring;
 * not in the damping c, in which the roots are so nearly linear that the FD error is
 * round-off from h = 1e-3 on (c is checked against FD above and the closed form). */
START_TEST(mech3d_step_study)
{
    spt_model *m = load(MECH3D, "mech3d");
    spt_data *d = mech3d(m), *w = spt_data_create(m);
    ck_assert_ptr_nonnull(w);
    int n = spt_nfree(m);
    const char *const names[] = {"L1", "Omega", "k2"};
    for (int t = 0; t < 3; t++) {
        int p = param(m, names[t]);
        double dg[MAXN], df[MAXN];
        double complex ad[MAXN], fs[MAXN];
        ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, dg, df, NULL), SPT_OK);
        for (int j = 0; j < n; j++)
            ad[j] = CMPLX(dg[j], df[j]);
        enum { NSTEP = 9 };
        double err[NSTEP], h = 1e-1;
        int best = 0;
        for (int s = 0; s < NSTEP; s++, h /= 10) {
            fd_roots(w, d, p, step_of(spt_get_param(d, p), h), fs, NULL, NULL);
            err[s] = complex_rel_err(fs, ad, n);
            if (err[s] < err[best])
                best = s;
            if (verbose())
                printf("step study ds/d%s: h %8.0e rel err %10.3e\n", names[t], h, err[s]);
        }
        ck_assert_msg(err[best] <= 1e-6, "ds/d%s: best FD error %.3g", names[t], err[best]);
        int quadratic = 0;
        for (int s = 0; s + 2 <= best; s++) {
            double r1 = err[s] / err[s + 1], r2 = err[s + 1] / err[s + 2];
            quadratic |= r1 >= 30 && r1 <= 300 && r2 >= 30 && r2 <= 300;
        }
        ck_assert_msg(quadratic, "ds/d%s: no h^2 regime before the best step", names[t]);
        ck_assert_msg(err[NSTEP - 1] >= 10 * err[best], "ds/d%s: no round-off regime",
                      names[t]);
    }
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ∂Ĉ/∂b at a fixed configuration and dĈ/db through the moving equilibrium, against
 * central differences of spt_gyro_matrix. */
START_TEST(mech3d_gyro_derivatives_vs_fd)
{
    spt_model *m = load(MECH3D, "mech3d");
    spt_data *d = mech3d(m), *w = spt_data_create(m);
    ck_assert_ptr_nonnull(w);
    int n = spt_nfree(m), nn = n * n;
    const double q_arb[3] = {0.387, -0.291, 0.0731};
    const char *const names[] = {"Omega", "L1", "mB", "a", "c"};
    for (int v = 0; v < 5; v++) {
        int p = param(m, names[v]);
        double b = spt_get_param(d, p), h = step_of(b, 1e-5);
        double dC[MAXNN], Cp[MAXNN], fC[MAXNN];
        /* partial: at q_arb, not an equilibrium */
        ck_assert_int_eq(spt_data_copy_state(w, d), SPT_OK);
        memcpy(spt_q(w), q_arb, sizeof q_arb);
        ck_assert_int_eq(spt_partial_C(w, p, dC), SPT_OK);
        for (int sign = 1; sign >= -1; sign -= 2) {
            ck_assert_int_eq(spt_set_param(w, p, b + sign * h), SPT_OK);
            ck_assert_int_eq(spt_linearize(w), SPT_OK);
            for (int i = 0; i < nn; i++)
                if (sign > 0)
                    Cp[i] = spt_gyro_matrix(w)[i];
                else
                    fC[i] = (Cp[i] - spt_gyro_matrix(w)[i]) / (2 * h);
        }
        char what[64];
        snprintf(what, sizeof what, "partial dC/d%s", names[v]);
        ck_assert_array_rel(what, dC, fC, nn, FD_TOL);
        /* total: through re-solved equilibria; dq from spt_sensitivity or computed */
        double dq[MAXN], dC2[MAXNN];
        ck_assert_int_eq(spt_sensitivity(d, 1, &p, dq, NULL, NULL), SPT_OK);
        ck_assert_int_eq(spt_total_C(d, p, dq, dC), SPT_OK);
        ck_assert_int_eq(spt_total_C(d, p, NULL, dC2), SPT_OK);
        ck_assert_array_rel("total dC, dq given or not", dC2, dC, nn, 1e-13);
        for (int sign = 1; sign >= -1; sign -= 2) {
            ck_assert_int_eq(spt_data_copy_state(w, d), SPT_OK);
            ck_assert_int_eq(spt_set_param(w, p, b + sign * h), SPT_OK);
            ck_assert_int_eq(spt_equilibrium(w, NULL), SPT_OK);
            for (int i = 0; i < nn; i++)
                if (sign > 0)
                    Cp[i] = spt_gyro_matrix(w)[i];
                else
                    fC[i] = (Cp[i] - spt_gyro_matrix(w)[i]) / (2 * h);
        }
        snprintf(what, sizeof what, "total dC/d%s", names[v]);
        ck_assert_array_rel(what, dC, fC, nn, FD_TOL);
    }
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ---------------------------------------- the left/right vector identities ---- */

/* Q(s)x = 0, yᴴQ(s) = 0, the normalization, and with z = [x; s x] and w = [(sM + C)ᴴy; y]
 * the pencil's bi-orthogonality over the roots at hand (the kept ones and the
 * conjugates of the complex ones, whose vectors are the conjugates):
 *   y_kᴴ((s_j + s_k) M̂ + Ĉ) x_j = 0 and y_kᴴ(s_j s_k M̂ - K̂) x_j = 0 for j ≠ k;
 * when all 2n are at hand (no real root), the trace and determinant of the companion
 * matrix: Σ 2 Re s_j = -tr(M̂⁻¹Ĉ), Π |s_j|² = det(M̂⁻¹K̂) = Π λ_j. */
static void check_identities(spt_data *d, int gyroscopic_only)
{
    int n = spt_nfree(spt_data_model(d)), N = 0;
    const double *M = spt_mass_matrix(d), *C = spt_gyro_matrix(d), *K = spt_stiffness_matrix(d);
    double nm = norm_of(M, n), nc = norm_of(C, n), nk = norm_of(K, n);
    double complex s[2 * MAXN], x[2 * MAXN][MAXN], y[2 * MAXN][MAXN];
    for (int j = 0; j < n; j++, N++) {
        s[N] = root(d, j);
        vector(d, 0, j, x[N]);
        vector(d, 1, j, y[N]);
    }
    for (int j = 0; j < n; j++)
        if (cimag(s[j]) > 0) {
            s[N] = conj(s[j]);
            for (int i = 0; i < n; i++)
                x[N][i] = conj(x[j][i]), y[N][i] = conj(y[j][i]);
            N++;
        }
    for (int j = 0; j < n; j++) {
        double complex Mx[MAXN], Cx[MAXN], Kx[MAXN], My[MAXN], Cty[MAXN], Ky[MAXN];
        double Ct[MAXNN];
        for (int a = 0; a < n; a++)
            for (int b = 0; b < n; b++)
                Ct[a + n * b] = C[b + n * a];
        matvec(n, M, x[j], Mx), matvec(n, C, x[j], Cx), matvec(n, K, x[j], Kx);
        matvec(n, M, y[j], My), matvec(n, Ct, y[j], Cty), matvec(n, K, y[j], Ky);
        double a = cabs(s[j]), scale = a * a * nm + a * nc + nk, rx = 0, ry = 0;
        for (int i = 0; i < n; i++) {
            rx = fmax(rx, cabs(s[j] * s[j] * Mx[i] + s[j] * Cx[i] + Kx[i]));
            /* (yᴴQ)ᴴ = Qᴴ y = (s̄² M + s̄ Cᵀ + K) y */
            double complex sb = conj(s[j]);
            ry = fmax(ry, cabs(sb * sb * My[i] + sb * Cty[i] + Ky[i]));
        }
        ck_assert_msg(rx <= 1e-12 * scale, "|Q(s)x| = %.3g, scale %.3g", rx, scale);
        ck_assert_msg(ry <= 1e-12 * scale, "|yᴴQ(s)| = %.3g, scale %.3g", ry, scale);
        ck_assert_double_le(cabs(form(n, x[j], M, x[j]) - 1), 1e-13);
        ck_assert_double_le(cabs(form(n, y[j], M, y[j]) - 1), 1e-13);
        /* the largest component is real positive */
        int imax = 0;
        for (int i = 1; i < n; i++)
            if (cabs(x[j][i]) > cabs(x[j][imax]))
                imax = i;
        ck_assert_double_eq(cimag(x[j][imax]), 0);
        ck_assert_double_gt(creal(x[j][imax]), 0);
        if (gyroscopic_only)
            for (int i = 0; i < n; i++)
                ck_assert_msg(cabs(y[j][i] - x[j][i]) <= 1e-12, "Ĉ skew: y != x (mode %d)",
                              j + 1);
        /* the denominator of ds/db does not vanish for a simple root */
        double complex den = 2 * s[j] * form(n, y[j], M, x[j]) + form(n, y[j], C, x[j]);
        ck_assert_double_gt(cabs(den), 1e-3 * (2 * a * nm + nc));
    }
    for (int j = 0; j < N; j++)
        for (int k = 0; k < N; k++) {
            if (j == k)
                continue;
            double a = fmax(cabs(s[j]), cabs(s[k]));
            double complex b1 = (s[j] + s[k]) * form(n, y[k], M, x[j]) + form(n, y[k], C, x[j]);
            double complex b2 = s[j] * s[k] * form(n, y[k], M, x[j]) - form(n, y[k], K, x[j]);
            ck_assert_msg(cabs(b1) <= 1e-12 * (2 * a * nm + nc), "bi-orthogonality (%d, %d): %.3g",
                          j, k, cabs(b1));
            ck_assert_msg(cabs(b2) <= 1e-12 * (a * a * nm + nk), "bi-orthogonality K (%d, %d): %.3g",
                          j, k, cabs(b2));
        }
    if (N < 2 * n)
        return;
    /* trace and determinant of the companion matrix (M⁻¹ = Φ Φᵀ) */
    const double *phi = spt_modes(d), *lambda = spt_lambda(d);
    double tr = 0, sum = 0, det = 1, prod = 1;
    for (int j = 0; j < n; j++) {
        double complex p[MAXN];
        for (int i = 0; i < n; i++)
            p[i] = phi[i + n * j];
        tr += creal(form(n, p, C, p));
        sum += 2 * creal(s[j]);
        det *= lambda[j];
        prod *= cabs(s[j]) * cabs(s[j]);
    }
    ck_assert_msg(fabs(sum + tr) <= 1e-12 * (fabs(tr) + nc / nm), "Σ 2 Re s = %.17g, -tr = %.17g",
                  sum, -tr);
    ck_assert_double_rel(prod, det, 1e-12);
}

START_TEST(identities_damped)
{
    spt_model *m = load(MECH3D, "mech3d");
    spt_data *d = mech3d(m);
    check_identities(d, 0);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Heavy damping (c = 30): mode 1 is overdamped, a real root (the slower of its pair),
 * the others still vibrate; the identities hold and ds/db (one pass for the real root)
 * matches the re-solved FD. */
START_TEST(identities_overdamped)
{
    spt_model *m = load(MECH3D, "mech3d");
    spt_data *d = spt_data_create(m), *w = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    ck_assert_ptr_nonnull(w);
    ck_assert_int_eq(spt_set_param_by_name(d, "c", 30), SPT_OK);
    ck_assert_int_eq(spt_set_omega(d, MECH3D_OMEGA), SPT_OK);
    solve_full(d);
    ck_assert_int_eq(spt_full_mode_kind(d, 1), SPT_FULL_OVERDAMPED);
    ck_assert_double_eq(spt_full_freq(d)[0], 0);
    ck_assert_double_eq(spt_full_zeta(d)[0], 1);
    ck_assert_int_eq(spt_full_mode_kind(d, 2), SPT_FULL_STABLE);
    ck_assert_int_eq(spt_full_mode_kind(d, 3), SPT_FULL_STABLE);
    check_identities(d, 0);
    const char *const names[] = {"Omega", "L1", "c"};
    for (int v = 0; v < 3; v++) {
        int p = param(m, names[v]), n = 3;
        double dg[3], df[3], dz[3];
        ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, dg, df, dz), SPT_OK);
        ck_assert_double_eq(df[0], 0);
        ck_assert_double_eq(dz[0], 0);
        double complex fs[MAXN], ad[MAXN];
        fd_roots(w, d, p, step_of(spt_get_param(d, p), 1e-5), fs, NULL, NULL);
        for (int j = 0; j < n; j++)
            ad[j] = CMPLX(dg[j], df[j]);
        double e = complex_rel_err(ad, fs, n);
        ck_assert_msg(e <= FD_TOL, "overdamped: ds/d%s rel err %.3g against FD", names[v], e);
        ck_assert_msg(fabs(dg[0] - creal(fs[0])) <= FD_TOL * fabs(creal(fs[0])),
                      "the real root: ds/d%s = %.12g, FD %.12g", names[v], dg[0], creal(fs[0]));
    }
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Without dampers Ĉ is skew (gyroscopic, Coriolis): the roots are imaginary and y = x. */
START_TEST(identities_gyroscopic)
{
    spt_model *m = load(MECH3D, "mech3d");
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(spt_set_param_by_name(d, "c", 0), SPT_OK);
    ck_assert_int_eq(spt_set_omega(d, MECH3D_OMEGA), SPT_OK);
    solve_full(d);
    ck_assert_double_gt(spt_gyro_ratio(d), 1e-3);
    for (int j = 0; j < 3; j++) {
        ck_assert_double_le(fabs(spt_full_growth(d)[j]), 1e-12 * spt_full_freq(d)[j]);
        ck_assert_int_eq(spt_full_mode_kind(d, j + 1), SPT_FULL_STABLE);
    }
    check_identities(d, 1);
    /* and the damping ratios' derivatives are those of a conservative system: the
     * growth rates stay 0 to first order in every parameter but the damping */
    int p[2] = {param(m, "L1"), param(m, "c")};
    double dg[6], df[6];
    ck_assert_int_eq(spt_full_sensitivity(d, 2, p, NULL, dg, df, NULL), SPT_OK);
    for (int j = 0; j < 3; j++) {
        ck_assert_double_le(fabs(dg[j]), 1e-10 * fabs(df[j]) + 1e-12);
        ck_assert_double_lt(dg[3 + j], 0); /* damping makes every mode decay */
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ----------------------------------- the paper's pendulums: Ĉ = 0 exactly ---- */

/* Ĉ = 0: s_j = i ω_j and x_j = y_j = φ_j bit for bit, the derivatives those of
 * spt_sensitivity (dfreq = dω/db, dgrowth = 0). */
static void check_undamped_equal(spt_data *d, int p)
{
    int n = spt_nfree(spt_data_model(d));
    ck_assert_double_eq(spt_gyro_norm(d), 0);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    const double *om = spt_omega_n(d), *lam = spt_lambda(d), *phi = spt_modes(d);
    const double *X = spt_full_vectors(d, 0), *Y = spt_full_vectors(d, 1);
    for (int j = 0; j < n; j++) {
        double complex s = root(d, j);
        if (lam[j] >= 0) {
            ck_assert_double_eq(creal(s), 0);
            ck_assert_double_eq(cimag(s), om[j]);
            ck_assert_double_eq(spt_full_zeta(d)[j], 0);
            ck_assert(!signbit(spt_full_zeta(d)[j])); /* no -0 to print */
        } else {
            ck_assert_double_eq(creal(s), -om[j]); /* ω = -√(-λ): the growth rate */
            ck_assert_double_eq(cimag(s), 0);
        }
        for (int i = 0; i < n; i++) {
            ck_assert_double_eq(X[2 * (i + n * j)], phi[i + n * j]);
            ck_assert_double_eq(X[2 * (i + n * j) + 1], 0);
            ck_assert_double_eq(Y[2 * (i + n * j)], phi[i + n * j]);
            ck_assert_double_eq(Y[2 * (i + n * j) + 1], 0);
        }
    }
    ck_assert_int_eq(spt_full_n_unstable(d), spt_n_unstable(d));
    double dl[MAXN], dw[MAXN], dg[MAXN], df[MAXN];
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, dl, dw), SPT_OK);
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, dg, df, NULL), SPT_OK);
    for (int j = 0; j < n; j++) {
        if (lam[j] >= 0) {
            ck_assert_msg(tu_rel_err(df[j], dw[j]) <= 1e-11, "dfreq %.17g, domega %.17g",
                          df[j], dw[j]);
            ck_assert_double_le(fabs(dg[j]), 1e-12 * fabs(dw[j]));
        } else {
            /* s = √(-λ): ds/db = -dλ/db / 2s */
            ck_assert_double_rel(dg[j], -dl[j] / (2 * creal(root(d, j))), 1e-11);
            ck_assert_double_eq(df[j], 0);
        }
    }
}

START_TEST(paper_pendulums_exact)
{
    const char *const files[] = {"examples/simple_pendulum.yaml", "examples/double_pendulum.yaml"};
    const char *const lengths[] = {"L", "L1"};
    const double speeds[2][5] = {{0.5, 2.0, 3.8, 4.5, 6.0}, {0.5, 1.8948, 2.5, 3.0, 5.0}};
    for (int f = 0; f < 2; f++) {
        spt_error err;
        spt_model *m = spt_load_model(files[f], &err);
        ck_assert_msg(m != NULL, "%s: %s", files[f], err.text);
        spt_data *d = spt_data_create(m);
        ck_assert_ptr_nonnull(d);
        for (int t = 0; t < 5; t++) {
            ck_assert_int_eq(spt_set_omega(d, speeds[f][t]), SPT_OK);
            ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
            check_undamped_equal(d, param(m, lengths[f]));
            ck_assert_int_eq(spt_full_n_unstable(d), 0);
        }
        /* the straight-down branch past the critical speed: divergence, as λ < 0 says */
        spt_solve_options o;
        spt_solve_default_options(&o);
        o.stable_branch = 0;
        ck_assert_int_eq(spt_set_omega(d, 5.5), SPT_OK);
        for (int i = 0; i < spt_nfree(m); i++)
            spt_q(d)[i] = 0;
        ck_assert_int_eq(spt_equilibrium(d, &o), SPT_OK);
        ck_assert_int_ge(spt_n_unstable(d), 1);
        check_undamped_equal(d, param(m, lengths[f]));
        ck_assert_int_eq(spt_full_mode_kind(d, 1), SPT_FULL_DIVERGENCE);
        spt_data_free(d);
        spt_model_free(m);
    }
}
END_TEST

/* At the simple pendulum's critical speed λ = 0: the roots ±√(-λ) meet at 0, the root is
 * defective (dω/db is infinite there). */
START_TEST(pendulum_critical_speed_is_defective)
{
    spt_error err;
    spt_model *m = spt_load_model("examples/simple_pendulum.yaml", &err);
    ck_assert_ptr_nonnull(m);
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(spt_set_omega(d, sqrt(1.5 * 9.80665)), SPT_OK);
    spt_q(d)[0] = 0;
    ck_assert_int_eq(spt_linearize(d), SPT_OK);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    ck_assert_double_le(cabs(root(d, 0)), 1e-7);
    ck_assert_int_eq(spt_full_mode_defective(d, 1), 1);
    ck_assert_int_eq(spt_full_mode_kind(d, 1) == SPT_FULL_STABLE ||
                         spt_full_mode_kind(d, 1) == SPT_FULL_OVERDAMPED,
                     1);
    int p = param(m, "m");
    double dg = 0, df = 0;
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, &dg, &df, NULL), SPT_EDEFECTIVE);
    ck_assert(isnan(dg) && isnan(df));
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------- Ĉ = 0: the roots' derivatives from the undamped ones ---- */

/* Where Ĉ = 0 a simple root's ds/db is -dλ/db / 2s (full_sensitivity.c, from the last
 * spt_sensitivity when it matches, else from one pass of its own): the same bits either
 * way, whichever call came first. */
static void full_derivatives(spt_data *d, int np, const int *p, int undamped_first,
                             double *dg, double *df, double *dz)
{
    double dq[MAXN * 3], dl[MAXN * 3];
    ck_assert_int_le(np, 3);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    if (undamped_first)
        ck_assert_int_eq(spt_sensitivity(d, np, p, dq, dl, NULL), SPT_OK);
    if (undamped_first == 2) /* the sweep's call: the undamped dq* / db given */
        ck_assert_int_eq(spt_full_sensitivity_given(d, np, p, dq, dg, df, dz), SPT_OK);
    else
        ck_assert_int_eq(spt_full_sensitivity(d, np, p, NULL, dg, df, dz), SPT_OK);
}

START_TEST(undamped_roots_same_bits_either_order)
{
    spt_error err;
    spt_model *m = spt_load_model("examples/double_pendulum.yaml", &err);
    ck_assert_msg(m != NULL, "%s", err.text);
    int p[3] = {param(m, "L1"), param(m, "L2"), 0};
    const double speeds[] = {0.5, 2.5, 3.5, 5.0}; /* below and past the chain's bifurcation */
    for (size_t t = 0; t < sizeof speeds / sizeof *speeds; t++) {
        double g[3][6], f[3][6], z[3][6];
        for (int order = 0; order < 3; order++) {
            spt_data *d = spt_data_create(m);
            ck_assert_ptr_nonnull(d);
            ck_assert_int_eq(spt_set_omega(d, speeds[t]), SPT_OK);
            ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
            ck_assert_double_eq(spt_gyro_norm(d), 0);
            full_derivatives(d, 3, p, order, g[order], f[order], z[order]);
            spt_data_free(d);
        }
        for (int k = 0; k < 6; k++)
            for (int order = 1; order < 3; order++) {
                ck_assert_msg(memcmp(&f[order][k], &f[0][k], sizeof(double)) == 0,
                              "dfreq at Omega = %g: %.17g against %.17g", speeds[t],
                              f[order][k], f[0][k]);
                ck_assert(memcmp(&g[order][k], &g[0][k], sizeof(double)) == 0);
                ck_assert(memcmp(&z[order][k], &z[0][k], sizeof(double)) == 0);
                ck_assert_double_eq(g[order][k], 0);
            }
    }
    spt_model_free(m);
}
END_TEST

/* The record is of spt_sensitivity's own dq* / db: a caller's other shift (here twice
 * it) gets the derivative along that one, as without a record. */
START_TEST(undamped_record_only_for_its_shift)
{
    spt_error err;
    spt_model *m = spt_load_model("examples/double_pendulum.yaml", &err);
    ck_assert_msg(m != NULL, "%s", err.text);
    int p = param(m, "L1");
    double f[2][2], g[2][2], dq[2], dl[2];
    for (int recorded = 0; recorded < 2; recorded++) {
        spt_data *d = full_at(m, 3.5);
        ck_assert_int_eq(spt_sensitivity(d, 1, &p, dq, recorded ? dl : NULL, NULL), SPT_OK);
        ck_assert_double_gt(fabs(dq[0]), 1e-3);
        dq[0] *= 2, dq[1] *= 2;
        ck_assert_int_eq(spt_full_sensitivity_given(d, 1, &p, dq, g[recorded], f[recorded], NULL),
                         SPT_OK);
        spt_data_free(d);
    }
    for (int j = 0; j < 2; j++)
        ck_assert_msg(f[1][j] == f[0][j] && g[1][j] == g[0][j],
                      "dfreq%d along 2 dq*/dL1: %.17g, without the record %.17g", j + 1,
                      f[1][j], f[0][j]);
    spt_model_free(m);
}
END_TEST

/* The record of a spt_sensitivity belongs to its linearization.  A bob with its own
 * inertia hangs straight down below its critical speed (about 3.3 rad/s), where dq* / dl
 * is 0 at every speed while dλ/dl is not the same (the centrifugal stiffness is not
 * proportional to M̂, as it is for slender rods): only the linearization's serial number
 * tells an old record from the new state (a re-solve, or the sweep pair's copy of the
 * branch's point), and the full derivatives must be those of a fresh workspace, bit for
 * bit. */
static const char BOB[] =
    "parameters: {m: 2.385, l: 0.913}\n"
    "bodies:\n" FX_YAML_SHAFT
    "  - name: bob\n"
    "    joint: {name: theta, parent: shaft, axis: [0, 1, 0]}\n"
    "    inertia: {mass: m, com: [0, 0, -l], I: [0.0517, 0.0433, 0.0291, 0, 0, 0]}\n";

/* d's full dfreq / dl (its record from another state, if any) against a fresh
 * workspace's at d's speed; returns it. */
static double check_fresh(const spt_model *m, spt_data *d, int p)
{
    double g0, f0, g1, f1, dq = 1;
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, &dq, &g0, &f0, NULL), SPT_OK);
    ck_assert_double_eq(dq, 0);
    ck_assert(!signbit(dq));
    spt_data *e = spt_data_create(m);
    ck_assert_ptr_nonnull(e);
    ck_assert_int_eq(spt_set_omega(e, spt_get_param(d, 0)), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(e, NULL), SPT_OK);
    ck_assert_int_eq(spt_full_modes(e), SPT_OK);
    ck_assert_int_eq(spt_full_sensitivity(e, 1, &p, NULL, &g1, &f1, NULL), SPT_OK);
    ck_assert_msg(f0 == f1 && g0 == g1, "Omega = %g: dfreq %.17g, fresh %.17g",
                  spt_get_param(d, 0), f0, f1);
    spt_data_free(e);
    return f0;
}

/* spt_sensitivity along l at the speed: its dq* / dl (0) and dλ/dl. */
static double record(spt_data *d, int p)
{
    double dq = 1, dl;
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, &dq, &dl, NULL), SPT_OK);
    ck_assert_double_eq(dq, 0);
    ck_assert(!signbit(dq));
    return dl;
}

START_TEST(undamped_record_is_not_stale)
{
    spt_model *m = load(BOB, "bob");
    int p = param(m, "l");
    /* a re-solve at another speed */
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(spt_set_omega(d, 1.0), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double dl1 = record(d, p);
    ck_assert_int_eq(spt_set_omega(d, 2.0), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    double dl2 = record(d, p), w2 = spt_omega_n(d)[0];
    ck_assert_int_eq(spt_set_omega(d, 1.0), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    record(d, p);
    ck_assert_int_eq(spt_set_omega(d, 2.0), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    /* the test can tell: the record at 1 rad/s would give another dfreq at 2 */
    ck_assert_double_gt(fabs(dl1 - dl2), 1e-3 * fabs(dl2));
    ck_assert_double_rel(check_fresh(m, d, p), dl2 / (2 * w2), 1e-14);
    /* the sweep pair: below the critical speed the stable point is a copy of the
     * branch's, linearization included */
    spt_branch *b = spt_branch_create(m);
    ck_assert_ptr_nonnull(b);
    ck_assert_int_eq(spt_branch_sweep_point(b, d, 1.0), SPT_OK);
    record(d, p);
    ck_assert_int_eq(spt_branch_sweep_point(b, d, 2.0), SPT_OK);
    ck_assert_int_eq(spt_branch_parted(b), 0);
    ck_assert_double_rel(check_fresh(m, d, p), dl2 / (2 * w2), 1e-14);
    spt_branch_free(b);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Ĉ = 0 but Ĉ' is not skew: a damper whose coefficient c is 0 at the nominal part moves
 * with c.  The hanging rod's root s = iω then moves by ds/dc = -φᵀ(∂Ĉ/∂c)φ / 2 =
 * -1 / (2 M̂), M̂ = m L² / 3 (a damping rate; the frequency does not move), which the
 * undamped derivative (0) would miss; with the damper's coefficient a constant 0 the
 * same root's growth stays 0 and its dfreq is the undamped dω/dc. */
static const char PENDULUM_ZERO_DAMPER[] =
    "parameters: {m: 2.385, L: 0.913, c: 0}\n"
    "bodies:\n" FX_YAML_SHAFT
    "  - name: bar\n"
    "    joint: {name: theta, parent: shaft, axis: [0, 1, 0], damping: c}\n"
    "    rod: {mass: m, length: L, direction: [0, 0, -1]}\n";

START_TEST(zero_damper_moving_with_a_parameter)
{
    spt_model *m = load(PENDULUM_ZERO_DAMPER, "pendulum_zero_damper");
    int p[2] = {param(m, "c"), param(m, "L")};
    double mass = 2.385, L = 0.913;
    for (int undamped_first = 0; undamped_first < 2; undamped_first++) {
        spt_data *d = full_at(m, 2.0);
        ck_assert_double_eq(spt_gyro_norm(d), 0);
        double g[2], f[2], z[2], dl[2], dw[2];
        if (undamped_first)
            ck_assert_int_eq(spt_sensitivity(d, 2, p, NULL, dl, dw), SPT_OK);
        ck_assert_int_eq(spt_full_sensitivity(d, 2, p, NULL, g, f, z), SPT_OK);
        ck_assert_double_rel(g[0], -3 / (2 * mass * L * L), 1e-12);
        ck_assert_double_le(fabs(f[0]), 1e-12);
        ck_assert_double_rel(z[0], 3 / (2 * mass * L * L) / spt_full_freq(d)[0], 1e-12);
        /* and along L, which moves no damper, the root's growth rate stays 0 */
        ck_assert_double_le(fabs(g[1]), 1e-12 * fabs(f[1]));
        spt_data_free(d);
    }
    spt_model_free(m);
}
END_TEST

/* Ĉ = 0 and a cluster that Ĉ' splits: the gimbal-mounted disk at rest has one repeated
 * pair, and its slopes along Omega are ±Ip / 2Id (+1 and -1 of the spinning frame: the
 * Campbell diagram's whirl split), which no undamped derivative has: with the undamped
 * record present the cluster keeps its own passes. */
START_TEST(cluster_split_by_gyroscopic_derivative)
{
    spt_model *m = load(DISK_SPINNING, "disk_spinning");
    spt_data *d = full_at(m, 0);
    ck_assert_double_eq(spt_gyro_norm(d), 0);
    ck_assert_int_eq(spt_full_mode_repeated(d, 1), 1);
    int p = 0;
    double dl[2], g[2], f[2];
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, dl, NULL), SPT_OK);
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, g, f, NULL), SPT_OK);
    whirl w = whirl_of(0);
    ck_assert_double_rel(f[0], w.f_W - 1, 1e-9);
    ck_assert_double_rel(f[1], w.b_W + 1, 1e-9);
    ck_assert_double_gt(fabs(f[1] - f[0]), 0.3); /* 2 - 2 Ip / 2Id apart */
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------------ bad input ---- */

START_TEST(full_errors)
{
    spt_model *m = load(ONE_DOF, "one_dof");
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    int p = param(m, "c"), bad = 99;
    double out[4];
    /* NULL workspace */
    ck_assert_int_eq(spt_full_modes(NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_full_sensitivity(NULL, 1, &p, NULL, out, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_C(NULL, p, out), SPT_EINVAL);
    ck_assert_int_eq(spt_total_C(NULL, p, NULL, out), SPT_EINVAL);
    ck_assert_ptr_null(spt_full_s(NULL));
    ck_assert_ptr_null(spt_full_freq(NULL));
    ck_assert_ptr_null(spt_full_growth(NULL));
    ck_assert_ptr_null(spt_full_zeta(NULL));
    ck_assert_ptr_null(spt_full_vectors(NULL, 0));
    ck_assert_int_eq(spt_full_n_unstable(NULL), 0);
    ck_assert_int_eq(spt_full_mode_kind(NULL, 1), -1);
    ck_assert_int_eq(spt_full_mode_defective(NULL, 1), 0);
    ck_assert_int_eq(spt_full_mode_repeated(NULL, 1), 0);
    /* before any linearization, and before spt_full_modes */
    ck_assert_int_eq(spt_full_modes(d), SPT_EINVAL);
    ck_assert_ptr_nonnull(strstr(spt_data_error(d), "linearization"));
    ck_assert_int_eq(spt_full_mode_kind(d, 1), -1);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, out, NULL, NULL), SPT_EINVAL);
    ck_assert_ptr_nonnull(strstr(spt_data_error(d), "spt_full_modes"));
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    /* bad arguments */
    ck_assert_int_eq(spt_full_sensitivity(d, -1, &p, NULL, out, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_full_sensitivity(d, 1, NULL, NULL, out, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &bad, NULL, out, NULL, NULL), SPT_EINVAL);
    ck_assert_ptr_nonnull(strstr(spt_data_error(d), "out of range"));
    ck_assert_int_eq(spt_full_sensitivity(d, 0, NULL, NULL, NULL, NULL, NULL), SPT_OK);
    ck_assert_int_eq(spt_partial_C(d, bad, out), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_C(d, -1, out), SPT_EINVAL);
    ck_assert_int_eq(spt_partial_C(d, p, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_total_C(d, bad, NULL, out), SPT_EINVAL);
    ck_assert_int_eq(spt_total_C(d, p, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_full_mode_kind(d, 0), -1);
    ck_assert_int_eq(spt_full_mode_kind(d, 2), -1);
    ck_assert_int_eq(spt_full_mode_defective(d, 2), 0);
    ck_assert_int_eq(spt_full_mode_repeated(d, 0), 0);
    /* a new parameter value or a moved q invalidates the modes */
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    ck_assert_int_eq(spt_set_param(d, p, 0.1), SPT_OK);
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, out, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_full_modes(d), SPT_EINVAL);
    ck_assert_int_eq(spt_linearize(d), SPT_OK);
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, out, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    spt_q(d)[0] += 1e-3;
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, out, NULL, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_full_modes(d), SPT_EINVAL);
    /* the status text */
    ck_assert_ptr_nonnull(strstr(spt_strerror(SPT_EDEFECTIVE), "defective"));
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A larger problem: a non-planar chain of 12 sprung and damped links (24 roots, the
 * QR algorithm on 24 x 24): every mode stable and sorted, ds/dL against the re-solved
 * FD. */
START_TEST(full_chain_many_modes)
{
    char text[8192];
    size_t used = (size_t)snprintf(text, sizeof text,
                                   "parameters: {L: 0.5, c: 0.013}\n"
                                   "bodies:\n"
                                   "  - name: shaft\n"
                                   "    joint: {name: spin, parent: ground, axis: [0, 0, 1], "
                                   "speed: Omega}\n");
    enum { LINKS = 12 };
    for (int i = 0; i < LINKS; i++)
        used += (size_t)snprintf(text + used, sizeof text - used,
                                 "  - name: link%d\n"
                                 "    joint: {name: q%d, parent: %s%.0d, at: [0, 0, %s], axis: [%d, %d, 0], "
                                 "stiffness: 25, damping: c}\n"
                                 "    rod: {mass: 0.731, length: L, direction: [0, 0, -1]}\n",
                                 i + 1, i + 1, i ? "link" : "shaft", i ? i : 0,
                                 i ? "-L" : "0", i % 2, 1 - i % 2);
    ck_assert_uint_lt(used, sizeof text);
    spt_model *m = load(text, "chain");
    ck_assert_int_eq(spt_nfree(m), LINKS);
    spt_data *d = full_at(m, 3.0);
    int n = LINKS;
    for (int j = 0; j < n; j++) {
        ck_assert_int_eq(spt_full_mode_kind(d, j + 1), SPT_FULL_STABLE);
        if (j)
            ck_assert_double_ge(spt_full_freq(d)[j], spt_full_freq(d)[j - 1]);
    }
    int p = param(m, "L");
    double dg[LINKS], df[LINKS];
    ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, dg, df, NULL), SPT_OK);
    /* against FD of the re-solved problem */
    spt_data *w = spt_data_create(m);
    ck_assert_ptr_nonnull(w);
    double h = 1e-6, b = spt_get_param(d, p);
    double complex sp[LINKS], fs[LINKS], ad[LINKS];
    for (int sign = 1; sign >= -1; sign -= 2) {
        ck_assert_int_eq(spt_data_copy_state(w, d), SPT_OK);
        ck_assert_int_eq(spt_set_param(w, p, b + sign * h), SPT_OK);
        solve_full(w);
        for (int j = 0; j < n; j++)
            if (sign > 0)
                sp[j] = root(w, j);
            else
                fs[j] = (sp[j] - root(w, j)) / (2 * h);
    }
    for (int j = 0; j < n; j++)
        ad[j] = CMPLX(dg[j], df[j]);
    double e = complex_rel_err(ad, fs, n);
    ck_assert_msg(e <= 1e-6, "chain: ds/dL rel err %.3g", e);
    spt_data_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------- the skew-symmetric solver ---- */

/* spti_skew_eigen on random skew matrices (and rank-deficient ones, with zero roots)
 * against LAPACK's dgeev: the roots ±iσ, A z = iσ z, and Z orthogonal.  The sizes take
 * every path of skew.c: the vectors' reflectors one at a time (N < 48) and in blocks of
 * 12, whole (N = 50: 48 reflectors) and with a last block of 2 (N = 76) and 6 (N = 140),
 * and every remainder of the reduction's four columns at a time. */
START_TEST(skew_eigen_vs_dgeev)
{
    enum { NMAX = 140 };
    static double A[NMAX * NMAX], W[NMAX * NMAX], Z[NMAX * NMAX], UV[NMAX * NMAX / 2];
    static double scratch[NMAX * NMAX], sigma[NMAX / 2], wr[NMAX], wi[NMAX], opt[1];
    static double work[64 * NMAX];
    unsigned long seed = 12345;
    const int sizes[] = {2, 4, 6, 10, 24, 40, 50, 76, 140};
    for (size_t t = 0; t < 2 * sizeof sizes / sizeof *sizes; t++) {
        int N = sizes[t / 2], deficient = t % 2;
        ck_assert_int_le(spti_skew_scratch(N), NMAX * NMAX);
        for (int j = 0; j < N; j++) {
            A[j + N * j] = 0;
            for (int i = j + 1; i < N; i++) {
                seed = seed * 6364136223846793005UL + 1442695040888963407UL;
                double x = (double)(seed >> 11) / 9007199254740992.0 - 0.5;
                /* rank-deficient: rows and columns 0 and 1 zero, a zero pair */
                if (deficient && (i < 2 || j < 2))
                    x = 0;
                A[i + N * j] = x, A[j + N * i] = -x;
            }
        }
        double norm = 0;
        for (int i = 0; i < N * N; i++)
            norm = fmax(norm, fabs(A[i]));
        memcpy(W, A, sizeof(double) * (size_t)(N * N));
        ck_assert_int_eq(spti_skew_eigen(N, W, sigma, Z, UV, scratch), 0);
        for (int k = 0; k < N / 2; k++) {
            ck_assert_double_ge(sigma[k], 0);
            if (k)
                ck_assert_double_le(sigma[k], sigma[k - 1]);
            /* A (zr + i zi) = i σ (zr + i zi): A zr = -σ zi and A zi = σ zr */
            const double *zr = &Z[(size_t)N * 2 * k], *zi = zr + N;
            double res = 0, len = 0;
            for (int i = 0; i < N; i++) {
                double ar = 0, ai = 0;
                for (int c = 0; c < N; c++)
                    ar += A[i + N * c] * zr[c], ai += A[i + N * c] * zi[c];
                res = fmax(res, fabs(ar + sigma[k] * zi[i]) + fabs(ai - sigma[k] * zr[i]));
                len += zr[i] * zr[i] + zi[i] * zi[i];
            }
            ck_assert_msg(res <= 1e-13 * N * norm, "N %d pair %d: residual %g", N, k, res);
            ck_assert_double_eq_tol(len, 1, 1e-13);
        }
        if (deficient)
            ck_assert_double_le(sigma[N / 2 - 1], 1e-14 * norm);
        for (int a = 0; a < N; a++)
            for (int b = 0; b < N; b++) {
                double dot = 0;
                for (int i = 0; i < N; i++)
                    dot += Z[i + (size_t)N * a] * Z[i + (size_t)N * b];
                ck_assert_double_eq_tol(dot, a == b ? 0.5 : 0, 1e-13);
            }
        /* the roots against dgeev's: the positive imaginary parts, descending */
        memcpy(W, A, sizeof(double) * (size_t)(N * N));
        ck_assert_int_eq(LAPACKE_dgeev_work(LAPACK_COL_MAJOR, 'N', 'N', N, W, N, wr, wi, opt, 1,
                                            opt, 1, work, 64 * NMAX),
                         0);
        double pos[NMAX];
        int np = 0;
        for (int k = 0; k < N; k++) {
            ck_assert_double_le(fabs(wr[k]), 1e-13 * N * norm);
            if (wi[k] > 1e-13 * N * norm)
                pos[np++] = wi[k];
        }
        ck_assert_int_eq(np, deficient ? N / 2 - 1 : N / 2); /* one zero pair */
        for (int a = 0; a < np; a++)
            for (int b = a + 1; b < np; b++)
                if (pos[b] > pos[a]) {
                    double x = pos[a];
                    pos[a] = pos[b], pos[b] = x;
                }
        for (int k = 0; k < np; k++)
            ck_assert_double_eq_tol(sigma[k], pos[k], 1e-13 * N * norm);
    }
}
END_TEST

/* The full problem takes the skew solver where no joint has a damper (and K̂ > 0),
 * dgeev where one has: a damping of 1e-200 (no physical difference) switches the path,
 * and the roots, vectors and sensitivities agree. */
START_TEST(skew_and_general_paths_agree)
{
    static const char tpl[] =
        "parameters: {L: 0.5, c: %s}\n"
        "bodies:\n"
        "  - name: shaft\n"
        "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
        "  - name: a\n"
        "    joint: {name: qa, parent: shaft, axis: [1, 0, 0], stiffness: 25, damping: c}\n"
        "    rod: {mass: 0.7, length: L, direction: [0, 0, -1]}\n"
        "  - name: b\n"
        "    joint: {name: qb, parent: a, at: [0, 0, -L], axis: [0, 1, 0], stiffness: 19}\n"
        "    rod: {mass: 0.5, length: L, direction: [0, 0, -1]}\n"
        "    inertia: {mass: 0.2, com: [0.05, 0, -0.3], I: [0.01, 0.02, 0.03, 0, 0, 0]}\n"
        "  - name: c\n"
        "    joint: {name: qc, parent: b, at: [0.1, 0, -L], axis: [1, 0, 1], stiffness: 14}\n"
        "    rod: {mass: 0.3, length: L, direction: [0, 0, -1]}\n";
    char text[2][2048];
    snprintf(text[0], sizeof text[0], tpl, "0");
    snprintf(text[1], sizeof text[1], tpl, "1e-200");
    spt_model *m[2] = {load(text[0], "skew"), load(text[1], "general")};
    enum { N3 = 3 };
    for (double W = 0.5; W < 6; W += 1.7) {
        spt_data *d[2] = {full_at(m[0], W), full_at(m[1], W)};
        double dg[2][N3], df[2][N3];
        for (int k = 0; k < 2; k++) {
            int p = param(m[k], "L");
            ck_assert_int_eq(spt_full_sensitivity(d[k], 1, &p, NULL, dg[k], df[k], NULL), SPT_OK);
        }
        double scale = cabs(root(d[0], N3 - 1));
        for (int j = 0; j < N3; j++) {
            ck_assert_int_eq(spt_full_mode_kind(d[0], j + 1), SPT_FULL_STABLE);
            double complex s0 = root(d[0], j), s1 = root(d[1], j);
            ck_assert_msg(cabs(s0 - s1) <= 1e-13 * scale, "W %g mode %d: %.17g%+.17gi vs %.17g%+.17gi",
                          W, j, creal(s0), cimag(s0), creal(s1), cimag(s1));
            ck_assert_double_eq(creal(s0), 0); /* the skew solver's roots are imaginary */
            /* the vectors, each normalized with its largest component real positive */
            for (int left = 0; left < 2; left++)
                for (int i = 0; i < 2 * N3; i++)
                    ck_assert_double_eq_tol(spt_full_vectors(d[0], left)[2 * N3 * j + i],
                                            spt_full_vectors(d[1], left)[2 * N3 * j + i], 1e-11);
            ck_assert_double_eq_tol(df[0][j], df[1][j], 1e-11 * (1 + fabs(df[1][j])));
            ck_assert_double_eq_tol(dg[0][j], dg[1][j], 1e-11 * (1 + fabs(df[1][j])));
        }
        spt_data_free(d[0]);
        spt_data_free(d[1]);
    }
    spt_model_free(m[0]);
    spt_model_free(m[1]);
}
END_TEST

Suite *full_suite(void)
{
    Suite *s = suite_create("full");
    TCase *tc = tcase_create("gyroscopic_disk");
    tcase_add_test(tc, disk_spinning_frame);
    tcase_add_test(tc, disk_fixed_frame);
    tcase_add_test(tc, disk_fixed_damped);
    tcase_add_test(tc, disk_undamped_is_wrong);
    suite_add_tcase(s, tc);
    tc = tcase_create("one_damped_dof");
    tcase_add_test(tc, one_dof_underdamped);
    tcase_add_test(tc, one_dof_overdamped);
    tcase_add_test(tc, one_dof_unstable);
    tcase_add_test(tc, one_dof_critical_is_defective);
    suite_add_tcase(s, tc);
    tc = tcase_create("sensitivity_3d");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, mech3d_sensitivity_vs_fd);
    tcase_add_test(tc, mech3d_step_study);
    tcase_add_test(tc, mech3d_gyro_derivatives_vs_fd);
    tcase_add_test(tc, full_chain_many_modes);
    suite_add_tcase(s, tc);
    tc = tcase_create("identities");
    tcase_add_test(tc, identities_damped);
    tcase_add_test(tc, identities_gyroscopic);
    tcase_add_test(tc, identities_overdamped);
    suite_add_tcase(s, tc);
    tc = tcase_create("undamped");
    tcase_add_test(tc, paper_pendulums_exact);
    tcase_add_test(tc, pendulum_critical_speed_is_defective);
    tcase_add_test(tc, undamped_roots_same_bits_either_order);
    tcase_add_test(tc, undamped_record_is_not_stale);
    tcase_add_test(tc, undamped_record_only_for_its_shift);
    tcase_add_test(tc, zero_damper_moving_with_a_parameter);
    tcase_add_test(tc, cluster_split_by_gyroscopic_derivative);
    suite_add_tcase(s, tc);
    tc = tcase_create("skew");
    tcase_add_test(tc, skew_eigen_vs_dgeev);
    tcase_add_test(tc, skew_and_general_paths_agree);
    suite_add_tcase(s, tc);
    tc = tcase_create("full_errors");
    tcase_add_test(tc, full_errors);
    suite_add_tcase(s, tc);
    return s;
}
