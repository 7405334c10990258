// numio.cpp - number text <-> double without locale, via <charconv>.
#include "numio.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <system_error>

extern "C" size_t dhio_parse(const char *s, const char *end, double *out, int *range)
{
    *range = 0;
    const char *p = s;
    // from_chars takes no leading '+'; accept it as strtod does
    if (p < end && *p == '+' && p + 1 < end && p[1] != '-' && p[1] != '+')
        p++;
    double v = 0;
    auto r = std::from_chars(p, end, v, std::chars_format::general);
    if (r.ec == std::errc::invalid_argument)
        return 0;
    // reject what from_chars accepts but a record must not hold: inf, nan spelled out
    for (const char *c = p; c < r.ptr; c++)
        if ((*c >= 'a' && *c <= 'z' && *c != 'e') || (*c >= 'A' && *c <= 'Z' && *c != 'E'))
            return 0;
    if (r.ec == std::errc::result_out_of_range) {
        *range = 1;
        v = 0;
    }
    *out = v;
    return (size_t)(r.ptr - s);
}

extern "C" size_t dhio_parse_plain(const char *s, const char *end, double *out)
{
    const char *p = s;
    // a sign, then a digit or '.'; the '+' skipped as dhio_parse skips it, '-' left to from_chars
    const char *d = p < end && (*p == '+' || *p == '-') ? p + 1 : p;
    if (d == end || !((*d >= '0' && *d <= '9') || *d == '.')) return 0;
    if (*p == '+') p++;
    // from here from_chars reads only [-]digits[.digits][(e|E)[+-]digits]: no inf, no nan
    auto r = std::from_chars(p, end, *out, std::chars_format::general);
    if (r.ec != std::errc()) return 0;
    return (size_t)(r.ptr - s);
}

