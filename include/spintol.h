/*
 * spintol: natural frequencies of spinning multibody mechanisms and their scatter
 * under manufacturing tolerances.
 *
 * The method (../DESIGN.md in the project's shared folder, docs/method.md here):
 * solve the dynamic equilibrium F(q_R; b, Omega) = 0 of an open-tree mechanism that
 * spins at a constant speed, linearize there (M̂, K̂, Ĉ), solve K̂ φ = λ M̂ φ, and
 * differentiate λ with respect to any named parameter b -- totally, through the
 * equilibrium that moves with b.  Every derivative comes from forward-mode AD.
 *
 * Conventions
 *   - SI units, angles in rad, speeds in rad/s.
 *   - Matrices are column-major, n x n with n = spt_nfree(m): A[i + n*j] = A_ij.
 *   - A model (spt_model) is built once and is read-only after spt_model_finalize();
 *     any number of spt_data workspaces (one per thread, per sweep, per sample) can
 *     share it.  The model owns everything it returns by pointer; so does the data.
 *   - Every function that can fail returns an spt_status (0 = SPT_OK); the message
 *     says where and what: spt_model_error() / spt_data_error().  The library never
 *     prints and never aborts.
 */
#ifndef SPINTOL_H
#define SPINTOL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- errors ---- */

typedef enum {
    SPT_OK = 0,
    SPT_EINVAL,     /* bad argument: NULL pointer, index out of range, wrong call order */
    SPT_ENOMEM,     /* out of memory */
    SPT_ENAME,      /* unknown or duplicate name (parameter, body, joint) */
    SPT_EMODEL,     /* invalid model: non-positive mass or length, zero axis, no free joint */
    SPT_EDOMAIN,    /* an expression is not finite: division by zero, log of a negative */
    SPT_ENOSTEADY,  /* F depends on the prescribed coordinates: no steady state exists */
    SPT_ENOCONV,    /* Newton did not converge */
    SPT_EMASS,      /* the mass matrix M̂ is not positive definite */
    SPT_EASYM,      /* the stiffness matrix K̂ is not symmetric (non-conservative forces) */
    SPT_ESINGULAR,  /* K̂ is singular where the equilibrium must move: dq* / db undefined */
    SPT_ELAPACK     /* LAPACK reported a failure */
} spt_status;

/* A short description of a status code (static string). */
const char *spt_strerror(int status);

/* ---------------------------------------------------------------- limits ---- */

/* What the library refuses rather than run out of time or memory on (hostile or
 * careless input); docs/model-format.md, "Limits". */
#define SPT_MAX_FILE_BYTES (16L << 20) /* a model file: 16 MiB (spt_load_model reads no
                                          more, also from a pipe or a device) */
#define SPT_MAX_DEPTH 64               /* YAML collections nested in a model file */
#define SPT_MAX_ANCHORS 1024           /* YAML anchors (&name) in a model file */
#define SPT_MAX_ALIASES 65536          /* YAML aliases (*name) in a model file */
#define SPT_MAX_NODES (1L << 22)       /* YAML nodes, aliases expanded (a small file can
                                          alias its way to billions; a 16 MiB model of
                                          100,000 bodies has about 3 million) */
#define SPT_MAX_CORRELATED 1000        /* tolerances linked into one group by
                                          correlations (its check is cubic in it) */
#define SPT_MAX_WORKSPACE (4LL << 30)  /* bytes of one spt_data: 4 GiB, about 8700 free
                                          joints (its dense n x n matrices) */
#define SPT_MAX_THREADS 1024           /* spt_mc_options.threads */

/* -------------------------------------------------------- model building ---- */

typedef struct spt_model spt_model;

/* A handle to a scalar expression owned by a model.  Every numeric input of a model
 * is one, so that it may depend on named parameters (and on the spin speed Omega) and
 * derivatives flow through it.  Negative values are errors (an spt_status, negated). */
typedef int spt_expr;
#define SPT_ZERO 0 /* the constant 0: zero-initialised descriptors mean 0 */
#define SPT_ONE 1  /* the constant 1 */

