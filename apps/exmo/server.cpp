#include "server.hpp"

// Boost 1.74's Asio uses std::exchange without including <utility>.
#include <utility>
//
#include <fmt/format.h>
#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cctype>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <set>
#include <streambuf>
#include <string_view>
#include <thread>

#include "errors.hpp"
#include "exmo/core/deadline.hpp"
#include "exmo/exmo.hpp"
#include "server_guard.hpp"
#include "server_request.hpp"
#include "server_routes.hpp"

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

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;
using nlohmann::json;

//! A request's line and headers together; past it, 414 (the line alone) or 431.
constexpr std::uint32_t max_head_bytes{64u << 10};
//! The most workers for plans and simulations by default, for memory: each of the heaviest
//! requests holds its whole table (and its run) while it works. Four, with the rest of 16 such
//! requests queued, peaked under 500 MB resident (docs/reliability.md); one per core on a large
//! machine could pass 1 GB.
constexpr int max_default_workers{4};
//! A streamed answer is sent in chunks of about this size.
constexpr std::size_t chunk_bytes{64u << 10};
//! What a connection whose request was not read to its end still reads (and drops) before it
//! closes, so that closing with unread bytes does not reset it before the client has the answer.
constexpr std::size_t max_dropped_bytes{1u << 20};
constexpr std::chrono::seconds linger{1};

const std::string internal_error =
    R"({"error":{"message":"internal error","kind":null,"key":null,"line":null}})";

//! What a route answers.
struct Answer {
  int status{200};
  std::string body;
  std::string type{"application/json"};
  bool close{false};        //!< the request's body was left unread: the connection closes
  bool retry_after{false};  //!< a 503 that a client may retry in a second
  bool asset{false};        //!< a file of the desk: not cached, its type not sniffed
};

Answer error_answer(int status, const std::string& message, std::optional<ErrorKind> kind,
                    const ErrorContext& context = {}) {
  return {status, json_text(error_json(message, kind, context))};
}

//! `%41` as `A`; an escape that is not two hex digits stays as it is.
std::string percent_decoded(std::string_view text) {
  const auto hex = [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return std::isdigit(u) ? u - '0' : std::tolower(u) - 'a' + 10;
  };
  std::string out;
  out.reserve(text.size());
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (text[k] == '%' && k + 2 < text.size() &&
        std::isxdigit(static_cast<unsigned char>(text[k + 1])) &&
        std::isxdigit(static_cast<unsigned char>(text[k + 2]))) {
      out += static_cast<char>(hex(text[k + 1]) * 16 + hex(text[k + 2]));
      k += 2;
    } else {
      out += text[k];
    }
  }
  return out;
}

//! A pool of `threads` workers with room for `queued` more jobs; past that a job is refused,
//! so that what waits, and what it holds, stays bounded. With `trim`, memory freed by a job is
//! given back to the system after it.
class WorkPool {
 public:
  WorkPool(int threads, int queued, bool trim)
      : pool_(static_cast<std::size_t>(threads)), capacity_(threads + queued), trim_(trim) {}
  //! Runs `job` on a worker (it must not throw), or false when the pool is full.
  bool try_post(std::function<void()> job) {
    if (taken_.fetch_add(1) >= capacity_) {
      taken_.fetch_sub(1);
      return false;
    }
    net::post(pool_, [this, job = std::move(job)] {
      job();
      taken_.fetch_sub(1);
      // A plan's table and its answer are freed into this thread's malloc arena, which glibc
      // would otherwise keep: resident memory would grow to the sum of the workers' peaks. Only
      // after heavy jobs: a trim made some 1,500 madvise calls (strace), which cut fk's rate
      // to a tenth.
      if (trim_) malloc_trim(0);
    });
    return true;
  }
  int capacity() const { return capacity_; }

 private:
  net::thread_pool pool_;
  std::atomic<int> taken_{0};
  int capacity_;
  bool trim_;
};

//! An output stream's buffer that hands its text on in chunks of chunk_bytes, through `send`
//! (false once the connection is gone, after which the rest is dropped).
class ChunkBuffer : public std::streambuf {
 public:
  using Send = std::function<bool(std::string text, bool last)>;
  explicit ChunkBuffer(Send send) : send_(std::move(send)) {}
  bool started() const { return started_; }
  //! Sends what is left as the last chunk; false when the connection is gone.
  bool finish() {
    if (failed_) return false;
    started_ = true;
    return send_(std::move(pending_), true);
  }

