// Prototype for the issue-13 front-end comparison: GET anything -> 200 {"status":"SERVING"} on
// libevent's evhttp, one event loop, evhttp_set_timeout(2 s). Usage: evhttp_health PORT
#include <event2/buffer.h>
#include <event2/event.h>
#include <event2/http.h>
#include <stdlib.h>

static void Health(struct evhttp_request* req, void* arg) {
  (void)arg;
  struct evbuffer* b = evbuffer_new();
  evbuffer_add_printf(b, "{\"status\":\"SERVING\"}");
  evhttp_add_header(evhttp_request_get_output_headers(req), "Content-Type", "application/json");
  evhttp_send_reply(req, 200, "OK", b);
  evbuffer_free(b);
}

int main(int argc, char** argv) {
  struct event_base* base = event_base_new();
  struct evhttp* http = evhttp_new(base);
  evhttp_set_timeout(http, 2);
  evhttp_set_gencb(http, Health, NULL);
  if (evhttp_bind_socket(http, "127.0.0.1", (unsigned short)atoi(argc > 1 ? argv[1] : "0")) != 0) {
    return 1;
  }
  return event_base_dispatch(base);
}
