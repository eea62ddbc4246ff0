#include "server.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <semaphore>
#include <set>
#include <string_view>
#include <thread>

#include "errors.hpp"
#include "exmo/core/deadline.hpp"
#include "exmo/exmo.hpp"
#include "server_request.hpp"
#include "server_routes.hpp"

// After Eigen (through the exmo headers): httplib brings <resolv.h>, whose _res macro breaks Eigen.
#include <httplib.h>

#include "server_guard.hpp"

// The front end, built by Vite and embedded at build time by cmake/embed.cmake (cmake/web.cmake).
namespace exmo::web_assets {
std::string_view index_html();
std::string_view app_js();
std::string_view app_css();
}  // namespace exmo::web_assets

// The JSON Schemas of schema/, embedded by cmake/schema.cmake.
namespace exmo::schema_assets {
std::string_view program_schema();
std::string_view machine_schema();
}  // namespace exmo::schema_assets

namespace exmo::app {
namespace {

using nlohmann::json;

//! The kind of an error answer httplib gives before a handler runs: a body over the limit (413),
//! a request that cannot be read (400); none for an unknown route (404).
std::optional<ErrorKind> transport_fault(int status) {
  if (status == 413) return ErrorKind::Limit;
  if (status == 400) return ErrorKind::Syntax;
  return std::nullopt;
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

//! Sets the answer's body, never compressed: httplib compresses a body it holds as the client
//! offers, with brotli at its slowest setting (a plan answered in 0.10 s took 3.9 s), but sends a
//! sized provider's bytes as they are. On the loopback the desk talks over, plain is fastest.
void set_uncompressed(httplib::Response& response, std::string body, const char* type) {
  auto shared = std::make_shared<const std::string>(std::move(body));
  response.set_content_provider(
      shared->size(), type,
      [shared](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        return sink.write(shared->data() + offset, length);
      });
}

std::string trimmed(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return std::string(text.substr(first, text.find_last_not_of(" \t") - first + 1));
}

//! A refusal before the body is read: its status, message and kind.
struct Refusal {
  int status;
  std::string message;
  std::optional<ErrorKind> kind;
};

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

//! Which Host (and Origin) headers name this server: its bound address and port. A browser
//! sends the name it resolved; a page of another site that makes a name of its own resolve here
//! (DNS rebinding) sends that name, which is refused.
class HostCheck {
 public:
  HostCheck(std::string bound, int port) : bound_(lower(std::move(bound))), port_(port) {}

  //! "127.0.0.1:8080", "[::1]:8080", "localhost:8080".
  bool allows(std::string_view host_and_port) const {
    std::string host = lower(std::string(host_and_port));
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
    if (host == bound_) return true;
    if (is_loopback(bound_) && is_loopback(host)) return host == "localhost" || host == bound_;
    // Bound to every address: any numeric address of this machine, or localhost; never a name.
    return is_wildcard(bound_) && (host == "localhost" || is_ip_literal(host));
  }

 private:
  static bool parse_port(const std::string& text, int& port) {
    if (text.size() < 2 || text.size() > 6 || text[0] != ':') return false;
    port = 0;
    for (std::size_t k = 1; k < text.size(); ++k) {
      if (!std::isdigit(static_cast<unsigned char>(text[k]))) return false;
      port = port * 10 + (text[k] - '0');
    }
    return true;
  }
  std::string bound_;
  int port_;
};

}  // namespace

struct Server::Impl {
  ServerOptions options;
  GuardedServer http;
  std::mutex run_mutex;  //!< orders run() and stop(), which may come from different threads
  bool run_started{false};
  bool stop_requested{false};
  std::atomic<bool> run_finished{false};
  std::mutex machines_mutex;
  std::map<std::string, std::string> machine_answers;  //!< GET /api/machines/{name}, by name
  std::set<std::string> post_paths;                    //!< the POST routes
  std::optional<HostCheck> hosts;                      //!< set by bind()
  std::counting_semaphore<> answering;  //!< heavy routes, options.worker_threads at once

  static ConnectionLimits limits_of(const ServerOptions& options) {
    ConnectionLimits limits;
    limits.request_deadline = options.socket_timeout;
    limits.io_timeout = options.socket_timeout;
    // The body, the headers (httplib takes 8 KiB a line) and a chunked body's framing.
    limits.max_request_bytes = 2 * options.max_body_bytes + (64u << 10);
    limits.max_connections = options.max_connections;
    limits.max_connections_per_client = options.max_connections_per_client;
    return limits;
  }

