// LandXML design surfaces: hand-made files in tests/data/landxml/ read to the numbers written in
// them, in metres whatever the file's unit, and each bad file refused with one line naming the
// file, the element and the reason.
#include <gtest/gtest.h>

#include <string>

#include "exmo/exmo.hpp"

namespace {

const std::string data_dir = std::string(EXMO_SOURCE_DIR) + "/tests/data/landxml/";

//! The message of the LandXmlError that reading `surfaces` of `file` throws; empty if none.
std::string error_of(const std::string& file, const std::vector<std::string>& surfaces) {
  try {
    exmo::load_landxml_surfaces(data_dir + file, surfaces);
  } catch (const exmo::LandXmlError& error) {
    return error.what();
  }
  return {};
}

TEST(LandXml, ReadsAPlaneAndABenchInMetres) {
  const exmo::DesignSurface surface =
      exmo::load_landxml_surface(data_dir + "plane_bench_m.xml", "Subgrade");
  EXPECT_EQ(surface.name, "Subgrade");
  ASSERT_EQ(surface.points.size(), 8u);
  ASSERT_EQ(surface.faces.size(), 6u);
  // P id="3" is "2000.000 1008.000 99.200": northing first, then easting.
  EXPECT_DOUBLE_EQ(surface.points[2].x(), 1008.0);
  EXPECT_DOUBLE_EQ(surface.points[2].y(), 2000.0);
  EXPECT_DOUBLE_EQ(surface.points[2].z(), 99.2);
  // F "3 5 6", the third face, as 0-based indices into the points.
  EXPECT_EQ(surface.faces[2], (std::array<std::uint32_t, 3>{2, 4, 5}));
}

TEST(LandXml, UsSurveyFeetAndFeetAreConvertedToMetres) {
  const auto metres = exmo::load_landxml_surface(data_dir + "plane_bench_m.xml", "Subgrade");
  for (const char* file : {"plane_bench_usft.xml", "plane_bench_ft.xml"}) {
    const auto converted = exmo::load_landxml_surface(data_dir + file, "Subgrade");
    ASSERT_EQ(converted.points.size(), metres.points.size()) << file;
    EXPECT_EQ(converted.faces, metres.faces) << file;
    for (std::size_t k = 0; k < metres.points.size(); ++k) {
      // The files hold the feet to 9 decimals. The two feet differ by 2 ppm, 4 mm at northing
      // 2000 m, so the wrong one would miss this by far.
      EXPECT_LT((converted.points[k] - metres.points[k]).norm(), 1e-8) << file << " point " << k;
    }
  }
}

TEST(LandXml, InvisibleFacesAreLeftOut) {
  const auto surface = exmo::load_landxml_surface(data_dir + "gap.xml", "Subgrade");
  EXPECT_EQ(surface.points.size(), 10u);
  // Of its 8 faces the two with i="1", between eastings 1008 and 1012, are not design.
  ASSERT_EQ(surface.faces.size(), 6u);
  for (const auto& face : surface.faces) {
    const double east =
        (surface.points[face[0]].x() + surface.points[face[1]].x() + surface.points[face[2]].x()) /
        3.0;
    EXPECT_FALSE(east > 1008.0 && east < 1012.0) << "a face centred at easting " << east;
  }
}

TEST(LandXml, TwoSurfacesOfOneFileAreChosenByName) {
  const auto both =
      exmo::load_landxml_surfaces(data_dir + "two_surfaces.xml", {"Existing", "Subgrade"});
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].name, "Existing");
  EXPECT_EQ(both[0].points.size(), 5u);
  EXPECT_EQ(both[0].faces.size(), 4u);
  EXPECT_DOUBLE_EQ(both[0].points[4].z(), 100.4);
  EXPECT_EQ(both[1].name, "Subgrade");
  EXPECT_EQ(both[1].faces.size(), 6u);
}

TEST(LandXml, ASurfaceThatIsNotThereListsThoseThatAre) {
  EXPECT_EQ(error_of("two_surfaces.xml", {"Subgrad"}),
            data_dir +
                "two_surfaces.xml: no Surface named 'Subgrad' (its surfaces: 'Subgrade', "
                "'Existing')");
}

TEST(LandXml, MissingUnitsAreRefused) {
  EXPECT_EQ(error_of("no_units.xml", {"Subgrade"}),
            data_dir +
                "no_units.xml:2: LandXML has no Units element (Units/Metric or Units/Imperial "
                "with a linearUnit); without it the lengths have no unit");
}

TEST(LandXml, AnUnknownLinearUnitIsRefused) {
  EXPECT_EQ(error_of("unknown_unit.xml", {"Subgrade"}),
            data_dir +
                "unknown_unit.xml:4: Units/Imperial linearUnit 'yard' is not read (expected "
                "meter, foot or USSurveyFoot)");
}

TEST(LandXml, AnUnknownPointIdIsRefused) {
  EXPECT_EQ(error_of("unknown_point.xml", {"Subgrade"}),
            data_dir +
                "unknown_point.xml:17: Surface 'Subgrade' Faces/F 2: point id '9' is not "
                "in its Pnts");
}

TEST(LandXml, ADegenerateFaceIsRefused) {
  EXPECT_EQ(error_of("degenerate_face.xml", {"Subgrade"}),
            data_dir +
                "degenerate_face.xml:19: Surface 'Subgrade' Faces/F 3: a degenerate face, points "
                "1, 5 and 2 lie on one line in plan");
}

TEST(LandXml, MalformedXmlNamesItsLineAndByte) {
  const std::string message = error_of("malformed.xml", {"Subgrade"});
  EXPECT_EQ(message.rfind(data_dir + "malformed.xml:14: malformed XML at byte ", 0), 0u) << message;
  EXPECT_NE(message.find("mismatch"), std::string::npos) << message;
}

TEST(LandXml, AFileThatIsNotThereIsNamed) {
  EXPECT_EQ(error_of("absent.xml", {"Subgrade"}),
            data_dir + "absent.xml: cannot open the LandXML file");
}

TEST(LandXml, ErrorsCarryTheFileAndTheLine) {
  try {
    exmo::load_landxml_surface(data_dir + "unknown_point.xml", "Subgrade");
    FAIL() << "no error";
  } catch (const exmo::LandXmlError& error) {
    EXPECT_EQ(error.kind(), exmo::ErrorKind::Value);
    EXPECT_EQ(error.file(), data_dir + "unknown_point.xml");
    EXPECT_EQ(error.line(), 17);
  }
}

}  // namespace
