/* Expressions: the parser's values against hand-computed ones, precedence, errors with
 * their columns, every error of the expression calls (no model, bad operators and
 * handles, duplicate and unknown names, values that are not finite), and derivatives
 * that flow through an expression into the mechanics. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

#define PI 3.14159265358979323846

/* Parameters a = 2.385, b = -0.75, L1 = 1.5; Omega = 1.3 in every evaluation. */
static spt_model *expr_model(void)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    ck_assert_int_ge(spt_param(m, "a", 2.385), 0);
    ck_assert_int_ge(spt_param(m, "b", -0.75), 0);
    ck_assert_int_ge(spt_param(m, "L1", 1.5), 0);
    return m;
}

static const struct {
    const char *text;
    double want;
} values[] = {
    {"1 + 2*3", 7},
    {"(1 + 2)*3", 9},
    {"-2^2", -4},                /* ^ binds tighter than unary minus */
    {"2^3^2", 512},              /* right-associative */
    {"2^-1", 0.5},
    {"-a^2", -2.385 * 2.385},
    {"(-2)^2", 4},
    {"a - b - 1", 2.385 + 0.75 - 1}, /* left-associative */
    {"a/b/2", 2.385 / -0.75 / 2},
    {"--a", 2.385},
    {"+a", 2.385},
    {"2*-b", 1.5},
    {"-L1/2 + 0.1*sin(pi/6)", -0.75 + 0.05},
    {"Omega^2*L1", 1.3 * 1.3 * 1.5},
    {"sqrt(a*a)", 2.385},
    {"exp(log(a))", 2.385},
    {"abs(b)", 0.75},
    {"cos(pi)", -1},
    {"tan(pi/4)", 1},
    {"atan2(1, -1)", 0.75 * PI},
    {"atan2(b, a)", -0.30467441549828356}, /* atan(-0.75/2.385) */
    {"1e-3", 1e-3},
    {"2.5E+2", 250},
    {".5", 0.5},
    {"7.", 7},
    {"  a  *\tb ", 2.385 * -0.75},
    {"pi", PI},
    {"((((L1))))", 1.5},
    {"a*b + a/b - a^b", 2.385 * -0.75 + 2.385 / -0.75 - 0.5210551736814439},
};

START_TEST(test_values)
{
    spt_model *m = expr_model();
    for (size_t i = 0; i < sizeof values / sizeof *values; i++) {
        int col = -1;
        spt_expr e = spt_parse(m, values[i].text, &col);
        ck_assert_msg(e >= 0, "'%s': %s", values[i].text, spt_model_error(m));
        ck_assert_int_eq(col, 0);
        double v;
        ck_assert_int_eq(spt_expr_value(m, e, 1.3, &v, NULL), SPT_OK);
        ck_assert_msg(tu_rel_err(v, values[i].want) <= 1e-15 ||
                          fabs(v - values[i].want) <= 1e-15,
                      "'%s' = %.17g, expected %.17g", values[i].text, v, values[i].want);
    }
    spt_model_free(m);
}
END_TEST

static const struct {
    const char *text;
    int status, col;
    const char *msg;
} errors[] = {
    {"", SPT_EMODEL, 1, "empty expression"},
    {"   ", SPT_EMODEL, 1, "empty expression"},
    {"1 +", SPT_EMODEL, 4, "end of expression"},
    {"foo", SPT_ENAME, 1, "unknown parameter 'foo'"},
    {"2*a + Lx", SPT_ENAME, 7, "unknown parameter 'Lx'"},
    {"2*bar(3)", SPT_ENAME, 3, "unknown function 'bar'"},
    {"(1 + 2", SPT_EMODEL, 1, "unbalanced parenthesis"},
    {"1 + 2)", SPT_EMODEL, 6, "unexpected ')'"},
    {"2 3", SPT_EMODEL, 3, "unexpected '3'"},
    {"a $ b", SPT_EMODEL, 3, "unexpected '$'"},
    {"3kg", SPT_EMODEL, 2, "without units"},
    {"1..2", SPT_EMODEL, 1, "malformed number"},
    {"1e", SPT_EMODEL, 1, "exponent has no digits"},
    {"0x10", SPT_EMODEL, 1, "only decimal"},
    {"1e999", SPT_EDOMAIN, 1, "out of range"},
    {"sin(1, 2)", SPT_EMODEL, 1, "sin takes 1 argument"},
    {"atan2(1)", SPT_EMODEL, 1, "atan2 takes 2 arguments"},
    {"sqrt()", SPT_EMODEL, 1, "sqrt takes 1 argument"},
    {"sin", SPT_EMODEL, 1, "in parentheses"},
    {"*2", SPT_EMODEL, 1, "unexpected '*'"},
    {"a^", SPT_EMODEL, 3, "end of expression"},
    {"inf", SPT_ENAME, 1, "unknown parameter 'inf'"},
    {"nan", SPT_ENAME, 1, "unknown parameter 'nan'"},
};

