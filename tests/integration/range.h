/*
 * A simulated range for the fault tests: one network namespace per "range
 * computer", each with an eth0 on a bridge that lives in a namespace of its
 * own, addresses 10.77.S.i/24, and Cyclone configured unicast-only with a
 * peer list (deploy/dds-config unicast), optionally with DDS Security from a
 * development PKI (deploy/security/make-dev-pki).  Everything is created by
 * range_up() and removed by range_down(); no traffic leaves the namespaces.
 * Needs root; range_up() skips the case (harness_skip) where it cannot.
 * Names and subnet are unique per test process (the pid is in them), so two
 * test runs on one machine at once never share or remove each other's
 * namespaces.
 * FP_RANGE_LOGS=DIR keeps every started process's output in DIR.
 */
#ifndef FP_RANGE_H
#define FP_RANGE_H

#include <stdbool.h>
#include <sys/types.h>

#define RANGE_MAX_HOSTS 8
#define RANGE_MAX_PROCS 32

typedef struct range {
  char prefix[32];          /* namespace names: <prefix>br, <prefix>h1 ...;
                               <tag>-<pid>- */
  int subnet;               /* 10.77.<subnet>.0/24, from the pid */
  int n_hosts;
  char dir[128];            /* configurations (and the PKI) */
  bool security;
  pid_t proc[RANGE_MAX_PROCS];
  int n_proc;
} range_t;

/* Build the namespaces (named after tag, at most 8 characters, and this
 * process's pid), the bridge and the configurations (with a PKI when
 * security is asked for).  Namespaces of this name left by a crashed
 * process of the same pid are removed first; ones of other pids are never
 * touched.  Skips the case when not root or when network namespaces cannot
 * be made. */
void range_up(range_t *r, const char *tag, int n_hosts, bool security);

/* Kill every process started here and remove the namespaces and files. */
void range_down(range_t *r);

/* The configuration file for an identity ("predictor", ...) or, with NULL
 * or without security, the plain unicast one. */
const char *range_config(const range_t *r, const char *identity, char *buf, size_t len);

/* Start argv on host h (1-based) with that identity's configuration;
 * stdout and stderr to out_path (NULL: /dev/null).  The pid is the
 * program's own (ip netns exec and env exec it). */
pid_t range_spawn(range_t *r, int host, const char *identity, char *const argv[],
                  const char *out_path);

/* Move the calling process (before it creates any DDS entity) onto host h
 * with that identity's configuration. */
void range_enter(range_t *r, int host, const char *identity);

/* Cut (up = false) or restore host h's link at the bridge. */
void range_link(range_t *r, int host, bool up);

#endif
