/* The predictor's offline command line: exit codes, messages that say what
 * and where, no partial output files, and the JSON shape of issue 2. */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <json-c/json.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "traj/sim_descent.h"

static char out[65536];
static char tmpdir[64];

/* Run an executable with `args`; returns its exit status, output in `out`. */
static int run_exe(const char *exe, const char *args)
{
  char cmd[8192];
  snprintf(cmd, sizeof cmd, "%s %s 2>&1", exe, args);
  FILE *p = popen(cmd, "r");
  size_t n = fread(out, 1, sizeof out - 1, p);
  out[n] = '\0';
  int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int run(const char *args)
{
  return run_exe(PREDICTOR_EXE, args);
}

/* run() with the arguments printf would write for fmt. */
static int runf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int runf(const char *fmt, ...)
{
  char args[4096];
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(args, sizeof args, fmt, ap);
  va_end(ap);
  if (n < 0 || (size_t)n >= sizeof args)
    harness_fail(__FILE__, __LINE__, "arguments longer than %zu bytes", sizeof args - 1);
  return run(args);
}

static bool exists(const char *path)
{
  struct stat st;
  return stat(path, &st) == 0;
}

static void setup(void)
{
  if (!tmpdir[0]) {
    snprintf(tmpdir, sizeof tmpdir, "/tmp/fp_cli_XXXXXX");
    if (!mkdtemp(tmpdir))
      harness_fail(__FILE__, __LINE__, "mkdtemp failed");
  }
}

static void teardown(void)
{
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
  if (system(cmd) != 0)
    harness_fail(__FILE__, __LINE__, "cannot remove %s", tmpdir);
}

/* Count the directory's entries other than . and .. (no temp files left). */
static int dir_entries(const char *dir)
{
  char cmd[256];
  snprintf(cmd, sizeof cmd, "ls -A %s | wc -l", dir);
  FILE *p = popen(cmd, "r");
  int n = -1;
  if (fscanf(p, "%d", &n) != 1)
    n = -1;
  pclose(p);
  return n;
}

TEST_CASE(bad_arguments)
{
  CHECK(run("") == 2 && strstr(out, "usage: predictor"));
  CHECK(run("frobnicate") == 2 && strstr(out, "unknown command 'frobnicate'"));
  CHECK(run("nominal --bogus") == 2 && strstr(out, "usage: predictor nominal"));
  CHECK(run("nominal extra") == 2 && strstr(out, "unexpected argument 'extra'"));
  CHECK(run("bench --repeat 0") == 2 && strstr(out, "--repeat 0"));
  CHECK(run("bench --repeat x") == 2);
  CHECK(run("--help") == 0 && strstr(out, "nominal"));
}

TEST_CASE(bad_files_write_nothing)
{
  setup();
  char json[512], cfg[512];
  snprintf(json, sizeof json, "%s/out.json", tmpdir);
  CHECK(runf("nominal --config /nonexistent/m.cfg --out %s", json) == 1 &&
        strstr(out, "/nonexistent/m.cfg: cannot open"));
  CHECK(!exists(json));
  /* A mission with one bad value: the message names file, line, key, range. */
  snprintf(cfg, sizeof cfg, "%s/bad.cfg", tmpdir);
  CHECK(harness_mission_variant("s/speed_mps = 125.0;/speed_mps = 999.0;/", cfg) == 0);
  CHECK(runf("nominal --config %s --out %s", cfg, json) == 1);
  CHECK(strstr(out, "bad.cfg:22: deployment.speed_mps = 999 m/s is out of range [1, 400]"));
  CHECK(!exists(json));
  /* An unwritable output path fails before any computation, naming the
   * directory, leaving no temporary file. */
  CHECK(runf("nominal --out %s/no/such/dir/out.json", tmpdir) == 1 &&
        strstr(out, "/no/such/dir: No such file or directory"));
  CHECK(!strstr(out, "Mission"));
  CHECK(dir_entries(tmpdir) == 2); /* bad.cfg and the wind file, nothing else */
  teardown();
}

static json_object *get(json_object *o, const char *key)
{
  json_object *v = NULL;
  if (!json_object_object_get_ex(o, key, &v))
    harness_fail(__FILE__, __LINE__, "JSON lacks \"%s\"", key);
  return v;
}

/* root's "bodies": the default mission's three, in its order (checked). */
static json_object *default_bodies(json_object *root)
{
  json_object *bodies = get(root, "bodies");
  CHECK(json_object_array_length(bodies) == 3);
  static const char *names[3] = { "capsule", "cover", "drogue" };
  for (size_t b = 0; b < 3 && b < json_object_array_length(bodies); b++) {
    json_object *jb = json_object_array_get_idx(bodies, b);
    CHECK(strcmp(json_object_get_string(get(jb, "name")), names[b]) == 0);
  }
  return bodies;
}

TEST_CASE(nominal_json_shape)
{
  setup();
  char json[512];
  snprintf(json, sizeof json, "%s/nominal.json", tmpdir);
  CHECK(runf("nominal --out %s", json) == 0);
  CHECK(strstr(out, "Landing (nominal)") && strstr(out, "capsule"));
  json_object *root = json_object_from_file(json);
  CHECK(root != NULL);
  if (!root) {
    teardown();
    return;
  }
  json_object *bodies = default_bodies(root);
  for (size_t b = 0; b < json_object_array_length(bodies); b++) {
    json_object *jb = json_object_array_get_idx(bodies, b);
    json_object *land = get(jb, "landing");
    double t = json_object_get_double(get(land, "time_s"));
    CHECK(t > 400.0 && t < 1500.0);
    CHECK(json_object_get_double(get(land, "east_m")) > 0.0);
    CHECK(json_object_get_double(get(land, "speed_mps")) > 1.0);
    (void)get(land, "north_m");
    json_object *levels = get(jb, "levels");
    CHECK(json_object_array_length(levels) == 9); /* 1..9 km below 9.74 km */
    double prev_h = 0.0;
    for (size_t j = 0; j < json_object_array_length(levels); j++) {
      json_object *l = json_object_array_get_idx(levels, j);
      double h = json_object_get_double(get(l, "h_agl_m"));
      CHECK(h > prev_h);
      prev_h = h;
      (void)get(l, "time_s");
      (void)get(l, "east_m");
      (void)get(l, "north_m");
    }
  }
  json_object_put(root);
  teardown();
}

TEST_CASE(bench_prints_figures)
{
  CHECK(run("bench --repeat 3") == 0);
  CHECK(strstr(out, "us/traj") && strstr(out, "drogue"));
}

/* `bench --learn`: the capsule learns the simulated truth's drag
 * (traj/sim_descent.h, drawn SIM_DESCENT_DRAG_DEV off the model: the
 * descent-rate factor is drag x density / mass) within 3 of its sigma,
 * from every one of the 300 fixes; 40 s is before the first window. */
TEST_CASE(bench_learn_recovers_the_simulated_drag)
{
  int fixes = 0, windows = -1;
  double k = NAN, sk = NAN;
  CHECK(run("bench --learn 300") == 0);
  CHECK(sscanf(out, "learning update of capsule from a track at 300 s (%d fixes, %d windows): "
               "rate factor %lf (sigma %lf)", &fixes, &windows, &k, &sk) == 4);
  CHECK(fixes == 300 && windows > 10);
  CHECK_NEAR(k, 1.0 + SIM_DESCENT_DRAG_DEV, 3.0 * sk, "3 sigma of the learned factor");
  CHECK(run("bench --learn 40") == 0);
  CHECK(strstr(out, "(40 fixes, 0 windows): rate factor 1.000") != NULL);
}

TEST_CASE(offline_bad_arguments_write_nothing)
{
  setup();
  char json[512];
  snprintf(json, sizeof json, "%s/p.json", tmpdir);
  CHECK(run("offline") == 2 && strstr(out, "--out FILE.json is required"));
  CHECK(runf("offline --samples 2 --out %s", json) == 2 &&
        strstr(out, "--samples 2: expected a whole number from 3"));
  CHECK(runf("offline --sampler sobol --out %s", json) == 2 &&
        strstr(out, "--sampler sobol: expected halton, mc or rqmc"));
  CHECK(runf("offline --seed -4 --out %s", json) == 2);
  CHECK(runf("offline --sampler rqmc --samples 9 --out %s", json) == 1 &&
        strstr(out, "replicates"));
  CHECK(runf("offline --config /nonexistent.cfg --out %s", json) == 1 &&
        strstr(out, "/nonexistent.cfg"));
  CHECK(!exists(json));
  CHECK(run("study") == 2 && strstr(out, "usage: predictor study"));
  CHECK(run("study radius --samples 10") == 2);
  CHECK(run("study --help") == 0 && strstr(out, "usage: predictor study"));
  CHECK(run("study radius --reference 5000") == 2 && strstr(out, "not an option of this study"));
  CHECK(run("study sideways") == 2 && strstr(out, "unknown study 'sideways'"));
  teardown();
}

/* --out in a directory that does not exist: refused before any computation,
 * naming the directory; nothing printed on stdout, nothing written. */
TEST_CASE(offline_out_directory_checked_first)
{
  setup();
  char args[4096], cmd[8192];
  snprintf(args, sizeof args, "offline --out %s/no/such/dir/x.json", tmpdir);
  snprintf(cmd, sizeof cmd, "%s %s 2>/dev/null", PREDICTOR_EXE, args);
  FILE *p = popen(cmd, "r");
  size_t n = fread(out, 1, sizeof out - 1, p);
  int st = pclose(p);
  CHECK(n == 0); /* no tables before the failure */
  CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1);
  CHECK(run(args) == 1 && strstr(out, "--out ") &&
        strstr(out, "/no/such/dir: No such file or directory"));
  CHECK(!strstr(out, "samples") && !strstr(out, ".tmp."));
  CHECK(runf("study radius --out %s/no/such/dir/r.csv", tmpdir) == 1 &&
        strstr(out, "/no/such/dir: No such file or directory"));
  snprintf(args, sizeof args, "offline --out %s", tmpdir); /* a directory */
  CHECK(run(args) == 1 && strstr(out, "is a directory"));
  CHECK(dir_entries(tmpdir) == 0);
  teardown();
}

