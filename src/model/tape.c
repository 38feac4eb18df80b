/* Instantiates the expression tape (tape_tpl.h) for the three number types. */
#include <math.h>

#define TAPE_IMPL
#include "src/model/tape.h"
