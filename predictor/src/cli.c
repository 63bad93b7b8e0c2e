/*
 * The predictor's command-line helpers, shared by every command module
 * (nominal.c, offline.c, study.c, bench.c, run.c): loading the mission,
 * the mission summary, option values, the --out checks and JSON output.
 * The command modules call only these and the libraries, never each other.
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include "traj/uncertainty.h"

#include <getopt.h>
#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/fileutil.h"
#include "fp/text.h"
#include "traj/pipeline.h"
#include "traj/sampler.h"

int cli_load(const char *config, mission_t *m, traj_scenario_t *s)
{
  fp_error_t err;
  if (traj_scenario_load(config, m, s, &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  return 0;
}

void cli_print_mission(const mission_t *m, const traj_scenario_t *s)
{
  printf("Mission    %s\n           (%s)\n", m->name, m->source);
  printf("Deployment %.5f N %.5f E, %.0f m MSL (%.0f m above the site), %.1f m/s, "
         "flight path %.1f deg, azimuth %.1f deg\n",
         m->deployment.latitude_deg, m->deployment.longitude_deg, m->deployment.altitude_m,
         traj_height_agl(s, s->y0), m->deployment.speed_mps, m->deployment.flight_path_deg,
         m->deployment.azimuth_deg);
  printf("Site       %s, %.5f N %.5f E, %.0f m MSL\n", m->site.name, m->site.latitude_deg,
         m->site.longitude_deg, m->site.altitude_m);
  printf("Wind       %s (%zu levels%s)\n", m->wind_file, m->wind.n,
         m->wind.has_thermo ? ", with temperature and pressure" : "");
  printf("Model      %s added mass, Earth rotation %s, rtol %g\n",
         m->model.added_mass_form == MISSION_ADDED_MASS_PRINTED ? "eq. (4) as printed"
                                                                 : "consistent",
         m->model.earth_rotation ? "on" : "off", m->integrator.rtol);
  printf("Frame      Up-East-North, origin on the ground below deployment "
         "(east/north in metres)\n");
}

int cli_parse_long(const char *opt, const char *arg, long lo, long hi, long *out)
{
  if (!fp_parse_long(arg, lo, hi, out)) {
    fprintf(stderr, "predictor: %s %s: expected a whole number from %ld to %ld\n", opt, arg,
            lo, hi);
    return 1;
  }
  return 0;
}

int cli_parse_sampler(const char *arg, mission_sampler_t *out)
{
  for (int k = 0; k <= MISSION_SAMPLER_RQMC; k++)
    if (strcmp(arg, samp_name((mission_sampler_t)k)) == 0) {
      *out = (mission_sampler_t)k;
      return 0;
    }
  fprintf(stderr, "predictor: --sampler %s: expected halton, mc or rqmc\n", arg);
  return 1;
}

int cli_check_out(const char *opt, const char *path)
{
  fp_error_t err;
  if (fp_check_output_path(path, &err) != FP_OK) {
    fprintf(stderr, "predictor: %s %s\n", opt, err.msg);
    return 1;
  }
  return 0;
}

json_object *json_num(double v)
{
  return isfinite(v) ? json_object_new_double(v) : NULL; /* NULL serialises as null */
}

