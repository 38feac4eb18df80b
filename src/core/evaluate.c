/* The evaluation layer: parameter-dependent values, and the residual F, K̂ = ∂F/∂q_R,
 * M̂ and Ĉ = ∂F/∂q̇_R from passes of the generic inverse dynamics (paper Eqs. 10, 14,
 * 15; DESIGN Sec. 2-3).  One column of a matrix costs one pass. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "src/core/data_internal.h"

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
            return data_fail(d, SPT_EDOMAIN,
                             "body '%s': its mass properties or joint values overflow (every "
                             "expression is finite, their products are not): a value too "
                             "large, such as a length of 1e308?",
                             m->bodies[b].name);
    }
    return SPT_OK;
}

int data_prepare(spt_data *d)
{
    const spt_model *m = d->m;
    mech_tape_real(m, d->param, d->pr.tape);
    if (model_nonfinite(m, d->pr.tape)) {
        /* which value is the element's, which parameters made it so is the user's call:
         * give both */
        char values[256];
        size_t used = 0;
        for (int i = 0; i < m->nparam && used < sizeof values - 1; i++) {
            int w = snprintf(values + used, sizeof values - used, "%s%s = %g", i ? ", " : "",
                             m->param_names[i], d->param[i]);
            used += w > 0 ? (size_t)w : 0;
        }
        return data_fail(d, SPT_EDOMAIN, "%s, at %s", spt_model_error(m), values);
    }
    mech_geometry_real(m, &d->pr);
    int status = geometry_finite(d);
    if (status)
        return status;
    for (int i = 0; i < m->nparam; i++) {
        d->param_d[i] = dual_const(d->param[i]);
        d->param_h[i] = hdual_const(d->param[i]);
    }
    mech_tape_dual(m, d->param_d, d->pd.tape);
    mech_geometry_dual(m, &d->pd);
    return SPT_OK;
}

void data_seed_dual(spt_data *d, int p)
{
    d->param_d[p] = dual_seed(d->param[p], 1.0);
    mech_tape_dual(d->m, d->param_d, d->pd_seed.tape);
    mech_geometry_dual(d->m, &d->pd_seed);
    d->param_d[p] = dual_const(d->param[p]);
}

void data_seed_hdual(spt_data *d, int p)
{
    d->param_h[p] = hdual_seed(d->param[p], 0.0, 1.0, 0.0);
    mech_tape_hdual(d->m, d->param_h, d->ph_seed.tape);
    mech_geometry_hdual(d->m, &d->ph_seed);
    d->param_h[p] = hdual_const(d->param[p]);
}

/* One loader per number type: free coordinates from q, prescribed ones at 0 moving at
 * their speed, every other rate and acceleration 0. */
#define DEFINE_LOAD(SUFFIX, CONST, PARAMS, QV, QDV, QDDV)                             \
    void data_load_##SUFFIX(spt_data *d, const PARAMS *p, const double *q)                  \
    {                                                                                        \
        const spt_model *m = d->m;                                                           \
        for (int b = 1; b <= m->nbody; b++) {                                                \
            const body_info *bi = &m->bodies[b];                                             \
            int c = bi->coord;                                                               \
            if (c < 0)                                                                       \
                continue;                                                                    \
            d->QV[c] = CONST(bi->free_index >= 0 ? q[bi->free_index]                        \
                                                  : d->pres_value[bi->pres_index]);          \
            d->QDV[c] = bi->pres_index >= 0 ? p->geom[b].speed : CONST(0.0);                \
            d->QDDV[c] = CONST(0.0);                                                         \
        }                                                                                    \
    }

DEFINE_LOAD(real, real_const, params_real, q_r, qd_r, qdd_r)
DEFINE_LOAD(dual, dual_const, params_dual, q_d, qd_d, qdd_d)
DEFINE_LOAD(hdual, hdual_const, params_hdual, q_h, qd_h, qdd_h)

void eval_residual(spt_data *d, const double *q, double *F)
{
    const spt_model *m = d->m;
    data_load_real(d, &d->pr, q);
    mech_inverse_real(m, &d->pr, d->q_r, d->qd_r, d->qdd_r, 0, d->fr_r, d->tau_r);
    for (int i = 0; i < d->n; i++)
        F[i] = d->tau_r[coord_of_free(m, i)];
}

double eval_potential(spt_data *d, const double *q)
{
    data_load_real(d, &d->pr, q);
    return mech_potential_real(d->m, &d->pr, d->q_r, d->qd_r, d->fr_r);
}

