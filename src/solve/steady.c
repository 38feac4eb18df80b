/* The steady-state test (DESIGN Sec. 2): a constant spin has an equilibrium and natural
 * frequencies only if nothing the linearization sees depends on the angle of the
 * prescribed joints.  F depends on it when the spin axis is not parallel to gravity;
 * M̂, K̂ or Ĉ alone depend on it for an asymmetric disk spinning in a gimbal, whose
 * linearized system is periodic in time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "src/solve/kkt.h"

/* A generic angle (not 0 or π, where a dependence even in the angle has zero
 * derivatives). */
#define TURNED 0.7309

int spti_steady_ws_alloc(spti_steady_ws *w, int n)
{
    size_t nn = (size_t)n * (size_t)n;
    w->F0 = calloc(6 * (size_t)n + 2 * nn + 1, sizeof *w->F0);
    if (!w->F0)
        return -1;
    w->F_turned = w->F0 + n, w->q_near = w->F0 + 2 * n;
    w->v = w->F0 + 3 * n, w->Xv0 = w->F0 + 4 * n, w->Xv_turned = w->F0 + 5 * n;
    w->X0 = w->F0 + 6 * n, w->X_turned = w->X0 + nn;
    /* a generic direction: no symmetry of a mechanism maps it onto a null vector */
    for (int i = 0; i < n; i++)
        w->v[i] = 1 + 0.37 * i + 0.011 * i * i;
    return 0;
}

void spti_steady_ws_free(spti_steady_ws *w)
{
    free(w->F0);
    memset(w, 0, sizeof *w);
}

static int is_slide(const spt_data *d, int i)
{
    return d->m->bodies[d->m->free_body[i]].joint.type == SPT_PRISMATIC;
}

/* SI units of entry (i, j) of F (j < 0), M̂, K̂ or Ĉ: row i a force or torque, column j
 * divided by an acceleration, a length or angle, or a rate. */
static const char *units(const spt_data *d, char what, int i, int j)
{
    int ri = is_slide(d, i), cj = j >= 0 && is_slide(d, j);
    static const char *const table[4][4] = {
        /* rows: torque, force; columns: revolute j, prismatic j */
        {"N m", "kg m^2", "N m/rad", "N m s/rad"},
        {"N", "kg m", "N/rad", "N s/rad"},
    };
    static const char *const slide_col[2][3] = {{"kg m", "N", "N s"}, {"kg", "N/m", "N s/m"}};
    int k = what == 'F' ? 0 : what == 'M' ? 1 : what == 'K' ? 2 : 3;
    if (k == 0 || !cj)
        return table[ri][k];
    return slide_col[ri][k - 1];
}

/* The largest change of F at x when prescribed joint k turns; *at: its row. */
static double residual_change(spt_data *d, const double *x, int k, int *at)
{
    double *F0 = d->steady.F0, *Ft = d->steady.F_turned, worst = -1;
    spti_eval_residual(d, x, F0);
    d->pres_value[k] = TURNED;
    spti_eval_residual(d, x, Ft);
    d->pres_value[k] = 0.0;
    for (int i = 0; i < d->n; i++)
        if (fabs(Ft[i] - F0[i]) > worst)
            worst = fabs(Ft[i] - F0[i]), *at = i;
    return worst;
}

/* Matrix X (M, K or C) at q with the prescribed joints at pres_value. */
static void matrix_at(spt_data *d, char what, const double *q, double *X)
{
    if (what == 'M')
        spti_eval_mass(d, q, X);
    else if (what == 'K')
        spti_eval_stiffness(d, q, NULL, X);
    else
        spti_eval_gyro(d, q, X);
}

static double max_abs(const double *v, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(v[i]));
    return m;
}

static int no_steady_state(spt_data *d, int k, char what, int i, int j, double defect,
                           double relative)
{
    const spt_model *m = d->m;
    const char *joint = m->bodies[m->pres_body[k]].joint.name;
    if (what == 'F')
        return spti_data_fail(d, SPT_ENOSTEADY,
                              "no steady state: the residual at joint '%s' changes by %g %s "
                              "as prescribed joint '%s' turns; a steady spin needs its axis "
                              "parallel to gravity (or no mass off the axis), and a slide at "
                              "constant speed never has one",
                              m->bodies[m->free_body[i]].joint.name, defect, units(d, 'F', i, -1),
                              joint);
    static const char *const name[] = {"mass", "stiffness", "gyroscopic"};
    return spti_data_fail(d, SPT_ENOSTEADY,
                          "no steady state: the %s matrix %s^ (entry '%s', '%s') changes by %g "
                          "%s (%.3g of its largest entry) as prescribed joint '%s' turns: "
                          "the linearized system is periodic in time (an inertia that turns "
                          "with the spin, such as an asymmetric disk in a gimbal), so it has "
                          "no natural frequencies in this sense",
                          name[what == 'M' ? 0 : what == 'K' ? 1 : 2], what == 'M' ? "M"
                                                                       : what == 'K' ? "K"
                                                                                     : "C",
                          m->bodies[m->free_body[i]].joint.name,
                          m->bodies[m->free_body[j]].joint.name, defect, units(d, what, i, j),
                          relative, joint);
}

/* Prescribed joint k turns the whole mechanism about a world axis parallel to gravity
 * (or without gravity): its ancestors are fixed joints.  Turning it then turns
 * everything the mechanism sees with it (joint springs, dampers and loads live in the
 * joints), so F, M̂, K̂ and Ĉ cannot depend on its angle and need no test: the usual
 * shaft at the root.  Reads the world axis of the last evaluation's frames. */
