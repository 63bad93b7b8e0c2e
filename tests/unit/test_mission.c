#define _POSIX_C_SOURCE 200809L
/* Mission configuration: the default mission's values, and every kind of
 * rejection with file, line, key, value and range (mission left unchanged). */
#include "harness.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fp/mission.h"

/* The embedded default mission with the first occurrence of `find`
 * replaced by `repl`. */
static char *variant(const char *find, const char *repl)
{
  const char *base = mission_builtin_file("change5-default.cfg");
  const char *at = strstr(base, find);
  if (!at) {
    harness_fail(__FILE__, __LINE__, "'%s' not in the default mission", find);
    return strdup(base);
  }
  size_t n = strlen(base) + strlen(repl) + 1;
  char *out = malloc(n);
  size_t pre = (size_t)(at - base);
  memcpy(out, base, pre);
  strcpy(out + pre, repl);
  strcat(out, at + strlen(find));
  return out;
}

static void expect(const char *find, const char *repl, fp_status_t code, const char *needle)
{
  char *text = variant(find, repl);
  static mission_t m;
  m.n_parts = 77;
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = mission_load_text(text, "v.cfg", "builtin:", &m, &err);
  if (rc != code)
    harness_fail(__FILE__, __LINE__, "replacing '%s' by '%s': code %d (%s), expected %d",
                 find, repl, rc, err.msg, code);
  if (!strstr(err.msg, needle))
    harness_fail(__FILE__, __LINE__, "message '%s' lacks '%s'", err.msg, needle);
  CHECK(m.n_parts == 77); /* unchanged on error */
  free(text);
}

TEST_CASE(default_mission_matches_table1)
{
  static mission_t m;
  fp_error_t err;
  CHECK_OK(mission_load_builtin(&m, &err));
  CHECK_NEAR(m.capsule.mass_kg, 327.5, 0.0, "Table 1");
  CHECK_NEAR(m.deployment.altitude_m, 11000.0, 0.0, "Table 1");
  CHECK_NEAR(m.deployment.speed_mps, 125.0, 0.0, "Table 1");
  CHECK_NEAR(m.deployment.flight_path_deg, -80.0, 0.0, "Table 1");
  CHECK_NEAR(m.site.altitude_m, 1260.0, 0.0, "Table 1");
  CHECK(m.n_parts == 2);
  CHECK(strcmp(m.part[0].name, "cover") == 0 && m.part[0].mass_kg == 8.0 &&
        m.part[0].separation_s == 0.5);
  CHECK(strcmp(m.part[1].name, "drogue") == 0 && m.part[1].mass_kg == 2.0 &&
        m.part[1].separation_s == 15.0 && m.part[1].cds_m2 == 1.0);
  CHECK(m.n_stages == 3 && m.stage[2].cds_m2 == 40.2);
  CHECK(m.model.earth_rotation && m.model.added_mass_form == MISSION_ADDED_MASS_CONSISTENT);
  CHECK(m.wind.n >= 10);
}

TEST_CASE(load_file_resolves_wind)
{
  char path[1024];
  snprintf(path, sizeof path, "%s/../deploy/missions/change5-default.cfg",
           harness_source_dir());
  static mission_t m;
  fp_error_t err;
  CHECK_OK(mission_load_file(path, &m, &err));
  CHECK(strstr(m.wind_file, "deploy/missions/siziwang-dec-synthetic.wind") != NULL);
  CHECK(mission_load_file("/nonexistent.cfg", &m, &err) == FP_ERR_IO);
}

TEST_CASE(syntax_and_keys)
{
  expect("speed_mps = 125.0;", "speed_mps = = 125.0;", FP_ERR_SYNTAX, "v.cfg:22: syntax error");
  expect("speed_mps = 125.0;", "speed_mps = 125.0; sped_mps = 3.0;", FP_ERR_UNKNOWN_KEY,
         "unknown key deployment.sped_mps");
  expect("name = \"Chang'e-5", "colour = 1; name = \"Chang'e-5", FP_ERR_UNKNOWN_KEY,
         "unknown key (top level).colour");
  expect("separation_s = 0.5;", "separation_s = 0.5; spin = 2;", FP_ERR_UNKNOWN_KEY,
         "parts.[0].spin");
  expect("  speed_mps = 125.0;\n", "", FP_ERR_MISSING, "deployment.speed_mps is required");
  expect("speed_mps = 125.0;", "speed_mps = \"fast\";", FP_ERR_TYPE,
         "deployment.speed_mps is a string; expected a number");
  expect("max_steps = 200000;", "max_steps = 2.5;", FP_ERR_TYPE, "expected an integer");
  expect("earth_rotation = true;", "earth_rotation = 1;", FP_ERR_TYPE, "true or false");
  expect("wind = {", "wind2 = {", FP_ERR_UNKNOWN_KEY, "wind2");
}

