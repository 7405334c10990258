/* draw.c - the scene of an arm in 3D, its orthographic projection into panels, and the
 * svg and html writers (draw.h).  one list of 2D primitives (polygon, polyline, circle,
 * text), sorted back to front, feeds both writers, so the page draws what the svg does. */
#include "draw.h"
#include "numio.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXP 32             /* 3D points of a primitive (a cylinder: 2 x 16) */
#define NCIRCLE 16

enum { K3_HULL, K3_CAP, K3_LINE, K3_ARROW, K3_DOT, K3_COM, K3_LABEL };
enum { P_POLY, P_LINE, P_CIRCLE, P_TEXT };

/* styles: fill, stroke, stroke width (px); text: fill is its colour */
enum { S_BASE, S_LINK, S_JOINT, S_CAP, S_PRISM, S_X, S_Y, S_Z, S_ORIGIN, S_TOOL, S_COM_W, S_COM_B,
       S_LABEL, S_TITLE, S_NSTYLE };
static const struct { const char *fill, *stroke; double width; } style[S_NSTYLE] = {
    [S_BASE] = { "#d9d9d9", "#8c8c8c", 1 },
    [S_LINK] = { "none", "#4d4d4d", 5 },
    [S_JOINT] = { "#9ecae1", "#2f6690", 1 },
    [S_CAP] = { "#c6dbef", "#2f6690", 1 },
    [S_PRISM] = { "#fdd0a2", "#a0522d", 1 },
    [S_X] = { "#d62728", "#d62728", 2 },
    [S_Y] = { "#2ca02c", "#2ca02c", 2 },
    [S_Z] = { "#1f77b4", "#1f77b4", 2 },
    [S_ORIGIN] = { "#000000", "none", 0 },
    [S_TOOL] = { "#e7298a", "#000000", 1 },
    [S_COM_W] = { "#ffffff", "#000000", 1 },
    [S_COM_B] = { "#000000", "none", 0 },
    [S_LABEL] = { "#222222", "none", 0 },
    [S_TITLE] = { "#555555", "none", 0 },
};

typedef struct {
    int kind, style, n;
    int frame;              /* origins: 0 base, i link i, nlink + 1 tool; else -1 */
    double p[3 * MAXP];
    double normal[3];       /* K3_CAP: outward normal */
    char label[DH_NAME_MAX];
} prim3;

typedef struct {
    int kind, style, n, frame, panel;
    double depth;
    double xy[2 * MAXP];    /* P_CIRCLE: x y r */
    const char *text;
} prim2;

struct dh_draw {
    int view, w, h, npanel, nlink;
    int pview[4];
    double px[4], py[4], pw, ph;    /* panel corners and size, px */
    double box[4][4];               /* per panel: umin umax vmin vmax (m) */
    double s, x0[4], y0[4];         /* pixel = (x0 + s u, y0 - s v) */
    double len;                     /* the arm's size, m: joints and arrows scale with it */
    prim3 *p3;
    int n3, cap3;
    prim2 *p2;
    int n2, cap2;
    char title[256];
    int nframe;                     /* html frames written */
};

static const char *view_name[] = { "iso", "front", "side", "top" };

void dh_view_axes(int view, double r[3], double u[3], double t[3])
{
    static const double ax[4][3][3] = {
        /* iso: toward (1,1,1)/sqrt3, right = z x toward, up = toward x right */
        { { -0.70710678118654752, 0.70710678118654752, 0 },
          { -0.40824829046386302, -0.40824829046386302, 0.81649658092772603 },
          { 0.57735026918962576, 0.57735026918962576, 0.57735026918962576 } },
        { { 1, 0, 0 }, { 0, 0, 1 }, { 0, -1, 0 } },
        { { 0, 1, 0 }, { 0, 0, 1 }, { 1, 0, 0 } },
        { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } },
    };
    for (int i = 0; i < 3; i++) { r[i] = ax[view][0][i]; u[i] = ax[view][1][i]; t[i] = ax[view][2][i]; }
}

