/*
 * fp_monitor --json: every field of every project topic as JSON, one object
 * a line, for scripts (jq, python -c 'json.loads').  Field names are the
 * IDL's (idl/flight_pipeline.idl), so a script reads what a DDS reader does.
 */
#include "json.h"

#include <json-c/json.h>
#include <math.h>
#include <stdio.h>

static json_object *num(double v)
{
  return isfinite(v) ? json_object_new_double(v) : NULL; /* null */
}

#define D(o, s, f) json_object_object_add(o, #f, num((s)->f))
#define U(o, s, f) json_object_object_add(o, #f, json_object_new_int64((int64_t)(s)->f))
#define S(o, s, f) json_object_object_add(o, #f, json_object_new_string((s)->f))
#define B(o, s, f) json_object_object_add(o, #f, json_object_new_boolean((s)->f))
#define E(o, s, f, names, n)                                                      \
  json_object_object_add(o, #f, json_object_new_string((unsigned)(s)->f < (n)     \
                                                           ? names[(s)->f]        \
                                                           : "?"))

static const char *pipeline_status[] = { "PIPELINE_OK", "PIPELINE_FAILED", "PIPELINE_NO_DATA" };
static const char *level_state[] = { "LEVEL_REACHED", "LEVEL_PASSED", "LEVEL_NOT_REACHED" };
static const char *verdict[] = { "SAFE_BY_TIME", "SAFE_BY_DISTANCE", "AT_RISK", "NO_DATA" };
static const char *route_status[] = { "ROUTE_OK", "ROUTE_NONE", "ROUTE_NO_DATA" };
static const char *bound_state[] = { "BOUND_FORMED", "BOUND_TOO_FEW_SAMPLES" };
static const char *definition[] = { "DEF_ENVELOPE", "DEF_CONTAINMENT" };
static const char *sample_mode[] = { "SAMPLES_FIXED", "SAMPLES_ADAPTIVE" };
static const char *sample_stop[] = { "STOP_FIXED", "STOP_TARGET_MET", "STOP_TIME_BUDGET",
                                     "STOP_MAX_SAMPLES" };
static const char *width_state[] = { "WIDTH_NOT_JUDGED", "WIDTH_FINITE", "WIDTH_INFINITE",
                                     "WIDTH_NO_LEVEL" };

static json_object *sample_size(const fp_SampleSize *z)
{
  json_object *o = json_object_new_object();
  E(o, z, mode, sample_mode, 2); E(o, z, stop, sample_stop, 4);
  E(o, z, reached_state, width_state, 4); U(o, z, batches); D(o, z, target_rel_ci);
  D(o, z, target_probability); B(o, z, has_time_budget); D(o, z, time_budget_s);
  U(o, z, max_samples); D(o, z, reached_rel_ci); S(o, z, worst_body); D(o, z, worst_h_agl_m);
  return o;
}

