/* The expression parser: text -> expression handles, built with the public builders.
 *
 * Grammar (recursive descent, one function per level):
 *     expr    = term { ("+" | "-") term }
 *     term    = unary { ("*" | "/") unary }
 *     unary   = ("-" | "+") unary | power
 *     power   = primary [ "^" unary ]          right-associative; -2^2 = -4, 2^-1 = 0.5
 *     primary = number | name | name "(" expr { "," expr } ")" | "(" expr ")"
 * Names: parameters, Omega (the spin speed), pi.  Functions: sin cos tan sqrt exp log
 * abs, atan2(y, x).  Numbers: digits [. digits] [e [+-] digits], or . digits.
 * Errors go through spti_model_fail() with the 1-based column of the offending token. */
#include <ctype.h>
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/model/model.h"

#define PARSE_PI 3.14159265358979323846
/* Deep enough for any formula a person writes, shallow enough for any stack. */
#define PARSE_MAX_DEPTH 200
/* Longest number we convert through a stack buffer; longer ones are malformed. */
#define PARSE_MAX_NUMBER 128

typedef struct {
    spt_model *m;
    const char *s; /* the text, NUL-terminated */
    size_t pos;    /* next character */
    int depth;
    int errcol;    /* 1-based column of the error, 0 if none */
} parser;

static const struct {
    const char *name;
    spt_op op;
    int nargs;
} functions[] = {
    {"sin", SPT_OP_SIN, 1},   {"cos", SPT_OP_COS, 1}, {"tan", SPT_OP_TAN, 1},
    {"sqrt", SPT_OP_SQRT, 1}, {"exp", SPT_OP_EXP, 1}, {"log", SPT_OP_LOG, 1},
    {"abs", SPT_OP_ABS, 1},   {"atan2", SPT_OP_ATAN2, 2},
};
#define NFUNCTIONS (sizeof functions / sizeof functions[0])

static spt_expr parse_expr(parser *p);

