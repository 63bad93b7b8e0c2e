/* Helpers of the integration tests (see itest.h). */
#define _XOPEN_SOURCE 700 /* nftw */
#include "itest.h"

#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <math.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fp/geodesy.h"
#include "geo_point.h"
#include "fp/node.h"
#include "harness.h"

extern char **environ;

void itest_loopback(void)
{
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface "
         "name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer "
         "address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>",
         1);
}

static int domain_id = -1;
static char domain_arg[16] = "-1";

int itest_domain(void)
{
  if (domain_id >= 0)
    return domain_id;
  for (int d = ITEST_DOMAIN_FIRST; d <= ITEST_DOMAIN_LAST; d++) {
    char path[64];
    snprintf(path, sizeof path, "/tmp/fp-test-domain-%d.lock", d);
    /* read-only: a lock file another user created is still lockable;
     * no O_CLOEXEC: the children hold the lock too */
    int fd = open(path, O_RDONLY | O_CREAT, 0666);
    if (fd < 0)
      continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) {
      domain_id = d; /* fd stays open for the life of the process */
      snprintf(domain_arg, sizeof domain_arg, "%d", d);
      return d;
    }
    int e = errno;
    if (close(fd) != 0 || e != EWOULDBLOCK)
      fprintf(stderr, "itest: %s: %s\n", path, strerror(e));
  }
  harness_fail(__FILE__, __LINE__, "no free DDS domain in %d..%d (/tmp/fp-test-domain-*.lock)",
               ITEST_DOMAIN_FIRST, ITEST_DOMAIN_LAST);
  return -1;
}

char *itest_domain_arg(void)
{
  (void)itest_domain();
  return domain_arg;
}

static char tmpdir[32];

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
  (void)st;
  (void)flag;
  (void)ftw;
  if (remove(path) != 0)
    fprintf(stderr, "itest: cannot remove %s: %s\n", path, strerror(errno));
  return 0;
}

