/*
 * predictor: the flight-pipeline predictor.  This file only dispatches to
 * the command modules (cli.h); `predictor COMMAND --help` gives each
 * command's options.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static void usage(FILE *f)
{
  fprintf(f,
          "usage: predictor COMMAND [options]   (predictor COMMAND --help: its options)\n"
          "commands:\n"
          "  run [--config FILE] [--domain N] [--lease S] [--status-period S] [--samples N]\n"
          "      [--strength N] [--node-name NAME] [--republish-period S] [--clock SPEC]\n"
          "      [--max-skew S] [--method f0|paper] [--target-rel-ci X [--target-probability P]\n"
          "      [--budget S] [--max-samples N]] [--no-learn]\n"
          "      the predictor as a DDS process: publishes FlightPipeline and NodeStatus,\n"
          "      recomputes on every valid DeploymentEvent, WindSounding and BodyTrack\n"
          "      (docs/topics.md)\n"
          "  nominal [--config FILE] [--out FILE.json]\n"
          "      integrate the nominal descent of every body; print landing points and\n"
          "      the crossing of each whole kilometre above the site\n"
          "  offline [--config FILE] [--samples N] [--sampler halton|mc|rqmc] [--seed S]\n"
          "          [--method f0|paper] [--threads T] [--target-rel-ci X\n"
          "          [--target-probability P] [--budget S] [--max-samples N]] [--out FILE.json]\n"
          "          [--geojson FILE] [--kml FILE] [--airspace FILE] [--plot FILE.svg]\n"
          "          [--deployment-utc TIME] [--airspace-block M]\n"
          "      flight pipelines of every body under uncertainty (Zou 2024 section 2):\n"
          "      radius, safe time, earliest and expected time per altitude level; as\n"
          "      GeoJSON, KML, an airspace summary and a plot (docs/exports.md)\n"
          "  study convergence [--config FILE] [--reference N] [--seeds K] [--method M]\n"
          "                    [--out FILE.csv] [--plot FILE.svg]\n"
          "      Fig. 6: expected landing against N for Halton, Monte Carlo and RQMC\n"
          "  study radius [--config FILE] [--samples N] [--method M] [--out FILE.csv]\n"
          "               [--plot FILE.svg]\n"
          "      Fig. 5: ground radius for MC and Halton at large N and the design's\n"
          "  bench [--config FILE] [--repeat N] [--body NAME | --pipeline [--method M] |\n"
          "        --learn SECONDS]\n"
          "      microseconds per trajectory for each body (or, with --pipeline, the wall\n"
          "      time of full pipeline updates), and the landing error against a\n"
          "      tight-tolerance reference run (--learn: one live update that learns\n"
          "      from a simulated track up to SECONDS after deployment)\n"
          "  hindcast DIR|FILE.csv... [--sounding FILE.csv] [--out-csv FILE]\n"
          "           [--summary-csv FILE] [--plot-dir DIR] [--samples N] [--step S]\n"
          "           [--threads T] [--mass KG] [--cds M2] [--bin M] [--pos-sigma M]\n"
          "           [--vel-sigma MPS] [--wind-model paper|sounding] [--rate-trend B]\n"
          "           [--rate-trend-3sigma S] [--no-learn] [--quiet]\n"
          "      recorded descents predicted every S s from their tracks through the\n"
          "      re-prediction of `run`, scored against their real splash points beside\n"
          "      the SondeHub method and velocity extrapolation (docs/model.md)\n"
          "  mission-from-descent DESCENT.csv --sounding OTHER.csv --out M.cfg\n"
          "           [--wind-out FILE.wind] [--mass KG] [--cds M2] [--bin M] [--samples N]\n"
          "           [--wind-model paper|sounding] [--rate-trend B] [--rate-trend-3sigma S]\n"
          "           [--no-learn]\n"
          "      the mission of a recorded descent, OTHER's profile as its sounding\n"
          "      (docs/configuration.md)\n"
          "Without --config the embedded default mission (%s) is used.\n"
          "Exit status: 0 done, 1 a bad file or a failure, 2 a bad argument.\n",
          MISSION_BUILTIN_NAME);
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
  if (strcmp(cmd, "hindcast") == 0)
    return cmd_hindcast(argc - 1, argv + 1);
  if (strcmp(cmd, "mission-from-descent") == 0)
    return cmd_mission_from_descent(argc - 1, argv + 1);
  fprintf(stderr, "predictor: unknown command '%s'\n", cmd);
  usage(stderr);
  return 2;
}