typedef enum {
    SPT_OP_NEG, SPT_OP_ADD, SPT_OP_SUB, SPT_OP_MUL, SPT_OP_DIV, SPT_OP_POW,
    SPT_OP_SIN, SPT_OP_COS, SPT_OP_TAN, SPT_OP_SQRT, SPT_OP_EXP, SPT_OP_LOG,
    SPT_OP_ABS, SPT_OP_ATAN2
} spt_op;

/* Create an empty model (gravity 0, 0, -9.80665).  NULL when out of memory. */
spt_model *spt_model_create(void);
/* Free a model and everything it owns.  NULL is allowed. */
void spt_model_free(spt_model *m);

/* Constants, parameters, the spin speed, operations.  Each returns a new handle or a
 * negative status (-SPT_ENOMEM, -SPT_EINVAL for a bad operand, -SPT_ENAME). */
spt_expr spt_const(spt_model *m, double value);
/* Define a parameter with its nominal value; -SPT_ENAME if the name exists. */
spt_expr spt_param(spt_model *m, const char *name, double nominal);
/* The expression of an existing parameter ("Omega" is the spin speed). */
spt_expr spt_param_ref(spt_model *m, const char *name);
spt_expr spt_omega(spt_model *m);
spt_expr spt_unary(spt_model *m, spt_op op, spt_expr a);
spt_expr spt_binary(spt_model *m, spt_op op, spt_expr a, spt_expr b);
/* Parse text such as "-L1/2 + 0.1*sin(pi/6)": numbers, parameter names, Omega, pi,
 * + - * / ^, parentheses, unary minus, sin cos tan sqrt exp log abs.  On error returns
 * a negative status and, if errcol is not NULL, the 1-based column of the problem;
 * spt_model_error() says what. */
spt_expr spt_parse(spt_model *m, const char *text, int *errcol);
/* Value of an expression at the parameters' nominal values and Omega = omega.
 * SPT_EDOMAIN if it is not finite (division by zero, ...). */
int spt_expr_value(const spt_model *m, spt_expr e, double omega, double *value);

/* Bodies and joints.  The ground is body 0; bodies are numbered from 1 in the order
 * they are added, and a body's parent must be added before it. */
#define SPT_GROUND 0

typedef enum { SPT_REVOLUTE, SPT_PRISMATIC, SPT_FIXED } spt_joint_type;

/* The joint between a body and its parent.  The body frame is the parent's body frame
 * moved by `at`, turned by `rotation_angle` about `rotation_axis` (the joint frame),
 * then turned about (revolute) or slid along (prismatic) `axis` by the joint
 * coordinate.  Fill with spt_joint_init(), then set what differs. */
typedef struct {
    const char *name;            /* unique among joints; copied */
    spt_joint_type type;
    int parent;                  /* body index, SPT_GROUND = the ground */
    spt_expr at[3];              /* joint position in the parent's body frame, m */
    spt_expr rotation_axis[3];   /* orientation of the joint frame (any length) */
    spt_expr rotation_angle;     /* rad; 0 = no rotation */
    spt_expr axis[3];            /* joint axis in the joint frame (normalised) */
    int prescribed;              /* 1: coordinate in q_p, moving at `speed` */
    spt_expr speed;              /* prescribed speed, rad/s or m/s (e.g. Omega) */
    spt_expr stiffness;          /* spring, N m/rad or N/m; 0 = none */
    spt_expr rest;               /* spring rest value */
    spt_expr damping;            /* damper, N m s/rad or N s/m */
    spt_expr force;              /* constant joint torque or force */
    spt_expr initial;            /* starting guess of the coordinate */
    int line, col;               /* source location for messages (0 = unknown) */
} spt_joint;

/* Defaults: revolute about z of the joint frame, parent ground, everything else 0. */
void spt_joint_init(spt_joint *j);

/* Add a body with its inboard joint; returns the new body index (>= 1) or a negative
 * status (-SPT_ENAME for a duplicate name, -SPT_EINVAL for a bad parent or handle). */
int spt_body_add(spt_model *m, const char *name, const spt_joint *joint);

/* Mass elements, in the body frame; a body may have several (they are summed).
 * A point mass at `at`. */
