#include "exmo/io/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string_view>
#include <vector>

#include "exmo/core/fences.hpp"
#include "exmo/core/kinematics.hpp"
#include "exmo/io/output_folder.hpp"
#include "exmo/io/plan_files.hpp"
#include "exmo/io/simulation_files.hpp"
#include "exmo/sim/simulation.hpp"

// The assets embedded at build time by cmake/embed.cmake (cmake/report.cmake lists them).
namespace exmo::report_assets {
std::string_view uplot_js();
std::string_view uplot_css();
std::string_view report_js();
std::string_view report_css();
}  // namespace exmo::report_assets

namespace exmo {
namespace {

using nlohmann::json;

//! The tool path in the x–y view keeps at most this many points (uPlot draws x–y lines as given,
//! and a screen has fewer pixels than a long table has rows).
constexpr std::size_t max_path_points{2000};

//! A value rounded to `digits` decimals, so that the page carries no meaningless digits.
double rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(value * scale) / scale;
}

json column(const std::vector<SetPoint>& rows, auto&& value, int digits) {
  json out = json::array();
  for (const SetPoint& row : rows) out.push_back(rounded(value(row), digits));
  return out;
}

json triple(const Vec3& value, int digits) {
  return {{"boom", rounded(value[0], digits)},
          {"arm", rounded(value[1], digits)},
          {"bucket", rounded(value[2], digits)}};
}

//! A polyline as uPlot's x–y series data: [[x...], [y...]].
json polyline(const std::vector<Vec2>& points) {
  json xs = json::array(), ys = json::array();
  for (const Vec2& point : points) {
    xs.push_back(rounded(point.x(), 5));
    ys.push_back(rounded(point.y(), 5));
  }
  return json::array({xs, ys});
}

json marks_json(const PlanMarks& marks) {
  json stretches = json::array();
  for (const PlanStretch& stretch : marks.stretches) {
    stretches.push_back({{"start", rounded(stretch.start_time, 6)},
                         {"end", rounded(stretch.end_time, 6)},
                         {"what", stretch.what}});
  }
  json design = json::array(), existing = json::array();
  for (const std::vector<Vec2>& run : marks.design) design.push_back(polyline(run));
  for (const std::vector<Vec2>& run : marks.existing) existing.push_back(polyline(run));
  return {{"nodes", polyline(marks.node_tips)},
          {"velocities", polyline(marks.node_velocities)},
          {"planned_path", polyline(marks.planned_path)},
          {"design", design},
          {"existing", existing},
          {"stretches", stretches}};
}

//! The bodies, cylinders and bucket linkage of the fixture at one instant, as outlines. A
//! machine driven in joint angles has only its three links.
json fixture_outlines(const FixturePoints& p, Space coordinates) {
  if (coordinates == Space::Joints) {
    return {{"boom", polyline({p.boom_foot, p.arm_pin})},
            {"arm", polyline({p.arm_pin, p.bucket_pin})},
            {"bucket", polyline({p.bucket_pin, p.tip})}};
  }
  return {
      {"boom",
       polyline({p.boom_foot, p.boom_cylinder_rod, p.arm_cylinder_base, p.arm_pin, p.boom_foot})},
      {"arm", polyline({p.arm_cylinder_rod, p.bucket_cylinder_base, p.arm_pin, p.rocker_pivot,
                        p.bucket_pin, p.arm_pin, p.arm_cylinder_rod})},
      {"bucket", polyline({p.bucket_pin, p.link_pin, p.tip, p.bucket_pin})},
      {"boom_cylinder", polyline({p.boom_cylinder_base, p.boom_cylinder_rod})},
      {"arm_cylinder", polyline({p.arm_cylinder_base, p.arm_cylinder_rod})},
      {"bucket_cylinder", polyline({p.bucket_cylinder_base, p.rod_eye})},
      {"linkage", polyline({p.rocker_pivot, p.rod_eye, p.link_pin})},
  };
}

//! The joint angles at time t, linearly between the table's rows: enough to draw where a part was.
Vec3 joints_at(const std::vector<SetPoint>& rows, double t) {
  const auto after = std::lower_bound(rows.begin(), rows.end(), t,
                                      [](const SetPoint& row, double at) { return row.t < at; });
  if (after == rows.begin()) return rows.front().joints;
  if (after == rows.end()) return rows.back().joints;
  const SetPoint& before = *(after - 1);
  const double share = (t - before.t) / std::max(after->t - before.t, 1e-12);
  return before.joints + share * (after->joints - before.joints);
}

//! The point of `part` nearest the fence at the approach's instant, searched along the part's
//! segments (a body's nearest point to a zone may lie between its ends).
Vec2 approach_point(const Machine& machine, const std::vector<SetPoint>& rows, const Fence& fence,
                    const FenceApproach& approach) {
  FixtureOutline fixture;
  fixture_outline(machine, bucket_outline(machine), joints_at(rows, approach.t), fixture);
  // Each candidate is measured as if it were the teeth, a single point.
  FixtureOutline probe;
  const auto distance = [&](const Vec2& point) {
    probe.teeth = point;
    return clearance(fence, GuardedPart::Teeth, probe);
  };
  std::vector<Vec2> chain;
  switch (approach.part) {
    case GuardedPart::Teeth:
      chain = {fixture.teeth};
      break;
    case GuardedPart::BucketPin:
      chain = {fixture.bucket_pin};
      break;
    case GuardedPart::ArmPin:
      chain = {fixture.arm_pin};
      break;
    case GuardedPart::Arm:
      chain = {fixture.arm_pin, fixture.bucket_pin};
      break;
    case GuardedPart::Boom:
      // A fence the foot is beyond guards the boom by its arm pin alone (clearance()).
      chain = distance(fixture.boom_foot) < 0.0
                  ? std::vector<Vec2>{fixture.arm_pin}
                  : std::vector<Vec2>{fixture.boom_foot, fixture.arm_pin};
      break;
    case GuardedPart::Bucket:
      chain.assign(fixture.bucket.begin(), fixture.bucket.begin() + fixture.bucket_vertices);
      chain.push_back(fixture.bucket.front());
      break;
  }
  constexpr int steps{64};
  Vec2 best = chain.front();
  for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
    for (int i = 0; i <= steps; ++i) {
      const Vec2 point = chain[k] + (chain[k + 1] - chain[k]) * (static_cast<double>(i) / steps);
      if (distance(point) < distance(best)) best = point;
    }
  }
  return best;
}

