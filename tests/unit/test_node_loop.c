/*
 * The node skeleton's option parsing (common/src/node_loop.c): every
 * process's common options land in fpn_node_opts_t with the shared limits,
 * the options a process does not take are refused, its own go to its
 * callback, and the exit statuses are those the processes always had
 * (0 after --help, 2 for a bad argument, 1 for a mission that does not
 * load).  No DDS traffic.
 */
#include "harness.h"

#include <string.h>

#include "fp/mission.h"
#include "fp/node_loop.h"

static fpn_node_t node;
static fpn_node_opts_t opts;
static fpn_counters_t counters;

typedef struct own {
  int replan_seen;
  double replan;
} own_t;

static int own_option(void *ctx, int c, const char *arg)
{
  own_t *o = ctx;
  if (c != 'r')
    return 0;
  o->replan_seen++;
  return fpn_parse_seconds("test_node", "--replan-period", arg, &o->replan);
}

static const struct option own_opts[] = {
  { "replan-period", required_argument, NULL, 'r' },
  { NULL, 0, NULL, 0 },
};

/* Parse a NULL-terminated list of arguments (argv[0] added). */
static int parse(unsigned common, own_t *own, const char *const *args)
{
  static char buf[32][64];
  char *argv[33];
  int argc = 0;
  argv[argc++] = strcpy(buf[0], "test_node");
  for (int i = 0; args[i]; i++, argc++)
    argv[argc] = strncpy(buf[argc], args[i], sizeof buf[0] - 1);
  argv[argc] = NULL;
  fpn_node_init(&node, "safety_monitor", &opts, &counters);
  return fpn_node_parse(&node, argc, argv, common, own_opts, "r:", "usage: test\n", own_option,
                        own);
}

TEST_CASE(common_and_own_options_land_where_they_belong)
{
  own_t own = { 0, 5.0 };
  const char *a[] = { "--config", "m.cfg", "--domain", "17", "--max-age", "30",
                      "--status-period", "0.5", "--lease", "2", "--strength", "9",
                      "--node-name", "safety_monitor-b", "--max-skew", "3",
                      "--replan-period", "7", NULL };
  CHECK(parse(FPN_OPT_ALL, &own, a) == -1);
  CHECK(strcmp(opts.config, "m.cfg") == 0);
  CHECK(opts.domain == 17);
  CHECK_NEAR(opts.max_age_s, 30.0, 0.0, "as given");
  CHECK_NEAR(opts.status_period_s, 0.5, 0.0, "as given");
  CHECK_NEAR(opts.lease_s, 2.0, 0.0, "as given");
  CHECK(opts.strength == 9);
  CHECK(strcmp(opts.node_name, "safety_monitor-b") == 0);
  CHECK_NEAR(opts.max_skew_s, 3.0, 0.0, "as given");
  CHECK(own.replan_seen == 1);
  CHECK_NEAR(own.replan, 7.0, 0.0, "as given");
  /* short forms, as the processes always took them */
  const char *s[] = { "-d", "3", "-r", "9", NULL };
  CHECK(parse(FPN_OPT_ALL, &own, s) == -1);
  CHECK(opts.domain == 3);
  CHECK_NEAR(own.replan, 9.0, 0.0, "as given");
}

TEST_CASE(defaults_without_options)
{
  own_t own = { 0, 5.0 };
  const char *a[] = { NULL };
  CHECK(parse(FPN_OPT_ALL, &own, a) == -1);
  fpn_node_opts_t d = fpn_node_opts_default("safety_monitor");
  CHECK(opts.config == NULL && opts.domain == d.domain && opts.strength == d.strength);
  CHECK(opts.max_age_s == d.max_age_s && opts.lease_s == d.lease_s);
  CHECK(strcmp(opts.node_name, "safety_monitor") == 0);
  CHECK(own.replan_seen == 0);
}

TEST_CASE(options_a_process_does_not_take_are_refused)
{
  own_t own = { 0, 5.0 };
  /* the display: no --lease, no --strength; the predictor: no --max-age */
  const char *lease[] = { "--lease", "2", NULL }, *l[] = { "-l", "2", NULL };
  const char *strength[] = { "--strength", "1", NULL };
  const char *age[] = { "--max-age", "9", NULL };
  CHECK(parse(FPN_OPT_MAX_AGE, &own, lease) == 2);
  CHECK(parse(FPN_OPT_MAX_AGE, &own, l) == 2);
  CHECK(parse(FPN_OPT_MAX_AGE, &own, strength) == 2);
  CHECK(parse(FPN_OPT_LEASE | FPN_OPT_STRENGTH, &own, age) == 2);
  CHECK(parse(FPN_OPT_LEASE | FPN_OPT_STRENGTH, &own, lease) == -1);
  CHECK_NEAR(opts.lease_s, 2.0, 0.0, "taken where it belongs");
}

TEST_CASE(exit_statuses_are_the_processes)
{
  own_t own = { 0, 5.0 };
  const char *help[] = { "--domain", "3", "--help", NULL };
  const char *unknown[] = { "--bogus", NULL };
  const char *operand[] = { "extra", NULL };
  const char *domain[] = { "--domain", "999", NULL };
  const char *own_bad[] = { "--replan-period", "0.01", NULL };
  const char *name_bad[] = { "--node-name", "predictor", NULL };
  const char *clock_bad[] = { "--clock", "sundial", NULL };
  CHECK(parse(FPN_OPT_ALL, &own, help) == 0);
  CHECK(parse(FPN_OPT_ALL, &own, unknown) == 2);
  CHECK(parse(FPN_OPT_ALL, &own, operand) == 2);
  CHECK(parse(FPN_OPT_ALL, &own, domain) == 2);
  CHECK(parse(FPN_OPT_ALL, &own, own_bad) == 2);
  CHECK(parse(FPN_OPT_ALL, &own, name_bad) == 2); /* NodeStatus only as oneself */
  CHECK(parse(FPN_OPT_ALL, &own, clock_bad) == 2);
}

TEST_CASE(the_mission_loads_or_the_exit_status_says_why)
{
  static mission_t m;
  own_t own = { 0, 5.0 };
  const char *none[] = { NULL };
  CHECK(parse(FPN_OPT_ALL, &own, none) == -1);
  CHECK(fpn_node_mission(&node, &m) == 0); /* the embedded mission */
  CHECK(m.n_parts >= 1);
  const char *missing[] = { "--config", "/nonexistent/mission.cfg", NULL };
  CHECK(parse(FPN_OPT_ALL, &own, missing) == -1);
  CHECK(fpn_node_mission(&node, &m) == 1);
}
