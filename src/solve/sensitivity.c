/* Total eigen-sensitivities through the moving equilibrium (paper Eqs. 17-19,
 * DESIGN Sec. 5).
 *
 * The equilibrium moves with b: dq* / db = -K̂⁻¹ ∂F/∂b (implicit function theorem), so
 *   dK̂/db = ∂K̂/∂b + Σ_k ∂K̂/∂q_k dq_k* / db,   dM̂/db likewise.
 * Along v = (dq* / db, 1) in (q_R, b) both totals are one directional derivative: a
 * hyper-dual pass with q = q* + φ ε₁ + v ε₂ and b = b₀ + ε₂ returns (dK̂/db) φ in its
 * ε₁ε₂ part.  τ = F + M̂ q̈ is linear in q̈, so seeding q̈ = -λ φ ε₁ in the same pass
 * adds -λ (dM̂/db) φ to that part: (dK̂/db - λ dM̂/db) φ, what Eq. 18 needs, from one
 * pass per mode and design variable, and the third-order tensor ∂K̂/∂q_R is never
 * formed on this path. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "src/solve/kkt.h"

int spti_sens_ws_alloc(spti_sens_ws *w, int n, int nparam)
{
    size_t nn = (size_t)n * (size_t)n, np = (size_t)nparam, wn = AD_HDUALV_W * (size_t)n;
    /* dKphi: the columns of up to AD_HDUALV_W variables when the modes are fewer */
    w->dKphi = calloc(3 * nn + 2 * wn + 6 * (size_t)n + 1, sizeof *w->dKphi);
    if (!w->dKphi)
        return -1;
    w->dMphi = w->dKphi + nn + wn, w->cluster = w->dMphi + nn, w->shifts = w->cluster + nn;
    double *v = w->shifts + wn;
    double **vecs[] = {&w->dF, &w->shift, &w->dlam, &w->unit_j, &w->unit_k, &w->column};
    for (size_t k = 0; k < sizeof vecs / sizeof *vecs; k++, v += n)
        *vecs[k] = v;
    /* dsyev on a cluster of at most n eigenvalues: its optimal work space, asked once */
    double opt = 0;
    w->lwork = 3 * n > 1 ? 3 * n : 1;
    if (LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'N', 'U', n, w->cluster, n, w->dlam, &opt, -1) ==
            0 &&
        opt > w->lwork)
        w->lwork = (int)opt;
    w->work = malloc((size_t)w->lwork * sizeof *w->work);
    w->splits = calloc((size_t)n + 1, 1);
    w->past_at = calloc(np + 1, sizeof *w->past_at);
    w->past_dq = calloc(2 * (size_t)n * np + 1, sizeof *w->past_dq);
    if (w->past_dq)
        w->past_dlam = w->past_dq + (size_t)n * np;
    return w->work && w->splits && w->past_at && w->past_dq ? 0 : -1;
}

void spti_sens_ws_free(spti_sens_ws *w)
{
    free(w->dKphi);
    free(w->work);
    free(w->splits);
    free(w->past_at);
    free(w->past_dq);
    memset(w, 0, sizeof *w);
}

static int coord_of_free(const spt_model *m, int i)
{
    return m->bodies[m->free_body[i]].coord;
}

/* τ along (e1, e2) at d->q with parameters P, and q̈ = a1 ε₁: out12 = ε₁ε₂ part, out1 =
 * ε₁ part (either may be NULL; e1, e2 NULL mean zero; a1 NULL: q̈ = 0, τ = F). */
