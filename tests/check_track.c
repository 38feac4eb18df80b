/* Mode tracking along a sweep (src/solve/track.c, DESIGN Sec. 8) through the public API:
 * uncoupled pendulums whose frequencies cross (each tracked mode follows its own
 * pendulum, against its closed form, at fine and coarse steps, with the exhaustive and
 * the Hungarian assignment), the gyroscopic disk on a gimbal through its degenerate pair
 * at rest (forward and backward whirl keep their identities: starting there, going
 * either way, through it, across it between grid points; undamped, damped, and the
 * undamped problem's persistent pair), the rotor blade's veering (the convention: a
 * column stays on its curve and the shapes exchange, at every step), ambiguity and
 * failed midpoints, and bad input; and the campbell command (its tracked CSV against
 * the closed forms, its resonances, PNG and SVG pictures, its errors).  The models are
 * built here, from text. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef CMPLX /* C11, but glibc defines it for GCC only (not for clang) */
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif

#include <sys/stat.h>
#include <unistd.h>

#include "spintol.h"
#include "csv.h"
#include "fixtures.h"
#include "suites.h"
#include "testutil.h"

#define MAXN 4

/* ------------------------------------------------------- a tracked sweep ---- */

/* One tracked point, for the checks: the workspace (its modes in sorted order), the
 * tracker, and where in the sweep. */
typedef struct {
    spt_data *d;
    spt_tracker *t;
    double omega;
    long index;
} tpoint;

typedef void (*check_fn)(const tpoint *p, void *ctx);

/* Sweep omega = a + i h, i = 0..count-1: the stable equilibrium continued from the
 * previous speed, the full modes (unless o->undamped), a tracker step, then check. */
static void tracked_sweep(const spt_model *m, double a, double h, long count,
                          const spt_track_options *o, check_fn check, void *ctx)
{
    spt_data *d = spt_data_create(m);
    spt_tracker *t = spt_tracker_create(m);
    ck_assert_ptr_nonnull(d);
    ck_assert_ptr_nonnull(t);
    if (o)
        ck_assert_int_eq(spt_tracker_set_options(t, o), SPT_OK);
    for (long i = 0; i < count; i++) {
        double W = a + (double)i * h;
        ck_assert_int_eq(spt_set_omega(d, W), SPT_OK);
        int status = spt_equilibrium(d, NULL);
        ck_assert_msg(status == SPT_OK, "Omega = %g: %s", W, spt_data_error(d));
        if (!o || !o->undamped)
            ck_assert_msg(spt_full_modes(d) == SPT_OK, "%s", spt_data_error(d));
        status = spt_tracker_step(t, d);
        ck_assert_msg(status == SPT_OK, "step at Omega = %g: %s", W, spt_data_error(d));
        ck_assert_int_eq(spt_tracker_points(t), (int)i + 1);
        tpoint p = {d, t, W, i};
        check(&p, ctx);
    }
    spt_tracker_free(t);
    spt_data_free(d);
}

/* Component i of sorted mode k's right vector. */
static double complex component(const spt_data *d, int i, int k)
{
    int n = spt_nfree(spt_data_model(d));
    const double *V = spt_full_vectors(d, 0);
    return CMPLX(V[2 * (i + n * k)], V[2 * (i + n * k) + 1]);
}

/* ------------------------------------------------- uncoupled pendulums ---- */

/* Pendulums on a shaft spinning about z, each on its own hinge: uncoupled, because the
 * shaft's motion is prescribed.  A "flap" (a rod hanging on the axis, hinge about y or
 * x, spring k) has f² = 3g/(2L) + 3k/(mL²) - Ω², falling with the speed; a "lag" (a
 * radial rod hinged at radius R about z, spring k) has f² = 3k/(mL²) + (3R/2L) Ω²,
 * rising.  So flaps and lags cross, and the two lags cross each other. */
typedef struct {
    int lag;
    double L, k, R;
} pendulum;

static const pendulum PENDULUMS[] = {
    {0, 1.0, 2.0, 0},    /* flap about y: f² = 20.71 - Ω² */
    {1, 0.5, 0.5, 0.25}, /* lag: f² = 6 + 0.75 Ω² */
    {0, 0.8, 1.0, 0},    /* flap about x: f² = 23.07 - Ω² */
    {1, 0.4, 0.3, 0.5},  /* lag: f² = 5.625 + 1.875 Ω² */
};

static double pendulum_freq(const pendulum *p, double W)
{
    double inertia = p->L * p->L / 3; /* unit mass */
    if (p->lag)
        return sqrt(p->k / inertia + 1.5 * p->R / p->L * W * W);
    return sqrt(1.5 * FX_G / p->L + p->k / inertia - W * W);
}

/* The first np pendulums as a model file (free coordinate i = pendulum i). */
static spt_model *pendulums(int np)
{
    char text[4096];
    int used = snprintf(text, sizeof text, "bodies:\n" FX_YAML_SHAFT);
    for (int i = 0; i < np; i++) {
        const pendulum *p = &PENDULUMS[i];
        if (p->lag)
            used += snprintf(text + used, sizeof text - used,
                             "  - name: lag%d\n"
                             "    joint: {name: q%d, parent: shaft, at: [%.17g, 0, 0], "
                             "axis: [0, 0, 1], stiffness: %.17g}\n"
                             "    rod: {mass: 1, length: %.17g, direction: [%d, 0, 0]}\n",
                             i, i, i == 1 ? p->R : -p->R, p->k, p->L, i == 1 ? 1 : -1);
        else
            used += snprintf(text + used, sizeof text - used,
                             "  - name: flap%d\n"
                             "    joint: {name: q%d, parent: shaft, axis: [%d, %d, 0], "
                             "stiffness: %.17g}\n"
                             "    rod: {mass: 1, length: %.17g, direction: [0, 0, -1]}\n",
                             i, i, i == 0 ? 0 : 1, i == 0 ? 1 : 0, p->k, p->L);
    }
    ck_assert_int_lt(used, (int)sizeof text);
    return fx_load_text(text);
}

typedef struct {
    int np;
    int which[MAXN];       /* tracked mode j is pendulum which[j] */
    int perms[400][MAXN];  /* the permutation at each point (for comparing runs) */
    int crossed[MAXN];     /* steps at which mode j was flagged as crossed */
    int expected[MAXN];    /* steps whose interval holds a crossing of mode j */
    double prev_W;
    int refinements;
} pend_ctx;

