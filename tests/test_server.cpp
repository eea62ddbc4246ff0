// `exmo serve`'s JSON API (docs/web.md): every route, the bad inputs it must survive, and many
// concurrent clients. Each test serves on a free port of its own, in-process.
#include <arpa/inet.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_run.hpp"
#include "errors.hpp"
#include "exmo/exmo.hpp"
#include "served.hpp"
#include "server.hpp"

namespace {

using nlohmann::json;

json body_of(const HttpResult& result) { return json::parse(result->body); }

//! An error answer's error: {"error": {"message", "kind", "key", "line"}}.
json error_of(const HttpResult& result) { return body_of(result)["error"]; }
std::string message_of(const HttpResult& result) {
  return error_of(result)["message"].get<std::string>();
}

//! The error line the built CLI prints on stderr for `arguments`, without "exmo: ".
std::string cli_error(const std::string& arguments) {
  std::string out = exmo::testing::run_cli(arguments).err;
  const std::string prefix = "exmo: ";
  if (out.starts_with(prefix)) out.erase(0, prefix.size());
  if (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

const json ptp1_program = {
    {"machine", "exact"},
    {"method", "ptp1"},
    {"total_time", "12 s"},
    {"points",
     {{{"x", 2.6}, {"y", -0.3}, {"speed", 0.3}, {"heading", -2.1}, {"cutting_angle", 0.1}},
      {{"x", 2.3}, {"y", -0.9}, {"speed", 0.1}, {"heading", -2.1}, {"cutting_angle", 0.1}},
      {{"x", 2.2}, {"y", -1.0}, {"speed", 0.05}, {"heading", -2.1}, {"cutting_angle", 0.1}}}}};

const json ptp2_program = {{"machine", "exact"},
                           {"method", "ptp2"},
                           {"space", "cylinders"},
                           {"points", {{1.0, 1.2, 1.0}, {1.2, 1.4, 1.1}}},
                           {"timing", {{"mode", "pump"}}}};

TEST(Server, ServesTheDeskFromMemoryAndNothingElse) {
  const Served served;
  auto client = served.client();
  const auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<title>exmo desk</title>"), std::string::npos);
  EXPECT_NE(page->get_header_value("Content-Type").find("text/html"), std::string::npos);
  const auto script = client.Get("/app.js");
  ASSERT_TRUE(script);
  EXPECT_EQ(script->status, 200);
  EXPECT_GT(script->body.size(), 1000u);
  EXPECT_NE(script->get_header_value("Content-Type").find("javascript"), std::string::npos);
  const auto style = client.Get("/app.css");
  ASSERT_TRUE(style);
  EXPECT_EQ(style->status, 200);
  // The sources, the build tree and anything outside are not served, however the path is spelled.
  for (const char* path :
       {"/src/main.ts", "/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/app.js/../../etc/passwd",
        "//etc/passwd", "/index.html%00.js", "/package.json", "/web-dist/app.js"}) {
    const auto result = client.Get(path);
    ASSERT_TRUE(result) << path;
    EXPECT_EQ(result->status, 404) << path;
    EXPECT_NE(message_of(result).find("no such resource"), std::string::npos) << path;
  }
}

TEST(Server, ABusyPortIsAnErrorNamingIt) {
  const Served served;
  exmo::app::ServerOptions options;
  options.port = served.port();
  exmo::app::Server second(options);
  try {
    second.bind();
    ADD_FAILURE() << "a second server bound port " << served.port();
  } catch (const exmo::app::UsageError& error) {
    EXPECT_EQ(std::string(error.what()),
              fmt::format("--host 127.0.0.1 --port {}: cannot listen there (the port is in use, or "
                          "the address is not this machine's)",
                          served.port()));
  }
}

TEST(Server, ListsAndDescribesTheMachines) {
  const Served served;
  auto client = served.client();
  const auto list = client.Get("/api/machines");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->status, 200);
  EXPECT_EQ(body_of(list), json({"exact", "mid20t"}));

  const auto exact = client.Get("/api/machines/exact");
  ASSERT_TRUE(exact);
  ASSERT_EQ(exact->status, 200);
  const json machine = body_of(exact);
  EXPECT_EQ(machine["name"], "eXact arm");
  EXPECT_DOUBLE_EQ(machine["cylinders"]["arm"]["max_length"].get<double>(), 1.556);
  EXPECT_DOUBLE_EQ(machine["ground_y"].get<double>(), -0.95737);
  // The shaded workspace holds the cell of a reachable tip (fk of 1.2, 1.2, 1.2: x 2.208, y 0.127)
  // and not one beyond the reach.
  const json& workspace = machine["workspace"];
  const double cell = workspace["cell"].get<double>();
  const auto reached = [&](double x, double y) {
    const int column = static_cast<int>(std::floor((x - workspace["x0"].get<double>()) / cell));
    const int row = static_cast<int>(std::floor((y - workspace["y0"].get<double>()) / cell));
    for (const auto& run : workspace["runs"]) {
      if (run[0] == row && run[1].get<int>() <= column && column <= run[2].get<int>()) return true;
    }
    return false;
  };
  EXPECT_TRUE(reached(2.2078793862674506, 0.12708969689433042));
  EXPECT_FALSE(reached(machine["reach"]["max_reach"].get<double>() + 0.1, 0.0));
  EXPECT_TRUE(machine["fixture"].contains("rod_eye"));

  const auto missing = client.Get("/api/machines/nosuch");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_EQ(message_of(missing), "machine 'nosuch': no such preset (the presets: exact, mid20t)");
  EXPECT_EQ(error_of(missing)["kind"], "value");
  EXPECT_EQ(error_of(missing)["key"], nullptr);
}

TEST(Server, SchemaListsTheLibrarysNames) {
  const Served served;
  auto client = served.client();
  const auto result = client.Get("/api/schema");
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200);
  const json schema = body_of(result);
  EXPECT_EQ(schema["methods"], json({"ptp1", "ptp2", "teach_in", "cpc", "cycle", "grade"}));
  EXPECT_EQ(schema["timing_modes"], json({"proportional", "conventional", "trapezoid",
                                          "cylinder_speed", "pump", "time_optimal"}));
  EXPECT_EQ(schema["interpolations"], json({"linear", "blend", "cubic"}));
  EXPECT_EQ(schema["spaces"], json({"cylinders", "joints"}));
  EXPECT_EQ(schema["fault_kinds"],
            json({"pump_drop", "sensor_freeze", "sensor_jump", "valve_stuck", "estop"}));
  EXPECT_EQ(schema["drives"], json({"boom", "arm", "bucket"}));
  ASSERT_EQ(schema["error_kinds"].size(), 6u);
  EXPECT_EQ(schema["error_kinds"][1], json({{"name", "key"}, {"infeasible", false}}));
  EXPECT_EQ(schema["error_kinds"][5], json({{"name", "limit"}, {"infeasible", true}}));
  // The units, as the readers take them, for the desk to read "2700 mm" as the files do.
  EXPECT_DOUBLE_EQ(schema["units"]["quantities"]["length"]["units"]["mm"].get<double>(), 1e-3);
  EXPECT_DOUBLE_EQ(schema["units"]["quantities"]["flow"]["units"]["lpm"].get<double>(), 1e-3 / 60);
  EXPECT_EQ(schema["units"]["quantities"]["angle"]["description"],
            "an angle (a number in SI, or a string with a unit: deg, rad)");
  EXPECT_EQ(schema["units"]["spellings"][0], json({"°", "deg"}));
  // The names are the library's: each one is what the readers take back.
  for (const auto& kind : schema["fault_kinds"]) {
    EXPECT_TRUE(exmo::fault_kind(kind.get<std::string>())) << kind;
  }
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(schema["timing_modes"][k], exmo::name(static_cast<exmo::TimingMode>(k)));
  }
}

