// libmicrohttpd in its epoll mode, answering every request as exmo serve answers GET /api/machines:
// the other candidate of issue 27, measured against exmo serve by tools/serve_bench.py
// (docs/performance.md, "The server"). Built and run by hand:
//   cc -O2 -o build/mhd_probe tools/mhd_probe.c $(pkg-config --cflags --libs libmicrohttpd)
//   build/mhd_probe 8090   (prints its pid)
#include <microhttpd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
static const char body[] = "[\"exact\",\"mid20t\"]";
static enum MHD_Result answer(void* cls, struct MHD_Connection* c, const char* url,
                              const char* method, const char* version, const char* data,
                              size_t* size, void** state) {
  (void)cls;
  (void)url;
  (void)method;
  (void)version;
  (void)data;
  (void)size;
  (void)state;
  struct MHD_Response* r =
      MHD_create_response_from_buffer(sizeof body - 1, (void*)body, MHD_RESPMEM_PERSISTENT);
  MHD_add_response_header(r, "Content-Type", "application/json");
  enum MHD_Result ok = MHD_queue_response(c, 200, r);
  MHD_destroy_response(r);
  return ok;
}
int main(int argc, char** argv) {
  int port = argc > 1 ? atoi(argv[1]) : 8090;
  struct MHD_Daemon* d =
      MHD_start_daemon(MHD_USE_EPOLL_INTERNAL_THREAD, port, NULL, NULL, &answer, NULL,
                       MHD_OPTION_CONNECTION_LIMIT, 4096u, MHD_OPTION_PER_IP_CONNECTION_LIMIT, 256u,
                       MHD_OPTION_CONNECTION_TIMEOUT, 5u, MHD_OPTION_END);
  if (!d) return 1;
  printf("%d\n", getpid());
  fflush(stdout);
  pause();
}
