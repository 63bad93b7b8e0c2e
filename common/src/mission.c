/*
 * Mission configuration loading and validation (see fp/mission.h).
 * Reads into a scratch mission_t and copies it out only when everything,
 * including the wind file, has been read and validated.
 */
#include "fp/mission.h"

#include <libconfig.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/cfg.h"
#include "fp/fileutil.h"
#include "fp/geodesy.h"
#include "fp/limits.h"
#include "fp/text.h"

#define NFIELDS(a) (sizeof(a) / sizeof((a)[0]))
#define F_DBL(key, member, req, lo, hi, unit) \
  { key, CFG_DOUBLE, offsetof(mission_t, member), req, lo, hi, unit, 0, NULL }
#define F_INT(key, member, req, lo, hi) \
  { key, CFG_INT, offsetof(mission_t, member), req, lo, hi, "", 0, NULL }
#define F_BOOL(key, member, req) \
  { key, CFG_BOOL, offsetof(mission_t, member), req, 0, 0, NULL, 0, NULL }
#define F_STR(key, member, req, choices) \
  { key, CFG_STRING, offsetof(mission_t, member), req, 0, 0, NULL, \
    sizeof(((mission_t *)0)->member), choices }
#define F_GROUP(key, req) { key, CFG_GROUP, 0, req, 0, 0, NULL, 0, NULL }

static const cfg_field_t top_fields[] = {
  F_STR("name", name, true, NULL),
  F_STR("key", key, false, NULL),
  F_GROUP("site", true),
  F_GROUP("deployment", true),
  F_GROUP("capsule", true),
  F_GROUP("stages", true),
  F_GROUP("parts", false),
  F_GROUP("wind", true),
  F_GROUP("model", false),
  F_GROUP("integrator", false),
  F_GROUP("uncertainty", false),
  F_GROUP("pipeline", false),
  F_GROUP("route", false),
  F_GROUP("decision", false),
};

static const cfg_field_t site_fields[] = {
  F_STR("name", site.name, false, NULL),
  F_DBL("latitude_deg", site.latitude_deg, true, -FP_LAT_MAX_DEG, FP_LAT_MAX_DEG, "deg"),
  F_DBL("longitude_deg", site.longitude_deg, true, -FP_LON_MAX_DEG, FP_LON_MAX_DEG, "deg"),
  F_DBL("altitude_m", site.altitude_m, true, FP_SITE_ALT_MIN_M, FP_SITE_ALT_MAX_M, "m"),
};

static const cfg_field_t deployment_fields[] = {
  F_DBL("latitude_deg", deployment.latitude_deg, true, -FP_LAT_MAX_DEG, FP_LAT_MAX_DEG, "deg"),
  F_DBL("longitude_deg", deployment.longitude_deg, true, -FP_LON_MAX_DEG, FP_LON_MAX_DEG,
        "deg"),
  F_DBL("altitude_m", deployment.altitude_m, true, 0.0, FP_DEPLOY_ALT_MAX_M, "m"),
  F_DBL("speed_mps", deployment.speed_mps, true, 1.0, FP_SPEED_MAX_MPS, "m/s"),
  F_DBL("flight_path_deg", deployment.flight_path_deg, true, -90.0, 30.0, "deg"),
  F_DBL("azimuth_deg", deployment.azimuth_deg, true, 0.0, 360.0, "deg"),
  F_DBL("t_utc_s", deployment.t_utc_s, false, WIND_TIME_MIN_UTC_S, WIND_TIME_MAX_UTC_S, "s"),
};

static const cfg_field_t capsule_fields[] = {
  F_STR("name", capsule.name, false, NULL),
  F_DBL("mass_kg", capsule.mass_kg, true, 0.05, 20000.0, "kg"),
  F_DBL("cds_m2", capsule.cds_m2, true, 0.0, 100.0, "m^2"),
};

static const char *const added_mass_choices[] = { "consistent", "printed", NULL };
static const char *const method_choices[] = { "dormand_prince", "bogacki_shampine", NULL };
_Static_assert(sizeof(mission_added_mass_form_t) == sizeof(int), "enum stored as int");
_Static_assert(sizeof(mission_method_t) == sizeof(int), "enum stored as int");

static const cfg_field_t model_fields[] = {
  F_BOOL("earth_rotation", model.earth_rotation, false),
  { "added_mass_form", CFG_ENUM, offsetof(mission_t, model.added_mass_form), false, 0, 0,
    NULL, 0, added_mass_choices },
};

static const cfg_field_t integrator_fields[] = {
  { "method", CFG_ENUM, offsetof(mission_t, integrator.method), false, 0, 0, NULL, 0,
    method_choices },
  F_DBL("rtol", integrator.rtol, false, 1e-12, 1e-2, ""),
  F_DBL("atol_pos_m", integrator.atol_pos_m, false, 1e-9, 10.0, "m"),
  F_DBL("atol_vel_mps", integrator.atol_vel_mps, false, 1e-10, 1.0, "m/s"),
  F_INT("max_steps", integrator.max_steps, false, 100, 10000000),
  F_DBL("max_descent_s", integrator.max_descent_s, false, 10.0, 86400.0, "s"),
};