TEST(Server, FkAndIkAnswerAsTheCli) {
  const Served served;
  auto client = served.client();
  const auto fk = client.Post("/api/fk", R"({"machine": "exact", "cylinders": [1.2, 1.2, 1.2]})",
                              "application/json");
  ASSERT_TRUE(fk);
  ASSERT_EQ(fk->status, 200) << fk->body;
  json pose = body_of(fk);
  EXPECT_NEAR(pose["tip"][0].get<double>(), 2.207879386, 1e-8);
  EXPECT_NEAR(pose["bucket_angle"].get<double>(), -2.340554838, 1e-8);
  // The fixture's pins come with it, for drawing: the tip among them.
  EXPECT_NEAR(pose["fixture"]["tip"][0].get<double>(), 2.20788, 1e-5);
  pose.erase("fixture");
  // The same keys and values as `exmo fk --json`.
  EXPECT_EQ(
      pose,
      json::parse(exmo::testing::run_cli("fk --machine exact --cylinders 1.2,1.2,1.2 --json").out));

  const auto units =
      client.Post("/api/fk", R"({"cylinders": ["1200 mm", "120 cm", 1.2]})", "application/json");
  ASSERT_TRUE(units);
  ASSERT_EQ(units->status, 200);
  EXPECT_EQ(body_of(units)["tip"], body_of(fk)["tip"]);

  const auto joints =
      client.Post("/api/fk", R"({"joints": [0.5, "-70 deg", -1.2]})", "application/json");
  ASSERT_TRUE(joints);
  ASSERT_EQ(joints->status, 200) << joints->body;
  EXPECT_NEAR(body_of(joints)["cylinders"][0].get<double>(), 1.182043, 1e-6);

  const auto ik = client.Post(
      "/api/ik", R"({"machine": "exact", "tip": ["2650 mm", "-300 mm"], "bucket_angle": -2.0})",
      "application/json");
  ASSERT_TRUE(ik);
  ASSERT_EQ(ik->status, 200) << ik->body;
  EXPECT_NEAR(body_of(ik)["cylinders"][0].get<double>(), 1.137385, 1e-6);
  EXPECT_NEAR(body_of(ik)["cylinders"][2].get<double>(), 1.180606, 1e-6);

  // A failed solve: 400 and the CLI's message, naming the input as the request gave it.
  const auto stroke =
      client.Post("/api/fk", R"({"cylinders": [1.2, 1.7, 1.2]})", "application/json");
  ASSERT_TRUE(stroke);
  EXPECT_EQ(stroke->status, 400);
  std::string expected = cli_error("fk --machine exact --cylinders 1.2,1.7,1.2");
  ASSERT_TRUE(expected.starts_with("--cylinders: ")) << expected;
  EXPECT_EQ(message_of(stroke), expected.substr(2));
  EXPECT_EQ(error_of(stroke)["kind"], "value");
  EXPECT_EQ(error_of(stroke)["key"], "cylinders");
  EXPECT_EQ(error_of(stroke)["line"], nullptr);

  const auto reach =
      client.Post("/api/ik", R"({"tip": [5, 0], "bucket_angle": 0})", "application/json");
  ASSERT_TRUE(reach);
  EXPECT_EQ(reach->status, 400);
  expected = cli_error("ik --machine exact --tip 5,0 --bucket-angle 0");
  const std::string reason = expected.substr(expected.find(": ") + 2);
  EXPECT_EQ(message_of(reach), "tip [5,0], bucket_angle 0: " + reason);
  EXPECT_NE(reason.find("out of reach"), std::string::npos);
}

