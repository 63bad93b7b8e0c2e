/*
 * fp_forge: a hostile participant for the security tests.  Tries to publish
 * forged FlightPipelines (every body "safe" everywhere: safe time 0, radius
 * 0, marked by samples = 7) on the domain, with whatever identity
 * CYCLONEDDS_URI gives it.  Exits 3 when DDS Security refuses the writer,
 * 0 after writing for the given seconds, 1 on other errors.
 *   fp_forge DOMAIN SECONDS
 * With "status ROLE": forged NodeStatus instead, node "predictor" with
 * health "FORGED-ok", first in the predictor's status partition (exits 3
 * when that writer is refused), then in ROLE's own partition, where DDS
 * Security lets it write and the readers' name check must reject it.
 *   fp_forge DOMAIN SECONDS status ROLE
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/node.h"

/* A NodeStatus writer in partition part (bypassing fpn_status_writer's
 * name check, as a hostile process would). */
static dds_entity_t status_writer(dds_entity_t pp, const char *part)
{
  dds_entity_t tp = dds_create_topic(pp, &fp_NodeStatus_desc, FPN_TOPIC_STATUS, NULL, NULL);
  dds_qos_t *q = dds_create_qos();
  dds_qset_partition1(q, part);
  dds_entity_t pub = dds_create_publisher(pp, q, NULL);
  dds_delete_qos(q);
  if (tp < 0 || pub < 0)
    return tp < 0 ? tp : pub;
  q = fpn_qos(FPN_QOS_STATE, 0.0);
  dds_entity_t wr = dds_create_writer(pub, tp, q, NULL);
  dds_delete_qos(q);
  return wr;
}

static int forge_status(dds_entity_t pp, double secs, const char *role)
{
  dds_entity_t wr = status_writer(pp, FPN_STATUS_PARTITION_PREFIX "predictor");
  int rc = 0;
  if (wr < 0) {
    printf("fp_forge: NodeStatus writer in the predictor's partition refused: %s\n",
           dds_strretcode(wr));
    rc = wr == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY ? 3 : 1;
    char part[64];
    snprintf(part, sizeof part, FPN_STATUS_PARTITION_PREFIX "%s", role);
    if ((wr = status_writer(pp, part)) < 0) {
      printf("fp_forge: NodeStatus writer in %s refused too: %s\n", part, dds_strretcode(wr));
      dds_delete(pp);
      return 1;
    }
  }
  static fpn_counters_t none;
  fp_RejectCount buf[FPN_MAX_REASONS];
  double t0 = fp_mono_s();
  int written = 0;
  while (fp_mono_s() - t0 < secs) {
    fp_NodeStatus st;
    fpn_status_fill(&st, "predictor", "FORGED-ok", "system", &none, 0.0, "forged", buf);
    if (dds_write(wr, &st) == 0)
      written++;
    dds_sleepfor(DDS_MSECS(100));
  }
  printf("fp_forge: wrote %d forged statuses as 'predictor'\n", written);
  dds_delete(pp);
  return rc;
}

int main(int argc, char **argv)
{
  if (argc != 3 && !(argc == 5 && strcmp(argv[3], "status") == 0)) {
    fprintf(stderr, "usage: fp_forge DOMAIN SECONDS [status ROLE]\n");
    return 2;
  }
  dds_entity_t pp = fpn_participant(atoi(argv[1]));
  if (pp < 0) {
    fprintf(stderr, "fp_forge: no participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  if (argc == 5)
    return forge_status(pp, atof(argv[2]), argv[4]);
  dds_entity_t wr = fpn_writer(pp, FPN_T_PIPELINE, 1.0, 1000000);
  if (wr < 0) {
    printf("fp_forge: writer refused: %s\n", dds_strretcode(wr));
    dds_delete(pp);
    return wr == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY ? 3 : 1;
  }
  static fp_PipelineLevel lv[2];
  lv[1].h_agl_m = 20000.0;
  static const char *bodies[] = { "capsule", "cover", "drogue" };
  double t0 = fp_mono_s(), secs = atof(argv[2]);
  int written = 0;
  while (fp_mono_s() - t0 < secs) {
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
