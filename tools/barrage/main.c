/*
 * fp_barrage: a flood of invalid samples on every input topic, interleaved
 * with valid ones on the same keys, to show that the processes count every
 * sample they receive and that no flood hides a key's newest valid sample.
 *
 * It publishes a valid DeploymentEvent and WindSounding, then for
 * --duration seconds invalid samples of the selected kinds at --rate per
 * second in total (round robin over topic and kind) and valid BodyTrack
 * (every body of the mission) and HelicopterState samples at --valid-hz,
 * RouteRequests every 5 s and a WindSounding every 10 s.  Invalid samples
 * come from their own keep-all writers (a reliable flooder, throttled by
 * the readers' flow control); valid ones from keep-last writers, as a
 * tracker's.  With --verify it also watches SafetyAdvisory and NodeStatus
 * and at the end compares the processes' reject counts and the predictor's
 * pipelines with what it sent.  Run it against the processes on a private
 * domain: tools/bench-flood does that.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/mission.h"
#include "fp/node.h"

#define TOOL "fp_barrage"
#define MAX_BODIES 8
#define MAX_HELI 16

enum topic { T_TRACK, T_HELI, T_WIND, T_DEP, T_REQ, T_PIPE, N_TOPIC };
static const char *topic_name[N_TOPIC] = { "BodyTrack", "HelicopterState", "WindSounding",
                                           "DeploymentEvent", "RouteRequest", "FlightPipeline" };
static const fpn_topic_id_t topic_id[N_TOPIC] = { FPN_T_TRACK, FPN_T_HELICOPTER, FPN_T_WIND,
                                                  FPN_T_DEPLOYMENT, FPN_T_ROUTE_REQUEST,
                                                  FPN_T_PIPELINE };
enum kind { K_NAN, K_INF, K_HUGE, K_NEG, K_NAME, K_PAST, K_FUTURE, K_REPLAY, N_KIND };
static const char *kind_name[N_KIND] = { "nan", "inf", "huge", "negative",
                                         "name", "past", "future", "replay" };

/* Whether the processes reject a (topic, kind): every kind, each future
 * stamp as *_future (on their own clocks), a deployment under another
 * mission's key as deployment_other_mission, but a sounding under another
 * station's key is a valid one, and the
 * FlightPipeline samples on the predictor's keys never reach them (the
 * predictor is the stronger exclusive owner). */
static bool applies(int t, int k)
{
  if (t == T_PIPE)
    return k != K_REPLAY;
  if (t == T_WIND && k == K_NAME)
    return false;
  if (t == T_REQ && k == K_HUGE) /* its only number is the time: that is "future" */
    return false;
  return true;
}
static bool rejected_today(int t, int k)
{
  if (t == T_PIPE)
    return k == K_NAME;
  return true;
}

typedef struct stats {
  uint64_t sent[N_TOPIC][N_KIND], refused[N_TOPIC][N_KIND];
  uint64_t valid_sent[N_TOPIC], valid_refused[N_TOPIC];
} stats_t;

static stats_t S;
static mission_t M;
static double origin_utc_s;
static int n_bodies, n_heli = 4;
static char body[MAX_BODIES][33];
static fp_BodyTrack last_track[MAX_BODIES], first_track[MAX_BODIES];
static fp_HelicopterState first_heli[MAX_HELI];
static fp_WindLevel wind_buf[256];
static uint32_t seq_track[MAX_BODIES], seq_heli[MAX_HELI], seq_req[MAX_HELI], seq_wind;
static dds_entity_t wr_valid[N_TOPIC], wr_flood[N_TOPIC];

static void tally(int t, int k, dds_return_t rc)
{
  if (k < 0) {
    if (rc < 0)
      S.valid_refused[t]++;
    else
      S.valid_sent[t]++;
  } else if (rc < 0)
    S.refused[t][k]++;
  else
    S.sent[t][k]++;
}