/* libconfig says only "syntax error": the message names the offending token
 * and what was expected, at the token's own line. */
TEST_CASE(syntax_errors_name_token_and_expectation)
{
  expect("speed_mps = 125.0;", "speed_mps = fast;", FP_ERR_SYNTAX,
         "v.cfg:22: syntax error at 'fast': deployment.speed_mps takes a number (m/s)");
  expect("speed_mps = 125.0;", "speed_mps = 1.2.3;", FP_ERR_SYNTAX,
         "v.cfg:22: syntax error at '1.2.3': deployment.speed_mps takes a number");
  expect("max_steps = 200000;", "max_steps = many;", FP_ERR_SYNTAX,
         "syntax error at 'many': integrator.max_steps takes an integer");
  expect("earth_rotation = true;", "earth_rotation = yes;", FP_ERR_SYNTAX,
         "syntax error at 'yes': model.earth_rotation takes true or false");
  expect("name = \"cover\";", "name = cover;", FP_ERR_SYNTAX,
         "syntax error at 'cover': parts.[0].name takes a \"quoted string\"; words are quoted");
  expect("speed_mps = 125.0;", "speed_mps = 125.0; ]", FP_ERR_SYNTAX,
         "v.cfg:22: syntax error at ']': expected a setting (name = value;) or '}' closing "
         "deployment");
  /* one '}' too many closes deployment early: the stray is the group's own */
  expect("speed_mps = 125.0;", "speed_mps = 125.0;}", FP_ERR_SYNTAX,
         "v.cfg:25: syntax error at '}': expected a setting (name = value;)");
  expect("speed_mps = 125.0;", "speed_mps 125.0;", FP_ERR_SYNTAX,
         "v.cfg:22: syntax error at '125.0': expected '=' or ':' after deployment.speed_mps");
  expect("speed_mps = 125.0;", "speed_mps = \"125;", FP_ERR_SYNTAX,
         "v.cfg:22: syntax error at '\"125;': deployment.speed_mps takes a number (m/s); a "
         "string not closed on its line");
}

/* A file cut short: the error is at its last line, never one past its end. */
TEST_CASE(truncated_file_error_is_inside_the_file)
{
  const char *base = mission_builtin_file("change5-default.cfg");
  const char *wind = strstr(base, "wind = {");
  CHECK(wind != NULL);
  const char *cut_at = strchr(wind, '\n') + 1; /* just after "wind = {\n" */
  size_t n = (size_t)(cut_at - base);
  char *text = strndup(base, n);
  int lines = 0;
  for (size_t i = 0; i < n; i++)
    lines += text[i] == '\n';
  static mission_t m;
  fp_error_t err;
  CHECK(mission_load_text(text, "t.cfg", "builtin:", &m, &err) == FP_ERR_SYNTAX);
  char needle[200];
  snprintf(needle, sizeof needle, "t.cfg:%d: syntax error: the file ends inside wind (opened "
           "with '{' at line %d); expected '}'", lines, lines);
  if (!strstr(err.msg, needle))
    harness_fail(__FILE__, __LINE__, "message '%s' lacks '%s'", err.msg, needle);
  free(text);
  /* cut inside a comment: libconfig refuses a line comment the file ends in */
  const char *comment = strstr(base, "\n#") + 1;
  text = strndup(base, (size_t)(comment - base) + 5);
  lines = 1;
  for (const char *p = text; *p; p++)
    lines += *p == '\n';
  CHECK(mission_load_text(text, "t.cfg", "builtin:", &m, &err) == FP_ERR_SYNTAX);
  snprintf(needle, sizeof needle, "t.cfg:%d: syntax error at '", lines);
  CHECK(strstr(err.msg, needle) && strstr(err.msg, "the file ends in this comment"));
  free(text);
}

