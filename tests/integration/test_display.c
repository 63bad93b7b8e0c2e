/* situation_display on a private loopback domain: its HTTP paths (404 for
 * anything else, a port in use is exit 1), a bad pipeline shown as NO DATA,
 * a stalled browser that delays no other client, and the page in headless
 * Chromium among the real processes (integration/display_browser.py). */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <json-c/json.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fp/node.h"
#include "itest.h"

static char www[] = DISPLAY_WWW;

/* Start the display on the test's domain and any free loopback port; its
 * port (read from the URL it prints), or -1. */
static pid_t display(int *port, char *const extra[])
{
  static char out[512];
  snprintf(out, sizeof out, "%s/display.out", itest_tmpdir());
  static char d0[] = DISPLAY_EXE, d1[] = "--domain", d3[] = "--http", d4[] = "127.0.0.1:0",
              d5[] = "--www", d7[] = "--clock";
  char *argv[24] = { d0, d1, itest_domain_arg(), d3, d4, d5, www, d7, itest_clock_arg() };
  int n = 9;
  for (int i = 0; extra && extra[i] && n < 22; i++)
    argv[n++] = extra[i];
  argv[n] = NULL;
  pid_t pid = itest_spawn(argv, out);
  *port = -1;
  for (int i = 0; i < 200 && *port < 0; i++) {
    FILE *f = fopen(out, "r");
    char line[256];
    while (f && fgets(line, sizeof line, f)) {
      char *u = strstr(line, "http://127.0.0.1:");
      if (u)
        *port = atoi(u + strlen("http://127.0.0.1:"));
    }
    if (f)
      fclose(f);
    if (*port < 0)
      dds_sleepfor(DDS_MSECS(50));
  }
  return pid;
}