static fp_BodyTrack valid_track(int b, double now, double elapsed_s)
{
  fp_BodyTrack tr;
  memset(&tr, 0, sizeof tr);
  fp_strcpy(tr.body, sizeof tr.body, body[b]);
  tr.seq = ++seq_track[b];
  tr.t_utc_s = now;
  tr.latitude_deg = M.deployment.latitude_deg + 0.001 * b;
  tr.longitude_deg = M.deployment.longitude_deg + 0.02;
  tr.altitude_m = fmax(M.site.altitude_m + 6000.0 - 14.0 * elapsed_s, M.site.altitude_m + 500.0);
  tr.vel_east_mps = 20.0;
  tr.vel_up_mps = -14.0;
  tr.pos_sigma_m = 50.0;
  tr.vel_sigma_mps = 0.5;
  fp_strcpy(tr.source, sizeof tr.source, TOOL);
  return tr;
}

static fp_HelicopterState valid_heli(int h, double now)
{
  fp_HelicopterState s;
  memset(&s, 0, sizeof s);
  snprintf(s.helicopter_id, sizeof s.helicopter_id, "barrage-h%d", h);
  s.seq = ++seq_heli[h];
  s.t_utc_s = now;
  s.latitude_deg = M.site.latitude_deg + 0.05 * (h + 1);
  s.longitude_deg = M.site.longitude_deg - 0.05 * (h + 1);
  s.altitude_m = M.site.altitude_m + 600.0;
  s.vel_east_mps = 30.0;
  return s;
}

static fp_WindSounding valid_wind(double now)
{
  fp_WindSounding w;
  memset(&w, 0, sizeof w);
  fp_strcpy(w.station, sizeof w.station, "barrage");
  w.seq = ++seq_wind;
  w.t_utc_s = now;
  w.has_thermo = M.wind.has_thermo;
  w.sounding_t_utc_s = M.wind.t_utc_s;
  w.latitude_deg = M.wind.lat_deg;
  w.longitude_deg = M.wind.lon_deg;
  size_t n = M.wind.n < 256 ? M.wind.n : 256;
  for (size_t k = 0; k < n; k++) {
    const wind_level_t *l = &M.wind.level[k];
    wind_buf[k] = (fp_WindLevel){ l->alt_msl_m, l->speed_mps, l->dir_from_deg, l->temp_k,
                                  l->pressure_pa };
  }
  w.levels._buffer = wind_buf;
  w.levels._length = w.levels._maximum = (uint32_t)n;
  w.levels._release = false;
  return w;
}

static fp_DeploymentEvent valid_deployment(void)
{
  fp_DeploymentEvent e = { "", 1, origin_utc_s, M.deployment.latitude_deg,
                           M.deployment.longitude_deg, M.deployment.altitude_m,
                           M.deployment.speed_mps, M.deployment.flight_path_deg,
                           M.deployment.azimuth_deg };
  fp_strcpy(e.mission, sizeof e.mission, M.key); /* the mission's key */
  return e;
}

/* The value of an invalid kind for numeric field number i (rotating). */
static double bad_value(int k, uint64_t i)
{
  switch (k) {
  case K_NAN: return NAN;
  case K_INF: return (i & 1) ? -INFINITY : INFINITY;
  case K_HUGE: return 1e300;
  default: return -1e4;
  }
}

static const char *bad_name(uint64_t i)
{
  static const char *names[3] = { "", " capsule", "ZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZ" };
  return names[i % 3];
}

