// Prototype for the issue-13 front-end comparison: GET anything -> 200 {"status":"SERVING"} on
// libmicrohttpd, epoll in one internal thread, MHD_OPTION_CONNECTION_TIMEOUT 2 s.
// Usage: mhd_health PORT
#include <microhttpd.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static enum MHD_Result Health(void* cls, struct MHD_Connection* c, const char* url,
                              const char* method, const char* version, const char* upload,
                              size_t* upload_size, void** state) {
  (void)cls, (void)url, (void)method, (void)version, (void)upload, (void)upload_size, (void)state;
  static const char body[] = "{\"status\":\"SERVING\"}";
  struct MHD_Response* r =
      MHD_create_response_from_buffer(strlen(body), (void*)body, MHD_RESPMEM_PERSISTENT);
  MHD_add_response_header(r, "Content-Type", "application/json");
  enum MHD_Result ret = MHD_queue_response(c, 200, r);
  MHD_destroy_response(r);
  return ret;
}

int main(int argc, char** argv) {
  struct MHD_Daemon* d = MHD_start_daemon(
      MHD_USE_EPOLL_INTERNAL_THREAD | MHD_USE_ERROR_LOG,
      (unsigned short)atoi(argc > 1 ? argv[1] : "0"), NULL, NULL, &Health, NULL,
      MHD_OPTION_CONNECTION_TIMEOUT, (unsigned)2, MHD_OPTION_CONNECTION_LIMIT, (unsigned)20000,
      MHD_OPTION_END);
  if (d == NULL) return 1;
  for (;;) pause();
}
