/*
 * A Fast DDS 2.9 participant among the real processes (predictor run,
 * safety_monitor, route_planner, started by test_fastdds.c): the types come
 * from idl/flight_pipeline.idl through fastddsgen, the QoS from
 * docs/topics.md ("Interoperability"), the traffic stays on loopback (UDPv4
 * only, interface whitelist 127.0.0.1, unicast discovery to 127.0.0.1, no
 * multicast locators).  It reads FlightPipeline, NodeStatus, SafetyAdvisory
 * and SearchRoute and checks their fields, and writes DeploymentEvent,
 * BodyTrack and HelicopterState and checks that the processes take them:
 * the pipelines are anchored at its deployment, the capsule's names its
 * track, the predictor's accepted count grows, and an advisory and a route
 * answer its helicopter.
 *   fastdds_client DOMAIN CLOCK_SPEC SAMPLES
 * CLOCK_SPEC is the processes' --clock ("sim:ORIGIN:SCALE"), SAMPLES the
 * predictor's --samples.  Exit 0 when every check passed, 1 when one
 * failed, 2 on a bad argument.
 */
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "flight_pipeline.h"
#include "flight_pipelinePubSubTypes.h"

using namespace eprosima::fastdds::dds;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

static int failures;

#define CHECK(cond)                                                                   \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      std::fprintf(stderr, "FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);            \
      failures++;                                                                     \
    }                                                                                 \
  } while (0)

