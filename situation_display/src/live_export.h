/*
 * The display's live exports (docs/exports.md, docs/display.md): the
 * GeoJSON, KML and airspace summary of its current pipelines and search
 * routes, written by common/src/export.c as `predictor offline` writes them
 * and served by http.c under /export/.  They are rendered on a thread of
 * their own: the DDS side only copies the scene's pipelines into a
 * hand-over buffer under a short mutex (lx_offer; the newest wins when the
 * thread is busy), so a large document never delays it.
 */
#ifndef DISPLAY_LIVE_EXPORT_H
#define DISPLAY_LIVE_EXPORT_H

#include "display/scene.h"
#include "http.h"

typedef struct live_export live_export_t;

/* Start the thread; NULL when out of memory or the thread cannot start.
 * title names the documents; p is the containment probability drawn
 * (the mission's decision.probability); block_m the airspace block. */
live_export_t *lx_start(http_server_t *h, const char *title, double p, double block_m);

/* Hand over scene s as it stands at now_utc_s: the bodies with their
 * no-data reasons (the display's own: rejected, stale, predictor lost) and
 * the helicopters' OK routes. */
void lx_offer(live_export_t *x, const scene_t *s, double now_utc_s);

/* Stop the thread and free everything; NULL is a no-op. */
void lx_stop(live_export_t *x);

#endif
