/* Branch continuation (DESIGN Sec. 2 and 6): an equilibrium followed along the speed Ω
 * without the stable-branch escape, and the pair of equilibria a sweep keeps.
 *
 * Predictor: the tangent of the branch from the implicit function theorem on
 * F(q*(Ω), Ω) = 0, dq* / dΩ = -K̂⁻¹ ∂F/∂Ω (spt_sensitivity with respect to Omega,
 * parameter 0), so a step lands O(ΔΩ²) from the branch.  Corrector: plain Newton
 * (spt_equilibrium with stable_branch = 0), which continues whatever branch it starts
 * near, unstable or not.  Step: doubled after a correction of at most fast_iter
 * iterations, halved after a failed one; a failure at min_step loses the branch.
 *
 * The sweep pair: the stable equilibrium (what the mechanism does) and the branch
 * continued from rest (where a part is past its own critical speed).  Below the first
 * critical speed they are the same point, so one continuation step serves both; where
 * the branch goes unstable they part, and each is continued on its own. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "src/solve/kkt.h"
#include "src/base/vector.h"

enum { PAIR_NEW, PAIR_SAME, PAIR_PARTED };

struct spt_branch {
    spt_data *w;           /* the branch's point, solved and linearized (when valid) */
    spt_branch_options o;
    int started;           /* a start was set */
    int valid;             /* w holds the branch at `omega`, linearized */
    int status;            /* of the last start or step */
    double omega;          /* the speed reached */
    double h;              /* the size of the next step, rad/s */
    int steps;             /* accepted by the last spt_branch_step_to */
    double *q0;            /* n: the branch at omega (trials overwrite w->q) */
    double *t;             /* n: dq* / dΩ there, when t_ok */
    double *q_prev;        /* n: the point before it, at omega_prev (for a secant) */
    double *pred;          /* n: the prediction of a trial */
    double omega_prev;
    int t_ok, have_prev;
    int pair;              /* the sweep pair: PAIR_NEW, PAIR_SAME, PAIR_PARTED */
};

void spt_branch_default_options(spt_branch_options *o)
{
    o->first_step = 0.5;
    o->max_step = INFINITY;
    o->min_step = 1e-6;
    o->fast_iter = 4;
    o->max_iter = 20;
    o->max_correction = 0.1;
    spt_solve_default_options(&o->solve);
}

spt_branch *spt_branch_create(const spt_model *m)
{
    spt_data *w = spt_data_create(m);
    if (!w)
        return NULL;
    spt_branch *b = calloc(1, sizeof *b);
    double *block = malloc(4 * ((size_t)w->n + 1) * sizeof *block);
    if (!b || !block) {
        free(b);
        free(block);
        spt_data_free(w);
        return NULL;
    }
    b->w = w;
    b->q0 = block, b->t = b->q0 + w->n + 1;
    b->q_prev = b->t + w->n + 1, b->pred = b->q_prev + w->n + 1;
    spt_branch_default_options(&b->o);
    b->h = b->o.first_step;
    b->status = spti_data_fail(w, SPT_EINVAL, "the branch has no start (spt_branch_set or "
                                              "spt_branch_set_rest)");
    return b;
}

void spt_branch_free(spt_branch *b)
{
    if (!b)
        return;
    free(b->q0);
    spt_data_free(b->w);
    free(b);
}

int spt_branch_set_options(spt_branch *b, const spt_branch_options *o)
{
    if (!b || !o)
        return SPT_EINVAL;
    if (!(o->min_step > 0) || !(o->first_step >= o->min_step) ||
        !(o->max_step >= o->min_step) || o->fast_iter < 1 || o->max_iter < 1 ||
        !(o->max_correction >= 0))
        return spti_data_fail(b->w, SPT_EINVAL,
                              "branch options: need 0 < min_step <= first_step, max_step; "
                              "fast_iter, max_iter >= 1; max_correction >= 0");
    b->o = *o;
    b->h = fmin(b->o.first_step, b->o.max_step);
    return SPT_OK;
}

