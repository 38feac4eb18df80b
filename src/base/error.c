/* The error record: status, location and text as fields. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "src/base/error.h"

int spti_error_vset(spt_error *e, int status, int line, int column, const char *fmt,
                    va_list ap)
{
    if (!e)
        return status;
    e->status = status;
    e->line = line;
    e->column = column;
    vsnprintf(e->text, sizeof e->text, fmt, ap);
    return status;
}

int spti_error_set(spt_error *e, int status, int line, int column, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    spti_error_vset(e, status, line, column, fmt, ap);
    va_end(ap);
    return status;
}

void spti_error_source(spt_error *e, const char *source)
{
    if (e)
        snprintf(e->source, sizeof e->source, "%s", source ? source : "");
}

void spti_error_clear(spt_error *e)
{
    if (e) {
        e->status = SPT_OK;
        e->line = e->column = 0;
        e->source[0] = '\0';
        e->text[0] = '\0';
    }
}