/* One invalid sample of topic t, kind k (i: how many of that pair so far). */
static void send_invalid(int t, int k, uint64_t i, double now)
{
  dds_return_t rc = DDS_RETCODE_OK;
  int f = (int)(i % 4); /* which field goes bad */
  if (t == T_TRACK) {
    int b = (int)(i % (uint64_t)n_bodies);
    fp_BodyTrack tr = last_track[b];
    tr.seq = seq_track[b] + 1;
    tr.t_utc_s = now;
    double *fld[4] = { &tr.latitude_deg, &tr.altitude_m, &tr.pos_sigma_m, &tr.vel_up_mps };
    switch (k) {
    case K_NAME: fp_strcpy(tr.body, sizeof tr.body, bad_name(i)); break;
    case K_PAST: tr.t_utc_s = 1000.0; break;
    case K_FUTURE: tr.t_utc_s = now + 1e6; break;
    case K_REPLAY: tr = first_track[b]; break;
    case K_NEG: *(f & 1 ? &tr.pos_sigma_m : &tr.altitude_m) = -1e4; break;
    default: *fld[f] = bad_value(k, i); break;
    }
    rc = dds_write(wr_flood[t], &tr);
  } else if (t == T_HELI) {
    int h = (int)(i % (uint64_t)n_heli);
    fp_HelicopterState s = valid_heli(h, now);
    seq_heli[h]--; /* an invalid sample does not take a valid seq */
    double *fld[3] = { &s.latitude_deg, &s.altitude_m, &s.t_utc_s };
    switch (k) {
    case K_NAME: s.helicopter_id[0] = '\0'; break;
    case K_PAST: s.t_utc_s = 1000.0; break;
    case K_FUTURE: s.t_utc_s = now + 1e6; break;
    case K_REPLAY: s = first_heli[h]; break;
    case K_NEG: s.altitude_m = -1e4; break;
    case K_HUGE: *(f & 1 ? &s.latitude_deg : &s.altitude_m) = 1e300; break;
    default: *fld[f % 3] = bad_value(k, i); break;
    }
    rc = dds_write(wr_flood[t], &s);
  } else if (t == T_WIND) {
    fp_WindSounding w = valid_wind(now);
    seq_wind--;
    static fp_WindLevel bad[256];
    memcpy(bad, wind_buf, sizeof bad);
    w.levels._buffer = bad;
    uint32_t lv = (uint32_t)(i % w.levels._length);
    switch (k) {
    case K_PAST: w.t_utc_s = 1000.0; break;
    case K_FUTURE: w.t_utc_s = now + 1e6; break;
    case K_REPLAY: w.seq = 1; w.t_utc_s = origin_utc_s; break;
    case K_NEG: bad[lv].speed_mps = -5.0; break;
    default: if (f & 1) bad[lv].speed_mps = bad_value(k, i); else bad[lv].alt_msl_m = bad_value(k, i); break;
    }
    rc = dds_write(wr_flood[t], &w);
  } else if (t == T_DEP) {
    fp_DeploymentEvent e = valid_deployment();
    e.seq = 2;
    double *fld[4] = { &e.latitude_deg, &e.altitude_m, &e.speed_mps, &e.t_utc_s };
    switch (k) {
    case K_PAST: e.t_utc_s = 1000.0; break;
    case K_FUTURE: e.t_utc_s = now + 1e6; break;
    case K_REPLAY: e.seq = 1; break;
    case K_NEG: e.speed_mps = -50.0; break;
    case K_NAME: fp_strcpy(e.mission, sizeof e.mission, bad_name(i)); break;
    default: *fld[f] = bad_value(k, i); break;
    }
    rc = dds_write(wr_flood[t], &e);
  } else if (t == T_REQ) {
    int h = (int)(i % (uint64_t)n_heli);
    fp_RouteRequest r;
    memset(&r, 0, sizeof r);
    snprintf(r.helicopter_id, sizeof r.helicopter_id, "barrage-h%d", h);
    r.seq = seq_req[h] + 1;
    switch (k) {
    case K_NAME: r.helicopter_id[0] = '\0'; r.t_utc_s = now; break;
    case K_PAST: r.t_utc_s = 1000.0; break;
    case K_FUTURE: r.t_utc_s = now + 1e6; break;
    case K_REPLAY: r.seq = 1; r.t_utc_s = origin_utc_s + 100.0; break;
    case K_NEG: r.t_utc_s = -5.0; break;
    default: r.t_utc_s = bad_value(k, i); break;
    }
    rc = dds_write(wr_flood[t], &r);
  } else {
    static fp_FlightPipeline p; /* no levels, no crossings: small */
    memset(&p, 0, sizeof p);
    fp_strcpy(p.body, sizeof p.body, body[i % (uint64_t)n_bodies]);
    p.seq = i + 1;
    p.status = fp_PIPELINE_OK;
    p.t_origin_utc_s = origin_utc_s;
    p.origin_latitude_deg = M.deployment.latitude_deg;
    p.origin_longitude_deg = M.deployment.longitude_deg;
    p.origin_altitude_m = M.site.altitude_m;
    p.computed_utc_s = p.valid_from_utc_s = now;
    switch (k) {
    case K_NAME: fp_strcpy(p.body, sizeof p.body, bad_name(i)); break;
    case K_PAST: p.valid_from_utc_s = 1000.0; break;
    case K_FUTURE: p.valid_from_utc_s = now + 1e6; break;
    case K_NEG: p.origin_altitude_m = -1e7; break;
    default: p.origin_latitude_deg = bad_value(k, i); break;
    }
    rc = dds_write(wr_flood[t], &p);
  }
  tally(t, k, rc);
}