int spt_add_point(spt_model *m, int body, spt_expr mass, const spt_expr at[3]);
/* A uniform slender rod of `length` from `at` along `direction` (normalised). */
int spt_add_rod(spt_model *m, int body, spt_expr mass, spt_expr length,
                const spt_expr direction[3], const spt_expr at[3]);
/* A rigid body: mass, centre of mass, inertia about the centre of mass
 * I = [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (tensor components: Ixy = -∫xy dm). */
int spt_add_inertia(spt_model *m, int body, spt_expr mass, const spt_expr com[3],
                    const spt_expr inertia[6]);
/* Gravity vector, m/s^2. */
int spt_set_gravity(spt_model *m, const spt_expr g[3]);
/* Source location of the next mass element added to a body (for messages). */
void spt_set_location(spt_model *m, int line, int col);

/* Validate and freeze the model: positive masses and lengths, non-zero axes, finite
 * expressions, at least one free joint.  After this, building calls fail with
 * SPT_EINVAL.  Returns SPT_OK or the first problem found (with its source location). */
int spt_model_finalize(spt_model *m);

/* The last building or validation error: message, and its source line and column
 * (0 if unknown).  Owned by the model; valid until the next failing call. */
const char *spt_model_error(const spt_model *m);
void spt_model_error_location(const spt_model *m, int *line, int *col);

/* ---------------------------------------------------------- introspection ---- */

int spt_nbody(const spt_model *m);                /* without the ground */
int spt_nfree(const spt_model *m);                /* n = dim q_R */
int spt_nprescribed(const spt_model *m);
int spt_nparam(const spt_model *m);               /* including Omega, index 0 */
const char *spt_param_name(const spt_model *m, int i);
double spt_param_nominal(const spt_model *m, int i);
int spt_param_index(const spt_model *m, const char *name); /* -1 if unknown */
const char *spt_body_name(const spt_model *m, int body);
int spt_body_parent(const spt_model *m, int body);
const char *spt_joint_name(const spt_model *m, int body);  /* the body's inboard joint */
spt_joint_type spt_joint_kind(const spt_model *m, int body);
int spt_joint_is_prescribed(const spt_model *m, int body);
int spt_free_body(const spt_model *m, int i);     /* body whose joint is free coordinate i */
int spt_prescribed_body(const spt_model *m, int i);

/* -------------------------------------------------------------- workspace ---- */

typedef struct spt_data spt_data;

/* A workspace for one model: parameter values, coordinates, M̂ K̂ Ĉ, modes, scratch.
 * Allocated once: the equilibrium, linearization and sensitivity calls do not
 * allocate (Monte Carlo, quadrature and the critical-speed search allocate their own
 * scratch, and workspaces for their threads).  NULL if out of memory, if the model is
 * not finalized, or if it needs more than SPT_MAX_WORKSPACE bytes (see
 * spt_workspace_bytes), which is refused before anything is allocated. */
spt_data *spt_data_create(const spt_model *m);
/* An estimate of the bytes spt_data_create(m) allocates (its seven dense n x n matrices,
 * 56 n² bytes, and what grows with the tape and the bodies); 0 for a model that is not
 * finalized.  (Added: to say why a model is too large.) */
double spt_workspace_bytes(const spt_model *m);
void spt_data_free(spt_data *d);
const spt_model *spt_data_model(const spt_data *d);

/* Parameter values of this workspace (start at the nominal ones; index 0 = Omega). */
int spt_set_param(spt_data *d, int index, double value);
int spt_set_param_by_name(spt_data *d, const char *name, double value);
int spt_set_omega(spt_data *d, double omega);
double spt_get_param(const spt_data *d, int index);
/* The model's checks (finite values, positive masses and lengths, non-zero axes,
 * physical inertias) at this workspace's parameter values, as spt_model_finalize does
 * at the nominal ones, and finite mass properties (SPT_EDOMAIN where finite values
 * overflow in their products, a length of 1e308): SPT_OK, SPT_EMODEL or SPT_EDOMAIN with
 * the body or joint named.  For parameter values set by hand (the solvers check only
 * the overflow). */
int spt_validate(spt_data *d);

/* Copy the parameter values and coordinates of another workspace of the same model. */
int spt_data_copy_state(spt_data *dst, const spt_data *src);

