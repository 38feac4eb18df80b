/* Hyper-dual numbers x + x1 e1 + x2 e2 + x12 e1e2 with e1^2 = e2^2 = 0:
 * seeding e1 and e2 on two inputs gives both first partials and the exact
 * mixed second partial (no truncation error, unlike finite differences). */
#ifndef SPINTOL_AD_HDUAL_H
#define SPINTOL_AD_HDUAL_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "dual.h"

/* The four parts as two pairs (v, e1) and (e2, e12) (ad_v2 of dual.h): sums,
 * differences and products by a double are two two-lane operations, each lane the same
 * IEEE operation as the scalar one (the same bits). */
typedef union {
    struct {
        double v, e1, e2, e12;
    };
    ad_v2 p[2]; /* (v, e1), (e2, e12) */
} ad_hdual;

static inline ad_hdual hdual_v2_(ad_v2 lo, ad_v2 hi)
{
    ad_hdual r;
    r.p[0] = lo;
    r.p[1] = hi;
    return r;
}
static inline ad_hdual hdual_seed(double v, double e1, double e2, double e12)
{
    return hdual_v2_((ad_v2){v, e1}, (ad_v2){e2, e12});
}
static inline ad_hdual hdual_const(double c) { return hdual_seed(c, 0.0, 0.0, 0.0); }
static inline double hdual_value(ad_hdual a) { return a.v; }
/* No derivative part: a product with it may take the mixed form hdual_mul_real. */
static inline int hdual_is_const(ad_hdual a)
{
    /* the three parts' bits ORed, the sign bits shifted out: one test for three (a NaN
     * part is not zero) */
    uint64_t e1, e2, e12;
    memcpy(&e1, &a.e1, sizeof e1);
    memcpy(&e2, &a.e2, sizeof e2);
    memcpy(&e12, &a.e12, sizeof e12);
    return ((e1 | e2 | e12) << 1) == 0;
}

/* f * t, but 0 when the tangent t is 0, so an infinite f' or f'' (sqrt at 0,
 * acos at 1) does not turn an unperturbed part into NaN. */
static inline double hdual_zmul_(double f, double t) { return t == 0.0 ? 0.0 : f * t; }

/* f(x) = f(v) + f'(v)(x1 e1 + x2 e2 + x12 e1e2) + f''(v) x1 x2 e1e2.
 * Every unary function goes through here with f = f(v), f1 = f'(v),
 * f2 = f''(v). */
static inline ad_hdual hdual_chain(ad_hdual x, double f, double f1, double f2)
{
    if (hdual_is_const(x)) /* every part below 0: the same numbers, one test */
        return hdual_const(f);
    return hdual_seed(f, hdual_zmul_(f1, x.e1), hdual_zmul_(f1, x.e2),
                      hdual_zmul_(f1, x.e12) + hdual_zmul_(f2, x.e1 * x.e2));
}

static inline ad_hdual hdual_add(ad_hdual a, ad_hdual b)
{
    return hdual_v2_(a.p[0] + b.p[0], a.p[1] + b.p[1]);
}
static inline ad_hdual hdual_sub(ad_hdual a, ad_hdual b)
{
    return hdual_v2_(a.p[0] - b.p[0], a.p[1] - b.p[1]);
}
static inline ad_hdual hdual_neg(ad_hdual a) { return hdual_v2_(-a.p[0], -a.p[1]); }
/* v = a.v b.v, e1 = a.v b.e1 + a.e1 b.v, e2 = a.v b.e2 + a.e2 b.v and
 * e12 = ((a.v b.e12 + a.e1 b.e2) + a.e2 b.e1) + a.e12 b.v, each sum in this order, as
 * pairs: a lane with nothing to add gets -0 (x + -0 is x, the sign of a zero included). */
static inline ad_hdual hdual_mul(ad_hdual a, ad_hdual b)
{
    ad_v2 a0 = a.p[0], a1 = a.p[1], b0 = b.p[0], b1 = b.p[1];
    ad_v2 sa = {a0[0], a0[0]}, sb = {b0[0], b0[0]};
    ad_v2 lo = a0 * sb; /* (av bv, ae1 bv) */
    ad_v2 u = sa * b0;  /* (av bv, av be1) */
    u[0] = -0.0;
    lo = lo + u;
    ad_v2 hi = sa * b1;                                      /* (av be2, av be12) */
    ad_v2 x = (ad_v2){a1[0], a0[1]} * (ad_v2){b0[0], b1[0]}; /* (ae2 bv, ae1 be2) */
    hi = hi + x;
    ad_v2 y = a1 * (ad_v2){b0[1], b0[0]}; /* (ae2 be1, ae12 bv) */
    hi = hi + (ad_v2){-0.0, y[0]};
    y[0] = -0.0;
    hi = hi + y;
    return hdual_v2_(lo, hi);
}
static inline ad_hdual hdual_recip_(ad_hdual a)
{
    double r = 1.0 / a.v;
    return hdual_chain(a, r, -r * r, 2.0 * r * r * r);
}
/* a * recip(b); the value is recomputed as a.v / b.v so it matches plain
 * double division bit for bit. */
static inline ad_hdual hdual_div(ad_hdual a, ad_hdual b)
{
    ad_hdual r = hdual_mul(a, hdual_recip_(b));
    r.v = a.v / b.v;
    return r;
}