#define U_DBL(key, f, hi, unit) \
  { key, CFG_DOUBLE, offsetof(mission_t, three_sigma) + (f) * sizeof(double), false, 0.0, hi, \
    unit, 0, NULL }
static const char *const wind_model_choices[] = { "paper", "sounding", NULL };
_Static_assert(sizeof(mission_wind_model_t) == sizeof(int), "enum stored as int");
static const cfg_field_t uncertainty_fields[] = {
  { "wind_model", CFG_ENUM, offsetof(mission_t, wind_model), false, 0, 0, NULL, 0,
    wind_model_choices },
  U_DBL("altitude_m", MF_ALTITUDE, 3000.0, "m"),
  U_DBL("longitude_deg", MF_LONGITUDE, 0.5, "deg"),
  U_DBL("latitude_deg", MF_LATITUDE, 0.5, "deg"),
  U_DBL("speed_mps", MF_SPEED, 100.0, "m/s"),
  U_DBL("flight_path_deg", MF_FLIGHT_PATH, 30.0, "deg"),
  U_DBL("azimuth_deg", MF_AZIMUTH, 90.0, "deg"),
  U_DBL("mass_kg", MF_MASS, 1000.0, "kg"),
  U_DBL("drag_coeff_rel", MF_DRAG_COEFF, 0.5, ""),
  U_DBL("density_rel", MF_DENSITY, 0.5, ""),
  U_DBL("wind_direction_deg", MF_WIND_DIR, 90.0, "deg"),
  U_DBL("wind_speed_rel", MF_WIND_SPEED, 0.9, ""),
  F_DBL("rate_trend", rate_trend, false, -2.0, 2.0, ""),
  F_DBL("rate_trend_3sigma", rate_trend_3sigma, false, 0.0, 3.0, ""),
  F_BOOL("learn", learn, false),
};

static const char *const sampler_choices[] = { "halton", "mc", "rqmc", NULL };
static const char *const estimator_choices[] = { "f0", "paper", NULL };
_Static_assert(sizeof(mission_estimator_t) == sizeof(int), "enum stored as int");
_Static_assert(sizeof(mission_sampler_t) == sizeof(int), "enum stored as int");
static const cfg_field_t pipeline_fields[] = {
  F_DBL("level_step_m", pipeline.level_step_m, false, 10.0, 5000.0, "m"),
  F_INT("samples", pipeline.samples, false, FP_SAMPLES_MIN, FP_SAMPLES_MAX),
  { "sampler", CFG_ENUM, offsetof(mission_t, pipeline.sampler), false, 0, 0, NULL, 0,
    sampler_choices },
  { "method", CFG_ENUM, offsetof(mission_t, pipeline.method), false, 0, 0, NULL, 0,
    estimator_choices },
  F_INT("seed", pipeline.seed, false, 0, 2147483647),
  F_INT("rqmc_replicates", pipeline.rqmc_replicates, false, 2, 1000),
  F_DBL("coverage_probability", pipeline.coverage_probability, false, 0.5, 1.0, ""),
  { "containment_probabilities", CFG_ARRAY, 0, false, 0, 0, NULL, 0, NULL },
  F_INT("threads", pipeline.threads, false, 1, 16),
  /* the adaptive keys' ranges are open: mission_validate_fields() checks them */
  F_DBL("target_rel_ci", pipeline.target_rel_ci, false, -1e300, 1e300, ""),
  F_DBL("target_probability", pipeline.target_probability, false, -1e300, 1e300, ""),
  F_DBL("time_budget_s", pipeline.time_budget_s, false, -1e300, 1e300, "s"),
  F_INT("max_samples", pipeline.max_samples, false, FP_SAMPLES_MIN, FP_SAMPLES_MAX),
  F_DBL("tail_fraction", pipeline.tail_fraction, false, 0.0, 0.9, ""),
  F_DBL("tail_widen", pipeline.tail_widen, false, 1.0, 10.0, ""),
  F_BOOL("containment_control", pipeline.containment_control, false),
};

static const cfg_field_t route_fields[] = {
  F_DBL("working_h_agl_m", route.working_h_agl_m, false, 100.0, 20000.0, "m"),
  F_DBL("speed_kmh", route.speed_kmh, false, 20.0, 600.0, "km/h"),
  F_DBL("step_deg", route.step_deg, false, 0.01, 10.0, "deg"),
  F_DBL("separation_m", route.separation_m, false, 10.0, 20000.0, "m"),
  F_DBL("keep_margin_s", route.keep_margin_s, false, 0.0, 600.0, "s"),
};

static const char *const decision_choices[] = { "envelope", "containment", NULL };
/* the calm verdicts' release margin: the file's ranges, and check_decision's
 * for a mission built in code */