static int connect_to(int port)
{
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  struct sockaddr_in sa = { .sin_family = AF_INET, .sin_port = htons((uint16_t)port) };
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd >= 0 && connect(fd, (struct sockaddr *)&sa, sizeof sa) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

/* One HTTP/1.0 request; the status code (-1: no answer), the body in body. */
static int request(int port, const char *method, const char *path, char *body, size_t len)
{
  int fd = connect_to(port);
  if (fd < 0)
    return -1;
  char req[512];
  int n = snprintf(req, sizeof req, "%s %s HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n", method, path);
  if (write(fd, req, (size_t)n) != n) {
    close(fd);
    return -1;
  }
  static char buf[4 << 20];
  size_t got = 0;
  ssize_t r;
  while (got < sizeof buf - 1 && (r = read(fd, buf + got, sizeof buf - 1 - got)) > 0)
    got += (size_t)r;
  close(fd);
  buf[got] = '\0';
  int code = -1;
  if (sscanf(buf, "HTTP/1.%*d %d", &code) != 1)
    return -1;
  char *b = strstr(buf, "\r\n\r\n");
  if (body && len) {
    snprintf(body, len, "%s", b ? b + 4 : "");
  }
  return code;
}

/* The display with no extra options on this test's domain (loopback), its
 * HTTP port in *port, and the test's participant on that domain in *pp. */
static pid_t display_up(int *port, dds_entity_t *pp)
{
  itest_loopback();
  int domain = itest_domain();
  CHECK(domain >= 0);
  pid_t d = display(port, NULL);
  CHECK(*port > 0);
  *pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  return d;
}

/* The participant deleted; the display stopped by SIGTERM exits 0. */
static void display_down(pid_t d, dds_entity_t pp)
{
  dds_delete(pp);
  int ds = itest_stop(d, SIGTERM);
  CHECK(WIFEXITED(ds) && WEXITSTATUS(ds) == 0);
}

/* /state.json parsed (the caller puts it), or NULL. */
static json_object *state(int port)
{
  static char body[4 << 20];
  if (request(port, "GET", "/state.json", body, sizeof body) != 200)
    return NULL;
  return json_tokener_parse(body);
}

static json_object *get(json_object *o, const char *key)
{
  json_object *v = NULL;
  return o && json_object_object_get_ex(o, key, &v) ? v : NULL;
}

static json_object *find(json_object *arr, const char *key, const char *value)
{
  for (size_t i = 0; arr && i < json_object_array_length(arr); i++) {
    json_object *e = json_object_array_get_idx(arr, i);
    json_object *k = get(e, key);
    if (k && strcmp(json_object_get_string(k), value) == 0)
      return e;
  }
  return NULL;
}

TEST_CASE(http_paths_and_port_in_use)
{
  itest_loopback();
  CHECK(itest_domain() >= 0);
  int port;
  pid_t d = display(&port, NULL);
  CHECK(port > 0);
  static char body[1 << 20];
  CHECK(request(port, "GET", "/", body, sizeof body) == 200);
  CHECK(strstr(body, "<canvas id=\"map\"") != NULL);
  CHECK(request(port, "GET", "/index.html", NULL, 0) == 200);
  CHECK(request(port, "GET", "/app.js", body, sizeof body) == 200);
  CHECK(strstr(body, "EventSource") != NULL);
  CHECK(request(port, "GET", "/style.css", NULL, 0) == 200);
  json_object *s = NULL;
  for (int i = 0; i < 40 && !s; i++) {
    s = state(port);
    if (!s)
      dds_sleepfor(DDS_MSECS(100));
  }
  CHECK(s != NULL);
  CHECK(s && strcmp(json_object_get_string(get(s, "schema")), "fp.situation/1") == 0);
  /* nothing on the domain: every body NO DATA, the banner's reasons set */
  CHECK(json_object_get_boolean(get(s, "no_data")));
  json_object *cap = find(get(s, "bodies"), "name", "capsule");
  CHECK(cap && strcmp(json_object_get_string(get(cap, "state")), "no_data") == 0);
  json_object_put(s);
  const char *other[] = { "/nope", "/state.json/x", "/../etc/passwd", "/index.htm", "/events/",
                          "/www/app.js" };
  for (size_t i = 0; i < sizeof other / sizeof other[0]; i++) {
    int code = request(port, "GET", other[i], NULL, 0);
    printf("GET %s: %d\n", other[i], code);
    CHECK(code == 404);
  }
  CHECK(request(port, "POST", "/state.json", NULL, 0) == 405);

  /* the same port again: a clear message and exit 1 */
  char cmd[1024];
  snprintf(cmd, sizeof cmd, "%s --domain %s --www %s --http 127.0.0.1:%d 2>&1", DISPLAY_EXE,
           itest_domain_arg(), www, port);
  FILE *p = popen(cmd, "r");
  char msg[1024] = "";
  size_t n = p ? fread(msg, 1, sizeof msg - 1, p) : 0;
  msg[n] = '\0';
  int st = p ? pclose(p) : -1;
  printf("second display: %s", msg);
  CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1);
  CHECK(strstr(msg, "in use") != NULL);
  /* a bad --http: exit 2 */
  snprintf(cmd, sizeof cmd, "%s --http 127.0.0.1 >/dev/null 2>&1", DISPLAY_EXE);
  st = system(cmd);
  CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 2);
  int ds = itest_stop(d, SIGTERM);
  CHECK(WIFEXITED(ds) && WEXITSTATUS(ds) == 0);
}

/* A pipeline of body with n levels every 100 m, radius r_m at the top;
 * bad: one REACHED level with a NaN radius. */
static void pipeline(fp_FlightPipeline *p, fp_PipelineLevel *lv, const char *body, uint64_t seq,
                     uint32_t n, double r_m, bool bad)
{
  memset(p, 0, sizeof *p);
  snprintf(p->body, sizeof p->body, "%s", body);
  p->seq = seq;
  p->status = fp_PIPELINE_OK;
  double now = itest_clock_now();
  p->t_origin_utc_s = now - 100.0;
  p->valid_from_utc_s = now - 1.0;
  p->computed_utc_s = now;
  p->origin_latitude_deg = 41.7;
  p->origin_longitude_deg = 111.4;
  p->origin_altitude_m = 1100.0;
  p->expected_landing_time_s = 900.0;
  p->latest_landing_time_s = 950.0;
  p->expected_landing_east_m = 1000.0;
  p->expected_landing_north_m = -500.0;
  snprintf(p->sampler, sizeof p->sampler, "test");
  for (uint32_t k = 0; k < n; k++) {
    double h = 100.0 * k;
    lv[k] = (fp_PipelineLevel){ h, fp_LEVEL_REACHED, NAN, r_m * (0.3 + 0.7 * h / (100.0 * n)),
                                900.0 - 0.05 * h, 850.0 - 0.05 * h, 870.0 - 0.05 * h,
                                1000.0 + 0.2 * h, -500.0 + 0.1 * h, NAN, NAN, NAN, NAN, 1.0,
                                { 0, 0, NULL, false } };
  }
  if (bad)
    lv[n / 2].radius_m = NAN;
  p->levels._buffer = lv;
  p->levels._length = p->levels._maximum = n;
  p->crossing_h_agl_m = 2000.0;
  p->crossing_band_m = 100.0;
}

