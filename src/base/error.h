/* Filling an error record (spt_error, include/spintol.h). */
#ifndef SPT_BASE_ERROR_H
#define SPT_BASE_ERROR_H

#include <stdarg.h>

#include "spintol.h"

/* Record status, location and a printf-style text in e (NULL: nothing is recorded);
 * returns status, so that `return spti_error_set(...)` fails with it.  The source is
 * left as it is. */
int spti_error_set(spt_error *e, int status, int line, int column, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;
/* The same with a va_list. */
int spti_error_vset(spt_error *e, int status, int line, int column, const char *fmt,
                    va_list ap)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 0)))
#endif
    ;

/* The file (or name) the location refers to; NULL: none.  Truncated to fit. */
void spti_error_source(spt_error *e, const char *source);

/* Back to "no error": status SPT_OK, no location, no source, no text. */
void spti_error_clear(spt_error *e);

#endif
