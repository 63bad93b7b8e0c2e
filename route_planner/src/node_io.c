/* The route planner's IDL conversions (see node_io.h). */
#include "node_io.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fp/clock.h"
#include "fp/geodesy.h"
#include "fp/monitor_io.h"
#include "fp/node.h"
#include "fp/text.h"

fp_status_t rio_request_from_msg(const fp_RouteRequest *msg, double now_utc_s,
                                 double max_skew_s, rio_request_t *out, const char **reason,
                                 fp_error_t *err)
{
  char src[80];
  snprintf(src, sizeof src, "RouteRequest %.32s seq %u", msg->helicopter_id, msg->seq);
  *reason = "request_invalid";
  if (msg->helicopter_id[0] == '\0')
    return fp_fail(err, FP_ERR_MISSING, "%s: empty helicopter_id", src);
  int j = fp_clock_judge(msg->t_utc_s, now_utc_s, max_skew_s);
  if (j < 0)
    return fp_fail(err, FP_ERR_NONFINITE, "%s: t_utc_s = %g is not finite and positive", src,
                   msg->t_utc_s);
  if (j > 0) {
    *reason = "request_future";
    return fp_fail(err, FP_ERR_RANGE, "%s: t_utc_s = %.3f s is %.3f s ahead of the clock "
                   "(at most %g s)", src, msg->t_utc_s, msg->t_utc_s - now_utc_s, max_skew_s);
  }
  fp_strcpy(out->helicopter_id, sizeof out->helicopter_id, msg->helicopter_id);
  out->seq = msg->seq;
  out->t_utc_s = msg->t_utc_s;
  return FP_OK;
}

/* A leg that says nothing: not valid, every figure NaN. */
static void empty_leg(fp_RouteLeg *o)
{
  memset(o, 0, sizeof *o);
  double *f[] = { &o->bearing_deg, &o->heading_deg, &o->start_latitude_deg,
                  &o->start_longitude_deg, &o->start_east_m, &o->start_north_m,
                  &o->distance_m, &o->flight_time_s, &o->depart_time_s, &o->arrive_time_s,
                  &o->risk_printed_m2, &o->risk_samples };
  for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
    *f[i] = (double)NAN;
}

static bool in_range(double v, double lo, double hi) { return v >= lo && v <= hi; }

/* NULL, or which figure of a valid candidate is not finite or in range. */
static const char *leg_unfit(const route_candidate_t *c)
{
  if (!in_range(c->bearing_deg, 0.0, 360.0) || !in_range(c->heading_deg, 0.0, 360.0))
    return "bearing or heading";
  if (!(fabs(c->start_east_m) <= PV_MAX_ABS_M && fabs(c->start_north_m) <= PV_MAX_ABS_M))
    return "start point";
  if (!in_range(c->distance_m, 0.0, PV_MAX_ABS_M) || !in_range(c->flight_time_s, 0.0, PV_MAX_ABS_S))
    return "distance or flight time";
  if (!(fabs(c->depart_s) <= PV_MAX_ABS_S) || !(fabs(c->arrive_s) <= PV_MAX_ABS_S) ||
      c->arrive_s < c->depart_s)
    return "departure or arrival";
  if (!(c->risk_printed >= 0.0 && isfinite(c->risk_printed)) ||
      !(isnan(c->risk_samples) || (c->risk_samples >= 0.0 && isfinite(c->risk_samples))))
    return "risk";
  return NULL;
}

/* A leg from a candidate: an invalid one says why and no figure. */
static void leg_to_msg(const route_candidate_t *c, const geo_frame_t *f, double h_agl,
                       fp_RouteLeg *o)
{
  empty_leg(o);
  o->valid = c->valid;
  fp_strcpy(o->why, sizeof o->why, c->why);
  if (!c->valid)
    return;
  o->bearing_deg = c->bearing_deg;
  o->heading_deg = c->heading_deg;
  {
    double enu[3] = { c->start_east_m, c->start_north_m, h_agl };
    geo_enu_to_lla_deg(f, enu, &o->start_latitude_deg, &o->start_longitude_deg, NULL);
  }
  o->start_east_m = c->start_east_m;
  o->start_north_m = c->start_north_m;
  o->distance_m = c->distance_m;
  o->flight_time_s = c->flight_time_s;
  o->depart_time_s = c->depart_s;
  o->arrive_time_s = c->arrive_s;
  o->risk_printed_m2 = c->risk_printed;
  o->risk_samples = c->risk_samples;
}

/* The header, and every double NaN until known, so nothing reads as a figure. */
static void header(const rio_route_t *r, fp_SearchRoute *msg)
{
  memset(msg, 0, sizeof *msg);
  fp_strcpy(msg->helicopter_id, sizeof msg->helicopter_id, r->helicopter_id);
  msg->seq = r->seq;
  msg->t_utc_s = r->t_utc_s;
  msg->working_h_agl_m = r->working_h_agl_m;
  msg->speed_mps = r->speed_mps;
  msg->status = fp_ROUTE_NO_DATA;
  mio_definition_to_msg(&r->def, &msg->definition, &msg->definition_probability);
  double *nan_fields[] = { &msg->t_origin_utc_s, &msg->origin_latitude_deg,
                           &msg->origin_longitude_deg, &msg->origin_altitude_m,
                           &msg->landing_latitude_deg, &msg->landing_longitude_deg,
                           &msg->landing_east_m, &msg->landing_north_m,
                           &msg->expected_landing_time_s, &msg->latest_landing_time_s,
                           &msg->transit_depart_time_s, &msg->transit_distance_m,
                           &msg->transit_time_s, &msg->margin_expected_s,
                           &msg->margin_latest_s };
  for (size_t f = 0; f < sizeof nan_fields / sizeof nan_fields[0]; f++)
    *nan_fields[f] = (double)NAN;
  empty_leg(&msg->route);
  empty_leg(&msg->due_east);
}