static const char *body_state(json_object *s, const char *name)
{
  json_object *b = find(get(s, "bodies"), "name", name);
  return b ? json_object_get_string(get(b, "state")) : "";
}

TEST_CASE(bad_pipeline_shows_no_data)
{
  int port;
  dds_entity_t pp;
  pid_t d = display_up(&port, &pp);
  dds_entity_t wr = fpn_writer(pp, FPN_T_PIPELINE, 0, 0);
  CHECK(pp > 0 && wr > 0);
  static fp_FlightPipeline p;
  static fp_PipelineLevel lv[120];
  pipeline(&p, lv, "capsule", 1, 100, 3000.0, false);
  CHECK(dds_write(wr, &p) == 0);
  pipeline(&p, lv, "cover", 1, 100, 2000.0, true);
  CHECK(dds_write(wr, &p) == 0);
  bool seen = false;
  json_object *s = NULL;
  for (int i = 0; i < 100 && !seen; i++) {
    json_object_put(s);
    s = state(port);
    json_object *c = find(get(s, "bodies"), "name", "cover");
    const char *r = c && get(c, "reason") ? json_object_get_string(get(c, "reason")) : "";
    seen = strcmp(body_state(s, "cover"), "no_data") == 0 && strstr(r, "rejected") &&
           strcmp(body_state(s, "capsule"), "ok") == 0;
    if (!seen)
      dds_sleepfor(DDS_MSECS(100));
  }
  CHECK(seen);
  json_object *cover = find(get(s, "bodies"), "name", "cover");
  const char *why = cover ? json_object_get_string(get(cover, "reason")) : "";
  printf("cover: %s\n", why);
  CHECK(strstr(why, "rejected") && strstr(why, "radius"));
  CHECK(get(cover, "levels") == NULL || json_object_get_type(get(cover, "levels")) == json_type_null);
  json_object_put(s);
  /* the live exports say the same: the capsule's 100 circles, the cover
   * and the drogue no data with their reasons (docs/exports.md) */
  static char doc[4 << 20];
  bool exported = false;
  size_t polygons = 0;
  for (int i = 0; i < 100 && !exported; i++) {
    json_object *g = request(port, "GET", "/export/pipelines.geojson", doc, sizeof doc) == 200
                         ? json_tokener_parse(doc) : NULL;
    json_object *feats = g ? get(g, "features") : NULL;
    polygons = 0;
    bool cover_no_data = false, drogue_no_data = false;
    for (size_t f = 0; feats && f < json_object_array_length(feats); f++) {
      json_object *ft = json_object_array_get_idx(feats, f), *pr = get(ft, "properties");
      const char *body = json_object_get_string(get(pr, "body"));
      json_object *geom = get(ft, "geometry");
      if (geom && strcmp(json_object_get_string(get(geom, "type")), "Polygon") == 0)
        polygons += strcmp(body, "capsule") == 0;
      const char *reason = get(pr, "reason") ? json_object_get_string(get(pr, "reason")) : "";
      if (!geom && strcmp(body, "cover") == 0 && strstr(reason, "rejected"))
        cover_no_data = true;
      if (!geom && strcmp(body, "drogue") == 0 && strstr(reason, "no pipeline received"))
        drogue_no_data = true;
    }
    json_object_put(g);
    exported = polygons == 100 && cover_no_data && drogue_no_data;
    if (!exported)
      dds_sleepfor(DDS_MSECS(100));
  }
  printf("live GeoJSON: %zu capsule polygons\n", polygons);
  CHECK(exported);
  CHECK(request(port, "GET", "/export/pipelines.kml", doc, sizeof doc) == 200 &&
        strstr(doc, "<kml") && strstr(doc, "cover</name><description>no data"));
  CHECK(request(port, "GET", "/export/airspace.txt", doc, sizeof doc) == 200 &&
        strstr(doc, "WITHIN AN AREA DEFINED AS") && strstr(doc, "cover: NO DATA"));
  CHECK(request(port, "GET", "/export/other.json", doc, sizeof doc) == 404);
  /* the reject is counted on the display's own NodeStatus */
  bool counted = false;
  for (int i = 0; i < 50 && !counted; i++) {
    s = state(port);
    json_object *me = find(get(s, "nodes"), "node", "situation_display");
    json_object *rej = find(get(me, "rejected"), "reason", "pipeline_invalid");
    counted = rej && json_object_get_int64(get(rej, "count")) >= 1;
    json_object_put(s);
    if (!counted)
      dds_sleepfor(DDS_MSECS(100));
  }
  CHECK(counted);
  /* a good sample of the body again: drawn again */
  pipeline(&p, lv, "cover", 2, 100, 2000.0, false);
  CHECK(dds_write(wr, &p) == 0);
  seen = false;
  for (int i = 0; i < 50 && !seen; i++) {
    s = state(port);
    seen = s && strcmp(body_state(s, "cover"), "ok") == 0;
    json_object_put(s);
    if (!seen)
      dds_sleepfor(DDS_MSECS(100));
  }
  CHECK(seen);
  display_down(d, pp);
}

