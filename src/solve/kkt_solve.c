/* The dynamic equilibrium of a mechanism with closed loops (DESIGN Sec. 9): V_eff
 * stationary on the constraint manifold, the KKT system
 *     G(q, μ) = F(q) + Φ_qᵀ μ = 0,   Φ(q) = 0.
 * Newton in its null-space form: on the manifold (the loops closed), μ solves the first
 * block in the least-squares sense, the step is δq = N δz with K̂ δz = -Nᵀ F, K̂ = Nᵀ H N
 * (H with the μ term), and the trial point is closed again by Gauss-Newton (the KKT
 * Newton step up to second order, which the closure supplies).  As for a tree
 * (equilibrium.c) the step is taken in the reduced mode basis with |λ| where K̂ is not
 * positive definite, the line search asks the potential to fall, and the answer is a
 * stable equilibrium: H positive definite on the tangent space. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "src/solve/kkt.h"
#include "src/base/vector.h"

/* As in equilibrium.c: a step the line search rejects is still taken within
 * ROUNDOFF_STEPS step tolerances, and the force scale may grow at most RUNAWAY_SCALE
 * times over the solve. */
#define ROUNDOFF_STEPS 1e3
#define RUNAWAY_SCALE 1e3

/* The reduced state at q (closed): Φ_q and N, F, μ, H, K̂ = NᵀHN into d->K and the
 * reduced gradient g = NᵀF. */
static int reduced_state(spt_data *d, const double *q)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, nd = d->nd;
    spti_kkt_jacobian(d, q, w->phi, w->J);
    int status = spti_kkt_factor(d, NULL);
    if (status)
        return status;
    spti_eval_residual(d, q, d->F);
    spti_kkt_multipliers(d, d->F);
    spti_kkt_hessian(d, q, w->mu, NULL, w->H);
    spti_kkt_reduce(d, w->H, d->K);
    for (int c = 0; c < nd; c++)
        w->g[c] = spti_dot(&w->N[(size_t)n * c], d->F, n);
    if (!isfinite(spti_max_abs(d->K, nd * nd)) || !isfinite(spti_max_abs(w->g, nd)) ||
        !isfinite(spti_max_abs(w->mu, w->m)))
        return spti_data_fail(d, SPT_EDOMAIN, "the residual is not finite at this point");
    return SPT_OK;
}

/* max |Nᵀ F| at q (closed), with N at q: the KKT residual |G| with least-squares μ. */
static double reduced_residual(spt_data *d, const double *q)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n;
    spti_kkt_jacobian(d, q, w->phi, w->J);
    if (spti_kkt_factor(d, NULL))
        return INFINITY;
    double *F = w->v2, s = 0;
    spti_eval_residual(d, q, F);
    for (int c = 0; c < d->nd; c++) {
        double g = spti_dot(&w->N[(size_t)n * c], F, n);
        s += g * g;
    }
    return sqrt(s);
}

/* ------------------------------------------------------------ direction ---- */

/* The modified step in the reduced mode basis of (K̂, M̂) where K̂ is not positive
 * definite: dz = -Σ φ_j (φ_jᵀg)/|λ_j|, and along each unstable mode at least escape_step
 * in the largest joint coordinate of x_j = N φ_j, downhill (as newton_step_modal in
 * equilibrium.c, in the reduced coordinates). */