/* NULL, or what of a route to publish is not finite or in range. */
static const char *route_unfit(const rio_route_t *r)
{
  const route_input_t *in = r->in;
  const route_candidate_t *c = r->route;
  if (!(fabs(in->land_east_m) <= PV_MAX_ABS_M && fabs(in->land_north_m) <= PV_MAX_ABS_M) ||
      !(fabs(in->expected_landing_s) <= PV_MAX_ABS_S) ||
      !(fabs(in->latest_landing_s) <= PV_MAX_ABS_S))
    return "the landing";
  if (r->choice == ROUTE_CHOICE_NONE)
    return NULL;
  if (!c->valid)
    return "the route (not valid)";
  const char *why = leg_unfit(c);
  if (why)
    return why;
  if (in->from_heli &&
      (!(fabs(c->transit_depart_s) <= PV_MAX_ABS_S) ||
       !in_range(c->transit_distance_m, 0.0, PV_MAX_ABS_M) ||
       !in_range(c->transit_time_s, 0.0, PV_MAX_ABS_S)))
    return "the transit";
  return NULL;
}

static void route_text(const rio_route_t *r, fp_SearchRoute *msg)
{
  const route_candidate_t *c = r->route;
  char why[128] = "";
  if (r->choice == ROUTE_CHOICE_KEPT)
    snprintf(why, sizeof why, " (kept: the best arrives %.0f s earlier, under the %.0f s margin%s)",
             c->arrive_s - (c->depart_s - c->rule_depart_s) - r->best->arrive_s,
             r->keep_margin_s,
             c->depart_kept ? "; the departure kept, no earlier one clear by both margins" : "");
  else if (r->choice == ROUTE_CHOICE_INVALID || r->choice == ROUTE_CHOICE_BETTER)
    snprintf(why, sizeof why, " (%s%s)", route_choice_name(r->choice),
             c->depart_kept ? "; the departure kept" : "");
  snprintf(msg->status_text, sizeof msg->status_text,
           "start %.1f deg from the landing point, %.0f m, heading %.1f deg, "
           "arrive %.0f s after deployment%s", c->bearing_deg, c->distance_m, c->heading_deg,
           c->arrive_s, why);
}

fp_status_t rio_route_to_msg(const rio_route_t *r, fp_SearchRoute *msg, fp_error_t *err)
{
  header(r, msg);
  if (r->no_data) {
    fp_strcpy(msg->status_text, sizeof msg->status_text, r->no_data);
    return FP_OK;
  }
  const route_input_t *in = r->in;
  const pv_pipeline_t *cap = r->capsule;
  const char *unfit = route_unfit(r);
  if (unfit) {
    snprintf(msg->status_text, sizeof msg->status_text, "no route: internal: %s is not finite "
             "or out of range", unfit);
    return fp_fail(err, FP_ERR_RANGE, "SearchRoute %.32s seq %llu: %s is not finite or out of "
                   "range", r->helicopter_id, (unsigned long long)r->seq, unfit);
  }
  msg->t_origin_utc_s = cap->t_origin_utc_s;
  msg->origin_latitude_deg = cap->origin_lat_deg;
  msg->origin_longitude_deg = cap->origin_lon_deg;
  msg->origin_altitude_m = cap->origin_alt_m;
  {
    double enu[3] = { in->land_east_m, in->land_north_m, 0.0 };
    geo_enu_to_lla_deg(r->frame, enu, &msg->landing_latitude_deg, &msg->landing_longitude_deg, NULL);
  }
  msg->landing_east_m = in->land_east_m;
  msg->landing_north_m = in->land_north_m;
  msg->expected_landing_time_s = in->expected_landing_s;
  msg->latest_landing_time_s = in->latest_landing_s;
  msg->from_helicopter = in->from_heli;
  if (r->due_east->valid && !leg_unfit(r->due_east))
    leg_to_msg(r->due_east, r->frame, r->working_h_agl_m, &msg->due_east);
  else
    fp_strcpy(msg->due_east.why, sizeof msg->due_east.why,
               r->due_east->valid ? "not finite or out of range" : r->due_east->why);
  if (r->choice == ROUTE_CHOICE_NONE) {
    fp_strcpy(msg->route.why, sizeof msg->route.why, r->route->why); /* no figure */
    msg->status = fp_ROUTE_NONE;
    snprintf(msg->status_text, sizeof msg->status_text, "no direction keeps the rules: %s",
             r->route->why);
    return FP_OK;
  }
  const route_candidate_t *c = r->route;
  leg_to_msg(c, r->frame, r->working_h_agl_m, &msg->route);
  msg->status = fp_ROUTE_OK;
  if (in->from_heli) {
    msg->transit_depart_time_s = c->transit_depart_s;
    msg->transit_distance_m = c->transit_distance_m;
    msg->transit_time_s = c->transit_time_s;
  }
  msg->margin_expected_s = in->expected_landing_s - c->arrive_s;
  msg->margin_latest_s = in->latest_landing_s - c->arrive_s;
  route_text(r, msg);
  return FP_OK;
}
