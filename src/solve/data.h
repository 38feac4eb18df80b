/* The workspace's layout and the evaluation layer shared by the solver stages. */
#ifndef SPT_DATA_INTERNAL_H
#define SPT_DATA_INTERNAL_H

#include "src/mech/mechanics.h"

/* Each stage's scratch, sized for what it solves and allocated once with the workspace
 * (spti_<stage>_ws_alloc in the stage's file); nothing is shared by name between stages. */

/* The Newton iteration (equilibrium.c). */
typedef struct {
    double *factor;          /* n x n: Cholesky or LU factor of K̂ */
    int *ipiv;               /* n: LU pivots */
    double *dq, *trial, *F_trial; /* n each: the step, the trial point and its residual */
    double *F_full;          /* n: the residual at the full step (plain Newton) */
    double V;                /* the potential at d->q when V_known (the accepted trial's) */
    int V_known;
} spti_newton_ws;

/* The undamped eigenproblem K̂ φ = λ M̂ φ (modes.c, LAPACK dsygv, or from MRRR_FROM
 * joints on dsyevr). */
typedef struct {
    double *B;               /* n x n: M̂, overwritten by its Cholesky factor */
    double *A;               /* n x n: K̂ reduced to the standard problem (dsyevr) */
    double *work;            /* lwork: dsygv's or dsyevr's optimal work space */
    int lwork;
    int *iwork;              /* liwork: dsyevr's, and its 2n support indices */
    int liwork;
} spti_modes_ws;

/* The sensitivities (sensitivity.c). */
typedef struct {
    double *dKphi, *dMphi;   /* n x n: (dK̂/db) φ_j and (dM̂/db) φ_j, a column per mode
                                (dKphi: n x nd per variable of a group, n x n + W n) */
    double *shifts;          /* W n: the dq* / db of a group of variables */
    double *cluster;         /* n x n: a cluster's derivative matrix (DESIGN Sec. 5) */
    double *work;            /* lwork: dsyev of a cluster */
    int lwork;
    double *dF, *shift, *dlam;        /* n each: ∂F/∂b, dq* / db, dλ/db */
    double *unit_j, *unit_k, *column; /* n each: unit directions and a result column */
    /* per mode, from the last spt_sensitivity at this linearization (valid when
     * splits_known): its cluster of repeated eigenvalues splits for some variable */
    unsigned char *splits;
    int splits_known;
    /* per parameter p (nparam), what the last spt_sensitivity along p found on a tree:
     * the linearization it was at (past_at[p], 0: none; valid while it equals
     * spt_data.linearization), its dq* / db (past_dq, n x nparam) and each mode's
     * φ_jᵀ(dK̂/db - λ_j dM̂/db)φ_j (past_dlam, n x nparam; NaN for a mode in a cluster of
     * repeated eigenvalues).  The full problem's simple roots take it where Ĉ = 0
     * (spti_sens_simple_derivative), instead of passes of their own. */
    unsigned long *past_at;
    double *past_dq, *past_dlam;
} spti_sens_ws;

/* The full eigenproblem Q(s) x = (s² M̂ + s Ĉ + K̂) x = 0 (full.c: LAPACK dgeev on the
 * 2n x 2n first-order matrix in the undamped modes' basis) and its sensitivities
 * (full_sensitivity.c).  Results are those of the last spt_full_modes at this
 * linearization (valid when solved). */
