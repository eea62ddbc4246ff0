#include "server.hpp"

#include <fmt/format.h>

#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <thread>

#include "errors.hpp"
#include "exmo/exmo.hpp"
#include "server_request.hpp"
#include "server_routes.hpp"

// After Eigen (through the exmo headers): httplib brings <resolv.h>, whose _res macro breaks Eigen.
#include <httplib.h>

// The front end, built by Vite and embedded at build time by cmake/embed.cmake (cmake/web.cmake).
namespace exmo::web_assets {
std::string_view index_html();
std::string_view app_js();
std::string_view app_css();
}  // namespace exmo::web_assets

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

}  // namespace

struct Server::Impl {
  ServerOptions options;
  httplib::Server http;
  std::mutex run_mutex;  //!< orders run() and stop(), which may come from different threads
  bool run_started{false};
  bool stop_requested{false};
  std::atomic<bool> run_finished{false};
  std::mutex machines_mutex;
  std::map<std::string, std::string> machine_answers;  //!< GET /api/machines/{name}, by name

  explicit Impl(ServerOptions chosen) : options(std::move(chosen)) {
    http.new_task_queue = [threads = options.worker_threads] {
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
      if (!response.body.empty()) return;
      std::string message;
      if (response.status == 404) {
        message = fmt::format("no such resource: {} {}", request.method, request.path);
      } else if (response.status == 413) {
        message = fmt::format("request body: larger than the server's limit of {} bytes",
                              options.max_body_bytes);
      } else if (response.status == 400) {
        message = fmt::format(
            "{} {}: the request could not be read (malformed, or not complete within {} s)",
            request.method, request.path, options.socket_timeout.count());
      } else {
        message =
            fmt::format("{} {}: HTTP status {}", request.method, request.path, response.status);
      }
      response.set_content(error_json(message, transport_fault(response.status)).dump(),
                           "application/json");
    });
    serve_front_end();
    http.Get("/api/machines", [](const httplib::Request&, httplib::Response& response) {
      answer(response, [] { return json(preset_names()).dump(); });
    });
    http.Get("/api/schema", [](const httplib::Request&, httplib::Response& response) {
      static const std::string schema = vocabulary_json().dump();
      answer(response, [] { return schema; });
    });
    http.Get(R"(/api/machines/([^/]+))",
             [this](const httplib::Request& request, httplib::Response& response) {
               answer(response, [&] { return cached_machine(request.matches[1]); });
             });
    post("/api/fk", fk_answer);
    post("/api/ik", ik_answer);
    post("/api/reach", reach_answer);
    post("/api/teach", teach_answer);
    const std::size_t max_samples = options.max_samples;
    post("/api/plan", [max_samples](const json& body) { return plan_answer(body, max_samples); });
    post("/api/simulate",
         [max_samples](const json& body) { return simulate_answer(body, max_samples); });
  }

  void serve_front_end() {
    const auto asset = [this](const char* path, std::string_view content, const char* type) {
      http.Get(path, [content, type](const httplib::Request&, httplib::Response& response) {
        response.set_header("Cache-Control", "no-cache");
        response.set_header("X-Content-Type-Options", "nosniff");
        response.set_content(content.data(), content.size(), type);
      });
    };
    asset("/", web_assets::index_html(), "text/html; charset=utf-8");
    asset("/index.html", web_assets::index_html(), "text/html; charset=utf-8");
    asset("/app.js", web_assets::app_js(), "text/javascript; charset=utf-8");
    asset("/app.css", web_assets::app_css(), "text/css; charset=utf-8");
  }

  //! Runs `make` and answers with its JSON text, or with {error} and the status the error earns.
  static void answer(httplib::Response& response, const std::function<std::string()>& make) {
    int status = 200;
    std::string body;
    try {
      body = make();
    } catch (const HttpError& error) {
      status = error.status;
      body = error_json(error.what(), error.kind).dump();
    } catch (const std::exception& error) {
      const auto input = input_error(error);
      status = !input ? 500 : input->fault == InputFault::Infeasible ? 422 : 400;
      body = input ? error_json(input->message, input->kind, input->context).dump()
                   : error_json(fmt::format("internal error: {}", error.what())).dump();
    }
    response.status = status;
    response.set_content(body, "application/json");
  }

  //! A POST route: its answer from the request's body, a JSON object.
  void post(const char* path, std::function<json(const json&)> handler) {
    http.Post(path, [handler = std::move(handler)](const httplib::Request& request,
                                                   httplib::Response& response) {
      answer(response, [&] { return handler(parse_body(request.body)).dump(); });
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
    std::string text = machine_answer(name).dump();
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
  if (port <= 0) {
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
