/* Helpers of the model loader that the command line shares (not the public API). */
#ifndef SPT_IO_H
#define SPT_IO_H

#include <stddef.h>

#include "spintol.h"

/* Value of a constant expression: numbers, pi, functions, + - * / ^; no parameters and
 * no Omega.  Returns SPT_OK or a status with the message in msg (at most msglen bytes)
 * and the 1-based column of the problem in *errcol (0 if none; errcol may be NULL). */
int spt_io_constant(const char *text, double *value, int *errcol, char *msg, size_t msglen);

/* 1 if name can name a parameter: letters, digits and _, not starting with a digit, and
 * none of Omega, pi or a function name. */
int spt_io_valid_name(const char *name);

#endif