typedef struct {
    double *A, *VL, *VR;      /* 2n x 2n: the first-order matrix, left and right vectors */
    double *wr, *wi;          /* 2n: dgeev's eigenvalues */
    double *work;             /* lwork: dgeev's optimal work space */
    int lwork;
    double *G;                /* n x n: Φᵀ Ĉ Φ, Ĉ in the undamped modes' basis */
    double *dscale;           /* n: the state scaling d_j = √|λ_j| */
    int *pick;                /* 2n: the roots kept (indices into wr, wi), sorted */
    /* per mode j (n): s_j as (re, im), Im s_j >= 0; freq = Im s, growth = Re s, ζ */
    double _Complex *s;
    double *freq, *growth, *zeta;
    int *kind;                /* spt_full_kind */
    /* n x n complex, column j: right and left vectors x_j, y_j (xᴴ M̂ x = yᴴ M̂ y = 1)
     * and their modal coordinates u_j, v_j (x = Φ u, y = Φ v) */
    double _Complex *X, *Y, *U, *V;
    double _Complex *den;     /* n: y_jᴴ (2 s_j M̂ + Ĉ) x_j */
    int *cluster;             /* n: first mode of j's cluster of repeated roots */
    unsigned char *defective; /* n: the root's derivative does not exist */
    /* n: from the last spt_full_sensitivity at this solve (valid when splits_known):
     * the root's cluster splits for some variable */
    unsigned char *splits;
    int splits_known;
    int n_unstable;
    double sscale;            /* max(|s_j|, |Ω|): the scale of the roots */
    int undamped;             /* Ĉ = 0 exactly: s_j = iω_j (or √(-λ_j)), x_j = y_j = φ_j */
    int solved;               /* 1 after spt_full_modes, 0 after a new linearization */
    /* sensitivity scratch */
    double _Complex *dQx;     /* n x n: (s_j² M̂' + s_j Ĉ' + K̂') x_j, a column per mode */
    double _Complex *ds;      /* n: ds_j / db */
    double _Complex *P, *R;   /* n x n: a cluster's projections Yᴴ Q' X and Yᴴ Q_s X */
    double _Complex *zwork;   /* lzwork: zgeev of a cluster */
    int lzwork;
    double *rwork;            /* 2n: zgeev and zgecon */
    int *ipiv;                /* n */
    double *shift;            /* n: dq* / db */
    double *dir_q, *dir_v, *dir_a; /* n each: a pass's ε₁ direction in q, q̇, q̈ */
    double *out;              /* n: a pass's result */
} spti_full_ws;

/* The steady-state test (steady.c). */
typedef struct {
    double *F0, *F_turned, *q_near;   /* n each */
    double *v, *Xv0, *Xv_turned;      /* n each: a generic direction, X v at two angles */
    double *X0, *X_turned;            /* n x n: a matrix at the two shaft angles (for
                                         the message only) */
} spti_steady_ws;

/* Closed loops (kkt.c, DESIGN Sec. 9): the constraints, their rank-revealing
 * factorization Φ_q = U S Vᵀ (LAPACK dgesvd), the multipliers, the tree's matrices and
 * the null-space basis of the last evaluation.  m = 0 for a tree (nothing allocated). */
typedef struct {
    int m;                   /* constraint equations (spt_nconstraint) */
    int rank;                /* r: the rank the degrees of freedom are counted with */
    double *phi, *mu, *dmu;  /* m each: Φ, the constraint forces μ, dμ/db */
    double *J, *A;           /* m x n: Φ_q, and its copy dgesvd overwrites */
    double *U;               /* m x m: left singular vectors */
    double *sv;              /* min(m, n) singular values, descending */
    double *VT;              /* n x n: right singular vectors as rows */
    double *N;               /* n x nd: orthonormal basis of null(Φ_q) (the last rows of VT) */
    double *H, *Mt, *Ct;     /* n x n: the tree's H = ∂(F + Φ_qᵀμ)/∂q, M and C */
    double *X;               /* n x n: products */
    double *phir;            /* nd x nd: the reduced eigenvectors φ_j (x_j = N φ_j) */
    double *nu, *w;          /* m x nd: per mode ν_j and (dΦ_q/db) x_j (sensitivities) */
    /* m x n each, a column per mode of the full problem (full_sensitivity.c): ν_R, ν_L
     * with Φ_qᵀ ν_R = Q(s) x, Φ_qᵀ ν_L = Q(s)ᴴ y, and (dΦ_q/db) x, (dΦ_q/db) ȳ */
    double _Complex *nuR, *nuL, *Wx, *Wy;
    double *g;               /* nd: the reduced gradient Nᵀ F */
    double *dz, *trial;      /* n each: a reduced step (nd used), a trial point */
    double *v1, *v2, *v3;    /* n each: scratch */
    double *c1, *c2;         /* m each: scratch */
    double *work;            /* lwork: dgesvd's work space */
    int lwork;
    ad_dual *phid, *mud;     /* m each: Φ and μ in a dual pass */
    ad_hdual *phih, *muh;    /* m each: in a hyper-dual pass */
    ad_dual2 *phi2, *mu2;    /* m each: in the passes of two and four columns */
    ad_dual4 *phi4, *mu4;
} spti_kkt_ws;

struct spt_data {
    const spt_model *m;
    int n;        /* free coordinates */
    int nd;       /* degrees of freedom, the number of modes: n for a tree, n - rank with
                     closed loops (the linearized matrices are nd x nd, phi n x nd) */
    int nc;       /* all coordinates */
    double *param;    /* nparam; 0 = Omega */
    double *q;        /* n: q_R */
    double *pres_value;   /* npres: the prescribed coordinates' values in a pass (0) */
    spt_solve_options opts; /* of the last spt_equilibrium (the defaults before it) */