//! The program's fences as the x–y view draws them, each with its closest approach.
json fences_json(const Plan& plan) {
  json out = json::array();
  for (std::size_t i = 0; i < plan.fences.fences.size(); ++i) {
    const Fence& fence = plan.fences.fences[i];
    json item = {{"type", name(fence.type)},
                 {"label", fmt::format("fences[{}] ({})", i, fence.describe())},
                 {"level", rounded(fence.level, 6)},
                 {"polygon", polyline(fence.polygon)}};
    for (const FenceApproach& approach : plan.summary.fences) {
      if (approach.fence != i || plan.table.rows.empty()) continue;
      const Vec2 point = approach_point(plan.machine, plan.table.rows, fence, approach);
      item["approach"] = {{"part", name(approach.part)},
                          {"clearance", rounded(approach.clearance, 6)},
                          {"t", rounded(approach.t, 6)},
                          {"tip", {rounded(approach.tip.x(), 5), rounded(approach.tip.y(), 5)}},
                          {"point", {rounded(point.x(), 5), rounded(point.y(), 5)}}};
    }
    out.push_back(item);
  }
  return out;
}

json machine_json(const Machine& machine) {
  const Vec2 foot = Vec2::Zero();
  const Vec2& base = machine.boom_cylinder_base;
  // The base is drawn as the plate that carries the boom foot and the boom cylinder's base pin,
  // down to the ground.
  const double back = std::min(foot.x(), base.x()) - 0.25 * machine.boom_length;
  const double ground = machine.ground_y;
  return {{"name", machine.name},
          {"source", machine.source},
          {"ground_y", machine.ground_y},
          {"coordinates", machine.coordinates == Space::Joints ? "joints" : "cylinders"},
          // The drives' ranges: the cylinder strokes, or a joint machine's joint limits.
          {"min_lengths", triple(machine.min_coordinates(), 6)},
          {"max_lengths", triple(machine.max_coordinates(), 6)},
          {"base", polyline({foot, base, Vec2(base.x(), ground), Vec2(back, ground),
                             Vec2(back, foot.y()), foot})}};
}

