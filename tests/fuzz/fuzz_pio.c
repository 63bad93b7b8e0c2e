/*
 * Fuzz target: the predictor node's IDL -> struct conversions
 * (predictor/src/node_io.c): pio_wind_from_msg, pio_deployment_from_msg and
 * pio_track_from_msg, against the embedded default mission.
 *
 * Input layout (fuzz_input.h readers; missing bytes read as zero):
 *   u8 topic (mod 3): 0 WindSounding, 1 DeploymentEvent, 2 BodyTrack
 *   WindSounding:    str station, u32 seq, f64 t_utc_s, u8 has_thermo (bit 0),
 *                    u16 length (mod MAX_WIND_LEVELS + 17: up to 16 beyond the
 *                    IDL bound, backed by our own buffer), then per level
 *                    f64 alt, speed, dir, temp, pressure; levels past the end
 *                    of the input repeat the last one 1 m higher and 1 Pa
 *                    lower, so long valid soundings are reachable
 *   DeploymentEvent: str mission, u32 seq, f64 t_utc_s, lat, lon, alt, speed,
 *                    flight path, azimuth
 *   BodyTrack:       str body, u32 seq, f64 t_utc_s, lat, lon, alt, v_e, v_n,
 *                    v_u, pos_sigma, vel_sigma, str source, f64 t_origin_utc_s
 * (str: a length byte mod the field size, that many bytes, NUL.)
 * tests/fuzz/pio_seeds.py writes the seed corpus in this layout.
 *
 * Invariants: never a crash or undefined behaviour; on FP_OK the output is
 * finite, in the documented ranges (docs/topics.md) and equal to the sample's
 * values; on error the output is unchanged and the message filled.
 */
#include "fuzz_input.h"

#include "fp/limits.h"
#include "node_io.h"
#include "traj/model.h"

#define EXTRA_LEVELS 16

static mission_t mission;     /* the embedded default, read once */
static traj_scenario_t scen;  /* built from it once */

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  fp_error_t err;
  if (mission_load_builtin(&mission, &err) != FP_OK ||
      traj_scenario_create(&scen, &mission, &err) != FP_OK) {
    fprintf(stderr, "fuzz_pio: %s\n", err.msg);
    abort();
  }
  return 0;
}

static void report(const char *topic, fp_status_t rc, const fp_error_t *err)
{
  if (fz_verbose())
    fprintf(stderr, "%s: %s%s%s\n", topic, fp_strerror(rc), rc ? ": " : "",
            rc ? err->msg : "");
}

static void fuzz_wind(fz_t *f)
{
  static fp_WindLevel buf[fp_MAX_WIND_LEVELS + EXTRA_LEVELS];
  fp_WindSounding msg;
  memset(&msg, 0, sizeof msg);
  fz_str(f, msg.station, sizeof msg.station);
  msg.seq = fz_u32(f);
  msg.t_utc_s = fz_double(f);
  msg.has_thermo = (fz_u8(f) & 1) != 0;
  msg.sounding_t_utc_s = fz_double(f);
  msg.latitude_deg = fz_double(f);
  msg.longitude_deg = fz_double(f);
  uint32_t len = fz_u16(f) % (fp_MAX_WIND_LEVELS + EXTRA_LEVELS + 1);
  for (uint32_t k = 0; k < len; k++) {
    fp_WindLevel *l = &buf[k];
    if (!fz_empty(f) || k == 0) {
      l->alt_msl_m = fz_double(f);
      l->speed_mps = fz_double(f);
      l->dir_from_deg = fz_double(f);
      l->temp_k = fz_double(f);
      l->pressure_pa = fz_double(f);
    } else {
      *l = buf[k - 1];
      l->alt_msl_m += 1.0;
      l->pressure_pa -= 1.0;
    }
  }
  msg.levels._buffer = buf;
  msg.levels._length = msg.levels._maximum = len;
  msg.levels._release = false;

  static wind_profile_t w, before;
  memset(&w, 0xa5, sizeof w);
  before = w;
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = pio_wind_from_msg(&msg, &w, &err);
  report("WindSounding", rc, &err);
  if (rc != FP_OK) {
    fz_check_error(rc, &err);
    FZ_CHECK(memcmp(&w, &before, sizeof w) == 0);
    return;
  }
  FZ_CHECK(isfinite(msg.t_utc_s));
  FZ_CHECK(wind_validate(&w, "fuzz", &err) == FP_OK);
  FZ_CHECK(w.n == len && len >= 1 && len <= WIND_MAX_LEVELS);
  FZ_CHECK(w.has_thermo == msg.has_thermo);
  for (size_t k = 0; k < w.n; k++) {
    const wind_level_t *l = &w.level[k];
    FZ_CHECK(l->alt_msl_m == buf[k].alt_msl_m && l->speed_mps == buf[k].speed_mps &&
             l->dir_from_deg == buf[k].dir_from_deg);
    FZ_CHECK_IN(l->alt_msl_m, WIND_ALT_MIN_M, WIND_ALT_MAX_M);
    FZ_CHECK_IN(l->speed_mps, 0.0, WIND_SPEED_MAX_MPS);
    FZ_CHECK_IN(l->dir_from_deg, 0.0, 360.0);
    if (w.has_thermo) {
      FZ_CHECK(l->temp_k == buf[k].temp_k && l->pressure_pa == buf[k].pressure_pa);
      FZ_CHECK_IN(l->temp_k, WIND_TEMP_MIN_K, WIND_TEMP_MAX_K);
      FZ_CHECK_IN(l->pressure_pa, WIND_PRESS_MIN_PA, WIND_PRESS_MAX_PA);
    } else {
      FZ_CHECK(isnan(l->temp_k) && isnan(l->pressure_pa));
    }
    if (k > 0)
      FZ_CHECK(l->alt_msl_m > w.level[k - 1].alt_msl_m);
  }
}

