/* The expression tape in double, dual and hyper-dual: spti_tape_real, spti_tape_dual,
 * spti_tape_hdual, spti_tape_hdualv (src/model/tape_tpl.h).  No include guard: src/model/tape.c includes
 * it once more with TAPE_IMPL. */
#include "src/model/model.h"

#define AD_TEMPLATE "src/model/tape_tpl.h"
#include "ad/instantiate.h"
#undef AD_TEMPLATE
