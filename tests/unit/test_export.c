/* The exports (fp/export.h) against independent answers: ring geometry by
 * Vincenty's inverse formula and the shoelace sign, the documents parsed
 * back by json-c, times parsed back by the C library's timegm(), the
 * covering circle against the closed form for two circles. */
#define _DEFAULT_SOURCE /* timegm */
#include "harness.h"

#include <json-c/json.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fp/export.h"
#include "test_pipeview.h"

/* Vincenty (1975) inverse on WGS-84: the geodesic distance in metres and
 * the initial azimuth (degrees from north), converged to 1e-12 rad. */
static double vincenty(double lat1_deg, double lon1_deg, double lat2_deg, double lon2_deg,
                       double *az_deg)
{
  const double a = 6378137.0, f = 1.0 / 298.257223563, b = a * (1.0 - f);
  const double d2r = 3.14159265358979323846 / 180.0;
  double L = (lon2_deg - lon1_deg) * d2r;
  double U1 = atan((1.0 - f) * tan(lat1_deg * d2r)), U2 = atan((1.0 - f) * tan(lat2_deg * d2r));
  double sU1 = sin(U1), cU1 = cos(U1), sU2 = sin(U2), cU2 = cos(U2);
  double lam = L, sig = 0, ss = 0, cs = 1, c2a = 1, c2sm = 0;
  for (int it = 0; it < 200; it++) {
    double sl = sin(lam), cl = cos(lam);
    ss = sqrt((cU2 * sl) * (cU2 * sl) + (cU1 * sU2 - sU1 * cU2 * cl) * (cU1 * sU2 - sU1 * cU2 * cl));
    if (ss == 0.0) {
      if (az_deg)
        *az_deg = 0.0;
      return 0.0;
    }
    cs = sU1 * sU2 + cU1 * cU2 * cl;
    sig = atan2(ss, cs);
    double sa = cU1 * cU2 * sl / ss;
    c2a = 1.0 - sa * sa;
    c2sm = c2a != 0.0 ? cs - 2.0 * sU1 * sU2 / c2a : 0.0;
    double C = f / 16.0 * c2a * (4.0 + f * (4.0 - 3.0 * c2a));
    double prev = lam;
    lam = L + (1.0 - C) * f * sa * (sig + C * ss * (c2sm + C * cs * (-1.0 + 2.0 * c2sm * c2sm)));
    if (fabs(lam - prev) < 1e-12)
      break;
  }
  double u2 = c2a * (a * a - b * b) / (b * b);
  double A = 1.0 + u2 / 16384.0 * (4096.0 + u2 * (-768.0 + u2 * (320.0 - 175.0 * u2)));
  double B = u2 / 1024.0 * (256.0 + u2 * (-128.0 + u2 * (74.0 - 47.0 * u2)));
  double ds = B * ss * (c2sm + B / 4.0 * (cs * (-1.0 + 2.0 * c2sm * c2sm) -
                                          B / 6.0 * c2sm * (-3.0 + 4.0 * ss * ss) *
                                              (-3.0 + 4.0 * c2sm * c2sm)));
  if (az_deg) {
    double sl = sin(lam), cl = cos(lam);
    *az_deg = atan2(cU2 * sl, cU1 * sU2 - sU1 * cU2 * cl) / d2r;
  }
  return b * A * (sig - ds);
}

/* Twice the signed area of a closed ring in the (lon, lat) plane: > 0
 * counter-clockwise. */
static double shoelace(const double (*p)[2], size_t n)
{
  double s = 0.0;
  for (size_t i = 0; i + 1 < n; i++)
    s += p[i][0] * p[i + 1][1] - p[i + 1][0] * p[i][1];
  return s;
}

/* A synthetic pipeline about 42 N 111.5 E, site 1260 m MSL: levels every
 * 100 m, REACHED up to 5000 m, NOT_REACHED 5100-5500 m, PASSED above (a
 * body already below them is not possible with REACHED ones below, so
 * PASSED sits only above). */
