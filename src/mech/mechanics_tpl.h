/* The model's mechanics, written once for every number type (include-template).
 *
 * The includer (src/mech/mechanics_all.h, once per type) defines
 *   NUM        the number type: double, ad_dual, ad_hdual or ad_hdualv
 *   SUFFIX     its name suffix: real, dual, hdual or hdualv
 *   NUM_CONST  the constructor of a constant NUM from a double
 * and MECH_IMPL to get the function bodies (src/mech/mechanics.c); without it the
 * file declares the types and prototypes (src/mech/mechanics.h).
 *
 * Arithmetic goes through the _Generic ad_* macros of ad/ad.h, so the same text is the
 * plain evaluation, the first derivative and the exact second derivative.
 *
 * What is here (paper Sec. 2-3, DESIGN Sec. 2):
 *   state      one evaluation's scratch (frames, full-coordinate q, q̇, q̈, τ) and the
 *              load of the free and prescribed coordinates into it
 *   geometry   per body: joint placement, axis, mass properties about the body origin
 *   forward    world-frame kinematics of the tree from q, q̇, q̈
 *   inverse    recursive Newton-Euler: the joint forces τ(q, q̇, q̈) - Q, all joints
 *   potential  the effective potential V - T(q̇ = prescribed speeds), whose gradient
 *              in q_R is the equilibrium residual F (used as the line-search merit)
 *   mass       the joint-space mass matrix M̂(q) of the free coordinates by the
 *              composite-rigid-body algorithm (one sweep, not one pass per column)
 *   loops      the closed loops' constraints Φ and forces Φ_qᵀμ (constraints_tpl.h)
 */
#define MECH_CAT_(a, b) a##_##b
#define MECH_CAT(a, b) MECH_CAT_(a, b)
#define FN(name) MECH_CAT(name, SUFFIX)
/* NUM is double, which carries no derivative part (the mixed forms below) */
#define MECH_PLAIN (sizeof(NUM) == sizeof(double))

/* Per-body constants that depend only on the parameters (not on q). */
typedef struct {
    NUM at[3];     /* joint position in the parent frame */
    NUM place[9];  /* joint-frame orientation in the parent frame, column-major */
    int placed;    /* 0: place is the identity (no rotation), skipped in the kinematics */
    NUM axis[3];   /* unit joint axis in the joint frame */
    NUM uu[9];     /* axis axisᵀ, column-major (the joint rotation's parameter part) */
    NUM mass;      /* total mass */
    NUM moment[3]; /* first moment of mass about the body origin, body frame */
    NUM inertia[9];/* inertia about the body origin, body frame */
    NUM stiffness, rest, damping, force, speed;
    /* 1: that value carries no derivative part (a pass that seeds one parameter leaves
     * most of them constant): its products are mixed, as for constant parameters */
    int at_const, place_const, axis_const, moment_const, inertia_const;
} FN(geom);

/* Per-body kinematic and force state of one evaluation, world frame. */
typedef struct {
    NUM R[9];   /* body orientation, column-major */
    NUM o[3];   /* body origin */
    NUM s[3];   /* joint axis */
    NUM w[3];   /* angular velocity */
    NUM dw[3];  /* angular acceleration */
    NUM v[3];   /* origin velocity */
    NUM a[3];   /* origin acceleration (minus gravity when gravity is on) */
    NUM f[3];   /* force transmitted by the inboard joint */
    NUM n[3];   /* moment transmitted by the inboard joint, about o */
    int R_const; /* 1: no entry of R carries a derivative part (its products are mixed) */
} FN(frame);

/* Parameter-dependent values of one evaluation. */
typedef struct {
    NUM *tape;      /* nnodes */
    FN(geom) *geom; /* nbody + 1 (index 0 unused) */
    NUM gravity[3];
    /* 1 when no value carries a derivative part (the passes of K̂ and Ĉ, which seed only
     * q or q̇): products with them then take the mixed form (ad_mul_real), the same
     * numbers for a fraction of the work.  Set by spti_mech_geometry. */
    int constant;
} FN(params);

/* The bodies of a subtree as one rigid body, world frame, about its root's origin. */
typedef struct {
    NUM mass;
    NUM h[3];  /* first moment of mass */
    NUM J[9];  /* inertia, column-major */
} FN(composite);

/* One evaluation's scratch: per-body frames and the full-coordinate vectors. */
typedef struct {
    FN(frame) *fr;               /* nbody + 1 */
    FN(composite) *cb;           /* nbody + 1: the subtrees (mass matrix) */
    NUM *q, *qd, *qdd, *tau;     /* ncoord each, one block */
} FN(state);

/* Allocate (zeroed) or free parameter values and evaluation scratch for model m.
 * Allocation returns 0, or -1 when out of memory (then free what it has). */
int FN(spti_mech_params_alloc)(const spt_model *m, FN(params) *p);
void FN(spti_mech_params_free)(FN(params) *p);
int FN(spti_mech_state_alloc)(const spt_model *m, FN(state) *s);
void FN(spti_mech_state_free)(FN(state) *s);

/* Load the state for an evaluation at the free coordinates q (n, double: seed tangents
 * afterwards) and the prescribed ones at pres (npres), which move at their speed; every
 * other rate and acceleration 0. */
void FN(spti_mech_load)(const spt_model *m, const FN(params) *p, const double *q,
                        const double *pres, FN(state) *s);

