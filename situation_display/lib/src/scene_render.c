/*
 * The situation picture's JSON snapshot (scene_render, see display/scene.h;
 * the schema in docs/display.md): every figure as a number or null (NaN
 * and infinities are not JSON), every no-data body and helicopter with the
 * reason scene_nodata.c gives.  Every json-c call is checked: a failure
 * makes the whole rendering fail, never a partial snapshot.
 */
#include "scene_internal.h"

#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Every json_object_object_add goes through here: a failure marks the
 * render failed (checked once at the end). */
typedef struct jctx {
  bool failed;
} jctx_t;

static json_object *jadd(jctx_t *x, json_object *o, const char *key, json_object *v)
{
  if (!o || json_object_object_add(o, key, v) != 0) {
    x->failed = true;
    json_object_put(v);
    return NULL;
  }
  return v;
}

/* NaN and infinities are not JSON: null, the "not known" of the schema. */
static void jnum(jctx_t *x, json_object *o, const char *key, double v)
{
  json_object *n = isfinite(v) ? json_object_new_double(v) : NULL;
  if (isfinite(v) && !n)
    x->failed = true;
  jadd(x, o, key, n);
}

static void jstr(jctx_t *x, json_object *o, const char *key, const char *v)
{
  json_object *n = json_object_new_string(v);
  if (!n)
    x->failed = true;
  jadd(x, o, key, n);
}

static void jbool(jctx_t *x, json_object *o, const char *key, bool v)
{
  jadd(x, o, key, json_object_new_boolean(v));
}

static void jint(jctx_t *x, json_object *o, const char *key, uint64_t v)
{
  json_object *n = json_object_new_uint64(v);
  if (!n)
    x->failed = true;
  jadd(x, o, key, n);
}

static json_object *jobj(jctx_t *x, json_object *parent, const char *key)
{
  json_object *o = json_object_new_object();
  if (!o)
    x->failed = true;
  return o && parent ? jadd(x, parent, key, o) : o;
}

static json_object *jarr(jctx_t *x, json_object *parent, const char *key)
{
  json_object *a = json_object_new_array();
  if (!a)
    x->failed = true;
  return a ? jadd(x, parent, key, a) : NULL;
}

static void jpush(jctx_t *x, json_object *a, json_object *v)
{
  if (!a || !v || json_object_array_add(a, v) != 0) {
    x->failed = true;
    json_object_put(v);
  }
}

static const char *input_name(scene_input_t in)
{
  switch (in) {
  case SCENE_NEVER: return "never received";
  case SCENE_USABLE: return "usable";
  case SCENE_REJECTED: return "rejected";
  }
  return "?";
}

static void render_levels(jctx_t *x, json_object *o, const pv_pipeline_t *p)
{
  json_object *a = jarr(x, o, "levels");
  for (size_t k = 0; k < p->n; k++) {
    const pv_level_t *l = &p->level[k];
    json_object *j = json_object_new_object();
    jnum(x, j, "h_agl_m", l->h_agl_m);
    jstr(x, j, "state", l->state == PV_LEVEL_REACHED  ? "reached"
                        : l->state == PV_LEVEL_PASSED ? "passed"
                                                      : "not_reached");
    if (l->state == PV_LEVEL_REACHED) {
      double lat, lon;
      scene_enu_to_ll(p->origin_lat_deg, p->origin_lon_deg, p->origin_alt_m, l->east_m,
                      l->north_m, l->h_agl_m, &lat, &lon);
      jnum(x, j, "lat", lat);
      jnum(x, j, "lon", lon);
      jnum(x, j, "radius_m", l->radius_m);
      jnum(x, j, "safe_time_s", l->safe_time_s);
      jnum(x, j, "earliest_time_s", l->earliest_time_s);
      json_object *ca = jarr(x, j, "containment");
      for (size_t c = 0; c < l->n_contain; c++) {
        const pv_containment_t *r = &l->contain[c];
        json_object *e = json_object_new_object();
        jnum(x, e, "probability", r->probability);
        jnum(x, e, "radius_m", r->radius_m);
        /* a bound not formed is null, never a figure */
        jnum(x, e, "radius_lo_m", r->lo_state == PV_BOUND_FORMED ? r->radius_lo_m : (double)NAN);
        jnum(x, e, "radius_hi_m", r->hi_state == PV_BOUND_FORMED ? r->radius_hi_m : (double)NAN);
        jpush(x, ca, e);
      }
    } else if (l->state == PV_LEVEL_PASSED) {
      jnum(x, j, "passed_time_s", l->passed_time_s);
    }
    jpush(x, a, j);
  }
}