/* Record an error at byte `at` of the text; returns the negated status. */
#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static int fail(parser *p, int status, size_t at, const char *fmt, ...)
{
    char msg[SPT_MSG_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    p->errcol = (int)at + 1;
    spti_model_fail(p->m, status, 0, p->errcol, "%s", msg);
    return -status;
}

static void skip_space(parser *p)
{
    while (p->s[p->pos] == ' ' || p->s[p->pos] == '\t' || p->s[p->pos] == '\n' ||
           p->s[p->pos] == '\r')
        p->pos++;
}

static int is_name_start(char c) { return isalpha((unsigned char)c) || c == '_'; }
static int is_name_char(char c) { return isalnum((unsigned char)c) || c == '_'; }

/* "unexpected X, expected Y", X the token at `at`. */
static int fail_unexpected(parser *p, size_t at, const char *what)
{
    const char *t = p->s + at;
    if (*t == '\0')
        return fail(p, SPT_EMODEL, at, "syntax error: unexpected end of expression, expected %s",
                    what);
    /* a whole name or number, else the one character */
    int len = 1;
    int word = is_name_char(t[0]) || t[0] == '.';
    while (word && len < 32 && (is_name_char(t[len]) || t[len] == '.'))
        len++;
    if (!isprint((unsigned char)t[0]))
        return fail(p, SPT_EMODEL, at, "syntax error: unexpected character 0x%02x, expected %s",
                    (unsigned char)t[0], what);
    return fail(p, SPT_EMODEL, at, "syntax error: unexpected '%.*s', expected %s", len, t, what);
}

/* strtod in the C locale whatever the caller's LC_NUMERIC: the number is copied and its
 * '.' replaced by the locale's decimal point. */
static int convert_number(const char *s, size_t len, double *value)
{
    char buf[PARSE_MAX_NUMBER + 8];
    if (len > PARSE_MAX_NUMBER)
        return -1;
    memcpy(buf, s, len);
    buf[len] = '\0';
    const char *dp = localeconv()->decimal_point;
    if (dp && dp[0] && dp[0] != '.' && dp[1] == '\0') {
        char *dot = strchr(buf, '.');
        if (dot)
            *dot = dp[0];
    }
    char *end;
    *value = strtod(buf, &end);
    if ((size_t)(end - buf) != len)
        return -1;
    return isfinite(*value) ? 0 : 1;
}

static spt_expr parse_number(parser *p)
{
    size_t start = p->pos, i = p->pos;
    const char *s = p->s;
    while (isdigit((unsigned char)s[i]))
        i++;
    int digits = i > start;
    if (s[i] == '.') {
        i++;
        while (isdigit((unsigned char)s[i]))
            i++, digits = 1;
    }
    if (!digits)
        return fail_unexpected(p, start, "a number");
    if (s[i] == 'e' || s[i] == 'E') {
        size_t k = i + 1;
        if (s[k] == '+' || s[k] == '-')
            k++;
        if (isdigit((unsigned char)s[k])) {
            while (isdigit((unsigned char)s[k]))
                k++;
            i = k;
        } else {
            return fail(p, SPT_EMODEL, start, "malformed number: exponent has no digits");
        }
    }
    if (start + 1 == i && s[start] == '0' && (s[i] == 'x' || s[i] == 'X'))
        return fail(p, SPT_EMODEL, start, "malformed number: only decimal numbers are allowed");
    if (is_name_start(s[i])) {
        int len = 0;
        while (len < 32 && is_name_char(s[i + len]))
            len++;
        return fail(p, SPT_EMODEL, i,
                    "unexpected '%.*s' after a number (numbers are plain SI values without "
                    "units; write * for a product)",
                    len, s + i);
    }
    if (isdigit((unsigned char)s[i]) || s[i] == '.')
        return fail(p, SPT_EMODEL, start, "malformed number");
    double v;
    int rc = convert_number(s + start, i - start, &v);
    if (rc < 0)
        return fail(p, SPT_EMODEL, start, "malformed number (more than %d characters)",
                    PARSE_MAX_NUMBER);
    if (rc > 0)
        return fail(p, SPT_EDOMAIN, start, "number out of range: '%.*s'",
                    (int)(i - start > 32 ? 32 : i - start), s + start);
    p->pos = i;
    return spt_const(p->m, v);
}

/* The arguments of a call, after the opening parenthesis; args: room for nargs. */
static int parse_args(parser *p, const char *fname, int nargs, spt_expr *args, size_t at)
{
    for (int k = 0; k < nargs; k++) {
        skip_space(p);
        if (p->s[p->pos] == ')') {
            p->errcol = (int)at + 1;
            spti_model_fail(p->m, SPT_EMODEL, 0, p->errcol, "%s takes %d argument%s", fname,
                       nargs, nargs == 1 ? "" : "s");
            return -SPT_EMODEL;
        }
        args[k] = parse_expr(p);
        if (args[k] < 0)
            return args[k];
        skip_space(p);
        char want = k + 1 < nargs ? ',' : ')';
        if (p->s[p->pos] != want) {
            if (p->s[p->pos] == ',' || p->s[p->pos] == ')') {
                p->errcol = (int)at + 1;
                spti_model_fail(p->m, SPT_EMODEL, 0, p->errcol, "%s takes %d argument%s", fname,
                           nargs, nargs == 1 ? "" : "s");
                return -SPT_EMODEL;
            }
            return fail_unexpected(p, p->pos, want == ',' ? "','" : "')'");
        }
        p->pos++;
    }
    return 0;
}

static spt_expr parse_name(parser *p)
{
    size_t start = p->pos, len = 0;
    while (is_name_char(p->s[start + len]))
        len++;
    const char *name = p->s + start;
    p->pos = start + len;
    size_t after = p->pos;
    skip_space(p);

    if (p->s[p->pos] == '(') {
        for (size_t f = 0; f < NFUNCTIONS; f++) {
            if (strlen(functions[f].name) != len || memcmp(functions[f].name, name, len))
                continue;
            p->pos++;
            spt_expr args[2];
            int rc = parse_args(p, functions[f].name, functions[f].nargs, args, start);
            if (rc < 0)
                return rc;
            return functions[f].nargs == 1 ? spt_unary(p->m, functions[f].op, args[0])
                                           : spt_binary(p->m, functions[f].op, args[0],
                                                        args[1]);
        }
        p->errcol = (int)start + 1;
        spti_model_fail(p->m, SPT_ENAME, 0, p->errcol,
                   "unknown function '%.*s' (known: sin cos tan sqrt exp log abs atan2)",
                   (int)(len > 64 ? 64 : len), name);
        return -SPT_ENAME;
    }
    p->pos = after;

    if (len == 2 && memcmp(name, "pi", 2) == 0)
        return spt_const(p->m, PARSE_PI);
    if (len == 5 && memcmp(name, "Omega", 5) == 0)
        return spt_omega(p->m);
    /* Looked up in place: the text is not NUL-terminated after the name. */
    int index = spti_param_find(p->m, name, len);
    if (index > 0)
        return spt_param_ref(p->m, spt_param_name(p->m, index));
    for (size_t f = 0; f < NFUNCTIONS; f++) {
        if (strlen(functions[f].name) == len && memcmp(functions[f].name, name, len) == 0) {
            p->errcol = (int)start + 1;
            spti_model_fail(p->m, SPT_EMODEL, 0, p->errcol, "function '%s' needs its argument "
                       "in parentheses", functions[f].name);
            return -SPT_EMODEL;
        }
    }
    p->errcol = (int)start + 1;
    spti_model_fail(p->m, SPT_ENAME, 0, p->errcol, "unknown parameter '%.*s'",
               (int)(len > 64 ? 64 : len), name);
    return -SPT_ENAME;
}

static spt_expr parse_primary(parser *p)
{
    skip_space(p);
    char c = p->s[p->pos];
    if (isdigit((unsigned char)c) || c == '.')
        return parse_number(p);
    if (is_name_start(c))
        return parse_name(p);
    if (c == '(') {
        size_t open = p->pos++;
        spt_expr e = parse_expr(p);
        if (e < 0)
            return e;
        skip_space(p);
        if (p->s[p->pos] != ')') {
            if (p->s[p->pos] == '\0')
                return fail(p, SPT_EMODEL, open, "unbalanced parenthesis: no ')' for this '('");
            return fail_unexpected(p, p->pos, "')'");
        }
        p->pos++;
        return e;
    }
    return fail_unexpected(p, p->pos, "a number, a name or '('");
}

static spt_expr parse_unary(parser *p);

static spt_expr parse_power(parser *p)
{
    spt_expr base = parse_primary(p);
    if (base < 0)
        return base;
    skip_space(p);
    if (p->s[p->pos] != '^')
        return base;
    p->pos++;
    /* The exponent is a unary: right-associative, and 2^-1 is allowed. */
    spt_expr ex = parse_unary(p);
    if (ex < 0)
        return ex;
    return spt_binary(p->m, SPT_OP_POW, base, ex);
}

static spt_expr parse_unary(parser *p)
{
    /* Every recursion (parentheses, arguments, exponents, signs) passes through here. */
    skip_space(p);
    if (++p->depth > PARSE_MAX_DEPTH)
        return fail(p, SPT_EMODEL, p->pos, "expression nested too deeply (more than %d levels)",
                    PARSE_MAX_DEPTH);
    char c = p->s[p->pos];
    spt_expr a;
    if (c == '-' || c == '+') {
        p->pos++;
        a = parse_unary(p);
        if (a >= 0 && c == '-')
            a = spt_unary(p->m, SPT_OP_NEG, a);
    } else {
        a = parse_power(p);
    }
    p->depth--;
    return a;
}

static spt_expr parse_term(parser *p)
{
    spt_expr a = parse_unary(p);
    for (;;) {
        if (a < 0)
            return a;
        skip_space(p);
        char c = p->s[p->pos];
        if (c != '*' && c != '/')
            return a;
        p->pos++;
        spt_expr b = parse_unary(p);
        if (b < 0)
            return b;
        a = spt_binary(p->m, c == '*' ? SPT_OP_MUL : SPT_OP_DIV, a, b);
    }
}

static spt_expr parse_expr(parser *p)
{
    spt_expr a = parse_term(p);
    for (;;) {
        if (a < 0)
            break;
        skip_space(p);
        char c = p->s[p->pos];
        if (c != '+' && c != '-')
            break;
        p->pos++;
        spt_expr b = parse_term(p);
        if (b < 0) {
            a = b;
            break;
        }
        a = spt_binary(p->m, c == '+' ? SPT_OP_ADD : SPT_OP_SUB, a, b);
    }
    return a;
}

spt_expr spt_parse(spt_model *m, const char *text, int *errcol)
{
    if (errcol)
        *errcol = 0;
    if (!m)
        return -SPT_EINVAL;
    if (!text)
        return -spti_model_fail(m, SPT_EINVAL, 0, 0, "spt_parse: text is NULL");
    parser p = {m, text, 0, 0, 0};
    skip_space(&p);
    if (text[p.pos] == '\0') {
        p.errcol = 1;
        spti_model_fail(m, SPT_EMODEL, 0, 1, "empty expression");
        if (errcol)
            *errcol = 1;
        return -SPT_EMODEL;
    }
    spt_expr e = parse_expr(&p);
    if (e >= 0) {
        skip_space(&p);
        if (text[p.pos] != '\0')
            e = fail_unexpected(&p, p.pos, "an operator");
    }
    if (e < 0 && errcol)
        *errcol = p.errcol;
    return e;
}
