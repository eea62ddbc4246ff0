#include "exmo/core/fences.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

namespace exmo {

std::string_view name(FenceType type) {
  switch (type) {
    case FenceType::Ceiling:
      return "ceiling";
    case FenceType::Floor:
      return "floor";
    case FenceType::FrontWall:
      return "front_wall";
    case FenceType::CabWall:
      return "cab_wall";
    case FenceType::Zone:
      return "zone";
  }
  return "?";
}

std::string_view name(GuardedPart part) {
  switch (part) {
    case GuardedPart::Teeth:
      return "teeth";
    case GuardedPart::Bucket:
      return "bucket";
    case GuardedPart::BucketPin:
      return "bucket_pin";
    case GuardedPart::ArmPin:
      return "arm_pin";
    case GuardedPart::Arm:
      return "arm";
    case GuardedPart::Boom:
      return "boom";
  }
  return "?";
}

std::string Fence::describe() const {
  switch (type) {
    case FenceType::Ceiling:
    case FenceType::Floor:
      return fmt::format("{} at y = {:.3f} m", name(type), level);
    case FenceType::FrontWall:
    case FenceType::CabWall:
      return fmt::format("{} at x = {:.3f} m", name(type), level);
    case FenceType::Zone:
      break;
  }
  Vec2 centre = Vec2::Zero();
  for (const Vec2& vertex : polygon) centre += vertex / static_cast<double>(polygon.size());
  return fmt::format("zone of {} vertices around ({:.3f}, {:.3f}) m", polygon.size(), centre.x(),
                     centre.y());
}

std::vector<Vec2> bucket_outline(const Machine& machine) {
  if (!machine.bucket_outline.empty()) return machine.bucket_outline;
  const Vec2 pin = Vec2::Zero(), teeth(machine.bucket_length, 0.0);
  if (machine.coordinates == Space::Joints) return {pin, teeth};
  return {pin, machine.link_pin, teeth};
}

void fixture_outline(const Machine& machine, const std::vector<Vec2>& outline, const Vec3& joints,
                     FixtureOutline& fixture) {
  const auto turn = [](double angle) { return Vec2(std::cos(angle), std::sin(angle)); };
  const Vec2 boom = turn(joints[0]), arm = turn(joints[0] + joints[1]);
  const double phi = joints[0] + joints[1] + joints[2];
  const Vec2 bucket_x = turn(phi), bucket_y(-bucket_x.y(), bucket_x.x());
  fixture.boom_foot = Vec2::Zero();
  fixture.arm_pin = machine.boom_length * boom;
  fixture.bucket_pin = fixture.arm_pin + machine.arm_length * arm;
  fixture.teeth = fixture.bucket_pin + machine.bucket_length * bucket_x;
  fixture.bucket_vertices = std::min(outline.size(), max_bucket_outline);
  for (std::size_t k = 0; k < fixture.bucket_vertices; ++k) {
    fixture.bucket[k] = fixture.bucket_pin + outline[k].x() * bucket_x + outline[k].y() * bucket_y;
  }
}

namespace {

//! m, how far `point` is on the allowed side of a half-plane fence (negative: beyond it).
double half_plane_side(const Fence& fence, const Vec2& point) {
  switch (fence.type) {
    case FenceType::Ceiling:
      return fence.level - point.y();
    case FenceType::Floor:
      return point.y() - fence.level;
    case FenceType::FrontWall:
      return fence.level - point.x();
    case FenceType::CabWall:
      return point.x() - fence.level;
    case FenceType::Zone:
      break;
  }
  return 0.0;
}

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double length_squared = ab.squaredNorm();
  const double u =
      length_squared > 0.0 ? std::clamp((p - a).dot(ab) / length_squared, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0));
}

double segment_distance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  if (segments_cross(a, b, c, d)) return 0.0;
  return std::min({point_segment_distance(a, c, d), point_segment_distance(b, c, d),
                   point_segment_distance(c, a, b), point_segment_distance(d, a, b)});
}

//! Whether `point` lies inside the closed polygon (crossing number).
bool inside(std::span<const Vec2> polygon, const Vec2& point) {
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vec2 &a = polygon[i], &b = polygon[j];
    if ((a.y() > point.y()) != (b.y() > point.y()) &&
        point.x() < a.x() + (point.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y())) {
      in = !in;
    }
  }
  return in;
}

