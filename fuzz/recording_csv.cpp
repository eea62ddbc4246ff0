// A teach-in recording (CSV), read for the `exact` machine in cylinder space at 10 ms.
#include <sstream>

#include "exmo/exmo.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  std::istringstream in(exmo::fuzz::text_of(data, size));
  exmo::fuzz::expect_only_input_errors(
      [&] { exmo::read_recording_csv(in, "fuzz.csv", exmo::Space::Cylinders, kinematics); });
  return 0;
}
