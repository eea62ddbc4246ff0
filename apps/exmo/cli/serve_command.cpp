// exmo serve: the web desk and its JSON API (docs/web.md).
#include <fmt/format.h>

#include <cstdio>
#include <memory>

#include "cli/commands.hpp"
#include "server.hpp"

namespace exmo::cli {

Command add_serve(CLI::App& app) {
  auto options = std::make_shared<app::ServerOptions>();
  auto* serve = app.add_subcommand("serve", "the web desk and its JSON API (docs/web.md)");
  serve->add_option("--port", options->port, "TCP port; 0 picks a free one")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  serve->add_option("--host", options->host, "address to bind")->capture_default_str();
  return {serve, [options] {
            app::Server server(*options);
            const int port = server.bind();
            fmt::print("exmo serve: http://{}:{}/\n", options->host, port);
            std::fflush(stdout);
            server.run();
          }};
}

}  // namespace exmo::cli
