/*
 * fp_tail_study: the containment radii at the ground over seeds, against a
 * reference JSON of `predictor offline` (docs/model.md, "Tails").
 *
 *   fp_tail_study REF.json [N] [TAIL_FRACTION] [TAIL_WIDEN] [SEEDS] [H] [CONTROL]
 *
 * REF.json: a `predictor offline` JSON, or a .txt of fp_reference's radii
 * at the site (tests/data/reference_containment.txt).
 * H: the level's height above the site (default 0, the ground); CONTROL:
 * 1 (default, the mission's) or 0: the containment's control variate on or
 * off (docs/model.md, "Tails: a control variate").
 *
 * Per body and probability: RMS and mean relative error of the radius,
 * how many of the seeds' intervals cover the reference radius and how many
 * form both bounds; the capsule's expected-landing RMS error; the least
 * effective sample size.  The default mission, f0 rqmc.
 */
#define _POSIX_C_SOURCE 200809L
#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/text.h"
#include "traj/pipeline.h"

static double jd(json_object *o, const char *k)
{
  json_object *v = NULL;
  return json_object_object_get_ex(o, k, &v) && v ? json_object_get_double(v) : (double)NAN;
}

static const char *usage_text =
    "usage: fp_tail_study REF [N] [TAIL_FRACTION] [TAIL_WIDEN] [SEEDS] [H] [CONTROL]\n"
    "  the containment radii at level H (m above the site, default 0) of the default\n"
    "  mission over seeds 1..SEEDS (default 20) at N samples (default 500), against REF:\n"
    "  a `predictor offline` JSON or fp_reference's radii at the site (.txt); CONTROL 0:\n"
    "  the control variate off (docs/model.md, \"Tails\")\n";

/* A positional number, or exit 2 naming it. */
static double number(const char *arg, const char *what, double lo, double hi)
{
  double v;
  if (!fp_parse_double(arg, lo, hi, &v)) {
    fprintf(stderr, "fp_tail_study: %s '%s' is not a number in [%g, %g]\n%s", what, arg, lo, hi,
            usage_text);
    exit(2);
  }
  return v;
}

