/*
 * `predictor offline --geojson/--kml/--airspace/--plot`: the pipelines
 * converted as the live system converts them (FlightPipeline out of the
 * predictor, into a consumer's pv_pipeline_t), then written by the shared
 * export module (fp/export.h), so offline and live documents agree.
 */
#define _POSIX_C_SOURCE 200809L
#include "exports.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fp/export.h"
#include "fp/fileutil.h"
#include "fp/monitor_io.h"
#include "node_io.h"
#include "route/route.h"

bool cli_exports_any(const cli_exports_t *e)
{
  return e->geojson || e->kml || e->airspace || e->plot;
}

int cli_exports_check(const cli_exports_t *e)
{
  if ((e->geojson && cli_check_out("--geojson", e->geojson)) ||
      (e->kml && cli_check_out("--kml", e->kml)) ||
      (e->airspace && cli_check_out("--airspace", e->airspace)) ||
      (e->plot && plot_check("--plot", e->plot)))
    return 1;
  return 0;
}

static int write_buf(const char *path, const exp_buf_t *b)
{
  fp_error_t err;
  if (fp_write_file_atomic(path, b->s, b->len, &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  printf("wrote %s (%zu bytes)\n", path, b->len);
  return 0;
}

static bool plan_route(const pv_pipeline_t *const *pp, const char *const *names, size_t n,
                       const mission_t *m, route_crossing_t (*store)[PV_MAX_CROSSINGS],
                       exp_point_t pt[2])
{
  route_input_t in;
  size_t bad;
  pv_definition_t def = mio_definition(m); /* the mission's, as the route planner's */
  const char *why = route_input_from_mission(pp, names, n, m, &def, store, &in, &bad);
  if (why) {
    fprintf(stderr, "predictor: no search route in the exports: %s: %s\n", names[bad], why);
    return false;
  }
  route_candidate_t best, east;
  if (!route_plan(&in, &best, &east)) {
    fprintf(stderr, "predictor: no search route in the exports: %s\n", best.why);
    return false;
  }
  const pv_pipeline_t *cap = pp[0];
  geo_frame_t f;
  geo_frame_init(&f, cap->origin_lat_deg * GEO_DEG, cap->origin_lon_deg * GEO_DEG,
                 cap->origin_alt_m);
  double h = m->route.working_h_agl_m, alt = cap->origin_alt_m + h;
  geo_frame_point(&f, best.start_east_m, best.start_north_m, h, &pt[0].lat_deg,
                  &pt[0].lon_deg, NULL);
  geo_frame_point(&f, in.land_east_m, in.land_north_m, h, &pt[1].lat_deg, &pt[1].lon_deg,
                  NULL);
  pt[0].alt_msl_m = pt[1].alt_msl_m = alt;
  return true;
}

/* The search route without a helicopter (the route planner's own rule and
 * margins, the mission's speed and step): start point, then the capsule's
 * expected landing point, at the working altitude.  false: no route (why
 * printed). */
static bool offline_route(const pv_pipeline_t *const *pp, const char *const *names, size_t n,
                          const mission_t *m, exp_point_t pt[2])
{
  route_crossing_t(*store)[PV_MAX_CROSSINGS] = calloc(PV_MAX_BODIES, sizeof *store);
  if (!store) {
    fprintf(stderr, "predictor: no memory for the search route\n");
    return false;
  }
  bool ok = plan_route(pp, names, n, m, store, pt);
  free(store);
  return ok;
}

int cli_exports_write(const cli_exports_t *e, const pipe_t *p, const pipe_result_t *r,
                      const mission_t *m)
{
  if (!cli_exports_any(e))
    return 0;
  size_t nb = (size_t)r->n_bodies < PV_MAX_BODIES ? (size_t)r->n_bodies : PV_MAX_BODIES;
  pv_pipeline_t *pv = calloc(nb, sizeof *pv);
  fp_PipelineLevel *lbuf = calloc(fp_MAX_PIPELINE_LEVELS, sizeof *lbuf);
  fp_Crossing *cbuf = calloc(fp_MAX_CROSSINGS, sizeof *cbuf);
  fp_ContainmentRadius *kbuf = calloc(fp_MAX_PIPELINE_LEVELS * fp_MAX_CONTAINMENT, sizeof *kbuf);
  exp_circle_t *circles = NULL;
  int rc = 1;
  exp_buf_t b;
  exp_buf_init(&b);
  if (!pv || !lbuf || !cbuf || !kbuf) {
    fprintf(stderr, "predictor: no memory for the exports\n");
    goto done;
  }
  const pv_pipeline_t *pp[PV_MAX_BODIES];
  const char *names[PV_MAX_BODIES];
  pio_meta_t meta;
  memset(&meta, 0, sizeof meta);
  meta.t_origin_utc_s = e->t_origin_utc_s;
  meta.computed_utc_s = fpn_now_utc();
  meta.valid_from_utc_s = isfinite(e->t_origin_utc_s) ? e->t_origin_utc_s : meta.computed_utc_s;
  meta.track_t_utc_s = NAN;
  snprintf(meta.wind_station, sizeof meta.wind_station, "mission file");
  for (size_t k = 0; k < nb; k++) {
    fp_FlightPipeline msg;
    pio_pipeline_to_msg(p, r, (int)k, m, &meta, 1, fp_PIPELINE_OK, "offline", &msg, lbuf, kbuf,
                        cbuf);
    fp_error_t err;
    if (mio_pipeline_from_msg(&msg, &pv[k], &err) != FP_OK) {
      fprintf(stderr, "predictor: exports: %s\n", err.msg);
      goto done;
    }
    pp[k] = &pv[k];
    names[k] = pv[k].body;
  }
  exp_point_t route_pt[2];
  exp_route_t route = { "search route (no helicopter position)", 2, route_pt };
  bool have_route = false;
  if (e->geojson || e->kml)
    have_route = offline_route(pp, names, nb, m, route_pt); /* times after deployment */
  exp_input_t in = { .title = m->name, .n_bodies = nb, .pipe = pp, .names = names,
                     .n_routes = have_route ? 1 : 0, .route = &route };
  /* the containment circles at the decision's probability, where formed */
  circles = calloc(PV_MAX_BODIES * PV_MAX_LEVELS, sizeof *circles);
  if (!circles) {
    fprintf(stderr, "predictor: exports: out of memory\n");
    goto done;
  }
  exp_add_containment(&in, m->decision.probability, circles, PV_MAX_BODIES * PV_MAX_LEVELS);
  fp_error_t err = { FP_OK, "" };
  const char *path[EXP_N_DOCS] = { e->geojson, e->kml, e->airspace };
  for (int d = 0; d < EXP_N_DOCS; d++) {
    if (!path[d])
      continue;
    b.len = 0;
    if (exp_document(&in, (exp_doc_t)d, e->block_m, &b, &err) != FP_OK || write_buf(path[d], &b))
      goto fail;
  }
  if (e->plot) {
    /* radius and safe time against altitude per body, via a CSV */
    char csv[4200];
    snprintf(csv, sizeof csv, "%s.csv.tmp", e->plot);
    FILE *fcsv = fopen(csv, "w");
    if (!fcsv) {
      fprintf(stderr, "predictor: %s: cannot create\n", csv);
      goto done;
    }
    fprintf(fcsv, "# body,h_agl_m,radius_m,safe_time_s,earliest_time_s\n");
    char names_list[PV_MAX_BODIES * PV_NAME_LEN + 8] = "";
    for (size_t k = 0; k < nb; k++) {
      size_t used = strlen(names_list);
      snprintf(names_list + used, sizeof names_list - used, "%s%s", k ? " " : "", pv[k].body);
      for (size_t j = 0; j < pv[k].n; j++) {
        const pv_level_t *l = &pv[k].level[j];
        if (l->state == PV_LEVEL_REACHED)
          fprintf(fcsv, "%s,%.1f,%.1f,%.3f,%.3f\n", pv[k].body, l->h_agl_m, l->radius_m,
                  l->safe_time_s, l->earliest_time_s);
      }
      fprintf(fcsv, "\n\n"); /* a gnuplot data block per body */
    }
    if (fclose(fcsv) != 0) {
      fprintf(stderr, "predictor: %s: cannot write\n", csv);
      remove(csv);
      goto done;
    }
    int prc = plot_run("altitude", csv, e->plot, m->name, names_list);
    remove(csv);
    if (prc != 0)
      goto done;
  }
  rc = 0;
  goto done;
fail:
  if (err.code != FP_OK) /* write_buf printed its own */
    fprintf(stderr, "predictor: %s\n", err.msg);
done:
  exp_buf_free(&b);
  free(pv);
  free(lbuf);
  free(cbuf);
  free(kbuf);
  free(circles);
  return rc;
}
