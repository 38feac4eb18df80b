/*
 * spintol: natural frequencies of spinning multibody mechanisms and their scatter
 * under manufacturing tolerances.
 *
 * The method (../DESIGN.md in the project's shared folder, docs/method.md here):
 * solve the dynamic equilibrium F(q_R; b, Omega) = 0 of an open-tree mechanism that
 * spins at a constant speed, linearize there (M̂, K̂, Ĉ), solve K̂ φ = λ M̂ φ, and
 * differentiate λ with respect to any named parameter b -- totally, through the
 * equilibrium that moves with b; the same for the full problem s²M̂ + sĈ + K̂ with its
 * gyroscopic and damping terms.  Every derivative comes from forward-mode AD.
 *
 * Conventions
 *   - SI units, angles in rad, speeds in rad/s.
 *   - Matrices are column-major, n x n with n = spt_nfree(m): A[i + n*j] = A_ij (a model
 *     with closed loops: see "closed loops" for the sizes of its linearization).
 *   - A model (spt_model) is built once and is read-only after spt_model_finalize():
 *     no call writes it any more, so any number of spt_data workspaces (one per
 *     thread, per sweep, per sample) can share it.  The model owns everything it
 *     returns by pointer; so does the data.
 *   - Every function that can fail returns an spt_status (0 = SPT_OK) and fills an
 *     error record (spt_error: status, line, column, source, text): the model's while
 *     it is built (spt_model_last_error), the workspace's for what a workspace
 *     computes (spt_data_last_error), the caller's for the loader and for the calls
 *     that only read a model.  The library never prints and never aborts.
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
    SPT_ELAPACK,    /* LAPACK reported a failure */
    SPT_EDEFECTIVE, /* a root of the full problem is defective (two roots meet): its
                       derivative does not exist (the others are given) */
    SPT_ELOOP,      /* a closed loop cannot be closed (Gauss-Newton from the initial values) */
    SPT_ERANK       /* the loop constraints change rank: a singular configuration */
} spt_status;

/* A short description of a status code (static string). */
const char *spt_strerror(int status);

/* What went wrong, where: the one error record of the model, the workspaces and the
 * loader (as Jansson's json_error_t).  Fields, not a formatted string: a caller prints
 * "source:line:column: text" itself (leaving out what is 0 or empty), or tests the
 * fields.  A record passed to a function (spt_error *err) is the caller's: written on
 * failure only (the loader also clears it on success), and NULL is allowed. */
#define SPT_ERROR_TEXT 512
#define SPT_ERROR_SOURCE 256
typedef struct {
    int status;                    /* the spt_status, SPT_OK if none */
    int line, column;              /* 1-based position in the source, 0 if unknown */
    char source[SPT_ERROR_SOURCE]; /* the file (or name given for a text), "" if none */
    char text[SPT_ERROR_TEXT];     /* the message, without the location */
} spt_error;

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
#define SPT_MAX_WORKSPACE (4LL << 30)  /* bytes of one spt_data: 4 GiB, about 3750 free
                                          joints (304 n² bytes: its dense n x n matrices
                                          and the full problem's 2n x 2n ones) */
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
 * SPT_EINVAL, SPT_ENOMEM, or SPT_EDOMAIN if it is not finite (division by zero, ...),
 * with the message in err (NULL allowed); the model is not written. */
int spt_expr_value(const spt_model *m, spt_expr e, double omega, double *value,
                   spt_error *err);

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

/* Defaults: revolute about z of the joint frame (axis = 0, 0, 1), parent ground,
 * everything else 0.  Set another axis with spt_joint_set_axis(), which sets all three
 * components: assigning one component by hand keeps the others, z among them. */
void spt_joint_init(spt_joint *j);
/* The joint axis (x, y, z) in the joint frame, all three components (any length;
 * normalised when used).  NULL j is ignored. */
void spt_joint_set_axis(spt_joint *j, spt_expr x, spt_expr y, spt_expr z);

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
 * expressions, at least one free joint.  Returns SPT_OK (and clears the model's error
 * record) or the first problem found (with its source location).  After this,
 * building calls fail with SPT_EINVAL and leave the model, its error record too, as
 * it is: nothing writes a finalized model. */
int spt_model_finalize(spt_model *m);

/* The model's error record: the last failing building call or spt_model_finalize (its
 * source is ""; line and column as set by spt_set_location or the joint, 0 if
 * unknown).  Owned by the model, valid until the model is freed; it changes only in
 * building calls, and stays empty once the model is finalized.  NULL for NULL. */
const spt_error *spt_model_last_error(const spt_model *m);
/* Its text, and its line and column (for callers of earlier versions). */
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

/* The workspace's error record: the last failure of a call on it.  A value that is not
 * finite (or, in spt_validate, not valid) names its joint or body, with that element's
 * line and column in the model's source; other failures have no location; source is
 * "".  Owned by the workspace, valid until spt_data_free; a successful call leaves it
 * as it is, so read it after a failure.  NULL for NULL. */
const spt_error *spt_data_last_error(const spt_data *d);
/* Its text ("" if no call failed yet). */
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
    /* the line search: a step t is accepted when the potential falls by at least
     * armijo · t · |Fᵀdq| (or, near a minimum, the residual norm by armijo · t);
     * at most max_halvings halvings of t (1e-4, 60) */
    double armijo;
    int max_halvings;
    /* K̂ counts as symmetric when max |K̂ - K̂ᵀ| <= symmetry_tol · max(|K̂|, 1e-3 · the
     * force scale) (1e-8); beyond, SPT_EASYM */
    double symmetry_tol;
    /* eigenvalues within cluster_tol · max(|λ|, Ω²) of each other are one repeated
     * eigenvalue (1e-8): their derivatives are the cluster's (DESIGN Sec. 5) */
    double cluster_tol;
    /* |λ| <= singular_tol · max(|λ|, Ω²) is a zero eigenvalue: dq* / db is undefined
     * where the load pushes along it (SPT_ESINGULAR) (1e-12) */
    double singular_tol;
    /* full problem: a root whose |yᴴ(2sM̂ + Ĉ)x| (x, y M̂-normalized) is at most
     * defect_tol · (2 max(|s|, |Ω|) + ‖Φᵀ Ĉ Φ‖_F) is defective (two roots meet), and its
     * derivative is not given (1e-6: the square root of singular_tol, so that with
     * Ĉ = 0 a defective root is a zero eigenvalue) */
    double defect_tol;
    /* closed loops (DESIGN Sec. 9): singular values of Phi_q below rank_tol times the
     * largest count as zero (1e-9); the loops are closed when max |Phi| <= assembly_tol
     * (1 + the size of the mechanism) (1e-12), in at most assembly_iter Gauss-Newton
     * steps (50) */
    double rank_tol;
    double assembly_tol;
    int assembly_iter;
} spt_solve_options;