 protected:
  std::streamsize xsputn(const char* text, std::streamsize size) override {
    if (failed_) return 0;
    pending_.append(text, static_cast<std::size_t>(size));
    if (pending_.size() >= chunk_bytes) {
      started_ = true;
      failed_ = !send_(std::exchange(pending_, {}), false);
    }
    return failed_ ? 0 : size;
  }
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char one = traits_type::to_char_type(c);
    return xsputn(&one, 1) == 1 ? c : traits_type::eof();
  }

 private:
  Send send_;
  std::string pending_;
  bool started_{false}, failed_{false};
};

}  // namespace

struct Server::Impl {
  class Session;
  using Route = std::function<json(const json&)>;
  using CsvRoute = std::function<void(const json&, std::ostream&)>;
  //! What a route costs: light ones (fk, ik, reach, a machine) run on a small pool of their own;
  //! heavy ones (teach, plan, simulate) take one of options.worker_threads workers and stop once
  //! they have used options.request_cpu_time, so that however many plans run, the light routes
  //! are still answered.
  enum class Work { Light, Heavy };
  struct PostRoute {
    Work work;
    Route route;   //!< answers JSON
    CsvRoute csv;  //!< or streams CSV, chunked
  };

  ServerOptions options;
  Admission admission;
  std::map<std::string, PostRoute> post_routes;
  std::map<std::string, std::pair<std::string_view, const char*>> assets;  //!< GET, by path
  std::mutex machines_mutex;
  std::map<std::string, std::string> machine_answers;  //!< GET /api/machines/{name}, by name
  std::optional<RequestGuard> guard;                   //!< set by bind()
  std::atomic<bool> stopping{false};
  // Destroyed in reverse: the pools' workers first (each finishes its job), then the connections.
  net::io_context io{1};
  tcp::acceptor acceptor{io};
  net::steady_timer accept_pause{io};
  WorkPool light{2, 256, false};
  WorkPool heavy;

  static int workers_of(const ServerOptions& options) {
    if (options.worker_threads > 0) return options.worker_threads;
    return static_cast<int>(
        std::clamp(std::thread::hardware_concurrency(), 1u, unsigned{max_default_workers}));
  }

  explicit Impl(ServerOptions chosen)
      : options(std::move(chosen)),
        admission(options.max_connections, options.max_connections_per_client),
        heavy(workers_of(options), options.max_queued, true) {
    assets = {
        {"/", {web_assets::index_html(), "text/html; charset=utf-8"}},
        {"/index.html", {web_assets::index_html(), "text/html; charset=utf-8"}},
        {"/app.js", {web_assets::app_js(), "text/javascript; charset=utf-8"}},
        {"/app.css", {web_assets::app_css(), "text/css; charset=utf-8"}},
        {"/api/schema/program", {schema_assets::program_schema(), "application/schema+json"}},
        {"/api/schema/machine", {schema_assets::machine_schema(), "application/schema+json"}}};
    const std::size_t max_samples = options.max_samples;
    post_routes = {{"/api/fk", {Work::Light, fk_answer, {}}},
                   {"/api/ik", {Work::Light, ik_answer, {}}},
                   {"/api/reach", {Work::Light, reach_answer, {}}},
                   {"/api/teach", {Work::Heavy, teach_answer, {}}},
                   {"/api/plan",
                    {Work::Heavy,
                     [max_samples](const json& body) { return plan_answer(body, max_samples); },
                     {}}},
                   {"/api/simulate",
                    {Work::Heavy,
                     [max_samples](const json& body) { return simulate_answer(body, max_samples); },
                     {}}},
                   {"/api/plan/setpoints.csv",
                    {Work::Heavy,
                     {},
                     [max_samples](const json& body, std::ostream& out) {
                       plan_table_csv(body, max_samples, out);
                     }}},
                   {"/api/simulate/tracking.csv",
                    {Work::Heavy, {}, [max_samples](const json& body, std::ostream& out) {
                       simulate_tracking_csv(body, max_samples, out);
                     }}}};
  }

