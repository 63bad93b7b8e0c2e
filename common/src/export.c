/*
 * GeoJSON, KML and airspace-summary writers of fp/export.h.  Every writer
 * walks the same bodies and levels (level_geom) so the three documents
 * always draw the same circles; the text goes into a growing buffer.
 */
#define _POSIX_C_SOURCE 200809L
#include "fp/export.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NM_M 1852.0

void exp_buf_init(exp_buf_t *b)
{
  memset(b, 0, sizeof *b);
}

void exp_buf_free(exp_buf_t *b)
{
  if (!b)
    return;
  free(b->s);
  memset(b, 0, sizeof *b);
}

__attribute__((format(printf, 2, 3))) static void put(exp_buf_t *b, const char *fmt, ...)
{
  if (b->failed)
    return;
  for (;;) {
    size_t room = b->cap - b->len;
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(b->s ? b->s + b->len : NULL, b->s ? room : 0, fmt, ap);
    va_end(ap);
    if (k < 0) {
      b->failed = true;
      return;
    }
    if (b->s && (size_t)k < room) {
      b->len += (size_t)k;
      return;
    }
    size_t cap = b->cap ? b->cap : 4096;
    while (cap - b->len <= (size_t)k)
      cap *= 2;
    char *s = realloc(b->s, cap);
    if (!s) {
      b->failed = true;
      return;
    }
    b->s = s;
    b->cap = cap;
  }
}

/* The length of the well-formed UTF-8 sequence at s (RFC 3629: no
 * overlong forms, no surrogates, at most U+10FFFF), 0 if there is none:
 * names arrive from the network and the documents must stay valid. */
static size_t utf8_len(const unsigned char *s)
{
  if (s[0] < 0x80)
    return 1;
  size_t n = s[0] >= 0xc2 && s[0] <= 0xdf ? 2 : s[0] >= 0xe0 && s[0] <= 0xef ? 3
           : s[0] >= 0xf0 && s[0] <= 0xf4 ? 4 : 0;
  for (size_t i = 1; i < n; i++)
    if ((s[i] & 0xc0) != 0x80)
      return 0;
  if ((s[0] == 0xe0 && s[1] < 0xa0) || (s[0] == 0xed && s[1] >= 0xa0) ||
      (s[0] == 0xf0 && s[1] < 0x90) || (s[0] == 0xf4 && s[1] >= 0x90))
    return 0;
  return n;
}

/* One character of s (advanced past it) into b, unchanged when it is
 * well-formed UTF-8, else U+FFFD; returns false for a character the caller
 * escapes itself (ASCII). */
static bool put_utf8(exp_buf_t *b, const char **s)
{
  const unsigned char *u = (const unsigned char *)*s;
  if (u[0] < 0x80)
    return false;
  size_t n = utf8_len(u);
  if (n == 0) {
    put(b, "\xef\xbf\xbd");
    n = 1;
  } else {
    put(b, "%.*s", (int)n, *s);
  }
  *s += n - 1;
  return true;
}

/* JSON string (quotes included): escapes '"', '\\' and control characters. */
static void put_json_str(exp_buf_t *b, const char *s)
{
  put(b, "\"");
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (put_utf8(b, &s))
      continue;
    if (c == '"' || c == '\\')
      put(b, "\\%c", c);
    else if (c < 0x20)
      put(b, "\\u%04x", c);
    else
      put(b, "%c", c);
  }
  put(b, "\"");
}

/* XML character data or attribute text. */
static void put_xml_str(exp_buf_t *b, const char *s)
{
  for (; *s; s++) {
    if (put_utf8(b, &s))
      continue;
    switch (*s) {
    case '&': put(b, "&amp;"); break;
    case '<': put(b, "&lt;"); break;
    case '>': put(b, "&gt;"); break;
    case '"': put(b, "&quot;"); break;
    case '\'': put(b, "&apos;"); break;
    default:
      if ((unsigned char)*s >= 0x20 || *s == '\t' || *s == '\n')
        put(b, "%c", *s); /* other control characters are not XML 1.0 */
    }
  }
}

/* A JSON number with `dec` decimals, or null. */
static void put_num(exp_buf_t *b, double v, int dec)
{
  if (isfinite(v))
    put(b, "%.*f", dec, v);
  else
    put(b, "null");
}

