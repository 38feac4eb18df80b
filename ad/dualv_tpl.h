/* Vector-mode dual numbers of one width (ad/dualv.h reads this once per width).
 *
 * The includer defines
 *   DUALV_W     the number of tangent lanes (a power of 2)
 *   DUALV_T     the type's name, e.g. ad_dual4
 *   DUALV_FN(x) the name of its operation x, e.g. dual4_##x
 * No include guard. */

/* GCC's and clang's vector types keep a pass's lanes in SIMD registers; as a plain array
 * (other compilers, or -DAD_DUALV_PORTABLE) the same loops copy every number through the
 * stack (bench_spintol matrices 128, callgrind: 20.0 M instructions a K̂ against 16.3 M). */
#if defined(__GNUC__) && !defined(AD_DUALV_PORTABLE)
#define DUALV_VECTOR_ __attribute__((vector_size(DUALV_W * sizeof(double)), aligned(16)))
typedef double DUALV_FN(lanes_) DUALV_VECTOR_;
typedef long long DUALV_FN(mask_) DUALV_VECTOR_; /* a lane's comparison, all bits */
#undef DUALV_VECTOR_
typedef struct {
    DUALV_FN(lanes_) d; /* tangents, one per seeded direction */
    double v;           /* value */
} DUALV_T;
#else
typedef struct {
    double d[DUALV_W]; /* tangents, one per seeded direction */
    double v;          /* value */
} DUALV_T;
#endif

/* x.d = e in every lane, e written with DUALV_L_(y) for y's tangent.  A vector of one
 * SSE2 register (two lanes) takes e as one expression of whole vectors; wider ones a
 * loop over the lanes, which GCC vectorizes in register pairs better than it splits a
 * wide vector expression (matrices 128: 16.3 M against 17.7 M a K̂; the double
 * pendulum's pair 7.0 k against 7.3 k). */
#if defined(__GNUC__) && !defined(AD_DUALV_PORTABLE) && DUALV_W == 2
#define DUALV_WHOLE_ 1
#define DUALV_L_(y) ((y).d)
#define DUALV_MAP_(x, e) ((x).d = (e))
#else
#define DUALV_WHOLE_ 0
#define DUALV_L_(y) ((y).d[k_])
#define DUALV_MAP_(x, e)                                                                  \
    do {                                                                                  \
        for (int k_ = 0; k_ < DUALV_W; k_++)                                              \
            (x).d[k_] = (e);                                                              \
    } while (0)
#endif
#define DUALV_LANES_(k) for (int k = 0; k < DUALV_W; k++)

/* GCC 12 takes the lane stores into a fresh vector for reads of its unset lanes
 * (-Wmaybe-uninitialized in the inlined mechanics); every lane is set before it is read. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

static inline DUALV_T DUALV_FN(const)(double c)
{
    DUALV_T r = {0};
    r.v = c;
    return r;
}
static inline double DUALV_FN(value)(DUALV_T a) { return a.v; }
/* No lane carries a derivative part: only then is the number a constant of the whole
 * pass, so that a product with it may take the mixed form or, with a zero value, be
 * skipped. */
static inline int DUALV_FN(is_const)(DUALV_T a)
{
    DUALV_LANES_(k)
    if (a.d[k] != 0.0)
        return 0;
    return 1;
}

/* f(x) = f(v) + f'(v) d eps per lane, a zero lane staying zero where f' is infinite
 * (dual_chain). */
static inline DUALV_T DUALV_FN(chain)(DUALV_T x, double f, double f1)
{
#if DUALV_WHOLE_
    /* the zero lanes masked to +0, as the scalar's branch gives */
    x.d = (DUALV_FN(lanes_))((DUALV_FN(mask_))(f1 * x.d) & (DUALV_FN(mask_))(x.d != 0.0));
#else
    DUALV_MAP_(x, DUALV_L_(x) == 0.0 ? 0.0 : f1 * DUALV_L_(x));
#endif
    x.v = f;
    return x;
}

static inline DUALV_T DUALV_FN(add)(DUALV_T a, DUALV_T b)
{
    DUALV_T r;
    DUALV_MAP_(r, DUALV_L_(a) + DUALV_L_(b));
    r.v = a.v + b.v;
    return r;
}
static inline DUALV_T DUALV_FN(sub)(DUALV_T a, DUALV_T b)
{
    DUALV_T r;
    DUALV_MAP_(r, DUALV_L_(a) - DUALV_L_(b));
    r.v = a.v - b.v;
    return r;
}
static inline DUALV_T DUALV_FN(neg)(DUALV_T a)
{
    DUALV_T r;
    DUALV_MAP_(r, -DUALV_L_(a));
    r.v = -a.v;
    return r;
}
static inline DUALV_T DUALV_FN(mul)(DUALV_T a, DUALV_T b)
{
    DUALV_T r;
    DUALV_MAP_(r, DUALV_L_(a) * b.v + a.v * DUALV_L_(b));
    r.v = a.v * b.v;
    return r;
}
static inline DUALV_T DUALV_FN(div)(DUALV_T a, DUALV_T b)
{
    double q = a.v / b.v;
    DUALV_T r;
    DUALV_MAP_(r, (DUALV_L_(a) - q * DUALV_L_(b)) / b.v);
    r.v = q;
    return r;
}