void spt_solve_default_options(spt_solve_options *o);

/* Solve F(q_R) = 0 from spt_q(d) (Newton with the exact AD Jacobian, line search on
 * the effective potential, escape from unstable equilibria), then linearize and solve
 * the eigenproblem: everything below is then valid.  opts NULL = defaults; the options
 * are kept in d for the calls that follow (spt_linearize, spt_sensitivity,
 * spt_mode_repeated) until the next spt_equilibrium.
 * Returns SPT_OK, SPT_ENOSTEADY, SPT_ENOCONV (q left at the last iterate), SPT_EMASS,
 * SPT_EASYM, SPT_EDOMAIN, SPT_ELAPACK.  With stable_branch (the default) the result is
 * never an unstable equilibrium (SPT_ENOCONV if no stable one is reached); without it,
 * it may be: see spt_n_unstable(). */
int spt_equilibrium(spt_data *d, const spt_solve_options *opts);

/* The steady-state test alone, at d's parameters and spt_q(d), without solving:
 * SPT_OK, or SPT_ENOSTEADY when F, M̂, K̂ or Ĉ change as a prescribed joint turns (a spin
 * axis not parallel to gravity with a mass off the axis; an asymmetric disk spinning in
 * a gimbal, whose linearized system is periodic) or a closed loop opens (one between a
 * spinning body and the ground), with what changes, by how much and in which units in
 * spt_data_error(d).  spintol check runs it at Omega = 1 rad/s.
 * Overwrites M̂ and K̂ (the linearization is no longer valid). */
int spt_steady_state(spt_data *d);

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

/* ------------------------------------------ full (gyroscopic, damped) modes ---- */

/* The full linearized problem (DESIGN Sec. 8)
 *     Q(s) x = (s² M̂ + s Ĉ + K̂) x = 0,   Ĉ = gyroscopic (skew) + damping (symmetric),
 * at the current linearization.  Its 2n roots come in conjugate pairs; n are kept, one
 * per mode: every root with Im s > 0 (one of each pair), and of the real roots (an even
 * number of them) the half with the largest Re s (an overdamped pair gives its slower
 * root, a divergent pair ±σ its growing one).  Modes ascend by damped frequency Im s,
 * then descend by growth rate Re s (so real roots come first, the fastest-growing
 * first): with Ĉ = 0 this is the undamped order, and s_j = i ω_j exactly (ω_j = √λ_j of
 * spt_omega_n), or s_j = √(-λ_j) for a mode with λ_j < 0.  Modes are not tracked: the
 * order is the sorted one at each linearization. */
typedef enum {
    SPT_FULL_STABLE,     /* Im s > 0 and not growing: a (damped) vibration */
    SPT_FULL_OVERDAMPED, /* s real and not growing: creeps back without vibrating (s = 0
                            at a critical speed counts here) */
    SPT_FULL_FLUTTER,    /* Im s > 0, Re s > 0: a growing vibration */
    SPT_FULL_DIVERGENCE  /* s real, s > 0: grows without vibrating */
} spt_full_kind;

/* Solve the full problem at the current linearization (after spt_equilibrium or
 * spt_linearize, at the same spt_q(d)): the 2n x 2n first-order matrix written in the
 * undamped modes' basis (right and left vectors), by LAPACK dgeev, or where no joint
 * has a damper and K̂ is positive definite (the matrix is then skew-symmetric) by a
 * skew tridiagonal reduction and a bidiagonal SVD (at n = 32 a quarter of the cost).
 * With closed loops n here is spt_ndof(d), the problem that of the independent
 * directions, and the vectors have a component for every joint (see spt_add_loop).
 * A root grows when Re s > stability_tol · max(|s|, |Ω|) (complex) or
 * s > √stability_tol · max(|s|, |Ω|) (real: s² = -λ when Ĉ = 0, the undamped test).  Ĉ is the one of the linearization:
 * with the solve option gyro = 0 it is 0 and this is the undamped problem.  Overwrites
 * only the results below (valid until the next linearization); does not allocate.
 * SPT_OK, SPT_EINVAL (no linearization at spt_q(d)), SPT_ELAPACK. */
int spt_full_modes(spt_data *d);

/* The results of the last spt_full_modes on d, in arrays owned by d (zeros before the
 * first; overwritten by the next).  The roots, n of them: 2n values, (Re s_j, Im s_j)
 * for mode j (the layout of C99's double complex), Im s_j >= 0. */
const double *spt_full_s(const spt_data *d);
/* Damped frequencies Im s_j, rad/s (0 for a real root), n values. */
const double *spt_full_freq(const spt_data *d);
/* Growth rates Re s_j, 1/s (> 0: unstable), n values. */
const double *spt_full_growth(const spt_data *d);
/* Damping ratios ζ_j = -Re s_j / |s_j| (1 for a decaying real root, -1 for a growing
 * one, 0 for s = 0), n values. */
const double *spt_full_zeta(const spt_data *d);
/* Mode vectors, n x n complex (with closed loops spt_nfree x spt_ndof), column-major,
 * (re, im) interleaved: component i of mode j is V[2(i + n j)] + i V[2(i + n j) + 1] with
 * n = spt_nfree.  left = 0: right vectors x_j (Q(s_j) x_j = 0),
 * x_jᴴ M̂ x_j = 1, largest |component| real positive (the first of equal ones); left = 1:
 * left vectors y_j (y_jᴴ Q(s_j) = 0), normalized the same way.  For Ĉ skew (no
 * damping) and Im s_j > 0, y_j = x_j; with Ĉ = 0, x_j = y_j = φ_j of spt_modes. */
const double *spt_full_vectors(const spt_data *d, int left);
/* The kind of mode j (1-based): an spt_full_kind, or -1 for a bad j or before
 * spt_full_modes at this linearization. */
int spt_full_mode_kind(const spt_data *d, int j);
/* Modes that grow (flutter or divergence), at the last spt_full_modes. */
int spt_full_n_unstable(const spt_data *d);
/* 1 if mode j's root (1-based) is defective: two roots meet there (the onset of
 * flutter, critical damping, a zero root with λ = 0), yᴴ(2sM̂ + Ĉ)x vanishes
 * (defect_tol of the solve options) and ds/db does not exist; 0 otherwise (and for a
 * bad j). */
int spt_full_mode_defective(const spt_data *d, int j);
/* 1 if mode j (1-based) is one of a cluster of (semi-simple) repeated roots, within
 * cluster_tol · max(|s|, |Ω|) of each other: its derivatives are the cluster's
 * (directional ones, ascending by dfreq), not those of a smooth function. */