    /* parameter-dependent values: in double, as constant duals (for K̂ and Ĉ), and
     * with a parameter seeded (scratch of the sensitivities) */
    params_real pr;
    params_dual pd;
    params_dual2 pd2;     /* the same for the passes of 2 and 4 columns of K̂ and Ĉ */
    params_dual4 pd4;
    params_dual pd_seed;
    params_hdual ph_seed;
    params_hdualv phv_seed; /* as ph_seed, for the lanes' passes */
    ad_dual *param_d;     /* nparam, scratch for seeding */
    ad_hdual *param_h;
    ad_hdualv *param_hv;

    /* one evaluation's frames and full-coordinate vectors, per number type */
    state_real sr;
    state_dual sd;
    state_hdual sh;
    state_dual2 sd2;
    state_dual4 sd4;
    state_hdualv shv;
    /* the lanes' passes (spti_lanes_pass): AD_HDUALV_W n-vectors each, lane k at k n */
    double *lane_q, *lane_v, *lane_a, *lane_e2, *lane_out;

    /* results of the last linearization, n x n column-major */
    double *F, *K, *M, *C;
    double *lambda, *omega, *phi;
    int n_unstable;
    double gyro_norm, gyro_ratio;
    int iterations;
    int linearized;   /* K, M, C, modes valid for the parameters and for q = q_lin */
    unsigned long linearization; /* the serial number of the linearization in K, M, C and
                                    the modes, bumped by each (and by a copied one): what
                                    was derived from an older one is stale */
    int K_fresh;      /* K and F are K̂ and F at q as evaluated there (a plain Newton's
                         accepted trial): the next iteration and the linearization use them */
    double *q_lin;    /* n: the q of the last linearization */

    /* the stages' scratch */
    spti_newton_ws newton;
    spti_modes_ws modes;
    spti_sens_ws sens;
    spti_steady_ws steady;
    spti_full_ws full;
    spti_kkt_ws kkt;

    spt_error error;  /* the last failure (spti_data_fail); the model is never written */
};

/* Allocate and free each stage's scratch for n free coordinates: 0, or -1 when out of
 * memory (free releases what was allocated; a zeroed struct is free to free). */
int spti_newton_ws_alloc(spti_newton_ws *w, int n);
void spti_newton_ws_free(spti_newton_ws *w);
int spti_modes_ws_alloc(spti_modes_ws *w, int n);
void spti_modes_ws_free(spti_modes_ws *w);
int spti_sens_ws_alloc(spti_sens_ws *w, int n, int nparam);
void spti_sens_ws_free(spti_sens_ws *w);
int spti_steady_ws_alloc(spti_steady_ws *w, int n);
void spti_steady_ws_free(spti_steady_ws *w);
int spti_full_ws_alloc(spti_full_ws *w, int n);
/* What spti_full_ws_alloc takes for n, bytes (LAPACK's work aside: O(n)). */
double spti_full_ws_bytes(int n);
void spti_full_ws_free(spti_full_ws *w);

int spti_kkt_ws_alloc(spti_kkt_ws *w, int n, int m);
void spti_kkt_ws_free(spti_kkt_ws *w);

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
/* The same into d->phv_seed for spti_lanes_pass, lane k along ε₂ on parameter
 * lane_param[k] (< 0: none), k < AD_HDUALV_W. */
void spti_data_seed_hdualv(spt_data *d, const int *lane_param);

/* Up to AD_HDUALV_W hyper-dual passes of a tree at d->q in one (ad/hdualv.h): lane k < lanes
 * has ε₁ along d->lane_q, lane_v, lane_a + k n in (q_R, q̇_R, q̈_R) (v, a: whether those
 * are seeded at all), ε₂ along d->lane_e2 + k n in q_R and on the parameter
 * spti_data_seed_hdualv gave lane k; τ_R's ε₁ε₂ parts into d->lane_out + k n.  Lane k is
 * bit for bit the scalar hyper-dual pass with the same seeds. */
void spti_lanes_pass(spt_data *d, int lanes, int v, int a);
/* The lanes' seeding costs about twice a scalar one, so a single pair of passes gains
 * nothing: lanes from three passes on (with two lanes the damped double pendulum's full
 * sensitivities take 4.05e-6 s so, 4.07e-6 s from two passes on; bench_spintol full 0
 * damped). */
#define SPTI_LANES_FROM 3

/* F (n) at the free coordinates q, double. */
void spti_eval_residual(spt_data *d, const double *q, double *F);
/* Effective potential V - T at q (the merit of the line search). */
double spti_eval_potential(spt_data *d, const double *q);
/* The columns the next pass of a matrix's columns takes when `left` remain: 4 at most,
 * in an ad_dual4 pass (3 or 4 columns), an ad_dual2 (2) or a scalar dual (1); the
 * measurements are in src/solve/evaluate.c. */
