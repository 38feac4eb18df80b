/* The workspace: allocation, parameter values, coordinates, error record. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "src/core/data_internal.h"

int data_fail(spt_data *d, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->err, sizeof d->err, fmt, ap);
    va_end(ap);
    return status;
}

const char *spt_data_error(const spt_data *d)
{
    return d ? d->err : "no workspace";
}

/* Allocation of the three parameter sets of one type. */
#define ALLOC_PARAMS(P, m)                                                                   \
    ((P).tape = calloc((size_t)(m)->nnodes, sizeof *(P).tape),                               \
     (P).geom = calloc((size_t)(m)->nbody + 1, sizeof *(P).geom),                           \
     (P).tape && (P).geom)

double spt_workspace_bytes(const spt_model *m)
{
    if (!m || !m->finalized)
        return 0;
    /* in double: the estimate of an absurd model must not wrap around */
    double n = m->nfree, nc = m->ncoord, nb = m->nbody + 1.0;
    double per_node = sizeof(double) + 2 * sizeof(ad_dual) + sizeof(ad_hdual);
    double per_body = sizeof(geom_real) + 2 * sizeof(geom_dual) + sizeof(geom_hdual) +
                      sizeof(frame_real) + sizeof(frame_dual) + sizeof(frame_hdual);
    double per_coord = 4 * (sizeof(double) + sizeof(ad_dual) + sizeof(ad_hdual));
    double per_param = sizeof(double) + sizeof(ad_dual) + sizeof(ad_hdual);
    /* K, M, C, A, B, phi, small: n x n each; about 80 n-vectors with LAPACK's work */
    return 7 * n * n * sizeof(double) + 80 * n * sizeof(double) + m->nnodes * per_node +
           nb * per_body + nc * per_coord + m->nparam * per_param + sizeof(spt_data);
}

spt_data *spt_data_create(const spt_model *m)
{
    if (!m || !m->finalized)
        return NULL;
    /* refused before allocating: an hour of page faults is no answer either */
    if (spt_workspace_bytes(m) > (double)SPT_MAX_WORKSPACE)
        return NULL;
    spt_data *d = calloc(1, sizeof *d);
    if (!d)
        return NULL;
    int n = m->nfree, nc = m->ncoord, nb = m->nbody + 1;
    size_t nn = (size_t)n * (size_t)n;
    d->m = m;
    d->n = n;
    d->nc = nc;
    int ok = ALLOC_PARAMS(d->pr, m) && ALLOC_PARAMS(d->pd, m) &&
             ALLOC_PARAMS(d->pd_seed, m) && ALLOC_PARAMS(d->ph_seed, m);
    d->param = malloc((size_t)m->nparam * sizeof *d->param);
    d->param_d = malloc((size_t)m->nparam * sizeof *d->param_d);
    d->param_h = malloc((size_t)m->nparam * sizeof *d->param_h);
    d->q = calloc(2 * (size_t)n, sizeof *d->q);
    d->fr_r = calloc((size_t)nb, sizeof *d->fr_r);
    d->fr_d = calloc((size_t)nb, sizeof *d->fr_d);
    d->fr_h = calloc((size_t)nb, sizeof *d->fr_h);
    d->q_r = calloc(4 * (size_t)nc, sizeof *d->q_r);
    d->q_d = calloc(4 * (size_t)nc, sizeof *d->q_d);
    d->q_h = calloc(4 * (size_t)nc, sizeof *d->q_h);
    d->F = calloc((size_t)n, sizeof *d->F);
    d->K = calloc(nn, sizeof *d->K);
    d->M = calloc(nn, sizeof *d->M);
    d->C = calloc(nn, sizeof *d->C);
    d->A = calloc(nn, sizeof *d->A);
    d->B = calloc(nn, sizeof *d->B);
    d->phi = calloc(nn, sizeof *d->phi);
    d->small = calloc(nn, sizeof *d->small);
    d->lambda = calloc((size_t)n, sizeof *d->lambda);
    d->omega = calloc((size_t)n, sizeof *d->omega);
    d->vec1 = calloc((size_t)n, sizeof *d->vec1);
    d->vec2 = calloc((size_t)n, sizeof *d->vec2);
    d->vec3 = calloc((size_t)n, sizeof *d->vec3);
    d->ipiv = calloc((size_t)n, sizeof *d->ipiv);
    d->pres_value = calloc((size_t)m->npres + 1, sizeof *d->pres_value);
    if (!ok || !d->param || !d->param_d || !d->param_h || !d->q || !d->fr_r || !d->fr_d ||
        !d->fr_h || !d->q_r || !d->q_d || !d->q_h || !d->F || !d->K || !d->M || !d->C ||
        !d->A || !d->B || !d->phi || !d->small || !d->lambda || !d->omega || !d->vec1 ||
        !d->vec2 || !d->vec3 || !d->ipiv || !d->pres_value)
        goto fail;
    /* full-coordinate vectors: q, q̇, q̈, τ in one block per type */
    d->q_lin = d->q + n;
    d->qd_r = d->q_r + nc, d->qdd_r = d->q_r + 2 * nc, d->tau_r = d->q_r + 3 * nc;
    d->qd_d = d->q_d + nc, d->qdd_d = d->q_d + 2 * nc, d->tau_d = d->q_d + 3 * nc;
    d->qd_h = d->q_h + nc, d->qdd_h = d->q_h + 2 * nc, d->tau_h = d->q_h + 3 * nc;

    /* LAPACK workspace: the larger of dsygv's and dsyev's optimum, asked once. */
    double opt = 0;
    int lw = 3 * n;
    if (LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'U', n, d->A, n, d->B, n, d->lambda,
                           &opt, -1) == 0 &&
        opt > lw)
        lw = (int)opt;
    if (LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'V', 'U', n, d->A, n, d->lambda, &opt, -1) ==
            0 &&
        opt > lw)
        lw = (int)opt;
    d->lwork = lw;
    d->work = malloc((size_t)lw * sizeof *d->work);
    if (!d->work)
        goto fail;

    memcpy(d->param, m->param_nominal, (size_t)m->nparam * sizeof *d->param);
    spt_reset_q(d);
    return d;
