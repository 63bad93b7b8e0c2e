/*
 * `predictor run`: the predictor as a DDS process.  It publishes the
 * pipelines of the mission's plan at start, then recomputes whenever a
 * valid DeploymentEvent, WindSounding or BodyTrack arrives: a track
 * re-predicts its body (and, for the capsule, the parts not yet separated)
 * from the measured state with the measured uncertainty.  Inputs are drained before
 * each computation, so a burst costs one computation and the newest inputs
 * win; bad samples are rejected, counted by reason on NodeStatus and change
 * nothing.  A failed computation republishes the last good levels marked
 * PIPELINE_FAILED, never silence.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fp/clock.h"
#include "fp/node.h"
#include "fp/node_loop.h"
#include "fp/text.h"
#include "node_io.h"
#include "traj/pipeline.h"
#include "traj/tracking.h"

#define NODE "predictor"

static const char *node_name = NODE; /* NodeStatus key */

typedef struct run_state {
  mission_t m;                 /* the mission as updated by inputs */
  mission_t dep_scratch;       /* a DeploymentEvent's candidate mission: held here, not
                                * allocated per sample, so that no event is dropped
                                * for want of memory */
  traj_scenario_t s;
  pipe_t *p;
  tracking_t *tr;              /* every body's accepted fixes (traj/tracking.h) */
  /* the last good pipelines as published, republished marked failed when a
   * computation fails (the pipe's own result may be half overwritten) */
  int n_good;
  fp_FlightPipeline good[TRAJ_MAX_BODIES];
  fp_PipelineLevel good_levels[TRAJ_MAX_BODIES][fp_MAX_PIPELINE_LEVELS];
  fp_ContainmentRadius good_contain[TRAJ_MAX_BODIES][fp_MAX_PIPELINE_LEVELS * fp_MAX_CONTAINMENT];
  fp_Crossing good_cross[TRAJ_MAX_BODIES][fp_MAX_CROSSINGS];
  pio_meta_t meta;
  uint64_t seq;
  double last_write_mono;      /* when the pipelines were last written */
  fpn_counters_t counters;
  double last_compute_ms;
  char detail[1200];
  bool failed;
  bool model_ok;               /* false after a failed rebuild, until one succeeds */
  /* newest accepted input times per kind, to reject stale or reordered ones */
  double dep_t, wind_t;
  uint32_t dep_seq_seen, wind_seq_seen;
  /* newest accepted track per body, and whether it awaits a computation */
  bool has_track[TRAJ_MAX_BODIES], track_new[TRAJ_MAX_BODIES];
  pio_track_t track[TRAJ_MAX_BODIES];
  /* the track before it, and each track's height above the site: when a
   * level was passed is interpolated between the last track above it and
   * the first below */
  bool has_prev[TRAJ_MAX_BODIES];
  pio_track_t prev[TRAJ_MAX_BODIES];
  double track_h[TRAJ_MAX_BODIES], prev_h[TRAJ_MAX_BODIES];
  /* per body: its passages of this deployment (pio_passages_apply) */
  pio_passages_t passages[TRAJ_MAX_BODIES];
  fp_clock_t clock;            /* --clock: every message time is judged on it */
  double max_skew_s;
} run_state_t;

static const char *usage_text =
    "usage: predictor run [--config FILE] [--domain N] [--lease SECONDS]\n"
    "                     [--status-period SECONDS] [--samples N] [--method f0|paper]\n"
    "                     [--strength N] [--node-name NAME] [--republish-period S]\n"
    "                     [--clock SPEC] [--max-skew SECONDS] [--target-rel-ci X ...]\n"
    "                     [--no-learn]\n"
    "  publishes FlightPipeline and NodeStatus; recomputes on every valid\n"
    "  DeploymentEvent, WindSounding and BodyTrack\n"
    "  --config FILE    mission file (default: the embedded default mission)\n"
    "  --domain N       DDS domain (default: Cyclone's, or CYCLONEDDS_URI's)\n"
    "  --lease S        liveliness lease of the pipelines (1): the main loop must\n"
    "                   go round within it\n"
    "  --status-period S  NodeStatus period (1)\n"
    "  --samples N      samples per pipeline (default: the mission's pipeline.samples;\n"
    "                   at most what FlightPipeline's crossings hold)\n"
    "  --target-rel-ci X [--target-probability P] [--budget S] [--max-samples N]\n"
    "                   adaptive sample size, as for predictor offline; N at most\n"
    "                   what FlightPipeline's crossings hold (its default)\n"
    "  --strength N     ownership strength of the pipelines (hot standby: the\n"
    "                   primary runs stronger than the standby; 0)\n"
    "  --node-name NAME NodeStatus key: predictor, or predictor-... (give each\n"
    "                   copy its own; default predictor)\n"
    "  --republish-period S  write the unchanged pipelines again every S seconds\n"
    "                   (1; 0: only when they change)\n"
    "  --clock SPEC     the clock it reasons on: system (default), or\n"
    "                   sim:ORIGIN_UTC_S:SCALE for a faster-than-real-time run\n"
    "  --max-skew S     input times more than S ahead of the clock are rejected (5)\n"
    "  --no-learn       no learning from the track (uncertainty.learn = false): a\n"
    "                   BodyTrack restarts the body's prediction from its newest\n"
    "                   smoothed state with the prior's spread; FlightPipeline.learned\n"
    "                   states nothing learned\n"
    "  seconds: from 0.05 to 86400\n";

