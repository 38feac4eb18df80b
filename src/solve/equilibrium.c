/* The dynamic equilibrium F(q_R*) = 0 (paper Eq. 10, DESIGN Sec. 2).
 *
 * F is the gradient of the effective potential V - T (weights, springs, loads, minus
 * the kinetic energy of the prescribed motion), so a stable equilibrium is a local
 * minimum of it.  Newton with the exact AD Jacobian K̂ converges fast near one; where
 * K̂ is not positive definite (past a pitchfork, the straight-down pendulum is a saddle)
 * the step is taken along |λ| instead of λ in the mode basis, with at least
 * escape_step along each unstable mode, and the line search asks the potential to
 * fall: the iteration cannot settle back on the unstable branch. */
#include <math.h>
#include <string.h>

#include <lapacke.h>

#include "src/solve/data.h"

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
}

static double max_abs(const double *v, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(v[i]));
    return m;
}

static double dot(const double *a, const double *b, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* Newton step dq = -K⁻¹F by Cholesky; 0 if K is positive definite, else nonzero. */
static int newton_step_spd(spt_data *d, const double *K, const double *F, double *dq)
{
    int n = d->n;
    memcpy(d->A, K, (size_t)n * n * sizeof *K);
    if (LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', n, d->A, n) != 0)
        return 1;
    for (int i = 0; i < n; i++)
        dq[i] = -F[i];
    return LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', n, 1, d->A, n, dq, n);
}

/* Newton step by LU, for any nonsingular K (plain Newton: branch continuation). */
static int newton_step_lu(spt_data *d, const double *K, const double *F, double *dq)
{
    int n = d->n;
    memcpy(d->A, K, (size_t)n * n * sizeof *K);
    for (int i = 0; i < n; i++)
        dq[i] = -F[i];
    return LAPACKE_dgesv_work(LAPACK_COL_MAJOR, n, 1, d->A, n, d->ipiv, dq, n);
}

/* The modified step in the mode basis: dq = -Σ φ_j (φ_jᵀF)/|λ_j|, and along each
 * unstable mode at least escape_step (in its largest component), downhill. */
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
        double g = dot(p, F, n), l = d->lambda[j];
        double c = fabs(l) > 1e-14 * lmax ? -g / fabs(l) : 0;
        if (l < 0) {
            double big = escape / max_abs(p, n);
            if (fabs(c) < big)
                c = g > 0 ? -big : big; /* on the saddle itself (g = 0): +φ_j */
        }
        for (int i = 0; i < n; i++)
            dq[i] += c * p[i];
    }
    return SPT_OK;
}

/* A revolute joint without a spring is periodic in its angle: report it in [-π, π]
 * (a start at 2π or a long continuation must not leave 6π in the answer). */
static void wrap_angles(spt_data *d)
{
    const spt_model *m = d->m;
    for (int i = 0; i < d->n; i++) {
        int b = m->free_body[i];
        if (m->bodies[b].joint.type == SPT_REVOLUTE && d->pr.geom[b].stiffness == 0)
            d->q[i] = remainder(d->q[i], 2 * 3.14159265358979323846) + 0.0; /* no -0 */
    }
}

static int no_steady_state(spt_data *d, int which, double defect)
{
    const spt_model *m = d->m;
    return spti_data_fail(d, SPT_ENOSTEADY,
                     "no steady state: the equations change as prescribed joint '%s' "
                     "moves (by %g); a steady spin needs its axis parallel to gravity, "
                     "and a slide at constant speed never has one",
                     m->bodies[m->pres_body[which]].joint.name, defect);
}

