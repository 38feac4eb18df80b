/* The evaluation layer: parameter-dependent values, and the residual F, K̂ = ∂F/∂q_R
 * and Ĉ = ∂F/∂q̇_R from passes of the generic inverse dynamics (paper Eqs. 10, 14, 15;
 * DESIGN Sec. 2-3), up to four columns of a matrix per pass (vector duals); M̂ from the
 * composite rigid bodies. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/solve/data.h"

static int coord_of_free(const spt_model *m, int i)
{
    return m->bodies[m->free_body[i]].coord;
}

/* Every expression can be finite and their products not (a rod of length 1e308 has an
 * infinite inertia): name the body, rather than let a mass matrix of inf and NaN be
 * taken for one that is not positive definite. */
static int geometry_finite(spt_data *d)
{
    const spt_model *m = d->m;
    for (int b = 1; b <= m->nbody; b++) {
        const geom_real *g = &d->pr.geom[b];
        double sum = g->mass + g->stiffness + g->rest + g->damping + g->force + g->speed;
        for (int k = 0; k < 3; k++)
            sum += g->at[k] + g->axis[k] + g->moment[k];
        for (int k = 0; k < 9; k++)
            sum += g->place[k] + g->inertia[k];
        /* a sum of finite terms can overflow too; that is an overflow all the same */
        if (!isfinite(sum))
            return spti_data_fail(d, SPT_EDOMAIN,
                                  "body '%s': its mass properties or joint values overflow "
                                  "(every expression is finite, their products are not): a "
                                  "value too large, such as a length of 1e308?",
                                  m->bodies[b].name);
    }
    return SPT_OK;
}

int spti_data_prepare(spt_data *d)
{
    const spt_model *m = d->m;
    d->K_fresh = 0; /* new parameter values: no K̂ of the old ones is reused */
    spti_tape_real(m, m->nnodes, d->param, d->pr.tape);
    spt_error e;
    if (spti_model_nonfinite(m, d->pr.tape, &e)) {
        /* which value is the element's, which parameters made it so is the user's call:
         * give both */
        char values[256];
        size_t used = 0;
        for (int i = 0; i < m->nparam && used < sizeof values - 1; i++) {
            int w = snprintf(values + used, sizeof values - used, "%s%s = %g", i ? ", " : "",
                             m->param_names[i], d->param[i]);
            used += w > 0 ? (size_t)w : 0;
        }
        return spti_error_set(&d->error, SPT_EDOMAIN, e.line, e.column, "%s, at %s", e.text,
                              values);
    }
    spti_mech_geometry_real(m, &d->pr);
    int status = geometry_finite(d);
    if (status)
        return status;
    for (int i = 0; i < m->nparam; i++) {
        d->param_d[i] = dual_const(d->param[i]);
        d->param_h[i] = hdual_const(d->param[i]);
        d->param_hv[i] = hdualv_const(d->param[i]);
    }
    /* the constant duals of the passes along q: the double values, converted, for the
     * widths n's columns take (spti_column_width: fours, then the rest in one pass) */
    int n = d->n;
    spti_mech_params_from_real_dual(m, &d->pr, &d->pd);
    if (n % 4 == 2)
        spti_mech_params_from_real_dual2(m, &d->pr, &d->pd2);
    if (n >= 3)
        spti_mech_params_from_real_dual4(m, &d->pr, &d->pd4);
    return SPT_OK;
}

void spti_data_seed_dual(spt_data *d, int p)
{
    d->param_d[p] = dual_seed(d->param[p], 1.0);
    spti_tape_dual(d->m, d->m->nnodes, d->param_d, d->pd_seed.tape);
    spti_mech_geometry_dual(d->m, &d->pd_seed);
    d->param_d[p] = dual_const(d->param[p]);
}

void spti_data_seed_hdual(spt_data *d, int p)
{
    d->param_h[p] = hdual_seed(d->param[p], 0.0, 1.0, 0.0);
    spti_tape_hdual(d->m, d->m->nnodes, d->param_h, d->ph_seed.tape);
    spti_mech_geometry_hdual(d->m, &d->ph_seed);
    d->param_h[p] = hdual_const(d->param[p]);
}

