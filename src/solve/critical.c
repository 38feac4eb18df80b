/* Critical speeds (DESIGN Sec. 6): where a mode goes unstable, λ_j(Ω) = 0, and where a
 * mode resonates with an engine order K, ω_j(Ω) = K Ω.  Both are roots of
 *   g(Ω) = λ_j(Ω) - K² Ω²   (K = 0: instability)
 * bracketed on a sweep and refined by a safeguarded Newton on Ω, whose derivative
 * dg/dΩ = dλ_j/dΩ - 2 K² Ω is the total AD sensitivity with respect to Omega
 * (parameter 0).  The implicit function theorem on g(Ω_c(b), b) = 0 gives the scatter:
 *   dΩ_c/db = -(dλ_j/db) / (dg/dΩ).
 * On the full problem (DESIGN Sec. 8) the resonances are the roots of
 *   g(Ω) = freq_j(Ω) - K Ω,   dg/dΩ = dfreq_j/dΩ - K,
 * with freq_j = Im s_j, and the flutter onsets those of g(Ω) = Re s_j(Ω) (dg/dΩ =
 * dgrowth_j/dΩ), both from spt_full_sensitivity; the instabilities stay those of λ_j
 * (det K̂ = 0: a real root through s = 0, divergence). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/solve/data.h"

void spt_critical_default_options(spt_critical_options *o)
{
    o->steps = 200;
    o->speed_tol = 1e-12;
    o->max_iter = 50;
    o->tuned_tol = 1e-9;
    o->problem = SPT_PROBLEM_UNDAMPED;
}

/* The quantity whose root an event is (see the top of the file). */
typedef enum {
    EV_LAMBDA, /* λ_j - K²Ω²: instabilities, and the undamped resonances */
    EV_FREQ,   /* freq_j - KΩ: the full problem's resonances and tuned modes */
    EV_GROWTH  /* Re s_j: flutter onsets */
} event_quantity;

/* What one search needs: the solve options of its branch and scratch. */
typedef struct {
    spt_data *d;
    int full;          /* the full problem: resonances on freq_j, flutter on Re s_j */
    spt_branch *branch; /* the branch continued from the lowest speed (instabilities) */
    spt_solve_options solve;
    const spt_critical_options *opts;
    double *dlam;      /* n x max(1, ntol): sensitivities */
    double *q_lo;      /* n: the state at the low end of the bracket (owns the block) */
    double *q_prev, *lam_prev, *q_now, *lam_now; /* n each */
    /* the full problem at the last two grid points: freq_j and Re s_j (growth_value) */
    double *f_prev, *f_now, *gr_prev, *gr_now; /* n each */
    double *dfreq, *dgrowth; /* n x max(1, ntol): the full problem's sensitivities */
    int *params;       /* ntol */
    int ntol;
    const spt_tolerance *tol;
    spt_critical *out;
    int max_out, count;
    int stop_status;      /* the first solver failure, which ended a branch */
    double lost_at;       /* where the continued branch lost its equilibrium (HUGE_VAL) */
    double unstable_at;   /* the lowest instability found on the branch (HUGE_VAL) */
    unsigned char *tuned; /* n x norder: mode j has ω_j = K Ω at every speed so far */
    double stop_omega;
    char stop_msg[SPT_MSG_LEN];
} search;

/* The growth rate of mode j as a root function: Re s_j, except that round-off (an
 * undamped gyroscopic root's Re s of ±1e-16 |s|: within a thousandth of the
 * classification's stability_tol · max(|s|, |Ω|)) counts as not growing (-DBL_MIN), so
 * that the sign tells a flutter onset and Newton finds Re s = 0 itself. */
static double growth_value(const spt_data *d, int j)
{
    double gr = spt_full_growth(d)[j], W = fabs(d->param[0]);
    double scale = fmax(hypot(gr, spt_full_freq(d)[j]), W);
    return fabs(gr) > 1e-3 * d->opts.stability_tol * scale ? gr : -DBL_MIN;
}

/* g and dg/dΩ of mode j for order K at speed W of quantity ev, solving from qstart.  dg
 * is NaN where the derivative is not defined (dq* / dΩ at a singular K̂ that the load
 * pushes along, a defective root). */