TEST_CASE(ranges_with_line_numbers)
{
  /* deployment.speed_mps is on line 22 of the default mission. */
  expect("speed_mps = 125.0;", "speed_mps = 1250.0;", FP_ERR_RANGE,
         "v.cfg:22: deployment.speed_mps = 1250 m/s is out of range [1, 400]");
  expect("mass_kg = 327.5;", "mass_kg = -1;", FP_ERR_RANGE, "capsule.mass_kg = -1 kg");
  expect("latitude_deg = 42.05;", "latitude_deg = 95;", FP_ERR_RANGE, "site.latitude_deg");
  expect("rtol = 3.0e-4;", "rtol = 0.5;", FP_ERR_RANGE, "integrator.rtol = 0.5");
  expect("added_mass_form = \"consistent\";", "added_mass_form = \"other\";", FP_ERR_RANGE,
         "is not one of \"consistent\", \"printed\"");
  expect("method = \"bogacki_shampine\";", "method = \"rk4\";", FP_ERR_RANGE,
         "integrator.method = \"rk4\" is not one of \"dormand_prince\", \"bogacki_shampine\"");
}

TEST_CASE(uncertainty_and_pipeline_keys)
{
  static mission_t m;
  fp_error_t err;
  CHECK_OK(mission_load_builtin(&m, &err));
  CHECK_NEAR(m.three_sigma[MF_ALTITUDE], 500.0, 0.0, "Table 2");
  CHECK_NEAR(m.three_sigma[MF_SPEED], 20.0, 0.0, "Table 2");
  CHECK_NEAR(m.three_sigma[MF_MASS], 6.5, 0.0, "Table 2");
  CHECK_NEAR(m.three_sigma[MF_DENSITY], 0.20, 0.0, "Table 2");
  /* issue 11: the default estimator samples f_0 itself, with RQMC */
  CHECK(m.pipeline.samples == 500 && m.pipeline.sampler == MISSION_SAMPLER_RQMC);
  CHECK(m.pipeline.method == MISSION_ESTIMATOR_F0);
  CHECK_NEAR(m.pipeline.level_step_m, 100.0, 0.0, "issue 3 default");
  expect("  mass_kg = 6.5;", "  mass_kg = -6.5;", FP_ERR_RANGE, "uncertainty.mass_kg = -6.5");
  expect("density_rel = 0.20;", "density_rel = 0.20; humidity_rel = 0.1;", FP_ERR_UNKNOWN_KEY,
         "uncertainty.humidity_rel");
  expect("sampler = \"rqmc\";", "sampler = \"sobol\";", FP_ERR_RANGE,
         "pipeline.sampler = \"sobol\" is not one of \"halton\", \"mc\", \"rqmc\"");
  expect("method = \"f0\";", "method = \"box\";", FP_ERR_RANGE,
         "pipeline.method = \"box\" is not one of \"f0\", \"paper\"");
  expect("method = \"f0\";", "method = 1;", FP_ERR_TYPE, "pipeline.method");
  /* method = "paper" alone is the paper's scheme: its Halton points; a
   * sampler the file names stays */
  static mission_t mp;
  char *t1 = variant("method = \"f0\";", "method = \"paper\";");
  char *at = strstr(t1, "sampler = \"rqmc\";");
  CHECK(at != NULL);
  if (at)
    memset(at, ' ', strlen("sampler = \"rqmc\";"));
  CHECK_OK(mission_load_text(t1, "v.cfg", "builtin:", &mp, &err));
  CHECK(mp.pipeline.method == MISSION_ESTIMATOR_PAPER && mp.pipeline.sampler == MISSION_SAMPLER_HALTON);
  free(t1);
  char *t2 = variant("method = \"f0\";", "method = \"paper\";");
  CHECK_OK(mission_load_text(t2, "v.cfg", "builtin:", &mp, &err));
  CHECK(mp.pipeline.method == MISSION_ESTIMATOR_PAPER && mp.pipeline.sampler == MISSION_SAMPLER_RQMC);
  free(t2);
  expect("samples = 500;", "samples = 2;", FP_ERR_RANGE, "pipeline.samples = 2");
  expect("threads = 2;", "threads = 17;", FP_ERR_RANGE, "pipeline.threads = 17");
  expect("level_step_m = 100.0;", "level_step_m = 1.0;", FP_ERR_RANGE,
         "pipeline.level_step_m = 1 m is out of range [10, 5000]");
  /* the descent-rate factor's trend prior: none unless set, in range */
  CHECK(m.rate_trend == 0.0 && m.rate_trend_3sigma == 0.0);
  char *t3 = variant("density_rel = 0.20;",
                     "density_rel = 0.20; rate_trend = 0.099; rate_trend_3sigma = 0.205;");
  CHECK_OK(mission_load_text(t3, "v.cfg", "builtin:", &mp, &err));
  CHECK_NEAR(mp.rate_trend, 0.099, 0.0, "as written");
  CHECK_NEAR(mp.rate_trend_3sigma, 0.205, 0.0, "as written");
  free(t3);
  expect("density_rel = 0.20;", "density_rel = 0.20; rate_trend = 2.5;", FP_ERR_RANGE,
         "uncertainty.rate_trend = 2.5");
  expect("density_rel = 0.20;", "density_rel = 0.20; rate_trend_3sigma = -0.1;", FP_ERR_RANGE,
         "uncertainty.rate_trend_3sigma = -0.1");
  /* learning from the track: on unless the mission says false */
  CHECK(m.learn);
  char *t4 = variant("density_rel = 0.20;", "density_rel = 0.20; learn = false;");
  CHECK_OK(mission_load_text(t4, "v.cfg", "builtin:", &mp, &err));
  CHECK(!mp.learn);
  free(t4);
  expect("density_rel = 0.20;", "density_rel = 0.20; learn = 0.5;", FP_ERR_TYPE,
         "uncertainty.learn");
}

