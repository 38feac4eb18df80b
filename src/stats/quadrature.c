/* The quadrature reference (DESIGN Sec. 6): moments of ω_j over the tolerances by
 * Gauss rules in the standard-normal variables z (b = b(z), see sampling.c).
 *
 * Smooth responses: Gauss-Hermite, `nodes` per variable, tensor product.  Across a
 * critical speed ω(z) has a square-root cusp at the part's critical value z_c, and
 * Gauss-Hermite stops converging.  For one variable the integral is split at z_c and
 * each side mapped by z = z_c ∓ u², where ω is smooth in u, then integrated with
 * Gauss-Legendre in u on |z| <= 9 (the normal tails beyond hold 2e-19). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "src/stats/stats.h"

void spt_quad_default_options(spt_quad_options *o)
{
    o->nodes = 12;
    o->z_max = 9.0;
    o->root_tol = 1e-6;
    o->agreement_tol = 1e-6;
    o->max_solves = 1e6; /* per call: beyond, Monte Carlo is the cheaper reference */
    o->problem = SPT_PROBLEM_UNDAMPED;
}

/* Gauss rule of K nodes by Golub-Welsch: hermite for the standard normal density
 * (weights sum to 1), else Legendre on [-1, 1] (weights sum to 2). */
static int gauss_rule(int hermite, int K, double *x, double *w)
{
    double *e = malloc((size_t)K * sizeof *e), *Z = malloc((size_t)K * K * sizeof *Z);
    int status = e && Z ? SPT_OK : SPT_ENOMEM;
    for (int k = 0; k < K && !status; k++) {
        x[k] = 0;
        double kk = k + 1;
        e[k] = hermite ? sqrt(kk) : kk / sqrt(4 * kk * kk - 1);
    }
    if (!status && LAPACKE_dstev(LAPACK_COL_MAJOR, 'V', K, x, e, Z, K) != 0)
        status = SPT_ELAPACK;
    for (int k = 0; k < K && !status; k++)
        w[k] = (hermite ? 1.0 : 2.0) * Z[(size_t)K * k] * Z[(size_t)K * k];
    free(e);
    free(Z);
    return status;
}

typedef struct {
    spt_stats *w;
    const spt_quad_options *o;
    spt_data *d;
    const spt_data *nom;
    int ntol;
    const spt_tolerance *tol;
    const double *F;   /* correlation factor */
    double *z;         /* ntol scratch */
    double *dl;        /* n scratch */
    int independent;   /* no correlation: z = ξ, each variable its own rule */
    long solves;
    long lost;         /* nodes whose part has no equilibrium (weight 0) */
    /* the line ξ(u) = base + u dir in the standard normals that the split rule
     * integrates along (one variable: base 0, dir 1) */
    double *base, *dir, *xi; /* ntol each */
    double *dl_line;         /* n x ntol: dλ/db along the line */
    int *params;             /* ntol: the tolerances' parameters */
    int partial;       /* a side of the split rule lost only some of its nodes */
    int full;          /* integrate the full problem's Im s_j, not ω_j */
    spt_solve_options stable, plain;
} quad;

/* Solve the stable equilibrium of the part at standard normals xi, from nominal q*. */
static int solve_at(quad *Q, const double *xi, const spt_solve_options *o)
{
    spt_data *d = Q->d;
    memcpy(d->param, Q->nom->param, (size_t)d->m->nparam * sizeof *d->param);
    spti_sampling_apply(d, Q->nom->param, Q->ntol, Q->tol, Q->F, xi, Q->z);
    memcpy(d->q, Q->nom->q, (size_t)d->n * sizeof *d->q);
    Q->solves++;
    return spt_equilibrium(d, o);
}

/* A node's part: its stable equilibrium and, on the full problem, its full modes (Ĉ is
 * formed by the solve: Q->stable.gyro). */
static int solve_node(quad *Q, const double *xi)
{
    int status = solve_at(Q, xi, &Q->stable);
    if (!status && Q->full)
        status = spt_full_modes(Q->d);
    return status;
}