static void make_pipe(pv_pipeline_t *p, const char *name, double t_origin)
{
  memset(p, 0, sizeof *p);
  test_pv_ok(p, name, t_origin, 1797000000.0, 42.0, 111.5, 1260.0);
  p->seq = 7;
  p->exp_land_time_s = 612.5;
  p->exp_land_east_m = 8123.4;
  p->exp_land_north_m = -234.5;
  p->latest_land_time_s = 671.25;
  p->n = 61;
  for (size_t k = 0; k < p->n; k++) {
    pv_level_t *l = &p->level[k];
    double h = 100.0 * (double)k;
    *l = (pv_level_t){ .h_agl_m = h, .state = PV_LEVEL_NOT_REACHED, .radius_m = NAN,
                       .safe_time_s = NAN, .earliest_time_s = NAN, .east_m = NAN,
                       .north_m = NAN, .passed_time_s = NAN, .n_contain = 0 };
    p->expected_time_s[k] = NAN;
    if (k <= 50) {
      l->state = PV_LEVEL_REACHED;
      l->radius_m = 2000.0 + 0.5 * h;
      l->east_m = 8123.4 - 0.8 * h;
      l->north_m = -234.5;
      l->earliest_time_s = (5000.0 - h) / 10.0;
      l->safe_time_s = l->earliest_time_s + 60.25;
      p->expected_time_s[k] = l->earliest_time_s + 30.0;
    } else if (k > 55) {
      l->state = PV_LEVEL_PASSED;
      l->passed_time_s = 10.0;
    }
  }
}

TEST_CASE(ring_geometry)
{
  static const double radii[] = { 150.0, 4321.7, 12345.6, 47000.0 };
  static const double lats[] = { 42.0271, -33.9, 0.5, 68.2 };
  double ring[EXP_DEFAULT_VERTICES + 1][2];
  for (size_t i = 0; i < 4; i++) {
    double lat = lats[i], lon = 111.5 - 50.0 * (double)i;
    exp_circle_ring(lat, lon, radii[i], EXP_DEFAULT_VERTICES, ring);
    CHECK(ring[0][0] == ring[EXP_DEFAULT_VERTICES][0] &&
          ring[0][1] == ring[EXP_DEFAULT_VERTICES][1]);
    CHECK(shoelace((const double(*)[2])ring, EXP_DEFAULT_VERTICES + 1) > 0.0);
    for (size_t v = 0; v < EXP_DEFAULT_VERTICES; v++) {
      double d = vincenty(lat, lon, ring[v][1], ring[v][0], NULL);
      CHECK_NEAR(d, radii[i], 0.5, "the brief's 0.5 m; R tan(r/R) errs ~1e-3 m at 47 km");
    }
    /* vertex 0 is due east: a larger longitude, the same latitude side */
    CHECK(ring[0][0] > lon);
    CHECK(ring[EXP_DEFAULT_VERTICES / 4][1] > lat); /* a quarter turn on: due north */
  }
}

TEST_CASE(frame_point_east)
{
  geo_frame_t f;
  geo_frame_init(&f, 42.0 * GEO_DEG, 111.5 * GEO_DEG, 1260.0);
  double lat, lon, az = NAN;
  geo_frame_point(&f, 5000.0, 0.0, 0.0, &lat, &lon, NULL);
  CHECK(lon > 111.5);
  /* the frame's origin is 1260 m above the ellipsoid: 5000 m there is
   * 5000 R / (R + 1260) on the ellipsoid (R: the radius of curvature,
   * 6.36e6..6.39e6 m, which moves the answer by 5 mm) */
  double d = vincenty(42.0, 111.5, lat, lon, &az);
  CHECK_NEAR(d, 5000.0 * 6371000.0 / (6371000.0 + 1260.0), 0.1,
             "R uncertain by 0.5 %: 5 mm; the tangent plane's d^3/R^2: 3 mm");
  CHECK_NEAR(az, 90.0, 0.01, "east along the frame's axis");
  /* 10 km above the site, the same 5000 m east lie over a point nearer:
   * R / (R + 11260) of it on the ellipsoid */
  geo_frame_point(&f, 5000.0, 0.0, 10000.0, &lat, &lon, NULL);
  d = vincenty(42.0, 111.5, lat, lon, NULL);
  CHECK_NEAR(d, 5000.0 * 6371000.0 / (6371000.0 + 11260.0), 0.1,
             "R uncertain by 0.5 %: 4 cm; the frame's up axis tilts by d/R from the point's");
}

