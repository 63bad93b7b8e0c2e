/* The node skeleton shared by the DDS processes (fp/node_loop.h). */
#define _POSIX_C_SOURCE 200809L
#include "fp/node_loop.h"
#include "fp/mission.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#define MAX_OPTIONS 48
#define MAX_READERS 16

void fpn_node_init(fpn_node_t *n, const char *role, fpn_node_opts_t *o, fpn_counters_t *c)
{
  memset(n, 0, sizeof *n);
  n->role = role;
  n->o = o;
  n->counters = c;
  n->pp = n->ws = n->wr_status = -1;
  *o = fpn_node_opts_default(role);
}

int fpn_node_parse(fpn_node_t *n, int argc, char **argv, unsigned common,
                   const struct option *own, const char *own_short, const char *usage,
                   fpn_own_option_fn own_option, void *ctx)
{
  static const struct option all[] = { FPN_NODE_LONGOPTS };
  struct option opts[MAX_OPTIONS];
  char shortopts[2 * MAX_OPTIONS + 64];
  size_t k = 0, s = 0;
  for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) {
    int c = all[i].val;
    if ((c == 'a' && !(common & FPN_OPT_MAX_AGE)) || (c == 'l' && !(common & FPN_OPT_LEASE)) ||
        (c == 's' && !(common & FPN_OPT_STRENGTH)))
      continue;
    opts[k++] = all[i];
    shortopts[s++] = (char)c;
    shortopts[s++] = ':';
  }
  for (size_t i = 0; own && own[i].name && k < MAX_OPTIONS - 2; i++)
    opts[k++] = own[i];
  opts[k++] = (struct option){ "help", no_argument, NULL, 'h' };
  opts[k] = (struct option){ NULL, 0, NULL, 0 };
  snprintf(shortopts + s, sizeof shortopts - s, "%sh", own_short ? own_short : "");

#ifdef __GLIBC__
  optind = 0; /* glibc: a full restart (a second parse in one process, as in tests) */
#else
  optind = 1;
#endif
  int c;
  while ((c = getopt_long(argc, argv, shortopts, opts, NULL)) != -1) {
    if (c == 'h') {
      printf("%s", usage);
      return 0;
    }
    int r = c == '?' ? 0 : fpn_node_option(c, optarg, n->role, n->o);
    if (r == 0 && c != '?' && own_option)
      r = own_option(ctx, c, optarg);
    if (r < 0)
      return 2;
    if (r == 0) {
      fprintf(stderr, "%s", usage);
      return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "%s: unexpected argument '%s'\n%s", n->role, argv[optind], usage);
    return 2;
  }
  return -1;
}

int fpn_node_mission(const fpn_node_t *n, struct mission *m)
{
  fp_error_t err;
  if (mission_load(n->o->config, m, &err) != FP_OK) {
    fprintf(stderr, "%s: %s\n", n->role, err.msg);
    return 1;
  }
  return 0;
}

int fpn_node_open(fpn_node_t *n)
{
  if (fpn_install_signals() != 0) {
    fprintf(stderr, "%s: installing signal handlers: %s\n", n->role, strerror(errno));
    return 1;
  }
  n->pp = fpn_participant(n->o->domain);
  if (n->pp < 0) {
    fprintf(stderr, "%s: cannot create a DDS participant on domain %d: %s\n", n->role,
            n->o->domain, dds_strretcode(n->pp));
    return 1;
  }
  return 0;
}

int fpn_node_ready(fpn_node_t *n, const dds_entity_t *rd, int n_rd, bool writers_ok)
{
  bool ok = writers_ok && n_rd > 0 && n_rd <= MAX_READERS;
  for (int i = 0; ok && i < n_rd; i++)
    ok = rd[i] > 0;
  n->wr_status = fpn_status_writer(n->pp, n->role, n->o->node_name);
  n->ws = ok ? fpn_waitset(n->pp, rd, n_rd) : -1;
  if (!ok || n->wr_status < 0 || n->ws < 0) {
    fprintf(stderr, "%s: creating readers, writers, the status writer or the waitset failed\n",
            n->role);
    fpn_node_close(n);
    return 1;
  }
  n->n_readers = n_rd;
  return 0;
}

bool fpn_node_take(fpn_node_t *n, dds_entity_t rd, const char *topic,
                   bool (*fn)(void *ctx, const void *sample), void *ctx)
{
  bool changed;
  fpn_reject_take(n->counters, n->role, topic, fpn_take_each(rd, fn, ctx, &changed));
  return changed;
}

bool fpn_node_status(const fpn_node_t *n, const char *health, double last_compute_ms,
                     const char *detail)
{
  return fpn_status_publish(n->wr_status, n->o->node_name, health, &n->o->clock, n->counters,
                            last_compute_ms, detail);
}

void fpn_node_run(fpn_node_t *n, double wait_s, void (*step)(void *ctx),
                  void (*status)(void *ctx), void *ctx)
{
  while (!fpn_stop_requested()) {
    fpn_tick(); /* the outputs' liveliness: this loop is going round */
    dds_attach_t trig[MAX_READERS];
    dds_return_t wrc = dds_waitset_wait(n->ws, trig, MAX_READERS, (dds_duration_t)(wait_s * 1e9));
    if (wrc < 0) {
      fprintf(stderr, "%s: waiting on the waitset failed: %s\n", n->role, dds_strretcode(wrc));
      dds_sleepfor((dds_duration_t)(wait_s * 1e9));
    }
    step(ctx);
    double now = fp_mono_s();
    if (now >= n->next_status_s) {
      status(ctx);
      n->next_status_s = now + n->o->status_period_s;
    }
  }
  printf("%s: stopping\n", n->role);
}

void fpn_node_close(fpn_node_t *n)
{
  if (n->pp > 0)
    dds_delete(n->pp);
  n->pp = n->ws = n->wr_status = -1;
}
