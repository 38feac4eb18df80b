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

#include "src/core/sampling.h"

#define Z_MAX 9.0
#define QUAD_MAX_SOLVES 1e6 /* per call: beyond, Monte Carlo is the cheaper reference */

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
    spt_data *d;
    const spt_data *nom;
    int ntol;
    const spt_tolerance *tol;
    const double *F;   /* correlation factor */
    double *z;         /* ntol scratch */
    double *dl;        /* n scratch */
    int independent;   /* no correlation: z = ξ, each variable its own rule */
    long solves;
    spt_solve_options stable, plain;
} quad;

/* Solve the stable equilibrium of the part at standard normals xi, from nominal q*. */
static int solve_at(quad *Q, const double *xi, const spt_solve_options *o)
{
    spt_data *d = Q->d;
    memcpy(d->param, Q->nom->param, (size_t)d->m->nparam * sizeof *d->param);
    sampling_apply(d, Q->nom->param, Q->ntol, Q->tol, Q->F, xi, Q->z);
    memcpy(d->q, Q->nom->q, (size_t)d->n * sizeof *d->q);
    Q->solves++;
    return spt_equilibrium(d, o);
}

/* Weighted moments of ω from values (count x n) and weights. */
static void moments(int n, long count, const double *val, const double *wt, double *mean,
                    double *std)
{
    for (int j = 0; j < n; j++) {
        double s = 0, ws = 0;
        for (long k = 0; k < count; k++) {
            s += wt[k] * val[(size_t)n * k + j];
            ws += wt[k];
        }
        double mu = s / ws, v = 0;
        for (long k = 0; k < count; k++) {
            double e = val[(size_t)n * k + j] - mu;
            v += wt[k] * e * e;
        }
        mean[j] = mu;
        std[j] = sqrt(fmax(v / ws, 0));
    }
}

/* Tensor-product Gauss-Hermite with K nodes per variable. */
/* Φ⁻¹(p) by bisection to round-off (a few dozen erfc per node, not per sample). */
static double phi_inverse(double p)
{
    double lo = -40, hi = 40;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * (1 + fabs(lo)); it++) {
        double mid = 0.5 * (lo + hi);
        if (sampling_phi(mid) < p)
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
    int ntol = Q->ntol, n = Q->d->n, status;
    long count = 1;
    for (int i = 0; i < ntol; i++)
        count *= K;
    double *x = malloc(4 * (size_t)K * sizeof *x), *val = malloc((size_t)count * n * sizeof *val);
    double *wt = malloc((size_t)count * sizeof *wt), *xi = malloc(((size_t)ntol + 1) * sizeof *xi);
    int *idx = calloc((size_t)ntol + 1, sizeof *idx);
    status = x && val && wt && xi && idx ? gauss_rule(1, K, x, x + K) : SPT_ENOMEM;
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
        }
        for (int i = 0; i < ntol && ++idx[i] == K; i++) /* next multi-index */
            idx[i] = 0;
    }
    if (!status)
        moments(n, count, val, wt, mean, std);
    free(x);
    free(val);
    free(wt);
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
    /* db/dz of the map in sampling_apply */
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
        if (!isfinite(step) || fabs(z + step) > 2 * Z_MAX)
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
    return fabs(g) <= 1e-6 * fabs(dg) ? 0 : 1; /* within 1e-6 of the root in z */
}

/* Split rule for one variable with a cusp at zc: on each side, |z - zc| <= 1 by
 * z = zc ± u² (Gauss-Legendre in u), the rest of [-9, 9] by Gauss-Legendre in z on
 * panels no wider than 2, where the integrand is smooth but the density is not flat. */
static int split(quad *Q, int K, double zc, double *mean, double *std)
{
    int n = Q->d->n, status, panels[2];
    double near[2], far_lo[2], far_len[2];
    long count = 0;
    for (int side = 0; side < 2; side++) {
        double span = side ? Z_MAX - zc : zc + Z_MAX;
        near[side] = fmin(1.0, span);
        far_len[side] = span - near[side];
        far_lo[side] = side ? zc + near[side] : -Z_MAX;
        panels[side] = (int)ceil(far_len[side] / 2.0);
        count += (long)K * (1 + panels[side]);
    }
    double *x = malloc(2 * (size_t)K * sizeof *x), *val = malloc((size_t)count * n * sizeof *val);
    double *wt = malloc((size_t)count * sizeof *wt);
    status = x && val && wt ? gauss_rule(0, K, x, x + K) : SPT_ENOMEM;
    long c = 0;
    for (int side = 0; side < 2 && !status; side++) {
        double sgn = side ? 1 : -1, umax = sqrt(near[side]);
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
                if (!(status = solve_at(Q, &z, &Q->stable)))
                    memcpy(&val[(size_t)n * c], Q->d->omega, (size_t)n * sizeof *val);
            }
        }
    }
    if (!status)
        moments(n, count, val, wt, mean, std);
    free(x);
    free(val);
    free(wt);
    return status;
}