/* A word where a number belongs names the key and the kind it takes. */
TEST_CASE(mission_syntax_error_names_key)
{
  setup();
  char cfg[512];
  snprintf(cfg, sizeof cfg, "%s/fast.cfg", tmpdir);
  CHECK(harness_mission_variant("s/speed_mps = 125.0;/speed_mps = fast;/", cfg) == 0);
  CHECK(runf("offline --config %s --out %s/p.json", cfg, tmpdir) == 1);
  CHECK(strstr(out, "fast.cfg:22: syntax error at 'fast': deployment.speed_mps takes a number"));
  teardown();
}

TEST_CASE(offline_json_shape)
{
  setup();
  char json[512];
  snprintf(json, sizeof json, "%s/p.json", tmpdir);
  /* equal weights (no tail mixture), so the order-statistic intervals */
  char cfg[512];
  snprintf(cfg, sizeof cfg, "%s/eq.cfg", tmpdir);
  CHECK(harness_mission_variant("s/  threads = 2;/  threads = 2; tail_fraction = 0.0;/", cfg) ==
        0);
  CHECK(runf("offline --config %s --samples 60 --sampler mc --seed 3 --out %s", cfg, json) ==
        0);
  CHECK(strstr(out, "== capsule") && strstr(out, "R km") && strstr(out, "max deviation"));
  json_object *root = json_object_from_file(json);
  CHECK(root != NULL);
  if (!root) {
    teardown();
    return;
  }
  CHECK(json_object_get_int(get(root, "samples")) == 60);
  CHECK(strcmp(json_object_get_string(get(root, "sampler")), "mc") == 0);
  CHECK(json_object_get_double(get(root, "compute_ms")) > 0.0);
  json_object *bodies = default_bodies(root);
  for (size_t b = 0; b < json_object_array_length(bodies); b++) {
    json_object *jb = json_object_array_get_idx(bodies, b);
    json_object *el = get(jb, "expected_landing");
    CHECK(json_object_get_double(get(el, "time_s")) > 400.0);
    (void)get(el, "east_m");
    (void)get(el, "north_m");
    CHECK(json_object_get_double(get(jb, "latest_landing_time_s")) >
          json_object_get_double(get(el, "time_s")));
    json_object *od = get(jb, "od_max_deviation_levels");
    CHECK(json_object_array_length(od) == 11);
    for (size_t f = 0; f < json_object_array_length(od); f++) {
      int lv = json_object_get_int(json_object_array_get_idx(od, f));
      CHECK(lv == 1 || lv == 2);
    }
    json_object *levels = get(jb, "levels");
    /* 0, 100, ..., 10300 m: one step above the highest start, 9740 m above
     * the site plus the 500 m 3-sigma altitude deviation */
    CHECK(json_object_array_length(levels) == 104);
    json_object *top = json_object_array_get_idx(levels, 103);
    CHECK(strcmp(json_object_get_string(get(top, "state")), "not_reached") == 0);
    CHECK(strcmp(json_object_get_string(get(json_object_array_get_idx(levels, 0), "state")),
                 "reached") == 0);
    double prev = -1.0;
    for (size_t j = 0; j < json_object_array_length(levels); j++) {
      json_object *l = json_object_array_get_idx(levels, j);
      double h = json_object_get_double(get(l, "h_agl_m"));
      CHECK(h > prev);
      prev = h;
      static const char *keys[] = { "radius_m", "safe_time_s", "earliest_time_s",
                                    "expected_time_s", "east_m", "north_m" };
      for (size_t k = 0; k < 6; k++)
        (void)get(l, keys[k]);
      /* levels[].containment: reached levels only, the mission's default
       * probabilities, every radius with its interval or a reason why not */
      json_object *cn = NULL;
      bool reached = strcmp(json_object_get_string(get(l, "state")), "reached") == 0;
      CHECK(json_object_object_get_ex(l, "containment", &cn) == reached);
      if (!reached)
        continue;
      static const double ps[] = { 0.5, 0.9, 0.97, 0.99, 0.9973 };
      CHECK(json_object_array_length(cn) == 5);
      for (size_t c = 0; c < 5 && c < json_object_array_length(cn); c++) {
        json_object *e = json_object_array_get_idx(cn, c), *lo = NULL, *hi = NULL, *why = NULL;
        CHECK(json_object_get_double(get(e, "probability")) == ps[c]);
        double rad = json_object_get_double(get(e, "radius_m"));
        CHECK(rad >= 0.0 && rad <= json_object_get_double(get(l, "radius_m")) + 1e-6);
        CHECK(json_object_get_double(get(e, "confidence")) == 0.95);
        long ne = (long)json_object_get_int64(get(e, "effective_samples"));
        /* at most 60 less the two schemes (equal weights): at the site all */
        CHECK(ne >= 1 && ne <= 58 && (j > 0 || ne == 58));
        CHECK(json_object_object_get_ex(e, "radius_lo_m", &lo));
        CHECK(json_object_object_get_ex(e, "radius_hi_m", &hi));
        bool has_why = json_object_object_get_ex(e, "reason", &why);
        /* the upper bound forms exactly when p^n <= 0.025 */
        /* a bound forms exactly when its tail holds enough samples:
         * upper p^n <= 0.025, lower (1 - p)^n <= 0.025 */
        double pn = 1.0, qn = 1.0;
        for (long i = 0; i < ne; i++) {
          pn *= ps[c];
          qn *= 1.0 - ps[c];
        }
        bool hi_ok = pn <= 0.025, lo_ok = qn <= 0.025;
        CHECK((hi != NULL) == hi_ok && (lo != NULL) == lo_ok && has_why == !(hi_ok && lo_ok));
        if (hi)
          CHECK(json_object_get_double(hi) >= rad);
        if (lo)
          CHECK(json_object_get_double(lo) <= rad);
        if (has_why)
          CHECK(strstr(json_object_get_string(why), "too few samples in the tail: the ") &&
                strstr(json_object_get_string(why), hi_ok ? "lower" : "upper"));
      }
    }
  }
  json_object_put(root);
  teardown();
}

