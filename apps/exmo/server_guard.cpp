#include "server_guard.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>

namespace exmo::app {
namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string trimmed(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return std::string(text.substr(first, text.find_last_not_of(" \t") - first + 1));
}

//! `text` is a numeric IPv4 or IPv6 address.
bool is_ip_literal(const std::string& text) {
  std::array<unsigned char, 16> address{};
  return inet_pton(AF_INET, text.c_str(), address.data()) == 1 ||
         inet_pton(AF_INET6, text.c_str(), address.data()) == 1;
}

bool is_loopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.starts_with("127.");
}

bool is_wildcard(const std::string& host) {
  return host.empty() || host == "0.0.0.0" || host == "::";
}

bool parse_port(const std::string& text, int& port) {
  if (text.size() < 2 || text.size() > 6 || text[0] != ':') return false;
  port = 0;
  for (std::size_t k = 1; k < text.size(); ++k) {
    if (!std::isdigit(static_cast<unsigned char>(text[k]))) return false;
    port = port * 10 + (text[k] - '0');
  }
  return true;
}

}  // namespace

std::string RequestHead::value(const std::string& name) const {
  const auto found = fields.find(name);
  return found == fields.end() ? std::string() : found->second;
}

RequestGuard::RequestGuard(std::string host, int port, std::set<std::string> post_paths,
                           std::size_t max_body_bytes)
    : host_(lower(std::move(host))),
      port_(port),
      post_paths_(std::move(post_paths)),
      max_body_bytes_(max_body_bytes) {}

std::string RequestGuard::body_over_limit() const {
  return fmt::format("request body: larger than the server's limit of {} bytes", max_body_bytes_);
}

// A browser sends the name it resolved; a page of another site that makes a name of its own
// resolve here (DNS rebinding) sends that name, which is refused.
bool RequestGuard::names_this_server(const std::string& host_and_port) const {
  std::string host = lower(host_and_port);
  int port = 80;
  if (host.starts_with("[")) {
    const auto close = host.find(']');
    if (close == std::string::npos) return false;
    const std::string rest = host.substr(close + 1);
    host = host.substr(1, close - 1);
    if (!rest.empty() && !parse_port(rest, port)) return false;
  } else if (const auto colon = host.find(':'); colon != std::string::npos) {
    if (!parse_port(host.substr(colon), port)) return false;
    host.resize(colon);
  }
  if (port != port_) return false;
  if (host == host_) return true;
  if (is_loopback(host_) && is_loopback(host)) return host == "localhost" || host == host_;
  // Bound to every address: any numeric address of this machine, or localhost; never a name.
  return is_wildcard(host_) && (host == "localhost" || is_ip_literal(host));
}