static json_object *heli_of(json_object *s, const char *id)
{
  return find(get(s, "helicopters"), "id", id);
}

/* Poll /state.json until helicopter id's verdict is v and its reason (when
 * want_reason) contains it; the last snapshot (the caller puts it). */
static json_object *wait_heli(int port, const char *id, const char *v, const char *want_reason)
{
  json_object *s = NULL;
  for (int i = 0; i < 100; i++) {
    json_object_put(s);
    s = state(port);
    json_object *h = heli_of(s, id);
    const char *r = h && get(h, "reason") ? json_object_get_string(get(h, "reason")) : "";
    if (h && strcmp(json_object_get_string(get(h, "verdict")), v) == 0 &&
        (!want_reason || strstr(r, want_reason)))
      return s;
    dds_sleepfor(DDS_MSECS(100));
  }
  return s;
}

TEST_CASE(bad_advisory_or_state_shows_no_data)
{
  int port;
  dds_entity_t pp;
  pid_t d = display_up(&port, &pp);
  dds_entity_t wr_adv = fpn_writer(pp, FPN_T_ADVISORY, 0, 0);
  dds_entity_t wr_heli = fpn_writer(pp, FPN_T_HELICOPTER, 0, 0);
  /* a pipeline writer: a predictor alive (verdicts are shown only then) */
  dds_entity_t wr_pipe = fpn_writer(pp, FPN_T_PIPELINE, 0, 0);
  CHECK(pp > 0 && wr_adv > 0 && wr_heli > 0 && wr_pipe > 0);
  /* HelicopterState is volatile: written until the display has one (discovery) */
  fp_HelicopterState h = { "probe", 0, 0, 41.7, 111.3, 3100.0, 0, 0, 0 };
  bool heard = false;
  for (int i = 0; i < 50 && !heard; i++) {
    h.seq++;
    h.t_utc_s = itest_clock_now();
    CHECK(dds_write(wr_heli, &h) == 0);
    dds_sleepfor(DDS_MSECS(100));
    json_object *s0 = state(port);
    heard = heli_of(s0, "probe") && get(heli_of(s0, "probe"), "position");
    json_object_put(s0);
  }
  CHECK(heard);
  fp_BodyAdvice ba = { "capsule", fp_SAFE_BY_DISTANCE, "outside", 0.0, 9000.0, 3000.0, 6000.0,
                       NAN };
  fp_SafetyAdvisory a = { "probe", 1, itest_clock_now(), 2000.0, fp_SAFE_BY_DISTANCE, NAN,
                          fp_DEF_ENVELOPE, NAN, { 1, 1, &ba, false } };
  CHECK(dds_write(wr_adv, &a) == 0);
  json_object *s = wait_heli(port, "probe", "SAFE_BY_DISTANCE", NULL);
  json_object *hj = heli_of(s, "probe");
  CHECK(hj && strcmp(json_object_get_string(get(hj, "verdict")), "SAFE_BY_DISTANCE") == 0);
  CHECK(get(hj, "position") != NULL);
  json_object_put(s);
  /* AT_RISK with no escape heading to fly: not usable, so NO DATA */
  ba.verdict = fp_AT_RISK;
  a.overall = fp_AT_RISK;
  a.seq = 2;
  a.t_utc_s = itest_clock_now();
  CHECK(dds_write(wr_adv, &a) == 0);
  s = wait_heli(port, "probe", "NO_DATA", "advisory rejected");
  hj = heli_of(s, "probe");
  printf("probe: %s\n", hj && get(hj, "reason") ? json_object_get_string(get(hj, "reason")) : "?");
  CHECK(hj && strcmp(json_object_get_string(get(hj, "verdict")), "NO_DATA") == 0);
  CHECK(hj && get(hj, "escape_heading_deg") == NULL);
  json_object_put(s);
  /* a good advisory again, then a state out of range: NO DATA, no position */
  ba.verdict = fp_SAFE_BY_DISTANCE;
  a.overall = fp_SAFE_BY_DISTANCE;
  a.seq = 3;
  a.t_utc_s = itest_clock_now();
  CHECK(dds_write(wr_adv, &a) == 0);
  json_object_put(wait_heli(port, "probe", "SAFE_BY_DISTANCE", NULL));
  h.seq++;
  h.t_utc_s = itest_clock_now();
  h.latitude_deg = 95.0;
  CHECK(dds_write(wr_heli, &h) == 0);
  s = wait_heli(port, "probe", "NO_DATA", "state rejected");
  hj = heli_of(s, "probe");
  CHECK(hj && strcmp(json_object_get_string(get(hj, "verdict")), "NO_DATA") == 0);
  CHECK(hj && get(hj, "position") == NULL);
  json_object_put(s);
  display_down(d, pp);
}

