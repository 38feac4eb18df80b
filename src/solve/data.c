/* The workspace: allocation, parameter values, coordinates, error record. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/solve/kkt.h"

int spti_data_fail(spt_data *d, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    spti_error_vset(&d->error, status, 0, 0, fmt, ap);
    va_end(ap);
    return status;
}

const char *spt_data_error(const spt_data *d)
{
    return d ? d->error.text : "no workspace";
}

const spt_error *spt_data_last_error(const spt_data *d)
{
    return d ? &d->error : NULL;
}

double spt_workspace_bytes(const spt_model *m)
{
    if (!m || !m->finalized)
        return 0;
    /* in double: the estimate of an absurd model must not wrap around */
    double n = m->nfree, nc = m->ncoord, nb = m->nbody + 1.0;
    /* the vector duals of K̂'s and Ĉ's passes (ad_dual2, ad_dual4) and the lanes of the
     * sensitivities' (ad_hdualv): parameters and scratch */
    double per_node = sizeof(double) + 2 * sizeof(ad_dual) + sizeof(ad_hdual) +
                      sizeof(ad_dual2) + sizeof(ad_dual4) + sizeof(ad_hdualv);
    double per_body = sizeof(geom_real) + 2 * sizeof(geom_dual) + sizeof(geom_hdual) +
                      sizeof(geom_dual2) + sizeof(geom_dual4) + sizeof(geom_hdualv) +
                      sizeof(frame_real) + sizeof(frame_dual) + sizeof(frame_hdual) +
                      sizeof(frame_dual2) + sizeof(frame_dual4) + sizeof(frame_hdualv) +
                      sizeof(composite_real) + sizeof(composite_dual) + sizeof(composite_hdual) +
                      sizeof(composite_dual2) + sizeof(composite_dual4) + sizeof(composite_hdualv);
    double per_coord = 4 * (sizeof(double) + sizeof(ad_dual) + sizeof(ad_hdual) +
                            sizeof(ad_dual2) + sizeof(ad_dual4) + sizeof(ad_hdualv) +
                            2 * AD_HDUALV_W * sizeof(double));
    /* the value, the seeds, the sensitivities' last dq* / db and dλ / db along it */
    double per_param = (1 + 2 * n) * sizeof(double) + sizeof(unsigned long) + sizeof(ad_dual) +
                       sizeof(ad_hdual) + sizeof(ad_hdualv);
    /* K, M, C, A, B, phi, small, the reduced K̂ of dsyevr: n x n each; about 80 n-vectors
     * with LAPACK's work; the full problem's (2n)^2 companion matrices and complex modes */
    return 8 * n * n * sizeof(double) + 80 * n * sizeof(double) +
           spti_full_ws_bytes(m->nfree) + m->nnodes * per_node +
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
    int n = m->nfree;
    size_t nn = (size_t)n * (size_t)n;
    d->m = m;
    d->n = n;
    d->nc = m->ncoord;
    spt_solve_default_options(&d->opts);
    int ok = spti_mech_params_alloc_real(m, &d->pr) == 0 &&
             spti_mech_params_alloc_dual(m, &d->pd) == 0 &&
             spti_mech_params_alloc_dual2(m, &d->pd2) == 0 &&
             spti_mech_params_alloc_dual4(m, &d->pd4) == 0 &&
             spti_mech_params_alloc_dual(m, &d->pd_seed) == 0 &&
             spti_mech_params_alloc_hdual(m, &d->ph_seed) == 0 &&
             spti_mech_params_alloc_hdualv(m, &d->phv_seed) == 0 &&
             spti_mech_state_alloc_real(m, &d->sr) == 0 &&
             spti_mech_state_alloc_dual(m, &d->sd) == 0 &&
             spti_mech_state_alloc_hdual(m, &d->sh) == 0 &&
             spti_mech_state_alloc_hdualv(m, &d->shv) == 0 &&
             spti_mech_state_alloc_dual2(m, &d->sd2) == 0 &&
             spti_mech_state_alloc_dual4(m, &d->sd4) == 0 &&
             spti_newton_ws_alloc(&d->newton, n) == 0 && spti_modes_ws_alloc(&d->modes, n) == 0 &&
             spti_sens_ws_alloc(&d->sens, n, m->nparam) == 0 && spti_steady_ws_alloc(&d->steady, n) == 0 &&
             spti_full_ws_alloc(&d->full, n) == 0 &&
             spti_kkt_ws_alloc(&d->kkt, n, m->ncon) == 0;
    d->param = malloc((size_t)m->nparam * sizeof *d->param);
    d->param_d = malloc((size_t)m->nparam * sizeof *d->param_d);
    d->param_h = malloc((size_t)m->nparam * sizeof *d->param_h);
    d->param_hv = malloc((size_t)m->nparam * sizeof *d->param_hv);
    d->lane_q = calloc(5 * (size_t)AD_HDUALV_W * (size_t)n + 1, sizeof *d->lane_q);
    d->q = calloc(2 * (size_t)n, sizeof *d->q);
    d->F = calloc((size_t)n, sizeof *d->F);
    d->K = calloc(nn, sizeof *d->K);
    d->M = calloc(nn, sizeof *d->M);
    d->C = calloc(nn, sizeof *d->C);
    d->phi = calloc(nn, sizeof *d->phi);
    d->lambda = calloc((size_t)n, sizeof *d->lambda);
    d->omega = calloc((size_t)n, sizeof *d->omega);
    d->pres_value = calloc((size_t)m->npres + 1, sizeof *d->pres_value);
    if (!ok || !d->param || !d->param_d || !d->param_h || !d->param_hv || !d->lane_q || !d->q || !d->F || !d->K || !d->M ||
        !d->C || !d->phi || !d->lambda || !d->omega || !d->pres_value) {
        spt_data_free(d);
        return NULL;
    }
    d->q_lin = d->q + n;
    d->lane_v = d->lane_q + AD_HDUALV_W * (size_t)n;
    d->lane_a = d->lane_v + AD_HDUALV_W * (size_t)n;
    d->lane_e2 = d->lane_a + AD_HDUALV_W * (size_t)n;
    d->lane_out = d->lane_e2 + AD_HDUALV_W * (size_t)n;
    memcpy(d->param, m->param_nominal, (size_t)m->nparam * sizeof *d->param);
    spt_reset_q(d);
    spti_kkt_setup(d); /* the degrees of freedom, with closed loops */
    return d;
}