  explicit Impl(ServerOptions chosen)
      : options(std::move(chosen)), http(limits_of(options)), answering(options.worker_threads) {
    http.new_task_queue = [threads = http.threads_needed()] {
      return new httplib::ThreadPool(static_cast<std::size_t>(threads));
    };
    // SO_REUSEADDR only: a restart may bind while old connections linger, but a second server on
    // the same port fails (httplib's default, SO_REUSEPORT, would let both listen and share it).
    http.set_socket_options([](socket_t socket) {
      const int yes = 1;
      setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    });
    http.set_payload_max_length(options.max_body_bytes);
    const auto seconds = static_cast<time_t>(options.socket_timeout.count());
    http.set_read_timeout(seconds, 0);
    http.set_write_timeout(seconds, 0);
    http.set_keep_alive_timeout(seconds);
    http.set_error_handler([this](const httplib::Request& request, httplib::Response& response) {
      // An answer was made already (set_uncompressed leaves the body to its provider).
      if (!response.body.empty() || response.has_header("Content-Type")) return;
      try {
        response.set_content(json_text(error_json(transport_message(request, response.status),
                                                  transport_fault(response.status))),
                             "application/json");
      } catch (...) {
        response.set_content(R"({"error":{"message":"internal error","kind":null,"key":null,)"
                             R"("line":null}})",
                             "application/json");
      }
    });
    // What a route throws that answer() did not catch: exmo's own fault, but an answer still.
    http.set_exception_handler(
        [](const httplib::Request&, httplib::Response& response, std::exception_ptr) {
          response.status = 500;
          response.set_content(R"({"error":{"message":"internal error","kind":null,"key":null,)"
                               R"("line":null}})",
                               "application/json");
        });
    http.set_pre_routing_handler(
        [this](const httplib::Request& request, httplib::Response& response) {
          std::optional<Refusal> refused;
          try {
            refused = refusal(request);
          } catch (...) {
            refused = Refusal{500, "internal error", std::nullopt};
          }
          if (!refused) return httplib::Server::HandlerResponse::Unhandled;
          // Its body, if any, is left unread: the connection cannot carry another request.
          GuardedServer::close_after_answer();
          response.status = refused->status;
          response.set_content(json_text(error_json(refused->message, refused->kind)),
                               "application/json");
          return httplib::Server::HandlerResponse::Handled;
        });
    serve_front_end();
    http.Get("/api/machines", [this](const httplib::Request&, httplib::Response& response) {
      answer(response, [] { return json_text(json(preset_names())); });
    });
    http.Get("/api/schema", [this](const httplib::Request&, httplib::Response& response) {
      static const std::string schema = json_text(vocabulary_json());
      answer(response, [] { return schema; });
    });
    http.Get(R"(/api/machines/([^/]+))",
             [this](const httplib::Request& request, httplib::Response& response) {
               answer(response, [&] { return cached_machine(request.matches[1]); });
             });
    post("/api/fk", fk_answer);
    post("/api/ik", ik_answer);
    post("/api/reach", reach_answer);
    post("/api/teach", teach_answer, Work::Heavy);
    const std::size_t max_samples = options.max_samples;
    post(
        "/api/plan", [max_samples](const json& body) { return plan_answer(body, max_samples); },
        Work::Heavy);
    post(
        "/api/simulate",
        [max_samples](const json& body) { return simulate_answer(body, max_samples); },
        Work::Heavy);
  }

  std::string transport_message(const httplib::Request& request, int status) const {
    if (status == 404) return fmt::format("no such resource: {} {}", request.method, request.path);
    if (status == 413) return body_over_limit();
    if (status == 400) {
      return fmt::format(
          "{} {}: the request could not be read (malformed, or not complete within {} s)",
          request.method, request.path, options.socket_timeout.count());
    }
    return fmt::format("{} {}: HTTP status {}", request.method, request.path, status);
  }

  std::string body_over_limit() const {
    return fmt::format("request body: larger than the server's limit of {} bytes",
                       options.max_body_bytes);
  }