/* Bytes the display has queued, unsent, towards local port client_port
 * (/proc/net/tcp tx_queue of the server side), or -1. */
static long queued_to(int server_port, int client_port)
{
  FILE *f = fopen("/proc/net/tcp", "r");
  char line[512];
  long q = -1;
  while (f && fgets(line, sizeof line, f)) {
    unsigned lp, rp;
    unsigned long tx, rx;
    if (sscanf(line, " %*d: %*x:%x %*x:%x %*x %lx:%lx", &lp, &rp, &tx, &rx) == 4 &&
        (int)lp == server_port && (int)rp == client_port)
      q = (long)tx;
  }
  if (f)
    fclose(f);
  return q;
}

TEST_CASE(stalled_client_does_not_delay_others)
{
  int port;
  dds_entity_t pp;
  pid_t d = display_up(&port, &pp);
  dds_entity_t wr = fpn_writer(pp, FPN_T_PIPELINE, 0, 0);
  CHECK(pp > 0 && wr > 0);
  /* the stalled browser: asks for /events with a tiny receive window and
   * never reads */
  int stalled = socket(AF_INET, SOCK_STREAM, 0);
  int small = 2048;
  CHECK(setsockopt(stalled, SOL_SOCKET, SO_RCVBUF, &small, sizeof small) == 0);
  struct sockaddr_in sa = { .sin_family = AF_INET, .sin_port = htons((uint16_t)port) };
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  CHECK(connect(stalled, (struct sockaddr *)&sa, sizeof sa) == 0);
  const char req[] = "GET /events HTTP/1.0\r\n\r\n";
  CHECK(write(stalled, req, sizeof req - 1) == (ssize_t)(sizeof req - 1));
  struct sockaddr_in me;
  socklen_t ml = sizeof me;
  CHECK(getsockname(stalled, (struct sockaddr *)&me, &ml) == 0);
  /* big snapshots (512 levels a body), a new one every 0.1 s */
  static fp_FlightPipeline p;
  static fp_PipelineLevel lv[512];
  uint64_t seq = 0;
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 4.0) {
    seq++;
    pipeline(&p, lv, "capsule", seq, 512, 3000.0 + (double)seq, false);
    CHECK(dds_write(wr, &p) == 0);
    dds_sleepfor(DDS_MSECS(100));
  }
  long q = queued_to(port, ntohs(me.sin_port));
  printf("FIGURE stalled_client_unsent_bytes %ld\n", q);
  /* another client: reads /events for 3 s while the pipelines change */
  int fd = connect_to(port);
  CHECK(fd >= 0);
  CHECK(write(fd, req, sizeof req - 1) == (ssize_t)(sizeof req - 1));
  CHECK(fcntl(fd, F_SETFL, O_NONBLOCK) == 0);
  static char buf[1 << 16];
  int events = 0, carry = 0;
  double t1 = fp_mono_s(), first = -1, worst_get_s = 0;
  const char *tag = "event: snapshot";
  while (fp_mono_s() - t1 < 3.0) {
    seq++;
    pipeline(&p, lv, "capsule", seq, 512, 3000.0 + (double)seq, false);
    CHECK(dds_write(wr, &p) == 0);
    for (;;) {
      ssize_t r = read(fd, buf + carry, sizeof buf - 1 - (size_t)carry);
      if (r <= 0)
        break;
      size_t len = (size_t)carry + (size_t)r;
      buf[len] = '\0';
      for (char *s = buf; (s = strstr(s, tag)); s += strlen(tag)) {
        events++;
        if (first < 0)
          first = fp_mono_s() - t1;
      }
      /* keep a tail that may hold a split tag */
      carry = len > 32 ? 32 : (int)len;
      memmove(buf, buf + len - (size_t)carry, (size_t)carry);
    }
    double g0 = fp_mono_s();
    CHECK(request(port, "GET", "/app.js", NULL, 0) == 200);
    double g = fp_mono_s() - g0;
    worst_get_s = g > worst_get_s ? g : worst_get_s;
    dds_sleepfor(DDS_MSECS(100));
  }
  printf("FIGURE other_client_snapshots_in_3s %d (first after %.2f s)\n", events, first);
  printf("FIGURE worst_get_s_while_stalled %.3f\n", worst_get_s);
  printf("FIGURE stalled_client_unsent_bytes_after %ld\n", queued_to(port, ntohs(me.sin_port)));
  /* the stalled client is really stalled: its data waits in the
   * display's socket (the kernel cannot push it into the tiny window) */
  CHECK(q > 0);
  /* at most 4 a second (HTTP_MIN_EVENT_S 0.25 s), and they keep coming */
  CHECK(events >= 6 && events <= 14);
  CHECK(worst_get_s < 0.5);
  close(fd);
  close(stalled);
  display_down(d, pp);
}

