/*
 * The situation picture's store (see display/scene.h): the latest state of
 * every body, helicopter and node, as the node sets it.  The validators are
 * scene_validate.c, what is no data and why scene_nodata.c, the JSON
 * snapshot scene_render.c.
 */
#include "display/scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/geodesy.h"
#include "fp/text.h"

scene_t *scene_create(const mission_t *m, double max_age_s, double max_skew_s)
{
  scene_t *s = calloc(1, sizeof *s);
  if (!s)
    return NULL;
  fp_strcpy(s->mission, sizeof s->mission, m->name);
  fp_strcpy(s->site_name, sizeof s->site_name, m->site.name);
  s->site_lat_deg = m->site.latitude_deg;
  s->site_lon_deg = m->site.longitude_deg;
  s->site_alt_m = m->site.altitude_m;
  s->working_h_agl_m = m->route.working_h_agl_m;
  s->level_step_m = m->pipeline.level_step_m;
  s->decision_containment = m->decision.pipeline == MISSION_DECISION_CONTAINMENT;
  s->decision_probability = m->decision.probability;
  s->max_age_s = max_age_s;
  s->max_skew_s = max_skew_s;
  fp_strcpy(s->body[0].name, SCENE_NAME_LEN, m->capsule.name);
  s->n_bodies = 1;
  for (int i = 0; i < m->n_parts && s->n_bodies < PV_MAX_BODIES; i++)
    fp_strcpy(s->body[s->n_bodies++].name, SCENE_NAME_LEN, m->part[i].name);
  return s;
}

void scene_destroy(scene_t *s)
{
  free(s);
}

int scene_body_index(const scene_t *s, const char *name)
{
  for (size_t k = 0; k < s->n_bodies; k++)
    if (strcmp(s->body[k].name, name) == 0)
      return (int)k;
  return -1;
}

void scene_set_pipeline(scene_t *s, size_t k, const pv_pipeline_t *p)
{
  scene_body_t *b = &s->body[k];
  /* only the levels and crossings present: the struct is 200 kB */
  memcpy(&b->pipe, p, offsetof(pv_pipeline_t, level));
  memcpy(b->pipe.level, p->level, p->n * sizeof p->level[0]);
  b->pipe.crossing_h_agl_m = p->crossing_h_agl_m;
  b->pipe.crossing_band_m = p->crossing_band_m;
  b->pipe.n_cross = 0; /* not shown */
  b->pipe_in = SCENE_USABLE;
  b->pipe_why[0] = '\0';
}

void scene_reject_pipeline(scene_t *s, size_t k, const char *why)
{
  s->body[k].pipe_in = SCENE_REJECTED;
  fp_strcpy(s->body[k].pipe_why, SCENE_WHY_LEN, why);
}

void scene_set_track(scene_t *s, size_t k, const scene_track_t *t)
{
  s->body[k].track = *t;
  s->body[k].track_in = SCENE_USABLE;
  s->body[k].track_why[0] = '\0';
}

void scene_reject_track(scene_t *s, size_t k, const char *why)
{
  s->body[k].track_in = SCENE_REJECTED;
  fp_strcpy(s->body[k].track_why, SCENE_WHY_LEN, why);
}

scene_heli_t *scene_heli(scene_t *s, const char *id, double now_s)
{
  int free_slot = -1, stalest = -1;
  for (int i = 0; i < SCENE_MAX_HELIS; i++) {
    scene_heli_t *h = &s->heli[i];
    if (h->id[0] == '\0') {
      if (free_slot < 0)
        free_slot = i;
    } else if (strcmp(h->id, id) == 0) {
      h->heard_s = now_s;
      return h;
    } else if (!(now_s - h->heard_s <= s->max_age_s) &&
               (stalest < 0 || h->heard_s < s->heli[stalest].heard_s)) {
      stalest = i;
    }
  }
  int i = free_slot >= 0 ? free_slot : stalest;
  if (i < 0)
    return NULL;
  scene_heli_t *h = &s->heli[i];
  memset(h, 0, sizeof *h);
  fp_strcpy(h->id, sizeof h->id, id);
  h->heard_s = now_s;
  return h;
}

bool scene_set_node(scene_t *s, const scene_node_t *n)
{
  for (size_t i = 0; i < s->n_nodes; i++)
    if (strcmp(s->node[i].node, n->node) == 0) {
      s->node[i] = *n;
      return true;
    }
  if (s->n_nodes == SCENE_MAX_NODES)
    return false;
  s->node[s->n_nodes++] = *n;
  return true;
}

size_t scene_expire(scene_t *s, double now_s)
{
  size_t gone = 0;
  for (int i = 0; i < SCENE_MAX_HELIS; i++)
    if (s->heli[i].id[0] != '\0' && !(now_s - s->heli[i].heard_s <= s->max_age_s)) {
      s->heli[i].id[0] = '\0';
      gone++;
    }
  return gone;
}

const char *scene_verdict_name(scene_verdict_t v)
{
  switch (v) {
  case SCENE_SAFE_BY_TIME: return "SAFE_BY_TIME";
  case SCENE_SAFE_BY_DISTANCE: return "SAFE_BY_DISTANCE";
  case SCENE_AT_RISK: return "AT_RISK";
  case SCENE_NO_DATA: return "NO_DATA";
  }
  return "NO_DATA";
}

void scene_enu_to_ll(double olat_deg, double olon_deg, double oalt_m, double east_m,
                     double north_m, double h_m, double *lat_deg, double *lon_deg)
{
  geo_frame_t f;
  geo_frame_init(&f, olat_deg * GEO_DEG, olon_deg * GEO_DEG, oalt_m);
  geo_frame_point(&f, east_m, north_m, h_m, lat_deg, lon_deg, NULL);
}