/* The corrector's options: plain Newton; at the intermediate points of a step (not
 * the speed asked for) without Ĉ and the steady-state check, which only the answer
 * needs. */
static spt_solve_options corrector(const spt_branch *b, int last, int max_iter)
{
    spt_solve_options s = b->o.solve;
    s.stable_branch = 0;
    s.max_iter = max_iter;
    if (!last)
        s.gyro = s.check_steady = 0;
    return s;
}

/* Coordinate i is an angle the solver reports in [-π, π] (a revolute joint without a
 * spring, as equilibrium.c wraps): differences along the branch are taken modulo 2π. */
static double coord_diff(const spt_data *d, int i, double a, double b)
{
    const spt_model *m = d->m;
    int body = m->free_body[i];
    if (m->bodies[body].joint.type == SPT_REVOLUTE && d->pr.geom[body].stiffness == 0)
        return remainder(a - b, 2 * 3.14159265358979323846);
    return a - b;
}

/* A new start at w's parameters and speed, from w->q. */
static int start(spt_branch *b, const spt_solve_options *s)
{
    spt_data *w = b->w;
    b->pair = PAIR_NEW;
    b->steps = 0;
    b->t_ok = b->have_prev = 0;
    b->h = fmin(b->o.first_step, b->o.max_step);
    int status = spt_equilibrium(w, s);
    b->started = b->valid = status == SPT_OK;
    b->omega = w->param[0];
    if (status == SPT_OK)
        memcpy(b->q0, w->q, (size_t)w->n * sizeof *b->q0);
    return b->status = status;
}

int spt_branch_set_rest(spt_branch *b, const spt_data *like)
{
    if (!b)
        return SPT_EINVAL;
    spt_data *w = b->w;
    const spt_model *m = w->m;
    if (like && like->m != m)
        return b->status = spti_data_fail(w, SPT_EINVAL, "branch: a workspace of another model");
    memcpy(w->param, like ? like->param : m->param_nominal, (size_t)m->nparam * sizeof *w->param);
    w->param[0] = 0;
    spt_reset_q(w);
    spt_solve_options s = b->o.solve;
    s.stable_branch = 1;
    return start(b, &s);
}

int spt_branch_set(spt_branch *b, const spt_data *from)
{
    if (!b)
        return SPT_EINVAL;
    if (!from || from->m != b->w->m)
        return b->status = spti_data_fail(b->w, SPT_EINVAL,
                                          "branch: no workspace, or one of another model");
    spt_data_copy_state(b->w, from);
    spt_solve_options s = corrector(b, 1, b->o.solve.max_iter);
    return start(b, &s);
}

/* dq* / dΩ at the branch's point (w linearized there); the secant through the point
 * before where K̂ is singular along the load (a fold), 0 without one. */
static void tangent(spt_branch *b)
{
    spt_data *w = b->w;
    int n = w->n, omega = 0;
    if (spt_sensitivity(w, 1, &omega, b->t, NULL, NULL) != SPT_OK) {
        for (int i = 0; i < n; i++)
            b->t[i] = b->have_prev ? coord_diff(w, i, b->q0[i], b->q_prev[i]) /
                                         (b->omega - b->omega_prev)
                                   : 0;
    }
    b->t_ok = 1;
}

/* Is the model defined at the speed?  Checked before stepping, so that a speed where
 * an expression is not finite fails at once instead of after every halving.  On a
 * failure w's prepared values are restored; else they are the speed's, which the first
 * trial prepares anyway (the tangent at the branch's point is taken before). */
static int defined_at(spt_branch *b, double omega)
{
    spt_data *w = b->w;
    double keep = w->param[0];
    w->param[0] = omega;
    int status = spti_data_prepare(w);
    w->param[0] = keep;
    if (status)
        spti_data_prepare(w);
    return status;
}