/* The samples a pipe_t must hold: the adaptive ceiling (by default what
 * FlightPipeline's crossings hold), else pipeline.samples. */
static int capacity(const mission_t *m)
{
  if (!(m->pipeline.target_rel_ci > 0.0))
    return m->pipeline.samples;
  int cap = m->pipeline.max_samples > 0 ? m->pipeline.max_samples : fp_MAX_CROSSINGS + 2;
  return cap > m->pipeline.samples ? cap : m->pipeline.samples;
}

static int build(run_state_t *st, fp_error_t *err)
{
  traj_scenario_destroy(&st->s);
  pipe_destroy(st->p);
  st->p = NULL;
  if (traj_scenario_create(&st->s, &st->m, err) != FP_OK)
    return 1;
  st->p = pipe_create(&st->s, &st->m, capacity(&st->m), st->m.pipeline.threads, err);
  return st->p ? 0 : 1;
}

static void write_pipelines(run_state_t *st, dds_entity_t wr_pipe)
{
  st->last_write_mono = fp_mono_s();
  for (int b = 0; b < st->n_good; b++)
    fpn_write(wr_pipe, &st->good[b], &st->counters, NODE, "FlightPipeline");
}
static void publish_status(run_state_t *st, dds_entity_t wr_status)
{
  fpn_status_publish(wr_status, node_name, st->failed ? "degraded" : "ok", &st->clock,
                     &st->counters, st->last_compute_ms, st->detail);
}

/* Mark the published pipelines that a failed computation would have
 * replaced failed (failed_body < 0: every one; else that body's, and for
 * the capsule every part without its own track, which the capsule's
 * computation carries) and republish (the levels are the last good ones). */
static void publish_failed_body(run_state_t *st, dds_entity_t wr_pipe, const char *what,
                                const fp_error_t *err, int failed_body)
{
  st->failed = true;
  snprintf(st->detail, sizeof st->detail, "%s failed: %s", what, err->msg);
  fprintf(stderr, NODE ": %s\n", st->detail);
  if (st->n_good == 0) {
    /* Nothing good yet: say so for every body rather than stay silent. */
    for (int b = 0; b < st->s.n_bodies; b++) {
      fp_FlightPipeline *g = &st->good[b];
      memset(g, 0, sizeof *g);
      fp_strcpy(g->body, sizeof g->body, st->s.body[b].name);
      g->t_origin_utc_s = st->meta.t_origin_utc_s;
      g->origin_latitude_deg = st->m.deployment.latitude_deg;
      g->origin_longitude_deg = st->m.deployment.longitude_deg;
      g->origin_altitude_m = st->m.site.altitude_m;
      g->computed_utc_s = fp_clock_now(&st->clock);
      g->expected_landing_time_s = g->expected_landing_east_m = NAN;
      g->expected_landing_north_m = g->latest_landing_time_s = NAN;
      g->track_t_utc_s = NAN;
      g->levels._buffer = st->good_levels[b];
      g->crossings._buffer = st->good_cross[b];
      g->crossing_h_agl_m = st->m.route.working_h_agl_m;
      g->crossing_band_m = st->m.pipeline.level_step_m;
    }
    st->n_good = st->s.n_bodies;
    for (int b = 0; b < st->n_good; b++) {
      st->good[b].seq = ++st->seq;
      st->good[b].status = fp_PIPELINE_NO_DATA;
      fp_strcpy(st->good[b].status_text, sizeof st->good[b].status_text, st->detail);
    }
    write_pipelines(st, wr_pipe);
    return;
  }
  for (int b = 0; b < st->n_good; b++) {
    if (failed_body >= 0 && b != failed_body && (failed_body != 0 || st->has_track[b]))
      continue;
    st->good[b].seq = ++st->seq;
    st->good[b].status = fp_PIPELINE_FAILED;
    fp_strcpy(st->good[b].status_text, sizeof st->good[b].status_text, st->detail);
  }
  write_pipelines(st, wr_pipe);
}

