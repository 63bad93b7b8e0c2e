/* The route study (see route/route.h). */
#include "route/route.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

static const double deg = 3.14159265358979323846 / 180.0;

double route_risk_printed(double ae, double an, double be, double bn, const double (*p)[2],
                          size_t np, int n)
{
  if (n < 2)
    n = 2;
  if (n % 2)
    n++;
  double len = hypot(be - ae, bn - an), h = len / n, sum = 0.0;
  for (int i = 0; i <= n; i++) {
    double f = (double)i / n, e = ae + f * (be - ae), no = an + f * (bn - an), d = 0.0;
    for (size_t k = 0; k < np; k++)
      d += hypot(e - p[k][0], no - p[k][1]); /* Zou 2024, eq. (17): d2 + d3 */
    double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += w * d;
  }
  return sum * h / 3.0;
}

double route_risk_samples(double se, double sn, double le, double ln, double t0, double v,
                          const route_crossing_t *const *cross, const size_t *n_cross,
                          size_t n_sets, double sep)
{
  double len = hypot(le - se, ln - sn), t1 = t0 + len / v;
  double ue = len > 0.0 ? (le - se) / len : 0.0, un = len > 0.0 ? (ln - sn) / len : 0.0;
  double risk = 0.0;
  for (size_t k = 0; k < n_sets; k++) {
    double p = 0.0;
    for (size_t j = 0; j < n_cross[k]; j++) {
      const route_crossing_t *x = &cross[k][j];
      double a = fmax(x->t_in_s, t0), b = fmin(x->t_out_s, t1);
      if (a > b)
        continue;
      /* the helicopter's closest moment to the crossing point within [a, b] */
      double tc = t0 + ((x->east_m - se) * ue + (x->north_m - sn) * un) / v;
      tc = fmin(fmax(tc, a), b);
      double s = (tc - t0) * v;
      if (hypot(se + s * ue - x->east_m, sn + s * un - x->north_m) <= sep)
        p += x->weight;
    }
    risk += p;
  }
  return risk;
}

/* Far root s >= 0 of |L + s u - C| = R, or -1 when the ray misses. */
static double exit_distance(double le, double ln, double ue, double un, const route_circle_t *c)
{
  double de = le - c->east_m, dn = ln - c->north_m;
  double b = de * ue + dn * un, cc = de * de + dn * dn - c->radius_m * c->radius_m;
  double disc = b * b - cc;
  if (disc < 0.0)
    return -1.0;
  double s = -b + sqrt(disc);
  return s >= 0.0 ? s : -1.0;
}

/* Distance along the segment S -> L at which it first is inside circle c
 * (0 when S is inside or on it), or -1 when it never is, ignoring a touch
 * within end_tol_m of L.  *inside: S strictly inside. */
static double entry_offset(double se, double sn, double le, double ln, const route_circle_t *c,
                           double end_tol_m, bool *inside)
{
  double len = hypot(le - se, ln - sn);
  double de = se - c->east_m, dn = sn - c->north_m;
  *inside = hypot(de, dn) < c->radius_m - 1e-6;
  if (len == 0.0)
    return hypot(de, dn) <= c->radius_m ? 0.0 : -1.0;
  double ue = (le - se) / len, un = (ln - sn) / len;
  double b = de * ue + dn * un, cc = de * de + dn * dn - c->radius_m * c->radius_m;
  double disc = b * b - cc;
  if (disc <= 0.0)
    return -1.0;
  double s1 = -b - sqrt(disc), s2 = -b + sqrt(disc);
  if (s2 <= 0.0 || s1 >= len - end_tol_m)
    return -1.0;
  return fmax(s1, 0.0);
}

static const char *body_name(const route_input_t *in, size_t k, char *buf, size_t len)
{
  if (k < ROUTE_MAX_BODIES && in->name[k])
    snprintf(buf, len, "%s", in->name[k]);
  else
    snprintf(buf, len, "body %zu", k);
  return buf;
}