#define RELEASE_FRACTION_MAX 1.0
#define RELEASE_MIN_M_MAX 10000.0
_Static_assert(sizeof(mission_decision_pipeline_t) == sizeof(int), "enum stored as int");
/* probability's range is checked with the pipeline's list (check_decision) */
static const cfg_field_t decision_fields[] = {
  { "pipeline", CFG_ENUM, offsetof(mission_t, decision.pipeline), false, 0, 0, NULL, 0,
    decision_choices },
  F_DBL("probability", decision.probability, false, -1e300, 1e300, ""),
  F_DBL("release_margin_fraction", decision.release_margin_fraction, false, 0.0,
        RELEASE_FRACTION_MAX, ""),
  F_DBL("release_margin_min_m", decision.release_margin_min_m, false, 0.0, RELEASE_MIN_M_MAX,
        "m"),
};

#define S_DBL(key, member, req, lo, hi, unit) \
  { key, CFG_DOUBLE, offsetof(mission_stage_t, member), req, lo, hi, unit, 0, NULL }
static const cfg_field_t stage_fields[] = {
  { "canopy", CFG_STRING, offsetof(mission_stage_t, canopy), true, 0, 0, NULL,
    MISSION_NAME_LEN, NULL },
  S_DBL("start_s", start_s, true, 0.0, 3600.0, "s"),
  S_DBL("inflated_s", inflated_s, true, 0.0, 3600.0, "s"),
  S_DBL("cds_m2", cds_m2, true, 0.01, 2000.0, "m^2"),
  S_DBL("exponent", exponent, false, 0.1, 12.0, ""),
  S_DBL("d0_m", d0_m, false, 0.0, 100.0, "m"),
  S_DBL("added_mass_coeff", added_mass_coeff, false, 0.0, 2.0, ""),
};

#define P_DBL(key, member, req, lo, hi, unit) \
  { key, CFG_DOUBLE, offsetof(mission_part_t, member), req, lo, hi, unit, 0, NULL }
static const cfg_field_t part_fields[] = {
  { "name", CFG_STRING, offsetof(mission_part_t, name), true, 0, 0, NULL,
    MISSION_NAME_LEN, NULL },
  P_DBL("mass_kg", mass_kg, true, 0.01, 10000.0, "kg"),
  P_DBL("cds_m2", cds_m2, true, 0.001, 2000.0, "m^2"),
  P_DBL("separation_s", separation_s, true, 0.0, 3600.0, "s"),
  P_DBL("d0_m", d0_m, false, 0.0, 100.0, "m"),
  P_DBL("added_mass_coeff", added_mass_coeff, false, 0.0, 2.0, ""),
};

typedef struct wind_opts {
  char file[MISSION_PATH_LEN];
} wind_opts_t;
static const cfg_field_t wind_fields[] = {
  { "file", CFG_STRING, offsetof(wind_opts_t, file), true, 0, 0, NULL, MISSION_PATH_LEN,
    NULL },
};

static fp_status_t mission_validate_fields(const mission_t *m, fp_error_t *err);

/* The mission's groups and their fields: the first N_PLAIN_GROUPS are plain
 * groups read as they are; the rest are lists (stages, parts) or the wind
 * group, read by their own code but named here for messages. */
static const struct { const char *group; const cfg_field_t *f; size_t n; } tables[] = {
  { "site", site_fields, NFIELDS(site_fields) },
  { "deployment", deployment_fields, NFIELDS(deployment_fields) },
  { "capsule", capsule_fields, NFIELDS(capsule_fields) },
  { "model", model_fields, NFIELDS(model_fields) },
  { "integrator", integrator_fields, NFIELDS(integrator_fields) },
  { "uncertainty", uncertainty_fields, NFIELDS(uncertainty_fields) },
  { "pipeline", pipeline_fields, NFIELDS(pipeline_fields) },
  { "route", route_fields, NFIELDS(route_fields) },
  { "decision", decision_fields, NFIELDS(decision_fields) },
  { "stages", stage_fields, NFIELDS(stage_fields) },
  { "parts", part_fields, NFIELDS(part_fields) },
  { "wind", wind_fields, NFIELDS(wind_fields) },
};
#define N_PLAIN_GROUPS 9

/* The field a dotted setting path names ("deployment.speed_mps",
 * "parts.[1].mass_kg", "name"), or NULL. */
static const cfg_field_t *field_of(const char *path)
{
  const char *dot = strchr(path, '.'), *leaf = strrchr(path, '.');
  const cfg_field_t *f = top_fields;
  size_t n = NFIELDS(top_fields);
  if (dot) {
    f = NULL;
    for (size_t i = 0; i < NFIELDS(tables) && !f; i++)
      if (strlen(tables[i].group) == (size_t)(dot - path) &&
          strncmp(path, tables[i].group, (size_t)(dot - path)) == 0) {
        f = tables[i].f;
        n = tables[i].n;
      }
    if (!f)
      return NULL;
  }
  leaf = leaf ? leaf + 1 : path;
  for (size_t k = 0; k < n; k++)
    if (strcmp(f[k].key, leaf) == 0)
      return &f[k];
  return NULL;
}

/* libconfig's refusal as a message naming the offending token, what was
 * expected there and, for a bad value, the key and the kind it takes. */