static json_object *pipeline(const fp_FlightPipeline *p)
{
  json_object *o = json_object_new_object();
  S(o, p, body); U(o, p, seq); E(o, p, status, pipeline_status, 3); S(o, p, status_text);
  D(o, p, t_origin_utc_s); D(o, p, origin_latitude_deg); D(o, p, origin_longitude_deg);
  D(o, p, origin_altitude_m); D(o, p, computed_utc_s); D(o, p, valid_from_utc_s);
  D(o, p, compute_ms); U(o, p, samples); D(o, p, effective_samples); S(o, p, sampler);
  json_object_object_add(o, "sample_size", sample_size(&p->sample_size));
  D(o, p, coverage_probability); D(o, p, containment_confidence);
  U(o, p, deployment_seq); U(o, p, track_seq); D(o, p, track_t_utc_s); S(o, p, wind_station);
  U(o, p, wind_seq); D(o, p, expected_landing_time_s); D(o, p, expected_landing_east_m);
  D(o, p, expected_landing_north_m); D(o, p, latest_landing_time_s);
  json_object *lv = json_object_new_array();
  for (uint32_t j = 0; j < p->levels._length; j++) {
    const fp_PipelineLevel *l = &p->levels._buffer[j];
    json_object *x = json_object_new_object();
    D(x, l, h_agl_m); E(x, l, state, level_state, 3); D(x, l, passed_time_s);
    D(x, l, radius_m); D(x, l, safe_time_s); D(x, l, earliest_time_s);
    D(x, l, expected_time_s); D(x, l, east_m); D(x, l, north_m); D(x, l, mec_radius_m);
    D(x, l, mec_east_m); D(x, l, mec_north_m); D(x, l, coverage_radius_m);
    D(x, l, reach_probability);
    json_object *ca = json_object_new_array();
    for (uint32_t c = 0; c < l->containment._length; c++) {
      const fp_ContainmentRadius *q = &l->containment._buffer[c];
      json_object *y = json_object_new_object();
      D(y, q, probability); D(y, q, radius_m); E(y, q, lo_state, bound_state, 2);
      D(y, q, radius_lo_m); E(y, q, hi_state, bound_state, 2); D(y, q, radius_hi_m);
      U(y, q, effective_samples);
      json_object_array_add(ca, y);
    }
    json_object_object_add(x, "containment", ca);
    json_object_array_add(lv, x);
  }
  json_object_object_add(o, "levels", lv);
  D(o, p, crossing_h_agl_m); D(o, p, crossing_band_m);
  json_object *cr = json_object_new_array();
  for (uint32_t j = 0; j < p->crossings._length; j++) {
    const fp_Crossing *c = &p->crossings._buffer[j];
    json_object *x = json_object_new_object();
    D(x, c, time_in_s); D(x, c, time_out_s); D(x, c, east_m); D(x, c, north_m);
    D(x, c, weight);
    json_object_array_add(cr, x);
  }
  json_object_object_add(o, "crossings", cr);
  return o;
}

static json_object *leg(const fp_RouteLeg *g)
{
  json_object *o = json_object_new_object();
  B(o, g, valid); S(o, g, why); D(o, g, bearing_deg); D(o, g, heading_deg);
  D(o, g, start_latitude_deg); D(o, g, start_longitude_deg); D(o, g, start_east_m);
  D(o, g, start_north_m); D(o, g, distance_m); D(o, g, flight_time_s); D(o, g, depart_time_s);
  D(o, g, arrive_time_s); D(o, g, risk_printed_m2); D(o, g, risk_samples);
  return o;
}

