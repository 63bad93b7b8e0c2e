/* fp_monitor --timeline (timeline.h). */
#include "timeline.h"
#include "fp/text.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

static const char *verdict_name(fp_SafetyVerdict v)
{
  switch (v) {
  case fp_SAFE_BY_TIME: return "safe by time";
  case fp_SAFE_BY_DISTANCE: return "safe by distance";
  case fp_AT_RISK: return "AT RISK";
  case fp_NO_DATA: return "NO DATA";
  }
  return "?";
}

static const char *route_name(fp_RouteStatus s)
{
  switch (s) {
  case fp_ROUTE_OK: return "ROUTE";
  case fp_ROUTE_NONE: return "NO ROUTE";
  case fp_ROUTE_NO_DATA: return "NO DATA";
  }
  return "?";
}

void tl_init(tl_state_t *s, FILE *out)
{
  memset(s, 0, sizeof *s);
  s->out = out;
  s->origin_utc_s = (double)NAN;
}

/* The time stamp of an event at UTC t: T+ after deployment when known. */
static void stamp(const tl_state_t *s, double t_utc_s)
{
  if (!isfinite(t_utc_s))
    fprintf(s->out, "%12s  ", "(no time)");
  else if (isfinite(s->origin_utc_s))
    fprintf(s->out, "T%+9.1f s  ", t_utc_s - s->origin_utc_s);
  else
    fprintf(s->out, "%12s  ", "before dep.");
}

static tl_body_t *body_slot(tl_state_t *s, const char *name)
{
  for (size_t k = 0; k < s->n_bodies; k++)
    if (strcmp(s->body[k].name, name) == 0)
      return &s->body[k];
  if (s->n_bodies == TL_MAX_BODIES)
    return NULL;
  tl_body_t *b = &s->body[s->n_bodies++];
  fp_strcpy(b->name, sizeof b->name, name);
  return b;
}

static tl_heli_t *heli_slot(tl_state_t *s, const char *id)
{
  for (size_t k = 0; k < s->n_helis; k++)
    if (strcmp(s->heli[k].id, id) == 0)
      return &s->heli[k];
  if (s->n_helis == TL_MAX_HELIS) {
    s->dropped++;
    return NULL;
  }
  tl_heli_t *h = &s->heli[s->n_helis++];
  fp_strcpy(h->id, sizeof h->id, id);
  return h;
}

/* The level at the working altitude, or NULL. */
static const fp_PipelineLevel *working_level(const fp_FlightPipeline *p)
{
  for (uint32_t j = 0; j < p->levels._length; j++)
    if (fabs(p->levels._buffer[j].h_agl_m - p->crossing_h_agl_m) < 0.5)
      return &p->levels._buffer[j];
  return NULL;
}

/* Whether update p of body b tells something the last one shown did not. */
static bool news(const tl_body_t *b, const fp_FlightPipeline *p, const fp_PipelineLevel *w)
{
  if (!b->printed || b->status != p->status)
    return true;
  if (p->status != fp_PIPELINE_OK)
    return false; /* the same failure again */
  if (!w)
    return false;
  if (w->state != b->state)
    return true;
  if (!(p->valid_from_utc_s - b->at_utc_s < TL_QUIET_S))
    return true;
  return w->state == fp_LEVEL_REACHED &&
         (!(fabs(w->radius_m - b->radius_m) <= TL_RADIUS_REL * b->radius_m) ||
          !(fabs(w->safe_time_s - b->safe_time_s) <= TL_SAFE_S));
}

