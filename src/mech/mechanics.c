/* Instantiates the generic mechanics (mechanics_tpl.h) for the three number types. */
#include <stdlib.h>

#define MECH_IMPL
#include "src/mech/mechanics_all.h"

