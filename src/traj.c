/* traj.c - point-to-point profiles as hermite bases in the segment's unit time s, and
 * the fourier excitation (see traj.h for the equations). */
#include "traj.h"

#include <math.h>
#include <string.h>

void dh_traj_points(dh_traj *t, int n, int profile, const double *pts, int npts, double T, double *vel)
{
    memset(t, 0, sizeof *t);
    t->n = n;
    t->profile = profile;
    t->pts = pts;
    t->npts = npts;
    t->vel = vel;
    t->duration = T;
    t->h = T / (npts - 1);
    /* rest at both ends; at a via point the mean slope when both segments go one way */
    for (int j = 0; j < n; j++) {
        vel[j] = 0;
        vel[(size_t)(npts - 1) * n + j] = 0;
        for (int k = 1; k < npts - 1; k++) {
            double s1 = (pts[(size_t)k * n + j] - pts[(size_t)(k - 1) * n + j]) / t->h;
            double s2 = (pts[(size_t)(k + 1) * n + j] - pts[(size_t)k * n + j]) / t->h;
            vel[(size_t)k * n + j] = (s1 > 0 && s2 > 0) || (s1 < 0 && s2 < 0) ? 0.5 * (s1 + s2) : 0;
        }
    }
}

/* splitmix64: a fixed, portable sequence for a seed */
static unsigned long long splitmix(unsigned long long *x)
{
    unsigned long long z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static double uniform_pm1(unsigned long long *x)
{
    return (double)(splitmix(x) >> 11) * 0x1.0p-53 * 2 - 1;
}

/* the series of joint j at t without the centre and scale */
static void series(const dh_traj *t, int j, double tm, double *q, double *qd, double *qdd)
{
    double s = 0, sd = 0, sdd = 0, w = t->omega;
    for (int l = 1; l <= t->harmonics; l++) {
        double a = t->a[(size_t)j * t->harmonics + l - 1], b = t->b[(size_t)j * t->harmonics + l - 1];
        double sn = sin(l * w * tm), cs = cos(l * w * tm);
        s += (a * sn + b * cs) / l;
        sd += w * (a * cs - b * sn);
        sdd -= l * w * w * (a * sn + b * cs);
    }
    *q = s; *qd = sd; *qdd = sdd;
}

void dh_traj_fourier(dh_traj *t, const dh_model *m, int H, double period, unsigned long long seed,
                     double *center, double *a, double *b)
{
    int n = m->nq;
    memset(t, 0, sizeof *t);
    t->n = n;
    t->fourier = 1;
    t->harmonics = H;
    t->duration = period;
    t->omega = 2 * M_PI / period;
    t->center = center;
    t->a = a;
    t->b = b;
    unsigned long long x = seed;
    for (int j = 0; j < n; j++)
        for (int l = 0; l < H; l++) {
            a[(size_t)j * H + l] = uniform_pm1(&x);
            b[(size_t)j * H + l] = uniform_pm1(&x);
        }
    /* the scale of each joint from the extremes over a fine grid of one period (the series
     * has at most H periods in it, so 64 H points a period see each extreme within
     * 1 - cos(pi / 64) ~ 0.1 %, inside the margins) */
    int N = 64 * H + 1;
    for (int j = 0; j < n; j++) {
        int rev = m->q_revolute[j];
        double half = rev ? 1.0 : 0.25;
        center[j] = 0;
        if (m->has_limit[j]) {
            center[j] = 0.5 * (m->q_lo[j] + m->q_hi[j]);
            double hr = 0.8 * 0.5 * (m->q_hi[j] - m->q_lo[j]);
            if (hr < half) half = hr;
        }
        double mq = 0, mv = 0, ma = 0;
        for (int i = 0; i < N; i++) {
            double q, qd, qdd;
            series(t, j, period * i / (N - 1), &q, &qd, &qdd);
            mq = fmax(mq, fabs(q)); mv = fmax(mv, fabs(qd)); ma = fmax(ma, fabs(qdd));
        }
        double s = mq > 0 ? half / mq : 0;
        if (mv > 0) s = fmin(s, (rev ? DH_FOURIER_VMAX_R : DH_FOURIER_VMAX_P) / mv);
        if (ma > 0) s = fmin(s, (rev ? DH_FOURIER_AMAX_R : DH_FOURIER_AMAX_P) / ma);
        for (int l = 0; l < H; l++) {
            a[(size_t)j * H + l] *= s;
            b[(size_t)j * H + l] *= s;
        }
    }
}

/* hermite bases on s in [0, 1]: position difference p, unit start rate g0, unit end rate
 * g1, each with its first and second derivative in s */
static void bases(int profile, double s, double p[3], double g0[3], double g1[3])
{
    double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
    if (profile == DH_QUINTIC) {
        p[0] = 10 * s3 - 15 * s4 + 6 * s5; p[1] = 30 * s2 - 60 * s3 + 30 * s4; p[2] = 60 * s - 180 * s2 + 120 * s3;
        g0[0] = s - 6 * s3 + 8 * s4 - 3 * s5; g0[1] = 1 - 18 * s2 + 32 * s3 - 15 * s4; g0[2] = -36 * s + 96 * s2 - 60 * s3;
        g1[0] = -4 * s3 + 7 * s4 - 3 * s5; g1[1] = -12 * s2 + 28 * s3 - 15 * s4; g1[2] = -24 * s + 84 * s2 - 60 * s3;
    } else {
        p[0] = 3 * s2 - 2 * s3; p[1] = 6 * s - 6 * s2; p[2] = 6 - 12 * s;
        g0[0] = s - 2 * s2 + s3; g0[1] = 1 - 4 * s + 3 * s2; g0[2] = -4 + 6 * s;
        g1[0] = -s2 + s3; g1[1] = -2 * s + 3 * s2; g1[2] = -2 + 6 * s;
    }
}

void dh_traj_at(const dh_traj *t, double tm, double *q, double *qd, double *qdd)
{
    int n = t->n;
    if (t->fourier) {
        for (int j = 0; j < n; j++) {
            series(t, j, tm, &q[j], &qd[j], &qdd[j]);
            q[j] += t->center[j];
        }
        return;
    }
    double u = tm / t->h;
    int seg = u <= 0 ? 0 : (int)floor(u);
    double s = u - seg;
    if (seg >= t->npts - 1) { seg = t->npts - 2; s = 1; }
    if (u <= 0) s = 0;
    const double *p0 = t->pts + (size_t)seg * n, *p1 = p0 + n;
    const double *v0 = t->vel + (size_t)seg * n, *v1 = v0 + n;
    double h = t->h;
    for (int j = 0; j < n; j++) {
        double D = p1[j] - p0[j];
        if (s == 0 || s == 1) {
            /* the point itself, exactly; the acceleration of the segment's end */
            q[j] = s == 0 ? p0[j] : p1[j];
            if (t->profile == DH_TRAPEZOID) {
                qd[j] = 0;
                qdd[j] = (s == 0 ? 4.5 : -4.5) * D / (h * h);
                continue;
            }
            qd[j] = s == 0 ? v0[j] : v1[j];
        }
        if (t->profile == DH_TRAPEZOID) {
            double A = 4.5 * D, V = 1.5 * D, x, xd, xdd;
            if (s < 1.0 / 3) { x = p0[j] + 0.5 * A * s * s; xd = A * s; xdd = A; }
            else if (s <= 2.0 / 3) { x = p0[j] + D * (0.25 + 1.5 * (s - 1.0 / 3)); xd = V; xdd = 0; }
            else { x = p1[j] - 0.5 * A * (1 - s) * (1 - s); xd = A * (1 - s); xdd = -A; }
            q[j] = x; qd[j] = xd / h; qdd[j] = xdd / (h * h);
            continue;
        }
        double p[3], g0[3], g1[3];
        bases(t->profile, s, p, g0, g1);
        double acc = D * p[2] / (h * h) + (v0[j] * g0[2] + v1[j] * g1[2]) / h;
        if (s == 0 || s == 1) {
            /* quintic: exactly 0 at every point */
            qdd[j] = t->profile == DH_QUINTIC ? 0 : acc;
            continue;
        }
        q[j] = p0[j] + D * p[0] + h * (v0[j] * g0[0] + v1[j] * g1[0]);
        qd[j] = D * p[1] / h + v0[j] * g0[1] + v1[j] * g1[1];
        qdd[j] = acc;
    }
}