/* A keep-all writer (an unthrottled flooder would only lose its own
 * samples in its own history): every sample it writes reaches the readers
 * or its write fails (DDS_RETCODE_TIMEOUT after 1 s of flow control). */
static dds_entity_t flood_writer(dds_entity_t pp, int t, int strength)
{
  static const dds_topic_descriptor_t *desc[N_TOPIC] = {
    &fp_BodyTrack_desc, &fp_HelicopterState_desc, &fp_WindSounding_desc,
    &fp_DeploymentEvent_desc, &fp_RouteRequest_desc, &fp_FlightPipeline_desc };
  static const fpn_qos_kind_t kind[N_TOPIC] = { FPN_QOS_STREAM, FPN_QOS_STREAM, FPN_QOS_STATE,
                                                FPN_QOS_STATE, FPN_QOS_STREAM, FPN_QOS_OWNED };
  dds_entity_t topic = dds_create_topic(pp, desc[t], topic_name[t], NULL, NULL);
  if (topic < 0)
    return topic;
  dds_qos_t *q = fpn_qos(kind[t], 0.0);
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  if (kind[t] == FPN_QOS_OWNED)
    dds_qset_ownership_strength(q, strength);
  dds_entity_t w = dds_create_writer(pp, topic, q, NULL);
  dds_delete_qos(q);
  return w;
}

/* Verification state (--verify). */
static struct {
  dds_entity_t rd_adv, rd_stat, rd_pipe;
  bool armed, predictor_ok;
  uint64_t adv_total, adv_no_data_healthy, adv_no_data;
  fp_NodeStatus *status[8];
  int n_status;
} V;

static void watch(void)
{
  void *ptrs[64] = { NULL };
  dds_sample_info_t info[64];
  int n;
  /* read, not take: the newest status of each node stays for the end */
  if ((n = dds_read(V.rd_stat, ptrs, info, 64, 64)) > 0) {
    for (int i = 0; i < n; i++) {
      const fp_NodeStatus *st = ptrs[i];
      if (info[i].valid_data && strcmp(st->node, "predictor") == 0)
        V.predictor_ok = strcmp(st->health, "ok") == 0;
    }
    dds_return_loan(V.rd_stat, ptrs, n);
  }
  while ((n = dds_take(V.rd_adv, ptrs, info, 64, 64)) > 0) {
    for (int i = 0; i < n; i++) {
      const fp_SafetyAdvisory *a = ptrs[i];
      if (!info[i].valid_data || !V.armed)
        continue;
      V.adv_total++;
      if (a->overall == fp_NO_DATA) {
        V.adv_no_data++;
        if (V.predictor_ok)
          V.adv_no_data_healthy++;
      }
    }
    dds_return_loan(V.rd_adv, ptrs, n);
  }
}

static void usage(FILE *f)
{
  fprintf(f,
          "usage: fp_barrage [--domain N] [--rate R] [--duration S] [--kinds LIST]\n"
          "                  [--valid-hz H] [--helicopters N] [--pipeline-strength N]\n"
          "                  [--config FILE] [--verify] [--settle S]\n"
          "  --rate R       invalid samples per second, all topics together (20000)\n"
          "  --duration S   seconds of flood (30)\n"
          "  --kinds LIST   comma-separated of nan,inf,huge,negative,name,past,future,\n"
          "                 replay, or all (default: all)\n"
          "  --valid-hz H   valid BodyTrack per body and HelicopterState per helicopter\n"
          "                 per second (10)\n"
          "  --helicopters N  valid helicopters (4, at most %d)\n"
          "  --pipeline-strength N  ownership strength of the invalid FlightPipeline\n"
          "                 writer (0; run the predictor stronger)\n"
          "  --verify       watch SafetyAdvisory, compare NodeStatus rejects and the\n"
          "                 predictor's pipelines with what was sent; exit 1 on a miss\n"
          "  --settle S     seconds to wait after the flood before comparing (5)\n",
          MAX_HELI);
}