dh_draw *dh_draw_alloc(const dh_model *m, int view, int w, int h)
{
    dh_draw *d = calloc(1, sizeof *d);
    if (!d) return NULL;
    d->view = view; d->w = w; d->h = h; d->nlink = m->nlink;
    /* per frame: 3 arrows, a dot, a label; per link: a polyline, a joint and 2 caps, a com */
    d->cap3 = 5 * (m->nlink + 2) + 5 * m->nlink + 16;
    /* a 3D primitive gives at most 4 in 2D (an arrow seen end on: ring, dot or cross) */
    d->cap2 = 4 * 4 * d->cap3 + 64;
    d->p3 = calloc((size_t)d->cap3, sizeof *d->p3);
    d->p2 = calloc((size_t)d->cap2, sizeof *d->p2);
    if (!d->p3 || !d->p2) { dh_draw_free(d); return NULL; }
    if (view == DH_VIEW_ALL) {
        /* front | side over top | iso, as a drafting sheet */
        static const int order[4] = { DH_VIEW_FRONT, DH_VIEW_SIDE, DH_VIEW_TOP, DH_VIEW_ISO };
        d->npanel = 4;
        d->pw = w / 2.0; d->ph = h / 2.0;
        for (int i = 0; i < 4; i++) { d->pview[i] = order[i]; d->px[i] = (i % 2) * d->pw; d->py[i] = (i / 2) * d->ph; }
    } else {
        d->npanel = 1;
        d->pview[0] = view;
        d->pw = w; d->ph = h;
    }
    for (int i = 0; i < 4; i++) { d->box[i][0] = d->box[i][2] = INFINITY; d->box[i][1] = d->box[i][3] = -INFINITY; }
    /* the size of the arm from its table, not its pose, so every frame of a motion agrees */
    double len = hypot(hypot(m->tool.p[0], m->tool.p[1]), m->tool.p[2]);
    for (int i = 0; i < m->nlink; i++) {
        len += fabs(m->link_a[i]) + fabs(m->link_d0[i]);
        if (m->link_type[i] == DH_PRISMATIC) {
            int q = m->term_q[m->term_first[i]];
            len += m->has_limit[q] ? fmax(fabs(m->q_lo[q]), fabs(m->q_hi[q])) : 0;
        }
    }
    d->len = len > 0 && isfinite(len) ? len : 1;
    return d;
}

void dh_draw_free(dh_draw *d)
{
    if (!d) return;
    free(d->p3); free(d->p2); free(d);
}

static prim3 *add3(dh_draw *d, int kind, int st)
{
    if (d->n3 >= d->cap3) return NULL;
    prim3 *p = &d->p3[d->n3++];
    p->kind = kind; p->style = st; p->n = 0; p->frame = -1; p->label[0] = 0;
    return p;
}

static void put3(prim3 *p, const double x[3])
{
    if (p->n < MAXP) { memcpy(p->p + 3 * p->n, x, 3 * sizeof *x); p->n++; }
}

/* a + s b */
static void axpy(const double a[3], double s, const double b[3], double out[3])
{
    for (int i = 0; i < 3; i++) out[i] = a[i] + s * b[i];
}

static void column(const dh_frame *f, int c, double v[3])
{
    v[0] = f->R[c]; v[1] = f->R[3 + c]; v[2] = f->R[6 + c];
}

/* the arrows, origin dot and label of one frame */
static void frame_prims(dh_draw *d, const dh_frame *f, int index, const char *label, int tool)
{
    double la = 0.09 * d->len;
    for (int c = 0; c < 3; c++) {
        prim3 *p = add3(d, K3_ARROW, S_X + c);
        if (!p) return;
        double e[3], tip[3];
        column(f, c, e);
        axpy(f->p, la, e, tip);
        put3(p, f->p); put3(p, tip);
    }
    prim3 *p = add3(d, K3_DOT, tool ? S_TOOL : S_ORIGIN);
    if (!p) return;
    put3(p, f->p);
    p->frame = index;
    if (!(p = add3(d, K3_LABEL, S_LABEL))) return;
    put3(p, f->p);
    snprintf(p->label, sizeof p->label, "%s", label);
}

