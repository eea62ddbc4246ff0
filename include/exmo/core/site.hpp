// The machine on a site (docs/formats.md "Site"): which design it grades to and where its arm
// plane stands on the survey grid.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace exmo {

//! Where the boom foot stands on the site grid and where the arm plane points.
struct SitePose {
  double easting{0.0};    //!< m, of the boom foot
  double northing{0.0};   //!< m, of the boom foot
  double elevation{0.0};  //!< m, of the boom foot: the machine frame's y = 0
  double heading{0.0};    //!< rad, the azimuth of the machine frame's +x, clockwise from north
};

//! A program's `site` block.
struct Site {
  std::filesystem::path design;         //!< the LandXML file, as read (relative paths resolved)
  std::string surface;                  //!< the design surface's name in it
  std::optional<std::string> existing;  //!< the existing ground's surface in it; none: ground_y
  SitePose machine;
};

}  // namespace exmo