#define CHECK_NEAR(a, b, tol, why)                                                    \
  do {                                                                                \
    double a_ = (a), b_ = (b);                                                        \
    if (!(std::fabs(a_ - b_) <= (tol))) {                                             \
      std::fprintf(stderr, "FAIL %s:%d: %s = %.12g, expected %s = %.12g within %g (%s)\n", \
                   __FILE__, __LINE__, #a, a_, #b, b_, (double)(tol), why);           \
      failures++;                                                                     \
    }                                                                                 \
  } while (0)

static double mono_s()
{
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

static double wall_s()
{
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

static void sleep_ms(int ms)
{
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

/* The processes' simulated clock (common/include/fp/clock.h):
 * now = origin + scale * (system time - origin). */
static double clock_origin, clock_scale;

static double sim_now()
{
  return clock_origin + clock_scale * (wall_s() - clock_origin);
}

static const char *const bodies[3] = { "capsule", "cover", "drogue" };

/* Every sample of one topic, taken as they come. */
template <typename T> static std::vector<T> take_all(DataReader *rd)
{
  std::vector<T> out;
  T s;
  SampleInfo info;
  while (rd->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data)
      out.push_back(s);
  return out;
}

/* The field checks every FlightPipeline must pass (docs/topics.md, "Data
 * model"): levels ascending from 0 with valid states, figures finite where
 * reached and NaN otherwise, crossing weights of at most 1 in all. */
static void check_pipeline(const fp::FlightPipeline &p, unsigned long samples)
{
  CHECK(p.status() == fp::PIPELINE_OK);
  CHECK(p.samples() == samples);
  CHECK(!p.sampler().to_string().empty());
  /* a fixed N (--samples): its own states, the adaptive figures NaN */
  const fp::SampleSize &z = p.sample_size();
  CHECK(z.mode() == fp::SAMPLES_FIXED && z.stop() == fp::STOP_FIXED);
  CHECK(z.reached_state() == fp::WIDTH_NOT_JUDGED && z.batches() == 1);
  CHECK(std::isnan(z.target_rel_ci()) && std::isnan(z.reached_rel_ci()) && !z.has_time_budget());
  CHECK(z.worst_body().to_string().empty() && std::isnan(z.worst_h_agl_m()));
  const std::vector<fp::PipelineLevel> &lv = p.levels();
  CHECK(lv.size() > 1 && lv.size() <= (size_t)fp::MAX_PIPELINE_LEVELS);
  if (lv.empty())
    return;
  CHECK(lv[0].h_agl_m() == 0.0);
  int reached = 0, hi_formed = 0, hi_missing = 0;
  for (size_t j = 0; j < lv.size(); j++) {
    const fp::PipelineLevel &l = lv[j];
    if (j > 0 && !(l.h_agl_m() > lv[j - 1].h_agl_m())) {
      std::fprintf(stderr, "FAIL %s: level %zu at %g m not above %g m\n", p.body().c_str(), j,
                   l.h_agl_m(), lv[j - 1].h_agl_m());
      failures++;
    }
    switch (l.state()) {
    case fp::LEVEL_REACHED:
      reached++;
      CHECK(std::isfinite(l.radius_m()) && l.radius_m() >= 0.0);
      CHECK(std::isfinite(l.safe_time_s()) && std::isfinite(l.east_m()));
      CHECK(l.earliest_time_s() <= l.safe_time_s() && std::isnan(l.passed_time_s()));
      if (!(l.reach_probability() >= 0.0 && l.reach_probability() <= 1.0 + 1e-9)) {
        std::fprintf(stderr, "FAIL %s: level %zu at %g m reached with probability %.17g\n",
                     p.body().c_str(), j, l.h_agl_m(), l.reach_probability());
        failures++;
      }
      /* the mission's five containment radii, ascending p, each bound
       * formed with its figure or not formed with NaN */
      CHECK(l.containment().size() == 5);
      for (size_t c = 0; c < l.containment().size(); c++) {
        const fp::ContainmentRadius &q = l.containment()[c];
        CHECK(q.probability() > 0.0 && q.probability() < 1.0);
        CHECK(c == 0 || q.probability() > l.containment()[c - 1].probability());
        CHECK(std::isfinite(q.radius_m()) && q.radius_m() <= l.radius_m() + 1e-3);
        CHECK(q.lo_state() == fp::BOUND_FORMED ? q.radius_lo_m() <= q.radius_m()
                                               : std::isnan(q.radius_lo_m()));
        CHECK(q.hi_state() == fp::BOUND_FORMED ? q.radius_hi_m() >= q.radius_m()
                                               : std::isnan(q.radius_hi_m()));
        hi_formed += q.hi_state() == fp::BOUND_FORMED;
        hi_missing += q.hi_state() == fp::BOUND_TOO_FEW_SAMPLES;
      }
      break;
    case fp::LEVEL_PASSED: /* figures NaN, probability 0, no radii */
      CHECK(std::isfinite(l.passed_time_s()) && std::isnan(l.east_m()));
      CHECK(l.containment().empty());
      CHECK(l.reach_probability() == 0.0);
      break;
    case fp::LEVEL_NOT_REACHED:
      CHECK(std::isnan(l.radius_m()) && std::isnan(l.safe_time_s()));
      CHECK(std::isnan(l.passed_time_s()) && l.reach_probability() == 0.0);
      CHECK(l.containment().empty());
      break;
    default:
      std::fprintf(stderr, "FAIL %s: level %zu state %u\n", p.body().c_str(), j,
                   (unsigned)l.state());
      failures++;
    }
  }
  CHECK(reached > 0);
  /* at the test's sample count the 0.5 upper bound exists and the 0.9973
   * one cannot (2,000 effective samples needed) */
  CHECK(hi_formed > 0 && hi_missing > 0);
  CHECK(p.containment_confidence() == 0.95);
  double w = 0.0;
  for (const fp::Crossing &c : p.crossings()) {
    CHECK(c.weight() >= 0.0 && c.time_out_s() >= c.time_in_s());
    w += c.weight();
  }
  CHECK(p.crossings().size() <= samples && w <= 1.0 + 1e-9);
}

/* The point (east_m, north_m) of the pipeline's local frame (ENU, the
 * tangent plane of the WGS-84 ellipsoid at its origin) that lies h_m above
 * the origin's ellipsoidal height, as geodetic latitude, longitude and
 * height: the up coordinate is corrected until the height is h_m (the
 * surface drops by some metres a few km out).  ECEF to geodetic by
 * Bowring's iteration (micrometres after 5 rounds at these heights). */
static void enu_to_geodetic(const fp::FlightPipeline &p, double east_m, double north_m,
                            double h_m, double *lat_deg, double *lon_deg, double *alt_m)
{
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
  const double deg = M_PI / 180.0;
  double phi = p.origin_latitude_deg() * deg, lam = p.origin_longitude_deg() * deg;
  double h0 = p.origin_altitude_m();
  double sp = std::sin(phi), cp = std::cos(phi), sl = std::sin(lam), cl = std::cos(lam);
  double N0 = a / std::sqrt(1.0 - e2 * sp * sp);
  double x0 = (N0 + h0) * cp * cl, y0 = (N0 + h0) * cp * sl, z0 = (N0 * (1.0 - e2) + h0) * sp;
  double up = h_m, lat = 0.0, lon = 0.0, h = 0.0;
  for (int round = 0; round < 4; round++) {
    double x = x0 - sl * east_m - sp * cl * north_m + cp * cl * up;
    double y = y0 + cl * east_m - sp * sl * north_m + cp * sl * up;
    double z = z0 + cp * north_m + sp * up;
    double r = std::hypot(x, y);
    lat = std::atan2(z, r * (1.0 - e2));
    for (int it = 0; it < 5; it++) {
      double s = std::sin(lat), n = a / std::sqrt(1.0 - e2 * s * s);
      h = r / std::cos(lat) - n;
      lat = std::atan2(z, r * (1.0 - e2 * n / (n + h)));
    }
    lon = std::atan2(y, x);
    up += h_m - (h - h0);
  }
  *lat_deg = lat / deg;
  *lon_deg = lon / deg;
  *alt_m = h;
}

/* The sockets of this process (all Fast DDS's) that are bound to an
 * address other than 127.0.0.1, from /proc: -1 when /proc cannot be read.
 * A socket bound to 127.0.0.1 sends and receives on loopback only (Linux
 * refuses a loopback source on any other interface). */
static int sockets_off_loopback(int *n_sockets)
{
  std::set<std::string> mine;
  char link[64], target[64];
  for (int fd = 0; fd < 1024; fd++) {
    std::snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    ssize_t n = readlink(link, target, sizeof target - 1);
    if (n > 0) {
      target[n] = '\0';
      unsigned long inode;
      if (std::sscanf(target, "socket:[%lu]", &inode) == 1)
        mine.insert(std::to_string(inode));
    }
  }
  int off = 0, seen = 0;
  for (const char *table : { "/proc/self/net/udp", "/proc/self/net/udp6", "/proc/self/net/tcp",
                             "/proc/self/net/tcp6" }) {
    FILE *f = std::fopen(table, "r");
    if (!f)
      return -1;
    char line[512], local[80], inode[32];
    bool header = true;
    while (std::fgets(line, sizeof line, f)) {
      if (header) {
        header = false;
        continue;
      }
      /* sl local rem st tx:rx tr:when retrnsmt uid timeout inode */
      if (std::sscanf(line, "%*s %79s %*s %*s %*s %*s %*s %*s %*s %31s", local, inode) != 2 ||
          !mine.count(inode))
        continue;
      seen++;
      if (std::strncmp(local, "0100007F:", 9) != 0) {
        std::fprintf(stderr, "FAIL: a socket of Fast DDS bound to %s (%s)\n", local, table);
        off++;
      }
    }
    std::fclose(f);
  }
  *n_sockets = seen;
  return off;
}

int main(int argc, char **argv)
{
  if (argc != 4 || std::sscanf(argv[2], "sim:%lf:%lf", &clock_origin, &clock_scale) != 2) {
    std::fprintf(stderr, "usage: fastdds_client DOMAIN sim:ORIGIN:SCALE SAMPLES\n");
    return 2;
  }
  int domain = std::atoi(argv[1]);
  unsigned long samples = std::strtoul(argv[3], nullptr, 10);

  /* Loopback only: UDPv4 on 127.0.0.1 (no shared memory, no other
   * interface), discovery by unicast to 127.0.0.1 (Fast DDS probes the
   * well-known ports of the first participant indices, where the Cyclone
   * processes' automatic ones start), no multicast locator at all. */
  DomainParticipantQos pq;
  pq.name("fastdds_client");
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pq.transport().user_transports.push_back(udp);
  Locator_t lo;
  IPLocator::setIPv4(lo, 127, 0, 0, 1);
  pq.wire_protocol().builtin.initialPeersList.push_back(lo);
  pq.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(lo);
  pq.wire_protocol().default_unicast_locator_list.push_back(lo);
  pq.wire_protocol().builtin.metatrafficMulticastLocatorList.clear();
  pq.wire_protocol().default_multicast_locator_list.clear();
  pq.wire_protocol().builtin.avoid_builtin_multicast = true;
  /* a participant index clear of the three processes' (auto from 0) */
  pq.wire_protocol().participant_id = 8;
  DomainParticipant *pp = DomainParticipantFactory::get_instance()->create_participant(
      (DomainId_t)domain, pq);
  if (!pp) {
    std::fprintf(stderr, "FAIL: cannot create a Fast DDS participant on domain %d\n", domain);
    return 1;
  }

  TypeSupport t_pipe(new fp::FlightPipelinePubSubType()), t_stat(new fp::NodeStatusPubSubType()),
      t_adv(new fp::SafetyAdvisoryPubSubType()), t_route(new fp::SearchRoutePubSubType()),
      t_dep(new fp::DeploymentEventPubSubType()), t_track(new fp::BodyTrackPubSubType()),
      t_heli(new fp::HelicopterStatePubSubType());
  for (TypeSupport *ts : { &t_pipe, &t_stat, &t_adv, &t_route, &t_dep, &t_track, &t_heli })
    CHECK(ts->register_type(pp) == ReturnCode_t::RETCODE_OK);
  /* the wire type names the Cyclone processes use */
  CHECK(t_pipe.get_type_name() == "fp::FlightPipeline");
  CHECK(t_adv.get_type_name() == "fp::SafetyAdvisory");
  Topic *tp_pipe = pp->create_topic("FlightPipeline", t_pipe.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic *tp_stat = pp->create_topic("NodeStatus", t_stat.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic *tp_adv = pp->create_topic("SafetyAdvisory", t_adv.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic *tp_route = pp->create_topic("SearchRoute", t_route.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic *tp_dep = pp->create_topic("DeploymentEvent", t_dep.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic *tp_track = pp->create_topic("BodyTrack", t_track.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic *tp_heli = pp->create_topic("HelicopterState", t_heli.get_type_name(), TOPIC_QOS_DEFAULT);
  if (!tp_pipe || !tp_stat || !tp_adv || !tp_route || !tp_dep || !tp_track || !tp_heli) {
    std::fprintf(stderr, "FAIL: cannot create the topics\n");
    return 1;
  }

  /* Readers: the owned outputs as docs/topics.md says a foreign reader must
   * ask (reliable, transient-local, exclusive); NodeStatus in every
   * fp.status.* partition. */
  Subscriber *sub = pp->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  SubscriberQos sq;
  sq.partition().push_back("fp.status.*");
  Subscriber *sub_stat = pp->create_subscriber(sq);
  if (!sub || !sub_stat) {
    std::fprintf(stderr, "FAIL: cannot create the subscribers\n");
    return 1;
  }
  DataReaderQos rq;
  rq.reliability().kind = RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.history().kind = KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 1;
  rq.ownership().kind = EXCLUSIVE_OWNERSHIP_QOS;
  DataReaderQos rq_stat = rq;
  rq_stat.ownership().kind = SHARED_OWNERSHIP_QOS;
  DataReader *rd_pipe = sub->create_datareader(tp_pipe, rq);
  DataReader *rd_adv = sub->create_datareader(tp_adv, rq);
  DataReader *rd_route = sub->create_datareader(tp_route, rq);
  DataReader *rd_stat = sub_stat->create_datareader(tp_stat, rq_stat);
  /* what a shared-ownership reader of an owned output gets: no match */
  DataReader *rd_shared = sub->create_datareader(tp_pipe, rq_stat);
  /* Writers: DeploymentEvent is state (transient-local, the predictor asks
   * for it), BodyTrack and HelicopterState streams (volatile). */
  Publisher *pub = pp->create_publisher(PUBLISHER_QOS_DEFAULT);
  DataWriterQos wq;
  wq.reliability().kind = RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  wq.history().kind = KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 1;
  DataWriterQos wq_stream = wq;
  wq_stream.durability().kind = VOLATILE_DURABILITY_QOS;
  wq_stream.history().depth = 8;
  DataWriter *wr_dep = pub ? pub->create_datawriter(tp_dep, wq) : nullptr;
  DataWriter *wr_track = pub ? pub->create_datawriter(tp_track, wq_stream) : nullptr;
  DataWriter *wr_heli = pub ? pub->create_datawriter(tp_heli, wq_stream) : nullptr;
  if (!rd_pipe || !rd_adv || !rd_route || !rd_stat || !rd_shared || !wr_dep || !wr_track || !wr_heli) {
    std::fprintf(stderr, "FAIL: cannot create the readers and writers\n");
    return 1;
  }

  /* 1. NodeStatus of the three processes and the plan pipelines of the
   * three bodies. */
  std::map<std::string, fp::NodeStatus> stat;
  std::map<std::string, fp::FlightPipeline> pipe;
  auto poll = [&]() {
    for (const fp::NodeStatus &s : take_all<fp::NodeStatus>(rd_stat))
      stat[s.node().to_string()] = s;
    for (const fp::FlightPipeline &p : take_all<fp::FlightPipeline>(rd_pipe))
      pipe[p.body().to_string()] = p;
  };
  const char *const roles[3] = { "predictor", "safety_monitor", "route_planner" };
  double t0 = mono_s();
  while (mono_s() - t0 < 40.0 && (stat.size() < 3 || pipe.size() < 3)) {
    poll();
    sleep_ms(50);
  }
  std::fprintf(stderr, "fastdds: %zu NodeStatus, %zu FlightPipeline after %.2f s\n", stat.size(),
              pipe.size(), mono_s() - t0);
  char clock_text[64];
  std::snprintf(clock_text, sizeof clock_text, "sim x%g from %.0f", clock_scale, clock_origin);
  for (const char *r : roles) {
    CHECK(stat.count(r) == 1);
    if (!stat.count(r))
      continue;
    const fp::NodeStatus &s = stat[r];
    std::string h = s.health().to_string();
    std::fprintf(stderr, "fastdds: NodeStatus %s: %s, clock '%s', accepted %llu, written %llu\n", r,
                h.c_str(), s.clock().c_str(), (unsigned long long)s.accepted(),
                (unsigned long long)s.written());
    CHECK(h == "ok" || h == "degraded");
    CHECK(s.clock().to_string() == clock_text);
    CHECK(std::isfinite(s.t_utc_s()) && s.t_utc_s() > 0.0);
  }
  CHECK(pipe.size() == 3);
  for (const char *b : bodies) {
    CHECK(pipe.count(b) == 1);
    if (pipe.count(b))
      check_pipeline(pipe[b], samples);
  }
  int n_sockets = 0, off = sockets_off_loopback(&n_sockets);
  std::fprintf(stderr, "fastdds: %d sockets, %d not bound to 127.0.0.1\n", n_sockets, off);
  CHECK(off == 0 && n_sockets > 0);
  SubscriptionMatchedStatus m_excl, m_shared;
  RequestedIncompatibleQosStatus inc;
  CHECK(rd_pipe->get_subscription_matched_status(m_excl) == ReturnCode_t::RETCODE_OK);
  CHECK(rd_shared->get_subscription_matched_status(m_shared) == ReturnCode_t::RETCODE_OK);
  CHECK(rd_shared->get_requested_incompatible_qos_status(inc) == ReturnCode_t::RETCODE_OK);
  std::fprintf(stderr, "fastdds: FlightPipeline writers matched: exclusive reader %d, shared "
               "reader %d (incompatible QoS %d, policy %u)\n", m_excl.current_count,
               m_shared.current_count, inc.total_count, (unsigned)inc.last_policy_id);
  CHECK(m_excl.current_count >= 1 && m_shared.total_count == 0 && inc.total_count >= 1);
  CHECK(inc.last_policy_id == OWNERSHIP_QOS_POLICY_ID);
  if (failures)
    return 1;

  /* 2. A deployment event from here anchors every pipeline.  Every stamp
   * lies in the clock's past (the processes reject future ones). */
  double now = sim_now() - 400.0;
  uint64_t accepted0 = stat["predictor"].accepted();
  fp::DeploymentEvent e;
  e.mission("change5"); // the built-in mission's key (another mission's is refused)
  e.seq(7);
  e.t_utc_s(now);
  e.latitude_deg(42.031);
  e.longitude_deg(111.361);
  e.altitude_m(11050.0);
  e.speed_mps(124.0);
  e.flight_path_deg(-79.5);
  e.azimuth_deg(71.0);
  CHECK(wr_dep->write(&e));
  auto all_anchored = [&]() {
    for (const char *b : bodies)
      if (!pipe.count(b) || pipe[b].deployment_seq() != e.seq())
        return false;
    return true;
  };
  t0 = mono_s();
  while (mono_s() - t0 < 30.0 && !all_anchored()) {
    poll();
    sleep_ms(50);
  }
  CHECK(all_anchored());
  for (const char *b : bodies) {
    const fp::FlightPipeline &p = pipe[b];
    CHECK_NEAR(p.t_origin_utc_s(), e.t_utc_s(), 1e-6, "our deployment's time");
    check_pipeline(p, samples);
  }

  /* 3. A capsule track 250 s after it, 3.5 km above the site: the capsule's
   * pipeline names it. */
  fp::BodyTrack tr;
  tr.body("capsule");
  tr.seq(11);
  tr.t_utc_s(now + 250.0);
  tr.latitude_deg(42.035);
  tr.longitude_deg(111.50);
  tr.altitude_m(1260.0 + 3500.0);
  tr.vel_east_mps(20.0);
  tr.vel_north_mps(0.5);
  tr.vel_up_mps(-14.0);
  tr.pos_sigma_m(50.0);
  tr.vel_sigma_mps(0.5);
  tr.source("fastdds");
  CHECK(wr_track->write(&tr));
  t0 = mono_s();
  while (mono_s() - t0 < 30.0 && pipe["capsule"].track_seq() != tr.seq()) {
    poll();
    sleep_ms(50);
  }
  const fp::FlightPipeline cap = pipe["capsule"];
  CHECK(cap.track_seq() == tr.seq());
  CHECK_NEAR(cap.track_t_utc_s(), tr.t_utc_s(), 1e-6, "our track's time");
  check_pipeline(cap, samples);
  /* the deployment and the track counted as accepted */
  t0 = mono_s();
  while (mono_s() - t0 < 10.0 && stat["predictor"].accepted() < accepted0 + 2) {
    poll();
    sleep_ms(50);
  }
  std::fprintf(stderr, "fastdds: predictor accepted %llu -> %llu\n", (unsigned long long)accepted0,
              (unsigned long long)stat["predictor"].accepted());
  CHECK(stat["predictor"].accepted() >= accepted0 + 2);

  /* 4. A helicopter 500 m above the capsule's expected point at that
   * height: the safety monitor answers this very state, and the verdict on
   * the capsule follows from the pipeline received here (inside its
   * radius: at risk well before the safe time, safe by time well after). */
  const fp::PipelineLevel *l500 = nullptr;
  for (const fp::PipelineLevel &l : cap.levels())
    if (l.h_agl_m() == 500.0)
      l500 = &l;
  CHECK(l500 && l500->state() == fp::LEVEL_REACHED);
  if (failures)
    return 1;
  fp::HelicopterState hs;
  hs.helicopter_id("fastdds-heli");
  hs.seq(1);
  hs.t_utc_s(sim_now() - 1.0);
  double lat, lon, alt;
  enu_to_geodetic(cap, l500->east_m(), l500->north_m(), 500.0, &lat, &lon, &alt);
  std::fprintf(stderr, "fastdds: fastdds-heli at (%.0f, %.0f) m, %.6f %.6f deg, %.2f m\n",
               l500->east_m(), l500->north_m(), lat, lon, alt);
  hs.latitude_deg(lat);
  hs.longitude_deg(lon);
  hs.altitude_m(alt);
  CHECK(wr_heli->write(&hs));
  double t_rel = hs.t_utc_s() - cap.t_origin_utc_s();
  /* The newest advisory answering it, 1.5 s after the first: the monitor
   * answers again on every pipeline (re)publication, so the last one is
   * from the pipeline received here even if the first was not. */
  fp::SafetyAdvisory adv;
  bool got = false;
  double t_got = 0.0;
  t0 = mono_s();
  while (mono_s() - t0 < 30.0 && !(got && mono_s() - t_got > 1.5)) {
    for (const fp::SafetyAdvisory &a : take_all<fp::SafetyAdvisory>(rd_adv))
      if (a.helicopter_id().to_string() == "fastdds-heli" && a.t_utc_s() == hs.t_utc_s()) {
        adv = a;
        if (!got)
          t_got = mono_s();
        got = true;
      }
    sleep_ms(20);
  }
  CHECK(got);
  if (got) {
    std::fprintf(stderr, "fastdds: advisory for fastdds-heli at %.1f s after deployment (capsule safe "
                "at 500 m after %.1f s, radius %.0f m): overall %u, %zu bodies\n", t_rel,
                l500->safe_time_s(), l500->radius_m(), (unsigned)adv.overall(),
                adv.bodies().size());
    CHECK_NEAR(adv.h_agl_m(), 500.0, 0.01, "placed 500 m above the site's ellipsoidal height");
    CHECK(adv.bodies().size() == 3);
    CHECK(adv.overall() <= fp::NO_DATA);
    /* the default mission's definition: the envelope, as the paper */
    CHECK(adv.definition() == fp::DEF_ENVELOPE && std::isnan(adv.definition_probability()));
    std::set<std::string> names;
    for (const fp::BodyAdvice &b : adv.bodies()) {
      names.insert(b.body().to_string());
      CHECK(b.verdict() <= fp::NO_DATA);
      if (b.body().to_string() != "capsule")
        continue;
      std::fprintf(stderr, "fastdds: capsule advice: verdict %u, distance %.1f m, radius %.1f m, "
                   "%s\n", (unsigned)b.verdict(), b.distance_m(), b.radius_m(), b.reason().c_str());
      /* placed at the level's expected point, at the level's height */
      CHECK(b.distance_m() < 0.01);
      CHECK_NEAR(b.radius_m(), l500->radius_m(), 0.01, "the 500 m level itself");
      if (t_rel < l500->safe_time_s() - 5.0) {
        CHECK(b.verdict() == fp::AT_RISK && std::isfinite(b.escape_heading_deg()));
        CHECK(adv.overall() == fp::AT_RISK);
      } else if (t_rel > l500->safe_time_s() + 5.0) {
        CHECK(b.verdict() == fp::SAFE_BY_TIME);
      }
    }
    CHECK(names == std::set<std::string>(bodies, bodies + 3));
  }

  /* 5. The route planner answers a helicopter state from here too (the
   * newest answer, as above). */
  fp::HelicopterState far = hs;
  far.helicopter_id("fastdds-far");
  far.t_utc_s(sim_now() - 1.0);
  enu_to_geodetic(cap, -40000.0, 0.0, 2000.0, &lat, &lon, &alt);
  far.latitude_deg(lat);
  far.longitude_deg(lon);
  far.altitude_m(alt);
  CHECK(wr_heli->write(&far));
  fp::SearchRoute route;
  got = false;
  t0 = mono_s();
  while (mono_s() - t0 < 30.0 && !(got && mono_s() - t_got > 1.5)) {
    for (const fp::SearchRoute &r : take_all<fp::SearchRoute>(rd_route))
      if (r.helicopter_id().to_string() == "fastdds-far" && r.t_utc_s() == far.t_utc_s()) {
        route = r;
        if (!got)
          t_got = mono_s();
        got = true;
      }
    sleep_ms(20);
  }
  CHECK(got);
  if (got) {
    std::fprintf(stderr, "fastdds: route for fastdds-far: status %u, %s\n", (unsigned)route.status(),
                route.status_text().c_str());
    CHECK(route.status() == fp::ROUTE_OK || route.status() == fp::ROUTE_NONE);
    CHECK(route.from_helicopter());
    CHECK(route.definition() == fp::DEF_ENVELOPE);
    CHECK_NEAR(route.t_origin_utc_s(), e.t_utc_s(), 1e-6, "our deployment anchors it");
    CHECK_NEAR(route.speed_mps(), 260.0 / 3.6, 1e-9, "the mission's 260 km/h");
    poll();
    CHECK_NEAR(route.landing_east_m(), pipe["capsule"].expected_landing_east_m(), 1e-6,
               "to the capsule's expected landing");
    CHECK_NEAR(route.landing_north_m(), pipe["capsule"].expected_landing_north_m(), 1e-6,
               "to the capsule's expected landing");
    if (route.status() == fp::ROUTE_OK)
      CHECK(route.route().valid());
  }

  pp->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(pp);
  std::fprintf(stderr, "fastdds: %d failed checks\n", failures);
  return failures ? 1 : 0;
}
