/* Total sensitivities of the full problem's roots (DESIGN Sec. 8).
 *
 * For a simple root s with right and left vectors x, y, differentiating Q(s) x = 0
 * along b (x and s move, the matrices move with b and with the equilibrium) and
 * multiplying by yᴴ gives
 *     ds/db = -yᴴ (s² M̂' + s Ĉ' + K̂') x / yᴴ (2 s M̂ + Ĉ) x,
 * with the primes the totals along v = (dq* / db, 1) of Sec. 5.  The numerator needs no
 * matrix: τ_R(q, q̇, q̈) is linear in q̈ with coefficient M̂, so at the equilibrium its
 * derivative along (a_q, a_v, a_a) in (q_R, q̇_R, q̈_R) is K̂ a_q + Ĉ a_v + M̂ a_a.  One
 * hyper-dual pass with ε₁ along (a, s a, s² a) in (q, q̇, q̈) and ε₂ along v (q along
 * dq* / db, b seeded) returns (K̂' + s Ĉ' + s² M̂') a in its ε₁ε₂ part, for real s and a.
 * A complex x and s take two passes, the real and imaginary parts of (x, s x, s² x):
 * the matrices are real.  A real root takes one.  The ε₁ part is Q(s) x (≈ 0).  Where
 * Ĉ = 0 exactly (planar mechanisms) a simple root's numerator is the undamped dλ/db and
 * takes no pass of its own after spt_sensitivity (undamped_simple).
 *
 * A cluster of r semi-simple repeated roots (a symmetric rotor at rest, identical
 * arms) with bases X, Y: Yᴴ(Q' + μ Q_s)X c = 0, so the r derivatives μ are the
 * eigenvalues of -(Yᴴ Q_s X)⁻¹ (Yᴴ Q' X), the full problem's form of Sec. 5's cluster
 * rule.  Where Yᴴ Q_s X is singular (a defective root) no derivative exists.
 *
 * With closed loops the roots are those of the reduced Q_r = Nᵀ Q N (DESIGN Sec. 9):
 * the pass is the KKT residual's (the μ term with dμ/db along ε₂), the shift dq* / db
 * the KKT system's, and the moving null space adds its two terms to every projection
 * (kkt_sens.c, spti_kkt_full_pair). */
#include <complex.h>
#include <math.h>
#include <string.h>

#ifndef CMPLX /* C11, but glibc defines it for GCC only (not for clang) */
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif

#include <lapacke.h>

#include "src/solve/kkt.h"

static int coord_of_free(const spt_model *m, int i)
{
    return m->bodies[m->free_body[i]].coord;
}

/* τ_R at d->q with parameters P, ε₁ along (aq, av, aa) in (q_R, q̇_R, q̈_R) and ε₂ along
 * vq in q_R (NULL: zero): out12 = ε₁ε₂ part, out1 = ε₁ part (either may be NULL). */
static void pass(spt_data *d, const params_hdual *P, const double *aq, const double *av,
                 const double *aa, const double *vq, double *out12, double *out1)
{
    const spt_model *m = d->m;
    spti_mech_load_hdual(m, P, d->q, d->pres_value, &d->sh);
    for (int k = 0; k < d->n; k++) {
        int c = coord_of_free(m, k);
        d->sh.q[c].e1 = aq ? aq[k] : 0;
        d->sh.q[c].e2 = vq ? vq[k] : 0;
        d->sh.qd[c].e1 = av ? av[k] : 0;
        d->sh.qdd[c].e1 = aa ? aa[k] : 0;
    }
    spti_mech_inverse_hdual(m, P, d->sh.q, d->sh.qd, d->sh.qdd, 0, d->sh.fr, d->sh.tau);
    for (int i = 0; i < d->n; i++) {
        ad_hdual t = d->sh.tau[coord_of_free(m, i)];
        if (out12)
            out12[i] = t.e12;
        if (out1)
            out1[i] = t.e1;
    }
}

/* The passes of mode j: one for a real root with a real shape, else two (the real and
 * the imaginary part of x). */