int spt_full_mode_repeated(const spt_data *d, int j);
/* 1 if mode j (1-based) is repeated and its cluster splits to first order for some
 * variable of the last spt_full_sensitivity at this solve (the cluster's derivative
 * matrix -(YᴴQ_sX)⁻¹(YᴴQ'X) is not a multiple of the identity: the sorted roots have a
 * kink, first-order statistics of them are not defined); 0 for a simple root and for a
 * cluster that moves together (identical arms with one shared tolerance, a symmetric
 * rotor at rest with a tolerance on its springs).  Before any spt_full_sensitivity at
 * this solve, spt_full_mode_repeated(d, j).  (Added for the command's first order.) */
int spt_full_mode_splits(const spt_data *d, int j);

/* Total sensitivities of the full problem's roots (DESIGN Sec. 8), after spt_full_modes
 * at this linearization, with respect to nvar parameters (indices; 0 = Omega):
 *     ds_j/db = -y_jᴴ (s_j² M̂' + s_j Ĉ' + K̂') x_j / y_jᴴ (2 s_j M̂ + Ĉ) x_j,
 * the primes total derivatives through the moving equilibrium (dq* / db as in
 * spt_sensitivity), each product one or two hyper-dual passes of the inverse dynamics
 * (where Ĉ = 0 and no damper moves, a simple root's is the undamped dλ/db: none after
 * spt_sensitivity along the same parameters at this linearization, the same bits).
 * Outputs n x nvar column-major, or NULL: dq (dq* / db_i), dgrowth (d Re s_j / db_i),
 * dfreq (d Im s_j / db_i), dzeta (dζ_j / db_i; 0 for a real root); with closed loops dq
 * is spt_nfree x nvar and the others spt_ndof x nvar, and the derivatives include the
 * moving null space of the loops (DESIGN Sec. 9).  A cluster of
 * repeated roots gets the eigenvalues of its projected derivative (as spt_sensitivity).
 * Returns SPT_OK; SPT_EDEFECTIVE when some root is defective: its entries are NaN
 * (spt_full_mode_defective says which), every other entry is valid; SPT_EINVAL (no
 * spt_full_modes at this linearization, a bad index), SPT_ESINGULAR (the equilibrium
 * must move but K̂ is singular), SPT_EDOMAIN, SPT_ELAPACK.  Writes only the outputs and
 * scratch (the full modes stay valid); does not allocate. */
int spt_full_sensitivity(spt_data *d, int nvar, const int *params, double *dq,
                         double *dgrowth, double *dfreq, double *dzeta);
/* The same with dq* / db given (n x nvar, column i for params[i]: spt_sensitivity's dq
 * at this linearization), not computed again: the same bits at less cost when both
 * problems' sensitivities are wanted.  SPT_EINVAL also for dq NULL with nvar > 0.  With
 * closed loops dq is computed all the same (the constraint forces' dμ/db come with it). */
int spt_full_sensitivity_given(spt_data *d, int nvar, const int *params, const double *dq,
                               double *dgrowth, double *dfreq, double *dzeta);

/* ∂Ĉ/∂b at fixed q (n x n, caller's) at the current spt_q(d): a hyper-dual pass per
 * column.  SPT_OK, SPT_EINVAL (NULL, a bad index, a model with closed loops, whose
 * reduced Ĉ also moves with the null space), SPT_EDOMAIN. */
int spt_partial_C(spt_data *d, int param, double *dC);
/* dĈ/db through the moving equilibrium (n x n, caller's), dq given (dq* / db, e.g. from
 * spt_sensitivity) or NULL to compute it: then it linearizes at spt_q(d) (so the full
 * modes must be solved again) and may fail as spt_linearize and spt_sensitivity do. */
int spt_total_C(spt_data *d, int param, const double *dq, double *dC);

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

/* 1 if mode j (1-based) is one of a cluster of repeated eigenvalues (within cluster_tol
 * of the solve options, 1e-8, of the largest |λ|, or of Ω²).  Its derivatives are the cluster's (directional, ascending),
 * but ω_j is not a smooth function of the parameters there (the sorted eigenvalues
 * have a kink), so first-order statistics of it are not defined. */
int spt_mode_repeated(const spt_data *d, int j);

/* 1 if mode j (1-based) is repeated and its cluster splits to first order for some
 * variable of the last spt_sensitivity call at this linearization (the cluster's
 * derivative matrix is not a multiple of the identity: the sorted frequencies have a
 * kink, first-order statistics of ω_j are not defined); 0 for a simple mode and for a
 * cluster that moves together (identical arms with one shared tolerance), where the
 * derivatives and first order are valid.  Before any spt_sensitivity at this
 * linearization, spt_mode_repeated(d, j). */
int spt_mode_splits(const spt_data *d, int j);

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

/* ----------------------------------------------------------- closed loops ---- */

/* Closed kinematic loops (DESIGN Sec. 9): the tree of bodies and joints is cut at one
 * point per loop, and the loop adds constraint equations Phi(q) = 0 on the tree's free
 * coordinates.  A ball loop makes two points coincide (3 equations); a hinge loop makes
 * them coincide and keeps two axes parallel (5 equations).  Planar loops written in 3-D
 * give dependent equations: the rank r of Phi_q is found numerically (SVD, relative
 * tolerance rank_tol) and the mechanism keeps n - r degrees of freedom.
 *
 * With loops, q (spt_q, spt_nfree values) is still every free tree coordinate, the
 * dependent ones included; the equilibrium solves the KKT system F + Phi_qᵀ mu = 0,
 * Phi = 0 (mu: the constraint forces) and the linearization lives on the
 * spt_ndof(d) = n - r independent directions N (an orthonormal basis of null(Phi_q)):
 * M̂ = NᵀMN, Ĉ = NᵀCN, K̂ = NᵀHN with H = ∂F/∂q + Σ mu_k ∂²Phi_k/∂q².  So spt_lambda,
 * spt_omega_n have spt_ndof(d) values, spt_mass_matrix, spt_stiffness_matrix and
 * spt_gyro_matrix are spt_ndof(d) x spt_ndof(d), and spt_modes is n x spt_ndof(d): column
 * j the mode shape in the tree coordinates, x_j = N phi_j (x_jᵀ M x_j = 1, largest
 * component positive).  spt_sensitivity: dq is n x nvar, dlambda and domega are
 * spt_ndof(d) x nvar.  The full problem likewise: spt_ndof(d) roots, vectors
 * n x spt_ndof(d), spt_full_sensitivity as spt_sensitivity; the tracker compares shapes
 * in the tree coordinates.  For a tree all of this is n.  spt_linearize closes the loops at
 * spt_q(d) first; spt_residual is the tree's F, without Phi_qᵀ mu. */

