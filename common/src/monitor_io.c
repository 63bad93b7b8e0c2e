/* What the monitoring processes receive, validated (see fp/monitor_io.h). */
#include "fp/monitor_io.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fp/limits.h"

static fp_status_t bound_from_msg(fp_BoundState b, pv_bound_t *out)
{
  switch (b) {
  case fp_BOUND_FORMED: *out = PV_BOUND_FORMED; return FP_OK;
  case fp_BOUND_TOO_FEW_SAMPLES: *out = PV_BOUND_TOO_FEW_SAMPLES; return FP_OK;
  }
  return FP_ERR_RANGE;
}

/* A reached level's containment radii; a bound not formed reads NaN (its
 * figure on the wire is not read). */
static fp_status_t containment_from_msg(const fp_PipelineLevel *l, uint32_t k, const char *src,
                                        pv_level_t *v, fp_error_t *err)
{
  if (l->containment._length > PV_MAX_CONTAINMENT)
    return fp_fail(err, FP_ERR_RANGE, "%s: level %u: %u containment radii, at most %d", src, k,
                   l->containment._length, PV_MAX_CONTAINMENT);
  if (l->containment._length && !l->containment._buffer)
    return fp_fail(err, FP_ERR_MISSING, "%s: level %u: containment without a buffer", src, k);
  for (uint32_t c = 0; c < l->containment._length; c++) {
    const fp_ContainmentRadius *q = &l->containment._buffer[c];
    pv_containment_t *o = &v->contain[c];
    if (bound_from_msg(q->lo_state, &o->lo_state) != FP_OK ||
        bound_from_msg(q->hi_state, &o->hi_state) != FP_OK)
      return fp_fail(err, FP_ERR_RANGE, "%s: level %u: containment %u bound state %d/%d "
                     "unknown", src, k, c, (int)q->lo_state, (int)q->hi_state);
    o->probability = q->probability;
    o->radius_m = q->radius_m;
    o->radius_lo_m = o->lo_state == PV_BOUND_FORMED ? q->radius_lo_m : (double)NAN;
    o->radius_hi_m = o->hi_state == PV_BOUND_FORMED ? q->radius_hi_m : (double)NAN;
    o->n_eff = q->effective_samples;
  }
  v->n_contain = l->containment._length;
  return FP_OK;
}

/* The sample-size outcome: unknown enum values refused here, the rest by
 * pv_sample_size_validate (pv_validate).  Fields a state does not use are
 * not read: NaN, false, 0 or empty. */
static fp_status_t sample_size_from_msg(const fp_FlightPipeline *msg, const char *src,
                                        pv_sample_size_t *o, fp_error_t *err)
{
  const fp_SampleSize *z = &msg->sample_size;
  *o = (pv_sample_size_t){ .samples = msg->samples, .target_rel_ci = NAN,
                           .target_probability = NAN, .time_budget_s = NAN,
                           .reached_rel_ci = NAN, .worst_h_agl_m = NAN };
  switch (z->mode) {
  case fp_SAMPLES_FIXED: o->mode = PV_SAMPLES_FIXED; break;
  case fp_SAMPLES_ADAPTIVE: o->mode = PV_SAMPLES_ADAPTIVE; break;
  default:
    return fp_fail(err, FP_ERR_RANGE, "%s: sample_size.mode %d unknown", src, (int)z->mode);
  }
  switch (z->stop) {
  case fp_STOP_FIXED: o->stop = PV_STOP_FIXED; break;
  case fp_STOP_TARGET_MET: o->stop = PV_STOP_TARGET_MET; break;
  case fp_STOP_TIME_BUDGET: o->stop = PV_STOP_TIME_BUDGET; break;
  case fp_STOP_MAX_SAMPLES: o->stop = PV_STOP_MAX_SAMPLES; break;
  default:
    return fp_fail(err, FP_ERR_RANGE, "%s: sample_size.stop %d unknown", src, (int)z->stop);
  }
  switch (z->reached_state) {
  case fp_WIDTH_NOT_JUDGED: o->reached_state = PV_WIDTH_NOT_JUDGED; break;
  case fp_WIDTH_FINITE: o->reached_state = PV_WIDTH_FINITE; break;
  case fp_WIDTH_INFINITE: o->reached_state = PV_WIDTH_INFINITE; break;
  case fp_WIDTH_NO_LEVEL: o->reached_state = PV_WIDTH_NO_LEVEL; break;
  default:
    return fp_fail(err, FP_ERR_RANGE, "%s: sample_size.reached_state %d unknown", src,
                   (int)z->reached_state);
  }
  if (o->mode == PV_SAMPLES_FIXED)
    return FP_OK;
  o->batches = z->batches;
  o->target_rel_ci = z->target_rel_ci;
  o->target_probability = z->target_probability;
  o->has_time_budget = z->has_time_budget;
  if (z->has_time_budget)
    o->time_budget_s = z->time_budget_s;
  o->max_samples = z->max_samples;
  if (o->reached_state == PV_WIDTH_FINITE)
    o->reached_rel_ci = z->reached_rel_ci;
  if (o->reached_state == PV_WIDTH_FINITE || o->reached_state == PV_WIDTH_INFINITE) {
    fp_strcpy(o->worst_body, sizeof o->worst_body, z->worst_body);
    o->worst_h_agl_m = z->worst_h_agl_m;
  }
  return FP_OK;
}