/* Both risks of a timed candidate. */
static void add_risks(const route_input_t *in, route_candidate_t *out)
{
  double parts[ROUTE_MAX_BODIES][2];
  size_t np = 0;
  for (size_t k = 1; k < in->n; k++) {
    parts[np][0] = in->c[k].east_m;
    parts[np][1] = in->c[k].north_m;
    np++;
  }
  out->risk_printed = route_risk_printed(out->start_east_m, out->start_north_m, in->land_east_m,
                                         in->land_north_m, (const double(*)[2])parts, np, 400);
  out->risk_samples = NAN;
  size_t ncr = 0;
  for (size_t k = 1; k < in->n; k++)
    ncr += in->n_cross[k];
  if (ncr > 0)
    out->risk_samples = route_risk_samples(out->start_east_m, out->start_north_m,
                                           in->land_east_m, in->land_north_m, out->depart_s,
                                           in->speed_mps, in->cross + 1, in->n_cross + 1,
                                           in->n - 1, in->separation_m);
}

calm_obs_t route_circle_obs(const route_circle_t *c, double east_m, double north_m,
                            double now_s)
{
  if (!(c->safe_time_s > now_s))
    return (calm_obs_t){ CALM_CLEAR, (double)NAN, (double)NAN };
  double d = hypot(east_m - c->east_m, north_m - c->north_m);
  /* strictly inside: on the circle the transit may start (entry_offset) */
  if (d < c->radius_m - 1e-6)
    return (calm_obs_t){ CALM_INSIDE, d - c->radius_m, c->radius_m };
  return (calm_obs_t){ CALM_OUTSIDE, d - c->radius_m, c->radius_m };
}

void route_hold(calm_hold_t *h, const calm_release_t *rel, double t_origin_utc_s,
                const route_circle_t *const *before, route_input_t *in)
{
  for (size_t k = 0; k < in->n && k < ROUTE_MAX_BODIES; k++) {
    in->held[k] = false;
    in->release_m[k] = calm_release_margin(rel, in->c[k].radius_m);
    if (!in->from_heli)
      continue;
    calm_obs_t now = route_circle_obs(&in->c[k], in->heli_east_m, in->heli_north_m, in->now_s);
    calm_obs_t then;
    const route_circle_t *b = before ? before[k] : NULL;
    if (b)
      then = route_circle_obs(b, in->heli_east_m, in->heli_north_m, in->now_s);
    in->held[k] = calm_step(h, k, rel, &t_origin_utc_s, &now, b ? &then : NULL) != CALM_AS_SEEN;
  }
}

/* The candidate, with its risks only when asked (they cost most); grow_m
 * (NULL: none) widens each body's circle by grow_m[k] for the departure's
 * timing only (route_calm_depart), not for the start point nor "inside",
 * and for the transit never past the start point. */