int spti_column_width(int left);
/* The pass of w columns (a width spti_column_width gives) in its number type:
 * family_dual4 for 3 or 4 columns, family_dual2 for 2, family_dual for 1 — the one place
 * a width picks its type. */
#define SPTI_BY_WIDTH(w, family, ...)                                                      \
    ((w) >= 3 ? family##_dual4(__VA_ARGS__)                                                \
              : (w) == 2 ? family##_dual2(__VA_ARGS__) : family##_dual(__VA_ARGS__))
/* K̂ (n x n) and F at q; ceil(n/4) passes of vector duals (spti_column_width). */
void spti_eval_stiffness(spt_data *d, const double *q, double *F, double *K);
/* M̂ at q, by the composite-rigid-body algorithm (one sweep). */
void spti_eval_mass(spt_data *d, const double *q, double *M);
/* One column's worth: K̂ v, M̂ v or Ĉ v at q (what = 'K', 'M', 'C'), one pass. */
void spti_eval_times(spt_data *d, char what, const double *q, const double *v, double *out);
/* Ĉ = ∂F/∂q̇_R at q, as K̂. */
void spti_eval_gyro(spt_data *d, const double *q, double *C);
/* The steady-state test (DESIGN Sec. 2): SPT_ENOSTEADY, with what changes, by how
 * much and in which units, if F at q and near q changes by more than tol · scale when a
 * prescribed joint turns, or (matrices) if M̂, K̂ or Ĉ at q change by more than tol times
 * their own scale: the linearized system would be periodic in time (a disk with an
 * asymmetric inertia spinning in a gimbal), with no natural frequencies in this sense.
 * With matrices, d->K and d->M must hold K̂ and M̂ at q. */
int spti_steady_check(spt_data *d, const double *q, double tol, double scale, int matrices);
/* A force scale for relative tolerances on F: max |K̂_ii| + the largest weight torque. */
double spti_force_scale(const spt_data *d);

/* Generalized symmetric eigenproblem K φ = λ M φ into d->lambda, d->phi (and omega,
 * n_unstable) from the given K, M.  SPT_EMASS or SPT_ELAPACK. */
int spti_modes_solve(spt_data *d, const double *K, const double *M, double stability_tol);
/* The same for k x k matrices, the eigenvectors into vec (k x k; the reduced problem of
 * a model with closed loops). */
int spti_modes_solve_dim(spt_data *d, int k, const double *K, const double *M,
                         double stability_tol, double *vec);

/* Revolute joints without a spring reported in [-π, π] (equilibrium.c). */
void spti_wrap_angles(spt_data *d);

/* dq* / db at the current linearization (after the undamped modes): ∂F/∂b by one dual
 * pass, then -K̂⁻¹ ∂F/∂b in the mode basis.  SPT_ESINGULAR (sensitivity.c). */
int spti_sens_shift(spt_data *d, int p, double *dq);
/* dq given, or (NULL) the shift from a fresh linearization at d->q, into *out. */
int spti_sens_shift_for(spt_data *d, int p, const double *dq, const double **out);
/* φ_jᵀ(dK̂/db - λ_j dM̂/db)φ_j along v = (dq, b = parameter p) at the current linearization of a
 * tree: dλ_j/db of a mode alone in its cluster.  The last spt_sensitivity's value when it
 * was along p at this linearization and with these very dq (bit for bit), else one
 * hyper-dual pass (*seeded: p is seeded in d->ph_seed; seeds it first if 0). */
double spti_sens_simple_derivative(spt_data *d, int p, int j, const double *dq, int *seeded);

/* The full problem's helpers shared with its sensitivities (full.c): the scale of the
 * defectiveness test, and a cluster's r x r matrix R_ab = y_aᴴ (2 s M̂ + Ĉ) x_b at the
 * cluster's mean root (modes j0 .. j0 + r - 1). */
double spti_full_defect_scale(const spt_data *d);
void spti_full_cluster_matrix(const spt_data *d, int j0, int r, double _Complex *R);

/* K̂, M̂, Ĉ (if gyro) and the modes at d->q (after spti_data_prepare), with the
 * workspace's options (d->opts). */
int spti_linearize_prepared(spt_data *d, int gyro);

/* Newton (`what`) ran out of iterations (d->opts.max_iter): the failure, worded for the
 * stable branch if it stopped on a saddle, else with the residual's name and size.  Shared
 * by the tree's and the loops' solvers (equilibrium.c). */
int spti_newton_exhausted(spt_data *d, const char *what, const char *residual, double size);

#endif