static int event_value(search *s, event_quantity ev, int j, double K, double W,
                       const double *qstart, double *g, double *dg)
{
    spt_data *d = s->d;
    memcpy(d->q, qstart, (size_t)d->n * sizeof *d->q);
    spt_set_omega(d, W);
    int omega = 0;
    int status = spt_equilibrium(d, &s->solve);
    if (status)
        return status;
    if (ev == EV_LAMBDA) {
        *g = d->lambda[j] - K * K * W * W;
        *dg = spt_sensitivity(d, 1, &omega, NULL, s->dlam, NULL) == SPT_OK
                  ? s->dlam[j] - 2 * K * K * W
                  : NAN;
        return SPT_OK;
    }
    if ((status = spt_full_modes(d)))
        return status;
    status = spt_full_sensitivity(d, 1, &omega, NULL, s->dgrowth, s->dfreq, NULL);
    int defined = status == SPT_OK || (status == SPT_EDEFECTIVE && !d->full.defective[j]);
    if (ev == EV_FREQ) {
        *g = spt_full_freq(d)[j] - K * W;
        *dg = defined ? s->dfreq[j] - K : NAN;
    } else {
        *g = growth_value(d, j);
        *dg = defined ? s->dgrowth[j] : NAN;
    }
    return SPT_OK;
}

/* Mode j's derivatives are a cluster's that splits: no first-order scatter. */
static int splits(const search *s, event_quantity ev, int j)
{
    return ev == EV_LAMBDA ? spt_mode_splits(s->d, j + 1) : spt_full_mode_splits(s->d, j + 1);
}

/* The derivatives of ev for mode j in the tolerances' parameters (into *out, column i
 * for tolerance i); 0 if they are not defined (a splitting cluster, a defective root, a
 * failed sensitivity). */
static int tolerance_derivatives(search *s, event_quantity ev, int j, const double **out)
{
    spt_data *d = s->d;
    if (ev == EV_LAMBDA) {
        *out = s->dlam;
        return spt_sensitivity(d, s->ntol, s->params, NULL, s->dlam, NULL) == SPT_OK &&
               !spt_mode_splits(d, j + 1);
    }
    int status = spt_full_sensitivity(d, s->ntol, s->params, NULL, s->dgrowth, s->dfreq, NULL);
    *out = ev == EV_FREQ ? s->dfreq : s->dgrowth;
    return (status == SPT_OK || (status == SPT_EDEFECTIVE && !d->full.defective[j])) &&
           !spt_full_mode_splits(d, j + 1);
}

/* The scatter of a critical speed W of mode j: dΩ_c/db = -(dg/db)/(dg/dΩ) (g: the
 * event's quantity, dλ_j/db for λ).  NaN where it is not defined: a repeated eigenvalue
 * (the sorted eigenvalues have a kink) or a derivative that does not exist. */
static double critical_std(search *s, event_quantity ev, int j, double dg)
{
    spt_data *d = s->d;
    const double *dgdb = NULL;
    if (s->ntol == 0)
        return 0;
    if (!isfinite(dg) || dg == 0 || !tolerance_derivatives(s, ev, j, &dgdb))
        return NAN;
    double var = 0;
    for (int i = 0; i < s->ntol; i++) {
        double sd = -dgdb[j + (size_t)d->nd * i] / dg * spti_tolerance_sigma(&s->tol[i], d->param[s->tol[i].param]);
        var += sd * sd;
    }
    return sqrt(var);
}

/* The quantity an event of this kind is the root of. */
static event_quantity quantity_of(const search *s, spt_critical_kind kind)
{
    if (kind == SPT_CRIT_FLUTTER)
        return EV_GROWTH;
    return kind != SPT_CRIT_INSTABILITY && s->full ? EV_FREQ : EV_LAMBDA;
}