/* ---- the page in Chromium among the real processes ---- */

static FILE *to_browser, *from_browser;
static pid_t browser_pid = -1;

static bool browser_start(int port)
{
  int in[2], out[2];
  if (pipe(in) != 0 || pipe(out) != 0)
    return false;
  browser_pid = fork();
  if (browser_pid == 0) {
    dup2(in[0], 0);
    dup2(out[1], 1);
    close(in[1]);
    close(out[0]);
    char url[64];
    snprintf(url, sizeof url, "http://127.0.0.1:%d/", port);
    execl("/usr/bin/python3", "python3", DISPLAY_BROWSER_PY, url, itest_tmpdir(), (char *)NULL);
    _exit(127);
  }
  close(in[0]);
  close(out[1]);
  to_browser = fdopen(in[1], "w");
  from_browser = fdopen(out[0], "r");
  return browser_pid > 0 && to_browser && from_browser;
}

/* Send a command, return its answer (parsed; the caller puts it) or NULL
 * (the driver ended: its exit status in *exit_code). */
static json_object *browser(const char *cmd, int *exit_code)
{
  fprintf(to_browser, "%s\n", cmd);
  fflush(to_browser);
  static char line[1 << 20];
  if (!fgets(line, sizeof line, from_browser)) {
    int st;
    waitpid(browser_pid, &st, 0);
    browser_pid = -1;
    *exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return NULL;
  }
  return json_tokener_parse(line);
}

static const char *label(fp_SafetyVerdict v)
{
  switch (v) {
  case fp_AT_RISK: return "AT RISK";
  case fp_SAFE_BY_DISTANCE: return "SAFE (distance)";
  case fp_SAFE_BY_TIME: return "SAFE (time)";
  default: return "NO DATA";
  }
}

#define MAX_H 8
static struct { char id[33]; fp_SafetyVerdict v; uint64_t seq; } adv[MAX_H];
static int n_adv;

/* One advisory into adv[]: true when its helicopter's verdict changed (or
 * it is the first). */
static bool see_advisory(void *ctx, const void *sample)
{
  (void)ctx;
  const fp_SafetyAdvisory *a = sample;
  int k = 0;
  while (k < n_adv && strcmp(adv[k].id, a->helicopter_id) != 0)
    k++;
  if (k == n_adv && n_adv < MAX_H)
    snprintf(adv[n_adv++].id, 33, "%s", a->helicopter_id);
  if (k == n_adv)
    return false;
  bool changed = adv[k].v != a->overall || adv[k].seq == 0;
  adv[k].v = a->overall;
  adv[k].seq = a->seq;
  return changed;
}

/* The latest advisory per helicopter on the bus; true when any changed. */
static bool take_advisories(dds_entity_t rd)
{
  bool any = false;
  (void)fpn_take_each(rd, see_advisory, NULL, &any);
  return any;
}