fp_status_t mio_pipeline_from_msg(const fp_FlightPipeline *msg, pv_pipeline_t *work,
                                  fp_error_t *err)
{
  fp_status_t rc;
  char src[96];
  snprintf(src, sizeof src, "FlightPipeline body %.32s seq %llu", msg->body,
           (unsigned long long)msg->seq);
  if (msg->levels._length > PV_MAX_LEVELS || msg->crossings._length > PV_MAX_CROSSINGS)
    return fp_fail(err, FP_ERR_RANGE, "%s: %u levels and %u crossings, at most %d and %d", src,
                   msg->levels._length, msg->crossings._length, PV_MAX_LEVELS,
                   PV_MAX_CROSSINGS);
  if ((msg->levels._length && !msg->levels._buffer) ||
      (msg->crossings._length && !msg->crossings._buffer))
    return fp_fail(err, FP_ERR_MISSING, "%s: sequence without a buffer", src);
  if (msg->body[0] == '\0')
    return fp_fail(err, FP_ERR_MISSING, "%s: empty body name", src);
  pv_pipeline_t *w = work;
  switch (msg->status) {
  case fp_PIPELINE_OK: w->status = PV_PIPE_OK; break;
  case fp_PIPELINE_FAILED: w->status = PV_PIPE_FAILED; break;
  case fp_PIPELINE_NO_DATA: w->status = PV_PIPE_NO_DATA; break;
  default: return fp_fail(err, FP_ERR_RANGE, "%s: status %d unknown", src, (int)msg->status);
  }
  fp_strcpy(w->body, sizeof w->body, msg->body);
  w->seq = msg->seq;
  w->t_origin_utc_s = msg->t_origin_utc_s;
  w->valid_from_utc_s = msg->valid_from_utc_s;
  w->origin_lat_deg = msg->origin_latitude_deg;
  w->origin_lon_deg = msg->origin_longitude_deg;
  w->origin_alt_m = msg->origin_altitude_m;
  w->exp_land_time_s = msg->expected_landing_time_s;
  w->exp_land_east_m = msg->expected_landing_east_m;
  w->exp_land_north_m = msg->expected_landing_north_m;
  w->latest_land_time_s = msg->latest_landing_time_s;
  if ((rc = sample_size_from_msg(msg, src, &w->sample_size, err)) != FP_OK)
    return rc;
  w->n = msg->levels._length;
  for (uint32_t k = 0; k < msg->levels._length; k++) {
    const fp_PipelineLevel *l = &msg->levels._buffer[k];
    pv_level_t *v = &w->level[k];
    *v = (pv_level_t){ .h_agl_m = l->h_agl_m, .state = PV_LEVEL_NOT_REACHED, .radius_m = NAN,
                       .safe_time_s = NAN, .earliest_time_s = NAN, .east_m = NAN,
                       .north_m = NAN, .passed_time_s = NAN, .n_contain = 0 };
    w->expected_time_s[k] = NAN;
    switch (l->state) {
    case fp_LEVEL_REACHED:
      v->state = PV_LEVEL_REACHED;
      v->radius_m = l->radius_m;
      v->safe_time_s = l->safe_time_s;
      v->earliest_time_s = l->earliest_time_s;
      w->expected_time_s[k] = l->expected_time_s;
      v->east_m = l->east_m;
      v->north_m = l->north_m;
      if ((rc = containment_from_msg(l, k, src, v, err)) != FP_OK)
        return rc;
      break;
    case fp_LEVEL_PASSED:
      v->state = PV_LEVEL_PASSED;
      v->passed_time_s = l->passed_time_s;
      break;
    case fp_LEVEL_NOT_REACHED: break;
    default:
      return fp_fail(err, FP_ERR_RANGE, "%s: level %u state %d unknown", src, k,
                     (int)l->state);
    }
  }
  w->crossing_h_agl_m = msg->crossing_h_agl_m;
  w->crossing_band_m = msg->crossing_band_m;
  w->n_cross = msg->crossings._length;
  for (uint32_t k = 0; k < msg->crossings._length; k++) {
    const fp_Crossing *x = &msg->crossings._buffer[k];
    w->cross[k] = (pv_crossing_t){ x->time_in_s, x->time_out_s, x->east_m, x->north_m,
                                   x->weight };
  }
  return pv_validate(w, src, err);
}