TEST_CASE(containment_probabilities_key)
{
  static mission_t m;
  fp_error_t err;
  CHECK_OK(mission_load_builtin(&m, &err));
  static const double def[] = { 0.5, 0.9, 0.97, 0.99, 0.9973 };
  CHECK(m.pipeline.n_containment == 5);
  for (int i = 0; i < 5; i++)
    CHECK_NEAR(m.pipeline.containment_p[i], def[i], 0.0, "issue 11 default");
  /* the key absent: the same defaults */
  char *t = variant("  containment_probabilities = [0.5, 0.9, 0.97, 0.99, 0.9973];", "");
  static mission_t m2;
  CHECK_OK(mission_load_text(t, "v.cfg", "builtin:", &m2, &err));
  CHECK(m2.pipeline.n_containment == 5 && m2.pipeline.containment_p[4] == 0.9973);
  free(t);
  /* a list of the file's own (a list ( ) and integers are numbers too) */
  t = variant("[0.5, 0.9, 0.97, 0.99, 0.9973]", "(0.25, 0.95)");
  CHECK_OK(mission_load_text(t, "v.cfg", "builtin:", &m2, &err));
  CHECK(m2.pipeline.n_containment == 2 && m2.pipeline.containment_p[0] == 0.25 &&
        m2.pipeline.containment_p[1] == 0.95);
  free(t);
  const char *k = "[0.5, 0.9, 0.97, 0.99, 0.9973]";
  expect(k, "[0.5, 1.0]", FP_ERR_RANGE,
         "pipeline.containment_probabilities[1] = 1 is outside (0, 1)");
  expect(k, "[0.0, 0.5]", FP_ERR_RANGE,
         "pipeline.containment_probabilities[0] = 0 is outside (0, 1)");
  expect(k, "[-0.5]", FP_ERR_RANGE, "pipeline.containment_probabilities[0] = -0.5");
  expect(k, "[1.5]", FP_ERR_RANGE, "pipeline.containment_probabilities[0] = 1.5");
  expect(k, "[0.9, 0.5]", FP_ERR_RANGE,
         "pipeline.containment_probabilities[1] = 0.5 is not above the previous entry (0.9)");
  expect(k, "[0.9, 0.9]", FP_ERR_RANGE, "must be ascending");
  expect(k, "[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]", FP_ERR_RANGE,
         "pipeline.containment_probabilities has 9 entries; 1 to 8 allowed");
  expect(k, "[]", FP_ERR_RANGE, "pipeline.containment_probabilities has 0 entries");
  expect(k, "(0.5, \"x\")", FP_ERR_TYPE,
         "pipeline.containment_probabilities[1] is not a number");
  expect(k, "0.5", FP_ERR_TYPE, "pipeline.containment_probabilities is a");
  /* the message says where: file and line */
  expect(k, "[0.9, 0.5]", FP_ERR_RANGE, "v.cfg:");
  /* a mission built in code is validated too */
  static mission_t m3;
  CHECK_OK(mission_load_builtin(&m3, &err));
  m3.pipeline.containment_p[2] = 0.5;
  CHECK(mission_validate(&m3, &err) == FP_ERR_RANGE &&
        strstr(err.msg, "pipeline.containment_probabilities[2] = 0.5"));
}

