/* The generic mechanics (mechanics_tpl.h) for the four number types: declarations, or
 * with MECH_IMPL defined the definitions (src/mech/mechanics.c).  No include guard:
 * mechanics.h includes it once, mechanics.c once more with MECH_IMPL. */
#include "src/model/tape.h"

#define AD_TEMPLATE "src/mech/mechanics_tpl.h"
#include "ad/instantiate.h"
#undef AD_TEMPLATE