fp_status_t exp_iso8601(double t_utc_s, int mode, char *buf, size_t n, fp_error_t *err)
{
  if (!isfinite(t_utc_s) || t_utc_s < 0.0 || t_utc_s > 253402300799.0)
    return fp_fail(err, FP_ERR_RANGE, "time %g s UTC is not finite or outside years 1970..9999",
                   t_utc_s);
  double ms = t_utc_s * 1000.0;
  ms = mode < 0 ? floor(ms) : mode > 0 ? ceil(ms) : round(ms);
  long long total = (long long)ms;
  time_t secs = (time_t)(total / 1000);
  struct tm tm;
  if (!gmtime_r(&secs, &tm))
    return fp_fail(err, FP_ERR_RANGE, "time %g s UTC cannot be converted", t_utc_s);
  char head[24];
  if (strftime(head, sizeof head, "%Y-%m-%dT%H:%M:%S", &tm) == 0)
    return fp_fail(err, FP_ERR_RANGE, "time %g s UTC cannot be formatted", t_utc_s);
  int k = snprintf(buf, n, "%s.%03dZ", head, (int)(total % 1000));
  if (k < 0 || (size_t)k >= n)
    return fp_fail(err, FP_ERR_ARG, "time buffer of %zu bytes too short", n);
  return FP_OK;
}

/* Days from 1970-01-01 to y-m-d, proleptic Gregorian (Hinnant's
 * days_from_civil). */
