/* Instantiates the generic mechanics (mechanics_tpl.h) for the three number types. */
#define MECH_IMPL
#include "src/core/mechanics_all.h"

/* The model's own double evaluation of the tape (validation, spt_expr_value). */
void expr_eval_tape_real(const spt_model *m, const double *param, double *out)
{
    mech_tape_real(m, param, out);
}