TEST_CASE(iso8601_round_trip)
{
  char buf[40];
  static const double ts[] = { 0.0, 1797000123.4567, 951782400.9999, 4102444799.0005 };
  for (size_t i = 0; i < 4; i++) {
    for (int mode = -1; mode <= 1; mode++) {
      CHECK(exp_iso8601(ts[i], mode, buf, sizeof buf, NULL) == FP_OK);
      struct tm tm;
      memset(&tm, 0, sizeof tm);
      int ms = -1;
      char z = 0;
      CHECK(sscanf(buf, "%d-%d-%dT%d:%d:%d.%3d%c", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                   &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms, &z) == 8);
      CHECK(z == 'Z' && strlen(buf) == 24);
      tm.tm_year -= 1900;
      tm.tm_mon -= 1;
      double back = (double)timegm(&tm) + ms / 1000.0;
      if (mode < 0)
        CHECK(back <= ts[i] + 1e-6 && back > ts[i] - 1e-3);
      else if (mode > 0)
        CHECK(back >= ts[i] - 1e-6 && back < ts[i] + 1e-3);
      else
        CHECK_NEAR(back, ts[i], 5e-4 + 1e-6, "rounded to the millisecond");
      double parsed;
      CHECK(exp_parse_utc(buf, &parsed, NULL) == FP_OK);
      CHECK_NEAR(parsed, back, 1e-6, "our parser reads our text back");
    }
  }
  CHECK(exp_iso8601(NAN, 0, buf, sizeof buf, NULL) == FP_ERR_RANGE);
  CHECK(exp_iso8601(-1.0, 0, buf, sizeof buf, NULL) == FP_ERR_RANGE);
  CHECK(exp_iso8601(1.0, 0, buf, 10, NULL) == FP_ERR_ARG);
  double t = 42.0;
  CHECK(exp_parse_utc("2026-02-29T00:00:00Z", &t, NULL) == FP_ERR_RANGE && t == 42.0);
  CHECK(exp_parse_utc("2026-12-15 03:00:00", &t, NULL) == FP_ERR_SYNTAX && t == 42.0);
  CHECK(exp_parse_utc("1797000000", &t, NULL) == FP_OK && t == 1797000000.0);
  CHECK(exp_parse_utc("2028-02-29T23:59:59.5Z", &t, NULL) == FP_OK);
  CHECK_NEAR(t, 1835481599.5, 1e-6, "date -u -d 2028-02-29T23:59:59Z +%s = 1835481599");
}

TEST_CASE(cover_circles)
{
  /* two circles: the smallest cover has radius (d + r1 + r2) / 2 */
  const double two[2][3] = { { 0.0, 0.0, 1000.0 }, { 3456.7, -1234.5, 2500.0 } };
  double x, y, r;
  exp_cover_circles(two, 2, &x, &y, &r);
  double exact = 0.5 * (hypot(3456.7, -1234.5) + 1000.0 + 2500.0);
  CHECK(r >= exact - 1e-9);
  CHECK(r <= exact * 1.01); /* Badoiu-Clarkson after 400 steps: within 1 % */
  /* many circles: every one inside, whatever the accuracy */
  double many[40][3];
  unsigned s = 12345u;
  for (int i = 0; i < 40; i++) {
    for (int j = 0; j < 3; j++) {
      s = s * 1103515245u + 12345u;
      many[i][j] = (double)(s >> 8) / (double)(1u << 24) * 5000.0;
    }
  }
  exp_cover_circles((const double(*)[3])many, 40, &x, &y, &r);
  for (int i = 0; i < 40; i++)
    CHECK(hypot(many[i][0] - x, many[i][1] - y) + many[i][2] <= r + 1e-9);
}