static inline ad_hdual hdual_add_real(ad_hdual a, double c)
{
    return hdual_seed(a.v + c, a.e1, a.e2, a.e12);
}
static inline ad_hdual hdual_sub_real(ad_hdual a, double c)
{
    return hdual_seed(a.v - c, a.e1, a.e2, a.e12);
}
static inline ad_hdual hdual_mul_real(ad_hdual a, double c)
{
    return hdual_v2_(a.p[0] * c, a.p[1] * c);
}
static inline ad_hdual hdual_div_real(ad_hdual a, double c)
{
    return hdual_v2_(a.p[0] / c, a.p[1] / c);
}
static inline ad_hdual hdual_real_sub(double c, ad_hdual a)
{
    return hdual_seed(c - a.v, -a.e1, -a.e2, -a.e12);
}
static inline ad_hdual hdual_real_div(double c, ad_hdual a)
{
    ad_hdual r = hdual_mul_real(hdual_recip_(a), c);
    r.v = c / a.v;
    return r;
}

static inline ad_hdual hdual_sin(ad_hdual a)
{
    double s = sin(a.v);
    return hdual_chain(a, s, cos(a.v), -s);
}
static inline ad_hdual hdual_cos(ad_hdual a)
{
    double c = cos(a.v);
    return hdual_chain(a, c, -sin(a.v), -c);
}
static inline ad_hdual hdual_tan(ad_hdual a)
{
    double t = tan(a.v), s2 = 1.0 + t * t; /* sec^2 */
    return hdual_chain(a, t, s2, 2.0 * t * s2);
}
/* At v == 0 the derivatives are +-inf; hdual_chain keeps zero tangents 0. */
static inline ad_hdual hdual_sqrt(ad_hdual a)
{
    double s = sqrt(a.v), f1 = 0.5 / s;
    return hdual_chain(a, s, f1, -0.5 * f1 / a.v);
}
static inline ad_hdual hdual_exp(ad_hdual a)
{
    double e = exp(a.v);
    return hdual_chain(a, e, e, e);
}
static inline ad_hdual hdual_log(ad_hdual a)
{
    double r = 1.0 / a.v;
    return hdual_chain(a, log(a.v), r, -r * r);
}

/* Direct rule. c = 0, 1, 2 are special-cased so a.v == 0 gives no 0*inf
 * (for integer c >= 3, pow(0, c-1) and pow(0, c-2) are finite anyway). */
static inline ad_hdual hdual_pow_real(ad_hdual a, double c)
{
    if (c == 0.0)
        return hdual_const(1.0);
    if (c == 1.0)
        return a;
    if (c == 2.0)
        return hdual_mul(a, a);
    return hdual_chain(a, pow(a.v, c), c * pow(a.v, c - 1.0),
                       c * (c - 1.0) * pow(a.v, c - 2.0));
}

/* a^b = exp(b log a); the value comes from pow() for accuracy and is also
 * exp's f' and f''. A constant exponent takes the direct rule, so
 * pow(negative, 3) stays finite. */
static inline ad_hdual hdual_pow(ad_hdual a, ad_hdual b)
{
    if (b.e1 == 0.0 && b.e2 == 0.0 && b.e12 == 0.0)
        return hdual_pow_real(a, b.v);
    double p = pow(a.v, b.v);
    return hdual_chain(hdual_mul(b, hdual_log(a)), p, p, p);
}

/* Value from atan2 (correct in all quadrants); derivatives from the gradient
 * (-y, x)/r^2 and Hessian [2xy, y^2-x^2; y^2-x^2, -2xy]/r^4 in (x, y). */
static inline ad_hdual hdual_atan2(ad_hdual y, ad_hdual x)
{
    double r2 = x.v * x.v + y.v * y.v, r4 = r2 * r2;
    double gx = -y.v / r2, gy = x.v / r2;
    double hxx = 2.0 * x.v * y.v / r4, hxy = (y.v * y.v - x.v * x.v) / r4;
    return hdual_seed(atan2(y.v, x.v), gx * x.e1 + gy * y.e1, gx * x.e2 + gy * y.e2,
                      gx * x.e12 + gy * y.e12 + hxx * (x.e1 * x.e2 - y.e1 * y.e2) +
                          hxy * (x.e1 * y.e2 + y.e1 * x.e2));
}

/* sign(v) * a, with sign(0) = +1. */
static inline ad_hdual hdual_abs(ad_hdual a) { return a.v < 0.0 ? hdual_neg(a) : a; }

static inline ad_hdual hdual_acos(ad_hdual a)
{
    double w = 1.0 - a.v * a.v, f1 = -1.0 / sqrt(w);
    return hdual_chain(a, acos(a.v), f1, f1 * a.v / w);
}
static inline ad_hdual hdual_asin(ad_hdual a)
{
    double w = 1.0 - a.v * a.v, f1 = 1.0 / sqrt(w);
    return hdual_chain(a, asin(a.v), f1, f1 * a.v / w);
}
static inline ad_hdual hdual_atan(ad_hdual a)
{
    double f1 = 1.0 / (1.0 + a.v * a.v);
    return hdual_chain(a, atan(a.v), f1, -2.0 * a.v * f1 * f1);
}

#endif /* SPINTOL_AD_HDUAL_H */
