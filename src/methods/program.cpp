#include "exmo/methods/program.hpp"

#include <array>

namespace exmo {

std::string_view name(TimingMode mode) {
  constexpr std::array<std::string_view, 6> names{"proportional",   "conventional", "trapezoid",
                                                  "cylinder_speed", "pump",         "time_optimal"};
  return names[static_cast<int>(mode)];
}

std::string_view name(CpcTiming timing) {
  constexpr std::array<std::string_view, 3> names{"constant speed", "trapezoid", "time_optimal"};
  return names[static_cast<int>(timing)];
}

std::string_view name(Ptp1Timing timing) {
  constexpr std::array<std::string_view, 3> names{"conventional", "trapezoid", "time_optimal"};
  return names[static_cast<int>(timing)];
}

std::string_view name(TeachInReproduce reproduce) {
  return reproduce == TeachInReproduce::Cubic ? "cubic" : "linear";
}

std::string_view name(CycleKind kind) { return kind == CycleKind::Trench ? "ground" : "face"; }

std::string_view method_name(const MethodProgram& method) {
  constexpr std::array<std::string_view, 6> names{"ptp1", "ptp2",  "teach_in",
                                                  "cpc",  "cycle", "grade"};
  return names[method.index()];
}

Space Program::space() const {
  if (const auto* ptp2 = std::get_if<Ptp2Program>(&method)) return ptp2->space;
  if (const auto* teach_in = std::get_if<TeachInProgram>(&method)) return teach_in->space;
  return machine.coordinates;
}

CylinderLimits limits_of(const Program& program) {
  CylinderLimits limits = CylinderLimits::areas_of(program.machine);
  limits.max_speed = program.limits.max_speed;
  limits.max_acceleration = program.limits.max_acceleration;
  limits.pump_flow_m3s = program.limits.pump_flow_m3s;
  return limits;
}

CylinderLimits planning_limits_of(const Program& program) {
  CylinderLimits limits = limits_of(program);
  limits.max_speed *= program.utilization.speed;
  limits.max_acceleration *= program.utilization.acceleration;
  limits.pump_flow_m3s *= program.utilization.pump;
  return limits;
}

}  // namespace exmo