TEST_CASE(node_commands_reject_bad_arguments)
{
  /* Bad arguments are refused before any DDS entity exists. */
  CHECK(run("run --domain 999") == 2 && strstr(out, "--domain 999"));
  CHECK(run("run --lease 0") == 2 && strstr(out, "--lease 0: expected seconds"));
  CHECK(run("run --bogus") == 2 && strstr(out, "usage: predictor run"));
  /* more samples than FlightPipeline's crossings hold: refused, never cut */
  CHECK(run("run --samples 5000") == 2 && strstr(out, "--samples = 5000: at most 4098"));
  /* adaptive: the most it may reach is what is refused */
  CHECK(run("run --target-rel-ci 0.05 --max-samples 5000") == 2 &&
        strstr(out, "--max-samples = 5000: at most 4098"));
  CHECK(run("run --target-rel-ci 0") == 2 && strstr(out, "--target-rel-ci 0: expected a number"));
  CHECK(run("run --target-rel-ci 0.05 --budget 0") == 2 && strstr(out, "--budget 0"));
  CHECK(run("run --target-rel-ci 0.05 --target-probability 1") == 2 &&
        strstr(out, "--target-probability 1: expected a probability strictly between 0 and 1"));
  CHECK(run("run --config /nonexistent/m.cfg") == 1 && strstr(out, "/nonexistent/m.cfg"));
  CHECK(run_exe(SIM_EXE, "--time-scale 0") == 2 && strstr(out, "--time-scale 0"));
  CHECK(run_exe(SIM_EXE, "--dropout 2") == 2 && strstr(out, "--dropout 2"));
  CHECK(run_exe(SIM_EXE, "extra") == 2 && strstr(out, "unexpected argument 'extra'"));
  CHECK(run_exe(SIM_EXE, "--config /nonexistent/m.cfg") == 1);
  CHECK(run_exe(SIM_EXE, "--help") == 0 && strstr(out, "usage: telemetry_sim"));
  CHECK(run_exe(MONITOR_EXE, "--domain x") == 2);
  CHECK(run_exe(MONITOR_EXE, "--duration -1") == 2);
  CHECK(run_exe(MONITOR_EXE, "--help") == 0 && strstr(out, "usage: fp_monitor"));
  /* an unknown topic is refused, naming it and the known ones (before DDS) */
  CHECK(run_exe(MONITOR_EXE, "--topics NodeStatus,Foo") == 2 &&
        strstr(out, "unknown topic 'Foo'") && strstr(out, "known topics: DeploymentEvent") &&
        strstr(out, "RouteRequest"));
  CHECK(run_exe(MONITOR_EXE, "--topics FlightPipelines") == 2 &&
        strstr(out, "unknown topic 'FlightPipelines'"));
  CHECK(run_exe(MONITOR_EXE, "--topics NodeStatus, --json") == 2 &&
        strstr(out, "unknown topic ''"));
  CHECK(run_exe(MONITOR_EXE, "extra") == 2 && strstr(out, "unexpected argument 'extra'"));
}