static int modal_step(spt_data *d, const spt_solve_options *o, double *dz)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, nd = d->nd;
    spti_eval_mass(d, d->q, w->Mt);
    spti_kkt_reduce(d, w->Mt, d->M);
    int status = spti_modes_solve_dim(d, nd, d->K, d->M, 0.0, w->phir);
    if (status)
        return status;
    double lmax = 0;
    for (int j = 0; j < nd; j++)
        lmax = fmax(lmax, fabs(d->lambda[j]));
    memset(dz, 0, (size_t)nd * sizeof *dz);
    for (int j = 0; j < nd; j++) {
        const double *p = &w->phir[(size_t)nd * j];
        double g = spti_dot(p, w->g, nd), l = d->lambda[j];
        double c = fabs(l) > 1e-14 * lmax ? -g / fabs(l) : 0;
        if (l < 0) {
            double xmax = 0;
            for (int i = 0; i < n; i++) {
                double xi = 0;
                for (int k = 0; k < nd; k++)
                    xi += w->N[i + (size_t)n * k] * p[k];
                xmax = fmax(xmax, fabs(xi));
            }
            double big = o->escape_step / (xmax > 0 ? xmax : 1);
            if (fabs(c) < big)
                c = g > 0 ? -big : big;
        }
        for (int i = 0; i < nd; i++)
            dz[i] += c * p[i];
    }
    return SPT_OK;
}

/* The reduced step dz (nd) at q: Newton by Cholesky where K̂ is positive definite;
 * else the modal step on the stable branch, or plain Newton by LU.  Then dq = N dz. */
static int direction(spt_data *d, const spt_solve_options *o, int *definite, double *dq)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, nd = d->nd, status = SPT_OK;
    double *A = d->newton.factor, *dz = w->dz;
    for (int j = 0; j < nd; j++)
        for (int i = 0; i < j; i++)
            d->K[i + nd * j] = d->K[j + nd * i] = 0.5 * (d->K[i + nd * j] + d->K[j + nd * i]);
    memcpy(A, d->K, (size_t)nd * nd * sizeof *A);
    for (int c = 0; c < nd; c++)
        dz[c] = -w->g[c];
    *definite = LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', nd, A, nd) == 0 &&
                LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', nd, 1, A, nd, dz, nd) == 0;
    if (!*definite && o->stable_branch) {
        status = modal_step(d, o, dz);
    } else if (!*definite) {
        memcpy(A, d->K, (size_t)nd * nd * sizeof *A);
        for (int c = 0; c < nd; c++)
            dz[c] = -w->g[c];
        if (LAPACKE_dgesv_work(LAPACK_COL_MAJOR, nd, 1, A, nd, d->newton.ipiv, dz, nd) != 0) {
            /* singular K̂ at an equilibrium (no restoring force): no step */
            if (spti_max_abs(w->g, nd) <= o->residual_tol * spti_force_scale(d))
                memset(dz, 0, (size_t)nd * sizeof *dz);
            else
                status = spti_data_fail(d, SPT_ENOCONV, "Newton: the stiffness matrix on the "
                                                        "loops' independent directions is "
                                                        "singular");
        }
    }
    for (int i = 0; i < n && !status; i++) {
        double s = 0;
        for (int c = 0; c < nd; c++)
            s += w->N[i + (size_t)n * c] * dz[c];
        dq[i] = s;
    }
    return status;
}

/* ---------------------------------------------------------- line search ---- */

/* The step length along dq, each trial closed again: the potential must fall (always off
 * the definite region), or, near a minimum, the KKT residual.  On success the closed
 * trial point is in qt. */
