/* The generic mechanics (mechanics_tpl.h) declared for double, dual and hyper-dual:
 * types geom_real, frame_dual, params_hdual, ... and functions spti_mech_inverse_dual, ... */
#ifndef SPT_MECHANICS_H
#define SPT_MECHANICS_H

#include "src/mech/mechanics_all.h"

#endif
