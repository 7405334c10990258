/* urdf_out.c - the URDF writer: the tree of urdf_out.h, names escaped, numbers in the
 * shortest form that reads back to the same double. */
#include "urdf_out.h"
#include "kin.h"
#include "numio.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void dhu_rpy(const double R[9], double rpy[3])
{
    /* yaw from the first column, pitch from it, then roll from what is left: exact near
     * the gimbal lock too, where yaw is free and any choice leaves a pure Rx */
    double y = atan2(R[3], R[0]);
    if (fabs(R[3]) < 1e-300 && fabs(R[0]) < 1e-300) y = 0;
    double cy = cos(y), sy = sin(y);
    double p = atan2(-R[6], cy * R[0] + sy * R[3]);
    double cp = cos(p), sp = sin(p);
    /* M = Ry(p)^T Rz(y)^T R: its (1,1) and (2,1) entries */
    double m11 = -sy * R[1] + cy * R[4];
    double r2 = cy * R[1] + sy * R[4];          /* row 0 of Rz^T R, column 1 */
    double m21 = sp * r2 + cp * R[7];
    rpy[0] = atan2(m21, m11);
    rpy[1] = p;
    rpy[2] = y;
}

static int text(dh_out *o, const char *s) { return dh_out_text(o, s); }

/* s with & < > " ' as entities */
static int xml_name(dh_out *o, const char *s)
{
    int r = 0;
    for (; *s && !r; s++) {
        switch (*s) {
        case '&': r = text(o, "&amp;"); break;
        case '<': r = text(o, "&lt;"); break;
        case '>': r = text(o, "&gt;"); break;
        case '"': r = text(o, "&quot;"); break;
        case '\'': r = text(o, "&apos;"); break;
        default: r = dh_out_printf(o, "%c", *s);
        }
    }
    return r;
}

/* " k=\"x y z\"" */
static int vec_attr(dh_out *o, const char *k, const double *v, int n)
{
    char b[40];
    int r = dh_out_printf(o, " %s=\"", k);
    for (int i = 0; i < n && !r; i++) { dhio_format(v[i] == 0 ? 0 : v[i], b); r = dh_out_printf(o, "%s%s", i ? " " : "", b); }
    return r || text(o, "\"");
}

static int num_attr(dh_out *o, const char *k, double x)
{
    char b[40];
    dhio_format(x == 0 ? 0 : x, b);
    return dh_out_printf(o, " %s=\"%s\"", k, b);
}

static int origin(dh_out *o, const dh_frame *f)
{
    double rpy[3];
    dhu_rpy(f->R, rpy);
    return text(o, "    <origin") || vec_attr(o, "xyz", f->p, 3) || vec_attr(o, "rpy", rpy, 3) || text(o, "/>\n");
}

/* the constant parts around the joint: A = P M(v) S */
static void link_parts(const dh_model *m, int j, dh_frame *P, dh_frame *S)
{
    dhu_frame_identity(P);
    dhu_frame_identity(S);
    dhu_dh(m->convention, m->link_a[j], m->link_alpha[j], m->link_d0[j], m->link_theta0[j],
           m->convention == DH_STANDARD ? S : P);
}

static int link_name(dh_out *o, int j) { return dh_out_printf(o, "link%d", j + 1); }

/* the URDF link of DH link j (j = -1: link0), with its body re-expressed */
static int write_link(dh_out *o, const dh_model *m, int j)
{
    int r = text(o, "  <link name=\"") || link_name(o, j) || text(o, "\"");
    if (j < 0 || !m->has_body[j]) return r || text(o, "/>\n");
    dh_frame P, S;
    link_parts(m, j, &P, &S);
    const double *c = m->com + 3 * j, *I = m->inertia + 9 * j;
    double cc[3], RI[9], II[9];
    for (int a = 0; a < 3; a++) cc[a] = S.R[3 * a] * c[0] + S.R[3 * a + 1] * c[1] + S.R[3 * a + 2] * c[2] + S.p[a];
    /* R I R^T: the tensor about the com in the URDF frame's axes */
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            double s = 0;
            for (int k = 0; k < 3; k++) s += S.R[3 * a + k] * I[3 * k + b];
            RI[3 * a + b] = s;
        }
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            double s = 0;
            for (int k = 0; k < 3; k++) s += RI[3 * a + k] * S.R[3 * b + k];
            II[3 * a + b] = s;
        }
    double zero[3] = { 0, 0, 0 };
    r = r || text(o, ">\n    <inertial>\n      <origin") || vec_attr(o, "xyz", cc, 3) || vec_attr(o, "rpy", zero, 3);
    r = r || text(o, "/>\n      <mass") || num_attr(o, "value", m->mass[j]) || text(o, "/>\n      <inertia");
    r = r || num_attr(o, "ixx", II[0]) || num_attr(o, "ixy", II[1]) || num_attr(o, "ixz", II[2]);
    r = r || num_attr(o, "iyy", II[4]) || num_attr(o, "iyz", II[5]) || num_attr(o, "izz", II[8]);
    return r || text(o, "/>\n    </inertial>\n  </link>\n");
}

