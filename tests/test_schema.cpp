// The JSON Schemas in schema/ and the C++ readers agree on the keys: at every map a reader checks,
// an unknown key is refused, and the keys the refusal lists are the schema's properties there,
// which allow no others. tests/schema/check_schemas.mjs validates the examples against them.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "exmo/exmo.hpp"
#include "served.hpp"

namespace {

const std::filesystem::path source_dir{EXMO_SOURCE_DIR};

nlohmann::json schema(const std::string& name) {
  std::ifstream in(source_dir / "schema" / (name + ".schema.json"));
  return nlohmann::json::parse(in);
}

//! The object schema at `pointer`, following a lone $ref.
const nlohmann::json& object_at(const nlohmann::json& document, const std::string& pointer) {
  const nlohmann::json* node = &document.at(nlohmann::json::json_pointer(pointer));
  while (node->contains("$ref")) {
    node =
        &document.at(nlohmann::json::json_pointer(node->at("$ref").get<std::string>().substr(1)));
  }
  return *node;
}

std::set<std::string> schema_keys(const nlohmann::json& object) {
  std::set<std::string> keys;
  for (const auto& [key, value] : object.at("properties").items()) keys.insert(key);
  return keys;
}

//! The keys the reader's "unknown key (expected one of: a, b)" lists after `not_a_key`.
std::set<std::string> listed_keys(const std::string& message) {
  const std::string opening = "not_a_key: unknown key (expected one of: ";
  const auto start = message.find(opening);
  if (start == std::string::npos) return {};
  const auto first = start + opening.size();
  std::stringstream list(message.substr(first, message.find(')', first) - first));
  std::set<std::string> keys;
  for (std::string key; std::getline(list, key, ',');) keys.insert(key.substr(key.front() == ' '));
  return keys;
}

std::string emitted(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return out.c_str();
}

struct Place {
  const char* file;     //!< under the source directory
  std::string pointer;  //!< the schema object of the map the unknown key is put into
  std::function<void(YAML::Node&)> add_unknown_key;
};

std::string program_refusal(const Place& place) {
  const std::filesystem::path file = source_dir / place.file;
  YAML::Node program = YAML::LoadFile(file.string());
  place.add_unknown_key(program);
  try {
    exmo::parse_program(emitted(program), file.parent_path(), "schema-test.yaml");
  } catch (const exmo::Error& error) {
    return error.what();
  }
  return "(no error)";
}

std::string machine_refusal(const Place& place) {
  YAML::Node machine = YAML::LoadFile((source_dir / place.file).string());
  place.add_unknown_key(machine);
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("exmo-schema-test-" + std::to_string(getpid()) + ".yaml");
  std::ofstream(file) << emitted(machine);
  std::string message = "(no error)";
  try {
    exmo::load_machine_file(file);
  } catch (const exmo::Error& error) {
    message = error.what();
  }
  std::filesystem::remove(file);
  return message;
}

void expect_agreement(const nlohmann::json& document, const Place& place,
                      const std::string& refusal) {
  SCOPED_TRACE(std::string(place.file) + " at " + place.pointer);
  const nlohmann::json& object = object_at(document, place.pointer);
  EXPECT_EQ(object.at("additionalProperties"), false);
  const std::set<std::string> listed = listed_keys(refusal);
  EXPECT_FALSE(listed.empty()) << refusal;
  EXPECT_EQ(listed, schema_keys(object)) << refusal;
}

//! Puts `not_a_key: 1` into the map at `key` (created from `map` when given).
std::function<void(YAML::Node&)> at(std::vector<std::string> keys, const char* map = nullptr) {
  return [keys, map](YAML::Node& root) {
    YAML::Node node = root;
    for (const std::string& key : keys) node.reset(node[key]);
    if (map) node = YAML::Load(map);
    node["not_a_key"] = 1;
  };
}

std::function<void(YAML::Node&)> fault(const char* text) {
  return [text](YAML::Node& root) {
    YAML::Node faults = YAML::Load(std::string("[") + text + "]");
    faults[0]["not_a_key"] = 1;
    root["faults"] = faults;
  };
}

//! Sets `key` to the map `text`, which holds the unknown key where it is to be refused.
std::function<void(YAML::Node&)> replaced(const char* key, const char* text) {
  return [key, text](YAML::Node& root) { root[key] = YAML::Load(text); };
}

TEST(Schema, ProgramKeysAreTheReadersKeys) {
  const nlohmann::json program = schema("program");
  const std::vector<Place> places{
      {"examples/ptp1-fig1.yaml", "/$defs/ptp1", at({})},
      {"examples/ptp1-fig1.yaml", "/$defs/ptp1_point",
       [](YAML::Node& root) { root["points"][0]["not_a_key"] = 1; }},
      {"examples/ptp2-fig3.yaml", "/$defs/ptp2", at({})},
      {"examples/ptp2-fig3.yaml", "/$defs/timing", at({"timing"})},
      {"examples/ptp2-fig4.yaml", "/$defs/limits", at({"limits"})},
      {"examples/ptp2-fig4.yaml", "/$defs/limits/properties/max_speed",
       replaced("limits", "{max_speed: {not_a_key: 1}}")},
      {"examples/ptp2-fig4.yaml", "/$defs/limits/properties/max_acceleration",
       replaced("limits", "{max_acceleration: {not_a_key: 1}}")},
      {"examples/ptp2-fig4.yaml", "/$defs/utilization", replaced("utilization", "{not_a_key: 1}")},
      {"examples/ptp2-fig4.yaml", "/$defs/simulation", replaced("simulation", "{not_a_key: 1}")},
      {"examples/ptp2-fig4.yaml", "/$defs/simulation/properties/load",
       replaced("simulation", "{load: {not_a_key: 1}}")},
      {"examples/ptp2-fig4.yaml", "/$defs/fault_pump_drop",
       fault("{kind: pump_drop, at: 1, fraction: 0.5}")},
      {"examples/ptp2-fig4.yaml", "/$defs/fault_sensor_freeze",
       fault("{kind: sensor_freeze, at: 1, drive: arm}")},
      {"examples/ptp2-fig4.yaml", "/$defs/fault_sensor_jump",
       fault("{kind: sensor_jump, at: 1, drive: arm}")},
      {"examples/ptp2-fig4.yaml", "/$defs/fault_valve_stuck",
       fault("{kind: valve_stuck, at: 1, drive: arm}")},
      {"examples/ptp2-fig4.yaml", "/$defs/fault_estop", fault("{kind: estop, at: 1}")},
      {"examples/teach-in-cycle.yaml", "/$defs/teach_in", at({})},
      {"examples/teach-in-cycle.yaml", "/$defs/recording",
       replaced("recording",
                "{t: [0, 0.01], boom: [1, 1], arm: [1.2, 1.2], bucket: [1, 1], not_a_key: 1}")},
      {"examples/cpc-fig7.yaml", "/$defs/cpc", at({})},
      {"examples/cpc-fig7.yaml", "/$defs/path_line", at({"path"})},
      {"examples/cpc-fig7.yaml", "/$defs/path_polyline",
       replaced("path", "{type: polyline, points: [[2.7, -1.157], [1.5, -1.157]], not_a_key: 1}")},
      {"examples/cpc-fig7.yaml", "/$defs/path_arc",
       replaced(
           "path",
           "{type: arc, center: [1, -1], radius: 1, from_angle: 0, to_angle: 1, not_a_key: 1}")},
      {"examples/cycle-trench.yaml", "/$defs/cycle", at({})},
      {"examples/cycle-trench.yaml", "/$defs/cycle/properties/travel", at({"travel"})},
      {"examples/site/grade.yaml", "/$defs/grade", at({})},
      {"examples/site/grade.yaml", "/$defs/site", at({"site"})},
      {"examples/site/grade.yaml", "/$defs/site/properties/machine", at({"site", "machine"})},
  };
  for (const Place& place : places) expect_agreement(program, place, program_refusal(place));
}

TEST(Schema, MachineKeysAreTheReadersKeys) {
  const nlohmann::json machine = schema("machine");
  std::vector<Place> places{
      {"machines/exact.yaml", "/$defs/cylinder_machine", at({})},
      {"machines/exact.yaml", "/$defs/cylinder", at({"cylinders", "bucket"})},
      {"machines/exact.yaml", "/$defs/hydraulics", at({"hydraulics"})},
      {"machines/exact.yaml", "/$defs/hydraulics/properties/max_speed",
       at({"hydraulics", "max_speed"})},
      {"machines/exact.yaml", "/$defs/hydraulics/properties/max_acceleration",
       at({"hydraulics", "max_acceleration"})},
      {"machines/exact.yaml", "/$defs/hydraulics/properties/valve_flow",
       [](YAML::Node& root) {
         root["hydraulics"]["valve_flow"] = YAML::Load("{boom: 1, arm: 1, bucket: 1}");
         root["hydraulics"]["valve_flow"]["not_a_key"] = 1;
       }},
      {"examples/urdf/excavator.yaml", "/$defs/joint_machine", at({})},
      {"examples/urdf/excavator.yaml", "/$defs/joint", at({"joints", "arm"})},
  };
  // The maps named by their key alone, on each kind of machine.
  const std::vector<std::string> cylinder_maps{"base",    "boom",     "arm",       "bucket",
                                               "linkage", "assembly", "cylinders", "masses"};
  const std::vector<std::string> joint_maps{"boom", "arm", "bucket", "joints", "urdf_frame"};
  for (const auto& [file, kind, keys] :
       {std::tuple{"machines/exact.yaml", "cylinder_machine", &cylinder_maps},
        std::tuple{"examples/urdf/excavator.yaml", "joint_machine", &joint_maps}}) {
    for (const std::string& key : *keys) {
      places.push_back({file, std::string("/$defs/") + kind + "/properties/" + key, at({key})});
    }
  }
  for (const Place& place : places) expect_agreement(machine, place, machine_refusal(place));
}

TEST(Schema, EnumsAreTheLibrarysNames) {
  const nlohmann::json program = schema("program");
  const auto names = [&](const char* pointer) {
    return program.at(nlohmann::json::json_pointer(pointer)).get<std::vector<std::string>>();
  };
  EXPECT_EQ(names("/properties/method/enum"), exmo::method_names());
  EXPECT_EQ(names("/$defs/timing/properties/mode/enum"), exmo::timing_mode_names());
  EXPECT_EQ(names("/$defs/ptp2/properties/interpolation/enum"), exmo::interpolation_names());
  // PTP2 also takes its nodes as tool poses, solved into the machine's own space.
  std::vector<std::string> ptp2_spaces = exmo::space_names();
  ptp2_spaces.push_back("tool");
  EXPECT_EQ(names("/$defs/ptp2/properties/space/enum"), ptp2_spaces);
  EXPECT_EQ(names("/$defs/fault/properties/kind/enum"), exmo::fault_kind_names());
  EXPECT_EQ(names("/$defs/fault_sensor_freeze/properties/drive/enum"), exmo::drive_names());
}

TEST(Schema, TheServerAnswersTheSchemas) {
  const Served served;
  auto client = served.client();
  for (const char* name : {"program", "machine"}) {
    const auto result = client.Get(std::string("/api/schema/") + name);
    ASSERT_TRUE(result) << name;
    EXPECT_EQ(result->status, 200) << name;
    EXPECT_EQ(result->get_header_value("Content-Type"), "application/schema+json") << name;
    EXPECT_EQ(nlohmann::json::parse(result->body), schema(name)) << name;
  }
}

}  // namespace
