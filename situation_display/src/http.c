/* The display's HTTP side (see http.h). */
#define _POSIX_C_SOURCE 200809L
#include "http.h"

#include <arpa/inet.h>
#include <errno.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "fp/clock.h"

/* One snapshot, shared by reference among the clients that send it. */
typedef struct snap {
  char *text;
  size_t len;
  uint64_t version;
  int refs;                  /* under the server's mutex */
} snap_t;

#define N_FILES 3
static const struct {
  const char *path, *file, *type;
} files[N_FILES] = {
  { "/index.html", "index.html", "text/html; charset=utf-8" },
  { "/style.css", "style.css", "text/css; charset=utf-8" },
  { "/app.js", "app.js", "text/javascript; charset=utf-8" },
};

struct http_server {
  struct MHD_Daemon *d;
  int fd;
  pthread_mutex_t lock;
  pthread_cond_t changed;    /* a new snapshot, or stopping */
  snap_t *cur;               /* NULL until the first */
  snap_t *doc[HTTP_N_DOCS];  /* the exports, NULL until the first */
  uint64_t version;
  bool stopping;
  struct { char *data; size_t len; } file[N_FILES];
};

static void snap_unref(http_server_t *h, snap_t *s)
{
  if (!s)
    return;
  pthread_mutex_lock(&h->lock);
  bool last = --s->refs == 0;
  pthread_mutex_unlock(&h->lock);
  if (last) {
    free(s->text);
    free(s);
  }
}

static const struct {
  const char *path, *type;
} docs[HTTP_N_DOCS] = {
  { "/export/pipelines.geojson", "application/geo+json" },
  { "/export/pipelines.kml", "application/vnd.google-earth.kml+xml" },
  { "/export/airspace.txt", "text/plain; charset=utf-8" },
};

/* A reference to *slot (the snapshot or a document), or NULL. */
static snap_t *slot_ref(http_server_t *h, snap_t *const *slot)
{
  pthread_mutex_lock(&h->lock);
  snap_t *s = *slot;
  if (s)
    s->refs++;
  pthread_mutex_unlock(&h->lock);
  return s;
}

void http_publish_doc(http_server_t *h, http_doc_t d, char *text, size_t len)
{
  snap_t *s = d < HTTP_N_DOCS ? malloc(sizeof *s) : NULL;
  if (!s) {
    free(text);
    return;
  }
  *s = (snap_t){ text, len, 0, 1 };
  pthread_mutex_lock(&h->lock);
  snap_t *old = h->doc[d];
  h->doc[d] = s;
  pthread_mutex_unlock(&h->lock);
  snap_unref(h, old);
}

static snap_t *snap_ref(http_server_t *h)
{
  pthread_mutex_lock(&h->lock);
  snap_t *s = h->cur;
  if (s)
    s->refs++;
  pthread_mutex_unlock(&h->lock);
  return s;
}

void http_publish(http_server_t *h, char *text, size_t len)
{
  snap_t *s = malloc(sizeof *s);
  if (!s) {
    free(text);
    return;
  }
  *s = (snap_t){ text, len, 0, 1 };
  pthread_mutex_lock(&h->lock);
  snap_t *old = h->cur;
  s->version = ++h->version;
  h->cur = s;
  pthread_cond_broadcast(&h->changed);
  pthread_mutex_unlock(&h->lock);
  snap_unref(h, old);
}

/* ---- /events ---- */

typedef struct sse {
  http_server_t *h;
  char *frame;               /* the event being sent */
  size_t len, off, cap;
  uint64_t sent_version;
  double last_event_s, last_any_s;
} sse_t;

static bool frame_room(sse_t *c, size_t need)
{
  if (need <= c->cap)
    return true;
  char *p = realloc(c->frame, need);
  if (!p)
    return false;
  c->frame = p;
  c->cap = need;
  return true;
}

/* Wait (in this client's thread) for the next event to send: a newer
 * snapshot, no sooner than HTTP_MIN_EVENT_S after the last, or a heartbeat
 * when nothing was sent for HTTP_HEARTBEAT_S.  False when stopping. */