static void render_body(jctx_t *x, json_object *a, const scene_t *s, const scene_body_t *b,
                        double now)
{
  json_object *o = json_object_new_object();
  jstr(x, o, "name", b->name);
  char buf[SCENE_WHY_LEN + 64];
  const char *why = scene_body_why(s, b, now, buf, sizeof buf);
  jstr(x, o, "state", why ? "no_data" : "ok");
  jadd(x, o, "reason", why ? json_object_new_string(why) : NULL);
  jstr(x, o, "pipeline_input", input_name(b->pipe_in));
  if (!why) {
    const pv_pipeline_t *p = &b->pipe;
    jint(x, o, "seq", p->seq);
    jnum(x, o, "t_origin_utc_s", p->t_origin_utc_s);
    jnum(x, o, "valid_from_utc_s", p->valid_from_utc_s);
    jnum(x, o, "age_s", now - p->valid_from_utc_s);
    json_object *org = jobj(x, o, "origin");
    jnum(x, org, "lat", p->origin_lat_deg);
    jnum(x, org, "lon", p->origin_lon_deg);
    jnum(x, org, "alt_m", p->origin_alt_m);
    json_object *land = jobj(x, o, "expected_landing");
    double lat, lon;
    scene_enu_to_ll(p->origin_lat_deg, p->origin_lon_deg, p->origin_alt_m, p->exp_land_east_m,
                    p->exp_land_north_m, 0.0, &lat, &lon);
    jnum(x, land, "lat", lat);
    jnum(x, land, "lon", lon);
    jnum(x, land, "time_s", p->exp_land_time_s);
    jnum(x, o, "latest_landing_time_s", p->latest_land_time_s);
    render_levels(x, o, p);
  } else {
    jadd(x, o, "levels", NULL);
  }
  if (b->track_in == SCENE_USABLE) {
    json_object *t = jobj(x, o, "track");
    jnum(x, t, "t_utc_s", b->track.t_utc_s);
    jnum(x, t, "age_s", now - b->track.t_utc_s);
    jnum(x, t, "lat", b->track.lat_deg);
    jnum(x, t, "lon", b->track.lon_deg);
    jnum(x, t, "alt_m", b->track.alt_m);
    jnum(x, t, "h_agl_m", b->track.alt_m - s->site_alt_m);
    jnum(x, t, "vel_east_mps", b->track.vel_east_mps);
    jnum(x, t, "vel_north_mps", b->track.vel_north_mps);
    jnum(x, t, "vel_up_mps", b->track.vel_up_mps);
  } else {
    jadd(x, o, "track", NULL);
  }
  jadd(x, o, "track_reason",
       b->track_in == SCENE_REJECTED ? json_object_new_string(b->track_why) : NULL);
  jpush(x, a, o);
}

static void render_route(jctx_t *x, json_object *o, const scene_heli_t *h)
{
  if (h->route_in != SCENE_USABLE) {
    jadd(x, o, "route", NULL);
    jadd(x, o, "route_reason", h->route_in == SCENE_REJECTED
                                   ? json_object_new_string(h->route_why) : NULL);
    return;
  }
  const scene_route_t *r = &h->route;
  json_object *j = jobj(x, o, "route");
  jstr(x, j, "status", r->status == SCENE_ROUTE_OK     ? "ok"
                       : r->status == SCENE_ROUTE_NONE ? "none"
                                                       : "no_data");
  jstr(x, j, "text", r->text);
  jint(x, j, "seq", r->seq);
  if (r->status == SCENE_ROUTE_OK) {
    jbool(x, j, "from_helicopter", r->from_helicopter);
    json_object *st = jobj(x, j, "start"), *ld = jobj(x, j, "landing");
    jnum(x, st, "lat", r->start_lat_deg);
    jnum(x, st, "lon", r->start_lon_deg);
    jnum(x, ld, "lat", r->landing_lat_deg);
    jnum(x, ld, "lon", r->landing_lon_deg);
    jnum(x, j, "heading_deg", r->heading_deg);
    jnum(x, j, "depart_time_s", r->depart_time_s);
    jnum(x, j, "arrive_time_s", r->arrive_time_s);
    jnum(x, j, "margin_expected_s", r->margin_expected_s);
  }
  jadd(x, o, "route_reason", NULL);
}