TEST(Server, ReachGivesTheBucketAnglesAtAPoint) {
  const Served served;
  auto client = served.client();
  const auto inside = client.Post("/api/reach", R"({"tip": [2.65, -0.3]})", "application/json");
  ASSERT_TRUE(inside);
  ASSERT_EQ(inside->status, 200);
  const json angles = body_of(inside)["bucket_angles"];
  ASSERT_FALSE(angles.empty());
  // -2.0 rad is feasible there (the README's ik example).
  bool feasible = false;
  for (const auto& interval : angles) {
    feasible = feasible || (interval[0].get<double>() <= -2.0 && -2.0 <= interval[1].get<double>());
  }
  EXPECT_TRUE(feasible);
  const auto outside = client.Post("/api/reach", R"({"tip": [9, 0]})", "application/json");
  ASSERT_TRUE(outside);
  EXPECT_TRUE(body_of(outside)["bucket_angles"].empty());
}

TEST(Server, PlansAProgramGivenAsJson) {
  const Served served;
  auto client = served.client();
  const auto result =
      client.Post("/api/plan", json{{"program", ptp1_program}}.dump(), "application/json");
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  const json answer = body_of(result);
  const json& summary = answer["summary"];
  EXPECT_EQ(summary["method"], "ptp1");
  // The charts at most 2,000 instants of the 1,201 samples: all of them here.
  EXPECT_EQ(answer["plot"]["series"]["t"].size(), summary["samples"].get<std::size_t>());
  EXPECT_FALSE(answer.contains("table"));
  // The table is setpoints.csv as `exmo plan` writes it, streamed in chunks: a header, then one
  // row per sample.
  const auto csv = client.Post("/api/plan/setpoints.csv", json{{"program", ptp1_program}}.dump(),
                               "application/json");
  ASSERT_TRUE(csv);
  ASSERT_EQ(csv->status, 200) << csv->body;
  EXPECT_EQ(csv->get_header_value("Transfer-Encoding"), "chunked");
  EXPECT_EQ(csv->get_header_value("Content-Type"), "text/csv; charset=utf-8");
  const std::string& table = csv->body;
  EXPECT_TRUE(table.starts_with("t,boom,arm,bucket,boom_v,arm_v,bucket_v,"));
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), summary["samples"].get<int>() + 1);
  EXPECT_NEAR(summary["duration"].get<double>(), 12.0, 0.011);
  // The animation: at most 400 poses and the last, from t = 0 to the end.
  const json& times = answer["animation"]["t"];
  EXPECT_LE(times.size(), 401u);
  EXPECT_GE(times.size(), 300u);
  EXPECT_EQ(times.front().get<double>(), 0.0);
  EXPECT_NEAR(times.back().get<double>(), summary["duration"].get<double>(), 1e-9);
  EXPECT_EQ(answer["animation"]["fixture"].size(), times.size());

  // The same plan as the library's from the same text.
  const exmo::Plan direct =
      exmo::plan(exmo::parse_program(ptp1_program.dump(), std::filesystem::path(), "program"));
  EXPECT_EQ(summary["samples"].get<int>(), direct.summary.samples);

  const auto current = client.Post("/api/plan/setpoints.csv",
                                   json{{"program",
                                         {{"machine", "exact"},
                                          {"method", "ptp2"},
                                          {"start", "current"},
                                          {"points", {{1.2, 1.4, 1.1}}},
                                          {"timing", {{"mode", "pump"}}}}},
                                        {"current", {1.0, 1.2, 1.0}}}
                                       .dump(),
                                   "application/json");
  ASSERT_TRUE(current);
  ASSERT_EQ(current->status, 200) << current->body;
  EXPECT_NE(current->body.find("\n0.000,1.000000000,1.200000000,"), std::string::npos);
}