typedef enum { SPT_LOOP_BALL, SPT_LOOP_HINGE } spt_loop_type;

/* One loop closure between a point of `body` and a point of `to` (another body, or
 * SPT_GROUND).  Fill with spt_loop_init(), then set what differs. */
typedef struct {
    const char *name;         /* unique among loops; copied */
    spt_loop_type type;
    int body;                 /* a body (>= 1) */
    spt_expr at[3];           /* the point in body's frame, m */
    int to;                   /* the other body, or SPT_GROUND */
    spt_expr to_at[3];        /* the point in to's frame (the world for the ground), m */
    spt_expr axis[3];         /* hinge: an axis fixed in body (any length, not zero) */
    spt_expr to_axis[3];      /* hinge: the axis fixed in `to` that stays parallel to it */
    int line, col;            /* source location for messages (0 = unknown) */
} spt_loop;

/* Defaults: a ball loop from body 1 to the ground, both points at the origin, no axes. */
void spt_loop_init(spt_loop *l);
/* Add a loop (before finalize); returns its index (>= 0) or a negative status:
 * -SPT_ENAME (duplicate name), -SPT_EINVAL (a body that does not exist, a bad handle),
 * -SPT_EMODEL (a loop from a body to itself, a hinge without axes). */
int spt_add_loop(spt_model *m, const spt_loop *l);
int spt_nloop(const spt_model *m);
/* Loop i as added (its name owned by the model); NULL if out of range. */
const spt_loop *spt_loop_at(const spt_model *m, int i);
/* The number of constraint equations: 3 per ball loop, 5 per hinge loop. */
int spt_nconstraint(const spt_model *m);

/* The degrees of freedom of a workspace: the number of modes (spt_nfree for a tree).
 * For a loop model n - r, with r the rank of Phi_q at the initial configuration:
 * the joints' initial values closed by spt_assemble at the nominal parameters when the
 * workspace is created (if they cannot be closed, at the initial values as they are).
 * Every linearization checks that the rank is still r: where it is not (a singular
 * configuration: a toggle, a folded linkage) the call fails with SPT_ERANK instead of
 * giving frequencies of the wrong problem. */
int spt_ndof(const spt_data *d);
/* r, the rank of Phi_q the degrees of freedom are counted with (0 for a tree). */
int spt_constraint_rank(const spt_data *d);
/* Close the loops from spt_q(d): Gauss-Newton with minimum-norm steps to Phi = 0
 * (spt_equilibrium and spt_linearize do it first).  SPT_OK (always, for a tree),
 * SPT_ELOOP naming the loop that cannot be closed and its residual (with the loop's
 * source location) in the workspace's error record, or SPT_EDOMAIN. */
int spt_assemble(spt_data *d);
/* Phi at spt_q(d) (spt_nconstraint values; point equations in m, axis equations
 * dimensionless).  SPT_OK, SPT_EINVAL, SPT_EDOMAIN. */
int spt_constraint_residual(spt_data *d, double *phi);
/* The constraint forces mu of the last linearization (spt_nconstraint values, loop by
 * loop), the minimum-norm solution of Phi_qᵀ mu = -F: for a loop's point equations the
 * force `to` exerts on `body` at the point is -mu (N, world axes; +mu acts on `to`); a
 * hinge's two axis equations carry the moment that keeps the axes parallel (N m).  NULL
 * for a tree. */
const double *spt_constraint_forces(const spt_data *d);
/* Total derivatives dmu/db (spt_nconstraint x nvar, column-major) at the current
 * equilibrium, through the moving equilibrium (implicit function theorem on the KKT
 * system).  The same returns as spt_sensitivity; SPT_EINVAL for a tree. */
int spt_constraint_force_sensitivity(spt_data *d, int nvar, const int *params, double *dmu);

/* ---------------------------------------------------- branch continuation ---- */

/* An equilibrium branch followed along the speed Omega without the stable-branch escape
 * (DESIGN Sec. 2 and 6): "the branch continued from rest", on which p_crossed, Monte
 * Carlo's crossing count and the onsets of instability are measured.  Each step
 * predicts q + (dq* / dΩ) ΔΩ (the tangent from spt_sensitivity with respect to Omega,
 * parameter 0), corrects by plain Newton (spt_equilibrium, stable_branch = 0) and
 * adapts ΔΩ: doubled after a fast correction, halved after a failed one, and the
 * branch is lost when a step of min_step fails.  The branch owns its workspace
 * (allocated by spt_branch_create; stepping does not allocate). */
typedef struct spt_branch spt_branch;

typedef struct {
    double first_step;     /* the first ΔΩ tried from a new start, rad/s (0.5) */
    double max_step;       /* the largest ΔΩ, rad/s (INFINITY: no limit) */
    double min_step;       /* a failed step this short loses the branch, rad/s (1e-6) */
    int fast_iter;         /* a correction in at most this many Newton iterations
                              doubles the next step (4) */
    int max_iter;          /* Newton iterations of one correction (20) */
    double max_correction; /* a correction further than max_correction (1 + max|q|)
                              from the prediction is refused unless it converged fast
                              (it may have jumped to another branch) (0.1) */
    spt_solve_options solve; /* the corrector's tolerances (spt_solve_default_options;
                                stable_branch is ignored: 0 on the branch, 1 for the
                                stable equilibrium of spt_branch_sweep_point) */
} spt_branch_options;

void spt_branch_default_options(spt_branch_options *o);

/* A branch for a finalized model, with default options and no start yet.  NULL if out
 * of memory or the model is not finalized. */
spt_branch *spt_branch_create(const spt_model *m);
/* Free a branch and its workspace.  NULL is allowed. */
void spt_branch_free(spt_branch *b);
/* Options for the next steps (copied).  SPT_EINVAL for non-positive steps or
 * iterations, min_step > first_step or max_step, or a negative max_correction. */
int spt_branch_set_options(spt_branch *b, const spt_branch_options *o);

/* Start on the stable equilibrium at rest (Omega = 0), solved from the joints' initial
 * values, with the other parameter values of `like` (NULL: the nominal ones; its speed
 * and q are not used).  SPT_OK, SPT_EINVAL (like of another model) or the solver's
 * failure (then the branch has no start). */
int spt_branch_set_rest(spt_branch *b, const spt_data *like);
/* Start at the parameter values, speed and q of `from`, corrected there by plain
 * Newton (at once when from holds an equilibrium, stable or not).  The same returns. */
int spt_branch_set(spt_branch *b, const spt_data *from);

