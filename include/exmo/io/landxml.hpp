// LandXML 1.2 design surfaces (docs/formats.md "LandXML design surfaces"): the TIN surfaces of a
// site engineer's file, read with pugixml, in metres.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "exmo/core/design_surface.hpp"
#include "exmo/core/error.hpp"

namespace exmo {

//! A LandXML file that cannot be read as TIN surfaces: the message names the file, the line, the
//! element and the reason.
class LandXmlError : public Error {
 public:
  explicit LandXmlError(const std::string& message, ErrorKind kind = ErrorKind::Value,
                        ErrorContext context = {})
      : Error(kind, message, std::move(context)) {}
};

//! The TIN surfaces named `names`, in that order, from one read of `file`. Each is
//! LandXML/Surfaces/Surface[@name]/Definition[@surfType="TIN"], its Pnts/P[@id] "northing easting
//! elevation" and its Faces/F of three point ids; a face with i="1" is invisible, no design, and
//! left out. Lengths are converted from Units/Metric or Units/Imperial @linearUnit (meter, foot,
//! USSurveyFoot) to metres. Throws LandXmlError for malformed XML (with its line and byte), no
//! Units, an unknown unit, a surface that is not in the file (listing those that are), a point
//! that is not three numbers or whose id is missing or repeated, a face whose point id is not in
//! Pnts, and a visible face that is degenerate (a point twice, or no area in plan).
std::vector<DesignSurface> load_landxml_surfaces(const std::filesystem::path& file,
                                                 const std::vector<std::string>& names);
//! The one surface `name` of `file`, as load_landxml_surfaces reads it.
DesignSurface load_landxml_surface(const std::filesystem::path& file, const std::string& name);

}  // namespace exmo