static void check_pendulums(const tpoint *p, void *vctx)
{
    pend_ctx *c = vctx;
    const int *perm = spt_tracker_perm(p->t);
    const double *M = spt_mass_matrix(p->d), *freq = spt_full_freq(p->d);
    int n = c->np;
    for (int j = 0; j < n; j++) {
        int k = perm[j];
        c->perms[p->index][j] = k;
        /* the pendulum this tracked mode is: its vector's one non-zero component */
        int big = 0;
        for (int i = 1; i < n; i++)
            if (cabs(component(p->d, i, k)) > cabs(component(p->d, big, k)))
                big = i;
        if (p->index == 0)
            c->which[j] = big;
        int me = c->which[j];
        ck_assert_msg(big == me, "Omega = %g: tracked mode %d is pendulum %d, was %d",
                      p->omega, j, big, me);
        for (int i = 0; i < n; i++)
            if (i != me)
                ck_assert_msg(cabs(component(p->d, i, k)) < 1e-9 / sqrt(M[me + n * me]),
                              "Omega = %g: mode %d mixes pendulums", p->omega, j);
        ck_assert_rel_at(freq[k], pendulum_freq(&PENDULUMS[me], p->omega), 1e-10,
                         "tracked frequency", p->omega);
        ck_assert_msg(!(spt_tracker_flags(p->t, j) & SPT_TRACK_AMBIGUOUS),
                      "Omega = %g: mode %d ambiguous: %s", p->omega, j, spt_tracker_error(p->t));
        ck_assert_double_gt(spt_tracker_mac(p->t, j), 1 - 1e-12);
        c->crossed[j] += (spt_tracker_flags(p->t, j) & SPT_TRACK_CROSSED) != 0;
        /* does this mode's closed form cross another's in (prev_W, omega]? */
        if (p->index > 0) {
            int any = 0;
            for (int i = 0; i < n; i++) {
                if (i == me)
                    continue;
                double a = pendulum_freq(&PENDULUMS[me], c->prev_W) -
                           pendulum_freq(&PENDULUMS[i], c->prev_W);
                double b = pendulum_freq(&PENDULUMS[me], p->omega) -
                           pendulum_freq(&PENDULUMS[i], p->omega);
                any |= (a < 0) != (b < 0);
            }
            c->expected[j] += any;
        }
    }
    c->refinements += spt_tracker_refinements(p->t);
    c->prev_W = p->omega;
}

/* Each tracked mode follows its own pendulum through every crossing, at steps of 0.01
 * and 0.3 rad/s from 0 to 3.9, and is flagged crossed at the steps that hold one. */
static void pendulum_sweep(int np, double h, int exhaustive_max, pend_ctx *c)
{
    spt_model *m = pendulums(np);
    spt_track_options o;
    spt_track_default_options(&o);
    o.exhaustive_max = exhaustive_max;
    memset(c, 0, sizeof *c);
    c->np = np;
    long count = lround(3.9 / h) + 1;
    ck_assert_int_le(count, 400);
    tracked_sweep(m, 0, h, count, &o, check_pendulums, c);
    int crossings = 0;
    for (int j = 0; j < np; j++) {
        ck_assert_msg(c->crossed[j] == c->expected[j], "h = %g: mode %d crossed at %d steps, "
                      "its closed form at %d", h, j, c->crossed[j], c->expected[j]);
        crossings += c->expected[j];
    }
    ck_assert_int_gt(crossings, 0);
    /* each crossing is confirmed on a step of at most crossing_step: a few halvings */
    ck_assert_int_gt(c->refinements, 0);
    ck_assert_int_le(c->refinements, 20 * crossings);
    spt_model_free(m);
}

START_TEST(crossing_two_pendulums)
{
    static pend_ctx fine, coarse;
    pendulum_sweep(2, 0.01, 6, &fine);
    pendulum_sweep(2, 0.3, 6, &coarse);
    /* the crossing at 2.8993 rad/s: each mode crossed once, and the columns exchanged
     * sorted places there, at both steps */
    for (int j = 0; j < 2; j++) {
        ck_assert_int_eq(fine.crossed[j], 1);
        ck_assert_int_eq(coarse.crossed[j], 1);
    }
    ck_assert_int_eq(fine.perms[0][0], 0);
    ck_assert_int_eq(fine.perms[390][0], 1);
    ck_assert_int_eq(coarse.perms[13][0], 1);
}
END_TEST

/* Four pendulums, five crossings; the Hungarian algorithm (exhaustive_max = 0) and the
 * exhaustive search give the same permutations. */
START_TEST(crossings_four_pendulums)
{
    static pend_ctx exhaustive, hungarian;
    double steps[] = {0.01, 0.3};
    for (int s = 0; s < 2; s++) {
        pendulum_sweep(4, steps[s], 6, &exhaustive);
        pendulum_sweep(4, steps[s], 0, &hungarian);
        long count = lround(3.9 / steps[s]) + 1;
        for (long i = 0; i < count; i++)
            for (int j = 0; j < 4; j++)
                ck_assert_int_eq(exhaustive.perms[i][j], hungarian.perms[i][j]);
        int total = 0;
        for (int j = 0; j < 4; j++)
            total += exhaustive.expected[j];
        ck_assert_int_eq(total, 10); /* five crossings, two modes each */
    }
}
END_TEST

/* Undamped tracking (φ_j, ω_j) of the same pendulums: Ĉ = 0, the same permutations. */
static void check_undamped_perm(const tpoint *p, void *vctx)
{
    const pend_ctx *c = vctx;
    for (int j = 0; j < c->np; j++)
        ck_assert_int_eq(spt_tracker_perm(p->t)[j], c->perms[p->index][j]);
}