void FN(spti_mech_geometry)(const spt_model *m, FN(params) *p);
/* The same values as spti_mech_geometry of constant parameters (no derivative part),
 * taken from those already evaluated in double: the tape and the geometry converted,
 * not evaluated again (the dual values' real parts are the double operations). */
void FN(spti_mech_params_from_real)(const spt_model *m, const params_real *r, FN(params) *p);
void FN(spti_mech_inverse)(const spt_model *m, const FN(params) *p, const NUM *q, const NUM *qd,
                      const NUM *qdd, int inertial_only, FN(frame) *fr, NUM *tau);
NUM FN(spti_mech_potential)(const spt_model *m, const FN(params) *p, const NUM *q,
                       const NUM *qd, FN(frame) *fr);
/* M̂ (n x n column-major, n = m->nfree) at the full coordinates q (their rates do not
 * enter), by the composite-rigid-body algorithm; uses s->fr and s->cb. */
void FN(spti_mech_mass_matrix)(const spt_model *m, const FN(params) *p, const NUM *q,
                               FN(state) *s, NUM *M);

#ifdef MECH_IMPL

int FN(spti_mech_params_alloc)(const spt_model *m, FN(params) *p)
{
    p->tape = calloc((size_t)m->nnodes, sizeof *p->tape);
    p->geom = calloc((size_t)m->nbody + 1, sizeof *p->geom);
    return p->tape && p->geom ? 0 : -1;
}

void FN(spti_mech_params_free)(FN(params) *p)
{
    free(p->tape);
    free(p->geom);
    p->tape = NULL;
    p->geom = NULL;
}

int FN(spti_mech_state_alloc)(const spt_model *m, FN(state) *s)
{
    size_t nc = (size_t)m->ncoord;
    s->fr = calloc((size_t)m->nbody + 1, sizeof *s->fr);
    s->cb = calloc((size_t)m->nbody + 1, sizeof *s->cb);
    s->q = calloc(4 * nc + 1, sizeof *s->q);
    if (!s->fr || !s->cb || !s->q)
        return -1;
    s->qd = s->q + nc, s->qdd = s->q + 2 * nc, s->tau = s->q + 3 * nc;
    return 0;
}

void FN(spti_mech_state_free)(FN(state) *s)
{
    free(s->fr);
    free(s->cb);
    free(s->q);
    s->fr = NULL;
    s->cb = NULL;
    s->q = s->qd = s->qdd = s->tau = NULL;
}

void FN(spti_mech_load)(const spt_model *m, const FN(params) *p, const double *q,
                        const double *pres, FN(state) *s)
{
    for (int b = 1; b <= m->nbody; b++) {
        const body_info *bi = &m->bodies[b];
        int c = bi->coord;
        if (c < 0)
            continue;
        s->q[c] = NUM_CONST(bi->free_index >= 0 ? q[bi->free_index] : pres[bi->pres_index]);
        s->qd[c] = bi->pres_index >= 0 ? p->geom[b].speed : NUM_CONST(0.0);
        s->qdd[c] = NUM_CONST(0.0);
    }
}

static void FN(cross)(const NUM *a, const NUM *b, NUM *c)
{
    NUM x = ad_sub(ad_mul(a[1], b[2]), ad_mul(a[2], b[1]));
    NUM y = ad_sub(ad_mul(a[2], b[0]), ad_mul(a[0], b[2]));
    NUM z = ad_sub(ad_mul(a[0], b[1]), ad_mul(a[1], b[0]));
    c[0] = x;
    c[1] = y;
    c[2] = z;
}

static NUM FN(dot)(const NUM *a, const NUM *b)
{
    return ad_add(ad_add(ad_mul(a[0], b[0]), ad_mul(a[1], b[1])), ad_mul(a[2], b[2]));
}

/* a·b, mixed when a_const or b_const (that vector carries no derivative part). */
static NUM FN(dot_k)(int a_const, int b_const, const NUM *a, const NUM *b)
{
    if (MECH_PLAIN)
        return FN(dot)(a, b);
    if (b_const)
        return ad_add(ad_add(ad_mul_real(a[0], ad_value(b[0])), ad_mul_real(a[1], ad_value(b[1]))),
                      ad_mul_real(a[2], ad_value(b[2])));
    if (a_const)
        return ad_add(ad_add(ad_mul_real(b[0], ad_value(a[0])), ad_mul_real(b[1], ad_value(a[1]))),
                      ad_mul_real(b[2], ad_value(a[2])));
    return FN(dot)(a, b);
}

/* c = A b (A column-major 3x3). */
static void FN(matvec)(const NUM *A, const NUM *b, NUM *c)
{
    for (int i = 0; i < 3; i++)
        c[i] = ad_add(ad_add(ad_mul(A[i], b[0]), ad_mul(A[i + 3], b[1])), ad_mul(A[i + 6], b[2]));
}

/* C = A B. */
static void FN(matmul)(const NUM *A, const NUM *B, NUM *C)
{
    for (int j = 0; j < 3; j++)
        FN(matvec)(A, &B[3 * j], &C[3 * j]);
}

/* A parameter value, or every one (p->constant), carries no derivative part: its
 * products are mixed.  A double always takes the p->constant test alone. */
#define MECH_PARAM_CONST(p, c_const) ((p)->constant || (!MECH_PLAIN && (c_const)))

