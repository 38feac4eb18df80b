/* Plain-double versions of the AD operations, so model code written against
 * the ad_* dispatch macros (ad.h) also runs on double with no overhead. */
#ifndef SPINTOL_AD_REAL_H
#define SPINTOL_AD_REAL_H

#include <math.h>

static inline double real_const(double c) { return c; }
static inline double real_value(double a) { return a; }
/* A double carries no derivative part: always constant. */
static inline int real_is_const(double a) { return (void)a, 1; }

static inline double real_add(double a, double b) { return a + b; }
static inline double real_sub(double a, double b) { return a - b; }
static inline double real_mul(double a, double b) { return a * b; }
static inline double real_div(double a, double b) { return a / b; }
static inline double real_neg(double a) { return -a; }

static inline double real_add_real(double a, double c) { return a + c; }
static inline double real_sub_real(double a, double c) { return a - c; }
static inline double real_mul_real(double a, double c) { return a * c; }
static inline double real_div_real(double a, double c) { return a / c; }
static inline double real_real_sub(double c, double a) { return c - a; }
static inline double real_real_div(double c, double a) { return c / a; }

static inline double real_sin(double a) { return sin(a); }
static inline double real_cos(double a) { return cos(a); }
static inline double real_tan(double a) { return tan(a); }
static inline double real_sqrt(double a) { return sqrt(a); }
static inline double real_exp(double a) { return exp(a); }
static inline double real_log(double a) { return log(a); }
static inline double real_pow(double a, double b) { return pow(a, b); }
static inline double real_pow_real(double a, double c) { return pow(a, c); }
static inline double real_atan2(double y, double x) { return atan2(y, x); }
static inline double real_abs(double a) { return fabs(a); }
static inline double real_acos(double a) { return acos(a); }
static inline double real_asin(double a) { return asin(a); }
static inline double real_atan(double a) { return atan(a); }

#endif /* SPINTOL_AD_REAL_H */