START_TEST(test_errors)
{
    spt_model *m = expr_model();
    for (size_t i = 0; i < sizeof errors / sizeof *errors; i++) {
        int col = 0;
        spt_expr e = spt_parse(m, errors[i].text, &col);
        ck_assert_msg(e == -errors[i].status, "'%s': returned %d, expected %d",
                      errors[i].text, e, -errors[i].status);
        ck_assert_msg(col == errors[i].col, "'%s': column %d, expected %d", errors[i].text,
                      col, errors[i].col);
        ck_assert_msg(strstr(spt_model_error(m), errors[i].msg), "'%s': message '%s'",
                      errors[i].text, spt_model_error(m));
    }
    ck_assert_int_eq(spt_parse(m, NULL, NULL), -SPT_EINVAL);
    ck_assert_int_eq(spt_parse(NULL, "1", NULL), -SPT_EINVAL);
    spt_model_free(m);
}
END_TEST

START_TEST(expression_errors)
{
    /* no model */
    ck_assert_int_eq(spt_const(NULL, 2.385), -SPT_EINVAL);
    ck_assert_int_eq(spt_param(NULL, "L", 0.731), -SPT_EINVAL);
    ck_assert_int_eq(spt_param_ref(NULL, "L"), -SPT_EINVAL);
    ck_assert_int_eq(spt_omega(NULL), -SPT_EINVAL);
    ck_assert_int_eq(spt_unary(NULL, SPT_OP_SIN, SPT_ONE), -SPT_EINVAL);
    ck_assert_int_eq(spt_binary(NULL, SPT_OP_ADD, SPT_ONE, SPT_ONE), -SPT_EINVAL);
    ck_assert_int_lt(spt_parse(NULL, "1", NULL), 0);
    double v = 0;
    ck_assert_int_eq(spt_expr_value(NULL, SPT_ONE, 0, &v, NULL), SPT_EINVAL);
    ck_assert_message(spt_model_error(NULL), NULL);
    ck_assert_ptr_null(spt_model_last_error(NULL));
    int line = 7, col = 7;
    spt_model_error_location(NULL, &line, &col);
    ck_assert_int_eq(line, 0);
    ck_assert_int_eq(col, 0);

    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    spt_expr L = spt_param(m, "L", 0.731);
    ck_assert_int_ge(L, 0);
    /* constants and parameters */
    ck_assert_int_eq(spt_const(m, NAN), -SPT_EDOMAIN);
    ck_assert_message(spt_model_error(m), NULL);
    ck_assert_int_eq(spt_const(m, INFINITY), -SPT_EDOMAIN);
    ck_assert_int_eq(spt_param(m, NULL, 1), -SPT_EINVAL);
    ck_assert_int_eq(spt_param(m, "", 1), -SPT_EINVAL);
    ck_assert_int_eq(spt_param(m, "L", 2.385), -SPT_ENAME);
    ck_assert_message(spt_model_error(m), "'L'");
    ck_assert_int_eq(spt_param(m, "Omega", 2.385), -SPT_ENAME);
    ck_assert_message(spt_model_error(m), "Omega");
    ck_assert_int_eq(spt_param(m, "k", NAN), -SPT_EDOMAIN);
    ck_assert_message(spt_model_error(m), "'k'");
    ck_assert_int_eq(spt_param_index(m, "k"), -1); /* the failed one was not added */
    ck_assert_int_eq(spt_param_ref(m, "L2"), -SPT_ENAME);
    ck_assert_message(spt_model_error(m), "'L2'");
    ck_assert_int_eq(spt_param_ref(m, NULL), -SPT_EINVAL);
    ck_assert_int_ge(spt_param_ref(m, "L"), 0);
    ck_assert_int_ge(spt_param_ref(m, "Omega"), 0);
    /* operations: wrong kind of operator, operand handles out of range */
    const struct {
        int binary;
        spt_op op;
        spt_expr a, b;
    } bad[] = {
        {0, SPT_OP_ADD, SPT_ONE, 0},   {0, SPT_OP_ATAN2, SPT_ONE, 0}, {0, SPT_OP_SIN, -1, 0},
        {0, SPT_OP_NEG, 100000, 0},    {0, (spt_op)-1, SPT_ONE, 0},   {0, (spt_op)99, SPT_ONE, 0},
        {1, SPT_OP_SIN, SPT_ONE, L},   {1, SPT_OP_NEG, SPT_ONE, L},   {1, SPT_OP_ADD, -3, L},
        {1, SPT_OP_MUL, L, 100000},    {1, (spt_op)99, SPT_ONE, L},   {1, (spt_op)-1, SPT_ONE, L},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        spt_expr e = bad[i].binary ? spt_binary(m, bad[i].op, bad[i].a, bad[i].b)
                                   : spt_unary(m, bad[i].op, bad[i].a);
        ck_assert_msg(e == -SPT_EINVAL, "case %zu: %d", i, e);
        ck_assert_message(spt_model_error(m), NULL);
    }
    /* values */
    spt_expr inv = spt_binary(m, SPT_OP_DIV, SPT_ONE, spt_binary(m, SPT_OP_SUB, L, L));
    ck_assert_int_ge(inv, 0);
    /* evaluation reads the model: the error goes to the caller's record */
    spt_error err = {.status = -1}, before = *spt_model_last_error(m);
    ck_assert_int_eq(spt_expr_value(m, inv, 0, &v, &err), SPT_EDOMAIN);
    ck_assert_int_eq(err.status, SPT_EDOMAIN);
    ck_assert_message(err.text, "not finite");
    ck_assert_mem_eq(spt_model_last_error(m), &before, sizeof before);
    ck_assert_int_eq(spt_expr_value(m, inv, 0, &v, NULL), SPT_EDOMAIN);
    ck_assert_int_eq(spt_expr_value(m, -1, 0, &v, &err), SPT_EINVAL);
    ck_assert_int_eq(err.status, SPT_EINVAL);
    ck_assert_int_eq(spt_expr_value(m, 100000, 0, &v, NULL), SPT_EINVAL);
    ck_assert_int_eq(spt_expr_value(m, L, 0, NULL, NULL), SPT_EINVAL);
    spt_expr w = spt_parse(m, "0.1 + L/2 + 2*Omega", NULL);
    ck_assert_int_ge(w, 0);
    ck_assert_int_eq(spt_expr_value(m, w, 2.385, &v, NULL), SPT_OK);
    ck_assert_double_rel(v, 0.1 + 0.731 / 2 + 2 * 2.385, 1e-15);
    spt_model_free(m);
    spt_model_free(NULL);
}
END_TEST