static void publish_failed(run_state_t *st, dds_entity_t wr_pipe, const char *what,
                           const fp_error_t *err)
{
  publish_failed_body(st, wr_pipe, what, err, -1);
}

/* Body b's passages into its new pipeline, and learnt from it (see
 * pio_passages_apply: known passage times stay; a passage made certain by
 * the body's own track holds for the deployment). */
static void note_passages(run_state_t *st, int b, int track_body)
{
  const pio_track_t *tr = track_body >= 0 ? &st->track[track_body] : NULL;
  const pio_track_t *prev = tr && st->has_prev[track_body] ? &st->prev[track_body] : NULL;
  pio_passages_apply(&st->passages[b], &st->good[b], tr,
                     tr ? st->track_h[track_body] : (double)NAN, prev,
                     prev ? st->prev_h[track_body] : (double)NAN, b == track_body);
}

/* One computation (the plan when track_body < 0); its bodies replace their
 * entries in st->good.  Returns false on failure (err filled). */
static bool compute(run_state_t *st, int track_body, fp_error_t *err)
{
  pipe_request_t rq = pipe_request_from_mission(&st->m);
  rq.max_samples = capacity(&st->m);
  if (track_body >= 0 &&
      tracking_fill_request(st->tr, &st->s, &st->m, track_body, &rq, err) != FP_OK)
    return false;
  const pipe_result_t *r = NULL;
  st->meta.computed_utc_s = fp_clock_now(&st->clock);
  if (pipe_compute(st->p, &rq, &r, err) != FP_OK)
    return false;
  st->last_compute_ms = r->compute_ms;
  const char *what = isnan(st->meta.t_origin_utc_s) ? "plan: no deployment event yet"
                     : track_body >= 0              ? "live: from tracking"
                                                    : "live: from the deployment event";
  /* the outcome's field is FlightPipeline.sample_size (pio_pipeline_to_msg);
   * the text says it too, for a human reading the status */
  char text[256];
  const pipe_adaptive_t *ad = &r->adaptive;
  if (ad->on)
    snprintf(text, sizeof text, "%s; adaptive N %d: %g radius half-width %.3f, target %.3f %s "
             "(%s)", what, r->samples, ad->probability, ad->rel_half_width, ad->target_rel_ci,
             ad->met ? "met" : "not met", pipe_stop_name(ad->stop));
  else
    fp_strcpy(text, sizeof text, what);
  for (int b = 0; b < r->n_bodies; b++) {
    if (!r->body[b].computed)
      continue;
    pio_meta_t meta = st->meta;
    if (track_body >= 0) {
      meta.track_seq = st->track[track_body].seq;
      meta.track_t_utc_s = st->track[track_body].t_utc_s;
      meta.valid_from_utc_s = fmax(meta.valid_from_utc_s, meta.track_t_utc_s);
    }
    pio_pipeline_to_msg(st->p, r, b, &st->m, &meta, ++st->seq, fp_PIPELINE_OK, text,
                        &st->good[b], st->good_levels[b], st->good_contain[b],
                        st->good_cross[b]);
    if (track_body >= 0) /* what the track taught this computation */
      pio_learned_to_msg(tracking_learned(st->tr, track_body), &st->good[b].learned);
    note_passages(st, b, track_body);
  }
  if (st->n_good < r->n_bodies)
    st->n_good = r->n_bodies;
  return true;
}

/* Recompute what the new inputs call for and publish every pipeline:
 * the plan when the model changed, then each body with a new track (the
 * capsule's first: it also carries the parts not yet separated).  A body
 * whose re-prediction fails is published failed; the others go on. */