static void fuzz_deployment(fz_t *f)
{
  fp_DeploymentEvent msg;
  memset(&msg, 0, sizeof msg);
  fz_str(f, msg.mission, sizeof msg.mission);
  msg.seq = fz_u32(f);
  msg.t_utc_s = fz_double(f);
  msg.latitude_deg = fz_double(f);
  msg.longitude_deg = fz_double(f);
  msg.altitude_m = fz_double(f);
  msg.speed_mps = fz_double(f);
  msg.flight_path_deg = fz_double(f);
  msg.azimuth_deg = fz_double(f);

  static mission_t m;
  m = mission;
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = pio_deployment_from_msg(&msg, &m, &err);
  report("DeploymentEvent", rc, &err);
  if (rc != FP_OK) {
    fz_check_error(rc, &err);
    FZ_CHECK(memcmp(&m, &mission, sizeof m) == 0);
    return;
  }
  FZ_CHECK(strcmp(msg.mission, mission.key) == 0); /* only this mission's event */
  FZ_CHECK_IN(msg.t_utc_s, 0.0, 1e10);
  FZ_CHECK(mission_validate(&m, &err) == FP_OK);
  FZ_CHECK_IN(m.deployment.latitude_deg, -FP_LAT_MAX_DEG, FP_LAT_MAX_DEG);
  FZ_CHECK_IN(m.deployment.longitude_deg, -FP_LON_MAX_DEG, FP_LON_MAX_DEG);
  FZ_CHECK_IN(m.deployment.altitude_m, m.site.altitude_m + 200.0, FP_DEPLOY_ALT_MAX_M);
  FZ_CHECK_IN(m.deployment.speed_mps, 1.0, FP_SPEED_MAX_MPS);
  FZ_CHECK_IN(m.deployment.flight_path_deg, -90.0, 30.0);
  FZ_CHECK_IN(m.deployment.azimuth_deg, 0.0, 360.0);
  FZ_CHECK(m.deployment.latitude_deg == msg.latitude_deg &&
           m.deployment.longitude_deg == msg.longitude_deg &&
           m.deployment.altitude_m == msg.altitude_m &&
           m.deployment.speed_mps == msg.speed_mps &&
           m.deployment.flight_path_deg == msg.flight_path_deg &&
           m.deployment.azimuth_deg == msg.azimuth_deg);
  /* Only the deployment state changed. */
  static mission_t expect;
  expect = mission;
  expect.deployment = m.deployment;
  FZ_CHECK(memcmp(&m, &expect, sizeof m) == 0);
}

static void fuzz_track(fz_t *f)
{
  fp_BodyTrack msg;
  memset(&msg, 0, sizeof msg);
  fz_str(f, msg.body, sizeof msg.body);
  msg.seq = fz_u32(f);
  msg.t_utc_s = fz_double(f);
  msg.latitude_deg = fz_double(f);
  msg.longitude_deg = fz_double(f);
  msg.altitude_m = fz_double(f);
  msg.vel_east_mps = fz_double(f);
  msg.vel_north_mps = fz_double(f);
  msg.vel_up_mps = fz_double(f);
  msg.pos_sigma_m = fz_double(f);
  msg.vel_sigma_mps = fz_double(f);
  fz_str(f, msg.source, sizeof msg.source);
  double t_origin_utc_s = fz_double(f);

  pio_track_t t, before;
  memset(&t, 0xa5, sizeof t);
  before = t;
  const char *reason = NULL;
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = pio_track_from_msg(&msg, &scen, &mission, t_origin_utc_s, &t, &reason,
                                      &err);
  report("BodyTrack", rc, &err);
  if (rc != FP_OK) {
    fz_check_error(rc, &err);
    FZ_CHECK(reason != NULL && reason[0] != '\0');
    FZ_CHECK(memcmp(&t, &before, sizeof t) == 0);
    return;
  }
  FZ_CHECK(t.body >= 0 && t.body < scen.n_bodies);
  FZ_CHECK(strcmp(scen.body[t.body].name, msg.body) == 0);
  FZ_CHECK(t.seq == msg.seq && t.t_utc_s == msg.t_utc_s);
  FZ_CHECK_IN(t.t_utc_s, 0.0, 1e10);
  FZ_CHECK_IN(t.t_rel_s, scen.body[t.body].t_first_s, scen.max_descent_s);
  FZ_CHECK_IN(t.pos_3sigma_m, 3.0 * 0.01, 3.0 * 10000.0);
  FZ_CHECK_IN(t.vel_3sigma_mps, 3.0 * 0.001, 3.0 * 100.0);
  for (int i = 0; i < 6; i++)
    FZ_CHECK(isfinite(t.y[i]));
  FZ_CHECK(traj_height_agl(&scen, t.y) > 0.0);
  FZ_CHECK(hypot(t.y[0], t.y[1]) <= 300e3);
  for (int i = 3; i < 6; i++)
    FZ_CHECK(fabs(t.y[i]) <= FP_SPEED_MAX_MPS * sqrt(3.0) + 1.0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  fz_t f = { data, size };
  switch (fz_u8(&f) % 3) {
  case 0:
    fuzz_wind(&f);
    break;
  case 1:
    fuzz_deployment(&f);
    break;
  default:
    fuzz_track(&f);
    break;
  }
  return 0;
}
