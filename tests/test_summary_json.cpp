// summary.json: SI throughout, and no path measure where it means nothing (docs/formats.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "exmo/exmo.hpp"

namespace {

nlohmann::json summary_of(const std::string& example) {
  const exmo::Program program =
      exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/" + example + ".yaml");
  return exmo::summary_json(exmo::plan(program).summary);
}

TEST(SummaryJson, ThePumpFlowIsInCubicMetresPerSecondOnly) {
  const exmo::Program program =
      exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig4.yaml");
  const exmo::Plan plan = exmo::plan(program);
  const nlohmann::json summary = exmo::summary_json(plan.summary);
  double peak = 0.0;
  for (const exmo::SetPoint& row : plan.table.rows) peak = std::max(peak, row.pump_flow);
  EXPECT_GT(peak, 0.0);
  EXPECT_DOUBLE_EQ(summary.at("peak_pump_flow").get<double>(), peak);
  // The program's 30 l/min, in m³/s.
  EXPECT_NEAR(summary.at("limits").at("pump_flow").get<double>(), 30e-3 / 60.0, 1e-15);
  for (const auto& [key, value] : summary.items()) {
    EXPECT_EQ(key.find("_l_min"), std::string::npos) << key;
  }
}

TEST(SummaryJson, AnOpenPathHasItsChord) {
  const nlohmann::json tool_path = summary_of("ptp2-fig3").at("tool_path");
  EXPECT_GT(tool_path.at("deviation_from_chord_max").get<double>(), 0.01);
  EXPECT_TRUE(tool_path.contains("deviation_from_nodes_max"));
}

TEST(SummaryJson, AClosedPathHasNoChord) {
  // Fig. 1's triangle ends where it starts; the teach-in cycle is closed back to its start.
  for (const char* example : {"ptp1-fig1", "teach-in-cycle"}) {
    const nlohmann::json tool_path = summary_of(example).at("tool_path");
    EXPECT_FALSE(tool_path.contains("deviation_from_chord_max")) << example << ": " << tool_path;
    EXPECT_TRUE(tool_path.contains("deviation_from_nodes_max")) << example;
  }
}

TEST(SummaryJson, ACycleHasNoNodesToMeasureFrom) {
  EXPECT_EQ(summary_of("cycle-trench").at("tool_path"), nlohmann::json::object());
}

}  // namespace