/* A polygon's outer ring from json-c: closed, counter-clockwise,
 * [lon, lat] in range, ≤ 7 decimals in the text. */
static void check_polygon(json_object *geom, double centre_lon, double centre_lat, double radius_m)
{
  json_object *rings = json_object_object_get(geom, "coordinates");
  CHECK(json_object_array_length(rings) == 1);
  json_object *ring = json_object_array_get_idx(rings, 0);
  size_t n = json_object_array_length(ring);
  CHECK(n == EXP_DEFAULT_VERTICES + 1);
  double(*p)[2] = calloc(n, sizeof *p);
  CHECK(p != NULL);
  if (!p)
    return;
  for (size_t i = 0; i < n; i++) {
    json_object *pt = json_object_array_get_idx(ring, i);
    CHECK(json_object_array_length(pt) == 2);
    p[i][0] = json_object_get_double(json_object_array_get_idx(pt, 0));
    p[i][1] = json_object_get_double(json_object_array_get_idx(pt, 1));
    CHECK(fabs(p[i][0]) <= 180.0 && fabs(p[i][1]) <= 90.0);
    if (i + 1 < n)
      CHECK_NEAR(vincenty(centre_lat, centre_lon, p[i][1], p[i][0], NULL), radius_m, 0.5,
                 "the brief's 0.5 m; 7 decimals are ~1 cm");
  }
  CHECK(p[0][0] == p[n - 1][0] && p[0][1] == p[n - 1][1]);
  CHECK(shoelace((const double(*)[2])p, n) > 0.0);
  free(p);
}

TEST_CASE(geojson_document)
{
  static pv_pipeline_t a, b;
  make_pipe(&a, "capsule", 1797000000.0);
  make_pipe(&b, "part \"2\"", 1797000000.0);
  b.status = PV_PIPE_FAILED;
  const pv_pipeline_t *pp[3] = { &a, &b, NULL };
  const char *names[3] = { "capsule", "part \"2\"", "drogue" };
  exp_point_t rpt[2] = { { 42.01, 111.40, 3260.0 }, { 42.02, 111.59, 3260.0 } };
  exp_route_t route = { "heli-1", 2, rpt };
  exp_circle_t extra = { 0, 20, "containment", 0.99, 7000.0, -200.0, 2500.0 };
  exp_input_t in = { "test <mission>", 3, pp, names, NULL, 1, &route, 1, &extra, 0 };
  exp_buf_t out;
  exp_buf_init(&out);
  CHECK(exp_geojson(&in, &out, NULL) == FP_OK);
  json_tokener *tok = json_tokener_new();
  json_object *root = json_tokener_parse_ex(tok, out.s, (int)out.len);
  CHECK(root != NULL && json_tokener_get_error(tok) == json_tokener_success);
  json_tokener_free(tok);
  CHECK(strcmp(json_object_get_string(json_object_object_get(root, "type")),
               "FeatureCollection") == 0);
  json_object *feats = json_object_object_get(root, "features");
  size_t nf = json_object_array_length(feats);
  /* 51 reached levels + 1 containment circle + landing, 2 no-data, 1 route */
  CHECK(nf == 51 + 1 + 1 + 2 + 1);
  size_t polys = 0, nodata = 0, lines = 0, points = 0;
  for (size_t i = 0; i < nf; i++) {
    json_object *ft = json_object_array_get_idx(feats, i);
    json_object *g = json_object_object_get(ft, "geometry");
    json_object *pr = json_object_object_get(ft, "properties");
    const char *kind = json_object_get_string(json_object_object_get(pr, "kind"));
    if (!g) {
      CHECK(strcmp(kind, "no_data") == 0);
      nodata++;
      continue;
    }
    const char *type = json_object_get_string(json_object_object_get(g, "type"));
    if (strcmp(type, "Polygon") == 0) {
      json_object *c = json_object_object_get(pr, "centre");
      check_polygon(g, json_object_get_double(json_object_array_get_idx(c, 0)),
                    json_object_get_double(json_object_array_get_idx(c, 1)),
                    json_object_get_double(json_object_object_get(pr, "radius_m")));
      double lo = json_object_get_double(json_object_object_get(pr, "lower_m"));
      double hi = json_object_get_double(json_object_object_get(pr, "upper_m"));
      double alt = json_object_get_double(json_object_object_get(pr, "alt_msl_m"));
      CHECK(lo <= alt && alt <= hi && lo >= 1260.0);
      CHECK(strcmp(json_object_get_string(json_object_object_get(pr, "lower_ref")), "MSL") == 0);
      const char *safe = json_object_get_string(json_object_object_get(pr, "safe_time"));
      double safe_s = json_object_get_double(json_object_object_get(pr, "safe_time_s"));
      double t;
      CHECK(safe && exp_parse_utc(safe, &t, NULL) == FP_OK);
      CHECK(t >= 1797000000.0 + safe_s && t < 1797000000.0 + safe_s + 1e-3);
      CHECK(!json_object_get_boolean(json_object_object_get(pr, "plan")));
      polys++;
    } else if (strcmp(type, "Point") == 0) {
      json_object *c = json_object_object_get(g, "coordinates");
      /* the landing is 8.1 km east of the origin: a larger longitude first */
      CHECK(json_object_get_double(json_object_array_get_idx(c, 0)) > 111.5 + 0.09);
      CHECK(fabs(json_object_get_double(json_object_array_get_idx(c, 1)) - 42.0) < 0.01);
      points++;
    } else if (strcmp(type, "LineString") == 0) {
      lines++;
    }
  }
  CHECK(polys == 52 && nodata == 2 && lines == 1 && points == 1);
  json_object_put(root);
  exp_buf_free(&out);
  exp_buf_free(&out); /* idempotent */
}

