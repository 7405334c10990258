/* observe.c - the momentum observer (see observe.h). */
#include "observe.h"
#include "dyn.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct dh_observe {
    int n, rigid, started;
    dh_dyn *w;
    double t;               /* time of the last record */
    double *K, *p0, *S, *b, *r;   /* (n) each: gain, p(0), the integral, last b, last r */
    double *D, *C, *g, *f;  /* (n x n), (n x n), (n), (n) */
};

void dh_observe_free(dh_observe *o)
{
    if (!o) return;
    dh_dyn_free(o->w);
    free(o->K);
    free(o);
}

dh_observe *dh_observe_alloc(const dh_model *m, const double *gain, int rigid)
{
    int n = m->nq;
    dh_observe *o = calloc(1, sizeof *o);
    if (!o) return NULL;
    o->n = n;
    o->rigid = rigid;
    o->w = dh_dyn_alloc(m);
    o->K = calloc(7 * (size_t)n + 2 * (size_t)n * n, sizeof(double));
    if (!o->w || !o->K) { dh_observe_free(o); return NULL; }
    o->p0 = o->K + n;
    o->S = o->p0 + n;
    o->b = o->S + n;
    o->r = o->b + n;
    o->g = o->r + n;
    o->f = o->g + n;
    o->D = o->f + n;
    o->C = o->D + (size_t)n * n;
    memcpy(o->K, gain, sizeof(double) * n);
    return o;
}

int dh_observe_step(const dh_model *m, dh_observe *o, double t, const double *q, const double *qd,
                    const double *tau, double *r)
{
    int n = o->n;
    if (!isfinite(t)) return 2;
    if (o->started && !(t > o->t)) return 1;
    dh_mass(m, q, o->rigid, o->w, o->D);
    dh_coriolis(m, q, qd, o->w, o->C);
    dh_gravity_exact(m, q, o->w, o->g);
    if (o->rigid) memset(o->f, 0, sizeof(double) * n);
    else dh_friction(m, qd, o->f);
    double dt = o->started ? t - o->t : 0;
    for (int k = 0; k < n; k++) {
        double p = 0, ctq = 0;
        for (int j = 0; j < n; j++) {
            p += o->D[k * n + j] * qd[j];
            ctq += o->C[j * n + k] * qd[j];     /* (C^T qd)_k */
        }
        double b = tau[k] - o->f[k] + ctq - o->g[k];
        if (!o->started) {
            o->p0[k] = p;
            o->S[k] = 0;
            o->r[k] = 0;
        } else {
            double E = p - o->p0[k] - o->S[k] - 0.5 * dt * (o->b[k] + b) - 0.5 * dt * o->r[k];
            double rk = o->K[k] * E / (1 + 0.5 * o->K[k] * dt);
            o->S[k] += 0.5 * dt * (o->b[k] + b + o->r[k] + rk);
            o->r[k] = rk;
        }
        o->b[k] = b;
        r[k] = o->r[k];
    }
    o->t = t;
    o->started = 1;
    for (int k = 0; k < n; k++)
        if (!isfinite(r[k])) return 2;
    return 0;
}
