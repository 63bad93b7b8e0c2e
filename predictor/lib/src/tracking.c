/*
 * Re-prediction from tracking (traj/tracking.h): per-body fix histories,
 * their validation, and the pipe request they call for.
 * Invariant: a body's ring holds only accepted fixes, strictly increasing
 * in time, the newest at (head + count - 1) % capacity.
 */
#include "traj/tracking.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The innovation gate (docs/model.md, "Learning from the track"): a fix is
 * an outlier when its position lies more than GATE_SIGMA standard
 * deviations from the last fix extrapolated at the last fix's velocity,
 * the spread being both fixes' position errors, the velocity's error times
 * the interval and an unmodelled acceleration of GATE_ACCEL_MPS2 (a
 * capsule's deceleration at a canopy's opening, 2 g) times half the
 * interval squared; after RESYNC_AFTER outliers in a row the track itself
 * has moved (the gate would lock it out forever): the next fix restarts
 * the body's history. */
#define GATE_SIGMA 5.0
#define GATE_ACCEL_MPS2 19.6
#define RESYNC_AFTER 5

typedef struct body_track {
  tracking_fix_t *fix; /* ring of capacity entries */
  int head, count;
  long rejected;
  int outliers_in_row;
} body_track_t;

struct tracking {
  int capacity;
  body_track_t body[TRAJ_MAX_BODIES];
};

const char *tracking_reason(tracking_verdict_t v)
{
  switch (v) {
  case TRACKING_ACCEPTED: return NULL;
  case TRACKING_STALE: return "track_stale";
  case TRACKING_SPEED: return "track_speed";
  case TRACKING_CLIMB: return "track_climb";
  case TRACKING_OUTLIER: return "track_outlier";
  case TRACKING_BAD_ARG: return "track_invalid";
  }
  return "track_invalid";
}

tracking_t *tracking_create(int capacity, fp_error_t *err)
{
  if (capacity < 2) {
    fp_fail(err, FP_ERR_ARG, "tracking: capacity %d fixes per body, at least 2", capacity);
    return NULL;
  }
  tracking_t *tr = calloc(1, sizeof *tr);
  if (!tr) {
    fp_fail(err, FP_ERR_NOMEM, "tracking: out of memory");
    return NULL;
  }
  tr->capacity = capacity;
  for (int b = 0; b < TRAJ_MAX_BODIES; b++) {
    tr->body[b].fix = calloc((size_t)capacity, sizeof *tr->body[b].fix);
    if (!tr->body[b].fix) {
      tracking_destroy(tr);
      fp_fail(err, FP_ERR_NOMEM, "tracking: out of memory for %d fixes per body", capacity);
      return NULL;
    }
  }
  return tr;
}

void tracking_destroy(tracking_t *tr)
{
  if (!tr)
    return;
  for (int b = 0; b < TRAJ_MAX_BODIES; b++)
    free(tr->body[b].fix);
  free(tr);
}

static void body_reset(body_track_t *bt)
{
  bt->head = bt->count = 0;
  bt->rejected = 0;
  bt->outliers_in_row = 0;
}

void tracking_reset(tracking_t *tr)
{
  for (int b = 0; b < TRAJ_MAX_BODIES; b++)
    body_reset(&tr->body[b]);
}

/* The i-th kept fix of a body, oldest first. */
static const tracking_fix_t *fix_at(const tracking_t *tr, const body_track_t *bt, int i)
{
  return &bt->fix[(bt->head + i) % tr->capacity];
}

const tracking_fix_t *tracking_last(const tracking_t *tr, int body)
{
  if (!tr || body < 0 || body >= TRAJ_MAX_BODIES || tr->body[body].count == 0)
    return NULL;
  const body_track_t *bt = &tr->body[body];
  return fix_at(tr, bt, bt->count - 1);
}

int tracking_count(const tracking_t *tr, int body)
{
  return tr && body >= 0 && body < TRAJ_MAX_BODIES ? tr->body[body].count : 0;
}

long tracking_rejected(const tracking_t *tr, int body)
{
  return tr && body >= 0 && body < TRAJ_MAX_BODIES ? tr->body[body].rejected : 0;
}

static void push(tracking_t *tr, body_track_t *bt, const tracking_fix_t *f)
{
  if (bt->count == tr->capacity) {
    bt->head = (bt->head + 1) % tr->capacity;
    bt->count--;
  }
  bt->fix[(bt->head + bt->count) % tr->capacity] = *f;
  bt->count++;
}

static tracking_verdict_t reject(body_track_t *bt, tracking_verdict_t v)
{
  bt->rejected++;
  return v;
}