static void hdual_pass(spt_data *d, const params_hdual *P, const double *e1, const double *e2,
                       const double *a1, double *out12, double *out1)
{
    const spt_model *m = d->m;
    spti_mech_load_hdual(d->m, P, d->q, d->pres_value, &d->sh);
    for (int k = 0; k < d->n; k++) {
        int c = coord_of_free(m, k);
        ad_hdual *x = &d->sh.q[c];
        x->e1 = e1 ? e1[k] : 0;
        x->e2 = e2 ? e2[k] : 0;
        d->sh.qdd[c].e1 = a1 ? a1[k] : 0;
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

/* Tangent of M̂(q) acc along q = d->q + tan ε with parameters P (tan NULL: zero):
 * the inertial inverse dynamics at q̇ = 0, q̈ = acc. */
static void mass_pass(spt_data *d, const params_dual *P, const double *tan, const double *acc,
                      double *out)
{
    const spt_model *m = d->m;
    spti_mech_load_dual(d->m, P, d->q, d->pres_value, &d->sd);
    for (int c = 0; c < d->nc; c++)
        d->sd.qd[c] = dual_const(0);
    for (int k = 0; k < d->n; k++) {
        int c = coord_of_free(m, k);
        d->sd.q[c].d = tan ? tan[k] : 0;
        d->sd.qdd[c] = dual_const(acc[k]);
    }
    spti_mech_inverse_dual(m, P, d->sd.q, d->sd.qd, d->sd.qdd, 1, d->sd.fr, d->sd.tau);
    for (int i = 0; i < d->n; i++)
        out[i] = d->sd.tau[coord_of_free(m, i)].d;
}

static int check_param(spt_data *d, int p)
{
    if (p < 0 || p >= d->m->nparam)
        return spti_data_fail(d, SPT_EINVAL, "parameter index %d out of range", p);
    return SPT_OK;
}

/* ∂F/∂b at d->q for prepared data. */
static void partial_F(spt_data *d, int p, double *dF)
{
    const spt_model *m = d->m;
    spti_data_seed_dual(d, p);
    spti_mech_load_dual(d->m, &d->pd_seed, d->q, d->pres_value, &d->sd);
    spti_mech_inverse_dual(m, &d->pd_seed, d->sd.q, d->sd.qd, d->sd.qdd, 0, d->sd.fr, d->sd.tau);
    for (int i = 0; i < d->n; i++)
        dF[i] = d->sd.tau[coord_of_free(m, i)].d;
}

/* dq* / db = -K̂⁻¹ ∂F/∂b = -Σ_j φ_j (φ_jᵀ ∂F/∂b) / λ_j, O(n²) from the modes.  A mode with
 * λ_j = 0 is allowed only if the load does not push along it (the straight-down
 * pendulum at its critical speed: ∂F/∂L = 0 there). */
static int equilibrium_shift(spt_data *d, const double *dF, double *dq)
{
    int n = d->n;
    /* λ is small against the largest one and against Ω² (one mode alone has no other
     * to compare with) */
    double lscale = d->param[0] * d->param[0], fnorm = 0;
    for (int j = 0; j < n; j++) {
        lscale = fmax(lscale, fabs(d->lambda[j]));
        fnorm += dF[j] * dF[j];
    }
    fnorm = sqrt(fnorm);
    memset(dq, 0, (size_t)n * sizeof *dq);
    for (int j = 0; j < n; j++) {
        const double *p = &d->phi[(size_t)n * j];
        double g = 0, pn = 0;
        for (int i = 0; i < n; i++) {
            g += p[i] * dF[i];
            pn += p[i] * p[i];
        }
        if (fabs(g) <= 1e-13 * fnorm * sqrt(pn) || g == 0)
            continue;
        if (fabs(d->lambda[j]) <= d->opts.singular_tol * lscale || d->lambda[j] == 0)
            return spti_data_fail(d, SPT_ESINGULAR,
                             "the stiffness matrix is singular (mode %d, lambda = %g) where "
                             "the equilibrium must move: dq* / db is undefined",
                             j + 1, d->lambda[j]);
        for (int i = 0; i < n; i++)
            dq[i] -= p[i] * g / d->lambda[j];
    }
    return SPT_OK;
}

static int ready(spt_data *d)
{
    if (!d->linearized || memcmp(d->q, d->q_lin, (size_t)d->n * sizeof *d->q) != 0)
        return spti_data_fail(d, SPT_EINVAL,
                         "no linearization for the current state: call spt_equilibrium or "
                         "spt_linearize first");
    return SPT_OK;
}

/* The scale that says when two eigenvalues are the same: the largest |λ|, or Ω². */
static double lambda_scale(const spt_data *d)
{
    double lscale = d->param[0] * d->param[0];
    for (int j = 0; j < d->nd; j++)
        lscale = fmax(lscale, fabs(d->lambda[j]));
    return lscale;
}

/* Eigenvalues a < b (0-based, ascending) in one cluster of repeated ones. */
static int same_cluster(const spt_data *d, int a, int b)
{
    return d->lambda[b] - d->lambda[a] <= d->opts.cluster_tol * lambda_scale(d);
}

int spt_mode_repeated(const spt_data *d, int j)
{
    if (!d || j < 1 || j > d->nd || !d->linearized)
        return 0;
    j--;
    return (j > 0 && same_cluster(d, j - 1, j)) || (j + 1 < d->nd && same_cluster(d, j, j + 1));
}

int spt_mode_splits(const spt_data *d, int j)
{
    if (!spt_mode_repeated(d, j))
        return 0;
    /* before any sensitivity at this linearization nothing says the cluster moves
     * together */
    return !d->sens.splits_known || d->sens.splits[j - 1];
}

/* A cluster's derivative matrix D (r x r, symmetric to round-off) is c I: the cluster
 * moves together, with no first-order splitting (entries relative to the largest). */
static int cluster_moves_together(const double *D, int r, double tol)
{
    double big = 0, off = 0, mean = 0;
    for (int k = 0; k < r; k++)
        mean += D[k + r * k] / r;
    for (int b = 0; b < r; b++)
        for (int a = 0; a < r; a++) {
            big = fmax(big, fabs(D[a + r * b]));
            off = fmax(off, fabs(D[a + r * b] - (a == b ? mean : 0)));
        }
    return off <= tol * big;
}

/* The mean eigenvalue of each mode's cluster of repeated ones (a mode alone: its own),
 * into lam (nd). */
static void cluster_means(const spt_data *d, double *lam)
{
    for (int j0 = 0; j0 < d->nd;) {
        int r = 1;
        while (j0 + r < d->nd && same_cluster(d, j0, j0 + r))
            r++;
        double mean = 0;
        for (int k = 0; k < r; k++)
            mean += d->lambda[j0 + k] / r;
        for (int k = 0; k < r; k++)
            lam[j0 + k] = mean;
        j0 += r;
    }
}

/* A tree's columns (dK̂/db - λ dM̂/db) φ_j for the g variables params[0..g), whose
 * dq* / db are at shifts + n i, into dKphi + n nd i: q̈ = -λ φ ε₁ folds dM̂/db into the
 * pass (λ the mean of the mode's cluster, lam).  AD_HDUALV_W (variable, mode) pairs go in
 * one pass of spti_lanes_pass (lane k: variable k mod g, the same bits as a scalar
 * pass), from SPTI_LANES_FROM pairs on; below, scalar passes. */
static void tree_columns(spt_data *d, int g, const int *params, const double *shifts,
                         const double *lam, double *dKphi)
{
    int n = d->n, nd = d->nd;
    size_t block = (size_t)n * nd;
    if (g * nd < SPTI_LANES_FROM) {
        double *acc = d->sens.unit_j;
        for (int i = 0; i < g; i++) {
            spti_data_seed_hdual(d, params[i]);
            for (int j = 0; j < nd; j++) {
                const double *phi = &d->phi[(size_t)n * j];
                for (int r = 0; r < n; r++)
                    acc[r] = -lam[j] * phi[r];
                hdual_pass(d, &d->ph_seed, phi, &shifts[(size_t)n * i], acc,
                           &dKphi[block * i + (size_t)n * j], NULL);
            }
        }
        return;
    }
    int lane_param[AD_HDUALV_W], per_pass = AD_HDUALV_W / g; /* modes per pass */
    for (int k = 0; k < AD_HDUALV_W; k++)
        lane_param[k] = k < per_pass * g ? params[k % g] : -1;
    spti_data_seed_hdualv(d, lane_param);
    for (int j0 = 0; j0 < nd; j0 += per_pass) {
        int modes = nd - j0 < per_pass ? nd - j0 : per_pass, lanes = modes * g;
        for (int k = 0; k < lanes; k++) {
            int j = j0 + k / g;
            const double *phi = &d->phi[(size_t)n * j];
            double *e1 = &d->lane_q[(size_t)n * k], *a1 = &d->lane_a[(size_t)n * k];
            for (int r = 0; r < n; r++) {
                e1[r] = phi[r];
                a1[r] = -lam[j] * phi[r];
            }
            memcpy(&d->lane_e2[(size_t)n * k], &shifts[(size_t)n * (k % g)],
                   (size_t)n * sizeof *shifts);
        }
        spti_lanes_pass(d, lanes, 0, 1);
        for (int k = 0; k < lanes; k++)
            memcpy(&dKphi[block * (k % g) + (size_t)n * (j0 + k / g)],
                   &d->lane_out[(size_t)n * k], (size_t)n * sizeof *dKphi);
    }
}

/* dλ_j/db of every mode at variable p from its columns dKphi (and, with closed loops,
 * dMphi and the KKT terms; lam as tree_columns'). */
static int derivatives_from_columns(spt_data *d, int p, const double *dKphi,
                                    const double *dMphi, const double *lam, double *dlambda)
{
    int n = d->n, nd = d->nd;
    /* Clusters of (numerically) repeated eigenvalues: the derivatives are the
     * eigenvalues of Φᵀ(dK̂/db - λ dM̂/db)Φ over the cluster (DESIGN Sec. 5). */
    for (int j0 = 0; j0 < nd;) {
        int r = 1;
        while (j0 + r < nd && same_cluster(d, j0, j0 + r))
            r++;
        double *D = d->sens.cluster;
        for (int b = 0; b < r; b++)
            for (int a = 0; a < r; a++) {
                const double *pa = &d->phi[(size_t)n * (j0 + a)];
                const double *dk = &dKphi[(size_t)n * (j0 + b)];
                double s = 0;
                if (d->kkt.m) {
                    const double *dm = &dMphi[(size_t)n * (j0 + b)];
                    for (int i = 0; i < n; i++)
                        s += pa[i] * (dk[i] - lam[j0] * dm[i]);
                    s += spti_kkt_pair(d, j0 + a, j0 + b);
                } else {
                    for (int i = 0; i < n; i++)
                        s += pa[i] * dk[i];
                }
                D[a + r * b] = s;
            }
        /* a tree's mode alone in its cluster: φ_jᵀ(dK̂/db - λ_j dM̂/db)φ_j, kept for the
         * full problem's simple roots (spti_sens_simple_derivative) */
        for (int k = 0; k < r && !d->kkt.m; k++)
            d->sens.past_dlam[j0 + k + (size_t)n * p] = r == 1 ? D[0] : NAN;
        if (r == 1) {
            dlambda[j0] = D[0];
        } else if (cluster_moves_together(D, r, d->opts.cluster_tol)) {
            /* D = c I (one shared tolerance moves identical arms alike): every
             * derivative is c, and the sorted eigenvalues stay differentiable */
            double c = 0;
            for (int k = 0; k < r; k++)
                c += D[k + r * k] / r;
            for (int k = 0; k < r; k++)
                dlambda[j0 + k] = c;
        } else {
            for (int k = 0; k < r; k++)
                d->sens.splits[j0 + k] = 1;
            for (int b = 0; b < r; b++)
                for (int a = 0; a < b; a++)
                    D[a + r * b] = D[b + r * a] = 0.5 * (D[a + r * b] + D[b + r * a]);
            int info = LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'N', 'U', r, D, r,
                                          &dlambda[j0], d->sens.work, d->sens.lwork);
            if (info != 0)
                return spti_data_fail(d, SPT_ELAPACK, "dsyev failed on a repeated eigenvalue "
                                                 "cluster (info %d)",
                                 info);
        }
        j0 += r;
    }
    return SPT_OK;
}

/* Closed loops: the columns by the KKT passes (φ_j are the mode shapes in the tree
 * coordinates; the KKT residual and the moving null space enter, DESIGN Sec. 9,
 * kkt_sens.c). */
static void loop_columns(spt_data *d, int p, const double *dq, double *dKphi, double *dMphi)
{
    int n = d->n;
    spti_data_seed_hdual(d, p);
    spti_data_seed_dual(d, p);
    for (int j = 0; j < d->nd; j++) {
        spti_kkt_mode_pass(d, j, dq, &dKphi[(size_t)n * j]);
        mass_pass(d, &d->pd_seed, dq, &d->phi[(size_t)n * j], &dMphi[(size_t)n * j]);
    }
}

/* The variables of one group of spt_sensitivity, whose passes share lanes: with fewer
 * modes than lanes, up to AD_HDUALV_W / nd variables (each mode's pass for each). */
static int group_size(const spt_data *d, int left, int modes)
{
    if (!modes || d->kkt.m || d->nd >= AD_HDUALV_W)
        return 1;
    int g = AD_HDUALV_W / (d->nd > 0 ? d->nd : 1);
    return g < left ? g : left;
}

int spt_sensitivity(spt_data *d, int nvar, const int *params, double *dq, double *dlambda,
                    double *domega)
{
    if (!d || nvar < 0 || (nvar > 0 && !params))
        return SPT_EINVAL;
    int status = ready(d);
    if (status)
        return status;
    int n = d->n, nd = d->nd;
    double *dF = d->sens.dF, *dl = d->sens.dlam, *lam = d->sens.column;
    memset(d->sens.splits, 0, (size_t)n);
    d->sens.splits_known = 0;
    /* dq* / db alone (the tangent of a branch continuation) needs no mode passes */
    int modes = dlambda || domega;
    if (modes)
        cluster_means(d, lam);
    for (int i0 = 0, g; i0 < nvar; i0 += g) {
        g = group_size(d, nvar - i0, modes);
        for (int i = i0; i < i0 + g; i++) {
            int p = params[i];
            double *v = &d->sens.shifts[(size_t)n * (i - i0)];
            if ((status = check_param(d, p)))
                return status;
            d->sens.past_at[p] = 0; /* its record is rewritten below */
            if (d->kkt.m) { /* closed loops: the KKT system (kkt_sens.c) */
                if ((status = spti_kkt_shift(d, p, v)))
                    return status;
            } else {
                partial_F(d, p, dF);
                if ((status = equilibrium_shift(d, dF, v)))
                    return status;
            }
        }
        if (modes && !d->kkt.m)
            tree_columns(d, g, &params[i0], d->sens.shifts, lam, d->sens.dKphi);
        for (int i = i0; i < i0 + g; i++) {
            int p = params[i];
            const double *v = &d->sens.shifts[(size_t)n * (i - i0)];
            const double *dKphi = &d->sens.dKphi[(size_t)n * nd * (i - i0)];
            if (!modes) {
                memset(dl, 0, (size_t)n * sizeof *dl);
            } else {
                if (d->kkt.m)
                    loop_columns(d, p, v, d->sens.dKphi, d->sens.dMphi);
                if ((status = derivatives_from_columns(d, p, dKphi, d->sens.dMphi, lam, dl)))
                    return status;
            }
            for (int j = 0; j < n; j++) {
                if (!isfinite(v[j]) || (j < nd && !isfinite(dl[j])))
                    return spti_data_fail(d, SPT_EDOMAIN, "a sensitivity is not finite");
                if (dq)
                    dq[j + (size_t)n * i] = v[j];
            }
            if (modes && !d->kkt.m) { /* the record of p at this linearization */
                memcpy(&d->sens.past_dq[(size_t)n * p], v, (size_t)n * sizeof *v);
                d->sens.past_at[p] = d->linearization;
            }
            for (int j = 0; j < nd; j++) {
                if (dlambda)
                    dlambda[j + (size_t)nd * i] = dl[j];
                if (domega)
                    /* ω = ±√|λ| (negative when unstable): dω/db = dλ/db / (2|ω|) */
                    domega[j + (size_t)nd * i] = dl[j] / (2 * fabs(d->omega[j]));
            }
        }
    }
    d->sens.splits_known = 1;
    return SPT_OK;
}

/* ------------------------------------------- the derivatives, for inspection ---- */

/* The matrices' partial derivatives are the tree's; on a model with closed loops the
 * linearized matrices also move with the null space, which these calls do not include:
 * refused there (the totals of the modes are spt_sensitivity's). */
static int tree_only(spt_data *d)
{
    if (d->kkt.m)
        return spti_data_fail(d, SPT_EINVAL, "the partial and total matrices dK^/db, dM^/db, "
                                             "dK^/dq and dM^/dq are not available for a model "
                                             "with closed loops (spt_sensitivity gives the "
                                             "totals of the modes)");
    return SPT_OK;
}

/* Public entry: a valid parameter index, then the parameter-dependent values. */
static int begin(spt_data *d, int p)
{
    if (!d)
        return SPT_EINVAL;
    int status = check_param(d, p);
    return status ? status : spti_data_prepare(d);
}

int spt_partial_F(spt_data *d, int param, double *dF)
{
    int status = dF ? begin(d, param) : SPT_EINVAL;
    if (!status)
        partial_F(d, param, dF);
    return status;
}

/* Columns of (d/db along (dq, 1)) K̂: one hyper-dual pass per column. */
static void stiffness_derivative(spt_data *d, int p, const double *dq, double *dK)
{
    int n = d->n;
    double *e = d->sens.unit_j;
    spti_data_seed_hdual(d, p);
    memset(e, 0, (size_t)n * sizeof *e);
    for (int k = 0; k < n; k++) {
        e[k] = 1;
        hdual_pass(d, &d->ph_seed, e, dq, NULL, &dK[(size_t)n * k], NULL);
        e[k] = 0;
    }
}

static void mass_derivative(spt_data *d, int p, const double *dq, double *dM)
{
    int n = d->n;
    double *e = d->sens.unit_j;
    spti_data_seed_dual(d, p);
    memset(e, 0, (size_t)n * sizeof *e);
    for (int k = 0; k < n; k++) {
        e[k] = 1;
        mass_pass(d, &d->pd_seed, dq, e, &dM[(size_t)n * k]);
        e[k] = 0;
    }
}

int spt_partial_K(spt_data *d, int param, double *dK)
{
    int status = dK ? begin(d, param) : SPT_EINVAL;
    if (!status)
        status = tree_only(d);
    if (!status)
        stiffness_derivative(d, param, NULL, dK);
    return status;
}

int spt_partial_M(spt_data *d, int param, double *dM)
{
    int status = dM ? begin(d, param) : SPT_EINVAL;
    if (!status)
        status = tree_only(d);
    if (!status)
        mass_derivative(d, param, NULL, dM);
    return status;
}

double spti_sens_simple_derivative(spt_data *d, int p, int j, const double *dq, int *seeded)
{
    int n = d->n;
    const spti_sens_ws *w = &d->sens;
    if (w->past_at[p] != 0 && w->past_at[p] == d->linearization &&
        memcmp(&w->past_dq[(size_t)n * p], dq, (size_t)n * sizeof *dq) == 0 &&
        !isnan(w->past_dlam[j + (size_t)n * p]))
        return w->past_dlam[j + (size_t)n * p];
    /* the pass of tree_columns for a mode alone, bit for bit */
    if (!*seeded)
        spti_data_seed_hdual(d, p);
    *seeded = 1;
    const double *phi = &d->phi[(size_t)n * j];
    double *acc = d->sens.unit_j, *col = d->sens.column, D = 0;
    for (int i = 0; i < n; i++)
        acc[i] = -d->lambda[j] * phi[i];
    hdual_pass(d, &d->ph_seed, phi, dq, acc, col, NULL);
    for (int i = 0; i < n; i++)
        D += phi[i] * col[i];
    return D;
}

int spti_sens_shift(spt_data *d, int p, double *dq)
{
    partial_F(d, p, d->sens.dF);
    return equilibrium_shift(d, d->sens.dF, dq);
}

/* dq* / db from the caller, or from a fresh linearization at d->q. */
int spti_sens_shift_for(spt_data *d, int p, const double *dq, const double **out)
{
    if (dq) {
        *out = dq;
        return SPT_OK;
    }
    int status = spti_linearize_prepared(d, 1);
    if (status)
        return status;
    partial_F(d, p, d->sens.dF);
    status = equilibrium_shift(d, d->sens.dF, d->sens.shift);
    *out = d->sens.shift;
    return status;
}

int spt_total_K(spt_data *d, int param, const double *dq, double *dK)
{
    int status = dK ? begin(d, param) : SPT_EINVAL;
    if (!status)
        status = tree_only(d);
    const double *v = NULL;
    if (!status)
        status = spti_sens_shift_for(d, param, dq, &v);
    if (!status)
        stiffness_derivative(d, param, v, dK);
    return status;
}

int spt_total_M(spt_data *d, int param, const double *dq, double *dM)
{
    int status = dM ? begin(d, param) : SPT_EINVAL;
    if (!status)
        status = tree_only(d);
    const double *v = NULL;
    if (!status)
        status = spti_sens_shift_for(d, param, dq, &v);
    if (!status)
        mass_derivative(d, param, v, dM);
    return status;
}

/* The q-tensors' start: a prepared tree workspace and the unit vectors cleared. */
static int tensor_begin(spt_data *d, const double *T)
{
    int status = !d || !T ? SPT_EINVAL : spti_data_prepare(d);
    if (!status)
        status = tree_only(d);
    if (!status) {
        memset(d->sens.unit_j, 0, (size_t)d->n * sizeof *d->sens.unit_j);
        memset(d->sens.unit_k, 0, (size_t)d->n * sizeof *d->sens.unit_k);
    }
    return status;
}

int spt_partial_K_q(spt_data *d, double *T)
{
    int status = tensor_begin(d, T);
    if (status)
        return status;
    int n = d->n;
    size_t nn = (size_t)n * n;
    double *ej = d->sens.unit_j, *ek = d->sens.unit_k, *col = d->sens.column;
    /* constant hyper-dual parameters: nothing seeded but q */
    spti_tape_hdual(d->m, d->m->nnodes, d->param_h, d->ph_seed.tape);
    spti_mech_geometry_hdual(d->m, &d->ph_seed);
    /* ∂K̂_ij/∂q_k = ∂²F_i/∂q_j∂q_k is symmetric in (j, k): n(n+1)/2 passes. */
    for (int j = 0; j < n; j++) {
        ej[j] = 1;
        for (int k = j; k < n; k++) {
            ek[k] = 1;
            hdual_pass(d, &d->ph_seed, ej, ek, NULL, col, NULL);
            ek[k] = 0;
            for (int i = 0; i < n; i++)
                T[i + (size_t)n * j + nn * k] = T[i + (size_t)n * k + nn * j] = col[i];
        }
        ej[j] = 0;
    }
    return SPT_OK;
}

int spt_partial_M_q(spt_data *d, double *T)
{
    int status = tensor_begin(d, T);
    if (status)
        return status;
    int n = d->n;
    size_t nn = (size_t)n * n;
    double *ej = d->sens.unit_j, *ek = d->sens.unit_k, *col = d->sens.column;
    for (int j = 0; j < n; j++) {
        ej[j] = 1;
        for (int k = 0; k < n; k++) {
            ek[k] = 1;
            mass_pass(d, &d->pd, ek, ej, col);
            ek[k] = 0;
            for (int i = 0; i < n; i++)
                T[i + (size_t)n * j + nn * k] = col[i];
        }
        ej[j] = 0;
    }
    return SPT_OK;
}