pv_definition_t mio_definition(const mission_t *m)
{
  if (m->decision.pipeline == MISSION_DECISION_CONTAINMENT)
    return (pv_definition_t){ PV_DEF_CONTAINMENT, m->decision.probability };
  return (pv_definition_t){ PV_DEF_ENVELOPE, (double)NAN };
}

void mio_definition_to_msg(const pv_definition_t *d, fp_PipelineDefinition *kind,
                           double *probability)
{
  bool c = d && d->kind == PV_DEF_CONTAINMENT;
  *kind = c ? fp_DEF_CONTAINMENT : fp_DEF_ENVELOPE;
  *probability = c ? d->probability : (double)NAN;
}

fp_status_t mio_definition_from_msg(fp_PipelineDefinition kind, double probability,
                                    pv_definition_t *out)
{
  if (kind == fp_DEF_ENVELOPE) {
    *out = (pv_definition_t){ PV_DEF_ENVELOPE, (double)NAN };
    return FP_OK;
  }
  if (kind == fp_DEF_CONTAINMENT && probability > 0.0 && probability < 1.0) {
    *out = (pv_definition_t){ PV_DEF_CONTAINMENT, probability };
    return FP_OK;
  }
  return FP_ERR_RANGE;
}

bool mio_heli_take(fpn_counters_t *c, const char *node, const fp_HelicopterState *msg,
                   double now_utc_s, double max_skew_s, pv_heli_t *out)
{
  fp_error_t err;
  const char *reason;
  if (mio_heli_from_msg(msg, now_utc_s, max_skew_s, out, &reason, &err) == FP_OK)
    return true;
  fpn_reject(c, node, reason, "%s", err.msg);
  return false;
}

bool mio_heli_newer(fpn_counters_t *c, const char *node, const fp_HelicopterState *msg,
                    double t_utc_s, double last_utc_s)
{
  if (t_utc_s > last_utc_s)
    return true;
  fpn_reject(c, node, "helicopter_stale",
             "HelicopterState %.32s seq %u at %.3f s is not newer than %.3f s",
             msg->helicopter_id, msg->seq, t_utc_s, last_utc_s);
  return false;
}

fp_status_t mio_heli_from_msg(const fp_HelicopterState *msg, double now_utc_s,
                              double max_skew_s, pv_heli_t *out, const char **reason,
                              fp_error_t *err)
{
  char src[80];
  snprintf(src, sizeof src, "HelicopterState %.32s seq %u", msg->helicopter_id, msg->seq);
  *reason = "helicopter_invalid";
  if (msg->helicopter_id[0] == '\0')
    return fp_fail(err, FP_ERR_MISSING, "%s: empty helicopter_id", src);
  int j = fp_clock_judge(msg->t_utc_s, now_utc_s, max_skew_s);
  if (j < 0)
    return fp_fail(err, FP_ERR_NONFINITE, "%s: t_utc_s = %g", src, msg->t_utc_s);
  if (j > 0) {
    *reason = "helicopter_future";
    return fp_fail(err, FP_ERR_RANGE, "%s: t_utc_s = %.3f s is %.3f s ahead of the clock "
                   "(at most %g s)", src, msg->t_utc_s, msg->t_utc_s - now_utc_s, max_skew_s);
  }
  if (!(fabs(msg->latitude_deg) <= FP_LAT_MAX_DEG) ||
      !(fabs(msg->longitude_deg) <= FP_LON_MAX_DEG))
    return fp_fail(err, FP_ERR_RANGE, "%s: position (%g, %g) deg out of range", src,
                   msg->latitude_deg, msg->longitude_deg);
  if (!(msg->altitude_m >= FP_HELI_ALT_MIN_M && msg->altitude_m <= FP_HELI_ALT_MAX_M))
    return fp_fail(err, FP_ERR_RANGE, "%s: altitude_m = %g out of range [%g, %g]", src,
                   msg->altitude_m, FP_HELI_ALT_MIN_M, FP_HELI_ALT_MAX_M);
  out->t_utc_s = msg->t_utc_s;
  out->lat_deg = msg->latitude_deg;
  out->lon_deg = msg->longitude_deg;
  out->alt_m = msg->altitude_m;
  return FP_OK;
}

