/* main.c - the command line: options, verbs, the streaming loop.  the only file that
 * prints diagnostics or exits. */
#include "kin.h"
#include "lcmio.h"
#include "model.h"
#include "numio.h"
#include "out.h"
#include "rank.h"
#include "records.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef DHSOLVE_VERSION
#define DHSOLVE_VERSION "0.1.0"
#endif
#ifndef DHSOLVE_ROBOTDIR
#define DHSOLVE_ROBOTDIR "/usr/local/share/dhsolve/robots"
#endif

#include "cli.h"

static const char *prog = "dhsolve";

static void die(int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", prog);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(status);
}

static void usage_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", prog);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\nTry '%s --help' for more information.\n", prog);
    va_end(ap);
    exit(EXIT_USAGE);
}

static const verb *const verbs[] = {
    &verb_info, &verb_fk, &verb_jac, &verb_rank,
    &verb_ik, &verb_scan,
    &verb_dyn, &verb_id, &verb_fd, &verb_sim,
    &verb_serve,
};

static const verb *find_verb(const char *name)
{
    for (size_t i = 0; i < sizeof verbs / sizeof verbs[0]; i++)
        if (strcmp(verbs[i]->name, name) == 0) return verbs[i];
    return NULL;
}

/* ---- info ---- */

static void fmt_num(double x, char *b) { dhio_format(x, b); }

/* the joint expression of a link as the file would write it, constants in file units */
static void link_expr(const dh_model *m, int i, double c0, double unit, char *out, size_t size)
{
    size_t n = 0;
    out[0] = 0;
    for (int t = m->term_first[i]; t < m->term_first[i + 1]; t++) {
        double a = m->term_coef[t];
        char b[40];
        const char *sign = a < 0 ? (n ? " - " : "-") : (n ? " + " : "");
        double aa = fabs(a);
        if (aa == 1) snprintf(out + n, size - n, "%sq%d", sign, m->term_q[t] + 1);
        else { fmt_num(aa, b); snprintf(out + n, size - n, "%s%s*q%d", sign, b, m->term_q[t] + 1); }
        n = strlen(out);
    }
    double c = c0 / unit;
    if (c != 0 || n == 0) {
        char b[40];
        fmt_num(fabs(c), b);
        if (n) snprintf(out + n, size - n, " %s %s", c < 0 ? "-" : "+", b);
        else snprintf(out + n, size - n, "%s%s", c < 0 ? "-" : "", b);
    }
}

