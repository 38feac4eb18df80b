/* Model building: the expression tape, parameters, bodies, joints, mass elements,
 * tolerances; validation; introspection.  The model is read-only once finalized. */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/model/tape.h"

int spti_model_fail(spt_model *m, int status, int line, int col, const char *fmt, ...)
{
    /* a finalized model may be shared by threads: it is never written */
    if (m->finalized)
        return status;
    va_list ap;
    va_start(ap, fmt);
    spti_error_vset(&m->err, status, line, col, fmt, ap);
    va_end(ap);
    return status;
}

const char *spt_model_error(const spt_model *m)
{
    return m ? m->err.text : "no model";
}

void spt_model_error_location(const spt_model *m, int *line, int *col)
{
    if (line)
        *line = m ? m->err.line : 0;
    if (col)
        *col = m ? m->err.column : 0;
}

const spt_error *spt_model_last_error(const spt_model *m)
{
    return m ? &m->err : NULL;
}

/* Grow an array to hold one more element; 0 on success. */
static int grow(void **p, int *cap, int count, size_t size)
{
    if (count < *cap)
        return 0;
    int ncap = *cap ? 2 * *cap : 16;
    void *np = realloc(*p, (size_t)ncap * size);
    if (!np)
        return -1;
    *p = np;
    *cap = ncap;
    return 0;
}

/* ----------------------------------------------------------- name index ---- */

/* FNV-1a of len bytes. */
static unsigned name_hash(const char *s, size_t len)
{
    unsigned h = 2166136261u;
    for (size_t i = 0; i < len; i++)
        h = (h ^ (unsigned char)s[i]) * 16777619u;
    return h;
}

/* The index under (name, len) or -1; name_of gives the name of an index. */
static int index_find(const name_index *x, const spt_model *m,
                      const char *(*name_of)(const spt_model *, int), const char *name,
                      size_t len)
{
    if (!x->cap)
        return -1;
    unsigned h = name_hash(name, len), mask = (unsigned)x->cap - 1;
    for (unsigned at = h & mask;; at = (at + 1) & mask) {
        const struct name_slot *sl = &x->slot[at];
        if (!sl->index1)
            return -1;
        if (sl->hash == h) {
            const char *other = name_of(m, sl->index1 - 1);
            if (strncmp(other, name, len) == 0 && other[len] == '\0')
                return sl->index1 - 1;
        }
    }
}

static void index_put(name_index *x, unsigned h, int index)
{
    unsigned mask = (unsigned)x->cap - 1, at = h & mask;
    while (x->slot[at].index1)
        at = (at + 1) & mask;
    x->slot[at] = (struct name_slot){h, index + 1};
    x->count++;
}

/* Room for one more name; 0, or -1 when out of memory. */
static int index_reserve(name_index *x)
{
    if (2 * (x->count + 1) > x->cap) {
        if (x->cap > (1 << 29))
            return -1;
        name_index bigger = {calloc((size_t)(x->cap ? 2 * x->cap : 64), sizeof *x->slot),
                             x->cap ? 2 * x->cap : 64, 0};
        if (!bigger.slot)
            return -1;
        for (int i = 0; i < x->cap; i++)
            if (x->slot[i].index1)
                index_put(&bigger, x->slot[i].hash, x->slot[i].index1 - 1);
        free(x->slot);
        *x = bigger;
    }
    return 0;
}

/* Add a name (not there yet) for index; 0, or -1 when out of memory. */
static int index_add(name_index *x, const char *name, int index)
{
    if (index_reserve(x))
        return -1;
    index_put(x, name_hash(name, strlen(name)), index);
    return 0;
}

static const char *param_name_of(const spt_model *m, int i) { return m->param_names[i]; }
static const char *body_name_of(const spt_model *m, int b) { return m->bodies[b].name; }
static const char *joint_name_of(const spt_model *m, int b) { return m->bodies[b].joint.name; }

int spti_param_find(const spt_model *m, const char *name, size_t len)
{
    return index_find(&m->param_by_name, m, param_name_of, name, len);
}