/* c x for a parameter value c (mixed when p->constant). */
static inline NUM FN(pmul)(const FN(params) *p, NUM c, NUM x)
{
    return p->constant ? ad_mul_real(x, ad_value(c)) : ad_mul(c, x);
}

/* x c, the same with the operands in this order (the hyper-dual product's terms are
 * summed in operand order), mixed when c_const. */
static inline NUM FN(mulk)(int c_const, NUM x, NUM c)
{
    return c_const ? ad_mul_real(x, ad_value(c)) : ad_mul(x, c);
}

/* The mixed forms below take an operand that carries no derivative part (a constant
 * parameter, the spin of a steady state, a joint whose coordinate is not seeded): its
 * products are then ad_mul_real, the same numbers as ad_mul (up to the sign of a zero
 * derivative part) for a fraction of the work.  A double carries no derivative part at
 * all (MECH_PLAIN): its mixed forms would be the same products, so it keeps the plain
 * ones and no flag is tested. */

/* v carries no derivative part. */
static int FN(const3)(const NUM *v)
{
    return ad_is_const(v[0]) && ad_is_const(v[1]) && ad_is_const(v[2]);
}

/* c = a x b for an a without derivative part. */
static void FN(cross_ca)(const NUM *a, const NUM *b, NUM *c)
{
    double a0 = ad_value(a[0]), a1 = ad_value(a[1]), a2 = ad_value(a[2]);
    NUM x = ad_sub(ad_mul_real(b[2], a1), ad_mul_real(b[1], a2));
    NUM y = ad_sub(ad_mul_real(b[0], a2), ad_mul_real(b[2], a0));
    NUM z = ad_sub(ad_mul_real(b[1], a0), ad_mul_real(b[0], a1));
    c[0] = x;
    c[1] = y;
    c[2] = z;
}

/* c = a x b, mixed when a_const (a carries no derivative part). */
static void FN(cross_k)(int a_const, const NUM *a, const NUM *b, NUM *c)
{
    if (a_const && !MECH_PLAIN)
        FN(cross_ca)(a, b, c);
    else
        FN(cross)(a, b, c);
}

/* c = A b for a b without derivative part. */
static void FN(matvec_cb)(const NUM *A, const NUM *b, NUM *c)
{
    double b0 = ad_value(b[0]), b1 = ad_value(b[1]), b2 = ad_value(b[2]);
    for (int i = 0; i < 3; i++)
        c[i] = ad_add(ad_add(ad_mul_real(A[i], b0), ad_mul_real(A[i + 3], b1)),
                      ad_mul_real(A[i + 6], b2));
}

/* c = A b for an A without derivative part. */
static void FN(matvec_ca)(const NUM *A, const NUM *b, NUM *c)
{
    for (int i = 0; i < 3; i++)
        c[i] = ad_add(ad_add(ad_mul_real(b[0], ad_value(A[i])), ad_mul_real(b[1], ad_value(A[i + 3]))),
                      ad_mul_real(b[2], ad_value(A[i + 6])));
}

/* c = A b, mixed when b_const (b carries no derivative part). */
static void FN(matvec_kb)(int b_const, const NUM *A, const NUM *b, NUM *c)
{
    if (b_const && !MECH_PLAIN)
        FN(matvec_cb)(A, b, c);
    else
        FN(matvec)(A, b, c);
}

/* c = A b, mixed when a_const (no entry of A carries a derivative part). */
static void FN(matvec_ka)(int a_const, const NUM *A, const NUM *b, NUM *c)
{
    if (a_const && !MECH_PLAIN)
        FN(matvec_ca)(A, b, c);
    else
        FN(matvec)(A, b, c);
}

/* c = A b for parameter values b (mixed when b_const, their geometry flag). */
static void FN(matvec_pb)(const FN(params) *p, int b_const, const NUM *A, const NUM *b, NUM *c)
{
    if (MECH_PARAM_CONST(p, b_const))
        FN(matvec_cb)(A, b, c);
    else
        FN(matvec)(A, b, c);
}

/* c = A b for a matrix A of parameter values (mixed when a_const, its geometry flag). */
static void FN(matvec_pa)(const FN(params) *p, int a_const, const NUM *A, const NUM *b, NUM *c)
{
    if (MECH_PARAM_CONST(p, a_const))
        FN(matvec_ca)(A, b, c);
    else
        FN(matvec)(A, b, c);
}

/* C = A B for a matrix B of parameter values. */
static void FN(matmul_pb)(const FN(params) *p, int b_const, const NUM *A, const NUM *B, NUM *C)
{
    for (int j = 0; j < 3; j++)
        FN(matvec_pb)(p, b_const, A, &B[3 * j], &C[3 * j]);
}

/* C = A B, mixed when a_const or b_const (that matrix carries no derivative part). */
static void FN(matmul_k)(int a_const, int b_const, const NUM *A, const NUM *B, NUM *C)
{
    for (int j = 0; j < 3; j++)
        if (b_const)
            FN(matvec_kb)(1, A, &B[3 * j], &C[3 * j]);
        else
            FN(matvec_ka)(a_const, A, &B[3 * j], &C[3 * j]);
}

/* v is exactly zero, derivative parts included (a body at rest, a joint that neither
 * moves nor accelerates): the products with it are zeros and are skipped. */
static int FN(zero3)(const NUM *v)
{
    for (int k = 0; k < 3; k++)
        if (!ad_is_const(v[k]) || ad_value(v[k]) != 0)
            return 0;
    return 1;
}

