/*
 * The predictor's command-line helpers (cli.c), shared by the command
 * modules; each command module's entry point is declared here too and
 * called only by main.c.  Helpers print their error and return non-zero.
 */
#ifndef PREDICTOR_CLI_H
#define PREDICTOR_CLI_H

#include <math.h>

#include "fp/limits.h"
#include "fp/mission.h"
#include "traj/model.h"

/* Load the mission named by --config (NULL: the embedded default) and build
 * its scenario.  Prints the error and returns non-zero on failure. */
int cli_load(const char *config, mission_t *m, traj_scenario_t *s);

/* Print the mission summary a range officer reads first. */
void cli_print_mission(const mission_t *m, const traj_scenario_t *s);

/* Option values: a whole number in [lo, hi] for option opt, a sampler name.
 * Print the error and return non-zero. */
int cli_parse_long(const char *opt, const char *arg, long lo, long hi, long *out);
int cli_parse_sampler(const char *arg, mission_sampler_t *out);

/* An output file of option opt (--out) can be written: its directory exists
 * and is writable, and it is not a directory itself.  Checked before any
 * computation; prints the error (naming the directory) and returns 1. */
int cli_check_out(const char *opt, const char *path);

/* A JSON number, or NULL (serialised as null) when v is not finite. */
struct json_object;
struct json_object *json_num(double v);
/* Serialise and write atomically; prints the error and returns non-zero. */
int json_write_atomic(const char *path, struct json_object *root);

/* --method f0|paper (the estimator, docs/model.md) */
int cli_parse_method(const char *arg, mission_estimator_t *out);
/* Set the mission's estimator; "paper" also selects the paper's Halton
 * points (a --sampler given after it still overrides). */
void cli_apply_method(mission_t *m, mission_estimator_t method);

/* The mission's options of the computing commands (offline, study, bench):
 * --config FILE ('c') and --method f0|paper ('m').  cli_next_option() is
 * getopt_long() that takes these two into *o itself: it returns the next
 * other option character, -1 at the end, or CLI_BAD_VALUE for a bad
 * --method (printed: exit 2).  cli_mission_load() loads the mission
 * (cli_load()) and applies --method when it was given. */
typedef struct cli_mission_opts {
  const char *config; /* NULL: the built-in mission */
  mission_estimator_t method;
  bool method_set;
} cli_mission_opts_t;
#define CLI_MISSION_UNSET { NULL, MISSION_ESTIMATOR_F0, false }
#define CLI_BAD_VALUE (-2)
struct option;
int cli_next_option(int argc, char **argv, const char *shortopts, const struct option *opts,
                    cli_mission_opts_t *o);
int cli_mission_load(const cli_mission_opts_t *o, mission_t *m, traj_scenario_t *s);

/* The adaptive sample size's options (offline, run; docs/model.md,
 * "Adaptive sample size"): --target-rel-ci X (0 < X <= 1), --target-probability
 * P (0 < P < 1), --budget S (0 < S <= 86400 s), --max-samples N.  Unset: NAN,
 * -1.  cli_adaptive_option() handles option character c ('X', 'P', 'B', 'M'):
 * 1 handled, 0 not one of them, -1 bad value (printed: exit 2). */
typedef struct cli_adaptive {
  double target_rel_ci, probability, budget_s;
  long max_samples;
} cli_adaptive_t;
#define CLI_ADAPTIVE_UNSET { NAN, NAN, NAN, -1 }
#define CLI_ADAPTIVE_OPTIONS                                                                  \
  { "target-rel-ci", required_argument, NULL, 'X' },                                         \
  { "target-probability", required_argument, NULL, 'P' },                                    \
  { "budget", required_argument, NULL, 'B' }, { "max-samples", required_argument, NULL, 'M' }
int cli_adaptive_option(int c, const char *arg, cli_adaptive_t *a);
/* Set them on the mission (after it is loaded). */
void cli_apply_adaptive(mission_t *m, const cli_adaptive_t *a);
/* After cli_apply_adaptive(): the adaptive ceiling is not below the first
 * batch (--samples, or pipeline.samples); prints naming the options. */
int cli_check_adaptive(const mission_t *m, const cli_adaptive_t *a, long samples);
/* The printed summary of an adaptive computation (nothing for a fixed N). */
struct pipe_result;
void cli_print_adaptive(const struct pipe_result *r);

/* The commands (nominal.c, offline.c, study.c, run.c, bench.c, hindcast.c): argv[0] is
 * the command's name; exit status 0, 1 (bad file, failure) or 2 (bad
 * argument). */
int cmd_nominal(int argc, char **argv);
int cmd_offline(int argc, char **argv);
int cmd_study(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_bench(int argc, char **argv);
/* hindcast.c: recorded descents (docs/model.md, "Real descents") */
int cmd_hindcast(int argc, char **argv);
int cmd_mission_from_descent(int argc, char **argv);

#endif
