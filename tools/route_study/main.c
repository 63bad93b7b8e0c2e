/*
 * fp_route_study: the search-route study of Zou 2024 section 3 for a mission
 * (the embedded default unless --config), offline: every body's pipeline
 * from the deployment state, the candidate starts on the union of the
 * pipelines at the working altitude, the best route against the due-east
 * start, with the risk of eq. (17) as printed and the sample-based risk,
 * and the gain stated as the paper states it (its optimum N 1.6 deg E,
 * 4.2 km, 59 s; due east: risk +116 %, time x2.4).
 *   fp_route_study [--config FILE] [--samples N] [--csv FILE]
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fp/clock.h"
#include "fp/fileutil.h"
#include "fp/limits.h"
#include "fp/mission.h"
#include "fp/text.h"
#include "route/route.h"
#include "traj/pipeline.h"

static const char *usage_text =
    "usage: fp_route_study [--config FILE] [--samples N] [--csv FILE]\n"
    "  --csv FILE   every candidate direction: bearing, valid, distance, time,\n"
    "               both risks\n";

/* "N 1.6 deg E" style for a compass bearing. */
static void quadrant(double b, char *out, size_t len)
{
  b = fmod(b + 360.0, 360.0);
  if (b <= 90.0)
    snprintf(out, len, "N %.1f deg E", b);
  else if (b <= 180.0)
    snprintf(out, len, "S %.1f deg E", 180.0 - b);
  else if (b <= 270.0)
    snprintf(out, len, "S %.1f deg W", b - 180.0);
  else
    snprintf(out, len, "N %.1f deg W", 360.0 - b);
}

static void print_leg(const char *what, const route_candidate_t *c, const route_input_t *in)
{
  char q[32];
  quadrant(c->bearing_deg, q, sizeof q);
  printf("%-22s %-14s %6.2f km %5.1f s  leave %4.0f s (%s)  arrive %4.0f s (%3.0f s %s the "
         "expected landing)  eq.17 %.3e m^2  sample risk %.4f\n",
         what, q, c->distance_m / 1e3, c->flight_time_s, c->depart_s,
         c->held_by < 0 ? "the helicopter" : in->name[c->held_by], c->arrive_s, fabs(c->margin_expected_s),
         c->margin_expected_s >= 0.0 ? "before" : "after", c->risk_printed, c->risk_samples);
}

