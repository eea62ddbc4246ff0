#include "exmo/core/design_profile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "exmo/core/error.hpp"

namespace exmo {
namespace {

//! Where one face meets the plane: from (x0, y0) to (x1, y1), x0 < x1.
struct Piece {
  double x0, y0, x1, y1;
  std::size_t face;
};

//! A point of the TIN in the plane's terms: station along +x, offset to its side, elevation.
struct PlanePoint {
  double station, offset, elevation;
};

//! Where edge (a, b) crosses the plane. Both faces of an edge compute it from the lower index
//! first, so that they meet at exactly the same point.
Vec2 edge_crossing(const std::vector<PlanePoint>& points, std::uint32_t a, std::uint32_t b) {
  if (b < a) std::swap(a, b);
  const PlanePoint& p = points[a];
  const PlanePoint& q = points[b];
  const double t = p.offset / (p.offset - q.offset);
  return {p.station + t * (q.station - p.station), p.elevation + t * (q.elevation - p.elevation)};
}

//! The face's crossing with the plane, when it is a segment of positive length (a face that only
//! touches the plane at a point gives none).
std::optional<Piece> cut_face(const std::vector<PlanePoint>& points,
                              const std::array<std::uint32_t, 3>& face, std::size_t index) {
  Vec2 crossings[3];
  int count = 0;
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t a = face[k], b = face[(k + 1) % 3];
    const double oa = points[a].offset, ob = points[b].offset;
    if (oa == 0.0) {
      crossings[count++] = {points[a].station, points[a].elevation};
    } else if ((oa < 0.0 && ob > 0.0) || (oa > 0.0 && ob < 0.0)) {
      crossings[count++] = edge_crossing(points, a, b);
    }
  }
  if (count < 2) return std::nullopt;
  // Three crossings only when a point lies on the plane and the opposite edge crosses it.
  const auto [low, high] = std::minmax_element(
      crossings, crossings + count, [](const Vec2& p, const Vec2& q) { return p.x() < q.x(); });
  if (!(high->x() > low->x())) return std::nullopt;
  return Piece{low->x(), low->y(), high->x(), high->y(), index};
}

}  // namespace

double DesignProfile::start_x() const {
  return runs.empty() ? 0.0 : runs.front().points.front().x();
}

double DesignProfile::end_x() const { return runs.empty() ? 0.0 : runs.back().points.back().x(); }

std::optional<double> DesignProfile::height_at(double x) const {
  // A station within profile_join_tolerance_m of a run's end is on it: a coordinate given in
  // feet lands a nanometre off the vertex it names.
  const auto run =
      std::upper_bound(runs.begin(), runs.end(), x + profile_join_tolerance_m,
                       [](double at, const ProfileRun& r) { return at < r.points.front().x(); });
  if (run == runs.begin()) return std::nullopt;
  const std::vector<Vec2>& points = std::prev(run)->points;
  if (x > points.back().x() + profile_join_tolerance_m) return std::nullopt;
  x = std::clamp(x, points.front().x(), points.back().x());
  const auto after = std::upper_bound(points.begin(), points.end(), x,
                                      [](double at, const Vec2& p) { return at < p.x(); });
  if (after == points.end()) return points.back().y();
  const Vec2& p = *std::prev(after);
  const Vec2& q = *after;
  return p.y() + (x - p.x()) / (q.x() - p.x()) * (q.y() - p.y());
}

DesignProfile cut_profile(const DesignSurface& surface, const SitePose& pose) {
  const double along_east = std::sin(pose.heading), along_north = std::cos(pose.heading);
  std::vector<PlanePoint> points;
  points.reserve(surface.points.size());
  for (const Eigen::Vector3d& point : surface.points) {
    const double east = point.x() - pose.easting, north = point.y() - pose.northing;
    points.push_back({east * along_east + north * along_north,
                      east * along_north - north * along_east, point.z() - pose.elevation});
  }
  std::vector<Piece> pieces;
  for (std::size_t k = 0; k < surface.faces.size(); ++k) {
    if (const auto piece = cut_face(points, surface.faces[k], k)) pieces.push_back(*piece);
  }
  std::sort(pieces.begin(), pieces.end(), [](const Piece& a, const Piece& b) {
    return a.x0 < b.x0 || (a.x0 == b.x0 && a.x1 < b.x1);
  });
  DesignProfile profile;
  std::size_t last_face = 0;
  for (const Piece& piece : pieces) {
    if (profile.runs.empty() || piece.x0 > profile.end_x() + profile_join_tolerance_m) {
      profile.runs.push_back({{{piece.x0, piece.y0}, {piece.x1, piece.y1}}});
    } else if (piece.x1 <= profile.end_x() + profile_join_tolerance_m) {
      continue;  // an edge that lies in the plane, which both its faces give
    } else if (piece.x0 < profile.end_x() - profile_join_tolerance_m) {
      throw Error(ErrorKind::Value,
                  fmt::format("surface '{}': faces {} and {} overlap in plan at station x = {:.6g} "
                              "m; a TIN has one elevation per plan position",
                              surface.name, last_face + 1, piece.face + 1, piece.x0),
                  ErrorContext::at_key(surface.name));
    } else {
      profile.runs.back().points.push_back({piece.x1, piece.y1});
    }
    last_face = piece.face;
  }
  return profile;
}

std::vector<ProfileStation> sample_profile(const DesignProfile& design,
                                           const DesignProfile* existing, double from_x,
                                           double to_x, double step) {
  if (!(from_x < to_x)) {
    throw Error(
        ErrorKind::Value,
        fmt::format("profile stations: from x = {:g} m must be below to x = {:g} m", from_x, to_x),
        ErrorContext::at_key("from"));
  }
  if (!(step > 0.0)) {
    throw Error(ErrorKind::Value,
                fmt::format("profile stations: the step must be positive, got {:g} m", step),
                ErrorContext::at_key("step"));
  }
  const double intervals = (to_x - from_x) / step;
  if (intervals >= static_cast<double>(max_profile_stations)) {
    throw Error(
        ErrorKind::Value,
        fmt::format("profile stations: a step of {:g} m from {:g} to {:g} m gives more than "
                    "{} stations; take a larger step or a shorter span",
                    step, from_x, to_x, max_profile_stations),
        ErrorContext::at_key("step"));
  }
  // Stations within a millionth of a step of to_x are to_x itself.
  const auto count = static_cast<std::size_t>(std::floor(intervals + 1e-6));
  std::vector<ProfileStation> stations;
  stations.reserve(count + 2);
  const auto station_at = [&](double x) {
    return ProfileStation{x, design.height_at(x), existing ? existing->height_at(x) : std::nullopt};
  };
  for (std::size_t k = 0; k <= count; ++k) {
    stations.push_back(station_at(std::min(from_x + static_cast<double>(k) * step, to_x)));
  }
  if (stations.back().x < to_x) stations.push_back(station_at(to_x));
  return stations;
}

}  // namespace exmo