void eval_stiffness(spt_data *d, const double *q, double *F, double *K)
{
    const spt_model *m = d->m;
    int n = d->n;
    for (int k = 0; k < n; k++) {
        data_load_dual(d, &d->pd, q);
        d->q_d[coord_of_free(m, k)].d = 1.0;
        mech_inverse_dual(m, &d->pd, d->q_d, d->qd_d, d->qdd_d, 0, d->fr_d, d->tau_d);
        for (int i = 0; i < n; i++) {
            ad_dual t = d->tau_d[coord_of_free(m, i)];
            K[i + n * k] = t.d;
            if (k == 0 && F)
                F[i] = t.v;
        }
    }
}

void eval_mass(spt_data *d, const double *q, double *M)
{
    const spt_model *m = d->m;
    int n = d->n;
    data_load_real(d, &d->pr, q);
    /* M̂ e_k is the inverse dynamics at q̇ = 0 with no gravity, springs or loads. */
    for (int c = 0; c < d->nc; c++)
        d->qd_r[c] = 0.0;
    for (int k = 0; k < n; k++) {
        int ck = coord_of_free(m, k);
        d->qdd_r[ck] = 1.0;
        mech_inverse_real(m, &d->pr, d->q_r, d->qd_r, d->qdd_r, 1, d->fr_r, d->tau_r);
        d->qdd_r[ck] = 0.0;
        for (int i = 0; i < n; i++)
            M[i + n * k] = d->tau_r[coord_of_free(m, i)];
    }
}

void eval_gyro(spt_data *d, const double *q, double *C)
{
    const spt_model *m = d->m;
    int n = d->n;
    for (int k = 0; k < n; k++) {
        data_load_dual(d, &d->pd, q);
        d->qd_d[coord_of_free(m, k)].d = 1.0;
        mech_inverse_dual(m, &d->pd, d->q_d, d->qd_d, d->qdd_d, 0, d->fr_d, d->tau_d);
        for (int i = 0; i < n; i++)
            C[i + n * k] = d->tau_d[coord_of_free(m, i)].d;
    }
}

double eval_steady_defect(spt_data *d, const double *q, int *which)
{
    /* Turn each prescribed joint to a generic angle (not 0 or π, where a dependence even
     * in the angle has zero derivatives) and compare F there with F at 0, at q and at a
     * generic point near q (F can vanish at every shaft angle on a symmetric
     * configuration, the straight pendulum on a tilted shaft, while nearby it does
     * not).  Two residual evaluations per prescribed joint and point. */
    const spt_model *m = d->m;
    int n = d->n;
    double worst = 0, *F0 = d->vec3, *Ft = d->A, *qn = d->B;
    *which = -1;
    for (int i = 0; i < n; i++)
        qn[i] = q[i] + 1e-3 * (1 + 0.3 * i) * (1 + fabs(q[i]));
    for (int point = 0; point < 2; point++) {
        const double *x = point ? qn : q;
        eval_residual(d, x, F0);
        for (int k = 0; k < m->npres; k++) {
            d->pres_value[k] = 0.7309;
            eval_residual(d, x, Ft);
            d->pres_value[k] = 0.0;
            for (int i = 0; i < n; i++)
                if (fabs(Ft[i] - F0[i]) > worst)
                    worst = fabs(Ft[i] - F0[i]), *which = k;
        }
    }
    return worst;
}

double force_scale(const spt_data *d)
{
    /* Torques of the order of the stiffness and of the weight and centrifugal loads:
     * |K̂|max + |M̂|max (|g| + Ω²). */
    double kmax = 0, mmax = 0;
    for (int i = 0; i < d->n * d->n; i++) {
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
    mech_tape_real(m, d->param, d->pr.tape);
    int status = model_validate_tape(m, d->pr.tape);
    if (status)
        return data_fail(d, status, "%s", spt_model_error(m));
    mech_geometry_real(m, &d->pr);
    return geometry_finite(d);
}

int spt_residual(spt_data *d, const double *q, double *F)
{
    if (!d || !q || !F)
        return SPT_EINVAL;
    int status = data_prepare(d);
    if (status)
        return status;
    eval_residual(d, q, F);
    for (int i = 0; i < d->n; i++)
        if (!isfinite(F[i]))
            return data_fail(d, SPT_EDOMAIN, "the residual is not finite at this q");
    return SPT_OK;
}
