#include "errors.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <ios>
#include <new>
#include <nlohmann/json.hpp>

namespace exmo::app {

std::optional<InputError> input_error(const std::exception& error) {
  if (const auto* input = dynamic_cast<const Error*>(&error)) {
    return InputError{
        is_infeasible(input->kind()) ? InputFault::Infeasible : InputFault::Unreadable,
        input->what(), input->kind(), input->context()};
  }
  // The library bounds its tables and searches before it allocates; memory can still run out
  // for a machine smaller than those bounds assume, and that too is the size the input asked.
  if (dynamic_cast<const std::bad_alloc*>(&error)) {
    return InputError{InputFault::Infeasible,
                      "out of memory: the input asks for more than this computer can hold; "
                      "shorten the motion or lengthen sample_time",
                      ErrorKind::Limit,
                      {}};
  }
  // A path the input named that cannot be looked at: too long, a loop of links, no permission.
  if (const auto* file = dynamic_cast<const std::filesystem::filesystem_error*>(&error)) {
    const std::string path = file->path1().string();
    const std::string shown = path.size() > 80 ? path.substr(0, 60) + "…" : path;
    return InputError{
        InputFault::Unreadable,
        fmt::format("{}: {}", shown.empty() ? "a file" : shown, file->code().message()),
        ErrorKind::Syntax, ErrorContext::in_file(path)};
  }
  // A stream that failed while reading a file the input named (an input/output error).
  if (dynamic_cast<const std::ios_base::failure*>(&error)) {
    return InputError{InputFault::Unreadable,
                      fmt::format("an input file could not be read: {}", error.what()),
                      ErrorKind::Syntax,
                      {}};
  }
  // JSON text the apps read themselves: not JSON, or a number past a double (1e999).
  const bool unparsable = dynamic_cast<const nlohmann::json::parse_error*>(&error) != nullptr;
  if (unparsable || dynamic_cast<const nlohmann::json::out_of_range*>(&error)) {
    const std::string_view what = error.what();
    return InputError{InputFault::Unreadable,
                      fmt::format("JSON: {}", what.empty() ? "not valid JSON" : what),
                      unparsable ? ErrorKind::Syntax : ErrorKind::Value,
                      {}};
  }
  return std::nullopt;
}

}  // namespace exmo::app
