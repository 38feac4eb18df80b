/* CSV of the spintol command, and its comparison to stored answers (see tests/csv.h). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <check.h>

#include "tests/csv.h"

csv csv_parse(char *text)
{
    csv c = {0, 0, NULL, text};
    ck_assert_ptr_nonnull(text);
    int lines = 0;
    for (char *p = text; *p; p++)
        lines += *p == '\n';
    ck_assert_msg(lines >= 1, "no CSV header");
    for (char *p = text; *p && *p != '\n'; p++)
        c.ncol += *p == ',';
    c.ncol++;
    c.cell = malloc((size_t)lines * c.ncol * sizeof *c.cell);
    ck_assert_ptr_nonnull(c.cell);
    char *p = text;
    for (int r = 0; r < lines; r++) {
        char *end = strchr(p, '\n');
        ck_assert_ptr_nonnull(end);
        *end = '\0';
        int k = 0;
        for (char *f = p;; k++) {
            char *comma = strchr(f, ',');
            ck_assert_msg(k < c.ncol, "row %d has more than %d fields", r, c.ncol);
            c.cell[r * c.ncol + k] = f;
            if (!comma)
                break;
            *comma = '\0';
            f = comma + 1;
        }
        ck_assert_msg(k + 1 == c.ncol, "row %d has %d fields, the header %d", r, k + 1, c.ncol);
        p = end + 1;
    }
    c.nrow = lines - 1;
    return c;
}

void csv_free(csv *c)
{
    free(c->cell);
    free(c->text);
}

int csv_col(const csv *c, const char *name)
{
    for (int k = 0; k < c->ncol; k++)
        if (strcmp(c->cell[k], name) == 0)
            return k;
    ck_abort_msg("no column %s", name);
}

const char *csv_at(const csv *c, int row, int col)
{
    return c->cell[(row + 1) * c->ncol + col];
}

/* The field as a finite number, or 0 if it is not one. */
static int number(const char *s, double *v)
{
    char *end;
    *v = strtod(s, &end);
    return *s && *end == '\0' && isfinite(*v);
}

double csv_num(const csv *c, int row, const char *name)
{
    const char *s = csv_at(c, row, csv_col(c, name));
    double v;
    ck_assert_msg(number(s, &v), "row %d %s = '%s' is not a number", row, name, s);
    return v;
}

/* Append a line to the report while there is room. */
__attribute__((format(printf, 4, 5))) static void note(char *report, size_t len,
                                                       size_t *used, const char *fmt, ...)
{
    if (*used + 1 >= len)
        return;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(report + *used, len - *used, fmt, ap);
    va_end(ap);
    if (n > 0)
        *used = *used + (size_t)n < len ? *used + (size_t)n : len - 1;
}

int csv_compare(const csv *got, const csv *want, double rtol, double atol, char *report,
                size_t len)
{
    size_t used = 0;
    if (len)
        report[0] = '\0';
    if (got->ncol != want->ncol || got->nrow != want->nrow) {
        note(report, len, &used, "\n  %d rows of %d columns, the answer has %d of %d",
             got->nrow, got->ncol, want->nrow, want->ncol);
        return 1;
    }
    int differ = 0;
    for (int k = 0; k < want->ncol; k++)
        if (strcmp(got->cell[k], want->cell[k]) != 0) {
            if (differ++ < 8)
                note(report, len, &used, "\n  column %d is '%s', the answer's '%s'", k + 1,
                     got->cell[k], want->cell[k]);
        }
    for (int r = 0; r < want->nrow; r++)
        for (int k = 0; k < want->ncol; k++) {
            const char *g = csv_at(got, r, k), *w = csv_at(want, r, k);
            double gv, wv;
            int same = number(w, &wv)
                           ? number(g, &gv) && fabs(gv - wv) <= fmax(rtol * fabs(wv), atol)
                           : strcmp(g, w) == 0;
            if (!same && differ++ < 8)
                note(report, len, &used, "\n  row %d %s: '%s', the answer '%s'", r + 1,
                     want->cell[k], g, w);
        }
    if (differ > 8)
        note(report, len, &used, "\n  (%d cells in all)", differ);
    return differ;
}