static int FN(zero1)(NUM x)
{
    return ad_is_const(x) && ad_value(x) == 0;
}

static void FN(zeros3)(NUM *v)
{
    for (int k = 0; k < 3; k++)
        v[k] = NUM_CONST(0);
}

static void FN(axpy3)(NUM alpha, const NUM *x, NUM *y)
{
    for (int i = 0; i < 3; i++)
        y[i] = ad_add(y[i], ad_mul(alpha, x[i]));
}

static void FN(normalize)(NUM *v)
{
    /* scaled first by the power of 2 of its largest component (exact), so that |v|²
     * neither overflows (an axis [0, 1e300, 1e300]) nor underflows */
    double big = fmax(fabs(ad_value(v[0])), fmax(fabs(ad_value(v[1])), fabs(ad_value(v[2]))));
    if (big > 0 && isfinite(big)) {
        int e;
        frexp(big, &e);
        for (int i = 0; i < 3; i++)
            v[i] = ad_div_real(v[i], ldexp(1.0, e));
    }
    NUM len = ad_sqrt(FN(dot)(v, v));
    for (int i = 0; i < 3; i++)
        v[i] = ad_div(v[i], len);
}

/* R += [v]x, the cross-product matrix of v (column-major). */
static void FN(add_skew)(const NUM *v, NUM *R)
{
    R[1 + 3 * 0] = ad_add(R[1 + 3 * 0], v[2]);
    R[2 + 3 * 0] = ad_sub(R[2 + 3 * 0], v[1]);
    R[0 + 3 * 1] = ad_sub(R[0 + 3 * 1], v[2]);
    R[2 + 3 * 1] = ad_add(R[2 + 3 * 1], v[0]);
    R[0 + 3 * 2] = ad_add(R[0 + 3 * 2], v[1]);
    R[1 + 3 * 2] = ad_sub(R[1 + 3 * 2], v[0]);
}

/* Rotation by angle about the unit axis u: cos I + sin [u]x + (1 - cos) u uᵀ. */
static void FN(rotation)(const NUM *u, NUM c, NUM s, NUM *R)
{
    NUM one_c = ad_real_sub(1.0, c);
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++)
            R[i + 3 * j] = ad_mul(one_c, ad_mul(u[i], u[j]));
    for (int i = 0; i < 3; i++)
        R[i + 3 * i] = ad_add(R[i + 3 * i], c);
    NUM su[3] = {ad_mul(s, u[0]), ad_mul(s, u[1]), ad_mul(s, u[2])};
    FN(add_skew)(su, R);
}

/* The joint's rotation by q about its axis, as rotation() with the parameter part
 * u uᵀ formed once in the geometry (g->uu) and mixed products when the axis is constant. */
static void FN(joint_rotation)(const FN(params) *p, const FN(geom) *g, NUM c, NUM s, NUM *R)
{
    int uc = MECH_PARAM_CONST(p, g->axis_const); /* uu is constant with the axis */
    NUM one_c = ad_real_sub(1.0, c);
    for (int k = 0; k < 9; k++)
        R[k] = FN(mulk)(uc, one_c, g->uu[k]);
    for (int i = 0; i < 3; i++)
        R[i + 3 * i] = ad_add(R[i + 3 * i], c);
    const NUM *u = g->axis;
    NUM su[3] = {FN(mulk)(uc, s, u[0]), FN(mulk)(uc, s, u[1]), FN(mulk)(uc, s, u[2])};
    FN(add_skew)(su, R);
}

/* Which of a body's geometry values carry no derivative part (FN(geom)'s flags). */
static void FN(geom_flags)(FN(geom) *g)
{
    g->at_const = FN(const3)(g->at);
    g->axis_const = FN(const3)(g->axis);
    g->moment_const = FN(const3)(g->moment);
    g->place_const = g->inertia_const = 1;
    for (int k = 0; k < 3; k++) {
        g->place_const = g->place_const && FN(const3)(&g->place[3 * k]);
        g->inertia_const = g->inertia_const && FN(const3)(&g->inertia[3 * k]);
    }
}

/* Add a mass element's mass, first moment and inertia about the body origin:
 * J_o = J_c + m (|c|² E - c cᵀ) for the centre of mass c. */
static void FN(add_mass)(FN(geom) *g, NUM mass, const NUM *c, const NUM *Jc)
{
    g->mass = ad_add(g->mass, mass);
    NUM cc = FN(dot)(c, c);
    for (int i = 0; i < 3; i++) {
        g->moment[i] = ad_add(g->moment[i], ad_mul(mass, c[i]));
        for (int j = 0; j < 3; j++) {
            NUM shift = ad_neg(ad_mul(c[i], c[j]));
            if (i == j)
                shift = ad_add(shift, cc);
            NUM J = ad_mul(mass, shift);
            if (Jc)
                J = ad_add(J, Jc[i + 3 * j]);
            g->inertia[i + 3 * j] = ad_add(g->inertia[i + 3 * j], J);
        }
    }
}

