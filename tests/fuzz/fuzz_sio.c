/*
 * Fuzz target: the safety monitor's output conversion
 * (safety_monitor/src/node_io.c: sio_advisory_to_msg), read back by the
 * situation display (situation_display/src/node_io.c:
 * dio_advisory_from_msg) as it is across the topic.
 *
 * Input: u8 overall (mod 5: one beyond the enum), u8 definition kind (mod
 * 3) and its probability, u8 bodies (mod SAFETY_MAX_BODIES + 3: beyond the
 * advisory's bound), per body a name, a u8 verdict (mod 5), a reason and
 * its figures, then the helicopter id, a u64 seq and the time.
 *
 * Invariants: never a crash; the message holds min(n, SAFETY_MAX_BODIES)
 * bodies in its buffer, every string terminated within its bound, every
 * verdict one of the enum's (an unknown one goes out as NO_DATA), and the
 * overall escape heading NaN or the heading of an AT_RISK body no farther
 * than any other AT_RISK body; the display's reading either refuses it and
 * leaves its output untouched, or passes scene_advisory_validate again and
 * carries the message's figures unchanged.
 */
#include "fuzz_num.h"

#include "../../safety_monitor/src/node_io.h"
#include "../../situation_display/src/node_io.h"

static safety_advisory_t a;
static fp_SafetyAdvisory msg;
static fp_BodyAdvice buf[8];

static bool verdict_ok(fp_SafetyVerdict v)
{
  return v == fp_SAFE_BY_TIME || v == fp_SAFE_BY_DISTANCE || v == fp_AT_RISK || v == fp_NO_DATA;
}

static bool same(double x, double y)
{
  return x == y || (isnan(x) && isnan(y));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  fz_t f = { data, size };
  memset(&a, 0, sizeof a);
  a.overall = (safety_verdict_t)(fz_u8(&f) % 5);
  a.def.kind = (pv_def_kind_t)(fz_u8(&f) % 3);
  a.def.probability = fz_num(&f, 0.001);
  size_t n = fz_u8(&f) % (SAFETY_MAX_BODIES + 3);
  a.n = n;
  for (size_t k = 0; k < n && k < SAFETY_MAX_BODIES; k++) {
    safety_body_result_t *r = &a.body[k];
    fz_str(&f, r->body, sizeof r->body);
    r->verdict = (safety_verdict_t)(fz_u8(&f) % 5);
    fz_str(&f, r->reason, sizeof r->reason);
    r->h_agl_m = fz_num(&f, 1.0);
    r->time_until_safe_s = fz_num(&f, 0.1);
    r->distance_m = fz_num(&f, 1.0);
    r->radius_m = fz_num(&f, 1.0);
    r->margin_m = fz_num(&f, 1.0);
    r->escape_heading_deg = fz_num(&f, 0.01);
  }
  char id[300];
  fz_str(&f, id, 256);
  uint64_t seq = (uint64_t)fz_u32(&f) << 32 | fz_u32(&f);
  double t = fz_num(&f, 1.0);

  sio_advisory_to_msg(&a, id, seq, t, &msg, buf);
  size_t want = n < SAFETY_MAX_BODIES ? n : SAFETY_MAX_BODIES;
  FZ_CHECK(msg.bodies._length == want && msg.bodies._buffer == buf);
  FZ_CHECK(fz_terminated(msg.helicopter_id, sizeof msg.helicopter_id));
  FZ_CHECK(strncmp(msg.helicopter_id, id, sizeof msg.helicopter_id - 1) == 0);
  FZ_CHECK(msg.seq == seq && same(msg.t_utc_s, t) && verdict_ok(msg.overall));
  double nearest = (double)INFINITY;
  for (size_t k = 0; k < want; k++)
    if (a.body[k].verdict == SAFETY_AT_RISK && a.body[k].distance_m < nearest)
      nearest = a.body[k].distance_m;
  bool heading_found = isnan(msg.escape_heading_deg);
  for (size_t k = 0; k < want; k++) {
    const fp_BodyAdvice *b = &buf[k];
    FZ_CHECK(fz_terminated(b->body, sizeof b->body) && fz_terminated(b->reason, sizeof b->reason));
    FZ_CHECK(verdict_ok(b->verdict));
    FZ_CHECK(same(b->distance_m, a.body[k].distance_m) && same(b->margin_m, a.body[k].margin_m));
    if (a.body[k].verdict == SAFETY_AT_RISK && a.body[k].distance_m == nearest &&
        same(msg.escape_heading_deg, a.body[k].escape_heading_deg))
      heading_found = true;
  }
  FZ_CHECK(heading_found);

  scene_advisory_t out, keep;
  memset(&out, 0x5a, sizeof out);
  keep = out;
  fp_error_t err;
  fp_status_t rc = dio_advisory_from_msg(&msg, &out, &err);
  if (fz_verbose())
    fprintf(stderr, "%u bodies, overall %d: %s\n", msg.bodies._length, (int)msg.overall,
            rc == FP_OK ? "taken by the display" : err.msg);
  if (rc != FP_OK) {
    FZ_CHECK(memcmp(&out, &keep, sizeof out) == 0);
    FZ_CHECK(fz_terminated(err.msg, sizeof err.msg));
    return 0;
  }
  FZ_CHECK(scene_advisory_validate(&out, "again", &err) == FP_OK);
  FZ_CHECK(out.n == want && out.seq == seq && same(out.escape_heading_deg, msg.escape_heading_deg));
  for (size_t k = 0; k < want; k++)
    FZ_CHECK(strcmp(out.body[k].body, buf[k].body) == 0 &&
             same(out.body[k].distance_m, buf[k].distance_m));
  return 0;
}