static const char *const reserved[] = {"Omega", "pi",  "sin", "cos",  "tan",
                                       "sqrt",  "exp", "log", "abs", "atan2"};

int spti_model_valid_name(const char *name)
{
    if (!name || !(isalpha((unsigned char)name[0]) || name[0] == '_'))
        return 0;
    for (const char *c = name; *c; c++)
        if (!(isalnum((unsigned char)*c) || *c == '_'))
            return 0;
    for (size_t i = 0; i < sizeof reserved / sizeof *reserved; i++)
        if (strcmp(name, reserved[i]) == 0)
            return 0;
    return 1;
}

static char *copy_string(const char *s)
{
    size_t n = strlen(s) + 1;
    char *c = malloc(n);
    if (c)
        memcpy(c, s, n);
    return c;
}

static spt_expr push_node(spt_model *m, expr_node node)
{
    if (grow((void **)&m->nodes, &m->cap_nodes, m->nnodes, sizeof *m->nodes))
        return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    /* the span spt_expr_value evaluates: operands always precede their node */
    node.lo = m->nnodes;
    if (node.kind == NODE_UNARY || node.kind == NODE_BINARY)
        node.lo = m->nodes[node.a].lo;
    if (node.kind == NODE_BINARY && m->nodes[node.b].lo < node.lo)
        node.lo = m->nodes[node.b].lo;
    m->nodes[m->nnodes] = node;
    return m->nnodes++;
}

spt_model *spt_model_create(void)
{
    spt_model *m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    /* Node 0 is the constant 0 and node 1 the constant 1 (SPT_ZERO, SPT_ONE), so that a
     * zero-initialised descriptor means zero; parameter 0 is the spin speed. */
    if (push_node(m, (expr_node){.kind = NODE_CONST, .value = 0}) != SPT_ZERO ||
        push_node(m, (expr_node){.kind = NODE_CONST, .value = 1}) != SPT_ONE ||
        spt_param(m, "Omega", 0) < 0) {
        spt_model_free(m);
        return NULL;
    }
    spt_expr gz = spt_const(m, -9.80665);
    if (gz < 0) {
        spt_model_free(m);
        return NULL;
    }
    m->gravity[2] = gz;
    return m;
}

void spt_model_free(spt_model *m)
{
    if (!m)
        return;
    for (int i = 0; i < m->nparam; i++)
        free(m->param_names[i]);
    for (int b = 1; b <= m->nbody; b++) {
        free(m->bodies[b].name);
        free(m->bodies[b].joint_name);
    }
    free(m->nodes);
    free(m->param_names);
    free(m->param_nominal);
    free(m->param_tol);
    free(m->param_by_name.slot);
    free(m->body_by_name.slot);
    free(m->joint_by_name.slot);
    free(m->bodies);
    free(m->masses);
    free(m->tols);
    free(m->corr);
    free(m->free_body);
    free(m->pres_body);
    spti_loops_free(m);
    free(m);
}

/* 0 once finalized: the building call fails with SPT_EINVAL and, as every call after
 * finalize, leaves the model (its error record too) as it is. */
static int building(const spt_model *m)
{
    return m && !m->finalized;
}

static int valid_expr(const spt_model *m, spt_expr e)
{
    return e >= 0 && e < m->nnodes;
}

spt_expr spt_const(spt_model *m, double value)
{
    if (!building(m))
        return -SPT_EINVAL;
    if (!isfinite(value))
        return -spti_model_fail(m, SPT_EDOMAIN, 0, 0, "constant is not finite");
    return push_node(m, (expr_node){.kind = NODE_CONST, .value = value});
}

