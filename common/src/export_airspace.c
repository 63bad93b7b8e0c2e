/*
 * The airspace summary of fp/export.h, in the style of a NOTAM: per body
 * and block of altitude, the circle covering every position the pipeline
 * allows in the block and its time window.
 */
#define _POSIX_C_SOURCE 200809L
#include "export_internal.h"

#include <math.h>
#include <string.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define NM_M 1852.0 /* metres per nautical mile */


/* DDMMSSN / DDDMMSSE, rounded to the second (the caller grows the radius
 * by the rounding, so the printed circle still covers). */
static void dms(double deg, int width, char pos, char neg, char *buf, size_t n)
{
  char h = deg < 0.0 ? neg : pos;
  long s = lround(fabs(deg) * 3600.0);
  snprintf(buf, n, "%0*ld%02ld%02ld%c", width, s / 3600, s / 60 % 60, s % 60, h);
}

static double rounded_deg(double deg)
{
  return copysign((double)lround(fabs(deg) * 3600.0) / 3600.0, deg);
}

static void hhmm(double t_utc_s, bool up, char *buf, size_t n)
{
  double m = t_utc_s / 60.0;
  time_t s = (time_t)((up ? ceil(m) : floor(m)) * 60.0);
  struct tm tm;
  if (!gmtime_r(&s, &tm) || strftime(buf, n, "%H%M", &tm) == 0)
    snprintf(buf, n, "????");
}

static void air_body(const exp_input_t *in, size_t b, double block_m, exp_buf_t *out,
                     double (*circ)[3])
{
  const pv_pipeline_t *p = in->pipe[b];
  const char *name = exp_body_name(in, b);
  bool plan = !isfinite(p->t_origin_utc_s);
  char iso[40] = "";
  if (!plan)
    (void)exp_iso8601(p->t_origin_utc_s, 0, iso, sizeof iso, NULL);
  exp_put(out, "%s: pipeline seq %llu, %s, altitudes MSL (site %.0f M), blocks of %.0f M\n", name,
      p->seq, plan ? "a plan (times after deployment)" : "deployment", p->origin_alt_m,
      block_m);
  if (!plan)
    exp_put(out, "  deployment %s\n", iso);
  geo_frame_t f, g;
  geo_frame_init(&f, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG, p->origin_alt_m);
  /* the covering circles are drawn on the ground tangent plane at the site */
  geo_frame_init(&g, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG, 0.0);
  double lo_alt = INFINITY, hi_alt = -INFINITY;
  for (size_t k = 0; k < p->n; k++)
    if (p->level[k].state == PV_LEVEL_REACHED) {
      lo_alt = fmin(lo_alt, p->level[k].h_agl_m + p->origin_alt_m);
      hi_alt = fmax(hi_alt, p->level[k].h_agl_m + p->origin_alt_m);
    }
  if (!isfinite(lo_alt)) {
    exp_put(out, "  NIL: no level ahead of the body\n");
    return;
  }
  for (double a = floor(lo_alt / block_m) * block_m; a < hi_alt; a += block_m) {
    double z = a + block_m;
    /* every level whose interval to its neighbour meets [a, z]: the pipeline
     * between two levels (pv_at_height) lies in the convex hull of their
     * circles, so covering both covers it */
    size_t nc = 0;
    double t0 = INFINITY, t1 = -INFINITY;
    for (size_t k = 0; k < p->n; k++) {
      const pv_level_t *l = &p->level[k];
      if (l->state != PV_LEVEL_REACHED)
        continue;
      double alt = l->h_agl_m + p->origin_alt_m;
      double nb_lo = k > 0 ? p->level[k - 1].h_agl_m + p->origin_alt_m : -(double)INFINITY;
      double nb_hi = k + 1 < p->n ? p->level[k + 1].h_agl_m + p->origin_alt_m : alt;
      if (nb_hi < a || nb_lo > z)
        continue;
      double lat, lon, enu[3];
      geo_frame_point(&f, l->east_m, l->north_m, l->h_agl_m, &lat, &lon, NULL);
      geo_lla_deg_to_enu(&g, lat, lon, 0.0, enu);
      circ[nc][0] = enu[0];
      circ[nc][1] = enu[1];
      circ[nc][2] = l->radius_m;
      nc++;
      t0 = fmin(t0, l->earliest_time_s);
      t1 = fmax(t1, l->safe_time_s);
    }
    if (nc == 0)
      continue;
    double cx, cy, r;
    exp_cover_circles((const double(*)[3])circ, nc, &cx, &cy, &r);
    double enu[3] = { cx, cy, 0.0 }, lat_deg, lon_deg;
    geo_enu_to_lla_deg(&g, enu, &lat_deg, &lon_deg, NULL);
    double lat = lat_deg * GEO_DEG;
    /* the printed centre is rounded to the second: grow the radius by the
     * distance to the rounded point (metres of a second of arc) */
    double dn = (rounded_deg(lat_deg) - lat_deg) * GEO_DEG * g.r_north_m;
    double de = (rounded_deg(lon_deg) - lon_deg) * GEO_DEG * g.r_east_m * cos(lat);
    r += hypot(dn, de);
    char la[40], lo[40];
    dms(lat_deg, 2, 'N', 'S', la, sizeof la);
    dms(lon_deg, 3, 'E', 'W', lo, sizeof lo);
    double r_nm = ceil(r / NM_M * 10.0) / 10.0, r_km = ceil(r / 100.0) / 10.0;
    exp_put(out, "  WITHIN AN AREA DEFINED AS A CIRCLE RADIUS %.1fNM (%.1fKM) CENTRED ON %s%s, "
        "FROM %.0fM MSL TO %.0fM MSL, ", r_nm, r_km, la, lo, a, z);
    if (plan) {
      exp_put(out, "DEPLOYMENT +%.0fS TO +%.0fS\n", floor(t0), ceil(t1));
    } else {
      char s0[8], s1[8];
      hhmm(p->t_origin_utc_s + t0, false, s0, sizeof s0);
      hhmm(p->t_origin_utc_s + t1, true, s1, sizeof s1);
      exp_put(out, "%s-%s UTC\n", s0, s1);
    }
  }
}

fp_status_t exp_airspace(const exp_input_t *in, double block_m, exp_buf_t *out,
                         fp_error_t *err)
{
  fp_status_t rc = exp_check_input(in, err);
  if (rc != FP_OK)
    return rc;
  if (!(block_m >= 10.0 && block_m <= 100000.0))
    return fp_fail(err, FP_ERR_RANGE, "export: airspace block %g m, expected 10 to 100000",
                   block_m);
  double(*circ)[3] = malloc(PV_MAX_LEVELS * sizeof *circ);
  if (!circ)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for the airspace circles");
  exp_put(out, "AIRSPACE SUMMARY: %s\n", in->title ? in->title : "flight pipelines");
  exp_put(out, "Each line: the circle covering every body position the pipeline allows in the "
      "block, open from the earliest crossing to the safe time (docs/exports.md).\n");
  for (size_t k = 0; k < in->n_bodies; k++) {
    if (!exp_body_drawn(in, k)) {
      exp_put(out, "%s: NO DATA (%s)\n", exp_body_name(in, k), exp_no_data_reason(in, k));
      continue;
    }
    air_body(in, k, block_m, out, circ);
  }
  free(circ);
  if (out->failed)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for the airspace text");
  return FP_OK;
}