fail:
    spt_data_free(d);
    return NULL;
}

#define FREE_PARAMS(P) (free((P).tape), free((P).geom))

void spt_data_free(spt_data *d)
{
    if (!d)
        return;
    FREE_PARAMS(d->pr);
    FREE_PARAMS(d->pd);
    FREE_PARAMS(d->pd_seed);
    FREE_PARAMS(d->ph_seed);
    void *blocks[] = {d->param, d->param_d, d->param_h, d->q, d->fr_r, d->fr_d, d->fr_h,
                      d->q_r, d->q_d, d->q_h, d->F, d->K, d->M, d->C, d->A, d->B,
                      d->phi, d->small, d->lambda, d->omega, d->vec1, d->vec2, d->vec3,
                      d->ipiv, d->work, d->pres_value};
    for (size_t i = 0; i < sizeof blocks / sizeof *blocks; i++)
        free(blocks[i]);
    free(d);
}

const spt_model *spt_data_model(const spt_data *d)
{
    return d ? d->m : NULL;
}

int spt_set_param(spt_data *d, int index, double value)
{
    if (!d)
        return SPT_EINVAL;
    if (index < 0 || index >= d->m->nparam)
        return data_fail(d, SPT_EINVAL, "parameter index %d out of range", index);
    if (!isfinite(value))
        return data_fail(d, SPT_EINVAL, "parameter '%s': value is not finite",
                         d->m->param_names[index]);
    d->param[index] = value;
    d->linearized = 0;
    return SPT_OK;
}

int spt_set_param_by_name(spt_data *d, const char *name, double value)
{
    if (!d || !name)
        return SPT_EINVAL;
    int index = spt_param_index(d->m, name);
    if (index < 0)
        return data_fail(d, SPT_ENAME, "unknown parameter '%s'", name);
    return spt_set_param(d, index, value);
}

int spt_set_omega(spt_data *d, double omega)
{
    return spt_set_param(d, 0, omega);
}

double spt_get_param(const spt_data *d, int index)
{
    return d && index >= 0 && index < d->m->nparam ? d->param[index] : 0;
}

int spt_data_copy_state(spt_data *dst, const spt_data *src)
{
    if (!dst || !src || dst->m != src->m)
        return SPT_EINVAL;
    memcpy(dst->param, src->param, (size_t)src->m->nparam * sizeof *dst->param);
    memcpy(dst->q, src->q, (size_t)src->n * sizeof *dst->q);
    dst->linearized = 0;
    return SPT_OK;
}

double *spt_q(spt_data *d)
{
    if (!d)
        return NULL;
    return d->q; /* a write is noticed: the linearization keeps its own copy of q */
}

void spt_reset_q(spt_data *d)
{
    if (!d)
        return;
    const spt_model *m = d->m;
    /* the initial values at the nominal parameters and this Omega: one pass over the
     * tape for all joints (pr.tape is scratch until the next data_prepare) */
    double *param = malloc((size_t)m->nparam * sizeof *param);
    int whole = param != NULL;
    if (whole) {
        memcpy(param, m->param_nominal, (size_t)m->nparam * sizeof *param);
        param[0] = d->param[0];
        mech_tape_real(m, param, d->pr.tape);
        free(param);
    }
    for (int i = 0; i < d->n; i++) {
        double v = 0;
        const spt_joint *j = &m->bodies[m->free_body[i]].joint;
        if (whole)
            v = d->pr.tape[j->initial];
        else if (spt_expr_value(m, j->initial, d->param[0], &v) != SPT_OK)
            v = 0;
        d->q[i] = isfinite(v) ? v : 0;
    }
    d->linearized = 0;
}

int spt_iterations(const spt_data *d) { return d ? d->iterations : 0; }
const double *spt_mass_matrix(const spt_data *d) { return d ? d->M : NULL; }
const double *spt_stiffness_matrix(const spt_data *d) { return d ? d->K : NULL; }
const double *spt_gyro_matrix(const spt_data *d) { return d ? d->C : NULL; }
const double *spt_lambda(const spt_data *d) { return d ? d->lambda : NULL; }
const double *spt_omega_n(const spt_data *d) { return d ? d->omega : NULL; }
const double *spt_modes(const spt_data *d) { return d ? d->phi : NULL; }
int spt_n_unstable(const spt_data *d) { return d ? d->n_unstable : 0; }
double spt_gyro_norm(const spt_data *d) { return d ? d->gyro_norm : 0; }
double spt_gyro_ratio(const spt_data *d) { return d ? d->gyro_ratio : 0; }