  //! What is refused once the headers are read, before any body: another host or origin (403),
  //! a method or POST route the server does not have (404), a POST that is not JSON (415), a
  //! body it could not bound by its framing (400, 411) or over the limit (413).
  std::optional<Refusal> refusal(const httplib::Request& request) const {
    const std::string host = request.get_header_value("Host");
    if (!hosts || !hosts->allows(host)) {
      return Refusal{403,
                     fmt::format("Host '{}': this server answers only requests for its own "
                                 "address",
                                 host),
                     std::nullopt};
    }
    if (request.has_header("Origin")) {
      const std::string origin = request.get_header_value("Origin");
      if (!lower(origin).starts_with("http://") || !hosts->allows(origin.substr(7))) {
        return Refusal{403,
                       fmt::format("Origin '{}': this server answers only its own page", origin),
                       std::nullopt};
      }
    }
    const bool get = request.method == "GET" || request.method == "HEAD";
    const bool known_post = request.method == "POST" && post_paths.contains(request.path);
    if (!get && !known_post) {
      return Refusal{404, fmt::format("no such resource: {} {}", request.method, request.path),
                     std::nullopt};
    }
    const bool chunked = request.has_header("Transfer-Encoding");
    const bool sized = request.has_header("Content-Length");
    if (chunked &&
        (sized || lower(trimmed(request.get_header_value("Transfer-Encoding"))) != "chunked")) {
      return Refusal{400,
                     "Transfer-Encoding: only 'chunked' is read, and not with a Content-Length",
                     ErrorKind::Syntax};
    }
    if (get) {
      if (chunked || (sized && request.get_header_value("Content-Length") != "0")) {
        return Refusal{400, fmt::format("{} {}: a GET has no body", request.method, request.path),
                       ErrorKind::Syntax};
      }
      return std::nullopt;
    }
    const std::string type = request.get_header_value("Content-Type");
    if (lower(trimmed(type.substr(0, type.find(';')))) != "application/json") {
      return Refusal{415,
                     fmt::format("Content-Type '{}': the request body must be "
                                 "application/json",
                                 type),
                     ErrorKind::Unsupported};
    }
    if (request.has_header("Content-Encoding") &&
        lower(trimmed(request.get_header_value("Content-Encoding"))) != "identity") {
      return Refusal{415,
                     fmt::format("Content-Encoding '{}': the body must not be encoded",
                                 request.get_header_value("Content-Encoding")),
                     ErrorKind::Unsupported};
    }
    if (!chunked && !sized) {
      return Refusal{411, "request body: a POST needs a Content-Length (or chunked encoding)",
                     ErrorKind::Syntax};
    }
    if (sized) {
      if (request.get_header_value_count("Content-Length") != 1) {
        return Refusal{400, "Content-Length: given more than once", ErrorKind::Syntax};
      }
      const std::string length = request.get_header_value("Content-Length");
      if (length.empty() || length.size() > 19 ||
          !std::all_of(length.begin(), length.end(),
                       [](unsigned char c) { return std::isdigit(c); })) {
        return Refusal{400, fmt::format("Content-Length '{}': not a number of bytes", length),
                       ErrorKind::Syntax};
      }
      if (std::stoull(length) > options.max_body_bytes) {
        return Refusal{413, body_over_limit(), ErrorKind::Limit};
      }
    }
    return std::nullopt;
  }

  void serve_front_end() {
    const auto asset = [this](const char* path, std::string_view content, const char* type) {
      http.Get(path, [content, type](const httplib::Request&, httplib::Response& response) {
        response.set_header("Cache-Control", "no-cache");
        response.set_header("X-Content-Type-Options", "nosniff");
        set_uncompressed(response, std::string(content), type);
      });
    };
    asset("/", web_assets::index_html(), "text/html; charset=utf-8");
    asset("/index.html", web_assets::index_html(), "text/html; charset=utf-8");
    asset("/app.js", web_assets::app_js(), "text/javascript; charset=utf-8");
    asset("/app.css", web_assets::app_css(), "text/css; charset=utf-8");
    asset("/api/schema/program", schema_assets::program_schema(), "application/schema+json");
    asset("/api/schema/machine", schema_assets::machine_schema(), "application/schema+json");
  }

  //! What a route costs: light ones (the machines, the schema, fk, ik, reach) are answered at
  //! once; heavy ones (teach, plan, simulate) wait for one of options.worker_threads turns, so
  //! that however many plans run, the light routes are still answered, and stop once they have
  //! used options.request_cpu_time.
  enum class Work { Light, Heavy };

