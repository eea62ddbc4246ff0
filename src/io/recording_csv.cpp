#include "exmo/io/recording_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <istream>
#include <optional>
#include <ostream>
#include <string_view>
#include <vector>

#include "csv.hpp"
#include "exmo/io/program_file.hpp"

namespace exmo {

using detail::csv_number;

Recording read_recording_csv(std::istream& in, const std::string& origin, Space space,
                             const Kinematics& kinematics) {
  const auto fail = [&](int line, std::string_view column, const std::string& message) {
    throw ProgramError(column.empty()
                           ? fmt::format("{}:{}: {}", origin, line, message)
                           : fmt::format("{}:{}: {}: {}", origin, line, column, message));
  };
  detail::CsvReader reader(in);
  std::vector<std::string> fields;
  int line = 0;
  std::array<std::size_t, 4> position{};  // the field index of each required column
  std::size_t header_fields = 0;
  bool header = false;
  Recording recording;
  std::vector<int> lines;  // the line of each row, for a gap found once all are read
  int blank_line = 0;      // the first blank line after the header: only trailing ones may be blank
  while (reader.next(fields)) {
    line = reader.line();
    if (fields.empty()) {
      if (header && blank_line == 0) blank_line = line;
      continue;
    }
    if (blank_line > 0) {
      fail(blank_line, "", "a blank line inside the recording (every row is one sample)");
    }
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
      const std::string& field = fields[position[c]];
      const std::optional<double> value = csv_number(field);
      if (!value)
        fail(line, recording_columns[c], fmt::format("'{}' is not a finite number", field));
      values[c] = *value;
    }
    const double t = values[0];
    const Vec3 point(values[1], values[2], values[3]);
    if (const auto fault = next_sample_fault(recording, t, point, space, kinematics)) {
      fail(line, fault->column, fault->message);
    }
    recording.times.push_back(t);
    recording.positions.push_back(point);
    lines.push_back(line);
  }
  if (!header)
    fail(std::max(line, 1), "", "the recording is empty (expected a header t,boom,arm,bucket)");
  if (recording.times.size() < 2) {
    fail(line, "",
         fmt::format("a recording needs at least 2 rows of samples, got {}",
                     recording.times.size()));
  }
  if (const auto gap = recording_gap(recording.times)) fail(lines[gap->row], "t", gap->message);
  return recording;
}

void write_recording_csv(const Recording& recording, std::ostream& out) {
  out << "t,boom,arm,bucket\n";
  std::string row;
  for (std::size_t k = 0; k < recording.times.size(); ++k) {
    row.clear();
    detail::append_csv_number(row, recording.times[k], detail::csv_time_decimals);
    for (const double position : recording.positions[k]) {
      row += ',';
      detail::append_csv_number(row, position, detail::csv_si_decimals);
    }
    row += '\n';
    out << row;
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
