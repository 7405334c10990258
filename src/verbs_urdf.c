/* verbs_urdf.c - urdf (the robot as URDF, urdf_out.c) and import (a URDF as a robot
 * file, urdf_in.c over the urdfdom shim urdf_io.cpp). */
#include "cli.h"
#include "urdf_in.h"
#include "urdf_io.h"
#include "urdf_out.h"

#include <errno.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int run_urdf(ctx *c)
{
    dh_urdf_report rep;
    int r = dh_urdf_write(c->m, c->o->tree, c->out, &rep);
    if (r == DH_URDF_REFUSED) {
        dh_out_drop_record(c->out);
        snprintf(c->err, sizeof c->err, "%.96s:%d: %.150s", c->o->robot, c->m->link_line[rep.link], rep.msg);
        free(rep.dropped);
        return EXIT_ROBOT;
    }
    if (r == DH_URDF_OK) r = dh_out_end_record(c->out);
    else dh_out_drop_record(c->out);
    /* what --tree left out, after the URDF (stdout carries the URDF only) */
    if (rep.dropped && rep.dropped[0]) {
        for (char *l = rep.dropped, *e; *l; l = e + 1) {
            e = strchr(l, '\n');
            fprintf(stderr, "dhsolve: urdf --tree: %.*s\n", (int)(e - l), l);
        }
    }
    free(rep.dropped);
    if (r == DH_OUT_NOMEM || r == DH_URDF_NOMEM) { snprintf(c->err, sizeof c->err, "out of memory"); return EXIT_SYSTEM; }
    return 0;
}

const verb verb_urdf = { .name = "urdf", .run = run_urdf, .opts = OPT_URDF,
    .summary = "the robot as URDF on stdout (--tree: couplings as independent joints)" };

/* "FILE: message" as one line, whatever bytes the URDF's names hold */
static void one_line(char *out, size_t n, const char *path, const char *msg)
{
    snprintf(out, n, "%.100s: %.150s", path, msg);
    for (char *p = out; *p; p++)
        if ((unsigned char)*p < 0x20) *p = '?';
}

/* import FILE.urdf: ROBOT is the URDF; the robot file on stdout */
static int run_import(ctx *c)
{
    const char *path = c->o->robot;
    FILE *f = fopen(path, "rb");
    if (!f) { snprintf(c->err, sizeof c->err, "dhsolve: %.150s: %s", path, strerror(errno)); return EXIT_SYSTEM; }
    size_t cap = 1 << 16, len = 0;
    char *text = malloc(cap);
    for (size_t got; text && (got = fread(text + len, 1, cap - len, f)) > 0;) {
        len += got;
        if (len == cap) { char *t = realloc(text, cap *= 2); if (!t) { free(text); text = NULL; } else text = t; }
    }
    int rd = ferror(f);
    fclose(f);
    if (!text || rd) {
        free(text);
        snprintf(c->err, sizeof c->err, "dhsolve: %.150s: %s", path, rd ? "read error" : "out of memory");
        return EXIT_SYSTEM;
    }
    char err[200];
    dhu_urdf *u = dhu_urdf_parse(text, len, err, sizeof err);
    free(text);
    if (!u) {
        one_line(c->err, sizeof c->err, path, err);
        return EXIT_ROBOT;
    }
    int r = dh_urdf_import(u, path, c->o->tip, c->o->import_convention, c->out, err, sizeof err);
    dhu_urdf_free(u);
    if (r) {
        dh_out_drop_record(c->out);
        one_line(c->err, sizeof c->err, path, err);
        return strcmp(err, "out of memory") ? EXIT_ROBOT : EXIT_SYSTEM;
    }
    if (dh_out_end_record(c->out)) { snprintf(c->err, sizeof c->err, "dhsolve: out of memory"); return EXIT_SYSTEM; }
    return 0;
}

const verb verb_import = { .name = "import", .file = run_import, .opts = OPT_IMPORT,
    .summary = "a URDF serial chain as a robot file on stdout (--tip, --convention)" };
