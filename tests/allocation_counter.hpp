// Counts heap allocations made by this thread, to prove that hot paths allocate nothing.
#pragma once

#include <cstddef>

namespace exmo::testing {

//! Allocations made by the calling thread since the program started.
std::size_t allocations();

}  // namespace exmo::testing
