/* The display's live exports (live_export.h). */
#define _POSIX_C_SOURCE 200809L
#include "live_export.h"

#include <pthread.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/export.h"
#include "fp/text.h"

/* What one rendering needs: a copy of the scene's pipelines and routes. */
typedef struct job {
  size_t n_bodies;
  char name[PV_MAX_BODIES][SCENE_NAME_LEN];
  bool no_data[PV_MAX_BODIES];
  char why[PV_MAX_BODIES][SCENE_WHY_LEN + 64];
  pv_pipeline_t pipe[PV_MAX_BODIES];
  size_t n_routes;
  char route_name[SCENE_MAX_HELIS][SCENE_NAME_LEN];
  exp_point_t route_pt[SCENE_MAX_HELIS][2];
} job_t;

struct live_export {
  http_server_t *h;
  char title[160];
  double p, block_m;
  pthread_t thread;
  pthread_mutex_t lock;
  pthread_cond_t cond;
  bool pending, stopping;
  job_t offered;   /* under lock */
  job_t work;      /* the thread's own */
  exp_circle_t circle[PV_MAX_BODIES * PV_MAX_LEVELS];
};

void lx_offer(live_export_t *x, const scene_t *s, double now_utc_s)
{
  if (!x)
    return;
  pthread_mutex_lock(&x->lock);
  job_t *j = &x->offered;
  j->n_bodies = s->n_bodies;
  for (size_t k = 0; k < s->n_bodies; k++) {
    fp_strcpy(j->name[k], sizeof j->name[k], s->body[k].name);
    const char *why = scene_body_no_data(s, k, now_utc_s, j->why[k], sizeof j->why[k]);
    j->no_data[k] = why != NULL;
    if (why && why != j->why[k])
      fp_strcpy(j->why[k], sizeof j->why[k], why);
    if (!why)
      j->pipe[k] = s->body[k].pipe;
  }
  j->n_routes = 0;
  for (size_t i = 0; i < SCENE_MAX_HELIS; i++) {
    const scene_heli_t *h = &s->heli[i];
    if (!h->id[0] || h->route_in != SCENE_USABLE || h->route.status != SCENE_ROUTE_OK)
      continue;
    snprintf(j->route_name[j->n_routes], SCENE_NAME_LEN, "%s", h->id);
    double alt = s->site_alt_m + s->working_h_agl_m;
    j->route_pt[j->n_routes][0] = (exp_point_t){ h->route.start_lat_deg, h->route.start_lon_deg,
                                                 alt };
    j->route_pt[j->n_routes][1] = (exp_point_t){ h->route.landing_lat_deg,
                                                 h->route.landing_lon_deg, alt };
    j->n_routes++;
  }
  x->pending = true;
  pthread_cond_signal(&x->cond);
  pthread_mutex_unlock(&x->lock);
}

/* Render the thread's job into the three documents and publish them. */
static void render(live_export_t *x)
{
  job_t *j = &x->work;
  const pv_pipeline_t *pp[PV_MAX_BODIES];
  const char *names[PV_MAX_BODIES], *no_data[PV_MAX_BODIES];
  for (size_t k = 0; k < j->n_bodies; k++) {
    pp[k] = j->no_data[k] ? NULL : &j->pipe[k];
    names[k] = j->name[k];
    no_data[k] = j->no_data[k] ? j->why[k] : NULL;
  }
  exp_route_t routes[SCENE_MAX_HELIS];
  for (size_t i = 0; i < j->n_routes; i++)
    routes[i] = (exp_route_t){ j->route_name[i], 2, j->route_pt[i] };
  exp_input_t in = { .title = x->title, .n_bodies = j->n_bodies, .pipe = pp, .names = names,
                     .no_data = no_data, .n_routes = j->n_routes, .route = routes };
  exp_add_containment(&in, x->p, x->circle, sizeof x->circle / sizeof x->circle[0]);
  static const exp_doc_t doc[HTTP_N_DOCS] = { [HTTP_DOC_GEOJSON] = EXP_DOC_GEOJSON,
                                              [HTTP_DOC_KML] = EXP_DOC_KML,
                                              [HTTP_DOC_AIRSPACE] = EXP_DOC_AIRSPACE };
  for (int d = 0; d < HTTP_N_DOCS; d++) {
    exp_buf_t b;
    exp_buf_init(&b);
    fp_error_t err = { FP_OK, "" };
    fp_status_t rc = exp_document(&in, doc[d], x->block_m, &b, &err);
    if (rc != FP_OK) {
      fprintf(stderr, "situation_display: export %d: %s\n", d, err.msg);
      exp_buf_free(&b);
      continue;
    }
    http_publish_doc(x->h, (http_doc_t)d, b.s, b.len); /* the server owns b.s now */
  }
}

static void *run(void *arg)
{
  live_export_t *x = arg;
  pthread_mutex_lock(&x->lock);
  for (;;) {
    while (!x->pending && !x->stopping)
      pthread_cond_wait(&x->cond, &x->lock);
    if (x->stopping)
      break;
    x->work = x->offered;
    x->pending = false;
    pthread_mutex_unlock(&x->lock);
    render(x);
    pthread_mutex_lock(&x->lock);
  }
  pthread_mutex_unlock(&x->lock);
  return NULL;
}

live_export_t *lx_start(http_server_t *h, const char *title, double p, double block_m)
{
  live_export_t *x = calloc(1, sizeof *x);
  if (!x)
    return NULL;
  x->h = h;
  fp_strcpy(x->title, sizeof x->title, title);
  x->p = p;
  x->block_m = block_m;
  pthread_mutex_init(&x->lock, NULL);
  pthread_cond_init(&x->cond, NULL);
  if (pthread_create(&x->thread, NULL, run, x) != 0) {
    pthread_cond_destroy(&x->cond);
    pthread_mutex_destroy(&x->lock);
    free(x);
    return NULL;
  }
  return x;
}

void lx_stop(live_export_t *x)
{
  if (!x)
    return;
  pthread_mutex_lock(&x->lock);
  x->stopping = true;
  pthread_cond_signal(&x->cond);
  pthread_mutex_unlock(&x->lock);
  pthread_join(x->thread, NULL);
  pthread_cond_destroy(&x->cond);
  pthread_mutex_destroy(&x->lock);
  free(x);
}