/* Deep nesting is an error, not a stack overflow; the limit is far above hand-written
 * formulas. */
START_TEST(test_nesting)
{
    spt_model *m = expr_model();
    size_t depth = 100000;
    char *s = malloc(2 * depth + 2);
    ck_assert_ptr_nonnull(s);
    memset(s, '(', depth);
    s[depth] = '1';
    memset(s + depth + 1, ')', depth);
    s[2 * depth + 1] = '\0';
    int col = 0;
    ck_assert_int_eq(spt_parse(m, s, &col), -SPT_EMODEL);
    ck_assert_ptr_nonnull(strstr(spt_model_error(m), "nested too deeply"));
    for (size_t i = 0; i < depth; i++) /* 2^2^2^...: recursion through the exponent */
        s[2 * i] = '2', s[2 * i + 1] = '^';
    s[2 * depth] = '2';
    s[2 * depth + 1] = '\0';
    ck_assert_int_eq(spt_parse(m, s, &col), -SPT_EMODEL);
    memset(s, '-', 2 * depth);
    ck_assert_int_eq(spt_parse(m, s, &col), -SPT_EMODEL);
    /* 150 levels are fine */
    memset(s, '(', 150);
    s[150] = 'a';
    memset(s + 151, ')', 150);
    s[301] = '\0';
    spt_expr e = spt_parse(m, s, &col);
    ck_assert_int_ge(e, 0);
    free(s);
    spt_model_free(m);
}
END_TEST

/* A long flat sum is iterative: no depth limit. */
START_TEST(test_long_sum)
{
    spt_model *m = expr_model();
    size_t terms = 20000;
    char *s = malloc(2 * terms + 1);
    ck_assert_ptr_nonnull(s);
    for (size_t i = 0; i < terms; i++)
        s[2 * i] = '1', s[2 * i + 1] = '+';
    s[2 * terms - 1] = '\0';
    spt_expr e = spt_parse(m, s, NULL);
    ck_assert_int_ge(e, 0);
    double v;
    ck_assert_int_eq(spt_expr_value(m, e, 0, &v, NULL), SPT_OK);
    ck_assert_double_eq(v, (double)terms);
    free(s);
    spt_model_free(m);
}
END_TEST

START_TEST(test_domain)
{
    spt_model *m = expr_model();
    const char *bad[] = {"1/(a - 2.385)", "log(b)", "sqrt(b)", "1/Omega"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        spt_expr e = spt_parse(m, bad[i], NULL);
        ck_assert_int_ge(e, 0);
        double v;
        ck_assert_msg(spt_expr_value(m, e, 0, &v, NULL) == SPT_EDOMAIN, "'%s' = %g", bad[i], v);
    }
    spt_model_free(m);
}
END_TEST