int spt_equilibrium(spt_data *d, const spt_solve_options *opts)
{
    if (!d)
        return SPT_EINVAL;
    spt_solve_options o;
    if (opts)
        o = *opts;
    else
        spt_solve_default_options(&o);
    int status = spti_data_prepare(d);
    if (status)
        return status;
    int n = d->n;
    double *q = d->q, *F = d->F, *dq = d->vec1, *qt = d->vec2, *Ft = d->vec3;
    d->linearized = 0;
    d->iterations = 0;

    spti_eval_stiffness(d, q, F, d->K);
    spti_eval_mass(d, q, d->M);
    if (!isfinite(max_abs(F, n)) || !isfinite(max_abs(d->K, n * n)))
        return spti_data_fail(d, SPT_EDOMAIN, "the residual is not finite at the starting point");
    /* forces grow with the configuration (F ~ K̂ q): far out, round-off does too */
    double scale0 = spti_force_scale(d), scale = scale0 * (1 + max_abs(q, n));
    int which;
    double defect = o.check_steady ? spti_eval_steady_defect(d, q, &which) : 0;
    if (defect > o.steady_tol * scale)
        return no_steady_state(d, which, defect);

    for (int it = 0; it < o.max_iter; it++) {
        d->iterations = it + 1;
        if (it > 0)
            spti_eval_stiffness(d, q, F, d->K);
        for (int j = 0; j < n; j++)
            for (int i = 0; i < j; i++)
                d->K[i + n * j] = d->K[j + n * i] =
                    0.5 * (d->K[i + n * j] + d->K[j + n * i]);
        int definite = newton_step_spd(d, d->K, F, dq) == 0;
        if (!definite) {
            if (o.stable_branch) {
                spti_eval_mass(d, q, d->M);
                status = newton_step_modal(d, F, o.escape_step, dq);
                if (status)
                    return status;
            } else if (newton_step_lu(d, d->K, F, dq) != 0) {
                return spti_data_fail(d, SPT_ENOCONV, "Newton: the stiffness matrix is singular");
            }
        }
        /* Line search: the potential must fall (always, off the definite region, so
         * that no saddle can attract), or, near a minimum where V is flat to round-off,
         * the residual must. */
        double V = o.stable_branch ? spti_eval_potential(d, q) : 0;
        double slope = dot(F, dq, n), fnorm = sqrt(dot(F, F, n));
        double t = 1;
        int accepted = 0;
        for (int ls = 0; ls < 60 && !accepted; ls++, t *= 0.5) {
            for (int i = 0; i < n; i++)
                qt[i] = q[i] + t * dq[i];
            if (o.stable_branch) {
                double Vt = spti_eval_potential(d, qt);
                if (isfinite(Vt) && Vt <= V + 1e-4 * t * fmin(slope, 0)) {
                    accepted = 1;
                    break;
                }
                if (!definite)
                    continue;
            }
            spti_eval_residual(d, qt, Ft);
            if (sqrt(dot(Ft, Ft, n)) <= (1 - 1e-4 * t) * fnorm) {
                accepted = 1;
                break;
            }
        }
        if (!accepted) {
            /* no descent: fine at round-off level (take the step), a failure otherwise */
            if (max_abs(dq, n) > 1e3 * o.step_tol * (1 + max_abs(q, n)) && fnorm != 0)
                return spti_data_fail(d, SPT_ENOCONV,
                                 "Newton: the line search found no descent (max |F| = %g)",
                                 max_abs(F, n));
            t = 1;
        }
        for (int i = 0; i < n; i++)
            q[i] += t * dq[i];
        if (!isfinite(max_abs(q, n)))
            return spti_data_fail(d, SPT_ENOCONV, "Newton diverged");
        if (t * max_abs(dq, n) > o.step_tol * (1 + max_abs(q, n)))
            continue;

        /* Converged in q: is the residual small, and is the equilibrium stable? */
        wrap_angles(d);
        status = spti_linearize_prepared(d, o.stability_tol, o.gyro);
        if (status)
            return status;
        if (o.stable_branch && d->n_unstable > 0)
            continue; /* a saddle: the next step leaves it along the unstable modes */
        /* The force scale where the solve started bounds the one here: a mechanism that
         * ran away (q ~ 1e12 m, M̂ ~ q²) would otherwise accept any residual. */
        scale = fmin(spti_force_scale(d), 1e3 * scale0);
        if (max_abs(F, n) > o.residual_tol * scale)
            continue;
        defect = o.check_steady ? spti_eval_steady_defect(d, q, &which) : 0;
        if (defect > o.steady_tol * scale)
            return no_steady_state(d, which, defect);
        return SPT_OK;
    }
    d->linearized = 0;
    if (o.stable_branch && d->n_unstable > 0)
        return spti_data_fail(d, SPT_ENOCONV,
                         "no stable equilibrium reached in %d iterations (is the spin too "
                         "fast for the springs and gravity to hold the mechanism?)",
                         o.max_iter);
    return spti_data_fail(d, SPT_ENOCONV, "Newton did not converge in %d iterations (max |F| = %g)",
                     o.max_iter, max_abs(F, n));
}