/* an unlimited prismatic joint still needs a <limit> in URDF: this wide range */
#define WIDE 1e6

static int limit(dh_out *o, double lo, double hi)
{
    return text(o, "    <limit") || num_attr(o, "lower", lo) || num_attr(o, "upper", hi) ||
           text(o, " effort=\"0\" velocity=\"0\"/>\n");
}

/* what drives link j: -1 fixed, else its one coordinate and factor; 0, or 1 when several */
static int drive_of(const dh_model *m, int j, int *q, double *c)
{
    int n = m->term_first[j + 1] - m->term_first[j];
    *q = -1;
    *c = 0;
    if (n == 0) return 0;
    if (n > 1) return 1;
    *q = m->term_q[m->term_first[j]];
    *c = m->term_coef[m->term_first[j]];
    return 0;
}

static int add_drop(dh_urdf_report *r, const char *line)
{
    size_t n = r->dropped ? strlen(r->dropped) : 0, k = strlen(line);
    char *p = realloc(r->dropped, n + k + 2);
    if (!p) return -1;
    memcpy(p + n, line, k);
    p[n + k] = '\n';
    p[n + k + 1] = 0;
    r->dropped = p;
    return 0;
}

int dh_urdf_write(const dh_model *m, int tree, dh_out *o, dh_urdf_report *rep)
{
    int L = m->nlink, nq = m->nq;
    memset(rep, 0, sizeof *rep);
    rep->link = -1;
    int *primary = malloc(sizeof *primary * (size_t)(nq + 1));
    if (!primary) return DH_URDF_NOMEM;
    for (int q = 0; q < nq; q++) primary[q] = -1;
    /* which link is each coordinate's joint; what cannot be said */
    for (int j = 0; j < L; j++) {
        int q;
        double c;
        if (drive_of(m, j, &q, &c)) {
            if (!tree) {
                rep->link = j;
                snprintf(rep->msg, sizeof rep->msg, "link %d couples several coordinates, which URDF cannot express "
                         "(a joint follows one other joint only); --tree writes it as an independent joint", j + 1);
                free(primary);
                return DH_URDF_REFUSED;
            }
            char b[128];
            snprintf(b, sizeof b, "link %d: the coupling of several coordinates, written as the independent joint 'j%d'", j + 1, j + 1);
            if (add_drop(rep, b)) { free(primary); return DH_URDF_NOMEM; }
            continue;
        }
        /* qK's joint: the first link it moves by q or -q */
        if (q >= 0 && primary[q] < 0 && fabs(c) == 1) primary[q] = j;
    }
    for (int j = 0; j < L; j++) {
        int q;
        double c;
        if (drive_of(m, j, &q, &c) || q < 0 || primary[q] >= 0) continue;
        rep->link = j;
        snprintf(rep->msg, sizeof rep->msg, "link %d moves by %g q%d, and no link moves by q%d or -q%d: "
                 "URDF's joint of q%d would not be q%d itself", j + 1, c, q + 1, q + 1, q + 1, q + 1, q + 1);
        free(primary);
        return DH_URDF_REFUSED;
    }
    for (int q = 0; q < nq; q++)
        if (primary[q] < 0) {
            char b[128];
            snprintf(b, sizeof b, "q%d: no link follows it alone, so it has no joint", q + 1);
            if (add_drop(rep, b)) { free(primary); return DH_URDF_NOMEM; }
        }

    /* names the tool may not take */
    char tool[DH_NAME_MAX + 8];
    snprintf(tool, sizeof tool, "%s", m->tool_name);
    int clash = !strcmp(tool, "world") || (!strncmp(tool, "link", 4) && tool[4] && strspn(tool + 4, "0123456789") == strlen(tool + 4));
    if (clash) snprintf(tool, sizeof tool, "%s_tool", m->tool_name);

    int r = text(o, "<?xml version=\"1.0\"?>\n<!-- written by dhsolve urdf from robot '") || xml_name(o, m->name);
    r = r || dh_out_printf(o, "' (%s DH): joint qK is coordinate qK;\n     gravity in frame 0: ",
                           m->convention == DH_STANDARD ? "standard" : "modified");
    for (int a = 0; a < 3 && !r; a++) { char b[40]; dhio_format(m->gravity[a], b); r = dh_out_printf(o, "%s%s", a ? " " : "", b); }
    r = r || text(o, " m/s^2");
    if (m->has_drive_data) r = r || text(o, "; drive data (motor inertia, friction) is not written");
    r = r || text(o, " -->\n<robot name=\"") || xml_name(o, m->name) || text(o, "\">\n  <link name=\"world\"/>\n");
    r = r || text(o, "  <joint name=\"base_joint\" type=\"fixed\">\n    <parent link=\"world\"/>\n    <child link=\"link0\"/>\n");
    r = r || origin(o, &m->base) || text(o, "  </joint>\n") || write_link(o, m, -1);
    for (int j = 0; j < L && !r; j++) {
        int q;
        double c;
        int coupled = drive_of(m, j, &q, &c);
        int prim = !coupled && q >= 0 && primary[q] == j;
        int first = j == m->chain_first[m->link_chain[j]];
        int rev = m->link_type[j] == DH_REVOLUTE;
        dh_frame P, S, Sp, Pp, X;
        link_parts(m, j, &P, &S);
        if (first) X = P;
        else { link_parts(m, j - 1, &Pp, &Sp); dhu_frame_mul(&Sp, &P, &X); }
        const char *type = m->link_type[j] == DH_FIXED ? "fixed" : !rev ? "prismatic" : "revolute";
        int lim = q >= 0 && m->has_limit[q] && !coupled;
        if (rev && !lim) type = "continuous";
        r = r || text(o, "  <joint name=\"");
        r = r || (prim ? dh_out_printf(o, "q%d", q + 1) : dh_out_printf(o, "j%d", j + 1));
        r = r || dh_out_printf(o, "\" type=\"%s\">\n    <parent link=\"", type);
        r = r || (first ? text(o, "link0") : link_name(o, j - 1)) || text(o, "\"/>\n    <child link=\"");
        r = r || link_name(o, j) || text(o, "\"/>\n") || origin(o, &X);
        if (m->link_type[j] != DH_FIXED) {
            double axis[3] = { 0, 0, prim ? c : 1 };
            r = r || text(o, "    <axis") || vec_attr(o, "xyz", axis, 3) || text(o, "/>\n");
            /* the joint's own value: q for qK's joint, c q for a mimic */
            double k = prim ? 1 : c;
            if (lim) {
                double lo = k * m->q_lo[q], hi = k * m->q_hi[q];
                r = r || limit(o, lo < hi ? lo : hi, lo < hi ? hi : lo);
            } else if (!rev) r = r || limit(o, -WIDE, WIDE);
            if (!prim && !coupled)
                r = r || dh_out_printf(o, "    <mimic joint=\"q%d\"", q + 1) || num_attr(o, "multiplier", c) ||
                    text(o, " offset=\"0\"/>\n");
        }
        r = r || text(o, "  </joint>\n") || write_link(o, m, j);
    }
    int last = m->chain_first[m->tool_chain + 1] - 1;
    dh_frame P, S, X;
    link_parts(m, last, &P, &S);
    dhu_frame_mul(&S, &m->tool, &X);
    r = r || text(o, "  <joint name=\"tool_joint\" type=\"fixed\">\n    <parent link=\"") || link_name(o, last);
    r = r || text(o, "\"/>\n    <child link=\"") || xml_name(o, tool) || text(o, "\"/>\n") || origin(o, &X);
    r = r || text(o, "  </joint>\n  <link name=\"") || xml_name(o, tool) || text(o, "\"/>\n</robot>\n");
    free(primary);
    return r ? DH_URDF_NOMEM : DH_URDF_OK;
}
