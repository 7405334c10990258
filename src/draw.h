/* draw.h - a picture of the arm at one configuration: the scene in 3D (links along d and
 * a, joint cylinders and boxes, the x/y/z arrows of every frame, base, tool, centres of
 * mass, labels), projected orthographically into the panels of a view, sorted by depth,
 * and written as SVG elements or as the data of draw --html's page.  reads the model and
 * the frames of a dh_kin; writes only its workspace and the output buffer. */
#ifndef DH_DRAW_H
#define DH_DRAW_H

#include "kin.h"
#include "model.h"
#include "out.h"

enum dh_view { DH_VIEW_ISO, DH_VIEW_FRONT, DH_VIEW_SIDE, DH_VIEW_TOP, DH_VIEW_ALL };

/* the screen axes of a view in base coordinates: pixel x grows along right, pixel y
 * against up; toward points at the viewer (nearer is drawn later).
 *   front: right x, up z (seen from -y)    side: right y, up z (seen from +x)
 *   top:   right x, up y (seen from +z)    iso:  seen from (1, 1, 1), z up */
void dh_view_axes(int view, double right[3], double up[3], double toward[3]);

typedef struct dh_draw dh_draw;

/* a workspace for the scenes of m in pictures of w x h pixels; allocates */
dh_draw *dh_draw_alloc(const dh_model *m, int view, int w, int h);
void dh_draw_free(dh_draw *d);

/* the scene of the frames of k (after dh_fk), widening the fit of every panel to it */
void dh_draw_scene(dh_draw *d, const dh_model *m, const dh_kin *k);
/* after the scenes of every configuration: one scale for all panels and records */
void dh_draw_fit(dh_draw *d);

/* the svg document of the scene last built (the fit fixed first); title says what */
int dh_draw_svg(dh_draw *d, dh_out *o, const char *title);
/* the html page: begin, then one frame a scene (t: its time, NAN when none), then end */
int dh_draw_html_begin(dh_draw *d, dh_out *o, const char *title);
int dh_draw_html_frame(dh_draw *d, dh_out *o, double t, const char *label);
int dh_draw_html_end(dh_draw *d, dh_out *o);

#endif