static void compute_and_publish(run_state_t *st, dds_entity_t wr_pipe, bool model_changed)
{
  fp_error_t err;
  bool any_failed = false;
  if (model_changed) {
    if (!compute(st, -1, &err)) {
      publish_failed(st, wr_pipe, "computation", &err);
      return;
    }
    for (int b = 0; b < st->s.n_bodies; b++)
      st->track_new[b] = st->has_track[b];
  }
  for (int b = 0; b < st->s.n_bodies; b++) {
    if (!st->track_new[b])
      continue;
    st->track_new[b] = false;
    /* one computation ends, the next begins: the loop is working, so its
     * liveliness holds across a round of several (a slow machine's round
     * of three may take longer than the lease; each one alone does not) */
    fpn_tick();
    if (!compute(st, b, &err)) {
      /* that body's pipeline is failed; the others' own tracks still count */
      publish_failed_body(st, wr_pipe, "re-prediction from tracking", &err, b);
      any_failed = true;
    }
  }
  if (any_failed) {
    write_pipelines(st, wr_pipe); /* the bodies computed after a failure */
    return;
  }
  st->failed = false;
  snprintf(st->detail, sizeof st->detail, "pipelines up to seq %llu, last computed in %.1f ms",
           (unsigned long long)st->seq, st->last_compute_ms);
  write_pipelines(st, wr_pipe);
}

/* A BodyTrack: validated, newer than the body's last, kept for its body. */
static bool on_track(void *ctx, const void *sample)
{
  run_state_t *st = ctx;
  const fp_BodyTrack *tr = sample;
  fp_error_t err;
  const char *reason = "track_invalid";
  pio_track_t t;
  if (pio_track_from_msg(tr, &st->s, &st->m, st->meta.t_origin_utc_s, &t, &reason,
                         &err) != FP_OK) {
    fpn_reject(&st->counters, NODE, reason, "%s", err.msg);
    return false;
  }
  double now = fp_clock_now(&st->clock);
  if (fp_clock_judge(tr->t_utc_s, now, st->max_skew_s) > 0) {
    fpn_reject(&st->counters, NODE, "track_future",
               "BodyTrack body %.32s seq %u at %.3f s is %.3f s ahead of the clock (at most "
               "%g s)", tr->body, tr->seq, tr->t_utc_s, tr->t_utc_s - now, st->max_skew_s);
    return false;
  }
  /* against the body's history: order, impossible motion, the gate */
  tracking_fix_t f = { .t_s = t.t_rel_s, .pos_sigma_m = t.pos_3sigma_m / 3.0,
                       .vel_sigma_mps = t.vel_3sigma_mps / 3.0, .t_utc_s = t.t_utc_s,
                       .seq = t.seq };
  memcpy(f.y, t.y, sizeof f.y);
  tracking_verdict_t v = tracking_add_fix(st->tr, &st->s, t.body, &f, &err);
  if (v != TRACKING_ACCEPTED) {
    fpn_reject(&st->counters, NODE, tracking_reason(v), "BodyTrack body %.32s seq %u: %s",
               tr->body, tr->seq, err.msg);
    return false;
  }
  fpn_accept(&st->counters);
  st->has_prev[t.body] = st->has_track[t.body];
  st->prev[t.body] = st->track[t.body];
  st->prev_h[t.body] = st->track_h[t.body];
  st->track[t.body] = t;
  st->track_h[t.body] = traj_height_agl(&st->s, t.y);
  st->has_track[t.body] = st->track_new[t.body] = true;
  return true;
}

/* While the model cannot be built, tracks cannot be placed: count them. */
static bool on_track_unplaceable(void *ctx, const void *sample)
{
  run_state_t *st = ctx;
  const fp_BodyTrack *tr = sample;
  fpn_reject(&st->counters, NODE, "track_model_unavailable",
             "BodyTrack body %s seq %u: the model could not be rebuilt (%s)", tr->body, tr->seq,
             st->detail);
  return false;
}

