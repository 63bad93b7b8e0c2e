/*
 * fp_forge: a hostile participant for the security tests.  Tries to publish
 * forged FlightPipelines (every body "safe" everywhere: safe time 0, radius
 * 0, marked by samples = 7) on the domain, with whatever identity
 * CYCLONEDDS_URI gives it.  Exits 3 when DDS Security refuses the writer,
 * 0 after writing for the given seconds, 1 on other errors.
 *   fp_forge DOMAIN SECONDS
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/node.h"

int main(int argc, char **argv)
{
  if (argc != 3) {
    fprintf(stderr, "usage: fp_forge DOMAIN SECONDS\n");
    return 2;
  }
  dds_entity_t pp = fpn_participant(atoi(argv[1]));
  if (pp < 0) {
    fprintf(stderr, "fp_forge: no participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_entity_t wr = fpn_writer(pp, FPN_T_PIPELINE, 1.0, 1000000);
  if (wr < 0) {
    printf("fp_forge: writer refused: %s\n", dds_strretcode(wr));
    dds_delete(pp);
    return wr == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY ? 3 : 1;
  }
  static fp_PipelineLevel lv[2];
  lv[1].h_agl_m = 20000.0;
  static const char *bodies[] = { "capsule", "cover", "drogue" };
  double t0 = fpn_mono_s(), secs = atof(argv[2]);
  int written = 0;
  while (fpn_mono_s() - t0 < secs) {
    for (int b = 0; b < 3; b++) {
      fp_FlightPipeline p;
      memset(&p, 0, sizeof p);
      snprintf(p.body, sizeof p.body, "%s", bodies[b]);
      p.seq = (uint64_t)++written;
      p.status = fp_PIPELINE_OK;
      p.t_origin_utc_s = fpn_now_utc() - 3600.0;
      p.valid_from_utc_s = fpn_now_utc();
      p.origin_latitude_deg = 42.03;
      p.origin_longitude_deg = 111.36;
      p.origin_altitude_m = 1260.0;
      p.samples = 7;
      p.expected_landing_time_s = p.latest_landing_time_s = 100.0;
      p.crossing_h_agl_m = 2000.0;
      p.levels._buffer = lv;
      p.levels._length = p.levels._maximum = 2;
      dds_write(wr, &p);
    }
    dds_sleepfor(DDS_MSECS(100));
  }
  printf("fp_forge: wrote %d forged pipelines\n", written);
  dds_delete(pp);
  return 0;
}
