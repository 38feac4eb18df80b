/* The dynamic equilibrium F(q_R*) = 0 (paper Eq. 10, DESIGN Sec. 2).
 *
 * F is the gradient of the effective potential V - T (weights, springs, loads, minus
 * the kinetic energy of the prescribed motion), so a stable equilibrium is a local
 * minimum of it.  Newton with the exact AD Jacobian K̂ converges fast near one; where
 * K̂ is not positive definite (past a pitchfork, the straight-down pendulum is a saddle)
 * the step is taken along |λ| instead of λ in the mode basis, with at least
 * escape_step along each unstable mode, and the line search asks the potential to
 * fall: the iteration cannot settle back on the unstable branch. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "src/solve/kkt.h"
#include "src/base/vector.h"

void spt_solve_default_options(spt_solve_options *o)
{
    o->max_iter = 100;
    o->step_tol = 1e-12;
    o->residual_tol = 1e-9;
    o->stable_branch = 1;
    o->escape_step = 0.5;
    o->stability_tol = 1e-9;
    o->steady_tol = 1e-9;
    o->check_steady = 1;
    o->gyro = 1;
    o->armijo = 1e-4;
    o->max_halvings = 60;
    o->symmetry_tol = 1e-8;
    o->cluster_tol = 1e-8;
    o->singular_tol = 1e-12;
    o->defect_tol = 1e-6;
    o->rank_tol = 1e-9;
    o->assembly_tol = 1e-12;
    o->assembly_iter = 50;
}

/* Safety bounds, not accuracy settings: a step rejected by the line search is still
 * taken when it is within ROUNDOFF_STEPS step tolerances (the potential is flat to
 * round-off there), and the force scale of the residual test may grow at most
 * RUNAWAY_SCALE times over the solve (a mechanism running away to infinity, M̂ ~ q²,
 * would otherwise accept any residual). */
#define ROUNDOFF_STEPS 1e3
/* A Newton step within ROUNDOFF_STEP of q (relative) changes only its last bits: the
 * solve stops at q without taking it (the step tolerance is far looser: a 1e-12 step
 * near a critical speed still moves the answer). */
#define ROUNDOFF_STEP (64 * DBL_EPSILON)
#define RUNAWAY_SCALE 1e3

int spti_newton_ws_alloc(spti_newton_ws *w, int n)
{
    w->factor = calloc((size_t)n * (size_t)n + 4 * (size_t)n + 1, sizeof *w->factor);
    w->ipiv = calloc((size_t)n + 1, sizeof *w->ipiv);
    if (!w->factor || !w->ipiv)
        return -1;
    size_t nn = (size_t)n * (size_t)n;
    w->dq = w->factor + nn, w->trial = w->dq + n, w->F_trial = w->trial + n;
    w->F_full = w->F_trial + n;
    return 0;
}

void spti_newton_ws_free(spti_newton_ws *w)
{
    free(w->factor);
    free(w->ipiv);
    memset(w, 0, sizeof *w);
}

/* ------------------------------------------------------------ direction ---- */

/* A = (K + Kᵀ) / 2: the steps factor K̂'s symmetric part and leave K̂ as evaluated, so
 * that the linearization at the same q may reuse it (and test its symmetry). */
static void symmetric_part(int n, const double *K, double *A)
{
    for (int j = 0; j < n; j++)
        for (int i = 0; i <= j; i++)
            A[i + n * j] = A[j + n * i] = i == j ? K[i + n * j] : 0.5 * (K[i + n * j] + K[j + n * i]);
}