static void render_heli(jctx_t *x, json_object *a, const scene_t *s, const scene_heli_t *h,
                        double now)
{
  json_object *o = json_object_new_object();
  jstr(x, o, "id", h->id);
  char buf[SCENE_WHY_LEN + 64];
  const char *why = scene_heli_why(s, h, now, buf, sizeof buf);
  jstr(x, o, "verdict", why ? "NO_DATA" : scene_verdict_name(h->adv.overall));
  jadd(x, o, "reason", why ? json_object_new_string(why) : NULL);
  if (h->state_in == SCENE_USABLE) {
    json_object *p = jobj(x, o, "position");
    jnum(x, p, "lat", h->state.lat_deg);
    jnum(x, p, "lon", h->state.lon_deg);
    jnum(x, p, "alt_m", h->state.alt_m);
    jnum(x, p, "h_agl_m", h->state.alt_m - s->site_alt_m);
    jnum(x, p, "t_utc_s", h->state.t_utc_s);
    jnum(x, p, "age_s", now - h->state.t_utc_s);
  } else {
    jadd(x, o, "position", NULL);
  }
  jnum(x, o, "escape_heading_deg", why ? (double)NAN : h->adv.escape_heading_deg);
  char defn[64];
  jadd(x, o, "definition",
       why ? NULL : json_object_new_string(pv_definition_name(&h->adv.definition, defn,
                                                              sizeof defn)));
  json_object *bs = jarr(x, o, "bodies");
  if (!why)
    for (size_t k = 0; k < h->adv.n; k++) {
      const scene_advice_t *b = &h->adv.body[k];
      json_object *j = json_object_new_object();
      jstr(x, j, "body", b->body);
      jstr(x, j, "verdict", scene_verdict_name(b->verdict));
      jstr(x, j, "reason", b->reason);
      jnum(x, j, "time_until_safe_s", b->time_until_safe_s);
      jnum(x, j, "distance_m", b->distance_m);
      jnum(x, j, "radius_m", b->radius_m);
      jnum(x, j, "margin_m", b->margin_m);
      jnum(x, j, "escape_heading_deg", b->escape_heading_deg);
      jpush(x, bs, j);
    }
  if (h->adv_in == SCENE_USABLE) {
    jint(x, o, "advisory_seq", h->adv.seq);
    jnum(x, o, "advisory_age_s", now - h->adv.t_utc_s);
  }
  render_route(x, o, h);
  jpush(x, a, o);
}

static void render_node(jctx_t *x, json_object *a, const scene_node_t *n, double mono_s)
{
  json_object *o = json_object_new_object();
  jstr(x, o, "node", n->node);
  double age = mono_s - n->heard_mono_s;
  jnum(x, o, "heard_s_ago", age);
  jbool(x, o, "lost", !(age <= SCENE_NODE_LOST_S));
  jstr(x, o, "health", n->health);
  jstr(x, o, "clock", n->clock);
  jnum(x, o, "t_utc_s", n->t_utc_s);
  jint(x, o, "accepted", n->accepted);
  jint(x, o, "written", n->written);
  jint(x, o, "write_failed", n->write_failed);
  json_object *r = jarr(x, o, "rejected");
  uint64_t total = 0;
  for (size_t i = 0; i < n->n_rejects; i++) {
    json_object *j = json_object_new_object();
    jstr(x, j, "reason", n->reject[i].reason);
    jint(x, j, "count", n->reject[i].count);
    total += n->reject[i].count;
    jpush(x, r, j);
  }
  jint(x, o, "rejected_total", total);
  jstr(x, o, "detail", n->detail);
  jpush(x, a, o);
}

