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
    int partial;       /* a side of the split rule lost only some of its nodes */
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
        if (!(status = solve_at(Q, xi, &Q->stable))) {
            memcpy(&val[(size_t)n * c], Q->d->omega, (size_t)n * sizeof *val);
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

/* λ_j and dλ_j/dz of the branch continued from the nominal q*, at z (one variable). */
static int branch_at(quad *Q, int j, double z, double *g, double *dg)
{
    int status = solve_at(Q, &z, &Q->plain);
    int p = Q->tol[0].param;
    double *dlam = Q->dl;
    if (!status)
        status = spt_sensitivity(Q->d, 1, &p, NULL, dlam, NULL);
    if (status)
        return status;
    /* db/dz of the map in spti_sampling_apply */
    const spt_tolerance *t = &Q->tol[0];
    double b0 = Q->nom->param[p], T = t->relative ? t->tol * fabs(b0) : t->tol;
    double dbdz = t->dist == SPT_DIST_UNIFORM
                      ? 2 * T * exp(-0.5 * z * z) / sqrt(2 * 3.14159265358979323846)
                      : T / 3.0;
    *g = Q->d->lambda[j];
    *dg = dlam[j] * dbdz;
    return SPT_OK;
}

/* The part's critical value z_c of mode j: Newton from the nominal along its branch;
 * a step that lands on another branch (dλ/dz changes sign: the branch ended at a
 * pitchfork) is halved, so z_c is approached from the nominal side. */
static int critical_value(quad *Q, int j, double *zc)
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
    return fabs(g) <= Q->o->root_tol * fabs(dg) ? 0 : 1; /* near enough the root in z */
}

/* Split rule for one variable with a cusp at zc: on each side, |z - zc| <= 1 by
 * z = zc ± u² (Gauss-Legendre in u), the rest of [-9, 9] by Gauss-Legendre in z on
 * panels no wider than 2, where the integrand is smooth but the density is not flat. */
static int split(quad *Q, int K, double zc, double *mean, double *std)
{
    int n = Q->d->nd, status, panels[2];
    double near[2], far_lo[2], far_len[2];
    long count = 0;
    for (int side = 0; side < 2; side++) {
        double span = side ? Q->o->z_max - zc : zc + Q->o->z_max;
        near[side] = fmin(1.0, span);
        far_len[side] = span - near[side];
        far_lo[side] = side ? zc + near[side] : -Q->o->z_max;
        panels[side] = (int)ceil(far_len[side] / 2.0);
        count += (long)K * (1 + panels[side]);
    }
    if ((status = spti_stats_reserve(Q->w, 1, Q->ntol, count)))
        return status;
    double *val = Q->w->values, *wt = Q->w->weights;
    double *x = malloc(2 * (size_t)K * sizeof *x);
    status = x ? gauss_rule(0, K, x, x + K) : SPT_ENOMEM;
    long c = 0;
    /* the side away from the nominal part (z = 0) may be past the parts' equilibria
     * altogether (the clutch shoe past √(k/m)): there a part without one is left out,
     * and the moments are those over the parts that have an equilibrium */
    int far_side = zc < 0 ? 0 : 1;
    for (int side = 0; side < 2 && !status; side++) {
        double sgn = side ? 1 : -1, umax = sqrt(near[side]);
        int kept = 0, dropped = 0;
        for (int p = -1; p < panels[side] && !status; p++) {
            double h = p >= 0 ? far_len[side] / panels[side] : 0;
            for (int k = 0; k < K && !status; k++, c++) {
                double z, jac;
                if (p < 0) { /* z = zc ± u², dz = 2u du, u in [0, umax] */
                    double u = 0.5 * umax * (x[k] + 1);
                    z = zc + sgn * u * u;
                    jac = 0.5 * umax * 2 * u;
                } else {
                    z = far_lo[side] + h * (p + 0.5 * (x[k] + 1));
                    jac = 0.5 * h;
                }
                double phi = exp(-0.5 * z * z) / sqrt(2 * 3.14159265358979323846);
                wt[c] = x[K + k] * jac * phi;
                if (!(status = solve_at(Q, &z, &Q->stable))) {
                    memcpy(&val[(size_t)n * c], Q->d->omega, (size_t)n * sizeof *val);
                    kept++;
                } else if (status == SPT_ENOCONV && side == far_side) {
                    memset(&val[(size_t)n * c], 0, (size_t)n * sizeof *val);
                    wt[c] = 0;
                    dropped++;
                    Q->lost++;
                    status = SPT_OK;
                }
            }
        }
        Q->partial |= kept > 0 && dropped > 0;
    }
    if (!status)
        status = moments(Q, count, mean, std);
    free(x);
    return status;
}