/* The "expect" command for what the bus says now. */
static void expect_cmd(char *buf, size_t len, const char *bodies, const char *extra)
{
  size_t n = (size_t)snprintf(buf, len, "{\"cmd\":\"expect\",\"timeout\":30,\"bodies\":{%s},"
                              "\"helis\":{", bodies);
  for (int k = 0; k < n_adv && n < len; k++)
    n += (size_t)snprintf(buf + n, len - n, "%s\"%s\":\"%s\"", k ? "," : "", adv[k].id,
                          label(adv[k].v));
  snprintf(buf + n, len - n, "}%s}", extra);
}

static bool expect(const char *cmd, json_object **view)
{
  int code = 0;
  json_object *r = browser(cmd, &code);
  if (!r && code == 77)
    harness_skip("the browser driver skipped (chromium or python3-websocket missing)");
  bool ok = r && json_object_get_boolean(get(r, "ok"));
  if (!ok)
    printf("page does not show %s\n  it shows %s\n", cmd,
           r ? json_object_to_json_string(get(r, "view")) : "(no answer)");
  else
    printf("page shows it after %.2f s\n", json_object_get_double(get(r, "waited_s")));
  if (view)
    *view = r;
  else
    json_object_put(r);
  return ok;
}

static void screenshot(const char *name)
{
  char cmd[1200], path[1024];
  snprintf(path, sizeof path, "%s/%s", DISPLAY_TEST_OUT, name);
  snprintf(cmd, sizeof cmd, "{\"cmd\":\"screenshot\",\"path\":\"%s\"}", path);
  int code;
  json_object *r = browser(cmd, &code);
  CHECK(r && json_object_get_boolean(get(r, "ok")));
  json_object_put(r);
  FILE *f = fopen(path, "rb");
  unsigned char sig[8] = { 0 };
  CHECK(f && fread(sig, 1, 8, f) == 8 && memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0);
  if (f)
    fclose(f);
  printf("SCREENSHOT %s\n", path);
}