//! m, the distance from `point` to the polygon's boundary.
double boundary_distance(std::span<const Vec2> polygon, const Vec2& point) {
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    nearest = std::min(nearest, point_segment_distance(point, polygon[j], polygon[i]));
  }
  return nearest;
}

//! Points along a guarded segment at which a crossing's depth is looked for.
constexpr int depth_samples{16};

//! The signed clearance of the guarded body `body` (1 vertex: a point, 2: a segment, more: a
//! closed outline) from the zone `zone`.
double zone_clearance(std::span<const Vec2> zone, std::span<const Vec2> body) {
  const std::size_t edges = body.size() < 2 ? 0 : (body.size() == 2 ? 1 : body.size());
  double depth = 0.0;  // the deepest point of the body inside the zone
  bool crosses = false;
  for (const Vec2& vertex : body) {
    if (inside(zone, vertex)) {
      crosses = true;
      depth = std::max(depth, boundary_distance(zone, vertex));
    }
  }
  double distance =
      body.size() == 1 ? boundary_distance(zone, body[0]) : std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < edges; ++e) {
    const Vec2 &a = body[e], &b = body[(e + 1) % body.size()];
    for (std::size_t i = 0, j = zone.size() - 1; i < zone.size(); j = i++) {
      const double between = segment_distance(a, b, zone[j], zone[i]);
      distance = std::min(distance, between);
      if (between == 0.0) crosses = true;
    }
    if (!crosses) continue;
    for (int k = 1; k < depth_samples; ++k) {
      const Vec2 point = a + (b - a) * (static_cast<double>(k) / depth_samples);
      if (inside(zone, point)) depth = std::max(depth, boundary_distance(zone, point));
    }
  }
  // A zone's corner inside the bucket's outline is as deep as it is from the outline's edge.
  if (body.size() > 2) {
    for (const Vec2& corner : zone) {
      if (inside(body, corner)) {
        crosses = true;
        depth = std::max(depth, boundary_distance(body, corner));
      }
    }
  }
  return crosses ? -depth : distance;
}

}  // namespace

double clearance(const Fence& fence, GuardedPart part, const FixtureOutline& fixture) {
  std::array<Vec2, 2> segment{};
  std::span<const Vec2> body;
  switch (part) {
    case GuardedPart::Teeth:
      body = std::span<const Vec2>(&fixture.teeth, 1);
      break;
    case GuardedPart::BucketPin:
      body = std::span<const Vec2>(&fixture.bucket_pin, 1);
      break;
    case GuardedPart::ArmPin:
      body = std::span<const Vec2>(&fixture.arm_pin, 1);
      break;
    case GuardedPart::Bucket:
      body = std::span<const Vec2>(fixture.bucket.data(), fixture.bucket_vertices);
      break;
    case GuardedPart::Arm:
      segment = {fixture.arm_pin, fixture.bucket_pin};
      body = segment;
      break;
    case GuardedPart::Boom:
      segment = {fixture.boom_foot, fixture.arm_pin};
      body = segment;
      // The foot does not move: a fence it is beyond guards the boom by its arm pin.
      if (fence.type == FenceType::Zone ? inside(fence.polygon, fixture.boom_foot)
                                        : half_plane_side(fence, fixture.boom_foot) < 0.0) {
        body = std::span<const Vec2>(&fixture.arm_pin, 1);
      }
      break;
  }
  if (fence.type == FenceType::Zone) return zone_clearance(fence.polygon, body);
  double nearest = std::numeric_limits<double>::infinity();
  for (const Vec2& vertex : body) nearest = std::min(nearest, half_plane_side(fence, vertex));
  return nearest;
}