std::optional<Refusal> RequestGuard::refusal(const RequestHead& head) const {
  // Two Host fields could name two servers: a proxy in front may have read the other one.
  if (head.count("host") > 1) {
    return Refusal{400, "Host: given more than once", ErrorKind::Syntax};
  }
  const std::string host = head.value("host");
  if (!names_this_server(host)) {
    return Refusal{
        403, fmt::format("Host '{}': this server answers only requests for its own address", host),
        std::nullopt};
  }
  if (head.count("origin") > 0) {
    const std::string origin = head.value("origin");
    if (head.count("origin") > 1 || !lower(origin).starts_with("http://") ||
        !names_this_server(origin.substr(7))) {
      return Refusal{403,
                     fmt::format("Origin '{}': this server answers only its own page{}", origin,
                                 head.count("origin") > 1 ? " (and one Origin)" : ""),
                     std::nullopt};
    }
  }
  const bool get = head.method == "GET" || head.method == "HEAD";
  const bool known_post = head.method == "POST" && post_paths_.contains(head.path);
  if (!get && !known_post) {
    return Refusal{404, fmt::format("no such resource: {} {}", head.method, head.path),
                   std::nullopt};
  }
  const bool chunked = head.count("transfer-encoding") > 0;
  const bool sized = head.count("content-length") > 0;
  if (chunked && (sized || head.count("transfer-encoding") > 1 ||
                  lower(trimmed(head.value("transfer-encoding"))) != "chunked")) {
    return Refusal{400, "Transfer-Encoding: only 'chunked' is read, and not with a Content-Length",
                   ErrorKind::Syntax};
  }
  if (head.count("content-length") > 1) {
    return Refusal{400, "Content-Length: given more than once", ErrorKind::Syntax};
  }
  if (get) {
    if (chunked || (sized && head.value("content-length") != "0")) {
      return Refusal{400, fmt::format("{} {}: a GET has no body", head.method, head.path),
                     ErrorKind::Syntax};
    }
    return std::nullopt;
  }
  const std::string type = head.value("content-type");
  if (lower(trimmed(type.substr(0, type.find(';')))) != "application/json") {
    return Refusal{
        415, fmt::format("Content-Type '{}': the request body must be application/json", type),
        ErrorKind::Unsupported};
  }
  if (head.count("content-encoding") > 0 &&
      lower(trimmed(head.value("content-encoding"))) != "identity") {
    return Refusal{415,
                   fmt::format("Content-Encoding '{}': the body must not be encoded",
                               head.value("content-encoding")),
                   ErrorKind::Unsupported};
  }
  if (!chunked && !sized) {
    return Refusal{411, "request body: a POST needs a Content-Length (or chunked encoding)",
                   ErrorKind::Syntax};
  }
  if (sized) {
    const std::string length = head.value("content-length");
    if (length.empty() || length.size() > 19 ||
        !std::all_of(length.begin(), length.end(),
                     [](unsigned char c) { return std::isdigit(c); })) {
      return Refusal{400, fmt::format("Content-Length '{}': not a number of bytes", length),
                     ErrorKind::Syntax};
    }
    if (std::stoull(length) > max_body_bytes_) {
      return Refusal{413, body_over_limit(), ErrorKind::Limit};
    }
  }
  return std::nullopt;
}

bool Admission::make_room(std::list<Held>& held,
                          std::vector<std::shared_ptr<Connection>>& closing) {
  for (auto it = held.begin(); it != held.end(); ++it) {
    auto connection = it->connection.lock();
    // One already destroyed releases its own room.
    if (!connection || !connection->waiting()) continue;
    closing.push_back(std::move(connection));
    held.erase(it);
    --open_;
    return true;
  }
  return false;
}

bool Admission::admit(const std::string& client, const std::shared_ptr<Connection>& connection) {
  // Declared before the lock, so destroyed after it: the last owner of a closed connection may
  // be this list, and its destructor releases, which locks.
  std::vector<std::shared_ptr<Connection>> closing;
  {
    const std::lock_guard lock(mutex_);
    std::list<Held>& own = by_client_[client];
    bool room = static_cast<int>(own.size()) < max_per_client_ || make_room(own, closing);
    if (room && open_ >= max_connections_) {
      room = make_room(own, closing);
      // The address holding the most gives up its oldest waiting connection.
      std::vector<std::list<Held>*> by_size;
      for (auto& [address, held] : by_client_) by_size.push_back(&held);
      std::sort(by_size.begin(), by_size.end(),
                [](const auto* a, const auto* b) { return a->size() > b->size(); });
      for (auto* held : by_size) {
        if (room) break;
        room = make_room(*held, closing);
      }
    }
    if (room) {
      own.push_back({connection.get(), connection});
      ++open_;
    } else if (own.empty()) {
      by_client_.erase(client);
    }
    if (!room) return false;
  }
  for (const auto& closed : closing) closed->close();
  return true;
}

void Admission::release(const std::string& client, const Connection* connection) {
  const std::lock_guard lock(mutex_);
  const auto found = by_client_.find(client);
  if (found == by_client_.end()) return;
  std::list<Held>& held = found->second;
  const auto it =
      std::find_if(held.begin(), held.end(), [&](const Held& h) { return h.key == connection; });
  if (it == held.end()) return;
  held.erase(it);
  --open_;
  if (held.empty()) by_client_.erase(found);
}

std::string Admission::refusal_message() const {
  return fmt::format("too many connections (at most {} in all, {} from one address); try again",
                     max_connections_, max_per_client_);
}

}  // namespace exmo::app
