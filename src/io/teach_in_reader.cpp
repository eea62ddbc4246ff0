#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <string_view>

#include "exmo/io/recording_csv.hpp"
#include "io/method_readers.hpp"

namespace exmo {

namespace {

//! A recording given in the program as columns, {t: [...], boom: [...], arm: [...], bucket: [...]}
//! in SI, checked as a CSV's rows are; errors name the key and index ("recording.bucket[12]").
Recording read_inline_recording(const YamlReader& reader, const YAML::Node& node, Space space,
                                const Kinematics& kinematics) {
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
    if (const auto fault = next_sample_fault(recording, t, point, space, kinematics)) {
      reader.fail(node[fault->column][k], fmt::format("recording.{}[{}]", fault->column, k),
                  fault->message);
    }
    recording.times.push_back(t);
    recording.positions.push_back(point);
  }
  if (const auto gap = recording_gap(recording.times)) {
    reader.fail(node["t"][gap->row], fmt::format("recording.t[{}]", gap->row), gap->message);
  }
  return recording;
}

}  // namespace

TeachInProgram read_teach_in(const YamlReader& reader, const YAML::Node& root,
                             const Kinematics& kinematics,
                             const std::filesystem::path& base_directory) {
  reader.expect_keys(
      root, "", {"machine", "method", "recording"},
      {"sample_time", "limits", "utilization", "faults", "simulation", "control",
                      "fences", "fence_margin", "guard", "space",
       "decimate", "tolerance", "close_cycle", "reproduce", "node_tolerance"});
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
  if (root["reproduce"]) {
    const std::string reproduce = reader.string(root["reproduce"], "reproduce");
    if (reproduce != "cubic" && reproduce != "linear") {
      reader.fail(root["reproduce"], "reproduce",
                  fmt::format("expected cubic or linear, got '{}'", reproduce));
    }
    if (reproduce == "linear") teach_in.reproduce = TeachInReproduce::Linear;
  }
  if (const YAML::Node node = root["node_tolerance"]) {
    if (teach_in.reproduce != TeachInReproduce::Linear) {
      reader.fail(node, "node_tolerance",
                  "only reproduce: linear rounds corners; the cubics pass every kept sample "
                  "exactly");
    }
    const bool cylinders = teach_in.space == Space::Cylinders;
    teach_in.node_tolerance =
        reader.quantity(node, "node_tolerance", cylinders ? Dimension::Length : Dimension::Angle);
    if (!(teach_in.node_tolerance >= 0.0)) {
      reader.fail(node, "node_tolerance",
                  fmt::format("must be ≥ 0, got {:g} {}", teach_in.node_tolerance,
                              cylinders ? "m" : "rad"));
    }
  }
  const YAML::Node recording = root["recording"];
  if (recording.IsMap()) {
    const Recording table = read_inline_recording(reader, recording, teach_in.space, kinematics);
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
    Recording table =
        read_recording_csv(in, teach_in.recording.string(), teach_in.space, kinematics);
    teach_in.times = std::move(table.times);
    teach_in.positions = std::move(table.positions);
  } catch (const ProgramError& error) {
    reader.fail(recording, "recording", error.what());
  }
  return teach_in;
}

}  // namespace exmo
