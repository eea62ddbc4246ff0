// A server for the tests: on a free port of 127.0.0.1, serving from its own thread for the
// test's lifetime.
#pragma once

#include <chrono>
#include <thread>

#include "http_client.hpp"
#include "server.hpp"

class Served {
 public:
  explicit Served(exmo::app::ServerOptions options = {})
      : server_([&] {
          options.port = 0;
          return options;
        }()) {
    port_ = server_.bind();
    thread_ = std::thread([this] { server_.run(); });
  }
  ~Served() {
    server_.stop();
    thread_.join();
  }
  Served(const Served&) = delete;
  Served& operator=(const Served&) = delete;

  int port() const { return port_; }
  //! A client of it; the default read timeout leaves room for a sanitized build, which
  //! rasterizes the workspace slowly.
  HttpClient client(std::chrono::seconds timeout = std::chrono::seconds(120)) const {
    return HttpClient("127.0.0.1", port_, timeout);
  }

 private:
  exmo::app::Server server_;
  int port_{0};
  std::thread thread_;
};
