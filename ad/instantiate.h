/* Instantiate a number-type-generic template once per AD type.
 *
 * The includer defines AD_TEMPLATE as the template's path (a string) and includes this
 * file; the template is then read once per number type with
 *   NUM        the number type: double, ad_dual, ad_hdual, ad_dual2, ad_dual4 or ad_hdualv
 *   SUFFIX     its name suffix: real, dual, hdual, dual2, dual4 or hdualv
 *   NUM_CONST  the constructor of a constant NUM from a double
 * This is the one list of the number types: a template never keeps a copy per type.
 * No include guard: each template includes it once for its declarations and once more
 * for its definitions. */
#include "ad/ad.h"

#ifndef AD_TEMPLATE
#error "define AD_TEMPLATE before including ad/instantiate.h"
#endif

#define NUM double
#define SUFFIX real
#define NUM_CONST real_const
#include AD_TEMPLATE
#undef NUM
#undef SUFFIX
#undef NUM_CONST

#define NUM ad_dual
#define SUFFIX dual
#define NUM_CONST dual_const
#include AD_TEMPLATE
#undef NUM
#undef SUFFIX
#undef NUM_CONST

#define NUM ad_hdual
#define SUFFIX hdual
#define NUM_CONST hdual_const
#include AD_TEMPLATE
#undef NUM
#undef SUFFIX
#undef NUM_CONST

/* several tangents per pass (ad/dualv.h): the columns of K̂ and Ĉ, 2 or 4 at a time */
#define NUM ad_dual2
#define SUFFIX dual2
#define NUM_CONST dual2_const
#include AD_TEMPLATE
#undef NUM
#undef SUFFIX
#undef NUM_CONST

#define NUM ad_dual4
#define SUFFIX dual4
#define NUM_CONST dual4_const
#include AD_TEMPLATE
#undef NUM
#undef SUFFIX
#undef NUM_CONST

/* several hyper-dual passes in one (ad/hdualv.h): the sensitivities' lanes */
#define NUM ad_hdualv
#define SUFFIX hdualv
#define NUM_CONST hdualv_const
#include AD_TEMPLATE
#undef NUM
#undef SUFFIX
#undef NUM_CONST
