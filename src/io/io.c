/* Constants and names shared by the model loader and the command line. */
#include <ctype.h>
#include <stdio.h>
#include <string.h>

#include "src/model/model.h"
#include "spintol_io.h"

int spt_io_valid_name(const char *name)
{
    return spti_model_valid_name(name);
}

/* The first name that is neither pi nor a function call: a constant cannot have one.
 * Numbers are skipped whole, so that the e of 1e5 is not taken for a name.  Returns its
 * byte offset and length, or -1. */
static long find_name(const char *s, size_t *len)
{
    size_t i = 0;
    while (s[i]) {
        unsigned char c = (unsigned char)s[i];
        if (isdigit(c) || c == '.') {
            while (isdigit((unsigned char)s[i]) || s[i] == '.')
                i++;
            if (s[i] == 'e' || s[i] == 'E') {
                size_t k = i + 1;
                if (s[k] == '+' || s[k] == '-')
                    k++;
                if (isdigit((unsigned char)s[k]))
                    i = k;
                while (isdigit((unsigned char)s[i]))
                    i++;
            }
        } else if (isalpha(c) || c == '_') {
            size_t start = i;
            while (isalnum((unsigned char)s[i]) || s[i] == '_')
                i++;
            size_t k = i;
            while (s[k] == ' ' || s[k] == '\t')
                k++;
            int is_pi = i - start == 2 && memcmp(s + start, "pi", 2) == 0;
            if (s[k] != '(' && !is_pi) {
                *len = i - start;
                return (long)start;
            }
        } else {
            i++;
        }
    }
    return -1;
}

int spt_io_constant(const char *text, double *value, int *errcol, char *msg, size_t msglen)
{
    if (errcol)
        *errcol = 0;
    if (msg && msglen)
        msg[0] = '\0';
    if (!text || !value)
        return SPT_EINVAL;
    size_t len = 0;
    long at = find_name(text, &len);
    if (at >= 0) {
        if (errcol)
            *errcol = (int)at + 1;
        if (msg && msglen)
            snprintf(msg, msglen, "'%.*s': a number is expected here, not a name "
                     "(a formula of numbers, pi and functions is fine)",
                     (int)(len > 64 ? 64 : len), text + at);
        return SPT_EMODEL;
    }
    /* Parsed in a model of its own, which has no parameters to find. */
    spt_model *m = spt_model_create();
    if (!m) {
        if (msg && msglen)
            snprintf(msg, msglen, "out of memory");
        return SPT_ENOMEM;
    }
    int col = 0;
    spt_error err;
    spt_expr e = spt_parse(m, text, &col);
    int status = e < 0 ? -e : spt_expr_value(m, e, 0.0, value, &err);
    if (status) {
        if (errcol)
            *errcol = e < 0 ? col : 1;
        if (msg && msglen)
            snprintf(msg, msglen, "%s", e < 0 ? spt_model_error(m) : err.text);
    }
    spt_model_free(m);
    return status;
}