static long days_from_civil(long y, long m, long d)
{
  y -= m <= 2;
  long era = (y >= 0 ? y : y - 399) / 400;
  long yoe = y - era * 400;
  long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

fp_status_t exp_parse_utc(const char *text, double *t_utc_s, fp_error_t *err)
{
  char *end;
  double v = strtod(text, &end);
  if (*text != '\0' && *end == '\0') {
    if (!(v >= 0.0 && v < 32503680000.0))
      return fp_fail(err, FP_ERR_RANGE, "UTC %s: outside years 1970..2999", text);
    *t_utc_s = v;
    return FP_OK;
  }
  int y, mo, d, h, mi, used = 0;
  double sec;
  if (sscanf(text, "%4d-%2d-%2dT%2d:%2d:%lf%n", &y, &mo, &d, &h, &mi, &sec, &used) != 6 ||
      strcmp(text + used, "Z") != 0)
    return fp_fail(err, FP_ERR_SYNTAX, "UTC %s: expected YYYY-MM-DDTHH:MM:SS[.fff]Z", text);
  static const int mdays[12] = { 31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31 };
  bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  if (y < 1970 || y > 2999 || mo < 1 || mo > 12 || d < 1 || d > mdays[mo - 1] ||
      (mo == 2 && d == 29 && !leap) || h > 23 || h < 0 || mi < 0 || mi > 59 ||
      !(sec >= 0.0 && sec < 60.0))
    return fp_fail(err, FP_ERR_RANGE, "UTC %s: a field is out of range", text);
  *t_utc_s = (double)days_from_civil(y, mo, d) * 86400.0 + h * 3600.0 + mi * 60.0 + sec;
  return FP_OK;
}

void exp_frame_point(const geo_frame_t *f, double east_m, double north_m, double h_agl_m,
                     double *lat_deg, double *lon_deg)
{
  /* the frame's up coordinate u at which the height above the origin is
   * h_agl_m: geo_frame_height(u) = u + O(d^2 / R), so a fixed-point step
   * per iteration gains a factor d / R; three are plenty within 300 km */
  double enu[3] = { east_m, north_m, h_agl_m };
  for (int i = 0; i < 3; i++)
    enu[2] += h_agl_m - geo_frame_height(f, enu);
  double ecef[3], lat, lon, h;
  geo_frame_to_ecef(f, enu, ecef);
  geo_ecef_to_lla(ecef, &lat, &lon, &h);
  *lat_deg = lat / GEO_DEG;
  *lon_deg = lon / GEO_DEG;
}

void exp_circle_ring(double lat_deg, double lon_deg, double radius_m, unsigned nv,
                     double (*lonlat)[2])
{
  geo_frame_t g;
  geo_frame_init(&g, lat_deg * GEO_DEG, lon_deg * GEO_DEG, 0.0);
  for (unsigned k = 0; k < nv; k++) {
    /* counter-clockwise from east in the (lon, lat) plane */
    double a = 2.0 * GEO_PI * (double)k / (double)nv;
    double ce = cos(a), cn = sin(a);
    /* Euler: the normal section's radius in that direction */
    double rs = 1.0 / (cn * cn * g.inv_r_north + ce * ce * g.inv_r_east);
    double t = rs * tan(radius_m / rs);
    double enu[3] = { t * ce, t * cn, 0.0 }, ecef[3], lat, lon, h;
    geo_frame_to_ecef(&g, enu, ecef);
    geo_ecef_to_lla(ecef, &lat, &lon, &h);
    lonlat[k][0] = lon / GEO_DEG;
    lonlat[k][1] = lat / GEO_DEG;
  }
  lonlat[nv][0] = lonlat[0][0];
  lonlat[nv][1] = lonlat[0][1];
}

void exp_cover_circles(const double (*c)[3], size_t n, double *x, double *y, double *r)
{
  double cx = c[0][0], cy = c[0][1];
  double best_x = cx, best_y = cy, best_r = INFINITY;
  for (int it = 1; it <= 400; it++) {
    double far_d = -1.0, fx = cx, fy = cy, rad = 0.0;
    for (size_t i = 0; i < n; i++) {
      double dx = c[i][0] - cx, dy = c[i][1] - cy, d = hypot(dx, dy);
      double reach = d + c[i][2];
      if (reach > rad)
        rad = reach;
      if (reach > far_d) {
        far_d = reach;
        /* the circle's point farthest from the centre */
        fx = d > 0.0 ? c[i][0] + dx / d * c[i][2] : c[i][0] + c[i][2];
        fy = d > 0.0 ? c[i][1] + dy / d * c[i][2] : c[i][1];
      }
    }
    if (rad < best_r) {
      best_r = rad;
      best_x = cx;
      best_y = cy;
    }
    /* Badoiu-Clarkson: step 1/(it+1) toward the farthest point */
    cx += (fx - cx) / (it + 1);
    cy += (fy - cy) / (it + 1);
  }
  *x = best_x;
  *y = best_y;
  *r = best_r;
}

/* ---- what every writer draws -------------------------------------- */

bool exp_body_drawn(const exp_input_t *in, size_t k)
{
  const pv_pipeline_t *p = in->pipe[k];
  if (in->no_data && in->no_data[k])
    return false;
  return p && p->status == PV_PIPE_OK && pv_validate(p, "export", NULL) == FP_OK;
}

size_t exp_containment_circles(const exp_input_t *in, double p, exp_circle_t *out, size_t max)
{
  size_t n = 0;
  for (size_t k = 0; k < in->n_bodies; k++) {
    if (!exp_body_drawn(in, k))
      continue;
    const pv_pipeline_t *pp = in->pipe[k];
    for (size_t j = 0; j < pp->n; j++) {
      const pv_level_t *l = &pp->level[j];
      if (l->state != PV_LEVEL_REACHED)
        continue;
      for (size_t c = 0; c < l->n_contain && n < max; c++) {
        const pv_containment_t *r = &l->contain[c];
        if (fabs(r->probability - p) > 1e-9 || r->hi_state != PV_BOUND_FORMED)
          continue;
        out[n++] = (exp_circle_t){ .body = k, .level = j, .definition = "containment",
                                   .probability = p, .east_m = l->east_m,
                                   .north_m = l->north_m, .radius_m = r->radius_hi_m };
      }
    }
  }
  return n;
}

static const char *body_name(const exp_input_t *in, size_t k)
{
  if (in->names && in->names[k])
    return in->names[k];
  return in->pipe[k] ? in->pipe[k]->body : "?";
}

static const char *no_data_reason(const exp_input_t *in, size_t k)
{
  const pv_pipeline_t *p = in->pipe[k];
  if (in->no_data && in->no_data[k])
    return in->no_data[k];
  if (!p)
    return "no pipeline received";
  if (p->status == PV_PIPE_FAILED)
    return "the predictor's computation failed";
  if (p->status == PV_PIPE_NO_DATA)
    return "nothing computed yet";
  return "the pipeline is not valid";
}

/* One level as drawn: its slab (half-way to the neighbouring levels), the
 * centre and radius (the level's, or a further circle's), the times. */
typedef struct level_geom {
  const pv_pipeline_t *p;
  const pv_level_t *l;
  size_t k;
  const char *definition;
  double probability;
  double lat_deg, lon_deg, radius_m;
  double lower_agl_m, upper_agl_m;
  bool plan;
} level_geom_t;

static void slab(const pv_pipeline_t *p, size_t k, double *lo, double *hi)
{
  const pv_level_t *L = p->level;
  double h = L[k].h_agl_m;
  double below = k > 0 ? 0.5 * (L[k - 1].h_agl_m + h) : h;
  double above = k + 1 < p->n ? 0.5 * (h + L[k + 1].h_agl_m)
                              : (k > 0 ? h + 0.5 * (h - L[k - 1].h_agl_m) : h);
  if (k == 0 && k + 1 < p->n)
    below = fmax(0.0, h - 0.5 * (L[1].h_agl_m - h));
  *lo = fmax(0.0, below);
  *hi = above;
}

static void geom_of(const pv_pipeline_t *p, size_t k, double east_m, double north_m,
                    double radius_m, level_geom_t *g)
{
  geo_frame_t f;
  geo_frame_init(&f, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG, p->origin_alt_m);
  g->p = p;
  g->k = k;
  g->l = &p->level[k];
  g->radius_m = radius_m;
  g->plan = !isfinite(p->t_origin_utc_s);
  exp_frame_point(&f, east_m, north_m, g->l->h_agl_m, &g->lat_deg, &g->lon_deg);
  slab(p, k, &g->lower_agl_m, &g->upper_agl_m);
}

static fp_status_t check_input(const exp_input_t *in, fp_error_t *err)
{
  unsigned nv = in->vertices ? in->vertices : EXP_DEFAULT_VERTICES;
  if (nv < 8 || nv > EXP_MAX_VERTICES)
    return fp_fail(err, FP_ERR_ARG, "export: %u vertices per ring, expected 8 to %d", nv,
                   EXP_MAX_VERTICES);
  if (in->n_bodies > PV_MAX_BODIES || (in->n_bodies && !in->pipe))
    return fp_fail(err, FP_ERR_ARG, "export: %zu bodies, at most %d", in->n_bodies,
                   PV_MAX_BODIES);
  for (size_t i = 0; i < in->n_circles; i++) {
    const exp_circle_t *c = &in->circle[i];
    if (c->body >= in->n_bodies || !exp_body_drawn(in, c->body) ||
        c->level >= in->pipe[c->body]->n ||
        in->pipe[c->body]->level[c->level].state != PV_LEVEL_REACHED)
      return fp_fail(err, FP_ERR_ARG, "export: circle %zu names body %zu level %zu, which is "
                     "not a reached level of a drawn pipeline", i, c->body, c->level);
    if (!(isfinite(c->radius_m) && c->radius_m >= 0.0 && c->radius_m <= PV_MAX_ABS_M &&
          fabs(c->east_m) <= PV_MAX_ABS_M && fabs(c->north_m) <= PV_MAX_ABS_M))
      return fp_fail(err, FP_ERR_RANGE, "export: circle %zu: radius %g m, centre %g, %g m out "
                     "of range", i, c->radius_m, c->east_m, c->north_m);
  }
  for (size_t i = 0; i < in->n_routes; i++)
    for (size_t j = 0; j < in->route[i].n; j++) {
      const exp_point_t *q = &in->route[i].pt[j];
      if (!(fabs(q->lat_deg) <= 90.0 && fabs(q->lon_deg) <= 180.0 && isfinite(q->alt_msl_m)))
        return fp_fail(err, FP_ERR_RANGE, "export: route %zu point %zu (%g, %g, %g) out of "
                       "range", i, j, q->lat_deg, q->lon_deg, q->alt_msl_m);
    }
  return FP_OK;
}

/* Calls fn for every drawn circle: each REACHED level's envelope, then the
 * further circles, body by body. */
typedef void (*level_fn)(const exp_input_t *in, size_t body, const level_geom_t *g, void *ctx);

static void each_level(const exp_input_t *in, size_t b, level_fn fn, void *ctx)
{
  const pv_pipeline_t *p = in->pipe[b];
  for (size_t k = 0; k < p->n; k++) {
    const pv_level_t *l = &p->level[k];
    if (l->state != PV_LEVEL_REACHED)
      continue;
    level_geom_t g;
    geom_of(p, k, l->east_m, l->north_m, l->radius_m, &g);
    g.definition = "envelope";
    g.probability = NAN;
    fn(in, b, &g, ctx);
  }
  for (size_t i = 0; i < in->n_circles; i++) {
    const exp_circle_t *c = &in->circle[i];
    if (c->body != b)
      continue;
    level_geom_t g;
    geom_of(p, c->level, c->east_m, c->north_m, c->radius_m, &g);
    g.definition = c->definition ? c->definition : "circle";
    g.probability = c->probability;
    fn(in, b, &g, ctx);
  }
}

/* ---- GeoJSON -------------------------------------------------------- */

typedef struct gj_ctx {
  exp_buf_t *b;
  bool *first;
  double (*ring)[2];
  unsigned nv;
} gj_ctx_t;

static void gj_sep(gj_ctx_t *c)
{
  put(c->b, *c->first ? "\n" : ",\n");
  *c->first = false;
}

/* "name": ISO time or null, "name_s": seconds after deployment */
static void gj_time(exp_buf_t *b, const char *name, const pv_pipeline_t *p, double t_s, int mode)
{
  char iso[40];
  put(b, ", \"%s\": ", name);
  if (isfinite(p->t_origin_utc_s) && isfinite(t_s) &&
      exp_iso8601(p->t_origin_utc_s + t_s, mode, iso, sizeof iso, NULL) == FP_OK)
    put(b, "\"%s\"", iso);
  else
    put(b, "null");
  put(b, ", \"%s_s\": ", name);
  put_num(b, t_s, 3);
}

static void gj_level(const exp_input_t *in, size_t body, const level_geom_t *g, void *ctx)
{
  gj_ctx_t *c = ctx;
  exp_buf_t *b = c->b;
  const pv_pipeline_t *p = g->p;
  gj_sep(c);
  put(b, "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Polygon\", \"coordinates\": [[");
  exp_circle_ring(g->lat_deg, g->lon_deg, g->radius_m, c->nv, c->ring);
  for (unsigned v = 0; v <= c->nv; v++)
    put(b, "%s[%.7f, %.7f]", v ? ", " : "", c->ring[v][0], c->ring[v][1]);
  put(b, "]]},\n \"properties\": {\"kind\": \"level\", \"body\": ");
  put_json_str(b, body_name(in, body));
  put(b, ", \"level\": %zu, \"h_agl_m\": %.1f, \"alt_msl_m\": %.1f", g->k, g->l->h_agl_m,
      g->l->h_agl_m + p->origin_alt_m);
  put(b, ", \"lower_m\": %.1f, \"lower_ref\": \"MSL\", \"upper_m\": %.1f, \"upper_ref\": "
      "\"MSL\", \"lower_agl_m\": %.1f, \"upper_agl_m\": %.1f",
      g->lower_agl_m + p->origin_alt_m, g->upper_agl_m + p->origin_alt_m, g->lower_agl_m,
      g->upper_agl_m);
  put(b, ", \"definition\": ");
  put_json_str(b, g->definition);
  put(b, ", \"probability\": ");
  put_num(b, g->probability, 4);
  put(b, ", \"radius_m\": %.1f, \"centre\": [%.7f, %.7f]", g->radius_m, g->lon_deg, g->lat_deg);
  gj_time(b, "earliest_time", p, g->l->earliest_time_s, -1);
  gj_time(b, "expected_time", p, p->expected_time_s[g->k], 0);
  gj_time(b, "safe_time", p, g->l->safe_time_s, +1);
  put(b, ", \"plan\": %s, \"seq\": %llu}}", g->plan ? "true" : "false", p->seq);
}

fp_status_t exp_geojson(const exp_input_t *in, exp_buf_t *out, fp_error_t *err)
{
  fp_status_t rc = check_input(in, err);
  if (rc != FP_OK)
    return rc;
  unsigned nv = in->vertices ? in->vertices : EXP_DEFAULT_VERTICES;
  double(*ring)[2] = malloc((nv + 1) * sizeof *ring);
  if (!ring)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for a ring of %u vertices", nv);
  bool first = true;
  gj_ctx_t c = { out, &first, ring, nv };
  put(out, "{\"type\": \"FeatureCollection\", \"name\": ");
  put_json_str(out, in->title ? in->title : "flight pipelines");
  put(out, ", \"features\": [");
  for (size_t k = 0; k < in->n_bodies; k++) {
    const pv_pipeline_t *p = in->pipe[k];
    if (!exp_body_drawn(in, k)) {
      /* an unlocated Feature (RFC 7946 section 3.2: geometry null) */
      gj_sep(&c);
      put(out, "{\"type\": \"Feature\", \"geometry\": null, \"properties\": {\"kind\": "
          "\"no_data\", \"body\": ");
      put_json_str(out, body_name(in, k));
      put(out, ", \"reason\": ");
      put_json_str(out, no_data_reason(in, k));
      put(out, "}}");
      continue;
    }
    each_level(in, k, gj_level, &c);
    geo_frame_t f;
    geo_frame_init(&f, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG,
                   p->origin_alt_m);
    double lat, lon;
    exp_frame_point(&f, p->exp_land_east_m, p->exp_land_north_m, 0.0, &lat, &lon);
    gj_sep(&c);
    put(out, "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": "
        "[%.7f, %.7f]},\n \"properties\": {\"kind\": \"expected_landing\", \"body\": ", lon, lat);
    put_json_str(out, body_name(in, k));
    put(out, ", \"alt_msl_m\": %.1f", p->origin_alt_m);
    gj_time(out, "expected_time", p, p->exp_land_time_s, 0);
    gj_time(out, "latest_time", p, p->latest_land_time_s, +1);
    put(out, ", \"plan\": %s, \"seq\": %llu}}", isfinite(p->t_origin_utc_s) ? "false" : "true",
        p->seq);
  }
  for (size_t i = 0; i < in->n_routes; i++) {
    const exp_route_t *r = &in->route[i];
    if (r->n < 2)
      continue; /* a LineString needs two positions */
    gj_sep(&c);
    put(out, "{\"type\": \"Feature\", \"geometry\": {\"type\": \"LineString\", "
        "\"coordinates\": [");
    for (size_t j = 0; j < r->n; j++)
      put(out, "%s[%.7f, %.7f]", j ? ", " : "", r->pt[j].lon_deg, r->pt[j].lat_deg);
    put(out, "]},\n \"properties\": {\"kind\": \"search_route\", \"name\": ");
    put_json_str(out, r->name ? r->name : "route");
    put(out, ", \"alt_msl_m\": [");
    for (size_t j = 0; j < r->n; j++)
      put(out, "%s%.1f", j ? ", " : "", r->pt[j].alt_msl_m);
    put(out, "]}}");
  }
  put(out, "\n]}\n");
  free(ring);
  if (out->failed)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for the GeoJSON text");
  return FP_OK;
}

/* ---- KML ------------------------------------------------------------ */

typedef struct kml_ctx {
  exp_buf_t *b;
  double (*ring)[2];
  unsigned nv;
} kml_ctx_t;

static void kml_timespan(exp_buf_t *b, const pv_pipeline_t *p, double t0_s, double t1_s)
{
  char a[40], z[40];
  if (!isfinite(p->t_origin_utc_s) ||
      exp_iso8601(p->t_origin_utc_s + t0_s, -1, a, sizeof a, NULL) != FP_OK ||
      exp_iso8601(p->t_origin_utc_s + t1_s, +1, z, sizeof z, NULL) != FP_OK)
    return; /* a plan: not anchored in time */
  put(b, "<TimeSpan><begin>%s</begin><end>%s</end></TimeSpan>", a, z);
}

static void kml_data(exp_buf_t *b, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void kml_data(exp_buf_t *b, const char *name, const char *fmt, ...)
{
  char v[128];
  va_list ap;
  va_start(ap, fmt);
  int k = vsnprintf(v, sizeof v, fmt, ap);
  va_end(ap);
  if (k < 0)
    v[0] = '\0';
  put(b, "<Data name=\"%s\"><value>", name);
  put_xml_str(b, v);
  put(b, "</value></Data>");
}

static void kml_level(const exp_input_t *in, size_t body, const level_geom_t *g, void *ctx)
{
  kml_ctx_t *c = ctx;
  exp_buf_t *b = c->b;
  const pv_pipeline_t *p = g->p;
  double alt = g->l->h_agl_m + p->origin_alt_m;
  put(b, "<Placemark><name>");
  put_xml_str(b, body_name(in, body));
  put(b, " %.0f m MSL%s%s</name>", alt, strcmp(g->definition, "envelope") ? " " : "",
      strcmp(g->definition, "envelope") ? g->definition : "");
  put(b, "<styleUrl>#%s</styleUrl>", strcmp(g->definition, "envelope") ? "circle" : "level");
  kml_timespan(b, p, g->l->earliest_time_s, g->l->safe_time_s);
  put(b, "<ExtendedData>");
  kml_data(b, "definition", "%s", g->definition);
  if (isfinite(g->probability))
    kml_data(b, "probability", "%.4f", g->probability);
  kml_data(b, "radius_m", "%.1f", g->radius_m);
  kml_data(b, "lower_m_msl", "%.1f", g->lower_agl_m + p->origin_alt_m);
  kml_data(b, "upper_m_msl", "%.1f", g->upper_agl_m + p->origin_alt_m);
  kml_data(b, "earliest_time_s", "%.3f", g->l->earliest_time_s);
  kml_data(b, "safe_time_s", "%.3f", g->l->safe_time_s);
  put(b, "</ExtendedData>");
  put(b, "<Polygon><extrude>1</extrude><altitudeMode>absolute</altitudeMode>"
      "<outerBoundaryIs><LinearRing><coordinates>");
  exp_circle_ring(g->lat_deg, g->lon_deg, g->radius_m, c->nv, c->ring);
  for (unsigned v = 0; v <= c->nv; v++)
    put(b, "%s%.7f,%.7f,%.1f", v ? " " : "", c->ring[v][0], c->ring[v][1], alt);
  put(b, "</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>\n");
}

fp_status_t exp_kml(const exp_input_t *in, exp_buf_t *out, fp_error_t *err)
{
  fp_status_t rc = check_input(in, err);
  if (rc != FP_OK)
    return rc;
  unsigned nv = in->vertices ? in->vertices : EXP_DEFAULT_VERTICES;
  double(*ring)[2] = malloc((nv + 1) * sizeof *ring);
  if (!ring)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for a ring of %u vertices", nv);
  kml_ctx_t c = { out, ring, nv };
  put(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document><name>");
  put_xml_str(out, in->title ? in->title : "flight pipelines");
  put(out, "</name>\n"
      "<Style id=\"level\"><LineStyle><color>ff0055d5</color><width>1</width></LineStyle>"
      "<PolyStyle><color>400055d5</color></PolyStyle></Style>\n"
      "<Style id=\"circle\"><LineStyle><color>ffb27200</color><width>1</width></LineStyle>"
      "<PolyStyle><color>40b27200</color></PolyStyle></Style>\n"
      "<Style id=\"route\"><LineStyle><color>ff000000</color><width>3</width></LineStyle>"
      "</Style>\n");
  for (size_t k = 0; k < in->n_bodies; k++) {
    const pv_pipeline_t *p = in->pipe[k];
    put(out, "<Folder><name>");
    put_xml_str(out, body_name(in, k));
    put(out, "</name>");
    if (!exp_body_drawn(in, k)) {
      put(out, "<description>no data: ");
      put_xml_str(out, no_data_reason(in, k));
      put(out, "</description></Folder>\n");
      continue;
    }
    put(out, "<description>%s pipeline seq %llu; circles: the pipeline at each level "
        "(docs/exports.md)</description>\n", isfinite(p->t_origin_utc_s) ? "live" : "planned",
        p->seq);
    each_level(in, k, kml_level, &c);
    geo_frame_t f;
    geo_frame_init(&f, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG,
                   p->origin_alt_m);
    double lat, lon;
    exp_frame_point(&f, p->exp_land_east_m, p->exp_land_north_m, 0.0, &lat, &lon);
    put(out, "<Placemark><name>");
    put_xml_str(out, body_name(in, k));
    put(out, " expected landing</name>");
    kml_timespan(out, p, p->exp_land_time_s, p->latest_land_time_s);
    put(out, "<Point><altitudeMode>clampToGround</altitudeMode><coordinates>%.7f,%.7f,0"
        "</coordinates></Point></Placemark>\n", lon, lat);
    put(out, "</Folder>\n");
  }
  for (size_t i = 0; i < in->n_routes; i++) {
    const exp_route_t *r = &in->route[i];
    if (r->n < 2)
      continue;
    put(out, "<Placemark><name>");
    put_xml_str(out, r->name ? r->name : "route");
    put(out, "</name><styleUrl>#route</styleUrl><LineString><altitudeMode>absolute"
        "</altitudeMode><coordinates>");
    for (size_t j = 0; j < r->n; j++)
      put(out, "%s%.7f,%.7f,%.1f", j ? " " : "", r->pt[j].lon_deg, r->pt[j].lat_deg,
          r->pt[j].alt_msl_m);
    put(out, "</coordinates></LineString></Placemark>\n");
  }
  put(out, "</Document>\n</kml>\n");
  free(ring);
  if (out->failed)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for the KML text");
  return FP_OK;
}

/* ---- airspace summary ------------------------------------------------- */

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
  const char *name = body_name(in, b);
  bool plan = !isfinite(p->t_origin_utc_s);
  char iso[40] = "";
  if (!plan)
    (void)exp_iso8601(p->t_origin_utc_s, 0, iso, sizeof iso, NULL);
  put(out, "%s: pipeline seq %llu, %s, altitudes MSL (site %.0f M), blocks of %.0f M\n", name,
      p->seq, plan ? "a plan (times after deployment)" : "deployment", p->origin_alt_m,
      block_m);
  if (!plan)
    put(out, "  deployment %s\n", iso);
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
    put(out, "  NIL: no level ahead of the body\n");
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
      double lat, lon, ecef[3], enu[3];
      exp_frame_point(&f, l->east_m, l->north_m, l->h_agl_m, &lat, &lon);
      geo_lla_to_ecef(lat * GEO_DEG, lon * GEO_DEG, 0.0, ecef);
      geo_frame_from_ecef(&g, ecef, enu);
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
    double enu[3] = { cx, cy, 0.0 }, ecef[3], lat, lon, h;
    geo_frame_to_ecef(&g, enu, ecef);
    geo_ecef_to_lla(ecef, &lat, &lon, &h);
    double lat_deg = lat / GEO_DEG, lon_deg = lon / GEO_DEG;
    /* the printed centre is rounded to the second: grow the radius by the
     * distance to the rounded point (metres of a second of arc) */
    double dn = (rounded_deg(lat_deg) - lat_deg) * GEO_DEG * g.r_north_m;
    double de = (rounded_deg(lon_deg) - lon_deg) * GEO_DEG * g.r_east_m * cos(lat);
    r += hypot(dn, de);
    char la[40], lo[40];
    dms(lat_deg, 2, 'N', 'S', la, sizeof la);
    dms(lon_deg, 3, 'E', 'W', lo, sizeof lo);
    double r_nm = ceil(r / NM_M * 10.0) / 10.0, r_km = ceil(r / 100.0) / 10.0;
    put(out, "  WITHIN AN AREA DEFINED AS A CIRCLE RADIUS %.1fNM (%.1fKM) CENTRED ON %s%s, "
        "FROM %.0fM MSL TO %.0fM MSL, ", r_nm, r_km, la, lo, a, z);
    if (plan) {
      put(out, "DEPLOYMENT +%.0fS TO +%.0fS\n", floor(t0), ceil(t1));
    } else {
      char s0[8], s1[8];
      hhmm(p->t_origin_utc_s + t0, false, s0, sizeof s0);
      hhmm(p->t_origin_utc_s + t1, true, s1, sizeof s1);
      put(out, "%s-%s UTC\n", s0, s1);
    }
  }
}

fp_status_t exp_airspace(const exp_input_t *in, double block_m, exp_buf_t *out,
                         fp_error_t *err)
{
  fp_status_t rc = check_input(in, err);
  if (rc != FP_OK)
    return rc;
  if (!(block_m >= 10.0 && block_m <= 100000.0))
    return fp_fail(err, FP_ERR_RANGE, "export: airspace block %g m, expected 10 to 100000",
                   block_m);
  double(*circ)[3] = malloc(PV_MAX_LEVELS * sizeof *circ);
  if (!circ)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for the airspace circles");
  put(out, "AIRSPACE SUMMARY: %s\n", in->title ? in->title : "flight pipelines");
  put(out, "Each line: the circle covering every body position the pipeline allows in the "
      "block, open from the earliest crossing to the safe time (docs/exports.md).\n");
  for (size_t k = 0; k < in->n_bodies; k++) {
    if (!exp_body_drawn(in, k)) {
      put(out, "%s: NO DATA (%s)\n", body_name(in, k), no_data_reason(in, k));
      continue;
    }
    air_body(in, k, block_m, out, circ);
  }
  free(circ);
  if (out->failed)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for the airspace text");
  return FP_OK;
}