/* The rod length of a simple pendulum on a spinning shaft is an expression l(a).  Below
 * the critical speed omega^2 = 3g/(2l) - Omega^2, so the total derivative is
 * domega/da = -3g/(4 l^2 omega) dl/da: AD through the expression must give the hand
 * value, and a central difference must agree. */
static const struct {
    const char *length; /* l(a) */
    double l, dl;       /* l and dl/da at a = 0.8, by hand */
} lengths[] = {
    {"a", 0.8, 1},
    {"a^2/2 + 0.3", 0.62, 0.8},
    {"sqrt(a)", 0.8944271909999159, 0.5590169943749475},
    {"exp(a)/2", 1.112770464246234, 1.112770464246234},
    {"log(1 + a)", 0.5877866649021191, 0.5555555555555556},
    {"abs(-a)", 0.8, 1},
    {"tan(a)/2", 0.5148192785251821, 1.030077779082378},
    {"atan2(a, 1)", 0.6747409422235527, 0.6097560975609756},
    {"1/a", 1.25, -1.5625},
    {"2^a", 1.7411011265922482, 1.2068393369671613},
    {"a^a", 0.8365116420730186, 0.6498494635451642},
    {"cos(a) + sin(a)", 1.4140628002466882, -0.020649381552357404},
    {"(a - -a)*a/1.6", 0.8, 2},
};

static spt_model *pendulum(const char *length)
{
    spt_model *m = spt_model_create();
    ck_assert_ptr_nonnull(m);
    ck_assert_int_ge(spt_param(m, "a", 0.8), 0);
    spt_joint j;
    fx_hinge(&j, "theta", fx_shaft(m));
    int bar = spt_body_add(m, "bar", &j);
    ck_assert_int_ge(bar, 1);
    fx_hanging_rod(m, bar, spt_const(m, 3), fx_expr(m, length));
    fx_finalize(m);
    return m;
}

static double freq_at(spt_data *d, int p, double a, double omega)
{
    ck_assert_int_eq(spt_set_param(d, p, a), SPT_OK);
    ck_assert_int_eq(spt_set_omega(d, omega), SPT_OK);
    spt_reset_q(d);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    return spt_omega_n(d)[0];
}

START_TEST(test_derivatives)
{
    const double omega = 1.1, a0 = 0.8, h = 1e-5;
    for (size_t i = 0; i < sizeof lengths / sizeof *lengths; i++) {
        spt_model *m = pendulum(lengths[i].length);
        spt_data *d = spt_data_create(m);
        ck_assert_ptr_nonnull(d);
        int p = spt_param_index(m, "a");
        double w = freq_at(d, p, a0, omega);
        double l = lengths[i].l, want_w = sqrt(1.5 * FX_G / l - omega * omega);
        ck_assert_double_rel(w, want_w, 1e-12);
        double dw;
        ck_assert_int_eq(spt_sensitivity(d, 1, &p, NULL, NULL, &dw), SPT_OK);
        double want = -3 * FX_G / (4 * l * l * want_w) * lengths[i].dl;
        ck_assert_msg(tu_rel_err(dw, want) <= 1e-10, "%s: domega/da = %.17g, hand %.17g",
                      lengths[i].length, dw, want);
        double fd = (freq_at(d, p, a0 + h, omega) - freq_at(d, p, a0 - h, omega)) / (2 * h);
        ck_assert_msg(tu_rel_err(dw, fd) <= 1e-6, "%s: AD %.17g, central difference %.17g",
                      lengths[i].length, dw, fd);
        spt_data_free(d);
        spt_model_free(m);
    }
}
END_TEST

/* Omega in an expression: the speed of a prescribed joint may be a formula of it. */
START_TEST(test_omega_expression)
{
    spt_model *m = expr_model();
    spt_expr e = spt_parse(m, "2*Omega + a", NULL);
    ck_assert_int_ge(e, 0);
    double v;
    ck_assert_int_eq(spt_expr_value(m, e, 0.5, &v, NULL), SPT_OK);
    ck_assert_double_rel(v, 1 + 2.385, 1e-15);
    spt_model_free(m);
}
END_TEST

Suite *parse_suite(void)
{
    Suite *s = suite_create("parse");
    TCase *tc = tcase_create("expressions");
    tcase_add_test(tc, test_values);
    tcase_add_test(tc, test_long_sum);
    tcase_add_test(tc, test_omega_expression);
    tcase_add_test(tc, test_derivatives);
    suite_add_tcase(s, tc);

    tc = tcase_create("expression_errors");
    tcase_add_test(tc, test_errors);
    tcase_add_test(tc, expression_errors);
    tcase_add_test(tc, test_nesting);
    tcase_add_test(tc, test_domain);
    suite_add_tcase(s, tc);
    return s;
}
