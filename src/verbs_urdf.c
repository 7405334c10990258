/* verbs_urdf.c - urdf (the robot as URDF, urdf_out.c) and import (a URDF as a robot
 * file, urdf_in.c over the urdfdom shim urdf_io.cpp). */
#include "cli.h"
#include "urdf_out.h"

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