static void candidate(const route_input_t *in, double bearing_deg, route_candidate_t *out,
                      bool risks, const double *grow_m)
{
  memset(out, 0, sizeof *out);
  out->risk_printed = out->risk_samples = NAN;
  out->bearing_deg = fmod(bearing_deg + 360.0, 360.0);
  double ue = sin(bearing_deg * deg), un = cos(bearing_deg * deg);
  /* the outer boundary of the union along this ray: the farthest exit */
  double s = 0.0;
  for (size_t k = 0; k < in->n; k++)
    s = fmax(s, exit_distance(in->land_east_m, in->land_north_m, ue, un, &in->c[k]));
  out->start_east_m = in->land_east_m + s * ue;
  out->start_north_m = in->land_north_m + s * un;
  out->distance_m = s;
  out->heading_deg = fmod(out->bearing_deg + 180.0, 360.0);
  out->flight_time_s = s / in->speed_mps;
  /* The transit from the helicopter, leaving now or as soon as it enters no
   * pipeline before that body's safe time (the capsule's too; touching the
   * union's boundary at the start point is allowed). */
  double at_start = -INFINITY;
  out->held_by = 0;
  if (in->from_heli) {
    out->transit_distance_m = hypot(out->start_east_m - in->heli_east_m,
                                    out->start_north_m - in->heli_north_m);
    out->transit_time_s = out->transit_distance_m / in->speed_mps;
    double t0 = in->now_s;
    for (size_t k = 0; k < in->n; k++) {
      calm_obs_t o = route_circle_obs(&in->c[k], in->heli_east_m, in->heli_north_m, in->now_s);
      if (o.seen == CALM_INSIDE || (in->held[k] && o.seen == CALM_OUTSIDE)) {
        char nm[33];
        const char *held = o.seen == CALM_OUTSIDE ? "held " : "";
        snprintf(out->why, sizeof out->why, "the helicopter is %sinside the %s pipeline at "
                 "the working altitude %.0f s before its safe time: follow the safety "
                 "advisory", held, body_name(in, k, nm, sizeof nm),
                 in->c[k].safe_time_s - in->now_s);
        if (o.seen == CALM_OUTSIDE) {
          size_t len = strlen(out->why);
          snprintf(out->why + len, sizeof out->why - len, " (%.0f m outside it, released "
                   "beyond %.0f m)", o.margin_m, in->release_m[k]);
        }
        return;
      }
      bool inside;
      route_circle_t ck = in->c[k];
      if (grow_m) /* never past the start, which lies on the union's boundary */
        ck.radius_m += fmin(grow_m[k], fmax(0.0, hypot(out->start_east_m - ck.east_m,
                                                       out->start_north_m - ck.north_m) -
                                                     ck.radius_m));
      double e = entry_offset(in->heli_east_m, in->heli_north_m, out->start_east_m,
                              out->start_north_m, &ck, 1.0, &inside);
      if (e < 0.0 || in->c[k].safe_time_s <= in->now_s + e / in->speed_mps)
        continue;
      t0 = fmax(t0, in->c[k].safe_time_s - e / in->speed_mps);
    }
    out->transit_depart_s = t0;
    at_start = t0 + out->transit_time_s;
  }
  /* The route: not before the capsule can no longer be at the working
   * altitude, nor before the helicopter is at the start point, nor (unless
   * the paper's rule is asked for) so early that it enters a part's
   * pipeline before that part's safe time. */
  out->depart_s = in->c[0].safe_time_s;
  if (at_start > out->depart_s) {
    out->depart_s = at_start;
    out->held_by = -1;
  }
  for (size_t k = 1; !in->paper_rule && k < in->n; k++) {
    bool inside;
    route_circle_t ck = in->c[k];
    ck.radius_m += grow_m ? grow_m[k] : 0.0;
    double e = entry_offset(out->start_east_m, out->start_north_m, in->land_east_m,
                            in->land_north_m, &ck, 0.0, &inside);
    if (e >= 0.0 && in->c[k].safe_time_s - e / in->speed_mps > out->depart_s) {
      out->depart_s = in->c[k].safe_time_s - e / in->speed_mps;
      out->held_by = (int)k;
    }
  }
  if (!isfinite(out->depart_s)) {
    char nm[33];
    snprintf(out->why, sizeof out->why, "the %s is never safe at the working altitude",
             body_name(in, (size_t)out->held_by, nm, sizeof nm));
    return;
  }
  out->rule_depart_s = out->depart_s;
  out->arrive_s = out->depart_s + out->flight_time_s;
  out->margin_expected_s = in->expected_landing_s - out->arrive_s;
  if (risks)
    add_risks(in, out);
  out->valid = true;
}

void route_candidate(const route_input_t *in, double bearing_deg, route_candidate_t *out)
{
  candidate(in, bearing_deg, out, true, NULL);
}

bool route_plan(const route_input_t *in, route_candidate_t *best, route_candidate_t *due_east)
{
  route_candidate(in, 90.0, due_east);
  double step = in->step_deg > 0.0 ? in->step_deg : 0.5;
  int n = (int)ceil(360.0 / step - 1e-9);
  route_candidate_t c;
  memset(best, 0, sizeof *best);
  /* the earliest arrival first, without the risks ... */
  double t_best = INFINITY;
  for (int i = 0; i < n; i++) {
    candidate(in, i * step, &c, false, NULL);
    if (c.valid)
      t_best = fmin(t_best, c.arrive_s);
    else if (isinf(t_best))
      *best = c; /* the last reason while nothing is valid */
  }
  if (isinf(t_best))
    return false;
  /* ... then among the equally early, the lower sample risk, then the lower
   * printed risk */
  bool found = false;
  for (int i = 0; i < n; i++) {
    candidate(in, i * step, &c, false, NULL);
    if (!c.valid || c.arrive_s > t_best + 1e-9)
      continue;
    add_risks(in, &c);
    double rs = isnan(c.risk_samples) ? 0.0 : c.risk_samples;
    double brs = found && !isnan(best->risk_samples) ? best->risk_samples : 0.0;
    if (!found || rs < brs || (rs == brs && c.risk_printed < best->risk_printed)) {
      *best = c;
      found = true;
    }
  }
  return found;
}

