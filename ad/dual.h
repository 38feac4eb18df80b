/* Forward-mode dual numbers: value plus one tangent (first derivative along
 * one seeded direction). Plain value types, passed and returned by value. */
#ifndef SPINTOL_AD_DUAL_H
#define SPINTOL_AD_DUAL_H

#include <math.h>
#include <stdint.h>
#include <string.h>

/* The two parts side by side in one 16-byte vector (p; GCC's and clang's vector
 * extension, an SSE2 register on x86-64, whose baseline it is): a sum, a difference or a
 * product by a double is one two-lane operation, each lane the same IEEE operation as the
 * scalar one (the same bits).  The named parts (v, d) are the same storage. */
typedef double ad_v2 __attribute__((vector_size(16)));

typedef union {
    struct {
        double v; /* value */
        double d; /* tangent */
    };
    ad_v2 p; /* (v, d) */
} ad_dual;

static inline ad_dual dual_v2_(ad_v2 p)
{
    ad_dual r;
    r.p = p;
    return r;
}
static inline ad_dual dual_seed(double v, double d) { return dual_v2_((ad_v2){v, d}); }
static inline ad_dual dual_const(double c) { return dual_seed(c, 0.0); }
static inline double dual_value(ad_dual a) { return a.v; }
static inline double dual_tangent(ad_dual a) { return a.d; }
/* No derivative part: a product with it may take the mixed form dual_mul_real. */
static inline int dual_is_const(ad_dual a)
{
    uint64_t d; /* the tangent's bits, the sign bit shifted out */
    memcpy(&d, &a.d, sizeof d);
    return (d << 1) == 0;
}

/* f(x) = f(v) + f'(v) d eps. A zero tangent contributes zero even where f'
 * is infinite (e.g. sqrt at 0): an unperturbed input must not yield NaN. */
static inline ad_dual dual_chain(ad_dual x, double f, double f1)
{
    return dual_seed(f, x.d == 0.0 ? 0.0 : f1 * x.d);
}

static inline ad_dual dual_add(ad_dual a, ad_dual b) { return dual_v2_(a.p + b.p); }
static inline ad_dual dual_sub(ad_dual a, ad_dual b) { return dual_v2_(a.p - b.p); }
static inline ad_dual dual_neg(ad_dual a) { return dual_v2_(-a.p); }
/* (a.v b.v, a.d b.v + a.v b.d): a b.v in both lanes, then a.v b.d added to the tangent
 * lane alone (-0 added to the value: x + -0 is x, the sign of a zero included).  The
 * products and the sum are separate statements, which no compiler may contract into a
 * fused multiply-add. */
static inline ad_dual dual_mul(ad_dual a, ad_dual b)
{
    ad_v2 x = a.p, y = b.p;
    ad_v2 t = x * y[0];
    ad_v2 u = {-0.0, x[0] * y[1]};
    return dual_v2_(t + u);
}
static inline ad_dual dual_div(ad_dual a, ad_dual b)
{
    double q = a.v / b.v;
    return dual_seed(q, (a.d - q * b.d) / b.v);
}

static inline ad_dual dual_add_real(ad_dual a, double c) { return dual_seed(a.v + c, a.d); }
static inline ad_dual dual_sub_real(ad_dual a, double c) { return dual_seed(a.v - c, a.d); }
static inline ad_dual dual_mul_real(ad_dual a, double c) { return dual_v2_(a.p * c); }
static inline ad_dual dual_div_real(ad_dual a, double c) { return dual_v2_(a.p / c); }
static inline ad_dual dual_real_sub(double c, ad_dual a) { return dual_seed(c - a.v, -a.d); }
static inline ad_dual dual_real_div(double c, ad_dual a)
{
    double q = c / a.v;
    return dual_seed(q, -q * a.d / a.v);
}

static inline ad_dual dual_sin(ad_dual a) { return dual_chain(a, sin(a.v), cos(a.v)); }
static inline ad_dual dual_cos(ad_dual a) { return dual_chain(a, cos(a.v), -sin(a.v)); }
static inline ad_dual dual_tan(ad_dual a)
{
    double t = tan(a.v);
    return dual_chain(a, t, 1.0 + t * t);
}
static inline ad_dual dual_sqrt(ad_dual a)
{
    double s = sqrt(a.v);
    return dual_chain(a, s, 0.5 / s);
}
static inline ad_dual dual_exp(ad_dual a)
{
    double e = exp(a.v);
    return dual_chain(a, e, e);
}
static inline ad_dual dual_log(ad_dual a) { return dual_chain(a, log(a.v), 1.0 / a.v); }

/* Direct rule; c == 0 and c == 1 special-cased so a.v == 0 gives no 0*inf. */
static inline ad_dual dual_pow_real(ad_dual a, double c)
{
    if (c == 0.0)
        return dual_const(1.0);
    if (c == 1.0)
        return a;
    return dual_chain(a, pow(a.v, c), c * pow(a.v, c - 1.0));
}

/* a^b = exp(b log a). A constant exponent takes the direct rule instead, so
 * e.g. pow(negative, 3) keeps a finite derivative. */
static inline ad_dual dual_pow(ad_dual a, ad_dual b)
{
    if (b.d == 0.0)
        return dual_pow_real(a, b.v);
    double p = pow(a.v, b.v);
    double da = a.d == 0.0 ? 0.0 : b.v * a.d / a.v;
    return dual_seed(p, p * (b.d * log(a.v) + da));
}

/* Value from atan2 (all quadrants); d atan2 = (x dy - y dx) / (x^2 + y^2). */
static inline ad_dual dual_atan2(ad_dual y, ad_dual x)
{
    double r2 = x.v * x.v + y.v * y.v;
    return dual_seed(atan2(y.v, x.v), (x.v * y.d - y.v * x.d) / r2);
}

/* sign(v) * a, with sign(0) = +1. */
static inline ad_dual dual_abs(ad_dual a) { return a.v < 0.0 ? dual_neg(a) : a; }

static inline ad_dual dual_acos(ad_dual a)
{
    return dual_chain(a, acos(a.v), -1.0 / sqrt(1.0 - a.v * a.v));
}
static inline ad_dual dual_asin(ad_dual a)
{
    return dual_chain(a, asin(a.v), 1.0 / sqrt(1.0 - a.v * a.v));
}
static inline ad_dual dual_atan(ad_dual a)
{
    return dual_chain(a, atan(a.v), 1.0 / (1.0 + a.v * a.v));
}

#endif /* SPINTOL_AD_DUAL_H */