static bool parse_kinds(const char *arg, bool *on)
{
  if (strcmp(arg, "all") == 0) {
    for (int k = 0; k < N_KIND; k++)
      on[k] = true;
    return true;
  }
  char buf[256];
  fp_strcpy(buf, sizeof buf, arg);
  for (int k = 0; k < N_KIND; k++)
    on[k] = false;
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    int k;
    for (k = 0; k < N_KIND && strcmp(tok, kind_name[k]) != 0; k++)
      ;
    if (k == N_KIND) {
      fprintf(stderr, TOOL ": --kinds: unknown kind '%s'\n", tok);
      return false;
    }
    on[k] = true;
  }
  return true;
}

static bool parse_num(const char *opt, const char *arg, double lo, double hi, double *out)
{
  if (!fp_parse_double(arg, lo, hi, out)) {
    fprintf(stderr, TOOL ": %s %s: expected %g to %g\n", opt, arg, lo, hi);
    return false;
  }
  return true;
}

static void send_valid(int t, int idx, double now, double elapsed_s, dds_entity_t wr)
{
  dds_return_t rc;
  if (t == T_TRACK) {
    last_track[idx] = valid_track(idx, now, elapsed_s);
    if (last_track[idx].seq == 1)
      first_track[idx] = last_track[idx];
    rc = dds_write(wr, &last_track[idx]);
  } else if (t == T_HELI) {
    fp_HelicopterState s = valid_heli(idx, now);
    if (s.seq == 1)
      first_heli[idx] = s;
    rc = dds_write(wr, &s);
  } else if (t == T_WIND) {
    fp_WindSounding w = valid_wind(now);
    rc = dds_write(wr, &w);
  } else {
    fp_RouteRequest r;
    memset(&r, 0, sizeof r);
    snprintf(r.helicopter_id, sizeof r.helicopter_id, "barrage-h%d", idx);
    r.seq = ++seq_req[idx];
    r.t_utc_s = now;
    rc = dds_write(wr, &r);
  }
  tally(t, -1, rc);
}

/* Pipelines per body as last seen, for the end comparison. */
static fp_FlightPipeline *pipe_seen[MAX_BODIES];

static void take_pipelines(void)
{
  void *ptrs[16] = { NULL };
  dds_sample_info_t info[16];
  int n;
  while ((n = dds_take(V.rd_pipe, ptrs, info, 16, 16)) > 0) {
    for (int i = 0; i < n; i++) {
      const fp_FlightPipeline *p = ptrs[i];
      if (!info[i].valid_data)
        continue;
      for (int b = 0; b < n_bodies; b++)
        if (strcmp(p->body, body[b]) == 0) {
          if (!pipe_seen[b])
            pipe_seen[b] = calloc(1, sizeof *pipe_seen[b]);
          if (pipe_seen[b]) {
            *pipe_seen[b] = *p; /* the scalars only: sequences are not kept */
            memset(&pipe_seen[b]->levels, 0, sizeof pipe_seen[b]->levels);
            memset(&pipe_seen[b]->crossings, 0, sizeof pipe_seen[b]->crossings);
          }
        }
    }
    dds_return_loan(V.rd_pipe, ptrs, n);
  }
}

static bool anchored(void)
{
  take_pipelines();
  for (int b = 0; b < n_bodies; b++)
    if (!pipe_seen[b] || pipe_seen[b]->deployment_seq != 1)
      return false;
  return true;
}

/* The newest NodeStatus of node: its total rejects (and take errors). */
static bool node_rejects(const char *node, uint64_t *total, uint64_t *take_err, char *reasons,
                         size_t size)
{
  void *ptrs[16] = { NULL };
  dds_sample_info_t info[16];
  bool found = false;
  int n = dds_read(V.rd_stat, ptrs, info, 16, 16);
  for (int i = 0; i < n; i++) {
    const fp_NodeStatus *st = ptrs[i];
    if (!info[i].valid_data || strcmp(st->node, node) != 0)
      continue;
    found = true;
    *total = *take_err = 0;
    size_t used = 0;
    reasons[0] = '\0';
    for (uint32_t r = 0; r < st->rejected._length; r++) {
      const fp_RejectCount *rc = &st->rejected._buffer[r];
      *total += rc->count;
      if (strcmp(rc->reason, "take_error") == 0)
        *take_err = rc->count;
      int w = snprintf(reasons + used, size - used, "%s%s=%llu", r ? " " : "", rc->reason,
                       (unsigned long long)rc->count);
      if (w > 0 && (size_t)w < size - used)
        used += (size_t)w;
    }
  }
  if (n > 0)
    dds_return_loan(V.rd_stat, ptrs, n);
  return found;
}

