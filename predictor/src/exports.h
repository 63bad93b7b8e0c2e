/*
 * `predictor offline`'s documents: the GeoJSON, KML and airspace exports
 * (fp/export.h, from the pipelines as a consumer receives them) and the
 * gnuplot plots of offline and study (plot.c).  Each function prints its
 * error and returns non-zero.
 */
#ifndef PREDICTOR_EXPORTS_H
#define PREDICTOR_EXPORTS_H

#include "fp/mission.h"
#include "traj/pipeline.h"

typedef struct cli_exports {
  const char *geojson, *kml, *airspace, *plot;  /* NULL: not asked for */
  double t_origin_utc_s;                         /* NaN: a plan */
  double block_m;                                /* airspace blocks */
} cli_exports_t;

/* Every requested output can be written (cli_check_out), before any
 * computation; returns 1 after printing the first that cannot. */
int cli_exports_check(const cli_exports_t *e);

/* Whether anything is asked for. */
bool cli_exports_any(const cli_exports_t *e);

/* Write every requested export and the plot of r (computed by p from m):
 * the pipelines go through the FlightPipeline conversion both ways
 * (pio_pipeline_to_msg, mio_pipeline_from_msg) so that the documents are
 * those a live consumer would write. */
int cli_exports_write(const cli_exports_t *e, const pipe_t *p, const pipe_result_t *r,
                      const mission_t *m);

/* gnuplot (plot.c).  plot_check: the SVG of option opt can be written
 * (cli_check_out) and gnuplot is on PATH, checked before any computation.
 * plot_run: the figure `script` ("convergence", "radius", "altitude") of
 * the CSV at csv_path into svg_path, titled title; names: the body names,
 * space-separated, of the altitude plot's data blocks.  Both print their
 * error and return 1. */
int plot_check(const char *opt, const char *svg_path);
int plot_run(const char *script, const char *csv_path, const char *svg_path, const char *title,
             const char *names);
/* plot_study: a study's CSV (docs/model.md's columns) reduced to its
 * figure's series for the first body (the capsule) and plotted: Fig. 6 the
 * RMS error over the seeds against N per estimator and sampler, Fig. 5 the
 * envelope and the containment radii with their intervals against N. */
int plot_study(const char *script, const char *csv_path, const char *svg_path, const char *title);

#endif