static fp_status_t syntax_error(const char *text, const char *source, config_t *cfg,
                                fp_error_t *err)
{
  cfg_syntax_t syn;
  if (!cfg_syntax_find(text, &syn)) {
    /* libconfig saw what this reading does not: its words, its line
     * (kept within the file) */
    int lines = 1;
    for (const char *p = text; *p; p++)
      lines += *p == '\n' && p[1] != '\0';
    int line = config_error_line(cfg);
    return fp_fail(err, FP_ERR_SYNTAX, "%s:%d: %s", source, line < lines ? line : lines,
                   config_error_text(cfg));
  }
  const cfg_field_t *f = syn.key[0] ? field_of(syn.key) : NULL;
  if (f && f->kind != CFG_GROUP) {
    const char *kind = f->kind == CFG_DOUBLE ? "a number"
                       : f->kind == CFG_INT  ? "an integer"
                       : f->kind == CFG_BOOL ? "true or false"
                                             : "a \"quoted string\"";
    bool why = strncmp(syn.expected, "expected", 8) != 0; /* e.g. an unclosed string */
    return fp_fail(err, FP_ERR_SYNTAX, "%s:%d: syntax error at '%s': %s takes %s%s%s%s%s%s%s",
                   source, syn.line, syn.token, syn.key, kind,
                   f->unit && *f->unit ? " (" : "", f->unit && *f->unit ? f->unit : "",
                   f->unit && *f->unit ? ")" : "",
                   syn.bare_word && (f->kind == CFG_STRING || f->kind == CFG_ENUM)
                       ? "; words are quoted" : "",
                   why ? "; " : "", why ? syn.expected : "");
  }
  if (!syn.token[0] && strncmp(syn.expected, "expected", 8) == 0)
    return fp_fail(err, FP_ERR_SYNTAX, "%s:%d: syntax error: the file ends here; %s", source,
                   syn.line, syn.expected);
  if (syn.token[0])
    return fp_fail(err, FP_ERR_SYNTAX, "%s:%d: syntax error at '%s': %s", source,
                   syn.line, syn.token, syn.expected);
  return fp_fail(err, FP_ERR_SYNTAX, "%s:%d: syntax error: %s", source, syn.line,
                 syn.expected);
}

static void set_defaults(mission_t *m)
{
  memset(m, 0, sizeof *m);
  snprintf(m->site.name, sizeof m->site.name, "site");
  snprintf(m->key, sizeof m->key, "default"); /* DeploymentEvent.mission accepted */
  snprintf(m->capsule.name, sizeof m->capsule.name, "capsule");
  m->model.earth_rotation = true;
  m->model.added_mass_form = MISSION_ADDED_MASS_CONSISTENT;
  m->integrator.rtol = 1e-6;
  m->integrator.atol_pos_m = 1e-3;
  m->integrator.atol_vel_mps = 1e-4;
  m->integrator.max_steps = 200000;
  m->integrator.max_descent_s = 7200.0;
  m->deployment.t_utc_s = NAN;
  m->wind_model = MISSION_WIND_PAPER;
  m->learn = true;
  /* Table 2, and the choices of docs/model.md for latitude, longitude and
   * wind direction. */
  static const double table2[MF_COUNT] = { 500.0, 0.004, 0.003, 20.0, 2.0, 20.0,
                                           6.5, 0.10, 0.20, 18.0, 0.20 };
  memcpy(m->three_sigma, table2, sizeof table2);
  m->pipeline.level_step_m = 100.0;
  m->pipeline.samples = 500;
  m->pipeline.sampler = MISSION_SAMPLER_RQMC; /* the paper's Halton with method "paper" */
  m->pipeline.method = MISSION_ESTIMATOR_F0;
  m->pipeline.seed = 1;
  m->pipeline.rqmc_replicates = 10;
  m->pipeline.coverage_probability = 0.99;
  static const double contain[] = { 0.5, 0.9, 0.97, 0.99, 0.9973 };
  memcpy(m->pipeline.containment_p, contain, sizeof contain);
  m->pipeline.n_containment = (int)NFIELDS(contain);
  m->pipeline.threads = 2;
  m->pipeline.target_rel_ci = NAN; /* fixed N */
  m->pipeline.target_probability = 0.97;
  m->pipeline.time_budget_s = NAN;
  m->pipeline.max_samples = 0; /* automatic: the predictor's command chooses */
  m->pipeline.tail_fraction = 0.5; /* docs/model.md, "Tails" */
  m->pipeline.tail_widen = 2.0;
  m->pipeline.containment_control = true; /* docs/model.md, "Tails: a control variate" */
  m->route.working_h_agl_m = 2000.0;
  m->route.speed_kmh = 260.0;
  m->route.step_deg = 0.5;
  m->route.separation_m = 1000.0;
  m->route.keep_margin_s = 20.0;
  m->decision.pipeline = MISSION_DECISION_ENVELOPE;
  m->decision.probability = 0.97; /* used only under "containment" */
  m->decision.release_margin_fraction = 0.02; /* docs/topics.md, "Calm verdicts" */
  m->decision.release_margin_min_m = 100.0;
}

