// Work-space fences: a ceiling, a floor, walls and no-go zones in the machine's x–y frame that
// no guarded part of the fixture may cross (docs/fences.md), and the closest approach of a
// set-point table's continuous motion to each of them.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "exmo/core/error.hpp"
#include "exmo/core/kinematics.hpp"
#include "exmo/core/setpoints.hpp"

namespace exmo {

//! What a fence keeps the guarded parts out of.
enum class FenceType {
  Ceiling,    //!< above y = level
  Floor,      //!< below y = level
  FrontWall,  //!< beyond x = level
  CabWall,    //!< nearer than x = level, on the cab's side
  Zone        //!< inside a polygon
};
//! "ceiling", "floor", "front_wall", "cab_wall" or "zone", as program files name them.
std::string_view name(FenceType type);

struct Fence {
  FenceType type{FenceType::Ceiling};
  double level{0.0};          //!< m: a ceiling's or floor's y, a wall's x
  std::vector<Vec2> polygon;  //!< m, a zone's vertices in order (at least 3, not crossing)
  //! "ceiling at y = 1.200 m", "zone (2.000, -0.800) … (2.000, -0.600) m"
  std::string describe() const;
};

//! The parts of the fixture a fence guards: points, and bodies as segments or an outline.
enum class GuardedPart {
  Teeth,      //!< the teeth's tip
  Bucket,     //!< the bucket's outline (Machine::bucket_outline)
  BucketPin,  //!< the arm–bucket pin
  ArmPin,     //!< the boom–arm pin
  Arm,        //!< the arm, as the segment between its pins
  Boom        //!< the boom, from its foot to the arm pin
};
inline constexpr std::array<GuardedPart, 6> all_guarded_parts{
    GuardedPart::Teeth,  GuardedPart::Bucket, GuardedPart::BucketPin,
    GuardedPart::ArmPin, GuardedPart::Arm,    GuardedPart::Boom};
//! "teeth", "bucket", "bucket_pin", "arm_pin", "arm" or "boom", as `guard:` names them.
std::string_view name(GuardedPart part);

//! m; the default band before a fence in which motion toward it slows (closed loop, levers).
inline constexpr double default_fence_margin{0.1};

//! A program's fences: what they are, which parts they guard, and the band before them.
struct Fences {
  std::vector<Fence> fences;
  double margin{default_fence_margin};  //!< m
  std::vector<GuardedPart> guard{all_guarded_parts.begin(), all_guarded_parts.end()};
  bool empty() const { return fences.empty(); }
};

//! The most vertices a bucket outline may have, so that the fixture's outline needs no heap.
inline constexpr std::size_t max_bucket_outline{16};

//! Where the guarded parts are at one pose, in the machine frame.
struct FixtureOutline {
  Vec2 boom_foot{Vec2::Zero()}, arm_pin{Vec2::Zero()}, bucket_pin{Vec2::Zero()};
  Vec2 teeth{Vec2::Zero()};
  std::array<Vec2, max_bucket_outline> bucket{};  //!< the outline's vertices, in order
  std::size_t bucket_vertices{0};
};

//! The bucket's outline in the bucket frame: the machine's, or without one the triangle of the
//! bucket pin, the link pin and the teeth (on a joint machine, which has no link pin, the segment
//! from the pin to the teeth).
std::vector<Vec2> bucket_outline(const Machine& machine);

//! The guarded parts at joint angles θ; `outline` is bucket_outline(machine). No allocation.
void fixture_outline(const Machine& machine, const std::vector<Vec2>& outline, const Vec3& joints,
                     FixtureOutline& fixture);

//! m; how far `part` is from `fence` on the allowed side, negative by how far it is beyond. For
//! a zone, the distance between the part and the polygon, and inside it the negative depth of
//! the part's deepest vertex (or of a polygon vertex the part's outline encloses). A fence that
//! the boom foot itself is beyond (a cab wall in front of the foot) guards the boom by its arm
//! pin alone, since no motion moves the foot. No allocation.
double clearance(const Fence& fence, GuardedPart part, const FixtureOutline& fixture);

//! A fence's closest approach over a motion: which guarded part, how near, and when.
struct FenceApproach {
  std::size_t fence{0};                  //!< its index in Fences::fences
  GuardedPart part{GuardedPart::Teeth};  //!< the part that came nearest
  double clearance{0.0};                 //!< m, negative: beyond the fence by that much
  double t{0.0};                         //!< s
  Vec2 tip{Vec2::Zero()};                //!< m, the teeth's tip at that instant
};

//! The closest approach to each fence of the guarded parts over the table's continuous motion:
//! the joint angles are interpolated between rows by the cubic Hermite of their angles and their
//! rates by central differences, and only the stretches whose bounds (from the parts' speed and
//! acceleration and the clearances at their ends) admit a nearer approach than found so far are
//! looked into, down to instants within a period, so a crossing between two samples is found.
//! One per fence, in the fences' order.
std::vector<FenceApproach> closest_approaches(const Kinematics& kinematics,
                                              const SetPointTable& table, const Fences& fences);

//! A table whose motion crosses a fence.
class FenceError : public Error {
 public:
  FenceError(FenceApproach approach, const std::string& message)
      : Error(ErrorKind::Limit, message, ErrorContext::of_value(-approach.clearance, 0.0)),
        approach(approach) {}
  FenceApproach approach;  //!< the worst break
};

//! Throws FenceError for the deepest break of any fence by the table's continuous motion:
//! "fences[2] (ceiling at y = 1.200 m): the bucket pin is 0.034 m beyond it at 3.420 s{where}",
//! `where` saying where that is in the program's words (given the break's approach), followed by
//! every other fence broken. Returns the approaches of a table that breaks none.
std::vector<FenceApproach> check_fences(
    const Kinematics& kinematics, const SetPointTable& table, const Fences& fences,
    const std::function<std::string(const FenceApproach&)>& where = {});

}  // namespace exmo