TEST_CASE(browser_shows_the_range)
{
  if (access("/usr/bin/chromium", X_OK) != 0)
    harness_skip("no /usr/bin/chromium (tools/install-deps --test installs it)");
  itest_loopback();
  int domain = itest_domain();
  CHECK(domain >= 0);
  char *dom = itest_domain_arg(), *clk = itest_clock_arg();
  static char p0[] = PREDICTOR_EXE, p1[] = "run", p2[] = "--domain", p4[] = "--lease",
              p5[] = "0.5", p6[] = "--samples", p7[] = "100", c0[] = "--clock";
  char *pargv[] = { p0, p1, p2, dom, p4, p5, p6, p7, c0, clk, NULL };
  static char m0[] = SAFETY_EXE, m1[] = "--domain", m3[] = "--max-age", m4[] = "3600";
  char *margv[] = { m0, m1, dom, m3, m4, c0, clk, NULL };
  static char r0[] = ROUTE_EXE;
  char *rargv[] = { r0, m1, dom, m3, m4, c0, clk, NULL };
  static char s0[] = SIM_EXE, s5[] = "--duration", s6[] = "4", s7[] = "--quiet";
  char *sargv[] = { s0, m1, dom, c0, clk, s5, s6, s7, NULL };
  pid_t pred = itest_spawn(pargv, NULL), safe = itest_spawn(margv, NULL);
  pid_t route = itest_spawn(rargv, NULL);
  static char x0[] = "--max-age", x1[] = "3600";
  char *extra[] = { x0, x1, NULL };
  int port;
  pid_t disp = display(&port, extra);
  CHECK(port > 0);
  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  dds_entity_t rd_adv = fpn_reader(pp, FPN_T_ADVISORY, -1);
  dds_entity_t wr_heli = fpn_writer(pp, FPN_T_HELICOPTER, 0, 0);
  dds_entity_t wr_pipe = fpn_writer(pp, FPN_T_PIPELINE, 0, 100); /* stronger than the predictor */
  CHECK(pp > 0 && rd_adv > 0 && wr_heli > 0 && wr_pipe > 0);
  dds_sleepfor(DDS_MSECS(500));
  pid_t sim = itest_spawn(sargv, NULL);
  int st = -1;
  waitpid(sim, &st, 0);
  CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  /* the advisories once they stop changing: none new for 2 s */
  double quiet = fp_mono_s(), t0 = quiet;
  while (fp_mono_s() - quiet < 2.0 && fp_mono_s() - t0 < 60.0) {
    if (take_advisories(rd_adv))
      quiet = fp_mono_s();
    dds_sleepfor(DDS_MSECS(100));
  }
  printf("advisories settled after %.1f s: %d helicopters\n", fp_mono_s() - t0, n_adv);
  CHECK(n_adv >= 3); /* heli-1, heli-2, sar-1 */

  CHECK(browser_start(port));
  static char cmd[4096];
  const char *all_ok = "\"capsule\":\"ok\",\"cover\":\"ok\",\"drogue\":\"ok\"";
  expect_cmd(cmd, sizeof cmd, all_ok, "");
  CHECK(expect(cmd, NULL));
  screenshot("situation_display.png");

  /* new samples: a helicopter of the test's own, far west, then over the
   * capsule's expected landing point low down; the page follows without a
   * reload, with the verdict the safety monitor gives */
  json_object *s = state(port);
  json_object *cap = find(get(s, "bodies"), "name", "capsule");
  json_object *land = get(cap, "expected_landing");
  double lat = json_object_get_double(get(land, "lat")), lon = json_object_get_double(get(land, "lon"));
  double alt = json_object_get_double(get(get(get(s, "mission"), "site"), "alt_m"));
  json_object_put(s);
  fp_HelicopterState h = { "disp-probe", 1, itest_clock_now(), lat, lon - 0.5, alt + 2000.0,
                           0, 0, 0 };
  CHECK(dds_write(wr_heli, &h) == 0);
  for (int i = 0; i < 50 && !take_advisories(rd_adv); i++)
    dds_sleepfor(DDS_MSECS(100));
  expect_cmd(cmd, sizeof cmd, all_ok, "");
  json_object *view = NULL;
  CHECK(expect(cmd, &view));
  /* where the page shows it now */
  const char *pos_before = "";
  json_object *helis = get(get(view, "view"), "helis");
  for (size_t i = 0; helis && i < json_object_array_length(helis); i++) {
    json_object *r = json_object_array_get_idx(helis, i);
    if (strcmp(json_object_get_string(get(r, "key")), "disp-probe") == 0)
      pos_before = json_object_get_string(json_object_array_get_idx(get(r, "cells"), 2));
  }
  char before[128];
  snprintf(before, sizeof before, "%s", pos_before);
  json_object_put(view);
  printf("disp-probe first at %s\n", before);
  CHECK(before[0] != '\0');
  h.seq = 2;
  h.t_utc_s = itest_clock_now();
  h.longitude_deg = lon;
  h.altitude_m = alt + 200.0;
  CHECK(dds_write(wr_heli, &h) == 0);
  for (int i = 0; i < 50 && !take_advisories(rd_adv); i++)
    dds_sleepfor(DDS_MSECS(100));
  char extra_ch[200];
  snprintf(extra_ch, sizeof extra_ch, ",\"changed_from\":{\"disp-probe\":\"%s\"}", before);
  expect_cmd(cmd, sizeof cmd, all_ok, extra_ch);
  CHECK(expect(cmd, NULL));
  screenshot("situation_display_moved.png");

  /* a bad pipeline sample of the cover: the page shows it as NO DATA */
  static fp_FlightPipeline p;
  static fp_PipelineLevel lv[120];
  pipeline(&p, lv, "cover", 1000000, 100, 2000.0, true);
  CHECK(dds_write(wr_pipe, &p) == 0);
  CHECK(expect("{\"cmd\":\"expect\",\"timeout\":20,\"bodies\":{\"cover\":\"NO DATA\","
               "\"capsule\":\"ok\"}}", NULL));
  screenshot("situation_display_bad_cover.png");

  /* the predictor gone (and the test's own pipeline writer, which counts
   * as one): the big NO DATA banner */
  CHECK(dds_delete(wr_pipe) == 0);
  CHECK(WIFSIGNALED(itest_stop(pred, SIGKILL)));
  CHECK(expect("{\"cmd\":\"expect\",\"timeout\":20,\"banner\":true,\"bodies\":{\"capsule\":"
               "\"NO DATA\"},\"helis\":{\"disp-probe\":\"NO DATA\",\"heli-1\":\"NO DATA\"}}",
               NULL));
  screenshot("situation_display_no_predictor.png");
  int code;
  json_object_put(browser("{\"cmd\":\"quit\"}", &code));
  if (browser_pid > 0)
    waitpid(browser_pid, NULL, 0);
  dds_delete(pp);
  int ds = itest_stop(disp, SIGTERM);
  CHECK(WIFEXITED(ds) && WEXITSTATUS(ds) == 0);
  itest_stop(safe, SIGTERM);
  itest_stop(route, SIGTERM);
}