static int passes_of(const spt_data *d, int j)
{
    const double complex *x = &d->full.X[(size_t)d->n * j];
    int real = cimag(d->full.s[j]) == 0;
    for (int i = 0; i < d->n && real; i++)
        real = cimag(x[i]) == 0;
    return real ? 1 : 2;
}

/* (s² M̂' + s Ĉ' + K̂') x for mode j along (dq, b = p seeded in d->ph_seed), into dQx
 * (with closed loops the tree's matrices with the μ term, before the reduction). */
/* The ε₁ direction of mode j's pass `part` (0: the real, 1: the imaginary part of
 * (x, s x, s² x)) into q, v, a (n each). */
static void direction_of(const spt_data *d, int j, int part, double *q, double *v, double *a)
{
    double complex s = d->full.s[j];
    const double complex *x = &d->full.X[(size_t)d->n * j];
    for (int i = 0; i < d->n; i++) {
        double complex b = s * x[i], c = s * s * x[i];
        q[i] = part ? cimag(x[i]) : creal(x[i]);
        v[i] = part ? cimag(b) : creal(b);
        a[i] = part ? cimag(c) : creal(c);
    }
}

static void derivative_times_x(spt_data *d, int j, const double *dq, double complex *dQx)
{
    int n = d->n;
    spti_full_ws *w = &d->full;
    for (int part = 0, parts = passes_of(d, j); part < parts; part++) {
        direction_of(d, j, part, w->dir_q, w->dir_v, w->dir_a);
        if (d->kkt.m)
            spti_kkt_Q_hdual(d, &d->ph_seed, w->dir_q, w->dir_v, w->dir_a, dq, d->kkt.dmu,
                             w->out);
        else
            pass(d, &d->ph_seed, w->dir_q, w->dir_v, w->dir_a, dq, w->out, NULL);
        for (int i = 0; i < n; i++)
            dQx[i] = part ? dQx[i] + CMPLX(0, w->out[i]) : CMPLX(w->out[i], 0);
    }
}

static double complex dot_h(const double complex *y, const double complex *x, int n)
{
    double complex r = 0;
    for (int i = 0; i < n; i++)
        r += conj(y[i]) * x[i];
    return r;
}

/* μ (ascending Im μ, then descending Re μ: the order the sorted roots take along +b). */
static void sort_derivatives(double complex *mu, int r)
{
    for (int a = 1; a < r; a++) {
        double complex t = mu[a];
        int b = a;
        for (; b > 0 && (cimag(t) < cimag(mu[b - 1]) ||
                         (cimag(t) == cimag(mu[b - 1]) && creal(t) > creal(mu[b - 1])));
             b--)
            mu[b] = mu[b - 1];
        mu[b] = t;
    }
}

/* The cluster's derivative matrix D (r x r) is c I: the roots move together, with no
 * first-order splitting (entries relative to the largest), as the undamped rule. */
static int cluster_moves_together(const double complex *D, int r, double tol)
{
    double complex mean = 0;
    double big = 0, off = 0;
    for (int k = 0; k < r; k++)
        mean += D[k + r * k] / r;
    for (int b = 0; b < r; b++)
        for (int a = 0; a < r; a++) {
            big = fmax(big, cabs(D[a + r * b]));
            off = fmax(off, cabs(D[a + r * b] - (a == b ? mean : 0)));
        }
    return off <= tol * big;
}

/* y_aᴴ (dQ/db) x_b: the tree's projection, and with closed loops the null space's
 * terms. */
static double complex projection(const spt_data *d, int a, int b)
{
    int n = d->n;
    const spti_full_ws *w = &d->full;
    double complex r = dot_h(&w->Y[(size_t)n * a], &w->dQx[(size_t)n * b], n);
    return d->kkt.m ? r + spti_kkt_full_pair(d, a, b) : r;
}

/* The r derivatives of a semi-simple cluster j0 .. j0 + r - 1: the eigenvalues of
 * -R⁻¹ P with R = Yᴴ Q_s X and P = Yᴴ Q' X (zgetrf, zgetrs, zgeev); a cluster whose
 * -R⁻¹ P is not a multiple of the identity splits (w->splits). */
