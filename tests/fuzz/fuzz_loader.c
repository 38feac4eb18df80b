/* libFuzzer target: any bytes as a model file (the YAML loader, the expression parser
 * and the evaluation of every field), and the same bytes as one expression.  Nothing may
 * crash, leak, hang, or leave the error record inconsistent (unterminated text or
 * source, a negative location, a status that disagrees with the result).  Build and run: tests/fuzz/run.sh;
 * replay the corpus without libFuzzer: tests/fuzz/run-corpus.sh. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"

/* Expressions longer than this are not interesting and only slow the fuzzer down. */
#define MAX_EXPR 4096

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_terminated(const char *err, size_t len)
{
    if (!memchr(err, '\0', len))
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    spt_error err;
    memset(&err, 'x', sizeof err);
    spt_model *m = spt_load_model_text((const char *)data, size, "fuzz.yaml", &err);
    check_terminated(err.text, sizeof err.text);
    check_terminated(err.source, sizeof err.source);
    if ((m == NULL) != (err.status != SPT_OK) || err.line < 0 || err.column < 0 ||
        strcmp(err.source, "fuzz.yaml") != 0 || (m == NULL && err.text[0] == '\0'))
        abort();
    spt_model_free(m);

    if (size > MAX_EXPR)
        return 0;
    char *text = malloc(size + 1);
    spt_model *e = spt_model_create();
    if (text && e && spt_param(e, "a", 2.385) >= 0 && spt_param(e, "L1", -0.75) >= 0) {
        memcpy(text, data, size);
        text[size] = '\0';
        int col = 0;
        spt_expr x = spt_parse(e, text, &col);
        double v;
        if (x >= 0) {
            memset(&err, 'x', sizeof err);
            if (spt_expr_value(e, x, 1.3, &v, &err) != SPT_OK)
                check_terminated(err.text, sizeof err.text);
        }
        else if (col < 0 || (size_t)col > size + 1)
            abort(); /* the column must point into the text (or just past its end) */
    }
    spt_model_free(e);
    free(text);
    return 0;
}