  //! Runs `make` and answers with its JSON text, or with {error} and the status the error earns.
  //! Nothing it throws leaves it: every request gets an answer.
  void answer(httplib::Response& response, const std::function<std::string()>& make,
              Work work = Work::Light) {
    int status = 200;
    std::string body;
    const struct Turn {
      std::counting_semaphore<>* turns;
      explicit Turn(std::counting_semaphore<>* s) : turns(s) {
        if (turns) turns->acquire();
      }
      ~Turn() {
        if (turns) turns->release();
      }
    } turn(work == Work::Heavy ? &answering : nullptr);
    try {
      try {
        std::optional<CpuBudget> budget;
        if (work == Work::Heavy) budget.emplace(options.request_cpu_time);
        body = make();
      } catch (const DeadlineExceeded& error) {
        status = 422;
        body = json_text(error_json(
            fmt::format("request: stopped at the server's deadline of {:g} s of CPU time per "
                        "request; `exmo plan`, `exmo simulate` and `exmo teach` have none",
                        error.budget().count() / 1e3),
            ErrorKind::Limit));
      } catch (const HttpError& error) {
        status = error.status;
        body = json_text(error_json(error.what(), error.kind));
      } catch (const std::exception& error) {
        const auto input = input_error(error);
        status = !input ? 500 : input->fault == InputFault::Infeasible ? 422 : 400;
        body = json_text(input ? error_json(input->message, input->kind, input->context)
                               : error_json(fmt::format("internal error: {}", error.what())));
      } catch (...) {
        status = 500;
        body = json_text(error_json("internal error: an unknown exception"));
      }
    } catch (...) {
      status = 500;
      body = R"({"error":{"message":"internal error","kind":null,"key":null,"line":null}})";
    }
    response.status = status;
    set_uncompressed(response, std::move(body), "application/json");
  }

  //! A POST route: its answer from the request's body, a JSON object. The body is read here,
  //! chunked or not, and no further than the limit.
  void post(const char* path, std::function<json(const json&)> handler, Work work = Work::Light) {
    post_paths.emplace(path);
    http.Post(path, [this, handler = std::move(handler), work](const httplib::Request&,
                                                               httplib::Response& response,
                                                               const httplib::ContentReader& read) {
      std::string body;
      bool over = false;
      const bool complete = read([&](const char* data, std::size_t size) {
        if (size > options.max_body_bytes - body.size()) {
          over = true;
          return false;
        }
        body.append(data, size);
        return true;
      });
      if (!complete) {
        GuardedServer::close_after_answer();
        response.status = over ? 413 : 400;
        if (over) {
          response.set_content(json_text(error_json(body_over_limit(), ErrorKind::Limit)),
                               "application/json");
        }
        return;
      }
      answer(
          response, [&] { return json_text(handler(parse_body(body))); }, work);
    });
  }

  //! GET /api/machines/{name}, described once per preset.
  std::string cached_machine(const std::string& name) {
    {
      const std::lock_guard lock(machines_mutex);
      if (const auto found = machine_answers.find(name); found != machine_answers.end()) {
        return found->second;
      }
    }
    std::string text = json_text(machine_answer(name));
    const std::lock_guard lock(machines_mutex);
    machine_answers.emplace(name, text);
    return text;
  }
};

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Server::~Server() = default;

int Server::bind() {
  const auto& options = impl_->options;
  const int port = options.port == 0 ? impl_->http.bind_to_any_port(options.host)
                   : impl_->http.bind_to_port(options.host, options.port) ? options.port
                                                                          : -1;
  if (port > 0) impl_->hosts.emplace(options.host, port);
  if (port <= 0 || !impl_->http.widen_listen_backlog()) {
    throw UsageError(fmt::format("--host {} --port {}: cannot listen there (the port is in use, or "
                                 "the address is not this machine's)",
                                 options.host, options.port),
                     ErrorContext::at_key("--port"));
  }
  return port;
}

void Server::run() {
  {
    const std::lock_guard lock(impl_->run_mutex);
    if (impl_->stop_requested) return;
    impl_->run_started = true;
  }
  impl_->http.listen_after_bind();
  impl_->run_finished = true;
}

void Server::stop() {
  {
    const std::lock_guard lock(impl_->run_mutex);
    impl_->stop_requested = true;
    if (!impl_->run_started) return;
  }
  // httplib forgets a stop that comes before its loop runs: wait for the loop (or its end).
  while (!impl_->http.is_running() && !impl_->run_finished) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  impl_->http.stop();
}

}  // namespace exmo::app