/* The free coordinates q_R (n values).  Before spt_equilibrium they are the starting
 * guess (the joints' `initial` values, or the last solution: a sweep continues from
 * the previous speed); after it, the equilibrium q*.  Writable. */
double *spt_q(spt_data *d);
/* Back to the joints' initial values. */
void spt_reset_q(spt_data *d);

/* The last error in this workspace (owned by it). */
const char *spt_data_error(const spt_data *d);

/* ------------------------------------------------------------ equilibrium ---- */

typedef struct {
    int max_iter;          /* Newton iterations, in all (100) */
    double step_tol;       /* converged when max|dq| <= step_tol * (1 + max|q|) (1e-12) */
    double residual_tol;   /* ... and max|F| <= residual_tol * force scale (1e-9) */
    int stable_branch;     /* 1: never stop on an unstable equilibrium when a stable
                              one can be reached (1); 0: plain Newton from the start,
                              to continue a branch (Monte Carlo's crossing count) */
    double escape_step;    /* first step along an unstable mode, rad or m (0.5) */
    double stability_tol;  /* λ < -stability_tol * max|λ| counts as unstable (1e-9) */
    double steady_tol;     /* F and K̂ may change by steady_tol * force scale when a
                              prescribed joint turns (1e-9) */
    int check_steady;      /* 1: check that a steady state exists (1); 0 skips it, for
                              samples of a model already checked at its nominal values */
    int gyro;              /* 1: form Ĉ (1); 0 leaves it 0, for samples */
} spt_solve_options;

void spt_solve_default_options(spt_solve_options *o);

/* Solve F(q_R) = 0 from spt_q(d) (Newton with the exact AD Jacobian, line search on
 * the effective potential, escape from unstable equilibria), then linearize and solve
 * the eigenproblem: everything below is then valid.  opts NULL = defaults.
 * Returns SPT_OK, SPT_ENOSTEADY, SPT_ENOCONV (q left at the last iterate), SPT_EMASS,
 * SPT_EASYM, SPT_EDOMAIN, SPT_ELAPACK.  With stable_branch (the default) the result is
 * never an unstable equilibrium (SPT_ENOCONV if no stable one is reached); without it,
 * it may be: see spt_n_unstable(). */
int spt_equilibrium(spt_data *d, const spt_solve_options *opts);

/* Newton iterations the last spt_equilibrium took. */
int spt_iterations(const spt_data *d);

/* Evaluate the residual F (n values) at the free coordinates q (n values). */
int spt_residual(spt_data *d, const double *q, double *F);

/* ------------------------------------------------------ linearization, modes ---- */

/* Form M̂, K̂, Ĉ at the current spt_q(d) (need not be an equilibrium) and solve the
 * eigenproblem.  spt_equilibrium() calls it.  SPT_EMASS, SPT_EASYM, SPT_ELAPACK. */
int spt_linearize(spt_data *d);

const double *spt_mass_matrix(const spt_data *d);      /* M̂, n x n */
const double *spt_stiffness_matrix(const spt_data *d); /* K̂, n x n (symmetrised) */
const double *spt_gyro_matrix(const spt_data *d);      /* Ĉ = ∂F/∂q̇_R, n x n */
/* Eigenvalues λ_j, ascending (n). */
const double *spt_lambda(const spt_data *d);
/* Natural frequencies, rad/s: ω_j = √λ_j; for an unstable mode (λ_j < 0) the value is
 * -√(-λ_j), the negative of its growth rate, never NaN. */
const double *spt_omega_n(const spt_data *d);
/* Mode shapes, n x n, column j = φ_j, φ_jᵀ M̂ φ_j = 1, largest component positive. */
const double *spt_modes(const spt_data *d);
int spt_n_unstable(const spt_data *d);
/* ‖Ĉ‖_F, and the dimensionless ‖Ĉ‖_F / √(‖K̂‖_F ‖M̂‖_F): how far gyroscopic coupling
 * and damping make the undamped frequencies approximate (0: exact). */
double spt_gyro_norm(const spt_data *d);
double spt_gyro_ratio(const spt_data *d);

/* ---------------------------------------------------------- sensitivities ---- */