static bool next_event(sse_t *c)
{
  http_server_t *h = c->h;
  pthread_mutex_lock(&h->lock);
  for (;;) {
    if (h->stopping) {
      pthread_mutex_unlock(&h->lock);
      return false;
    }
    double now = fp_mono_s();
    bool newer = h->cur && h->cur->version != c->sent_version;
    if (newer && now - c->last_event_s >= HTTP_MIN_EVENT_S)
      break;
    if (now - c->last_any_s >= HTTP_HEARTBEAT_S) {
      uint64_t v = h->version;
      pthread_mutex_unlock(&h->lock);
      if (!frame_room(c, 96))
        return false;
      int n = snprintf(c->frame, c->cap, "event: heartbeat\ndata: {\"seq\":%llu}\n\n",
                       (unsigned long long)v);
      c->len = (size_t)n;
      c->off = 0;
      c->last_any_s = now;
      return true;
    }
    double until = c->last_any_s + HTTP_HEARTBEAT_S;
    if (newer && c->last_event_s + HTTP_MIN_EVENT_S < until)
      until = c->last_event_s + HTTP_MIN_EVENT_S;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    double wait = until - now;
    if (wait < 0.001)
      wait = 0.001;
    long ns = ts.tv_nsec + (long)(wait * 1e9);
    ts.tv_sec += ns / 1000000000L;
    ts.tv_nsec = ns % 1000000000L;
    pthread_cond_timedwait(&h->changed, &h->lock, &ts);
  }
  snap_t *s = h->cur;
  s->refs++;
  pthread_mutex_unlock(&h->lock);
  static const char pre[] = "event: snapshot\ndata: ", post[] = "\n\n";
  bool ok = frame_room(c, sizeof pre + s->len + sizeof post);
  if (ok) {
    memcpy(c->frame, pre, sizeof pre - 1);
    memcpy(c->frame + sizeof pre - 1, s->text, s->len);
    memcpy(c->frame + sizeof pre - 1 + s->len, post, sizeof post - 1);
    c->len = sizeof pre - 1 + s->len + sizeof post - 1;
    c->off = 0;
    c->sent_version = s->version;
    c->last_event_s = c->last_any_s = fp_mono_s();
  }
  snap_unref(h, s);
  return ok;
}

static ssize_t sse_read(void *cls, uint64_t pos, char *buf, size_t max)
{
  (void)pos;
  sse_t *c = cls;
  if (c->off == c->len && !next_event(c))
    return MHD_CONTENT_READER_END_OF_STREAM;
  size_t n = c->len - c->off < max ? c->len - c->off : max;
  memcpy(buf, c->frame + c->off, n);
  c->off += n;
  return (ssize_t)n;
}

static void sse_free(void *cls)
{
  sse_t *c = cls;
  free(c->frame);
  free(c);
}

/* ---- requests ---- */

static enum MHD_Result queue(struct MHD_Connection *con, unsigned code,
                             struct MHD_Response *r, const char *type)
{
  if (!r)
    return MHD_NO;
  if (type)
    MHD_add_response_header(r, MHD_HTTP_HEADER_CONTENT_TYPE, type);
  MHD_add_response_header(r, "X-Content-Type-Options", "nosniff");
  /* nothing from anywhere but this server (range computers are offline) */
  MHD_add_response_header(r, "Content-Security-Policy",
                          "default-src 'self'; img-src 'self' data:");
  MHD_add_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
  enum MHD_Result rc = MHD_queue_response(con, code, r);
  MHD_destroy_response(r);
  return rc;
}