spt_expr spt_param(spt_model *m, const char *name, double nominal)
{
    if (!building(m) || !name || !*name)
        return -SPT_EINVAL;
    if (spt_param_index(m, name) >= 0)
        return -spti_model_fail(m, SPT_ENAME, 0, 0, "duplicate parameter '%s'", name);
    /* Omega is made by spt_model_create; every other name must be usable in text */
    if (m->nparam > 0 && !spti_model_valid_name(name))
        return -spti_model_fail(m, SPT_ENAME, 0, 0,
                           "'%s' cannot name a parameter (a letter or _, then letters, "
                           "digits, _; not Omega, pi or a function)",
                           name);
    if (!isfinite(nominal))
        return -spti_model_fail(m, SPT_EDOMAIN, 0, 0, "parameter '%s' is not finite", name);
    if (grow((void **)&m->param_names, &m->cap_param, m->nparam, sizeof *m->param_names))
        return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    /* each array grows by itself: a realloc per call would copy it every time with
     * allocators that do not resize in place (quadratic in the parameters) */
    if (grow((void **)&m->param_nominal, &m->cap_nominal, m->nparam, sizeof *m->param_nominal) ||
        grow((void **)&m->param_tol, &m->cap_ptol, m->nparam, sizeof *m->param_tol))
        return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    char *copy = copy_string(name);
    if (!copy)
        return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    int index = m->nparam;
    spt_expr e = push_node(m, (expr_node){.kind = NODE_PARAM, .a = index});
    if (e < 0) {
        free(copy);
        return e;
    }
    m->param_names[index] = copy;
    if (index_add(&m->param_by_name, copy, index)) {
        m->nnodes--; /* the node just pushed */
        free(copy);
        return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    }
    m->param_nominal[index] = nominal;
    m->param_tol[index] = -1;
    m->nparam++;
    return e;
}

spt_expr spt_param_ref(spt_model *m, const char *name)
{
    if (!building(m) || !name)
        return -SPT_EINVAL;
    int index = spt_param_index(m, name);
    if (index < 0)
        return -spti_model_fail(m, SPT_ENAME, 0, 0, "unknown parameter '%s'", name);
    return push_node(m, (expr_node){.kind = NODE_PARAM, .a = index});
}

spt_expr spt_omega(spt_model *m)
{
    return spt_param_ref(m, "Omega");
}

static int is_unary(spt_op op)
{
    return op == SPT_OP_NEG || (op >= SPT_OP_SIN && op <= SPT_OP_ABS);
}

spt_expr spt_unary(spt_model *m, spt_op op, spt_expr a)
{
    if (!building(m))
        return -SPT_EINVAL;
    if (!is_unary(op) || !valid_expr(m, a))
        return -spti_model_fail(m, SPT_EINVAL, 0, 0, "bad unary operation or operand");
    return push_node(m, (expr_node){.kind = NODE_UNARY, .op = op, .a = a});
}

spt_expr spt_binary(spt_model *m, spt_op op, spt_expr a, spt_expr b)
{
    if (!building(m))
        return -SPT_EINVAL;
    if (is_unary(op) || (int)op < 0 || op > SPT_OP_ATAN2 || !valid_expr(m, a) ||
        !valid_expr(m, b))
        return -spti_model_fail(m, SPT_EINVAL, 0, 0, "bad binary operation or operand");
    return push_node(m, (expr_node){.kind = NODE_BINARY, .op = op, .a = a, .b = b});
}

int spt_expr_value(const spt_model *m, spt_expr e, double omega, double *value,
                   spt_error *err)
{
    if (!m || !valid_expr(m, e) || !value)
        return spti_error_set(err, SPT_EINVAL, 0, 0, "spt_expr_value: bad arguments");
    /* Only the nodes from e's lowest dependency to e, and the nominal parameters
     * themselves unless Omega differs: the cost of e, not of the whole tape (the loader
     * checks every field this way). */
    int lo = m->nodes[e].lo;
    int own = omega != m->param_nominal[0];
    double *param = own ? malloc((size_t)m->nparam * sizeof *param) : NULL;
    double *tape = malloc((size_t)(e - lo + 1) * sizeof *tape);
    if ((own && !param) || !tape) {
        free(param);
        free(tape);
        return spti_error_set(err, SPT_ENOMEM, 0, 0, "out of memory");
    }
    if (own) {
        memcpy(param, m->param_nominal, (size_t)m->nparam * sizeof *param);
        param[0] = omega;
    }
    spti_tape_span_real(m, own ? param : m->param_nominal, lo, e + 1, tape);
    *value = tape[e - lo];
    free(param);
    free(tape);
    if (!isfinite(*value))
        return spti_error_set(err, SPT_EDOMAIN, 0, 0,
                              "expression is not finite (division by zero or a function "
                              "outside its domain)");
    return SPT_OK;
}

