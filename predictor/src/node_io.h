/*
 * The predictor node's conversions between IDL samples and library structs,
 * one function per topic, each validating what comes in (docs/topics.md).
 */
#ifndef PREDICTOR_NODE_IO_H
#define PREDICTOR_NODE_IO_H

#include "flight_pipeline.h"
#include "fp/mission.h"
#include "traj/pipeline.h"
#include "traj/tracking.h"

/* What a pipeline was computed from, for the FlightPipeline sample. */
typedef struct pio_meta {
  double t_origin_utc_s;      /* deployment instant, NAN for the plan */
  double computed_utc_s, valid_from_utc_s;
  uint32_t deployment_seq, track_seq, wind_seq;
  double track_t_utc_s;
  char wind_station[33];
} pio_meta_t;

/* FlightPipeline sample for body b of p's result r, with its sampled
 * trajectories' crossings of the mission's route working altitude and r's
 * sample-size outcome (sample_size: fixed, or r->adaptive's).  msg->levels points into `buf`
 * (MAX_PIPELINE_LEVELS entries), level j's containment radii into
 * kbuf[j * MAX_CONTAINMENT ...] and msg->crossings into `cbuf`
 * (MAX_CROSSINGS), all owned by the caller. */
void pio_pipeline_to_msg(const pipe_t *p, const pipe_result_t *r, int b, const mission_t *m, const pio_meta_t *meta, uint64_t seq,
                         fp_PipelineStatus status, const char *status_text,
                         fp_FlightPipeline *msg, fp_PipelineLevel *buf,
                         fp_ContainmentRadius *kbuf, fp_Crossing *cbuf);

/* What a body's track taught (NULL: nothing, the prior) as FlightPipeline's
 * LearnedFactors; pio_pipeline_to_msg() writes it for NULL. */
void pio_learned_to_msg(const tracking_learned_t *l, fp_LearnedFactors *out);

/* Validate a WindSounding and convert it; err says station, level, field,
 * value and limit.  *w is unchanged on error. */
fp_status_t pio_wind_from_msg(const fp_WindSounding *msg, wind_profile_t *w, fp_error_t *err);

/* Whether a DeploymentEvent is this mission's: its key `mission` equals the
 * mission's `key` (docs/configuration.md); else an error naming both. */
fp_status_t pio_deployment_mission(const fp_DeploymentEvent *msg, const mission_t *m,
                                   fp_error_t *err);

/* Validate a DeploymentEvent (this mission's, pio_deployment_mission, and
 * within the mission's ranges) and write its state into m->deployment.  *m
 * is unchanged on error. */
fp_status_t pio_deployment_from_msg(const fp_DeploymentEvent *msg, mission_t *m,
                                    fp_error_t *err);

/* A validated track: which body, when (after deployment), the ENU state. */
typedef struct pio_track {
  int body;
  double t_rel_s, t_utc_s;
  double y[6];
  double pos_3sigma_m, vel_3sigma_mps;
  uint32_t seq;
} pio_track_t;

/* Validate a BodyTrack against the scenario and the deployment time origin
 * and convert it.  *reason receives a short reject reason on error, NULL on
 * success. */
fp_status_t pio_track_from_msg(const fp_BodyTrack *msg, const traj_scenario_t *s,
                               const mission_t *m, double t_origin_utc_s, pio_track_t *out,
                               const char **reason, fp_error_t *err);

/*
 * A body's passages for one deployment (docs/topics.md, "A passage that
 * holds").  A level the newest pipeline marks passed says when it was
 * passed: as known before, or interpolated between the body's last track
 * above it and its first below, or (no track above) the track's time, the
 * latest it can have been; once known the time stays.  Once a track of the
 * body itself is below a level by more than its 3-sigma position error,
 * the passage is certain and the level (and every level above it) stays
 * passed for the deployment, whatever later computations from noisier
 * tracks say.
 */
typedef struct pio_passages {
  double certain_below_h_m;              /* certainly below since a track (HUGE_VAL: no) */
  double passed_s[fp_MAX_PIPELINE_LEVELS]; /* per level: when passed (NAN: not known) */
} pio_passages_t;

/* Nothing known (a new deployment). */
void pio_passages_reset(pio_passages_t *ps);

/* Apply them to g, a pipeline just converted for the body (levels ascending
 * from the ground, as pio_pipeline_to_msg writes them), and learn from it.
 * tr is the track the computation started from (NULL: a plan), h_tr its
 * height above the site, prev / h_prev the track before it (NULL: none);
 * own: tr is this body's own track (only it makes a passage certain). */
void pio_passages_apply(pio_passages_t *ps, fp_FlightPipeline *g, const pio_track_t *tr,
                        double h_tr, const pio_track_t *prev, double h_prev, bool own);

#endif
