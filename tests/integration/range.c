/* A simulated range in network namespaces (see range.h). */
#define _GNU_SOURCE
#include "range.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"

extern char **environ;

#ifndef FP_SOURCE_ROOT
#error "FP_SOURCE_ROOT must name the project's source tree"
#endif

/* Run a shell command line; its output goes to stderr only on failure. */
static int sh(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int sh(const char *fmt, ...)
{
  char cmd[1024], full[1300];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(cmd, sizeof cmd, fmt, ap);
  va_end(ap);
  snprintf(full, sizeof full, "{ %s; } >/tmp/fp-range-sh.$$ 2>&1 || { cat /tmp/fp-range-sh.$$ >&2; "
           "rm -f /tmp/fp-range-sh.$$; exit 1; }; rm -f /tmp/fp-range-sh.$$", cmd);
  int rc = system(full);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 1;
}

static void remove_namespaces(const range_t *r)
{
  char cmd[512];
  int k = snprintf(cmd, sizeof cmd, "for n in %sbr", r->prefix);
  for (int i = 1; i <= r->n_hosts; i++)
    k += snprintf(cmd + k, sizeof cmd - (size_t)k, " %sh%d", r->prefix, i);
  snprintf(cmd + k, sizeof cmd - (size_t)k,
           "; do ip netns del $n 2>/dev/null; done; true");
  if (system(cmd) != 0)
    fprintf(stderr, "range: removing namespaces failed\n");
}

const char *range_config(const range_t *r, const char *identity, char *buf, size_t len)
{
  if (r->security && identity)
    snprintf(buf, len, "%s/sec-%s.xml", r->dir, identity);
  else
    snprintf(buf, len, "%s/plain.xml", r->dir);
  return buf;
}

void range_up(range_t *r, const char *tag, int n_hosts, bool security)
{
  memset(r, 0, sizeof *r);
  /* the pid makes the names and the subnet this run's own: a simultaneous
   * run is another process (and separate bridges keep even equal subnets
   * apart) */
  long pid = (long)getpid();
  snprintf(r->prefix, sizeof r->prefix, "%.8s-%ld-", tag, pid);
  const char *prefix = r->prefix;
  r->subnet = 1 + (int)(pid % 250);
  int subnet = r->subnet;
  r->n_hosts = n_hosts;
  r->security = security;
  if (geteuid() != 0)
    harness_skip("network-namespace fault tests need root (CI runs them as root)");
  /* ours by name: only a crashed process of our pid can have left them */
  remove_namespaces(r);
  if (sh("ip netns add %sbr", prefix) != 0)
    harness_skip("cannot create network namespaces here (ip netns add failed)");
  int bad = sh("ip -n %sbr link add br0 type bridge && ip -n %sbr link set br0 up && "
               "ip -n %sbr link set lo up", prefix, prefix, prefix);
  for (int i = 1; i <= n_hosts && !bad; i++)
    bad = sh("ip netns add %sh%d && ip link add v%d netns %sbr type veth peer name eth0 netns "
             "%sh%d && ip -n %sbr link set v%d master br0 up && ip -n %sh%d addr add "
             "10.77.%d.%d/24 dev eth0 && ip -n %sh%d link set eth0 up && ip -n %sh%d link set "
             "lo up", prefix, i, i, prefix, prefix, i, prefix, i, prefix, i, subnet, i, prefix,
             i, prefix, i);
  if (bad) {
    remove_namespaces(r);
    harness_skip("cannot build the namespace network (ip link / bridge failed)");
  }
  snprintf(r->dir, sizeof r->dir, "/tmp/fp-range-%s", prefix);
  char peers[512] = "";
  int k = 0;
  for (int i = 1; i <= n_hosts; i++)
    k += snprintf(peers + k, sizeof peers - (size_t)k, " --peer 10.77.%d.%d", subnet, i);
  bad = sh("mkdir -p %s && %s/deploy/dds-config unicast --interface eth0%s > %s/plain.xml",
           r->dir, FP_SOURCE_ROOT, peers, r->dir);
  if (!bad && security) {
    bad = sh("%s/deploy/security/make-dev-pki %s/pki", FP_SOURCE_ROOT, r->dir);
    static const char *ids[] = { "predictor", "safety_monitor", "route_planner", "simulator",
                                 "monitor" };
    for (size_t i = 0; i < sizeof ids / sizeof ids[0] && !bad; i++)
      bad = sh("%s/deploy/dds-config unicast --interface eth0%s --security %s/pki %s > "
               "%s/sec-%s.xml", FP_SOURCE_ROOT, peers, r->dir, ids[i], r->dir, ids[i]);
  }
  if (bad)
    harness_fail(__FILE__, __LINE__, "writing the range's configurations in %s failed", r->dir);
}

void range_down(range_t *r)
{
  for (int i = 0; i < r->n_proc; i++)
    if (r->proc[i] > 0 && kill(r->proc[i], 0) == 0) {
      kill(r->proc[i], SIGKILL);
      waitpid(r->proc[i], NULL, 0);
    }
  r->n_proc = 0;
  remove_namespaces(r);
  if (r->dir[0] && strncmp(r->dir, "/tmp/fp-range-", 14) == 0 && !getenv("FP_RANGE_LOGS"))
    sh("rm -rf %s", r->dir);
}

pid_t range_spawn(range_t *r, int host, const char *identity, char *const argv[],
                  const char *out_path)
{
  char ns[48], cfg[256], uri[300];
  snprintf(ns, sizeof ns, "%sh%d", r->prefix, host);
  snprintf(uri, sizeof uri, "CYCLONEDDS_URI=file://%s", range_config(r, identity, cfg,
                                                                       sizeof cfg));
  char *args[64];
  int n = 0;
  static char a_ip[] = "ip", a_netns[] = "netns", a_exec[] = "exec", a_env[] = "env";
  args[n++] = a_ip;
  args[n++] = a_netns;
  args[n++] = a_exec;
  args[n++] = ns;
  args[n++] = a_env;
  args[n++] = uri;
  for (int i = 0; argv[i] && n < 63; i++)
    args[n++] = argv[i];
  args[n] = NULL;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  /* FP_RANGE_LOGS=DIR keeps every process's output there (debugging) */
  char logp[256];
  const char *logs = getenv("FP_RANGE_LOGS"), *base = strrchr(argv[0], '/');
  if (!out_path && logs) {
    snprintf(logp, sizeof logp, "%s/%sh%d-%s-%d.log", logs, r->prefix, host,
             base ? base + 1 : argv[0], r->n_proc);
    out_path = logp;
  }
  const char *out = out_path ? out_path : "/dev/null";
  posix_spawn_file_actions_addopen(&fa, 1, out, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  if (posix_spawnp(&pid, "ip", &fa, NULL, args, environ) != 0)
    harness_fail(__FILE__, __LINE__, "cannot start %s on %s", argv[0], ns);
  posix_spawn_file_actions_destroy(&fa);
  if (pid > 0 && r->n_proc < RANGE_MAX_PROCS)
    r->proc[r->n_proc++] = pid;
  return pid;
}

void range_enter(range_t *r, int host, const char *identity)
{
  char path[80], cfg[256], uri[300];
  snprintf(path, sizeof path, "/var/run/netns/%sh%d", r->prefix, host);
  int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0 || setns(fd, CLONE_NEWNET) != 0)
    harness_fail(__FILE__, __LINE__, "cannot enter %s", path);
  if (fd >= 0)
    close(fd);
  snprintf(uri, sizeof uri, "file://%s", range_config(r, identity, cfg, sizeof cfg));
  setenv("CYCLONEDDS_URI", uri, 1);
}

void range_link(range_t *r, int host, bool up)
{
  if (sh("ip -n %sbr link set v%d %s", r->prefix, host, up ? "up" : "down") != 0)
    harness_fail(__FILE__, __LINE__, "cannot set host %d's link %s", host, up ? "up" : "down");
}