/* Continue the branch from where it is to the speed omega (either way), in adaptive
 * steps.  SPT_OK: the branch is at omega, its workspace solved and linearized there
 * (as after spt_equilibrium).  Otherwise the branch stays at the last speed it
 * reached (spt_branch_omega) with that point solved, and the message says why:
 * SPT_EINVAL (omega not finite, no start), SPT_EDOMAIN (the model is not defined at
 * omega), or the corrector's failure where a step of min_step failed (the branch is
 * lost there: a fold, a singular K̂, a runaway). */
int spt_branch_step_to(spt_branch *b, double omega);

/* The branch's workspace, for the queries of the sections above (q, λ, modes, M̂, K̂,
 * Ĉ); owned by the branch, valid until its next call.  NULL for NULL. */
const spt_data *spt_branch_data(const spt_branch *b);
double spt_branch_omega(const spt_branch *b);          /* the speed reached */
const double *spt_branch_q(const spt_branch *b);       /* q_R there (n) */
const double *spt_branch_lambda(const spt_branch *b);  /* λ_j there (n, ascending) */
/* The status of the last start or step: SPT_OK when the branch is at the speed last
 * asked for; SPT_EINVAL before any start. */
int spt_branch_status(const spt_branch *b);
/* Steps the last spt_branch_step_to took (accepted corrections). */
int spt_branch_steps(const spt_branch *b);
/* The last error of the branch or its workspace (owned by it). */
const char *spt_branch_error(const spt_branch *b);
/* spt_sensitivity at the branch's point (the same outputs and returns): the dλ/db of
 * spt_first_order_stats' p_crossed on the branch. */
int spt_branch_sensitivity(spt_branch *b, int nvar, const int *params, double *dq,
                           double *dlambda, double *domega);

/* One speed of a sweep: the stable equilibrium in `stable` (solved from its q: a sweep
 * continues from the previous speed) and the branch continued from rest (started by
 * the first call from rest with stable's parameter values, if it has no start).  While
 * the two are the same point (below the first critical speed) one continuation step
 * serves both and stable gets a copy; where the branch goes unstable (or is lost)
 * they part for good, and each is continued on its own.  A sweep row then measures
 * p_crossed, and Monte Carlo's crossing count (spt_mc_options.branch_q), on the
 * branch when spt_branch_parted(b) and spt_branch_status(b) == SPT_OK, on stable
 * otherwise.  Returns the stable solve's status (message in stable). */
int spt_branch_sweep_point(spt_branch *b, spt_data *stable, double omega);
/* 1 once the branch continued from rest and the stable equilibrium of the sweep
 * points have parted (or did not coincide at the first point), else 0.  A new start
 * (spt_branch_set, spt_branch_set_rest) compares them again at the next point. */
int spt_branch_parted(const spt_branch *b);

/* ---------------------------------------------------------- mode tracking ---- */

/* Each mode's identity along a sweep (DESIGN Sec. 8, docs/method.md "Mode tracking").
 * The modes of a point are sorted by frequency, so where two frequencies cross the
 * sorted order swaps; a tracker follows each mode by its shape instead.  At each new
 * point it matches the previous point's tracked modes to this point's sorted ones as an
 * assignment (each mode once: exhaustive search for small n, the Hungarian algorithm
 * beyond; never greedy) on the cost
 *     (1 - MAC) + predictor_weight · ρ,
 * MAC(a, b) = |x_aᴴ M̂ x_b|² / ((x_aᴴ M̂ x_a)(x_bᴴ M̂ x_b)) between the previous shape and
 * this one (M̂ of this point), and ρ = |s - s_pred| / (|s - s_pred| + |s - s_prev|) how
 * far this root is from the prediction s_pred = s_prev + h ds/dΩ against how far it has
 * moved (0: on the prediction; 1/2: no better than standing still).  A repeated root (a
 * cluster: a symmetric rotor at rest, a crossing met exactly) is matched by its
 * subspace: MAC becomes the mean cos² of the principal angles between the cluster's
 * span and the previous shape's (or cluster's), and the tracked shapes carried on are
 * the previous shapes projected into the cluster, so the next point can tell them apart
 * again; within a cluster, modes take the sorted places in the order of their slopes.
 *
 * Refinement: a match is ambiguous when swapping the targets of two modes costs less
 * than `margin`, or a matched MAC is below min_mac; then the tracker solves the midpoint of the step itself (in its own
 * workspace, from the previous point's q advanced along dq* / dΩ) and matches the two
 * halves, down to min_step.  A swap of two modes' sorted order (a crossing) is
 * confirmed the same way until the step holding it is at most crossing_step: a
 * crossing is a crossing at any sweep step, and a veering (two coupled modes whose
 * frequencies approach and turn away while their shapes exchange) is resolved at the
 * scale of its width.  Convention at a veering: a tracked mode follows its shape
 * continuously, step by refined step, so through a veering it stays on its own smooth
 * frequency curve (the curves of a veering never cross) and leaves with the shape the
 * other mode came in with; only modes whose frequencies truly cross (their shapes stay
 * apart: MAC ≈ 1 across) exchange sorted places.  A veering narrower than crossing_step
 * counts as a crossing.
 *
 * Use: one tracker per sweep; at each speed, after the caller has solved the point (the
 * equilibrium, and spt_full_modes unless the tracker follows the undamped modes),
 * spt_tracker_step; then spt_tracker_perm (or spt_tracker_apply) says where each
 * tracked mode is among the sorted ones.  A speed that failed is simply not stepped:
 * the next step bridges the gap.  Tracked modes are numbered by the sorted order at the
 * first point. */
typedef struct spt_tracker spt_tracker;

typedef struct {
    int undamped;            /* 0: track the full modes (spt_full_modes, s, x_j); 1: the
                                undamped ones (λ_j, φ_j; s = i ω_j of spt_omega_n) (0) */
    double margin;           /* a match is clear when exchanging the targets of any two
                                modes (not within one cluster) raises the cost by at
                                least this (0.5) ... */
    double min_mac;          /* ... and every matched MAC is at least this (0.8): the
                                shapes moved little over the step */
    double predictor_weight; /* weight of ρ against 1 - MAC (0.5) */
    double min_step;         /* no refinement below this step, rad/s: an ambiguous match
                                is then accepted and flagged (1e-6) */
    double crossing_step;    /* a crossing is confirmed on a step at most this long, rad/s
                                (1e-4) */
    int max_refine;          /* midpoints solved in one spt_tracker_step, at most (200) */
    int exhaustive_max;      /* exhaustive assignment up to this many modes (at most 10),
                                the Hungarian algorithm beyond (6); the two agree */
    spt_solve_options solve; /* the midpoints' equilibrium: the options the sweep solves
                                with (spt_solve_default_options; the steady-state check
                                is skipped: the caller's points have it) */
} spt_track_options;

void spt_track_default_options(spt_track_options *o);