static int line_search(spt_data *d, const spt_solve_options *o, int definite, const double *dq,
                       double *qt, double *t_out)
{
    int n = d->n, nd = d->nd;
    const double *q = d->q;
    double V = o->stable_branch ? spti_eval_potential(d, q) : 0;
    double slope = spti_dot(d->F, dq, n), gnorm = sqrt(spti_dot(d->kkt.g, d->kkt.g, nd));
    double t = 1;
    int accepted = 0;
    for (int ls = 0; ls < o->max_halvings && !accepted; ls++, t *= 0.5) {
        for (int i = 0; i < n; i++)
            qt[i] = q[i] + t * dq[i];
        if (spti_kkt_close(d, qt))
            continue;
        if (o->stable_branch) {
            double Vt = spti_eval_potential(d, qt);
            if (isfinite(Vt) && Vt <= V + o->armijo * t * fmin(slope, 0)) {
                accepted = 1;
                break;
            }
            if (!definite)
                continue;
        }
        if (reduced_residual(d, qt) <= (1 - o->armijo * t) * gnorm) {
            accepted = 1;
            break;
        }
    }
    if (!accepted) {
        if (spti_max_abs(dq, n) > ROUNDOFF_STEPS * o->step_tol * (1 + spti_max_abs(q, n)) && gnorm != 0)
            return spti_data_fail(d, SPT_ENOCONV,
                                  "Newton on the loops' constraint manifold: the line search "
                                  "found no descent (max |N'F| = %g)",
                                  spti_max_abs(d->kkt.g, nd));
        t = 1;
        memcpy(qt, q, (size_t)n * sizeof *qt);
        for (int i = 0; i < n; i++)
            qt[i] += dq[i];
        if (spti_kkt_close(d, qt))
            memcpy(qt, q, (size_t)n * sizeof *qt);
    }
    *t_out = t;
    return SPT_OK;
}

/* ------------------------------------------------------ convergence test ---- */

typedef enum { NOT_YET, CONVERGED, FAILED } test_result;

static test_result converged(spt_data *d, const spt_solve_options *o, double scale0,
                             int *status)
{
    spti_wrap_angles(d);
    if ((*status = spti_kkt_linearize(d, o->gyro)))
        return FAILED;
    if (o->stable_branch && d->n_unstable > 0)
        return NOT_YET;
    double scale = fmin(spti_force_scale(d), RUNAWAY_SCALE * scale0);
    if (spti_max_abs(d->kkt.g, d->nd) > o->residual_tol * scale)
        return NOT_YET;
    if (o->check_steady && (*status = spti_kkt_steady(d, d->q, o->steady_tol, scale)))
        return FAILED;
    return CONVERGED;
}

/* ---------------------------------------------------------------- solve ---- */

int spti_kkt_equilibrium(spt_data *d)
{
    const spt_solve_options *o = &d->opts;
    int n = d->n, nd = d->nd, status;
    double *q = d->q, *dq = d->newton.dq, *qt = d->newton.trial;
    d->linearized = 0;
    d->iterations = 0;
    if (nd <= 0)
        return spti_data_fail(d, SPT_EMODEL, "the loops leave the mechanism no degree of "
                                             "freedom: nothing to solve for");
    if ((status = spti_kkt_assemble(d, q)))
        return status;
    if ((status = reduced_state(d, q)))
        return status;
    spti_eval_mass(d, q, d->kkt.Mt);
    spti_kkt_reduce(d, d->kkt.Mt, d->M);
    double scale0 = spti_force_scale(d), scale = scale0 * (1 + spti_max_abs(q, n));
    if (o->check_steady && (status = spti_kkt_steady(d, q, o->steady_tol, scale)))
        return status;

    for (int it = 0; it < o->max_iter; it++) {
        d->iterations = it + 1;
        if (it > 0 && (status = reduced_state(d, q)))
            return status;
        int definite = 0;
        double t = 1;
        if ((status = direction(d, o, &definite, dq)) ||
            (status = line_search(d, o, definite, dq, qt, &t)))
            return status;
        double moved = 0;
        for (int i = 0; i < n; i++)
            moved = fmax(moved, fabs(qt[i] - q[i]));
        memcpy(q, qt, (size_t)n * sizeof *q);
        if (!isfinite(spti_max_abs(q, n)))
            return spti_data_fail(d, SPT_ENOCONV, "Newton diverged");
        if (moved > o->step_tol * (1 + spti_max_abs(q, n)))
            continue;
        test_result r = converged(d, o, scale0, &status);
        if (r == CONVERGED)
            return SPT_OK;
        if (r == FAILED)
            return status;
    }
    return spti_newton_exhausted(d, "Newton on the loops' constraint manifold", "N'F",
                                 spti_max_abs(d->kkt.g, nd));
}