static enum MHD_Result text(struct MHD_Connection *con, unsigned code, const char *msg)
{
  return queue(con, code,
               MHD_create_response_from_buffer(strlen(msg), (void *)msg, MHD_RESPMEM_PERSISTENT),
               "text/plain; charset=utf-8");
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *con, const char *url,
                                  const char *method, const char *version,
                                  const char *upload, size_t *upload_size, void **state)
{
  (void)version;
  (void)upload;
  http_server_t *h = cls;
  if (*upload_size != 0)
    return MHD_NO; /* no request bodies */
  if (*state == NULL) {
    static int seen;
    *state = &seen; /* the headers: answer on the next call */
    return MHD_YES;
  }
  int doc = -1;
  for (int i = 0; i < HTTP_N_DOCS; i++)
    if (strcmp(url, docs[i].path) == 0)
      doc = i;
  bool known = strcmp(url, "/") == 0 || strcmp(url, "/state.json") == 0 ||
               strcmp(url, "/events") == 0 || doc >= 0;
  int f = -1;
  for (int i = 0; i < N_FILES; i++)
    if (strcmp(url, files[i].path) == 0)
      f = i;
  if (strcmp(url, "/") == 0)
    f = 0;
  if (!known && f < 0)
    return text(con, MHD_HTTP_NOT_FOUND, "404 not found\n");
  if (strcmp(method, "GET") != 0 && strcmp(method, "HEAD") != 0) {
    struct MHD_Response *r = MHD_create_response_from_buffer(
        sizeof "405 method not allowed\n" - 1, (void *)"405 method not allowed\n",
        MHD_RESPMEM_PERSISTENT);
    if (r)
      MHD_add_response_header(r, MHD_HTTP_HEADER_ALLOW, "GET, HEAD");
    return queue(con, MHD_HTTP_METHOD_NOT_ALLOWED, r, "text/plain; charset=utf-8");
  }
  if (f >= 0)
    return queue(con, MHD_HTTP_OK,
                 MHD_create_response_from_buffer(h->file[f].len, h->file[f].data,
                                                 MHD_RESPMEM_PERSISTENT),
                 files[f].type);
  if (doc >= 0) {
    snap_t *s = slot_ref(h, &h->doc[doc]);
    if (!s)
      return text(con, MHD_HTTP_SERVICE_UNAVAILABLE, "no export yet\n");
    struct MHD_Response *r =
        MHD_create_response_from_buffer(s->len, s->text, MHD_RESPMEM_MUST_COPY);
    snap_unref(h, s);
    return queue(con, MHD_HTTP_OK, r, docs[doc].type);
  }
  if (strcmp(url, "/state.json") == 0) {
    snap_t *s = snap_ref(h);
    if (!s)
      return text(con, MHD_HTTP_SERVICE_UNAVAILABLE, "no snapshot yet\n");
    struct MHD_Response *r =
        MHD_create_response_from_buffer(s->len, s->text, MHD_RESPMEM_MUST_COPY);
    snap_unref(h, s);
    return queue(con, MHD_HTTP_OK, r, "application/json");
  }
  /* /events */
  sse_t *c = calloc(1, sizeof *c);
  if (!c)
    return MHD_NO;
  c->h = h;
  c->last_event_s = c->last_any_s = -1e9;
  struct MHD_Response *r =
      MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 16 * 1024, sse_read, c, sse_free);
  if (!r) {
    sse_free(c);
    return MHD_NO;
  }
  return queue(con, MHD_HTTP_OK, r, "text/event-stream");
}

static bool load_file(const char *dir, const char *name, char **data, size_t *len, char *err,
                      size_t elen)
{
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "rb");
  if (!f) {
    snprintf(err, elen, "cannot open %s: %s", path, strerror(errno));
    return false;
  }
  char *buf = NULL;
  size_t n = 0, cap = 0;
  for (;;) {
    if (n + 65536 > cap) {
      char *p = realloc(buf, cap = n + 65536);
      if (!p) {
        free(buf);
        fclose(f);
        snprintf(err, elen, "%s: out of memory", path);
        return false;
      }
      buf = p;
    }
    size_t r = fread(buf + n, 1, cap - n, f);
    n += r;
    if (r == 0)
      break;
  }
  bool bad = ferror(f) != 0;
  fclose(f);
  if (bad) {
    free(buf);
    snprintf(err, elen, "cannot read %s", path);
    return false;
  }
  *data = buf;
  *len = n;
  return true;
}