static int turns_the_world(const spt_data *d, int k)
{
    const spt_model *m = d->m;
    int b = m->pres_body[k];
    if (m->bodies[b].joint.type != SPT_REVOLUTE)
        return 0;
    for (int p = m->bodies[b].joint.parent; p != SPT_GROUND; p = m->bodies[p].joint.parent)
        if (m->bodies[p].joint.type != SPT_FIXED)
            return 0;
    const double *s = d->sr.fr[b].s, *g = d->pr.gravity;
    double c[3] = {s[1] * g[2] - s[2] * g[1], s[2] * g[0] - s[0] * g[2], s[0] * g[1] - s[1] * g[0]};
    double sn = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    double gn = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    double cn = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    return cn <= 1e-14 * sn * gn;
}

int spti_steady_check(spt_data *d, const double *q, double tol, double scale, int matrices)
{
    const spt_model *m = d->m;
    int n = d->n;
    size_t nn = (size_t)n * (size_t)n;
    /* the frames at q, for turns_the_world */
    spti_eval_residual(d, q, d->steady.F0);
    /* F at q and at a generic point near q: F can vanish at every shaft angle on a
     * symmetric configuration (the straight pendulum on a tilted shaft) while nearby
     * it does not */
    double *qn = d->steady.q_near;
    for (int i = 0; i < n; i++)
        qn[i] = q[i] + 1e-3 * (1 + 0.3 * i) * (1 + fabs(q[i]));
    double worst = 0;
    int wk = -1, wi = 0;
    unsigned char skip[64] = {0}; /* the first 64 prescribed joints; the rest are tested */
    for (int k = 0; k < m->npres && k < 64; k++)
        skip[k] = (unsigned char)turns_the_world(d, k);
    for (int point = 0; point < 2; point++)
        for (int k = 0; k < m->npres; k++) {
            if (k < 64 && skip[k])
                continue;
            int at = 0;
            double c = residual_change(d, point ? qn : q, k, &at);
            if (c > worst)
                worst = c, wk = k, wi = at;
        }
    if (worst > tol * scale)
        return no_steady_state(d, wk, 'F', wi, -1, worst, 0);
    if (!matrices)
        return SPT_OK;
    /* M̂, K̂, Ĉ at q, each against its own scale: the largest entry, for K̂ at least the
     * force scale (K̂ vanishes at a critical speed, round-off does not), for Ĉ at least
     * the gyroscopic scale √(|K̂| |M̂|) + Ω |M̂|.  One pass each along a generic
     * direction v finds a change (X(θ) - X(0)) v ≠ 0; only then are the matrices formed,
     * to name the entry. */
    double kmax = max_abs(d->K, nn), mmax = max_abs(d->M, nn);
    double cscale = sqrt(kmax * mmax) + fabs(d->param[0]) * mmax;
    const char kinds[] = {'M', 'K', 'C'};
    const double *v = d->steady.v;
    double vmax = max_abs(v, (size_t)n), *x0 = d->steady.Xv0, *xt = d->steady.Xv_turned;
    int tested = 0;
    for (int k = 0; k < m->npres; k++)
        tested += k >= 64 || !skip[k];
    for (int c = 0; c < 3 && tested; c++) {
        double xscale = kinds[c] == 'M' ? mmax : kinds[c] == 'K' ? fmax(kmax, scale) : cscale;
        spti_eval_times(d, kinds[c], q, v, x0);
        if (kinds[c] == 'C')
            xscale = fmax(xscale, max_abs(x0, (size_t)n) / vmax);
        for (int k = 0; k < m->npres; k++) {
            if (k < 64 && skip[k])
                continue;
            d->pres_value[k] = TURNED;
            spti_eval_times(d, kinds[c], q, v, xt);
            d->pres_value[k] = 0.0;
            double change = 0;
            for (int i = 0; i < n; i++)
                change = fmax(change, fabs(xt[i] - x0[i]));
            if (change <= tol * xscale * vmax)
                continue;
            /* which entry, and by how much */
            double *X0 = d->steady.X0, *Xt = d->steady.X_turned, big = 0;
            matrix_at(d, kinds[c], q, X0);
            d->pres_value[k] = TURNED;
            matrix_at(d, kinds[c], q, Xt);
            d->pres_value[k] = 0.0;
            int bi = 0, bj = 0;
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    double e = fabs(Xt[i + n * j] - X0[i + n * j]);
                    if (e > big)
                        big = e, bi = i, bj = j;
                }
            return no_steady_state(d, k, kinds[c], bi, bj, big, big / xscale);
        }
    }
    return SPT_OK;
}

int spt_steady_state(spt_data *d)
{
    if (!d)
        return SPT_EINVAL;
    int status = spti_data_prepare(d);
    if (status)
        return status;
    d->linearized = 0;
    spti_eval_stiffness(d, d->q, NULL, d->K);
    spti_eval_mass(d, d->q, d->M);
    double qmax = 0;
    for (int i = 0; i < d->n; i++)
        qmax = fmax(qmax, fabs(d->q[i]));
    /* the scale of the start of a solve: forces grow with the configuration */
    double scale = spti_force_scale(d) * (1 + qmax);
    status = spti_steady_check(d, d->q, d->opts.steady_tol, scale, 1);
    if (!status && d->kkt.m) /* and the loops must not open as the shaft turns */
        status = spti_kkt_steady(d, d->q, d->opts.steady_tol, scale);
    return status;
}
