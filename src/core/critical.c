/* Critical speeds (DESIGN Sec. 6): where a mode goes unstable, λ_j(Ω) = 0, and where a
 * mode resonates with an engine order K, ω_j(Ω) = K Ω.  Both are roots of
 *   g(Ω) = λ_j(Ω) - K² Ω²   (K = 0: instability)
 * bracketed on a sweep and refined by a safeguarded Newton on Ω, whose derivative
 * dg/dΩ = dλ_j/dΩ - 2 K² Ω is the total AD sensitivity with respect to Omega
 * (parameter 0).  The implicit function theorem on g(Ω_c(b), b) = 0 gives the scatter:
 *   dΩ_c/db = -(dλ_j/db) / (dg/dΩ). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/core/sampling.h"

void spt_critical_default_options(spt_critical_options *o)
{
    o->steps = 200;
    o->speed_tol = 1e-12;
    o->max_iter = 50;
}

/* What one search needs: the solve options of its branch and scratch. */
typedef struct {
    spt_data *d;
    spt_solve_options solve;
    const spt_critical_options *opts;
    double *dlam;      /* n x max(1, ntol): sensitivities */
    double *q_lo;      /* n: the state at the low end of the bracket (owns the block) */
    double *q_prev, *lam_prev, *q_now, *lam_now; /* n each */
    int *params;       /* ntol */
    int ntol;
    const spt_tolerance *tol;
    spt_critical *out;
    int max_out, count;
    int stop_status;      /* the first solver failure, which ended a branch */
    double stop_omega;
    char stop_msg[SPT_MSG_LEN];
} search;

/* g and dg/dΩ of mode j for order K at speed W, solving from qstart.  dg is NaN where
 * the derivative is not defined (dq* / dΩ at a singular K̂ that the load pushes along). */
static int event_value(search *s, int j, double K, double W, const double *qstart, double *g,
                       double *dg)
{
    spt_data *d = s->d;
    memcpy(d->q, qstart, (size_t)d->n * sizeof *d->q);
    spt_set_omega(d, W);
    int omega = 0;
    int status = spt_equilibrium(d, &s->solve);
    if (status)
        return status;
    *g = d->lambda[j] - K * K * W * W;
    *dg = spt_sensitivity(d, 1, &omega, NULL, s->dlam, NULL) == SPT_OK
              ? s->dlam[j] - 2 * K * K * W
              : NAN;
    return SPT_OK;
}

/* The scatter of a critical speed W of mode j: dΩ_c/db = -(dλ_j/db)/(dg/dΩ).  NaN where
 * it is not defined: a repeated eigenvalue (the sorted eigenvalues have a kink) or a
 * derivative that does not exist. */
static double critical_std(search *s, int j, double dg)
{
    spt_data *d = s->d;
    if (s->ntol == 0)
        return 0;
    if (!isfinite(dg) || dg == 0 || spt_mode_repeated(d, j + 1) ||
        spt_sensitivity(d, s->ntol, s->params, NULL, s->dlam, NULL) != SPT_OK)
        return NAN;
    double var = 0;
    for (int i = 0; i < s->ntol; i++) {
        double sd = -s->dlam[j + (size_t)d->n * i] / dg * spt_tolerance_sigma(d, &s->tol[i]);
        var += sd * sd;
    }
    return sqrt(var);
}

