#include <fmt/format.h>

#include <memory>
#include <stdexcept>

#include "cli/commands.hpp"
#include "errors.hpp"

namespace exmo::cli {
namespace {

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma - start));
    if (comma == std::string::npos) return parts;
    start = comma + 1;
  }
}

}  // namespace

std::vector<double> parse_list(const std::string& option, const std::string& text,
                               std::size_t count, Dimension dimension) {
  const auto parts = split(text);
  if (parts.size() != count) {
    throw app::UsageError(fmt::format("{}: expected {} comma-separated values, got {} in '{}'",
                                      option, count, parts.size(), text),
                          ErrorContext::at_key(option));
  }
  std::vector<double> values;
  for (const auto& part : parts) {
    try {
      values.push_back(parse_quantity(part, dimension));
    } catch (const std::invalid_argument& error) {
      throw app::UsageError(fmt::format("{}: {}", option, error.what()),
                            ErrorContext::at_key(option));
    }
  }
  return values;
}

Vec3 parse_triple(const std::string& option, const std::string& text, Dimension dimension) {
  const auto values = parse_list(option, text, 3, dimension);
  return Vec3(values[0], values[1], values[2]);
}

std::optional<Vec3> current_position(const Program& program, const std::string& text) {
  if (text.empty()) return std::nullopt;
  const Vec3 current =
      parse_triple("--current", text,
                   program.space() == Space::Cylinders ? Dimension::Length : Dimension::Angle);
  // On a machine imported from URDF, joint values are the URDF's joint positions.
  if (program.space() == Space::Joints && in_urdf_positions(program.machine)) {
    return angles_from_urdf(program.machine, current);
  }
  return current;
}

void write_out_folder(const std::string& directory,
                      const std::function<void(OutputFolder&)>& fill) {
  const auto named = [&](const std::exception& error) {
    return app::UsageError(
        fmt::format("--out {}: {}", directory.empty() ? "\"\"" : directory, error.what()),
        ErrorContext::at_key("--out"));
  };
  std::unique_ptr<OutputFolder> folder;
  try {
    folder = std::make_unique<OutputFolder>(directory);
  } catch (const Error& error) {  // a folder a run must not replace: `.`, someone else's
    throw named(error);
  } catch (const std::runtime_error& error) {
    throw named(error);
  }
  try {
    fill(*folder);
    folder->commit();
  } catch (const std::runtime_error& error) {  // the file system's: full, read-only, not a folder
    throw named(error);
  }
}

}  // namespace exmo::cli
