/* The generic mechanics (mechanics_tpl.h) for the three number types: declarations, or
 * with MECH_IMPL defined the definitions (src/core/mechanics.c).  No include guard:
 * mechanics.h includes it once, mechanics.c once more with MECH_IMPL. */
#include "ad/ad.h"
#include "src/core/model_internal.h"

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