int main(int argc, char **argv)
{
  if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
    fputs(usage_text, stdout);
    return 0;
  }
  if (argc < 2 || argc > 8 || argv[1][0] == '-') {
    if (argc >= 2 && argv[1][0] == '-')
      fprintf(stderr, "fp_tail_study: unknown option '%s'\n", argv[1]);
    fputs(usage_text, stderr);
    return 2;
  }
  for (int i = 2; i < argc; i++) {
    static const char *what[] = { "", "", "N", "TAIL_FRACTION", "TAIL_WIDEN", "SEEDS", "H",
                                  "CONTROL" };
    static const double lo[] = { 0, 0, 3, 0, 1, 1, 0, 0 }, hi[] = { 0, 0, 1e6, 0.9, 10, 1e4, 1e5, 1 };
    number(argv[i], what[i], lo[i], hi[i]);
  }
  /* REF: a `predictor offline` JSON, or fp_reference's radii at the site
   * (a .txt as tests/data/reference_containment.txt: body p radius lo hi) */
  size_t la = strlen(argv[1]);
  bool txt = la > 4 && strcmp(argv[1] + la - 4, ".txt") == 0;
  json_object *ref = txt ? NULL : json_object_from_file(argv[1]);
  FILE *rf = txt ? fopen(argv[1], "r") : NULL;
  if (txt ? !rf : !ref) {
    fprintf(stderr, "fp_tail_study: cannot read %s\n", argv[1]);
    return 1;
  }
  int n = argc > 2 ? atoi(argv[2]) : 500;
  double alpha = argc > 3 ? atof(argv[3]) : -1.0, lambda = argc > 4 ? atof(argv[4]) : -1.0;
  int seeds = argc > 5 ? atoi(argv[5]) : 20;
  double h_level = argc > 6 ? atof(argv[6]) : 0.0;
  static mission_t m;
  static traj_scenario_t s;
  fp_error_t err;
  if (traj_scenario_load(NULL, &m, &s, &err) != FP_OK) {
    fprintf(stderr, "fp_tail_study: %s\n", err.msg);
    return 1;
  }
  pipe_request_t rq = pipe_request_from_mission(&m);
  rq.samples = n;
  if (alpha >= 0.0)
    rq.tail_fraction = alpha;
  if (lambda >= 1.0)
    rq.tail_widen = lambda;
  if (argc > 7)
    rq.containment_control = atoi(argv[7]) != 0;
  int nc = rq.n_containment;
  /* reference: radii at the ground level, expected landing */
  double rref[TRAJ_MAX_BODIES][MISSION_MAX_CONTAINMENT], lref[TRAJ_MAX_BODIES][2];
  json_object *bodies = NULL;
  if (ref)
    json_object_object_get_ex(ref, "bodies", &bodies);
  int nb = bodies ? (int)json_object_array_length(bodies) : txt ? s.n_bodies : 0;
  if (txt) {
    if (h_level != 0.0) {
      fprintf(stderr, "fp_tail_study: %s holds radii at the site only\n", argv[1]);
      return 2;
    }
    for (int b = 0; b < nb; b++) {
      lref[b][0] = lref[b][1] = NAN; /* the landing is not in the file */
      for (int k = 0; k < nc; k++)
        rref[b][k] = NAN;
    }
    char line[256], name[64];
    double pr, rr, lo, hi;
    while (fgets(line, sizeof line, rf))
      if (line[0] != '#' && sscanf(line, "%63s %lf %lf %lf %lf", name, &pr, &rr, &lo, &hi) == 5)
        for (int b = 0; b < nb; b++)
          for (int k = 0; k < nc; k++)
            if (strcmp(name, s.body[b].name) == 0 && pr == rq.containment_p[k])
              rref[b][k] = rr;
    fclose(rf);
  }
  for (int b = 0; !txt && b < nb && b < TRAJ_MAX_BODIES; b++) {
    json_object *jb = json_object_array_get_idx(bodies, (size_t)b), *el, *lv, *c;
    json_object_object_get_ex(jb, "expected_landing", &el);
    lref[b][0] = jd(el, "east_m");
    lref[b][1] = jd(el, "north_m");
    json_object_object_get_ex(jb, "levels", &lv);
    json_object *lj = NULL;
    for (size_t i = 0; i < json_object_array_length(lv); i++)
      if (fabs(jd(json_object_array_get_idx(lv, i), "h_agl_m") - h_level) < 1e-6)
        lj = json_object_array_get_idx(lv, i);
    if (!lj || !json_object_object_get_ex(lj, "containment", &c)) {
      fprintf(stderr, "fp_tail_study: %s has no reached level at %g m for body %d\n", argv[1],
              h_level, b);
      return 1;
    }
    for (int k = 0; k < nc; k++) {
      rref[b][k] = NAN;
      for (size_t i = 0; i < json_object_array_length(c); i++)
        if (jd(json_object_array_get_idx(c, i), "probability") == rq.containment_p[k])
          rref[b][k] = jd(json_object_array_get_idx(c, i), "radius_m");
    }
  }
  pipe_t *p = pipe_create(&s, &m, n, m.pipeline.threads, &err);
  if (!p) {
    fprintf(stderr, "fp_tail_study: %s\n", err.msg);
    return 1;
  }
  double se2[TRAJ_MAX_BODIES][MISSION_MAX_CONTAINMENT] = { { 0 } };
  double emax[TRAJ_MAX_BODIES][MISSION_MAX_CONTAINMENT] = { { 0 } };
  double sum[TRAJ_MAX_BODIES][MISSION_MAX_CONTAINMENT] = { { 0 } };
  int cover[TRAJ_MAX_BODIES][MISSION_MAX_CONTAINMENT] = { { 0 } };
  int formed[TRAJ_MAX_BODIES][MISSION_MAX_CONTAINMENT] = { { 0 } };
  double land2[TRAJ_MAX_BODIES] = { 0 }, ess_min = INFINITY, relw = 0.0;
  for (int seed = 1; seed <= seeds; seed++) {
    rq.seed = (unsigned long)seed;
    const pipe_result_t *r;
    if (pipe_compute(p, &rq, &r, &err) != FP_OK) {
      fprintf(stderr, "fp_tail_study: %s\n", err.msg);
      return 1;
    }
    for (int b = 0; b < r->n_bodies && b < nb; b++) {
      const pipe_body_t *pb = &r->body[b];
      double de = pb->exp_land_east_m - lref[b][0], dn = pb->exp_land_north_m - lref[b][1];
      land2[b] += de * de + dn * dn;
      ess_min = fmin(ess_min, pb->effective_samples);
      relw = fmax(relw, pb->effective_samples / (double)(r->samples - 2));
      const pipe_level_t *l = &pb->level[0];
      for (size_t i = 0; i < pb->n_levels; i++)
        if (fabs(pb->level[i].h_agl_m - h_level) < 1e-6)
          l = &pb->level[i];
      for (int k = 0; k < nc; k++) {
        const pipe_containment_t *o = &l->containment[k];
        double e = o->radius_m / rref[b][k] - 1.0;
        se2[b][k] += e * e;
        emax[b][k] = fabs(e) > emax[b][k] ? fabs(e) : emax[b][k];
        sum[b][k] += e;
        bool f = !o->no_lower && !o->no_upper;
        formed[b][k] += f;
        cover[b][k] += f && o->radius_lo_m <= rref[b][k] && rref[b][k] <= o->radius_hi_m;
      }
    }
  }
  printf("N = %d, tail_fraction %g, tail_widen %g, %d seeds, level %g m, control variate %s; "
         "least effective samples %.1f\n", n, rq.tail_fraction, rq.tail_widen, seeds, h_level,
         rq.containment_control ? "on" : "off", ess_min);
  printf("%-8s %7s %9s %9s %8s %8s %7s %9s\n", "body", "p", "ref m", "RMS %", "mean %", "max %",
         "formed", "covered");
  for (int b = 0; b < nb; b++) {
    for (int k = 0; k < nc; k++)
      printf("%-8s %7g %9.1f %9.2f %8.2f %8.2f %4d/%d %6d/%d\n", s.body[b].name,
             rq.containment_p[k], rref[b][k], 100.0 * sqrt(se2[b][k] / seeds),
             100.0 * sum[b][k] / seeds, 100.0 * emax[b][k], formed[b][k], seeds, cover[b][k], seeds);
    if (isnan(lref[b][0]))
      printf("%-8s expected landing: not in the reference\n", s.body[b].name);
    else
      printf("%-8s expected landing RMS error %.1f m\n", s.body[b].name,
             sqrt(land2[b] / seeds));
  }
  pipe_destroy(p);
  traj_scenario_destroy(&s);
  if (ref)
    json_object_put(ref);
  return 0;
}