TEST(Server, SimulatesAsExmoSimulateDoes) {
  const Served served;
  auto client = served.client();
  json program = ptp1_program;
  program["faults"] = {{{"kind", "valve_stuck"}, {"drive", "bucket"}, {"at", "3 s"}}};
  const auto result =
      client.Post("/api/simulate", json{{"program", program}}.dump(), "application/json");
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  const json answer = body_of(result);
  EXPECT_EQ(answer["summary"]["method"], "ptp1");
  EXPECT_FALSE(answer.contains("tracking"));
  const json& series = answer["simulation"];
  const std::size_t samples = series["t"].size();
  EXPECT_EQ(series["actual"]["arm"].size(), samples);
  EXPECT_EQ(series["command"]["bucket"].size(), samples);
  const auto tracking = client.Post("/api/simulate/tracking.csv", json{{"program", program}}.dump(),
                                    "application/json");
  ASSERT_TRUE(tracking);
  ASSERT_EQ(tracking->status, 200) << tracking->body;
  EXPECT_EQ(tracking->get_header_value("Transfer-Encoding"), "chunked");
  // The same run as `exmo simulate` of the same program, metrics and events.
  const auto dir = std::filesystem::path(testing::TempDir()) / "server-simulate";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "program.json") << program.dump();
  const std::string command = std::string(EXMO_CLI_PATH) + " simulate " +
                              (dir / "program.json").string() + " --out " + (dir / "out").string() +
                              " --json > /dev/null";
  // The stuck valve ends the run in a stop: exit code 3 there, `stopped` here.
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  EXPECT_TRUE(answer["stopped"].get<bool>());
  std::ifstream metrics_file(dir / "out" / "metrics.json");
  const json metrics = json::parse(metrics_file);
  EXPECT_EQ(answer["metrics"], metrics);
  ASSERT_FALSE(metrics["events"].empty());
  EXPECT_EQ(answer["metrics"]["events"][0]["kind"], "fault");
  // The streamed tracking.csv is the CLI's, byte for byte; the charts show all of its rows here.
  std::ifstream tracking_file(dir / "out" / "tracking.csv");
  const std::string cli_tracking((std::istreambuf_iterator<char>(tracking_file)),
                                 std::istreambuf_iterator<char>());
  EXPECT_EQ(tracking->body, cli_tracking);
  EXPECT_EQ(std::count(cli_tracking.begin(), cli_tracking.end(), '\n'), samples + 1);

  json bad_fault = ptp1_program;
  bad_fault["faults"] = {{{"kind", "valve_stuck"}, {"drive", "stick"}, {"at", "3 s"}}};
  const auto refused =
      client.Post("/api/simulate", json{{"program", bad_fault}}.dump(), "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 400);
  EXPECT_NE(message_of(refused).find("faults[0].drive"), std::string::npos) << refused->body;
  EXPECT_EQ(error_of(refused)["key"], "program.faults[0].drive") << refused->body;
}