/* A DeploymentEvent: validated, newer than the last; starts a new timeline. */
static bool on_deployment(void *ctx, const void *sample)
{
  run_state_t *st = ctx;
  const fp_DeploymentEvent *e = sample;
  fp_error_t err;
  if (pio_deployment_mission(e, &st->m, &err) != FP_OK) {
    /* another mission's event never touches this timeline */
    fpn_reject(&st->counters, NODE, "deployment_other_mission", "%s", err.msg);
    return false;
  }
  double now = fp_clock_now(&st->clock);
  if (fp_clock_judge(e->t_utc_s, now, st->max_skew_s) > 0) {
    fpn_reject(&st->counters, NODE, "deployment_future",
               "DeploymentEvent mission %.32s seq %u at %.3f s is %.3f s ahead of the clock "
               "(at most %g s)", e->mission, e->seq, e->t_utc_s, e->t_utc_s - now,
               st->max_skew_s);
    return false;
  }
  if (st->dep_seq_seen && e->t_utc_s <= st->dep_t) {
    fpn_reject(&st->counters, NODE, "deployment_stale",
               "DeploymentEvent mission %s seq %u at %.3f s is not newer than %.3f s",
               e->mission, e->seq, e->t_utc_s, st->dep_t);
    return false;
  }
  mission_t *tmp = &st->dep_scratch;
  *tmp = st->m;
  if (pio_deployment_from_msg(e, tmp, &err) != FP_OK) {
    fpn_reject(&st->counters, NODE, "deployment_invalid", "%s", err.msg);
    return false;
  }
  fpn_accept(&st->counters);
  st->m = *tmp;
  st->dep_t = e->t_utc_s;
  st->dep_seq_seen = e->seq ? e->seq : 1;
  st->meta.t_origin_utc_s = e->t_utc_s;
  st->meta.deployment_seq = e->seq;
  /* a new timeline: earlier tracks, what they taught and passages belong
   * to the old one */
  tracking_reset(st->tr);
  memset(st->has_track, 0, sizeof st->has_track);
  memset(st->track_new, 0, sizeof st->track_new);
  memset(st->has_prev, 0, sizeof st->has_prev);
  for (int b = 0; b < TRAJ_MAX_BODIES; b++)
    pio_passages_reset(&st->passages[b]);
  st->meta.valid_from_utc_s = fmax(st->meta.valid_from_utc_s, e->t_utc_s);
  return true;
}

/* A WindSounding: validated, newer than the last; replaces the profile. */
static bool on_wind(void *ctx, const void *sample)
{
  run_state_t *st = ctx;
  const fp_WindSounding *w = sample;
  fp_error_t err;
  double now = fp_clock_now(&st->clock);
  if (fp_clock_judge(w->t_utc_s, now, st->max_skew_s) > 0) {
    fpn_reject(&st->counters, NODE, "wind_future",
               "WindSounding station %.32s seq %u at %.3f s is %.3f s ahead of the clock (at "
               "most %g s)", w->station, w->seq, w->t_utc_s, w->t_utc_s - now, st->max_skew_s);
    return false;
  }
  if (st->wind_seq_seen && w->t_utc_s <= st->wind_t) {
    fpn_reject(&st->counters, NODE, "wind_stale",
               "WindSounding station %s seq %u at %.3f s is not newer than %.3f s",
               w->station, w->seq, w->t_utc_s, st->wind_t);
    return false;
  }
  wind_profile_t *prof = malloc(sizeof *prof);
  if (!prof)
    return false;
  if (pio_wind_from_msg(w, prof, &err) != FP_OK) {
    fpn_reject(&st->counters, NODE, "wind_invalid", "%s", err.msg);
    free(prof);
    return false;
  }
  /* The sounding wind model needs its age and distance (fp/mission.h). */
  if (st->m.wind_model == MISSION_WIND_SOUNDING && (!wind_has_time(prof) || !wind_has_place(prof))) {
    fpn_reject(&st->counters, NODE, "wind_no_time_place",
               "WindSounding station %.32s seq %u states no %s; uncertainty.wind_model = "
               "\"sounding\" needs sounding_t_utc_s, latitude_deg and longitude_deg",
               w->station, w->seq, wind_has_time(prof) ? "place" : "time");
    free(prof);
    return false;
  }
  st->m.wind = *prof;
  free(prof);
  fpn_accept(&st->counters);
  st->wind_t = w->t_utc_s;
  st->wind_seq_seen = w->seq ? w->seq : 1;
  snprintf(st->m.wind_file, sizeof st->m.wind_file, "WindSounding %.32s", w->station);
  fp_strcpy(st->meta.wind_station, sizeof st->meta.wind_station, w->station);
  st->meta.wind_seq = w->seq;
  st->meta.valid_from_utc_s = fmax(st->meta.valid_from_utc_s, w->t_utc_s);
  return true;
}

/* The predictor's own options, beside the node options of every process
 * (fp/node_loop.h: one parser and one set of limits; without --max-age,
 * the predictor judges no pipeline's age). */