// ---- shortest round-trip digits ----
//
// std::to_chars(double) costs ~55 ns here (libstdc++ 12), most of a streamed record.  the
// three numbers Ryu's digit loop needs (floors of the value and of its two rounding bounds at
// a decimal scale) are computed exactly in integers instead of from Ryu's tables: for
// 2^-45 <= |x| < 2^53 (what kinematics and dynamics print) in 128 bits, m * 5^k >> s; for the
// rest of the range (subnormals, rounding noise like 1e-17, huge) in multi-limb integers.
// the loop is Ryu's (Ulf Adams, "Ryu: fast float-to-string conversion", PLDI 2018, the
// general case with trailing-zero tracking), so the digits are the shortest that read back to
// x and, of those, the nearest, ties to even: the digits libstdc++'s own Ryu gives.  the
// layout (fixed or scientific, whichever is shorter, fixed on a tie) is that of
// std::to_chars(first, last, x).  tests/test_numio.cpp compares the two on random and edge
// values over the whole range.
namespace {

typedef unsigned __int128 u128;

struct pow5_table {
    u128 v[32];
    constexpr pow5_table() : v()
    {
        v[0] = 1;
        for (int i = 1; i < 32; i++) v[i] = v[i - 1] * 5;
    }
};
constexpr pow5_table POW5;

// 5^i exactly for 0 <= i <= 325, little-endian 64-bit limbs: the scales of the exact slow
// path, 10^k 2^e2 = 5^k 2^(k + e2), k in [-290, 325] over all finite doubles
constexpr int P5_MAX = 325, P5_LIMBS = 13;
struct big_pow5_table {
    uint64_t l[P5_MAX + 1][P5_LIMBS];
    uint8_t n[P5_MAX + 1];
    constexpr big_pow5_table() : l(), n()
    {
        l[0][0] = 1;
        n[0] = 1;
        for (int i = 1; i <= P5_MAX; i++) {
            uint64_t carry = 0;
            int len = n[i - 1];
            for (int j = 0; j < len; j++) {
                const u128 t = (u128)l[i - 1][j] * 5 + carry;
                l[i][j] = (uint64_t)t;
                carry = (uint64_t)(t >> 64);
            }
            if (carry) l[i][len++] = carry;
            n[i] = (uint8_t)len;
        }
    }
};
constexpr big_pow5_table BIG5;

// floor(m 5^k / 2^s) (below 2^63 by the choice of k) and whether it is exact; k <= 325
// the same for 5^k < 2^128 (k <= 55) and 64 <= s < 128: a 192-bit product in three words
inline uint64_t mul_pow5_shift2(uint64_t m, int k, int s, bool *exact)
{
    const u128 lo = (u128)m * BIG5.l[k][0], hi = (u128)m * BIG5.l[k][1] + (uint64_t)(lo >> 64);
    const int b = s - 64;
    *exact = (uint64_t)lo == 0 && (b == 0 || ((uint64_t)hi & ((1ULL << b) - 1)) == 0);
    return (uint64_t)(hi >> b);
}

inline uint64_t mul_pow5_shift(uint64_t m, int k, int s, bool *exact)
{
    const int n = BIG5.n[k];
    if (n <= 2 && s >= 64 && s < 128) return mul_pow5_shift2(m, k, s, exact);
    uint64_t prod[P5_LIMBS + 1];
    uint64_t carry = 0;
    for (int j = 0; j < n; j++) {
        const u128 t = (u128)m * BIG5.l[k][j] + carry;
        prod[j] = (uint64_t)t;
        carry = (uint64_t)(t >> 64);
    }
    prod[n] = carry;
    const int w = s / 64, b = s % 64;
    bool z = b == 0 || (prod[w] & ((1ULL << b) - 1)) == 0;
    for (int j = 0; j < w && z; j++) z = prod[j] == 0;
    *exact = z;
    uint64_t v = prod[w] >> b;
    if (b && w < n) v |= prod[w + 1] << (64 - b);
    return v;
}

// a <=> b over n limbs
inline int big_cmp(const uint64_t *a, const uint64_t *b, int n)
{
    for (int j = n - 1; j >= 0; j--)
        if (a[j] != b[j]) return a[j] < b[j] ? -1 : 1;
    return 0;
}

// a += sign * b over n limbs (no overflow nor borrow out by the caller's bounds)
inline void big_addsub(uint64_t *a, const uint64_t *b, int n, bool add)
{
    unsigned char c = 0;
    for (int j = 0; j < n; j++) {
        const uint64_t x = a[j], y = b[j];
        if (add) { const uint64_t t = x + y + c; c = t < x || (c && t == x); a[j] = t; }
        else { const uint64_t t = x - y - c; c = x < y || (c && x == y); a[j] = t; }
    }
}

// floor(m 2^t / 5^K) (below 2^63 by the choice of k) and whether it is exact; t > 0, K <= 290:
// the quotient estimated from the top 128 and 64 bits (off by at most one), then corrected
// against the exact product
inline uint64_t div_pow5(uint64_t m, int t, int K, bool *exact)
{
    const uint64_t *B = BIG5.l[K];
    const int nb = BIG5.n[K];
    const int lb = 64 * (nb - 1) + 64 - __builtin_clzll(B[nb - 1]);
    uint64_t q;
    if (lb <= 64) {
        // 5^K < 2^64: m 2^t < 2^63 5^K < 2^127
        const u128 a = (u128)m << t;
        q = (uint64_t)(a / B[0]);
        *exact = a % B[0] == 0;
        return q;
    }
    const int r = lb - 64, w = r / 64, b = r % 64;
    const uint64_t bhat = b ? (B[w] >> b) | (B[w + 1] << (64 - b)) : B[w];
    const int d = t - r;
    const u128 ahat = d >= 0 ? (u128)m << d : (u128)(m >> -d);
    q = (uint64_t)(ahat / bhat);
    const int n = nb + 1;
    uint64_t A[P5_LIMBS + 2] = {}, P[P5_LIMBS + 2] = {}, Bx[P5_LIMBS + 2] = {};
    // A = m 2^t over n limbs (m 2^t < 2^63 5^K fits)
    const int aw = t / 64, ab = t % 64;
    if (aw < n) A[aw] = m << ab;
    if (ab && aw + 1 < n) A[aw + 1] = m >> (64 - ab);
    for (int j = 0; j < nb; j++) Bx[j] = B[j];
    uint64_t carry = 0;
    for (int j = 0; j < nb; j++) {
        const u128 x = (u128)q * B[j] + carry;
        P[j] = (uint64_t)x;
        carry = (uint64_t)(x >> 64);
    }
    P[nb] = carry;
    while (big_cmp(P, A, n) > 0) { q--; big_addsub(P, Bx, n, false); }
    for (;;) {
        uint64_t R[P5_LIMBS + 2];
        for (int j = 0; j < n; j++) R[j] = A[j];
        big_addsub(R, P, n, false);             // R = A - P >= 0
        if (big_cmp(R, Bx, n) < 0) {
            bool z = true;
            for (int j = 0; j < n; j++) z &= R[j] == 0;
            *exact = z;
            return q;
        }
        q++;
        big_addsub(P, Bx, n, true);
    }
}

// Ryu's digit loop with trailing-zero tracking: vr, vp, vm are the value and its bounds at
// scale 10^k, *_tz whether vr and vm are exact (vm: and allowed); vp already excludes a
// disallowed exact bound
inline void digit_loop(uint64_t vr, uint64_t vp, uint64_t vm, bool vr_tz, bool vm_tz, bool even, int k,
                       uint64_t *digits, int *exp10)
{
    int removed = 0;
    unsigned last = 0;
    for (;;) {
        const uint64_t vp10 = vp / 10, vm10 = vm / 10;
        if (vp10 <= vm10) break;
        const uint64_t vr10 = vr / 10;
        vm_tz &= vm - 10 * vm10 == 0;
        vr_tz &= last == 0;
        last = (unsigned)(vr - 10 * vr10);
        vr = vr10; vp = vp10; vm = vm10;
        removed++;
    }
    if (vm_tz) {
        for (;;) {
            const uint64_t vm10 = vm / 10;
            if (vm - 10 * vm10 != 0) break;
            const uint64_t vr10 = vr / 10;
            vr_tz &= last == 0;
            last = (unsigned)(vr - 10 * vr10);
            vr = vr10; vp /= 10; vm = vm10;
            removed++;
        }
    }
    if (vr_tz && last == 5 && vr % 2 == 0) last = 4;   // exactly halfway: to even
    *digits = vr + ((vr == vm && (!even || !vm_tz)) || last >= 5);
    *exp10 = removed - k;
}

// the digits from the three scaled numbers: when neither the value nor the lower bound is
// exact (almost always), two digits at a time first with nothing to track; else Ryu's loop
inline void finish(uint64_t vr, uint64_t vp, uint64_t vm, bool vr_tz, bool vm_tz, bool even, int k,
                   uint64_t *digits, int *exp10)
{
    if (!vr_tz && !vm_tz) {
        // the common case: no exact bound or value to track, two digits at a time first
        int removed = 0;
        bool up = false;
        const uint64_t vp100 = vp / 100, vm100 = vm / 100;
        if (vp100 > vm100) {
            const uint64_t vr100 = vr / 100;
            up = vr - 100 * vr100 >= 50;
            vr = vr100; vp = vp100; vm = vm100;
            removed = 2;
        }
        for (;;) {
            const uint64_t vp10 = vp / 10, vm10 = vm / 10;
            if (vp10 <= vm10) break;
            const uint64_t vr10 = vr / 10;
            up = vr - 10 * vr10 >= 5;
            vr = vr10; vp = vp10; vm = vm10;
            removed++;
        }
        *digits = vr + (vr == vm || up);
        *exp10 = removed - k;
        return;
    }
    digit_loop(vr, vp, vm, vr_tz, vm_tz, even, k, digits, exp10);
}

// the rest of the range (0 < x < 2^-45, subnormals included, and x >= 2^53): the same scale
// 10^k with 10 < 10^k 2^e2 <= 100, the three numbers computed exactly in multi-limb integers.
// slower (up to ~13 limb products, a division for huge x), and as exact
__attribute__((noinline)) void shortest_slow(uint64_t m2, int e2, bool mmshift, uint64_t *digits, int *exp10)
{
    const bool even = (m2 & 1) == 0;
    const uint64_t mv = 4 * m2, mp = mv + 2, mm = mv - 1 - mmshift;
    // k = floor(-e2 log10 2) + 2; floor(n log10 2) = n 78913 >> 18 for 0 <= n <= 1650
    const int k = e2 <= 0 ? (int)(((uint32_t)-e2 * 78913U) >> 18) + 2
                          : 1 - (int)(((uint32_t)e2 * 78913U) >> 18);
    const int t = e2 + k;                       // v = m 5^k 2^t
    uint64_t vr, vp, vm;
    bool vr_tz, vm_tz, vp_tz;
    if (k >= 0 && t <= 0) {
        vr = mul_pow5_shift(mv, k, -t, &vr_tz);
        vp = mul_pow5_shift(mp, k, -t, &vp_tz);
        vm = mul_pow5_shift(mm, k, -t, &vm_tz);
    } else if (k >= 0) {                        // k <= 2, t <= 6: exact in 128 bits
        const u128 p5 = POW5.v[k];
        vr = (uint64_t)(((u128)mv * p5) << t);
        vp = (uint64_t)(((u128)mp * p5) << t);
        vm = (uint64_t)(((u128)mm * p5) << t);
        vr_tz = vp_tz = vm_tz = true;
    } else {
        vr = div_pow5(mv, t, -k, &vr_tz);
        vp = div_pow5(mp, t, -k, &vp_tz);
        vm = div_pow5(mm, t, -k, &vm_tz);
    }
    vm_tz &= even;
    if (!even && vp_tz) vp--;
    finish(vr, vp, vm, vr_tz, vm_tz, even, k, digits, exp10);
}

// digits and decimal exponent of finite x > 0 (x = digits * 10^exp10)
inline void shortest(double x, uint64_t *digits, int *exp10)
{
    uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    const uint64_t frac = bits & ((1ULL << 52) - 1);
    const int bexp = (int)((bits >> 52) & 0x7ff);
    // x = m2 2^(e2 + 2); the bounds are halfway to the neighbours: (mv -+ 2 or 1) 2^e2
    const int e2 = (bexp ? bexp : 1) - 1023 - 52 - 2;
    const uint64_t m2 = bexp ? (1ULL << 52) | frac : frac;
    const bool mmshift = frac != 0 || bexp <= 1;
    const bool even = (m2 & 1) == 0;               // a bound reads back to x: inclusive
    const uint64_t mv = 4 * m2, mm = mv - 1 - mmshift;   // mp = mv + 2
    if (bexp != 0 && e2 < -99 && e2 >= -179) {
        // rounding noise down to ~1e-38: 5^k < 2^128 (k <= 55), s in [64, 128)
        const int k = (int)(((uint32_t)-e2 * 78913U) >> 18) + 2, s = -e2 - k;
        bool vr_tz, vp_tz, vm_tz;
        const uint64_t vr = mul_pow5_shift2(mv, k, s, &vr_tz);
        uint64_t vp = mul_pow5_shift2(mv + 2, k, s, &vp_tz);
        const uint64_t vm = mul_pow5_shift2(mm, k, s, &vm_tz);
        if (!even && vp_tz) vp--;
        finish(vr, vp, vm, vr_tz, vm_tz && even, even, k, digits, exp10);
        return;
    }
    if (bexp == 0 || e2 >= -1 || e2 < -99) {
        shortest_slow(m2, e2, mmshift, digits, exp10);
        return;
    }
    // decimal scale 10^k with 10 < 10^k 2^e2 <= 100, k = floor(-e2 log10 2) + 2 <= 31: the
    // bounds are >= 30 apart, so the loop removes at least one digit and the last one removed
    // rounds; m 5^k < 2^55 5^31 < 2^127 fits; v = m 10^k 2^e2 = m 5^k >> s, s = -e2 - k >= 0
    const int k = (int)(((uint32_t)-e2 * 78913U) >> 18) + 2;
    const int s = -e2 - k;
    const u128 p5 = POW5.v[k], low = ((u128)1 << s) - 1;
    const u128 Pr = (u128)mv * p5, Pp = Pr + 2 * p5, Pm = Pr - (mv - mm) * p5;
    uint64_t vr = (uint64_t)(Pr >> s), vp = (uint64_t)(Pp >> s), vm = (uint64_t)(Pm >> s);
    bool vr_tz = (Pr & low) == 0;                  // vr is the value exactly
    bool vm_tz = even && (Pm & low) == 0;          // vm is the lower bound exactly, and allowed
    if (!even && (Pp & low) == 0) vp--;            // the upper bound exactly, not allowed
    finish(vr, vp, vm, vr_tz, vm_tz, even, k, digits, exp10);
}

const char DIGIT_PAIRS[201] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

const uint64_t POW10[20] = { 1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL, 10000000ULL,
    100000000ULL, 1000000000ULL, 10000000000ULL, 100000000000ULL, 1000000000000ULL, 10000000000000ULL,
    100000000000000ULL, 1000000000000000ULL, 10000000000000000ULL, 100000000000000000ULL,
    1000000000000000000ULL, 10000000000000000000ULL };

// decimal digits of v > 0: log10 from the bit length (1233 / 4096 ~ log10 2), then one compare
inline int decimal_length(uint64_t v)
{
    const int t = ((64 - __builtin_clzll(v)) * 1233) >> 12;
    return t + (v >= POW10[t]);
}

// the 8 digits of v < 10^8 into out[0..8): two independent halves, two digits at a time
inline void put8(uint32_t v, char *out)
{
    const uint32_t hi = v / 10000, lo = v % 10000;
    std::memcpy(out, DIGIT_PAIRS + 2 * (hi / 100), 2);
    std::memcpy(out + 2, DIGIT_PAIRS + 2 * (hi % 100), 2);
    std::memcpy(out + 4, DIGIT_PAIRS + 2 * (lo / 100), 2);
    std::memcpy(out + 6, DIGIT_PAIRS + 2 * (lo % 100), 2);
}

// exactly n digits of v < 10^n into out[0..n), in place: the digits are written where they
// stay (reading back a run of narrow stores as one wide load stalls store forwarding)
inline void put_digits(uint64_t v, char *out, int n)
{
    char *p = out + n;
    while (n >= 8) {
        const uint64_t q = v / 100000000;
        put8((uint32_t)(v - q * 100000000), p - 8);
        v = q;
        p -= 8;
        n -= 8;
    }
    uint32_t w = (uint32_t)v;
    while (n >= 2) {
        const uint32_t q = w / 100;
        p -= 2;
        std::memcpy(p, DIGIT_PAIRS + 2 * (w - 100 * q), 2);
        w = q;
        n -= 2;
    }
    if (n) *--p = (char)('0' + w);
}

// whether len digits times 10^e10 are written fixed (not longer than scientific)
inline bool fixed_layout(int len, int e10)
{
    const int sci_exp = e10 + len - 1;
    const int asci = sci_exp < 0 ? -sci_exp : sci_exp;
    const int sci_len = len + (len > 1) + 2 + (asci >= 100 ? 3 : 2);
    const int fixed_len = e10 >= 0 ? len + e10 : -e10 >= len ? 2 - e10 : len + 1;
    return fixed_len <= sci_len;
}

// x = digits 10^e10 laid out as std::to_chars(first, last, x) does; returns chars written
inline int layout(uint64_t digits, int e10, char *out)
{
    const int len = decimal_length(digits);
    const int sci_exp = e10 + len - 1;
    const int asci = sci_exp < 0 ? -sci_exp : sci_exp;
    char *p = out;
    if (fixed_layout(len, e10)) {
        if (e10 >= 0) {                 // ddd000
            put_digits(digits, p, len);
            p += len;
            std::memset(p, '0', (size_t)e10);
            p += e10;
        } else if (-e10 >= len) {       // 0.000ddd, at most 4 zeros (else scientific is shorter)
            std::memcpy(p, "0.0000", 6);
            p += 2 - e10 - len;
            put_digits(digits, p, len);
            p += len;
        } else {                        // dd.ddd: the integer digits move left by one, bytewise
            const int ilen = len + e10;
            put_digits(digits, p + 1, len);
            for (int i = 0; i < ilen; i++) p[i] = p[i + 1];
            p[ilen] = '.';
            p += len + 1;
        }
    } else {                            // d.ddde-XX
        put_digits(digits, p + 1, len);
        p[0] = p[1];
        if (len > 1) { p[1] = '.'; p += len + 1; }
        else p += 1;
        *p++ = 'e';
        *p++ = sci_exp < 0 ? '-' : '+';
        if (asci >= 100) *p++ = (char)('0' + asci / 100);
        std::memcpy(p, DIGIT_PAIRS + 2 * (asci % 100), 2);
        p += 2;
    }
    return (int)(p - out);
}

} // namespace