tracking_verdict_t tracking_add_fix(tracking_t *tr, const traj_scenario_t *s, int body,
                                    const tracking_fix_t *f, fp_error_t *err)
{
  if (!tr || !s || !f || body < 0 || body >= s->n_bodies) {
    fp_fail(err, FP_ERR_ARG, "tracking: fix of body %d: no such body", body);
    return TRACKING_BAD_ARG;
  }
  body_track_t *bt = &tr->body[body];
  const char *name = s->body[body].name;
  bool finite = isfinite(f->t_s);
  for (int k = 0; k < 6; k++)
    finite = finite && isfinite(f->y[k]);
  if (!finite || !(f->pos_sigma_m > 0.0) || !(f->vel_sigma_mps > 0.0) ||
      !isfinite(f->pos_sigma_m) || !isfinite(f->vel_sigma_mps)) {
    fp_fail(err, FP_ERR_ARG, "tracking: fix of %s at %g s: a non-finite value or a sigma not "
            "> 0 (position %g m, velocity %g m/s)", name, f->t_s, f->pos_sigma_m,
            f->vel_sigma_mps);
    return reject(bt, TRACKING_BAD_ARG);
  }
  if (bt->count == 0) {
    push(tr, bt, f);
    return TRACKING_ACCEPTED;
  }
  const tracking_fix_t *l = fix_at(tr, bt, bt->count - 1);
  double dt = f->t_s - l->t_s;
  if (!(dt > 0.0)) {
    fp_fail(err, FP_ERR_RANGE, "tracking: fix of %s at %.3f s is not newer than %.3f s", name,
            f->t_s, l->t_s);
    return reject(bt, TRACKING_STALE);
  }
  double d[3], dist2 = 0.0;
  for (int k = 0; k < 3; k++) {
    d[k] = f->y[k] - l->y[k];
    dist2 += d[k] * d[k];
  }
  double slack = 3.0 * (f->pos_sigma_m + l->pos_sigma_m);
  double speed = (sqrt(dist2) - slack) / dt;
  if (speed > TRACKING_MAX_SPEED_MPS) {
    fp_fail(err, FP_ERR_RANGE, "tracking: fix of %s at %.3f s is %.0f m from the fix %.3f s "
            "before: beyond both fixes' 3 sigma, %.0f m/s (at most %g m/s)", name, f->t_s,
            sqrt(dist2), dt, speed, TRACKING_MAX_SPEED_MPS);
    return reject(bt, TRACKING_SPEED);
  }
  double sig_pair = sqrt(f->pos_sigma_m * f->pos_sigma_m + l->pos_sigma_m * l->pos_sigma_m);
  double climb = traj_height_agl(s, f->y) - traj_height_agl(s, l->y);
  double allowed = 3.0 * sig_pair + fmax(0.0, l->y[5]) * dt; /* still climbing: a ballistic arc */
  if (climb > allowed) {
    fp_fail(err, FP_ERR_RANGE, "tracking: fix of %s at %.3f s is %.1f m higher than the fix "
            "%.3f s before (a falling body; at most %.1f m: 3 sigma of both)", name, f->t_s,
            climb, dt, allowed);
    return reject(bt, TRACKING_CLIMB);
  }
  /* the innovation gate */
  double sv = l->vel_sigma_mps * dt, sa = 0.5 * GATE_ACCEL_MPS2 * dt * dt;
  double sig = sqrt(sig_pair * sig_pair + sv * sv + sa * sa);
  double inn2 = 0.0;
  for (int k = 0; k < 3; k++) {
    double e = d[k] - l->y[3 + k] * dt;
    inn2 += e * e;
  }
  double inn = sqrt(inn2);
  if (inn > GATE_SIGMA * sig) {
    if (++bt->outliers_in_row <= RESYNC_AFTER) {
      fp_fail(err, FP_ERR_RANGE, "tracking: fix of %s at %.3f s is %.0f m from where the track "
              "says it should be (%.1f sigma; gate %g sigma of %.1f m)", name, f->t_s, inn,
              inn / sig, GATE_SIGMA, sig);
      return reject(bt, TRACKING_OUTLIER);
    }
    /* the track has moved: start the body's history again from this fix */
    long rejected = bt->rejected;
    body_reset(bt);
    bt->rejected = rejected;
  }
  bt->outliers_in_row = 0;
  push(tr, bt, f);
  return TRACKING_ACCEPTED;
}

fp_status_t tracking_fill_request(tracking_t *tr, const traj_scenario_t *s, const mission_t *m,
                                  int body, pipe_request_t *rq, fp_error_t *err)
{
  (void)m;
  const tracking_fix_t *l = tracking_last(tr, body);
  if (!l || !s || body >= s->n_bodies)
    return fp_fail(err, FP_ERR_ARG, "tracking: body %d has no accepted fix to re-predict from",
                   body);
  rq->track_body = body;
  rq->track_t_s = l->t_s;
  memcpy(rq->track_y, l->y, sizeof rq->track_y);
  rq->track_pos_3sigma_m = 3.0 * l->pos_sigma_m;
  rq->track_vel_3sigma_mps = 3.0 * l->vel_sigma_mps;
  return FP_OK;
}
