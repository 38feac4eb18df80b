/* libFuzzer target: any bytes as a model file (the YAML loader, the expression parser
 * and the evaluation of every field), and the same bytes as one expression.  Nothing may
 * crash, leak, hang, or leave the message unterminated.  Build and run: tests/fuzz/run.sh;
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
    char err[256];
    int status = -1;
    memset(err, 'x', sizeof err);
    spt_model *m = spt_load_model_text((const char *)data, size, "fuzz.yaml", &status, err,
                                       sizeof err);
    check_terminated(err, sizeof err);
    if ((m == NULL) != (status != SPT_OK))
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
        if (x >= 0)
            spt_expr_value(e, x, 1.3, &v);
        else if (col < 0 || (size_t)col > size + 1)
            abort(); /* the column must point into the text (or just past its end) */
    }
    spt_model_free(e);
    free(text);
    return 0;
}
