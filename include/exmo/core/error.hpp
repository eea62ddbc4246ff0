// The one error type of exmo: every error a user can cause is an exmo::Error, which says what
// kind of fault it is, which input it was (the key path, `points[1].x`, and where known the file
// and line), and the value and the limit it broke. The message is the one line the CLI prints;
// the fields are for a program that places the error (the desk, a script).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace exmo {

//! What kind of fault an input has. The first four mean the input cannot be read as given (the
//! server answers 400), the last two that it was read but no motion within the limits does what
//! it asks (422).
enum class ErrorKind {
  Syntax,       //!< not YAML, JSON or CSV, or a file that cannot be opened
  Key,          //!< an unknown, missing or mistyped key
  Value,        //!< a value outside what its key allows (a negative time, min ≥ max, a unit)
  Unsupported,  //!< a valid input this machine or method cannot do
  Unreachable,  //!< a position outside the workspace or a stroke
  Limit         //!< a motion that breaks a speed, acceleration, pump or size limit
};
std::string_view name(ErrorKind kind);
//! Whether the input was read and is infeasible (Unreachable, Limit) rather than unreadable.
bool is_infeasible(ErrorKind kind);

//! The name nearest `typed` by edit distance (Levenshtein), when it is near enough to be a typo
//! of it: at most a third of the letters of the longer differ, and at least one; empty otherwise.
//! For an unknown key's "did you mean".
std::string_view nearest_name(std::string_view typed, const std::vector<std::string_view>& names);

//! Where an error lies in its input, and what broke which limit; every field is optional.
struct ErrorContext {
  std::string key;              //!< the key path, `cylinders.bucket.min_length`; empty: none
  std::string file;             //!< the file (or origin, "program") it came from; empty: none
  int line{0};                  //!< 1-based line in `file`; 0 when not known
  std::optional<double> value;  //!< the value at fault, SI
  std::optional<double> limit;  //!< the limit it broke, SI

  static ErrorContext at_key(std::string key) {
    ErrorContext context;
    context.key = std::move(key);
    return context;
  }
  static ErrorContext in_file(std::string file, int line = 0, std::string key = {}) {
    ErrorContext context;
    context.file = std::move(file);
    context.line = line;
    context.key = std::move(key);
    return context;
  }
  static ErrorContext of_value(double value, double limit) {
    ErrorContext context;
    context.value = value;
    context.limit = limit;
    return context;
  }
};

//! An error the user's input caused. It is a std::invalid_argument, so that a caller that only
//! asks whether the input was at fault can catch that.
class Error : public std::invalid_argument {
 public:
  Error(ErrorKind kind, const std::string& message, ErrorContext context = {})
      : std::invalid_argument(message), kind_(kind), context_(std::move(context)) {}

  ErrorKind kind() const { return kind_; }
  const ErrorContext& context() const { return context_; }
  const std::string& key() const { return context_.key; }
  const std::string& file() const { return context_.file; }
  int line() const { return context_.line; }

 private:
  ErrorKind kind_;
  ErrorContext context_;
};

}  // namespace exmo