void mio_store_init(mio_store_t *s, const mission_t *m, const fp_clock_t *clock,
                    double max_skew_s)
{
  memset(s, 0, sizeof *s);
  fp_strcpy(s->name_buf[0], MISSION_NAME_LEN, m->capsule.name);
  s->n_bodies = 1;
  for (int i = 0; i < m->n_parts && s->n_bodies < PV_MAX_BODIES; i++)
    fp_strcpy(s->name_buf[s->n_bodies++], MISSION_NAME_LEN, m->part[i].name);
  for (size_t k = 0; k < s->n_bodies; k++)
    s->names[k] = s->name_buf[k];
  s->clock = *clock;
  s->max_skew_s = max_skew_s;
}

typedef struct store_ctx {
  mio_store_t *s;
  fpn_counters_t *c;
  const char *node;
} store_ctx_t;

static bool store_one(void *ctx, const void *sample)
{
  store_ctx_t *x = ctx;
  mio_store_t *s = x->s;
  const fp_FlightPipeline *p = sample;
  size_t k;
  for (k = 0; k < s->n_bodies; k++)
    if (strcmp(s->names[k], p->body) == 0)
      break;
  if (k == s->n_bodies) {
    fpn_reject(x->c, x->node, "pipeline_unknown_body",
               "FlightPipeline body %.32s is not a body of the mission", p->body);
    return false;
  }
  /* the predictor's periodic republication of what is held: no change */
  if (s->have[k] && p->seq == s->pipe[k].seq && p->status == fp_PIPELINE_OK &&
      s->pipe[k].status == PV_PIPE_OK && p->valid_from_utc_s == s->pipe[k].valid_from_utc_s)
    return false;
  fp_error_t err;
  if (mio_pipeline_from_msg(p, &s->work, &err) != FP_OK) {
    fpn_reject(x->c, x->node, "pipeline_invalid", "%s", err.msg);
    return false;
  }
  double now = fp_clock_now(&s->clock);
  double newest = s->work.valid_from_utc_s;
  if (!isnan(s->work.t_origin_utc_s))
    newest = fmax(newest, s->work.t_origin_utc_s);
  if (isfinite(newest) && newest - now > s->max_skew_s) {
    fpn_reject(x->c, x->node, "pipeline_future",
               "FlightPipeline body %.32s seq %llu: its inputs (%.3f s) are %.3f s ahead of "
               "the clock (at most %g s)", p->body, (unsigned long long)p->seq, newest,
               newest - now, s->max_skew_s);
    return false;
  }
  fpn_accept(x->c);
  /* only the levels and crossings present: the struct is 400 kB */
  pv_pipeline_t *d = &s->pipe[k];
  s->have_prev[k] = s->have[k];
  if (s->have[k]) {
    memcpy(&s->prev[k], d, offsetof(pv_pipeline_t, level));
    memcpy(s->prev[k].level, d->level, d->n * sizeof d->level[0]);
    s->prev[k].n_cross = 0;
  }
  memcpy(d, &s->work, offsetof(pv_pipeline_t, level));
  memcpy(d->level, s->work.level, s->work.n * sizeof d->level[0]);
  d->crossing_h_agl_m = s->work.crossing_h_agl_m;
  d->crossing_band_m = s->work.crossing_band_m;
  d->n_cross = s->work.n_cross;
  memcpy(d->cross, s->work.cross, s->work.n_cross * sizeof d->cross[0]);
  s->have[k] = true;
  return true;
}

