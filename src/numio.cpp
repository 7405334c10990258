// numio.cpp - number text <-> double without locale, via <charconv>.
#include "numio.h"

#include <charconv>
#include <cmath>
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

extern "C" int dhio_format(double x, char *buf)
{
    if (std::isnan(x)) { std::strcpy(buf, "nan"); return 3; }
    if (std::isinf(x)) { std::strcpy(buf, x > 0 ? "inf" : "-inf"); return x > 0 ? 3 : 4; }
    if (x == 0) x = 0;  // print -0 as 0
    auto r = std::to_chars(buf, buf + 32, x);
    *r.ptr = 0;
    return (int)(r.ptr - buf);
}