  //! Runs `make` and answers with its text, or with {error} and the status the error earns.
  //! Nothing it throws leaves it: every request gets an answer.
  Answer answer(const std::function<std::string()>& make, Work work) const {
    try {
      try {
        std::optional<CpuBudget> budget;
        if (work == Work::Heavy) budget.emplace(options.request_cpu_time);
        return {200, make()};
      } catch (const DeadlineExceeded& error) {
        return error_answer(
            422,
            fmt::format("request: stopped at the server's deadline of {:g} s of CPU time per "
                        "request; `exmo plan`, `exmo simulate` and `exmo teach` have none",
                        error.budget().count() / 1e3),
            ErrorKind::Limit);
      } catch (const HttpError& error) {
        return error_answer(error.status, error.what(), error.kind);
      } catch (const std::exception& error) {
        const auto input = input_error(error);
        if (!input) return error_answer(500, fmt::format("internal error: {}", error.what()), {});
        return error_answer(input->fault == InputFault::Infeasible ? 422 : 400, input->message,
                            input->kind, input->context);
      } catch (...) {
        return error_answer(500, "internal error: an unknown exception", {});
      }
    } catch (...) {
      return {500, internal_error};
    }
  }

  Answer busy(const WorkPool& pool) const {
    Answer refused = error_answer(
        503,
        fmt::format("server busy: {} requests are being answered or waiting, the most it takes; "
                    "try again",
                    pool.capacity()),
        ErrorKind::Limit);
    refused.retry_after = true;
    return refused;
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

  void accept();
  void serve(const std::shared_ptr<Session>& session, const RequestHead& head, std::string body);
};

//! One connection, served on the I/O thread: each request's head and body are read against a
//! deadline of their own, its answer is computed on a pool, and written back here.
class Server::Impl::Session : public Connection, public std::enable_shared_from_this<Session> {
 public:
  Session(Impl& server, tcp::socket socket, std::string client)
      : server_(server),
        stream_(std::move(socket)),
        read_deadline_(stream_.get_executor()),
        client_(std::move(client)) {}
  ~Session() override {
    if (admitted_) server_.admission.release(client_, this);
  }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  void start() {
    admitted_ = true;
    read_head();
  }
  bool waiting() const override { return waiting_; }
  void close() override {
    net::post(stream_.get_executor(), [self = shared_from_this()] { self->stream_.close(); });
  }
  //! Over a connection cap: a 503 at once, and closed.
  void refuse() {
    Answer refused = error_answer(503, server_.admission.refusal_message(), ErrorKind::Limit);
    refused.retry_after = true;
    refused.close = true;
    respond(std::move(refused));
  }

  //! Writes `answer`, then reads the next request or closes. On the I/O thread.
  void respond(Answer answer) {
    auto response = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(answer.status), version_);
    response->set(http::field::content_type, answer.type);
    if (answer.asset) {
      response->set(http::field::cache_control, "no-cache");
      response->set("X-Content-Type-Options", "nosniff");
    }
    if (answer.retry_after) response->set(http::field::retry_after, "1");
    const bool close = answer.close || !keep_alive_ || server_.stopping;
    response->keep_alive(!close);
    response->body() = std::move(answer.body);
    response->prepare_payload();
    if (head_only_) response->body().clear();
    stream_.expires_after(server_.options.socket_timeout);
    http::async_write(stream_, *response,
                      [self = shared_from_this(), response, close, unread = answer.close](
                          beast::error_code ec, std::size_t) {
                        if (!ec) self->next(close, unread);
                      });
  }

  //! Sends `text` as a chunk of a streamed answer (its head first), from a worker, and waits
  //! until it is written; false when the connection is gone or the server stops.
  bool send_chunk(std::string text, bool last) {
    struct Pending {
      std::string text;
      std::promise<bool> written;
    };
    auto pending = std::make_shared<Pending>(Pending{std::move(text), {}});
    auto written = pending->written.get_future();
    net::post(stream_.get_executor(),
              [self = shared_from_this(), pending, last] { self->write_chunk(pending, last); });
    while (written.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      if (server_.stopping) return false;
    }
    return written.get();
  }

  //! A streamed answer failed after its head was sent: the client sees it cut short.
  void abort() {
    net::post(stream_.get_executor(), [self = shared_from_this()] {
      beast::error_code ignored;
      self->stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    });
  }