/* Newton step dq = -K⁻¹F by Cholesky; 0 if K is positive definite, else nonzero. */
static int newton_step_spd(spt_data *d, const double *K, const double *F, double *dq)
{
    int n = d->n;
    double *A = d->newton.factor;
    symmetric_part(n, K, A);
    if (LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', n, A, n) != 0)
        return 1;
    for (int i = 0; i < n; i++)
        dq[i] = -F[i];
    return LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', n, 1, A, n, dq, n);
}

/* Newton step by LU, for any nonsingular K (plain Newton: branch continuation). */
static int newton_step_lu(spt_data *d, const double *K, const double *F, double *dq)
{
    int n = d->n;
    double *A = d->newton.factor;
    symmetric_part(n, K, A);
    for (int i = 0; i < n; i++)
        dq[i] = -F[i];
    return LAPACKE_dgesv_work(LAPACK_COL_MAJOR, n, 1, A, n, d->newton.ipiv, dq, n);
}

/* The modified step in the mode basis: dq = -Σ φ_j (φ_jᵀF)/|λ_j|, and along each
 * unstable mode at least escape_step (in its largest component), downhill.  Modes with
 * |λ| at round-off of the largest take no step (they would take an infinite one). */
static int newton_step_modal(spt_data *d, const double *F, double escape, double *dq)
{
    int n = d->n;
    int status = spti_modes_solve(d, d->K, d->M, 0.0);
    if (status)
        return status;
    double lmax = 0;
    for (int j = 0; j < n; j++)
        lmax = fmax(lmax, fabs(d->lambda[j]));
    memset(dq, 0, (size_t)n * sizeof *dq);
    for (int j = 0; j < n; j++) {
        const double *p = &d->phi[(size_t)n * j];
        double g = spti_dot(p, F, n), l = d->lambda[j];
        double c = fabs(l) > 1e-14 * lmax ? -g / fabs(l) : 0;
        if (l < 0) {
            double big = escape / spti_max_abs(p, n);
            if (fabs(c) < big)
                c = g > 0 ? -big : big; /* on the saddle itself (g = 0): +φ_j */
        }
        for (int i = 0; i < n; i++)
            dq[i] += c * p[i];
    }
    return SPT_OK;
}

/* The step at q (F, K̂ current): Newton where K̂ is positive definite; elsewhere the
 * modal step on the stable branch, or plain Newton by LU to continue a branch.
 * *definite: whether K̂ was positive definite. */
static int direction(spt_data *d, const spt_solve_options *o, int *definite)
{
    int n = d->n;
    double *dq = d->newton.dq;
    *definite = newton_step_spd(d, d->K, d->F, dq) == 0;
    if (*definite)
        return SPT_OK;
    if (o->stable_branch) {
        symmetric_part(n, d->K, d->K); /* for the modes of the step */
        spti_eval_mass(d, d->q, d->M);
        return newton_step_modal(d, d->F, o->escape_step, dq);
    }
    if (newton_step_lu(d, d->K, d->F, dq) != 0) {
        /* singular K̂ at a point that already is an equilibrium (an absorber at rest has no
         * restoring force: K̂ = 0, F = 0): no step, the test accepts it */
        if (spti_max_abs(d->F, n) <= o->residual_tol * spti_force_scale(d)) {
            memset(dq, 0, (size_t)n * sizeof *dq);
            return SPT_OK;
        }
        return spti_data_fail(d, SPT_ENOCONV, "Newton: the stiffness matrix is singular");
    }
    return SPT_OK;
}

/* ---------------------------------------------------------- line search ---- */

/* The step length t along dq: the potential must fall (always, off the definite region,
 * so that no saddle can attract), or, near a minimum where V is flat to round-off, the
 * residual must.  A step that finds no descent is taken whole at round-off level and is
 * a failure otherwise.  Plain Newton (no stable branch) tests the residual only, and at
 * the full step forms it with K̂ (into the free factor space): that step is nearly
 * always taken, and the next iteration or the linearization needs K̂ there, so the
 * residual pass of the test is saved (d->K_fresh). */
static int line_search(spt_data *d, const spt_solve_options *o, int definite, double *t_out)
{
    int n = d->n;
    const double *q = d->q, *F = d->F, *dq = d->newton.dq;
    double *qt = d->newton.trial, *Ft = d->newton.F_trial;
    /* V at q: the last accepted trial's (q is that trial, bit for bit), else evaluated */
    double V = !o->stable_branch ? 0 : d->newton.V_known ? d->newton.V : spti_eval_potential(d, q);
    double Vt = 0;
    double slope = spti_dot(F, dq, n), fnorm = sqrt(spti_dot(F, F, n));
    double t = 1;
    int accepted = 0, full_known = 0; /* K̂ and F at the full step formed */
    double size = spti_max_abs(dq, n), qsize = 1 + spti_max_abs(q, n);
    int roundoff = size <= ROUNDOFF_STEPS * o->step_tol * qsize;
    int last = size <= o->step_tol * qsize; /* the step that ends the iteration */
    for (int ls = 0; ls < o->max_halvings && !accepted; ls++, t *= 0.5) {
        for (int i = 0; i < n; i++)
            qt[i] = q[i] + t * dq[i];
        if (o->stable_branch) {
            Vt = spti_eval_potential(d, qt);
            if (isfinite(Vt) && Vt <= V + o->armijo * t * fmin(slope, 0)) {
                accepted = 1;
                break;
            }
            if (!definite)
                continue;
            spti_eval_residual(d, qt, Ft);
        } else if (ls == 0) {
            /* a zero step (F = 0 exactly: a symmetric configuration) stays at q, whose K̂
             * and F are known */
            if (memcmp(qt, q, (size_t)n * sizeof *q) == 0) {
                memcpy(d->newton.factor, d->K, (size_t)n * n * sizeof *d->K);
                memcpy(Ft, F, (size_t)n * sizeof *Ft);
            } else {
                spti_eval_stiffness(d, qt, Ft, d->newton.factor);
            }
            memcpy(d->newton.F_full, Ft, (size_t)n * sizeof *Ft);
            full_known = 1;
        } else {
            spti_eval_residual(d, qt, Ft);
        }
        if (sqrt(spti_dot(Ft, Ft, n)) <= (1 - o->armijo * t) * fnorm) {
            accepted = 1;
            break;
        }
        /* a full step below the step tolerance (the last one) that does not lower the
         * residual: halving it only samples round-off, and the full step is taken */
        if (ls == 0 && last)
            break;
    }
    d->newton.V_known = 0;
    if (!accepted) {
        if (!roundoff && fnorm != 0)
            return spti_data_fail(d, SPT_ENOCONV,
                                  "Newton: the line search found no descent (max |F| = %g)",
                                  spti_max_abs(F, n));
        t = 1;
    } else if (o->stable_branch && isfinite(Vt)) {
        d->newton.V = Vt; /* q + t dq, the next q */
        d->newton.V_known = 1;
    }
    /* the full step taken (accepted, or at round-off): K̂ and F there are known */
    if (full_known && t == 1) {
        memcpy(d->K, d->newton.factor, (size_t)n * n * sizeof *d->K);
        memcpy(d->F, d->newton.F_full, (size_t)n * sizeof *d->F);
        d->K_fresh = 1;
    }
    *t_out = t;
    return SPT_OK;
}

/* ------------------------------------------------------ convergence test ---- */

/* A revolute joint without a spring is periodic in its angle: report it in [-π, π]
 * (a start at 2π or a long continuation must not leave 6π in the answer). */
void spti_wrap_angles(spt_data *d)
{
    const spt_model *m = d->m;
    for (int i = 0; i < d->n; i++) {
        int b = m->free_body[i];
        if (m->bodies[b].joint.type == SPT_REVOLUTE && d->pr.geom[b].stiffness == 0)
            d->q[i] = remainder(d->q[i], 2 * 3.14159265358979323846) + 0.0; /* no -0 */
    }
}

typedef enum { NOT_YET, CONVERGED, FAILED } test_result;

/* After a step that no longer moves q: linearize there and accept it if it is stable
 * (on the stable branch), its residual is small against the force scale (bounded by
 * the one at the start, scale0) and the steady state holds.  *status on FAILED. */
static test_result converged(spt_data *d, const spt_solve_options *o, double scale0,
                             int *status)
{
    /* the wrap may move q: then V and K̂ there are no longer known */
    memcpy(d->newton.trial, d->q, (size_t)d->n * sizeof *d->q);
    spti_wrap_angles(d);
    d->newton.V_known = 0;
    if (memcmp(d->newton.trial, d->q, (size_t)d->n * sizeof *d->q) != 0)
        d->K_fresh = 0;
    if ((*status = spti_linearize_prepared(d, o->gyro)))
        return FAILED;
    if (o->stable_branch && d->n_unstable > 0)
        return NOT_YET; /* a saddle: the next step leaves it along the unstable modes */
    double scale = fmin(spti_force_scale(d), RUNAWAY_SCALE * scale0);
    if (spti_max_abs(d->F, d->n) > o->residual_tol * scale)
        return NOT_YET;
    if (o->check_steady && (*status = spti_steady_check(d, d->q, o->steady_tol, scale, 1)))
        return FAILED;
    return CONVERGED;
}

/* ---------------------------------------------------------------- solve ---- */

static int newton(spt_data *d, const spt_solve_options *opts);

int spt_equilibrium(spt_data *d, const spt_solve_options *opts)
{
    int status = newton(d, opts);
    if (d)
        d->K_fresh = 0; /* what a failed solve left is nobody's to reuse */
    return status;
}

/* set: prepare the parameters, F, K̂ and M̂ at the start, check a steady state exists;
 * then iterate (direction, line search, step) and test, as GSL's root finders. */
static int newton(spt_data *d, const spt_solve_options *opts)
{
    if (!d)
        return SPT_EINVAL;
    if (opts)
        d->opts = *opts;
    else
        spt_solve_default_options(&d->opts);
    const spt_solve_options *o = &d->opts;
    int status = spti_data_prepare(d);
    if (status)
        return status;
    if (d->kkt.m) /* closed loops: the KKT system (DESIGN Sec. 9) */
        return spti_kkt_equilibrium(d);
    int n = d->n;
    double *q = d->q, *dq = d->newton.dq;
    d->linearized = 0;
    d->newton.V_known = 0;
    d->K_fresh = 0;
    d->iterations = 0;

    spti_eval_stiffness(d, q, d->F, d->K);
    spti_eval_mass(d, q, d->M);
    if (!isfinite(spti_max_abs(d->F, n)) || !isfinite(spti_max_abs(d->K, n * n)))
        return spti_data_fail(d, SPT_EDOMAIN, "the residual is not finite at the starting point");
    /* forces grow with the configuration (F ~ K̂ q): far out, round-off does too */
    double scale0 = spti_force_scale(d), scale = scale0 * (1 + spti_max_abs(q, n));
    if (o->check_steady && (status = spti_steady_check(d, q, o->steady_tol, scale, 0)))
        return status;

    for (int it = 0; it < o->max_iter; it++) {
        d->iterations = it + 1;
        if (it > 0 && !d->K_fresh)
            spti_eval_stiffness(d, q, d->F, d->K);
        d->K_fresh = 0;
        int definite = 0;
        double t = 1;
        if ((status = direction(d, o, &definite)))
            return status;
        /* A step at round-off: q already is the answer, and K̂ and F here are known (the
         * modal step symmetrized K̂ in place: not that one), so the linearization reuses
         * them instead of forming K̂ once more at q + dq. */
        if (!(o->stable_branch && !definite) &&
            spti_max_abs(dq, n) <= ROUNDOFF_STEP * (1 + spti_max_abs(q, n))) {
            d->K_fresh = 1;
            test_result r = converged(d, o, scale0, &status);
            if (r == CONVERGED)
                return SPT_OK;
            if (r == FAILED)
                return status;
            /* not yet (the residual is not small): take the step as before */
        }
        if ((status = line_search(d, o, definite, &t)))
            return status;
        for (int i = 0; i < n; i++)
            q[i] += t * dq[i];
        if (!isfinite(spti_max_abs(q, n)))
            return spti_data_fail(d, SPT_ENOCONV, "Newton diverged");
        if (t * spti_max_abs(dq, n) > o->step_tol * (1 + spti_max_abs(q, n)))
            continue;
        test_result r = converged(d, o, scale0, &status);
        if (r == CONVERGED)
            return SPT_OK;
        if (r == FAILED)
            return status;
    }
    return spti_newton_exhausted(d, "Newton", "F", spti_max_abs(d->F, n));
}

int spti_newton_exhausted(spt_data *d, const char *what, const char *residual, double size)
{
    const spt_solve_options *o = &d->opts;
    d->linearized = 0;
    if (o->stable_branch && d->n_unstable > 0)
        return spti_data_fail(d, SPT_ENOCONV,
                              "no stable equilibrium reached in %d iterations (is the spin too "
                              "fast for the springs and gravity to hold the mechanism?)",
                              o->max_iter);
    return spti_data_fail(d, SPT_ENOCONV, "%s did not converge in %d iterations (max |%s| = %g)",
                          what, o->max_iter, residual, size);
}