/* Total sensitivities at the current equilibrium (after spt_equilibrium) with respect
 * to nvar parameters (indices; 0 = Omega).  Outputs, each n x nvar column-major or
 * NULL: dq (column i = dq* / db_i), dlambda (column i = dλ_j/db_i for all modes j),
 * domega (dω_j/db_i = dλ_j/db_i / (2|ω_j|): the derivative of spt_omega_n(), also
 * for unstable modes).  Repeated eigenvalues are handled as a cluster.
 * Returns SPT_OK, SPT_EINVAL, SPT_ESINGULAR (the equilibrium must move but K̂ is
 * singular there), SPT_EDOMAIN. */
int spt_sensitivity(spt_data *d, int nvar, const int *params, double *dq,
                    double *dlambda, double *domega);

/* 1 if mode j (1-based) is one of a cluster of repeated eigenvalues (within 1e-8 of the
 * largest |λ|, or of Ω²).  Its derivatives are the cluster's (directional, ascending),
 * but ω_j is not a smooth function of the parameters there (the sorted eigenvalues
 * have a kink), so first-order statistics of it are not defined. */
int spt_mode_repeated(const spt_data *d, int j);

/* The derivatives behind it, at the current spt_q(d), for users who inspect them. */
int spt_partial_F(spt_data *d, int param, double *dF);  /* ∂F/∂b (n) */
int spt_partial_K(spt_data *d, int param, double *dK);  /* ∂K̂/∂b at fixed q (n x n) */
int spt_partial_M(spt_data *d, int param, double *dM);  /* ∂M̂/∂b at fixed q (n x n) */
/* ∂K̂/∂q_R: n x n x n, T[i + n*j + n*n*k] = ∂K̂_ij/∂q_k (n(n+1)/2 hyper-dual passes). */
int spt_partial_K_q(spt_data *d, double *T);
/* ∂M̂/∂q_R: n x n x n, the same layout. */
int spt_partial_M_q(spt_data *d, double *T);
/* Totals through the moving equilibrium, dq given (dq* / db, e.g. from
 * spt_sensitivity) or NULL to compute it. */
int spt_total_K(spt_data *d, int param, const double *dq, double *dK);
int spt_total_M(spt_data *d, int param, const double *dq, double *dM);

/* ------------------------------------------------------------- statistics ---- */

typedef enum { SPT_DIST_NORMAL, SPT_DIST_UNIFORM } spt_dist;

/* A manufacturing tolerance ±tol on a parameter.  relative: tol is a fraction of the
 * parameter's current value (0.03 = 3 %).  normal: 99.73 % of parts inside, σ = T/3;
 * uniform: σ = T/√3. */
typedef struct {
    int param;
    double tol;
    int relative;
    spt_dist dist;
} spt_tolerance;

/* Tolerances stored with the model (a model file's `tolerances:`); before finalize.
 * SPT_EINVAL for a bad parameter index or a negative tol. */
int spt_add_tolerance(spt_model *m, const spt_tolerance *t);
int spt_ntolerance(const spt_model *m);
const spt_tolerance *spt_tolerance_at(const spt_model *m, int i);
/* The model's correlations (after finalize: one per pair, in the order first given):
 * their number, and entry i's parameters and coefficient (any output may be NULL).
 * SPT_EINVAL for a bad i.  (Added for `spintol check`.) */
int spt_ncorrelation(const spt_model *m);
int spt_correlation_at(const spt_model *m, int i, int *param_a, int *param_b, double *rho);

/* σ of the parameter for this workspace's parameter values. */
double spt_tolerance_sigma(const spt_data *d, const spt_tolerance *t);

/* First-order statistics (paper Eq. 20, all tolerances together, independent):
 * mean_j = ω_j(b₀), std_j = √(Σ_i (dω_j/db_i)² σ_i²).  domega: n x ntol, column i for
 * tolerance i (as from spt_sensitivity with params = the tolerances' parameters).
 * mean, std: n values each. */
int spt_first_order(const spt_data *d, int ntol, const spt_tolerance *tol,
                    const double *domega, double *mean, double *std);