TEST_CASE(plan_has_no_utc)
{
  static pv_pipeline_t a;
  make_pipe(&a, "capsule", NAN);
  const pv_pipeline_t *pp[1] = { &a };
  exp_input_t in = { NULL, 1, pp, NULL, NULL, 0, NULL, 0, NULL, 0 };
  exp_buf_t out;
  exp_buf_init(&out);
  CHECK(exp_geojson(&in, &out, NULL) == FP_OK);
  CHECK(strstr(out.s, "\"safe_time\": null, \"safe_time_s\": 60.250") != NULL);
  CHECK(strstr(out.s, "\"plan\": true") != NULL && strstr(out.s, "\"plan\": false") == NULL);
  out.len = 0;
  CHECK(exp_kml(&in, &out, NULL) == FP_OK);
  CHECK(strstr(out.s, "<TimeSpan>") == NULL);
  exp_buf_free(&out);
}

TEST_CASE(kml_document)
{
  static pv_pipeline_t a;
  make_pipe(&a, "cap<&>", 1797000000.0);
  const pv_pipeline_t *pp[1] = { &a };
  /* a well-formed e-acute stays, a stray byte becomes U+FFFD */
  const char *names[1] = { "cap<&>\xc3\xa9\xff\x01" };
  exp_input_t in = { "a & b", 1, pp, names, NULL, 0, NULL, 0, NULL, 0 };
  exp_buf_t out;
  exp_buf_init(&out);
  CHECK(exp_kml(&in, &out, NULL) == FP_OK);
  CHECK(strstr(out.s, "xmlns=\"http://www.opengis.net/kml/2.2\"") != NULL);
  CHECK(strstr(out.s, "<name>cap&lt;&amp;&gt;\xc3\xa9\xef\xbf\xbd</name>") != NULL);
  CHECK(strstr(out.s, "cap<&>") == NULL);
  out.len = 0;
  CHECK(exp_geojson(&in, &out, NULL) == FP_OK);
  CHECK(strstr(out.s, "\"body\": \"cap<&>\xc3\xa9\xef\xbf\xbd\\u0001\"") != NULL);
  out.len = 0;
  in.names = NULL;
  CHECK(exp_kml(&in, &out, NULL) == FP_OK);
  CHECK(strstr(out.s, "cap&lt;&amp;&gt;") != NULL && strstr(out.s, "cap<&>") == NULL);
  CHECK(strstr(out.s, "<name>a &amp; b</name>") != NULL);
  /* level 0 at the site: from earliest 500 s to safe 560.25 s, rounded out */
  CHECK(strstr(out.s, "<TimeSpan><begin>2026-12-11T14:48:20.000Z</begin>"
                      "<end>2026-12-11T14:49:20.250Z</end></TimeSpan>") != NULL);
  size_t placemarks = 0, polygons = 0;
  for (const char *s = out.s; (s = strstr(s, "<Placemark>")); s++)
    placemarks++;
  for (const char *s = out.s; (s = strstr(s, "<Polygon>")); s++)
    polygons++;
  CHECK(placemarks == 52 && polygons == 51);
  CHECK(strstr(out.s, "<altitudeMode>absolute</altitudeMode>") != NULL);
  exp_buf_free(&out);
}

