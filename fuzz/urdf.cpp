// A URDF file, imported as `exmo machine import-urdf` does, and the machine file it gives.
#include "exmo/exmo.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = exmo::fuzz::scratch_file("robot.urdf", exmo::fuzz::text_of(data, size));
  exmo::fuzz::expect_only_input_errors([&] {
    exmo::UrdfImportOptions options;
    options.max_acceleration = exmo::Vec3::Constant(1.0);
    exmo::joint_machine_yaml(exmo::import_urdf(file, options));
  });
  return 0;
}