/* One trial: predict at W, correct, judge.  *iters: the corrector's iterations. */
static int trial(spt_branch *b, double W, int last, int *iters)
{
    spt_data *w = b->w;
    int n = w->n;
    double dW = W - b->omega;
    for (int i = 0; i < n; i++)
        b->pred[i] = b->q0[i] + dW * b->t[i];
    memcpy(w->q, b->pred, (size_t)n * sizeof *w->q);
    spt_set_omega(w, W);
    spt_solve_options s = corrector(b, last, b->o.max_iter);
    int status = spt_equilibrium(w, &s);
    *iters = w->iterations;
    if (status)
        return status;
    double moved = 0;
    for (int i = 0; i < n; i++)
        moved = fmax(moved, fabs(coord_diff(w, i, w->q[i], b->pred[i])));
    if (moved > b->o.max_correction * (1 + spti_max_abs(b->pred, n)) && *iters > b->o.fast_iter)
        return spti_data_fail(w, SPT_ENOCONV, "the correction (%g) went far from the "
                                              "prediction: maybe another branch", moved);
    return SPT_OK;
}

/* The trial at W was accepted: it is the branch's new point. */
static void accept(spt_branch *b, double W)
{
    int n = b->w->n;
    memcpy(b->q_prev, b->q0, (size_t)n * sizeof *b->q_prev);
    memcpy(b->q0, b->w->q, (size_t)n * sizeof *b->q0);
    b->omega_prev = b->omega;
    b->omega = W;
    b->have_prev = 1;
    b->t_ok = 0;
    b->steps++;
}

/* No step of min_step succeeded: back to the last point (solved again, so that the
 * workspace holds it), and say where the branch was lost. */
static int lost(spt_branch *b, double target, int status)
{
    spt_data *w = b->w;
    char why[SPT_ERROR_TEXT];
    memcpy(why, w->error.text, sizeof why);
    memcpy(w->q, b->q0, (size_t)w->n * sizeof *w->q);
    spt_set_omega(w, b->omega);
    spt_solve_options s = corrector(b, 1, b->o.solve.max_iter);
    b->valid = spt_equilibrium(w, &s) == SPT_OK;
    b->h = fmin(b->o.first_step, b->o.max_step);
    return b->status = spti_data_fail(w, status, "the branch is lost at Omega = %.17g on the way to "
                                      "%.17g (no step of %g rad/s succeeds: %.300s)",
                                      b->omega, target, b->o.min_step, why);
}

int spt_branch_step_to(spt_branch *b, double omega)
{
    if (!b)
        return SPT_EINVAL;
    spt_data *w = b->w;
    b->steps = 0;
    if (!isfinite(omega))
        return b->status = spti_data_fail(w, SPT_EINVAL, "branch: the speed is not finite");
    if (!b->started)
        return b->status = spti_data_fail(w, SPT_EINVAL, "the branch has no start "
                                          "(spt_branch_set or spt_branch_set_rest)");
    if (omega == b->omega && b->valid)
        return b->status = SPT_OK;
    /* the tangent with the branch's own prepared values, before defined_at leaves the
     * speed's */
    if (!b->t_ok)
        tangent(b);
    int status = defined_at(b, omega);
    if (status)
        return b->status = status;
    double dir = omega > b->omega ? 1 : -1;
    while (omega != b->omega || !b->valid) {
        if (!b->t_ok)
            tangent(b);
        int last = fabs(omega - b->omega) <= b->h, iters = 0;
        double W = last ? omega : b->omega + dir * b->h;
        b->valid = 0;
        status = trial(b, W, last, &iters);
        if (status == SPT_OK) {
            accept(b, W);
            b->valid = last;
            if (iters <= b->o.fast_iter)
                b->h = fmin(2 * b->h, b->o.max_step);
            continue;
        }
        b->h *= 0.5;
        if (b->h < b->o.min_step)
            return lost(b, omega, status);
    }
    return b->status = SPT_OK;
}

const spt_data *spt_branch_data(const spt_branch *b) { return b ? b->w : NULL; }
double spt_branch_omega(const spt_branch *b) { return b ? b->omega : NAN; }
const double *spt_branch_q(const spt_branch *b) { return b ? b->w->q : NULL; }
const double *spt_branch_lambda(const spt_branch *b) { return b ? b->w->lambda : NULL; }
int spt_branch_status(const spt_branch *b) { return b ? b->status : SPT_EINVAL; }
int spt_branch_steps(const spt_branch *b) { return b ? b->steps : 0; }
const char *spt_branch_error(const spt_branch *b) { return b ? spt_data_error(b->w) : "no branch"; }
int spt_branch_parted(const spt_branch *b) { return b && b->pair == PAIR_PARTED; }

