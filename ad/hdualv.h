/* Hyper-dual numbers in AD_HDUALV_W lanes that share their value: lane k is
 * v + x1_k e1 + x2_k e2 + x12_k e1e2 (e1² = e2² = 0).  One pass carries W hyper-dual
 * passes and computes the value once: the sensitivities seed a mode per lane in e1 and
 * a design variable per lane in e2 (its shift in q, the parameter in the geometry).
 *
 * Lane k is computed by exactly the operations of ad/hdual.h on (v, e1_k, e2_k, e12_k),
 * in the same order, so it is bit for bit the scalar hyper-dual pass seeded as lane k
 * is; where the scalar type branches on a part (hdual_zmul_'s zero guard), each lane
 * takes its own branch.  Constant (hdualv_is_const) means every part but the value is
 * zero in every lane: only then may model code treat the number as a double for all
 * lanes at once; a lane that is zero while another is not gets products the scalar pass
 * skipped, products with exact zeros that add zeros. */
#ifndef SPINTOL_AD_HDUALV_H
#define SPINTOL_AD_HDUALV_H

#include <math.h>

/* lanes per pass: 2, one SSE2 register per part (a complex root's real and imaginary
 * parts, or two modes).  Four lanes took fewer instructions but twice the time: 32-byte
 * vectors without AVX are pairs of registers moved through memory (the chain of 128's
 * full sensitivities 2.9e-2 s against 1.1e-2 s for scalar passes and 7.7e-3 s for two
 * lanes, bench_spintol scale 128 0.2). */
#define AD_HDUALV_W 2

typedef double hdualv_lanes __attribute__((vector_size(AD_HDUALV_W * sizeof(double))));
typedef long long hdualv_mask __attribute__((vector_size(AD_HDUALV_W * sizeof(double))));

typedef struct {
    double v;
    hdualv_lanes e1, e2, e12;
} ad_hdualv;

/* (value, e1, e2, e12 lanes), as a compound literal (no copy through a function) */
#define hdualv_make_(V_, E1_, E2_, E12_) \
    ((ad_hdualv){.v = (V_), .e2 = (E2_), .e1 = (E1_), .e12 = (E12_)})
static inline ad_hdualv hdualv_const(double c)
{
    return hdualv_make_(c, (hdualv_lanes){0}, (hdualv_lanes){0}, (hdualv_lanes){0});
}
static inline double hdualv_value(ad_hdualv a) { return a.v; }
static inline int hdualv_is_const(ad_hdualv a)
{
    for (int k = 0; k < AD_HDUALV_W; k++)
        if (a.e1[k] != 0.0 || a.e2[k] != 0.0 || a.e12[k] != 0.0)
            return 0;
    return 1;
}

/* hdual_zmul_ per lane: f t, but 0 where t is 0 (an infinite f at sqrt(0) must not
 * turn an unperturbed lane into NaN) */
#define HDUALV_ZMUL_(f, t) ((hdualv_lanes)((hdualv_mask)((f) * (t)) & ((t) != 0.0)))

/* hdual_chain: f(x) = f(v) + f'(v)(x1 e1 + x2 e2 + x12 e1e2) + f''(v) x1 x2 e1e2 */
static inline ad_hdualv hdualv_chain(ad_hdualv x, double f, double f1, double f2)
{
    hdualv_lanes e1e2 = x.e1 * x.e2;
    return hdualv_make_(f, HDUALV_ZMUL_(f1, x.e1), HDUALV_ZMUL_(f1, x.e2),
                        HDUALV_ZMUL_(f1, x.e12) + HDUALV_ZMUL_(f2, e1e2));
}

static inline ad_hdualv hdualv_add(ad_hdualv a, ad_hdualv b)
{
    return hdualv_make_(a.v + b.v, a.e1 + b.e1, a.e2 + b.e2, a.e12 + b.e12);
}
static inline ad_hdualv hdualv_sub(ad_hdualv a, ad_hdualv b)
{
    return hdualv_make_(a.v - b.v, a.e1 - b.e1, a.e2 - b.e2, a.e12 - b.e12);
}
static inline ad_hdualv hdualv_neg(ad_hdualv a)
{
    return hdualv_make_(-a.v, -a.e1, -a.e2, -a.e12);
}
static inline ad_hdualv hdualv_mul(ad_hdualv a, ad_hdualv b)
{
    return hdualv_make_(a.v * b.v, a.v * b.e1 + a.e1 * b.v, a.v * b.e2 + a.e2 * b.v,
                        a.v * b.e12 + a.e1 * b.e2 + a.e2 * b.e1 + a.e12 * b.v);
}
static inline ad_hdualv hdualv_recip_(ad_hdualv a)
{
    double r = 1.0 / a.v;
    return hdualv_chain(a, r, -r * r, 2.0 * r * r * r);
}
static inline ad_hdualv hdualv_div(ad_hdualv a, ad_hdualv b)
{
    ad_hdualv r = hdualv_mul(a, hdualv_recip_(b));
    r.v = a.v / b.v;
    return r;
}

