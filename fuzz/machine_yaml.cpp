// A machine file, read as `exmo machine show FILE` reads it, and its kinematics built.
#include "exmo/exmo.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = exmo::fuzz::scratch_file("machine.yaml", exmo::fuzz::text_of(data, size));
  exmo::fuzz::expect_only_input_errors([&] {
    const exmo::Machine machine = exmo::load_machine_file(file);
    const exmo::Kinematics kinematics(machine);
    exmo::Vec3 joints;
    kinematics.joints_from_cylinders(
        machine.coordinates == exmo::Space::Joints ? exmo::Vec3::Zero() : exmo::Vec3::Constant(1.0),
        joints);
  });
  return 0;
}