/* a cylinder (revolute) or a box (prismatic) on the z axis of f at its origin */
static void joint_prims(dh_draw *d, const dh_frame *f, int prismatic, double lift)
{
    double x[3], y[3], z[3], r = 0.03 * d->len, h = 0.045 * d->len, pt[3], c[3], o[3];
    column(f, 0, x); column(f, 1, y); column(f, 2, z);
    /* a joint on the base stands on the plate (lift: the sign of d along z) */
    axpy(f->p, lift * h, z, o);
    prim3 *body = add3(d, K3_HULL, prismatic ? S_PRISM : S_JOINT);
    if (!body) return;
    if (prismatic) {
        r *= 0.8;
        for (int k = 0; k < 8; k++) {
            axpy(o, (k & 1 ? h : -h), z, c);
            axpy(c, (k & 2 ? r : -r), x, c);
            axpy(c, (k & 4 ? r : -r), y, pt);
            put3(body, pt);
        }
        return;
    }
    for (int end = -1; end <= 1; end += 2) {
        prim3 *cap = add3(d, K3_CAP, S_CAP);
        axpy(o, end * h, z, c);
        for (int k = 0; k < NCIRCLE; k++) {
            double a = 2 * M_PI * k / NCIRCLE;
            axpy(c, r * cos(a), x, pt);
            axpy(pt, r * sin(a), y, pt);
            put3(body, pt);
            if (cap) put3(cap, pt);
        }
        if (cap) for (int i = 0; i < 3; i++) cap->normal[i] = end * z[i];
    }
}

void dh_draw_scene(dh_draw *d, const dh_model *m, const dh_kin *k)
{
    d->n3 = 0;
    /* the base: a plate under frame 0 */
    double x[3], y[3], pt[3], c[3], b = 0.08 * d->len;
    column(&m->base, 0, x); column(&m->base, 1, y);
    prim3 *plate = add3(d, K3_HULL, S_BASE);
    for (int i = 0; i < 4 && plate; i++) {
        axpy(m->base.p, (i & 1 ? b : -b), x, c);
        axpy(c, (i & 2 ? b : -b), y, pt);
        put3(plate, pt);
    }
    for (int i = 0; i < m->nlink; i++) {
        int first = i == m->chain_first[m->link_chain[i]];
        const dh_frame *prev = first ? &m->base : &k->frame[i - 1], *f = &k->frame[i];
        double z[3], xp[3], mid[3];
        column(prev, 2, z);
        column(prev, 0, xp);
        double dd = m->link_d0[i] + (m->link_type[i] == DH_PRISMATIC ? k->v[i] : 0);
        /* the link: along d on z_(i-1), then along a on x_i (standard); modified: along a
         * on x_(i-1), then d on z_i */
        if (m->convention == DH_STANDARD) axpy(prev->p, dd, z, mid);
        else axpy(prev->p, m->link_a[i], xp, mid);
        prim3 *p = add3(d, K3_LINE, S_LINK);
        if (p) { put3(p, prev->p); put3(p, mid); put3(p, f->p); }
        /* the joint: on z_(i-1) at its origin (standard), on z_i (modified) */
        if (m->link_type[i] != DH_FIXED)
            joint_prims(d, m->convention == DH_STANDARD ? prev : f, m->link_type[i] == DH_PRISMATIC,
                        first && m->convention == DH_STANDARD && m->link_type[i] == DH_REVOLUTE ? (dd > 0) - (dd < 0) : 0);
        if (m->has_body[i]) {
            const double *cm = m->com + 3 * i;
            for (int r = 0; r < 3; r++)
                pt[r] = f->R[3 * r] * cm[0] + f->R[3 * r + 1] * cm[1] + f->R[3 * r + 2] * cm[2] + f->p[r];
            if ((p = add3(d, K3_COM, S_COM_W))) put3(p, pt);
        }
    }
    /* the tool: its segment from the last link frame, its frame */
    int tl = dh_tool_link(m);
    prim3 *p = add3(d, K3_LINE, S_LINK);
    if (p) { put3(p, k->frame[tl].p); put3(p, k->tool.p); }
    frame_prims(d, &m->base, 0, "0", 0);
    for (int i = 0; i < m->nlink; i++) {
        char l[16];
        snprintf(l, sizeof l, "%d", i + 1);
        frame_prims(d, &k->frame[i], i + 1, l, 0);
    }
    frame_prims(d, &k->tool, m->nlink + 1, m->tool_name, 1);
    /* widen each panel's fit */
    for (int pn = 0; pn < d->npanel; pn++) {
        double r[3], u[3], t[3], *bx = d->box[pn];
        dh_view_axes(d->pview[pn], r, u, t);
        for (int i = 0; i < d->n3; i++)
            for (int j = 0; j < d->p3[i].n; j++) {
                const double *q = d->p3[i].p + 3 * j;
                double pu = r[0] * q[0] + r[1] * q[1] + r[2] * q[2], pv = u[0] * q[0] + u[1] * q[1] + u[2] * q[2];
                bx[0] = fmin(bx[0], pu); bx[1] = fmax(bx[1], pu);
                bx[2] = fmin(bx[2], pv); bx[3] = fmax(bx[3], pv);
            }
    }
}