void spt_joint_init(spt_joint *j)
{
    if (!j)
        return;
    memset(j, 0, sizeof *j);
    j->type = SPT_REVOLUTE;
    j->parent = SPT_GROUND;
    j->axis[2] = SPT_ONE;
}

void spt_joint_set_axis(spt_joint *j, spt_expr x, spt_expr y, spt_expr z)
{
    if (!j)
        return;
    j->axis[0] = x;
    j->axis[1] = y;
    j->axis[2] = z;
}

static int joint_exprs_valid(const spt_model *m, const spt_joint *j)
{
    const spt_expr scalars[] = {j->rotation_angle, j->speed,  j->stiffness,
                                j->rest,           j->damping, j->force,
                                j->initial};
    for (size_t i = 0; i < sizeof scalars / sizeof *scalars; i++)
        if (!valid_expr(m, scalars[i]))
            return 0;
    for (int k = 0; k < 3; k++)
        if (!valid_expr(m, j->at[k]) || !valid_expr(m, j->rotation_axis[k]) ||
            !valid_expr(m, j->axis[k]))
            return 0;
    return 1;
}

static int find_joint(const spt_model *m, const char *name)
{
    return index_find(&m->joint_by_name, m, joint_name_of, name, strlen(name));
}

static int find_body(const spt_model *m, const char *name)
{
    return index_find(&m->body_by_name, m, body_name_of, name, strlen(name));
}

int spt_body_add(spt_model *m, const char *name, const spt_joint *joint)
{
    if (!building(m))
        return -SPT_EINVAL;
    if (!name || !*name || !joint || !joint->name || !*joint->name)
        return -spti_model_fail(m, SPT_EINVAL, joint ? joint->line : 0, joint ? joint->col : 0,
                           "a body and its joint need names");
    int line = joint->line, col = joint->col;
    if (strcmp(name, "ground") == 0 || find_body(m, name) >= 0)
        return -spti_model_fail(m, SPT_ENAME, line, col, "duplicate body name '%s'", name);
    if (find_joint(m, joint->name) >= 0)
        return -spti_model_fail(m, SPT_ENAME, line, col, "duplicate joint name '%s'", joint->name);
    if (joint->parent < 0 || joint->parent > m->nbody)
        return -spti_model_fail(m, SPT_EINVAL, line, col,
                           "joint '%s': parent %d is not a body added before it",
                           joint->name, joint->parent);
    if (joint->type != SPT_REVOLUTE && joint->type != SPT_PRISMATIC &&
        joint->type != SPT_FIXED)
        return -spti_model_fail(m, SPT_EINVAL, line, col, "joint '%s': unknown type", joint->name);
    if (!joint_exprs_valid(m, joint))
        return -spti_model_fail(m, SPT_EINVAL, line, col, "joint '%s': bad expression handle",
                           joint->name);
    /* The bodies array keeps index 0 for the ground. */
    int count = m->nbody + 1;
    if (grow((void **)&m->bodies, &m->cap_body, count + 1, sizeof *m->bodies))
        return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    body_info *b = &m->bodies[count];
    memset(b, 0, sizeof *b);
    b->name = copy_string(name);
    char *jname = copy_string(joint->name);
    if (!b->name || !jname) {
        free(b->name);
        free(jname);
        return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    }
    b->joint = *joint;
    b->joint_name = jname;
    b->joint.name = jname;
    b->coord = b->free_index = b->pres_index = -1;
    if (index_reserve(&m->body_by_name) || index_reserve(&m->joint_by_name)) {
        free(b->name);
        free(jname);
        return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    }
    index_add(&m->body_by_name, b->name, count);
    index_add(&m->joint_by_name, jname, count);
    m->nbody = count;
    return count;
}