route_change_t route_change(route_shown_t *ref, int status, bool ok, double distance_m,
                            double bearing_deg, double arrive_s)
{
  bool direct = ok && distance_m < 1.0;
  bool same_path = ref->have && ref->status == status && ref->direct == direct &&
                   (!ok || direct ||
                    fabs(remainder(bearing_deg - ref->bearing_deg, 360.0)) < ROUTE_REROUTE_DEG);
  bool retimed = ok && fabs(arrive_s - ref->arrive_s) >= ROUTE_RETIME_S;
  if (same_path && !retimed)
    return ROUTE_CHANGE_NONE;
  route_change_t c = same_path ? ROUTE_CHANGE_RETIMED
                     : ref->have ? ROUTE_CHANGE_REROUTED : ROUTE_CHANGE_FIRST;
  *ref = (route_shown_t){ true, status, direct, bearing_deg, arrive_s };
  return c;
}

const char *route_choice_name(route_choice_t c)
{
  switch (c) {
  case ROUTE_CHOICE_FIRST: return "first";
  case ROUTE_CHOICE_KEPT: return "kept";
  case ROUTE_CHOICE_INVALID: return "replaced, the kept one no longer keeps the rules";
  case ROUTE_CHOICE_BETTER: return "replaced by one arriving earlier by the margin";
  case ROUTE_CHOICE_NONE: return "none";
  }
  return "unknown";
}

route_choice_t route_choose(const route_input_t *in, double kept_bearing_deg,
                            double keep_margin_s, route_candidate_t *out,
                            route_candidate_t *best, route_candidate_t *due_east)
{
  route_choice_t choice;
  if (!route_plan(in, best, due_east))
    choice = ROUTE_CHOICE_NONE;
  else if (isnan(kept_bearing_deg))
    choice = ROUTE_CHOICE_FIRST;
  else {
    route_candidate(in, kept_bearing_deg, out);
    if (!out->valid)
      choice = ROUTE_CHOICE_INVALID;
    else if (best->arrive_s <= out->arrive_s - keep_margin_s)
      choice = ROUTE_CHOICE_BETTER;
    else
      return ROUTE_CHOICE_KEPT;
  }
  *out = *best;
  return choice;
}

bool route_calm_depart(const route_input_t *in, route_choice_t choice, double kept_bearing_deg,
                       double kept_depart_s, double keep_margin_s, route_candidate_t *out)
{
  out->depart_kept = false;
  /* none, another path (route_change()'s reroute), or the rule's departure
   * at or after the kept one (the kept one would be unsafe): the rule's, at
   * once */
  if (choice == ROUTE_CHOICE_NONE || choice == ROUTE_CHOICE_FIRST || !out->valid ||
      !isfinite(kept_depart_s) || !(kept_depart_s > out->depart_s) ||
      !(fabs(remainder(out->bearing_deg - kept_bearing_deg, 360.0)) < ROUTE_REROUTE_DEG))
    return false;
  /* earlier by the rule: offered only when it still holds on every circle
   * grown by its release margin, and is then earlier by keep_margin_s */
  route_candidate_t g;
  candidate(in, out->bearing_deg, &g, false, in->release_m);
  double d = kept_depart_s;
  if (g.valid && g.depart_s <= kept_depart_s - keep_margin_s) {
    d = fmax(g.depart_s, out->depart_s); /* never before the rule's (g holds it anyway) */
    out->held_by = g.held_by;
  } else
    out->depart_kept = true;
  if (d == out->depart_s)
    return false;
  out->depart_s = d;
  out->arrive_s = d + out->flight_time_s;
  out->margin_expected_s = in->expected_landing_s - out->arrive_s;
  add_risks(in, out);
  return true;
}

