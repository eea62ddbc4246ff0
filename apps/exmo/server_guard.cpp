#include "server_guard.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>

namespace exmo::app {
namespace {

using Clock = std::chrono::steady_clock;

//! Threads beyond the admitted connections, that refuse the others at once.
constexpr int spare_threads{4};
//! How often a wait checks whether the server is stopping.
constexpr std::chrono::milliseconds stop_check{50};

//! Per connection: set while one is served on this thread.
struct ConnectionState {
  bool close_after_answer{false};
};
thread_local ConnectionState* current_connection = nullptr;

//! Waits until `socket` is ready for `events` or `until` passes; false on a timeout or an error.
bool wait_for(socket_t socket, short events, Clock::time_point until) {
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    if (left.count() <= 0) return false;
    pollfd wait{socket, events, 0};
    const int ready = poll(&wait, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready > 0) return true;
    if (ready < 0 && errno != EINTR) return false;
  }
}

void address_of(const sockaddr_storage& address, std::string& ip, int& port) {
  std::array<char, INET6_ADDRSTRLEN> text{};
  if (address.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&address);
    inet_ntop(AF_INET, &v4->sin_addr, text.data(), text.size());
    port = ntohs(v4->sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&address);
    inet_ntop(AF_INET6, &v6->sin6_addr, text.data(), text.size());
    port = ntohs(v6->sin6_port);
  }
  ip = text.data();
}