//! JSON text safe inside a <script> element: no '<' that could close it or open a comment.
std::string script_safe(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

std::string html_escaped(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

namespace {

json simulation_json(const SimulationResult& result) {
  const std::vector<TrackingSample>& samples = result.samples;
  const auto column = [&](auto&& value, int digits) {
    json values = json::array();
    for (const TrackingSample& s : samples) values.push_back(rounded(value(s), digits));
    return values;
  };
  json series;
  series["t"] = column([](const TrackingSample& s) { return s.t; }, 6);
  for (const Drive drive : drives) {
    const int i = index(drive);
    const std::string key(name(drive));
    series["set_point"][key] = column([i](const TrackingSample& s) { return s.set_point[i]; }, 6);
    series["actual"][key] = column([i](const TrackingSample& s) { return s.actual[i]; }, 6);
    series["output_percent"][key] =
        column([i](const TrackingSample& s) { return s.command[i] * 100.0; }, 2);
  }
  series["tool_x"] = column([](const TrackingSample& s) { return s.tool.x; }, 5);
  series["tool_y"] = column([](const TrackingSample& s) { return s.tool.y; }, 5);
  json gains;
  for (const Drive drive : drives) {
    const PidGains& g = result.gains[index(drive)];
    gains[std::string(name(drive))] = {
        {"Kreg", g.gain}, {"Tireg", g.integral_time}, {"Tdreg", g.derivative_time}};
  }
  return {{"series", series}, {"gains", gains}, {"metrics", metrics_json(result)}};
}

}  // namespace

nlohmann::json report_data_json(const Plan& plan, const SimulationResult* simulation) {
  const Machine& machine = plan.machine;
  const std::vector<SetPoint>& rows = plan.table.rows;
  json data;
  data["summary"] = summary_json(plan.summary);
  data["space"] = plan.table.space == Space::Cylinders ? "cylinders" : "joints";

  constexpr double to_l_min = 60e3;
  constexpr double to_deg = 180.0 / std::numbers::pi;
  json series;
  series["t"] = column(
      rows, [](const SetPoint& r) { return r.t; }, 6);
  for (const Drive drive : drives) {
    const int i = index(drive);
    const std::string key(name(drive));
    series["cylinders"][key] = column(
        rows, [i](const SetPoint& r) { return r.cylinders[i]; }, 7);
    series["cylinder_rates"][key] = column(
        rows, [i](const SetPoint& r) { return r.cylinder_rates[i]; }, 7);
  }
  series["pump_flow_l_min"] = column(
      rows, [](const SetPoint& r) { return r.pump_flow * to_l_min; }, 4);
  series["cutting_angle_deg"] = column(
      rows, [](const SetPoint& r) { return r.cutting_angle * to_deg; }, 3);
  // Where the tool cuts, which the cutting angle's axis is fitted to: the tip below the ground,
  // dragged towards the machine (x falling), as a pass is.
  json cutting = json::array();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    cutting.push_back(k > 0 && rows[k].tool.y < machine.ground_y &&
                      rows[k].tool.x < rows[k - 1].tool.x);
  }
  series["cutting"] = cutting;
  data["series"] = series;
  const auto limits = [&](const CylinderLimits& of) {
    return json{{"pump_flow_l_min", of.pump_flow_m3s * to_l_min},
                {"max_speed", triple(of.max_speed, 6)},
                {"max_acceleration", triple(of.max_acceleration, 6)}};
  };
  data["limits"] = limits(plan.summary.limits);
  data["planning_limits"] = limits(plan.summary.planning_limits);

  const std::size_t stride =
      std::max<std::size_t>(1, (rows.size() + max_path_points - 1) / max_path_points);
  json path_x = json::array(), path_y = json::array();
  for (std::size_t k = 0; k < rows.size(); k += stride) {
    path_x.push_back(rounded(rows[k].tool.x, 5));
    path_y.push_back(rounded(rows[k].tool.y, 5));
  }
  if (!rows.empty() && (rows.size() - 1) % stride != 0) {
    path_x.push_back(rounded(rows.back().tool.x, 5));
    path_y.push_back(rounded(rows.back().tool.y, 5));
  }
  data["tool_path"] = json::array({path_x, path_y});

  data["marks"] = marks_json(plan.marks);
  data["machine"] = machine_json(machine);
  data["fences"] = fences_json(plan);
  data["fixture"] = json::array();
  if (!rows.empty()) {
    const Kinematics kinematics(machine);
    const std::size_t last = rows.size() - 1;
    std::size_t previous = rows.size();
    for (int instant = 0; instant < report_fixture_instants; ++instant) {
      const std::size_t k = static_cast<std::size_t>(std::lround(
          static_cast<double>(last) * instant / std::max(1, report_fixture_instants - 1)));
      if (k == previous) continue;
      previous = k;
      FixturePoints points;
      if (!kinematics.fixture_points(rows[k].joints, points).ok()) continue;
      data["fixture"].push_back({{"t", rounded(rows[k].t, 6)},
                                 {"outlines", fixture_outlines(points, machine.coordinates)}});
    }
  }
  if (simulation) data["simulation"] = simulation_json(*simulation);
  return data;
}

std::string report_html(const Plan& plan, const SimulationResult* simulation) {
  const PlanSummary& s = plan.summary;
  const std::string title = html_escaped(fmt::format("exmo report: {} on {}", s.method, s.machine));
  std::string html;
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<meta name=\"generator\" content=\"exmo\">\n";
  html += "<title>" + title + "</title>\n";
  html += "<style>\n" + std::string(report_assets::uplot_css()) + "\n</style>\n";
  html += "<style>\n" + std::string(report_assets::report_css()) + "\n</style>\n";
  html += "</head>\n<body>\n";
  html += "<main id=\"report\"><h1>" + title + "</h1>\n";
  html +=
      "<noscript>This report draws its plots with JavaScript; enable it to see them.</noscript>\n";
  html += "</main>\n";
  html += "<script type=\"application/json\" id=\"exmo-report-data\">" +
          script_safe(report_data_json(plan, simulation).dump()) + "</script>\n";
  html += "<script>\n" + std::string(report_assets::uplot_js()) + "\n</script>\n";
  html += "<script>\n" + std::string(report_assets::report_js()) + "\n</script>\n";
  html += "</body>\n</html>\n";
  return html;
}

void write_report(const Plan& plan, const std::filesystem::path& file) {
  write_file_atomically(file, [&](std::ostream& out) { out << report_html(plan); });
}

}  // namespace exmo
