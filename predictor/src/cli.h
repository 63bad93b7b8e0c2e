/*
 * The predictor's command-line helpers (cli.c), shared by the command
 * modules; each command module's entry point is declared here too and
 * called only by main.c.  Helpers print their error and return non-zero.
 */
#ifndef PREDICTOR_CLI_H
#define PREDICTOR_CLI_H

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

/* The commands (nominal.c, offline.c, study.c, run.c, bench.c): argv[0] is
 * the command's name; exit status 0, 1 (bad file, failure) or 2 (bad
 * argument). */
int cmd_nominal(int argc, char **argv);
int cmd_offline(int argc, char **argv);
int cmd_study(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_bench(int argc, char **argv);

#endif