void tl_pipeline(tl_state_t *s, const fp_FlightPipeline *p)
{
  tl_body_t *b = body_slot(s, p->body);
  if (!b || (b->seen && b->seq == p->seq))
    return; /* the once-a-second repeat of a pipeline already shown */
  b->seen = 1;
  b->seq = p->seq;
  b->updates++;
  if (p->status == fp_PIPELINE_OK && isfinite(p->t_origin_utc_s))
    s->origin_utc_s = p->t_origin_utc_s;
  const fp_PipelineLevel *w = working_level(p);
  if (!news(b, p, w))
    return;
  b->printed = 1;
  b->shown++;
  b->status = p->status;
  b->at_utc_s = p->valid_from_utc_s;
  if (w) {
    b->state = w->state;
    b->radius_m = w->radius_m;
    b->safe_time_s = w->safe_time_s;
  }
  stamp(s, p->valid_from_utc_s);
  fprintf(s->out, "%-8s pipeline #%llu ", p->body, (unsigned long long)p->seq);
  if (p->status != fp_PIPELINE_OK) {
    fprintf(s->out, "%s: %s\n", p->status == fp_PIPELINE_FAILED ? "FAILED" : "NO DATA",
            p->status_text);
    return;
  }
  if (p->track_seq)
    fprintf(s->out, "(track %u) ", p->track_seq);
  else
    fprintf(s->out, "(%s) ", isfinite(p->t_origin_utc_s) ? "deployment" : "plan");
  double now_s = isfinite(p->t_origin_utc_s) ? p->valid_from_utc_s - p->t_origin_utc_s
                                             : (double)NAN;
  if (!w)
    fprintf(s->out, "at %.0f m: no level", p->crossing_h_agl_m);
  else if (w->state == fp_LEVEL_PASSED)
    fprintf(s->out, "at %.0f m: passed at T+%.1f s", w->h_agl_m, w->passed_time_s);
  else if (w->state == fp_LEVEL_NOT_REACHED)
    fprintf(s->out, "at %.0f m: never reached", w->h_agl_m);
  else {
    fprintf(s->out, "at %.0f m: R %.2f km, safe at T+%.1f s", w->h_agl_m, w->radius_m / 1000.0,
            w->safe_time_s);
    if (isfinite(now_s))
      fprintf(s->out, " (in %.0f s)", fmax(0.0, w->safe_time_s - now_s));
  }
  fprintf(s->out, "; landing T+%.1f s at (%.2f, %.2f) km\n", p->expected_landing_time_s,
          p->expected_landing_east_m / 1000.0, p->expected_landing_north_m / 1000.0);
}

/* Close helicopter h's current verdict period at t. */
static void close_period(tl_heli_t *h, double t_utc_s)
{
  double d = t_utc_s - h->since_utc_s;
  if (!(d > 0))
    d = 0;
  if (h->verdict == fp_AT_RISK)
    h->at_risk_s += d;
  else if (h->verdict == fp_NO_DATA)
    h->no_data_s += d;
}

void tl_advisory(tl_state_t *s, const fp_SafetyAdvisory *a)
{
  tl_heli_t *h = heli_slot(s, a->helicopter_id);
  if (!h)
    return;
  if (isfinite(a->t_utc_s) && a->t_utc_s > h->last_utc_s)
    h->last_utc_s = a->t_utc_s;
  if (h->have_verdict && h->verdict == a->overall)
    return;
  if (h->have_verdict) {
    close_period(h, a->t_utc_s);
    h->changes++;
  }
  h->have_verdict = 1;
  h->verdict = a->overall;
  h->since_utc_s = a->t_utc_s;
  if (a->overall == fp_AT_RISK)
    h->at_risk_periods++;
  else if (a->overall == fp_NO_DATA)
    h->no_data_periods++;
  stamp(s, a->t_utc_s);
  fprintf(s->out, "%-8s %s", a->helicopter_id, verdict_name(a->overall));
  if (isfinite(a->h_agl_m))
    fprintf(s->out, " at %.0f m", a->h_agl_m);
  if (a->overall == fp_AT_RISK && isfinite(a->escape_heading_deg))
    fprintf(s->out, ": fly %.0f deg", a->escape_heading_deg);
  for (uint32_t k = 0; k < a->bodies._length; k++) {
    const fp_BodyAdvice *b = &a->bodies._buffer[k];
    if (b->verdict == fp_AT_RISK && b->margin_m > 0) /* held by the calm rule */
      fprintf(s->out, " | %s held: outside by %.0f m, safe in %.0f s", b->body, b->margin_m,
              b->time_until_safe_s);
    else if (b->verdict == fp_AT_RISK)
      fprintf(s->out, " | %s inside by %.0f m, safe in %.0f s", b->body, -b->margin_m,
              b->time_until_safe_s);
    else if (b->verdict == fp_NO_DATA)
      fprintf(s->out, " | %s: %s", b->body, b->reason);
  }
  fputc('\n', s->out);
}

/* The answers per sample: every route counts, before its change is judged
 * (a sample's answers are consecutive: the planner answers samples in
 * their order, and re-answers only the last one). */