static int quadrature_run(const spt_data *nom, int ntol, const spt_tolerance *tol,
                          const double *R, int nodes, double *mean, double *std,
                          int *converged, long *solves)
{
    int n = nom->n;
    int independent = 1;
    for (int i = 0; R && i < ntol * ntol; i++)
        independent &= R[i] == (i % (ntol + 1) == 0);
    quad Q = {.nom = nom, .ntol = ntol, .tol = tol, .independent = independent};
    spt_solve_default_options(&Q.stable);
    Q.stable.check_steady = Q.stable.gyro = 0;
    Q.plain = Q.stable;
    Q.plain.stable_branch = 0;
    Q.d = spt_data_create(nom->m);
    double *F = malloc((size_t)ntol * ntol * sizeof *F);
    double *scratch = malloc(((size_t)ntol + 4 * (size_t)n + (size_t)n * ntol) * sizeof *scratch);
    int status = Q.d && F && scratch ? SPT_OK : SPT_ENOMEM;
    int ok = 1;
    if (!status)
        status = sampling_factor(ntol, R, F);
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
        status = spt_first_order_stats(Q.d, ntol, tol, R, dlam, NULL, NULL, lstd, pc, NULL);
    free(params);
    if (status)
        goto done;
    int cusp = -1;
    for (int j = 0; j < n; j++)
        if (pc[j] > 1e-15 && (cusp < 0 || pc[j] > pc[cusp]))
            cusp = j;

    double zc = 0;
    int found = cusp >= 0 && ntol == 1 ? critical_value(&Q, cusp, &zc) : -1;
    if (found == 0 && fabs(zc) < Z_MAX) {
        status = split(&Q, nodes, zc, mean, std);
    } else {
        status = tensor_rule(&Q, nodes, mean, std);
        if (!status && cusp >= 0) {
            /* a cusp the rule cannot absorb: trust it only if it has converged */
            double worst = 0;
            int worst_j = 0;
            if (!(status = tensor_rule(&Q, 2 * nodes - 1, m2, s2)))
                for (int j = 0; j < n; j++) {
                    double ds = fabs(s2[j] - std[j]) / fmax(fabs(s2[j]), 1e-300);
                    double dm = fabs(m2[j] - mean[j]) / fmax(fabs(m2[j]), 1e-300);
                    if (ds > 1e-6 || dm > 1e-6)
                        ok = 0;
                    if (fmax(ds, dm) > worst)
                        worst = fmax(ds, dm), worst_j = j;
                }
            /* say why the rule was not split, and by how much it missed */
            if (!status && !ok && ntol == 1)
                data_fail((spt_data *)nom, SPT_OK,
                          "the quadrature has not converged: %d and %d nodes disagree by %.2g "
                          "(relative) in mode %d; first order gives mode %d a chance of %.2g "
                          "to cross 0 within the tolerance on '%s', but no critical value "
                          "was found there to split the rule at (is the tolerance too wide "
                          "for a smooth response?)",
                          nodes, 2 * nodes - 1, worst, worst_j + 1, cusp + 1, pc[cusp],
                          nom->m->param_names[tol[0].param]);
            else if (!status && !ok)
                data_fail((spt_data *)nom, SPT_OK,
                          "the quadrature has not converged: %d and %d nodes disagree by %.2g "
                          "(relative) in mode %d; mode %d has a first-order chance of %.2g "
                          "to cross 0 within the %d tolerances, and with several the rule "
                          "cannot be split at a critical speed",
                          nodes, 2 * nodes - 1, worst, worst_j + 1, cusp + 1, pc[cusp], ntol);
        }
    }
done:
    if (converged)
        *converged = status == SPT_OK && ok;
    if (solves)
        *solves = Q.solves;
    /* out of memory leaves no message of its own: say it, not the last one there */
    if (status == SPT_ENOMEM)
        data_fail((spt_data *)nom, status, "quadrature: out of memory");
    else if (status && Q.d && nom != Q.d)
        data_fail((spt_data *)nom, status, "quadrature: %s", spt_data_error(Q.d));
    spt_data_free(Q.d);
    free(F);
    free(scratch);
    return status;
}

int spt_quadrature(const spt_data *nom, int ntol, const spt_tolerance *tol, const double *R,
                   int nodes, double *mean, double *std, int *converged, long *solves)
{
    if (!nom || ntol < 1 || !tol || nodes < 1 || nodes > 200 || !mean || !std)
        return SPT_EINVAL;
    int status = statistics_check(nom, ntol, tol, R);
    if (status)
        return status;
    /* A zero tolerance is no variable: leave it out, or one exact parameter would
     * cost a dimension of the tensor product and the split rule. */
    spt_tolerance *act = malloc((size_t)ntol * sizeof *act);
    double *Ra = malloc((size_t)ntol * ntol * sizeof *Ra);
    int *keep = malloc((size_t)ntol * sizeof *keep), na = 0;
    status = act && Ra && keep ? SPT_OK
                               : data_fail((spt_data *)nom, SPT_ENOMEM, "quadrature: out of memory");
    for (int i = 0; i < ntol && !status; i++)
        if (spt_tolerance_sigma(nom, &tol[i]) > 0)
            keep[na] = i, act[na++] = tol[i];
    for (int a = 0; a < na && R; a++)
        for (int b = 0; b < na; b++)
            Ra[a + na * b] = R[keep[a] + ntol * keep[b]];
    if (!status && na == 0) {
        for (int j = 0; j < nom->n; j++)
            mean[j] = nom->omega[j], std[j] = 0;
        if (converged)
            *converged = 1;
        if (solves)
            *solves = 0;
    } else if (!status) {
        /* the tensor product grows as nodes^ntol (and (2 nodes - 1)^ntol to check it) */
        double count = pow(2.0 * nodes - 1, na);
        if (na > 1 && count > QUAD_MAX_SOLVES)
            status = data_fail((spt_data *)nom, SPT_EINVAL,
                               "quadrature: %d tolerances with %d nodes would need up to %.3g "
                               "solves per speed (more than %g); use fewer nodes or Monte "
                               "Carlo",
                               na, nodes, count, (double)QUAD_MAX_SOLVES);
        else
            status = quadrature_run(nom, na, act, R ? Ra : NULL, nodes, mean, std, converged,
                                    solves);
    }
    free(act);
    free(Ra);
    free(keep);
    return status;
}