void FN(spti_mech_params_from_real)(const spt_model *m, const params_real *r, FN(params) *p)
{
    for (int i = 0; i < m->nnodes; i++)
        p->tape[i] = NUM_CONST(r->tape[i]);
    for (int k = 0; k < 3; k++)
        p->gravity[k] = NUM_CONST(r->gravity[k]);
    for (int b = 1; b <= m->nbody; b++) {
        const geom_real *a = &r->geom[b];
        FN(geom) *g = &p->geom[b];
        for (int k = 0; k < 3; k++) {
            g->at[k] = NUM_CONST(a->at[k]);
            g->axis[k] = NUM_CONST(a->axis[k]);
            g->moment[k] = NUM_CONST(a->moment[k]);
        }
        for (int k = 0; k < 9; k++) {
            g->place[k] = NUM_CONST(a->place[k]);
            g->uu[k] = NUM_CONST(a->uu[k]);
            g->inertia[k] = NUM_CONST(a->inertia[k]);
        }
        g->placed = a->placed;
        g->mass = NUM_CONST(a->mass);
        g->stiffness = NUM_CONST(a->stiffness);
        g->rest = NUM_CONST(a->rest);
        g->damping = NUM_CONST(a->damping);
        g->force = NUM_CONST(a->force);
        g->speed = NUM_CONST(a->speed);
        g->at_const = g->place_const = g->axis_const = g->moment_const = g->inertia_const = 1;
    }
    p->constant = 1;
}

void FN(spti_mech_geometry)(const spt_model *m, FN(params) *p)
{
    const NUM *t = p->tape;
    for (int k = 0; k < 3; k++)
        p->gravity[k] = t[m->gravity[k]];
    for (int b = 1; b <= m->nbody; b++) {
        const spt_joint *j = &m->bodies[b].joint;
        FN(geom) *g = &p->geom[b];
        for (int k = 0; k < 3; k++) {
            g->at[k] = t[j->at[k]];
            g->axis[k] = t[j->axis[k]];
            g->moment[k] = NUM_CONST(0);
        }
        if (j->type != SPT_FIXED)
            FN(normalize)(g->axis);
        for (int c = 0; c < 3; c++)
            for (int r = 0; r < 3; r++)
                g->uu[r + 3 * c] = ad_mul(g->axis[r], g->axis[c]);
        NUM angle = t[j->rotation_angle];
        g->placed = ad_value(angle) != 0;
        if (g->placed) {
            NUM u[3] = {t[j->rotation_axis[0]], t[j->rotation_axis[1]], t[j->rotation_axis[2]]};
            FN(normalize)(u);
            FN(rotation)(u, ad_cos(angle), ad_sin(angle), g->place);
        } else {
            for (int k = 0; k < 9; k++)
                g->place[k] = NUM_CONST(k % 4 == 0 ? 1 : 0);
        }
        g->mass = NUM_CONST(0);
        for (int k = 0; k < 9; k++)
            g->inertia[k] = NUM_CONST(0);
        g->stiffness = t[j->stiffness];
        g->rest = t[j->rest];
        g->damping = t[j->damping];
        g->force = t[j->force];
        g->speed = j->prescribed ? t[j->speed] : NUM_CONST(0);
    }
    for (int e = 0; e < m->nmass; e++) {
        const mass_element *me = &m->masses[e];
        FN(geom) *g = &p->geom[me->body];
        NUM mass = t[me->mass];
        NUM v[3] = {t[me->vec[0]], t[me->vec[1]], t[me->vec[2]]};
        if (me->kind == MASS_POINT) {
            FN(add_mass)(g, mass, v, NULL);
        } else if (me->kind == MASS_ROD) {
            /* Uniform slender rod: centre at at + d L/2, J_c = m L²/12 (E - d dᵀ). */
            NUM L = t[me->length];
            FN(normalize)(v);
            NUM c[3], Jc[9];
            NUM half = ad_mul_real(L, 0.5);
            for (int k = 0; k < 3; k++)
                c[k] = ad_add(t[me->at[k]], ad_mul(v[k], half));
            NUM I0 = ad_div_real(ad_mul(mass, ad_mul(L, L)), 12.0);
            for (int i = 0; i < 3; i++)
                for (int k = 0; k < 3; k++) {
                    NUM dd = ad_neg(ad_mul(v[i], v[k]));
                    if (i == k)
                        dd = ad_add_real(dd, 1.0);
                    Jc[i + 3 * k] = ad_mul(I0, dd);
                }
            FN(add_mass)(g, mass, c, Jc);
        } else {
            const spt_expr *I = me->inertia;
            NUM Jc[9] = {t[I[0]], t[I[3]], t[I[4]], t[I[3]], t[I[1]],
                         t[I[5]], t[I[4]], t[I[5]], t[I[2]]};
            FN(add_mass)(g, mass, v, Jc);
        }
    }
    for (int b = 1; b <= m->nbody; b++)
        FN(geom_flags)(&p->geom[b]);
    p->constant = 1;
    for (int k = 0; k < m->nnodes && p->constant; k++)
        p->constant = ad_is_const(t[k]);
}

/* World-frame kinematics, root to leaves (qd, qdd NULL: zero).  a0 is the base
 * acceleration: -gravity makes the inertial forces include the weights. */