/* A tracker for a finalized model, with default options and no point yet; it owns a
 * workspace for the midpoints.  NULL if out of memory or the model is not finalized. */
spt_tracker *spt_tracker_create(const spt_model *m);
/* Free a tracker.  NULL is allowed. */
void spt_tracker_free(spt_tracker *t);
/* Options (copied).  SPT_EINVAL for a negative margin or weight, min_mac outside [0, 1],
 * non-positive steps, crossing_step < min_step, negative counts, exhaustive_max > 10. */
int spt_tracker_set_options(spt_tracker *t, const spt_track_options *o);
/* Forget the points: the next step starts a new sweep. */
void spt_tracker_reset(spt_tracker *t);

/* Track into the point held by d, a workspace of the tracker's model: its equilibrium
 * (spt_equilibrium or spt_branch_sweep_point) at the speed spt_get_param(d, 0), and
 * (unless o.undamped) its full modes (spt_full_modes) at that linearization.  The other
 * parameters are those of the sweep (the midpoints use d's).  The first step after
 * create or reset numbers the modes in sorted order; each later one matches the
 * previous point to this one, solving midpoints where needed.  Calls spt_full_sensitivity
 * (or spt_sensitivity) on d with respect to Omega for the slopes ds/dΩ: d's modes stay
 * valid, its sensitivity scratch is overwritten, and so (undamped) is what
 * spt_mode_splits says, so call this before the sensitivities it is read from.
 * Returns SPT_OK (also when a match stayed ambiguous or a midpoint could not be solved:
 * see the flags and spt_tracker_error), or SPT_EINVAL (NULL, a workspace of another
 * model, no modes at d's state) with the message in d; then the tracker is as it was.
 * Does not allocate. */
int spt_tracker_step(spt_tracker *t, spt_data *d);

/* The permutation at the last point: perm[j] = the 0-based sorted index (into
 * spt_full_freq, spt_full_s, spt_full_vectors' columns, ...; with undamped, spt_lambda,
 * spt_omega_n, spt_modes) of tracked mode j (n values).  Identity before the first
 * step.  Owned by the tracker.  NULL for NULL. */
const int *spt_tracker_perm(const spt_tracker *t);
/* tracked (n x ncol, column-major) = sorted with its rows permuted: row j of tracked is
 * row perm[j] of sorted, for per-mode columns such as frequencies (ncol = 1) or
 * derivatives (ncol = nvar).  sorted and tracked must not overlap.  SPT_EINVAL for NULL
 * or ncol < 0. */
int spt_tracker_apply(const spt_tracker *t, int ncol, const double *sorted, double *tracked);

/* What happened to tracked mode j (0-based) at the last step: a mask of */
#define SPT_TRACK_CROSSED 1   /* its frequency crossed another tracked mode's: their
                                 sorted places changed over the step */
#define SPT_TRACK_AMBIGUOUS 2 /* the match stayed ambiguous (min_step or max_refine
                                 reached, or a midpoint could not be solved): from here
                                 its identity may be another mode's */
#define SPT_TRACK_REPEATED 4  /* one of a cluster of repeated roots at this point: its
                                 place within the cluster is by slope */
int spt_tracker_flags(const spt_tracker *t, int j);
/* The MAC (subspace MAC in a cluster) of tracked mode j's match at the last step, the
 * lowest over its refined sub-steps (1 at the first point); NaN for a bad j. */
double spt_tracker_mac(const spt_tracker *t, int j);
/* Midpoints solved by the last step. */
int spt_tracker_refinements(const spt_tracker *t);
/* Points tracked since create or reset (the caller's, not the midpoints). */
int spt_tracker_points(const spt_tracker *t);
/* What the last step noted: why a match stayed ambiguous, a midpoint that could not be
 * solved ("" if nothing); owned by the tracker. */
const char *spt_tracker_error(const spt_tracker *t);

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
 * mean, std: n values each.  d is only read; a failure's text goes to err (the
 * caller's record, or NULL). */
int spt_first_order(const spt_data *d, int ntol, const spt_tolerance *tol,
                    const double *domega, double *mean, double *std, spt_error *err);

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
 * pairs among them).  SPT_EINVAL, SPT_ENOMEM, or SPT_EMODEL if it is not positive
 * semi-definite or more than SPT_MAX_CORRELATED of them are linked into one group,
 * with the message and the location of the model's correlations in err
 * (NULL allowed). */
int spt_correlation_matrix(const spt_model *m, int ntol, const spt_tolerance *tol,
                           double *R, spt_error *err);

/* First order with everything a designer needs near critical speeds (DESIGN Sec. 6).
 * dlambda: n x ntol (dλ_j/db_i, from spt_sensitivity); R: correlation (NULL:
 * independent).  Outputs (n values each, or NULL): mean and std of ω_j; lambda_std
 * (std of λ_j: finite where dω/db diverges); p_crossed = Φ(-λ_j/σ_λj), the share of
 * parts with λ_j < 0 on d's branch: for d on the branch continued from rest (the
 * stable equilibrium at Ω = 0 followed without escape, spt_branch_sweep_point; the
 * stable one below the critical speed), the share of parts past their own critical
 * speed for mode j; share (n x ntol, row j, column i:
 * the part of Var ω_j due to tolerance i, summing to 1 over i).  d is only read;
 * SPT_EINVAL for bad tolerances with the text in err (the caller's record, or NULL). */
int spt_first_order_stats(const spt_data *d, int ntol, const spt_tolerance *tol,
                          const double *R, const double *dlambda, double *mean,
                          double *std, double *lambda_std, double *p_crossed,
                          double *share, spt_error *err);

/* The same first-order std for one quantity y_j per mode (n = spt_ndof(d) of them, fewer
 * than the coordinates with closed loops) given their derivatives dy (n x ntol,
 * column i = dy_j/db_i for tolerance i: e.g. dfreq of spt_full_sensitivity, the full
 * problem's damped frequencies): std_j = √(sᵀ R s) with s_i = (dy_j/db_i) σ_i, the
 * quadratic form of spt_first_order_stats (R NULL: independent).  share (n x ntol, or
 * NULL): the part of Var y_j due to tolerance i, as there.  A mode whose row of dy is not
 * finite (a defective root's NaN) gets NaN in std and share.  d is only read (the σ of
 * relative tolerances come from its parameter values); SPT_EINVAL for bad tolerances
 * with the text in err (the caller's record, or NULL). */
int spt_first_order_std(const spt_data *d, int ntol, const spt_tolerance *tol, const double *R,
                        const double *dy, double *std, double *share, spt_error *err);