TEST_CASE(airspace_blocks)
{
  static pv_pipeline_t a;
  make_pipe(&a, "capsule", 1797000000.0);
  const pv_pipeline_t *pp[2] = { &a, NULL };
  const char *names[2] = { "capsule", "drogue" };
  exp_input_t in = { "t", 2, pp, names, NULL, 0, NULL, 0, NULL, 0 };
  exp_buf_t out;
  exp_buf_init(&out);
  CHECK(exp_airspace(&in, 1000.0, &out, NULL) == FP_OK);
  /* reached from 1260 m to 6260 m MSL: blocks 1000-2000 ... 6000-7000 */
  CHECK(strstr(out.s, "FROM 1000M MSL TO 2000M MSL") != NULL);
  CHECK(strstr(out.s, "FROM 6000M MSL TO 7000M MSL") != NULL);
  CHECK(strstr(out.s, "FROM 7000M MSL") == NULL);
  CHECK(strstr(out.s, "drogue: NO DATA (no pipeline received)") != NULL);
  /* block 6000-7000: levels from 4700 m AGL (5960 m MSL, the one below) to
   * 5000 m; radius at most 4500 m and centres 240 m apart, so the cover is
   * at least 4500 m = 2.43 NM and at most 4500 + 240 + 15 m = 2.57 NM */
  const char *l = strstr(out.s, "FROM 6000M MSL TO 7000M MSL");
  const char *start = l;
  while (start > out.s && start[-1] != '\n')
    start--;
  double nm = 0;
  CHECK(sscanf(start, "  WITHIN AN AREA DEFINED AS A CIRCLE RADIUS %lfNM", &nm) == 1);
  CHECK(nm >= 2.43 && nm <= 2.6);
  /* open from the earliest (0 s at 5000 m) to the latest safe (90.25 s at
   * 4700 m) after 1797000000 = 2026-12-11T14:40:00Z */
  CHECK(strstr(l, "1440-1442 UTC") != NULL);
  CHECK(exp_airspace(&in, 5.0, &out, NULL) == FP_ERR_RANGE);
  exp_buf_free(&out);
}