static void FN(forward)(const spt_model *m, const FN(params) *p, const NUM *q, const NUM *qd,
                        const NUM *qdd, const NUM *a0, FN(frame) *fr)
{
    FN(frame) *g0 = &fr[0];
    for (int k = 0; k < 9; k++)
        g0->R[k] = NUM_CONST(k % 4 == 0 ? 1 : 0);
    if (!MECH_PLAIN) g0->R_const = 1;
    for (int k = 0; k < 3; k++) {
        g0->o[k] = g0->w[k] = g0->dw[k] = g0->v[k] = NUM_CONST(0);
        g0->a[k] = a0[k];
    }
    for (int b = 1; b <= m->nbody; b++) {
        const body_info *bi = &m->bodies[b];
        const FN(geom) *g = &p->geom[b];
        const FN(frame) *pf = &fr[bi->joint.parent];
        FN(frame) *f = &fr[b];
        /* the joint frame's orientation: the parent's, placed (not copied when the joint
         * is not placed) */
        NUM placed[9], rho[3], wxr[3];
        const NUM *Rj = pf->R;
        if (g->placed) {
            FN(matmul_pb)(p, g->place_const, pf->R, g->place, placed);
            Rj = placed;
        }
        FN(matvec_pb)(p, g->at_const, pf->R, g->at, rho);
        FN(matvec_pb)(p, g->axis_const, Rj, g->axis, f->s);
        int c = bi->coord;
        NUM qc = c >= 0 ? q[c] : NUM_CONST(0);
        NUM qdc = c >= 0 && qd ? qd[c] : NUM_CONST(0);
        NUM qddc = c >= 0 && qdd ? qdd[c] : NUM_CONST(0);
        if (bi->joint.type == SPT_PRISMATIC)
            FN(axpy3)(qc, f->s, rho);
        for (int k = 0; k < 3; k++) {
            f->o[k] = ad_add(pf->o[k], rho[k]);
            f->w[k] = pf->w[k];
            f->dw[k] = pf->dw[k];
            f->v[k] = pf->v[k];
            f->a[k] = pf->a[k];
        }
        /* v = v_p + w_p x rho, a = a_p + dw_p x rho + w_p x (w_p x rho); a parent at rest
         * (w_p or dw_p exactly 0: the ground, the free joints of a steady state) skips
         * its products, which are zeros */
        int wz = FN(zero3)(pf->w), dwz = FN(zero3)(pf->dw);
        int qdz = FN(zero1)(qdc), qddz = FN(zero1)(qddc);
        int wc = FN(const3)(pf->w);
        NUM t1[3], t2[3];
        if (wz) {
            FN(zeros3)(wxr);
            FN(zeros3)(t2);
        } else {
            FN(cross_k)(wc, pf->w, rho, wxr);
            FN(cross_k)(wc, pf->w, wxr, t2);
        }
        if (dwz)
            FN(zeros3)(t1);
        else
            FN(cross_k)(FN(const3)(pf->dw), pf->dw, rho, t1);
        for (int k = 0; k < 3; k++) {
            f->v[k] = ad_add(f->v[k], wxr[k]);
            f->a[k] = ad_add(f->a[k], ad_add(t1[k], t2[k]));
        }
        /* Rj is the parent's R, placed by constant parameters or not */
        int rj_const = MECH_PLAIN || (pf->R_const && (!g->placed || g->place_const));
        if (bi->joint.type == SPT_REVOLUTE) {
            NUM Rq[9];
            FN(joint_rotation)(p, g, ad_cos(qc), ad_sin(qc), Rq);
            /* a coordinate that is not seeded turns by a constant rotation */
            int rq_const = MECH_PLAIN || (g->axis_const && ad_is_const(qc));
            FN(matmul_k)(rj_const, rq_const, Rj, Rq, f->R);
            if (!MECH_PLAIN) f->R_const = rj_const && rq_const;
            /* w = w_p + s q̇, dw = dw_p + s q̈ + w_p x s q̇ */
            if (!qdz)
                FN(axpy3)(qdc, f->s, f->w);
            if (!qddz)
                FN(axpy3)(qddc, f->s, f->dw);
            if (!qdz && !wz) {
                NUM wxs[3];
                FN(cross_k)(wc, pf->w, f->s, wxs);
                FN(axpy3)(qdc, wxs, f->dw);
            }
        } else {
            for (int k = 0; k < 9; k++)
                f->R[k] = Rj[k];
            if (!MECH_PLAIN) f->R_const = rj_const;
            if (bi->joint.type == SPT_PRISMATIC) {
                /* v += s q̇, a += s q̈ + 2 w_p x s q̇ */
                NUM wxs[3];
                FN(cross_k)(wc, pf->w, f->s, wxs);
                FN(axpy3)(qdc, f->s, f->v);
                FN(axpy3)(qddc, f->s, f->a);
                FN(axpy3)(ad_mul_real(qdc, 2.0), wxs, f->a);
            }
        }
    }
}

/* y = Rᵀ x, mixed when r_const or x_const. */
static void FN(matvec_t)(int r_const, int x_const, const NUM *R, const NUM *x, NUM *y)
{
    for (int i = 0; i < 3; i++)
        y[i] = FN(dot_k)(r_const, x_const, &R[3 * i], x);
}

/* The body's inertia acts in its own frame, where it is constant: J_w x = R J_b Rᵀ x,
 * three matrix-vector products instead of forming R J_b Rᵀ. */
static void FN(inertia_times)(const FN(params) *p, const FN(geom) *g, const FN(frame) *f,
                              const NUM *x, NUM *y)
{
    NUM xb[3], yb[3];
    FN(matvec_t)(f->R_const, FN(const3)(x), f->R, x, xb);
    FN(matvec_pa)(p, g->inertia_const, g->inertia, xb, yb);
    FN(matvec_ka)(f->R_const, f->R, yb, y);
}

