/* `predictor nominal`: the nominal descent of every body, as a table and JSON. */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "traj/nominal.h"

static int write_json(const char *path, const traj_nominal_t *nom)
{
  json_object *root = json_object_new_object();
  json_object *bodies = json_object_new_array();
  for (int b = 0; b < nom->n_bodies; b++) {
    const traj_nominal_body_t *nb = &nom->body[b];
    json_object *jb = json_object_new_object();
    json_object_object_add(jb, "name", json_object_new_string(nb->name));
    json_object *land = json_object_new_object();
    json_object_object_add(land, "time_s", json_num(nb->res.t_land_s));
    json_object_object_add(land, "east_m", json_num(nb->res.land[0]));
    json_object_object_add(land, "north_m", json_num(nb->res.land[1]));
    const double *v = nb->res.vel_land;
    json_object_object_add(land, "speed_mps", json_num(sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])));
    json_object_object_add(jb, "landing", land);
    json_object *levels = json_object_new_array();
    for (size_t j = 0; j < nb->n_levels; j++) {
      json_object *l = json_object_new_object();
      json_object_object_add(l, "h_agl_m", json_num(nb->h_agl_m[j]));
      json_object_object_add(l, "time_s", json_num(nb->t_s[j]));
      json_object_object_add(l, "east_m", json_num(nb->east_m[j]));
      json_object_object_add(l, "north_m", json_num(nb->north_m[j]));
      json_object_array_add(levels, l);
    }
    json_object_object_add(jb, "levels", levels);
    json_object_array_add(bodies, jb);
  }
  json_object_object_add(root, "bodies", bodies);
  int rc = json_write_atomic(path, root);
  json_object_put(root);
  return rc;
}

static void print_table(const traj_nominal_t *nom)
{
  printf("\nLanding (nominal)\n");
  printf("  %-10s %9s %10s %10s %11s\n", "body", "time s", "east m", "north m", "speed m/s");
  for (int b = 0; b < nom->n_bodies; b++) {
    const traj_nominal_body_t *nb = &nom->body[b];
    const double *v = nb->res.vel_land;
    printf("  %-10s %9.1f %10.0f %10.0f %11.2f\n", nb->name, nb->res.t_land_s, nb->res.land[0],
           nb->res.land[1], sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  }
  printf("\nCrossing of each whole kilometre above the site (time s / east m / north m)\n");
  printf("  %-7s", "h km");
  for (int b = 0; b < nom->n_bodies; b++)
    printf(" | %-26s", nom->body[b].name);
  printf("\n");
  size_t nl = nom->body[0].n_levels;
  for (size_t jj = nl; jj-- > 0;) {
    printf("  %-7.0f", nom->body[0].h_agl_m[jj] / 1000.0);
    for (int b = 0; b < nom->n_bodies; b++) {
      const traj_nominal_body_t *nb = &nom->body[b];
      if (isnan(nb->t_s[jj]))
        printf(" | %-26s", "   (above its start)");
      else
        printf(" | %7.1f %8.0f %8.0f ", nb->t_s[jj], nb->east_m[jj], nb->north_m[jj]);
    }
    printf("\n");
  }
}

int cmd_nominal(int argc, char **argv)
{
  static const struct option opts[] = {
    { "config", required_argument, NULL, 'c' },
    { "out", required_argument, NULL, 'o' },
    { "help", no_argument, NULL, 'h' },
    { NULL, 0, NULL, 0 },
  };
  const char *config = NULL, *out = NULL;
  int c;
  optind = 1;
  while ((c = getopt_long(argc, argv, "c:o:h", opts, NULL)) != -1) {
    switch (c) {
    case 'c': config = optarg; break;
    case 'o': out = optarg; break;
    case 'h':
      printf("usage: predictor nominal [--config FILE] [--out FILE.json]\n");
      return 0;
    default:
      fprintf(stderr, "usage: predictor nominal [--config FILE] [--out FILE.json]\n");
      return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "predictor nominal: unexpected argument '%s'\n", argv[optind]);
    return 2;
  }
  if (out && cli_check_out("--out", out) != 0)
    return 1;
  static mission_t m;
  static traj_scenario_t s;
  if (cli_load(config, &m, &s) != 0)
    return 1;
  fp_error_t err;
  traj_integrator_t *it = traj_integrator_create(1, &err);
  int rc = 1;
  if (!it) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    goto done;
  }
  double levels[TRAJ_NOMINAL_MAX_LEVELS];
  size_t nl = traj_km_levels(&s, levels, TRAJ_NOMINAL_MAX_LEVELS);
  static traj_nominal_t nom;
  if (traj_run_nominal(it, &s, levels, nl, &nom, &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    goto done;
  }
  cli_print_mission(&m, &s);
  print_table(&nom);
  rc = out ? write_json(out, &nom) : 0;
  if (rc == 0 && out)
    printf("\nwrote %s\n", out);
done:
  traj_integrator_destroy(it);
  traj_scenario_destroy(&s);
  return rc;
}