/* Refine a root of g in [lo, hi] (g_lo, g_hi of opposite signs) and record it. */
static int refine(search *s, spt_critical_kind kind, int j, double K, double lo, double g_lo,
                  double hi, double g_hi)
{
    spt_data *d = s->d;
    const event_quantity ev = quantity_of(s, kind);
    const double tol = s->opts->speed_tol;
    double W = lo - g_lo * (hi - lo) / (g_hi - g_lo), g = 0, dg = NAN;
    double W_ok = lo; /* the last speed solved: where the event is reported from */
    const double g_first = g_lo, hi_first = hi;
    int hi_failed = 0; /* the upper end of the bracket is a speed without equilibrium */
    int converged = 0;
    for (int it = 0; it < s->opts->max_iter && !converged; it++) {
        double next;
        if (event_value(s, ev, j, K, W, s->q_lo, &g, &dg) != SPT_OK) {
            /* No equilibrium at W (the branch runs away there, like a slider whose
             * spring the centrifugal force overcomes): approach from below. */
            hi = W;
            hi_failed = 1;
            next = 0.5 * (lo + W);
        } else {
            W_ok = W;
            if ((g < 0) == (g_lo < 0))
                lo = W, g_lo = g;
            else
                hi = W, g_hi = g, hi_failed = 0;
            /* Newton, or the secant of the bracket where dg/dΩ is not defined;
             * bisection when the step would leave the bracket */
            next = isfinite(dg) && dg != 0 ? W - g / dg : lo - g_lo * (hi - lo) / (g_hi - g_lo);
            if (!(next > lo && next < hi))
                next = 0.5 * (lo + hi);
        }
        converged = fabs(next - W) <= tol || hi - lo <= tol;
        W = next;
    }
    if (event_value(s, ev, j, K, W, s->q_lo, &g, &dg) != SPT_OK) {
        W = W_ok;
        if (event_value(s, ev, j, K, W, s->q_lo, &g, &dg) != SPT_OK)
            return spti_data_fail(d, SPT_ENOCONV, "no equilibrium near the critical speed %g", W);
    }
    /* No equilibrium at the root itself (it runs to infinity there, and the solves fail
     * just below it): the root was approached from the solved side only, and the last
     * Newton step from there, which no solve could take, is the root. */
    double W_event = W;
    /* a flutter onset: Newton stops where round-off could hide the sign of Re s
     * (growth_value's band, 1e-12 |s| wide); one step on the raw Re s lands on 0 */
    if (ev == EV_GROWTH && isfinite(dg) && dg != 0) {
        double step = -spt_full_growth(d)[j] / dg;
        if (fabs(step) <= 1e-6 * (1 + fabs(W)))
            W_event = W + step;
    }
    if (hi_failed && (g > 0) == (g_first > 0)) {
        double newton = W - g / dg;
        if (isfinite(newton) && newton >= W && newton <= hi_first)
            W_event = newton;
    }
    double std = critical_std(s, ev, j, dg);
    if (!isfinite(std) && !splits(s, ev, j)) {
        /* the derivatives may be undefined at the root itself and not just beside it,
         * on the same branch */
        double Wb = W - 1e-7 * (1 + fabs(W));
        if (event_value(s, ev, j, K, Wb, s->q_lo, &g, &dg) == SPT_OK)
            std = critical_std(s, ev, j, dg);
    }
    if (kind == SPT_CRIT_INSTABILITY)
        s->unstable_at = fmin(s->unstable_at, W_event);
    if (s->count < s->max_out)
        s->out[s->count] = (spt_critical){.kind = kind, .mode = j + 1, .order = K,
                                          .omega = W_event, .std = std};
    s->count++;
    return SPT_OK;
}

/* The next point of a sweep at W: on the branch continued from the lowest speed (the
 * branch object's predictor and adaptive steps between the points of the bracketing
 * grid), or on the stable equilibrium from the last point.  *at: the solved point. */
static int step(search *s, int on_branch, double W, const spt_data **at)
{
    spt_data *d = s->d;
    if (on_branch) {
        *at = spt_branch_data(s->branch);
        return spt_branch_step_to(s->branch, W);
    }
    *at = d;
    spt_set_omega(d, W);
    return spt_equilibrium(d, &s->solve);
}

/* Mode j with order K at speed W (> 0, the solved point in s->lam_now): still tuned if
 * ω_j² = K²Ω² there to tuned_tol, relative; a mode that leaves the order line once is
 * not tuned.  Returns the flag. */
static int tuned_here(search *s, int j, int ik, double K, double W)
{
    unsigned char *t = &s->tuned[j + (size_t)s->d->n * ik];
    /* ω_j² (λ_j) against K²Ω²: on the full problem freq_j² */
    double lam = s->full ? s->f_now[j] * s->f_now[j] : s->lam_now[j], line = K * K * W * W;
    if (*t && !(fabs(lam - line) <= s->opts->tuned_tol * fmax(fabs(lam), line)))
        *t = 0;
    return *t;
}