static int add_mass(spt_model *m, mass_element e)
{
    if (!building(m))
        return SPT_EINVAL;
    e.line = m->next_line;
    e.col = m->next_col;
    if (e.body < 1 || e.body > m->nbody)
        return spti_model_fail(m, SPT_EINVAL, e.line, e.col, "mass element on unknown body %d",
                          e.body);
    int ok = valid_expr(m, e.mass) && valid_expr(m, e.length);
    for (int k = 0; k < 3; k++)
        ok = ok && valid_expr(m, e.vec[k]) && valid_expr(m, e.at[k]);
    for (int k = 0; k < 6; k++)
        ok = ok && valid_expr(m, e.inertia[k]);
    if (!ok)
        return spti_model_fail(m, SPT_EINVAL, e.line, e.col, "mass element: bad expression handle");
    if (grow((void **)&m->masses, &m->cap_mass, m->nmass, sizeof *m->masses))
        return spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    m->masses[m->nmass++] = e;
    return SPT_OK;
}

int spt_add_point(spt_model *m, int body, spt_expr mass, const spt_expr at[3])
{
    if (!at)
        return SPT_EINVAL;
    mass_element e = {.kind = MASS_POINT, .body = body, .mass = mass};
    memcpy(e.vec, at, sizeof e.vec);
    return add_mass(m, e);
}

int spt_add_rod(spt_model *m, int body, spt_expr mass, spt_expr length,
                const spt_expr direction[3], const spt_expr at[3])
{
    if (!direction || !at)
        return SPT_EINVAL;
    mass_element e = {.kind = MASS_ROD, .body = body, .mass = mass, .length = length};
    memcpy(e.vec, direction, sizeof e.vec);
    memcpy(e.at, at, sizeof e.at);
    return add_mass(m, e);
}

int spt_add_inertia(spt_model *m, int body, spt_expr mass, const spt_expr com[3],
                    const spt_expr inertia[6])
{
    if (!com || !inertia)
        return SPT_EINVAL;
    mass_element e = {.kind = MASS_INERTIA, .body = body, .mass = mass};
    memcpy(e.vec, com, sizeof e.vec);
    memcpy(e.inertia, inertia, sizeof e.inertia);
    return add_mass(m, e);
}

int spt_set_gravity(spt_model *m, const spt_expr g[3])
{
    if (!building(m) || !g)
        return SPT_EINVAL;
    for (int k = 0; k < 3; k++)
        if (!valid_expr(m, g[k]))
            return spti_model_fail(m, SPT_EINVAL, 0, 0, "gravity: bad expression handle");
    memcpy(m->gravity, g, sizeof m->gravity);
    return SPT_OK;
}

void spt_set_location(spt_model *m, int line, int col)
{
    if (building(m)) {
        m->next_line = line;
        m->next_col = col;
    }
}

int spt_add_tolerance(spt_model *m, const spt_tolerance *t)
{
    if (!building(m) || !t)
        return SPT_EINVAL;
    if (t->param < 1 || t->param >= m->nparam)
        return spti_model_fail(m, SPT_EINVAL, m->next_line, m->next_col,
                          "tolerance on an unknown parameter");
    if (!(t->tol >= 0) || !isfinite(t->tol))
        return spti_model_fail(m, SPT_EINVAL, m->next_line, m->next_col,
                          "tolerance on '%s' must be finite and not negative",
                          m->param_names[t->param]);
    if (t->dist != SPT_DIST_NORMAL && t->dist != SPT_DIST_UNIFORM)
        return spti_model_fail(m, SPT_EINVAL, m->next_line, m->next_col,
                          "tolerance on '%s': unknown distribution", m->param_names[t->param]);
    if (m->param_tol[t->param] >= 0) {
        m->tols[m->param_tol[t->param]] = *t;
        return SPT_OK;
    }
    if (grow((void **)&m->tols, &m->cap_tol, m->ntol, sizeof *m->tols))
        return spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    m->param_tol[t->param] = m->ntol;
    m->tols[m->ntol++] = *t;
    return SPT_OK;
}