const char *route_input_from_pipelines(const pv_pipeline_t *const *p, const char *const *names,
                                       size_t n, double h_work_m, double margin_m,
                                       double margin_s, const pv_definition_t *def,
                                       route_crossing_t (*store)[PV_MAX_CROSSINGS],
                                       route_input_t *in, size_t *bad)
{
  memset(in, 0, sizeof *in);
  *bad = 0;
  if (n == 0 || n > ROUTE_MAX_BODIES)
    return "no bodies, or more than the route planner holds";
  const pv_pipeline_t *cap = p[0];
  for (size_t k = 0; k < n; k++) {
    *bad = k;
    if (!p[k])
      return "no pipeline";
    /* plans have no time origin (NaN): the same "none" for every body */
    bool same_t0 = p[k]->t_origin_utc_s == cap->t_origin_utc_s ||
                   (isnan(p[k]->t_origin_utc_s) && isnan(cap->t_origin_utc_s));
    if (p[k]->origin_lat_deg != cap->origin_lat_deg ||
        p[k]->origin_lon_deg != cap->origin_lon_deg || !same_t0)
      return "the pipelines have different frames or time origins";
  }
  *bad = 0;
  if (!(fabs(cap->exp_land_east_m) <= PV_MAX_ABS_M && fabs(cap->exp_land_north_m) <= PV_MAX_ABS_M &&
        fabs(cap->exp_land_time_s) <= PV_MAX_ABS_S && fabs(cap->latest_land_time_s) <= PV_MAX_ABS_S))
    return "the capsule's expected landing is not finite or out of range";
  in->n = n;
  in->land_east_m = cap->exp_land_east_m;
  in->land_north_m = cap->exp_land_north_m;
  in->expected_landing_s = cap->exp_land_time_s;
  in->latest_landing_s = cap->latest_land_time_s;
  for (size_t k = 0; k < n; k++) {
    *bad = k;
    in->name[k] = names ? names[k] : NULL;
    const double hs[3] = { h_work_m, h_work_m - ROUTE_BAND_M, h_work_m + ROUTE_BAND_M };
    pv_level_t lv[3];
    int nr = 0;
    for (int i = 0; i < 3; i++) {
      const char *why = pv_at_height_by(p[k], hs[i], def, &lv[i]);
      if (why)
        return why;
      if (lv[i].state == PV_LEVEL_REACHED)
        lv[nr++] = lv[i];
    }
    if (nr == 0) {
      /* passed or never reached here: nothing to keep out of */
      in->c[k] = (route_circle_t){ in->land_east_m, in->land_north_m, 0.0, -(double)INFINITY };
      continue;
    }
    route_circle_t c = { lv[0].east_m, lv[0].north_m, 0.0, -(double)INFINITY };
    for (int i = 0; i < nr; i++) {
      c.radius_m = fmax(c.radius_m, hypot(lv[i].east_m - c.east_m, lv[i].north_m - c.north_m) +
                                        lv[i].radius_m);
      c.safe_time_s = fmax(c.safe_time_s, lv[i].safe_time_s);
    }
    c.radius_m += margin_m;
    c.safe_time_s += margin_s;
    in->c[k] = c;
    if (k > 0 && store && fabs(p[k]->crossing_h_agl_m - h_work_m) < 1e-6) {
      for (size_t j = 0; j < p[k]->n_cross && j < PV_MAX_CROSSINGS; j++) {
        const pv_crossing_t *x = &p[k]->cross[j];
        store[k][j] = (route_crossing_t){ x->t_in_s, x->t_out_s, x->east_m, x->north_m,
                                          x->weight };
      }
      in->cross[k] = store[k];
      in->n_cross[k] = p[k]->n_cross;
    }
  }
  *bad = 0;
  return NULL;
}

const char *route_input_from_mission(const pv_pipeline_t *const *p, const char *const *names,
                                     size_t n, const mission_t *m, const pv_definition_t *def,
                                     route_crossing_t (*store)[PV_MAX_CROSSINGS],
                                     route_input_t *in, size_t *bad)
{
  const char *why = route_input_from_pipelines(p, names, n, m->route.working_h_agl_m,
                                               ROUTE_MARGIN_M, ROUTE_MARGIN_S, def, store, in,
                                               bad);
  if (why)
    return why;
  in->speed_mps = m->route.speed_kmh / 3.6;
  in->step_deg = m->route.step_deg;
  in->separation_m = m->route.separation_m;
  return NULL;
}