TEST_CASE(decision_definition_key)
{
  static mission_t m;
  fp_error_t err;
  CHECK_OK(mission_load_builtin(&m, &err));
  /* the paper's envelope by default */
  CHECK(m.decision.pipeline == MISSION_DECISION_ENVELOPE);
  CHECK_NEAR(m.decision.probability, 0.97, 0.0, "the default file's");
  /* the section absent (the file cut before it): the same */
  static mission_t m2;
  const char *base = mission_builtin_file("change5-default.cfg");
  const char *at = strstr(base, "\n# Which pipeline the safety monitor");
  CHECK(at != NULL);
  char *t = strndup(base, (size_t)(at - base) + 1);
  CHECK_OK(mission_load_text(t, "v.cfg", "builtin:", &m2, &err));
  CHECK(m2.decision.pipeline == MISSION_DECISION_ENVELOPE && m2.decision.probability == 0.97);
  free(t);
  /* containment at one of the listed probabilities */
  const char *pe = "pipeline = \"envelope\";";
  t = variant(pe, "pipeline = \"containment\";");
  CHECK_OK(mission_load_text(t, "v.cfg", "builtin:", &m2, &err));
  CHECK(m2.decision.pipeline == MISSION_DECISION_CONTAINMENT && m2.decision.probability == 0.97);
  free(t);
  char *t2 = variant("probability = 0.97;", "probability = 0.9973;");
  CHECK_OK(mission_load_text(t2, "v.cfg", "builtin:", &m2, &err));
  CHECK(m2.decision.probability == 0.9973);
  free(t2);
  /* refused, naming the key and the file's line */
  const char *pk = "probability = 0.97;";
  expect(pk, "probability = 1.0;", FP_ERR_RANGE, "decision.probability = 1 is outside (0, 1)");
  expect(pk, "probability = 0.0;", FP_ERR_RANGE, "decision.probability = 0 is outside (0, 1)");
  expect(pk, "probability = -0.5;", FP_ERR_RANGE, "decision.probability = -0.5 is outside");
  expect(pk, "probability = 1.5;", FP_ERR_RANGE, "decision.probability = 1.5 is outside");
  expect(pk, "probability = 1e300;", FP_ERR_RANGE, "decision.probability = 1e+300 is outside");
  expect(pk, "probability = 0.5e-400;", FP_ERR_RANGE, "decision.probability = 0 is outside");
  expect(pk, "probability = 1.5;", FP_ERR_RANGE, "v.cfg:");
  expect(pk, "probability = \"high\";", FP_ERR_TYPE, "decision.probability");
  expect(pe, "pipeline = \"median\";", FP_ERR_RANGE, "decision.pipeline");
  /* under containment the probability must be one the pipelines carry */
  t = variant(pe, "pipeline = \"containment\";");
  const char *k2 = strstr(t, "probability = 0.97;");
  CHECK(k2 != NULL);
  size_t pre = (size_t)(k2 - t);
  char *t3 = malloc(strlen(t) + 8);
  memcpy(t3, t, pre);
  strcpy(t3 + pre, "probability = 0.95;");
  strcat(t3, k2 + strlen("probability = 0.97;"));
  fp_status_t rc = mission_load_text(t3, "v.cfg", "builtin:", &m2, &err);
  if (rc != FP_ERR_RANGE || !strstr(err.msg, "decision.probability = 0.95 is not one of "
                                    "pipeline.containment_probabilities [0.5, 0.9, 0.97, "
                                    "0.99, 0.9973]") || !strstr(err.msg, "v.cfg:"))
    harness_fail(__FILE__, __LINE__, "0.95 under containment: %d %s", rc, err.msg);
  free(t3);
  free(t);
  /* under the envelope a probability not listed is not read */
  t = variant(pk, "probability = 0.95;");
  CHECK_OK(mission_load_text(t, "v.cfg", "builtin:", &m2, &err));
  free(t);
  /* a mission built in code is validated too */
  static mission_t m3;
  CHECK_OK(mission_load_builtin(&m3, &err));
  m3.decision.pipeline = MISSION_DECISION_CONTAINMENT;
  m3.decision.probability = 0.8;
  CHECK(mission_validate(&m3, &err) == FP_ERR_RANGE && strstr(err.msg, "decision.probability = 0.8"));
  m3.decision.probability = NAN;
  CHECK(mission_validate(&m3, &err) == FP_ERR_RANGE && strstr(err.msg, "outside (0, 1)"));
}

/* The mission's key on the bus and the calm verdicts' release margin
 * (issue 19): defaults, the file's values, and the ranges refused. */