//! A lever script: the boom's lever eased open to `lever` over 0.5 s, held, eased shut.
json boom_levers(double lever, double hold) {
  json t = json::array(), boom = json::array(), zero = json::array();
  for (const auto& [time, value] : {std::pair{0.0, 0.0},
                                    {0.5, lever},
                                    {0.5 + hold, lever},
                                    {1.0 + hold, 0.0},
                                    {1.5 + hold, 0.0}}) {
    t.push_back(time);
    boom.push_back(value);
    zero.push_back(0.0);
  }
  return {{"t", t}, {"boom", boom}, {"arm", zero}, {"bucket", zero}};
}

TEST(Server, TeachRecordsTheSimulatedDrivesForATeachInProgram) {
  const Served served;
  auto client = served.client();
  const auto result = client.Post(
      "/api/teach", json{{"start", {1.0, 1.3, 1.0}}, {"levers", boom_levers(0.3, 1.0)}}.dump(),
      "application/json");
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  const json recording = body_of(result)["recording"];
  // One sample every 10 ms over the script's 2.5 s; the boom extends, the others hold.
  ASSERT_EQ(recording["t"].size(), 251u);
  EXPECT_NEAR(recording["boom"][0].get<double>(), 1.0, 1e-4);
  EXPECT_GT(recording["boom"].back().get<double>(), 1.05);
  EXPECT_NEAR(recording["arm"].back().get<double>(), 1.3, 1e-4);
  EXPECT_EQ(body_of(result)["tool_path"][0].size(), 251u);
  // The recording, inline, is a teach-in program that plans.
  const json program = {{"machine", "exact"},
                        {"method", "teach_in"},
                        {"recording", recording},
                        {"decimate", 4},
                        {"close_cycle", true}};
  const auto planned =
      client.Post("/api/plan", json{{"program", program}}.dump(), "application/json");
  ASSERT_TRUE(planned);
  EXPECT_EQ(planned->status, 200) << planned->body;

  const auto error_of = [&](const json& body) {
    const auto answer = client.Post("/api/teach", body.dump(), "application/json");
    EXPECT_TRUE(answer);
    if (!answer) return std::string();
    EXPECT_EQ(answer->status, 400) << answer->body;
    return message_of(answer);
  };
  EXPECT_EQ(error_of({{"levers", boom_levers(1.5, 1.0)}}),
            "levers.boom[1]: 1.5 is outside [-1, 1]");
  json backwards = boom_levers(0.3, 1.0);
  backwards["t"][2] = 0.2;
  EXPECT_EQ(error_of({{"levers", backwards}}),
            "levers.t[2]: 0.2 s is not after the previous row's");
  EXPECT_EQ(error_of({{"levers", boom_levers(0.3, 1000.0)}}),
            "levers.t[2]: 1000.5 s is longer than the server records (600 s)");
  EXPECT_NE(
      error_of({{"start", {0.5, 1.3, 1.0}}, {"levers", boom_levers(0.3, 1.0)}}).find("start: "),
      std::string::npos);
  EXPECT_NE(
      error_of({{"machine", "x/y.yaml"}, {"levers", boom_levers(0.3, 1.0)}}).find("names a file"),
      std::string::npos);
}