int main(int argc, char **argv)
{
  static const struct option opts[] = {
    { "config", required_argument, NULL, 'c' }, { "samples", required_argument, NULL, 'n' },
    { "csv", required_argument, NULL, 'o' },    { "help", no_argument, NULL, 'h' },
    { NULL, 0, NULL, 0 },
  };
  const char *config = NULL, *csv = NULL;
  long samples = 0;
  int c;
  while ((c = getopt_long(argc, argv, "c:n:o:h", opts, NULL)) != -1) {
    switch (c) {
    case 'c': config = optarg; break;
    case 'o': csv = optarg; break;
    case 'n':
      if (!fp_parse_long(optarg, FP_SAMPLES_MIN, FP_SAMPLES_MAX, &samples)) {
        fprintf(stderr, "fp_route_study: --samples %s: expected %d to %d\n", optarg,
                FP_SAMPLES_MIN, FP_SAMPLES_MAX);
        return 2;
      }
      break;
    case 'h': printf("%s", usage_text); return 0;
    default: fprintf(stderr, "%s", usage_text); return 2;
    }
  }
  static mission_t m;
  fp_error_t err;
  if (mission_load(config, &m, &err) != FP_OK) {
    fprintf(stderr, "fp_route_study: %s\n", err.msg);
    return 1;
  }
  if (samples)
    m.pipeline.samples = (int)samples;
  static traj_scenario_t s;
  pipe_t *p = NULL;
  const pipe_result_t *r = NULL;
  if (traj_scenario_create(&s, &m, &err) != FP_OK ||
      !(p = pipe_create(&s, &m, m.pipeline.samples, m.pipeline.threads, &err))) {
    fprintf(stderr, "fp_route_study: %s\n", err.msg);
    return 1;
  }
  pipe_request_t rq = pipe_request_from_mission(&m);
  if (pipe_compute(p, &rq, &r, &err) != FP_OK) {
    fprintf(stderr, "fp_route_study: %s\n", err.msg);
    return 1;
  }
  double hw = m.route.working_h_agl_m;
  size_t j = (size_t)lround(hw / m.pipeline.level_step_m);
  route_input_t in;
  memset(&in, 0, sizeof in);
  in.n = (size_t)(r->n_bodies < ROUTE_MAX_BODIES ? r->n_bodies : ROUTE_MAX_BODIES);
  static route_crossing_t cross[ROUTE_MAX_BODIES][FP_SAMPLES_MAX];
  static pipe_crossing_t pc[FP_SAMPLES_MAX];
  printf("%s, N = %d, working altitude %.0f m above the site, %.0f km/h\n\n", m.name,
         r->samples, hw, m.route.speed_kmh);
  printf("pipelines at the working altitude (after deployment):\n");
  for (size_t k = 0; k < in.n; k++) {
    const pipe_level_t *l = &r->body[k].level[j];
    in.c[k] = (route_circle_t){ l->east_m, l->north_m, l->radius_m, l->safe_time_s };
    in.name[k] = r->body[k].name;
    printf("  %-8s centre (%7.0f, %7.0f) m  radius %6.0f m  safe time %5.0f s\n",
           r->body[k].name, l->east_m, l->north_m, l->radius_m, l->safe_time_s);
    if (k == 0)
      continue;
    size_t n = pipe_crossings(p, (int)k, hw, pc, FP_SAMPLES_MAX);
    for (size_t i = 0; i < n; i++)
      cross[k][i] = (route_crossing_t){ pc[i].t_in_s, pc[i].t_out_s, pc[i].east_m,
                                        pc[i].north_m, pc[i].weight };
    in.cross[k] = cross[k];
    in.n_cross[k] = n;
  }
  in.land_east_m = r->body[0].exp_land_east_m;
  in.land_north_m = r->body[0].exp_land_north_m;
  in.expected_landing_s = r->body[0].exp_land_time_s;
  in.latest_landing_s = r->body[0].latest_landing_time_s;
  in.speed_mps = m.route.speed_kmh / 3.6;
  in.step_deg = m.route.step_deg;
  in.separation_m = m.route.separation_m;
  printf("  capsule expected landing (%.0f, %.0f) m at %.0f s, latest %.0f s\n\n",
         in.land_east_m, in.land_north_m, in.expected_landing_s, in.latest_landing_s);

  /* written to a temporary name, put in place when complete (fp_commit_file) */
  char csv_tmp[4200] = "";
  if (csv)
    snprintf(csv_tmp, sizeof csv_tmp, "%s.tmp", csv);
  FILE *fc = csv ? fopen(csv_tmp, "w") : NULL;
  if (csv && !fc) {
    perror(csv_tmp);
    return 1;
  }
  if (fc)
    fprintf(fc, "rule,bearing_deg,valid,distance_m,flight_time_s,depart_s,arrive_s,"
                "risk_printed_m2,risk_samples\n");
  static const char *rule_name[2] = {
    "the rule: no part's pipeline before its safe time (departure waits)",
    "the paper's reading: leave at the capsule's safe time, parts only scored",
  };
  int rc = 0;
  for (int rule = 0; rule < 2; rule++) {
    in.paper_rule = rule == 1;
    route_candidate_t best, east, least, cand;
    bool ok = route_plan(&in, &best, &east);
    bool any = false;
    for (double b = 0.0; b < 360.0 - 1e-9; b += in.step_deg) {
      route_candidate(&in, b, &cand);
      if (fc)
        fprintf(fc, "%s,%.2f,%d,%.1f,%.2f,%.2f,%.2f,%.6e,%.6f\n", rule ? "paper" : "rule",
                cand.bearing_deg, cand.valid, cand.distance_m, cand.flight_time_s,
                cand.depart_s, cand.arrive_s, cand.risk_printed, cand.risk_samples);
      if (cand.valid && (!any || cand.risk_samples < least.risk_samples ||
                         (cand.risk_samples == least.risk_samples &&
                          cand.arrive_s < least.arrive_s))) {
        least = cand;
        any = true;
      }
    }
    printf("%s (separation %.0f m):\n", rule_name[rule], in.separation_m);
    if (!ok) {
      printf("  no valid route: %s\n\n", best.why);
      rc = 1;
      continue;
    }
    print_leg("  best (earliest)", &best, &in);
    print_leg("  lowest sample risk", &least, &in);
    print_leg("  due east", &east, &in);
    printf("  due east against the best: eq. (17) risk %+.0f %%, flight time x%.2f, arrival "
           "%+.0f s\n\n", 100.0 * (east.risk_printed / best.risk_printed - 1.0),
           east.flight_time_s / best.flight_time_s, east.arrive_s - best.arrive_s);
  }
  if (fc) {
    if (fclose(fc) != 0) {
      fprintf(stderr, "fp_route_study: %s: cannot write\n", csv_tmp);
      remove(csv_tmp);
      return 1;
    }
    if (fp_commit_file(csv_tmp, csv, &err) != FP_OK) {
      fprintf(stderr, "fp_route_study: %s\n", err.msg);
      return 1;
    }
  }
  /* the cost of one plan as the route planner makes it (the rule, N crossings) */
  in.paper_rule = false;
  double ms[31];
  for (int i = 0; i < 31; i++) {
    route_candidate_t best, east;
    double a = fp_mono_s();
    route_plan(&in, &best, &east);
    ms[i] = (fp_mono_s() - a) * 1e3;
  }
  for (int i = 1; i < 31; i++)
    for (int k = i; k > 0 && ms[k] < ms[k - 1]; k--) {
      double t = ms[k];
      ms[k] = ms[k - 1];
      ms[k - 1] = t;
    }
  printf("one route plan (%zu directions, %zu + %zu crossings): median %.2f ms over 31 runs "
         "(min %.2f, max %.2f)\n\n", (size_t)(360.0 / in.step_deg + 0.5), in.n_cross[1],
         in.n_cross[2], ms[15], ms[0], ms[30]);
  printf("paper (Zou 2024 section 3): best N 1.6 deg E, 4.2 km, 59 s, arriving 24 s before "
         "the nominal landing; due east risk +116 %%, time x2.4\n");
  pipe_destroy(p);
  traj_scenario_destroy(&s);
  return rc;
}