static int cluster_derivatives(spt_data *d, int j0, int r, double complex *mu)
{
    spti_full_ws *w = &d->full;
    double complex *R = w->R, *P = w->P;
    spti_full_cluster_matrix(d, j0, r, R);
    for (int b = 0; b < r; b++)
        for (int a = 0; a < r; a++)
            P[a + r * b] = -projection(d, j0 + a, j0 + b);
    int info = LAPACKE_zgetrf_work(LAPACK_COL_MAJOR, r, r, R, r, w->ipiv);
    if (info == 0)
        info = LAPACKE_zgetrs_work(LAPACK_COL_MAJOR, 'N', r, r, R, r, w->ipiv, P, r);
    double complex none = 0;
    if (info == 0 && !cluster_moves_together(P, r, d->opts.cluster_tol))
        for (int k = 0; k < r; k++)
            w->splits[j0 + k] = 1;
    if (info == 0)
        info = LAPACKE_zgeev_work(LAPACK_COL_MAJOR, 'N', 'N', r, P, r, mu, &none, 1, &none, 1,
                                  w->zwork, w->lzwork, w->rwork);
    if (info != 0)
        return spti_data_fail(d, SPT_ELAPACK,
                              "the derivatives of a cluster of repeated roots failed (info %d)",
                              info);
    sort_derivatives(mu, r);
    return SPT_OK;
}

/* No joint's damper moves with any parameter (each coefficient a constant): Ĉ' is then
 * the gyroscopic terms' alone, skew like them. */
static int dampers_constant(const spt_model *m)
{
    for (int b = 1; b <= m->nbody; b++)
        if (m->nodes[m->bodies[b].joint.damping].kind != NODE_CONST)
            return 0;
    return 1;
}

/* A simple root of a tree whose Ĉ is exactly 0 and whose dampers are constant: x = y = φ
 * real, s² = -λ, and φᵀĈ'φ = 0 (Ĉ' skew), so yᴴ Q' x = φᵀ(K̂' - λ M̂')φ, the undamped
 * derivative of λ, and ds = -dλ / (2s): no pass of its own (the last spt_sensitivity's
 * value, when it is along the same dq* / db at this linearization), at most one.  A
 * cluster keeps its passes: Ĉ' can split it (a symmetric rotor at rest). */
static int undamped_simple(const spt_data *d, int r)
{
    return r == 1 && !d->kkt.m && d->full.undamped && dampers_constant(d->m);
}

/* The size of the cluster that starts at root j0. */
static int cluster_size(const spt_data *d, int j0)
{
    int r = 1;
    while (j0 + r < d->nd && d->full.cluster[j0 + r] == j0)
        r++;
    return r;
}

/* The cluster at j0 of r roots takes the passes of derivative_times_x. */
static int takes_passes(const spt_data *d, int j0, int r)
{
    return !d->full.defective[j0] && !undamped_simple(d, r);
}

/* A tree's (s² M̂' + s Ĉ' + K̂') x for every root that takes passes, AD_HDUALV_W passes
 * of derivative_times_x (a real and an imaginary part of a root, or the one of a real
 * root) in each pass of spti_lanes_pass; the parameter seeded by spti_data_seed_hdualv. */
static void derivatives_times_x(spt_data *d, const double *dq)
{
    int n = d->n, nm = d->nd, lanes = 0, last = -1;
    spti_full_ws *w = &d->full;
    for (int j0 = 0; j0 < nm; j0 += cluster_size(d, j0))
        if (takes_passes(d, j0, cluster_size(d, j0)))
            last = j0 + cluster_size(d, j0) - 1;
    int root[AD_HDUALV_W], imag[AD_HDUALV_W];
    for (int j0 = 0, r; j0 < nm; j0 += r) {
        r = cluster_size(d, j0);
        if (!takes_passes(d, j0, r))
            continue;
        for (int j = j0; j < j0 + r; j++) {
            int parts = passes_of(d, j);
            for (int part = 0; part < parts; part++) {
                size_t at = (size_t)n * lanes;
                direction_of(d, j, part, &d->lane_q[at], &d->lane_v[at], &d->lane_a[at]);
                memcpy(&d->lane_e2[(size_t)n * lanes], dq, (size_t)n * sizeof *dq);
                root[lanes] = j;
                imag[lanes++] = part;
                if (lanes < AD_HDUALV_W && !(j == last && part == parts - 1))
                    continue;
                spti_lanes_pass(d, lanes, 1, 1);
                for (int k = 0; k < lanes; k++) {
                    double complex *dQx = &w->dQx[(size_t)n * root[k]];
                    const double *out = &d->lane_out[(size_t)n * k];
                    for (int i = 0; i < n; i++)
                        dQx[i] = imag[k] ? dQx[i] + CMPLX(0, out[i]) : CMPLX(out[i], 0);
                }
                lanes = 0;
            }
        }
    }
}