static void count_answer(tl_heli_t *h, const fp_SearchRoute *r)
{
  const unsigned both = (1u << fp_ROUTE_OK) | (1u << fp_ROUTE_NONE);
  unsigned bit = 1u << ((unsigned)r->status & 7u);
  if (h->route_samples == 0 || r->t_utc_s != h->route_sample_utc_s) {
    h->route_samples++;
    h->route_sample_utc_s = r->t_utc_s;
    h->route_seen = bit;
    h->route_again = 0;
    return;
  }
  if (!h->route_again)
    h->route_multi++;
  h->route_again = 1;
  if ((h->route_seen & both) != both && ((h->route_seen | bit) & both) == both)
    h->route_both++;
  h->route_seen |= bit;
}

void tl_route(tl_state_t *s, const fp_SearchRoute *r)
{
  tl_heli_t *h = heli_slot(s, r->helicopter_id);
  if (!h)
    return;
  count_answer(h, r);
  bool ok = r->status == fp_ROUTE_OK;
  route_change_t c = route_change(&h->route, (int)r->status, ok, r->route.distance_m,
                                  r->route.bearing_deg, r->route.arrive_time_s);
  if (c == ROUTE_CHANGE_NONE)
    return;
  h->route_changes += c == ROUTE_CHANGE_REROUTED;
  h->route_retimes += c == ROUTE_CHANGE_RETIMED;
  bool direct = h->route.direct; /* the bearing means nothing then */
  stamp(s, r->t_utc_s);
  fprintf(s->out, "%-8s route %s", r->helicopter_id, route_name(r->status));
  if (direct)
    fprintf(s->out, ": no pipeline left around the landing point: leave T+%.0f s, fly "
            "straight to it, arrive T+%.0f s (%.0f s %s the expected landing)",
            r->transit_depart_time_s, r->route.arrive_time_s, fabs(r->margin_expected_s),
            r->margin_expected_s >= 0 ? "before" : "after");
  else if (ok)
    fprintf(s->out, ": start %.0f deg from the landing point, depart T+%.0f s, fly %.0f deg, "
            "arrive T+%.0f s (%.0f s %s the expected landing)", r->route.bearing_deg,
            r->route.depart_time_s, r->route.heading_deg, r->route.arrive_time_s,
            fabs(r->margin_expected_s), r->margin_expected_s >= 0 ? "before" : "after");
  else
    fprintf(s->out, ": %s", r->status_text);
  fputc('\n', s->out);
}

void tl_summary(const tl_state_t *s)
{
  fprintf(s->out, "%-10s %8s %8s %10s %8s %10s %8s %8s  %s\n", "helicopter", "changes",
          "AT RISK", "at risk s", "NO DATA", "no data s", "reroutes", "re-timed", "last verdict");
  for (size_t k = 0; k < s->n_helis; k++) {
    tl_heli_t h = s->heli[k];
    if (h.have_verdict)
      close_period(&h, h.last_utc_s);
    fprintf(s->out, "%-10s %8u %8u %10.0f %8u %10.0f %8u %8u  %s\n", h.id, h.changes,
            h.at_risk_periods, h.at_risk_s, h.no_data_periods, h.no_data_s,
            h.route_changes, h.route_retimes,
            h.have_verdict ? verdict_name(h.verdict) : "(no advisory)");
  }
  unsigned n = 0, multi = 0, both = 0;
  for (size_t k = 0; k < s->n_helis; k++) {
    n += s->heli[k].route_samples;
    multi += s->heli[k].route_multi;
    both += s->heli[k].route_both;
  }
  if (n) {
    /* the answers per sample (docs/topics.md, "Calm routes") */
    fprintf(s->out, "%-10s %14s %18s %19s\n", "helicopter", "route samples",
            "answered > once", "ROUTE and NO ROUTE");
    for (size_t k = 0; k < s->n_helis; k++)
      if (s->heli[k].route_samples)
        fprintf(s->out, "%-10s %14u %18u %19u\n", s->heli[k].id, s->heli[k].route_samples,
                s->heli[k].route_multi, s->heli[k].route_both);
    fprintf(s->out, "%-10s %14u %18u %19u\n", "all", n, multi, both);
  }
  if (s->dropped)
    fprintf(s->out, "(%llu samples of helicopters beyond the first %d not followed)\n",
            s->dropped, TL_MAX_HELIS);
}

void tl_body_summary(const tl_state_t *s)
{
  for (size_t k = 0; k < s->n_bodies; k++)
    fprintf(s->out, "%-8s %llu pipeline updates, %llu shown above\n", s->body[k].name,
            s->body[k].updates, s->body[k].shown);
}
