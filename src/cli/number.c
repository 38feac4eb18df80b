/* cli_num's digits: printf's %.17g, byte for byte, without printf.  A sweep writes 32
 * numbers a row, and glibc's printf (its positional-argument path, multi-precision
 * digits) took 3000 instructions a number, more than a tenth of a first-order sweep.
 *
 * For 2^-120 <= |v| < 2^53 (every number of the usual CSV) the 17 digits come exact
 * from integers: with v = m 2^e (m < 2^53), v 10^p = m 5^p 2^(e+p), and m 5^p fits in
 * 192 bits for p <= 54, so the integer part and the rest beyond it are exact, and the
 * rounding is printf's: to nearest, ties to even.  Anything else goes to snprintf. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "src/cli/cli.h"

/* (GCC and clang: a 64 x 64 -> 128-bit product) */
__extension__ typedef unsigned __int128 u128;

/* 5^k, k = 0 .. 27 (5^27 < 2^64) */
static const uint64_t pow5[28] = {
    1u, 5u, 25u, 125u, 625u, 3125u, 15625u, 78125u, 390625u, 1953125u, 9765625u,
    48828125u, 244140625u, 1220703125u, 6103515625u, 30517578125u, 152587890625u,
    762939453125u, 3814697265625u, 19073486328125u, 95367431640625u, 476837158203125u,
    2384185791015625u, 11920928955078125u, 59604644775390625u, 298023223876953125u,
    1490116119384765625u, 7450580596923828125u};

/* "00" "01" .. "99" */
static const char pairs[] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
                            "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
                            "8081828384858687888990919293949596979899";

#define E16 10000000000000000u  /* 10^16: the 17-digit integers are [E16, 10 E16) */

/* The bits of a 192-bit number r (r[0] least significant; r[3] = 0): bit i, any bit
 * below i, and r >> s (0 < s < 192) when it fits in 64 bits (else *big = 1). */
static int bit(const uint64_t *r, int i) { return (int)(r[i / 64] >> (i % 64)) & 1; }

static int any_below(const uint64_t *r, int i)
{
    for (int w = 0; w < i / 64; w++)
        if (r[w])
            return 1;
    return i % 64 && (r[i / 64] << (64 - i % 64)) != 0;
}

static uint64_t shift_right(const uint64_t *r, int s, int *big)
{
    int w = s / 64, b = s % 64; /* w <= 2, and r[3] = 0 */
    *big = (r[w + 1] >> b) != 0 || (w == 0 && r[2] != 0);
    return (uint64_t)(((u128)r[w + 1] << 64 | r[w]) >> b);
}

/* round(m 2^e 10^p) to nearest, ties to even, into *D; its integer part must be a
 * 17-digit one: 0 if so, -1 if it is below 10^16, +1 above, 2 if p is out of range. */
static int scaled(uint64_t m, int e, int p, uint64_t *D)
{
    if (p < 0 || p > 54)
        return 2;
    u128 p5 = (u128)pow5[p < 27 ? p : 27] * pow5[p < 27 ? 0 : p - 27];
    u128 t0 = (u128)m * (uint64_t)p5;
    u128 t1 = (u128)m * (uint64_t)(p5 >> 64) + (uint64_t)(t0 >> 64);
    uint64_t r[4] = {(uint64_t)t0, (uint64_t)t1, (uint64_t)(t1 >> 64), 0};
    int sh = e + p, big = 0, up = 0;
    uint64_t d;
    if (sh >= 0) { /* an integer already (m small against 2^-e): no rest */
        if (sh > 6 || r[1] || r[2] || r[0] >> (63 - sh))
            return 1;
        d = r[0] << sh;
    } else if (-sh >= 192) {
        return -1;
    } else {
        d = shift_right(r, -sh, &big);
        if (big)
            return 1;
        up = bit(r, -sh - 1) && (any_below(r, -sh - 1) || (d & 1));
    }
    if (d < E16)
        return -1;
    if (d >= 10 * E16)
        return 1;
    *D = d + (uint64_t)up;
    return 0;
}