int main(int argc, char **argv)
{
  static const struct option opts[] = {
    { "domain", required_argument, NULL, 'd' },   { "rate", required_argument, NULL, 'r' },
    { "duration", required_argument, NULL, 't' }, { "kinds", required_argument, NULL, 'k' },
    { "valid-hz", required_argument, NULL, 'v' }, { "helicopters", required_argument, NULL, 'H' },
    { "pipeline-strength", required_argument, NULL, 's' },
    { "config", required_argument, NULL, 'c' },   { "verify", no_argument, NULL, 'V' },
    { "settle", required_argument, NULL, 'S' },   { "help", no_argument, NULL, 'h' },
    { NULL, 0, NULL, 0 },
  };
  double domain = -1, rate = 20000, duration = 30, valid_hz = 10, heli = 4, strength = 0;
  double settle = 5;
  const char *config = NULL;
  bool kinds[N_KIND], verify = false;
  for (int k = 0; k < N_KIND; k++)
    kinds[k] = true;
  int c;
  while ((c = getopt_long(argc, argv, "d:r:t:k:v:H:s:c:VS:h", opts, NULL)) != -1) {
    bool ok = true;
    switch (c) {
    case 'd': ok = parse_num("--domain", optarg, 0, 232, &domain); break;
    case 'r': ok = parse_num("--rate", optarg, 0, 1e6, &rate); break;
    case 't': ok = parse_num("--duration", optarg, 0.1, 86400, &duration); break;
    case 'k': ok = parse_kinds(optarg, kinds); break;
    case 'v': ok = parse_num("--valid-hz", optarg, 0.1, 1000, &valid_hz); break;
    case 'H': ok = parse_num("--helicopters", optarg, 1, MAX_HELI, &heli); break;
    case 's': ok = parse_num("--pipeline-strength", optarg, 0, 1e6, &strength); break;
    case 'S': ok = parse_num("--settle", optarg, 0, 600, &settle); break;
    case 'c': config = optarg; break;
    case 'V': verify = true; break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
    if (!ok)
      return 2;
  }
  n_heli = (int)heli;
  fp_error_t err;
  if (mission_load(config, &M, &err) != FP_OK) {
    fprintf(stderr, TOOL ": %s\n", err.msg);
    return 1;
  }
  fp_strcpy(body[n_bodies++], sizeof body[0], M.capsule.name);
  for (int i = 0; i < M.n_parts && n_bodies < MAX_BODIES; i++)
    fp_strcpy(body[n_bodies++], sizeof body[0], M.part[i].name);

  dds_entity_t pp = fpn_participant((int)domain);
  if (pp < 0) {
    fprintf(stderr, TOOL ": no participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  for (int t = 0; t < N_TOPIC; t++) {
    wr_valid[t] = t == T_PIPE ? 0 : fpn_writer(pp, topic_id[t], 0, 0);
    wr_flood[t] = flood_writer(pp, t, (int)strength);
    if (wr_valid[t] < 0 || wr_flood[t] < 0) {
      fprintf(stderr, TOOL ": creating the %s writers failed\n", topic_name[t]);
      dds_delete(pp);
      return 1;
    }
  }
  if (verify) {
    V.rd_adv = fpn_reader(pp, FPN_T_ADVISORY, -1);
    V.rd_stat = fpn_reader(pp, FPN_T_STATUS, 0);
    V.rd_pipe = fpn_reader(pp, FPN_T_PIPELINE, 0);
    if (V.rd_adv < 0 || V.rd_stat < 0 || V.rd_pipe < 0) {
      fprintf(stderr, TOOL ": creating the readers failed\n");
      dds_delete(pp);
      return 1;
    }
  }
  dds_sleepfor(DDS_SECS(2)); /* discovery */

  /* The valid state first: deployment 100 s ago (so every part has
   * separated), a sounding, helicopters and a request each. */
  double now = fpn_now_utc(), t_start = fp_mono_s();
  origin_utc_s = now - 100.0;
  fp_DeploymentEvent dep = valid_deployment();
  tally(T_DEP, -1, dds_write(wr_valid[T_DEP], &dep));
  send_valid(T_WIND, 0, now, 0, wr_valid[T_WIND]);
  if (verify) {
    double t0 = fp_mono_s();
    while (!anchored() && fp_mono_s() - t0 < 30.0)
      dds_sleepfor(DDS_MSECS(50));
    if (!anchored())
      fprintf(stderr, TOOL ": no anchored pipelines after 30 s (is the predictor running?)\n");
  }
  for (int b = 0; b < n_bodies; b++)
    send_valid(T_TRACK, b, fpn_now_utc(), 0, wr_valid[T_TRACK]);
  for (int h = 0; h < n_heli; h++) {
    send_valid(T_HELI, h, fpn_now_utc(), 0, wr_valid[T_HELI]);
    send_valid(T_REQ, h, fpn_now_utc(), 0, wr_valid[T_REQ]);
  }
  /* Pairs in play, round robin. */
  int pair_t[N_TOPIC * N_KIND], pair_k[N_TOPIC * N_KIND], n_pair = 0;
  uint64_t pair_i[N_TOPIC * N_KIND] = { 0 };
  for (int k = 0; k < N_KIND; k++)
    for (int t = 0; t < N_TOPIC; t++)
      if (kinds[k] && applies(t, k)) {
        pair_t[n_pair] = t;
        pair_k[n_pair++] = k;
      }
  if (verify) {
    double t0 = fp_mono_s();
    while (fp_mono_s() - t0 < 2.0) { /* the first advisories, before arming */
      watch();
      dds_sleepfor(DDS_MSECS(20));
    }
    V.armed = true;
  }
  printf(TOOL ": %d bodies, %d helicopters, %d topic-kind pairs, %.0f invalid/s for %.0f s\n",
         n_bodies, n_heli, n_pair, rate, duration);
  fflush(stdout);
  t_start = fp_mono_s();
  double period = 1.0 / valid_hz, next_valid = t_start + period;
  double next_req = t_start + 5.0, next_wind = t_start + 10.0, next_watch = t_start;
  uint64_t attempts = 0;
  int p = 0;
  for (;;) {
    double mono = fp_mono_s(), elapsed = mono - t_start;
    if (elapsed >= duration)
      break;
    now = fpn_now_utc();
    if (mono >= next_valid) {
      for (int b = 0; b < n_bodies; b++)
        send_valid(T_TRACK, b, now, elapsed, wr_valid[T_TRACK]);
      for (int h = 0; h < n_heli; h++)
        send_valid(T_HELI, h, now, elapsed, wr_valid[T_HELI]);
      next_valid += period;
      if (next_valid < mono)
        next_valid = mono + period; /* throttled: no catching up in a burst */
    }
    if (mono >= next_req) {
      for (int h = 0; h < n_heli; h++)
        send_valid(T_REQ, h, now, elapsed, wr_valid[T_REQ]);
      next_req += 5.0;
    }
    if (mono >= next_wind) {
      send_valid(T_WIND, 0, now, elapsed, wr_valid[T_WIND]);
      next_wind += 10.0;
    }
    if (verify && mono >= next_watch) {
      watch();
      next_watch = mono + 0.01;
    }
    uint64_t due = (uint64_t)(rate * elapsed);
    if (due > attempts + (uint64_t)(rate * 0.1) + 1)
      attempts = due - (uint64_t)(rate * 0.1); /* behind (flow control): no burst */
    int burst = 0;
    while (n_pair > 0 && attempts < due && burst++ < 64) {
      send_invalid(pair_t[p], pair_k[p], pair_i[p]++, now);
      p = (p + 1) % n_pair;
      attempts++;
    }
    if (n_pair == 0 || attempts >= due)
      dds_sleepfor(DDS_USECS(100));
  }
  double flood_s = fp_mono_s() - t_start;
  for (int t = 0; t < N_TOPIC; t++) {
    dds_return_t rc = dds_wait_for_acks(wr_flood[t], DDS_SECS(20));
    if (rc < 0)
      fprintf(stderr, TOOL ": %s: not all acknowledged: %s\n", topic_name[t], dds_strretcode(rc));
  }
  double t_end = fp_mono_s();
  while (verify && fp_mono_s() - t_end < settle) {
    watch();
    dds_sleepfor(DDS_MSECS(20));
  }

  /* Summary: per topic and kind, sent (acknowledged by every matched
   * reader) and refused (the write failed). */
  uint64_t inv_total = 0, inv_refused = 0;
  printf("%-16s", "sent/refused");
  for (int k = 0; k < N_KIND; k++)
    printf(" %13s", kind_name[k]);
  printf(" %13s\n", "valid");
  uint64_t expect[N_TOPIC] = { 0 }, withheld = 0, accepted_today = 0;
  for (int t = 0; t < N_TOPIC; t++) {
    printf("%-16s", topic_name[t]);
    for (int k = 0; k < N_KIND; k++) {
      char cell[32];
      snprintf(cell, sizeof cell, "%llu/%llu", (unsigned long long)S.sent[t][k],
               (unsigned long long)S.refused[t][k]);
      printf(" %13s", cell);
      inv_total += S.sent[t][k];
      inv_refused += S.refused[t][k];
      if (rejected_today(t, k))
        expect[t] += S.sent[t][k];
      else if (t == T_PIPE)
        withheld += S.sent[t][k];
      else
        accepted_today += S.sent[t][k];
    }
    char cell[32];
    snprintf(cell, sizeof cell, "%llu/%llu", (unsigned long long)S.valid_sent[t],
             (unsigned long long)S.valid_refused[t]);
    printf(" %13s\n", cell);
  }
  printf("invalid sent %llu (%.0f/s over %.1f s), refused %llu; %llu of a kind not rejected "
         "(should be 0); %llu FlightPipeline on the predictor's keys (withheld by "
         "ownership)\n", (unsigned long long)inv_total, (double)inv_total / flood_s, flood_s,
         (unsigned long long)inv_refused, (unsigned long long)accepted_today,
         (unsigned long long)withheld);
  for (int b = 0; b < n_bodies; b++)
    printf("last valid BodyTrack %s seq %u t_utc_s %.3f\n", body[b], last_track[b].seq,
           last_track[b].t_utc_s);
  int rc_exit = 0;
  if (verify) {
    static const struct {
      const char *node;
      unsigned topics; /* bit t: the node reads topic t */
    } nodes[3] = { { "predictor", 1u << T_TRACK | 1u << T_DEP | 1u << T_WIND },
                   { "safety_monitor", 1u << T_HELI | 1u << T_PIPE },
                   { "route_planner", 1u << T_HELI | 1u << T_REQ | 1u << T_PIPE } };
    for (int i = 0; i < 3; i++) {
      uint64_t want = 0, got = 0, take_err = 0;
      for (int t = 0; t < N_TOPIC; t++)
        if (nodes[i].topics & (1u << t))
          want += expect[t];
      char reasons[1024];
      if (!node_rejects(nodes[i].node, &got, &take_err, reasons, sizeof reasons)) {
        printf("rejects %s: no NodeStatus\n", nodes[i].node);
        rc_exit = 1;
        continue;
      }
      printf("rejects %s: counted %llu of %llu expected (%.2f %%), take_error %llu [%s]\n",
             nodes[i].node, (unsigned long long)got, (unsigned long long)want,
             want ? 100.0 * (double)got / (double)want : 100.0, (unsigned long long)take_err,
             reasons);
      if (got != want)
        rc_exit = 1;
    }
    take_pipelines();
    for (int b = 0; b < n_bodies; b++) {
      const fp_FlightPipeline *pl = pipe_seen[b];
      bool ok = pl && pl->track_seq == last_track[b].seq &&
                pl->track_t_utc_s == last_track[b].t_utc_s;
      printf("newest track used %s: %s (pipeline track_seq %u t %.3f)\n", body[b],
             ok ? "yes" : "NO", pl ? pl->track_seq : 0, pl ? pl->track_t_utc_s : (double)NAN);
      if (!ok)
        rc_exit = 1;
      free(pipe_seen[b]);
    }
    printf("advisories during the flood %llu, NO_DATA %llu, NO_DATA while the predictor was "
           "ok %llu\n", (unsigned long long)V.adv_total, (unsigned long long)V.adv_no_data,
           (unsigned long long)V.adv_no_data_healthy);
    if (V.adv_no_data_healthy)
      rc_exit = 1;
  }
  dds_delete(pp);
  return rc_exit;
}
