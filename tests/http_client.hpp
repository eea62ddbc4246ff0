// An HTTP/1.1 client for the server tests, over Boost.Beast: one request at a time, each within
// a deadline, on a new connection or (with keep_alive) on the one before.
#pragma once

// Boost 1.74's Asio uses std::exchange without including <utility>.
#include <utility>
//
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>

//! Header fields of a request.
using HttpHeaders = std::multimap<std::string, std::string>;

struct HttpResponse {
  int status{0};
  std::string body;
  boost::beast::http::fields fields;

  bool has_header(const std::string& name) const { return fields.count(name) > 0; }
  std::string get_header_value(const std::string& name) const {
    const auto found = fields.find(name);
    return found == fields.end() ? std::string() : std::string(found->value());
  }
};

//! An answer, or why there was none.
class HttpResult {
 public:
  HttpResult(HttpResponse response) : response_(std::move(response)) {}
  HttpResult(std::string error) : error_(std::move(error)) {}
  explicit operator bool() const { return response_.has_value(); }
  const HttpResponse* operator->() const { return &*response_; }
  const HttpResponse& operator*() const { return *response_; }
  //! Why there is no answer: the connection's error, or the deadline.
  const std::string& error() const { return error_; }

 private:
  std::optional<HttpResponse> response_;
  std::string error_;
};

class HttpClient {
 public:
  //! `timeout`: how long a whole request may take, from connecting to the answer's last byte.
  HttpClient(std::string host, int port, std::chrono::seconds timeout = std::chrono::seconds(120))
      : host_(std::move(host)),
        port_(port),
        timeout_(timeout),
        io_(std::make_unique<boost::asio::io_context>()) {}
  void set_keep_alive(bool keep) { keep_alive_ = keep; }

  HttpResult Get(const std::string& path, const HttpHeaders& headers = {}) {
    return send(boost::beast::http::verb::get, path, headers, {}, {});
  }
  HttpResult Delete(const std::string& path) {
    return send(boost::beast::http::verb::delete_, path, {}, {}, {});
  }
  HttpResult Post(const std::string& path, const std::string& body, const std::string& type) {
    return send(boost::beast::http::verb::post, path, {}, body, type);
  }
  HttpResult Post(const std::string& path, const HttpHeaders& headers, const std::string& body,
                  const std::string& type) {
    return send(boost::beast::http::verb::post, path, headers, body, type);
  }

 private:
  HttpResult send(boost::beast::http::verb method, const std::string& path,
                  const HttpHeaders& headers, const std::string& body, const std::string& type) {
    namespace http = boost::beast::http;
    http::request<http::string_body> request(method, path, 11);
    request.set(http::field::host, host_ + ":" + std::to_string(port_));
    for (const auto& [name, value] : headers) request.insert(name, value);
    if (method == http::verb::post) {
      request.set(http::field::content_type, type);
      request.body() = body;
    }
    request.keep_alive(keep_alive_);
    request.prepare_payload();
    boost::beast::error_code ec;
    if (!stream_ || !keep_alive_) {
      stream_ = std::make_unique<boost::beast::tcp_stream>(*io_);
      stream_->expires_after(timeout_);
      stream_->connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address(host_),
                                                      static_cast<unsigned short>(port_)),
                       ec);
      if (!ec) stream_->socket().set_option(boost::asio::ip::tcp::no_delay(true), ec);
    }
    // The synchronous calls run through the io_context, so that the deadline holds for them.
    HttpResponse answer;
    http::response_parser<http::string_body> parser;
    parser.body_limit(std::numeric_limits<std::uint64_t>::max());
    if (!ec) {
      stream_->expires_after(timeout_);
      http::async_write(*stream_, request, [&](boost::beast::error_code e, std::size_t) {
        ec = e;
        if (!ec) {
          http::async_read(*stream_, buffer_, parser,
                           [&](boost::beast::error_code e, std::size_t) { ec = e; });
        }
      });
      io_->restart();
      io_->run();
    }
    if (ec) {
      stream_.reset();
      return HttpResult(ec.message());
    }
    auto response = parser.release();
    answer.status = static_cast<int>(response.result_int());
    answer.body = std::move(response.body());
    answer.fields = std::move(static_cast<http::fields&>(response));
    if (!response.keep_alive()) stream_.reset();
    return HttpResult(std::move(answer));
  }

  std::string host_;
  int port_;
  std::chrono::seconds timeout_;
  bool keep_alive_{false};
  // Behind pointers, so that a client can move.
  std::unique_ptr<boost::asio::io_context> io_;
  std::unique_ptr<boost::beast::tcp_stream> stream_;
  boost::beast::flat_buffer buffer_;
};
