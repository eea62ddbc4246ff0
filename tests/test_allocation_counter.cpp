#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "allocation_counter.hpp"

TEST(AllocationCounter, CountsAnAllocation) {
  const std::size_t before = exmo::testing::allocations();
  auto value = std::make_unique<std::vector<int>>(16, 0);
  EXPECT_GE(exmo::testing::allocations(), before + 2);  // the vector object and its buffer
  EXPECT_EQ(value->size(), 16u);
}
