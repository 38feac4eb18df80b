/* Filling an error record (spt_error, include/spintol.h). */
#ifndef SPT_BASE_ERROR_H
#define SPT_BASE_ERROR_H

#include "spintol.h"

/* Record status, location and a printf-style text in e (NULL: nothing is recorded);
 * returns status, so that `return spti_error_set(...)` fails with it. */
int spti_error_set(spt_error *e, int status, int line, int column, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/* Back to "no error". */
void spti_error_clear(spt_error *e);

#endif