 private:
  void read_head() {
    waiting_ = true;
    parser_.emplace();
    parser_->header_limit(max_head_bytes);
    // The body's limit is checked once its framing is known (RequestGuard), naming it.
    parser_->body_limit(std::numeric_limits<std::uint64_t>::max());
    arm_read_deadline();
    http::async_read_header(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_head(ec); });
  }

  //! A read's deadline, for the whole of a request's head or body (not for each read). Its expiry
  //! cancels the read and leaves the socket open, so that the client is told why (tcp_stream's
  //! own expiry would close it).
  void arm_read_deadline() {
    timed_out_ = false;
    stream_.expires_never();
    read_deadline_.expires_after(server_.options.socket_timeout);
    read_deadline_.async_wait(
        [weak = weak_from_this(), generation = ++read_generation_](beast::error_code ec) {
          const auto self = weak.lock();
          if (ec || !self || self->read_generation_ != generation) return;
          self->timed_out_ = true;
          beast::error_code ignored;
          self->stream_.socket().cancel(ignored);
        });
  }
  void disarm_read_deadline() {
    ++read_generation_;
    read_deadline_.cancel();
  }

  //! The client went away, or the server closed the connection: nothing to answer.
  static bool connection_gone(const beast::error_code& ec) {
    return ec == http::error::end_of_stream || ec == http::error::partial_message ||
           ec == beast::error::timeout || ec.category() == net::error::get_system_category() ||
           ec.category() == net::error::get_misc_category();
  }

  void on_head(beast::error_code ec) {
    disarm_read_deadline();
    if (ec) {
      version_ = 11;
      // A kept-alive connection that sent nothing more is closed without a word.
      if (timed_out_ && buffer_.size() > 0) {
        return respond(unread(
            error_answer(400,
                         fmt::format("request: its line and headers were not complete within {} s",
                                     server_.options.socket_timeout.count()),
                         ErrorKind::Syntax)));
      }
      if (ec == http::error::header_limit) {
        const auto received = beast::buffers_to_string(buffer_.data());
        const bool line = received.find("\r\n") == std::string::npos;
        return respond(unread(
            error_answer(line ? 414 : 431,
                         fmt::format("request {}: longer than the server's limit of {} bytes",
                                     line ? "line" : "line and headers", max_head_bytes),
                         ErrorKind::Limit)));
      }
      return respond(unread(
          error_answer(400, fmt::format("request: not readable as HTTP/1.1 ({})", ec.message()),
                       ErrorKind::Syntax)));
    }
    waiting_ = false;
    const auto& request = parser_->get();
    version_ = request.version();
    keep_alive_ = request.keep_alive();
    head_.method = std::string(request.method_string());
    const std::string_view target(request.target().data(), request.target().size());
    head_.path = percent_decoded(target.substr(0, target.find('?')));
    head_.fields.clear();
    for (const auto& field : request) {
      std::string name(field.name_string());
      std::transform(name.begin(), name.end(), name.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      head_.fields.emplace(std::move(name), std::string(field.value()));
    }
    head_only_ = head_.method == "HEAD";
    std::optional<Refusal> refused;
    try {
      refused = server_.guard->refusal(head_);
    } catch (...) {
      refused = Refusal{500, "internal error", std::nullopt};
    }
    if (refused) {
      return respond(unread(error_answer(refused->status, refused->message, refused->kind)));
    }
    parser_->body_limit(server_.options.max_body_bytes);
    if (beast::iequals(request[http::field::expect], "100-continue")) {
      auto go_on =
          std::make_shared<http::response<http::empty_body>>(http::status::continue_, version_);
      return http::async_write(
          stream_, *go_on, [self = shared_from_this(), go_on](beast::error_code ec, std::size_t) {
            if (!ec) self->read_body();
          });
    }
    read_body();
  }

  void read_body() {
    arm_read_deadline();
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_body(ec); });
  }

  void on_body(beast::error_code ec) {
    disarm_read_deadline();
    if (ec && timed_out_) {
      return respond(unread(error_answer(
          400,
          fmt::format("{} {}: the request's body was not complete within {} s", head_.method,
                      head_.path, server_.options.socket_timeout.count()),
          ErrorKind::Syntax)));
    }
    if (ec == http::error::body_limit) {
      return respond(unread(error_answer(413, server_.guard->body_over_limit(), ErrorKind::Limit)));
    }
    if (ec) {
      if (connection_gone(ec)) return;
      return respond(unread(error_answer(
          400, fmt::format("request body: not readable ({})", ec.message()), ErrorKind::Syntax)));
    }
    server_.serve(shared_from_this(), head_, std::move(parser_->get().body()));
  }

  static Answer unread(Answer answer) {
    answer.close = true;
    return answer;
  }

  void next(bool close, bool unread) {
    if (!close) return read_head();
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    if (unread) drop_until_closed();
  }

  //! Reads and drops what the client still sends, for at most `linger` and max_dropped_bytes.
  void drop_until_closed() {
    stream_.expires_after(linger);
    stream_.async_read_some(net::buffer(drop_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t size) {
                              self->dropped_ += size;
                              if (!ec && self->dropped_ < max_dropped_bytes) {
                                self->drop_until_closed();
                              }
                            });
  }

  template <class Pending>
  void write_chunk(const std::shared_ptr<Pending>& pending, bool last) {
    const auto fail = [pending] { pending->written.set_value(false); };
    if (server_.stopping) return fail();
    if (!streaming_) {
      streaming_ = true;
      auto head = std::make_shared<http::response<http::empty_body>>(http::status::ok, version_);
      head->set(http::field::content_type, "text/csv; charset=utf-8");
      head->chunked(true);
      head->keep_alive(keep_alive_);
      auto serializer = std::make_shared<http::response_serializer<http::empty_body>>(*head);
      stream_.expires_after(server_.options.socket_timeout);
      return http::async_write_header(stream_, *serializer,
                                      [self = shared_from_this(), head, serializer, pending, last,
                                       fail](beast::error_code ec, std::size_t) {
                                        if (ec) return fail();
                                        self->write_chunk(pending, last);
                                      });
    }
    stream_.expires_after(server_.options.socket_timeout);
    const auto written = [self = shared_from_this(), pending, last](beast::error_code ec,
                                                                    std::size_t) {
      if (ec) return pending->written.set_value(false);
      if (!last) return pending->written.set_value(true);
      self->stream_.expires_after(self->server_.options.socket_timeout);
      net::async_write(self->stream_, http::make_chunk_last(),
                       [self, pending](beast::error_code ec, std::size_t) {
                         pending->written.set_value(!ec);
                         if (ec) return;
                         self->streaming_ = false;
                         self->next(!self->keep_alive_ || self->server_.stopping, false);
                       });
    };
    if (pending->text.empty()) return written({}, 0);
    net::async_write(stream_, http::make_chunk(net::buffer(pending->text)), written);
  }

  Impl& server_;
  beast::tcp_stream stream_;
  net::steady_timer read_deadline_;
  unsigned read_generation_{0};
  bool timed_out_{false};
  std::string client_;
  bool admitted_{false};
  std::atomic<bool> waiting_{true};
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  RequestHead head_;
  unsigned version_{11};
  bool keep_alive_{false};
  bool head_only_{false};
  bool streaming_{false};
  std::array<char, 4096> drop_{};
  std::size_t dropped_{0};
};

