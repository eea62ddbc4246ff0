#include "exmo/io/recording_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <istream>
#include <optional>
#include <ostream>
#include <string_view>
#include <vector>

#include "exmo/io/program_file.hpp"

namespace exmo {
namespace {

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

std::optional<double> parse_number(std::string_view field) {
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  double value = 0.0;
  const char* end = field.data() + field.size();
  const auto [stop, error] = std::from_chars(field.data(), end, value);
  if (field.empty() || error != std::errc() || stop != end || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

}  // namespace

Recording read_recording_csv(std::istream& in, const std::string& origin, Space space,
                             double sample_time, const Kinematics& kinematics) {
  const auto fail = [&](int line, std::string_view column, const std::string& message) {
    throw ProgramError(column.empty()
                           ? fmt::format("{}:{}: {}", origin, line, message)
                           : fmt::format("{}:{}: {}: {}", origin, line, column, message));
  };
  std::string text;
  int line = 0;
  std::array<std::size_t, 4> position{};  // the field index of each required column
  std::size_t header_fields = 0;
  bool header = false;
  Recording recording;
  int blank_line = 0;  // the first blank line after the header: only trailing ones may be blank
  while (std::getline(in, text)) {
    ++line;
    if (trim(text).empty()) {
      if (header && blank_line == 0) blank_line = line;
      continue;
    }
    if (blank_line > 0) {
      fail(blank_line, "", "a blank line inside the recording (every row is one sample)");
    }
    const std::vector<std::string_view> fields = split_fields(text);
    if (!header) {
      header = true;
      header_fields = fields.size();
      for (std::size_t c = 0; c < recording_columns.size(); ++c) {
        const auto found = std::find(fields.begin(), fields.end(), recording_columns[c]);
        if (found == fields.end()) {
          fail(line, recording_columns[c],
               "missing column (the header must name t, boom, arm and bucket)");
        }
        if (std::find(found + 1, fields.end(), recording_columns[c]) != fields.end()) {
          fail(line, recording_columns[c], "the column is named twice in the header");
        }
        position[c] = static_cast<std::size_t>(found - fields.begin());
      }
      continue;
    }
    if (fields.size() > header_fields) {
      fail(line, fmt::format("column {}", header_fields + 1),
           fmt::format("the row has {} fields, the header {}", fields.size(), header_fields));
    }
    std::array<double, 4> values{};
    for (std::size_t c = 0; c < recording_columns.size(); ++c) {
      if (position[c] >= fields.size()) {
        fail(line, recording_columns[c],
             fmt::format("missing value (the row has {} fields, the header {})", fields.size(),
                         header_fields));
      }
      const std::string_view field = fields[position[c]];
      const std::optional<double> value = parse_number(field);
      if (!value)
        fail(line, recording_columns[c], fmt::format("'{}' is not a finite number", field));
      values[c] = *value;
    }
    const double t = values[0];
    const Vec3 point(values[1], values[2], values[3]);
    if (const auto fault = next_sample_fault(recording, t, point, space, sample_time, kinematics)) {
      fail(line, fault->column, fault->message);
    }
    recording.times.push_back(t);
    recording.positions.push_back(point);
  }
  if (!header)
    fail(std::max(line, 1), "", "the recording is empty (expected a header t,boom,arm,bucket)");
  if (recording.times.size() < 2) {
    fail(line, "",
         fmt::format("a recording needs at least 2 rows of samples, got {}",
                     recording.times.size()));
  }
  return recording;
}

void write_recording_csv(const Recording& recording, std::ostream& out) {
  out << "t,boom,arm,bucket\n";
  for (std::size_t k = 0; k < recording.times.size(); ++k) {
    const Vec3& p = recording.positions[k];
    out << fmt::format("{:.4f},{:.6f},{:.6f},{:.6f}\n", recording.times[k], p[0], p[1], p[2]);
  }
}

std::string teach_in_program_yaml(const std::string& machine, const std::string& recording_file,
                                  int decimate, const std::string& recorded_from) {
  return fmt::format(
      "# Recorded by `exmo teach` from {}: the operator drove the valves, the sensors were\n"
      "# sampled every 10 ms. Reproduce it with `exmo simulate teach-in.yaml --out DIR`.\n"
      "machine: {}\nmethod: teach_in\nrecording: {}\ndecimate: {}\nclose_cycle: true\n",
      recorded_from, machine, recording_file, decimate);
}

}  // namespace exmo