namespace {

//! The joint angles between two rows, by the cubic Hermite of their angles and rates; u ∈ [0, 1].
Vec3 hermite(const Vec3& q0, const Vec3& rate0, const Vec3& q1, const Vec3& rate1, double period,
             double u) {
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * q0 + (u3 - 2 * u2 + u) * period * rate0 + (-2 * u3 + 3 * u2) * q1 +
         (u3 - u2) * period * rate1;
}

//! m; a period is split until no stretch of it can come nearer than the best approach less this,
//! or less 1% of the best approach's distance where that is more: a crossing deeper than a
//! micrometre is always found, and a distant approach is not refined beyond what it reports.
constexpr double approach_tolerance{1e-6};
constexpr double relative_tolerance{0.01};
//! The deepest a period is split: 2^-24 of a period is well below a nanosecond at 10 ms.
constexpr int max_split_depth{24};
//! Rows per block: a block whose ends are far enough from a fence for its speed bound is passed
//! over whole, its rows unevaluated.
constexpr std::size_t block_periods{16};

//! What bounds the motion over one period: the speed and acceleration of any guarded point, in
//! m per period and per period².
struct PeriodBound {
  double speed{0.0};
  double acceleration{0.0};
};

}  // namespace

std::vector<FenceApproach> closest_approaches(const Kinematics& kinematics,
                                              const SetPointTable& table, const Fences& fences) {
  std::vector<FenceApproach> approaches(fences.fences.size());
  if (fences.empty() || table.rows.empty()) return approaches;
  const Machine& machine = kinematics.machine();
  const std::vector<Vec2> outline = bucket_outline(machine);
  double bucket_radius = machine.bucket_length;
  for (const Vec2& vertex : outline) bucket_radius = std::max(bucket_radius, vertex.norm());
  // The links' lengths as the guarded parts reach along them: boom, arm, bucket outline.
  const Vec3 link_length(machine.boom_length, machine.arm_length, bucket_radius);

  FixtureOutline fixture;
  const auto nearest_at = [&](const Vec3& joints, std::size_t f, GuardedPart& part) {
    fixture_outline(machine, outline, joints, fixture);
    double nearest = std::numeric_limits<double>::infinity();
    for (const GuardedPart guarded : fences.guard) {
      const double c = clearance(fences.fences[f], guarded, fixture);
      if (c < nearest) {
        nearest = c;
        part = guarded;
      }
    }
    return nearest;
  };

  const std::size_t rows = table.rows.size();
  const double period = table.sample_time;
  // The joints' rates at the rows by central differences (one-sided at the ends): with the rows'
  // angles, the cubic Hermite between them is the continuous motion checked.
  std::vector<Vec3> rates(rows, Vec3::Zero());
  for (std::size_t i = 0; i < rows && rows > 1; ++i) {
    const std::size_t before = i == 0 ? 0 : i - 1, after = std::min(i + 1, rows - 1);
    rates[i] = (table.rows[after].joints - table.rows[before].joints) /
               (static_cast<double>(after - before) * period);
  }
  // Per period, the speed and acceleration of any guarded point: a point of link k moves with
  // the summed rates of the joints before it, Σ_k length_k·|φ̇_k| and
  // Σ_k length_k·(|φ̈_k| + φ̇_k²). The Hermite's rate is (1−u)·r0 + u·r1 + 6u(1−u)·d, d the mean
  // rate less the ends' mean; its acceleration is linear in u, so largest at an end.
  std::vector<PeriodBound> bounds(rows > 0 ? rows - 1 : 0);
  for (std::size_t i = 0; i + 1 < rows; ++i) {
    const Vec3 &r0 = rates[i], &r1 = rates[i + 1];
    const Vec3 step = table.rows[i + 1].joints - table.rows[i].joints;
    const Vec3 rate_bound =
        r0.cwiseAbs().cwiseMax(r1.cwiseAbs()) + 1.5 * (step / period - 0.5 * (r0 + r1)).cwiseAbs();
    const Vec3 acceleration_bound =
        (6.0 * step / period - 4.0 * r0 - 2.0 * r1)
            .cwiseAbs()
            .cwiseMax((-6.0 * step / period + 2.0 * r0 + 4.0 * r1).cwiseAbs()) /
        period;
    double link_rate = 0.0, link_acceleration = 0.0;
    for (int k = 0; k < 3; ++k) {
      link_rate += rate_bound[k];
      link_acceleration += acceleration_bound[k];
      bounds[i].speed += link_length[k] * link_rate * period;
      bounds[i].acceleration +=
          link_length[k] * (link_acceleration + link_rate * link_rate) * period * period;
    }
  }
  // Blocks of rows, each with the fastest of its periods.
  struct Block {
    std::size_t first, last;   // rows
    double speed{0.0};         // m per period
    double acceleration{0.0};  // m per period²
    double lower{0.0};         // the least clearance its ends and bounds allow, per fence
  };
  std::vector<Block> blocks;
  for (std::size_t first = 0; first + 1 < rows; first += block_periods) {
    Block block{first, std::min(first + block_periods, rows - 1)};
    for (std::size_t i = block.first; i < block.last; ++i) {
      block.speed = std::max(block.speed, bounds[i].speed);
      block.acceleration = std::max(block.acceleration, bounds[i].acceleration);
    }
    blocks.push_back(block);
  }

  std::vector<double> at_rows(rows);
  for (std::size_t f = 0; f < fences.fences.size(); ++f) {
    FenceApproach& best = approaches[f];
    Vec3 best_joints = table.rows.front().joints;
    best.fence = f;
    best.clearance = std::numeric_limits<double>::infinity();
    const auto consider = [&](double c, GuardedPart part, double t, const Vec3& joints) {
      if (c >= best.clearance) return;
      best.clearance = c;
      best.part = part;
      best.t = t;
      best_joints = joints;
    };
    const auto row_clearance = [&](std::size_t i) {
      GuardedPart part{};
      at_rows[i] = nearest_at(table.rows[i].joints, f, part);
      consider(at_rows[i], part, table.rows[i].t, table.rows[i].joints);
    };
    const auto tolerance = [&] {
      return std::max(approach_tolerance, relative_tolerance * std::abs(best.clearance));
    };
    // A half-plane's clearance is linear in the points' positions, so it curves no faster than
    // they accelerate; the distance to a zone's corner curves as sharply as a point passes near
    // it (v²/d, d the distance).
    const bool curvature_bounded = fences.fences[f].type != FenceType::Zone;
    // Between two evaluated instants h periods apart, whose clearances are c0 and c1, the
    // clearance is a minimum of distances of body points, each of which changes at most at the
    // points' speed V, so it stays above (c0 + c1 − V·h)/2; where each also curves at most at
    // their acceleration A, above min(c0, c1) − A·h²/8. Only a stretch whose bound is below the
    // best approach so far is looked into, so a crossing between rows is found.
    // A zone's distance curves at most at A + V²/d where every point is at least d from it, and
    // the first bound gives such a d for the stretch when it is positive.
    const auto lower_bound = [&](double c0, double c1, double h, double speed,
                                 double acceleration) {
      const double first_order = 0.5 * (c0 + c1 - speed * h);
      if (!curvature_bounded) {
        if (first_order <= 0.0) return first_order;
        acceleration += speed * speed / first_order;
      }
      return std::max(first_order, std::min(c0, c1) - acceleration * h * h / 8.0);
    };
    row_clearance(0);
    for (const Block& block : blocks) row_clearance(block.last);
    for (Block& block : blocks) {
      block.lower = lower_bound(at_rows[block.first], at_rows[block.last],
                                static_cast<double>(block.last - block.first), block.speed,
                                block.acceleration);
    }
    // Nearest blocks first, so that the best approach is found early and bounds the rest.
    std::sort(blocks.begin(), blocks.end(),
              [](const Block& a, const Block& b) { return a.lower < b.lower; });
    // Within a period, by halving it, its instants on the Hermite between its rows.
    const auto period_search = [&](std::size_t i) {
      const Vec3 &q0 = table.rows[i].joints, &q1 = table.rows[i + 1].joints;
      const Vec3 &r0 = rates[i], &r1 = rates[i + 1];
      const auto at = [&](double u) {
        GuardedPart part{};
        const Vec3 joints = hermite(q0, r0, q1, r1, period, u);
        const double c = nearest_at(joints, f, part);
        consider(c, part, table.rows[i].t + u * period, joints);
        return c;
      };
      struct Stretch {
        double u0, u1, c0, c1;
        int depth;
      };
      std::array<Stretch, 2 * max_split_depth + 2> stack{};
      std::size_t size = 0;
      stack[size++] = {0.0, 1.0, at_rows[i], at_rows[i + 1], 0};
      while (size > 0) {
        const Stretch s = stack[--size];
        const double lower =
            lower_bound(s.c0, s.c1, s.u1 - s.u0, bounds[i].speed, bounds[i].acceleration);
        if (lower >= best.clearance - tolerance() || s.depth == max_split_depth) continue;
        const double mid = 0.5 * (s.u0 + s.u1), c = at(mid);
        stack[size++] = {s.u0, mid, s.c0, c, s.depth + 1};
        stack[size++] = {mid, s.u1, c, s.c1, s.depth + 1};
      }
    };
    for (const Block& block : blocks) {
      if (block.lower >= best.clearance - tolerance()) break;
      // Rows first..last, their ends evaluated; a range is passed over when its ends and its
      // fastest period keep it from the best approach, else split at its middle row.
      std::array<std::pair<std::size_t, std::size_t>, 2 * block_periods> ranges{};
      std::size_t size = 0;
      ranges[size++] = {block.first, block.last};
      while (size > 0) {
        const auto [first, last] = ranges[--size];
        double speed = 0.0, acceleration = 0.0;
        for (std::size_t i = first; i < last; ++i) {
          speed = std::max(speed, bounds[i].speed);
          acceleration = std::max(acceleration, bounds[i].acceleration);
        }
        const double lower = lower_bound(at_rows[first], at_rows[last],
                                         static_cast<double>(last - first), speed, acceleration);
        if (lower >= best.clearance - tolerance()) continue;
        if (last - first == 1) {
          period_search(first);
          continue;
        }
        const std::size_t middle = (first + last) / 2;
        row_clearance(middle);
        ranges[size++] = {middle, last};
        ranges[size++] = {first, middle};
      }
    }
    const ToolPose tool = kinematics.tool_from_joints(best_joints);
    best.tip = Vec2(tool.x, tool.y);
  }
  return approaches;
}