TEST(Server, ProgramErrorsAreTheLibrarysMessagesWith4xx) {
  const Served served;
  auto client = served.client();
  json unreachable = ptp1_program;
  unreachable["points"][1]["x"] = 6.0;
  const auto result =
      client.Post("/api/plan", json{{"program", unreachable}}.dump(), "application/json");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 400);
  std::string expected;
  try {
    exmo::parse_program(unreachable.dump(), std::filesystem::path(), "program");
  } catch (const exmo::ProgramError& error) {
    expected = error.what();
  }
  EXPECT_EQ(message_of(result), expected);
  EXPECT_NE(expected.find("points[1]: node 1 at (6, -0.9) m: out of reach"), std::string::npos)
      << expected;
  // The key path from the request's root, the line the message names (the program's JSON text
  // is one line) and the kind, as the library gave them.
  EXPECT_EQ(error_of(result)["key"], "program.points[1]");
  EXPECT_EQ(error_of(result)["line"], 1);
  EXPECT_EQ(error_of(result)["kind"], "value");

  // Read, but not feasible: 422, naming the key and the limit.
  json hurried = ptp1_program;
  hurried["total_time"] = 0.5;
  const auto infeasible =
      client.Post("/api/plan", json{{"program", hurried}}.dump(), "application/json");
  ASSERT_TRUE(infeasible);
  EXPECT_EQ(infeasible->status, 422);
  EXPECT_NE(message_of(infeasible).find("total_time 0.500 s is shorter"), std::string::npos)
      << infeasible->body;
  EXPECT_EQ(error_of(infeasible)["kind"], "limit");

  json typo = ptp2_program;
  typo["timming"] = 1;
  const auto unknown = client.Post("/api/plan", json{{"program", typo}}.dump(), "application/json");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 400);
  EXPECT_NE(message_of(unknown).find("timming: unknown key"), std::string::npos);
  EXPECT_EQ(error_of(unknown)["kind"], "key");
  EXPECT_EQ(error_of(unknown)["key"], "program.timming");
  EXPECT_EQ(error_of(unknown)["line"], 1);

  // A field of the request that the server reads itself: its key, from the body's root.
  const auto current =
      client.Post("/api/plan", json{{"program", ptp2_program}, {"current", {1.0, 1.2}}}.dump(),
                  "application/json");
  ASSERT_TRUE(current);
  EXPECT_EQ(current->status, 400);
  EXPECT_EQ(error_of(current)["kind"], "key");
  EXPECT_EQ(error_of(current)["key"], "current");
  EXPECT_EQ(error_of(current)["line"], nullptr);
}

TEST(Server, ReadsNoFileARequestNames) {
  const Served served;
  auto client = served.client();
  json machine_file = ptp2_program;
  machine_file["machine"] = "../../etc/passwd";
  auto result =
      client.Post("/api/plan", json{{"program", machine_file}}.dump(), "application/json");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 400);
  EXPECT_EQ(message_of(result),
            "program: machine: '../../etc/passwd' names a file; the server plans on presets only "
            "(exact, mid20t)");
  EXPECT_EQ(error_of(result)["kind"], "unsupported");
  EXPECT_EQ(error_of(result)["key"], "program.machine");
  result = client.Post("/api/fk", R"({"machine": "/etc/exmo.yaml", "cylinders": [1, 1, 1]})",
                       "application/json");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 400);
  const json recording_file = {
      {"machine", "exact"}, {"method", "teach_in"}, {"recording", "/etc/passwd"}};
  result = client.Post("/api/plan", json{{"program", recording_file}}.dump(), "application/json");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 400);
  EXPECT_NE(message_of(result).find("give the recording inline"), std::string::npos);
  EXPECT_EQ(error_of(result)["key"], "program.recording");
}

