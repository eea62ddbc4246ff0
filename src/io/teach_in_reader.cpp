#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <numbers>
#include <optional>
#include <string_view>

#include "exmo/io/recording_csv.hpp"
#include "io/method_readers.hpp"

namespace exmo {
namespace {

//! The columns a recording must have, in the order of its triples (time first).
constexpr std::array<std::string_view, 4> recording_columns{"t", "boom", "arm", "bucket"};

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

namespace {

//! A recording given in the program as columns, {t: [...], boom: [...], arm: [...], bucket: [...]}
//! in SI, checked as a CSV's rows are; errors name the key and index ("recording.bucket[12]").
Recording read_inline_recording(const YamlReader& reader, const YAML::Node& node, Space space,
                                double sample_time, const Kinematics& kinematics) {
  reader.expect_keys(node, "recording", {"t", "boom", "arm", "bucket"}, {});
  const std::size_t rows = node["t"].IsSequence() ? node["t"].size() : 0;
  for (const std::string_view column : recording_columns) {
    const std::string key = fmt::format("recording.{}", column);
    const YAML::Node values = node[std::string(column)];
    if (!values.IsSequence() || values.size() != rows || rows < 2) {
      reader.fail(values, key,
                  fmt::format("expected a list of numbers as long as recording.t's, with at least "
                              "2 samples (t has {})",
                              rows));
    }
  }
  Recording recording;
  const Dimension dimension = space == Space::Cylinders ? Dimension::Length : Dimension::Angle;
  for (std::size_t k = 0; k < rows; ++k) {
    const auto value = [&](std::string_view column, Dimension of) {
      return reader.quantity(node[std::string(column)][k],
                             fmt::format("recording.{}[{}]", column, k), of);
    };
    const double t = value("t", Dimension::Time);
    const Vec3 point(value("boom", dimension), value("arm", dimension), value("bucket", dimension));
    if (const auto fault = next_sample_fault(recording, t, point, space, sample_time, kinematics)) {
      reader.fail(node[fault->column][k], fmt::format("recording.{}[{}]", fault->column, k),
                  fault->message);
    }
    recording.times.push_back(t);
    recording.positions.push_back(point);
  }
  return recording;
}

}  // namespace

TeachInProgram read_teach_in(const YamlReader& reader, const YAML::Node& root,
                             const Kinematics& kinematics,
                             const std::filesystem::path& base_directory) {
  reader.expect_keys(root, "", {"machine", "method", "recording"},
                     {"sample_time", "limits", "faults", "simulation", "space", "decimate",
                      "tolerance", "close_cycle"});
  TeachInProgram teach_in;
  teach_in.space = read_space(reader, root, kinematics.machine());
  if (root["decimate"]) teach_in.decimate = reader.positive_integer(root["decimate"], "decimate");
  if (root["tolerance"]) {
    if (root["decimate"]) {
      reader.fail(root["tolerance"], "tolerance",
                  "give decimate (every N-th sample) or tolerance (the nodes a deviation needs), "
                  "not both");
    }
    teach_in.tolerance = reader.positive(root["tolerance"], "tolerance", Dimension::Length);
  }
  if (const YAML::Node node = root["close_cycle"]) {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      reader.fail(node, "close_cycle", "expected true or false");
    }
    teach_in.close_cycle = value;
  }
  const double sample_time =
      root["sample_time"] ? reader.positive(root["sample_time"], "sample_time", Dimension::Time)
                          : Program{}.sample_time;
  const YAML::Node recording = root["recording"];
  if (recording.IsMap()) {
    const Recording table =
        read_inline_recording(reader, recording, teach_in.space, sample_time, kinematics);
    teach_in.times = table.times;
    teach_in.positions = table.positions;
    return teach_in;
  }
  teach_in.recording = base_directory / reader.string(recording, "recording");
  std::ifstream in(teach_in.recording);
  if (!in) {
    reader.fail(recording, "recording", fmt::format("cannot open {}", teach_in.recording.string()));
  }
  try {
    Recording table = read_recording_csv(in, teach_in.recording.string(), teach_in.space,
                                         sample_time, kinematics);
    teach_in.times = std::move(table.times);
    teach_in.positions = std::move(table.positions);
  } catch (const ProgramError& error) {
    reader.fail(recording, "recording", error.what());
  }
  return teach_in;
}

void write_recording_csv(const Recording& recording, std::ostream& out) {
  out << "t,boom,arm,bucket\n";
  for (std::size_t k = 0; k < recording.times.size(); ++k) {
    const Vec3& p = recording.positions[k];
    out << fmt::format("{:.4f},{:.6f},{:.6f},{:.6f}\n", recording.times[k], p[0], p[1], p[2]);
  }
}

}  // namespace exmo
