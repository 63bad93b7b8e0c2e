/*
 * One node skeleton for the four DDS processes (predictor run,
 * safety_monitor, route_planner, situation_display): the common options,
 * signals and participant, the status writer and the waitset on the
 * process's readers, and the main loop (liveliness tick, wait, the
 * process's step, NodeStatus every --status-period, clean stop on SIGINT
 * or SIGTERM).  Each process keeps only its own options, readers, writers
 * and callbacks.  Node code only (fp/node.h).
 */
#ifndef FP_NODE_LOOP_H
#define FP_NODE_LOOP_H

#include <getopt.h>

#include "fp/node.h"

/* The common options a process takes beyond --config, --domain,
 * --status-period, --node-name, --clock, --max-skew and --help. */
enum {
  FPN_OPT_MAX_AGE = 1,    /* --max-age */
  FPN_OPT_LEASE = 2,      /* --lease */
  FPN_OPT_STRENGTH = 4,   /* --strength */
  FPN_OPT_ALL = 7
};

typedef struct fpn_node {
  const char *role;          /* the process's name: NodeStatus role, message prefix */
  fpn_node_opts_t *o;        /* its options (the process's own storage) */
  fpn_counters_t *counters;  /* its input and output accounting */
  dds_entity_t pp;           /* participant (fpn_node_open) */
  dds_entity_t ws;           /* waitset (fpn_node_ready) */
  dds_entity_t wr_status;    /* NodeStatus writer (fpn_node_ready) */
  int n_readers;
  double next_status_s;      /* monotonic time of the next periodic status (0: at once) */
} fpn_node_t;

/* A node of that role over the process's options (set to their defaults)
 * and counters. */
void fpn_node_init(fpn_node_t *n, const char *role, fpn_node_opts_t *o, fpn_counters_t *c);

/* A process's own option (getopt_long's c and optarg): 1 handled, 0 not
 * one of its options, -1 a bad value (message printed). */
typedef int (*fpn_own_option_fn)(void *ctx, int c, const char *arg);

/*
 * Parse argv: the common options selected by `common` (FPN_OPT_*), then
 * the process's own long options `own` (NULL-terminated, may be NULL) with
 * their short letters own_short, handed to own_option.  --help prints
 * usage on stdout; an unknown option prints it on stderr; an operand
 * prints "ROLE: unexpected argument 'X'" and usage on stderr.  Returns -1
 * to go on, else the exit status: 0 after --help, 2 on a bad argument.
 */
int fpn_node_parse(fpn_node_t *n, int argc, char **argv, unsigned common,
                   const struct option *own, const char *own_short, const char *usage,
                   fpn_own_option_fn own_option, void *ctx);

/* The mission of --config (NULL: the embedded default) into m: 0, or 1
 * (the exit status; "ROLE: why" printed). */
struct mission;
int fpn_node_mission(const fpn_node_t *n, struct mission *m);

/* Signal handlers and the participant on --domain: 0, or 1 (the exit
 * status; message printed). */
int fpn_node_open(fpn_node_t *n);

/* After the process made its readers rd[0..n_rd) and writers on n->pp
 * (writers_ok: every writer was made): the NodeStatus writer and the
 * waitset on those readers.  0, or 1 (message printed, the participant
 * deleted). */
int fpn_node_ready(fpn_node_t *n, const dds_entity_t *rd, int n_rd, bool writers_ok);

/* Take reader rd's samples into fn (fpn_take_each), a failed take counted
 * as a reject of topic `topic`; true when fn changed something. */
bool fpn_node_take(fpn_node_t *n, dds_entity_t rd, const char *topic,
                   bool (*fn)(void *ctx, const void *sample), void *ctx);

/* NodeStatus as this node (its node name and clock, its counters). */
bool fpn_node_status(const fpn_node_t *n, const char *health, double last_compute_ms,
                     const char *detail);

/*
 * The main loop, until SIGINT or SIGTERM: fpn_tick() (the outputs'
 * liveliness: the loop is going round), wait on the waitset up to wait_s
 * (a failed wait is logged and slept off), step(ctx), and status(ctx)
 * when --status-period has passed since the last.  Prints "ROLE:
 * stopping" on the way out; the caller deletes what it made
 * (fpn_node_close).
 */
void fpn_node_run(fpn_node_t *n, double wait_s, void (*step)(void *ctx),
                  void (*status)(void *ctx), void *ctx);

/* Delete the participant and everything on it. */
void fpn_node_close(fpn_node_t *n);

#endif