/* Adaptive sample size (issue 11): batches until the target probability's
 * containment radius has the relative half-width asked for, at the ground
 * and the working altitude, every body; or the capacity or budget stops it
 * and the JSON says so.  The half-width is recomputed here from the
 * levels' own radii and bounds. */
static double worst_rel_half_width(json_object *root, double p)
{
  double worst = -1.0;
  json_object *bodies = get(root, "bodies");
  for (size_t b = 0; bodies && b < json_object_array_length(bodies); b++) {
    json_object *levels = get(json_object_array_get_idx(bodies, b), "levels");
    for (size_t j = 0; levels && j < json_object_array_length(levels); j++) {
      json_object *l = json_object_array_get_idx(levels, j);
      double h = json_object_get_double(get(l, "h_agl_m"));
      if (h != 0.0 && h != 2000.0)
        continue;
      json_object *c = get(l, "containment");
      for (size_t k = 0; c && k < json_object_array_length(c); k++) {
        json_object *o = json_object_array_get_idx(c, k);
        if (json_object_get_double(get(o, "probability")) != p)
          continue;
        json_object *lo = get(o, "radius_lo_m"), *hi = get(o, "radius_hi_m");
        if (!lo || !hi)
          return INFINITY; /* never a radius without its interval */
        double hw = 0.5 * (json_object_get_double(hi) - json_object_get_double(lo)) /
                    json_object_get_double(get(o, "radius_m"));
        worst = hw > worst ? hw : worst;
      }
    }
  }
  return worst;
}