TEST(Server, BadRequestsGetAJsonErrorAndTheServerStaysUp) {
  exmo::app::ServerOptions options;
  options.max_body_bytes = 4096;
  const Served served(options);
  auto client = served.client();
  const auto message_at = [&](const HttpResult& result, int status) {
    EXPECT_TRUE(result);
    if (!result) return std::string();
    EXPECT_EQ(result->status, status) << result->body;
    return message_of(result);
  };
  //! The error's kind and key, [kind, key].
  const auto fault_of = [&](const HttpResult& result) {
    if (!result) return json();
    return json{error_of(result)["kind"], error_of(result)["key"]};
  };
  EXPECT_NE(message_at(client.Post("/api/plan", "{\"program\": ", "application/json"), 400)
                .find("request body: malformed JSON"),
            std::string::npos);
  EXPECT_EQ(message_at(client.Post("/api/fk", "[1, 2, 3]", "application/json"), 400),
            "request body: expected a JSON object");
  EXPECT_EQ(message_at(client.Post("/api/fk", "", "application/json"), 400).find("malformed JSON"),
            14u);
  EXPECT_EQ(
      message_at(client.Post("/api/fk", R"({"cylinders": [1.2, 1.2]})", "application/json"), 400),
      "cylinders: expected a list of 3 values, each a length (a number in SI, or a string with "
      "a unit: mm, cm, m, in, ft)");
  EXPECT_EQ(
      message_at(client.Post("/api/fk", R"({"cylinders": [1.2, "x", 1.2]})", "application/json"),
                 400)
          .rfind("cylinders[1]: ", 0),
      0u);
  EXPECT_EQ(
      message_at(client.Post("/api/fk", R"({"cylinders": [1.2, null, 1.2]})", "application/json"),
                 400),
      "cylinders[1]: expected a length (a number in SI, or a string with a unit: mm, cm, m, in, "
      "ft), "
      "got null");
  EXPECT_EQ(
      message_at(client.Post("/api/fk", R"({"cylinder": [1, 1, 1]})", "application/json"), 400),
      "cylinder: unknown key (did you mean cylinders? expected one of: machine, cylinders, "
      "joints)");
  EXPECT_EQ(message_at(client.Post("/api/ik", R"({"tip": [2, 0]})", "application/json"), 400),
            "bucket_angle: missing required key");
  EXPECT_EQ(message_at(client.Post("/api/plan", R"({"program": 3})", "application/json"), 400),
            "program: expected a map of keys, as in a program file");
  EXPECT_EQ(message_at(client.Post("/api/fk", std::string(5000, ' '), "application/json"), 413),
            "request body: larger than the server's limit of 4096 bytes");
  EXPECT_EQ(message_at(client.Get("/api/plan"), 404), "no such resource: GET /api/plan");
  EXPECT_EQ(message_at(client.Delete("/api/machines"), 404),
            "no such resource: DELETE /api/machines");
  // Each answer's kind, and the key it names (from the body's root), whatever the route.
  EXPECT_EQ(fault_of(client.Post("/api/plan", "{\"program\": ", "application/json")),
            json({"syntax", nullptr}));
  EXPECT_EQ(fault_of(client.Post("/api/fk", R"({"cylinder": [1, 1, 1]})", "application/json")),
            json({"key", "cylinder"}));
  EXPECT_EQ(fault_of(client.Post("/api/ik", R"({"tip": [2, 0]})", "application/json")),
            json({"key", "bucket_angle"}));
  EXPECT_EQ(
      fault_of(client.Post("/api/fk", R"({"cylinders": [1.2, null, 1.2]})", "application/json")),
      json({"key", "cylinders[1]"}));
  EXPECT_EQ(fault_of(client.Post("/api/fk", R"({"cylinders": [1.2, "1.2 kg", 1.2]})",
                                 "application/json")),
            json({"value", "cylinders[1]"}));
  EXPECT_EQ(fault_of(client.Post("/api/teach", R"({"levers": {"t": [0, 1], "boom": [0, 1]}})",
                                 "application/json")),
            json({"key", "levers.arm"}));
  EXPECT_EQ(fault_of(client.Post("/api/fk", std::string(5000, ' '), "application/json")),
            json({"limit", nullptr}));
  EXPECT_EQ(fault_of(client.Get("/api/plan")), json({nullptr, nullptr}));
  // Still serving.
  const auto list = client.Get("/api/machines");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->status, 200);
}

TEST(Server, RefusesToAnswerWithATableLongerThanItsLimit) {
  exmo::app::ServerOptions options;
  options.max_samples = 50;
  const Served served(options);
  auto client = served.client();
  const auto result =
      client.Post("/api/plan", json{{"program", ptp1_program}}.dump(), "application/json");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 422);
  EXPECT_EQ(message_of(result),
            "the plan would have 1201 set points; the server answers with at most 50 (0.5 s at 10 "
            "ms): run `exmo plan` instead");
  EXPECT_EQ(error_of(result)["kind"], "limit");
}