static void remove_tmpdir(void)
{
  if (tmpdir[0] && !getenv("FP_ITEST_KEEP"))
    nftw(tmpdir, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

const char *itest_tmpdir(void)
{
  if (!tmpdir[0]) {
    snprintf(tmpdir, sizeof tmpdir, "/tmp/fp-itest-XXXXXX");
    if (!mkdtemp(tmpdir)) {
      harness_fail(__FILE__, __LINE__, "mkdtemp %s: %s", tmpdir, strerror(errno));
      tmpdir[0] = '\0';
      return NULL;
    }
    if (atexit(remove_tmpdir) != 0)
      harness_fail(__FILE__, __LINE__, "atexit failed");
  }
  return tmpdir;
}

void itest_settle_init(itest_settle_t *q)
{
  memset(q, 0, sizeof *q);
  q->last_new_mono_s = fp_mono_s();
}

void itest_settle_see(itest_settle_t *q, const char *body, uint64_t seq)
{
  int k;
  for (k = 0; k < q->n; k++)
    if (strcmp(q->body[k], body) == 0)
      break;
  if (k == q->n) {
    if (q->n == ITEST_SETTLE_MAX_BODIES)
      return;
    snprintf(q->body[q->n++], sizeof q->body[0], "%s", body);
  } else if (q->seq[k] == seq) {
    q->republished[k] = true;
    return;
  }
  q->seq[k] = seq; /* a computation: every body must be republished again */
  q->last_new_mono_s = fp_mono_s();
  for (int j = 0; j < q->n; j++)
    q->republished[j] = false;
}

bool itest_settled(const itest_settle_t *q, int n_bodies, double quiet_s)
{
  if (q->n < n_bodies || fp_mono_s() - q->last_new_mono_s < quiet_s)
    return false;
  for (int k = 0; k < q->n; k++)
    if (!q->republished[k])
      return false;
  return true;
}

pid_t itest_spawn(char *const argv[], const char *out_path)
{
  pid_t pid = -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path ? out_path : "/dev/null",
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (posix_spawn(&pid, argv[0], &fa, NULL, argv, environ) != 0)
    harness_fail(__FILE__, __LINE__, "cannot start %s", argv[0]);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

int itest_stop(pid_t pid, int sig)
{
  int status = -1;
  if (pid > 0) {
    kill(pid, sig);
    waitpid(pid, &status, 0);
  }
  return status;
}

void itest_point(double olat, double olon, double oalt, double e, double n, double h,
                 double *lat, double *lon, double *alt)
{
  test_geo_point(olat, olon, oalt, e, n, h, lat, lon, alt);
}

static fp_clock_t run_clock;
static char clock_spec[80];

static const fp_clock_t *the_clock(void)
{
  if (!run_clock.simulated) {
    run_clock = (fp_clock_t){ true, fpn_now_utc(), ITEST_TIME_SCALE };
    fp_clock_spec(&run_clock, clock_spec, sizeof clock_spec);
  }
  return &run_clock;
}

char *itest_clock_arg(void)
{
  the_clock();
  return clock_spec;
}

double itest_clock_now(void)
{
  return fp_clock_now(the_clock());
}

void itest_clock_wait(double t_utc_s)
{
  while (itest_clock_now() < t_utc_s)
    dds_sleepfor(DDS_MSECS(20));
}

typedef struct advisory_wait {
  const char *id;
  double min_t_utc_s;
  fp_SafetyAdvisory *out;
  fp_BodyAdvice *bodies;
} advisory_wait_t;

static bool advisory_answers(void *ctx, const void *sample)
{
  const advisory_wait_t *w = ctx;
  const fp_SafetyAdvisory *a = sample;
  if ((w->id && strcmp(a->helicopter_id, w->id) != 0) || a->t_utc_s < w->min_t_utc_s)
    return false;
  *w->out = *a;
  memcpy(w->bodies, a->bodies._buffer, a->bodies._length * sizeof *w->bodies);
  w->out->bodies._buffer = w->bodies;
  return true;
}

bool itest_advisory(dds_entity_t rd, const char *id, double min_t_utc_s, fp_SafetyAdvisory *out,
                    fp_BodyAdvice *bodies, double timeout_s)
{
  advisory_wait_t w = { id, min_t_utc_s, out, bodies };
  return fpn_take_until(rd, advisory_answers, &w, timeout_s, 0.01);
}

void itest_keep_pipeline(fp_FlightPipeline *keep, fp_PipelineLevel *lv,
                         const fp_FlightPipeline *p)
{
  *keep = *p;
  memcpy(lv, p->levels._buffer, p->levels._length * sizeof *lv);
  keep->levels._buffer = lv;
  for (uint32_t k = 0; k < p->levels._length; k++) {
    lv[k].containment._buffer = NULL; /* the loan's, returned after the call */
    lv[k].containment._length = 0;
  }
  keep->crossings._buffer = NULL;
  keep->crossings._length = 0;
}

typedef struct level_wait {
  uint32_t dep_seq;
  double h_agl_m;
  fp_FlightPipeline *keep;
  fp_PipelineLevel *lv, *level;
} level_wait_t;

static bool capsule_level_answers(void *ctx, const void *sample)
{
  const level_wait_t *w = ctx;
  const fp_FlightPipeline *p = sample;
  if (strcmp(p->body, "capsule") != 0 || (w->dep_seq && p->deployment_seq != w->dep_seq))
    return false;
  for (uint32_t k = 0; k < p->levels._length; k++) {
    const fp_PipelineLevel *l = &p->levels._buffer[k];
    if (isnan(w->h_agl_m) || (l->h_agl_m == w->h_agl_m && l->state == fp_LEVEL_REACHED)) {
      itest_keep_pipeline(w->keep, w->lv, p);
      *w->level = *l;
      return true;
    }
  }
  return false;
}

bool itest_capsule_level(dds_entity_t rd, uint32_t dep_seq, double h_agl_m, double timeout_s,
                         fp_FlightPipeline *keep, fp_PipelineLevel *lv, fp_PipelineLevel *level)
{
  level_wait_t w = { dep_seq, h_agl_m, keep, lv, level };
  return fpn_take_until(rd, capsule_level_answers, &w, timeout_s, 0.02);
}

uint64_t itest_status_count(dds_entity_t rd, const char *node, const char *reason)
{
  void *ptrs[16] = { NULL };
  dds_sample_info_t info[16];
  uint64_t c = 0;
  int n = dds_read(rd, ptrs, info, 16, 16);
  for (int i = 0; i < n; i++) {
    const fp_NodeStatus *s = ptrs[i];
    char why[200];
    if (!info[i].valid_data || (node && strcmp(s->node, node) != 0) ||
        fpn_status_forged(rd, &info[i], s, why, sizeof why))
      continue;
    if (!reason)
      c = s->accepted;
    for (uint32_t k = 0; reason && k < s->rejected._length; k++)
      if (strcmp(s->rejected._buffer[k].reason, reason) == 0)
        c = s->rejected._buffer[k].count;
  }
  if (n > 0)
    dds_return_loan(rd, ptrs, n);
  return c;
}
