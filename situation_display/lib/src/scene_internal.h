/*
 * Internal to the display's scene library (situation_display/lib/src):
 * the no-data rules the snapshot and the live exports share.
 */
#ifndef DISPLAY_SCENE_INTERNAL_H
#define DISPLAY_SCENE_INTERNAL_H

#include "display/scene.h"

/* A node not heard for this long (real seconds) is shown as lost; the
 * processes' status period defaults to 1 s. */
#define SCENE_NODE_LOST_S 5.0

/* Why body b is no data at now, in buf or a constant text; NULL when its
 * pipeline can be drawn. */
const char *scene_body_why(const scene_t *s, const scene_body_t *b, double now, char *buf,
                           size_t len);

/* Why helicopter h's verdict cannot be shown, or NULL. */
const char *scene_heli_why(const scene_t *s, const scene_heli_t *h, double now, char *buf,
                           size_t len);

#endif