/* Correlated tolerances: a coefficient between two parameters' tolerances (a model
 * file's `correlation:`).  It is the correlation of their normal scores (a Gaussian
 * copula, which is what Monte Carlo and the quadrature sample): for two normal
 * tolerances the parameters' own correlation; with a uniform one, first order uses the
 * parameters' correlation it implies (ρ√(3/π), or (6/π)asin(ρ/2) for two uniforms).
 * Before finalize, which checks that both parameters have tolerances (SPT_EMODEL at
 * the location set by spt_set_location before this call) and that the matrix over the
 * model's tolerances is positive semi-definite (SPT_EMODEL, with the location set by
 * spt_set_location before the first spt_add_correlation), group by group of
 * tolerances linked by correlations, at most SPT_MAX_CORRELATED in a group. */
int spt_add_correlation(spt_model *m, int param_a, int param_b, double rho);
/* The ntol x ntol correlation matrix of these tolerances (identity plus the model's
 * pairs among them).  SPT_EMODEL if it is not positive semi-definite or |rho| > 1, or
 * if more than SPT_MAX_CORRELATED of them are linked into one group. */
int spt_correlation_matrix(const spt_model *m, int ntol, const spt_tolerance *tol,
                           double *R);

/* First order with everything a designer needs near critical speeds (DESIGN Sec. 6).
 * dlambda: n x ntol (dλ_j/db_i, from spt_sensitivity); R: correlation (NULL:
 * independent).  Outputs (n values each, or NULL): mean and std of ω_j; lambda_std
 * (std of λ_j: finite where dω/db diverges); p_crossed = Φ(-λ_j/σ_λj), the share of
 * parts with λ_j < 0 on d's branch: for d on the branch continued from rest (the
 * stable equilibrium at Ω = 0 followed without escape; the stable one below the
 * critical speed), the share of parts past their own critical speed for mode j; share (n x ntol, row j, column i:
 * the part of Var ω_j due to tolerance i, summing to 1 over i). */
int spt_first_order_stats(const spt_data *d, int ntol, const spt_tolerance *tol,
                          const double *R, const double *dlambda, double *mean,
                          double *std, double *lambda_std, double *p_crossed,
                          double *share);

/* Monte Carlo, the paper's baseline: each sample draws the parameters (normal, or
 * uniform through a Gaussian copula when correlated), solves the equilibrium from the
 * nominal q* and the modes.  One random stream per sample, derived from (seed, sample
 * index), and a sequential reduction: the same seed gives the same bits for any
 * number of threads. */
typedef struct {
    long samples;            /* 3000 (the paper's) */
    unsigned long long seed; /* 1 */
    int threads;             /* 1; 0 = OpenMP's default; at most SPT_MAX_THREADS (and
                                no more are started than there are samples) */
    /* the branch that tells whether a part is past its own critical speed: free
     * coordinates to continue from without the stable-branch escape, normally the
     * branch continued from rest (NULL: the nominal q*) */
    const double *branch_q;
    /* called now and then from the calling thread with the samples done (NULL: none) */
    void (*progress)(void *ctx, long done, long total);
    void *progress_ctx;
} spt_mc_options;

void spt_mc_default_options(spt_mc_options *o);

/* At the equilibrium held by `nominal` (after spt_equilibrium; it is not modified).
 * Outputs n values each (or NULL): mean, std of ω_j, se_std (standard error of that
 * std), crossed (fraction of samples whose branch continued from o->branch_q has
 * λ_j < 0: past their own critical speed).  *failed: samples where the solver failed
 * (left out of the statistics).  SPT_ENOCONV if fewer than two samples solved; the
 * message of a failure is in spt_data_error(nominal), the one thing written there.
 * SPT_EINVAL for fewer than 2 samples, more than SPT_MAX_THREADS threads, or more
 * samples than the results (samples x n doubles) can be held. */
int spt_monte_carlo(const spt_data *nominal, int ntol, const spt_tolerance *tol,
                    const double *R, const spt_mc_options *o, double *mean, double *std,
                    double *se_std, double *crossed, long *failed);