static fp_status_t read_list(const config_setting_t *list, const char *name, int max,
                             const cfg_field_t *fields, size_t nf, void *items,
                             size_t item_size, void (*defaults)(void *), int *count,
                             fp_error_t *err)
{
  char where[300];
  cfg_where(list, where, sizeof where);
  if (config_setting_type(list) != CONFIG_TYPE_LIST)
    return fp_fail(err, FP_ERR_TYPE, "%s: %s must be a list ( { ... }, { ... } )", where,
                   name);
  int n = config_setting_length(list);
  if (n > max)
    return fp_fail(err, FP_ERR_RANGE, "%s: %s has %d entries; at most %d allowed", where,
                   name, n, max);
  for (int i = 0; i < n; i++) {
    char path[64];
    snprintf(path, sizeof path, "%s.[%d]", name, i);
    void *item = (char *)items + (size_t)i * item_size;
    defaults(item);
    fp_status_t rc = cfg_read_group(config_setting_get_elem(list, (unsigned)i), path,
                                    fields, nf, item, err);
    if (rc != FP_OK)
      return rc;
  }
  *count = n;
  return FP_OK;
}

static void stage_defaults(void *p)
{
  mission_stage_t *s = p;
  memset(s, 0, sizeof *s);
  s->exponent = 2.0;
}

static void part_defaults(void *p)
{
  memset(p, 0, sizeof(mission_part_t));
}

static fp_status_t resolve_wind(const char *dir, const char *file, char *out, size_t len,
                                fp_error_t *err)
{
  int k;
  if (strncmp(dir, "builtin:", 8) == 0)
    k = snprintf(out, len, "builtin:%s", file);
  else if (file[0] == '/')
    k = snprintf(out, len, "%s", file);
  else
    k = snprintf(out, len, "%s/%s", dir, file);
  if (k < 0 || (size_t)k >= len)
    return fp_fail(err, FP_ERR_RANGE, "wind file path too long: %s/%s", dir, file);
  return FP_OK;
}

static fp_status_t load_wind(const char *path, wind_profile_t *w, fp_error_t *err)
{
  if (strncmp(path, "builtin:", 8) == 0) {
    const char *text = mission_builtin_file(path + 8);
    if (!text)
      return fp_fail(err, FP_ERR_IO, "%s: no such embedded file", path);
    return wind_parse(text, path, w, err);
  }
  return wind_load_file(path, w, err);
}

/* pipeline.containment_probabilities: 1 to MISSION_MAX_CONTAINMENT entries,
 * each in (0, 1), strictly ascending; `where` leads the message. */
static fp_status_t check_containment(const mission_t *m, const char *where, fp_error_t *err)
{
  int nc = m->pipeline.n_containment;
  if (nc < 1 || nc > MISSION_MAX_CONTAINMENT)
    return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.containment_probabilities has %d entries; "
                   "1 to %d allowed", where, nc, MISSION_MAX_CONTAINMENT);
  for (int i = 0; i < nc; i++) {
    double pc = m->pipeline.containment_p[i];
    if (!(pc > 0.0 && pc < 1.0))
      return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.containment_probabilities[%d] = %g is "
                     "outside (0, 1)", where, i, pc);
    if (i > 0 && !(pc > m->pipeline.containment_p[i - 1]))
      return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.containment_probabilities[%d] = %g is "
                     "not above the previous entry (%g): the list must be ascending", where,
                     i, pc, m->pipeline.containment_p[i - 1]);
  }
  return FP_OK;
}

/* decision.probability: in (0, 1), and under decision.pipeline =
 * "containment" one of pipeline.containment_probabilities (the pipelines
 * carry no other); `where` leads the message. */
