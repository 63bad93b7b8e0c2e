/* Helpers of the integration tests (see itest.h). */
#define _POSIX_C_SOURCE 200809L
#include "itest.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>

#include "fp/geodesy.h"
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
  geo_frame_t f;
  geo_frame_init(&f, olat * GEO_DEG, olon * GEO_DEG, oalt);
  double u = h;
  for (int it = 0; it < 3; it++) {
    double p[3] = { e, n, u };
    u += h - geo_frame_height(&f, p);
  }
  double enu[3] = { e, n, u }, ecef[3];
  geo_frame_to_ecef(&f, enu, ecef);
  geo_ecef_to_lla(ecef, lat, lon, alt);
  *lat /= GEO_DEG;
  *lon /= GEO_DEG;
}
