/* The model's checks on one evaluation of the tape: finite values, positive masses and
 * lengths, physical inertias, non-zero axes (spt_model_finalize, spt_validate). */
#include <math.h>

#include "src/base/error.h"
#include "src/base/linalg.h"
#include "src/model/model.h"

/* |v| without overflow or underflow (an axis [0, 1e300, 1e300] is not zero or inf). */
static double norm3(const double *v)
{
    return hypot(hypot(v[0], v[1]), v[2]);
}

static int check_masses(const spt_model *m, const double *tape, spt_error *err)
{
    for (int i = 0; i < m->nmass; i++) {
        const mass_element *e = &m->masses[i];
        const char *body = m->bodies[e->body].name;
        if (!(tape[e->mass] > 0))
            return spti_error_set(err, SPT_EMODEL, e->line, e->col,
                                  "body '%s': mass must be positive (it is %g)", body,
                                  tape[e->mass]);
        double v[3] = {tape[e->vec[0]], tape[e->vec[1]], tape[e->vec[2]]};
        if (e->kind == MASS_ROD) {
            if (!(tape[e->length] > 0))
                return spti_error_set(err, SPT_EMODEL, e->line, e->col,
                                      "body '%s': rod length must be positive (it is %g)", body,
                                      tape[e->length]);
            if (norm3(v) == 0)
                return spti_error_set(err, SPT_EMODEL, e->line, e->col,
                                      "body '%s': rod direction has zero length", body);
        }
        if (e->kind == MASS_INERTIA) {
            const spt_expr *ie = e->inertia;
            /* tensor components: the products enter as they are (I_xy = -∫xy dm) */
            double J[9] = {tape[ie[0]], tape[ie[3]], tape[ie[4]], tape[ie[3]], tape[ie[1]],
                           tape[ie[5]], tape[ie[4]], tape[ie[5]], tape[ie[2]]};
            double p[3];
            if (spti_sym_eigenvalues(3, J, p))
                return spti_error_set(err, SPT_ELAPACK, e->line, e->col, "dsyev failed");
            /* principal moments: non-negative, and none larger than the other two */
            double tol = 1e-12 * (fabs(p[0]) + fabs(p[1]) + fabs(p[2]));
            if (p[0] < -tol || p[2] > p[0] + p[1] + tol)
                return spti_error_set(err, SPT_EMODEL, e->line, e->col,
                                      "body '%s': inertia is not physical: principal moments "
                                      "%g, %g, %g (negative, or one larger than the other two)",
                                      body, p[0], p[1], p[2]);
        }
    }
    return SPT_OK;
}

static int check_joints(const spt_model *m, const double *tape, spt_error *err)
{
    for (int b = 1; b <= m->nbody; b++) {
        const spt_joint *j = &m->bodies[b].joint;
        double axis[3] = {tape[j->axis[0]], tape[j->axis[1]], tape[j->axis[2]]};
        double rot[3] = {tape[j->rotation_axis[0]], tape[j->rotation_axis[1]],
                         tape[j->rotation_axis[2]]};
        if (j->type != SPT_FIXED && norm3(axis) == 0)
            return spti_error_set(err, SPT_EMODEL, j->line, j->col,
                                  "joint '%s': axis has zero length", j->name);
        if (tape[j->rotation_angle] != 0 && norm3(rot) == 0)
            return spti_error_set(err, SPT_EMODEL, j->line, j->col,
                                  "joint '%s': rotation axis has zero length", j->name);
        if (j->prescribed && j->type == SPT_FIXED)
            return spti_error_set(err, SPT_EMODEL, j->line, j->col,
                                  "joint '%s': a fixed joint cannot have a speed", j->name);
    }
    return SPT_OK;
}

static int all_finite(const double *tape, const spt_expr *e, int count)
{
    for (int i = 0; i < count; i++)
        if (!isfinite(tape[e[i]]))
            return 0;
    return 1;
}

int spti_model_nonfinite(const spt_model *m, const double *tape, spt_error *err)
{
    const char *what = "is not finite at these parameter values (division by zero, or a "
                       "function outside its domain)";
    if (!all_finite(tape, m->gravity, 3))
        return spti_error_set(err, SPT_EDOMAIN, 0, 0, "gravity %s", what);
    for (int b = 1; b <= m->nbody; b++) {
        const spt_joint *j = &m->bodies[b].joint;
        const spt_expr v[] = {j->at[0], j->at[1], j->at[2], j->rotation_axis[0],
                              j->rotation_axis[1], j->rotation_axis[2], j->rotation_angle,
                              j->axis[0], j->axis[1], j->axis[2], j->speed, j->stiffness,
                              j->rest, j->damping, j->force, j->initial};
        if (!all_finite(tape, v, (int)(sizeof v / sizeof *v)))
            return spti_error_set(err, SPT_EDOMAIN, j->line, j->col, "joint '%s': a value %s",
                                  j->name, what);
    }
    for (int i = 0; i < m->nmass; i++) {
        const mass_element *e = &m->masses[i];
        const spt_expr v[] = {e->mass, e->length, e->vec[0], e->vec[1], e->vec[2],
                              e->at[0], e->at[1], e->at[2], e->inertia[0], e->inertia[1],
                              e->inertia[2], e->inertia[3], e->inertia[4], e->inertia[5]};
        if (!all_finite(tape, v, (int)(sizeof v / sizeof *v)))
            return spti_error_set(err, SPT_EDOMAIN, e->line, e->col,
                                  "body '%s': a mass element's value %s", m->bodies[e->body].name,
                                  what);
    }
    return spti_loops_nonfinite(m, tape, err);
}

int spti_model_validate_tape(const spt_model *m, const double *tape, spt_error *err)
{
    int status = spti_model_nonfinite(m, tape, err);
    if (!status)
        status = check_joints(m, tape, err);
    if (!status)
        status = check_masses(m, tape, err);
    if (!status)
        status = spti_loops_validate(m, tape, err);
    return status;
}