namespace {

//! "above", "below", "beyond", "behind" or "inside": where a part beyond the fence is.
std::string_view beyond(FenceType type) {
  switch (type) {
    case FenceType::Ceiling:
      return "above";
    case FenceType::Floor:
      return "below";
    case FenceType::FrontWall:
      return "beyond";
    case FenceType::CabWall:
      return "behind";
    case FenceType::Zone:
      return "inside";
  }
  return "beyond";
}

std::string part_words(GuardedPart part) {
  switch (part) {
    case GuardedPart::Teeth:
      return "the teeth";
    case GuardedPart::Bucket:
      return "the bucket's outline";
    case GuardedPart::BucketPin:
      return "the bucket pin";
    case GuardedPart::ArmPin:
      return "the arm pin";
    case GuardedPart::Arm:
      return "the arm";
    case GuardedPart::Boom:
      return "the boom";
  }
  return "?";
}

}  // namespace

std::vector<FenceApproach> check_fences(
    const Kinematics& kinematics, const SetPointTable& table, const Fences& fences,
    const std::function<std::string(const FenceApproach&)>& where) {
  std::vector<FenceApproach> approaches = closest_approaches(kinematics, table, fences);
  std::vector<FenceApproach> breaks;
  for (const FenceApproach& approach : approaches) {
    if (approach.clearance < 0.0) breaks.push_back(approach);
  }
  if (breaks.empty()) return approaches;
  std::sort(breaks.begin(), breaks.end(), [](const FenceApproach& a, const FenceApproach& b) {
    return a.clearance < b.clearance;
  });
  const FenceApproach& worst = breaks.front();
  const Fence& fence = fences.fences[worst.fence];
  std::string message =
      fmt::format("fences[{}] ({}): {} goes {:.3f} m {} it at {:.3f} s{}", worst.fence,
                  fence.describe(), part_words(worst.part), -worst.clearance, beyond(fence.type),
                  worst.t, where ? where(worst) : std::string());
  for (std::size_t k = 1; k < breaks.size(); ++k) {
    const FenceApproach& other = breaks[k];
    message += fmt::format("{} fences[{}] ({}) by {} {:.3f} m at {:.3f} s",
                           k == 1 ? "; it also crosses" : ",", other.fence,
                           fences.fences[other.fence].describe(), part_words(other.part),
                           -other.clearance, other.t);
  }
  throw FenceError(worst, message);
}

}  // namespace exmo