int spt_add_correlation(spt_model *m, int param_a, int param_b, double rho)
{
    if (!building(m))
        return SPT_EINVAL;
    int line = m->next_line, col = m->next_col;
    if (param_a < 1 || param_a >= m->nparam || param_b < 1 || param_b >= m->nparam)
        return spti_model_fail(m, SPT_EINVAL, line, col, "correlation of an unknown parameter");
    if (param_a == param_b)
        return spti_model_fail(m, SPT_EMODEL, line, col,
                          "correlation of '%s' with itself", m->param_names[param_a]);
    if (!(fabs(rho) <= 1))
        return spti_model_fail(m, SPT_EMODEL, line, col,
                          "correlation of '%s' and '%s' must be in [-1, 1] (it is %g)",
                          m->param_names[param_a], m->param_names[param_b], rho);
    if (m->ncorr == 0)
        m->corr_line = line, m->corr_col = col;
    /* a pair given again is merged at finalize (the last rho wins, as in the matrix) */
    if (grow((void **)&m->corr, &m->cap_corr, m->ncorr, sizeof *m->corr))
        return spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    m->corr[m->ncorr++] = (struct correlation){param_a, param_b, rho, line, col};
    return SPT_OK;
}

int spt_ntolerance(const spt_model *m)
{
    return m ? m->ntol : 0;
}

int spt_ncorrelation(const spt_model *m)
{
    return m ? m->ncorr : 0;
}

int spt_correlation_at(const spt_model *m, int i, int *param_a, int *param_b, double *rho)
{
    if (!m || i < 0 || i >= m->ncorr)
        return SPT_EINVAL;
    if (param_a)
        *param_a = m->corr[i].a;
    if (param_b)
        *param_b = m->corr[i].b;
    if (rho)
        *rho = m->corr[i].rho;
    return SPT_OK;
}

/* A correlation's unordered pair and position, sorted by all three. */
struct pair_key {
    int lo, hi, pos;
};

static int by_pair(const void *pa, const void *pb)
{
    const struct pair_key *x = pa, *y = pb;
    if (x->lo != y->lo)
        return x->lo < y->lo ? -1 : 1;
    if (x->hi != y->hi)
        return x->hi < y->hi ? -1 : 1;
    return (x->pos > y->pos) - (x->pos < y->pos);
}

/* One entry per pair, where it was first given, with the last rho; and both parameters
 * must have a tolerance (a correlation is one between two tolerances). */
static int correlations_merge(spt_model *m)
{
    for (int c = 0; c < m->ncorr; c++) {
        const struct correlation *k = &m->corr[c];
        int none = m->param_tol[k->a] < 0 ? k->a : m->param_tol[k->b] < 0 ? k->b : -1;
        if (none >= 0)
            return spti_model_fail(m, SPT_EMODEL, k->line, k->col,
                              "correlation of '%s' and '%s': '%s' has no tolerance (a "
                              "correlation is between two tolerances)",
                              m->param_names[k->a], m->param_names[k->b],
                              m->param_names[none]);
    }
    if (m->ncorr < 2)
        return SPT_OK;
    struct pair_key *key = malloc((size_t)m->ncorr * sizeof *key);
    if (!key)
        return spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    for (int c = 0; c < m->ncorr; c++) {
        int a = m->corr[c].a, b = m->corr[c].b;
        key[c] = (struct pair_key){a < b ? a : b, a < b ? b : a, c};
    }
    qsort(key, (size_t)m->ncorr, sizeof *key, by_pair);
    for (int g = 0, e; g < m->ncorr; g = e) {
        for (e = g + 1; e < m->ncorr && key[e].lo == key[g].lo && key[e].hi == key[g].hi; e++)
            m->corr[key[e].pos].a = -1; /* merged into the first */
        m->corr[key[g].pos].rho = m->corr[key[e - 1].pos].rho;
    }
    free(key);
    int kept = 0;
    for (int c = 0; c < m->ncorr; c++)
        if (m->corr[c].a >= 0)
            m->corr[kept++] = m->corr[c];
    m->ncorr = kept;
    return SPT_OK;
}

