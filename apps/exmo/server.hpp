// `exmo serve`: the web desk and its JSON API (docs/web.md), over the same
// library calls and the same messages as the CLI. It serves only the front end built into the
// binary, reads no file a request names (machines are presets, recordings come inline), and
// bounds what a request may cost: its body size, its time to arrive, the connections a client
// holds, its CPU time and the table it may return (docs/reliability.md).
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

namespace exmo::app {

struct ServerOptions {
  std::string host{"127.0.0.1"};
  int port{8080};                       //!< 0 picks a free port
  std::size_t max_body_bytes{1 << 20};  //!< a larger request body is refused (413)
  //! To receive a whole request (its line, headers and body: one deadline, not one per read),
  //! to send each piece of an answer, and to wait for the next request on a kept-alive connection.
  std::chrono::seconds socket_timeout{10};
  std::size_t max_samples{360000};     //!< the most set points a plan may return
  int worker_threads{16};              //!< requests answered (planned, simulated) at once
  int max_connections{64};             //!< connections open at once; more are refused with 503
  int max_connections_per_client{32};  //!< the same from one client address
  //! The CPU time a heavy request (teach, plan, simulate) may take; past it the work stops and
  //! the answer is 422 naming this deadline. Its wait for a turn is not counted.
  std::chrono::milliseconds request_cpu_time{5000};
};

class Server {
 public:
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  //! Binds the socket and returns the port. Throws UsageError when the address cannot be bound.
  int bind();
  //! Serves requests until stop(). Call after bind().
  void run();
  //! Stops run(), from any thread, also one that has not begun serving yet (run() then returns
  //! at once).
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace exmo::app