/* Refine a root of g in [lo, hi] (g_lo, g_hi of opposite signs) and record it. */
static int refine(search *s, spt_critical_kind kind, int j, double K, double lo, double g_lo,
                  double hi, double g_hi)
{
    spt_data *d = s->d;
    const double tol = s->opts->speed_tol;
    double W = lo - g_lo * (hi - lo) / (g_hi - g_lo), g = 0, dg = NAN;
    double W_ok = lo; /* the last speed solved: where the event is reported from */
    int converged = 0;
    for (int it = 0; it < s->opts->max_iter && !converged; it++) {
        double next;
        if (event_value(s, j, K, W, s->q_lo, &g, &dg) != SPT_OK) {
            /* No equilibrium at W (the branch runs away there, like a slider whose
             * spring the centrifugal force overcomes): approach from below. */
            hi = W;
            next = 0.5 * (lo + W);
        } else {
            W_ok = W;
            if ((g < 0) == (g_lo < 0))
                lo = W, g_lo = g;
            else
                hi = W, g_hi = g;
            /* Newton, or the secant of the bracket where dg/dΩ is not defined;
             * bisection when the step would leave the bracket */
            next = isfinite(dg) && dg != 0 ? W - g / dg : lo - g_lo * (hi - lo) / (g_hi - g_lo);
            if (!(next > lo && next < hi))
                next = 0.5 * (lo + hi);
        }
        converged = fabs(next - W) <= tol || hi - lo <= tol;
        W = next;
    }
    if (event_value(s, j, K, W, s->q_lo, &g, &dg) != SPT_OK) {
        W = W_ok;
        if (event_value(s, j, K, W, s->q_lo, &g, &dg) != SPT_OK)
            return data_fail(d, SPT_ENOCONV, "no equilibrium near the critical speed %g", W);
    }
    double std = critical_std(s, j, dg);
    if (!isfinite(std) && !spt_mode_repeated(d, j + 1)) {
        /* the derivatives may be undefined at the root itself and not just beside it,
         * on the same branch */
        double Wb = W - 1e-7 * (1 + fabs(W));
        if (event_value(s, j, K, Wb, s->q_lo, &g, &dg) == SPT_OK)
            std = critical_std(s, j, dg);
    }
    if (s->count < s->max_out)
        s->out[s->count] = (spt_critical){.kind = kind, .mode = j + 1, .order = K,
                                          .omega = W, .std = std};
    s->count++;
    return SPT_OK;
}

/* One sweep from a to b on a branch; orders NULL: instabilities (g = λ_j). */
static int sweep(search *s, double a, double b, int norder, const double *orders)
{
    spt_data *d = s->d;
    size_t bytes = (size_t)d->n * sizeof(double);
    int n = d->n, steps = s->opts->steps > 0 ? s->opts->steps : 1;
    int nk = orders ? norder : 1, status;
    spt_solve_options stable = s->solve;
    stable.stable_branch = 1;
    spt_set_omega(d, a);
    /* each branch starts on the stable equilibrium at the lowest speed */
    if ((status = spt_equilibrium(d, &stable))) {
        char why[SPT_MSG_LEN];
        snprintf(why, sizeof why, "%s", d->err);
        return data_fail(d, status, "the search could not start: no equilibrium at the low "
                         "end of the range, Omega = %g (%s)", a, why);
    }
    double W_prev = a;
    memcpy(s->lam_prev, d->lambda, bytes);
    memcpy(s->q_prev, d->q, bytes);
    for (int k = 1; k <= steps; k++) {
        double W = a + (b - a) * k / steps;
        spt_set_omega(d, W);
        if ((status = spt_equilibrium(d, &s->solve))) {
            /* the branch is lost (e.g. it runs away to infinity): what was found before
             * stands, the search of this branch ends here */
            if (!s->stop_status || W < s->stop_omega) {
                s->stop_status = status, s->stop_omega = W;
                snprintf(s->stop_msg, sizeof s->stop_msg, "%s", d->err);
            }
            return SPT_OK;
        }
        /* keep this point: refining overwrites the workspace */
        memcpy(s->lam_now, d->lambda, bytes);
        memcpy(s->q_now, d->q, bytes);
        for (int j = 0; j < n; j++)
            for (int ik = 0; ik < nk; ik++) {
                double K = orders ? orders[ik] : 0;
                double g0 = s->lam_prev[j] - K * K * W_prev * W_prev;
                double g1 = s->lam_now[j] - K * K * W * W;
                int crosses;
                if (orders) /* a real frequency meets the order line, either way */
                    crosses = s->lam_prev[j] >= 0 && s->lam_now[j] >= 0 && (g0 > 0) != (g1 > 0);
                else        /* a stable mode becomes unstable */
                    crosses = g0 > 0 && g1 <= 0;
                if (!crosses)
                    continue;
                memcpy(s->q_lo, s->q_prev, bytes);
                status = refine(s, orders ? SPT_CRIT_RESONANCE : SPT_CRIT_INSTABILITY, j, K,
                                W_prev, g0, W, g1);
                if (status)
                    return status;
            }
        memcpy(s->lam_prev, s->lam_now, bytes);
        memcpy(s->q_prev, s->q_now, bytes);
        memcpy(d->q, s->q_now, bytes);
        W_prev = W;
    }
    return SPT_OK;
}