/* The frequencies integrated, at the node just solved. */
static const double *node_values(const quad *Q)
{
    return Q->full ? spt_full_freq(Q->d) : Q->d->omega;
}

/* Mean and std of ω over the count nodes in the workspace's values and weights (the
 * nodes of parts with an equilibrium: the others weigh 0).  SPT_ENOCONV if none has. */
static int moments(quad *Q, long count, double *mean, double *std)
{
    int n = Q->d->nd;
    double W = spti_moments(n, count, Q->w->values, Q->w->weights, NULL, mean, std, NULL);
    if (!(W > 0))
        return spti_data_fail(Q->d, SPT_ENOCONV, "no quadrature node has an equilibrium");
    for (int j = 0; j < n; j++)
        std[j] = sqrt(fmax(std[j] / W, 0));
    return SPT_OK;
}

/* Φ⁻¹(p) by bisection to round-off (a few dozen erfc per node, not per sample). */
static double phi_inverse(double p)
{
    double lo = -40, hi = 40;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * (1 + fabs(lo)); it++) {
        double mid = 0.5 * (lo + hi);
        if (spti_sampling_phi(mid) < p)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* Tensor-product Gauss rule with K nodes per variable: Gauss-Hermite in the normal score
 * z, except for an independent uniform tolerance, whose response is smooth in the
 * uniform variable u = 2Φ(z) - 1 but not in z (Φ flattens the tails): Gauss-Legendre in
 * u there, z = Φ⁻¹((u + 1)/2). */
static int tensor_rule(quad *Q, int K, double *mean, double *std)
{
    int ntol = Q->ntol, n = Q->d->nd, status;
    long count = 1;
    for (int i = 0; i < ntol; i++)
        count *= K;
    if ((status = spti_stats_reserve(Q->w, 1, ntol, count)))
        return status;
    double *val = Q->w->values, *wt = Q->w->weights;
    double *x = malloc(4 * (size_t)K * sizeof *x), *xi = malloc(((size_t)ntol + 1) * sizeof *xi);
    int *idx = calloc((size_t)ntol + 1, sizeof *idx);
    status = x && xi && idx ? gauss_rule(1, K, x, x + K) : SPT_ENOMEM;
    /* x[2K..3K): the Legendre nodes as normal scores, x[3K..4K): their weights (sum 1) */
    if (!status && !(status = gauss_rule(0, K, x + 2 * K, x + 3 * K)))
        for (int k = 0; k < K; k++) {
            x[2 * K + k] = phi_inverse(0.5 * (x[2 * K + k] + 1));
            x[3 * K + k] *= 0.5;
        }
    for (long c = 0; c < count && !status; c++) {
        double weight = 1;
        for (int i = 0; i < ntol; i++) {
            int legendre = Q->independent && Q->tol[i].dist == SPT_DIST_UNIFORM;
            xi[i] = x[(legendre ? 2 * K : 0) + idx[i]];
            weight *= x[(legendre ? 3 * K : K) + idx[i]];
        }
        if (!(status = solve_node(Q, xi))) {
            memcpy(&val[(size_t)n * c], node_values(Q), (size_t)n * sizeof *val);
            wt[c] = weight;
        } else if (status == SPT_ENOCONV) {
            /* no equilibrium for this part: outside the region integrated over (the
             * convergence check judges the result) */
            memset(&val[(size_t)n * c], 0, (size_t)n * sizeof *val);
            wt[c] = 0;
            Q->lost++;
            status = SPT_OK;
        }
        for (int i = 0; i < ntol && ++idx[i] == K; i++) /* next multi-index */
            idx[i] = 0;
    }
    if (!status)
        status = moments(Q, count, mean, std);
    free(x);
    free(xi);
    free(idx);
    return status;
}

/* The point u of the line, as standard normals ξ (in Q->xi). */
static const double *line_point(quad *Q, double u)
{
    for (int i = 0; i < Q->ntol; i++)
        Q->xi[i] = Q->base[i] + u * Q->dir[i];
    return Q->xi;
}

/* db_i/dz_i of the map in spti_sampling_apply at the normal score z. */
static double db_dz(const quad *Q, int i, double z)
{
    const spt_tolerance *t = &Q->tol[i];
    double b0 = Q->nom->param[t->param], T = t->relative ? t->tol * fabs(b0) : t->tol;
    return t->dist == SPT_DIST_UNIFORM
               ? 2 * T * exp(-0.5 * z * z) / sqrt(2 * 3.14159265358979323846)
               : T / 3.0;
}

/* λ_j and dλ_j/du of the branch continued from the nominal q*, at the point u of the
 * line: dλ/du = Σ_i (dλ/db_i)(db_i/dz_i)(F dir)_i, z = F ξ. */
static int branch_at(quad *Q, int j, double u, double *g, double *dg)
{
    int status = solve_at(Q, line_point(Q, u), &Q->plain);
    int n = Q->d->nd, ntol = Q->ntol;
    if (!status)
        status = spt_sensitivity(Q->d, ntol, Q->params, NULL, Q->dl_line, NULL);
    if (status)
        return status;
    double s = 0;
    for (int i = 0; i < ntol; i++) {
        double Fd = 0;
        for (int k = 0; k < ntol; k++)
            Fd += Q->F[i + ntol * k] * Q->dir[k];
        s += Q->dl_line[j + (size_t)n * i] * db_dz(Q, i, Q->z[i]) * Fd;
    }
    *g = Q->d->lambda[j];
    *dg = s;
    return SPT_OK;
}

/* The part's critical value z_c of mode j: Newton from the nominal along its branch;
 * a step that lands on another branch (dλ/dz changes sign: the branch ended at a
 * pitchfork) is halved, so z_c is approached from the nominal side. */
static int critical_value(quad *Q, int j, double *zc, double *dg_root)
{
    double z = 0, g, dg;
    int status = branch_at(Q, j, z, &g, &dg);
    if (status || dg == 0)
        return 1;
    double sign0 = dg > 0 ? 1 : -1, last = HUGE_VAL;
    for (int it = 0; it < 80 && g != 0; it++) {
        double step = -g / dg, zn = z, gn = 0, dgn = 0;
        if (!isfinite(step) || fabs(z + step) > 2 * Q->o->z_max)
            return 1;
        int ok = 0;
        for (int h = 0; h < 40 && !ok; h++) {
            zn = z + step;
            ok = branch_at(Q, j, zn, &gn, &dgn) == SPT_OK && (dgn > 0 ? 1 : -1) == sign0;
            if (!ok)
                step *= 0.5;
        }
        if (!ok)
            return 1;
        z = zn, g = gn, dg = dgn;
        /* converged, or Newton's steps no longer shrink: λ is at its round-off there */
        if (fabs(step) <= 1e-13 * (1 + fabs(z)) ||
            (fabs(step) <= 1e-9 * (1 + fabs(z)) && fabs(step) > 0.5 * last))
            break;
        last = fabs(step);
    }
    *zc = z;
    *dg_root = dg;
    return fabs(g) <= Q->o->root_tol * fabs(dg) ? 0 : 1; /* near enough the root in z */
}

/* The split rule along the line with the part's cusp at uc: on each side, |u - uc| <= 1
 * by u = uc ± t² (Gauss-Legendre in t), the rest of [-z_max, z_max] by Gauss-Legendre
 * in u on panels no wider than 2, where the integrand is smooth but the density is not
 * flat.  The nodes go to the workspace's values and weights from *c on, each weight
 * times factor.  The side far_side (0: u < uc, 1: u > uc, -1: neither), where λ < 0, may
 * be past the parts' equilibria altogether (the clutch shoe past √(k/m)): there a part
 * without one weighs 0, and the moments are those over the parts that have an
 * equilibrium. */
static int split_line(quad *Q, int K, double uc, int far_side, double factor,
                      const double *x, long *c)
{
    int n = Q->d->nd, status = SPT_OK, panels[2];
    double near[2], far_lo[2], far_len[2];
    for (int side = 0; side < 2; side++) {
        double span = side ? Q->o->z_max - uc : uc + Q->o->z_max;
        near[side] = fmin(1.0, span);
        far_len[side] = span - near[side];
        far_lo[side] = side ? uc + near[side] : -Q->o->z_max;
        panels[side] = (int)ceil(far_len[side] / 2.0);
    }
    double *val = Q->w->values, *wt = Q->w->weights;
    for (int side = 0; side < 2 && !status; side++) {
        double sgn = side ? 1 : -1, tmax = sqrt(near[side]);
        int kept = 0, dropped = 0;
        for (int p = -1; p < panels[side] && !status; p++) {
            double h = p >= 0 ? far_len[side] / panels[side] : 0;
            for (int k = 0; k < K && !status; k++, (*c)++) {
                double u, jac;
                if (p < 0) { /* u = uc ± t², du = 2t dt, t in [0, tmax] */
                    double t = 0.5 * tmax * (x[k] + 1);
                    u = uc + sgn * t * t;
                    jac = 0.5 * tmax * 2 * t;
                } else {
                    u = far_lo[side] + h * (p + 0.5 * (x[k] + 1));
                    jac = 0.5 * h;
                }
                double phi = exp(-0.5 * u * u) / sqrt(2 * 3.14159265358979323846);
                wt[*c] = factor * x[K + k] * jac * phi;
                if (!(status = solve_node(Q, line_point(Q, u)))) {
                    memcpy(&val[(size_t)n * *c], node_values(Q), (size_t)n * sizeof *val);
                    kept++;
                } else if (status == SPT_ENOCONV) {
                    /* no equilibrium: expected beyond the cusp; on the near side (an
                     * ill-conditioned solve right at the cusp) it makes the result
                     * inexact, which the convergence flag says */
                    memset(&val[(size_t)n * *c], 0, (size_t)n * sizeof *val);
                    wt[*c] = 0;
                    dropped++;
                    Q->lost++;
                    Q->partial |= side != far_side;
                    status = SPT_OK;
                }
            }
        }
        Q->partial |= kept > 0 && dropped > 0;
    }
    return status;
}

/* Nodes the split rule may take along one line (an upper bound). */
static long split_count(const quad *Q, int K)
{
    return 2L * K * (2 + (long)ceil(Q->o->z_max));
}

/* One variable with a cusp at zc: the side away from the nominal part (z = 0) where λ
 * falls below 0 may have lost its equilibria. */
static int split(quad *Q, int K, double zc, double dg, double *mean, double *std)
{
    int status = spti_stats_reserve(Q->w, 1, Q->ntol, split_count(Q, K));
    if (status)
        return status;
    double *x = malloc(2 * (size_t)K * sizeof *x);
    status = x ? gauss_rule(0, K, x, x + K) : SPT_ENOMEM;
    long c = 0;
    if (!status)
        status = split_line(Q, K, zc, (dg > 0) == (zc < 0) ? (zc < 0 ? 0 : 1) : -1, 1.0, x,
                            &c);
    if (!status)
        status = moments(Q, c, mean, std);
    free(x);
    return status;
}

/* Several variables with a cusp of mode j: rotate the standard normals so that the
 * first direction is the gradient e of λ_j at the nominal part (the normal density is
 * the same in any orthonormal basis), integrate the others (v) by Gauss-Hermite with
 * Ko nodes each and, along each line ξ = Q[u; v], the split rule in u at that line's own
 * critical value: the cusp surface is crossed once per line.  A line without a
 * critical value within reach gets Gauss-Hermite in u. */
static int rotated_split(quad *Q, int j, const double *grad, int Ko, int K, double *mean,
                         double *std)
{
    int ntol = Q->ntol, status;
    long lines = 1;
    for (int i = 1; i < ntol; i++)
        lines *= Ko;
    status = spti_stats_reserve(Q->w, 1, ntol, lines * split_count(Q, K));
    if (status)
        return status;
    /* Householder: H e1 = e, so H's other columns span e's complement */
    double *H = malloc((size_t)ntol * ntol * sizeof *H), *wv = malloc((size_t)ntol * sizeof *wv);
    double *x = malloc((4 * (size_t)K + 2 * (size_t)Ko) * sizeof *x);
    int *idx = calloc((size_t)ntol + 1, sizeof *idx);
    status = H && wv && x && idx ? SPT_OK : SPT_ENOMEM;
    double gn = 0;
    for (int i = 0; i < ntol; i++)
        gn += grad[i] * grad[i];
    gn = sqrt(gn);
    if (!status && !(gn > 0))
        status = spti_data_fail(Q->d, SPT_ENOCONV, "no direction to split along");
    if (!status) {
        double sgn = grad[0] >= 0 ? 1 : -1, ww = 0;
        for (int i = 0; i < ntol; i++)
            wv[i] = grad[i] / gn + (i == 0 ? sgn : 0), ww += wv[i] * wv[i];
        for (int c2 = 0; c2 < ntol; c2++)
            for (int r = 0; r < ntol; r++)
                H[r + ntol * c2] = (r == c2) - 2 * wv[r] * wv[c2] / ww;
        /* H e1 = -sgn e: the line direction is e either way */
    }
    /* x: Gauss-Legendre (K), Gauss-Hermite for u (K), Gauss-Hermite for v (Ko) */
    if (!status)
        status = gauss_rule(0, K, x, x + K);
    if (!status)
        status = gauss_rule(1, K, x + 2 * K, x + 3 * K);
    if (!status)
        status = gauss_rule(1, Ko, x + 4 * K, x + 4 * K + Ko);
    long c = 0;
    for (long line = 0; line < lines && !status; line++) {
        double factor = 1;
        for (int i = 0; i < ntol; i++)
            Q->dir[i] = H[i], Q->base[i] = 0;
        for (int m = 1; m < ntol; m++) {
            double v = x[4 * K + idx[m]];
            factor *= x[4 * K + Ko + idx[m]];
            for (int i = 0; i < ntol; i++)
                Q->base[i] += v * H[i + ntol * m];
        }
        double uc = 0, dg = 0;
        int found = critical_value(Q, j, &uc, &dg) == 0 && fabs(uc) < Q->o->z_max;
        if (found) {
            status = split_line(Q, K, uc, dg > 0 ? 0 : 1, factor, x, &c);
        } else {
            /* no cusp on this line within reach: Gauss-Hermite in u */
            double *val = Q->w->values, *wt = Q->w->weights;
            for (int k = 0; k < K && !status; k++, c++) {
                wt[c] = factor * x[3 * K + k];
                if (!(status = solve_node(Q, line_point(Q, x[2 * K + k])))) {
                    memcpy(&val[(size_t)Q->d->nd * c], node_values(Q),
                           (size_t)Q->d->nd * sizeof *val);
                } else if (status == SPT_ENOCONV) {
                    memset(&val[(size_t)Q->d->nd * c], 0, (size_t)Q->d->nd * sizeof *val);
                    wt[c] = 0;
                    Q->lost++;
                    Q->partial = 1; /* lost nodes without a split: not exact */
                    status = SPT_OK;
                }
            }
        }
        for (int m = 1; m < ntol && ++idx[m] == Ko; m++) /* next outer multi-index */
            idx[m] = 0;
    }
    if (!status)
        status = moments(Q, c, mean, std);
    free(H);
    free(wv);
    free(x);
    free(idx);
    return status;
}

/* Do two rules agree (relative agreement_tol in every mean and std)?  *worst: the
 * largest relative difference, in mode *worst_j. */
static int agree(const quad *Q, const double *m1, const double *s1, const double *m2,
                 const double *s2, double *worst, int *worst_j)
{
    int ok = 1;
    *worst = 0, *worst_j = 0;
    for (int j = 0; j < Q->d->nd; j++) {
        double ds = fabs(s2[j] - s1[j]) / fmax(fabs(s2[j]), 1e-300);
        double dm = fabs(m2[j] - m1[j]) / fmax(fabs(m2[j]), 1e-300);
        if (ds > Q->o->agreement_tol || dm > Q->o->agreement_tol)
            ok = 0;
        if (fmax(ds, dm) > *worst)
            *worst = fmax(ds, dm), *worst_j = j;
    }
    return ok;
}

/* Where is a cusp likely?  First order at the nominal part: the mode most likely to
 * cross 0 within the tolerances (p_crossed > 1e-15), or -1.  dlam (n x ntol) and pc
 * (n) are filled. */
static int likely_cusp(quad *Q, const double *R, double *dlam, double *lstd, double *pc,
                       int *cusp)
{
    spt_data_copy_state(Q->d, Q->nom);
    int status = spt_linearize(Q->d);
    if (!status)
        status = spt_sensitivity(Q->d, Q->ntol, Q->params, NULL, dlam, NULL);
    if (!status)
        status = spt_first_order_stats(Q->d, Q->ntol, Q->tol, R, dlam, NULL, NULL, lstd, pc,
                                       NULL, &Q->d->error);
    *cusp = -1;
    for (int j = 0; !status && j < Q->d->nd; j++)
        if (pc[j] > 1e-15 && (*cusp < 0 || pc[j] > pc[*cusp]))
            *cusp = j;
    return status;
}

/* Several tolerances with a cusp of mode j: the split along the gradient of λ_j in the
 * standard normals (z = F ξ) at the nominal part, checked with 2 nodes - 1 in both
 * directions (the line integrals are smooth in v, the split absorbs the cusp in u). */
static int several_split(quad *Q, int j, const double *dlam, double *grad, double *mean,
                         double *std, double *m2, double *s2, int *ok)
{
    int ntol = Q->ntol, nodes = Q->o->nodes;
    size_t nt = (size_t)ntol, nn = (size_t)Q->d->nd;
    for (int k = 0; k < ntol; k++) {
        grad[k] = 0;
        for (int i = 0; i < ntol; i++)
            grad[k] += dlam[j + nn * i] * db_dz(Q, i, 0) * Q->F[i + nt * k];
    }
    int status = rotated_split(Q, j, grad, nodes, nodes, mean, std);
    if (!status)
        status = rotated_split(Q, j, grad, 2 * nodes - 1, 2 * nodes - 1, m2, s2);
    double worst;
    int worst_j;
    if (!status && !(*ok = agree(Q, mean, std, m2, s2, &worst, &worst_j)))
        spti_stats_fail(Q->w, SPT_OK,
                        "the quadrature has not converged: the rules with %d and %d nodes "
                        "split along the gradient of lambda_%d across its critical surface "
                        "disagree by %.2g (relative) in mode %d",
                        nodes, 2 * nodes - 1, j + 1, worst, worst_j + 1);
    return status;
}

/* The tensor-product rule; where a cusp is likely (mode cusp, first-order chance pc)
 * but could not be split at, or nodes lost their equilibrium, trusted only if it has
 * converged: the rule with 2 nodes - 1 must agree. */
static int tensor_checked(quad *Q, int cusp, const double *pc, double *mean, double *std,
                          double *m2, double *s2, int *ok)
{
    int nodes = Q->o->nodes, status = tensor_rule(Q, nodes, mean, std);
    if (status || (cusp < 0 && Q->lost == 0))
        return status;
    if ((status = tensor_rule(Q, 2 * nodes - 1, m2, s2)))
        return status;
    double worst;
    int worst_j;
    if (!(*ok = agree(Q, mean, std, m2, s2, &worst, &worst_j)))
        spti_stats_fail(Q->w, SPT_OK,
                        "the quadrature has not converged: %d and %d nodes disagree by %.2g "
                        "(relative) in mode %d; first order gives mode %d a chance of %.2g to "
                        "cross 0 within the tolerance on '%s', but no critical value was "
                        "found there to split the rule at (is the tolerance too wide for a "
                        "smooth response?)",
                        nodes, 2 * nodes - 1, worst, worst_j + 1, cusp + 1,
                        cusp >= 0 ? pc[cusp] : 0.0, Q->nom->m->param_names[Q->tol[0].param]);
    return status;
}

static int quadrature_run(spt_stats *w, const spt_quad_options *o, const spt_data *nom,
                          int ntol, const spt_tolerance *tol, const double *R, double *mean,
                          double *std, int *converged, long *solves)
{
    int n = nom->nd; /* the modes */
    int independent = 1;
    for (int i = 0; R && i < ntol * ntol; i++)
        independent &= R[i] == (i % (ntol + 1) == 0);
    quad Q = {.w = w, .o = o, .nom = nom, .ntol = ntol, .tol = tol,
              .independent = independent, .full = o->problem == SPT_PROBLEM_FULL};
    spt_solve_default_options(&Q.stable);
    /* Ĉ only for the full problem's nodes; the critical values (the plain branch) are
     * those of λ, which Ĉ does not change */
    Q.stable.check_steady = 0;
    Q.stable.gyro = Q.full;
    Q.plain = Q.stable;
    Q.plain.gyro = 0;
    Q.plain.stable_branch = 0;
    int status = spti_stats_reserve(w, 1, ntol, 0);
    if (status)
        return status;
    Q.d = w->data[0];
    Q.F = w->factor;
    size_t nt = (size_t)ntol, nn = (size_t)n;
    double *scratch = malloc((5 * nt + 4 * nn + 2 * nn * nt) * sizeof *scratch);
    int *params = malloc(nt * sizeof *params);
    status = scratch && params ? SPT_OK : SPT_ENOMEM;
    int ok = 1, cusp = -1;
    if (!status && (status = spti_psd_factor(ntol, R, w->factor)))
        spti_data_fail(Q.d, status, "the correlation matrix is not positive semi-definite");
    if (status)
        goto done;
    /* scratch: z, lambda_std, p_crossed, a second rule's mean and std, dλ/db, the
     * gradient, the line (base, dir, ξ), dλ/db along it */
    Q.z = scratch;
    double *lstd = scratch + nt, *pc = lstd + n, *m2 = pc + n, *s2 = m2 + n;
    double *dlam = s2 + n, *grad = dlam + nn * nt;
    Q.dl = dlam;
    Q.base = grad + nt, Q.dir = Q.base + nt, Q.xi = Q.dir + nt, Q.dl_line = Q.xi + nt;
    Q.params = params;
    for (int i = 0; i < ntol; i++) {
        params[i] = tol[i].param;
        Q.base[i] = 0;
        Q.dir[i] = i == 0; /* one variable: the line is the variable itself */
    }
    if ((status = likely_cusp(&Q, R, dlam, lstd, pc, &cusp)))
        goto done;
    double zc = 0, dgc = 0;
    int found = cusp >= 0 && ntol == 1 ? critical_value(&Q, cusp, &zc, &dgc) : -1;
    if (found == 0 && fabs(zc) < o->z_max)
        status = split(&Q, o->nodes, zc, dgc, mean, std);
    else if (cusp >= 0 && ntol > 1)
        status = several_split(&Q, cusp, dlam, grad, mean, std, m2, s2, &ok);
    else
        status = tensor_checked(&Q, cusp, pc, mean, std, m2, s2, &ok);
    if (!status && ok && Q.partial)
        spti_stats_fail(w, SPT_OK,
                        "the quadrature has not converged: %ld nodes have no equilibrium, some "
                        "of them on the side of a critical value where parts have one (an "
                        "ill-conditioned equilibrium right at the cusp)",
                        Q.lost);
done:
    if (converged)
        *converged = status == SPT_OK && ok && !Q.partial;
    if (solves)
        *solves = Q.solves;
    if (status && status != SPT_ENOMEM)
        spti_stats_fail(w, status, "quadrature: %s", spt_data_error(Q.d));
    else if (status)
        spti_stats_fail(w, status, "quadrature: out of memory");
    free(scratch);
    free(params);
    return status;
}

/* The nominal part's full modes in w's first workspace (nom is only read, and need not
 * have solved them): its state, linearized with Ĉ, then spt_full_modes. */
static int nominal_full(spt_stats *w, const spt_data *nom)
{
    int status = spti_stats_reserve(w, 1, 0, 0);
    spt_data *d = status ? NULL : w->data[0];
    if (!status && !(status = spt_data_copy_state(d, nom)) && !(status = spt_linearize(d)))
        status = spt_full_modes(d);
    if (status && d)
        spti_stats_fail(w, status, "quadrature: %s", spt_data_error(d));
    return status;
}

int spt_quadrature(spt_stats *w, const spt_data *nom, int ntol, const spt_tolerance *tol,
                   const double *R, const spt_quad_options *opts, double *mean, double *std,
                   int *converged, long *solves)
{
    spt_quad_options o;
    if (opts)
        o = *opts;
    else
        spt_quad_default_options(&o);
    if (!w)
        return SPT_EINVAL;
    if (!nom || nom->m != w->m || ntol < 1 || !tol || !mean || !std)
        return spti_stats_fail(w, SPT_EINVAL, "quadrature: bad arguments (a nominal workspace "
                                              "of the model, at least one tolerance, outputs)");
    if (o.nodes < 1 || o.nodes > 200 || !(o.z_max > 0) || !(o.root_tol > 0) ||
        !(o.agreement_tol > 0) || !(o.max_solves >= 1) ||
        (o.problem != SPT_PROBLEM_UNDAMPED && o.problem != SPT_PROBLEM_FULL))
        return spti_stats_fail(w, SPT_EINVAL, "quadrature: options out of range (nodes 1..200, "
                                              "positive tolerances, z_max and max_solves, a "
                                              "known problem)");
    int nodes = o.nodes;
    int status = spti_stats_check(w, ntol, tol, R);
    if (status)
        return status;
    /* A zero tolerance is no variable: leave it out, or one exact parameter would
     * cost a dimension of the tensor product and the split rule. */
    spt_tolerance *act = malloc((size_t)ntol * sizeof *act);
    double *Ra = malloc((size_t)ntol * ntol * sizeof *Ra);
    int *keep = malloc((size_t)ntol * sizeof *keep), na = 0;
    status = act && Ra && keep ? SPT_OK : SPT_ENOMEM;
    for (int i = 0; i < ntol && !status; i++)
        if (spt_tolerance_sigma(nom, &tol[i]) > 0)
            keep[na] = i, act[na++] = tol[i];
    for (int a = 0; a < na && R; a++)
        for (int b = 0; b < na; b++)
            Ra[a + na * b] = R[keep[a] + ntol * keep[b]];
    if (!status && na == 0 && o.problem == SPT_PROBLEM_FULL)
        status = nominal_full(w, nom);
    if (!status && na == 0) {
        /* no variable: the nominal part's frequencies, exactly */
        const double *f = o.problem == SPT_PROBLEM_FULL ? spt_full_freq(w->data[0]) : nom->omega;
        for (int j = 0; j < nom->nd; j++)
            mean[j] = f[j], std[j] = 0;
        if (converged)
            *converged = 1;
        if (solves)
            *solves = 0;
    } else if (!status) {
        /* the tensor product grows as nodes^ntol (and (2 nodes - 1)^ntol to check it) */
        double count = pow(2.0 * nodes - 1, na);
        if (na > 1 && count > o.max_solves)
            status = spti_stats_fail(w, SPT_EINVAL,
                               "quadrature: %d tolerances with %d nodes would need up to %.3g "
                               "solves per speed (more than %g); use fewer nodes or Monte "
                               "Carlo",
                               na, nodes, count, o.max_solves);
        else
            status = quadrature_run(w, &o, nom, na, act, R ? Ra : NULL, mean, std, converged,
                                    solves);
    }
    free(act);
    free(Ra);
    free(keep);
    return status;
}
