/* Closed kinematic loops (DESIGN Sec. 9): the Porter governor and the bifilar absorber
 * against their closed forms, a tree closed on itself redundantly against the tree, the
 * rank of planar loops written in 3-D, a singular configuration, the assembly, every
 * total derivative (dq* / db, dmu/db, dlambda/db) against central differences of the
 * re-solved loop model with loop-geometry parameters among the design variables, Φ_q and
 * H of the vector duals against the scalar dual's, the errors of the calls, and the
 * command. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "src/solve/kkt.h"
#include "suites.h"
#include "tests/csv.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

#define PORTER "examples/porter_governor.yaml"
#define BIFILAR "examples/bifilar_absorber.yaml"

static int param(const spt_model *m, const char *name)
{
    int i = spt_param_index(m, name);
    ck_assert_msg(i > 0, "no parameter '%s'", name);
    return i;
}

static void solve(spt_data *d, double omega)
{
    ck_assert_int_eq(spt_set_omega(d, omega), SPT_OK);
    int status = spt_equilibrium(d, NULL);
    ck_assert_msg(status == SPT_OK, "Omega = %g: %s", omega, spt_data_error(d));
}

/* The Porter governor above its critical speed: the arm angle, the sleeve's travel and
 * the frequency (DESIGN Sec. 9). */
static void porter_closed_form(double m, double M, double l, double W, double *alpha,
                               double *s, double *w)
{
    double c = (m + M) * FX_G / (m * W * W * l), s2 = 1 - c * c;
    *alpha = atan2(sqrt(s2), c);
    *s = 2 * l * c;
    *w = sqrt(m * W * W * s2 / (m + 2 * M * s2));
}

/* ------------------------------------------------------- Porter governor ---- */