//! A connection's socket, read against one deadline per request and a cap on its bytes, written
//! with a timeout per piece.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(socket_t socket, Clock::time_point deadline, std::size_t max_bytes,
                 std::chrono::milliseconds write_timeout)
      : socket_(socket),
        deadline_(deadline),
        max_bytes_(max_bytes),
        write_timeout_(write_timeout) {}

  bool is_readable() const override {
    return buffered_ < filled_ || wait_for(socket_, POLLIN, deadline_);
  }
  bool is_writable() const override {
    return wait_for(socket_, POLLOUT, Clock::now() + write_timeout_);
  }
  ssize_t read(char* out, size_t size) override {
    if (buffered_ == filled_) {
      if (received_ >= max_bytes_ || !wait_for(socket_, POLLIN, deadline_)) return -1;
      const std::size_t room = std::min(buffer_.size(), max_bytes_ - received_);
      const ssize_t got = recv(socket_, buffer_.data(), room, 0);
      if (got <= 0) return got;
      received_ += static_cast<std::size_t>(got);
      buffered_ = 0;
      filled_ = static_cast<std::size_t>(got);
    }
    const std::size_t count = std::min(size, filled_ - buffered_);
    std::copy_n(buffer_.data() + buffered_, count, out);
    buffered_ += count;
    return static_cast<ssize_t>(count);
  }
  ssize_t write(const char* data, size_t size) override {
    if (!is_writable()) return -1;
    return send(socket_, data, size, MSG_NOSIGNAL);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage address{};
    socklen_t length = sizeof(address);
    if (getpeername(socket_, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
      address_of(address, ip, port);
    }
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage address{};
    socklen_t length = sizeof(address);
    if (getsockname(socket_, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
      address_of(address, ip, port);
    }
  }
  socket_t socket() const override { return socket_; }

  //! Bytes received but not read yet: the start of the next request on this connection.
  bool has_buffered() const { return buffered_ < filled_; }

 private:
  socket_t socket_;
  Clock::time_point deadline_;
  std::size_t max_bytes_;
  std::chrono::milliseconds write_timeout_;
  std::array<char, 4096> buffer_{};
  std::size_t buffered_{0}, filled_{0};
  std::size_t received_{0};
};

//! Closes a connection whose request was not read to its end: first its sending side, then it
//! reads (and drops) what the client still sends, at most 1 MiB for `linger`, so that closing
//! with unread bytes does not reset the connection before the client has read its answer.
void close_unread(socket_t socket, std::chrono::milliseconds linger) {
  shutdown(socket, SHUT_WR);
  const auto until = Clock::now() + linger;
  std::array<char, 4096> drop{};
  for (int k = 0; k < 256 && (linger.count() == 0 || wait_for(socket, POLLIN, until)); ++k) {
    if (recv(socket, drop.data(), drop.size(), MSG_DONTWAIT) <= 0) break;
  }
  close(socket);
}

//! Sends `answer` and closes, dropping only what the client has sent already: a refused
//! connection must not hold a thread.
void answer_and_close(socket_t socket, const std::string& answer) {
  const auto until = Clock::now() + std::chrono::milliseconds(500);
  std::size_t sent = 0;
  while (sent < answer.size() && wait_for(socket, POLLOUT, until)) {
    const ssize_t n = send(socket, answer.data() + sent, answer.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  close_unread(socket, std::chrono::milliseconds(0));
}

std::string refusal(const std::string& message) {
  // The same shape as every error answer (server_request.hpp's error_json): ASCII only.
  const std::string body = fmt::format(
      R"({{"error":{{"message":"{}","kind":"limit","key":null,"line":null}}}})", message);
  return fmt::format(
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nContent-Length: "
      "{}\r\nConnection: close\r\nRetry-After: 1\r\n\r\n{}",
      body.size(), body);
}

}  // namespace

GuardedServer::GuardedServer(ConnectionLimits limits) : limits_(limits) {}

void GuardedServer::close_after_answer() {
  if (current_connection) current_connection->close_after_answer = true;
}

int GuardedServer::threads_needed() const { return limits_.max_connections + spare_threads; }

bool GuardedServer::widen_listen_backlog() {
  // listen() again on a listening socket only sets its backlog (to at most net.core.somaxconn).
  return ::listen(svr_sock_, SOMAXCONN) == 0;
}

bool GuardedServer::admit(const std::string& client) {
  const std::lock_guard lock(mutex_);
  int& from_client = open_by_client_[client];
  if (open_ >= limits_.max_connections || from_client >= limits_.max_connections_per_client) {
    if (from_client == 0) open_by_client_.erase(client);
    return false;
  }
  ++open_;
  ++from_client;
  return true;
}

void GuardedServer::release(const std::string& client) {
  const std::lock_guard lock(mutex_);
  --open_;
  if (--open_by_client_[client] <= 0) open_by_client_.erase(client);
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  std::string client;
  {
    sockaddr_storage address{};
    socklen_t length = sizeof(address);
    int port = 0;
    if (getpeername(sock, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
      address_of(address, client, port);
    }
  }
  if (!admit(client)) {
    answer_and_close(
        sock, refusal(fmt::format("too many connections (at most {} in all, {} from one address); "
                                  "try again",
                                  limits_.max_connections, limits_.max_connections_per_client)));
    return false;
  }
  // An answer's headers and body go in separate writes: with Nagle's algorithm, the body would
  // wait for the client's delayed acknowledgement (about 40 ms) on a kept-alive connection.
  const int no_delay = 1;
  setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &no_delay, sizeof(no_delay));
  ConnectionState state;
  current_connection = &state;
  bool served = true;
  for (std::size_t left = keep_alive_max_count_; left > 0; --left) {
    // Wait for the next request (the first one too) no longer than the idle timeout, checking
    // whether the server stops meanwhile.
    const auto idle_until = Clock::now() + limits_.io_timeout;
    bool readable = false;
    while (!readable && svr_sock_ != INVALID_SOCKET && Clock::now() < idle_until) {
      readable = wait_for(sock, POLLIN, std::min(idle_until, Clock::now() + stop_check));
    }
    if (!readable) break;
    DeadlineStream stream(sock, Clock::now() + limits_.request_deadline, limits_.max_request_bytes,
                          limits_.io_timeout);
    bool closed = false;
    const bool last = left == 1 || svr_sock_ == INVALID_SOCKET;
    served = process_request(stream, last, closed, nullptr);
    // Pipelined bytes would be read under a fresh deadline: serve one request at a time.
    if (!served || closed || last || state.close_after_answer || stream.has_buffered()) break;
  }
  current_connection = nullptr;
  if (state.close_after_answer) {
    close_unread(sock, std::chrono::seconds(1));
  } else {
    shutdown(sock, SHUT_RDWR);
    close(sock);
  }
  release(client);
  return served;
}

}  // namespace exmo::app