static int by_speed(const void *a, const void *b)
{
    double x = ((const spt_critical *)a)->omega, y = ((const spt_critical *)b)->omega;
    return (x > y) - (x < y);
}

int spt_critical_speeds(spt_data *d, double a, double b, int norder, const double *orders,
                        int ntol, const spt_tolerance *tol, const spt_critical_options *opts,
                        spt_critical *out, int max_out, int *nout)
{
    if (!d || !nout || !(a < b) || !isfinite(a) || !isfinite(b) || norder < 0 ||
        (norder > 0 && !orders) || max_out < 0 || (max_out > 0 && !out) ||
        (opts && (opts->steps < 1 || opts->max_iter < 1 || !(opts->speed_tol > 0))))
        return d ? data_fail(d, SPT_EINVAL, "critical speeds: bad arguments (need a < b, "
                                            "steps and max_iter >= 1, speed_tol > 0)")
                 : SPT_EINVAL;
    for (int k = 0; k < norder; k++)
        if (!(orders[k] > 0) || !isfinite(orders[k]))
            return data_fail(d, SPT_EINVAL, "critical speeds: engine orders must be > 0");
    int status = statistics_check(d, ntol, tol, NULL);
    if (status)
        return status;
    spt_critical_options defaults;
    spt_critical_default_options(&defaults);
    search s = {.d = d, .opts = opts ? opts : &defaults, .ntol = ntol, .tol = tol,
                .out = out, .max_out = max_out};
    spt_solve_default_options(&s.solve);
    int n = d->n;
    size_t cols = (size_t)(ntol > 1 ? ntol : 1);
    s.dlam = malloc((size_t)n * cols * sizeof *s.dlam);
    s.q_lo = malloc(5 * (size_t)n * sizeof *s.q_lo);
    s.params = malloc(cols * sizeof *s.params);
    if (!s.dlam || !s.q_lo || !s.params) {
        status = data_fail(d, SPT_ENOMEM, "out of memory");
        goto done;
    }
    s.q_prev = s.q_lo + n, s.lam_prev = s.q_lo + 2 * n;
    s.q_now = s.q_lo + 3 * n, s.lam_now = s.q_lo + 4 * n;
    for (int i = 0; i < ntol; i++)
        s.params[i] = tol[i].param;

    /* Instabilities on the branch continued from Ω = a: past a pitchfork the stable
     * solver would leave it, and λ would touch 0 without crossing. */
    s.solve.stable_branch = 0;
    status = sweep(&s, a, b, 0, NULL);
    /* resonances on what the mechanism does: the stable equilibrium */
    s.solve.stable_branch = 1;
    if (!status && norder > 0)
        status = sweep(&s, a, b, norder, orders);
    qsort(out, (size_t)(s.count < max_out ? s.count : max_out), sizeof *out, by_speed);
    *nout = s.count;
    if (!status && s.stop_status)
        status = data_fail(d, s.stop_status,
                           "the search stopped at Omega = %g, where the solver failed (%s); "
                           "the critical speeds below it are complete",
                           s.stop_omega, s.stop_msg);
done:
    free(s.dlam);
    free(s.q_lo);
    free(s.params);
    return status;
}
