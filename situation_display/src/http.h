/*
 * The display's HTTP side (libmicrohttpd, a thread per connection): the
 * page and its files (loaded into memory at start), /state.json (the latest
 * snapshot), /events (server-sent events: the snapshot when it changes,
 * at most every HTTP_MIN_EVENT_S, and a heartbeat every HTTP_HEARTBEAT_S)
 * and the exports (/export/...).  Anything else is 404.  No DDS here.
 *
 * Invariant: the DDS side only ever swaps a pointer under the mutex
 * (http_publish); every client copies from its own reference in its own
 * thread, so a client that stops reading blocks only its own thread.
 */
#ifndef DISPLAY_HTTP_H
#define DISPLAY_HTTP_H

#include <stddef.h>

#define HTTP_MIN_EVENT_S 0.25
#define HTTP_HEARTBEAT_S 2.0
#define HTTP_MAX_CONNECTIONS 64

typedef struct http_server http_server_t;

/* Listen on addr:port (IPv4; port 0: any free port) and serve the files of
 * www_dir (index.html, style.css, app.js).  NULL with the reason in
 * err[len] (a port in use says so); *port_out is the port listened on. */
http_server_t *http_start(const char *addr, int port, const char *www_dir, int *port_out,
                          char *err, size_t len);

/* The next snapshot: text (a malloc'd JSON text of len bytes, NUL after
 * it) becomes the server's; it frees it once no client uses it. */
void http_publish(http_server_t *h, char *text, size_t len);

/* The live exports (docs/exports.md) of the current pipelines:
 *   /export/pipelines.geojson, /export/pipelines.kml, /export/airspace.txt
 * (503 until the first).  Like http_publish: text becomes the server's. */
typedef enum http_doc { HTTP_DOC_GEOJSON, HTTP_DOC_KML, HTTP_DOC_AIRSPACE, HTTP_N_DOCS } http_doc_t;
void http_publish_doc(http_server_t *h, http_doc_t d, char *text, size_t len);

/* Stop serving (ends every event stream) and free everything; NULL is a
 * no-op. */
void http_stop(http_server_t *h);

#endif