TEST_CASE(mission_key_and_release_margin)
{
  static mission_t m;
  fp_error_t err;
  CHECK_OK(mission_load_builtin(&m, &err));
  CHECK(strcmp(m.key, "change5") == 0);
  CHECK(m.decision.release_margin_fraction == 0.02 && m.decision.release_margin_min_m == 100.0);
  /* without the keys: "default", and the same margin */
  char *t = variant("key = \"change5\";", "");
  char *t2 = strdup(t);
  char *rf = strstr(t2, "release_margin_fraction = 0.02;"), *rm = strstr(t2, "release_margin_min_m = 100.0;");
  CHECK(rf && rm);
  memset(rf, ' ', strlen("release_margin_fraction = 0.02;"));
  memset(rm, ' ', strlen("release_margin_min_m = 100.0;"));
  CHECK_OK(mission_load_text(t2, "v.cfg", "builtin:", &m, &err));
  CHECK(strcmp(m.key, "default") == 0);
  CHECK(m.decision.release_margin_fraction == 0.02 && m.decision.release_margin_min_m == 100.0);
  free(t2);
  free(t);
  t = variant("release_margin_min_m = 100.0;", "release_margin_min_m = 250.0;");
  CHECK_OK(mission_load_text(t, "v.cfg", "builtin:", &m, &err));
  CHECK(m.decision.release_margin_min_m == 250.0);
  free(t);
  const char *kk = "key = \"change5\";";
  expect(kk, "key = \"\";", FP_ERR_RANGE, "key");
  expect(kk, "key = \"a-key-longer-than-the-32-characters\";", FP_ERR_RANGE, "key");
  expect(kk, "key = 5;", FP_ERR_TYPE, "key");
  const char *fk = "release_margin_fraction = 0.02;";
  expect(fk, "release_margin_fraction = -0.1;", FP_ERR_RANGE, "release_margin_fraction");
  expect(fk, "release_margin_fraction = 1.5;", FP_ERR_RANGE, "release_margin_fraction");
  const char *mk = "release_margin_min_m = 100.0;";
  expect(mk, "release_margin_min_m = -1.0;", FP_ERR_RANGE, "release_margin_min_m");
  expect(mk, "release_margin_min_m = 1e6;", FP_ERR_RANGE, "release_margin_min_m");
  /* a mission built in code is validated too */
  CHECK_OK(mission_load_builtin(&m, &err));
  m.decision.release_margin_fraction = NAN;
  CHECK(mission_validate(&m, &err) == FP_ERR_RANGE &&
        strstr(err.msg, "decision.release_margin_fraction"));
}

TEST_CASE(cross_field_checks)
{
  expect("altitude_m = 11000.0;", "altitude_m = 1300.0;", FP_ERR_RANGE,
         "at least 200 m above site.altitude_m");
  expect("start_s = 23.0; inflated_s = 27.0;", "start_s = 16.0; inflated_s = 27.0;",
         FP_ERR_ORDER, "stages.[2] (main): start_s = 16 s is before the previous stage");
  expect("start_s = 15.0; inflated_s = 17.0;", "start_s = 15.0; inflated_s = 14.0;",
         FP_ERR_ORDER, "inflated_s = 14 s is before start_s = 15 s");
  expect("name = \"drogue\"; mass_kg", "name = \"cover\"; mass_kg", FP_ERR_DUPLICATE,
         "parts.[1].name = \"cover\" is used by parts.[0]");
  expect("name = \"cover\";", "name = \"capsule\";", FP_ERR_DUPLICATE, "capsule's name");
  expect("longitude_deg = 111.36;", "longitude_deg = 116.36;", FP_ERR_RANGE,
         "km from the site");
  expect("file = \"siziwang-dec-synthetic.wind\";", "file = \"nope.wind\";", FP_ERR_IO,
         "builtin:nope.wind");
  /* review item 10: a step that needs more than 512 levels lost the upper
   * ones silently; now refused, naming the key and the smallest step.
   * (12.5 m divides the 2000 m working altitude; 10240 m from the highest
   * start to the site need floor(10240 * 1.01 / 12.5) + 2 = 829 levels.) */
  expect("level_step_m = 100.0;", "level_step_m = 12.5;", FP_ERR_RANGE,
         "pipeline.level_step_m = 12.5 m over the 10240 m");
  expect("level_step_m = 100.0;", "level_step_m = 12.5;", FP_ERR_RANGE, "needs 829 levels, at most 512");
  expect("wind = {\n  file = \"siziwang-dec-synthetic.wind\";   # relative to this file\n};",
         "wind = \"x.wind\";", FP_ERR_TYPE, "wind is a string; expected a group or list");
}

