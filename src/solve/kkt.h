/* Closed kinematic loops in the solver (DESIGN Sec. 9): the evaluation of the
 * constraints, their factorization, the assembly, the KKT equilibrium, the linearization
 * on the independent directions and the sensitivities through the KKT system.  The
 * stages call these where the model has loops (d->kkt.m > 0); a tree never does. */
#ifndef SPT_KKT_INTERNAL_H
#define SPT_KKT_INTERNAL_H

#include "src/solve/data.h"

/* ------------------------------------------------ evaluation (kkt.c) ---- */

/* Φ at the free coordinates q (m values), double. */
void spti_kkt_phi(spt_data *d, const double *q, double *phi);
/* Φ and Φ_q (m x n) at q: ⌈n/4⌉ vector-dual passes of the kinematics (spti_column_width). */
void spti_kkt_jacobian(spt_data *d, const double *q, double *phi, double *J);
/* The tangent of Φ at d->q along q + tan ε with parameters P (tan NULL: 0): out (m). */
void spti_kkt_phi_dual(spt_data *d, const params_dual *P, const double *tan, double *out);
/* The ε₁ε₂ part of Φ at d->q + e1 ε₁ + e2 ε₂ with parameters P (e.g. b seeded along ε₂). */
void spti_kkt_phi_hdual(spt_data *d, const params_hdual *P, const double *e1, const double *e2,
                        double *out12);
/* The KKT residual G = F + Φ_qᵀ μ (n) at q, double. */
void spti_kkt_residual(spt_data *d, const double *q, const double *mu, double *G);
/* The tangent of G at d->q along q + tan ε with parameters P and μ fixed: out (n). */
void spti_kkt_G_dual(spt_data *d, const params_dual *P, const double *tan, const double *mu,
                     double *out);
/* The ε₁ε₂ part of G at q = d->q + e1 ε₁ + e2 ε₂, μ = d->kkt.mu + dmu ε₂ (dmu NULL: 0),
 * parameters P: (dH/db) e1 along the direction e2 (n). */
void spti_kkt_G_hdual(spt_data *d, const params_hdual *P, const double *e1, const double *e2,
                      const double *dmu, double *out12);
/* The same with ε₁ also along av in q̇ and aa in q̈ (either NULL: 0), ε₂ along vq: the
 * ε₁ε₂ part (K̂' aq + Ĉ' av + M̂' aa of the tree, with the μ term) for the full problem. */
void spti_kkt_Q_hdual(spt_data *d, const params_hdual *P, const double *aq, const double *av,
                      const double *aa, const double *vq, const double *dmu, double *out12);
/* H = ∂G/∂q at q with μ fixed (n x n), and G (n, or NULL): ⌈n/4⌉ vector-dual passes. */
void spti_kkt_hessian(spt_data *d, const double *q, const double *mu, double *G, double *H);

/* The SVD of d->kkt.J: singular values, U, Vᵀ, and N (the last n - r rows of Vᵀ with r
 * the workspace's rank).  *rank (if not NULL): the numerical rank here (singular values
 * above rank_tol times the largest).  SPT_OK or SPT_ELAPACK. */
int spti_kkt_factor(spt_data *d, int *rank);
/* With the factorization: x = J⁺ y (y m values, x n), and y = (Jᵀ)⁺ x, over the
 * workspace's rank r (minimum-norm least-squares solutions). */
void spti_kkt_pinv(const spt_data *d, const double *y, double *x);
void spti_kkt_pinv_t(const spt_data *d, const double *x, double *y);
/* μ = -(Φ_qᵀ)⁺ F, the minimum-norm constraint forces, into d->kkt.mu; F (n). */
void spti_kkt_multipliers(spt_data *d, const double *F);
/* R = Nᵀ A N (nd x nd) for the tree matrix A (n x n). */
void spti_kkt_reduce(spt_data *d, const double *A, double *R);
/* A length scale of the mechanism for the closure tolerance: 1 + the largest distance
 * of a loop's point from the world origin at q. */
double spti_kkt_length_scale(spt_data *d, const double *q);

/* ------------------------------------------------------ assembly (kkt.c) ---- */

/* Close the loops from q (Gauss-Newton with minimum-norm steps): SPT_OK, or SPT_ELOOP
 * naming the loop that cannot be closed and its residual (with the loop's location). */
int spti_kkt_assemble(spt_data *d, double *q);
/* The same without a message: 0 when closed, 1 when not (a trial of the line search). */
int spti_kkt_close(spt_data *d, double *q);
/* The rank at the joints' initial values closed at the nominal parameters, into
 * d->kkt.rank and d->nd (spt_data_create). */
void spti_kkt_setup(spt_data *d);

/* ---------------------------------------- linearization, steady (kkt.c) ---- */

/* M̂, K̂, Ĉ on the independent directions at d->q (closed first) and the modes, as
 * spti_linearize_prepared does for a tree.  SPT_ERANK at a singular configuration. */
int spti_kkt_linearize(spt_data *d, int gyro);
/* The steady-state test with loops: F near q and Φ at q must not change as a prescribed
 * joint turns (SPT_ENOSTEADY with the loop or joint named). */
int spti_kkt_steady(spt_data *d, const double *q, double tol, double scale);
/* Copy the loop state of a linearization (a sweep's two workspaces share one solve). */
void spti_kkt_copy(spt_data *dst, const spt_data *src);

/* ------------------------------------------- equilibrium (kkt_solve.c) ---- */

/* The KKT equilibrium from d->q with d->opts (prepared): assembly, Newton on the
 * constraint manifold, the stable branch, and the linearization at the answer. */
int spti_kkt_equilibrium(spt_data *d);

/* --------------------------------------- sensitivities (kkt_sens.c) ---- */

/* dq/db (n) for parameter p at the linearized equilibrium, and dμ/db into d->kkt.dmu. */
int spti_kkt_shift(spt_data *d, int p, double *dq);
/* The loops' terms of the full problem's root derivatives for mode j of d->full (after
 * spti_kkt_shift with its parameter seeded in d->ph_seed, dq its dq* / db): ν_R, ν_L,
 * (dΦ_q/db) x_j and (dΦ_q/db) ȳ_j into the workspace's columns j. */
void spti_kkt_full_mode(spt_data *d, int j, const double *dq);
/* Their contribution to y_aᴴ (dQ_r/db) x_b beyond y_aᴴ Q' x_b: -ν_R,bᵀ (dΦ_q ȳ_a) -
 * ν_L,aᴴ (dΦ_q x_b). */
double _Complex spti_kkt_full_pair(const spt_data *d, int a, int b);
/* For mode j and the direction dq of parameter p (after spti_kkt_shift and the seeding
 * of d->ph_seed): (dH/db) x_j into col (n), and ν_j, (dΦ_q/db) x_j into the workspace. */
void spti_kkt_mode_pass(spt_data *d, int j, const double *dq, double *col);
/* The term -(ν_aᵀ w_b + ν_bᵀ w_a) of the derivative matrix of modes a, b (DESIGN Sec. 9:
 * the moving null space). */
double spti_kkt_pair(const spt_data *d, int a, int b);

#endif