int spt_branch_sensitivity(spt_branch *b, int nvar, const int *params, double *dq,
                           double *dlambda, double *domega)
{
    return b ? spt_sensitivity(b->w, nvar, params, dq, dlambda, domega) : SPT_EINVAL;
}

/* stable := the branch's solved point, linearization included (one solve for both). */
static void copy_solution(spt_data *dst, const spt_data *src)
{
    size_t n = (size_t)src->n, nn = n * n, dbl = sizeof(double);
    memcpy(dst->param, src->param, (size_t)src->m->nparam * dbl);
    memcpy(dst->q, src->q, n * dbl);
    memcpy(dst->q_lin, src->q_lin, n * dbl);
    memcpy(dst->F, src->F, n * dbl);
    memcpy(dst->lambda, src->lambda, n * dbl);
    memcpy(dst->omega, src->omega, n * dbl);
    memcpy(dst->K, src->K, nn * dbl);
    memcpy(dst->M, src->M, nn * dbl);
    memcpy(dst->C, src->C, nn * dbl);
    memcpy(dst->phi, src->phi, nn * dbl);
    dst->n_unstable = src->n_unstable;
    dst->gyro_norm = src->gyro_norm;
    dst->gyro_ratio = src->gyro_ratio;
    dst->iterations = src->iterations;
    spti_kkt_copy(dst, src);
    /* the parameter-dependent values the sensitivities evaluate with (defined: src's) */
    spti_data_prepare(dst);
    dst->linearized = src->linearized;
    /* a new linearization: dst's full modes, cluster splits and past sensitivities are no
     * longer its own */
    dst->linearization++;
    dst->full.solved = 0;
    dst->sens.splits_known = 0;
}

/* The two coincide (the test of a sweep's first point). */
static int same_point(const spt_data *a, const spt_data *b)
{
    for (int i = 0; i < a->n; i++)
        if (!(fabs(a->q[i] - b->q[i]) <= 1e-9 * (1 + fabs(a->q[i]))))
            return 0;
    return 1;
}

/* The parameter values but Omega agree: the branch belongs to the same part. */
static int same_part(const spt_data *a, const spt_data *b)
{
    return memcmp(a->param + 1, b->param + 1, (size_t)(a->m->nparam - 1) * sizeof *a->param) == 0;
}

int spt_branch_sweep_point(spt_branch *b, spt_data *stable, double omega)
{
    if (!b || !stable)
        return SPT_EINVAL;
    if (stable->m != b->w->m)
        return spti_data_fail(stable, SPT_EINVAL, "sweep point: a workspace of another model");
    if (b->started && !same_part(stable, b->w))
        return spti_data_fail(stable, SPT_EINVAL, "sweep point: the parameter values differ from "
                              "the branch's (start it again: spt_branch_set_rest)");
    int status = spt_set_omega(stable, omega);
    if (status)
        return status;
    spt_solve_options s = b->o.solve;
    s.stable_branch = 1;
    if (b->pair == PAIR_SAME) {
        if (spt_branch_step_to(b, omega) == SPT_OK && b->w->n_unstable == 0) {
            copy_solution(stable, b->w);
            return SPT_OK;
        }
        /* the branch has gone unstable (or is lost): the two part here */
        b->pair = PAIR_PARTED;
        return spt_equilibrium(stable, &s);
    }
    status = spt_equilibrium(stable, &s);
    if (b->pair == PAIR_NEW && !b->started)
        spt_branch_set_rest(b, stable);
    if (b->started)
        spt_branch_step_to(b, omega);
    if (b->pair == PAIR_NEW)
        b->pair = status == SPT_OK && b->status == SPT_OK && same_point(stable, b->w)
                      ? PAIR_SAME
                      : PAIR_PARTED;
    return status;
}
