/* Vector-mode dual numbers: one value and W tangents, so that one pass of the model
 * carries W seeded directions (W columns of a Jacobian) and computes the value once
 * instead of W times.  Two widths (ad/dualv_tpl.h, written once):
 *   ad_dual2  dual2_add, dual2_mul, ...   two tangents
 *   ad_dual4  dual4_add, dual4_mul, ...   four tangents
 * K̂ and Ĉ take four columns a pass and the last one or two with the narrower type
 * (src/solve/evaluate.c has the measurements).
 *
 * Every lane is computed by exactly the operations of the scalar dual (ad/dual.h) on
 * that lane's tangent, in the same order; where the scalar type branches on its tangent
 * (the zero guards of dual_chain and dual_pow) each lane takes its own branch.  So lane
 * k of a pass is, bit for bit, the tangent of a scalar pass seeded as lane k is.
 *
 * Constant (is_const) means every lane is zero: only then may model code treat the
 * number as a plain double for all lanes at once (a mixed product, a product with an
 * exact zero skipped).  A lane that is zero while another is not gets the products the
 * scalar pass would have skipped; they are products with exact zeros and add zeros
 * (tests/check_linearize.c compares the matrices of both passes byte for byte). */
#ifndef SPINTOL_AD_DUALV_H
#define SPINTOL_AD_DUALV_H

#include <math.h>

/* The four-lane type is an AVX-sized vector; GCC notes that passing one by value in a
 * register changed ABI in GCC 4.6, when an inlined helper's parameters are split
 * (interprocedural SRA).  Every function taking these types by value is compiled in this
 * one build, so the note does not apply. */
#if defined(__clang__)
#if __has_warning("-Wpsabi")
#pragma clang diagnostic ignored "-Wpsabi"
#endif
#elif defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

#define DUALV_W 2
#define DUALV_T ad_dual2
#define DUALV_FN(x) dual2_##x
#include "dualv_tpl.h"
#undef DUALV_W
#undef DUALV_T
#undef DUALV_FN

#define DUALV_W 4
#define DUALV_T ad_dual4
#define DUALV_FN(x) dual4_##x
#include "dualv_tpl.h"
#undef DUALV_W
#undef DUALV_T
#undef DUALV_FN

#endif /* SPINTOL_AD_DUALV_H */
