/* Instantiates the generic mechanics (mechanics_tpl.h) for the three number types. */
#define MECH_IMPL
#include "src/mech/mechanics_all.h"

