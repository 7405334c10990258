/* verbs_info.c - info: the model as compiled, in the four formats, one record through
 * out.c.  pretty and plain: the text tables; json: one object; csv: the DH table, one row
 * a link, in SI units. */
#include "cli.h"
#include "numio.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *type_name[3] = { "fixed", "revolute", "prismatic" };

/* spaces until the field that began at start is width wide */
static int pad(dh_out *o, size_t start, size_t width)
{
    while (o->len - start < width)
        if (dh_out_text(o, " ")) return -1;
    return 0;
}

static int num_text(dh_out *o, double x)
{
    char b[40];
    dhio_format(x, b);
    return dh_out_text(o, b);
}

/* the joint expression of a link as the file would write it, constants in file units
 * (unit: 1, or rad per degree); any length */
static int link_expr(dh_out *o, const dh_model *m, int i, double c0, double unit)
{
    char b[40];
    size_t start = o->len;
    for (int t = m->term_first[i]; t < m->term_first[i + 1]; t++) {
        double a = m->term_coef[t];
        int first = o->len == start;
        const char *sign = a < 0 ? (first ? "-" : " - ") : (first ? "" : " + ");
        if (fabs(a) == 1) { if (dh_out_printf(o, "%sq%d", sign, m->term_q[t] + 1)) return -1; }
        else {
            dhio_format(fabs(a), b);
            if (dh_out_printf(o, "%s%s*q%d", sign, b, m->term_q[t] + 1)) return -1;
        }
    }
    double c = c0 / unit;
    if (c != 0 || o->len == start) {
        dhio_format(fabs(c), b);
        if (o->len != start) return dh_out_printf(o, " %s %s", c < 0 ? "-" : "+", b);
        return dh_out_printf(o, "%s%s", c < 0 ? "-" : "", b);
    }
    return 0;
}

/* a d or theta column: the expression when the joint moves it, else the constant */
static int link_field(dh_out *o, const dh_model *m, int i, int moves, double c0, double unit, size_t width)
{
    size_t start = o->len;
    if (moves ? link_expr(o, m, i, c0, unit) : num_text(o, c0 / unit)) return -1;
    return pad(o, start, width);
}

