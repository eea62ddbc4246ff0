// A design surface: a triangulated irregular network (TIN) on a site's survey grid, as a site
// engineer's LandXML gives it (docs/formats.md "LandXML design surfaces").
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace exmo {

//! One TIN surface in metres. It has one elevation per plan position: its faces do not overlap in
//! plan, and none is vertical.
struct DesignSurface {
  std::string name;
  //! (easting, northing, elevation) of each point, m.
  std::vector<Eigen::Vector3d> points;
  //! The visible faces, each three indices into `points`; where there is none there is no design.
  std::vector<std::array<std::uint32_t, 3>> faces;
};

}  // namespace exmo