fp_status_t scene_render(const scene_t *s, const scene_clock_t *c, uint64_t seq, char **out,
                         size_t *len, fp_error_t *err)
{
  jctx_t x = { false };
  double now = c->now_utc_s;
  json_object *root = json_object_new_object();
  if (!root)
    return fp_fail(err, FP_ERR_NOMEM, "situation snapshot: out of memory");
  jstr(&x, root, "schema", "fp.situation/1");
  jint(&x, root, "seq", seq);
  json_object *clk = jobj(&x, root, "clock");
  jnum(&x, clk, "now_utc_s", now);
  jnum(&x, clk, "scale", c->scale);
  jstr(&x, clk, "desc", c->desc);
  json_object *mi = jobj(&x, root, "mission");
  jstr(&x, mi, "name", s->mission);
  jnum(&x, mi, "working_h_agl_m", s->working_h_agl_m);
  jnum(&x, mi, "level_step_m", s->level_step_m);
  json_object *dec = jobj(&x, mi, "decision");
  jstr(&x, dec, "pipeline", s->decision_containment ? "containment" : "envelope");
  jnum(&x, dec, "probability", s->decision_probability);
  jnum(&x, mi, "max_age_s", s->max_age_s);
  json_object *site = jobj(&x, mi, "site");
  jstr(&x, site, "name", s->site_name);
  jnum(&x, site, "lat", s->site_lat_deg);
  jnum(&x, site, "lon", s->site_lon_deg);
  jnum(&x, site, "alt_m", s->site_alt_m);

  json_object *alive = jobj(&x, root, "alive");
  jbool(&x, alive, "predictor", s->predictor_alive);
  jbool(&x, alive, "safety_monitor", s->monitor_alive);
  jbool(&x, alive, "route_planner", s->planner_alive);
  json_object *nd = jarr(&x, root, "no_data_reasons");
  if (!s->predictor_alive)
    jpush(&x, nd, json_object_new_string("predictor lost (FlightPipeline liveliness)"));
  if (!s->monitor_alive)
    jpush(&x, nd, json_object_new_string("safety monitor lost (SafetyAdvisory liveliness)"));
  jbool(&x, root, "no_data", !s->predictor_alive || !s->monitor_alive);

  /* the age of the newest pipeline the display holds */
  double newest = NAN;
  for (size_t k = 0; k < s->n_bodies; k++)
    if (s->body[k].pipe_in == SCENE_USABLE &&
        (isnan(newest) || s->body[k].pipe.valid_from_utc_s > newest))
      newest = s->body[k].pipe.valid_from_utc_s;
  jnum(&x, root, "data_age_s", now - newest);

  json_object *bodies = jarr(&x, root, "bodies");
  for (size_t k = 0; k < s->n_bodies; k++)
    render_body(&x, bodies, s, &s->body[k], now);
  json_object *helis = jarr(&x, root, "helicopters");
  for (int i = 0; i < SCENE_MAX_HELIS; i++)
    if (s->heli[i].id[0] != '\0')
      render_heli(&x, helis, s, &s->heli[i], now);
  json_object *nodes = jarr(&x, root, "nodes");
  for (size_t i = 0; i < s->n_nodes; i++)
    render_node(&x, nodes, &s->node[i], c->mono_s);

  size_t n = 0;
  const char *text = x.failed ? NULL
                     : json_object_to_json_string_length(root, JSON_C_TO_STRING_PLAIN, &n);
  char *copy_text = text ? malloc(n + 1) : NULL;
  if (copy_text)
    memcpy(copy_text, text, n + 1);
  json_object_put(root);
  if (!copy_text)
    return fp_fail(err, FP_ERR_NOMEM, "situation snapshot: out of memory");
  *out = copy_text;
  *len = n;
  return FP_OK;
}
