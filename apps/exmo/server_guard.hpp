// What `exmo serve` checks before it reads a request's body (docs/reliability.md): whose request
// it is (Host, Origin), whether the server has its route, and how its body is framed; and how many
// connections it admits, in all and from one address. Beast parses the request; these checks
// decide what is answered.
#pragma once

#include <cstddef>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "exmo/core/error.hpp"

namespace exmo::app {

//! A request's line and headers, as parsed: field names in lower case, each as often as sent.
struct RequestHead {
  std::string method;
  std::string path;  //!< the target without its query
  std::multimap<std::string, std::string> fields;

  std::size_t count(const std::string& name) const { return fields.count(name); }
  //! The field's value, empty when absent.
  std::string value(const std::string& name) const;
};

//! An answer other than 200, given before any route runs: its status, message and kind.
struct Refusal {
  int status;
  std::string message;
  std::optional<ErrorKind> kind;
};

class RequestGuard {
 public:
  //! For a server bound to `host` on `port`, whose POST routes are `post_paths`.
  RequestGuard(std::string host, int port, std::set<std::string> post_paths,
               std::size_t max_body_bytes);
  //! What is refused once the headers are read, before any body: another host or origin (403),
  //! a Host given twice (400), a method or POST route the server does not have (404), a POST that
  //! is not JSON (415), a body it could not bound by its framing (400, 411) or over the limit
  //! (413).
  std::optional<Refusal> refusal(const RequestHead& head) const;
  //! "request body: larger than the server's limit of N bytes".
  std::string body_over_limit() const;

 private:
  //! "127.0.0.1:8080", "[::1]:8080", "localhost:8080" name this server.
  bool names_this_server(const std::string& host_and_port) const;

  std::string host_;
  int port_;
  std::set<std::string> post_paths_;
  std::size_t max_body_bytes_;
};

//! A connection as Admission sees it.
class Connection {
 public:
  virtual ~Connection() = default;
  //! It waits for a request, or for the rest of a request's line and headers: closing it loses
  //! no answer.
  virtual bool waiting() const = 0;
  //! Closes it; from any thread.
  virtual void close() = 0;
};

//! The connections open at once, in all and per client address. At a cap, a new connection takes
//! the place of the oldest waiting one (of its own address; at the total cap, of the address
//! holding the most), so idle and slow clients can lock out neither another address nor their
//! own; only connections with requests under way are never closed, and those are bounded by the
//! body and write deadlines.
class Admission {
 public:
  Admission(int max_connections, int max_per_client)
      : max_connections_(max_connections), max_per_client_(max_per_client) {}
  //! Admits `connection` from `client`, closing a waiting one to make room when needed; false
  //! when it is over a cap and none waits.
  bool admit(const std::string& client, const std::shared_ptr<Connection>& connection);
  //! `connection` is gone; its room is free (unless it was closed to make room already).
  void release(const std::string& client, const Connection* connection);
  //! The message of a refused connection's 503, naming both caps.
  std::string refusal_message() const;

 private:
  struct Held {
    const Connection* key;
    std::weak_ptr<Connection> connection;
  };
  //! Takes the oldest waiting connection out of `held` into `closing`; false when none waits.
  bool make_room(std::list<Held>& held, std::vector<std::shared_ptr<Connection>>& closing);

  int max_connections_, max_per_client_;
  std::mutex mutex_;
  int open_{0};
  std::map<std::string, std::list<Held>> by_client_;
};

}  // namespace exmo::app
