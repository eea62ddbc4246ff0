// The connection layer of `exmo serve` (docs/reliability.md): what httplib's own socket loop does
// not bound. httplib times each read on its own, so a client that sends a byte just before every
// timeout holds a worker for ever; GuardedServer reads each request (header and body) against one
// deadline, caps the bytes one request may send on the wire, and admits at most so many
// connections in total and per client address, refusing the others at once with 503.
//
// Include after the exmo headers: httplib brings <resolv.h>, whose _res macro breaks Eigen.
#pragma once

#include <httplib.h>

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>

namespace exmo::app {

struct ConnectionLimits {
  //! From a request's first byte to its last (request line, headers and body).
  std::chrono::milliseconds request_deadline{10000};
  //! To send each piece of an answer, and to wait for the next request on a kept-alive connection.
  std::chrono::milliseconds io_timeout{10000};
  //! Bytes one request may send on the wire, headers and framing included.
  std::size_t max_request_bytes{(1u << 20) * 4 + (64u << 10)};
  int max_connections{64};             //!< served at once, in all
  int max_connections_per_client{32};  //!< served at once from one client address
};

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(ConnectionLimits limits);
  //! The connection of the request being answered on this thread is closed after its answer
  //! (its body was left unread, so the next bytes are not a request).
  static void close_after_answer();
  //! The number of threads the server's task queue needs: every admitted connection, and spares
  //! that answer the refused ones at once.
  int threads_needed() const;
  //! Lets a burst of connections wait to be accepted; call after binding. httplib listens with a
  //! backlog of 5: past it the kernel drops a connection's SYN (the client retries after 1, 3,
  //! 7 s) or its last ACK, and answers further SYNs with SYN cookies; such a connection can be
  //! reset when its request comes (the client's Read error). False if the socket refuses.
  bool widen_listen_backlog();

 private:
  bool process_and_close_socket(socket_t sock) override;
  //! Admits a connection from `client`, or false when it is over a limit.
  bool admit(const std::string& client);
  void release(const std::string& client);

  ConnectionLimits limits_;
  std::mutex mutex_;
  int open_{0};
  std::map<std::string, int> open_by_client_;
};

}  // namespace exmo::app
