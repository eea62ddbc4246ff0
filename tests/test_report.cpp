// report.html: the page embeds the plotting library, the report's script and the plan's data, and
// names no network address; the fixture is drawn only on a machine that reproduces the table.
// tests/report/check_report.mjs opens the page in a browser (ctest ReportBrowser.*).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "exmo/exmo.hpp"

namespace {

const std::string data_open = R"(<script type="application/json" id="exmo-report-data">)";

exmo::Program fig4() {
  return exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig4.yaml");
}

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

//! The JSON data blob of a report page.
nlohmann::json data_of(const std::string& html) {
  const auto begin = html.find(data_open);
  if (begin == std::string::npos) return nullptr;
  const auto start = begin + data_open.size();
  return nlohmann::json::parse(html.substr(start, html.find("</script>", start) - start));
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Report, EmbedsTheLibraryTheScriptAndTheData) {
  const exmo::Program program = fig4();
  const exmo::Plan plan = exmo::plan(program);
  const auto file = std::filesystem::path(testing::TempDir()) / "report_fig4.html";
  exmo::write_report(plan, file);
  const std::string html = read(file);

  EXPECT_NE(html.find("var uPlot=function"), std::string::npos) << "uPlot's script is not inline";
  EXPECT_NE(html.find(".uplot"), std::string::npos) << "uPlot's stylesheet is not inline";
  EXPECT_NE(html.find("window.exmoReport"), std::string::npos) << "report.js is not inline";
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);

  const nlohmann::json data = data_of(html);
  ASSERT_TRUE(data.is_object());
  EXPECT_EQ(data["summary"]["method"], "ptp2");
  EXPECT_EQ(data["summary"]["machine"], "eXact arm");
  EXPECT_EQ(data["summary"]["samples"], plan.summary.samples);
  const auto rows = plan.table.rows.size();
  EXPECT_EQ(data["series"]["t"].size(), rows);
  for (const char* drive : {"boom", "arm", "bucket"}) {
    EXPECT_EQ(data["series"]["cylinders"][drive].size(), rows) << drive;
    EXPECT_EQ(data["series"]["cylinder_rates"][drive].size(), rows) << drive;
  }
  EXPECT_NEAR(data["series"]["cylinders"]["arm"].back().get<double>(),
              plan.table.rows.back().cylinders[1], 1e-7);
  EXPECT_EQ(data["series"]["pump_flow_l_min"].size(), rows);
  EXPECT_EQ(data["series"]["cutting_angle_deg"].size(), rows);
  EXPECT_NEAR(data["limits"]["pump_flow_l_min"].get<double>(), 30.0, 1e-9);
  EXPECT_EQ(data["tool_path"][0].size(), rows);

  EXPECT_NEAR(data["machine"]["ground_y"].get<double>(), program.machine.ground_y, 1e-12);
  ASSERT_EQ(data["fixture"].size(), static_cast<std::size_t>(exmo::report_fixture_instants));
  EXPECT_DOUBLE_EQ(data["fixture"].front()["t"].get<double>(), 0.0);
  EXPECT_NEAR(data["fixture"].back()["t"].get<double>(), plan.table.duration(), 1e-9);
  // The last instant's bucket outline closes at the bucket pin and passes the table's tip.
  const auto& bucket = data["fixture"].back()["outlines"]["bucket"];
  EXPECT_NEAR(bucket[0][2].get<double>(), plan.table.rows.back().tool.x, 1e-5);
  EXPECT_NEAR(bucket[1][2].get<double>(), plan.table.rows.back().tool.y, 1e-5);
}

TEST(Report, WritePlanWritesTheReportWithThePresetsFixture) {
  const exmo::Plan plan = exmo::plan(fig4());
  const auto directory = std::filesystem::path(testing::TempDir()) / "report_write_plan";
  std::filesystem::remove_all(directory);
  exmo::write_plan(plan, directory);
  const nlohmann::json data = data_of(read(directory / "report.html"));
  ASSERT_TRUE(data.is_object());
  EXPECT_EQ(data["machine"]["name"], "eXact arm");
  EXPECT_EQ(data["fixture"].size(), static_cast<std::size_t>(exmo::report_fixture_instants));
}

TEST(Report, TextFromTheProgramCannotCloseTheDataScript) {
  exmo::Plan plan = exmo::plan(fig4());
  plan.summary.warnings.push_back("</script><script>alert(1)</script><!--");
  plan.summary.machine = "<b>machine</b>";
  const std::string html = exmo::report_html(plan);
  EXPECT_EQ(count(html, "</script>"), 3u);  // the data, uPlot and report.js
  EXPECT_EQ(html.find("<!--"), std::string::npos);
  EXPECT_NE(html.find("<title>exmo report: ptp2 on &lt;b&gt;machine&lt;/b&gt;</title>"),
            std::string::npos);
  const nlohmann::json data = data_of(html);
  EXPECT_EQ(data["summary"]["warnings"].back(), "</script><script>alert(1)</script><!--");
}

TEST(Report, CarriesTheFencesAndWhereEachWasApproachedClosest) {
  const exmo::Program program =
      exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fences.yaml");
  const exmo::Plan plan = exmo::plan(program);
  const nlohmann::json data = exmo::report_data_json(plan, nullptr);
  const nlohmann::json& fences = data["fences"];
  ASSERT_EQ(fences.size(), 3u);
  ASSERT_EQ(plan.summary.fences.size(), 3u);
  EXPECT_EQ(fences[0]["type"], "ceiling");
  EXPECT_EQ(fences[0]["label"], "fences[0] (" + program.fences.fences[0].describe() + ")");
  EXPECT_DOUBLE_EQ(fences[1]["level"].get<double>(), 3.0);
  EXPECT_EQ(fences[2]["polygon"][0].size(), 4u);
  for (std::size_t i = 0; i < fences.size(); ++i) {
    const exmo::FenceApproach& approach = plan.summary.fences[i];
    const nlohmann::json& drawn = fences[i]["approach"];
    EXPECT_EQ(drawn["part"], std::string(exmo::name(approach.part))) << i;
    EXPECT_NEAR(drawn["clearance"].get<double>(), approach.clearance, 1e-6) << i;
    // The ringed point is the guarded part's nearest to the fence: as far from it as the
    // approach says, within what drawing between two rows and along the part may miss.
    exmo::FixtureOutline probe;
    probe.teeth = {drawn["point"][0].get<double>(), drawn["point"][1].get<double>()};
    EXPECT_NEAR(exmo::clearance(program.fences.fences[i], exmo::GuardedPart::Teeth, probe),
                approach.clearance, 5e-3)
        << i;
  }
  // A program without fences has none to draw.
  EXPECT_TRUE(exmo::report_data_json(exmo::plan(fig4()), nullptr)["fences"].empty());
}

}  // namespace
