/*
 * predictor: the flight-pipeline predictor.  Offline modes need no DDS:
 *   predictor nominal [--config FILE] [--out FILE.json]
 *   predictor bench   [--config FILE] [--repeat N]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fp/geodesy.h"

static void usage(FILE *f)
{
  fprintf(f,
          "usage: predictor COMMAND [options]\n"
          "commands:\n"
          "  run [--config FILE] [--domain N] [--lease S] [--status-period S] [--samples N]\n"
          "      [--method f0|paper]\n"
          "      the predictor as a DDS process: publishes FlightPipeline and NodeStatus,\n"
          "      recomputes on DeploymentEvent and WindSounding (docs/topics.md)\n"
          "  nominal [--config FILE] [--out FILE.json]\n"
          "      integrate the nominal descent of every body; print landing points and\n"
          "      the crossing of each whole kilometre above the site\n"
          "  offline [--config FILE] [--samples N] [--sampler halton|mc|rqmc] [--seed S]\n"
          "          [--method f0|paper] [--threads T] --out FILE.json\n"
          "      flight pipelines of every body under uncertainty (Zou 2024 section 2):\n"
          "      radius, safe time, earliest and expected time per altitude level\n"
          "  study convergence [--config FILE] [--reference N] [--seeds K] [--method M]\n"
          "                    [--out FILE.csv]\n"
          "      Fig. 6: expected landing against N for Halton, Monte Carlo and RQMC\n"
          "  study radius [--config FILE] [--samples N] [--method M] [--out FILE.csv]\n"
          "      Fig. 5: ground radius for MC and Halton at large N and the design's\n"
          "  bench [--config FILE] [--repeat N] [--body NAME | --pipeline [--method M]]\n"
          "      microseconds per trajectory for each body, and the landing error\n"
          "      against a tight-tolerance reference run\n"
          "Without --config the embedded default mission (%s) is used.\n",
          MISSION_BUILTIN_NAME);
}

int cli_load(const char *config, mission_t *m, traj_scenario_t *s)
{
  fp_error_t err;
  fp_status_t rc = mission_load(config, m, &err);
  if (rc != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  if (traj_scenario_create(s, m, &err) != FP_OK) {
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

int main(int argc, char **argv)
{
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const char *cmd = argv[1];
  if (strcmp(cmd, "-h") == 0 || strcmp(cmd, "--help") == 0) {
    usage(stdout);
    return 0;
  }
  if (strcmp(cmd, "nominal") == 0)
    return cmd_nominal(argc - 1, argv + 1);
  if (strcmp(cmd, "offline") == 0)
    return cmd_offline(argc - 1, argv + 1);
  if (strcmp(cmd, "run") == 0)
    return cmd_run(argc - 1, argv + 1);
  if (strcmp(cmd, "study") == 0)
    return cmd_study(argc - 1, argv + 1);
  if (strcmp(cmd, "bench") == 0)
    return cmd_bench(argc - 1, argv + 1);
  fprintf(stderr, "predictor: unknown command '%s'\n", cmd);
  usage(stderr);
  return 2;
}
