#include "exmo/io/recording_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <istream>
#include <numbers>
#include <optional>
#include <ostream>
#include <string_view>
#include <vector>

#include "csv.hpp"
#include "exmo/core/error.hpp"
#include "exmo/core/units.hpp"
#include "exmo/io/program_file.hpp"

namespace exmo {
namespace {

//! A header field: its column's name, and the factor to SI of the unit it gives in brackets or
//! parentheses (`t [s]`, `boom (mm)`), 1 without one.
struct HeaderField {
  std::string name;
  std::string unit;
  double to_si{1.0};
};

HeaderField header_field(const std::string& field) {
  const std::size_t open = field.find_first_of("[(");
  if (open == std::string::npos) return {field, "", 1.0};
  const char close = field[open] == '[' ? ']' : ')';
  const std::size_t end = field.find(close, open);
  std::string name = field.substr(0, open);
  name.erase(name.find_last_not_of(" \t") + 1);
  return {name, field.substr(open + 1, end == std::string::npos ? end : end - open - 1), 1.0};
}

//! A hint for a row whose positions, in columns that give no unit, are out of reach as m (rad)
//! but within reach as mm (degrees): what a recording in mm read as m looks like.
std::string unit_hint(const RecordingFault& fault, double t, const Vec3& point,
                      const std::array<HeaderField, 4>& columns, Space space,
                      const Kinematics& kinematics) {
  const auto column = std::find(recording_columns.begin(), recording_columns.end(), fault.column);
  if (column == recording_columns.begin() || column == recording_columns.end()) return "";
  const auto c = static_cast<std::size_t>(column - recording_columns.begin());
  if (!columns[c].unit.empty()) return "";
  const bool cylinders = space == Space::Cylinders;
  Vec3 scaled = point;
  for (int i = 0; i < 3; ++i) {
    if (columns[i + 1].unit.empty()) scaled[i] *= cylinders ? 1e-3 : std::numbers::pi / 180.0;
  }
  if (next_sample_fault(Recording{}, t, scaled, space, kinematics)) return "";
  const char* unit = cylinders ? "mm" : "deg";
  return fmt::format(
      "; did you mean {:g} {}? A column whose header gives no unit is in {}: name it `{} [{}]`",
      point[static_cast<int>(c) - 1], unit, cylinders ? "m" : "rad", fault.column, unit);
}

}  // namespace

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
  std::array<HeaderField, 4> columns;     // each required column's unit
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
      std::vector<HeaderField> named;
      for (const std::string& field : fields) named.push_back(header_field(field));
      const auto is = [](std::string_view name) {
        return [name](const HeaderField& field) { return field.name == name; };
      };
      for (std::size_t c = 0; c < recording_columns.size(); ++c) {
        const auto found = std::find_if(named.begin(), named.end(), is(recording_columns[c]));
        if (found == named.end()) {
          fail(line, recording_columns[c],
               fmt::format("missing column (the header must name t, boom, arm and bucket; it "
                           "names {})",
                           fmt::join(fields, ", ")));
        }
        if (std::find_if(found + 1, named.end(), is(recording_columns[c])) != named.end()) {
          fail(line, recording_columns[c], "the column is named twice in the header");
        }
        position[c] = static_cast<std::size_t>(found - named.begin());
        columns[c] = *found;
        if (!columns[c].unit.empty()) {
          const Dimension dimension = c == 0                      ? Dimension::Time
                                      : space == Space::Cylinders ? Dimension::Length
                                                                  : Dimension::Angle;
          try {
            columns[c].to_si = parse_quantity("1 " + columns[c].unit, dimension);
          } catch (const Error& error) {
            fail(line, recording_columns[c],
                 fmt::format("header `{}`: {}", fields[position[c]], error.what()));
          }
        }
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
      const std::optional<double> value = reader.number(field);
      if (!value)
        fail(line, recording_columns[c], fmt::format("'{}' is not a finite number", field));
      values[c] = *value * columns[c].to_si;
    }
    const double t = values[0];
    const Vec3 point(values[1], values[2], values[3]);
    if (const auto fault = next_sample_fault(recording, t, point, space, kinematics)) {
      fail(line, fault->column,
           fault->message + unit_hint(*fault, t, point, columns, space, kinematics));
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
                                  int decimate, const std::string& recorded_from,
                                  const std::string& fences_file) {
  // Double-quoted, so that a path with ": " or "#" in it stays one YAML string.
  std::string quoted;
  for (const char c : fences_file) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  const std::string fences = fences_file.empty() ? "" : fmt::format("fences: \"{}\"\n", quoted);
  return fmt::format(
      "# Recorded by `exmo teach` from {}: the operator drove the valves, the sensors were\n"
      "# sampled every 10 ms. Reproduce it with `exmo simulate teach-in.yaml --out DIR`.\n"
      "machine: {}\nmethod: teach_in\nrecording: {}\ndecimate: {}\nclose_cycle: true\n{}",
      recorded_from, machine, recording_file, decimate, fences);
}

}  // namespace exmo