TEST_CASE(bad_input)
{
  static pv_pipeline_t a;
  make_pipe(&a, "capsule", 1797000000.0);
  const pv_pipeline_t *pp[1] = { &a };
  exp_circle_t passed = { 0, 58, "containment", 0.9, 0.0, 0.0, 100.0 };
  exp_input_t in = { "t", 1, pp, NULL, NULL, 0, NULL, 1, &passed, 0 };
  exp_buf_t out;
  exp_buf_init(&out);
  fp_error_t err;
  CHECK(exp_geojson(&in, &out, &err) == FP_ERR_ARG);
  CHECK(strstr(err.msg, "level 58") != NULL);
  in.n_circles = 0;
  in.vertices = 4;
  CHECK(exp_kml(&in, &out, &err) == FP_ERR_ARG);
  in.vertices = 0;
  exp_point_t bad[2] = { { 95.0, 0.0, 0.0 }, { 0.0, 0.0, 0.0 } };
  exp_route_t r = { "x", 2, bad };
  in.n_routes = 1;
  in.route = &r;
  CHECK(exp_geojson(&in, &out, &err) == FP_ERR_RANGE);
  /* a pipeline that does not validate is not drawn */
  in.n_routes = 0;
  a.level[3].safe_time_s = a.level[3].earliest_time_s - 1.0;
  CHECK(!exp_body_drawn(&in, 0));
  out.len = 0;
  CHECK(exp_geojson(&in, &out, &err) == FP_OK);
  CHECK(strstr(out.s, "\"Polygon\"") == NULL && strstr(out.s, "not valid") != NULL);
  exp_buf_free(&out);
}

/* The containment circles at p: one per REACHED level carrying p with a
 * formed upper bound, of that bound; none for a level whose bound was not
 * formed or that carries no radius at p, none for a body not drawn. */
TEST_CASE(containment_circles_take_the_upper_bound_where_formed)
{
  static pv_pipeline_t a, b;
  make_pipe(&a, "capsule", 1797000000.0);
  make_pipe(&b, "cover", 1797000000.0);
  for (size_t k = 0; k <= 50; k++) {
    pv_level_t *l = &a.level[k];
    l->n_contain = 2;
    l->contain[0] = (pv_containment_t){ 0.5, 0.3 * l->radius_m, PV_BOUND_FORMED,
                                        PV_BOUND_FORMED, 0.28 * l->radius_m,
                                        0.32 * l->radius_m, 500 };
    l->contain[1] = (pv_containment_t){ 0.97, 0.7 * l->radius_m, PV_BOUND_FORMED,
                                        k % 10 == 3 ? PV_BOUND_TOO_FEW_SAMPLES : PV_BOUND_FORMED,
                                        0.65 * l->radius_m,
                                        k % 10 == 3 ? (double)NAN : 0.75 * l->radius_m, 500 };
  }
  b.level[4].n_contain = 1; /* b is not drawn: failed */
  b.level[4].contain[0] = a.level[4].contain[1];
  b.status = PV_PIPE_FAILED;
  const pv_pipeline_t *pp[2] = { &a, &b };
  const char *names[2] = { "capsule", "cover" };
  exp_input_t in = { "t", 2, pp, names, NULL, 0, NULL, 0, NULL, 0 };
  static exp_circle_t c[200];
  size_t n = exp_containment_circles(&in, 0.97, c, 200);
  CHECK(n == 51 - 5); /* levels 3, 13, 23, 33, 43: no upper bound */
  for (size_t i = 0; i < n; i++) {
    const pv_level_t *l = &a.level[c[i].level];
    CHECK(c[i].body == 0 && c[i].level % 10 != 3);
    CHECK_NEAR(c[i].radius_m, 0.75 * l->radius_m, 1e-9, "the upper bound");
    CHECK(c[i].east_m == l->east_m && c[i].north_m == l->north_m);
    CHECK(strcmp(c[i].definition, "containment") == 0 && c[i].probability == 0.97);
  }
  CHECK(exp_containment_circles(&in, 0.99, c, 200) == 0); /* not carried */
  CHECK(exp_containment_circles(&in, 0.5, c, 10) == 10);  /* at most max */
  exp_buf_t out;
  exp_buf_init(&out);
  in.circle = c;
  in.n_circles = exp_containment_circles(&in, 0.97, c, 200);
  CHECK(exp_geojson(&in, &out, NULL) == FP_OK);
  size_t found = 0;
  for (const char *s = out.s; (s = strstr(s, "\"definition\": \"containment\"")) != NULL; s++)
    found++;
  CHECK(found == n);
  exp_buf_free(&out);
}