TEST_CASE(bad_wind_file_is_reported_with_its_name)
{
  char dir[] = "/tmp/fp_mission_XXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  char cfg[1200], wind[1200];
  snprintf(cfg, sizeof cfg, "%s/m.cfg", dir);
  snprintf(wind, sizeof wind, "%s/siziwang-dec-synthetic.wind", dir);
  FILE *f = fopen(wind, "w");
  fputs("1260 6 290\n1000 5 280\n", f);
  fclose(f);
  f = fopen(cfg, "w");
  fputs(mission_builtin_file("change5-default.cfg"), f);
  fclose(f);
  static mission_t m;
  fp_error_t err;
  CHECK(mission_load_file(cfg, &m, &err) == FP_ERR_ORDER);
  CHECK(strstr(err.msg, "siziwang-dec-synthetic.wind:2") != NULL);
  CHECK(strstr(err.msg, "wind.file = \"siziwang-dec-synthetic.wind\" at") != NULL);
  /* a missing wind file: its path and the key that named it, at its line */
  remove(wind);
  CHECK(mission_load_file(cfg, &m, &err) == FP_ERR_IO);
  CHECK(strstr(err.msg, "siziwang-dec-synthetic.wind: cannot open") != NULL);
  const char *base = mission_builtin_file("change5-default.cfg");
  int line = 1;
  for (const char *p = base; p < strstr(base, "file = \""); p++)
    line += *p == '\n';
  char needle[1300];
  snprintf(needle, sizeof needle, "(the wind file named by wind.file = "
           "\"siziwang-dec-synthetic.wind\" at %s:%d)", cfg, line);
  if (!strstr(err.msg, needle))
    harness_fail(__FILE__, __LINE__, "message '%s' lacks '%s'", err.msg, needle);
  remove(cfg);
  remove(wind);
  rmdir(dir);
}

/* The adaptive sample size's keys (issue 11): unset by default; set values
 * checked, each error naming its key. */
TEST_CASE(adaptive_sample_size_keys)
{
  static mission_t m;
  fp_error_t err;
  CHECK_OK(mission_load_builtin(&m, &err));
  CHECK(isnan(m.pipeline.target_rel_ci) && isnan(m.pipeline.time_budget_s));
  CHECK_NEAR(m.pipeline.target_probability, 0.97, 0.0, "issue 11 default");
  CHECK(m.pipeline.max_samples == 0); /* automatic */
  char *t = variant("  threads = 2;", "  threads = 2; target_rel_ci = 0.03; time_budget_s = 0.5;"
                    " target_probability = 0.99; max_samples = 4000;");
  static mission_t m2;
  CHECK_OK(mission_load_text(t, "v.cfg", "builtin:", &m2, &err));
  CHECK(m2.pipeline.target_rel_ci == 0.03 && m2.pipeline.time_budget_s == 0.5 &&
        m2.pipeline.target_probability == 0.99 && m2.pipeline.max_samples == 4000);
  free(t);
  const char *k = "  threads = 2;";
  expect(k, "threads = 2; target_rel_ci = 0;", FP_ERR_RANGE,
         "pipeline.target_rel_ci = 0 must be in (0, 1]");
  expect(k, "threads = 2; target_rel_ci = -0.1;", FP_ERR_RANGE, "pipeline.target_rel_ci = -0.1");
  expect(k, "threads = 2; target_rel_ci = 1.5;", FP_ERR_RANGE, "pipeline.target_rel_ci = 1.5");
  expect(k, "threads = 2; time_budget_s = 0;", FP_ERR_RANGE,
         "pipeline.time_budget_s = 0 s must be in (0, 86400]");
  expect(k, "threads = 2; time_budget_s = -2.0;", FP_ERR_RANGE, "pipeline.time_budget_s = -2");
  expect(k, "threads = 2; target_probability = 1;", FP_ERR_RANGE,
         "pipeline.target_probability = 1 is outside (0, 1)");
  expect(k, "threads = 2; target_probability = 0.0;", FP_ERR_RANGE,
         "pipeline.target_probability = 0 is outside (0, 1)");
  expect(k, "threads = 2; target_rel_ci = \"tight\";", FP_ERR_TYPE, "pipeline.target_rel_ci");
  expect(k, "threads = 2; target_rel_ci = 0.05; max_samples = 100;", FP_ERR_RANGE,
         "pipeline.max_samples = 100 is below pipeline.samples = 500");
  expect(k, "threads = 2; max_samples = 2;", FP_ERR_RANGE, "pipeline.max_samples = 2");
  /* a target probability that is not listed joins the list, if it fits */
  expect("[0.5, 0.9, 0.97, 0.99, 0.9973]", "[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8];"
         " target_rel_ci = 0.05; target_probability = 0.95", FP_ERR_RANGE,
         "pipeline.target_probability = 0.95 is not one of the 8");
}

