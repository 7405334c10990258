/* traj.h - joint trajectories: point to point through via points (quintic, cubic,
 * trapezoidal profiles) and finite Fourier series for excitation.
 *
 * contract
 *   dh_traj_init lays a trajectory out once (no allocation: the caller's arrays, sizes
 *   below); dh_traj_at evaluates q, qd, qdd at any t in [0, duration] (clamped outside),
 *   exactly from the closed form of each segment (no differences).
 *
 * point to point: K >= 2 points, K - 1 segments of equal duration h = T / (K - 1).
 *   the velocity at an inner point is the mean of the slopes of its two segments when they
 *   have the same sign, else 0 (Craig, Introduction to Robotics, 7.3), and 0 at both ends:
 *   the velocity is continuous at every via point.
 *   quintic   q, qd as above, qdd = 0 at every point (acceleration continuous too)
 *   cubic     q, qd as above (acceleration jumps at via points)
 *   trapezoid each segment starts and ends at rest (linear segment with parabolic blends,
 *             blend time h/3, cruise rate 1.5 (q1 - q0) / h), so velocity is continuous (0)
 *             at via points; the via-point velocities above are not used.
 * fourier: q_j(t) = c_j + s_j sum_{l=1..H} (a_jl sin(l w t) + b_jl cos(l w t)) / l,
 *   w = 2 pi / period, a, b uniform in [-1, 1] from the seed (splitmix64), c_j the middle of
 *   joint j's limits (0 without limits), s_j the largest scale that keeps, over the period,
 *   |q_j - c_j| <= 0.8 of the half range (at most 1 rad or 0.25 m), |qd_j| <= 1.5 rad/s
 *   (0.5 m/s) and |qdd_j| <= 5 rad/s^2 (2 m/s^2).
 */
#ifndef DH_TRAJ_H
#define DH_TRAJ_H

#include "model.h"

enum dh_profile { DH_QUINTIC = 0, DH_CUBIC = 1, DH_TRAPEZOID = 2 };

#define DH_FOURIER_VMAX_R 1.5
#define DH_FOURIER_VMAX_P 0.5
#define DH_FOURIER_AMAX_R 5.0
#define DH_FOURIER_AMAX_P 2.0

typedef struct {
    int n;                  /* coordinates */
    int fourier;            /* 0: point to point, 1: fourier */
    int profile;            /* enum dh_profile */
    int npts;               /* point to point: points */
    const double *pts;      /* (npts x n) points */
    double *vel;            /* (npts x n) velocity at each point */
    double h;               /* duration of a segment */
    double duration;
    int harmonics;          /* fourier */
    double omega;
    double *center;         /* (n) */
    double *a, *b;          /* (n x harmonics), scaled */
} dh_traj;

/* point to point through pts (npts x n) over T; vel: caller's (npts x n) */
void dh_traj_points(dh_traj *t, int n, int profile, const double *pts, int npts, double T, double *vel);

/* fourier excitation for m with H harmonics and the given period; center (n), a and b
 * (n x H) are the caller's */
void dh_traj_fourier(dh_traj *t, const dh_model *m, int H, double period, unsigned long long seed,
                     double *center, double *a, double *b);

/* q, qd, qdd (n each) at time tm */
void dh_traj_at(const dh_traj *t, double tm, double *q, double *qd, double *qdd);

#endif