/* A mode tuned to order K over the whole range: one event with the std of its order
 * n = ω_j/Ω from the tolerances (dn/db = (dλ_j/db) / (2 ω_j Ω); on the full problem
 * dn/db = (dfreq_j/db) / Ω), at the speed W. */
static int record_tuned(search *s, int j, double K, double W, const double *q)
{
    spt_data *d = s->d;
    event_quantity ev = quantity_of(s, SPT_CRIT_TUNED);
    double g, dg, var = 0;
    int status = event_value(s, ev, j, K, W, q, &g, &dg);
    if (status)
        return status;
    double lam = d->lambda[j], std = 0;
    const double *db = NULL;
    if (s->ntol > 0) {
        if (!tolerance_derivatives(s, ev, j, &db))
            std = NAN;
        for (int i = 0; i < s->ntol && isfinite(std); i++) {
            double dn = ev == EV_FREQ ? db[j + (size_t)d->nd * i] / W
                                      : db[j + (size_t)d->nd * i] / (2 * sqrt(lam) * W);
            double sd = dn * spti_tolerance_sigma(&s->tol[i], d->param[s->tol[i].param]);
            var += sd * sd;
        }
        if (isfinite(std))
            std = sqrt(var);
    }
    if (s->count < s->max_out)
        s->out[s->count] = (spt_critical){.kind = SPT_CRIT_TUNED, .mode = j + 1, .order = K,
                                          .omega = NAN, .std = std};
    s->count++;
    return SPT_OK;
}

/* The full problem at the stable equilibrium just solved in s->d: freq_j and the growth
 * rate as a root function (growth_value). */
static int full_snapshot(search *s, double *f, double *gr)
{
    spt_data *d = s->d;
    int status = spt_full_modes(d);
    if (status)
        return status;
    for (int j = 0; j < d->n; j++) {
        f[j] = spt_full_freq(d)[j];
        gr[j] = growth_value(d, j);
    }
    return SPT_OK;
}

/* One sweep from a to b: on_branch, instabilities (g = λ_j) on the branch continued
 * from a; else, on the stable equilibrium, resonances with the norder orders and, on
 * the full problem, flutter onsets. */
