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

int cmd_nominal(int argc, char **argv);
int cmd_bench(int argc, char **argv);

#endif
