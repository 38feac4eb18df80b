/* Instantiates the generic mechanics (mechanics_tpl.h) for the three number types. */
#include "ad/ad.h"
#include "src/core/model_internal.h"

#define MECH_IMPL

#define NUM double
#define SUFFIX real
#define NUM_CONST real_const
#include "src/core/mechanics_tpl.h"
#undef NUM
#undef SUFFIX
#undef NUM_CONST

#define NUM ad_dual
#define SUFFIX dual
#define NUM_CONST dual_const
#include "src/core/mechanics_tpl.h"
#undef NUM
#undef SUFFIX
#undef NUM_CONST

#define NUM ad_hdual
#define SUFFIX hdual
#define NUM_CONST hdual_const
#include "src/core/mechanics_tpl.h"
#undef NUM
#undef SUFFIX
#undef NUM_CONST

/* The model's own double evaluation of the tape (validation, spt_expr_value). */
void expr_eval_tape_real(const spt_model *m, const double *param, double *out)
{
    mech_tape_real(m, param, out);
}