static int listen_on(const char *addr, int port, int *port_out, char *err, size_t len)
{
  struct sockaddr_in sa;
  memset(&sa, 0, sizeof sa);
  sa.sin_family = AF_INET;
  sa.sin_port = htons((uint16_t)port);
  if (inet_pton(AF_INET, addr, &sa.sin_addr) != 1) {
    snprintf(err, len, "--http %s:%d: '%s' is not an IPv4 address", addr, port, addr);
    return -1;
  }
  int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    snprintf(err, len, "socket: %s", strerror(errno));
    return -1;
  }
  int one = 1;
  if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0 ||
      bind(fd, (struct sockaddr *)&sa, sizeof sa) != 0) {
    int e = errno;
    snprintf(err, len, "cannot listen on %s:%d: %s%s", addr, port, strerror(e),
             e == EADDRINUSE ? " (another process has that port: choose another with --http)"
                             : "");
    close(fd);
    return -1;
  }
  socklen_t sl = sizeof sa;
  if (listen(fd, 32) != 0 || getsockname(fd, (struct sockaddr *)&sa, &sl) != 0) {
    snprintf(err, len, "cannot listen on %s:%d: %s", addr, port, strerror(errno));
    close(fd);
    return -1;
  }
  *port_out = ntohs(sa.sin_port);
  return fd;
}

http_server_t *http_start(const char *addr, int port, const char *www_dir, int *port_out,
                          char *err, size_t len)
{
  http_server_t *h = calloc(1, sizeof *h);
  if (!h) {
    snprintf(err, len, "out of memory");
    return NULL;
  }
  h->fd = -1;
  pthread_condattr_t ca;
  bool sync_ok = pthread_condattr_init(&ca) == 0;
  sync_ok = sync_ok && pthread_condattr_setclock(&ca, CLOCK_MONOTONIC) == 0 &&
            pthread_cond_init(&h->changed, &ca) == 0;
  if (!sync_ok || pthread_mutex_init(&h->lock, NULL) != 0) {
    snprintf(err, len, "cannot create a mutex or condition variable");
    free(h);
    return NULL;
  }
  pthread_condattr_destroy(&ca);
  for (int i = 0; i < N_FILES; i++)
    if (!load_file(www_dir, files[i].file, &h->file[i].data, &h->file[i].len, err, len)) {
      http_stop(h);
      return NULL;
    }
  h->fd = listen_on(addr, port, port_out, err, len);
  if (h->fd < 0) {
    http_stop(h);
    return NULL;
  }
  h->d = MHD_start_daemon(MHD_USE_THREAD_PER_CONNECTION | MHD_USE_INTERNAL_POLLING_THREAD |
                              MHD_USE_ERROR_LOG,
                          0, NULL, NULL, on_request, h, MHD_OPTION_LISTEN_SOCKET, h->fd,
                          MHD_OPTION_CONNECTION_LIMIT, (unsigned)HTTP_MAX_CONNECTIONS,
                          MHD_OPTION_CONNECTION_TIMEOUT, 30u, MHD_OPTION_END);
  if (!h->d) {
    snprintf(err, len, "libmicrohttpd cannot serve on %s:%d", addr, *port_out);
    http_stop(h);
    return NULL;
  }
  h->fd = -1; /* the daemon's now: MHD_stop_daemon closes it */
  return h;
}

void http_stop(http_server_t *h)
{
  if (!h)
    return;
  pthread_mutex_lock(&h->lock);
  h->stopping = true;
  pthread_cond_broadcast(&h->changed);
  pthread_mutex_unlock(&h->lock);
  if (h->d)
    MHD_stop_daemon(h->d);
  if (h->fd >= 0)
    close(h->fd);
  if (h->cur)
    snap_unref(h, h->cur);
  for (int i = 0; i < HTTP_N_DOCS; i++)
    if (h->doc[i])
      snap_unref(h, h->doc[i]);
  for (int i = 0; i < N_FILES; i++)
    free(h->file[i].data);
  pthread_cond_destroy(&h->changed);
  pthread_mutex_destroy(&h->lock);
  free(h);
}
