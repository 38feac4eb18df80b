/* Total sensitivities of a mechanism with closed loops (DESIGN Sec. 9), through the
 * moving equilibrium and the moving tangent space.
 *
 * The implicit function theorem on the KKT system G(q, μ, b) = F + Φ_qᵀ μ = 0,
 * Φ(q, b) = 0 gives
 *     H dq + Φ_qᵀ dμ = -∂G/∂b,     Φ_q dq = -∂Φ/∂b,
 * solved in two parts: dq = -Φ_q⁺ ∂Φ/∂b + N dz with K̂ dz = -Nᵀ(∂G/∂b + H dq_r), i.e. in
 * the modes x_j = N φ_j, dq = dq_r - Σ_j x_j x_jᵀ(∂G/∂b + H dq_r) / λ_j; then dμ from
 * the first block (minimum norm, as μ is; where the equations are dependent the part of
 * dμ in null(Φ_qᵀ) keeps μ of minimum norm as Φ_q moves).
 *
 * An eigenpair x = N φ of the undamped problem moves with H, M and with N itself.  With ν
 * from Φ_qᵀ ν = (H - λM) x (consistent: Nᵀ(H - λM)x = 0),
 *     dλ/db = xᵀ (dH/db - λ dM/db) x - 2 νᵀ (dΦ_q/db) x,
 * every total one directional AD pass along v = (dq, dμ, 1): a hyper-dual pass of G with
 * q = q* + x ε₁ + dq ε₂, μ = μ + dμ ε₂, b = b₀ + ε₂ returns (dH/db) x, one of Φ
 * returns (dΦ_q/db) x, and the mass pass of the tree (sensitivity.c) (dM/db) x. */
#include <complex.h>
#include <math.h>
#include <string.h>

#ifndef CMPLX /* C11, but glibc defines it for GCC only (not for clang) */
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif

#include "src/solve/kkt.h"
#include "src/base/vector.h"

/* y = A x for the tree matrix A (n x n). */
static void matvec(int n, const double *A, const double *x, double *y)
{
    for (int i = 0; i < n; i++)
        y[i] = 0;
    for (int k = 0; k < n; k++)
        for (int i = 0; i < n; i++)
            y[i] += A[i + (size_t)n * k] * x[k];
}

int spti_kkt_shift(spt_data *d, int p, double *dq)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, nd = d->nd, mc = w->m;
    double *dphi = w->c1, *dG = w->v1, *dqr = w->v2, *r = w->v3, *a = w->trial;
    spti_data_seed_dual(d, p);
    spti_kkt_phi_dual(d, &d->pd_seed, NULL, dphi);
    spti_kkt_G_dual(d, &d->pd_seed, NULL, w->mu, dG);
    /* the part that keeps the loops closed, dq_r = -Φ_q⁺ ∂Φ/∂b */
    spti_kkt_pinv(d, dphi, dqr);
    for (int i = 0; i < n; i++)
        dqr[i] = -dqr[i];
    matvec(n, w->H, dqr, r);
    for (int i = 0; i < n; i++)
        r[i] += dG[i];
    /* and along the independent directions, mode by mode */
    double lscale = d->param[0] * d->param[0], rnorm = sqrt(spti_dot(r, r, n));
    for (int j = 0; j < nd; j++)
        lscale = fmax(lscale, fabs(d->lambda[j]));
    memcpy(dq, dqr, (size_t)n * sizeof *dq);
    for (int j = 0; j < nd; j++) {
        const double *x = &d->phi[(size_t)n * j];
        double g = spti_dot(x, r, n), xn = sqrt(spti_dot(x, x, n));
        if (fabs(g) <= 1e-13 * rnorm * xn || g == 0)
            continue;
        if (fabs(d->lambda[j]) <= d->opts.singular_tol * lscale || d->lambda[j] == 0)
            return spti_data_fail(d, SPT_ESINGULAR,
                                  "the stiffness matrix on the loops' independent directions "
                                  "is singular (mode %d, lambda = %g) where the equilibrium "
                                  "must move: dq* / db is undefined",
                                  j + 1, d->lambda[j]);
        for (int i = 0; i < n; i++)
            dq[i] -= x[i] * g / d->lambda[j];
    }
    /* dμ: Φ_qᵀ dμ = -(∂G/∂b + H dq), plus P Pᵀ (dΦ_q/db) a with μ = Φ_q a and P a basis
     * of null(Φ_qᵀ) (the minimum-norm part; zero where dependent rows stay zero) */
    matvec(n, w->H, dq, r);
    for (int i = 0; i < n; i++)
        r[i] += dG[i];
    spti_kkt_pinv_t(d, r, w->dmu);
    for (int k = 0; k < mc; k++)
        w->dmu[k] = -w->dmu[k];
    if (w->rank < mc) {
        double *dJa = w->c2;
        spti_kkt_pinv(d, w->mu, a);
        spti_data_seed_hdual(d, p);
        spti_kkt_phi_hdual(d, &d->ph_seed, a, dq, dJa);
        for (int c = w->rank; c < mc; c++) {
            const double *u = &w->U[(size_t)mc * c];
            double s = spti_dot(u, dJa, mc);
            for (int k = 0; k < mc; k++)
                w->dmu[k] += s * u[k];
        }
    }
    for (int k = 0; k < mc; k++)
        if (!isfinite(w->dmu[k]))
            return spti_data_fail(d, SPT_EDOMAIN, "a sensitivity of the constraint forces is "
                                                  "not finite");
    return SPT_OK;
}