void spti_data_seed_hdualv(spt_data *d, const int *lane_param)
{
    for (int k = 0; k < AD_HDUALV_W; k++)
        if (lane_param[k] >= 0)
            d->param_hv[lane_param[k]].e2[k] = 1.0;
    spti_tape_hdualv(d->m, d->m->nnodes, d->param_hv, d->phv_seed.tape);
    spti_mech_geometry_hdualv(d->m, &d->phv_seed);
    for (int k = 0; k < AD_HDUALV_W; k++)
        if (lane_param[k] >= 0)
            d->param_hv[lane_param[k]].e2[k] = 0.0;
}

void spti_lanes_pass(spt_data *d, int lanes, int v, int a)
{
    const spt_model *m = d->m;
    int n = d->n;
    state_hdualv *s = &d->shv;
    spti_mech_load_hdualv(m, &d->phv_seed, d->q, d->pres_value, s);
    for (int i = 0; i < n; i++) {
        int c = coord_of_free(m, i);
        for (int k = 0; k < lanes; k++) {
            size_t at = i + (size_t)n * k;
            s->q[c].e1[k] = d->lane_q[at];
            s->q[c].e2[k] = d->lane_e2[at];
            s->qd[c].e1[k] = v ? d->lane_v[at] : 0;
            s->qdd[c].e1[k] = a ? d->lane_a[at] : 0;
        }
    }
    spti_mech_inverse_hdualv(m, &d->phv_seed, s->q, s->qd, s->qdd, 0, s->fr, s->tau);
    for (int i = 0; i < n; i++) {
        ad_hdualv t = s->tau[coord_of_free(m, i)];
        for (int k = 0; k < lanes; k++)
            d->lane_out[i + (size_t)n * k] = t.e12[k];
    }
}

void spti_eval_residual(spt_data *d, const double *q, double *F)
{
    const spt_model *m = d->m;
    spti_mech_load_real(d->m, &d->pr, q, d->pres_value, &d->sr);
    spti_mech_inverse_real(m, &d->pr, d->sr.q, d->sr.qd, d->sr.qdd, 0, d->sr.fr, d->sr.tau);
    for (int i = 0; i < d->n; i++)
        F[i] = d->sr.tau[coord_of_free(m, i)];
}

double spti_eval_potential(spt_data *d, const double *q)
{
    spti_mech_load_real(d->m, &d->pr, q, d->pres_value, &d->sr);
    return spti_mech_potential_real(d->m, &d->pr, d->sr.q, d->sr.qd, d->sr.fr);
}

/* The passes for columns of K̂ and Ĉ, a width each (src/solve/columns_tpl.h). */
#define COL_SUFFIX dual
#define COL_LANE(x, l) (&(x).d)[l] /* l = 0 */
#define COL_PARAMS pd
#define COL_STATE sd
#include "src/solve/columns_tpl.h"
#undef COL_SUFFIX
#undef COL_LANE
#undef COL_PARAMS
#undef COL_STATE

#define COL_SUFFIX dual2
#define COL_LANE(x, l) (x).d[l]
#define COL_PARAMS pd2
#define COL_STATE sd2
#include "src/solve/columns_tpl.h"
#undef COL_SUFFIX
#undef COL_LANE
#undef COL_PARAMS
#undef COL_STATE

#define COL_SUFFIX dual4
#define COL_LANE(x, l) (x).d[l]
#define COL_PARAMS pd4
#define COL_STATE sd4
#include "src/solve/columns_tpl.h"
#undef COL_SUFFIX
#undef COL_LANE
#undef COL_PARAMS
#undef COL_STATE

/* The columns of a matrix go four a pass (ad_dual4), the last one, two or three in a pass
 * of a scalar dual, a pair (ad_dual2) or a four with a lane unused: a pass of W tangents
 * computes the primal once for W columns.  Per column (bench_spintol matrices, callgrind,
 * K̂ of the chain of 128): 229 k in a scalar dual pass, 149 k in pairs, 127 k four at a
 * time, 122 k sixteen at a time (a trial build): beyond four the lanes' own work
 * dominates; of the double pendulum (n = 2): 5.4 k, 3.5 k in one pair, 5.9 k in a
 * half-used four.  Every lane is bit for bit its scalar pass. */