void FN(spti_mech_inverse)(const spt_model *m, const FN(params) *p, const NUM *q, const NUM *qd,
                      const NUM *qdd, int inertial_only, FN(frame) *fr, NUM *tau)
{
    NUM a0[3];
    for (int k = 0; k < 3; k++)
        a0[k] = inertial_only ? NUM_CONST(0) : ad_neg(p->gravity[k]);
    FN(forward)(m, p, q, qd, qdd, a0, fr);

    /* Newton-Euler of each body about its origin:
     *   f = m a + dw x h + w x (w x h),   n = J dw + w x (J w) + h x a. */
    for (int b = 1; b <= m->nbody; b++) {
        FN(frame) *f = &fr[b];
        const FN(geom) *g = &p->geom[b];
        NUM h[3], dwxh[3], wxh[3], wxwxh[3], Jw[3], wxJw[3], hxa[3];
        FN(matvec_pb)(p, g->moment_const, f->R, g->moment, h);
        /* the terms of a body that does not turn (w = 0) or turns steadily (dw = 0, every
         * body of a steady state) are zeros: skipped */
        if (FN(zero3)(f->w)) {
            FN(zeros3)(wxwxh);
            FN(zeros3)(wxJw);
        } else {
            int wc = FN(const3)(f->w);
            FN(cross_k)(wc, f->w, h, wxh);
            FN(cross_k)(wc, f->w, wxh, wxwxh);
            FN(inertia_times)(p, g, f, f->w, Jw);
            FN(cross_k)(wc, f->w, Jw, wxJw);
        }
        if (FN(zero3)(f->dw)) {
            FN(zeros3)(dwxh);
            FN(zeros3)(f->n);
        } else {
            FN(cross_k)(FN(const3)(f->dw), f->dw, h, dwxh);
            FN(inertia_times)(p, g, f, f->dw, f->n);
        }
        FN(cross_k)(FN(const3)(h), h, f->a, hxa);
        for (int k = 0; k < 3; k++) {
            f->f[k] = ad_add(FN(pmul)(p, g->mass, f->a[k]), ad_add(dwxh[k], wxwxh[k]));
            f->n[k] = ad_add(f->n[k], ad_add(wxJw[k], hxa[k]));
        }
    }
    /* Leaves to root: project on the joint axis, pass the rest to the parent. */
    for (int b = m->nbody; b >= 1; b--) {
        const body_info *bi = &m->bodies[b];
        FN(frame) *f = &fr[b];
        const FN(geom) *g = &p->geom[b];
        int c = bi->coord;
        if (c >= 0) {
            NUM t = bi->joint.type == SPT_REVOLUTE ? FN(dot)(f->s, f->n) : FN(dot)(f->s, f->f);
            if (!inertial_only) {
                t = ad_add(t, FN(pmul)(p, g->stiffness, ad_sub(q[c], g->rest)));
                if (qd)
                    t = ad_add(t, FN(pmul)(p, g->damping, qd[c]));
                t = ad_sub(t, g->force);
            }
            tau[c] = t;
        }
        int parent = bi->joint.parent;
        if (parent > 0) {
            FN(frame) *pf = &fr[parent];
            NUM r[3], rxf[3];
            for (int k = 0; k < 3; k++)
                r[k] = ad_sub(f->o[k], pf->o[k]);
            FN(cross)(r, f->f, rxf);
            for (int k = 0; k < 3; k++) {
                pf->f[k] = ad_add(pf->f[k], f->f[k]);
                pf->n[k] = ad_add(pf->n[k], ad_add(f->n[k], rxf[k]));
            }
        }
    }
}

NUM FN(spti_mech_potential)(const spt_model *m, const FN(params) *p, const NUM *q,
                       const NUM *qd, FN(frame) *fr)
{
    /* Kinematics at q̇ = qd (the prescribed speeds), q̈ = 0. */
    NUM zero[3] = {NUM_CONST(0), NUM_CONST(0), NUM_CONST(0)};
    NUM V = NUM_CONST(0);
    FN(forward)(m, p, q, qd, NULL, zero, fr);
    for (int b = 1; b <= m->nbody; b++) {
        const body_info *bi = &m->bodies[b];
        const FN(geom) *g = &p->geom[b];
        const FN(frame) *f = &fr[b];
        NUM h[3], Jw[3], wxh[3];
        FN(matvec)(f->R, g->moment, h);
        /* weight: -g·(m o + h) */
        NUM mo[3];
        for (int k = 0; k < 3; k++)
            mo[k] = ad_add(ad_mul(g->mass, f->o[k]), h[k]);
        V = ad_sub(V, FN(dot)(p->gravity, mo));
        /* kinetic energy: ½ m v² + v·(w x h) + ½ wᵀ J w, subtracted */
        FN(inertia_times)(p, g, f, f->w, Jw);
        FN(cross)(f->w, h, wxh);
        NUM T = ad_add(ad_mul_real(ad_add(ad_mul(g->mass, FN(dot)(f->v, f->v)), FN(dot)(f->w, Jw)), 0.5),
                       FN(dot)(f->v, wxh));
        V = ad_sub(V, T);
        int c = bi->coord;
        if (c >= 0) {
            NUM dq = ad_sub(q[c], g->rest);
            V = ad_add(V, ad_mul_real(ad_mul(g->stiffness, ad_mul(dq, dq)), 0.5));
            V = ad_sub(V, ad_mul(g->force, q[c]));
        }
    }
    return V;
}