START_TEST(porter_closed_forms)
{
    spt_model *m = fx_load_file(PORTER);
    ck_assert_int_eq(spt_nfree(m), 5);
    ck_assert_int_eq(spt_nloop(m), 2);
    ck_assert_int_eq(spt_nconstraint(m), 6);
    spt_data *d = spt_data_create(m);
    /* two planar loops in 3-D: 6 equations of rank 4 */
    ck_assert_int_eq(spt_constraint_rank(d), 4);
    ck_assert_int_eq(spt_ndof(d), 1);
    const double speeds[] = {13.5, 16, 20, 30, 45, 80};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double W = speeds[k], alpha, s, w;
        porter_closed_form(1, 4, 0.3, W, &alpha, &s, &w);
        solve(d, W);
        const double *q = spt_q(d);
        /* a1, a2, s, b1, b2: both arms and both links at alpha */
        for (int i = 0; i < 5; i++)
            ck_assert_rel_at(q[i], i == 2 ? s : alpha, 1e-10, "q", W);
        ck_assert_rel_at(spt_omega_n(d)[0], w, 1e-10, "freq1", W);
        ck_assert_rel_at(spt_lambda(d)[0], w * w, 1e-10, "lambda1", W);
        ck_assert_int_eq(spt_n_unstable(d), 0);
        /* the links are in tension T = M g / (2 cos alpha); the force on a link at its
         * end is -mu, along the link (sin a, 0, cos a) from the sleeve to the ball */
        const double *mu = spt_constraint_forces(d);
        ck_assert_ptr_nonnull(mu);
        double T = 4 * FX_G / (2 * cos(alpha));
        for (int side = 0; side < 2; side++) {
            const double *f = &mu[3 * side];
            double sx = side ? -1 : 1; /* arm1 swings out along +x, arm2 along -x */
            ck_assert_rel_at(-f[0], sx * T * sin(alpha), 1e-9, "mu_x", W);
            ck_assert_msg(fabs(f[1]) <= 1e-12 * T, "mu_y = %g: the dependent equation carries "
                          "no force (minimum norm)", f[1]);
            ck_assert_rel_at(-f[2], T * cos(alpha), 1e-9, "mu_z", W);
        }
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The same governor built with spt_add_loop gives the same numbers as the file. */
START_TEST(porter_c_api)
{
    spt_model *y = fx_load_file(PORTER), *c = fx_porter(1, 4, 0.3);
    ck_assert_int_eq(spt_nloop(c), 2);
    ck_assert_str_eq(spt_loop_at(c, 1)->name, "ball2");
    ck_assert_int_eq(spt_loop_at(c, 0)->type, SPT_LOOP_BALL);
    ck_assert_ptr_null(spt_loop_at(c, 2));
    spt_data *dy = spt_data_create(y), *dc = spt_data_create(c);
    solve(dy, 25);
    solve(dc, 25);
    ck_assert_int_eq(spt_ndof(dc), 1);
    ck_assert_array_rel("q", spt_q(dc), spt_q(dy), 5, 1e-13);
    ck_assert_double_rel(spt_omega_n(dc)[0], spt_omega_n(dy)[0], 1e-13);
    spt_data_free(dy);
    spt_data_free(dc);
    spt_model_free(y);
    spt_model_free(c);
}
END_TEST

/* Initial values only near a closed configuration: spt_assemble closes the loops, and
 * the equilibrium from there is the closed form's. */
START_TEST(porter_assembly)
{
    spt_model *m = fx_porter(1, 4, 0.3);
    spt_data *d = spt_data_create(m);
    double phi[6], *q = spt_q(d);
    const double start[5] = {0.8, 1.05, 0.31, 0.97, 0.86};
    memcpy(q, start, sizeof start);
    ck_assert_int_eq(spt_constraint_residual(d, phi), SPT_OK);
    ck_assert_double_gt(tu_max_abs(phi, 6), 1e-2);
    ck_assert_int_eq(spt_assemble(d), SPT_OK);
    ck_assert_int_eq(spt_constraint_residual(d, phi), SPT_OK);
    ck_assert_double_le(tu_max_abs(phi, 6), 1e-12);
    /* closed: the arms and links at equal angles on each side, s = l (cos a + cos b) */
    ck_assert_double_rel(q[3], q[0], 1e-10);
    ck_assert_double_rel(q[4], q[1], 1e-10);
    ck_assert_double_rel(q[2], 0.3 * (cos(q[0]) + cos(q[3])), 1e-10);
    memcpy(q, start, sizeof start);
    double alpha, s, w;
    porter_closed_form(1, 4, 0.3, 22, &alpha, &s, &w);
    solve(d, 22);
    ck_assert_double_rel(spt_q(d)[0], alpha, 1e-10);
    ck_assert_double_rel(spt_omega_n(d)[0], w, 1e-10);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* Below its critical speed the governor folds onto the spindle, where the two loops'
 * equations lose rank: a singular configuration, reported, not a frequency. */
START_TEST(porter_singular)
{
    spt_model *m = fx_porter(1, 4, 0.3);
    spt_data *d = spt_data_create(m);
    ck_assert_int_eq(spt_set_omega(d, 10), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_ERANK);
    ck_assert_message(spt_data_error(d), "singular configuration");
    ck_assert_message(spt_data_error(d), "rank 3");
    ck_assert_message(spt_strerror(SPT_ERANK), "rank");
    /* and the workspace recovers above it */
    spt_reset_q(d);
    solve(d, 20);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------- bifilar absorber ---- */

/* The counterweight on a parallelogram translates: w = Omega sqrt(R/l) whatever its
 * inertia; hung on one pin it turns, w^2 = Omega^2 m R l / (J + m l^2). */
static const char one_pin[] =
    "parameters: {R: 0.2, l: 0.05, mw: 0.5, Jw: 2e-4}\n"
    "bodies:\n"
    "  - name: hub\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: weight\n"
    "    joint: {name: w, parent: hub, at: [R, 0, 0], axis: [0, 0, 1], initial: 0.1}\n"
    "    inertia: {mass: mw, com: [l, 0, 0], I: [Jw, Jw, Jw]}\n";

START_TEST(bifilar_order)
{
    spt_model *m = fx_load_file(BIFILAR), *tree = fx_load_text(one_pin);
    spt_data *d = spt_data_create(m), *t = spt_data_create(tree);
    ck_assert_int_eq(spt_nconstraint(m), 5);
    /* a hinge loop in the plane: 5 equations of rank 2, 3 joints, 1 degree of freedom */
    ck_assert_int_eq(spt_constraint_rank(d), 2);
    ck_assert_int_eq(spt_ndof(d), 1);
    const double R = 0.2, l = 0.05, mw = 0.5;
    const double speeds[] = {50, 157.3, 400};
    for (int J = 0; J < 2; J++) {
        double Jw = J ? 7e-4 : 2e-4;
        ck_assert_int_eq(spt_set_param_by_name(d, "Jw", Jw), SPT_OK);
        ck_assert_int_eq(spt_set_param_by_name(t, "Jw", Jw), SPT_OK);
        for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
            double W = speeds[k];
            solve(d, W);
            solve(t, W);
            ck_assert_rel_at(spt_omega_n(d)[0], W * sqrt(R / l), 1e-10, "bifilar freq", W);
            double pin = W * sqrt(mw * R * l / (Jw + mw * l * l));
            ck_assert_rel_at(spt_omega_n(t)[0], pin, 1e-10, "one-pin freq", W);
            ck_assert_double_gt(fabs(pin / (W * sqrt(R / l)) - 1), 0.05);
        }
    }
    spt_data_free(d);
    spt_data_free(t);
    spt_model_free(m);
    spt_model_free(tree);
}
END_TEST

/* ----------------------------------------------- a tree closed redundantly ---- */

/* The paper's double pendulum with a massless copy of its chain, each copy's link held
 * to its bar by a hinge loop: the loops only repeat what the tree has (4 joints, 10
 * equations of rank 2), so the frequencies are the tree's. */
static const char redundant[] =
    "parameters: {m: 3, L1: 1, L2: 1}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: bar1\n"
    "    joint: {name: theta1, parent: shaft, axis: [0, 1, 0]}\n"
    "    rod: {mass: m, length: L1, direction: [0, 0, -1]}\n"
    "  - name: bar2\n"
    "    joint: {name: theta2, parent: bar1, at: [0, 0, -L1], axis: [0, 1, 0]}\n"
    "    rod: {mass: m, length: L2, direction: [0, 0, -1]}\n"
    "  - name: copy1\n"
    "    joint: {name: c1, parent: shaft, axis: [0, 1, 0], initial: 0.05}\n"
    "  - name: copy2\n"
    "    joint: {name: c2, parent: copy1, at: [0, 0, -L1], axis: [0, 1, 0], initial: -0.04}\n"
    "loops:\n"
    "  - {name: tie1, type: hinge, body: copy1, at: [0, 0, -L1/2], axis: [0, 1, 0],\n"
    "     to: bar1, to_at: [0, 0, -L1/2], to_axis: [0, 1, 0]}\n"
    "  - {name: tie2, type: hinge, body: copy2, at: [0, 0, -L2/2], axis: [0, 1, 0],\n"
    "     to: bar2, to_at: [0, 0, -L2/2], to_axis: [0, 1, 0]}\n";

START_TEST(redundant_loops_are_the_tree)
{
    spt_model *m = fx_load_text(redundant), *tree = fx_paper_pendulum(2);
    spt_data *d = spt_data_create(m), *t = spt_data_create(tree);
    ck_assert_int_eq(spt_nfree(m), 4);
    ck_assert_int_eq(spt_nconstraint(m), 10);
    ck_assert_int_eq(spt_constraint_rank(d), 2);
    ck_assert_int_eq(spt_ndof(d), 2);
    const double speeds[] = {0.5, 1.8948, 2.5, 3.1, 4.7};
    for (size_t k = 0; k < sizeof speeds / sizeof *speeds; k++) {
        double W = speeds[k];
        solve(d, W);
        solve(t, W);
        const double *q = spt_q(d);
        for (int j = 0; j < 2; j++) {
            ck_assert_rel_at(spt_omega_n(d)[j], spt_omega_n(t)[j], 1e-10, "freq", W);
            /* the copies follow their bars; the stable branch may be either mirror image */
            ck_assert_rel_at(fabs(q[j]), fabs(spt_q(t)[j]), 1e-9, "|theta|", W);
            ck_assert_msg(fabs(q[2 + j] - q[j]) <= 1e-9 * (1 + fabs(q[j])),
                          "Omega = %g: copy %d at %.17g, bar at %.17g", W, j + 1, q[2 + j], q[j]);
        }
    }
    spt_data_free(d);
    spt_data_free(t);
    spt_model_free(m);
    spt_model_free(tree);
}
END_TEST

/* The gyroscopic disk on its gimbal with a ring on the shaft tied to the gimbal by a ball
 * loop (3 equations of rank 1: the ring turns with the gimbal about x) against the tree
 * with the ring's inertia on the gimbal: the full problem's roots and their derivatives,
 * with a damper on the disk's hinge (dgeev) and without (the skew solver). */
static const char gimbal_loop[] =
    "gravity: [0, 0, 0]\n"
    "parameters: {k: 500, Id: 0.05, Ip: 0.08, Ir: 0.02, c: %s}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: gimbal\n"
    "    joint: {name: tx, parent: shaft, axis: [1, 0, 0], stiffness: k}\n"
    "%s"
    "  - name: disk\n"
    "    joint: {name: ty, parent: gimbal, axis: [0, 1, 0], stiffness: k, damping: c}\n"
    "    inertia: {mass: 3, com: [0, 0, 0], I: [Id, Id, Ip, 0, 0, 0]}\n"
    "%s";
static const char ring_on_gimbal[] =
    "    inertia: {mass: 1, com: [0, 0, 0], I: [Ir, 0.7 * Ir, 0.9 * Ir, 0, 0, 0]}\n";
static const char ring_tied[] =
    "  - name: ring\n"
    "    joint: {name: tr, parent: shaft, axis: [1, 0, 0], initial: 0.02}\n"
    "    inertia: {mass: 1, com: [0, 0, 0], I: [Ir, 0.7 * Ir, 0.9 * Ir, 0, 0, 0]}\n"
    "loops:\n"
    "  - {name: tie, type: ball, body: ring, at: [0, 0.1, 0.05], to: gimbal,\n"
    "     to_at: [0, 0.1, 0.05]}\n";

/* Φ_q and H = ∂(F + Φ_qᵀμ)/∂q from the passes of 1, 2 and 4 tangents (spti_kkt_jacobian,
 * spti_kkt_hessian) are, byte for byte, the scalar dual's passes along each coordinate
 * (spti_kkt_phi_dual, spti_kkt_G_dual): the Porter governor (n = 5: four and one), the
 * bifilar absorber and the tied gimbal (gyroscopic, damped), at the joints' initial
 * values and at the equilibrium, with the equilibrium's multipliers and with others. */
START_TEST(loop_matrices_vector_duals)
{
    char tied[2048];
    snprintf(tied, sizeof tied, gimbal_loop, "0.3", "", ring_tied);
    spt_model *models[] = {fx_load_file(PORTER), fx_load_file(BIFILAR), fx_load_text(tied)};
    const double omegas[] = {20.0, 3.0, 35.0};
    for (int k = 0; k < 3; k++) {
        spt_data *d = spt_data_create(models[k]);
        int n = d->n, mc = d->kkt.m;
        size_t nn = (size_t)n * n, mn = (size_t)mc * n;
        double *J = malloc(mn * sizeof *J), *Jref = malloc(mn * sizeof *Jref);
        double *H = malloc(nn * sizeof *H), *Href = malloc(nn * sizeof *Href);
        double *e = calloc((size_t)n, sizeof *e), *mu = malloc((size_t)mc * sizeof *mu);
        ck_assert_ptr_nonnull(mu);
        ck_assert_int_eq(spt_set_omega(d, omegas[k]), SPT_OK);
        for (int at = 0; at < 2; at++) {
            if (at == 1)
                ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
            ck_assert_int_eq(spti_data_prepare(d), SPT_OK);
            for (int i = 0; i < mc; i++)
                mu[i] = at ? d->kkt.mu[i] : 0.731 - 0.387 * i;
            spti_kkt_jacobian(d, d->q, NULL, J);
            spti_kkt_hessian(d, d->q, mu, NULL, H);
            for (int j = 0; j < n; j++) {
                e[j] = 1;
                spti_kkt_phi_dual(d, &d->pd, e, Jref + (size_t)mc * j);
                spti_kkt_G_dual(d, &d->pd, e, mu, Href + (size_t)n * j);
                e[j] = 0;
            }
            ck_assert_msg(memcmp(J, Jref, mn * sizeof *J) == 0, "model %d, %d: Phi_q differs", k,
                          at);
            ck_assert_msg(memcmp(H, Href, nn * sizeof *H) == 0, "model %d, %d: H differs", k,
                          at);
        }
        free(J), free(Jref), free(H), free(Href), free(e), free(mu);
        spt_data_free(d);
        spt_model_free(models[k]);
    }
}
END_TEST

START_TEST(gyroscopic_loop_is_the_tree)
{
    for (int damped = 0; damped < 2; damped++) {
        char text[2][2048];
        const char *c = damped ? "0.3" : "0";
        snprintf(text[0], sizeof text[0], gimbal_loop, c, "", ring_tied);
        snprintf(text[1], sizeof text[1], gimbal_loop, c, ring_on_gimbal, "");
        spt_model *m[2] = {fx_load_text(text[0]), fx_load_text(text[1])};
        spt_data *d[2] = {spt_data_create(m[0]), spt_data_create(m[1])};
        ck_assert_int_eq(spt_ndof(d[0]), 2);
        ck_assert_int_eq(spt_constraint_rank(d[0]), 1);
        for (double W = 20; W <= 50; W += 30) {
            enum { NV = 5 };
            double dg[2][2 * NV], df[2][2 * NV], dz[2][2 * NV];
            for (int k = 0; k < 2; k++) {
                solve(d[k], W);
                ck_assert_int_eq(spt_full_modes(d[k]), SPT_OK);
                int p[NV] = {param(m[k], "k"), param(m[k], "Id"), param(m[k], "Ip"),
                             param(m[k], "Ir"), param(m[k], "c")};
                ck_assert_int_eq(spt_full_sensitivity(d[k], NV, p, NULL, dg[k], df[k], dz[k]),
                                 SPT_OK);
            }
            ck_assert_double_gt(spt_gyro_ratio(d[0]), 0.03); /* Ĉ matters */
            double scale = spt_full_freq(d[1])[1];
            for (int j = 0; j < 2; j++) {
                ck_assert_rel_at(spt_full_freq(d[0])[j], spt_full_freq(d[1])[j], 1e-12, "freq", W);
                ck_assert_msg(fabs(spt_full_growth(d[0])[j] - spt_full_growth(d[1])[j]) <=
                                  1e-12 * scale,
                              "W %g growth %d: %.17g vs %.17g", W, j, spt_full_growth(d[0])[j],
                              spt_full_growth(d[1])[j]);
                if (damped)
                    ck_assert_double_lt(spt_full_growth(d[1])[j], -1e-3);
            }
            for (int i = 0; i < 2 * NV; i++) {
                double big = fmax(fabs(df[1][i]), fabs(dg[1][i])) + 1e-9 * scale;
                ck_assert_msg(fabs(df[0][i] - df[1][i]) <= 1e-10 * big &&
                                  fabs(dg[0][i] - dg[1][i]) <= 1e-10 * big &&
                                  fabs(dz[0][i] - dz[1][i]) <= 1e-10 * (fabs(dz[1][i]) + 1e-9),
                              "W %g derivative %d: dfreq %.17g vs %.17g, dgrowth %.17g vs %.17g", W,
                              i, df[0][i], df[1][i], dg[0][i], dg[1][i]);
            }
        }
        for (int k = 0; k < 2; k++) {
            spt_data_free(d[k]);
            spt_model_free(m[k]);
        }
    }
}
END_TEST

/* Tracking the same gimbal with the ring tied by the loop and with the ring's inertia on
 * the gimbal: the loop model's shapes are compared in its three joints with the tree's M,
 * the tree's in two with its M̂, and the matched MACs and refinements must agree (a
 * wrong mass or shape length in the loop's match would change them), from rest, where
 * the disk's two tilts are nearly one frequency, to past the first resonance. */
START_TEST(gyroscopic_loop_tracks_as_the_tree)
{
    char text[2][2048];
    snprintf(text[0], sizeof text[0], gimbal_loop, "0", "", ring_tied);
    snprintf(text[1], sizeof text[1], gimbal_loop, "0", ring_on_gimbal, "");
    spt_model *m[2] = {fx_load_text(text[0]), fx_load_text(text[1])};
    spt_data *d[2] = {spt_data_create(m[0]), spt_data_create(m[1])};
    spt_tracker *t[2] = {spt_tracker_create(m[0]), spt_tracker_create(m[1])};
    for (double W = 0; W <= 120; W += 7.5) {
        for (int k = 0; k < 2; k++) {
            solve(d[k], W);
            ck_assert_int_eq(spt_full_modes(d[k]), SPT_OK);
            ck_assert_msg(spt_tracker_step(t[k], d[k]) == SPT_OK, "W %g: %s", W,
                          spt_tracker_error(t[k]));
        }
        ck_assert_int_eq(spt_tracker_refinements(t[0]), spt_tracker_refinements(t[1]));
        for (int j = 0; j < 2; j++) {
            ck_assert_int_eq(spt_tracker_perm(t[0])[j], spt_tracker_perm(t[1])[j]);
            ck_assert_int_eq(spt_tracker_flags(t[0], j), spt_tracker_flags(t[1], j));
            ck_assert_msg(fabs(spt_tracker_mac(t[0], j) - spt_tracker_mac(t[1], j)) <= 1e-9,
                          "W %g mode %d: MAC %.17g (loop) vs %.17g (tree)", W, j,
                          spt_tracker_mac(t[0], j), spt_tracker_mac(t[1], j));
        }
    }
    for (int k = 0; k < 2; k++) {
        spt_tracker_free(t[k]);
        spt_data_free(d[k]);
        spt_model_free(m[k]);
    }
}
END_TEST

/* ------------------------------------------------- a spatial closed loop ---- */

/* A non-planar chain on the spinning shaft (gravity -z): revolute A, B, C about tilted
 * axes, prismatic D, revolutes E, F, every joint with a spring, and a pendulum G on C
 * outside the loop; F is closed to the shaft by a ball or a hinge loop at a point P (and
 * axis) near where F's point starts, so the assembly has to move.  Parameters: kA, LB
 * (a joint's place), mG, and the loop's geometry Px, Py, Pz, ea (the point in F) and
 * tilt (the axis in the shaft).  7 joints: a ball leaves 4 degrees of freedom, a hinge
 * 2. */
typedef struct {
    int hinge;
    int to_ground;        /* the loop closes to the ground instead of the shaft */
    int damped;           /* dampers on A, C and E (parameter cA on A) */
    double P[3], axis[3]; /* the loop's point and axis on the shaft (from probe) */
} spatial_opts;

static spt_model *spatial(const spatial_opts *o, int probe)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    int shaft = fx_shaft(m);
    spt_expr kA = spt_param(m, "kA", 31.7), LB = spt_param(m, "LB", 0.35);
    spt_expr mG = spt_param(m, "mG", 0.43);
    spt_expr Px = spt_param(m, "Px", o->P[0]), Py = spt_param(m, "Py", o->P[1]);
    spt_expr Pz = spt_param(m, "Pz", o->P[2]), ea = spt_param(m, "ea", 0.07);
    spt_expr tilt = spt_param(m, "tilt", 0.0);
    spt_expr cA = spt_param(m, "cA", 0.09);
    struct {
        const char *name, *axis, *at, *k, *rest;
        spt_joint_type type;
        int parent;
    } J[] = {
        {"A", "[0.3, 1, 0.2]", "[0.1, 0, 0]", "kA", "0.21", SPT_REVOLUTE, 0},
        {"B", "[1, -0.4, 0.5]", "[0, 0, -LB]", "24.1", "-0.13", SPT_REVOLUTE, 1},
        {"C", "[0.2, 0.5, -1]", "[0.2, 0.1, -0.3]", "19.3", "0.17", SPT_REVOLUTE, 2},
        {"D", "[0.1, 1, 0.3]", "[0, 0.15, -0.2]", "230", "0.02", SPT_PRISMATIC, 3},
        {"E", "[1, 0.2, 0.1]", "[0.05, 0, -0.1]", "27.9", "-0.08", SPT_REVOLUTE, 4},
        {"F", "[-0.3, 0.4, 1]", "[0, 0.1, -0.15]", "22.5", "0.11", SPT_REVOLUTE, 5},
        {"G", "[0, 1, 0]", "[0.05, 0.05, -0.1]", "8.7", "0.3", SPT_REVOLUTE, 3},
    };
    int body[8] = {shaft};
    for (int i = 0; i < 7; i++) {
        spt_joint j;
        spt_joint_init(&j);
        j.name = J[i].name;
        j.type = J[i].type;
        j.parent = body[J[i].parent];
        char buf[64];
        for (int k = 0; k < 3; k++) {
            /* "[a, b, c]": component k */
            const char *src[2] = {J[i].axis, J[i].at};
            spt_expr *dst[2] = {j.axis, j.at};
            for (int v = 0; v < 2; v++) {
                const char *p = src[v] + 1;
                for (int c = 0; c < k; c++)
                    p = strchr(p, ',') + 1;
                size_t len = strcspn(p, ",]");
                snprintf(buf, sizeof buf, "%.*s", (int)len, p);
                dst[v][k] = fx_expr(m, buf);
            }
        }
        j.stiffness = fx_expr(m, J[i].k);
        j.rest = fx_expr(m, J[i].rest);
        if (o->damped && (i == 0 || i == 2 || i == 4))
            j.damping = i == 0 ? cA : fx_expr(m, i == 2 ? "0.05" : "0.031");
        j.initial = j.rest;
        body[i + 1] = spt_body_add(m, J[i].name, &j);
        ck_assert_int_gt(body[i + 1], 0);
        spt_expr c[3] = {fx_expr(m, "0.03"), fx_expr(m, "0.02"), fx_expr(m, "-0.12")};
        spt_expr I[6] = {fx_expr(m, "2e-3"), fx_expr(m, "1.5e-3"), fx_expr(m, "1e-3"),
                         fx_expr(m, "2e-4"), fx_expr(m, "-1e-4"), fx_expr(m, "3e-4")};
        ck_assert_int_eq(spt_add_inertia(m, body[i + 1], i == 6 ? mG : fx_expr(m, "0.37"), c, I),
                         SPT_OK);
    }
    (void)kA, (void)LB;
    spt_loop l;
    spt_loop_init(&l);
    l.name = "close";
    l.body = body[6];
    l.to = o->to_ground ? SPT_GROUND : shaft;
    l.at[0] = ea, l.at[1] = fx_expr(m, "0.05"), l.at[2] = fx_expr(m, "-0.1");
    l.to_at[0] = Px, l.to_at[1] = Py, l.to_at[2] = Pz;
    if (probe) {
        /* Φ of two ball loops to the shaft's origin: F's point and the tip of its axis
         * (0.6, -0.2, 0.77) in F, in world coordinates at the initial values */
        l.to_at[0] = l.to_at[1] = l.to_at[2] = SPT_ZERO;
        ck_assert_int_ge(spt_add_loop(m, &l), 0);
        l.name = "tip";
        l.at[0] = fx_expr(m, "ea + 0.6"), l.at[1] = fx_expr(m, "0.05 - 0.2");
        l.at[2] = fx_expr(m, "-0.1 + 0.77");
        ck_assert_int_ge(spt_add_loop(m, &l), 0);
    } else {
        if (o->hinge) {
            l.type = SPT_LOOP_HINGE;
            l.axis[0] = fx_expr(m, "0.6"), l.axis[1] = fx_expr(m, "-0.2");
            l.axis[2] = fx_expr(m, "0.77");
            char buf[64];
            snprintf(buf, sizeof buf, "%.17g + tilt", o->axis[0]);
            l.to_axis[0] = fx_expr(m, buf);
            snprintf(buf, sizeof buf, "%.17g", o->axis[1]);
            l.to_axis[1] = fx_expr(m, buf);
            snprintf(buf, sizeof buf, "%.17g - tilt/2", o->axis[2]);
            l.to_axis[2] = fx_expr(m, buf);
        }
        ck_assert_int_ge(spt_add_loop(m, &l), 0);
    }
    (void)tilt;
    int status = spt_model_finalize(m);
    ck_assert_msg(status == SPT_OK, "finalize: %s", spt_model_error(m));
    return m;
}

/* The spatial model, its loop placed where F's point (and axis) start, moved a little. */
static spt_model *spatial_model_opts(int hinge, int to_ground, int damped)
{
    spatial_opts o = {.to_ground = to_ground, .damped = damped};
    spt_model *probe = spatial(&o, 1);
    spt_data *d = spt_data_create(probe);
    double phi[6];
    ck_assert_int_eq(spt_constraint_residual(d, phi), SPT_OK);
    spt_data_free(d);
    spt_model_free(probe);
    const double shift[3] = {0.011, -0.007, 0.009};
    for (int k = 0; k < 3; k++) {
        o.P[k] = phi[k] + shift[k];
        o.axis[k] = phi[3 + k] - phi[k];
    }
    o.hinge = hinge;
    return spatial(&o, 0);
}

static spt_model *spatial_model(int hinge, int to_ground)
{
    return spatial_model_opts(hinge, to_ground, 0);
}

/* The equilibrium of w with parameter p = value, Newton from ref's (the same branch). */
static void resolve(spt_data *w, const spt_data *ref, int p, double value)
{
    ck_assert_int_eq(spt_data_copy_state(w, ref), SPT_OK);
    ck_assert_int_eq(spt_set_param(w, p, value), SPT_OK);
    int status = spt_equilibrium(w, NULL);
    ck_assert_msg(status == SPT_OK, "re-solve at %s = %.17g: %s",
                  spt_param_name(spt_data_model(w), p), value, spt_data_error(w));
}

/* dq* / db, dlambda/db, dmu/db of every design variable against central differences of
 * the re-solved model, normwise to tol; a derivative is judged against at least floor
 * times its quantity's size per unit of the variable (one that is 0 by symmetry has
 * round-off for its differences). */
/* The step of the central differences, relative: 1e-4, not TU_FD_STEP, because a
 * re-solved loop model carries the round-off of its closure and of the reduced gradient
 * (about 1e-12 in lambda), which 1e-5 magnifies to 1e-7 (the spring kA: the difference
 * falls as 1/h down to h = 1e-3), while a length that closes the loop (LB) has a large h²
 * error (2e-6 at 1e-4): extrapolated from h and h/2, both are below 3e-8.  The step
 * study: LOOPS_VERBOSE=1. */
#define LOOP_FD_STEP 1e-4
static double step = LOOP_FD_STEP;
static void derivatives_vs_fd(const spt_model *m, double omega, const char *const *names,
                              int nv, double tol, double floor)
{
    spt_data *d = spt_data_create(m), *w = spt_data_create(m);
    solve(d, omega);
    int n = spt_nfree(m), nd = spt_ndof(d), mc = spt_nconstraint(m);
    ck_assert_int_eq(spt_n_unstable(d), 0);
    int *params = malloc((size_t)nv * sizeof *params);
    double *dq = malloc((size_t)n * nv * sizeof *dq), *dl = malloc((size_t)nd * nv * sizeof *dl);
    double *dmu = malloc((size_t)mc * nv * sizeof *dmu);
    double *buf = malloc(2 * (size_t)(n + nd + mc) * sizeof *buf);
    double *fd = malloc((size_t)(n + nd + mc) * sizeof *fd);
    for (int i = 0; i < nv; i++)
        params[i] = strcmp(names[i], "Omega") == 0 ? 0 : param(m, names[i]);
    ck_assert_int_eq(spt_sensitivity(d, nv, params, dq, dl, NULL), SPT_OK);
    ck_assert_int_eq(spt_constraint_force_sensitivity(d, nv, params, dmu), SPT_OK);
    for (int i = 0; i < nv; i++) {
        double b = spt_get_param(d, params[i]), h = step * fmax(fabs(b), 0.1);
        /* central differences at h and h/2, extrapolated (Richardson): the h² error of a
         * strongly curved response (a link's length that closes the loop) goes, and the
         * round-off stays that of h/2 */
        for (int half = 0; half < 2; half++) {
            double hh = half ? h / 2 : h;
            for (int side = 0; side < 2; side++) {
                double *out = buf + (size_t)side * (n + nd + mc);
                resolve(w, d, params[i], side ? b - hh : b + hh);
                memcpy(out, spt_q(w), (size_t)n * sizeof *out);
                memcpy(out + n, spt_lambda(w), (size_t)nd * sizeof *out);
                memcpy(out + n + nd, spt_constraint_forces(w), (size_t)mc * sizeof *out);
            }
            for (int k = 0; k < n + nd + mc; k++) {
                double c = (buf[k] - buf[n + nd + mc + k]) / (2 * hh);
                fd[k] = half ? (4 * c - fd[k]) / 3 : c;
            }
        }
        const char *kind[3] = {"dq* / d", "dlambda / d", "dmu / d"};
        const double *ad[3] = {&dq[(size_t)n * i], &dl[(size_t)nd * i], &dmu[(size_t)mc * i]};
        const double *ref[3] = {fd, fd + n, fd + n + nd};
        const double *val[3] = {spt_q(d), spt_lambda(d), spt_constraint_forces(d)};
        int len[3] = {n, nd, mc};
        for (int k = 0; k < 3; k++) {
            double diff = 0,
                   scale = floor * fmax(tu_max_abs(val[k], len[k]), 1) / fmax(fabs(b), 0.1);
            for (int e = 0; e < len[k]; e++) {
                diff = fmax(diff, fabs(ad[k][e] - ref[k][e]));
                scale = fmax(scale, fabs(ref[k][e]));
            }
            if (getenv("LOOPS_VERBOSE"))
                fprintf(stderr, "h = %.0e: %s%s: %.3g\n", step, kind[k], names[i], diff / scale);
            ck_assert_msg(diff <= tol * scale, "%s%s: normwise error %.3g > %.3g", kind[k],
                          names[i], diff / scale, tol);
        }
    }
    free(params);
    free(dq);
    free(dl);
    free(dmu);
    free(buf);
    free(fd);
    spt_data_free(d);
    spt_data_free(w);
}

START_TEST(spatial_loops_vs_fd)
{
    static const char *const vars[] = {"kA", "LB", "mG", "Px", "Py", "Pz", "ea", "Omega"};
    for (int hinge = 0; hinge < 2; hinge++) {
        spt_model *m = spatial_model(hinge, 0);
        spt_data *d = spt_data_create(m);
        /* a spatial loop has independent equations: 3 (ball) or 5 (hinge) of full rank */
        ck_assert_int_eq(spt_constraint_rank(d), hinge ? 5 : 3);
        ck_assert_int_eq(spt_ndof(d), hinge ? 2 : 4);
        spt_data_free(d);
        if (getenv("LOOPS_VERBOSE"))
            for (step = 1e-3; step > 1e-8; step /= 10)
                derivatives_vs_fd(m, FX_MODEL3D_OMEGA, vars, 2, 1e9, 0);
        step = LOOP_FD_STEP;
        derivatives_vs_fd(m, FX_MODEL3D_OMEGA, vars, 8, TU_FD_TOL, 0);
        if (hinge) {
            static const char *const axis[] = {"tilt"};
            derivatives_vs_fd(m, FX_MODEL3D_OMEGA, axis, 1, TU_FD_TOL, 0);
        }
        spt_model_free(m);
    }
}
END_TEST

/* ds/db of the full problem (gyroscopic, damped) of a loop model against central
 * differences of the re-solved full problem (h and h/2, extrapolated as above), growth
 * and frequency normwise to tol; the roots must be simple and stable. */
static void full_vs_fd(const spt_model *m, double omega, const char *const *names, int nv,
                       double tol)
{
    spt_data *d = spt_data_create(m), *w = spt_data_create(m);
    solve(d, omega);
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    int nd = spt_ndof(d);
    ck_assert_int_eq(spt_full_n_unstable(d), 0);
    ck_assert_double_gt(spt_gyro_ratio(d), 1e-3); /* Ĉ matters here */
    enum { MAXM = 8 };
    ck_assert_int_le(nd, MAXM);
    for (int i = 0; i < nv; i++) {
        int p = strcmp(names[i], "Omega") == 0 ? 0 : param(m, names[i]);
        double dg[MAXM], df[MAXM], fd[2 * MAXM], buf[2][2 * MAXM];
        ck_assert_int_eq(spt_full_sensitivity(d, 1, &p, NULL, dg, df, NULL), SPT_OK);
        double b = spt_get_param(d, p), h = step * fmax(fabs(b), 0.1);
        for (int half = 0; half < 2; half++) {
            double hh = half ? h / 2 : h;
            for (int side = 0; side < 2; side++) {
                resolve(w, d, p, side ? b - hh : b + hh);
                ck_assert_int_eq(spt_full_modes(w), SPT_OK);
                memcpy(buf[side], spt_full_growth(w), (size_t)nd * sizeof(double));
                memcpy(buf[side] + nd, spt_full_freq(w), (size_t)nd * sizeof(double));
            }
            for (int k = 0; k < 2 * nd; k++) {
                double c = (buf[0][k] - buf[1][k]) / (2 * hh);
                fd[k] = half ? (4 * c - fd[k]) / 3 : c;
            }
        }
        double diff = 0, scale = 1e-3 * tu_max_abs(spt_full_freq(d), nd) / fmax(fabs(b), 0.1);
        for (int j = 0; j < nd; j++) {
            diff = fmax(diff, fmax(fabs(dg[j] - fd[j]), fabs(df[j] - fd[nd + j])));
            scale = fmax(scale, fmax(fabs(fd[j]), fabs(fd[nd + j])));
        }
        if (getenv("LOOPS_VERBOSE"))
            fprintf(stderr, "h = %.0e: ds / d%s: %.3g\n", step, names[i], diff / scale);
        ck_assert_msg(diff <= tol * scale, "ds / d%s: normwise error %.3g > %.3g", names[i],
                      diff / scale, tol);
    }
    spt_data_free(d);
    spt_data_free(w);
}

/* The spatial loops with dampers: Ĉ gyroscopic and damped on the independent
 * directions, its roots' derivatives through the moving equilibrium and null space,
 * the loop's geometry (its point Px, Py, Pz in the shaft, ea in F, the axis's tilt)
 * among the variables. */
START_TEST(spatial_loops_full_vs_fd)
{
    static const char *const vars[] = {"kA", "LB", "mG", "cA", "Px", "Py", "Pz", "ea", "Omega"};
    for (int hinge = 0; hinge < 2; hinge++) {
        spt_model *m = spatial_model_opts(hinge, 0, 1);
        if (getenv("LOOPS_VERBOSE"))
            for (step = 1e-3; step > 1e-8; step /= 10)
                full_vs_fd(m, FX_MODEL3D_OMEGA, vars, 9, 1e9);
        step = LOOP_FD_STEP;
        full_vs_fd(m, FX_MODEL3D_OMEGA, vars, 9, TU_FD_TOL);
        if (hinge) {
            static const char *const axis[] = {"tilt"};
            full_vs_fd(m, FX_MODEL3D_OMEGA, axis, 1, TU_FD_TOL);
        }
        spt_model_free(m);
    }
}
END_TEST

/* The same chain closed to the ground instead of the spinning shaft: the loop opens as
 * the shaft turns, so there is no steady spin (the test at the start of a solve, and
 * spt_steady_state, name the loop). */
START_TEST(loop_to_ground_has_no_steady_state)
{
    spt_model *m = spatial_model(0, 1);
    spt_data *d = spt_data_create(m);
    ck_assert_int_eq(spt_ndof(d), 4);
    ck_assert_int_eq(spt_set_omega(d, 1), SPT_OK);
    ck_assert_int_eq(spt_steady_state(d), SPT_ENOSTEADY);
    ck_assert_message(spt_data_error(d), "loop 'close'");
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_ENOSTEADY);
    ck_assert_message(spt_data_error(d), "prescribed joint 'spin'");
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The governor's loops are planar (dependent equations, minimum-norm mu); l is the
 * loops' geometry and the arms' length at once.  And against the closed form:
 * cos a = (m + M) g / (m W^2 l) gives da/dl = cos a / (l sin a). */
START_TEST(porter_vs_fd)
{
    static const char *const vars[] = {"l", "m", "M", "Omega"};
    spt_model *m = fx_porter(1, 4, 0.3);
    derivatives_vs_fd(m, 21.7, vars, 4, TU_FD_TOL, 0);
    spt_data *d = spt_data_create(m);
    solve(d, 21.7);
    int l = param(m, "l");
    double dq[5], alpha = spt_q(d)[0];
    ck_assert_int_eq(spt_sensitivity(d, 1, &l, dq, NULL, NULL), SPT_OK);
    ck_assert_double_rel(dq[0], cos(alpha) / (0.3 * sin(alpha)), 1e-9);
    ck_assert_double_rel(dq[3], dq[0], 1e-9);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The governor on a turntable that turns (spring k, rest psi0) about the spindle: the
 * loops' plane, and with it the direction of their dependent equations, turns with the
 * table.  mu stays of minimum norm (no force along the plane's normal), so dmu/dpsi0 =
 * z x mu lies along that normal: the part of dmu outside range(Phi_q) that the moving
 * null space of Phi_qᵀ brings (kkt_sens.c). */
static const char turntable[] =
    "parameters: {m: 1, M: 4, l: 0.3, psi0: 0.4}\n"
    "bodies:\n"
    "  - name: spindle\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: table\n"
    "    joint: {name: psi, parent: spindle, axis: [0, 0, 1], stiffness: 50, rest: psi0}\n"
    "    inertia: {mass: 2, I: [0.1, 0.1, 0.2]}\n"
    "  - name: arm1\n"
    "    joint: {name: a1, parent: table, axis: [0, -1, 0], initial: 0.9}\n"
    "    point: {mass: m, at: [0, 0, -l]}\n"
    "  - name: arm2\n"
    "    joint: {name: a2, parent: table, axis: [0, 1, 0], initial: 0.9}\n"
    "    point: {mass: m, at: [0, 0, -l]}\n"
    "  - name: sleeve\n"
    "    joint: {name: s, type: prismatic, parent: table, axis: [0, 0, -1], initial: 0.37}\n"
    "    point: {mass: M}\n"
    "  - name: link1\n"
    "    joint: {name: b1, parent: sleeve, axis: [0, 1, 0], initial: 0.9}\n"
    "  - name: link2\n"
    "    joint: {name: b2, parent: sleeve, axis: [0, -1, 0], initial: 0.9}\n"
    "loops:\n"
    "  - {name: ball1, type: ball, body: link1, at: [0, 0, l], to: arm1, to_at: [0, 0, -l]}\n"
    "  - {name: ball2, type: ball, body: link2, at: [0, 0, l], to: arm2, to_at: [0, 0, -l]}\n";

START_TEST(turning_plane_vs_fd)
{
    spt_model *m = fx_load_text(turntable);
    spt_data *d = spt_data_create(m);
    ck_assert_int_eq(spt_constraint_rank(d), 4);
    ck_assert_int_eq(spt_ndof(d), 2);
    solve(d, 20);
    /* the table at its rest angle; mu in the turned plane, none along its normal */
    double psi = spt_q(d)[0], dmu[6];
    ck_assert_double_rel(psi, 0.4, 1e-10);
    const double *mu = spt_constraint_forces(d);
    ck_assert_msg(fabs(-sin(psi) * mu[0] + cos(psi) * mu[1]) <= 1e-10 * tu_max_abs(mu, 6),
                  "mu along the plane's normal");
    int p = param(m, "psi0");
    ck_assert_int_eq(spt_constraint_force_sensitivity(d, 1, &p, dmu), SPT_OK);
    for (int k = 0; k < 2; k++) {
        /* dmu/dpsi0 = z x mu */
        ck_assert_double_rel(dmu[3 * k], -mu[3 * k + 1], 1e-9);
        ck_assert_double_rel(dmu[3 * k + 1], mu[3 * k], 1e-9);
        ck_assert_msg(fabs(dmu[3 * k + 2]) <= 1e-10 * tu_max_abs(mu, 6), "dmu_z");
    }
    static const char *const vars[] = {"psi0", "l", "M", "Omega"};
    derivatives_vs_fd(m, 20, vars, 4, TU_FD_TOL, 1e-3);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* The bifilar absorber: dw/dl = -w/(2l), dw/dR = w/(2R), nothing from the inertia. */
START_TEST(bifilar_derivatives)
{
    spt_model *m = fx_load_file(BIFILAR);
    spt_data *d = spt_data_create(m);
    solve(d, 120);
    int p[3] = {param(m, "l"), param(m, "R"), param(m, "Jw")};
    double dw[3];
    ck_assert_int_eq(spt_sensitivity(d, 3, p, NULL, NULL, dw), SPT_OK);
    double w = spt_omega_n(d)[0];
    ck_assert_double_rel(dw[0], -w / (2 * 0.05), 1e-9);
    ck_assert_double_rel(dw[1], w / (2 * 0.2), 1e-9);
    ck_assert_msg(fabs(dw[2]) <= 1e-9 * w, "dw/dJw = %g", dw[2]);
    static const char *const vars[] = {"l", "R", "d", "mw"};
    derivatives_vs_fd(m, 120, vars, 4, TU_FD_TOL, 1e-3);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------------- statistics ---- */

/* The statistics and the critical speeds run on loop models unchanged: the governor's
 * first-order std of its frequency from the loops' length against Monte Carlo and the
 * quadrature; the bifilar absorber found tuned to order 2 with the std of its order
 * n = sqrt(R/l): sigma_n = n/2 sqrt((sR/R)^2 + (sl/l)^2). */
START_TEST(statistics_on_loops)
{
    spt_model *m = fx_load_file(PORTER);
    spt_data *d = spt_data_create(m);
    solve(d, 25);
    spt_tolerance t = fx_tolerance(m, "l", 0.03);
    int p = t.param;
    double dl, mean, std, mc_mean, mc_std, se, q_mean, q_std;
    ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, &dl, NULL), SPT_OK);
    ck_assert_int_eq(spt_first_order_stats(d, 1, &t, NULL, &dl, &mean, &std, NULL, NULL, NULL,
                                           NULL),
                     SPT_OK);
    ck_assert_double_eq(mean, spt_omega_n(d)[0]);
    spt_stats *w = spt_stats_create(m);
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.samples = 400;
    long lost = 0, failed = 0;
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &t, NULL, &o, &mc_mean, &mc_std, &se, NULL, &lost,
                                     &failed),
                     SPT_OK);
    ck_assert_int_eq(lost + failed, 0);
    ck_assert_double_rel(mc_std, std, 4 * se / std);
    int conv = 0;
    ck_assert_int_eq(spt_quadrature(w, d, 1, &t, NULL, NULL, &q_mean, &q_std, &conv, NULL), SPT_OK);
    ck_assert_int_eq(conv, 1);
    ck_assert_double_rel(q_std, std, 0.02); /* first order, nearly linear here */
    ck_assert_double_rel(q_mean, mean, 1e-3);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);

    m = fx_load_file(BIFILAR);
    d = spt_data_create(m);
    spt_tolerance tt[2] = {*spt_tolerance_at(m, 0), *spt_tolerance_at(m, 1)};
    double order = 2;
    spt_critical out[4];
    int nout = 0;
    ck_assert_int_eq(spt_critical_speeds(d, 50, 300, 1, &order, 2, tt, NULL, out, 4, &nout),
                     SPT_OK);
    ck_assert_int_eq(nout, 1);
    ck_assert_int_eq(out[0].kind, SPT_CRIT_TUNED);
    ck_assert_double_eq(out[0].order, 2);
    double s = 0.005 / 3;
    ck_assert_double_rel(out[0].std, 2 / 2.0 * sqrt(2 * s * s), 1e-8);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* ----------------------------------------------------------------- errors ---- */

START_TEST(loop_errors)
{
    spt_model *m = spt_model_create();
    int shaft = fx_shaft(m);
    spt_joint j;
    fx_hinge(&j, "theta", shaft);
    int bar = spt_body_add(m, "bar", &j);
    spt_loop l;
    spt_loop_init(&l);
    ck_assert_int_eq(spt_add_loop(m, NULL), -SPT_EINVAL);
    ck_assert_int_eq(spt_add_loop(NULL, &l), -SPT_EINVAL);
    ck_assert_int_eq(spt_add_loop(m, &l), -SPT_EINVAL); /* no name */
    l.name = "x";
    l.body = 7;
    ck_assert_int_eq(spt_add_loop(m, &l), -SPT_EINVAL);
    ck_assert_message(spt_model_error(m), "does not exist");
    l.body = bar, l.to = bar;
    ck_assert_int_eq(spt_add_loop(m, &l), -SPT_EMODEL);
    ck_assert_message(spt_model_error(m), "to itself");
    l.to = shaft, l.type = SPT_LOOP_HINGE;
    ck_assert_int_eq(spt_add_loop(m, &l), -SPT_EMODEL);
    ck_assert_message(spt_model_error(m), "axis");
    l.type = (spt_loop_type)7;
    ck_assert_int_eq(spt_add_loop(m, &l), -SPT_EINVAL);
    l.type = SPT_LOOP_BALL, l.at[0] = 99999;
    ck_assert_int_eq(spt_add_loop(m, &l), -SPT_EINVAL);
    l.at[0] = SPT_ZERO;
    ck_assert_int_eq(spt_add_loop(m, &l), 0);
    ck_assert_int_eq(spt_add_loop(m, &l), -SPT_ENAME);
    ck_assert_int_eq(spt_nloop(m), 1);
    ck_assert_int_eq(spt_nconstraint(m), 3);
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    l.name = "y";
    ck_assert_int_eq(spt_add_loop(m, &l), -SPT_EINVAL); /* finalized */
    ck_assert_int_eq(spt_nloop(m), 1);
    spt_data *d = spt_data_create(m);
    /* both points at the origin, the bar hinged there: closed, but nothing can move */
    ck_assert_int_eq(spt_ndof(d), 1);
    ck_assert_int_eq(spt_constraint_rank(d), 0);
    double T[1];
    ck_assert_int_eq(spt_partial_K(d, 0, T), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), "closed loops");
    ck_assert_int_eq(spt_partial_M_q(d, T), SPT_EINVAL);
    ck_assert_int_eq(spt_constraint_force_sensitivity(d, 1, (int[]){0}, T), SPT_EINVAL);
    ck_assert_int_eq(spt_constraint_residual(d, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_assemble(NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_ndof(NULL), 0);
    ck_assert_ptr_null(spt_constraint_forces(NULL));
    spt_data_free(d);
    spt_model_free(m);

    /* a tree: nothing to close, no forces, no dmu */
    spt_model *t = fx_pendulum(3, 1);
    spt_data *dt = fx_equilibrium_at(t, 2);
    ck_assert_int_eq(spt_nloop(t), 0);
    ck_assert_int_eq(spt_ndof(dt), 1);
    ck_assert_int_eq(spt_assemble(dt), SPT_OK);
    ck_assert_ptr_null(spt_constraint_forces(dt));
    ck_assert_int_eq(spt_constraint_force_sensitivity(dt, 1, (int[]){0}, T), SPT_EINVAL);
    spt_data_free(dt);
    spt_model_free(t);
}
END_TEST

/* A loop that cannot close: the loader names it at its line (status SPT_ELOOP); so does
 * the workspace when a parameter value moves the link out of reach. */
static const char reachable[] =
    "parameters: {m: 1, M: 4, l: 0.3, off: 0}\n"
    "bodies:\n"
    "  - name: spindle\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: arm1\n"
    "    joint: {name: a1, parent: spindle, axis: [0, -1, 0], initial: 0.9}\n"
    "    point: {mass: m, at: [0, 0, -l]}\n"
    "  - name: sleeve\n"
    "    joint: {name: s, type: prismatic, parent: spindle, axis: [0, 0, -1], initial: 0.37}\n"
    "    point: {mass: M}\n"
    "  - name: link1\n"
    "    joint: {name: b1, parent: sleeve, at: [off, 0, 0], axis: [0, 1, 0], initial: 0.9}\n"
    "loops:\n"
    "  - {name: ball1, type: ball, body: link1, at: [0, 0, l], to: arm1, to_at: [0, 0, -l]}\n";

START_TEST(cannot_close)
{
    spt_error err;
    const char *path = "tests/data/invalid/loop_cannot_close/model.yaml";
    ck_assert_ptr_null(spt_load_model(path, &err));
    ck_assert_int_eq(err.status, SPT_ELOOP);
    ck_assert_int_eq(err.line, 15);
    ck_assert_message(err.text, "ball1");
    ck_assert_message(err.text, "m apart");
    spt_model *m = fx_load_text(reachable);
    spt_data *d = spt_data_create(m);
    ck_assert_int_eq(spt_ndof(d), 1);
    ck_assert_int_eq(spt_set_param_by_name(d, "off", 1.0), SPT_OK);
    ck_assert_int_eq(spt_assemble(d), SPT_ELOOP);
    const spt_error *e = spt_data_last_error(d);
    ck_assert_int_eq(e->status, SPT_ELOOP);
    ck_assert_int_eq(e->line, 14);
    ck_assert_int_eq(e->column, 5);
    ck_assert_message(e->text, "ball1");
    ck_assert_int_eq(spt_set_omega(d, 20), SPT_OK);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_ELOOP);
    /* back in reach */
    ck_assert_int_eq(spt_set_param_by_name(d, "off", 0.01), SPT_OK);
    spt_reset_q(d);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* --------------------------------------------------------------- the command ---- */

START_TEST(command)
{
    char dir[64], *out = NULL, *err = NULL;
    fx_scratch(dir);
    ck_assert_int_eq(fx_run(dir, "check " PORTER, &out, &err), 0);
    ck_assert_message(out, "loops (2):");
    ck_assert_message(out, "ball1: ball, body link1 to arm1 (3 equations)");
    ck_assert_message(out, "constraint equations: 6, rank 4 at the initial configuration");
    ck_assert_message(out, "degrees of freedom: 1");
    free(out);
    free(err);
    /* q of every tree joint, one mode; below the critical speed a status, no frequency */
    ck_assert_int_eq(fx_run(dir, "sweep " PORTER " --omega 10:20:10", &out, &err), 3);
    csv c = csv_parse(out);
    const char *cols[] = {"q:a1", "q:a2", "q:s", "q:b1", "q:b2", "lambda1", "freq1"};
    for (size_t k = 0; k < sizeof cols / sizeof *cols; k++)
        csv_col(&c, cols[k]);
    for (int k = 0; k < c.ncol; k++)
        ck_assert_msg(strcmp(c.cell[k], "freq2") != 0, "a second mode column");
    ck_assert_int_eq(c.nrow, 2);
    ck_assert_msg(strstr(csv_at(&c, 0, csv_col(&c, "status")), "singular configuration"),
                  "status '%s'", csv_at(&c, 0, csv_col(&c, "status")));
    ck_assert_str_eq(csv_at(&c, 0, csv_col(&c, "freq1")), "");
    double alpha, s, w;
    porter_closed_form(1, 4, 0.3, 20, &alpha, &s, &w);
    ck_assert_double_rel(csv_num(&c, 1, "q:s"), s, 1e-10);
    ck_assert_double_rel(csv_num(&c, 1, "freq1"), w, 1e-10);
    ck_assert_str_eq(csv_at(&c, 1, csv_col(&c, "status")), "ok");
    csv_free(&c);
    free(err);
    /* modes and sens: a mode row per degree of freedom, dq for every joint */
    ck_assert_int_eq(fx_run(dir, "sens " PORTER " --omega 20 --wrt l --csv", &out, &err), 0);
    c = csv_parse(out);
    /* param, dq of the 5 joints, dlambda1, dfreq1, dgrowth1, dzeta1 (the full problem) */
    ck_assert_int_eq(c.ncol, 1 + 5 + 4);
    ck_assert_double_rel(csv_num(&c, 0, "dq:a1"), cos(alpha) / (0.3 * sin(alpha)), 1e-9);
    csv_free(&c);
    free(err);
    ck_assert_int_eq(fx_run(dir, "modes " BIFILAR " --omega 100 --csv", &out, &err), 0);
    c = csv_parse(out);
    ck_assert_int_eq(c.nrow, 1);
    ck_assert_double_rel(csv_num(&c, 0, "freq"), 200, 1e-10);
    csv_free(&c);
    free(err);
    /* the full problem is the default on loops too: the same rows as --problem full; the
       absorber's Ĉ is round-off, so its frequency is the undamped one */
    char *full = NULL;
    ck_assert_int_eq(fx_run(dir, "modes " BIFILAR " --omega 100 --csv --problem full", &full,
                            &err), 0);
    free(err);
    ck_assert_int_eq(fx_run(dir, "modes " BIFILAR " --omega 100 --csv", &out, &err), 0);
    ck_assert_str_eq(out, full);
    free(out);
    free(full);
    free(err);
    /* the Campbell diagram of the governor: its one mode, tracked, the closed form at 20 */
    char args[700], path[128];
    snprintf(path, sizeof path, "%s/x.csv", dir);
    snprintf(args, sizeof args, "campbell " PORTER " --omega 14:40:2 -o %s", path);
    ck_assert_int_eq(fx_run(dir, args, &out, &err), 0);
    free(out);
    free(err);
    char *text = fx_read_file(path);
    ck_assert_ptr_nonnull(text);
    c = csv_parse(text); /* which owns text */
    ck_assert_int_eq(c.nrow, 14);
    ck_assert_double_eq(csv_num(&c, 3, "Omega"), 20);
    ck_assert_double_rel(csv_num(&c, 3, "freq1"), w, 1e-10);
    ck_assert_str_eq(csv_at(&c, 3, csv_col(&c, "status")), "ok");
    csv_free(&c);
    fx_scratch_remove(dir);
}
END_TEST

Suite *loops_suite(void)
{
    Suite *s = suite_create("loops");
    TCase *cf = tcase_create("closed forms");
    tcase_add_test(cf, porter_closed_forms);
    tcase_add_test(cf, porter_c_api);
    tcase_add_test(cf, porter_assembly);
    tcase_add_test(cf, porter_singular);
    tcase_add_test(cf, bifilar_order);
    tcase_add_test(cf, redundant_loops_are_the_tree);
    tcase_add_test(cf, gyroscopic_loop_is_the_tree);
    tcase_add_test(cf, gyroscopic_loop_tracks_as_the_tree);
    tcase_add_test(cf, loop_matrices_vector_duals);
    suite_add_tcase(s, cf);
    TCase *fd = tcase_create("derivatives");
    tcase_set_timeout(fd, 60);
    tcase_add_test(fd, spatial_loops_vs_fd);
    tcase_add_test(fd, spatial_loops_full_vs_fd);
    tcase_add_test(fd, porter_vs_fd);
    tcase_add_test(fd, turning_plane_vs_fd);
    tcase_add_test(fd, bifilar_derivatives);
    suite_add_tcase(s, fd);
    TCase *st = tcase_create("statistics");
    tcase_set_timeout(st, 60);
    tcase_add_test(st, statistics_on_loops);
    suite_add_tcase(s, st);
    TCase *er = tcase_create("errors");
    tcase_add_test(er, loop_errors);
    tcase_add_test(er, cannot_close);
    tcase_add_test(er, loop_to_ground_has_no_steady_state);
    suite_add_tcase(s, er);
    TCase *cli = tcase_create("command");
    tcase_set_timeout(cli, 60);
    tcase_add_test(cli, command);
    suite_add_tcase(s, cli);
    return s;
}
