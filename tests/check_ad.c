/* Tests for ad/: every dual / hyper-dual operation against analytic first and
 * second derivatives, a composite mixed partial against finite differences,
 * the _Generic front end on all the number types, and the vector duals' lanes
 * against the scalar dual, operation by operation. */
#include <check.h>
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "ad/ad.h"

#define RTOL 1e-13

/* Relative check; exact equality also passes so analytic zeros are allowed. */
static int rel_ok(double got, double want, double rtol)
{
    if (isnan(got) || isnan(want))
        return 0;
    return got == want || fabs(got - want) <= rtol * fabs(want);
}

#define ck_assert_rel(what, got, want, rtol)                                              \
    do {                                                                                  \
        double g_ = (got), w_ = (want);                                                   \
        ck_assert_msg(rel_ok(g_, w_, (rtol)), "%s: %s = %.17g, expected %.17g (rtol %g)", \
                      (what), #got, g_, w_, (double)(rtol));                              \
    } while (0)

/* ---- unary functions ------------------------------------------------------ */

static double d_sin(double x) { return cos(x); }
static double dd_sin(double x) { return -sin(x); }
static double d_cos(double x) { return -sin(x); }
static double dd_cos(double x) { return -cos(x); }
static double d_tan(double x) { return 1.0 / (cos(x) * cos(x)); }
static double dd_tan(double x) { return 2.0 * sin(x) / pow(cos(x), 3); }
static double d_sqrt(double x) { return 0.5 / sqrt(x); }
static double dd_sqrt(double x) { return -0.25 * pow(x, -1.5); }
static double d_exp(double x) { return exp(x); }
static double d_log(double x) { return 1.0 / x; }
static double dd_log(double x) { return -1.0 / (x * x); }
static double d_acos(double x) { return -1.0 / sqrt(1.0 - x * x); }
static double dd_acos(double x) { return -x * pow(1.0 - x * x, -1.5); }
static double d_asin(double x) { return 1.0 / sqrt(1.0 - x * x); }
static double dd_asin(double x) { return x * pow(1.0 - x * x, -1.5); }
static double d_atan(double x) { return 1.0 / (1.0 + x * x); }
static double dd_atan(double x) { return -2.0 * x / ((1.0 + x * x) * (1.0 + x * x)); }
static double d_neg(double x) { (void)x; return -1.0; }
static double zero(double x) { (void)x; return 0.0; }
static double d_abs(double x) { return x < 0.0 ? -1.0 : 1.0; }

/* Operations with one plain-double operand, as unary functions of x. */
#define CR 1.618
static double f_add_r(double x) { return x + CR; }
static double f_sub_r(double x) { return x - CR; }
static double f_mul_r(double x) { return x * CR; }
static double f_div_r(double x) { return x / CR; }
static double f_r_sub(double x) { return CR - x; }
static double f_r_div(double x) { return CR / x; }
static double one(double x) { (void)x; return 1.0; }
static double c_r(double x) { (void)x; return CR; }
static double inv_c_r(double x) { (void)x; return 1.0 / CR; }
static double d_r_div(double x) { return -CR / (x * x); }
static double dd_r_div(double x) { return 2.0 * CR / (x * x * x); }
static double f_pow25(double x) { return pow(x, 2.5); }
static double d_pow25(double x) { return 2.5 * pow(x, 1.5); }
static double dd_pow25(double x) { return 3.75 * sqrt(x); }
static double f_pow3(double x) { return x * x * x; }
static double d_pow3(double x) { return 3.0 * x * x; }
static double dd_pow3(double x) { return 6.0 * x; }
static double f_powm13(double x) { return pow(x, -1.3); }
static double d_powm13(double x) { return -1.3 * pow(x, -2.3); }
static double dd_powm13(double x) { return 2.99 * pow(x, -3.3); }

static ad_dual df_add_r(ad_dual a) { return dual_add_real(a, CR); }
static ad_dual df_sub_r(ad_dual a) { return dual_sub_real(a, CR); }
static ad_dual df_mul_r(ad_dual a) { return dual_mul_real(a, CR); }
static ad_dual df_div_r(ad_dual a) { return dual_div_real(a, CR); }
static ad_dual df_r_sub(ad_dual a) { return dual_real_sub(CR, a); }
static ad_dual df_r_div(ad_dual a) { return dual_real_div(CR, a); }
static ad_dual df_pow25(ad_dual a) { return dual_pow_real(a, 2.5); }
static ad_dual df_pow3(ad_dual a) { return dual_pow_real(a, 3.0); }
static ad_dual df_pow3c(ad_dual a) { return dual_pow(a, dual_const(3.0)); }
static ad_dual df_powm13(ad_dual a) { return dual_pow_real(a, -1.3); }
static ad_hdual hf_add_r(ad_hdual a) { return hdual_add_real(a, CR); }
static ad_hdual hf_sub_r(ad_hdual a) { return hdual_sub_real(a, CR); }
static ad_hdual hf_mul_r(ad_hdual a) { return hdual_mul_real(a, CR); }
static ad_hdual hf_div_r(ad_hdual a) { return hdual_div_real(a, CR); }
static ad_hdual hf_r_sub(ad_hdual a) { return hdual_real_sub(CR, a); }
static ad_hdual hf_r_div(ad_hdual a) { return hdual_real_div(CR, a); }
static ad_hdual hf_pow25(ad_hdual a) { return hdual_pow_real(a, 2.5); }
static ad_hdual hf_pow3(ad_hdual a) { return hdual_pow_real(a, 3.0); }
static ad_hdual hf_pow3c(ad_hdual a) { return hdual_pow(a, hdual_const(3.0)); }
static ad_hdual hf_powm13(ad_hdual a) { return hdual_pow_real(a, -1.3); }

typedef struct {
    const char *name;
    ad_dual (*df)(ad_dual);
    ad_hdual (*hf)(ad_hdual);
    double (*f)(double), (*f1)(double), (*f2)(double);
    double x;
} unary_case;

#define U(fn, f1, f2, x) {#fn, dual_##fn, hdual_##fn, fn, f1, f2, x}
#define UR(nm, f, f1, f2, x) {#nm, df_##nm, hf_##nm, f, f1, f2, x}

static const unary_case unary_cases[] = {
    U(sin, d_sin, dd_sin, 0.731),    U(sin, d_sin, dd_sin, -1.37),
    U(cos, d_cos, dd_cos, 0.731),    U(cos, d_cos, dd_cos, 2.385),
    U(tan, d_tan, dd_tan, 0.731),    U(tan, d_tan, dd_tan, -1.37),
    U(sqrt, d_sqrt, dd_sqrt, 0.731), U(sqrt, d_sqrt, dd_sqrt, 2.385),
    U(exp, d_exp, d_exp, 0.731),     U(exp, d_exp, d_exp, -1.37),
    U(log, d_log, dd_log, 0.731),    U(log, d_log, dd_log, 2.385),
    U(acos, d_acos, dd_acos, 0.731), U(acos, d_acos, dd_acos, -0.37),
    U(asin, d_asin, dd_asin, 0.731), U(asin, d_asin, dd_asin, -0.37),
    U(atan, d_atan, dd_atan, 0.731), U(atan, d_atan, dd_atan, -1.37),
    {"neg", dual_neg, hdual_neg, real_neg, d_neg, zero, 0.731},
    {"abs", dual_abs, hdual_abs, fabs, d_abs, zero, 0.731},
    {"abs", dual_abs, hdual_abs, fabs, d_abs, zero, -1.37},
    {"abs", dual_abs, hdual_abs, fabs, d_abs, zero, 0.0},
    UR(add_r, f_add_r, one, zero, -1.37),
    UR(sub_r, f_sub_r, one, zero, 2.385),
    UR(mul_r, f_mul_r, c_r, zero, -1.37),
    UR(div_r, f_div_r, inv_c_r, zero, 2.385),
    UR(r_sub, f_r_sub, d_neg, zero, 0.731),
    UR(r_div, f_r_div, d_r_div, dd_r_div, -1.37),
    UR(pow25, f_pow25, d_pow25, dd_pow25, 2.385),
    UR(pow3, f_pow3, d_pow3, dd_pow3, -1.37),
    UR(pow3c, f_pow3, d_pow3, dd_pow3, -1.37),
    UR(powm13, f_powm13, d_powm13, dd_powm13, 0.731),
};
#define N_UNARY ((int)(sizeof unary_cases / sizeof unary_cases[0]))

START_TEST(test_unary)
{
    const unary_case *c = &unary_cases[_i];
    double x = c->x, f = c->f(x), f1 = c->f1(x), f2 = c->f2(x);
    char what[64];
    snprintf(what, sizeof what, "%s(%g)", c->name, x);

    ad_dual d = c->df(dual_seed(x, 1.0));
    ck_assert_rel(what, d.v, f, RTOL);
    ck_assert_rel(what, d.d, f1, RTOL);
    /* Tangent scales linearly with the seed. */
    d = c->df(dual_seed(x, -0.3));
    ck_assert_rel(what, d.d, -0.3 * f1, RTOL);

    /* Both eps seeded by 1: e1 = e2 = f', e12 = f''. */
    ad_hdual h = c->hf(hdual_seed(x, 1.0, 1.0, 0.0));
    ck_assert_rel(what, h.v, f, RTOL);
    ck_assert_rel(what, h.e1, f1, RTOL);
    ck_assert_rel(what, h.e2, f1, RTOL);
    ck_assert_rel(what, h.e12, f2, RTOL);

    /* General seed exercises every term of the chain rule, including e12. */
    double s1 = 0.3, s2 = -0.7, s12 = 0.45;
    h = c->hf(hdual_seed(x, s1, s2, s12));
    ck_assert_rel(what, h.e1, s1 * f1, RTOL);
    ck_assert_rel(what, h.e2, s2 * f1, RTOL);
    ck_assert_rel(what, h.e12, s12 * f1 + s1 * s2 * f2, 1e-12);
}
END_TEST

/* ---- binary operations ---------------------------------------------------- */

/* Value, gradient (fa, fb) and Hessian (faa, fab, fbb) of f(a, b). */
typedef struct {
    double f, fa, fb, faa, fab, fbb;
} deriv2;

static deriv2 an_add(double a, double b) { return (deriv2){a + b, 1, 1, 0, 0, 0}; }
static deriv2 an_sub(double a, double b) { return (deriv2){a - b, 1, -1, 0, 0, 0}; }
static deriv2 an_mul(double a, double b) { return (deriv2){a * b, b, a, 0, 1, 0}; }
static deriv2 an_div(double a, double b)
{
    return (deriv2){a / b, 1 / b, -a / (b * b), 0, -1 / (b * b), 2 * a / (b * b * b)};
}
static deriv2 an_pow(double a, double b)
{
    double p = pow(a, b), l = log(a);
    return (deriv2){p, b * pow(a, b - 1), p * l, b * (b - 1) * pow(a, b - 2),
                    pow(a, b - 1) * (1 + b * l), p * l * l};
}
/* a = y, b = x */
static deriv2 an_atan2(double y, double x)
{
    double r2 = x * x + y * y, r4 = r2 * r2;
    return (deriv2){atan2(y, x), x / r2, -y / r2, -2 * x * y / r4, (y * y - x * x) / r4,
                    2 * x * y / r4};
}

typedef struct {
    const char *name;
    ad_dual (*df)(ad_dual, ad_dual);
    ad_hdual (*hf)(ad_hdual, ad_hdual);
    deriv2 (*an)(double, double);
    double a, b;
} binary_case;

#define B(fn, a, b) {#fn, dual_##fn, hdual_##fn, an_##fn, a, b}

static const binary_case binary_cases[] = {
    B(add, 0.731, -1.37),   B(sub, 0.731, -1.37),   B(mul, 0.731, -1.37),
    B(mul, -1.37, 2.385),   B(div, 0.731, -1.37),   B(div, -1.37, 2.385),
    B(pow, 0.731, 2.385),   B(pow, 2.385, -1.37),
    /* atan2(y, x) in all four quadrants, plus on the branch-cut side x < 0. */
    B(atan2, 0.731, 2.385), B(atan2, 0.731, -1.37), B(atan2, -0.731, -1.37),
    B(atan2, -0.731, 2.385), B(atan2, 2.385, 0.0),  B(atan2, -1e-3, -1.37),
};
#define N_BINARY ((int)(sizeof binary_cases / sizeof binary_cases[0]))

START_TEST(test_binary)
{
    const binary_case *c = &binary_cases[_i];
    double a = c->a, b = c->b;
    deriv2 w = c->an(a, b);
    char what[64];
    snprintf(what, sizeof what, "%s(%g, %g)", c->name, a, b);

    ad_dual d = c->df(dual_seed(a, 1.0), dual_const(b));
    ck_assert_rel(what, d.v, w.f, RTOL);
    ck_assert_rel(what, d.d, w.fa, RTOL);
    d = c->df(dual_const(a), dual_seed(b, 1.0));
    ck_assert_rel(what, d.d, w.fb, RTOL);
    d = c->df(dual_seed(a, 0.3), dual_seed(b, -0.7));
    ck_assert_rel(what, d.d, 0.3 * w.fa - 0.7 * w.fb, 1e-12);

    /* e1 on a, e2 on b: first partials and the mixed partial. */
    ad_hdual h = c->hf(hdual_seed(a, 1, 0, 0), hdual_seed(b, 0, 1, 0));
    ck_assert_rel(what, h.v, w.f, RTOL);
    ck_assert_rel(what, h.e1, w.fa, RTOL);
    ck_assert_rel(what, h.e2, w.fb, RTOL);
    ck_assert_rel(what, h.e12, w.fab, RTOL);
    /* e1 on b, e2 on a: same, roles swapped. */
    h = c->hf(hdual_seed(a, 0, 1, 0), hdual_seed(b, 1, 0, 0));
    ck_assert_rel(what, h.e1, w.fb, RTOL);
    ck_assert_rel(what, h.e2, w.fa, RTOL);
    ck_assert_rel(what, h.e12, w.fab, RTOL);
    /* Both eps on a (b const), then both on b: pure second partials. */
    h = c->hf(hdual_seed(a, 1, 1, 0), hdual_const(b));
    ck_assert_rel(what, h.e12, w.faa, RTOL);
    h = c->hf(hdual_const(a), hdual_seed(b, 1, 1, 0));
    ck_assert_rel(what, h.e12, w.fbb, RTOL);
}
END_TEST

/* ---- composite, written once through the _Generic macros ------------------ */

/* f(x, y) = sin(x y) / sqrt(1 + x^2) + x^2.5 atan2(y, x) - (2 - exp(-x)) / y */
#define DEFINE_COMPOSITE(T, NAME)                                                  \
    static T NAME(T x, T y)                                                        \
    {                                                                              \
        T t1 = ad_div(ad_sin(ad_mul(x, y)), ad_sqrt(ad_add_real(ad_mul(x, x), 1.0))); \
        T t2 = ad_mul(ad_pow_real(x, 2.5), ad_atan2(y, x));                        \
        T t3 = ad_real_div(1.0, ad_div(y, ad_real_sub(2.0, ad_exp(ad_neg(x)))));     \
        return ad_sub(ad_add(t1, t2), t3);                                         \
    }
DEFINE_COMPOSITE(double, comp_r)
DEFINE_COMPOSITE(ad_dual, comp_d)
DEFINE_COMPOSITE(ad_hdual, comp_h)
DEFINE_COMPOSITE(ad_dual2, comp_v2)
DEFINE_COMPOSITE(ad_dual4, comp_v4)

static double comp_plain(double x, double y)
{
    return sin(x * y) / sqrt(1 + x * x) + pow(x, 2.5) * atan2(y, x) - (2 - exp(-x)) / y;
}

/* d f / d x at (x, y) from the dual type. */
static double comp_dx(double x, double y)
{
    return comp_d(dual_seed(x, 1.0), dual_const(y)).d;
}

START_TEST(test_composite)
{
    const double xs[] = {0.731, 2.385, 1.37};
    const double ys[] = {-1.37, 0.731, -2.385};
    for (int i = 0; i < 3; i++) {
        double x = xs[i], y = ys[i], h = 1e-5;
        double f = comp_plain(x, y);
        ck_assert_rel("double", comp_r(x, y), f, 1e-15);
        ck_assert_rel("dual", ad_value(comp_d(dual_seed(x, 1), dual_const(y))), f, 1e-15);
        ad_hdual r = comp_h(hdual_seed(x, 1, 0, 0), hdual_seed(y, 0, 1, 0));
        ck_assert_rel("hdual", ad_value(r), f, 1e-15);

        /* First partials agree with the dual type. */
        double fx = comp_dx(x, y);
        double fy = comp_d(dual_const(x), dual_seed(y, 1.0)).d;
        ck_assert_rel("hdual e1 = df/dx", r.e1, fx, RTOL);
        ck_assert_rel("hdual e2 = df/dy", r.e2, fy, RTOL);
        ck_assert_rel("df/dx vs FD", fx, (comp_plain(x + h, y) - comp_plain(x - h, y)) / (2 * h),
                      1e-7);

        /* Mixed partial vs central difference in y of the dual's df/dx. */
        double fd = (comp_dx(x, y + h) - comp_dx(x, y - h)) / (2 * h);
        ck_assert_rel("d2f/dxdy vs FD", r.e12, fd, 1e-7);
        /* Symmetry: seeding the other way round gives the same mixed partial. */
        ad_hdual s = comp_h(hdual_seed(x, 0, 1, 0), hdual_seed(y, 1, 0, 0));
        ck_assert_rel("mixed partial symmetry", s.e12, r.e12, 1e-13);
    }
}
END_TEST

/* Each macro on each type gives the double result as value. */
START_TEST(test_generic_values)
{
    double a = 0.731, b = -1.37;
    ad_dual da = dual_seed(a, 1), db = dual_seed(b, 0.5);
    ad_hdual ha = hdual_seed(a, 1, 0, 0), hb = hdual_seed(b, 0, 1, 0);
#define SAME3(expr_r, expr_d, expr_h)                                       \
    do {                                                                    \
        double r_ = (expr_r);                                               \
        ck_assert_rel(#expr_d, ad_value(expr_d), r_, 1e-15);                \
        ck_assert_rel(#expr_h, ad_value(expr_h), r_, 1e-15);                \
    } while (0)
#define SAME_BIN(m) SAME3(m(a, b), m(da, db), m(ha, hb))
#define SAME_UN(m, x, dx, hx) SAME3(m(x), m(dx), m(hx))
    SAME_BIN(ad_add);
    SAME_BIN(ad_sub);
    SAME_BIN(ad_mul);
    SAME_BIN(ad_div);
    SAME_BIN(ad_atan2);
    SAME3(ad_pow(a, 2.385), ad_pow(da, dual_seed(2.385, 1)), ad_pow(ha, hdual_seed(2.385, 0, 1, 0)));
    SAME3(ad_pow_real(a, 2.5), ad_pow_real(da, 2.5), ad_pow_real(ha, 2.5));
    SAME3(ad_add_real(a, 2.5), ad_add_real(da, 2.5), ad_add_real(ha, 2.5));
    SAME3(ad_sub_real(a, 2.5), ad_sub_real(da, 2.5), ad_sub_real(ha, 2.5));
    SAME3(ad_mul_real(a, 2.5), ad_mul_real(da, 2.5), ad_mul_real(ha, 2.5));
    SAME3(ad_div_real(a, 2.5), ad_div_real(da, 2.5), ad_div_real(ha, 2.5));
    SAME3(ad_real_sub(2.5, a), ad_real_sub(2.5, da), ad_real_sub(2.5, ha));
    SAME3(ad_real_div(2.5, a), ad_real_div(2.5, da), ad_real_div(2.5, ha));
    SAME_UN(ad_neg, a, da, ha);
    SAME_UN(ad_sin, a, da, ha);
    SAME_UN(ad_cos, a, da, ha);
    SAME_UN(ad_tan, a, da, ha);
    SAME_UN(ad_sqrt, a, da, ha);
    SAME_UN(ad_exp, b, db, hb);
    SAME_UN(ad_log, a, da, ha);
    SAME_UN(ad_abs, b, db, hb);
    SAME_UN(ad_acos, a, da, ha);
    SAME_UN(ad_asin, a, da, ha);
    SAME_UN(ad_atan, b, db, hb);
#undef SAME_UN
#undef SAME_BIN
#undef SAME3
    ck_assert_rel("real_const", real_value(real_const(2.5)), 2.5, 0);
    ck_assert_rel("dual_tangent", dual_tangent(da), 1.0, 0);
    ck_assert_rel("dual_const", dual_tangent(dual_const(2.5)), 0.0, 0);
    ad_hdual hc = hdual_const(2.5);
    ck_assert(hc.v == 2.5 && hc.e1 == 0 && hc.e2 == 0 && hc.e12 == 0);
}
END_TEST

/* ---- singular points ------------------------------------------------------ */

START_TEST(test_sqrt_zero)
{
    ad_dual d = dual_sqrt(dual_const(0.0));
    ck_assert(d.v == 0.0 && d.d == 0.0);
    ad_hdual h = hdual_sqrt(hdual_const(0.0));
    ck_assert(h.v == 0.0 && h.e1 == 0.0 && h.e2 == 0.0 && h.e12 == 0.0);
    /* Only e1 perturbed: e1 is +inf, untouched parts stay 0 (not NaN). */
    h = hdual_sqrt(hdual_seed(0.0, 1.0, 0.0, 0.0));
    ck_assert(h.v == 0.0 && isinf(h.e1) && h.e1 > 0 && h.e2 == 0.0 && h.e12 == 0.0);
    d = dual_sqrt(dual_seed(0.0, 1.0));
    ck_assert(isinf(d.d) && d.d > 0);
}
END_TEST

START_TEST(test_pow_real_zero)
{
    /* x^2 at 0 with both eps seeded: value 0, slope 0, curvature 2. */
    ad_hdual h = hdual_pow_real(hdual_seed(0.0, 1, 1, 0), 2.0);
    ck_assert(h.v == 0.0 && h.e1 == 0.0 && h.e2 == 0.0 && h.e12 == 2.0);
    h = hdual_pow_real(hdual_seed(0.0, 1, 1, 0), 3.0);
    ck_assert(h.v == 0.0 && h.e1 == 0.0 && h.e2 == 0.0 && h.e12 == 0.0);
    h = hdual_pow_real(hdual_seed(0.0, 1, 1, 0), 1.0);
    ck_assert(h.v == 0.0 && h.e1 == 1.0 && h.e2 == 1.0 && h.e12 == 0.0);
    h = hdual_pow(hdual_seed(0.0, 1, 1, 0), hdual_const(2.0));
    ck_assert(h.v == 0.0 && h.e1 == 0.0 && h.e12 == 2.0);
    ad_dual d = dual_pow_real(dual_seed(0.0, 1), 2.0);
    ck_assert(d.v == 0.0 && d.d == 0.0);
    d = dual_pow_real(dual_seed(0.0, 1), 1.0);
    ck_assert(d.v == 0.0 && d.d == 1.0);
    d = dual_pow(dual_seed(0.0, 1), dual_const(3.0));
    ck_assert(d.v == 0.0 && d.d == 0.0);
}
END_TEST

/* ad_is_const: no derivative part at all (what lets the mechanics take mixed products). */
START_TEST(test_is_const)
{
    ck_assert(ad_is_const(2.385));
    ck_assert(ad_is_const(dual_const(2.385)) && !ad_is_const(dual_seed(2.385, 1e-300)));
    ck_assert(ad_is_const(hdual_const(-0.731)));
    ck_assert(!ad_is_const(hdual_seed(-0.731, 1, 0, 0)));
    ck_assert(!ad_is_const(hdual_seed(-0.731, 0, 1, 0)));
    ck_assert(!ad_is_const(hdual_seed(-0.731, 0, 0, 1)));
}
END_TEST

/* x y as a call, so that no compiler contracts the expected sums below into a fused
 * multiply-add (clang's -ffp-contract=on does within an expression, at compile time too) */
static double times(double x, double y) { return x * y; }

/* The two-lane operations (ad_v2) give the scalar formulas' bits, lane by lane, and keep
 * the sign of a zero value (the lane with nothing to add gets -0, not +0). */
START_TEST(test_lanes_exact)
{
    double a = 0.731, ad = -1.37, b = 2.385, bd = 0.3;
    ad_dual p = dual_mul(dual_seed(a, ad), dual_seed(b, bd));
    ck_assert(p.v == a * b && p.d == times(ad, b) + times(a, bd));
    ad_dual z = dual_mul(dual_seed(-1.0, 0.5), dual_seed(0.0, 2.0));
    ck_assert(z.v == 0.0 && signbit(z.v) && z.d == -2.0);
    ad_dual s = dual_sub(dual_seed(a, ad), dual_seed(b, bd));
    ck_assert(s.v == a - b && s.d == ad - bd);
    ad_dual m = dual_mul_real(dual_seed(a, ad), b);
    ck_assert(m.v == a * b && m.d == ad * b);
    ad_dual q = dual_div_real(dual_seed(a, ad), b);
    ck_assert(q.v == a / b && q.d == ad / b);
    ad_hdual x = hdual_seed(a, ad, 0.25, -3.5), y = hdual_seed(b, bd, -0.6, 1.75);
    ad_hdual h = hdual_add(x, y);
    ck_assert(h.v == a + b && h.e1 == ad + bd && h.e2 == 0.25 + -0.6 && h.e12 == -3.5 + 1.75);
    h = hdual_mul_real(x, b);
    ck_assert(h.v == a * b && h.e1 == ad * b && h.e2 == 0.25 * b && h.e12 == -3.5 * b);
    h = hdual_div_real(hdual_neg(x), b);
    ck_assert(h.v == -a / b && h.e1 == -ad / b && h.e2 == -0.25 / b && h.e12 == 3.5 / b);
    h = hdual_mul(x, y);
    ck_assert(h.v == a * b && h.e1 == times(a, bd) + times(ad, b));
    ck_assert(h.e2 == times(a, -0.6) + times(0.25, b));
    ck_assert(h.e12 == times(a, 1.75) + times(ad, -0.6) + times(0.25, bd) + times(-3.5, b));
    /* -0 value and e2 (both of e2's products -0) stay -0 */
    h = hdual_mul(hdual_seed(-1.0, 0.5, -0.0, 2.0), hdual_seed(0.0, 3.0, 0.0, 0.25));
    ck_assert(h.v == 0.0 && signbit(h.v) && h.e2 == 0.0 && signbit(h.e2));
    ck_assert(h.e1 == -3.0 && h.e12 == -0.25);
}
END_TEST

/* A part that is -0 is still no derivative part; a NaN or a subnormal one is one. */
START_TEST(test_is_const_bits)
{
    ck_assert(ad_is_const(dual_seed(1.5, -0.0)));
    ck_assert(!ad_is_const(dual_seed(1.5, NAN)) && !ad_is_const(dual_seed(1.5, 5e-324)));
    ck_assert(ad_is_const(hdual_seed(1.5, -0.0, 0.0, -0.0)));
    ck_assert(!ad_is_const(hdual_seed(1.5, 0.0, NAN, 0.0)));
    ck_assert(!ad_is_const(hdual_seed(1.5, -0.0, 0.0, 5e-324)));
    ck_assert(!ad_is_const(hdual_seed(1.5, -5e-324, 0.0, 0.0)));
}
END_TEST

/* ---- vector duals: each lane is the scalar dual ---------------------------- */

/* Tangent lanes that are seeded, zero and negative zero, in two patterns so that a binary
 * operation meets every pair (seeded with zero, zero with seeded, both, neither). */
static const double lanes_a[4] = {1.0, 0.0, -0.37, -0.0};
static const double lanes_b[4] = {0.0, 2.5, 0.73, -0.0};

static ad_dual2 make2(double v, const double *t)
{
    ad_dual2 r = dual2_const(v);
    for (int l = 0; l < 2; l++)
        r.d[l] = t[l];
    return r;
}

static ad_dual4 make4(double v, const double *t)
{
    ad_dual4 r = dual4_const(v);
    for (int l = 0; l < 4; l++)
        r.d[l] = t[l];
    return r;
}

/* The same bits, or both NaN (a NaN's sign and payload are the compiler's: constant
 * folding and the FPU make different ones of the same 0/0). */
static int same_bits(double x, double y)
{
    return memcmp(&x, &y, sizeof x) == 0 || (isnan(x) && isnan(y));
}

/* OP(prefix, x, y) applied to the scalar dual of each lane and to the whole ad_dual2 and
 * ad_dual4 (x = a + lanes_a, y = b + lanes_b); value and every lane bit for bit. */
#define CHECK_LANES(what, OP, a, b)                                                        \
    do {                                                                                   \
        ad_dual2 r2 = OP(dual2, make2((a), lanes_a), make2((b), lanes_b));                  \
        ad_dual4 r4 = OP(dual4, make4((a), lanes_a), make4((b), lanes_b));                  \
        for (int l = 0; l < 4; l++) {                                                      \
            ad_dual r = OP(dual, dual_seed((a), lanes_a[l]), dual_seed((b), lanes_b[l]));   \
            ck_assert_msg(same_bits(r.v, r4.v) && same_bits(r.d, r4.d[l]),                 \
                          "%s(%g, %g) lane %d of 4: %.17g %.17g, scalar %.17g %.17g", what, \
                          (double)(a), (double)(b), l, r4.v, r4.d[l], r.v, r.d);           \
            if (l < 2)                                                                     \
                ck_assert_msg(same_bits(r.v, r2.v) && same_bits(r.d, r2.d[l]),             \
                              "%s(%g, %g) lane %d of 2: %.17g %.17g, scalar %.17g %.17g",  \
                              what, (double)(a), (double)(b), l, r2.v, r2.d[l], r.v, r.d); \
        }                                                                                  \
    } while (0)

#define OP_ADD(P, x, y) P##_add(x, y)
#define OP_SUB(P, x, y) P##_sub(x, y)
#define OP_MUL(P, x, y) P##_mul(x, y)
#define OP_DIV(P, x, y) P##_div(x, y)
#define OP_POW(P, x, y) P##_pow(x, y)
#define OP_POW_CONST(P, x, y) P##_pow(x, P##_const(P##_value(y)))
#define OP_ATAN2(P, x, y) P##_atan2(x, y)
#define OP_NEG(P, x, y) ((void)(y), P##_neg(x))
#define OP_ABS(P, x, y) ((void)(y), P##_abs(x))
#define OP_SIN(P, x, y) ((void)(y), P##_sin(x))
#define OP_COS(P, x, y) ((void)(y), P##_cos(x))
#define OP_TAN(P, x, y) ((void)(y), P##_tan(x))
#define OP_SQRT(P, x, y) ((void)(y), P##_sqrt(x))
#define OP_EXP(P, x, y) ((void)(y), P##_exp(x))
#define OP_LOG(P, x, y) ((void)(y), P##_log(x))
#define OP_ACOS(P, x, y) ((void)(y), P##_acos(x))
#define OP_ASIN(P, x, y) ((void)(y), P##_asin(x))
#define OP_ATAN(P, x, y) ((void)(y), P##_atan(x))
#define OP_ADD_R(P, x, y) ((void)(y), P##_add_real(x, CR))
#define OP_SUB_R(P, x, y) ((void)(y), P##_sub_real(x, CR))
#define OP_MUL_R(P, x, y) ((void)(y), P##_mul_real(x, CR))
#define OP_DIV_R(P, x, y) ((void)(y), P##_div_real(x, CR))
#define OP_R_SUB(P, x, y) ((void)(y), P##_real_sub(CR, x))
#define OP_R_DIV(P, x, y) ((void)(y), P##_real_div(CR, x))
#define OP_POW_R(P, x, y) ((void)(y), P##_pow_real(x, P##_value(y)))
#define OP_CONST(P, x, y) ((void)(x), (void)(y), P##_const(-2.385))

START_TEST(test_vector_lanes)
{
    const double xs[] = {0.731, -1.37, 0.0, 2.385};
    for (int i = 0; i < 4; i++) {
        double x = xs[i], y = -0.613 + 0.5 * i;
        CHECK_LANES("add", OP_ADD, x, y);
        CHECK_LANES("sub", OP_SUB, x, y);
        CHECK_LANES("mul", OP_MUL, x, y);
        CHECK_LANES("div", OP_DIV, x, y);
        CHECK_LANES("atan2", OP_ATAN2, x, y);
        CHECK_LANES("neg", OP_NEG, x, y);
        CHECK_LANES("abs", OP_ABS, x, y);
        CHECK_LANES("sin", OP_SIN, x, y);
        CHECK_LANES("cos", OP_COS, x, y);
        CHECK_LANES("tan", OP_TAN, x, y);
        CHECK_LANES("exp", OP_EXP, x, y);
        CHECK_LANES("atan", OP_ATAN, x, y);
        CHECK_LANES("add_real", OP_ADD_R, x, y);
        CHECK_LANES("sub_real", OP_SUB_R, x, y);
        CHECK_LANES("mul_real", OP_MUL_R, x, y);
        CHECK_LANES("div_real", OP_DIV_R, x, y);
        CHECK_LANES("real_sub", OP_R_SUB, x, y);
        CHECK_LANES("real_div", OP_R_DIV, x, y);
        CHECK_LANES("const", OP_CONST, x, y);
        /* the domains: x in [0, inf) and in (-1, 1) */
        CHECK_LANES("sqrt", OP_SQRT, fabs(x), y);
        CHECK_LANES("log", OP_LOG, fabs(x) + 0.1, y);
        CHECK_LANES("acos", OP_ACOS, x / 2.5, y);
        CHECK_LANES("asin", OP_ASIN, x / 2.5, y);
    }
    /* pow: a seeded exponent, a constant one (the direct rule, a negative base with an
     * integer exponent), the special exponents 0 and 1 in both forms, a zero base */
    const double bases[] = {0.731, 2.385, -1.37, 0.0};
    const double exps[] = {2.5, -1.3, 3.0, 0.0, 1.0, 2.0};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 6; j++) {
            double a = bases[i], b = exps[j];
            if (a > 0)
                CHECK_LANES("pow", OP_POW, a, b);
            CHECK_LANES("pow (constant exponent)", OP_POW_CONST, a, b);
            CHECK_LANES("pow_real", OP_POW_R, a, b);
        }
    /* the generic macros dispatch to the vector types: the composite, lane by lane */
    ad_dual4 c4 = comp_v4(make4(0.731, lanes_a), make4(-1.37, lanes_b));
    ad_dual2 c2 = comp_v2(make2(0.731, lanes_a), make2(-1.37, lanes_b));
    for (int l = 0; l < 4; l++) {
        ad_dual c = comp_d(dual_seed(0.731, lanes_a[l]), dual_seed(-1.37, lanes_b[l]));
        ck_assert(same_bits(c.v, c4.v) && same_bits(c.d, c4.d[l]));
        if (l < 2)
            ck_assert(same_bits(c.v, c2.v) && same_bits(c.d, c2.d[l]));
    }
}
END_TEST

/* Constant means no lane seeded: a number seeded in any one lane is not. */
START_TEST(test_vector_is_const)
{
    ck_assert(dual2_is_const(dual2_const(2.385)) && dual4_is_const(dual4_const(-0.731)));
    const double negzero[4] = {-0.0, -0.0, -0.0, -0.0};
    ck_assert(dual4_is_const(make4(0.0, negzero)) && dual2_is_const(make2(0.0, negzero)));
    for (int l = 0; l < 4; l++) {
        double t[4] = {0, 0, 0, 0};
        t[l] = 1e-300;
        ck_assert(!dual4_is_const(make4(2.385, t)));
        if (l < 2)
            ck_assert(!dual2_is_const(make2(2.385, t)));
    }
}
END_TEST


Suite *ad_suite(void);

Suite *ad_suite(void)
{
    Suite *s = suite_create("ad");
    TCase *tc = tcase_create("derivatives");
    tcase_add_loop_test(tc, test_unary, 0, N_UNARY);
    tcase_add_loop_test(tc, test_binary, 0, N_BINARY);
    suite_add_tcase(s, tc);

    tc = tcase_create("generic");
    tcase_add_test(tc, test_composite);
    tcase_add_test(tc, test_generic_values);
    tcase_add_test(tc, test_is_const);
    tcase_add_test(tc, test_is_const_bits);
    tcase_add_test(tc, test_lanes_exact);
    suite_add_tcase(s, tc);

    tc = tcase_create("vector");
    tcase_add_test(tc, test_vector_lanes);
    tcase_add_test(tc, test_vector_is_const);
    suite_add_tcase(s, tc);

    tc = tcase_create("singular");
    tcase_add_test(tc, test_sqrt_zero);
    tcase_add_test(tc, test_pow_real_zero);
    suite_add_tcase(s, tc);
    return s;
}