/* Whether a tree's passes go in lanes (spti_lanes_pass): from SPTI_LANES_FROM passes. */
static int in_lanes(const spt_data *d)
{
    int passes = 0;
    for (int j0 = 0, r; j0 < d->nd && !d->kkt.m; j0 += r) {
        r = cluster_size(d, j0);
        for (int j = j0; j < j0 + r && takes_passes(d, j0, r); j++)
            passes += passes_of(d, j);
    }
    return !d->kkt.m && passes >= SPTI_LANES_FROM;
}

/* ds_j/db for every mode at parameter p, given dq* / db; NaN for defective roots. */
static int root_derivatives(spt_data *d, int p, const double *dq)
{
    int n = d->n, nm = d->nd, seeded = 0;
    spti_full_ws *w = &d->full;
    int lanes = in_lanes(d);
    if (lanes) {
        int lane_param[AD_HDUALV_W];
        for (int k = 0; k < AD_HDUALV_W; k++)
            lane_param[k] = p;
        spti_data_seed_hdualv(d, lane_param);
        derivatives_times_x(d, dq);
    }
    for (int j0 = 0, r; j0 < nm; j0 += r) {
        r = cluster_size(d, j0);
        if (w->defective[j0]) {
            for (int k = 0; k < r; k++)
                w->ds[j0 + k] = CMPLX(NAN, NAN);
        } else if (undamped_simple(d, r)) {
            double D = spti_sens_simple_derivative(d, p, j0, dq, &seeded);
            w->ds[j0] = -CMPLX(D, 0) / w->den[j0];
        } else {
            if (!seeded && !lanes)
                spti_data_seed_hdual(d, p);
            seeded |= !lanes;
            for (int j = j0; j < j0 + r && !lanes; j++) {
                derivative_times_x(d, j, dq, &w->dQx[(size_t)n * j]);
                if (d->kkt.m)
                    spti_kkt_full_mode(d, j, dq);
            }
            if (r == 1) {
                w->ds[j0] = -projection(d, j0, j0) / w->den[j0];
            } else {
                int status = cluster_derivatives(d, j0, r, &w->ds[j0]);
                if (status)
                    return status;
            }
        }
    }
    return SPT_OK;
}

/* dζ/db from ds/db: ζ = -σ/|s| with s = σ + iω gives dζ = -ω (ω dσ - σ dω) / |s|³
 * (0 for a real root, whose ζ is ±1). */
static double zeta_derivative(double complex s, double complex ds)
{
    double sr = creal(s), si = cimag(s), a = cabs(s);
    if (si == 0 || a == 0)
        return isnan(creal(ds)) ? NAN : 0;
    return -si * (si * creal(ds) - sr * cimag(ds)) / (a * a * a);
}