static inline ad_hdualv hdualv_add_real(ad_hdualv a, double c)
{
    a.v += c;
    return a;
}
static inline ad_hdualv hdualv_sub_real(ad_hdualv a, double c)
{
    a.v -= c;
    return a;
}
static inline ad_hdualv hdualv_mul_real(ad_hdualv a, double c)
{
    return hdualv_make_(a.v * c, a.e1 * c, a.e2 * c, a.e12 * c);
}
static inline ad_hdualv hdualv_div_real(ad_hdualv a, double c)
{
    return hdualv_make_(a.v / c, a.e1 / c, a.e2 / c, a.e12 / c);
}
static inline ad_hdualv hdualv_real_sub(double c, ad_hdualv a)
{
    return hdualv_make_(c - a.v, -a.e1, -a.e2, -a.e12);
}
static inline ad_hdualv hdualv_real_div(double c, ad_hdualv a)
{
    ad_hdualv r = hdualv_mul_real(hdualv_recip_(a), c);
    r.v = c / a.v;
    return r;
}

static inline ad_hdualv hdualv_sin(ad_hdualv a)
{
    double s = sin(a.v);
    return hdualv_chain(a, s, cos(a.v), -s);
}
static inline ad_hdualv hdualv_cos(ad_hdualv a)
{
    double c = cos(a.v);
    return hdualv_chain(a, c, -sin(a.v), -c);
}
static inline ad_hdualv hdualv_tan(ad_hdualv a)
{
    double t = tan(a.v), s2 = 1.0 + t * t;
    return hdualv_chain(a, t, s2, 2.0 * t * s2);
}
static inline ad_hdualv hdualv_sqrt(ad_hdualv a)
{
    double s = sqrt(a.v), f1 = 0.5 / s;
    return hdualv_chain(a, s, f1, -0.5 * f1 / a.v);
}
static inline ad_hdualv hdualv_exp(ad_hdualv a)
{
    double e = exp(a.v);
    return hdualv_chain(a, e, e, e);
}
static inline ad_hdualv hdualv_log(ad_hdualv a)
{
    double r = 1.0 / a.v;
    return hdualv_chain(a, log(a.v), r, -r * r);
}
static inline ad_hdualv hdualv_pow_real(ad_hdualv a, double c)
{
    if (c == 0.0)
        return hdualv_const(1.0);
    if (c == 1.0)
        return a;
    if (c == 2.0)
        return hdualv_mul(a, a);
    return hdualv_chain(a, pow(a.v, c), c * pow(a.v, c - 1.0),
                        c * (c - 1.0) * pow(a.v, c - 2.0));
}
static inline ad_hdualv hdualv_pow(ad_hdualv a, ad_hdualv b)
{
    if (hdualv_is_const(b))
        return hdualv_pow_real(a, b.v);
    double p = pow(a.v, b.v);
    return hdualv_chain(hdualv_mul(b, hdualv_log(a)), p, p, p);
}
static inline ad_hdualv hdualv_atan2(ad_hdualv y, ad_hdualv x)
{
    double r2 = x.v * x.v + y.v * y.v, r4 = r2 * r2;
    double gx = -y.v / r2, gy = x.v / r2;
    double hxx = 2.0 * x.v * y.v / r4, hxy = (y.v * y.v - x.v * x.v) / r4;
    return hdualv_make_(atan2(y.v, x.v), gx * x.e1 + gy * y.e1, gx * x.e2 + gy * y.e2,
                        gx * x.e12 + gy * y.e12 + hxx * (x.e1 * x.e2 - y.e1 * y.e2) +
                            hxy * (x.e1 * y.e2 + y.e1 * x.e2));
}
static inline ad_hdualv hdualv_abs(ad_hdualv a) { return a.v < 0.0 ? hdualv_neg(a) : a; }
static inline ad_hdualv hdualv_acos(ad_hdualv a)
{
    double w = 1.0 - a.v * a.v, f1 = -1.0 / sqrt(w);
    return hdualv_chain(a, acos(a.v), f1, f1 * a.v / w);
}
static inline ad_hdualv hdualv_asin(ad_hdualv a)
{
    double w = 1.0 - a.v * a.v, f1 = 1.0 / sqrt(w);
    return hdualv_chain(a, asin(a.v), f1, f1 * a.v / w);
}
static inline ad_hdualv hdualv_atan(ad_hdualv a)
{
    double f1 = 1.0 / (1.0 + a.v * a.v);
    return hdualv_chain(a, atan(a.v), f1, -2.0 * a.v * f1 * f1);
}

#endif /* SPINTOL_AD_HDUALV_H */