/* Add subtree c, whose origin is at r from the parent's, into the parent's composite p:
 * J_p += J_c + (2 r·h_c E - r h_cᵀ - h_c rᵀ) + m_c (|r|² E - r rᵀ), h_p += h_c + m_c r. */
static void FN(composite_add)(FN(composite) *p, const FN(composite) *c, const NUM *r)
{
    NUM rh = FN(dot)(r, c->h), rr = FN(dot)(r, r);
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++) {
            NUM shift = ad_add(ad_mul(r[i], c->h[j]), ad_mul(c->h[i], r[j]));
            shift = ad_add(shift, ad_mul(c->mass, ad_mul(r[i], r[j])));
            if (i == j)
                shift = ad_sub(shift, ad_add(ad_mul_real(rh, 2.0), ad_mul(c->mass, rr)));
            p->J[i + 3 * j] = ad_sub(ad_add(p->J[i + 3 * j], c->J[i + 3 * j]), shift);
        }
    for (int k = 0; k < 3; k++)
        p->h[k] = ad_add(p->h[k], ad_add(c->h[k], ad_mul(c->mass, r[k])));
    p->mass = ad_add(p->mass, c->mass);
}

/* Composite rigid bodies (Featherstone's CRBA, in world coordinates): M̂_ji, j = i or an
 * ancestor of i, is joint j's share of the force that moves subtree(i) at a unit q̈_i.
 * A revolute joint about s through o_i accelerates the subtree's points by s × (x - o_i):
 * force s × h_c, moment J_c s about o_i; a slide accelerates them all by s: force m_c s,
 * moment h_c × s.  Walking to the root moves the moment to each ancestor's origin, as
 * the inverse dynamics passes it on, so each entry is the number the inertial inverse
 * dynamics at q̈ = e_i gives, to round-off, at O(n depth) instead of O(n²) work. */
void FN(spti_mech_mass_matrix)(const spt_model *m, const FN(params) *p, const NUM *q,
                               FN(state) *s, NUM *M)
{
    NUM zero[3] = {NUM_CONST(0), NUM_CONST(0), NUM_CONST(0)};
    FN(frame) *fr = s->fr;
    FN(composite) *cb = s->cb;
    int n = m->nfree;
    FN(forward)(m, p, q, NULL, NULL, zero, fr);
    /* each body's own mass properties in the world: h = R h_b, J = R J_b Rᵀ */
    for (int b = 1; b <= m->nbody; b++) {
        const FN(geom) *g = &p->geom[b];
        const NUM *R = fr[b].R;
        NUM RJ[9];
        cb[b].mass = g->mass;
        FN(matvec)(R, g->moment, cb[b].h);
        FN(matmul)(R, g->inertia, RJ);
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++)
                cb[b].J[i + 3 * k] = ad_add(ad_add(ad_mul(RJ[i], R[k]), ad_mul(RJ[i + 3], R[k + 3])),
                                            ad_mul(RJ[i + 6], R[k + 6]));
    }
    /* leaves to root (children follow their parents): each subtree into its parent's */
    for (int b = m->nbody; b >= 1; b--) {
        int parent = m->bodies[b].joint.parent;
        if (parent > 0) {
            NUM r[3];
            for (int k = 0; k < 3; k++)
                r[k] = ad_sub(fr[b].o[k], fr[parent].o[k]);
            FN(composite_add)(&cb[parent], &cb[b], r);
        }
    }
    for (int k = 0; k < n * n; k++)
        M[k] = NUM_CONST(0);
    for (int i = 1; i <= m->nbody; i++) {
        const body_info *bi = &m->bodies[i];
        int col = bi->free_index;
        if (col < 0)
            continue;
        const FN(composite) *c = &cb[i];
        const NUM *si = fr[i].s;
        NUM f[3], mo[3];
        if (bi->joint.type == SPT_REVOLUTE) {
            FN(cross)(si, c->h, f);
            FN(matvec)(c->J, si, mo);
        } else {
            for (int k = 0; k < 3; k++)
                f[k] = ad_mul(c->mass, si[k]);
            FN(cross)(c->h, si, mo);
        }
        for (int j = i; j > 0;) {
            const body_info *bj = &m->bodies[j];
            int row = bj->free_index;
            if (row >= 0) {
                NUM t = FN(dot)(fr[j].s, bj->joint.type == SPT_REVOLUTE ? mo : f);
                M[row + (size_t)n * col] = t;
                M[col + (size_t)n * row] = t;
            }
            int parent = bj->joint.parent;
            if (parent <= 0)
                break;
            NUM r[3], rxf[3];
            for (int k = 0; k < 3; k++)
                r[k] = ad_sub(fr[j].o[k], fr[parent].o[k]);
            FN(cross)(r, f, rxf);
            for (int k = 0; k < 3; k++)
                mo[k] = ad_add(mo[k], rxf[k]);
            j = parent;
        }
    }
}

#endif /* MECH_IMPL */

/* the loop-closure constraints share this instantiation and its helpers */
#include "src/mech/constraints_tpl.h"

#undef FN
#undef MECH_PARAM_CONST
#undef MECH_PLAIN
#undef MECH_CAT
#undef MECH_CAT_
