/* Instantiates the generic mechanics (mechanics_tpl.h) for the three number types. */
#define MECH_IMPL
#include "src/core/mechanics_all.h"

/* The model's own double evaluation of the tape (validation, spt_expr_value). */
void expr_eval_tape_real(const spt_model *m, const double *param, double *out)
{
    mech_tape_real(m, param, out);
}

/* Nodes lo..hi-1 only (spt_expr_value of one expression). */
void spti_eval_span_real(const spt_model *m, const double *param, int lo, int hi, double *out)
{
    mech_tape_span_real(m, param, lo, hi, out);
}