static int quadrature_run(spt_stats *w, const spt_quad_options *o, const spt_data *nom,
                          int ntol, const spt_tolerance *tol, const double *R, double *mean,
                          double *std, int *converged, long *solves)
{
    int nodes = o->nodes;
    int n = nom->nd; /* the modes */
    int independent = 1;
    for (int i = 0; R && i < ntol * ntol; i++)
        independent &= R[i] == (i % (ntol + 1) == 0);
    quad Q = {.w = w, .o = o, .nom = nom, .ntol = ntol, .tol = tol,
              .independent = independent};
    spt_solve_default_options(&Q.stable);
    Q.stable.check_steady = Q.stable.gyro = 0;
    Q.plain = Q.stable;
    Q.plain.stable_branch = 0;
    int status = spti_stats_reserve(w, 1, ntol, 0);
    if (status)
        return status;
    Q.d = w->data[0];
    double *F = w->factor;
    double *scratch = malloc(((size_t)ntol + 4 * (size_t)n + (size_t)n * ntol) * sizeof *scratch);
    status = scratch ? SPT_OK : SPT_ENOMEM;
    int ok = 1;
    if (!status && (status = spti_psd_factor(ntol, R, F)))
        spti_data_fail(Q.d, status, "the correlation matrix is not positive semi-definite");
    Q.F = F;
    if (status)
        goto done;
    Q.z = scratch;
    double *lstd = scratch + ntol, *pc = lstd + n, *m2 = pc + n, *s2 = m2 + n;
    double *dlam = s2 + n;
    Q.dl = dlam;

    /* where is a cusp likely?  first order: a part crosses with probability p_crossed */
    int *params = malloc((size_t)ntol * sizeof *params);
    if (!params) {
        status = SPT_ENOMEM;
        goto done;
    }
    for (int i = 0; i < ntol; i++)
        params[i] = tol[i].param;
    spt_data_copy_state(Q.d, nom);
    status = spt_linearize(Q.d);
    if (!status)
        status = spt_sensitivity(Q.d, ntol, params, NULL, dlam, NULL);
    if (!status)
        status = spt_first_order_stats(Q.d, ntol, tol, R, dlam, NULL, NULL, lstd, pc, NULL,
                                       &Q.d->error);
    free(params);
    if (status)
        goto done;
    int cusp = -1;
    for (int j = 0; j < n; j++)
        if (pc[j] > 1e-15 && (cusp < 0 || pc[j] > pc[cusp]))
            cusp = j;

    double zc = 0;
    int found = cusp >= 0 && ntol == 1 ? critical_value(&Q, cusp, &zc) : -1;
    if (found == 0 && fabs(zc) < o->z_max) {
        status = split(&Q, nodes, zc, mean, std);
    } else {
        status = tensor_rule(&Q, nodes, mean, std);
        if (!status && (cusp >= 0 || Q.lost > 0)) {
            /* a cusp the rule cannot absorb: trust it only if it has converged */
            if (!(status = tensor_rule(&Q, 2 * nodes - 1, m2, s2)))
                for (int j = 0; j < n; j++)
                    if (fabs(s2[j] - std[j]) > o->agreement_tol * fmax(fabs(s2[j]), 1e-300) ||
                        fabs(m2[j] - mean[j]) > o->agreement_tol * fmax(fabs(m2[j]), 1e-300))
                        ok = 0;
        }
    }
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
        !(o.agreement_tol > 0) || !(o.max_solves >= 1))
        return spti_stats_fail(w, SPT_EINVAL, "quadrature: options out of range (nodes 1..200, "
                                              "positive tolerances, z_max and max_solves)");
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
    if (!status && na == 0) {
        for (int j = 0; j < nom->nd; j++)
            mean[j] = nom->omega[j], std[j] = 0;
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