#define MARGIN 24.0
#define TITLE 22.0

void dh_draw_fit(dh_draw *d)
{
    double s = INFINITY;
    for (int pn = 0; pn < d->npanel; pn++) {
        const double *b = d->box[pn];
        double du = fmax(b[1] - b[0], 1e-9), dv = fmax(b[3] - b[2], 1e-9);
        s = fmin(s, fmin((d->pw - 2 * MARGIN) / du, (d->ph - 2 * MARGIN - TITLE) / dv));
    }
    if (!isfinite(s) || s <= 0) s = 1;
    d->s = s;
    for (int pn = 0; pn < d->npanel; pn++) {
        const double *b = d->box[pn];
        d->x0[pn] = d->px[pn] + d->pw / 2 - s * (b[0] + b[1]) / 2;
        d->y0[pn] = d->py[pn] + TITLE + (d->ph - TITLE) / 2 + s * (b[2] + b[3]) / 2;
    }
}

/* ---- projection ---- */

static prim2 *add2(dh_draw *d, int kind, int st, double depth, int panel)
{
    if (d->n2 >= d->cap2) return NULL;
    prim2 *p = &d->p2[d->n2++];
    p->kind = kind; p->style = st; p->n = 0; p->depth = depth; p->frame = -1; p->panel = panel; p->text = NULL;
    return p;
}

static void put2(prim2 *p, double x, double y)
{
    if (p->n < MAXP) { p->xy[2 * p->n] = x; p->xy[2 * p->n + 1] = y; p->n++; }
}

