/* The generic mechanics (mechanics_tpl.h) declared for double, dual and hyper-dual:
 * types geom_real, frame_dual, params_hdual, ... and functions mech_inverse_dual, ... */
#ifndef SPT_MECHANICS_H
#define SPT_MECHANICS_H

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

#endif