static json_object *sample(fpn_topic_id_t t, const void *d)
{
  json_object *o = json_object_new_object();
  switch (t) {
  case FPN_T_DEPLOYMENT: {
    const fp_DeploymentEvent *e = d;
    S(o, e, mission); U(o, e, seq); D(o, e, t_utc_s); D(o, e, latitude_deg);
    D(o, e, longitude_deg); D(o, e, altitude_m); D(o, e, speed_mps); D(o, e, flight_path_deg);
    D(o, e, azimuth_deg);
    break;
  }
  case FPN_T_TRACK: {
    const fp_BodyTrack *b = d;
    S(o, b, body); U(o, b, seq); D(o, b, t_utc_s); D(o, b, latitude_deg);
    D(o, b, longitude_deg); D(o, b, altitude_m); D(o, b, vel_east_mps); D(o, b, vel_north_mps);
    D(o, b, vel_up_mps); D(o, b, pos_sigma_m); D(o, b, vel_sigma_mps); S(o, b, source);
    break;
  }
  case FPN_T_WIND: {
    const fp_WindSounding *w = d;
    S(o, w, station); U(o, w, seq); D(o, w, t_utc_s); B(o, w, has_thermo);
    D(o, w, sounding_t_utc_s); D(o, w, latitude_deg); D(o, w, longitude_deg);
    json_object *a = json_object_new_array();
    for (uint32_t j = 0; j < w->levels._length; j++) {
      const fp_WindLevel *l = &w->levels._buffer[j];
      json_object *x = json_object_new_object();
      D(x, l, alt_msl_m); D(x, l, speed_mps); D(x, l, dir_from_deg); D(x, l, temp_k);
      D(x, l, pressure_pa);
      json_object_array_add(a, x);
    }
    json_object_object_add(o, "levels", a);
    break;
  }
  case FPN_T_HELICOPTER: {
    const fp_HelicopterState *h = d;
    S(o, h, helicopter_id); U(o, h, seq); D(o, h, t_utc_s); D(o, h, latitude_deg);
    D(o, h, longitude_deg); D(o, h, altitude_m); D(o, h, vel_east_mps);
    D(o, h, vel_north_mps); D(o, h, vel_up_mps);
    break;
  }
  case FPN_T_PIPELINE:
    json_object_put(o);
    return pipeline(d);
  case FPN_T_STATUS: {
    const fp_NodeStatus *s = d;
    S(o, s, node); D(o, s, t_utc_s); S(o, s, health); S(o, s, clock); U(o, s, accepted);
    json_object *a = json_object_new_array();
    for (uint32_t k = 0; k < s->rejected._length; k++) {
      const fp_RejectCount *r = &s->rejected._buffer[k];
      json_object *x = json_object_new_object();
      S(x, r, reason); U(x, r, count);
      json_object_array_add(a, x);
    }
    json_object_object_add(o, "rejected", a);
    U(o, s, written); U(o, s, write_failed); D(o, s, last_compute_ms); S(o, s, detail);
    break;
  }
  case FPN_T_ADVISORY: {
    const fp_SafetyAdvisory *a = d;
    S(o, a, helicopter_id); U(o, a, seq); D(o, a, t_utc_s); D(o, a, h_agl_m);
    E(o, a, overall, verdict, 4); D(o, a, escape_heading_deg);
    E(o, a, definition, definition, 2); D(o, a, definition_probability);
    json_object *arr = json_object_new_array();
    for (uint32_t k = 0; k < a->bodies._length; k++) {
      const fp_BodyAdvice *b = &a->bodies._buffer[k];
      json_object *x = json_object_new_object();
      S(x, b, body); E(x, b, verdict, verdict, 4); S(x, b, reason); D(x, b, time_until_safe_s);
      D(x, b, distance_m); D(x, b, radius_m); D(x, b, margin_m); D(x, b, escape_heading_deg);
      json_object_array_add(arr, x);
    }
    json_object_object_add(o, "bodies", arr);
    break;
  }
  case FPN_T_ROUTE: {
    const fp_SearchRoute *r = d;
    S(o, r, helicopter_id); U(o, r, seq); E(o, r, status, route_status, 3);
    S(o, r, status_text); E(o, r, definition, definition, 2);
    D(o, r, definition_probability); D(o, r, t_utc_s); D(o, r, t_origin_utc_s);
    D(o, r, origin_latitude_deg); D(o, r, origin_longitude_deg); D(o, r, origin_altitude_m);
    D(o, r, working_h_agl_m); D(o, r, speed_mps); D(o, r, landing_latitude_deg);
    D(o, r, landing_longitude_deg); D(o, r, landing_east_m); D(o, r, landing_north_m);
    D(o, r, expected_landing_time_s); D(o, r, latest_landing_time_s); B(o, r, from_helicopter);
    D(o, r, transit_depart_time_s); D(o, r, transit_distance_m); D(o, r, transit_time_s);
    json_object_object_add(o, "route", leg(&r->route));
    D(o, r, margin_expected_s); D(o, r, margin_latest_s);
    json_object_object_add(o, "due_east", leg(&r->due_east));
    break;
  }
  case FPN_T_ROUTE_REQUEST: {
    const fp_RouteRequest *q = d;
    S(o, q, helicopter_id); U(o, q, seq); D(o, q, t_utc_s);
    break;
  }
  case FPN_T_COUNT: break;
  }
  return o;
}

void monitor_print_json(fpn_topic_id_t t, const void *d, const char *rejected)
{
  json_c_set_serialization_double_format("%.17g", JSON_C_OPTION_THREAD);
  json_object *root = json_object_new_object();
  json_object_object_add(root, "topic", json_object_new_string(fpn_topic_name(t)));
  if (rejected)
    json_object_object_add(root, "rejected", json_object_new_string(rejected));
  json_object_object_add(root, "sample", d ? sample(t, d) : NULL);
  printf("%s\n", json_object_to_json_string_ext(root, JSON_C_TO_STRING_PLAIN |
                                                          JSON_C_TO_STRING_NOSLASHESCAPE));
  json_object_put(root);
}