static fp_status_t check_decision(const mission_t *m, const char *where, fp_error_t *err)
{
  double pd = m->decision.probability;
  if (!(m->decision.release_margin_fraction >= 0.0 &&
        m->decision.release_margin_fraction <= RELEASE_FRACTION_MAX))
    return fp_fail(err, FP_ERR_RANGE, "%s: decision.release_margin_fraction = %g is out of "
                   "range [0, %g]", where, m->decision.release_margin_fraction,
                   RELEASE_FRACTION_MAX);
  if (!(m->decision.release_margin_min_m >= 0.0 &&
        m->decision.release_margin_min_m <= RELEASE_MIN_M_MAX))
    return fp_fail(err, FP_ERR_RANGE, "%s: decision.release_margin_min_m = %g m is out of "
                   "range [0, %g]", where, m->decision.release_margin_min_m, RELEASE_MIN_M_MAX);
  if (!(pd > 0.0 && pd < 1.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: decision.probability = %g is outside (0, 1)", where,
                   pd);
  if (m->decision.pipeline != MISSION_DECISION_CONTAINMENT)
    return FP_OK;
  char list[160] = "";
  size_t used = 0;
  for (int i = 0; i < m->pipeline.n_containment; i++) {
    if (m->pipeline.containment_p[i] == pd)
      return FP_OK;
    int k = snprintf(list + used, sizeof list - used, "%s%g", i ? ", " : "",
                     m->pipeline.containment_p[i]);
    if (k > 0 && used + (size_t)k < sizeof list)
      used += (size_t)k;
  }
  return fp_fail(err, FP_ERR_RANGE, "%s: decision.probability = %g is not one of "
                 "pipeline.containment_probabilities [%s]: the pipelines carry no other",
                 where, pd, list);
}

/* The adaptive sample size's keys (see mission.h); `where` leads the message. */
static fp_status_t mission_check_adaptive(const mission_t *m, const char *where, fp_error_t *err)
{
  double x = m->pipeline.target_rel_ci, b = m->pipeline.time_budget_s;
  double pr = m->pipeline.target_probability;
  if (!isnan(x) && !(x > 0.0 && x <= 1.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.target_rel_ci = %g must be in (0, 1] "
                   "(a relative half-width)", where, x);
  if (!isnan(b) && !(b > 0.0 && b <= 86400.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.time_budget_s = %g s must be in "
                   "(0, 86400]", where, b);
  if (!(pr > 0.0 && pr < 1.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.target_probability = %g is outside (0, 1)",
                   where, pr);
  if (!isnan(x)) {
    int nc = m->pipeline.n_containment;
    bool listed = false;
    for (int i = 0; i < nc; i++)
      listed = listed || m->pipeline.containment_p[i] == pr;
    if (!listed && nc >= MISSION_MAX_CONTAINMENT)
      return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.target_probability = %g is not one of "
                     "the %d pipeline.containment_probabilities, and no more fit", where, pr,
                     nc);
  }
  if (!isnan(x) && m->pipeline.max_samples > 0 &&
      m->pipeline.max_samples < m->pipeline.samples)
    return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.max_samples = %d is below "
                   "pipeline.samples = %d", where, m->pipeline.max_samples,
                   m->pipeline.samples);
  return FP_OK;
}

/* pipeline.containment_probabilities = [ p1, p2, ... ] */
static fp_status_t read_containment(const config_setting_t *a, mission_t *m, fp_error_t *err)
{
  if (!a)
    return FP_OK;
  char where[300];
  cfg_where(a, where, sizeof where);
  int n = config_setting_length(a);
  if (n < 1 || n > MISSION_MAX_CONTAINMENT)
    return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.containment_probabilities has %d entries; "
                   "1 to %d allowed", where, n, MISSION_MAX_CONTAINMENT);
  for (int i = 0; i < n; i++) {
    const config_setting_t *e = config_setting_get_elem(a, (unsigned)i);
    int t = e ? config_setting_type(e) : CONFIG_TYPE_NONE;
    if (t != CONFIG_TYPE_FLOAT && t != CONFIG_TYPE_INT && t != CONFIG_TYPE_INT64)
      return fp_fail(err, FP_ERR_TYPE, "%s: pipeline.containment_probabilities[%d] is not a "
                     "number", where, i);
    m->pipeline.containment_p[i] = t == CONFIG_TYPE_FLOAT ? config_setting_get_float(e)
                                   : t == CONFIG_TYPE_INT ? (double)config_setting_get_int(e)
                                                          : (double)config_setting_get_int64(e);
  }
  m->pipeline.n_containment = n;
  return check_containment(m, where, err);
}

static fp_status_t read_config(config_t *cfg, const char *dir, mission_t *m,
                               fp_error_t *err)
{
  const config_setting_t *root = config_root_setting(cfg);
  fp_status_t rc = cfg_read_group(root, "(top level)", top_fields, NFIELDS(top_fields), m,
                                  err);
  if (rc != FP_OK)
    return rc;
  for (size_t i = 0; i < N_PLAIN_GROUPS; i++) {
    const config_setting_t *g = config_setting_get_member(root, tables[i].group);
    if (!g)
      continue; /* required groups were checked by the top-level table */
    rc = cfg_read_group(g, tables[i].group, tables[i].f, tables[i].n, m, err);
    if (rc != FP_OK)
      return rc;
  }
  rc = read_containment(config_lookup(cfg, "pipeline.containment_probabilities"), m, err);
  if (rc != FP_OK)
    return rc;
  const config_setting_t *dp = config_lookup(cfg, "decision.probability");
  if (!dp)
    dp = config_lookup(cfg, "decision.pipeline");
  if (dp) {
    char where[300];
    cfg_where(dp, where, sizeof where);
    if ((rc = check_decision(m, where, err)) != FP_OK)
      return rc;
  }
  /* The paper's estimator samples with the paper's Halton points unless
   * the file names another sampler. */
  if (m->pipeline.method == MISSION_ESTIMATOR_PAPER && !config_lookup(cfg, "pipeline.sampler"))
    m->pipeline.sampler = MISSION_SAMPLER_HALTON;
  rc = read_list(config_setting_get_member(root, "stages"), "stages", MISSION_MAX_STAGES,
                 stage_fields, NFIELDS(stage_fields), m->stage, sizeof m->stage[0],
                 stage_defaults, &m->n_stages, err);
  if (rc != FP_OK)
    return rc;
  const config_setting_t *parts = config_setting_get_member(root, "parts");
  if (parts) {
    rc = read_list(parts, "parts", MISSION_MAX_PARTS, part_fields, NFIELDS(part_fields),
                   m->part, sizeof m->part[0], part_defaults, &m->n_parts, err);
    if (rc != FP_OK)
      return rc;
  }
  wind_opts_t w = { "" };
  rc = cfg_read_group(config_setting_get_member(root, "wind"), "wind", wind_fields,
                      NFIELDS(wind_fields), &w, err);
  if (rc != FP_OK)
    return rc;
  rc = resolve_wind(dir, w.file, m->wind_file, sizeof m->wind_file, err);
  if (rc != FP_OK)
    return rc;
  rc = mission_validate_fields(m, err);
  if (rc != FP_OK)
    return rc;
  fp_error_t werr;
  rc = load_wind(m->wind_file, &m->wind, &werr);
  if (rc != FP_OK) {
    /* the wind file's own message first, then the key that named it */
    char where[300];
    cfg_where(config_setting_get_member(config_setting_get_member(root, "wind"), "file"),
              where, sizeof where);
    return fp_fail(err, rc, "%.700s (the wind file named by wind.file = \"%.200s\" at %s)",
                   werr.msg, w.file, where);
  }
  return FP_OK;
}

fp_status_t mission_load_text(const char *text, const char *source, const char *dir,
                              mission_t *m, fp_error_t *err)
{
  mission_t *tmp = malloc(sizeof *tmp);
  if (!tmp)
    return fp_fail(err, FP_ERR_NOMEM, "%s: out of memory", source);
  set_defaults(tmp);
  fp_strcpy(tmp->source, sizeof tmp->source, source);
  config_t cfg;
  config_init(&cfg);
  fp_status_t rc;
  if (!config_read_string(&cfg, text)) {
    rc = syntax_error(text, source, &cfg, err);
  } else {
    config_setting_set_hook(config_root_setting(&cfg), (void *)(uintptr_t)tmp->source);
    rc = read_config(&cfg, dir, tmp, err);
  }
  config_destroy(&cfg);
  if (rc == FP_OK)
    rc = mission_validate(tmp, err);
  if (rc == FP_OK)
    *m = *tmp;
  free(tmp);
  return rc;
}

fp_status_t mission_load_file(const char *path, mission_t *m, fp_error_t *err)
{
  char *text = NULL;
  fp_status_t rc = fp_read_text_file(path, 1 << 20, &text, err);
  if (rc != FP_OK)
    return rc;
  char dir[MISSION_PATH_LEN];
  fp_dirname(path, dir, sizeof dir);
  rc = mission_load_text(text, path, dir, m, err);
  free(text);
  return rc;
}

fp_status_t mission_load_builtin(mission_t *m, fp_error_t *err)
{
  const char *text = mission_builtin_file("change5-default.cfg");
  if (!text)
    return fp_fail(err, FP_ERR_IO, "%s: not embedded in this build", MISSION_BUILTIN_NAME);
  return mission_load_text(text, MISSION_BUILTIN_NAME, "builtin:", m, err);
}

fp_status_t mission_load(const char *path, mission_t *m, fp_error_t *err)
{
  return path ? mission_load_file(path, m, err) : mission_load_builtin(m, err);
}

/* Checks that involve several fields of the file (before the wind is read). */
static fp_status_t mission_validate_fields(const mission_t *m, fp_error_t *err)
{
  const char *src = m->source;
  if (m->deployment.altitude_m < m->site.altitude_m + 200.0)
    return fp_fail(err, FP_ERR_RANGE,
                   "%s: deployment.altitude_m = %g m must be at least 200 m above "
                   "site.altitude_m = %g m", src, m->deployment.altitude_m,
                   m->site.altitude_m);
  if (m->n_stages < 1)
    return fp_fail(err, FP_ERR_MISSING, "%s: stages must list at least one canopy stage",
                   src);
  /* The sampled mass m + dm (dm within +-3 sigma) must stay positive: a
   * light body (a 0.4 kg sonde) with the default 6.5 kg would fall through. */
  if (m->three_sigma[MF_MASS] >= 0.5 * m->capsule.mass_kg)
    return fp_fail(err, FP_ERR_RANGE,
                   "%s: uncertainty.mass_kg = %g kg must be below half of capsule.mass_kg "
                   "= %g kg", src, m->three_sigma[MF_MASS], m->capsule.mass_kg);
  for (int i = 0; i < m->n_stages; i++) {
    const mission_stage_t *s = &m->stage[i];
    if (s->inflated_s < s->start_s)
      return fp_fail(err, FP_ERR_ORDER,
                     "%s: stages.[%d] (%s): inflated_s = %g s is before start_s = %g s",
                     src, i, s->canopy, s->inflated_s, s->start_s);
    if (i > 0 && s->start_s < m->stage[i - 1].inflated_s)
      return fp_fail(err, FP_ERR_ORDER,
                     "%s: stages.[%d] (%s): start_s = %g s is before the previous stage "
                     "is inflated (%g s); stages must be in time order without overlap",
                     src, i, s->canopy, s->start_s, m->stage[i - 1].inflated_s);
  }
  for (int i = 0; i < m->n_parts; i++) {
    const mission_part_t *p = &m->part[i];
    if (strcmp(p->name, m->capsule.name) == 0)
      return fp_fail(err, FP_ERR_DUPLICATE, "%s: parts.[%d].name = \"%s\" is the "
                     "capsule's name", src, i, p->name);
    for (int j = 0; j < i; j++)
      if (strcmp(p->name, m->part[j].name) == 0)
        return fp_fail(err, FP_ERR_DUPLICATE, "%s: parts.[%d].name = \"%s\" is used by "
                       "parts.[%d] too", src, i, p->name, j);
    if (p->separation_s >= m->integrator.max_descent_s)
      return fp_fail(err, FP_ERR_RANGE, "%s: parts.[%d] (%s): separation_s = %g s is "
                     "after integrator.max_descent_s = %g s", src, i, p->name,
                     p->separation_s, m->integrator.max_descent_s);
  }
  fp_status_t rc0 = check_containment(m, src, err);
  if (rc0 == FP_OK)
    rc0 = check_decision(m, src, err);
  if (rc0 != FP_OK)
    return rc0;
  rc0 = mission_check_adaptive(m, src, err);
  if (rc0 != FP_OK)
    return rc0;
  double q = m->route.working_h_agl_m / m->pipeline.level_step_m;
  if (fabs(q - round(q)) > 1e-9)
    return fp_fail(err, FP_ERR_RANGE, "%s: route.working_h_agl_m = %g m is not a multiple of "
                   "pipeline.level_step_m = %g m", src, m->route.working_h_agl_m,
                   m->pipeline.level_step_m);
  if (m->route.working_h_agl_m > m->deployment.altitude_m - m->site.altitude_m)
    return fp_fail(err, FP_ERR_RANGE, "%s: route.working_h_agl_m = %g m is above the "
                   "deployment altitude (%g m above the site)", src,
                   m->route.working_h_agl_m, m->deployment.altitude_m - m->site.altitude_m);
  /* Every level from the site to one step above the highest deployment
   * point (the 1 % covers the local vertical against the ellipsoidal
   * height), as pipe_create() lays them out. */
  double span = m->deployment.altitude_m + m->three_sigma[MF_ALTITUDE] - m->site.altitude_m;
  double levels = floor(span * 1.01 / m->pipeline.level_step_m) + 2.0;
  if (levels > MISSION_MAX_LEVELS)
    return fp_fail(err, FP_ERR_RANGE, "%s: pipeline.level_step_m = %g m over the %.0f m from "
                   "the deployment point to the site needs %.0f levels, at most %d: use a "
                   "step of at least %.1f m", src, m->pipeline.level_step_m, span, levels,
                   MISSION_MAX_LEVELS, ceil(span * 1.01 / (MISSION_MAX_LEVELS - 2) * 10.0) / 10.0);
  /* The site is the range's reference point; a deployment far from it is
   * almost certainly a typo in a coordinate. */
  double a[3], b[3];
  geo_lla_to_ecef(m->site.latitude_deg * GEO_DEG, m->site.longitude_deg * GEO_DEG, 0.0, a);
  geo_lla_to_ecef(m->deployment.latitude_deg * GEO_DEG,
                  m->deployment.longitude_deg * GEO_DEG, 0.0, b);
  double d = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                  (a[2] - b[2]) * (a[2] - b[2]));
  if (d > 200e3)
    return fp_fail(err, FP_ERR_RANGE,
                   "%s: the deployment point is %.0f km from the site; at most 200 km "
                   "allowed (check deployment.latitude_deg/longitude_deg)", src, d / 1e3);
  return FP_OK;
}