static void print_info_text(const dh_model *m, FILE *f)
{
    static const char *type_name[3] = { "fixed", "revolute", "prismatic" };
    double u = m->angles_deg ? M_PI / 180 : 1;
    char b[64], task[24];
    fprintf(f, "robot       %s\n", m->name);
    fprintf(f, "convention  %s\n", m->convention == DH_STANDARD ? "standard" : "modified");
    fprintf(f, "angles      %s\n", m->angles_deg ? "deg" : "rad");
    fprintf(f, "coordinates %d\n", m->nq);
    fprintf(f, "links       %d\n", m->nlink);
    fprintf(f, "gravity    ");
    for (int i = 0; i < 3; i++) { fmt_num(m->gravity[i], b); fprintf(f, " %s", b); }
    fputc('\n', f);
    dh_task_name(m->task, task);
    fprintf(f, "task        %s\n", task);
    fprintf(f, "tool        %s (end of chain %s)\n", m->tool_name, m->chain_name[m->tool_chain]);
    fprintf(f, "dynamics    %s\n", m->has_dynamics ? (m->has_drive_data ? "bodies and drives" : "bodies") : "none");
    fprintf(f, "\n%-5s %-6s %-9s %-16s %-12s %-10s %-16s\n", "link", "chain", "type", "d", "a", "alpha", "theta");
    for (int i = 0; i < m->nlink; i++) {
        char d[512], th[512], a[40], al[40];   /* 8 terms of up to 40 chars and a constant */
        link_expr(m, i, m->link_d0[i], 1, d, sizeof d);
        link_expr(m, i, m->link_theta0[i], u, th, sizeof th);
        if (m->link_type[i] != DH_PRISMATIC) { fmt_num(m->link_d0[i], d); }
        if (m->link_type[i] != DH_REVOLUTE) { fmt_num(m->link_theta0[i] / u, th); }
        fmt_num(m->link_a[i], a);
        fmt_num(m->link_alpha[i] / u, al);
        fprintf(f, "%-5d %-6s %-9s %-16s %-12s %-10s %-16s\n", i + 1, m->chain_name[m->link_chain[i]],
                type_name[m->link_type[i]], d, a, al, th);
    }
    fprintf(f, "\n%-5s %-9s %-12s %-12s\n", "coord", "type", "lo", "hi");
    for (int q = 0; q < m->nq; q++) {
        double uq = m->q_revolute[q] ? u : 1;
        char lo[40] = "-", hi[40] = "-";
        if (m->has_limit[q]) { fmt_num(m->q_lo[q] / uq, lo); fmt_num(m->q_hi[q] / uq, hi); }
        fprintf(f, "q%-4d %-9s %-12s %-12s\n", q + 1, m->q_revolute[q] ? "revolute" : "prismatic", lo, hi);
    }
    if (m->nconfig) fprintf(f, "\nconfigurations (%s)\n", m->angles_deg ? "deg, m" : "rad, m");
    for (int c = 0; c < m->nconfig; c++) {
        fprintf(f, "  %-10s", m->config_name[c]);
        for (int q = 0; q < m->nq; q++) {
            fmt_num(m->config_q[c * m->nq + q] / (m->q_revolute[q] ? u : 1), b);
            fprintf(f, " %s", b);
        }
        fputc('\n', f);
    }
    if (m->has_dynamics) {
        fprintf(f, "\n%-5s %-10s %-30s\n", "body", "mass", "com");
        for (int i = 0; i < m->nlink; i++) {
            if (!m->has_body[i]) continue;
            fmt_num(m->mass[i], b);
            fprintf(f, "%-5d %-10s", i + 1, b);
            for (int k = 0; k < 3; k++) { fmt_num(m->com[3 * i + k], b); fprintf(f, " %s", b); }
            fputc('\n', f);
        }
    }
    const char *text[2] = { m->source, m->notes }, *head[2] = { "source", "notes" };
    for (int t = 0; t < 2; t++) {
        if (!text[t][0]) continue;
        fprintf(f, "\n%s\n  ", head[t]);
        for (const char *p = text[t]; *p; p++) {
            fputc(*p, f);
            if (*p == '\n') fputs("  ", f);
        }
        fputc('\n', f);
    }
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
        else if (c == '\n') fputs("\\n", f);
        else if (c < 0x20) fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

static void json_num(FILE *f, double x)
{
    char b[40];
    if (!isfinite(x)) { fputs("null", f); return; }
    fmt_num(x, b);
    fputs(b, f);
}

static void print_info_json(const dh_model *m, FILE *f)
{
    static const char *type_name[3] = { "fixed", "revolute", "prismatic" };
    char task[24];
    dh_task_name(m->task, task);
    fputs("{\"robot\":", f); json_str(f, m->name);
    fprintf(f, ",\"convention\":\"%s\",\"n\":%d,\"links\":[", m->convention == DH_STANDARD ? "standard" : "modified", m->nq);
    for (int i = 0; i < m->nlink; i++) {
        fprintf(f, "%s{\"chain\":", i ? "," : "");
        json_str(f, m->chain_name[m->link_chain[i]]);
        fprintf(f, ",\"type\":\"%s\",\"d\":", type_name[m->link_type[i]]);
        json_num(f, m->link_d0[i]);
        fputs(",\"a\":", f); json_num(f, m->link_a[i]);
        fputs(",\"alpha\":", f); json_num(f, m->link_alpha[i]);
        fputs(",\"theta\":", f); json_num(f, m->link_theta0[i]);
        fputs(",\"coupling\":{", f);
        for (int t = m->term_first[i]; t < m->term_first[i + 1]; t++) {
            fprintf(f, "%s\"q%d\":", t > m->term_first[i] ? "," : "", m->term_q[t] + 1);
            json_num(f, m->term_coef[t]);
        }
        fputs("}", f);
        if (m->has_body[i]) {
            fputs(",\"mass\":", f); json_num(f, m->mass[i]);
            fputs(",\"com\":[", f);
            for (int k = 0; k < 3; k++) { if (k) fputc(',', f); json_num(f, m->com[3 * i + k]); }
            fputs("]", f);
        }
        fputs("}", f);
    }
    fputs("],\"chains\":[", f);
    for (int c = 0; c < m->nchain; c++) {
        fprintf(f, "%s{\"name\":", c ? "," : "");
        json_str(f, m->chain_name[c]);
        fprintf(f, ",\"first\":%d,\"last\":%d}", m->chain_first[c] + 1, m->chain_first[c + 1]);
    }
    fputs("],\"tool\":", f); json_str(f, m->tool_name);
    fprintf(f, ",\"task\":\"%s\",\"gravity\":[", task);
    for (int k = 0; k < 3; k++) { if (k) fputc(',', f); json_num(f, m->gravity[k]); }
    fputs("],\"limits\":[", f);
    for (int q = 0; q < m->nq; q++) {
        if (q) fputc(',', f);
        if (!m->has_limit[q]) { fputs("null", f); continue; }
        fputc('[', f); json_num(f, m->q_lo[q]); fputc(',', f); json_num(f, m->q_hi[q]); fputc(']', f);
    }
    fputs("],\"configs\":{", f);
    for (int c = 0; c < m->nconfig; c++) {
        if (c) fputc(',', f);
        json_str(f, m->config_name[c]);
        fputs(":[", f);
        for (int q = 0; q < m->nq; q++) { if (q) fputc(',', f); json_num(f, m->config_q[c * m->nq + q]); }
        fputs("]", f);
    }
    fprintf(f, "},\"dynamics\":%s,\"drives\":%s,\"source\":", m->has_dynamics ? "true" : "false",
            m->has_drive_data ? "true" : "false");
    json_str(f, m->source);
    fputs(",\"notes\":", f);
    json_str(f, m->notes);
    fputs("}\n", f);
}

/* ---- options ---- */

static void help(void)
{
    printf("usage: %s VERB ROBOT [VALUES...] [options]\n\n", prog);
    puts("Kinematics and dynamics of robot arms given by Denavit-Hartenberg tables.\n"
         "VALUES on the command line give one record; without them records are read\n"
         "from stdin, one a line. A value may be a named configuration of ROBOT.\n\nverbs:");
    for (size_t i = 0; i < sizeof verbs / sizeof verbs[0]; i++)
        printf("  %-6s %s\n", verbs[i]->name, verbs[i]->summary);
    puts("\noptions:\n"
         "  -f, --format FMT   pretty, plain, csv or json (pretty on a terminal, else plain)\n"
         "      --deg          revolute joint values (and rates) in degrees\n"
         "      --all          fk: every link frame, then the tool\n"
         "      --frame F      jac, rank: 'base' (default) or 'tool' axes\n"
         "      --tol X        rank: relative singular value tolerance (default 1e-10)\n"
         "      --task ROWS    rank: task rows, e.g. 'x,y' or 'x,y,z,rx,ry,rz'\n"
         "      --limits MODE  values outside the file's limits: warn (default), error, ignore\n"
         "      --christoffel  dyn: add the Christoffel symbols c[i][j][k]\n"
         "      --method M     id: 'newton-euler' (default, exact) or 'lagrange' (D qdd + C qd + g)\n"
         "      --rigid        dyn, id, fd, sim: leave out motor inertia and friction\n"
         "      --dt H         sim: RK4 step in s (default 0.001)\n"
         "      --time T       sim: duration in s (default 1), or --steps N\n"
         "      --every K      sim: print every K-th step (default 1)\n"
         "      --torque TAU   sim: torque held over the run ('1,0,...'), '-' one stdin record a step\n"
         "      --keep-going   report a bad record and go on (exit status 1 at the end)\n"
         "      --pose FORM    ik: the target as matrix (fk's 16 numbers, default), quat\n"
         "                     (x y z qw qx qy qz) or position (x y z)\n"
         "      --residual X   ik: success when the pose error is at most X (default 1e-10)\n"
         "      --iterations N ik: iterations per start (default 200)\n"
         "      --restarts N   ik: random starts after the seed and named configurations (50)\n"
         "      --seed N       ik, scan: random generator seed (default 1)\n"
         "      --grid N       scan: N points per coordinate (default: 1000 random samples)\n"
         "      --samples N    scan: N seeded random samples\n"
         "      --range qI=LO:HI  scan: range of coordinate I (default its limits)\n"
         "      --singular-only   scan: only the singular samples (rank < full at --tol)\n"
         "      --unbuffered   flush every record\n"
         "      --lcm[=URL]    publish every record on LCM as well (default $LCM_DEFAULT_URL)\n"
         "      --channel CH   LCM channel of the results (default DHSOLVE_<VERB>)\n"
         "      --rate HZ      publish at most HZ records a second\n"
         "      --quiet        with --lcm: nothing on stdout\n"
         "      --listen CH    serve: the joint-state channel (default DHSOLVE_STATE)\n"
         "      --count N      serve: stop after N requests\n"
         "  -h, --help         this help\n"
         "      --version      version\n\n"
         "exit status: 0 ok, 1 bad record, 2 usage or system error, 3 invalid robot file.\n"
         "See dhsolve(1) and dhsolve(5).");
}

static int looks_numeric(const char *s)
{
    return s[0] == '-' && (s[1] == '.' || (s[1] >= '0' && s[1] <= '9'));
}

/* a positive number (real, or whole when integer) for option name */
static double positive_opt(const char *name, const char *v, int integer)
{
    double x;
    int range = 0;
    size_t used = dhio_parse(v, v + strlen(v), &x, &range);
    if (!used || used != strlen(v) || range || !(x > 0) || (integer && (x != floor(x) || x > 1e15)))
        usage_error("%s needs a positive %s, not '%s'", name, integer ? "whole number" : "number", v);
    return x;
}

static const char *opt_value(int argc, char **argv, int *i, const char *name, const char *eq)
{
    if (eq) return eq + 1;
    if (*i + 1 >= argc) usage_error("option '%s' needs a value", name);
    return argv[++*i];
}

static void parse_options(int argc, char **argv, options *o)
{
    memset(o, 0, sizeof *o);
    o->format = -1;
    o->tol = DH_RANK_TOL;
    o->restarts = -1;
    o->seed = -1;
    o->values = calloc((size_t)argc, sizeof *o->values);
    o->ranges = calloc((size_t)argc, sizeof *o->ranges);
    if (!o->values || !o->ranges) die(EXIT_USAGE, "out of memory");
    int positional = 0, dashdash = 0;
    for (int i = 1; i < argc; i++) {
        char *a = argv[i];
        if (dashdash || a[0] != '-' || a[1] == 0 || looks_numeric(a)) {
            if (positional == 0) o->verb = a;
            else if (positional == 1) o->robot = a;
            else o->values[o->nvalues++] = a;
            positional++;
            continue;
        }
        if (strcmp(a, "--") == 0) { dashdash = 1; continue; }
        const char *eq = strchr(a, '=');
        size_t nl = eq ? (size_t)(eq - a) : strlen(a);
        char name[32];
        snprintf(name, sizeof name, "%.*s", (int)(nl < 31 ? nl : 31), a);
#define IS(s) (strcmp(name, s) == 0)
#define FLAG(s, field) else if (IS(s)) { if (eq) usage_error("option '%s' takes no value", s); o->field = 1; }
        if (IS("-h") || IS("--help")) { help(); exit(fflush(stdout) ? EXIT_USAGE : 0); }
        else if (IS("--version")) { printf("dhsolve %s\n", DHSOLVE_VERSION); exit(fflush(stdout) ? EXIT_USAGE : 0); }
        else if (IS("-f") || IS("--format")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            if (!strcmp(v, "pretty")) o->format = DH_PRETTY;
            else if (!strcmp(v, "plain")) o->format = DH_PLAIN;
            else if (!strcmp(v, "csv")) o->format = DH_CSV;
            else if (!strcmp(v, "json")) o->format = DH_JSON;
            else usage_error("unknown format '%s' (pretty, plain, csv, json)", v);
        }
        FLAG("--deg", deg)
        FLAG("--all", all)
        FLAG("--christoffel", christoffel)
        else if (IS("--method")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            if (!strcmp(v, "lagrange")) o->lagrange = 1;
            else if (!strcmp(v, "newton-euler")) o->lagrange = 0;
            else usage_error("--method must be 'newton-euler' or 'lagrange', not '%s'", v);
        }
        FLAG("--rigid", rigid)
        FLAG("--unbuffered", unbuffered)
        FLAG("--keep-going", keep_going)
        FLAG("--singular-only", singular_only)
        else if (IS("--pose")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            if (!strcmp(v, "matrix")) o->pose = POSE_MATRIX;
            else if (!strcmp(v, "quat")) o->pose = POSE_QUAT;
            else if (!strcmp(v, "position")) o->pose = POSE_POSITION;
            else usage_error("--pose must be matrix, quat or position, not '%s'", v);
        }
        else if (IS("--residual")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            int range = 0;
            size_t used = dhio_parse(v, v + strlen(v), &o->residual, &range);
            if (!used || used != strlen(v) || range || !(o->residual > 0) || !isfinite(o->residual))
                usage_error("--residual needs a positive number, not '%s'", v);
        }
        else if (IS("--iterations") || IS("--restarts") || IS("--seed") || IS("--grid") || IS("--samples")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            char *end;
            errno = 0;
            long long x = strtoll(v, &end, 10);
            int zero_ok = IS("--restarts") || IS("--seed");
            if (end == v || *end || errno || x < (zero_ok ? 0 : 1) || (!IS("--seed") && x > 1000000000))
                usage_error("%s needs a whole number %s, not '%s'", name, zero_ok ? ">= 0" : ">= 1", v);
            if (IS("--iterations")) o->iterations = (int)x;
            else if (IS("--restarts")) o->restarts = (int)x;
            else if (IS("--seed")) o->seed = x;
            else if (IS("--grid")) o->grid = (long)x;
            else o->samples = (long)x;
        }
        else if (IS("--range")) o->ranges[o->nranges++] = (char *)opt_value(argc, argv, &i, name, eq);
        else if (IS("--frame")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            if (!strcmp(v, "tool")) o->tool_axes = 1;
            else if (!strcmp(v, "base")) o->tool_axes = 0;
            else usage_error("--frame must be 'base' or 'tool', not '%s'", v);
        }
        else if (IS("--tol")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            int range = 0;
            size_t used = dhio_parse(v, v + strlen(v), &o->tol, &range);
            if (!used || used != strlen(v) || range || !(o->tol > 0) || o->tol >= 1)
                usage_error("--tol needs a number in (0, 1), not '%s'", v);
        }
        else if (IS("--task")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            o->task = dh_task_parse(v);
            if (o->task < 0) usage_error("bad --task '%s' (rows x y z rx ry rz, e.g. 'x,y')", v);
        }
        else if (IS("--limits")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            if (!strcmp(v, "warn")) o->limits = LIMITS_WARN;
            else if (!strcmp(v, "error")) o->limits = LIMITS_ERROR;
            else if (!strcmp(v, "ignore")) o->limits = LIMITS_IGNORE;
            else usage_error("--limits must be warn, error or ignore, not '%s'", v);
        }
        else if (IS("--dt")) o->dt = positive_opt(name, opt_value(argc, argv, &i, name, eq), 0);
        else if (IS("--time")) o->time = positive_opt(name, opt_value(argc, argv, &i, name, eq), 0);
        else if (IS("--steps")) o->steps = (long)positive_opt(name, opt_value(argc, argv, &i, name, eq), 1);
        else if (IS("--every")) o->every = (long)positive_opt(name, opt_value(argc, argv, &i, name, eq), 1);
        else if (IS("--torque")) o->torque = opt_value(argc, argv, &i, name, eq);
        else if (IS("--lcm")) {
            o->lcm = 1;
            if (eq) o->lcm_url = eq + 1;
            else if (i + 1 < argc && strstr(argv[i + 1], "://")) o->lcm_url = argv[++i];
        }
        FLAG("--quiet", quiet)
        else if (IS("--channel") || IS("--listen")) {
            const char *v = opt_value(argc, argv, &i, name, eq);
            if (!v[0]) usage_error("%s needs a channel name", name);
            *(IS("--channel") ? &o->channel : &o->listen) = v;
        }
        else if (IS("--rate")) o->rate = positive_opt(name, opt_value(argc, argv, &i, name, eq), 0);
        else if (IS("--count")) o->count = (long)positive_opt(name, opt_value(argc, argv, &i, name, eq), 1);
        else usage_error("unknown option '%s'", a);
#undef FLAG
#undef IS
    }
}

/* options that make no sense for the verb are errors, not silently ignored */
static void check_options(const options *o, const verb *v)
{
    const char *n = v->name;
    int kin = !strcmp(n, "jac") || !strcmp(n, "rank");
    if (o->all && strcmp(n, "fk")) usage_error("--all applies to fk only");
    if (o->tool_axes && !kin) usage_error("--frame applies to jac and rank only");
    int ik = !strcmp(n, "ik"), scan = !strcmp(n, "scan");
    if ((o->task || o->tol != DH_RANK_TOL) && strcmp(n, "rank") && !ik && !scan) usage_error("--task and --tol apply to rank only");
    if (o->tol != DH_RANK_TOL && ik) usage_error("--tol applies to rank and scan; ik's tolerance is --residual");
    if ((o->pose || o->residual || o->iterations || o->restarts >= 0) && !ik)
        usage_error("--pose, --residual, --iterations and --restarts apply to ik only");
    if (o->seed >= 0 && !ik && !scan) usage_error("--seed applies to ik and scan only");
    if ((o->grid || o->samples || o->nranges || o->singular_only) && !scan)
        usage_error("--grid, --samples, --range and --singular-only apply to scan only");
    if (o->grid && o->samples) usage_error("scan: --grid and --samples exclude each other");
    if (o->christoffel && strcmp(n, "dyn")) usage_error("--christoffel applies to dyn only");
    if (o->lagrange && strcmp(n, "id")) usage_error("--method applies to id only");
    int dyn = !strcmp(n, "dyn") || !strcmp(n, "id") || !strcmp(n, "fd") || !strcmp(n, "sim");
    if (o->rigid && !dyn) usage_error("--rigid applies to dyn, id, fd and sim only");
    if ((o->dt || o->time || o->steps || o->every || o->torque) && strcmp(n, "sim"))
        usage_error("--dt, --time, --steps, --every and --torque apply to sim only");
    if (o->time && o->steps) usage_error("give --time or --steps, not both");
    if (!strcmp(n, "info") && o->nvalues) usage_error("info takes no values");
    int serve = !strcmp(o->verb, "serve");
    if (!o->lcm && (o->channel || o->rate || o->quiet)) usage_error("--channel, --rate and --quiet apply with --lcm");
    if (!serve && (o->listen || o->count)) usage_error("--listen and --count apply to serve only");
    if (serve && o->deg) usage_error("--deg does not apply to serve: joint states are in rad and m");
    if (o->lcm && !strcmp(n, "info")) usage_error("--lcm does not apply to info");
}

/* ---- robot file ---- */

static dh_model *load_robot(const char *path, int print_warnings)
{
    dh_diag d;
    dh_model *m = dh_load(path, &d);
    /* a bare name finds a shipped robot: $DHSOLVE_ROBOTS, then the installed ones */
    if (!m && d.line == 0 && !strchr(path, '/')) {
        const char *dirs[2] = { getenv("DHSOLVE_ROBOTS"), DHSOLVE_ROBOTDIR };
        for (int i = 0; i < 2 && !m; i++) {
            if (!dirs[i] || !dirs[i][0]) continue;
            char p[1024];
            dh_diag d2;
            snprintf(p, sizeof p, "%s/%s%s", dirs[i], path, strstr(path, ".dh") ? "" : ".dh");
            m = dh_load(p, &d2);
            if (m || d2.line) d = d2;
        }
    }
    if (!m) {
        if (d.line == 0) die(EXIT_USAGE, "%s: %s", d.file, d.msg);
        fprintf(stderr, "%s:%d:%d: %s\n", d.file, d.line, d.col, d.msg);
        exit(EXIT_ROBOT);
    }
    if (print_warnings) fputs(m->warnings, stderr);
    return m;
}

/* ---- the stream ---- */

static void write_failed(void)
{
    die(EXIT_USAGE, "write error: %s", strerror(errno));
}

/* a message about one record: the records before it reach stdout first, so a reader of
 * both streams sees them in order */
static void record_msg(const char *fmt, ...)
{
    if (fflush(stdout)) write_failed();
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
}

/* one record to stdout; also the emit hook of run verbs */
static int emit_record(ctx *c, const dh_item *items, int n)
{
    if (!c->o->quiet && dh_out_record(c->emit_state, items, n)) return -1;
    if (c->lcm && dhl_publish(c->lcm, items, n)) die(EXIT_USAGE, "LCM: %s", dhl_error(c->lcm));
    if (c->o->unbuffered && fflush(stdout)) return -1;
    return 0;
}

/* the count of values is one the verb takes; notes it in c->nvals */
static int count_ok(ctx *c, int got, int nrec)
{
    c->nvals = got;
    return got == nrec || (c->rec_min && got == c->rec_min);
}

/* "22" or, for a verb that takes two lengths, "16 or 22" (into c->err: why the record failed) */
static const char *count_text(ctx *c, int nrec)
{
    if (c->rec_min) snprintf(c->err, sizeof c->err, "%d or %d", c->rec_min, nrec);
    else snprintf(c->err, sizeof c->err, "%d", nrec);
    return c->err;
}

/* key of the first item holding a NaN or an infinity, or NULL.  the condition number is
 * infinite at an exact singularity by definition and is the one exception. */
static const char *nonfinite_item(const dh_item *items, int n)
{
    for (int i = 0; i < n; i++) {
        const dh_item *it = &items[i];
        size_t count = 0;
        switch (it->kind) {
        case DH_ITEM_MATRIX: case DH_ITEM_LIST: count = (size_t)it->rows * it->cols; break;
        case DH_ITEM_VECTOR: count = (size_t)it->cols; break;
        case DH_ITEM_MATRICES: count = (size_t)it->rows * 16; break;
        case DH_ITEM_CUBE: count = (size_t)it->rows * it->rows * it->rows; break;
        case DH_ITEM_NUMBER: if (!isfinite(it->x) && strcmp(it->key, "condition")) return it->key; continue;
        default: continue;
        }
        for (size_t k = 0; k < count; k++)
            if (!isfinite(it->v[k])) return it->key;
    }
    return NULL;
}

/* "<stdin>:LINE" (line >= 1) as snprintf's "%ld" writes it, without printf: it runs once a
 * record, and printf was 4% of streaming fk */
static void stdin_where(char *w, long line)
{
    char d[24];
    int n = 0;
    do d[n++] = (char)('0' + line % 10); while ((line /= 10) > 0);
    memcpy(w, "<stdin>:", 8);
    for (int i = 0; i < n; i++) w[8 + i] = d[n - 1 - i];
    w[8 + n] = 0;
}

/* returns 0, or 1 when the record failed (message printed) */
static int run_record(ctx *c, const verb *v, dh_out *out, const double *rec, const char *where)
{
    const dh_model *m = c->m;
    if (c->o->limits != LIMITS_IGNORE && !c->rec_max)
        for (int q = 0; q < m->nq; q++) {
            if (!m->has_limit[q] || (rec[q] >= m->q_lo[q] && rec[q] <= m->q_hi[q])) continue;
            double u = (m->q_revolute[q] && c->o->deg) ? 180 / M_PI : 1;
            char x[40], lo[40], hi[40];
            fmt_num(rec[q] * u, x); fmt_num(m->q_lo[q] * u, lo); fmt_num(m->q_hi[q] * u, hi);
            if (c->o->limits == LIMITS_ERROR) {
                record_msg("%s: q%d = %s is outside its limits [%s, %s]\n", where, q + 1, x, lo, hi);
                return 1;
            }
            record_msg("%s: warning: q%d = %s is outside its limits [%s, %s]\n", where, q + 1, x, lo, hi);
        }
    dh_item items[DH_MAX_ITEMS];
    int n = v->eval(c, rec, items);
    if (n < 0) {
        record_msg("%s: %s\n", where, c->err);
        return 1;
    }
    /* finite input gives finite output or a bad record, never a NaN in the stream */
    const char *bad = nonfinite_item(items, n);
    if (bad) {
        record_msg("%s: %s is not finite: the robot's numbers overflow a double here\n", where, bad);
        return 1;
    }
    (void)out;
    if (emit_record(c, items, n)) write_failed();
    if (c->soft_fail) {
        /* output whole, yet failed (ik: target not reached): report, go on, exit 1 at the end */
        c->soft_fail = 0;
        c->soft_failed = 1;
        record_msg("%s: %s\n", where, c->err);
    }
    return 0;
}

/* serve's hooks: a record through the stream, and one line on stderr */
static int record_hook(ctx *c, const verb *v, const double *rec, const char *where)
{
    return run_record(c, v, c->emit_state, rec, where);
}

static void warn_hook(ctx *c, const char *msg)
{
    (void)c;
    record_msg("%s: %s\n", prog, msg);
}

int main(int argc, char **argv)
{
    /* a reader that leaves (dhsolve ... | head -1) ends us quietly, as it does cat */
    signal(SIGPIPE, SIG_DFL);
    options o;
    parse_options(argc, argv, &o);
    if (!o.verb) usage_error("missing VERB");
    const verb *v = find_verb(o.verb);
    if (!v) usage_error("unknown verb '%s'", o.verb);
    if (!o.robot) usage_error("%s: missing ROBOT file", v->name);
    /* serve ROBOT VERB: the options are VERB's */
    const verb *target = NULL;
    if (v == &verb_serve) {
        if (o.nvalues != 1) usage_error("serve: usage: dhsolve serve ROBOT VERB --lcm[=URL]");
        target = find_verb(o.values[0]);
        if (!target || !target->eval || target->groups < 1)
            usage_error("serve: '%s' is not a verb that answers joint values", o.values[0]);
        o.lcm = 1;
    }
    check_options(&o, target ? target : v);
    if (o.format < 0) o.format = isatty(STDOUT_FILENO) ? DH_PRETTY : DH_PLAIN;

    static char obuf[1 << 16];
    setvbuf(stdout, obuf, _IOFBF, sizeof obuf);

    dh_model *m = load_robot(o.robot, v->eval == NULL && v->run == NULL);
    if (!v->eval && !v->run) {
        if (o.format == DH_JSON) print_info_json(m, stdout);
        else print_info_text(m, stdout);
        if (fflush(stdout) || ferror(stdout)) write_failed();
        dh_free(m);
        free(o.values);
        free(o.ranges);
        return 0;
    }

    /* workspace, allocated once for the whole stream */
    ctx c = { .m = m, .o = &o };
    int nrec = v->groups * m->nq;
    c.k = dh_kin_alloc(m);
    c.r = dh_rank_alloc(m->nq);
    c.J = calloc((size_t)6 * m->nq, sizeof *c.J);
    c.T = calloc((size_t)16 * (m->nlink + 1), sizeof *c.T);
    double *rec = calloc((size_t)nrec + 1, sizeof *rec);
    unsigned char *deg = calloc((size_t)nrec + 1, 1);
    if (!c.k || !c.r || !c.J || !c.T || !rec || !deg) die(EXIT_USAGE, "out of memory");
    dh_task_name(o.task ? o.task : m->task, c.task_name);
    /* --deg converts revolute positions, rates and accelerations; torques stay */
    int ndeg = !strcmp(v->name, "fd") ? 2 : v->groups;
    for (int g = 0; g < ndeg && o.deg; g++)
        for (int q = 0; q < m->nq; q++) deg[g * m->nq + q] = (unsigned char)m->q_revolute[q];

    dh_out out;
    dh_out_init(&out, stdout, o.format);
    c.emit = emit_record;
    c.emit_state = &out;
    c.target = target;
    c.record = record_hook;
    c.warn = warn_hook;
    if (v->setup && v->setup(&c)) {
        fprintf(stderr, "%s: %s\n", o.robot, c.err);
        exit(EXIT_USAGE);
    }
    if (c.rec_max) {
        /* the verb's own record layout (ik): --deg applies to the q at rec_q only */
        nrec = c.rec_max;
        free(rec); free(deg);
        rec = calloc((size_t)nrec + 1, sizeof *rec);
        deg = calloc((size_t)nrec + 1, 1);
        if (!rec || !deg) die(EXIT_USAGE, "out of memory");
        for (int q = 0; q < m->nq && o.deg && c.rec_q >= 0 && c.rec_q + q < nrec; q++)
            deg[c.rec_q + q] = (unsigned char)m->q_revolute[q];
    }
    if (o.lcm) {
        char err[512], ch[128];
        if (!(c.lcm = dhl_open(o.lcm_url, err, sizeof err))) die(EXIT_USAGE, "LCM: %s", err);
        dhl_default_channel((target ? target : v)->name, ch, sizeof ch);
        if (dhl_publisher(c.lcm, o.channel ? o.channel : ch, m->name, m->nq, (target ? target : v)->name, o.rate))
            die(EXIT_USAGE, "LCM: %s", dhl_error(c.lcm));
    }
    int status = 0;
    char msg[256];
    if (v->run) {
        status = v->run(&c);
        if (status == EXIT_USAGE && errno) write_failed();
        /* a failed record says where it was (<stdin>:LINE), as in the stream loop */
        if (status == EXIT_RECORD) record_msg("%s\n", c.err);
        else if (status) fprintf(stderr, "%s: %s\n", prog, c.err);
    } else if (o.nvalues) {
        /* one record from the command line */
        size_t len;
        char *line = dh_join_values(o.values, o.nvalues, &len);
        if (!line) die(EXIT_USAGE, "out of memory");
        int blank, got = dh_parse_record(m, line, len, rec, nrec, deg, &blank, msg, sizeof msg);
        free(line);
        /* the same form as every message about this record: "command line: msg" */
        if (got < 0) { record_msg("command line: %s\n", msg); exit(EXIT_RECORD); }
        if (!count_ok(&c, got, nrec)) { record_msg("command line: expected %s values, got %d\n", count_text(&c, nrec), got); exit(EXIT_RECORD); }
        status = run_record(&c, v, &out, rec, "command line");
    } else {
        dh_reader rd;
        if (dh_reader_init(&rd, STDIN_FILENO)) die(EXIT_USAGE, "out of memory");
        char where[64];
        for (;;) {
            const char *line;
            size_t len;
            int r = dh_read_line(&rd, &line, &len);
            if (r == DH_READ_EOF) break;
            stdin_where(where, rd.line);
            int bad = 0;
            if (r == DH_READ_ERROR) die(EXIT_USAGE, "<stdin>: read error: %s", strerror(errno));
            if (r == DH_READ_TOOLONG) {
                record_msg("%s: line longer than %d bytes\n", where, DH_LINE_MAX);
                bad = 1;
            } else {
                int blank, got = dh_parse_record(m, line, len, rec, nrec, deg, &blank, msg, sizeof msg);
                if (blank) continue;
                if (got < 0) { record_msg("%s: %s\n", where, msg); bad = 1; }
                else if (!count_ok(&c, got, nrec)) {
                    record_msg("%s: expected %s values, got %d\n", where, count_text(&c, nrec), got);
                    bad = 1;
                } else bad = run_record(&c, v, &out, rec, where);
            }
            if (bad) {
                status = EXIT_RECORD;
                if (!o.keep_going) break;
            }
        }
        dh_reader_free(&rd);
    }
    if (c.soft_failed && !status) status = EXIT_RECORD;
    if (fflush(stdout) || ferror(stdout)) write_failed();
    dh_out_free(&out);
    if (c.teardown) c.teardown(&c);
    dhl_close(c.lcm);
    dh_kin_free(c.k);
    dh_rank_free(c.r);
    free(c.J); free(c.T); free(rec); free(deg); free(o.values); free(o.ranges);
    dh_free(m);
    return status;
}
