/* Small vector helpers every solver stage uses (inline: a call per element would cost
 * more than the loop). */
#ifndef SPT_BASE_VECTOR_H
#define SPT_BASE_VECTOR_H

#include <math.h>

/* max |v_i| over n values (0 for n = 0). */
static inline double spti_max_abs(const double *v, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(v[i]));
    return m;
}

/* aᵀ b over n values, summed in index order. */
static inline double spti_dot(const double *a, const double *b, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

#endif