void spti_kkt_mode_pass(spt_data *d, int j, const double *dq, double *col)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, mc = w->m;
    const double *x = &d->phi[(size_t)n * j];
    double *Hx = w->v1, *Mx = w->v2;
    spti_kkt_G_hdual(d, &d->ph_seed, x, dq, w->dmu, col);
    spti_kkt_phi_hdual(d, &d->ph_seed, x, dq, &w->w[(size_t)mc * j]);
    matvec(n, w->H, x, Hx);
    matvec(n, w->Mt, x, Mx);
    for (int i = 0; i < n; i++)
        Hx[i] -= d->lambda[j] * Mx[i];
    spti_kkt_pinv_t(d, Hx, &w->nu[(size_t)mc * j]);
}

double spti_kkt_pair(const spt_data *d, int a, int b)
{
    const spti_kkt_ws *w = &d->kkt;
    int mc = w->m;
    return -(spti_dot(&w->nu[(size_t)mc * a], &w->w[(size_t)mc * b], mc) +
             spti_dot(&w->nu[(size_t)mc * b], &w->w[(size_t)mc * a], mc));
}

int spt_constraint_force_sensitivity(spt_data *d, int nvar, const int *params, double *dmu)
{
    if (!d || nvar < 0 || (nvar > 0 && (!params || !dmu)))
        return SPT_EINVAL;
    if (!d->kkt.m)
        return spti_data_fail(d, SPT_EINVAL, "spt_constraint_force_sensitivity: the model has "
                                             "no closed loops");
    if (!d->linearized || memcmp(d->q, d->q_lin, (size_t)d->n * sizeof *d->q) != 0)
        return spti_data_fail(d, SPT_EINVAL,
                              "no linearization for the current state: call spt_equilibrium "
                              "first");
    int mc = d->kkt.m;
    for (int i = 0; i < nvar; i++) {
        int p = params[i];
        if (p < 0 || p >= d->m->nparam)
            return spti_data_fail(d, SPT_EINVAL, "parameter index %d out of range", p);
        int status = spti_kkt_shift(d, p, d->sens.shift);
        if (status)
            return status;
        memcpy(&dmu[(size_t)mc * i], d->kkt.dmu, (size_t)mc * sizeof *dmu);
    }
    return SPT_OK;
}

/* ------------------------------------------------- the full problem's roots ---- */

/* y = (Φ_qᵀ)⁺ r for a complex r (n; re, im scratch) into out (m). */
static void pinv_t_complex(spt_data *d, const double complex *r, double *re, double *im,
                           double complex *out)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, mc = w->m;
    for (int i = 0; i < n; i++)
        re[i] = creal(r[i]), im[i] = cimag(r[i]);
    spti_kkt_pinv_t(d, re, w->c1);
    spti_kkt_pinv_t(d, im, w->c2);
    for (int k = 0; k < mc; k++)
        out[k] = CMPLX(w->c1[k], w->c2[k]);
}

/* (dΦ_q/db) z for a complex z (conjugated if conj_z), ε₂ along dq, into out (m). */
static void dphi_q_times(spt_data *d, const double complex *z, int conj_z, const double *dq,
                         double *re, double *im, double complex *out)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, mc = w->m;
    for (int i = 0; i < n; i++)
        re[i] = creal(z[i]), im[i] = conj_z ? -cimag(z[i]) : cimag(z[i]);
    spti_kkt_phi_hdual(d, &d->ph_seed, re, dq, w->c1);
    spti_kkt_phi_hdual(d, &d->ph_seed, im, dq, w->c2);
    for (int k = 0; k < mc; k++)
        out[k] = CMPLX(w->c1[k], w->c2[k]);
}

/* r = (s² M + s C + H) z, or with its transpose (transposed), for the tree's matrices. */
static void quadratic_times(const spt_data *d, double complex s, int transposed,
                            const double complex *z, double complex *r)
{
    const spti_kkt_ws *w = &d->kkt;
    int n = d->n;
    for (int i = 0; i < n; i++) {
        double complex t = 0;
        for (int k = 0; k < n; k++) {
            size_t at = transposed ? k + (size_t)n * i : i + (size_t)n * k;
            t += (s * s * w->Mt[at] + s * w->Ct[at] + w->H[at]) * z[k];
        }
        r[i] = t;
    }
}

void spti_kkt_full_mode(spt_data *d, int j, const double *dq)
{
    spti_kkt_ws *w = &d->kkt;
    spti_full_ws *f = &d->full;
    int n = d->n, mc = w->m;
    double complex s = f->s[j];
    const double complex *x = &f->X[(size_t)n * j], *y = &f->Y[(size_t)n * j];
    double complex *r = f->dQx + (size_t)n * d->nd; /* a free column past the modes' */
    double *re = w->v1, *im = w->v2;
    size_t at = (size_t)mc * j;
    /* Q(s) x and Q(s)ᴴ y with the tree's H, M, C */
    quadratic_times(d, s, 0, x, r);
    pinv_t_complex(d, r, re, im, &w->nuR[at]);
    quadratic_times(d, conj(s), 1, y, r);
    pinv_t_complex(d, r, re, im, &w->nuL[at]);
    dphi_q_times(d, x, 0, dq, re, im, &w->Wx[at]);
    dphi_q_times(d, y, 1, dq, re, im, &w->Wy[at]);
}

double complex spti_kkt_full_pair(const spt_data *d, int a, int b)
{
    const spti_kkt_ws *w = &d->kkt;
    int mc = w->m;
    const double complex *nuR = &w->nuR[(size_t)mc * b], *Wy = &w->Wy[(size_t)mc * a];
    const double complex *nuL = &w->nuL[(size_t)mc * a], *Wx = &w->Wx[(size_t)mc * b];
    double complex r = 0;
    for (int k = 0; k < mc; k++)
        r -= nuR[k] * Wy[k] + conj(nuL[k]) * Wx[k];
    return r;
}