static int sweep(search *s, double a, double b, int on_branch, int norder, const double *orders)
{
    spt_data *d = s->d;
    size_t bytes = (size_t)d->n * sizeof(double);
    /* q has n values, the modes nm (fewer with closed loops) */
    int n = d->n, nm = d->nd, steps = s->opts->steps > 0 ? s->opts->steps : 1;
    int nk = on_branch ? 1 : norder, full = s->full && !on_branch, status;
    spt_solve_options stable = s->solve;
    stable.stable_branch = 1;
    spt_set_omega(d, a);
    /* each branch starts on the stable equilibrium at the lowest speed */
    if ((status = spt_equilibrium(d, &stable)) ||
        (full && (status = full_snapshot(s, s->f_prev, s->gr_prev)))) {
        char why[SPT_ERROR_TEXT];
        snprintf(why, sizeof why, "%s", spt_data_error(d));
        return spti_data_fail(d, status, "the search could not start: no equilibrium at the "
                              "low end of the range, Omega = %g (%s)", a, why);
    }
    if (on_branch && (status = spt_branch_set(s->branch, d)))
        return spti_data_fail(d, status, "%s", spt_branch_error(s->branch));
    const spt_data *at = on_branch ? spt_branch_data(s->branch) : d;
    double W_prev = a;
    int positive = a > 0;
    if (!on_branch)
        memset(s->tuned, 1, (size_t)n * (size_t)(nk > 0 ? nk : 1));
    memcpy(s->lam_prev, at->lambda, bytes);
    memcpy(s->q_prev, at->q, bytes);
    for (int k = 1; k <= steps; k++) {
        double W = a + (b - a) * k / steps;
        if ((status = step(s, on_branch, W, &at)) ||
            (full && (status = full_snapshot(s, s->f_now, s->gr_now)))) {
            /* The continued branch ends between the last grid point and this one.  A
             * branch of equilibria ends only where K̂ is singular (or at infinity), so
             * its lowest stiffness eigenvalue reaches 0 there: the loss of equilibrium
             * is the instability the search looks for (the clutch shoe at √(k/m) on a
             * grid point), bracketed from below like any other. */
            int jmin = 0;
            for (int j = 1; j < nm; j++)
                if (s->lam_prev[j] < s->lam_prev[jmin])
                    jmin = j;
            if (on_branch && status == SPT_ENOCONV && s->lam_prev[jmin] > 0) {
                memcpy(s->q_lo, s->q_prev, bytes);
                int before = s->count;
                if ((status = refine(s, SPT_CRIT_INSTABILITY, jmin, 0, W_prev, s->lam_prev[jmin],
                                     W, -s->lam_prev[jmin])))
                    return status;
                if (s->count > before) {
                    s->lost_at = fmin(s->lost_at, s->out[before < s->max_out ? before : 0].omega);
                    break;
                }
            }
            /* the branch is lost (e.g. it runs away to infinity): what was found before
             * stands, the search of this branch ends here; where the continued branch
             * lost its equilibrium, the stable one has none beyond either */
            if (W >= s->lost_at)
                break;
            /* a search for flutter alone (no orders): flutter is a property of the stable
             * equilibrium, and past a divergence where the stable solver finds none (a
             * slider the spin throws out) there is none to find: the divergence is the
             * event, and the search of this sweep ends there */
            if (!on_branch && nk == 0 && status == SPT_ENOCONV && W > s->unstable_at)
                break;
            if (!s->stop_status || W < s->stop_omega) {
                s->stop_status = status, s->stop_omega = W;
                snprintf(s->stop_msg, sizeof s->stop_msg, "%s",
                         on_branch ? spt_branch_error(s->branch) : spt_data_error(d));
            }
            break;
        }
        /* keep this point: refining overwrites the workspace */
        memcpy(s->lam_now, at->lambda, bytes);
        memcpy(s->q_now, at->q, bytes);
        for (int j = 0; j < nm; j++)
            for (int ik = 0; ik < nk; ik++) {
                double K = on_branch ? 0 : orders[ik];
                /* g: λ_j - K²Ω², or on the full problem freq_j - KΩ */
                double g0 = full ? s->f_prev[j] - K * W_prev
                                 : s->lam_prev[j] - K * K * W_prev * W_prev;
                double g1 = full ? s->f_now[j] - K * W : s->lam_now[j] - K * K * W * W;
                if (!on_branch && tuned_here(s, j, ik, K, W))
                    continue; /* so far ω_j = K Ω to round-off: no single crossing */
                if (g0 == 0 && W_prev == a)
                    continue; /* both 0 at the start (ω = K Ω = 0 at rest): no event */
                int crosses;
                if (full) /* a vibrating mode's frequency meets the order line */
                    crosses = s->f_prev[j] > 0 && s->f_now[j] > 0 && (g0 > 0) != (g1 > 0);
                else if (!on_branch) /* a real frequency meets the order line, either way */
                    crosses = s->lam_prev[j] >= 0 && s->lam_now[j] >= 0 && (g0 > 0) != (g1 > 0);
                else        /* a stable mode becomes unstable */
                    crosses = g0 > 0 && g1 <= 0;
                if (!crosses)
                    continue;
                memcpy(s->q_lo, s->q_prev, bytes);
                status = refine(s, on_branch ? SPT_CRIT_INSTABILITY : SPT_CRIT_RESONANCE, j, K,
                                W_prev, g0, W, g1);
                if (status)
                    return status;
            }
        /* flutter: a vibrating mode that did not grow at the last point grows here */
        for (int j = 0; full && j < n; j++) {
            if (!(s->gr_prev[j] < 0 && s->gr_now[j] > 0 && s->f_now[j] > 0))
                continue;
            memcpy(s->q_lo, s->q_prev, bytes);
            if ((status = refine(s, SPT_CRIT_FLUTTER, j, 0, W_prev, s->gr_prev[j], W,
                                 s->gr_now[j])))
                return status;
        }
        memcpy(s->lam_prev, s->lam_now, bytes);
        memcpy(s->q_prev, s->q_now, bytes);
        if (full) {
            memcpy(s->f_prev, s->f_now, bytes);
            memcpy(s->gr_prev, s->gr_now, bytes);
        }
        memcpy(d->q, s->q_now, bytes);
        W_prev = W;
        positive += W > 0;
    }
    /* tuned over the range (at two speeds at least): once, from the last point */
    for (int j = 0; !on_branch && positive >= 2 && j < nm; j++)
        for (int ik = 0; ik < nk; ik++)
            if (s->tuned[j + (size_t)n * ik] && (status = record_tuned(s, j, orders[ik], W_prev,
                                                                      s->q_prev)))
                return status;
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
        (opts && (opts->steps < 1 || opts->max_iter < 1 || !(opts->speed_tol > 0) ||
                  (opts->problem != SPT_PROBLEM_UNDAMPED && opts->problem != SPT_PROBLEM_FULL))))
        return d ? spti_data_fail(d, SPT_EINVAL, "critical speeds: bad arguments (need a < b, "
                                            "steps and max_iter >= 1, speed_tol > 0, a known "
                                            "problem)")
                 : SPT_EINVAL;
    for (int k = 0; k < norder; k++)
        if (!(orders[k] > 0) || !isfinite(orders[k]))
            return spti_data_fail(d, SPT_EINVAL, "critical speeds: engine orders must be > 0");
    spt_error e;
    int status = spti_tolerances_check(d->m, ntol, tol, NULL, &e);
    if (status)
        return spti_data_fail(d, status, "%s", e.text);
    spt_critical_options defaults;
    spt_critical_default_options(&defaults);
    search s = {.d = d, .opts = opts ? opts : &defaults, .ntol = ntol, .tol = tol,
                .out = out, .max_out = max_out, .lost_at = HUGE_VAL,
                .unstable_at = HUGE_VAL};
    s.full = s.opts->problem == SPT_PROBLEM_FULL;
    spt_solve_default_options(&s.solve);
    int n = d->n;
    size_t cols = (size_t)(ntol > 1 ? ntol : 1);
    s.dlam = malloc(3 * (size_t)n * cols * sizeof *s.dlam);
    s.q_lo = malloc(9 * (size_t)n * sizeof *s.q_lo);
    s.params = malloc(cols * sizeof *s.params);
    s.tuned = malloc((size_t)n * (size_t)(norder > 0 ? norder : 1));
    s.branch = spt_branch_create(d->m);
    if (!s.dlam || !s.q_lo || !s.params || !s.tuned || !s.branch) {
        status = spti_data_fail(d, SPT_ENOMEM, "out of memory");
        goto done;
    }
    s.q_prev = s.q_lo + n, s.lam_prev = s.q_lo + 2 * n;
    s.q_now = s.q_lo + 3 * n, s.lam_now = s.q_lo + 4 * n;
    s.f_prev = s.q_lo + 5 * n, s.f_now = s.q_lo + 6 * n, s.gr_prev = s.q_lo + 7 * n;
    s.gr_now = s.q_lo + 8 * n;
    s.dfreq = s.dlam + (size_t)n * cols, s.dgrowth = s.dfreq + (size_t)n * cols;
    for (int i = 0; i < ntol; i++)
        s.params[i] = tol[i].param;

    /* Instabilities on the branch continued from Ω = a: past a pitchfork the stable
     * solver would leave it, and λ would touch 0 without crossing. */
    s.solve.stable_branch = 0;
    status = sweep(&s, a, b, 1, 0, NULL);
    /* resonances (and, on the full problem, flutter) on what the mechanism does: the
     * stable equilibrium */
    s.solve.stable_branch = 1;
    if (!status && (norder > 0 || s.full))
        status = sweep(&s, a, b, 0, norder, orders);
    qsort(out, (size_t)(s.count < max_out ? s.count : max_out), sizeof *out, by_speed);
    *nout = s.count;
    if (!status && s.stop_status)
        status = spti_data_fail(d, s.stop_status,
                           "the search stopped at Omega = %g, where the solver failed (%s); "
                           "the critical speeds below it are complete",
                           s.stop_omega, s.stop_msg);
done:
    spt_branch_free(s.branch);
    free(s.dlam);
    free(s.q_lo);
    free(s.params);
    free(s.tuned);
    return status;
}
