/* The workspace's layout and the evaluation layer shared by the solver stages. */
#ifndef SPT_DATA_INTERNAL_H
#define SPT_DATA_INTERNAL_H

#include "src/mech/mechanics.h"

struct spt_data {
    const spt_model *m;
    int n;        /* free coordinates */
    int nc;       /* all coordinates */
    double *param;    /* nparam; 0 = Omega */
    double *q;        /* n: q_R */
    double *pres_value;   /* npres: the prescribed coordinates' values in a pass (0) */

    /* parameter-dependent values: in double, as constant duals (for K̂ and Ĉ), and
     * with a parameter seeded (scratch of the sensitivities) */
    params_real pr;
    params_dual pd;
    params_dual pd_seed;
    params_hdual ph_seed;
    ad_dual *param_d;     /* nparam, scratch for seeding */
    ad_hdual *param_h;

    /* one evaluation's per-body frames and full-coordinate vectors, per type */
    frame_real *fr_r;
    frame_dual *fr_d;
    frame_hdual *fr_h;
    double *q_r, *qd_r, *qdd_r, *tau_r;     /* nc each */
    ad_dual *q_d, *qd_d, *qdd_d, *tau_d;
    ad_hdual *q_h, *qd_h, *qdd_h, *tau_h;

    /* results of the last linearization, n x n column-major */
    double *F, *K, *M, *C;
    double *lambda, *omega, *phi;
    int n_unstable;
    double gyro_norm, gyro_ratio;
    int iterations;
    int linearized;   /* K, M, C, modes valid for the parameters and for q = q_lin */
    double *q_lin;    /* n: the q of the last linearization */

    /* LAPACK and solver scratch */
    double *A, *B, *work, *vec1, *vec2, *vec3, *small;
    int lwork;
    int *ipiv;

    spt_error error;  /* the last failure (spti_data_fail); the model is never written */
};

/* Record an error in the workspace (printf-style, no location); returns status. */
int spti_data_fail(spt_data *d, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Evaluate the parameter-dependent values (tape, geometry) for d->param, in double and
 * as constant dual numbers.  SPT_EDOMAIN if an expression is not finite. */
int spti_data_prepare(spt_data *d);

/* Evaluate the parameter-dependent values with parameter p seeded: as a dual (tangent
 * 1) into d->pd_seed, or as a hyper-dual along ε2 into d->ph_seed. */
void spti_data_seed_dual(spt_data *d, int p);
void spti_data_seed_hdual(spt_data *d, int p);

/* Fill the full coordinate vectors from free values: q (n) and optional tangents.
 * Prescribed coordinates are 0 with speed from the geometry. */
void spti_data_load_real(spt_data *d, const params_real *p, const double *q);
void spti_data_load_dual(spt_data *d, const params_dual *p, const double *q);
void spti_data_load_hdual(spt_data *d, const params_hdual *p, const double *q);

/* F (n) at the free coordinates q, double. */
void spti_eval_residual(spt_data *d, const double *q, double *F);
/* Effective potential V - T at q (the merit of the line search). */
double spti_eval_potential(spt_data *d, const double *q);
/* K̂ (n x n) and F at q; n dual passes. */
void spti_eval_stiffness(spt_data *d, const double *q, double *F, double *K);
/* M̂ at q; n passes of the inertial-only inverse dynamics. */
void spti_eval_mass(spt_data *d, const double *q, double *M);
/* Ĉ = ∂F/∂q̇_R at q. */
void spti_eval_gyro(spt_data *d, const double *q, double *C);
/* How much F changes when a prescribed joint turns, at q and near it; *which: the
 * prescribed coordinate with the largest change.  Uses vec3, A and B as scratch. */
double spti_eval_steady_defect(spt_data *d, const double *q, int *which);
/* A force scale for relative tolerances on F: max |K̂_ii| + the largest weight torque. */
double spti_force_scale(const spt_data *d);

/* Generalized symmetric eigenproblem K φ = λ M φ into d->lambda, d->phi (and omega,
 * n_unstable) from the given K, M.  SPT_EMASS or SPT_ELAPACK. */
int spti_modes_solve(spt_data *d, const double *K, const double *M, double stability_tol);

/* K̂, M̂, Ĉ (if gyro) and the modes at d->q (after spti_data_prepare). */
int spti_linearize_prepared(spt_data *d, double stability_tol, int gyro);

/* K̂, M̂, Ĉ (if gyro) and the modes at d->q (after spti_data_prepare). */
int spti_linearize_prepared(spt_data *d, double stability_tol, int gyro);

#endif