bool mio_store_update(mio_store_t *s, dds_entity_t rd, fpn_counters_t *c, const char *node)
{
  store_ctx_t ctx = { s, c, node };
  bool changed;
  fpn_reject_take(c, node, FPN_TOPIC_PIPELINE, fpn_take_each(rd, store_one, &ctx, &changed));
  /* Without a live predictor (every one of a hot-standby set gone) the
   * held pipelines are not trusted; when one is back they are again (their
   * age still counts), and it republishes within its republish period. */
  dds_liveliness_changed_status_t lc;
  dds_return_t rc = dds_get_liveliness_changed_status(rd, &lc);
  bool alive = rc == DDS_RETCODE_OK && lc.alive_count > 0;
  if (rc != DDS_RETCODE_OK)
    fpn_reject(c, node, "liveliness_status",
               "reading the FlightPipeline reader's liveliness failed: %s",
               dds_strretcode(rc));
  if (alive != s->predictor_alive) {
    changed = true;
    fprintf(stderr, alive ? "%s: a predictor is alive\n"
                          : "%s: the predictor's liveliness was lost: no data until one "
                            "returns\n", node);
  }
  s->predictor_alive = alive;
  return changed;
}

const pv_pipeline_t *mio_store_get(const mio_store_t *s, size_t k)
{
  return k < s->n_bodies && s->have[k] && s->predictor_alive ? &s->pipe[k] : NULL;
}

const pv_pipeline_t *mio_store_get_prev(const mio_store_t *s, size_t k)
{
  return mio_store_get(s, k) && s->have_prev[k] ? &s->prev[k] : NULL;
}

int mio_heli_find(const mio_heli_table_t *t, const char *id)
{
  for (int i = 0; i < MIO_MAX_HELIS; i++)
    if (t->slot[i].id[0] != '\0' && strcmp(t->slot[i].id, id) == 0)
      return i;
  return -1;
}

bool mio_heli_used(const mio_heli_table_t *t, size_t i)
{
  return i < MIO_MAX_HELIS && t->slot[i].id[0] != '\0';
}

int mio_id_index(char (*ids)[33], size_t *n, const char *id)
{
  for (size_t k = 0; k < *n; k++)
    if (strcmp(ids[k], id) == 0)
      return (int)k;
  if (*n >= MIO_MAX_HELIS)
    return -1;
  fp_strcpy(ids[*n], sizeof ids[*n], id);
  return (int)(*n)++;
}

void mio_print_start(const char *node, const fpn_node_opts_t *o, size_t n_bodies,
                     const pv_definition_t *def, const char *extra)
{
  char clock[40], defn[64];
  fp_clock_describe(&o->clock, clock, sizeof clock);
  printf("%s: %s, domain %d, ownership strength %d, %zu bodies, %smax age %.0f s, clock %s, "
         "pipeline %s\n", node, o->node_name, o->domain, o->strength, n_bodies, extra,
         o->max_age_s, clock, pv_definition_name(def, defn, sizeof defn));
  fflush(stdout);
}

int mio_heli_slot(mio_heli_table_t *t, const char *id, double now_s, double max_age_s,
                  bool *fresh)
{
  int free_slot = -1, stalest = -1;
  *fresh = false;
  for (int i = 0; i < MIO_MAX_HELIS; i++) {
    if (t->slot[i].id[0] == '\0') {
      if (free_slot < 0)
        free_slot = i;
      continue;
    }
    if (strcmp(t->slot[i].id, id) == 0) {
      t->slot[i].heard_s = now_s;
      return i;
    }
    if (!(now_s - t->slot[i].heard_s <= max_age_s) &&
        (stalest < 0 || t->slot[i].heard_s < t->slot[stalest].heard_s))
      stalest = i;
  }
  int i = free_slot >= 0 ? free_slot : stalest;
  if (i < 0)
    return -1;
  if (free_slot >= 0)
    t->n++;
  fp_strcpy(t->slot[i].id, sizeof t->slot[i].id, id);
  t->slot[i].heard_s = now_s;
  *fresh = true;
  return i;
}

size_t mio_heli_expire(mio_heli_table_t *t, double now_s, double max_age_s)
{
  size_t gone = 0;
  for (int i = 0; i < MIO_MAX_HELIS; i++)
    if (t->slot[i].id[0] != '\0' && !(now_s - t->slot[i].heard_s <= max_age_s)) {
      t->slot[i].id[0] = '\0';
      t->n--;
      gone++;
    }
  return gone;
}
