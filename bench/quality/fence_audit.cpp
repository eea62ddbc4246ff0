// exmo_fence_audit: random programs of every method with random fences that their ends respect
// (docs/fences.md, docs/performance.md "Fences on random programs"). Each program is planned at
// 10 ms with its fences. A plan must be either refused with a fence named, or clear of every
// fence on the same motion re-planned at 1 ms, checked row by row by the geometry written out
// in tests/fixture_geometry.hpp (zones by points every 5 mm along the guarded bodies), not by
// exmo's fences code. It counts the outcomes per case and, with --check, fails on any plan that
// a fence crosses at 1 ms by more than --tolerance.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "../../tests/fixture_geometry.hpp"
#include "exmo/exmo.hpp"
#include "random_programs.hpp"

namespace {

using namespace random_programs;

const std::vector<std::string> half_planes{"ceiling", "floor", "front_wall", "cab_wall"};
const std::vector<std::string> parts{"teeth", "bucket", "bucket_pin", "arm_pin", "arm", "boom"};

struct AuditFence {
  std::string type;
  double outward_level{0.0};  //!< half-planes: along the outward direction (outward() in m)
  std::vector<Vec2> polygon;  //!< zones
  std::string yaml() const {
    if (type == "zone") {
      std::string points;
      for (const Vec2& p : polygon) points += (points.empty() ? "" : ", ") + point(p);
      return fmt::format("{{type: zone, polygon: [{}]}}", points);
    }
    const bool vertical = type == "ceiling" || type == "floor";
    const double level = type == "ceiling" || type == "front_wall" ? outward_level : -outward_level;
    return fmt::format("{{type: {}, {}: {:.6f}}}", type, vertical ? "y" : "x", level);
  }
};

bool inside(const std::vector<Vec2>& polygon, const Vec2& p) {
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vec2 &a = polygon[i], &b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y())) {
      in = !in;
    }
  }
  return in;
}

//! Points every 5 mm along a body's edges (a point alone, a segment, a closed outline).
std::vector<Vec2> along(const std::vector<Vec2>& body) {
  if (body.size() == 1) return body;
  std::vector<Vec2> points;
  const std::size_t edges = body.size() == 2 ? 1 : body.size();
  for (std::size_t e = 0; e < edges; ++e) {
    const Vec2 &a = body[e], &b = body[(e + 1) % body.size()];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.005)));
    for (int k = 0; k <= steps; ++k) points.push_back(a + (b - a) * (double(k) / steps));
  }
  return points;
}

std::vector<Vec2> body_of(const Pose& p, const std::string& part) {
  if (part == "teeth") return {p.teeth};
  if (part == "bucket_pin") return {p.bucket_pin};
  if (part == "arm_pin") return {p.arm_pin};
  if (part == "arm") return {p.arm_pin, p.bucket_pin};
  if (part == "boom") return {p.foot, p.arm_pin};
  return p.bucket;
}

//! m beyond the fence the deepest guarded part goes at this pose (≤ 0: clear); for a zone, 0 or
//! more when a point of a body, or a corner of the zone within the bucket, is inside.
double beyond(const AuditFence& fence, const Pose& p) {
  double deepest = -std::numeric_limits<double>::infinity();
  for (const std::string& part : parts) {
    if (fence.type != "zone") {
      std::vector<Vec2> points = body_of(p, part);
      // The foot does not move: a fence it is beyond guards the boom by its arm pin.
      if (part == "boom" && outward(fence.type, p.foot) > fence.outward_level) points = {p.arm_pin};
      for (const Vec2& q : points)
        deepest = std::max(deepest, outward(fence.type, q) - fence.outward_level);
      continue;
    }
    std::vector<Vec2> body = body_of(p, part);
    if (part == "boom" && inside(fence.polygon, p.foot)) body = {p.arm_pin};
    for (const Vec2& q : along(body)) {
      if (inside(fence.polygon, q)) deepest = std::max(deepest, 0.0);
    }
    if (part == "bucket") {
      for (const Vec2& corner : fence.polygon) {
        if (inside(body, corner)) deepest = std::max(deepest, 0.0);
      }
    }
  }
  return deepest;
}