void Server::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
    if (ec) {
      // Out of descriptors, most likely: the connections waiting are accepted once some close.
      accept_pause.expires_after(std::chrono::milliseconds(50));
      return accept_pause.async_wait([this](beast::error_code) { accept(); });
    }
    beast::error_code ignored;
    // An answer's head and body may go in separate writes: with Nagle's algorithm, the body would
    // wait for the client's delayed acknowledgement (about 40 ms) on a kept-alive connection.
    socket.set_option(tcp::no_delay(true), ignored);
    std::string client = socket.remote_endpoint(ignored).address().to_string();
    auto session = std::make_shared<Session>(*this, std::move(socket), client);
    if (admission.admit(client, session)) {
      session->start();
    } else {
      session->refuse();
    }
    accept();
  });
}

void Server::Impl::serve(const std::shared_ptr<Session>& session, const RequestHead& head,
                         std::string body) {
  const auto reply = [this, session](Answer answer) {
    net::post(io, [session, answer = std::move(answer)]() mutable {
      session->respond(std::move(answer));
    });
  };
  if (head.method != "POST") {
    if (const auto asset = assets.find(head.path); asset != assets.end()) {
      Answer answer{200, std::string(asset->second.first), asset->second.second};
      answer.asset = true;
      return session->respond(std::move(answer));
    }
    if (head.path == "/api/machines") {
      return session->respond(answer([] { return json_text(json(preset_names())); }, Work::Light));
    }
    if (head.path == "/api/schema") {
      static const std::string schema = json_text(vocabulary_json());
      return session->respond({200, schema});
    }
    if (head.path.starts_with("/api/machines/") &&
        head.path.find('/', std::string_view("/api/machines/").size()) == std::string::npos) {
      const std::string name = head.path.substr(std::string_view("/api/machines/").size());
      if (!light.try_post([this, reply, name] {
            reply(answer([&] { return cached_machine(name); }, Work::Light));
          })) {
        session->respond(busy(light));
      }
      return;
    }
    return session->respond(error_answer(
        404, fmt::format("no such resource: {} {}", head.method, head.path), std::nullopt));
  }
  const PostRoute& route = post_routes.at(head.path);
  WorkPool& pool = route.work == Work::Heavy ? heavy : light;
  std::function<void()> job;
  if (route.route) {
    job = [this, reply, &route, body = std::move(body)] {
      reply(answer([&] { return json_text(route.route(parse_body(body))); }, route.work));
    };
  } else {
    job = [this, reply, session, &route, body = std::move(body)] {
      ChunkBuffer chunks([&session](std::string text, bool last) {
        return session->send_chunk(std::move(text), last);
      });
      std::ostream out(&chunks);
      const Answer answer = this->answer(
          [&] {
            route.csv(parse_body(body), out);
            if (!chunks.finish()) throw std::runtime_error("the client went away");
            return std::string();
          },
          route.work);
      if (!chunks.started()) {
        reply(answer);
      } else if (answer.status != 200) {
        session->abort();
      }
    };
  }
  if (!pool.try_post(std::move(job))) session->respond(busy(pool));
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Server::~Server() { stop(); }

int Server::bind() {
  Impl& impl = *impl_;
  const auto& options = impl.options;
  const auto refused = [&](const std::string& why) {
    return UsageError(fmt::format("--host {} --port {}: cannot listen there ({})", options.host,
                                  options.port, why),
                      ErrorContext::at_key("--port"));
  };
  beast::error_code ec;
  tcp::resolver resolver(impl.io);
  const auto endpoints =
      resolver.resolve(options.host, std::to_string(options.port),
                       tcp::resolver::passive | tcp::resolver::numeric_service, ec);
  if (ec || endpoints.empty()) throw refused(ec ? ec.message() : "no such address");
  const tcp::endpoint endpoint = *endpoints.begin();
  impl.acceptor.open(endpoint.protocol(), ec);
  // SO_REUSEADDR only: a restart may bind while old connections linger, but a second server on
  // the same port fails.
  if (!ec) impl.acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) impl.acceptor.bind(endpoint, ec);
  if (!ec) impl.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw refused("the port is in use, or the address is not this machine's");
  const int port = impl.acceptor.local_endpoint().port();
  std::set<std::string> post_paths;
  for (const auto& [path, route] : impl.post_routes) post_paths.insert(path);
  impl.guard.emplace(options.host, port, std::move(post_paths), options.max_body_bytes);
  // Each connection holds a descriptor: let the process have enough for the cap.
  rlimit files{};
  if (getrlimit(RLIMIT_NOFILE, &files) == 0) {
    const auto wanted = static_cast<rlim_t>(options.max_connections) + 256;
    if (files.rlim_cur < wanted) {
      files.rlim_cur = std::min(wanted, files.rlim_max);
      setrlimit(RLIMIT_NOFILE, &files);
    }
  }
  impl.accept();
  return port;
}

void Server::run() { impl_->io.run(); }

void Server::stop() {
  impl_->stopping = true;
  net::post(impl_->io, [impl = impl_.get()] {
    beast::error_code ignored;
    impl->acceptor.close(ignored);
  });
  impl_->io.stop();
}

}  // namespace exmo::app