/* Both entries: given (n x nvar, a tree's dq* / db) or NULL to compute each shift. */
static int full_sensitivity(spt_data *d, int nvar, const int *params, const double *given,
                            double *dq, double *dgrowth, double *dfreq, double *dzeta)
{
    if (!d || nvar < 0 || (nvar > 0 && !params))
        return SPT_EINVAL;
    int n = d->n, nm = d->nd; /* coordinates, modes */
    spti_full_ws *w = &d->full;
    if (!w->solved || !d->linearized || memcmp(d->q, d->q_lin, (size_t)n * sizeof *d->q) != 0)
        return spti_data_fail(d, SPT_EINVAL,
                              "no full modes for the current state: call spt_full_modes after "
                              "spt_equilibrium or spt_linearize");
    int defective = 0;
    for (int j = 0; j < nm; j++)
        defective |= w->defective[j];
    memset(w->splits, 0, (size_t)nm);
    w->splits_known = 0;
    for (int i = 0; i < nvar; i++) {
        int p = params[i], status;
        if (p < 0 || p >= d->m->nparam)
            return spti_data_fail(d, SPT_EINVAL, "parameter index %d out of range", p);
        if (given && !d->kkt.m) /* loops: the shift also gives dμ, which the pass needs */
            memcpy(w->shift, &given[(size_t)n * i], (size_t)n * sizeof *w->shift);
        else if ((status = d->kkt.m ? spti_kkt_shift(d, p, w->shift)
                                    : spti_sens_shift(d, p, w->shift)))
            return status;
        if ((status = root_derivatives(d, p, w->shift)))
            return status;
        for (int j = 0; j < n && dq; j++)
            dq[j + (size_t)n * i] = w->shift[j];
        for (int j = 0; j < nm; j++) {
            size_t at = j + (size_t)nm * i;
            double complex ds = w->ds[j];
            if (!w->defective[j] && !(isfinite(creal(ds)) && isfinite(cimag(ds))))
                return spti_data_fail(d, SPT_EDOMAIN, "a sensitivity is not finite");
            /* + 0.0: no negative zeros in what is printed */
            if (dgrowth)
                dgrowth[at] = creal(ds) + 0.0;
            if (dfreq)
                dfreq[at] = cimag(ds) + 0.0;
            if (dzeta)
                dzeta[at] = zeta_derivative(w->s[j], ds) + 0.0;
        }
    }
    w->splits_known = 1;
    if (defective && nvar > 0)
        return spti_data_fail(d, SPT_EDEFECTIVE,
                              "a root of the full problem is defective (two roots meet): its "
                              "derivative does not exist (see spt_full_mode_defective)");
    return SPT_OK;
}

int spt_full_sensitivity(spt_data *d, int nvar, const int *params, double *dq,
                         double *dgrowth, double *dfreq, double *dzeta)
{
    return full_sensitivity(d, nvar, params, NULL, dq, dgrowth, dfreq, dzeta);
}

int spt_full_sensitivity_given(spt_data *d, int nvar, const int *params, const double *dq,
                               double *dgrowth, double *dfreq, double *dzeta)
{
    if (nvar > 0 && !dq)
        return SPT_EINVAL;
    return full_sensitivity(d, nvar, params, dq, NULL, dgrowth, dfreq, dzeta);
}

/* ------------------------------------------- the derivatives, for inspection ---- */

/* Columns of (d/db along (dq, 1)) Ĉ: a hyper-dual pass per column, ε₁ on q̇_k. */
static void gyro_derivative(spt_data *d, int p, const double *dq, double *dC)
{
    int n = d->n;
    double *e = d->full.dir_v;
    spti_data_seed_hdual(d, p);
    memset(e, 0, (size_t)n * sizeof *e);
    for (int k = 0; k < n; k++) {
        e[k] = 1;
        pass(d, &d->ph_seed, NULL, e, NULL, dq, &dC[(size_t)n * k], NULL);
        e[k] = 0;
    }
}

static int begin(spt_data *d, int p, const double *out)
{
    if (!d || !out)
        return SPT_EINVAL;
    if (p < 0 || p >= d->m->nparam)
        return spti_data_fail(d, SPT_EINVAL, "parameter index %d out of range", p);
    /* the tree's Ĉ; the reduced one also moves with the null space (as spt_total_K) */
    if (d->kkt.m)
        return spti_data_fail(d, SPT_EINVAL, "the partial and total matrices dC^/db are not "
                                             "available for a model with closed loops "
                                             "(spt_full_sensitivity gives the totals of the "
                                             "roots)");
    return spti_data_prepare(d);
}

int spt_partial_C(spt_data *d, int param, double *dC)
{
    int status = begin(d, param, dC);
    if (!status)
        gyro_derivative(d, param, NULL, dC);
    return status;
}

int spt_total_C(spt_data *d, int param, const double *dq, double *dC)
{
    int status = begin(d, param, dC);
    const double *v = NULL;
    if (!status)
        status = spti_sens_shift_for(d, param, dq, &v);
    if (!status)
        gyro_derivative(d, param, v, dC);
    return status;
}
