/* Shared pieces of the predictor's command-line modes. */
#ifndef PREDICTOR_CLI_H
#define PREDICTOR_CLI_H

#include "fp/mission.h"
#include "traj/model.h"

/* Load the mission named by --config (NULL: the embedded default) and build
 * its scenario.  Prints the error and returns non-zero on failure. */
int cli_load(const char *config, mission_t *m, traj_scenario_t *s);

/* Print the mission summary a range officer reads first. */
void cli_print_mission(const mission_t *m, const traj_scenario_t *s);

/* A JSON number, or NULL (serialised as null) when v is not finite. */
struct json_object;
struct json_object *json_num(double v);
/* Serialise and write atomically; prints the error and returns non-zero. */
int json_write_atomic(const char *path, struct json_object *root);

/* Option parsing shared by the modes; print the error and return non-zero. */
int cli_parse_long(const char *opt, const char *arg, long lo, long hi, long *out);
int cli_parse_sampler(const char *arg, mission_sampler_t *out);
/* --method f0|paper (the estimator, docs/model.md) */
int cli_parse_method(const char *arg, mission_estimator_t *out);
/* Set the mission's estimator; "paper" also selects the paper's Halton
 * points (a --sampler given after it still overrides). */
void cli_apply_method(mission_t *m, mission_estimator_t method);

/* Table-4-style tables of every body's pipeline. */
struct pipe_result;
void cli_print_pipelines(const struct pipe_result *r, double cover_p);

int cmd_nominal(int argc, char **argv);
int cmd_offline(int argc, char **argv);
int cmd_study(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_bench(int argc, char **argv);

#endif