static int info_text(dh_out *o, const dh_model *m)
{
    double u = m->angles_deg ? M_PI / 180 : 1;
    char b[64], task[24];
    int r = 0;
    r |= dh_out_printf(o, "robot       %s\n", m->name);
    r |= dh_out_printf(o, "convention  %s\n", m->convention == DH_STANDARD ? "standard" : "modified");
    r |= dh_out_printf(o, "angles      %s\n", m->angles_deg ? "deg" : "rad");
    r |= dh_out_printf(o, "coordinates %d\n", m->nq);
    r |= dh_out_printf(o, "links       %d\n", m->nlink);
    r |= dh_out_text(o, "gravity    ");
    for (int i = 0; i < 3; i++) { dhio_format(m->gravity[i], b); r |= dh_out_printf(o, " %s", b); }
    r |= dh_out_text(o, "\n");
    dh_task_name(m->task, task);
    r |= dh_out_printf(o, "task        %s\n", task);
    r |= dh_out_printf(o, "tool        %s (end of chain %s)\n", m->tool_name, m->chain_name[m->tool_chain]);
    r |= dh_out_printf(o, "dynamics    %s\n", m->has_dynamics ? (m->has_drive_data ? "bodies and drives" : "bodies") : "none");
    r |= dh_out_printf(o, "\n%-5s %-6s %-9s %-16s %-12s %-10s %-16s\n", "link", "chain", "type", "d", "a", "alpha", "theta");
    for (int i = 0; i < m->nlink && !r; i++) {
        char a[40], al[40];
        dhio_format(m->link_a[i], a);
        dhio_format(m->link_alpha[i] / u, al);
        r |= dh_out_printf(o, "%-5d %-6s %-9s ", i + 1, m->chain_name[m->link_chain[i]], type_name[m->link_type[i]]);
        if (m->link_hayati[i]) {    /* a Hayati link: beta in d's column */
            char bb[80];
            dhio_format(m->link_beta[i] / u, b);
            snprintf(bb, sizeof bb, "beta %s", b);
            r |= dh_out_printf(o, "%-16s", bb);
        } else
            r |= link_field(o, m, i, m->link_type[i] == DH_PRISMATIC, m->link_d0[i], 1, 16);
        r |= dh_out_printf(o, " %-12s %-10s ", a, al);
        r |= link_field(o, m, i, m->link_type[i] == DH_REVOLUTE, m->link_theta0[i], u, 16);
        r |= dh_out_text(o, "\n");
    }
    r |= dh_out_printf(o, "\n%-5s %-9s %-12s %-12s\n", "coord", "type", "lo", "hi");
    for (int q = 0; q < m->nq; q++) {
        double uq = m->q_revolute[q] ? u : 1;
        char lo[40] = "-", hi[40] = "-";
        if (m->has_limit[q]) { dhio_format(m->q_lo[q] / uq, lo); dhio_format(m->q_hi[q] / uq, hi); }
        r |= dh_out_printf(o, "q%-4d %-9s %-12s %-12s\n", q + 1, m->q_revolute[q] ? "revolute" : "prismatic", lo, hi);
    }
    if (m->nconfig) r |= dh_out_printf(o, "\nconfigurations (%s)\n", m->angles_deg ? "deg, m" : "rad, m");
    for (int c = 0; c < m->nconfig; c++) {
        r |= dh_out_printf(o, "  %-10s", m->config_name[c]);
        for (int q = 0; q < m->nq; q++) {
            dhio_format(m->config_q[c * m->nq + q] / (m->q_revolute[q] ? u : 1), b);
            r |= dh_out_printf(o, " %s", b);
        }
        r |= dh_out_text(o, "\n");
    }
    if (m->has_dynamics) {
        r |= dh_out_printf(o, "\n%-5s %-10s %-30s\n", "body", "mass", "com");
        for (int i = 0; i < m->nlink; i++) {
            if (!m->has_body[i]) continue;
            dhio_format(m->mass[i], b);
            r |= dh_out_printf(o, "%-5d %-10s", i + 1, b);
            for (int k = 0; k < 3; k++) { dhio_format(m->com[3 * i + k], b); r |= dh_out_printf(o, " %s", b); }
            r |= dh_out_text(o, "\n");
        }
    }
    const char *text[2] = { m->source, m->notes }, *head[2] = { "source", "notes" };
    for (int t = 0; t < 2; t++) {
        if (!text[t][0]) continue;
        r |= dh_out_printf(o, "\n%s\n  ", head[t]);
        /* continuation lines indented as the first */
        for (const char *p = text[t]; *p && !r; ) {
            const char *nl = strchr(p, '\n');
            size_t len = nl ? (size_t)(nl - p) + 1 : strlen(p);
            r |= dh_out_printf(o, "%.*s%s", (int)len, p, nl ? "  " : "");
            p += len;
        }
        r |= dh_out_text(o, "\n");
    }
    return r;
}

/* "," then a json number */
static int jnum(dh_out *o, const char *before, double x)
{
    return dh_out_text(o, before) || dh_out_number(o, x);
}