TEST_CASE(offline_adaptive_sample_size)
{
  setup();
  char json[512];
  snprintf(json, sizeof json, "%s/a.json", tmpdir);
  /* a first batch of 200 gives 0.07; 0.05 needs about 500 */
  CHECK(runf("offline --samples 200 --target-rel-ci 0.05 --out %s", json) == 0 &&
        strstr(out, "adaptive sample size:") && strstr(out, ": met"));
  json_object *root = json_object_from_file(json);
  CHECK(root != NULL);
  json_object *a = root ? get(root, "adaptive") : NULL;
  CHECK(a != NULL);
  if (a) {
    int n = json_object_get_int(get(a, "samples_used"));
    double hw = json_object_get_double(get(a, "rel_half_width"));
    CHECK(n > 200 && n <= 20000 && n == json_object_get_int(get(root, "samples")));
    CHECK(json_object_get_boolean(get(a, "target_met")));
    CHECK(strcmp(json_object_get_string(get(a, "stop_reason")), "target_met") == 0);
    CHECK(json_object_get_int(get(a, "batches")) >= 2);
    CHECK(hw <= 0.05 && hw > 0.0);
    CHECK_NEAR(worst_rel_half_width(root, 0.97), hw, 1e-9, "the worst level's, from the JSON");
    /* the 0.97 radius is published with its interval at every reached level */
    CHECK(json_object_get_double(get(a, "probability")) == 0.97);
  }
  json_object_put(root);
  /* capacity: 400 samples cannot reach 1 %; the JSON says what they reached */
  CHECK(runf("offline --samples 200 --target-rel-ci 0.01 --max-samples 400 "
             "--out %s", json) == 0 && strstr(out, "NOT met (stopped: capacity)"));
  root = json_object_from_file(json);
  a = root ? get(root, "adaptive") : NULL;
  CHECK(a != NULL);
  if (a) {
    int n = json_object_get_int(get(a, "samples_used"));
    CHECK(n > 200 && n <= 400);
    CHECK(!json_object_get_boolean(get(a, "target_met")));
    CHECK(strcmp(json_object_get_string(get(a, "stop_reason")), "capacity") == 0);
    CHECK(json_object_get_double(get(a, "rel_half_width")) > 0.01);
    CHECK_NEAR(worst_rel_half_width(root, 0.97), json_object_get_double(get(a, "rel_half_width")),
               1e-9, "reached, from the JSON");
  }
  json_object_put(root);
  /* a budget smaller than the first batch: the first batch, and said so */
  CHECK(runf("offline --samples 200 --target-rel-ci 0.01 --budget 0.001 "
             "--out %s", json) == 0 && strstr(out, "(stopped: time_budget)"));
  root = json_object_from_file(json);
  a = root ? get(root, "adaptive") : NULL;
  CHECK(a && json_object_get_int(get(a, "samples_used")) == 200 &&
        strcmp(json_object_get_string(get(a, "stop_reason")), "time_budget") == 0);
  json_object_put(root);
  /* a probability not among the containment ones joins them */
  CHECK(runf("offline --samples 200 --target-rel-ci 0.5 --target-probability "
             "0.95 --out %s", json) == 0);
  root = json_object_from_file(json);
  CHECK(root && worst_rel_half_width(root, 0.95) > 0.0);
  json_object_put(root);
  teardown();
}

