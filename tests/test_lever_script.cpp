// The rules every lever script keeps (exmo/io/lever_script.hpp), whoever reads it.
#include <gtest/gtest.h>

#include "exmo/exmo.hpp"

namespace {

using exmo::LeverRowFault;

TEST(LeverScript, ARowFollowsWithItsLeversInsideAndItsTimeLater) {
  exmo::LeverScript script;
  EXPECT_FALSE(exmo::lever_row_fault(script, 0.0, exmo::Vec3(0.0, -1.0, 1.0)));
  // Any time may start a script.
  EXPECT_FALSE(exmo::lever_row_fault(script, 3.0, exmo::Vec3::Zero()));
  script.times.push_back(0.0);
  script.levers.push_back(exmo::Vec3::Zero());
  EXPECT_FALSE(exmo::lever_row_fault(script, 0.5, exmo::Vec3(0.3, 0.0, 0.0)));

  const auto late = exmo::lever_row_fault(script, 0.0, exmo::Vec3::Zero());
  ASSERT_TRUE(late);
  EXPECT_EQ(late->what, LeverRowFault::What::TimeNotAfter);
  EXPECT_EQ(late->value, 0.0);
  EXPECT_EQ(late->previous, 0.0);

  // The first lever outside [-1, 1], before the time.
  const auto outside = exmo::lever_row_fault(script, -1.0, exmo::Vec3(0.0, 1.5, -2.0));
  ASSERT_TRUE(outside);
  EXPECT_EQ(outside->what, LeverRowFault::What::LeverOutside);
  EXPECT_EQ(outside->drive, exmo::Drive::Arm);
  EXPECT_EQ(outside->value, 1.5);
}

}  // namespace
