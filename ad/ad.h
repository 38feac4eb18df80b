/* Type-generic AD front end.
 *
 * Why _Generic: model code (kinematics, residuals, ...) is written once with
 * the ad_* macros and compiles unchanged for double (plain evaluation),
 * ad_dual (first derivatives), ad_hdual (exact second derivatives) and the
 * vector duals ad_dual2, ad_dual4 (first derivatives along 2 or 4 directions
 * in one pass), so there is one source of truth for every model expression.
 *
 * Use: each macro dispatches on the static type of its first number argument
 * (the second for ad_real_sub / ad_real_div), which must be exactly double,
 * ad_dual, ad_hdual, ad_dual2, ad_dual4 or ad_hdualv (not float or int). Plain-double
 * operands go through the *_real variants, e.g. ad_mul_real(x, 2.0),
 * ad_real_sub(1.0, x).  ad_dual2 / ad_dual4 (dualv.h) carry several tangents, ad_hdualv
 * (hdualv.h) several hyper-dual passes that share their value.
 *
 * Constants: _Generic cannot dispatch on a type name, so a generic template
 * defines its own pair of macros for the number type it instantiates, e.g.
 *     #define T        ad_dual
 *     #define T_CONST  dual_const     (or real_const / hdual_const)
 *     T one = T_CONST(1.0);
 * and #undefs them afterwards. */
#ifndef SPINTOL_AD_AD_H
#define SPINTOL_AD_AD_H

#include "real.h"
#include "dual.h"
#include "hdual.h"
#include "dualv.h"
#include "hdualv.h"

#define AD_DISPATCH_(x, op)                                                                 \
    _Generic((x), double: real_##op, ad_dual: dual_##op, ad_hdual: hdual_##op,              \
             ad_dual2: dual2_##op, ad_dual4: dual4_##op, ad_hdualv: hdualv_##op)

#define ad_add(a, b) AD_DISPATCH_(a, add)(a, b)
#define ad_sub(a, b) AD_DISPATCH_(a, sub)(a, b)
#define ad_mul(a, b) AD_DISPATCH_(a, mul)(a, b)
#define ad_div(a, b) AD_DISPATCH_(a, div)(a, b)
#define ad_neg(a) AD_DISPATCH_(a, neg)(a)

#define ad_add_real(a, c) AD_DISPATCH_(a, add_real)(a, c)
#define ad_sub_real(a, c) AD_DISPATCH_(a, sub_real)(a, c)
#define ad_mul_real(a, c) AD_DISPATCH_(a, mul_real)(a, c)
#define ad_div_real(a, c) AD_DISPATCH_(a, div_real)(a, c)
#define ad_real_sub(c, a) AD_DISPATCH_(a, real_sub)(c, a)
#define ad_real_div(c, a) AD_DISPATCH_(a, real_div)(c, a)

#define ad_sin(a) AD_DISPATCH_(a, sin)(a)
#define ad_cos(a) AD_DISPATCH_(a, cos)(a)
#define ad_tan(a) AD_DISPATCH_(a, tan)(a)
#define ad_sqrt(a) AD_DISPATCH_(a, sqrt)(a)
#define ad_exp(a) AD_DISPATCH_(a, exp)(a)
#define ad_log(a) AD_DISPATCH_(a, log)(a)
#define ad_pow(a, b) AD_DISPATCH_(a, pow)(a, b)
#define ad_pow_real(a, c) AD_DISPATCH_(a, pow_real)(a, c)
#define ad_atan2(y, x) AD_DISPATCH_(y, atan2)(y, x)
#define ad_abs(a) AD_DISPATCH_(a, abs)(a)
#define ad_acos(a) AD_DISPATCH_(a, acos)(a)
#define ad_asin(a) AD_DISPATCH_(a, asin)(a)
#define ad_atan(a) AD_DISPATCH_(a, atan)(a)
#define ad_value(a) AD_DISPATCH_(a, value)(a)
#define ad_is_const(a) AD_DISPATCH_(a, is_const)(a)

#endif /* SPINTOL_AD_AD_H */