void spt_data_free(spt_data *d)
{
    if (!d)
        return;
    spti_mech_params_free_real(&d->pr);
    spti_mech_params_free_dual(&d->pd);
    spti_mech_params_free_dual2(&d->pd2);
    spti_mech_params_free_dual4(&d->pd4);
    spti_mech_params_free_dual(&d->pd_seed);
    spti_mech_params_free_hdual(&d->ph_seed);
    spti_mech_params_free_hdualv(&d->phv_seed);
    spti_mech_state_free_real(&d->sr);
    spti_mech_state_free_dual(&d->sd);
    spti_mech_state_free_hdual(&d->sh);
    spti_mech_state_free_hdualv(&d->shv);
    spti_mech_state_free_dual2(&d->sd2);
    spti_mech_state_free_dual4(&d->sd4);
    spti_newton_ws_free(&d->newton);
    spti_modes_ws_free(&d->modes);
    spti_sens_ws_free(&d->sens);
    spti_steady_ws_free(&d->steady);
    spti_full_ws_free(&d->full);
    spti_kkt_ws_free(&d->kkt);
    void *blocks[] = {d->param, d->param_d, d->param_h, d->param_hv, d->lane_q, d->q, d->F, d->K, d->M, d->C,
                      d->phi, d->lambda, d->omega, d->pres_value};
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
        return spti_data_fail(d, SPT_EINVAL, "parameter index %d out of range", index);
    if (!isfinite(value))
        return spti_data_fail(d, SPT_EINVAL, "parameter '%s': value is not finite",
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
        return spti_data_fail(d, SPT_ENAME, "unknown parameter '%s'", name);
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
        spti_tape_real(m, m->nnodes, param, d->pr.tape);
        free(param);
    }
    for (int i = 0; i < d->n; i++) {
        double v = 0;
        const spt_joint *j = &m->bodies[m->free_body[i]].joint;
        if (whole)
            v = d->pr.tape[j->initial];
        else if (spt_expr_value(m, j->initial, d->param[0], &v, NULL) != SPT_OK)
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