START_TEST(crossing_undamped)
{
    static pend_ctx full;
    pendulum_sweep(4, 0.3, 6, &full);
    spt_model *m = pendulums(4);
    spt_track_options o;
    spt_track_default_options(&o);
    o.undamped = 1;
    tracked_sweep(m, 0, 0.3, lround(3.9 / 0.3) + 1, &o, check_undamped_perm, &full);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------ the gyroscopic disk ---- */

/* The disk on a gimbal of tests/fixtures.h, springs fixed or turning with the shaft. */
static const char DISK_FIXED[] = FX_YAML_DISK_FIXED;
static const char DISK_SPINNING[] = FX_YAML_DISK_SPINNING;

/* With dampers c on both hinges (fixed frame). */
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

#define K_DISK 500.0
#define ID_DISK 0.05
#define IP_DISK 0.08
#define C_DISK 0.37

/* The whirl branches as analytic functions of Ω (σ = +1 forward, -1 backward): in the
 * fixed frame Id w² - σ Ip Ω w - k = 0, w_σ = (r + σ Ip Ω)/(2 Id), r = √(Ip²Ω² + 4 Id k)
 * (so dw_σ/dΩ = σ Ip/2Id at rest); the spinning frame sees w_σ - σΩ.  Damped (fixed
 * frame): the roots of Id s² + (c + i Ip Ω) s + k, s_± = (-b ± i √(4 Id k - b²))/(2 Id),
 * b = c + i Ip Ω, s_- conjugated to Im s > 0 (the principal root is analytic here). */
static double complex branch(int frame, int sigma, double W)
{
    const double Id = ID_DISK, Ip = IP_DISK, k = K_DISK;
    if (frame == 2) {
        double complex b = CMPLX(C_DISK, Ip * W), root = csqrt(4 * Id * k - b * b);
        double complex s = (-b + sigma * I * root) / (2 * Id);
        return sigma > 0 ? s : conj(s);
    }
    double r = sqrt(Ip * Ip * W * W + 4 * Id * k), w = (r + sigma * Ip * W) / (2 * Id);
    return CMPLX(0, frame == 1 ? w - sigma * W : w);
}

typedef struct {
    int frame;         /* 0 fixed, 1 spinning, 2 fixed and damped */
    int sigma[2];      /* the branch of tracked mode j (0: not known yet) */
    int crossed_steps; /* steps with a mode flagged crossed */
    int hand[2];       /* the sign of Im(conj(x_0) x_1): the whirl's direction */
} disk_ctx;

static void check_disk(const tpoint *p, void *vctx)
{
    disk_ctx *c = vctx;
    const int *perm = spt_tracker_perm(p->t);
    const double *s = spt_full_s(p->d);
    int crossed = 0;
    for (int j = 0; j < 2; j++) {
        int k = perm[j];
        double complex got = CMPLX(s[2 * k], s[2 * k + 1]);
        double scale = cabs(branch(c->frame, 1, p->omega));
        int on[2];
        for (int b = 0; b < 2; b++)
            on[b] = cabs(got - branch(c->frame, b ? 1 : -1, p->omega)) <= 1e-10 * scale;
        ck_assert_msg(on[0] || on[1], "Omega = %g: tracked root %d = %.15g%+.15gi on no branch",
                      p->omega, j, creal(got), cimag(got));
        if (!(on[0] && on[1])) { /* away from the degenerate pair */
            int sigma = on[1] ? 1 : -1;
            if (!c->sigma[j])
                c->sigma[j] = sigma;
            ck_assert_msg(sigma == c->sigma[j], "Omega = %g: tracked mode %d went from the %s "
                          "to the %s whirl", p->omega, j, c->sigma[j] > 0 ? "forward" : "backward",
                          sigma > 0 ? "forward" : "backward");
            /* and its shape turns the same way all along */
            double hand = cimag(conj(component(p->d, 0, k)) * component(p->d, 1, k));
            int sign = hand > 0 ? 1 : -1;
            if (!c->hand[j])
                c->hand[j] = sign;
            ck_assert_int_eq(sign, c->hand[j]);
        }
        ck_assert_msg(!(spt_tracker_flags(p->t, j) & SPT_TRACK_AMBIGUOUS), "Omega = %g: %s",
                      p->omega, spt_tracker_error(p->t));
        crossed |= (spt_tracker_flags(p->t, j) & SPT_TRACK_CROSSED) != 0;
        ck_assert_int_eq((spt_tracker_flags(p->t, j) & SPT_TRACK_REPEATED) != 0,
                         fabs(p->omega) < 1e-12);
    }
    c->crossed_steps += crossed;
    ck_assert_int_eq(c->sigma[0] && c->sigma[1] && c->sigma[0] == c->sigma[1], 0);
}

/* A sweep of the disk in a frame from a in steps h; the steps flagged crossed. */
static int disk_sweep(const char *text, int frame, double a, double h, long count)
{
    spt_model *m = fx_load_text(text);
    disk_ctx c = {.frame = frame};
    tracked_sweep(m, a, h, count, NULL, check_disk, &c);
    ck_assert_msg(c.sigma[0] && c.sigma[1], "both branches seen");
    spt_model_free(m);
    return c.crossed_steps;
}

/* From the degenerate pair at rest, up and down, at fine and coarse steps: forward and
 * backward whirl never swap (the pair splits as ∓Ip/2Id Ω), and nothing is crossed. */
START_TEST(degenerate_pair_from_rest)
{
    const char *texts[] = {DISK_FIXED, DISK_SPINNING, DISK_FIXED_DAMPED};
    for (int f = 0; f < 3; f++) {
        ck_assert_int_eq(disk_sweep(texts[f], f, 0, 0.3, 11), 0);
        ck_assert_int_eq(disk_sweep(texts[f], f, 0, -0.3, 11), 0);
        ck_assert_int_eq(disk_sweep(texts[f], f, 0, 0.01, 31), 0);
        ck_assert_int_eq(disk_sweep(texts[f], f, 0, 30, 11), 0);
    }
}
END_TEST

/* Through the degenerate pair, the two whirl branches cross at rest: on a grid through
 * Ω = 0 (where the pair is one cluster) and on one that straddles it, each column stays
 * on its branch, and exactly one step is flagged crossed. */
START_TEST(degenerate_pair_through_rest)
{
    const char *texts[] = {DISK_FIXED, DISK_SPINNING, DISK_FIXED_DAMPED};
    for (int f = 0; f < 3; f++) {
        ck_assert_int_eq(disk_sweep(texts[f], f, -1.5, 0.3, 11), 1);
        ck_assert_int_eq(disk_sweep(texts[f], f, -0.15, 0.01, 31), 1);
        ck_assert_int_eq(disk_sweep(texts[f], f, -1.45, 0.3, 11), 1);
        ck_assert_int_eq(disk_sweep(texts[f], f, 1.55, -0.3, 11), 1);
    }
}
END_TEST

/* The undamped problem of the fixed disk ignores Ĉ: the pair stays repeated at every
 * speed, and the tracker keeps its order without calling it ambiguous. */
static void check_persistent_pair(const tpoint *p, void *ctx)
{
    (void)ctx;
    for (int j = 0; j < 2; j++) {
        ck_assert_int_eq(spt_tracker_perm(p->t)[j], j);
        ck_assert_int_eq(spt_tracker_flags(p->t, j), SPT_TRACK_REPEATED);
        ck_assert_double_rel(spt_omega_n(p->d)[j], 100, 1e-12);
    }
    ck_assert_str_eq(spt_tracker_error(p->t), "");
    ck_assert_int_eq(spt_tracker_refinements(p->t), 0);
}

START_TEST(persistent_pair)
{
    spt_model *m = fx_load_text(DISK_FIXED);
    spt_track_options o;
    spt_track_default_options(&o);
    o.undamped = 1;
    tracked_sweep(m, 0, 0.7, 10, &o, check_persistent_pair, NULL);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------ a veering: the rotor blade ---- */

/* MAC(a, b) = |aᴴ M b|² / ((aᴴ M a)(bᴴ M b)) between sorted mode ka of da and kb of db,
 * in db's M̂. */
static double mac_between(const spt_data *da, int ka, const spt_data *db, int kb)
{
    int n = spt_nfree(spt_data_model(db));
    const double *M = spt_mass_matrix(db);
    double complex ab = 0, aa = 0, bb = 0;
    for (int i = 0; i < n; i++)
        for (int l = 0; l < n; l++) {
            double Mil = M[i + n * l];
            ab += conj(component(da, i, ka)) * Mil * component(db, l, kb);
            aa += conj(component(da, i, ka)) * Mil * component(da, l, ka);
            bb += conj(component(db, i, kb)) * Mil * component(db, l, kb);
        }
    return cabs(ab) * cabs(ab) / (creal(aa) * creal(bb));
}

typedef struct {
    spt_data *first;      /* a copy of the first point, solved */
    double freq[2];       /* tracked frequencies at the last point */
    double mac_swapped;   /* MAC of tracked 0 at the end against tracked 1 at the start */
    int crossed;
} veer_ctx;

static void check_veering(const tpoint *p, void *vctx)
{
    veer_ctx *c = vctx;
    const int *perm = spt_tracker_perm(p->t);
    for (int j = 0; j < 2; j++) {
        ck_assert_msg(perm[j] == j, "Omega = %g: the veering swapped the columns", p->omega);
        ck_assert(!(spt_tracker_flags(p->t, j) & SPT_TRACK_AMBIGUOUS));
        c->crossed |= (spt_tracker_flags(p->t, j) & SPT_TRACK_CROSSED) != 0;
        c->freq[j] = spt_full_freq(p->d)[perm[j]];
    }
    if (p->index == 0) {
        spt_data_copy_state(c->first, p->d);
        ck_assert_int_eq(spt_equilibrium(c->first, NULL), SPT_OK);
        ck_assert_int_eq(spt_full_modes(c->first), SPT_OK);
    }
    c->mac_swapped = mac_between(c->first, 1, p->d, perm[0]);
}

/* Flap and lag of the articulated rotor blade veer near 12.6 rad/s (Coriolis couples
 * them once the blade cones): the sorted curves approach and turn away while the shapes
 * exchange.  The convention: a column follows its shape continuously, so it stays on
 * its curve (no crossing) and leaves with the other's shape, at every step. */
START_TEST(veering_rotor_blade)
{
    spt_model *m = fx_load_file("examples/rotor_blade.yaml");
    double steps[] = {0.05, 2.5, 10, 20}, ref[2] = {0, 0};
    for (int s = 0; s < 4; s++) {
        veer_ctx c = {.first = spt_data_create(m)};
        tracked_sweep(m, 5, steps[s], lround(20 / steps[s]) + 1, NULL, check_veering, &c);
        ck_assert_int_eq(c.crossed, 0);
        ck_assert_double_gt(c.mac_swapped, 0.95);
        for (int j = 0; j < 2; j++) {
            if (s == 0)
                ref[j] = c.freq[j];
            ck_assert_double_rel(c.freq[j], ref[j], 1e-9);
        }
        spt_data_free(c.first);
    }
    ck_assert_double_lt(ref[0], ref[1]);
    spt_model_free(m);
}
END_TEST

/* The same blade with gravity 5e-4 m/s²: it hardly cones, Coriolis hardly couples flap
 * and lag, and the veering is a few 1e-4 rad/s wide, far narrower than a coarse step
 * (the shapes look exchanged from one speed to the next, as at a crossing).  The swap
 * is refined down to crossing_step (1e-4) and found to be a veering, at steps of 0.01
 * and 10 alike; with crossing_step = 0.01 it counts as a crossing, at both steps. */
typedef struct {
    int crossed, swapped;
} narrow_ctx;

static void check_narrow(const tpoint *p, void *vctx)
{
    narrow_ctx *c = vctx;
    c->swapped = spt_tracker_perm(p->t)[0] != 0;
    for (int j = 0; j < 2; j++)
        c->crossed |= (spt_tracker_flags(p->t, j) & SPT_TRACK_CROSSED) != 0;
}

START_TEST(veering_narrow)
{
    char *text = fx_read_file("examples/rotor_blade.yaml");
    ck_assert_ptr_nonnull(text);
    char *params = strstr(text, "parameters:");
    ck_assert_ptr_nonnull(params);
    char buf[4096];
    snprintf(buf, sizeof buf, "%.*sgravity: [0, 0, -5e-4]\n%s", (int)(params - text), text, params);
    spt_model *m = fx_load_text(buf);
    double steps[] = {0.01, 10};
    for (int s = 0; s < 2; s++)
        for (int loose = 0; loose < 2; loose++) {
            spt_track_options o;
            spt_track_default_options(&o);
            if (loose)
                o.crossing_step = 0.01;
            narrow_ctx c = {0, 0};
            tracked_sweep(m, 5, steps[s], lround(20 / steps[s]) + 1, &o, check_narrow, &c);
            ck_assert_msg(c.crossed == loose && c.swapped == loose, "step %g, crossing_step %g: "
                          "crossed %d, swapped %d", steps[s], o.crossing_step, c.crossed,
                          c.swapped);
        }
    spt_model_free(m);
    free(text);
}
END_TEST

/* ---------------------------------------------- ambiguity, failed midpoints ---- */

static void check_ambiguous(const tpoint *p, void *vctx)
{
    int *count = vctx;
    int any = 0;
    for (int j = 0; j < 2; j++)
        any |= (spt_tracker_flags(p->t, j) & SPT_TRACK_AMBIGUOUS) != 0;
    if (any) {
        ck_assert_message(spt_tracker_error(p->t), "ambiguous");
        (*count)++;
    } else {
        ck_assert_str_eq(spt_tracker_error(p->t), "");
    }
}

/* Steps across the veering with refinement forbidden (min_step larger than the step):
 * the match is accepted, flagged and explained. */
START_TEST(ambiguous_without_refinement)
{
    spt_model *m = fx_load_file("examples/rotor_blade.yaml");
    spt_track_options o;
    spt_track_default_options(&o);
    o.min_step = o.crossing_step = 100;
    int count = 0;
    tracked_sweep(m, 11, 1.5, 3, &o, check_ambiguous, &count);
    ck_assert_int_gt(count, 0);
    spt_model_free(m);
}
END_TEST

static void check_failed_midpoint(const tpoint *p, void *vctx)
{
    int *count = vctx;
    if (p->index == 0)
        return;
    ck_assert_int_gt(spt_tracker_refinements(p->t), 0);
    ck_assert_message(spt_tracker_error(p->t), "could not be solved");
    (*count)++;
}

/* Midpoints whose equilibrium cannot converge (one Newton iteration from a prediction
 * off the branch): the step still succeeds and says why it could not refine. */
START_TEST(failed_midpoint)
{
    spt_model *m = fx_load_file("examples/rotor_blade.yaml");
    spt_track_options o;
    spt_track_default_options(&o);
    o.solve.max_iter = 1;
    o.solve.step_tol = 1e-300;
    o.solve.residual_tol = 1e-300;
    int count = 0;
    tracked_sweep(m, 8, 10, 2, &o, check_failed_midpoint, &count);
    ck_assert_int_eq(count, 1);
    spt_model_free(m);
}
END_TEST

/* ------------------------------------------------------------ the API ---- */

START_TEST(apply_and_reset)
{
    spt_model *m = pendulums(2);
    spt_tracker *t = spt_tracker_create(m);
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(t);
    /* before any step: the identity, nothing flagged */
    ck_assert_int_eq(spt_tracker_perm(t)[0], 0);
    ck_assert_int_eq(spt_tracker_perm(t)[1], 1);
    ck_assert_int_eq(spt_tracker_points(t), 0);
    double W[] = {2.5, 3.3};
    for (int i = 0; i < 2; i++) {
        spt_set_omega(d, W[i]);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        ck_assert_int_eq(spt_full_modes(d), SPT_OK);
        double before[2] = {spt_full_freq(d)[0], spt_full_freq(d)[1]};
        ck_assert_int_eq(spt_tracker_step(t, d), SPT_OK);
        /* the midpoints are the tracker's: the caller's point is as it was */
        ck_assert_double_eq(spt_full_freq(d)[0], before[0]);
        ck_assert_double_eq(spt_full_freq(d)[1], before[1]);
    }
    /* the crossing at 2.8993 lies between: the columns have swapped */
    ck_assert_int_eq(spt_tracker_perm(t)[0], 1);
    ck_assert_int_eq(spt_tracker_perm(t)[1], 0);
    ck_assert_int_gt(spt_tracker_refinements(t), 0);
    /* rows permuted, column by column */
    double sorted[4] = {1, 2, 10, 20}, tracked[4];
    ck_assert_int_eq(spt_tracker_apply(t, 2, sorted, tracked), SPT_OK);
    ck_assert_double_eq(tracked[0], 2);
    ck_assert_double_eq(tracked[1], 1);
    ck_assert_double_eq(tracked[2], 20);
    ck_assert_double_eq(tracked[3], 10);
    ck_assert_int_eq(spt_tracker_apply(t, 0, NULL, NULL), SPT_OK);
    /* a new sweep: numbered in sorted order again */
    spt_tracker_reset(t);
    ck_assert_int_eq(spt_tracker_points(t), 0);
    ck_assert_int_eq(spt_tracker_perm(t)[0], 0);
    ck_assert_int_eq(spt_tracker_step(t, d), SPT_OK);
    ck_assert_int_eq(spt_tracker_perm(t)[0], 0);
    ck_assert_int_eq(spt_tracker_points(t), 1);
    spt_data_free(d);
    spt_tracker_free(t);
    spt_model_free(m);
}
END_TEST

START_TEST(tracker_errors)
{
    spt_model *m = pendulums(2), *other = pendulums(2);
    spt_model *open = spt_model_create();
    ck_assert_ptr_null(spt_tracker_create(NULL));
    ck_assert_ptr_null(spt_tracker_create(open)); /* not finalized */
    spt_tracker *t = spt_tracker_create(m);
    ck_assert_ptr_nonnull(t);
    spt_data *d = spt_data_create(m), *d_other = spt_data_create(other);
    /* NULL, another model, no solve yet, no full modes yet */
    ck_assert_int_eq(spt_tracker_step(NULL, d), SPT_EINVAL);
    ck_assert_int_eq(spt_tracker_step(t, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_tracker_step(t, d_other), SPT_EINVAL);
    ck_assert_message(spt_data_error(d_other), "another model");
    ck_assert_int_eq(spt_tracker_step(t, d), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), "spt_equilibrium");
    spt_set_omega(d, 1);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    ck_assert_int_eq(spt_tracker_step(t, d), SPT_EINVAL);
    ck_assert_message(spt_data_error(d), "spt_full_modes");
    ck_assert_int_eq(spt_full_modes(d), SPT_OK);
    spt_set_omega(d, 1.5); /* the modes are of another state now */
    ck_assert_int_eq(spt_tracker_step(t, d), SPT_EINVAL);
    ck_assert_int_eq(spt_tracker_points(t), 0);
    /* options */
    spt_track_options o, bad;
    spt_track_default_options(&o);
    ck_assert_int_eq(spt_tracker_set_options(t, &o), SPT_OK);
    ck_assert_int_eq(spt_tracker_set_options(NULL, &o), SPT_EINVAL);
    ck_assert_int_eq(spt_tracker_set_options(t, NULL), SPT_EINVAL);
    for (int c = 0; c < 10; c++) {
        bad = o;
        switch (c) {
        case 0: bad.margin = -0.1; break;
        case 1: bad.margin = NAN; break;
        case 2: bad.min_mac = 1.5; break;
        case 3: bad.predictor_weight = -1; break;
        case 4: bad.min_step = 0; break;
        case 5: bad.crossing_step = 1e-9; break; /* below min_step */
        case 6: bad.max_refine = -1; break;
        case 7: bad.exhaustive_max = -2; break;
        case 9: bad.exhaustive_max = 11; break;
        case 8: bad.min_mac = -0.2; break;
        }
        ck_assert_msg(spt_tracker_set_options(t, &bad) == SPT_EINVAL, "case %d accepted", c);
    }
    /* accessors */
    ck_assert_ptr_null(spt_tracker_perm(NULL));
    ck_assert_int_eq(spt_tracker_flags(t, -1), 0);
    ck_assert_int_eq(spt_tracker_flags(t, 2), 0);
    ck_assert(isnan(spt_tracker_mac(t, 2)));
    ck_assert(isnan(spt_tracker_mac(NULL, 0)));
    ck_assert_int_eq(spt_tracker_refinements(NULL), 0);
    ck_assert_int_eq(spt_tracker_points(NULL), 0);
    ck_assert_ptr_nonnull(spt_tracker_error(NULL));
    double x[2];
    ck_assert_int_eq(spt_tracker_apply(NULL, 1, x, x + 1), SPT_EINVAL);
    ck_assert_int_eq(spt_tracker_apply(t, -1, x, x), SPT_EINVAL);
    ck_assert_int_eq(spt_tracker_apply(t, 1, NULL, x), SPT_EINVAL);
    spt_tracker_reset(NULL);
    spt_tracker_free(NULL);
    spt_tracker_free(t);
    spt_data_free(d);
    spt_data_free(d_other);
    spt_model_free(open);
    spt_model_free(other);
    spt_model_free(m);
}
END_TEST


/* ------------------------------------------------------ spintol campbell ---- */

/* A scratch directory per test (Check forks each test, so a static is per test). */
static char scratch[64];

static void setup(void)
{
    fx_scratch(scratch);
}

static void teardown(void)
{
    fx_scratch_remove(scratch);
}

/* The fixed-frame disk with a tolerance on k (10 %: σ_k = 50/3 N m/rad) as a file in the
 * scratch directory; its path into path. */
static void disk_file(char *path, size_t len)
{
    char text[1024];
    snprintf(text, sizeof text, "%stolerances:\n  k: 10%%\n", DISK_FIXED);
    fx_write_file(scratch, "disk.yaml", text, path, len);
}

/* The first bytes of a file (0 if it cannot be read), and its size in *size. */
static size_t head_of(const char *path, unsigned char *buf, size_t len, long *size)
{
    struct stat st;
    *size = stat(path, &st) == 0 ? (long)st.st_size : -1;
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    size_t got = fread(buf, 1, len, f);
    fclose(f);
    return got;
}

/* The tracked CSV of the disk against its closed form: mode 1 is the backward whirl,
 * mode 2 the forward one, from the degenerate pair at rest on; their slopes; the first-
 * order std σ_k/r (dw/dk = 1/r); the sorted places; and the resonances on stdout:
 * Id K² Ω² ± Ip K Ω² = k, with std Ω_c σ_k / 2k. */
START_TEST(campbell_csv)
{
    char model[256], args[1024], *out, *err;
    disk_file(model, sizeof model);
    snprintf(args, sizeof args, "campbell %s --omega 0:150:1 --orders 1,2 -o %s/c.csv", model,
             scratch);
    ck_assert_msg(fx_run(scratch, args, &out, &err) == 0, "%s", err);
    char path[128];
    snprintf(path, sizeof path, "%s/c.csv", scratch);
    csv c = csv_parse(fx_read_file(path));
    ck_assert_int_eq(c.nrow, 151);
    const double sk = K_DISK * 0.1 / 3;
    for (int r = 0; r < c.nrow; r++) {
        double W = csv_num(&c, r, "Omega");
        ck_assert_double_rel(W, r, 1e-15);
        double rr = sqrt(IP_DISK * IP_DISK * W * W + 4 * ID_DISK * K_DISK);
        for (int j = 1; j <= 2; j++) {
            int sigma = j == 1 ? -1 : 1;
            char name[32];
            snprintf(name, sizeof name, "freq%d", j);
            ck_assert_rel_at(csv_num(&c, r, name), cimag(branch(0, sigma, W)), 1e-10, name, W);
            snprintf(name, sizeof name, "dfreq%d/dOmega", j);
            double slope = (IP_DISK * IP_DISK * W / rr + sigma * IP_DISK) / (2 * ID_DISK);
            ck_assert_msg(fabs(csv_num(&c, r, name) - slope) <= 1e-9, "%s at %g", name, W);
            snprintf(name, sizeof name, "std%d", j);
            ck_assert_rel_at(csv_num(&c, r, name), sk / rr, 1e-9, name, W);
            snprintf(name, sizeof name, "sorted%d", j);
            ck_assert_double_eq(csv_num(&c, r, name), j);
            snprintf(name, sizeof name, "kind%d", j);
            ck_assert_str_eq(csv_at(&c, r, csv_col(&c, name)), "stable");
            snprintf(name, sizeof name, "growth%d", j);
            ck_assert_double_lt(fabs(csv_num(&c, r, name)), 1e-9);
        }
        ck_assert_str_eq(csv_at(&c, r, csv_col(&c, "status")), "ok");
    }
    csv_free(&c);
    /* the resonances in the range: backward with orders 1 and 2, forward with 2 */
    struct {
        int mode;
        double K, Ic;
    } want[] = {{1, 2, ID_DISK * 4 + IP_DISK * 2}, {1, 1, ID_DISK + IP_DISK},
                {2, 2, ID_DISK * 4 - IP_DISK * 2}};
    char *line = strchr(out, '\n');
    ck_assert_ptr_nonnull(line);
    for (int i = 0; i < 3; i++) {
        int mode;
        double K, W, rpm, freq, std;
        ck_assert_msg(sscanf(line + 1, "%d %lf %lf %lf %lf %lf", &mode, &K, &W, &rpm, &freq,
                             &std) == 6, "resonance line %d: %s", i, line + 1);
        double Wc = sqrt(K_DISK / want[i].Ic);
        ck_assert_int_eq(mode, want[i].mode);
        ck_assert_double_eq(K, want[i].K);
        ck_assert_double_rel(W, Wc, 1e-8);
        ck_assert_double_rel(rpm, Wc * 30 / 3.14159265358979323846, 1e-3);
        ck_assert_double_rel(freq, K * Wc, 1e-8);
        ck_assert_double_rel(std, Wc / (2 * K_DISK) * sk, 1e-3);
        line = strchr(line + 1, '\n');
        ck_assert_ptr_nonnull(line);
    }
    ck_assert_str_eq(line + 1, "");
    free(out);
    free(err);
}
END_TEST

/* Without -o the tracked data go to stdout; the two pendulums at a coarse step cross
 * at 2.8993 rad/s, and the columns follow their pendulums (sorted places swap). */
START_TEST(campbell_crossing_stdout)
{
    char text[4096], path[256], args[512], *out, *err;
    int used = snprintf(text, sizeof text, "bodies:\n" FX_YAML_SHAFT);
    used += snprintf(text + used, sizeof text - used,
                     "  - name: flap0\n"
                     "    joint: {name: q0, parent: shaft, axis: [0, 1, 0], stiffness: 2}\n"
                     "    rod: {mass: 1, length: 1, direction: [0, 0, -1]}\n"
                     "  - name: lag1\n"
                     "    joint: {name: q1, parent: shaft, at: [0.25, 0, 0], axis: [0, 0, 1], "
                     "stiffness: 0.5}\n"
                     "    rod: {mass: 1, length: 0.5, direction: [1, 0, 0]}\n");
    fx_write_file(scratch, "two.yaml", text, path, sizeof path);
    snprintf(args, sizeof args, "campbell %s --omega 0:3.9:0.3", path);
    ck_assert_msg(fx_run(scratch, args, &out, &err) == 0, "%s", err);
    csv c = csv_parse(out);
    ck_assert_int_eq(c.nrow, 14);
    ck_assert_int_eq(c.ncol, 1 + 6 * 2 + 1); /* no std columns without tolerances */
    for (int r = 0; r < c.nrow; r++) {
        double W = csv_num(&c, r, "Omega");
        /* mode 1 is the lag (lower at rest), mode 2 the flap */
        ck_assert_rel_at(csv_num(&c, r, "freq1"), pendulum_freq(&PENDULUMS[1], W), 1e-10,
                         "lag", W);
        ck_assert_rel_at(csv_num(&c, r, "freq2"), pendulum_freq(&PENDULUMS[0], W), 1e-10,
                         "flap", W);
        ck_assert_double_eq(csv_num(&c, r, "sorted1"), W < 2.8993 ? 1 : 2);
        ck_assert_double_eq(csv_num(&c, r, "sorted2"), W < 2.8993 ? 2 : 1);
    }
    csv_free(&c);
    free(err);
}
END_TEST

/* sweep --track on two pendulums whose frequencies cross near 3.3 rad/s (a flap hinged
 * on the axis, falling as sqrt((k + m g L/2)/I - W^2); a lag hinged at e, rising as
 * sqrt((k + W^2 e m L/2)/I)): each mode's freq, dfreq/dkf and std follow its own closed
 * form on both problems, sorted<j> says where it is, lambda stays ascending; without
 * --track the columns swap. */
static double flap_lambda(double W)
{
    double inertia = 2 * 0.8 * 0.8 / 3;
    return (3 + 2 * 9.80665 * 0.4) / inertia - W * W;
}

static double lag_freq(double W)
{
    double inertia = 1.5 * 0.6 * 0.6 / 3;
    return sqrt((1 + W * W * 0.3 * 1.5 * 0.3) / inertia);
}

START_TEST(sweep_track)
{
    static const char model[] =
        "parameters: {kf: 3, kl: 1}\n"
        "bodies:\n" FX_YAML_SHAFT
        "  - name: flap\n"
        "    joint: {name: f, parent: shaft, axis: [0, 1, 0], stiffness: kf}\n"
        "    rod: {mass: 2, length: 0.8, direction: [0, 0, -1]}\n"
        "  - name: lag\n"
        "    joint: {name: l, parent: shaft, at: [0.3, 0, 0], axis: [0, 0, 1], stiffness: kl}\n"
        "    rod: {mass: 1.5, length: 0.6, direction: [1, 0, 0]}\n"
        "tolerances:\n"
        "  kf: 10%\n";
    char path[256], args[512], *out, *err;
    fx_write_file(scratch, "cross.yaml", model, path, sizeof path);
    double If = 2 * 0.8 * 0.8 / 3;
    for (int undamped = 0; undamped < 2; undamped++) {
        snprintf(args, sizeof args, "sweep %s --omega 0:4.5:0.5 --track%s", path,
                 undamped ? " --problem undamped" : "");
        ck_assert_msg(fx_run(scratch, args, &out, &err) == 0, "%s: %s", args, err);
        csv c = csv_parse(out);
        ck_assert_int_eq(c.nrow, 10);
        for (int r = 0; r < c.nrow; r++) {
            double W = csv_num(&c, r, "Omega"), wf = sqrt(flap_lambda(W));
            int crossed = wf < lag_freq(W);
            ck_assert_rel_at(csv_num(&c, r, "freq1"), lag_freq(W), 1e-10, "lag", W);
            ck_assert_rel_at(csv_num(&c, r, "freq2"), wf, 1e-10, "flap", W);
            ck_assert_rel_at(csv_num(&c, r, "dfreq2/dkf"), 1 / (2 * If * wf), 1e-8, "dflap",
                             W);
            ck_assert_rel_at(csv_num(&c, r, "std2"), 0.3 / 3 / (2 * If * wf), 1e-8, "std",
                             W);
            ck_assert_double_eq(csv_num(&c, r, "std1"), 0);
            ck_assert_double_eq(csv_num(&c, r, "sorted1"), crossed ? 2 : 1);
            ck_assert_double_eq(csv_num(&c, r, "sorted2"), crossed ? 1 : 2);
            /* the stiffness eigenvalues stay ascending */
            ck_assert_rel_at(csv_num(&c, r, "lambda1"),
                             fmin(flap_lambda(W), lag_freq(W) * lag_freq(W)), 1e-10, "lambda1",
                             W);
            ck_assert_str_eq(csv_at(&c, r, csv_col(&c, "status")), "ok");
        }
        csv_free(&c);
        free(err);
    }
    snprintf(args, sizeof args, "sweep %s --omega 4:4:1", path);
    ck_assert_int_eq(fx_run(scratch, args, &out, &err), 0);
    csv c = csv_parse(out);
    ck_assert_rel_at(csv_num(&c, 0, "freq1"), sqrt(flap_lambda(4)), 1e-10, "sorted", 4);
    for (int k = 0; k < c.ncol; k++)
        ck_assert_msg(strncmp(c.cell[k], "sorted", 6) != 0, "a sorted column without --track");
    csv_free(&c);
    free(err);
    /* closed loops: tracked in all the tree's coordinates, the same frequencies */
    char *plain = NULL;
    ck_assert_int_eq(fx_run(scratch, "sweep examples/porter_governor.yaml --omega 16:30:2",
                            &plain, &err), 0);
    free(err);
    ck_assert_int_eq(fx_run(scratch, "sweep examples/porter_governor.yaml --omega 16:30:2 "
                                     "--track", &out, &err), 0);
    csv a = csv_parse(plain), b = csv_parse(out);
    ck_assert_int_eq(a.nrow, 8);
    ck_assert_int_eq(b.nrow, 8);
    for (int r = 0; r < 8; r++) {
        ck_assert_str_eq(csv_at(&b, r, csv_col(&b, "freq1")), csv_at(&a, r, csv_col(&a, "freq1")));
        ck_assert_str_eq(csv_at(&b, r, csv_col(&b, "sorted1")), "1");
    }
    csv_free(&a); /* and plain, out: the csv owns its text */
    csv_free(&b);
    free(err);
}
END_TEST

/* PNG and SVG pictures through gnuplot: created, the right magic bytes, not tiny. */
START_TEST(campbell_pictures)
{
    char model[256], args[1024], path[128], *err;
    disk_file(model, sizeof model);
    const char *ext[] = {"png", "svg", "PNG"};
    for (int i = 0; i < 3; i++) {
        snprintf(args, sizeof args, "campbell %s --omega 0:150:2 --orders 1,2,3 -o %s/c.%s",
                 model, scratch, ext[i]);
        ck_assert_msg(fx_run(scratch, args, NULL, &err) == 0, "%s: %s", args, err);
        free(err);
        snprintf(path, sizeof path, "%s/c.%s", scratch, ext[i]);
        unsigned char head[64] = {0};
        long size;
        size_t got = head_of(path, head, sizeof head - 1, &size);
        ck_assert_msg(got > 8 && size > 10000, "%s: %ld bytes", path, size);
        if (i != 1)
            ck_assert_msg(!memcmp(head, "\x89PNG\r\n\x1a\n", 8), "%s is no PNG", path);
        else
            ck_assert_msg(strstr((char *)head, "<?xml") || strstr((char *)head, "<svg"),
                          "%s is no SVG: %s", path, head);
    }
    /* no temporary folder is left behind */
    snprintf(args, sizeof args, "campbell %s --omega 0:10:5 -o %s/d.png", model, scratch);
    char env[128];
    snprintf(env, sizeof env, "%s/tmp", scratch);
    ck_assert_int_eq(mkdir(env, 0700), 0);
    setenv("TMPDIR", env, 1);
    ck_assert_int_eq(fx_run(scratch, args, NULL, NULL), 0);
    unsetenv("TMPDIR");
    ck_assert_int_eq(rmdir(env), 0); /* empty */
}
END_TEST

/* A speed that fails (the rotor blade has no equilibrium found at rest): its row is
 * empty with the reason, the others are there, the picture is drawn (with a single
 * resonance), and the exit status is 3. */
START_TEST(campbell_failed_speed)
{
    char args[512], path[128], *out, *err;
    snprintf(args, sizeof args, "campbell examples/rotor_blade.yaml --omega 0:20:5 -o %s/rb.csv",
             scratch);
    ck_assert_int_eq(fx_run(scratch, args, &out, &err), 3);
    ck_assert_message(err, "1 of 5 speeds failed");
    free(out);
    free(err);
    snprintf(path, sizeof path, "%s/rb.csv", scratch);
    csv c = csv_parse(fx_read_file(path));
    ck_assert_int_eq(c.nrow, 5);
    ck_assert_str_eq(csv_at(&c, 0, csv_col(&c, "freq1")), "");
    ck_assert_message(csv_at(&c, 0, csv_col(&c, "status")), "Newton");
    for (int r = 1; r < 5; r++) {
        ck_assert_str_eq(csv_at(&c, r, csv_col(&c, "status")), "ok");
        ck_assert_double_gt(csv_num(&c, r, "freq2"), csv_num(&c, r, "freq1"));
    }
    csv_free(&c);
    snprintf(args, sizeof args, "campbell examples/rotor_blade.yaml --omega 0:20:5 -o %s/rb.png",
             scratch);
    ck_assert_int_eq(fx_run(scratch, args, &out, NULL), 3);
    ck_assert_message(out, "12.63968");
    free(out);
    snprintf(path, sizeof path, "%s/rb.png", scratch);
    unsigned char head[8];
    long size;
    ck_assert_int_eq(head_of(path, head, sizeof head, &size), 8);
    ck_assert(!memcmp(head, "\x89PNG\r\n\x1a\n", 8));
}
END_TEST

/* Usage errors (exit 1, a message, no output file), gnuplot missing, a model error. */
START_TEST(campbell_errors)
{
    char model[256], args[1024], path[128], *out, *err;
    disk_file(model, sizeof model);
    struct {
        const char *args, *says;
    } cases[] = {
        {"--omega 0:10:1 -o %s/c.pdf", ".png"},
        {"--omega 0:10:1 -o %s/c", ".csv"},
        {"--omega 0:10:1 --bogus -o %s/c.png", "campbell --help"},
        {"-o %s/c.png", "--omega is required"},
        {"--omega 0:10 -o %s/c.png", "A:B:STEP"},
        {"--omega 0:10:1 --orders 0 -o %s/c.png", "positive"},
        {"--omega 0:10:1 --orders 1,x -o %s/c.png", "--orders"},
        {"--omega 0:10:1 --orders , -o %s/c.png", "K1,K2"},
        {"--omega 0:1e7:1 -o %s/c.png", "speeds"},
        {"--omega 0:10:1 --tol nope=3%% -o %s/c.png", "unknown parameter"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char opts[256];
        snprintf(opts, sizeof opts, cases[i].args, scratch);
        snprintf(args, sizeof args, "campbell %s %s", model, opts);
        ck_assert_msg(fx_run(scratch, args, &out, &err) == 1, "%s: not a usage error", args);
        ck_assert_msg(strstr(err, cases[i].says), "%s: '%s' does not say '%s'", args, err,
                      cases[i].says);
        ck_assert_str_eq(out, "");
        free(out);
        free(err);
    }
    snprintf(path, sizeof path, "%s/c.png", scratch);
    ck_assert_int_ne(access(path, F_OK), 0);
    /* a model error is 2; --help is 0 */
    fx_write_file(scratch, "bad.yaml", "bodies: []\n", path, sizeof path);
    snprintf(args, sizeof args, "campbell %s --omega 0:1:1", path);
    ck_assert_int_eq(fx_run(scratch, args, NULL, NULL), 2);
    ck_assert_int_eq(fx_run(scratch, "campbell --help", &out, NULL), 0);
    ck_assert_ptr_nonnull(strstr(out, "usage: spintol campbell"));
    free(out);
    ck_assert_int_eq(fx_run(scratch, "help campbell", &out, NULL), 0);
    ck_assert_ptr_nonnull(strstr(out, "usage: spintol campbell"));
    free(out);
    ck_assert_int_eq(fx_run(scratch, "--help", &out, NULL), 0);
    ck_assert_ptr_nonnull(strstr(out, "campbell MODEL"));
    free(out);
    /* no gnuplot on PATH: a picture is refused before any work, an existing file kept;
     * the data need no gnuplot */
    snprintf(path, sizeof path, "%s/keep.png", scratch);
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs("old", f);
    fclose(f);
    char *old_path = strdup(getenv("PATH") ? getenv("PATH") : "/usr/bin:/bin");
    setenv("PATH", "/nonexistent", 1);
    snprintf(args, sizeof args, "campbell %s --omega 0:10:1 -o %s", model, path);
    int rc = fx_run(scratch, args, &out, &err);
    setenv("PATH", old_path, 1); /* the teardown needs rm */
    free(old_path);
    ck_assert_int_eq(rc, 1);
    ck_assert_msg(strstr(err, "gnuplot-nox"), "%s", err);
    free(out);
    free(err);
    char *kept = fx_read_file(path);
    ck_assert_str_eq(kept, "old");
    free(kept);
    snprintf(args, sizeof args, "campbell %s --omega 0:10:1 -o %s/c.csv", model, scratch);
    ck_assert_int_eq(fx_run(scratch, args, NULL, NULL), 0);
}
END_TEST

Suite *track_suite(void)
{
    Suite *s = suite_create("track");
    TCase *tc = tcase_create("crossings");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, crossing_two_pendulums);
    tcase_add_test(tc, crossings_four_pendulums);
    tcase_add_test(tc, crossing_undamped);
    suite_add_tcase(s, tc);

    tc = tcase_create("degenerate");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, degenerate_pair_from_rest);
    tcase_add_test(tc, degenerate_pair_through_rest);
    tcase_add_test(tc, persistent_pair);
    suite_add_tcase(s, tc);

    tc = tcase_create("veering");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, veering_rotor_blade);
    tcase_add_test(tc, veering_narrow);
    tcase_add_test(tc, ambiguous_without_refinement);
    tcase_add_test(tc, failed_midpoint);
    suite_add_tcase(s, tc);

    tc = tcase_create("track_api");
    tcase_add_test(tc, apply_and_reset);
    tcase_add_test(tc, tracker_errors);
    suite_add_tcase(s, tc);

    tc = tcase_create("campbell");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, campbell_csv);
    tcase_add_test(tc, campbell_crossing_stdout);
    tcase_add_test(tc, sweep_track);
    tcase_add_test(tc, campbell_pictures);
    tcase_add_test(tc, campbell_failed_speed);
    tcase_add_test(tc, campbell_errors);
    suite_add_tcase(s, tc);
    return s;
}