const spt_tolerance *spt_tolerance_at(const spt_model *m, int i)
{
    return m && i >= 0 && i < m->ntol ? &m->tols[i] : NULL;
}

int spt_model_finalize(spt_model *m)
{
    if (!building(m))
        return SPT_EINVAL;
    double *tape = malloc((size_t)m->nnodes * sizeof *tape);
    if (!tape)
        return spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    spti_tape_real(m, m->nnodes, m->param_nominal, tape);
    int status = spti_model_validate_tape(m, tape, &m->err);
    if (!status)
        status = correlations_merge(m);
    if (!status)
        status = spti_correlation_validate(m);
    free(tape);
    if (status)
        return status;

    m->ncoord = m->nfree = m->npres = 0;
    for (int b = 1; b <= m->nbody; b++) {
        body_info *bi = &m->bodies[b];
        if (bi->joint.type == SPT_FIXED)
            continue;
        bi->coord = m->ncoord++;
        if (bi->joint.prescribed)
            bi->pres_index = m->npres++;
        else
            bi->free_index = m->nfree++;
    }
    if (m->nfree == 0)
        return spti_model_fail(m, SPT_EMODEL, 0, 0,
                          "the model has no free joint: nothing to solve for");
    m->free_body = malloc((size_t)m->nfree * sizeof *m->free_body);
    m->pres_body = malloc((size_t)(m->npres ? m->npres : 1) * sizeof *m->pres_body);
    if (!m->free_body || !m->pres_body)
        return spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    for (int b = 1; b <= m->nbody; b++) {
        if (m->bodies[b].free_index >= 0)
            m->free_body[m->bodies[b].free_index] = b;
        if (m->bodies[b].pres_index >= 0)
            m->pres_body[m->bodies[b].pres_index] = b;
    }
    spti_error_clear(&m->err);
    m->finalized = 1;
    return SPT_OK;
}

/* --------------------------------------------------------- introspection ---- */

int spt_nbody(const spt_model *m) { return m ? m->nbody : 0; }
int spt_nfree(const spt_model *m) { return m ? m->nfree : 0; }
int spt_nprescribed(const spt_model *m) { return m ? m->npres : 0; }
int spt_nparam(const spt_model *m) { return m ? m->nparam : 0; }

const char *spt_param_name(const spt_model *m, int i)
{
    return m && i >= 0 && i < m->nparam ? m->param_names[i] : NULL;
}

double spt_param_nominal(const spt_model *m, int i)
{
    return m && i >= 0 && i < m->nparam ? m->param_nominal[i] : 0;
}

int spt_param_index(const spt_model *m, const char *name)
{
    if (!m || !name)
        return -1;
    return spti_param_find(m, name, strlen(name));
}

static int valid_body(const spt_model *m, int b)
{
    return m && b >= 1 && b <= m->nbody;
}

const char *spt_body_name(const spt_model *m, int body)
{
    if (m && body == SPT_GROUND)
        return "ground";
    return valid_body(m, body) ? m->bodies[body].name : NULL;
}

int spt_body_parent(const spt_model *m, int body)
{
    return valid_body(m, body) ? m->bodies[body].joint.parent : -1;
}

const char *spt_joint_name(const spt_model *m, int body)
{
    return valid_body(m, body) ? m->bodies[body].joint.name : NULL;
}

spt_joint_type spt_joint_kind(const spt_model *m, int body)
{
    return valid_body(m, body) ? m->bodies[body].joint.type : SPT_FIXED;
}

int spt_joint_is_prescribed(const spt_model *m, int body)
{
    return valid_body(m, body) ? m->bodies[body].joint.prescribed : 0;
}

int spt_free_body(const spt_model *m, int i)
{
    return m && m->finalized && i >= 0 && i < m->nfree ? m->free_body[i] : -1;
}

int spt_prescribed_body(const spt_model *m, int i)
{
    return m && m->finalized && i >= 0 && i < m->npres ? m->pres_body[i] : -1;
}