/* Which eigenproblem a statistic samples (DESIGN Sec. 8): the undamped K̂ φ = λ M̂ φ, whose
 * ω_j = √λ_j (spt_omega_n, the paper's Eq. 16) ignore Ĉ, or the full one
 * (s² M̂ + s Ĉ + K̂) x = 0, whose damped frequencies Im s_j (spt_full_freq) need Ĉ and
 * spt_full_modes in every sample.  The library's options default to the undamped
 * problem, so existing callers keep their results bit for bit; the command's default is
 * the full one (--problem). */
typedef enum {
    SPT_PROBLEM_UNDAMPED = 0, /* ω_j = √λ_j: the paper's Eq. 16 */
    SPT_PROBLEM_FULL          /* freq_j = Im s_j of the full problem */
} spt_problem;

/* A statistics workspace for one model: a solver workspace per thread and the scratch of
 * Monte Carlo and the quadrature, kept across calls and speeds (create one for a sweep,
 * not one per speed), and the error record of its last failing call.  One caller at a
 * time: spt_monte_carlo runs its threads inside it.  NULL if out of memory or the model
 * is not finalized. */
typedef struct spt_stats spt_stats;
spt_stats *spt_stats_create(const spt_model *m);
void spt_stats_free(spt_stats *w);
/* The failure of the last call on w that failed (owned by w; status SPT_OK if none). */
const spt_error *spt_stats_error(const spt_stats *w);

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
     * branch continued from rest (spt_branch_q once spt_branch_parted; NULL: the
     * nominal q*) */
    const double *branch_q;
    /* called now and then from the calling thread with the samples done (NULL: none) */
    void (*progress)(void *ctx, long done, long total);
    void *progress_ctx;
    /* the frequency sampled: SPT_PROBLEM_UNDAMPED (ω_j, Ĉ not formed: the default) or
     * SPT_PROBLEM_FULL (Im s_j: each sample forms Ĉ and solves spt_full_modes); the
     * crossing count stays the stiffness eigenvalues' (λ_j < 0) either way */
    spt_problem problem;
} spt_mc_options;

void spt_mc_default_options(spt_mc_options *o);

/* At the equilibrium held by `nominal` (after spt_equilibrium; it is not modified),
 * in the statistics workspace w of the same model.  Outputs n values each (or NULL):
 * mean, std of ω_j over the parts that have an equilibrium, se_std (standard error of
 * that std), crossed (fraction of the parts past their own critical speed for mode j:
 * λ_j < 0 on the branch continued from o->branch_q, or, for mode 1, no equilibrium at
 * all).  *lost: parts with no equilibrium (both the continued branch and the stable
 * solve fail to converge: a branch ends only where K̂ is singular or at infinity, so
 * such a part is past its critical speed); counted in crossed, not in mean and std.
 * *failed: samples where the solver failed otherwise (a value not finite, a mass
 * matrix not positive definite, ...), left out of everything.  SPT_EINVAL for bad
 * arguments (fewer than 2 samples, more than SPT_MAX_THREADS threads, more samples than
 * the results, samples x n doubles, can be held), SPT_ENOMEM, SPT_ENOCONV if fewer than
 * two parts have an equilibrium; the message is in spt_stats_error(w). */
int spt_monte_carlo(spt_stats *w, const spt_data *nominal, int ntol, const spt_tolerance *tol,
                    const double *R, const spt_mc_options *o, double *mean, double *std,
                    double *se_std, double *crossed, long *lost, long *failed);

/* Monte Carlo in pieces, for a caller that spreads the samples over processes (the
 * command's MPI build, src/cli/parallel.c): spt_monte_carlo is exactly
 * spt_monte_carlo_block over samples 0 .. N - 1 followed by spt_monte_carlo_reduce, and
 * sample s draws from the stream (seed, s) whoever computes it, so blocks computed
 * anywhere and reduced in sample order give spt_monte_carlo's bits. */

/* A sample's status in spt_monte_carlo_block's status array when the part has no
 * equilibrium at all (the other values are spt_status codes, all >= 0). */
#define SPT_MC_LOST (-1)

/* Samples first .. first + count - 1 of the run spt_monte_carlo makes with these
 * arguments (o->samples is not used), on o->threads threads, into caller-owned rows:
 * values (count x n, n = spt_ndof(nominal)): values[n*k + j] is ω_(j+1) of sample
 * first + k, NaN when it has none; crossed (count x n): 1 where that sample is past its
 * own critical speed for mode j + 1 (spt_monte_carlo's crossing count); status (count):
 * SPT_OK, SPT_MC_LOST (no equilibrium) or the solver's failure.  o->progress gets
 * (done, count).  count 0 does nothing.  SPT_EINVAL (the arguments of spt_monte_carlo,
 * first < 0, count < 0, NULL arrays), SPT_ENOMEM; the message is in
 * spt_stats_error(w). */
int spt_monte_carlo_block(spt_stats *w, const spt_data *nominal, int ntol,
                          const spt_tolerance *tol, const double *R, const spt_mc_options *o,
                          long first, long count, double *values, unsigned char *crossed,
                          int *status);

/* The statistics of N >= 2 samples from spt_monte_carlo_block, every row in sample order
 * (pieces concatenated): the outputs and returns of spt_monte_carlo (mean, std, se_std,
 * crossed_out: n values each, or NULL; lost, failed: or NULL), bit for bit.  n: the
 * modes (spt_ndof of the nominal workspace).  Only reads the arrays; SPT_EINVAL for
 * bad arguments, SPT_ENOCONV if fewer than two parts have an equilibrium; the message
 * is in spt_stats_error(w). */
int spt_monte_carlo_reduce(spt_stats *w, int n, long N, const double *values,
                           const unsigned char *crossed, const int *status, double *mean,
                           double *std, double *se_std, double *crossed_out, long *lost,
                           long *failed);

/* Options of the quadrature reference. */
typedef struct {
    int nodes;            /* Gauss nodes per tolerance, 1..200 (12) */
    double z_max;         /* the standard-normal variables are integrated over |z| <= z_max
                             (9: the tails beyond hold 2e-19) */
    double root_tol;      /* a part's critical value z_c counts as found within root_tol
                             of the root in z (1e-6); else no split */
    double agreement_tol; /* several tolerances across a cusp: the rules with nodes and
                             2·nodes - 1 nodes must agree to this relative difference in
                             every mean and std (1e-6), or *converged = 0 */
    double max_solves;    /* refuse a tensor product of more solves (1e6) */
    spt_problem problem;  /* the frequency integrated: SPT_PROBLEM_UNDAMPED (ω_j, the
                             default) or SPT_PROBLEM_FULL (Im s_j, each node with Ĉ and
                             spt_full_modes); the split points stay those of λ_j */
} spt_quad_options;

void spt_quad_default_options(spt_quad_options *o);