typedef struct run_opts {
  long samples;
  double republish;
  mission_estimator_t method;
  bool method_set;
  bool no_learn;
  cli_adaptive_t adapt;
} run_opts_t;

enum { RUN_OPT_NO_LEARN = 256 }; /* long only */

static int run_option(void *ctx, int c, const char *arg)
{
  run_opts_t *ro = ctx;
  int handled = cli_adaptive_option(c, arg, &ro->adapt);
  if (handled != 0)
    return handled;
  switch (c) {
  case 'm':
    if (cli_parse_method(arg, &ro->method))
      return -1;
    ro->method_set = true;
    return 1;
  case RUN_OPT_NO_LEARN:
    ro->no_learn = true;
    return 1;
  case 'n':
    return cli_parse_long("--samples", arg, FP_SAMPLES_MIN, FP_SAMPLES_MAX, &ro->samples) ? -1
                                                                                          : 1;
  case 'R': {
    /* 0: never; otherwise the shared range of seconds */
    char *end;
    if (*arg && strtod(arg, &end) == 0.0 && *end == '\0')
      ro->republish = 0.0;
    else if (fpn_parse_seconds(NODE, "--republish-period", arg, &ro->republish) < 0) {
      fprintf(stderr, NODE ": --republish-period 0 writes only when the pipelines change\n");
      return -1;
    }
    return 1;
  }
  default: return 0;
  }
}

/* The main loop's readers, writers and state (fpn_node_run's context). */
typedef struct run_loop {
  run_state_t *st;
  fpn_node_t node;
  dds_entity_t rd_dep, rd_wind, rd_track, wr_pipe, wr_stat;
  double republish;
} run_loop_t;

static void loop_status(void *ctx)
{
  run_loop_t *l = ctx;
  publish_status(l->st, l->wr_stat);
}

/* One round of the loop: inputs drained, then one computation. */
static void loop_step(void *ctx)
{
  run_loop_t *l = ctx;
  run_state_t *st = l->st;
  fp_error_t err;
  bool dep = fpn_node_take(&l->node, l->rd_dep, FPN_TOPIC_DEPLOYMENT, on_deployment, st);
  bool wind = fpn_node_take(&l->node, l->rd_wind, FPN_TOPIC_WIND, on_wind, st);
  if (dep || wind) {
    st->model_ok = build(st, &err) == 0;
    if (!st->model_ok)
      publish_failed(st, l->wr_pipe, "rebuilding the model", &err);
  }
  bool model_ok = st->model_ok;
  /* tracks after the rebuild: they are placed in the new frame and time
   * (and drained even when it failed, so the loop never spins on them) */
  bool track = fpn_node_take(&l->node, l->rd_track, FPN_TOPIC_TRACK,
                             model_ok ? on_track : on_track_unplaceable, st);
  if (model_ok && (dep || wind || track))
    compute_and_publish(st, l->wr_pipe, dep || wind);
  if (dep || wind || track)
    publish_status(st, l->wr_stat);
  /* Unchanged pipelines again (same seq) every --republish-period: a
   * reader that lost the predictor's liveliness while still matched (a
   * link cut shorter than the participant lease) regains it only from
   * the writer's own traffic, and a standby's readers get its samples. */
  if (l->republish > 0.0 && st->n_good > 0 && fp_mono_s() - st->last_write_mono >= l->republish)
    write_pipelines(st, l->wr_pipe);
}

