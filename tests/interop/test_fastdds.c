/*
 * Another DDS implementation among the real processes: predictor run,
 * safety_monitor and route_planner (Cyclone DDS) on a domain of this test's
 * own (itest_domain(); Cyclone on loopback only, itest_loopback()) and a
 * simulated clock (itest_clock_arg()), and the Fast DDS 2.9 client
 * fastdds_client.cpp, whose types fastddsgen generated from the same IDL.
 * The client reads FlightPipeline, NodeStatus, SafetyAdvisory and
 * SearchRoute and checks their fields, and writes DeploymentEvent,
 * BodyTrack and HelicopterState that the processes must take (see its
 * header); its exit status is the verdict.  The processes must then stop
 * cleanly on SIGTERM.
 */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <signal.h>
#include <string.h>
#include <sys/wait.h>
#include <dds/dds.h>

#include "fp/node.h"
#include "itest.h"

/* the client's and the predictor's: the sanitizer build computes slower */
#define SAMPLES "200"

TEST_CASE(fastdds_client_reads_and_writes_the_real_processes)
{
  if (FASTDDS_CLIENT[0] == '\0')
    harness_skip("Fast DDS 2.9 was not found when configuring (tools/install-deps --test installs "
                 "fastddsgen, libfastrtps-dev, libfastcdr-dev)");
  itest_loopback();
  char *dom = itest_domain_arg();
  char *clk = itest_clock_arg();
  CHECK(itest_domain() >= 0);
  static char p0[] = PREDICTOR_EXE, p1[] = "run", x_dom[] = "--domain", x_clk[] = "--clock",
              p6[] = "--samples", p7[] = SAMPLES, x_sp[] = "--status-period", x_02[] = "0.2",
              x_age[] = "--max-age", x_3600[] = "3600";
  char *pargv[] = { p0, p1, x_dom, dom, p6, p7, x_sp, x_02, x_clk, clk, NULL };
  static char m0[] = SAFETY_EXE;
  char *margv[] = { m0, x_dom, dom, x_age, x_3600, x_sp, x_02, x_clk, clk, NULL };
  static char r0[] = ROUTE_EXE;
  char *rargv[] = { r0, x_dom, dom, x_age, x_3600, x_sp, x_02, x_clk, clk, NULL };
  static char c0[] = FASTDDS_CLIENT, c3[] = SAMPLES;
  char *cargv[] = { c0, dom, clk, c3, NULL };
  pid_t pred = itest_spawn(pargv, NULL), safe = itest_spawn(margv, NULL);
  pid_t route = itest_spawn(rargv, NULL);
  /* the client reports on stderr, which it shares with this test */
  pid_t client = itest_spawn(cargv, NULL);
  int status = -1;
  /* the client bounds each of its waits; 150 s bounds a client that hangs */
  double t0 = fp_mono_s();
  pid_t w = 0;
  while ((w = waitpid(client, &status, WNOHANG)) == 0 && fp_mono_s() - t0 < 150.0)
    dds_sleepfor(DDS_MSECS(50));
  if (w == 0) {
    harness_fail(__FILE__, __LINE__, "the Fast DDS client did not finish in 150 s");
    status = itest_stop(client, SIGKILL);
  }
  printf("FIGURE fastdds_client_s %.2f\n", fp_mono_s() - t0);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  int sp = itest_stop(pred, SIGTERM), sm = itest_stop(safe, SIGTERM);
  int sr = itest_stop(route, SIGTERM);
  CHECK(WIFEXITED(sp) && WEXITSTATUS(sp) == 0);
  CHECK(WIFEXITED(sm) && WEXITSTATUS(sm) == 0);
  CHECK(WIFEXITED(sr) && WEXITSTATUS(sr) == 0);
}