int spti_column_width(int left)
{
    /* spti_data_prepare converts the parameters for the widths this rule gives */
    return left < 4 ? left : 4;
}

static void jacobian(spt_data *d, const double *q, int rate, double *F, double *X)
{
    for (int k0 = 0, w; k0 < d->n; k0 += w) {
        w = spti_column_width(d->n - k0);
        SPTI_BY_WIDTH(w, columns, d, q, rate, k0, w, k0 == 0 ? F : NULL, X);
    }
}

void spti_eval_stiffness(spt_data *d, const double *q, double *F, double *K)
{
    jacobian(d, q, 0, F, K);
}

void spti_eval_mass(spt_data *d, const double *q, double *M)
{
    /* one composite-rigid-body sweep, not n inverse-dynamics passes */
    spti_mech_load_real(d->m, &d->pr, q, d->pres_value, &d->sr);
    spti_mech_mass_matrix_real(d->m, &d->pr, d->sr.q, &d->sr, M);
}

void spti_eval_times(spt_data *d, char what, const double *q, const double *v, double *out)
{
    const spt_model *m = d->m;
    int n = d->n;
    if (what == 'M') {
        /* M̂ v: the inertial inverse dynamics at q̇ = 0, q̈ = v */
        spti_mech_load_real(m, &d->pr, q, d->pres_value, &d->sr);
        for (int c = 0; c < d->nc; c++)
            d->sr.qd[c] = 0.0;
        for (int k = 0; k < n; k++)
            d->sr.qdd[coord_of_free(m, k)] = v[k];
        spti_mech_inverse_real(m, &d->pr, d->sr.q, d->sr.qd, d->sr.qdd, 1, d->sr.fr, d->sr.tau);
        for (int i = 0; i < n; i++)
            out[i] = d->sr.tau[coord_of_free(m, i)];
        return;
    }
    /* K̂ v and Ĉ v: F seeded along v in q or in q̇ */
    spti_mech_load_dual(m, &d->pd, q, d->pres_value, &d->sd);
    for (int k = 0; k < n; k++) {
        int c = coord_of_free(m, k);
        if (what == 'K')
            d->sd.q[c].d = v[k];
        else
            d->sd.qd[c].d = v[k];
    }
    spti_mech_inverse_dual(m, &d->pd, d->sd.q, d->sd.qd, d->sd.qdd, 0, d->sd.fr, d->sd.tau);
    for (int i = 0; i < n; i++)
        out[i] = d->sd.tau[coord_of_free(m, i)].d;
}

void spti_eval_gyro(spt_data *d, const double *q, double *C)
{
    jacobian(d, q, 1, NULL, C);
}

double spti_force_scale(const spt_data *d)
{
    /* Torques of the order of the stiffness and of the weight and centrifugal loads:
     * |K̂|max + |M̂|max (|g| + Ω²). */
    double kmax = 0, mmax = 0;
    for (int i = 0; i < d->nd * d->nd; i++) {
        kmax = fmax(kmax, fabs(d->K[i]));
        mmax = fmax(mmax, fabs(d->M[i]));
    }
    const double *g = d->pr.gravity;
    double gn = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    double scale = kmax + mmax * (gn + d->param[0] * d->param[0]);
    return scale > 0 ? scale : 1.0;
}

int spt_validate(spt_data *d)
{
    if (!d)
        return SPT_EINVAL;
    const spt_model *m = d->m;
    spti_tape_real(m, m->nnodes, d->param, d->pr.tape);
    int status = spti_model_validate_tape(m, d->pr.tape, &d->error);
    if (status)
        return status;
    spti_mech_geometry_real(m, &d->pr);
    return geometry_finite(d);
}

int spt_residual(spt_data *d, const double *q, double *F)
{
    if (!d || !q || !F)
        return SPT_EINVAL;
    int status = spti_data_prepare(d);
    if (status)
        return status;
    spti_eval_residual(d, q, F);
    for (int i = 0; i < d->n; i++)
        if (!isfinite(F[i]))
            return spti_data_fail(d, SPT_EDOMAIN, "the residual is not finite at this q");
    return SPT_OK;
}
