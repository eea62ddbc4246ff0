// `exmo serve`: the web desk and its JSON API (docs/web.md), over the same
// library calls and the same messages as the CLI. It serves only the front end built into the
// binary, reads no file a request names (machines are presets, recordings come inline), and
// bounds what a request may cost: its body size, its time to arrive, the connections a client
// holds, its CPU time and the size of its answer (docs/reliability.md). One thread serves every
// connection (Boost.Beast over Asio), so an idle or slow client holds no thread; plans and
// simulations run on a bounded pool of workers.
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
  //! Each of: the arrival of a request's line and headers, the arrival of its body, each write of
  //! an answer, and the wait for the next request on a kept-alive connection. Past it the
  //! connection is closed.
  std::chrono::seconds socket_timeout{5};
  std::size_t max_samples{360000};  //!< the most set points a plan may have
  //! Plans and simulations computed at once; 0: one per core, at most 4 (for memory).
  int worker_threads{0};
  //! Plans and simulations waiting for a worker; past it they are answered 503 with Retry-After.
  int max_queued{64};
  //! Connections open at once, in all and from one client address. At a cap, a new connection
  //! takes the place of the oldest one still waiting for its request (of that address, or of the
  //! address holding the most); only when none is waiting is it refused with 503.
  int max_connections{4096};
  int max_connections_per_client{256};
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