int json_write_atomic(const char *path, json_object *root)
{
  json_c_set_serialization_double_format("%.10g", JSON_C_OPTION_THREAD);
  const char *text = json_object_to_json_string_ext(root, JSON_C_TO_STRING_PRETTY |
                                                              JSON_C_TO_STRING_NOSLASHESCAPE);
  fp_error_t err;
  if (fp_write_file_atomic(path, text, strlen(text), &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  return 0;
}

void cli_apply_method(mission_t *m, mission_estimator_t method)
{
  m->pipeline.method = method;
  if (method == MISSION_ESTIMATOR_PAPER)
    m->pipeline.sampler = MISSION_SAMPLER_HALTON;
}

int cli_parse_method(const char *arg, mission_estimator_t *out)
{
  for (int k = 0; k <= MISSION_ESTIMATOR_PAPER; k++)
    if (strcmp(arg, unc_method_name((mission_estimator_t)k)) == 0) {
      *out = (mission_estimator_t)k;
      return 0;
    }
  fprintf(stderr, "predictor: --method %s: expected f0 or paper\n", arg);
  return 1;
}

int cli_next_option(int argc, char **argv, const char *shortopts, const struct option *opts,
                    cli_mission_opts_t *o)
{
  int c;
  while ((c = getopt_long(argc, argv, shortopts, opts, NULL)) == 'c' || c == 'm') {
    if (c == 'c')
      o->config = optarg;
    else if (cli_parse_method(optarg, &o->method))
      return CLI_BAD_VALUE;
    else
      o->method_set = true;
  }
  return c;
}

int cli_mission_load(const cli_mission_opts_t *o, mission_t *m, traj_scenario_t *s)
{
  if (cli_load(o->config, m, s) != 0)
    return 1;
  if (o->method_set)
    cli_apply_method(m, o->method);
  return 0;
}

/* A number in (0, hi] for option opt. */
static int parse_positive(const char *opt, const char *arg, double hi, const char *unit,
                          double *out)
{
  char *end;
  double v = strtod(arg, &end);
  if (*arg == '\0' || *end != '\0' || !(v > 0.0 && v <= hi)) {
    fprintf(stderr, "predictor: %s %s: expected a number above 0 and at most %g%s\n", opt, arg,
            hi, unit);
    return 1;
  }
  *out = v;
  return 0;
}

int cli_adaptive_option(int c, const char *arg, cli_adaptive_t *a)
{
  switch (c) {
  case 'X': return parse_positive("--target-rel-ci", arg, 1.0, "", &a->target_rel_ci) ? -1 : 1;
  case 'B': return parse_positive("--budget", arg, 86400.0, " s", &a->budget_s) ? -1 : 1;
  case 'M':
    return cli_parse_long("--max-samples", arg, FP_SAMPLES_MIN, FP_SAMPLES_MAX, &a->max_samples)
               ? -1 : 1;
  case 'P': {
    char *end;
    double v = strtod(arg, &end);
    if (*arg == '\0' || *end != '\0' || !(v > 0.0 && v < 1.0)) {
      fprintf(stderr, "predictor: --target-probability %s: expected a probability strictly "
              "between 0 and 1\n", arg);
      return -1;
    }
    a->probability = v;
    return 1;
  }
  default: return 0;
  }
}

void cli_apply_adaptive(mission_t *m, const cli_adaptive_t *a)
{
  if (!isnan(a->target_rel_ci))
    m->pipeline.target_rel_ci = a->target_rel_ci;
  if (!isnan(a->probability))
    m->pipeline.target_probability = a->probability;
  if (!isnan(a->budget_s))
    m->pipeline.time_budget_s = a->budget_s;
  if (a->max_samples > 0)
    m->pipeline.max_samples = (int)a->max_samples;
}

void cli_print_adaptive(const struct pipe_result *r)
{
  const pipe_adaptive_t *ad = &r->adaptive;
  if (!ad->on)
    return;
  char where[160] = "no reached level";
  if (ad->body >= 0)
    snprintf(where, sizeof where, "%s at %.0f m", r->body[ad->body].name, ad->h_agl_m);
  printf("\nadaptive sample size: %d samples in %d batch%s; the %g containment radius's "
         "relative half-width %.4f (worst: %s) against the target %.4f: %s (stopped: %s)\n",
         r->samples, ad->rounds, ad->rounds == 1 ? "" : "es", ad->probability,
         ad->rel_half_width, where, ad->target_rel_ci, ad->met ? "met" : "NOT met",
         pipe_stop_name(ad->stop));
}

int cli_check_adaptive(const mission_t *m, const cli_adaptive_t *a, long samples)
{
  int n = samples > 0 ? (int)samples : m->pipeline.samples;
  if (m->pipeline.target_rel_ci > 0.0 && m->pipeline.max_samples > 0 &&
      m->pipeline.max_samples < n) {
    fprintf(stderr, "predictor: %s = %d is below %s = %d\n",
            a->max_samples > 0 ? "--max-samples" : "pipeline.max_samples",
            m->pipeline.max_samples, samples > 0 ? "--samples" : "pipeline.samples", n);
    return 1;
  }
  return 0;
}