/* A light body without parts over the sea (issue 18): the mission a
 * recorded descent gives (fp/descent_mission.h) loads; 0.05 kg is the
 * lightest body; the mass's spread must leave the sampled mass positive. */
#include "fp/descent_mission.h"
#include "test_descent.h"

TEST_CASE(light_body_without_parts_at_sea_level)
{
  fp_descent_t d;
  fp_error_t err;
  CHECK_OK(test_descent_load("HALO_20200202_140706", &d));
  fp_descent_state_t dep;
  CHECK_OK(fp_descent_fit_state(&d, d.fix[0].t_utc_s, d.fix[0].t_utc_s + 15.0,
                                d.fix[0].t_utc_s, &dep, &err));
  fp_descent_mission_opts_t o = fp_descent_mission_defaults();
  CHECK(o.wind_model == MISSION_WIND_SOUNDING); /* the descents' default */
  /* the embedded synthetic sounding states no time or place, which the
   * sounding wind model needs (test_wind_error): the paper's factors here */
  o.wind_model = MISSION_WIND_PAPER;
  char *text = NULL;
  CHECK_OK(fp_descent_mission_text(&d, &dep, "X", "siziwang-dec-synthetic.wind", &o, &text,
                                   &err));
  static mission_t m;
  CHECK_OK(mission_load_text(text, "light.cfg", "builtin:", &m, &err));
  CHECK(m.n_parts == 0 && m.n_stages == 1);
  CHECK_NEAR(m.capsule.mass_kg, 0.39, 0.0, "RD41");
  CHECK_NEAR(m.site.altitude_m, 0.0, 0.0, "sea level");
  CHECK_NEAR(m.deployment.altitude_m, dep.height_m, 0.05, "written to 0.1 m");
  CHECK(m.rate_trend == 0.0 && m.rate_trend_3sigma == 0.0); /* no trend by default */
  CHECK(o.learn && m.learn);                                 /* learning by default */
  free(text);
  o.learn = false; /* --no-learn */
  CHECK_OK(fp_descent_mission_text(&d, &dep, "X", "siziwang-dec-synthetic.wind", &o, &text,
                                   &err));
  CHECK_OK(mission_load_text(text, "light.cfg", "builtin:", &m, &err));
  CHECK(!m.learn);
  free(text);
  o.learn = true;
  o.rate_trend = 0.099;
  o.rate_trend_3sigma = 0.205;
  CHECK_OK(fp_descent_mission_text(&d, &dep, "X", "siziwang-dec-synthetic.wind", &o, &text,
                                   &err));
  CHECK_OK(mission_load_text(text, "light.cfg", "builtin:", &m, &err));
  CHECK_NEAR(m.rate_trend, 0.099, 0.0, "written");
  CHECK_NEAR(m.rate_trend_3sigma, 0.205, 0.0, "written");
  free(text);
  o.rate_trend = o.rate_trend_3sigma = 0.0;
  o.mass_kg = 0.05;
  CHECK_OK(fp_descent_mission_text(&d, &dep, "X", "siziwang-dec-synthetic.wind", &o, &text,
                                   &err));
  CHECK_OK(mission_load_text(text, "light.cfg", "builtin:", &m, &err));
  free(text);
  o.mass_kg = 0.049;
  CHECK_OK(fp_descent_mission_text(&d, &dep, "X", "siziwang-dec-synthetic.wind", &o, &text,
                                   &err));
  CHECK(mission_load_text(text, "light.cfg", "builtin:", &m, &err) == FP_ERR_RANGE);
  CHECK(strstr(err.msg, "capsule.mass_kg = 0.049 kg is out of range [0.05, 20000]") != NULL);
  free(text);
  fp_descent_free(&d);
  /* the default mission's 6.5 kg spread on a 12 kg capsule: refused */
  expect("mass_kg = 327.5;", "mass_kg = 12.0;", FP_ERR_RANGE,
         "uncertainty.mass_kg = 6.5 kg must be below half of capsule.mass_kg = 12 kg");
}