TEST(Server, DropsAClientThatStallsMidRequest) {
  exmo::app::ServerOptions options;
  options.socket_timeout = std::chrono::seconds(1);
  const Served served(options);
  const int stalled = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(stalled, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(served.port()));
  inet_pton(AF_INET, "127.0.0.1", &address.sin_addr);
  ASSERT_EQ(connect(stalled, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  const std::string partial = fmt::format(
      "POST /api/fk HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Type: application/json\r\n"
      "Content-Length: 100\r\n\r\n{{",
      served.port());
  ASSERT_EQ(send(stalled, partial.data(), partial.size(), 0), static_cast<ssize_t>(partial.size()));
  const auto start = std::chrono::steady_clock::now();
  // Others are served while it stalls.
  auto client = served.client();
  const auto list = client.Get("/api/machines");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->status, 200);
  // After its socket timeout the server gives up on the stalled request: it answers 400 with
  // a JSON error and closes the connection.
  std::string answer;
  std::array<char, 4096> buffer{};
  while (true) {
    pollfd wait{stalled, POLLIN, 0};
    ASSERT_EQ(poll(&wait, 1, 5000), 1) << "the server kept the stalled connection open";
    const ssize_t received = recv(stalled, buffer.data(), buffer.size(), 0);
    if (received <= 0) break;
    answer.append(buffer.data(), static_cast<std::size_t>(received));
  }
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  close(stalled);
  EXPECT_TRUE(answer.starts_with("HTTP/1.1 400")) << answer;
  const auto body = answer.find("\r\n\r\n");
  ASSERT_NE(body, std::string::npos) << answer;
  EXPECT_EQ(json::parse(answer.substr(body + 4)),
            json({{"error",
                   {{"message", "POST /api/fk: the request's body was not complete within 1 s"},
                    {"kind", "syntax"},
                    {"key", nullptr},
                    {"line", nullptr}}}}));
  EXPECT_GT(waited, 0.5);
  EXPECT_LT(waited, 4.0);
}

//! One request of client `c`'s `r`-th turn, cycling through the routes with values of its own;
//! what is wrong with the answer, or nothing.
std::string request_and_check(HttpClient& client, int c, int r) {
  const double boom = 1.0 + 0.01 * c + 0.0001 * r;
  const auto failed = [](const HttpResult& result, int status) -> std::string {
    if (!result) return "no answer: " + result.error();
    if (result->status != status) return fmt::format("status {}: {}", result->status, result->body);
    return "";
  };
  switch (r % 5) {
    case 0: {
      const auto result = client.Get("/api/machines");
      if (auto wrong = failed(result, 200); !wrong.empty()) return wrong;
      return body_of(result).size() == 2 ? "" : "list: " + result->body;
    }
    case 1: {
      const auto result =
          client.Post("/api/fk", json{{"cylinders", {boom, 1.2, 1.0}}}.dump(), "application/json");
      if (auto wrong = failed(result, 200); !wrong.empty()) return wrong;
      return body_of(result)["cylinders"][0].get<double>() == boom ? "" : "fk of another request";
    }
    case 2: {
      const auto result = client.Post("/api/ik", R"({"tip": [2.65, -0.3], "bucket_angle": -2.0})",
                                      "application/json");
      if (auto wrong = failed(result, 200); !wrong.empty()) return wrong;
      return std::abs(body_of(result)["cylinders"][0].get<double>() - 1.137385) < 1e-6 ? "" : "ik";
    }
    case 3: {
      json program = ptp2_program;
      program["points"][0][0] = boom;
      const auto result =
          client.Post("/api/plan", json{{"program", program}}.dump(), "application/json");
      if (auto wrong = failed(result, 200); !wrong.empty()) return wrong;
      const double first = body_of(result)["plot"]["series"]["cylinders"]["boom"][0];
      return std::abs(first - boom) < 1e-6 ? "" : "plan of another request";
    }
    default:
      return failed(client.Post("/api/fk", "{bad", "application/json"), 400);
  }
}

TEST(Server, ServesAThousandRequestsFromEightConcurrentClients) {
  const Served served;
  constexpr int clients = 8, requests_each = 125;
  std::atomic<int> answered{0};
  std::vector<std::string> failures(clients);
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      auto client = served.client();
      for (int r = 0; r < requests_each; ++r) {
        const std::string wrong = request_and_check(client, c, r);
        if (wrong.empty()) {
          ++answered;
        } else if (std::count(failures[c].begin(), failures[c].end(), '\n') < 3) {
          failures[c] += fmt::format("request {}: {}\n", r, wrong);
        }
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (int c = 0; c < clients; ++c) EXPECT_EQ(failures[c], "") << "client " << c;
  EXPECT_EQ(answered.load(), clients * requests_each);
}

}  // namespace
