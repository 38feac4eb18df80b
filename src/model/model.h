/* The model's layout, shared by the core's stages (not part of the public API). */
#ifndef SPT_MODEL_INTERNAL_H
#define SPT_MODEL_INTERNAL_H

#include "src/base/error.h"

#define SPT_MSG_LEN 512

/* One node of the expression tape.  Operands always precede the node that uses them,
 * so one forward sweep evaluates the whole tape in any number type. */
typedef enum { NODE_CONST, NODE_PARAM, NODE_UNARY, NODE_BINARY } node_kind;

typedef struct {
    node_kind kind;
    spt_op op;
    int a, b;     /* operands (NODE_UNARY: a; NODE_BINARY: a, b); NODE_PARAM: a = index */
    int lo;       /* the lowest node this one depends on (itself for a leaf): evaluating
                     nodes lo..this one is enough for its value */
    double value; /* NODE_CONST */
} expr_node;

/* A name -> index hash (open addressing, linear probing): names stay where the model
 * keeps them, a slot holds the index (+1; 0 = empty) and the name's hash. */
typedef struct {
    struct name_slot { unsigned hash; int index1; } *slot; /* cap slots */
    int cap, count;  /* cap: a power of 2, at most half full */
} name_index;

typedef enum { MASS_POINT, MASS_ROD, MASS_INERTIA } mass_kind;

typedef struct {
    mass_kind kind;
    int body;
    spt_expr mass;
    spt_expr length;     /* rod */
    spt_expr vec[3];     /* point: position; rod: direction; inertia: centre of mass */
    spt_expr at[3];      /* rod: start */
    spt_expr inertia[6]; /* inertia: Ixx Iyy Izz Ixy Ixz Iyz about the centre of mass */
    int line, col;
} mass_element;

typedef struct {
    char *name;       /* body name */
    char *joint_name; /* the joint's name (owned); joint.name points to it */
    spt_joint joint;
    int coord;        /* index in the full coordinate vector, -1 for a fixed joint */
    int free_index;   /* index in q_R, or -1 */
    int pres_index;   /* index in q_p, or -1 */
} body_info;

/* A closed loop (src/model/loops.c): the descriptor as added, its name owned. */
typedef struct {
    char *name;
    spt_loop def;   /* def.name points to name */
    int row;        /* its first equation in Phi */
} loop_info;

struct spt_model {
    /* expression tape */
    expr_node *nodes;
    int nnodes, cap_nodes;
    /* parameters; index 0 is Omega */
    char **param_names;
    double *param_nominal;
    int *param_tol;   /* nparam: the parameter's tolerance in tols, or -1 */
    int nparam, cap_param, cap_nominal, cap_ptol;
    /* names -> parameter, body, joint (the body's index) */
    name_index param_by_name, body_by_name, joint_by_name;
    /* bodies 1..nbody (index 0 unused: the ground) */
    body_info *bodies;
    int nbody, cap_body;
    mass_element *masses;
    int nmass, cap_mass;
    spt_expr gravity[3];
    spt_tolerance *tols;
    int ntol, cap_tol;
    struct correlation { int a, b; double rho; int line, col; } *corr; /* pairs of parameters;
                                   a pair given twice: one entry, the last rho, at finalize */
    int ncorr, cap_corr;
    int corr_line, corr_col;
    /* closed loops and their constraint equations (DESIGN Sec. 9) */
    loop_info *loops;
    int nloop, cap_loop;
    int ncon;       /* equations: 3 per ball, 5 per hinge */
    /* coordinates, set by finalize */
    int ncoord;     /* all joint coordinates (revolute + prismatic) */
    int nfree, npres;
    int *free_body; /* nfree: body of each free coordinate */
    int *pres_body; /* npres */
    int finalized;
    int next_line, next_col; /* spt_set_location, for the next mass element */
    /* the last building error; after finalize nothing writes it (nor the model) */
    spt_error err;
};

/* A parameter name an expression can use: a letter or _, then letters, digits and _,
 * and not a word of the expression language (Omega, pi, the functions). */
int spti_model_valid_name(const char *name);

/* Record an error of a building call in the model (printf-style message) and return
 * status: `return spti_model_fail(...)`.  A finalized model is not written. */
int spti_model_fail(spt_model *m, int status, int line, int col, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/* SPT_EDOMAIN, naming the joint or body (and its location) in err, if a value the
 * model uses is not finite in this evaluation of the tape. */
int spti_model_nonfinite(const spt_model *m, const double *tape, spt_error *err);

/* The finalize checks of values (finite, positive masses and lengths, non-zero axes,
 * physical inertias) on one evaluation of the tape; the error goes to err (the
 * model's own record while building, a workspace's after finalize). */
int spti_model_validate_tape(const spt_model *m, const double *tape, spt_error *err);

/* Check that the correlation matrix of the model's own tolerances is valid (finalize;
 * the error goes to the model). */
int spti_correlation_validate(spt_model *m);

/* The arguments every statistics call shares: tolerances on existing parameters with a
 * finite tol >= 0 and a known distribution, and (R not NULL) a correlation matrix with a
 * unit diagonal, symmetric, coefficients in [-1, 1].  SPT_EINVAL with the text in err. */
int spti_tolerances_check(const spt_model *m, int ntol, const spt_tolerance *tol,
                          const double *R, spt_error *err);

/* The loops' values on one evaluation of the tape: finite, hinge axes not zero (the
 * finalize checks; the error goes to err).  And freeing them (spt_model_free). */
int spti_loops_validate(const spt_model *m, const double *tape, spt_error *err);
int spti_loops_nonfinite(const spt_model *m, const double *tape, spt_error *err);
void spti_loops_free(spt_model *m);

/* σ of tolerance t for a parameter value (normal: T/3, uniform: T/√3). */
double spti_tolerance_sigma(const spt_tolerance *t, double value);

/* The parameter whose name is the len bytes at name (not NUL-terminated); -1 if none. */
int spti_param_find(const spt_model *m, const char *name, size_t len);

/* 1 if the correlation matrix I + pairs (npair entries of pa, pb: indices in 0..ntol-1,
 * rho) is positive semi-definite, checked group by group of tolerances linked by pairs
 * (it is block diagonal over them); 0 if not; -SPT_ENOMEM, or -SPT_EMODEL with *group
 * set to a group's size when that is more than SPT_MAX_CORRELATED. */
int spti_pairs_psd(int ntol, int npair, const int *pa, const int *pb, const double *rho,
                   int *group);

#endif