//! 1 to 3 fences around the unfenced plan's motion that its first and last rows keep clear of.
std::vector<AuditFence> random_fences(Rng& rng, const exmo::Plan& plan) {
  const exmo::Machine& m = plan.machine;
  const Pose first = pose(m, plan.table.rows.front().joints);
  const Pose last = pose(m, plan.table.rows.back().joints);
  std::vector<AuditFence> fences;
  const int count = rng.integer(1, 3);
  for (int tries = 0; static_cast<int>(fences.size()) < count && tries < 100; ++tries) {
    const int kind = rng.integer(0, 4);
    AuditFence fence;
    if (kind < 4) {
      fence.type = half_planes[static_cast<std::size_t>(kind)];
      double reach = -std::numeric_limits<double>::infinity();
      for (const exmo::SetPoint& row : plan.table.rows) {
        for (const std::string& part : parts) {
          for (const Vec2& q : points_of(pose(m, row.joints), part)) {
            reach = std::max(reach, outward(fence.type, q));
          }
        }
      }
      // From just inside the motion's reach (crossed) to 5 cm beyond it (clear).
      fence.outward_level = reach + rng.uniform(-0.05, 0.05);
    } else {
      fence.type = "zone";
      const std::size_t row =
          static_cast<std::size_t>(rng.integer(0, static_cast<int>(plan.table.rows.size()) - 1));
      const Pose at = pose(m, plan.table.rows[row].joints);
      const Vec2 centre = at.teeth + Vec2(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
      const double w = rng.uniform(0.01, 0.1), h = rng.uniform(0.01, 0.1);
      fence.polygon = {centre + Vec2(-w, -h), centre + Vec2(w, -h), centre + Vec2(w, h),
                       centre + Vec2(-w, h)};
    }
    if (beyond(fence, first) >= -1e-4 || beyond(fence, last) >= -1e-4) continue;
    fences.push_back(fence);
  }
  return fences;
}

struct Tally {
  int programs{0}, unplanned{0}, clear{0}, refused{0}, refused_clear_at_1ms{0}, missed{0};
  int other_refusals{0};
  double worst_miss{0.0};
  double check_seconds{0.0}, plan_seconds{0.0};
  std::string first_miss, first_other;
};

struct Options {
  int count{100};
  std::uint64_t seed{1};
  double tolerance{1e-5};
  bool check{false};
  std::vector<std::string> only_cases;
};

[[noreturn]] void usage(const std::string& why) {
  fmt::print(stderr,
             "exmo_fence_audit: {}\nusage: exmo_fence_audit [--count N] [--seed S] "
             "[--tolerance M] [--case KEY]... [--check]\n",
             why);
  std::exit(2);
}

double seconds_since(std::chrono::steady_clock::time_point begin) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

void audit_one(const Case& c, const Context& context, const Options& options, int index,
               Tally& tally) {
  Rng rng(options.seed, stream_of("fences-" + c.key), static_cast<std::uint64_t>(index));
  std::string yaml;
  exmo::Program program;
  exmo::Plan unfenced;
  try {
    yaml = c.generate(rng, context);
    program = exmo::parse_program(yaml, std::filesystem::current_path(), c.key);
    const auto begin = std::chrono::steady_clock::now();
    unfenced = exmo::plan(program);
    tally.plan_seconds += seconds_since(begin);
  } catch (const GenerationFailure&) {
    ++tally.unplanned;
    return;
  } catch (const exmo::Error&) {
    ++tally.unplanned;
    return;
  }
  const std::vector<AuditFence> fences = random_fences(rng, unfenced);
  if (fences.empty()) {
    ++tally.unplanned;
    return;
  }
  ++tally.programs;
  std::string listed;
  for (const AuditFence& fence : fences) listed += (listed.empty() ? "" : ", ") + fence.yaml();
  const std::string fenced_yaml = yaml + "fences: [" + listed + "]\n";

  // The same motion at 1 ms, each row against each fence by the geometry written out here.
  exmo::Program fine = program;
  fine.sample_time = 0.001;
  double deepest = -std::numeric_limits<double>::infinity();
  try {
    for (const exmo::SetPoint& row : exmo::plan(fine).table.rows) {
      const Pose p = pose(unfenced.machine, row.joints);
      for (const AuditFence& fence : fences) deepest = std::max(deepest, beyond(fence, p));
    }
  } catch (const exmo::Error&) {
    --tally.programs;
    ++tally.unplanned;
    return;
  }

  const exmo::Program fenced =
      exmo::parse_program(fenced_yaml, std::filesystem::current_path(), c.key);
  const exmo::Kinematics kinematics(fenced.machine);
  const auto begin = std::chrono::steady_clock::now();
  exmo::closest_approaches(kinematics, unfenced.table, fenced.fences);
  tally.check_seconds += seconds_since(begin);
  try {
    exmo::plan(fenced);
    ++tally.clear;
    if (deepest > options.tolerance) {
      ++tally.missed;
      tally.worst_miss = std::max(tally.worst_miss, deepest);
      if (tally.first_miss.empty()) {
        tally.first_miss = fmt::format("index {}: {:.6f} m beyond at 1 ms", index, deepest);
      }
    }
  } catch (const exmo::Error& error) {
    const std::string message = error.what();
    if (message.find("fences[") == std::string::npos) {
      ++tally.other_refusals;
      if (tally.first_other.empty())
        tally.first_other = fmt::format("index {}: {}", index, message);
      return;
    }
    ++tally.refused;
    if (deepest < 0.0) ++tally.refused_clear_at_1ms;
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    const auto value = [&]() -> std::string {
      if (k + 1 >= argc) usage(arg + " needs a value");
      return argv[++k];
    };
    try {
      if (arg == "--count") {
        options.count = std::stoi(value());
        if (options.count < 1) usage("--count must be at least 1");
      } else if (arg == "--seed") {
        options.seed = std::stoull(value());
      } else if (arg == "--tolerance") {
        options.tolerance = std::stod(value());
      } else if (arg == "--case") {
        options.only_cases.push_back(value());
      } else if (arg == "--check") {
        options.check = true;
      } else {
        usage("unknown argument " + arg);
      }
    } catch (const std::logic_error&) {
      usage(arg + ": not a number");
    }
  }
  const exmo::Machine machine = exmo::load_machine("exact");
  const Context context{machine, exmo::Kinematics(machine), 0.01};
  fmt::print(
      "{} programs per row on `exact`, seed {}, 1–3 random fences each that the first and last "
      "rows keep clear of; every part guarded. Clear: planned, and at 1 ms no guarded part "
      "beyond a fence by more than {} m (missed: beyond it); refused: with a fence named "
      "(clear at 1 ms: refused though the 1 ms rows are clear). Check: the fence check's time "
      "on the 10 ms table against planning without fences.\n\n",
      options.count, options.seed, options.tolerance);
  fmt::print(
      "| case | fenced | clear | refused (clear at 1 ms) | missed | other refusals | check / plan "
      "|\n");
  fmt::print("|---|---:|---:|---:|---:|---:|---:|\n");
  int missed = 0, other = 0;
  for (const Case& c : cases()) {
    if (!options.only_cases.empty() &&
        std::find(options.only_cases.begin(), options.only_cases.end(), c.key) ==
            options.only_cases.end()) {
      continue;
    }
    Tally tally;
    for (int index = 0; index < options.count; ++index)
      audit_one(c, context, options, index, tally);
    fmt::print("| {} | {} | {} | {} ({}) | {} | {} | {:.1f}% |\n", c.key, tally.programs,
               tally.clear, tally.refused, tally.refused_clear_at_1ms, tally.missed,
               tally.other_refusals,
               tally.plan_seconds > 0.0 ? 100.0 * tally.check_seconds / tally.plan_seconds : 0.0);
    if (!tally.first_miss.empty()) fmt::print(stderr, "{}: missed, {}\n", c.key, tally.first_miss);
    if (!tally.first_other.empty())
      fmt::print(stderr, "{}: refused, {}\n", c.key, tally.first_other);
    missed += tally.missed;
    other += tally.other_refusals;
  }
  if (options.check && (missed > 0 || other > 0)) {
    fmt::print(stderr, "exmo_fence_audit: {} plans crossed a fence at 1 ms, {} refused otherwise\n",
               missed, other);
    return 1;
  }
  return 0;
}