int cmd_run(int argc, char **argv)
{
  static const struct option own[] = {
    { "samples", required_argument, NULL, 'n' },
    { "republish-period", required_argument, NULL, 'R' },
    { "method", required_argument, NULL, 'm' },
    { "no-learn", no_argument, NULL, RUN_OPT_NO_LEARN },
    CLI_ADAPTIVE_OPTIONS,
    { NULL, 0, NULL, 0 },
  };
  static run_loop_t loop;
  static run_state_t st;
  memset(&st, 0, sizeof st);
  fpn_node_opts_t o;
  fpn_node_init(&loop.node, NODE, &o, &st.counters);
  run_opts_t ro = { .samples = -1, .republish = 1.0, .method = MISSION_ESTIMATOR_F0,
                    .adapt = CLI_ADAPTIVE_UNSET };
  int prc = fpn_node_parse(&loop.node, argc, argv, FPN_OPT_LEASE | FPN_OPT_STRENGTH, own,
                           "n:R:m:X:P:B:M:", usage_text, run_option, &ro);
  if (prc >= 0)
    return prc;
  long samples = ro.samples;
  cli_adaptive_t adapt = ro.adapt;
  long domain = o.domain, strength = o.strength;
  double lease = o.lease_s, period = o.status_period_s;
  fp_clock_t clock = o.clock;
  double max_skew = o.max_skew_s;
  node_name = o.node_name;
  st.meta.t_origin_utc_s = NAN;
  st.meta.track_t_utc_s = NAN;
  st.clock = clock;
  st.max_skew_s = max_skew;
  /* the mission file is the first input: the plan is valid from now */
  st.meta.valid_from_utc_s = fp_clock_now(&clock);
  for (int b = 0; b < TRAJ_MAX_BODIES; b++)
    pio_passages_reset(&st.passages[b]);
  fp_strcpy(st.meta.wind_station, sizeof st.meta.wind_station, "mission file");
  if (fpn_node_mission(&loop.node, &st.m) != 0)
    return 1;
  fp_error_t err;
  if (samples > 0)
    st.m.pipeline.samples = (int)samples;
  if (ro.method_set)
    cli_apply_method(&st.m, ro.method);
  if (ro.no_learn)
    st.m.learn = false;
  cli_apply_adaptive(&st.m, &adapt);
  if (cli_check_adaptive(&st.m, &adapt, samples) != 0)
    return 2;
  if (mission_validate(&st.m, &err) != FP_OK) { /* the options against the mission */
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 2;
  }
  /* Every sampled trajectory's crossing of the working altitude goes on
   * FlightPipeline (the route planner's sample risk sums their weights):
   * more samples than it holds would be cut, so they are refused; with an
   * adaptive target, the most it may reach (pipeline.max_samples). */
  bool adaptive = st.m.pipeline.target_rel_ci > 0.0;
  bool by_option = adaptive && st.m.pipeline.max_samples > 0 ? adapt.max_samples > 0
                                                             : samples > 0;
  if (capacity(&st.m) - 2 > fp_MAX_CROSSINGS) {
    fprintf(stderr, "predictor run: %s = %d: at most %d on DDS (FlightPipeline carries every "
            "sampled trajectory's crossing of the working altitude, MAX_CROSSINGS = %d, plus "
            "the two design schemes)\n",
            adaptive && st.m.pipeline.max_samples > 0
              ? (by_option ? "--max-samples" : "pipeline.max_samples")
              : (by_option ? "--samples" : "pipeline.samples"),
            capacity(&st.m), fp_MAX_CROSSINGS + 2, fp_MAX_CROSSINGS);
    return by_option ? 2 : 1;
  }
  if (build(&st, &err)) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  st.model_ok = true;
  if (!(st.tr = tracking_create(TRACKING_DEFAULT_CAPACITY, &err))) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  if (fpn_node_open(&loop.node) != 0)
    return 1;
  dds_entity_t pp = loop.node.pp;
  /* Input readers keep all (bounded, fp/node.h): a valid event followed by
   * a flood of invalid ones must not be lost while a computation runs (the
   * writers still keep only the latest for late joiners). */
  loop.rd_dep = fpn_reader(pp, FPN_T_DEPLOYMENT, -1);
  loop.rd_wind = fpn_reader(pp, FPN_T_WIND, -1);
  loop.rd_track = fpn_reader(pp, FPN_T_TRACK, 0);
  loop.wr_pipe = fpn_writer(pp, FPN_T_PIPELINE, lease, (int)strength);
  dds_entity_t rds[3] = { loop.rd_dep, loop.rd_wind, loop.rd_track };
  if (fpn_node_ready(&loop.node, rds, 3, loop.wr_pipe >= 0) != 0)
    return 1;
  loop.st = &st;
  loop.wr_stat = loop.node.wr_status;
  loop.republish = ro.republish;

  printf(NODE ": %s, domain %ld, ownership strength %ld, mission %s; publishing the plan\n",
         node_name, domain, strength, st.m.source);
  fflush(stdout);
  compute_and_publish(&st, loop.wr_pipe, true);
  publish_status(&st, loop.wr_stat);
  loop.node.next_status_s = fp_mono_s() + period;
  fpn_node_run(&loop.node, 0.1, loop_step, loop_status, &loop);
  fpn_node_close(&loop.node);
  pipe_destroy(st.p);
  tracking_destroy(st.tr);
  traj_scenario_destroy(&st.s);
  return 0;
}