static double cross2(const double *o, const double *a, const double *b)
{
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

static int cmp_xy(const void *a, const void *b)
{
    const double *p = a, *q = b;
    return p[0] < q[0] ? -1 : p[0] > q[0] ? 1 : p[1] < q[1] ? -1 : p[1] > q[1];
}

/* the convex hull of n points (monotone chain), in place; returns its size */
static int hull(double *xy, int n)
{
    double pts[2 * MAXP], h[4 * MAXP];
    memcpy(pts, xy, sizeof(double) * 2 * n);
    qsort(pts, (size_t)n, 2 * sizeof(double), cmp_xy);
    int k = 0;
    for (int i = 0; i < n; i++) {
        while (k >= 2 && cross2(h + 2 * (k - 2), h + 2 * (k - 1), pts + 2 * i) <= 0) k--;
        h[2 * k] = pts[2 * i]; h[2 * k + 1] = pts[2 * i + 1]; k++;
    }
    for (int i = n - 2, lo = k + 1; i >= 0; i--) {
        while (k >= lo && cross2(h + 2 * (k - 2), h + 2 * (k - 1), pts + 2 * i) <= 0) k--;
        h[2 * k] = pts[2 * i]; h[2 * k + 1] = pts[2 * i + 1]; k++;
    }
    if (k > 1) k--;     /* the last point is the first */
    if (k > MAXP) k = MAXP;
    memcpy(xy, h, sizeof(double) * 2 * k);
    return k;
}

/* the layer of a primitive: the frames' arrows over the body of the arm, so no joint hides
 * a frame; origins and labels over those */
static int layer(const prim2 *p)
{
    return p->style == S_BASE ? 0 : p->style >= S_X && p->style <= S_Z ? 2 : p->kind == P_TEXT ? 4 : p->frame >= 0 ? 3 : 1;
}

static int by_depth(const void *a, const void *b)
{
    const prim2 *p = a, *q = b;
    if (p->panel != q->panel) return p->panel - q->panel;
    if (layer(p) != layer(q)) return layer(p) - layer(q);
    if (p->depth != q->depth) return p->depth < q->depth ? -1 : 1;
    return (p > q) - (p < q);
}

static void project(dh_draw *d)
{
    d->n2 = 0;
    const double s = d->s;
    for (int pn = 0; pn < d->npanel; pn++) {
        double r[3], u[3], t[3];
        dh_view_axes(d->pview[pn], r, u, t);
        const double x0 = d->x0[pn], y0 = d->y0[pn];
        prim2 *tt = add2(d, P_TEXT, S_TITLE, INFINITY, pn);
        if (tt) { put2(tt, d->px[pn] + 8, d->py[pn] + 16); tt->text = d->npanel > 1 ? view_name[d->pview[pn]] : d->title; }
        if (d->npanel > 1 && pn == 0 && (tt = add2(d, P_TEXT, S_TITLE, INFINITY, pn))) {
            put2(tt, 8, d->h - 8);
            tt->text = d->title;
        }
        for (int i = 0; i < d->n3; i++) {
            const prim3 *p = &d->p3[i];
            double xy[2 * MAXP], dep = 0;
            for (int j = 0; j < p->n; j++) {
                const double *q = p->p + 3 * j;
                xy[2 * j] = x0 + s * (r[0] * q[0] + r[1] * q[1] + r[2] * q[2]);
                xy[2 * j + 1] = y0 - s * (u[0] * q[0] + u[1] * q[1] + u[2] * q[2]);
                dep += (t[0] * q[0] + t[1] * q[1] + t[2] * q[2]) / p->n;
            }
            prim2 *o;
            switch (p->kind) {
            case K3_CAP: {
                double f = p->normal[0] * t[0] + p->normal[1] * t[1] + p->normal[2] * t[2];
                if (f < 1e-6) break;    /* the far end, or seen edge on */
                dep += 1e-9 * d->len;
            }   /* fall through */
            case K3_HULL:
                if (p->kind == K3_HULL && p->style == S_BASE) dep = -INFINITY;
                if (!(o = add2(d, P_POLY, p->style, dep, pn))) break;
                o->n = hull(xy, p->n);
                memcpy(o->xy, xy, sizeof(double) * 2 * o->n);
                break;
            case K3_LINE:
                if (!(o = add2(d, P_LINE, p->style, dep, pn))) break;
                for (int j = 0; j < p->n; j++) put2(o, xy[2 * j], xy[2 * j + 1]);
                break;
            case K3_ARROW: {
                double dx = xy[2] - xy[0], dy = xy[3] - xy[1], l = hypot(dx, dy), full = 0.09 * d->len * s;
                if (l < 0.2 * full) {
                    /* seen end on: a ring with a dot (toward the viewer) or a cross (away) */
                    double e = (p->p[3] - p->p[0]) * t[0] + (p->p[4] - p->p[1]) * t[1] + (p->p[5] - p->p[2]) * t[2];
                    if ((o = add2(d, P_CIRCLE, p->style, dep, pn))) { put2(o, xy[0], xy[1]); o->xy[2] = 6; o->n = 1; o->kind = P_CIRCLE; o->frame = -2; }
                    if (e > 0) { if ((o = add2(d, P_CIRCLE, p->style, dep, pn))) { o->xy[0] = xy[0]; o->xy[1] = xy[1]; o->xy[2] = 2; o->n = 1; } }
                    else {
                        for (int sg = -1; sg <= 1; sg += 2)
                            if ((o = add2(d, P_LINE, p->style, dep, pn))) { put2(o, xy[0] - 4, xy[1] - 4 * sg); put2(o, xy[0] + 4, xy[1] + 4 * sg); }
                    }
                    break;
                }
                double ux = dx / l, uy = dy / l, hl = fmin(9, 0.4 * l), hw = 3.5;
                if ((o = add2(d, P_LINE, p->style, dep, pn))) { put2(o, xy[0], xy[1]); put2(o, xy[2] - ux * hl * 0.8, xy[3] - uy * hl * 0.8); }
                if ((o = add2(d, P_POLY, p->style, dep, pn))) {
                    put2(o, xy[2], xy[3]);
                    put2(o, xy[2] - ux * hl - uy * hw, xy[3] - uy * hl + ux * hw);
                    put2(o, xy[2] - ux * hl + uy * hw, xy[3] - uy * hl - ux * hw);
                }
                break;
            }
            case K3_DOT:
                /* origins over everything but labels, so none hides another's */
                if (!(o = add2(d, P_CIRCLE, p->style, 1e300, pn))) break;
                o->xy[0] = xy[0]; o->xy[1] = xy[1]; o->xy[2] = p->style == S_TOOL ? 4.5 : 3; o->n = 1;
                o->frame = p->frame;
                break;
            case K3_COM:
                /* the centre-of-mass sign: a white disc with two black quarters */
                if ((o = add2(d, P_CIRCLE, S_COM_W, dep, pn))) { o->xy[0] = xy[0]; o->xy[1] = xy[1]; o->xy[2] = 5; o->n = 1; }
                for (int qd = 0; qd < 2; qd++) {
                    if (!(o = add2(d, P_POLY, S_COM_B, dep, pn))) break;
                    put2(o, xy[0], xy[1]);
                    for (int j = 0; j <= 6; j++) {
                        double a = M_PI * qd + M_PI / 2 * j / 6;
                        put2(o, xy[0] + 5 * cos(a), xy[1] - 5 * sin(a));
                    }
                }
                break;
            case K3_LABEL:
                if (!(o = add2(d, P_TEXT, S_LABEL, INFINITY, pn))) break;
                /* the tool's name below its origin, the frame numbers above */
                put2(o, xy[0] + 6, xy[1] + (p[-1].style == S_TOOL ? 16 : -6));
                o->text = p->label;
                break;
            }
        }
    }
    qsort(d->p2, (size_t)d->n2, sizeof *d->p2, by_depth);
}

/* ---- writers ---- */

static int xml_text(dh_out *o, const char *s)
{
    for (; *s; s++) {
        int r = *s == '<' ? dh_out_text(o, "&lt;") : *s == '>' ? dh_out_text(o, "&gt;")
              : *s == '&' ? dh_out_text(o, "&amp;") : *s == '"' ? dh_out_text(o, "&quot;")
              : dh_out_printf(o, "%c", *s);
        if (r) return r;
    }
    return 0;
}

static int svg_prim(dh_out *o, const prim2 *p)
{
    const char *fill = style[p->style].fill, *stroke = style[p->style].stroke;
    double w = style[p->style].width;
    int r = 0;
    switch (p->kind) {
    case P_POLY: case P_LINE:
        r = dh_out_printf(o, "<%s points=\"", p->kind == P_POLY ? "polygon" : "polyline");
        for (int j = 0; j < p->n && !r; j++) r = dh_out_printf(o, "%s%.2f,%.2f", j ? " " : "", p->xy[2 * j], p->xy[2 * j + 1]);
        if (!r) r = dh_out_printf(o, "\" fill=\"%s\" stroke=\"%s\" stroke-width=\"%g\"%s/>\n", p->kind == P_LINE ? "none" : fill,
                                  stroke, w, p->kind == P_LINE ? " stroke-linecap=\"round\" stroke-linejoin=\"round\"" : "");
        return r;
    case P_CIRCLE:
        if (p->frame >= 0) {
            r = dh_out_printf(o, "<circle class=\"origin\" data-frame=\"%d\"", p->frame);
        } else r = dh_out_text(o, "<circle");
        /* a ring (an axis seen end on) has no fill */
        return r || dh_out_printf(o, " cx=\"%.2f\" cy=\"%.2f\" r=\"%g\" fill=\"%s\" stroke=\"%s\" stroke-width=\"%g\"/>\n",
                                  p->xy[0], p->xy[1], p->xy[2], p->frame == -2 ? "none" : fill, stroke, w ? w : 1);
    case P_TEXT:
        r = dh_out_printf(o, "<text x=\"%.2f\" y=\"%.2f\" fill=\"%s\">", p->xy[0], p->xy[1], fill);
        return r || xml_text(o, p->text) || dh_out_text(o, "</text>\n");
    }
    return 0;
}

int dh_draw_svg(dh_draw *d, dh_out *o, const char *title)
{
    snprintf(d->title, sizeof d->title, "%s", title);
    project(d);
    int r = dh_out_printf(o, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                          "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" "
                          "font-family=\"sans-serif\" font-size=\"12\">\n<title>", d->w, d->h, d->w, d->h);
    if (r || xml_text(o, title) || dh_out_text(o, "</title>\n")) return DH_OUT_NOMEM;
    if (dh_out_printf(o, "<rect width=\"%d\" height=\"%d\" fill=\"#ffffff\"/>\n", d->w, d->h)) return DH_OUT_NOMEM;
    int at = 0;
    for (int pn = 0; pn < d->npanel; pn++) {
        double rr[3], u[3], t[3];
        dh_view_axes(d->pview[pn], rr, u, t);
        if (dh_out_printf(o, "<g class=\"panel\" data-view=\"%s\" data-scale=\"%.17g\" data-x0=\"%.17g\" data-y0=\"%.17g\">\n",
                          view_name[d->pview[pn]], d->s, d->x0[pn], d->y0[pn]))
            return DH_OUT_NOMEM;
        if (d->npanel > 1 && dh_out_printf(o, "<rect x=\"%g\" y=\"%g\" width=\"%g\" height=\"%g\" fill=\"none\" stroke=\"#cccccc\"/>\n",
                                           d->px[pn] + 0.5, d->py[pn] + 0.5, d->pw - 1, d->ph - 1))
            return DH_OUT_NOMEM;
        for (; at < d->n2 && d->p2[at].panel == pn; at++)
            if (svg_prim(o, &d->p2[at])) return DH_OUT_NOMEM;
        if (dh_out_text(o, "</g>\n")) return DH_OUT_NOMEM;
    }
    return dh_out_text(o, "</svg>\n") ? DH_OUT_NOMEM : 0;
}

/* ---- the html page: the frames' primitives as data, a small script that draws them ---- */

static const char page_script[] =
"var D=JSON.parse(document.getElementById('data').textContent);\n"
"var cv=document.getElementById('c'),g=cv.getContext('2d'),sl=document.getElementById('slider');\n"
"var lab=document.getElementById('label'),st=document.getElementById('state'),bt=document.getElementById('play');\n"
"var S=D.styles,playing=false,last=0,acc=0;\n"
"function path(p){g.beginPath();g.moveTo(p[3],p[4]);for(var j=5;j+1<p.length;j+=2)g.lineTo(p[j],p[j+1]);}\n"
"function draw(k){var f=D.frames[k];g.fillStyle='#ffffff';g.fillRect(0,0,cv.width,cv.height);\n"
" for(var pn=0;pn<D.panels.length;pn++){var P=D.panels[pn];if(D.panels.length>1){g.strokeStyle='#cccccc';g.lineWidth=1;\n"
"  g.strokeRect(P.x+0.5,P.y+0.5,P.w-1,P.h-1);}}\n"
" var tool=[];\n"
" for(var i=0;i<f.p.length;i++){var p=f.p[i],s=S[p[1]];\n"
"  if(p[0]==0){path(p);g.closePath();if(s[0]!='none'){g.fillStyle=s[0];g.fill();}\n"
"   if(s[1]!='none'){g.strokeStyle=s[1];g.lineWidth=s[2];g.stroke();}}\n"
"  else if(p[0]==1){path(p);g.strokeStyle=s[1];g.lineWidth=s[2];g.lineCap='round';g.lineJoin='round';g.stroke();}\n"
"  else if(p[0]==2){g.beginPath();g.arc(p[3],p[4],p[5],0,2*Math.PI);if(p[2]!=-2){g.fillStyle=s[0];g.fill();}\n"
"   if(s[1]!='none'){g.strokeStyle=s[1];g.lineWidth=s[2]||1;g.stroke();}if(p[2]==D.tool)tool.push(p[3].toFixed(2)+' '+p[4].toFixed(2));}\n"
"  else{g.fillStyle=s[0];g.font='12px sans-serif';g.fillText(p[5],p[3],p[4]);}}\n"
" lab.textContent=(f.t===null?'record '+(k+1):'t = '+f.t)+' / '+D.frames.length+' records';\n"
" st.textContent='frame '+k+' tool '+tool.join(' ');}\n"
"sl.max=D.frames.length-1;sl.oninput=function(){draw(+sl.value);};\n"
"function dt(k){var a=D.frames[k],b=D.frames[k+1];return a.t!==null&&b&&b.t!==null&&b.t>a.t?b.t-a.t:1/30;}\n"
"function tick(){if(!playing)return;var ts=performance.now();if(last)acc+=(ts-last)/1000;last=ts;var k=+sl.value;\n"
" while(acc>=dt(k)&&k<D.frames.length-1){acc-=dt(k);k++;}if(k!=+sl.value){sl.value=k;draw(k);}\n"
" if(k>=D.frames.length-1){playing=false;bt.textContent='play';return;}setTimeout(tick,15);}\n"
"bt.onclick=function(){playing=!playing;bt.textContent=playing?'pause':'play';\n"
" if(playing){if(+sl.value>=D.frames.length-1)sl.value=0;last=0;acc=0;tick();}};\n"
"var m=/frame=(\\d+)/.exec(location.hash),k0=m?Math.min(+m[1],D.frames.length-1):0;\n"
"sl.value=k0;draw(k0);if(!m&&D.frames.length>1)bt.onclick();\n";

int dh_draw_html_begin(dh_draw *d, dh_out *o, const char *title)
{
    snprintf(d->title, sizeof d->title, "%s", title);
    if (dh_out_text(o, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>") || xml_text(o, title) ||
        dh_out_printf(o, "</title>\n<style>body{font:14px sans-serif;margin:8px}canvas{border:1px solid #ccc;display:block}"
                      "#bar{margin-top:6px}#slider{width:%dpx;vertical-align:middle}</style></head>\n<body>\n"
                      "<canvas id=\"c\" width=\"%d\" height=\"%d\"></canvas>\n"
                      "<div id=\"bar\"><button id=\"play\">play</button> <input id=\"slider\" type=\"range\" min=\"0\" max=\"0\" "
                      "value=\"0\" step=\"1\"> <span id=\"label\"></span></div>\n<output id=\"state\"></output>\n"
                      "<script type=\"application/json\" id=\"data\">{\"tool\":%d,\"styles\":[",
                      d->w > 200 ? d->w - 200 : d->w, d->w, d->h, d->nlink + 1))
        return DH_OUT_NOMEM;
    for (int i = 0; i < S_NSTYLE; i++)
        if (dh_out_printf(o, "%s[\"%s\",\"%s\",%g]", i ? "," : "", style[i].fill, style[i].stroke, style[i].width)) return DH_OUT_NOMEM;
    if (dh_out_text(o, "],\"panels\":[")) return DH_OUT_NOMEM;
    for (int pn = 0; pn < d->npanel; pn++)
        if (dh_out_printf(o, "%s{\"view\":\"%s\",\"x\":%g,\"y\":%g,\"w\":%g,\"h\":%g,\"scale\":%.17g,\"x0\":%.17g,\"y0\":%.17g}",
                          pn ? "," : "", view_name[d->pview[pn]], d->px[pn], d->py[pn], d->pw, d->ph, d->s, d->x0[pn], d->y0[pn]))
            return DH_OUT_NOMEM;
    return dh_out_text(o, "],\"frames\":[\n") ? DH_OUT_NOMEM : 0;
}

static int json_text(dh_out *o, const char *s)
{
    /* no "</" in the data block: the script element would end there */
    for (; *s; s++) {
        int r = *s == '"' || *s == '\\' ? dh_out_printf(o, "\\%c", *s) : *s == '<' ? dh_out_text(o, "\\u003c")
              : (unsigned char)*s < 0x20 ? dh_out_printf(o, "\\u%04x", (unsigned char)*s) : dh_out_printf(o, "%c", *s);
        if (r) return r;
    }
    return 0;
}

int dh_draw_html_frame(dh_draw *d, dh_out *o, double t, const char *label)
{
    snprintf(d->title, sizeof d->title, "%s", label);
    project(d);
    char tb[40] = "null";
    if (isfinite(t)) dhio_format(t, tb);
    int r = (d->nframe++ && dh_out_text(o, ",\n")) || dh_out_printf(o, "{\"t\":%s,\"p\":[", tb);
    for (int i = 0; i < d->n2 && !r; i++) {
        const prim2 *p = &d->p2[i];
        r = dh_out_printf(o, "%s[%d,%d,%d", i ? "," : "", p->kind, p->style, p->frame);
        if (p->kind == P_CIRCLE) r = r || dh_out_printf(o, ",%.2f,%.2f,%g", p->xy[0], p->xy[1], p->xy[2]);
        else for (int j = 0; j < p->n && !r; j++) r = dh_out_printf(o, ",%.2f,%.2f", p->xy[2 * j], p->xy[2 * j + 1]);
        if (!r && p->kind == P_TEXT) r = dh_out_text(o, ",\"") || json_text(o, p->text) || dh_out_text(o, "\"");
        if (!r) r = dh_out_text(o, "]");
    }
    return r || dh_out_text(o, "]}") ? DH_OUT_NOMEM : 0;
}

int dh_draw_html_end(dh_draw *d, dh_out *o)
{
    (void)d;
    if (dh_out_text(o, "]}</script>\n<script>\n") || dh_out_text(o, page_script) || dh_out_text(o, "</script>\n</body></html>\n"))
        return DH_OUT_NOMEM;
    return 0;
}
