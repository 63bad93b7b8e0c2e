/*
 * Fuzz target: the situation display's input conversions
 * (situation_display/src/node_io.c): dio_route_from_msg, dio_node_from_msg
 * and dio_track_from_msg with scene_track_validate, on a scene of the
 * default mission.
 *
 * Input: a SearchRoute (u8 status mod 4: one beyond the enum, a text, the
 * times, u8 from_helicopter, the points, heading, departure, arrival and
 * margin), a NodeStatus (strings, counters, u8 reject reasons mod 40: past
 * the scene's table and the IDL bound, each a reason and a count, the
 * detail) and a BodyTrack (position, velocity, sigmas, time).
 *
 * Invariants: never a crash; a refused route leaves its output untouched,
 * an accepted one passes scene_route_validate again and, when OK, has its
 * points within the latitude and longitude limits (fp/limits.h); a node
 * status holds at most SCENE_MAX_REJECTS reasons and every string is
 * terminated; a track the scene takes is within the limits the predictor
 * applies: latitude, longitude, altitude from FP_TRACK_BELOW_SITE_M under
 * the site to FP_TRACK_ALT_MAX_M, every velocity component within
 * FP_SPEED_MAX_MPS, its sigma within the track's bounds.
 */
#include "fuzz_num.h"

#include "../../situation_display/src/node_io.h"
#include "fp/limits.h"

static mission_t mission;
static scene_t *scene;
static fp_RejectCount rej[40];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  fp_error_t err;
  if (mission_load_builtin(&mission, &err) != FP_OK)
    abort();
  scene = scene_create(&mission, 60.0, 5.0);
  if (!scene)
    abort();
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  fz_t f = { data, size };
  fp_error_t err;

  fp_SearchRoute r;
  memset(&r, 0, sizeof r);
  fz_str(&f, r.helicopter_id, sizeof r.helicopter_id);
  r.seq = fz_u32(&f);
  r.status = (fp_RouteStatus)(fz_u8(&f) % 4);
  fz_str(&f, r.status_text, sizeof r.status_text);
  r.t_utc_s = 1.8e9 + fz_num(&f, 1.0);
  r.t_origin_utc_s = 1.8e9 + fz_num(&f, 1.0);
  r.from_helicopter = fz_u8(&f) & 1;
  r.route.start_latitude_deg = fz_num(&f, 0.01);
  r.route.start_longitude_deg = fz_num(&f, 0.01);
  r.landing_latitude_deg = fz_num(&f, 0.01);
  r.landing_longitude_deg = fz_num(&f, 0.01);
  r.route.heading_deg = fz_num(&f, 0.1);
  r.route.depart_time_s = fz_num(&f, 1.0);
  r.route.arrive_time_s = fz_num(&f, 1.0);
  r.margin_expected_s = fz_num(&f, 1.0);
  scene_route_t ro, keep;
  memset(&ro, 0x5a, sizeof ro);
  keep = ro;
  fp_status_t rrc = dio_route_from_msg(&r, &ro, &err);
  if (fz_verbose())
    fprintf(stderr, "route: %s\n", rrc == FP_OK ? "taken" : err.msg);
  if (rrc != FP_OK) {
    FZ_CHECK(memcmp(&ro, &keep, sizeof ro) == 0);
  } else {
    FZ_CHECK(scene_route_validate(&ro, "again", &err) == FP_OK);
    FZ_CHECK(fz_terminated(ro.text, sizeof ro.text));
    if (ro.status == SCENE_ROUTE_OK)
      FZ_CHECK(fabs(ro.start_lat_deg) <= FP_LAT_MAX_DEG &&
               fabs(ro.landing_lat_deg) <= FP_LAT_MAX_DEG &&
               fabs(ro.start_lon_deg) <= FP_LON_MAX_DEG &&
               fabs(ro.landing_lon_deg) <= FP_LON_MAX_DEG);
  }

  static fp_NodeStatus ns;
  memset(&ns, 0, sizeof ns);
  fz_str(&f, ns.node, sizeof ns.node);
  ns.t_utc_s = fz_num(&f, 1.0);
  fz_str(&f, ns.health, sizeof ns.health);
  fz_str(&f, ns.clock, sizeof ns.clock);
  ns.accepted = fz_u32(&f);
  ns.written = fz_u32(&f);
  ns.write_failed = fz_u32(&f);
  uint32_t nr = fz_u8(&f) % 40;
  for (uint32_t i = 0; i < nr; i++) {
    fz_str(&f, rej[i].reason, sizeof rej[i].reason);
    rej[i].count = fz_u32(&f);
  }
  ns.rejected._buffer = nr ? rej : NULL;
  ns.rejected._length = nr;
  fz_str(&f, ns.detail, sizeof ns.detail);
  scene_node_t no;
  dio_node_from_msg(&ns, 1.0, &no);
  FZ_CHECK(no.n_rejects <= SCENE_MAX_REJECTS && no.n_rejects <= nr);
  FZ_CHECK(fz_terminated(no.node, sizeof no.node) && fz_terminated(no.health, sizeof no.health) &&
           fz_terminated(no.clock, sizeof no.clock) && fz_terminated(no.detail, sizeof no.detail));
  for (size_t i = 0; i < no.n_rejects; i++)
    FZ_CHECK(fz_terminated(no.reject[i].reason, sizeof no.reject[i].reason) &&
             no.reject[i].count == rej[i].count);

  fp_BodyTrack tr;
  memset(&tr, 0, sizeof tr);
  fz_str(&f, tr.body, sizeof tr.body);
  tr.t_utc_s = 1.8e9 + fz_num(&f, 1.0);
  tr.latitude_deg = mission.deployment.latitude_deg + fz_num(&f, 0.001);
  tr.longitude_deg = mission.deployment.longitude_deg + fz_num(&f, 0.001);
  tr.altitude_m = mission.site.altitude_m + fz_num(&f, 1.0);
  tr.vel_east_mps = fz_num(&f, 0.1);
  tr.vel_north_mps = fz_num(&f, 0.1);
  tr.vel_up_mps = fz_num(&f, 0.1);
  tr.pos_sigma_m = fz_num(&f, 0.01);
  tr.vel_sigma_mps = fz_num(&f, 0.001);
  scene_track_t st;
  dio_track_from_msg(&tr, &st);
  fp_status_t trc = scene_track_validate(scene, &st, 1.8e9, "t", &err);
  if (fz_verbose())
    fprintf(stderr, "node: %zu rejects; track: %s\n", no.n_rejects,
            trc == FP_OK ? "taken" : err.msg);
  if (trc == FP_OK) {
    FZ_CHECK(fabs(st.lat_deg) <= FP_LAT_MAX_DEG && fabs(st.lon_deg) <= FP_LON_MAX_DEG);
    FZ_CHECK(st.alt_m >= mission.site.altitude_m - FP_TRACK_BELOW_SITE_M &&
             st.alt_m <= FP_TRACK_ALT_MAX_M);
    FZ_CHECK(fabs(st.vel_east_mps) <= FP_SPEED_MAX_MPS &&
             fabs(st.vel_north_mps) <= FP_SPEED_MAX_MPS &&
             fabs(st.vel_up_mps) <= FP_SPEED_MAX_MPS);
    FZ_CHECK(st.pos_sigma_m >= FP_TRACK_POS_SIGMA_MIN_M &&
             st.pos_sigma_m <= FP_TRACK_POS_SIGMA_MAX_M);
    FZ_CHECK(st.t_utc_s <= 1.8e9 + 5.0);
  } else {
    FZ_CHECK(fz_terminated(err.msg, sizeof err.msg));
  }
  return 0;
}