TEST_CASE(offline_adaptive_bad_input_writes_nothing)
{
  setup();
  char json[512], cfg[512];
  snprintf(json, sizeof json, "%s/a.json", tmpdir);
  static const char *const bad[][2] = {
    { "--target-rel-ci 0", "--target-rel-ci 0: expected a number above 0" },
    { "--target-rel-ci -0.1", "--target-rel-ci -0.1: expected a number above 0" },
    { "--target-rel-ci 2", "--target-rel-ci 2: expected a number above 0 and at most 1" },
    { "--target-rel-ci x", "--target-rel-ci x" },
    { "--target-rel-ci 0.05 --target-probability 0", "--target-probability 0: expected a "
      "probability strictly between 0 and 1" },
    { "--target-rel-ci 0.05 --target-probability 1.5", "--target-probability 1.5" },
    { "--target-rel-ci 0.05 --budget 0", "--budget 0: expected a number above 0" },
    { "--target-rel-ci 0.05 --budget -3", "--budget -3" },
    { "--target-rel-ci 0.05 --max-samples 100", "--max-samples = 100 is below pipeline.samples = 500" },
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    int rc = runf("offline %s --out %s", bad[i][0], json);
    if (rc != 2 || !strstr(out, bad[i][1]))
      harness_fail(__FILE__, __LINE__, "'%s': exit %d, output '%s'", bad[i][0], rc, out);
    CHECK(!exists(json));
  }
  /* in the file: exit 1, naming the key */
  snprintf(cfg, sizeof cfg, "%s/t.cfg", tmpdir);
  CHECK(harness_mission_variant("s/  threads = 2;/  threads = 2; target_rel_ci = 0.0;/", cfg) ==
        0);
  CHECK(runf("offline --config %s --out %s", cfg, json) == 1 &&
        strstr(out, "pipeline.target_rel_ci = 0 must be in (0, 1]"));
  CHECK(harness_mission_variant(
            "s/  threads = 2;/  threads = 2; target_rel_ci = 0.1; time_budget_s = -1;/", cfg) == 0);
  CHECK(runf("offline --config %s --out %s", cfg, json) == 1 &&
        strstr(out, "pipeline.time_budget_s = -1 s must be in (0, 86400]"));
  CHECK(!exists(json));
  teardown();
}