/* The sounding wind model needs to know how old and how far away the
 * sounding is: an error naming what is missing (no silent fallback). */
static fp_status_t check_wind_model(const mission_t *m, fp_error_t *err)
{
  if (m->wind_model != MISSION_WIND_SOUNDING)
    return FP_OK;
  if (!wind_has_time(&m->wind) || !wind_has_place(&m->wind))
    return fp_fail(err, FP_ERR_MISSING,
                   "%s: uncertainty.wind_model = \"sounding\" needs the sounding's time and "
                   "place, and %s states no %s (wind file header keys time_utc_s, lat_deg, "
                   "lon_deg); use wind_model = \"paper\" for a sounding without them",
                   m->source, m->wind_file,
                   !wind_has_time(&m->wind) ? "time" : "place");
  if (!isfinite(m->deployment.t_utc_s))
    return fp_fail(err, FP_ERR_MISSING,
                   "%s: uncertainty.wind_model = \"sounding\" needs deployment.t_utc_s (the "
                   "sounding's age is the deployment's time minus the sounding's)", m->source);
  return FP_OK;
}

fp_status_t mission_validate(const mission_t *m, fp_error_t *err)
{
  fp_status_t rc = mission_validate_fields(m, err);
  if (rc != FP_OK)
    return rc;
  if ((rc = wind_validate(&m->wind, m->wind_file, err)) != FP_OK)
    return rc;
  return check_wind_model(m, err);
}
