/* The display's scene (no DDS): local positions to latitude/longitude, the
 * snapshot's NO DATA rules and null for unknown numbers, and the advisory
 * validation. */
#include "harness.h"

#include <json-c/json.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "display/scene.h"
#include "fp/geodesy.h"
#include "fp/mission.h"
#include "test_pipeview.h"

static json_object *get(json_object *o, const char *k)
{
  json_object *v = NULL;
  return o && json_object_object_get_ex(o, k, &v) ? v : NULL;
}

TEST_CASE(enu_to_ll_matches_a_spherical_estimate)
{
  /* 12.345 km north, 6.789 km east of 41.7 N on the tangent plane: on the
   * WGS-84 meridian radius M at the origin and the parallel's radius
   * N cos(lat) at the point's latitude; the plane's second-order terms
   * (d^2 tan(lat) / 2R, about 5 m over 14 km) bound the difference:
   * 6e-5 deg. */
  double lat, lon;
  scene_enu_to_ll(41.7, 111.4, 1100.0, 6789.0, 12345.0, 0.0, &lat, &lon);
  double M = 6378137.0 * (1 - 0.00669438) / pow(1 - 0.00669438 * pow(sin(41.7 * GEO_PI / 180), 2), 1.5);
  double N = 6378137.0 / sqrt(1 - 0.00669438 * pow(sin(41.7 * GEO_PI / 180), 2));
  double lat_est = 41.7 + 12345.0 / M * 180 / GEO_PI;
  CHECK_NEAR(lat, lat_est, 6e-5, "tangent plane over 14 km");
  CHECK_NEAR(lon, 111.4 + 6789.0 / (N * cos(lat_est * GEO_PI / 180)) * 180 / GEO_PI, 6e-5,
             "tangent plane over 14 km");
}

TEST_CASE(rejected_pipeline_is_no_data_and_nan_is_null)
{
  static mission_t m;
  fp_error_t err;
  CHECK(mission_load_builtin(&m, &err) == FP_OK);
  scene_t *s = scene_create(&m, 60.0, 5.0);
  CHECK(s != NULL);
  s->predictor_alive = s->monitor_alive = true;
  static pv_pipeline_t p;
  memset(&p, 0, sizeof p);
  test_pv_ok(&p, "", 1.7e9, 1.7e9 + 10.0, 41.7, 111.4, 1100.0);
  p.exp_land_time_s = 600.0;
  p.n = 2;
  p.level[0] = (pv_level_t){ .h_agl_m = 0.0, .state = PV_LEVEL_REACHED, .radius_m = 100.0,
                             .safe_time_s = 600.0, .earliest_time_s = 500.0, .east_m = 10.0,
                             .north_m = 20.0, .passed_time_s = NAN, .n_contain = 2 };
  p.level[0].contain[0] = (pv_containment_t){ 0.97, 60.0, PV_BOUND_FORMED, PV_BOUND_FORMED,
                                              55.0, 66.0, 500 };
  p.level[0].contain[1] = (pv_containment_t){ 0.9973, 90.0, PV_BOUND_FORMED,
                                              PV_BOUND_TOO_FEW_SAMPLES, 80.0, NAN, 500 };
  p.level[1] = (pv_level_t){ .h_agl_m = 100.0, .state = PV_LEVEL_PASSED, .radius_m = NAN,
                             .safe_time_s = NAN, .earliest_time_s = NAN, .east_m = NAN,
                             .north_m = NAN, .passed_time_s = 42.5, .n_contain = 0 };
  scene_set_pipeline(s, 0, &p);
  scene_reject_pipeline(s, 1, "level 3 radius nan");
  scene_clock_t c = { 1.7e9 + 20.0, 1.0, "system", 0.0 };
  char *text;
  size_t len;
  CHECK(scene_render(s, &c, 7, &text, &len, &err) == FP_OK);
  json_object *o = json_tokener_parse(text);
  CHECK(o != NULL && strlen(text) == len);
  json_object *bodies = get(o, "bodies");
  json_object *b0 = json_object_array_get_idx(bodies, 0), *b1 = json_object_array_get_idx(bodies, 1);
  CHECK(strcmp(json_object_get_string(get(b0, "state")), "ok") == 0);
  CHECK_NEAR(json_object_get_double(get(b0, "age_s")), 10.0, 1e-9, "exact sums");
  /* the containment radii, a bound not formed as null */
  json_object *c0 = get(json_object_array_get_idx(get(b0, "levels"), 0), "containment");
  CHECK(json_object_array_length(c0) == 2);
  CHECK_NEAR(json_object_get_double(get(json_object_array_get_idx(c0, 0), "radius_hi_m")), 66.0,
             0.0, "formed");
  json_object *hi1 = NULL;
  CHECK(json_object_object_get_ex(json_object_array_get_idx(c0, 1), "radius_hi_m", &hi1) &&
        hi1 == NULL);
  json_object *l1 = json_object_array_get_idx(get(b0, "levels"), 1);
  CHECK(strcmp(json_object_get_string(get(l1, "state")), "passed") == 0);
  CHECK(get(l1, "radius_m") == NULL); /* not a number for a passed level */
  CHECK(strcmp(json_object_get_string(get(b1, "state")), "no_data") == 0);
  CHECK(strstr(json_object_get_string(get(b1, "reason")), "radius nan") != NULL);
  CHECK(get(b1, "levels") == NULL);
  CHECK(strstr(text, "NaN") == NULL && strstr(text, "nan,") == NULL);
  CHECK(!json_object_get_boolean(get(o, "no_data")));
  json_object_put(o);
  free(text);
  /* the predictor lost: every body no data, the page's banner */
  s->predictor_alive = false;
  CHECK(scene_render(s, &c, 8, &text, &len, &err) == FP_OK);
  o = json_tokener_parse(text);
  CHECK(json_object_get_boolean(get(o, "no_data")));
  b0 = json_object_array_get_idx(get(o, "bodies"), 0);
  CHECK(strcmp(json_object_get_string(get(b0, "state")), "no_data") == 0);
  json_object_put(o);
  free(text);
  scene_destroy(s);
  scene_destroy(NULL);
}

TEST_CASE(advisory_validation)
{
  scene_advisory_t a;
  memset(&a, 0, sizeof a);
  a.t_utc_s = 1.7e9;
  a.overall = SCENE_AT_RISK;
  a.escape_heading_deg = 123.4;
  a.n = 1;
  a.body[0].verdict = SCENE_AT_RISK;
  a.body[0].escape_heading_deg = 123.4;
  fp_error_t err;
  CHECK(scene_advisory_validate(&a, "t", &err) == FP_OK);
  a.escape_heading_deg = NAN; /* AT_RISK without a heading to fly */
  CHECK(scene_advisory_validate(&a, "t", &err) == FP_ERR_RANGE);
  a.escape_heading_deg = 123.4;
  a.overall = SCENE_SAFE_BY_DISTANCE; /* a body at risk, overall safe */
  CHECK(scene_advisory_validate(&a, "t", &err) == FP_ERR_RANGE);
  a.overall = (scene_verdict_t)7;
  CHECK(scene_advisory_validate(&a, "t", &err) == FP_ERR_RANGE);
  CHECK(strstr(err.msg, "unknown") != NULL);
}
