// Which errors are the user's: the one place where the CLI (exit code 2) and the server (a 4xx
// status) decide that an exception was caused by the input rather than by exmo (exit code 1, 500).
#pragma once

#include <exception>
#include <optional>
#include <string>

#include "exmo/core/error.hpp"

namespace exmo::app {

//! Bad input from the user that no library call rejected: an argument, a field of a request.
//! `key` names it (`--cylinders`, `program.points`).
struct UsageError : Error {
  explicit UsageError(const std::string& message, ErrorContext context = {},
                      ErrorKind kind = ErrorKind::Value)
      : Error(kind, message, std::move(context)) {}
};

//! How bad input failed: it could not be read (a file, a field), or it was read and cannot be
//! planned (a limit that no table within it can meet).
enum class InputFault { Unreadable, Infeasible };

//! The message, kind and place of an error the input caused, or nothing for an internal error.
//! The message is the exception's own: it names the input and the limit it broke.
struct InputError {
  InputFault fault{InputFault::Unreadable};
  std::string message;
  ErrorKind kind{ErrorKind::Value};
  ErrorContext context;
};
std::optional<InputError> input_error(const std::exception& error);

}  // namespace exmo::app