/* The quadrature reference: Gauss-Hermite with `nodes` nodes per tolerance (tensor
 * product: nodes^ntol solves) in standard-normal variables.  For one tolerance, when
 * a mode's critical value of the parameter lies within the distribution, the
 * integral is split there: within 1 of it (in the standard-normal variable) each side
 * is mapped by b = b_c ∓ u², which absorbs the square-root cusp, and integrated by
 * Gauss-Legendre in u, the rest of |z| <= 9 by Gauss-Legendre on panels of width 2
 * (about 10·nodes solves, plus a few to locate b_c).  Where a cusp is likely but the
 * rule is not split (several tolerances, or a critical value that cannot be located),
 * it is also run with 2·nodes - 1 nodes: if the two disagree (relative 1e-6 in a mean
 * or std), *converged = 0, the values must not be used, and spt_data_error(nominal)
 * says why (by how much, which mode, how many tolerances).  *solves: the number of
 * equilibrium solves it took.  SPT_EINVAL when the tensor
 * product would take more than 10^6 solves (then Monte Carlo is cheaper).  A failure's
 * message is in spt_data_error(nominal). */
int spt_quadrature(const spt_data *nominal, int ntol, const spt_tolerance *tol,
                   const double *R, int nodes, double *mean, double *std, int *converged,
                   long *solves);

/* -------------------------------------------------------- critical speeds ---- */

typedef enum {
    SPT_CRIT_INSTABILITY, /* λ_j = 0 on the branch continued from the lowest speed */
    SPT_CRIT_RESONANCE    /* ω_j = order · Ω on the stable equilibrium */
} spt_critical_kind;

typedef struct {
    spt_critical_kind kind;
    int mode;      /* 1-based, ascending frequency */
    double order;  /* engine order K (resonances), 0 for instabilities */
    double omega;  /* the critical speed, rad/s */
    double std;    /* its first-order std from the tolerances, rad/s */
} spt_critical;

typedef struct {
    int steps;        /* bracketing sweep: speeds from a to b (200) */
    double speed_tol; /* Newton on the speed stops at |ΔΩ| <= speed_tol (1e-12 rad/s) */
    int max_iter;     /* Newton iterations per event (50) */
} spt_critical_options;

void spt_critical_default_options(spt_critical_options *o);

/* Every critical speed in [a, b]: where a mode goes unstable (λ_j crosses 0 on the
 * equilibrium branch continued from Ω = a without the stable-branch escape) and where
 * ω_j = K Ω on the stable equilibrium for each of the norder engine orders.  Each is
 * bracketed on a sweep, then found by Newton on Ω with dλ/dΩ from the AD sensitivity,
 * and gets std from dΩ_c/db = -(∂g/∂b)/(∂g/∂Ω) (implicit function theorem).
 * Results sorted by speed into out (at most max_out, *nout the number found, which may
 * exceed max_out); std is NaN where it is not defined (a repeated eigenvalue).  Uses
 * and overwrites d's parameters (Omega) and q.  Returns SPT_OK, or the failure that
 * ended a branch's search early (message in d): the events below it are still in out. */
int spt_critical_speeds(spt_data *d, double a, double b, int norder, const double *orders,
                        int ntol, const spt_tolerance *tol, const spt_critical_options *opts,
                        spt_critical *out, int max_out, int *nout);

/* ------------------------------------------------------------ model files ---- */

/* Load a model file (YAML; the format is docs/model-format.md) and finalize it.
 * Returns the model (free with spt_model_free), or NULL with *status set (SPT_EMODEL,
 * SPT_ENAME, SPT_EDOMAIN, SPT_ENOMEM, SPT_EINVAL when the file cannot be read) and
 * "FILE:LINE:COL: message" in err (at most errlen bytes, always terminated).  A file
 * beyond the limits above (SPT_MAX_FILE_BYTES, SPT_MAX_DEPTH, SPT_MAX_ANCHORS,
 * SPT_MAX_ALIASES, SPT_MAX_NODES) is SPT_EMODEL at the place the limit is crossed; no
 * more than SPT_MAX_FILE_BYTES + 1 bytes are read, from a device or a pipe too.  Time
 * and memory are linear in the size of the file. */
spt_model *spt_load_model(const char *path, int *status, char *err, size_t errlen);
/* The same from text in memory; `name` stands for FILE in messages. */
spt_model *spt_load_model_text(const char *text, size_t len, const char *name,
                               int *status, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif /* SPINTOL_H */
