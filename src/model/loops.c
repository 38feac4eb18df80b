/* Closed kinematic loops (DESIGN Sec. 9): building, validation and introspection of the
 * loop closures.  Each loop joins a point of one body to a point of another body (or of
 * the ground); a ball loop adds 3 equations, a hinge loop 5 (the points, and two
 * components that keep the axes parallel).  The equations themselves are evaluated with
 * the kinematics (src/mech/constraints_tpl.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "src/model/model.h"

static int loop_equations(spt_loop_type t)
{
    return t == SPT_LOOP_HINGE ? 5 : 3;
}

static int valid_handle(const spt_model *m, spt_expr e)
{
    return e >= 0 && e < m->nnodes;
}

static int handles_valid(const spt_model *m, const spt_loop *l)
{
    for (int k = 0; k < 3; k++)
        if (!valid_handle(m, l->at[k]) || !valid_handle(m, l->to_at[k]) ||
            !valid_handle(m, l->axis[k]) || !valid_handle(m, l->to_axis[k]))
            return 0;
    return 1;
}

/* An axis given as three handles is missing when all three are the constant 0. */
static int axis_missing(const spt_expr *a)
{
    return a[0] == SPT_ZERO && a[1] == SPT_ZERO && a[2] == SPT_ZERO;
}

void spt_loop_init(spt_loop *l)
{
    if (!l)
        return;
    memset(l, 0, sizeof *l);
    l->type = SPT_LOOP_BALL;
    l->body = 1;
    l->to = SPT_GROUND;
}

int spt_add_loop(spt_model *m, const spt_loop *l)
{
    if (!m || m->finalized)
        return -SPT_EINVAL;
    if (!l)
        return -spti_model_fail(m, SPT_EINVAL, 0, 0, "spt_add_loop: no loop");
    int line = l->line, col = l->col;
    if (!l->name || !*l->name)
        return -spti_model_fail(m, SPT_EINVAL, line, col, "a loop needs a name");
    for (int i = 0; i < m->nloop; i++)
        if (strcmp(m->loops[i].name, l->name) == 0)
            return -spti_model_fail(m, SPT_ENAME, line, col,
                                    "duplicate loop name '%s' (first at line %d)", l->name,
                                    m->loops[i].def.line);
    if (l->type != SPT_LOOP_BALL && l->type != SPT_LOOP_HINGE)
        return -spti_model_fail(m, SPT_EINVAL, line, col, "loop '%s': unknown type", l->name);
    if (l->body < 1 || l->body > m->nbody || l->to < 0 || l->to > m->nbody)
        return -spti_model_fail(m, SPT_EINVAL, line, col,
                                "loop '%s': body %d or %d does not exist (bodies 1..%d, or "
                                "the ground for the other end)",
                                l->name, l->body, l->to, m->nbody);
    if (l->body == l->to)
        return -spti_model_fail(m, SPT_EMODEL, line, col,
                                "loop '%s' joins body '%s' to itself: a loop closes a "
                                "chain between two different bodies",
                                l->name, m->bodies[l->body].name);
    if (!handles_valid(m, l))
        return -spti_model_fail(m, SPT_EINVAL, line, col, "loop '%s': bad expression handle",
                                l->name);
    if (l->type == SPT_LOOP_HINGE && (axis_missing(l->axis) || axis_missing(l->to_axis)))
        return -spti_model_fail(m, SPT_EMODEL, line, col,
                                "hinge loop '%s' needs an axis in each body (axis and "
                                "to_axis)",
                                l->name);
    if (m->nloop == m->cap_loop) {
        int cap = m->cap_loop ? 2 * m->cap_loop : 4;
        loop_info *nl = realloc(m->loops, (size_t)cap * sizeof *nl);
        if (!nl)
            return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
        m->loops = nl;
        m->cap_loop = cap;
    }
    size_t len = strlen(l->name) + 1;
    char *name = malloc(len);
    if (!name)
        return -spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    memcpy(name, l->name, len);
    loop_info *li = &m->loops[m->nloop];
    li->name = name;
    li->def = *l;
    li->def.name = name;
    li->row = m->ncon;
    m->ncon += loop_equations(l->type);
    return m->nloop++;
}

void spti_loops_free(spt_model *m)
{
    for (int i = 0; i < m->nloop; i++)
        free(m->loops[i].name);
    free(m->loops);
    m->loops = NULL;
    m->nloop = m->cap_loop = m->ncon = 0;
}

int spti_loops_nonfinite(const spt_model *m, const double *tape, spt_error *err)
{
    for (int i = 0; i < m->nloop; i++) {
        const spt_loop *l = &m->loops[i].def;
        for (int k = 0; k < 3; k++)
            if (!isfinite(tape[l->at[k]]) || !isfinite(tape[l->to_at[k]]) ||
                !isfinite(tape[l->axis[k]]) || !isfinite(tape[l->to_axis[k]]))
                return spti_error_set(err, SPT_EDOMAIN, l->line, l->col,
                                      "loop '%s': a value is not finite at these parameter "
                                      "values (division by zero, or a function outside its "
                                      "domain)",
                                      l->name);
    }
    return SPT_OK;
}

int spti_loops_validate(const spt_model *m, const double *tape, spt_error *err)
{
    int status = spti_loops_nonfinite(m, tape, err);
    for (int i = 0; i < m->nloop && !status; i++) {
        const spt_loop *l = &m->loops[i].def;
        if (l->type != SPT_LOOP_HINGE)
            continue;
        const spt_expr *axes[2] = {l->axis, l->to_axis};
        for (int a = 0; a < 2 && !status; a++) {
            double x = tape[axes[a][0]], y = tape[axes[a][1]], z = tape[axes[a][2]];
            if (x * x + y * y + z * z == 0)
                status = spti_error_set(err, SPT_EMODEL, l->line, l->col,
                                        "loop '%s': %s has zero length", l->name,
                                        a ? "to_axis" : "axis");
        }
    }
    return status;
}

int spt_nloop(const spt_model *m)
{
    return m ? m->nloop : 0;
}

const spt_loop *spt_loop_at(const spt_model *m, int i)
{
    return m && i >= 0 && i < m->nloop ? &m->loops[i].def : NULL;
}

int spt_nconstraint(const spt_model *m)
{
    return m ? m->ncon : 0;
}