static inline DUALV_T DUALV_FN(add_real)(DUALV_T a, double c)
{
    a.v = a.v + c;
    return a;
}
static inline DUALV_T DUALV_FN(sub_real)(DUALV_T a, double c)
{
    a.v = a.v - c;
    return a;
}
static inline DUALV_T DUALV_FN(mul_real)(DUALV_T a, double c)
{
    DUALV_T r;
    DUALV_MAP_(r, DUALV_L_(a) * c);
    r.v = a.v * c;
    return r;
}
static inline DUALV_T DUALV_FN(div_real)(DUALV_T a, double c)
{
    DUALV_T r;
    DUALV_MAP_(r, DUALV_L_(a) / c);
    r.v = a.v / c;
    return r;
}
static inline DUALV_T DUALV_FN(real_sub)(double c, DUALV_T a)
{
    DUALV_T r;
    DUALV_MAP_(r, -DUALV_L_(a));
    r.v = c - a.v;
    return r;
}
static inline DUALV_T DUALV_FN(real_div)(double c, DUALV_T a)
{
    double q = c / a.v;
    DUALV_T r;
    DUALV_MAP_(r, -q * DUALV_L_(a) / a.v);
    r.v = q;
    return r;
}

static inline DUALV_T DUALV_FN(sin)(DUALV_T a) { return DUALV_FN(chain)(a, sin(a.v), cos(a.v)); }
static inline DUALV_T DUALV_FN(cos)(DUALV_T a) { return DUALV_FN(chain)(a, cos(a.v), -sin(a.v)); }
static inline DUALV_T DUALV_FN(tan)(DUALV_T a)
{
    double t = tan(a.v);
    return DUALV_FN(chain)(a, t, 1.0 + t * t);
}
static inline DUALV_T DUALV_FN(sqrt)(DUALV_T a)
{
    double s = sqrt(a.v);
    return DUALV_FN(chain)(a, s, 0.5 / s);
}
static inline DUALV_T DUALV_FN(exp)(DUALV_T a)
{
    double e = exp(a.v);
    return DUALV_FN(chain)(a, e, e);
}
static inline DUALV_T DUALV_FN(log)(DUALV_T a) { return DUALV_FN(chain)(a, log(a.v), 1.0 / a.v); }

/* Direct rule; c == 0 and c == 1 special-cased so a.v == 0 gives no 0*inf (dual_pow_real). */
static inline DUALV_T DUALV_FN(pow_real)(DUALV_T a, double c)
{
    if (c == 0.0)
        return DUALV_FN(const)(1.0);
    if (c == 1.0)
        return a;
    return DUALV_FN(chain)(a, pow(a.v, c), c * pow(a.v, c - 1.0));
}

/* a^b as dual_pow, lane by lane: a lane whose exponent has no tangent takes the direct
 * rule (pow(negative, 3) keeps a finite derivative), the others exp(b log a).  The value
 * is pow's either way (pow(x, 0) = 1 and pow(x, 1) = x exactly). */
static inline DUALV_T DUALV_FN(pow)(DUALV_T a, DUALV_T b)
{
    if (DUALV_FN(is_const)(b))
        return DUALV_FN(pow_real)(a, b.v);
    double p = pow(a.v, b.v), c = b.v;
    DUALV_LANES_(k)
    {
        if (b.d[k] != 0.0) {
            double da = a.d[k] == 0.0 ? 0.0 : b.v * a.d[k] / a.v;
            a.d[k] = p * (b.d[k] * log(a.v) + da);
        } else if (c == 0.0) {
            a.d[k] = 0.0;
        } else if (c == 1.0) {
            /* the lane as it is */
        } else {
            a.d[k] = a.d[k] == 0.0 ? 0.0 : c * pow(a.v, c - 1.0) * a.d[k];
        }
    }
    a.v = p;
    return a;
}

/* Value from atan2 (all quadrants); d atan2 = (x dy - y dx) / (x^2 + y^2). */
static inline DUALV_T DUALV_FN(atan2)(DUALV_T y, DUALV_T x)
{
    double r2 = x.v * x.v + y.v * y.v;
    DUALV_T r;
    DUALV_MAP_(r, (x.v * DUALV_L_(y) - y.v * DUALV_L_(x)) / r2);
    r.v = atan2(y.v, x.v);
    return r;
}

/* sign(v) * a, with sign(0) = +1. */
static inline DUALV_T DUALV_FN(abs)(DUALV_T a) { return a.v < 0.0 ? DUALV_FN(neg)(a) : a; }

static inline DUALV_T DUALV_FN(acos)(DUALV_T a)
{
    return DUALV_FN(chain)(a, acos(a.v), -1.0 / sqrt(1.0 - a.v * a.v));
}
static inline DUALV_T DUALV_FN(asin)(DUALV_T a)
{
    return DUALV_FN(chain)(a, asin(a.v), 1.0 / sqrt(1.0 - a.v * a.v));
}
static inline DUALV_T DUALV_FN(atan)(DUALV_T a)
{
    return DUALV_FN(chain)(a, atan(a.v), 1.0 / (1.0 + a.v * a.v));
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#undef DUALV_WHOLE_
#undef DUALV_LANES_
#undef DUALV_L_
#undef DUALV_MAP_
