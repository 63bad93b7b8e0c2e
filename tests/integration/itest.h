/*
 * Helpers of the integration tests: real processes on a private DDS domain,
 * traffic on loopback only.
 */
#ifndef FP_ITEST_H
#define FP_ITEST_H

#include <stdbool.h>
#include <sys/types.h>

/* CYCLONEDDS_URI for this process and its children: interface lo, no
 * multicast, the peer 127.0.0.1, participant index auto. */
void itest_loopback(void);

/* Start argv[0] with argv; its stdout goes to out_path (NULL: /dev/null). */
pid_t itest_spawn(char *const argv[], const char *out_path);

/* Send sig, reap, and return the wait status (-1 if pid <= 0). */
int itest_stop(pid_t pid, int sig);

/* Geodetic point at ENU (e, n) of the frame with origin (olat, olon, oalt),
 * h above the origin's height along the local vertical. */
void itest_point(double olat, double olon, double oalt, double e, double n, double h,
                 double *lat, double *lon, double *alt);

#endif
