/* The CSV the spintol command writes, read back for the CLI tests, and compared to a
 * stored answer cell by cell to a stated precision (tests/csv.c). */
#ifndef SPT_TEST_CSV_H
#define SPT_TEST_CSV_H

#include <stddef.h>

typedef struct {
    int ncol, nrow;
    char **cell; /* (nrow + 1) x ncol, row 0 the header */
    char *text;
} csv;

/* Split CSV text (no quoting: spintol never quotes); takes ownership of text.  Every
 * row must have the header's number of fields (the test fails otherwise). */
csv csv_parse(char *text);
void csv_free(csv *c);
/* The column with this header (the test fails if there is none). */
int csv_col(const csv *c, const char *name);
/* The cell of data row `row` (0 = the first after the header). */
const char *csv_at(const csv *c, int row, int col);
/* A numeric cell: the whole field must be a finite number. */
double csv_num(const csv *c, int row, const char *name);

/* got against a stored answer want: the same header and number of rows; a cell that
 * holds a number in want must hold one in got within max(rtol |want|, atol); any other
 * cell (a status, an empty field) must be the same string.  Returns the number of cells
 * that differ; the first few are described in report (len bytes, terminated). */
int csv_compare(const csv *got, const csv *want, double rtol, double atol, char *report,
                size_t len);

#endif