static int info_json(dh_out *o, const dh_model *m)
{
    char task[24];
    int r = 0;
    dh_task_name(m->task, task);
    r |= dh_out_text(o, "{\"robot\":") || dh_out_json_string(o, m->name);
    r |= dh_out_printf(o, ",\"convention\":\"%s\",\"n\":%d,\"links\":[", m->convention == DH_STANDARD ? "standard" : "modified", m->nq);
    for (int i = 0; i < m->nlink && !r; i++) {
        r |= dh_out_text(o, i ? ",{\"chain\":" : "{\"chain\":") || dh_out_json_string(o, m->chain_name[m->link_chain[i]]);
        r |= dh_out_printf(o, ",\"type\":\"%s\"", type_name[m->link_type[i]]);
        r |= jnum(o, ",\"d\":", m->link_d0[i]) || jnum(o, ",\"a\":", m->link_a[i]);
        r |= jnum(o, ",\"alpha\":", m->link_alpha[i]) || jnum(o, ",\"theta\":", m->link_theta0[i]);
        if (m->link_hayati[i]) r |= jnum(o, ",\"beta\":", m->link_beta[i]);
        r |= dh_out_text(o, ",\"coupling\":{");
        for (int t = m->term_first[i]; t < m->term_first[i + 1]; t++) {
            r |= dh_out_printf(o, "%s\"q%d\":", t > m->term_first[i] ? "," : "", m->term_q[t] + 1);
            r |= dh_out_number(o, m->term_coef[t]);
        }
        r |= dh_out_text(o, "}");
        if (m->has_body[i]) {
            r |= jnum(o, ",\"mass\":", m->mass[i]) || dh_out_text(o, ",\"com\":[");
            for (int k = 0; k < 3; k++) r |= jnum(o, k ? "," : "", m->com[3 * i + k]);
            r |= dh_out_text(o, "]");
        }
        r |= dh_out_text(o, "}");
    }
    r |= dh_out_text(o, "],\"chains\":[");
    for (int c = 0; c < m->nchain; c++) {
        r |= dh_out_text(o, c ? ",{\"name\":" : "{\"name\":") || dh_out_json_string(o, m->chain_name[c]);
        r |= dh_out_printf(o, ",\"first\":%d,\"last\":%d}", m->chain_first[c] + 1, m->chain_first[c + 1]);
    }
    r |= dh_out_text(o, "],\"tool\":") || dh_out_json_string(o, m->tool_name);
    r |= dh_out_printf(o, ",\"task\":\"%s\",\"gravity\":[", task);
    for (int k = 0; k < 3; k++) r |= jnum(o, k ? "," : "", m->gravity[k]);
    r |= dh_out_text(o, "],\"limits\":[");
    for (int q = 0; q < m->nq; q++) {
        if (q) r |= dh_out_text(o, ",");
        if (!m->has_limit[q]) { r |= dh_out_text(o, "null"); continue; }
        r |= jnum(o, "[", m->q_lo[q]) || jnum(o, ",", m->q_hi[q]) || dh_out_text(o, "]");
    }
    r |= dh_out_text(o, "],\"configs\":{");
    for (int c = 0; c < m->nconfig && !r; c++) {
        if (c) r |= dh_out_text(o, ",");
        r |= dh_out_json_string(o, m->config_name[c]) || dh_out_text(o, ":[");
        for (int q = 0; q < m->nq; q++) r |= jnum(o, q ? "," : "", m->config_q[c * m->nq + q]);
        r |= dh_out_text(o, "]");
    }
    r |= dh_out_printf(o, "},\"dynamics\":%s,\"drives\":%s,\"source\":", m->has_dynamics ? "true" : "false",
                       m->has_drive_data ? "true" : "false");
    r |= dh_out_json_string(o, m->source) || dh_out_text(o, ",\"notes\":") || dh_out_json_string(o, m->notes);
    r |= dh_out_text(o, "}\n");
    return r;
}

/* csv: link,chain,type,d,a,alpha,theta,joint,mass,com_x,com_y,com_z: d and theta the
 * constant parts (m, rad), joint the expression of the joint variable (empty for a fixed
 * link), the body's columns empty without one */
static int info_csv(dh_out *o, const dh_model *m)
{
    int r = dh_out_text(o, "link,chain,type,d,a,alpha,theta,joint,mass,com_x,com_y,com_z\n");
    for (int i = 0; i < m->nlink && !r; i++) {
        r |= dh_out_printf(o, "%d,%s,%s", i + 1, m->chain_name[m->link_chain[i]], type_name[m->link_type[i]]);
        r |= jnum(o, ",", m->link_d0[i]) || jnum(o, ",", m->link_a[i]);
        r |= jnum(o, ",", m->link_alpha[i]) || jnum(o, ",", m->link_theta0[i]) || dh_out_text(o, ",");
        if (m->link_type[i] != DH_FIXED) r |= link_expr(o, m, i, 0, 1);
        if (m->has_body[i]) {
            r |= jnum(o, ",", m->mass[i]);
            for (int k = 0; k < 3; k++) r |= jnum(o, ",", m->com[3 * i + k]);
        } else r |= dh_out_text(o, ",,,,");
        r |= dh_out_text(o, "\n");
    }
    return r;
}

static int run_info(ctx *c)
{
    dh_out *o = c->out;
    int r = o->format == DH_JSON ? info_json(o, c->m) : o->format == DH_CSV ? info_csv(o, c->m) : info_text(o, c->m);
    if (r) {
        dh_out_drop_record(o);
        snprintf(c->err, sizeof c->err, "out of memory");
        return EXIT_SYSTEM;
    }
    r = dh_out_end_record(o);
    if (r == DH_OUT_NOMEM) { snprintf(c->err, sizeof c->err, "out of memory"); return EXIT_SYSTEM; }
    return 0;
}

const verb verb_info = { .name = "info", .run = run_info, .warnings = 1,
    .summary = "the model as compiled: DH table, joints, chains, limits, configurations" };