/* The quadrature reference: Gauss-Hermite with o->nodes nodes per tolerance (tensor
 * product: nodes^ntol solves) in standard-normal variables.  For one tolerance, when
 * a mode's critical value of the parameter lies within the distribution, the
 * integral is split there: within 1 of it (in the standard-normal variable) each side
 * is mapped by b = b_c ∓ u², which absorbs the square-root cusp, and integrated by
 * Gauss-Legendre in u, the rest of |z| <= z_max by Gauss-Legendre on panels of width 2
 * (about 10·nodes solves, plus a few to locate b_c).  With several tolerances and a
 * cusp, the same split runs along lines parallel to the gradient of λ, one per
 * Gauss-Hermite node of the other directions (nodes^(ntol-1) lines), and the rule is
 * run again with 2·nodes - 1 nodes: if the two disagree (relative agreement_tol in a
 * mean or std), *converged = 0, the values must not be used, and spt_stats_error(w)
 * says why (status SPT_OK: by how much, which mode, how many tolerances).  *solves: the
 * number of equilibrium solves it took.  SPT_EINVAL
 * when the tensor product would take more than max_solves solves (then Monte Carlo is
 * cheaper).  In the statistics workspace w; opts NULL = defaults; a failure's message
 * is in spt_stats_error(w). */
int spt_quadrature(spt_stats *w, const spt_data *nominal, int ntol, const spt_tolerance *tol,
                   const double *R, const spt_quad_options *opts, double *mean, double *std,
                   int *converged, long *solves);

/* -------------------------------------------------------- critical speeds ---- */

typedef enum {
    SPT_CRIT_INSTABILITY, /* λ_j = 0 on the branch continued from the lowest speed (or
                             the branch ends there: no equilibrium beyond) */
    SPT_CRIT_RESONANCE,   /* ω_j = order · Ω on the stable equilibrium */
    SPT_CRIT_TUNED,       /* ω_j = order · Ω at every speed of the range (a centrifugal
                             pendulum absorber tuned to that order): no single speed */
    SPT_CRIT_FLUTTER      /* full problem only: the growth rate Re s_j of a vibrating
                             mode (Im s_j > 0) crosses 0 on the stable equilibrium */
} spt_critical_kind;

typedef struct {
    spt_critical_kind kind;
    int mode;      /* 1-based, ascending frequency */
    double order;  /* engine order K (resonances, tuned modes), 0 for instabilities and
                      flutter */
    double omega;  /* the critical speed, rad/s; NaN for a tuned mode */
    double std;    /* its first-order std from the tolerances, rad/s; for a tuned mode
                      the std of its order ω_j/Ω (dimensionless) */
} spt_critical;

typedef struct {
    int steps;        /* bracketing sweep: speeds from a to b (200) */
    double speed_tol; /* Newton on the speed stops at |ΔΩ| <= speed_tol (1e-12 rad/s) */
    int max_iter;     /* Newton iterations per event (50) */
    double tuned_tol; /* ω_j² and K²Ω² equal within tuned_tol at every speed: tuned (1e-9) */
    /* SPT_PROBLEM_UNDAMPED (the default): resonances and tuned modes on ω_j = √λ_j;
     * SPT_PROBLEM_FULL: on the full problem's damped frequencies Im s_j, and flutter
     * onsets (Re s_j crosses 0) too.  Instabilities (λ_j = 0, det K̂ = 0: divergence)
     * are found on λ either way. */
    spt_problem problem;
} spt_critical_options;

void spt_critical_default_options(spt_critical_options *o);

/* Every critical speed in [a, b]: where a mode goes unstable (λ_j crosses 0 on the
 * equilibrium branch continued from Ω = a without the stable-branch escape, or that
 * branch ends: a part past its critical speed has no equilibrium) and where
 * ω_j = K Ω on the stable equilibrium for each of the norder engine orders.  A mode with
 * ω_j/Ω = K at every speed of the range to round-off (tuned_tol, relative) is reported
 * once, as SPT_CRIT_TUNED, instead of as resonances at every speed.  Each is
 * bracketed on a sweep, then found by Newton on Ω with dλ/dΩ from the AD sensitivity,
 * and gets std from dΩ_c/db = -(∂g/∂b)/(∂g/∂Ω) (implicit function theorem).
 * With opts->problem = SPT_PROBLEM_FULL the resonances and tuned modes are those of the
 * full problem's damped frequencies (freq_j = K Ω, Newton with dfreq/dΩ from
 * spt_full_sensitivity), and every speed where a vibrating mode's growth rate Re s_j
 * crosses 0 on the stable equilibrium is an SPT_CRIT_FLUTTER event (bracketed on the
 * same grid, Newton with dgrowth/dΩ, std from dgrowth/db; order 0).
 * Results sorted by speed into out (at most max_out, *nout the number found, which may
 * exceed max_out); std is NaN where it is not defined (a repeated eigenvalue that the
 * tolerances split, a defective root).  Uses
 * and overwrites d's parameters (Omega) and q.  Returns SPT_OK, or the failure that
 * ended a branch's search early (message in d): the events below it are still in out. */
int spt_critical_speeds(spt_data *d, double a, double b, int norder, const double *orders,
                        int ntol, const spt_tolerance *tol, const spt_critical_options *opts,
                        spt_critical *out, int max_out, int *nout);

/* ------------------------------------------------------------ model files ---- */

/* Load a model file (YAML; the format is docs/model-format.md) and finalize it.
 * Returns the model (free with spt_model_free), or NULL with the error in *err (NULL
 * allowed): status (SPT_EMODEL, SPT_ENAME, SPT_EDOMAIN, SPT_ENOMEM, SPT_ELOOP for closed
 * loops that cannot be closed from the initial values, SPT_EINVAL when the file cannot be
 * read), source = path, the 1-based line and column of the offending
 * key or value (0 when there is none: the file cannot be read) and the text.  On
 * success *err is cleared (status SPT_OK) with source = path.  A file beyond the
 * limits above (SPT_MAX_FILE_BYTES, SPT_MAX_DEPTH, SPT_MAX_ANCHORS, SPT_MAX_ALIASES,
 * SPT_MAX_NODES) is SPT_EMODEL at the place the limit is crossed; no more than
 * SPT_MAX_FILE_BYTES + 1 bytes are read, from a device or a pipe too.  Time and memory
 * are linear in the size of the file. */
spt_model *spt_load_model(const char *path, spt_error *err);
/* The same from len bytes of text in memory; `name` is the source in err ("<model>"
 * if NULL). */
spt_model *spt_load_model_text(const char *text, size_t len, const char *name,
                               spt_error *err);

#ifdef __cplusplus
}
#endif

#endif /* SPINTOL_H */