extern "C" int dhio_format(double x, char *buf)
{
    if (std::isnan(x)) { std::strcpy(buf, "nan"); return 3; }
    if (std::isinf(x)) { std::strcpy(buf, x > 0 ? "inf" : "-inf"); return x > 0 ? 3 : 4; }
    if (x == 0) { buf[0] = '0'; buf[1] = 0; return 1; }  // -0 prints as 0
    char *p = buf;
    const double ax = std::fabs(x);
    if (ax < 1e5 && (double)(int32_t)ax == ax) {
        // a whole number below 10^5: its digits, as std::to_chars writes it (fixed is never
        // longer than scientific there); 1 in every fk record, the zeros and ones of J and D
        if (x < 0) *p++ = '-';
        const uint32_t i = (uint32_t)ax;
        const int len = decimal_length(i);
        put_digits(i, p, len);
        p[len] = 0;
        return (int)(p + len - buf);
    }
    uint64_t digits;
    int e10;
    shortest(ax, &digits, &e10);
    if (x < 0) *p++ = '-';
    if (e10 > 0 && ax >= 9007199254740992.0 && fixed_layout(decimal_length(digits), e10)) {
        // a whole number beyond 2^53 written fixed: its exact digits, as std::to_chars does
        // (printf's %.0f), not the shortest ones padded with zeros; below 10^23 by the layout
        uint64_t bits;
        std::memcpy(&bits, &ax, sizeof bits);
        const u128 v = (u128)((bits & ((1ULL << 52) - 1)) | (1ULL << 52)) << ((int)(bits >> 52) - 1075);
        const uint64_t hi = (uint64_t)(v / POW10[19]), lo = (uint64_t)(v % POW10[19]);
        int len = 0;
        if (hi) {
            len = decimal_length(hi);
            put_digits(hi, p, len);
            put_digits(lo, p + len, 19);
            len += 19;
        } else {
            len = decimal_length(lo);
            put_digits(lo, p, len);
        }
        p[len] = 0;
        return (int)(p + len - buf);
    }
    p += layout(digits, e10, p);
    *p = 0;
    return (int)(p - buf);
}

