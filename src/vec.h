/* vec.h - 3-vector math on plain arrays (dhu_: pure, inline), for the C kernels.
 * o may alias neither input where it is written restrict. */
#ifndef DH_VEC_H
#define DH_VEC_H

#include <math.h>

static inline double dhu_dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double dhu_norm3(const double *a)
{
    return sqrt(dhu_dot3(a, a));
}

/* o = a x b */
static inline void dhu_cross3(const double *a, const double *b, double *restrict o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* o += a x b */
static inline void dhu_cross3_add(const double *a, const double *b, double *restrict o)
{
    o[0] += a[1] * b[2] - a[2] * b[1];
    o[1] += a[2] * b[0] - a[0] * b[2];
    o[2] += a[0] * b[1] - a[1] * b[0];
}

#endif