/* The 17 significant digits of |v| and its decimal exponent X (|v| ~ d.ddd 10^X), or 0
 * outside the exact range. */
static int digits17(double v, char *dig, int *X)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    int be = (int)(bits >> 52 & 0x7ff); /* biased exponent: 0 subnormal, 0x7ff inf/NaN */
    /* |v| = m 2^e with m in [2^52, 2^53): in range for e2 = e + 53 in [-119, 53] */
    int e = be - 1075, e2 = e + 53;
    if (be == 0 || e2 < -119 || e2 > 53)
        return 0;
    uint64_t m = (bits & ((UINT64_C(1) << 52) - 1)) | UINT64_C(1) << 52, D = 0;
    /* X is floor(log10 |v|): floor((e2 - 1) log10 2) or one more (1233 / 4096 ~ log10 2,
     * close enough for |e2| < 300) */
    int k = (e2 - 1) * 1233;
    int x = k >= 0 ? k / 4096 : -((-k + 4095) / 4096);
    int r = scaled(m, e, 16 - x, &D);
    if (r == 1 || r == -1)
        r = scaled(m, e, 16 - (x += r), &D);
    if (r)
        return 0;
    if (D == 10 * E16) { /* 9.99..95 rounded up: 1.00..0 10^(X+1) */
        D = E16;
        x++;
    }
    /* two digits at a time, in 32 bits: 9 digits, then 8 */
    uint32_t part[2] = {(uint32_t)(D / 100000000u), (uint32_t)(D % 100000000u)};
    for (int h = 1, end = 17; h >= 0; end = 9, h--) {
        uint32_t t = part[h];
        for (int i = end - 2; i >= end - 8; i -= 2, t /= 100)
            memcpy(dig + i, pairs + 2 * (t % 100), 2);
        if (!h)
            dig[0] = (char)('0' + t);
    }
    *X = x;
    return 1;
}

/* The digits are copied 16 or 17 at a time, whatever part is kept (a constant size
 * the compiler inlines), so dig is padded and buf has room beyond the text. */
int cli_format(double v, char *buf)
{
    char dig[40] = {0};
    int X, n = 0;
    if (v == 0)
        return (int)strlen(strcpy(buf, signbit(v) ? "-0" : "0"));
    if (!digits17(v < 0 ? -v : v, dig, &X))
        return snprintf(buf, CLI_NUM_LEN, "%.17g", v);
    if (v < 0)
        buf[n++] = '-';
    int nd = 17; /* %g drops the trailing zeros, and the point with them */
    while (nd > 1 && dig[nd - 1] == '0')
        nd--;
    if (X < -4 || X >= 17) { /* d.ddde-XX */
        buf[n++] = dig[0];
        buf[n] = '.';
        n += nd > 1;
        memcpy(buf + n, dig + 1, 16);
        n += nd - 1;
        buf[n++] = 'e';
        buf[n++] = X < 0 ? '-' : '+';
        int a = X < 0 ? -X : X;
        if (a >= 100)
            buf[n++] = (char)('0' + a / 100);
        buf[n++] = (char)('0' + a / 10 % 10);
        buf[n++] = (char)('0' + a % 10);
    } else if (X >= 0) { /* ddd.ddd */
        memcpy(buf + n, dig, 17);
        n += X + 1;
        buf[n] = '.';
        n += nd > X + 1;
        memcpy(buf + n, dig + X + 1, 16);
        n += nd > X + 1 ? nd - X - 1 : 0;
    } else { /* 0.000ddd */
        memcpy(buf + n, "0.0000", 6);
        n += 1 - X;
        memcpy(buf + n, dig, 17);
        n += nd;
    }
    buf[n] = '\0';
    return n;
}
