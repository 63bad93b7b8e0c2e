/* fp_monitor against a real predictor on a private loopback domain:
 * --list ends once discovery has settled, --json prints one parseable
 * object per sample with the IDL's field names. */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <json-c/json.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "fp/node.h"
#include "itest.h"

static char out[8 << 20]; /* 6 s of pipelines as JSON: a few MB */

/* Run the monitor with args on the test's domain; exit status, stdout in
 * out, wall seconds in *secs. */
static int monitor(const char *args, double *secs)
{
  char cmd[1024];
  snprintf(cmd, sizeof cmd, "%s --domain %s %s", MONITOR_EXE, itest_domain_arg(), args);
  double t0 = fp_mono_s();
  FILE *p = popen(cmd, "r");
  size_t n = p ? fread(out, 1, sizeof out - 1, p) : 0;
  out[n] = '\0';
  int st = p ? pclose(p) : -1;
  *secs = fp_mono_s() - t0;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static pid_t predictor(void)
{
  static char a0[] = PREDICTOR_EXE, a1[] = "run", a2[] = "--domain", a4[] = "--samples",
              a5[] = "50", a6[] = "--status-period", a7[] = "0.2";
  char *argv[] = { a0, a1, a2, itest_domain_arg(), a4, a5, a6, a7, NULL };
  return itest_spawn(argv, NULL);
}

TEST_CASE(list_ends_alone)
{
  itest_loopback();
  CHECK(itest_domain() >= 0);
  double secs;
  /* nothing else on the domain: settled after the minimum wait */
  CHECK(monitor("--list", &secs) == 0);
  CHECK(strstr(out, "participants:") && strstr(out, "process fp_monitor"));
  CHECK(secs < 5.0);
  /* --duration bounds it */
  CHECK(monitor("--list --duration 0.3", &secs) == 0);
  CHECK(secs < 2.0 && strstr(out, "participants:"));
}

TEST_CASE(list_sees_the_predictor_and_ends)
{
  itest_loopback();
  CHECK(itest_domain() >= 0);
  pid_t pr = predictor();
  dds_sleepfor(DDS_MSECS(1500)); /* the predictor's entities exist */
  double secs;
  CHECK(monitor("--list", &secs) == 0);
  CHECK(secs < 8.0);
  CHECK(strstr(out, "process predictor"));
  CHECK(strstr(out, "FlightPipeline   fp::FlightPipeline") &&
        strstr(out, "exclusive")); /* the writer with its QoS */
  CHECK(strstr(out, "DeploymentEvent"));
  /* the same as JSON lines */
  CHECK(monitor("--list --json", &secs) == 0);
  int participants = 0, writers = 0;
  for (char *line = strtok(out, "\n"); line; line = strtok(NULL, "\n")) {
    json_object *o = json_tokener_parse(line);
    CHECK(o != NULL);
    json_object *v;
    if (o && json_object_object_get_ex(o, "participant", &v))
      participants++;
    if (o && json_object_object_get_ex(o, "writer", &v)) {
      json_object *t;
      if (json_object_object_get_ex(v, "topic", &t) &&
          strcmp(json_object_get_string(t), "FlightPipeline") == 0)
        writers++;
    }
    json_object_put(o);
  }
  CHECK(participants >= 2 && writers >= 1);
  CHECK(WIFSIGNALED(itest_stop(pr, SIGTERM)) == false);
}

TEST_CASE(json_one_object_per_sample)
{
  itest_loopback();
  CHECK(itest_domain() >= 0);
  pid_t pr = predictor();
  double secs;
  CHECK(monitor("--json --topics FlightPipeline,NodeStatus --duration 6", &secs) == 0);
  int pipelines = 0, statuses = 0, lines = 0;
  for (char *line = strtok(out, "\n"); line; line = strtok(NULL, "\n")) {
    lines++;
    json_object *o = json_tokener_parse(line);
    if (!o) {
      harness_fail(__FILE__, __LINE__, "not one JSON object: '%.200s'", line);
      continue;
    }
    json_object *topic, *s, *v;
    CHECK(json_object_object_get_ex(o, "topic", &topic));
    CHECK(json_object_object_get_ex(o, "sample", &s));
    const char *t = json_object_get_string(topic);
    if (strcmp(t, "FlightPipeline") == 0 && json_object_is_type(s, json_type_object)) {
      pipelines++;
      CHECK(json_object_object_get_ex(s, "body", &v));
      CHECK(json_object_object_get_ex(s, "status", &v) &&
            strcmp(json_object_get_string(v), "PIPELINE_OK") == 0);
      CHECK(json_object_object_get_ex(s, "samples", &v) && json_object_get_int(v) == 50);
      /* a fixed N: the sample size's mode and stop by name */
      json_object *z, *zm, *zs;
      CHECK(json_object_object_get_ex(s, "sample_size", &z) &&
            json_object_object_get_ex(z, "mode", &zm) &&
            strcmp(json_object_get_string(zm), "SAMPLES_FIXED") == 0 &&
            json_object_object_get_ex(z, "stop", &zs) &&
            strcmp(json_object_get_string(zs), "STOP_FIXED") == 0);
      CHECK(json_object_object_get_ex(s, "levels", &v) &&
            json_object_array_length(v) > 10);
      json_object *l0 = json_object_array_get_idx(v, 0), *st;
      CHECK(l0 && json_object_object_get_ex(l0, "state", &st) &&
            strncmp(json_object_get_string(st), "LEVEL_", 6) == 0);
      /* the ground level is reached: the mission's five containment radii,
       * each bound's state by name */
      json_object *cn, *c0, *hs;
      CHECK(l0 && json_object_object_get_ex(l0, "containment", &cn) &&
            json_object_array_length(cn) == 5);
      c0 = cn ? json_object_array_get_idx(cn, 0) : NULL;
      CHECK(c0 && json_object_object_get_ex(c0, "hi_state", &hs) &&
            strncmp(json_object_get_string(hs), "BOUND_", 6) == 0);
      CHECK(json_object_object_get_ex(s, "crossings", &v) &&
            json_object_is_type(v, json_type_array));
    } else if (strcmp(t, "NodeStatus") == 0) {
      statuses++;
      CHECK(json_object_object_get_ex(s, "node", &v) &&
            strcmp(json_object_get_string(v), "predictor") == 0);
      CHECK(json_object_object_get_ex(s, "rejected", &v) &&
            json_object_is_type(v, json_type_array));
    } else {
      harness_fail(__FILE__, __LINE__, "topic %s not asked for", t);
    }
    json_object_put(o);
  }
  CHECK(pipelines >= 3); /* capsule, cover, drogue at least once */
  CHECK(statuses >= 2);
  CHECK(lines == pipelines + statuses);
  itest_stop(pr, SIGTERM);
}
