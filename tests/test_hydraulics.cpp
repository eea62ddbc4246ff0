// The plant and the controllers against hand-computed answers (hydraulics.hpp, control.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "allocation_counter.hpp"
#include "exmo/exmo.hpp"

namespace {

using exmo::Drive;
using exmo::Vec3;

//! A plant with instant spools, no dead band and no sensor imperfections, so that answers can
//! be worked by hand.
exmo::PlantParameters ideal_plant() {
  exmo::PlantParameters p = exmo::plant_parameters(exmo::load_machine("exact"));
  p.valve_time_constant = 1e-9;
  p.valve_dead_band = 0.0;
  p.sensor_noise = 0.0;
  p.sensor_resolution = 0.0;
  return p;
}

TEST(Plant, DefaultsComeFromTheMachine) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::PlantParameters p = exmo::plant_parameters(machine);
  EXPECT_NEAR(p.pump_flow, 40e-3 / 60.0, 1e-12);
  EXPECT_NEAR(p.max_pressure, 200e5, 1e-6);
  const double area = machine.cylinder(Drive::Arm).piston_area();
  EXPECT_NEAR(p.valve_flow[1], exmo::default_valve_reserve * area * 0.30, 1e-15);
  EXPECT_DOUBLE_EQ(p.masses[0], 150.0);
  EXPECT_DOUBLE_EQ(p.integration_step, 1e-3);
}

TEST(Plant, MachineWithoutHydraulicsCannotBeSimulated) {
  exmo::Machine machine = exmo::load_machine("exact");
  machine.hydraulics.given = false;
  try {
    exmo::plant_parameters(machine);
    FAIL() << "expected an error";
  } catch (const exmo::MachineError& error) {
    EXPECT_EQ(error.key(), "hydraulics");
    EXPECT_NE(std::string(error.what()).find("has no hydraulics"), std::string::npos);
  }
}

TEST(Plant, SpoolFollowsItsFirstOrderLagExactly) {
  exmo::PlantParameters p = exmo::plant_parameters(exmo::load_machine("exact"));
  p.valve_time_constant = 0.03;
  exmo::HydraulicPlant plant(p, (p.min_length + p.max_length) / 2);
  for (int k = 1; k <= 60; ++k) {
    plant.step(Vec3(1.0, -0.5, 0.0));
    const double reached = 1.0 - std::exp(-k * p.integration_step / p.valve_time_constant);
    EXPECT_NEAR(plant.spools()[0], reached, 1e-12) << "step " << k;
    EXPECT_NEAR(plant.spools()[1], -0.5 * reached, 1e-12);
  }
}

TEST(Plant, FlowSharingCutsEveryValveByTheSameRatio) {
  // Hand-computed: demands 1, −1 and 0.5 (×Q) with the pump giving 1·Q: the ratio is 1/2.5.
  EXPECT_DOUBLE_EQ(exmo::flow_sharing_ratio(Vec3(1.0, -1.0, 0.5), 1.0), 0.4);
  EXPECT_DOUBLE_EQ(exmo::flow_sharing_ratio(Vec3(0.2, -0.3, 0.1), 1.0), 1.0);
  EXPECT_DOUBLE_EQ(exmo::flow_sharing_ratio(Vec3(1.0, 1.0, 0.0), 0.0), 0.0);

  exmo::PlantParameters p = ideal_plant();
  const double q = 1e-3;
  p.valve_flow = Vec3(q, q, q);
  p.pump_flow = q;
  const Vec3 start = (p.min_length + p.max_length) / 2;
  exmo::HydraulicPlant plant(p, start);
  plant.step(Vec3(1.0, -1.0, 0.5));
  EXPECT_NEAR(plant.sharing_ratio(), 0.4, 1e-9);
  EXPECT_NEAR(plant.pump_flow(), q, 1e-12);
  EXPECT_NEAR(plant.velocities()[0], 0.4 * q / p.extend_area[0], 1e-9);
  EXPECT_NEAR(plant.velocities()[1], -0.4 * q / p.retract_area[1], 1e-9);
  EXPECT_NEAR(plant.velocities()[2], 0.2 * q / p.extend_area[2], 1e-9);
  EXPECT_NEAR(plant.lengths()[0], start[0] + plant.velocities()[0] * p.integration_step, 1e-15);

  plant.set_pump_fraction(0.25);
  plant.step(Vec3(1.0, -1.0, 0.5));
  EXPECT_NEAR(plant.sharing_ratio(), 0.1, 1e-9);
  EXPECT_NEAR(plant.pump_flow(), 0.25 * q, 1e-12);
}

TEST(Plant, DeadBandStrokeEndsAndLoadPressure) {
  exmo::PlantParameters p = ideal_plant();
  p.valve_dead_band = 0.1;
  exmo::HydraulicPlant plant(p, (p.min_length + p.max_length) / 2);
  plant.step(Vec3(0.1, -0.05, 0.0));
  EXPECT_EQ(plant.velocities(), Vec3::Zero()) << "inside the dead band nothing moves";
  plant.step(Vec3(0.55, 0.0, 0.0));  // half open beyond the band
  EXPECT_NEAR(plant.velocities()[0], 0.5 * p.valve_flow[0] / p.extend_area[0], 1e-9);

  // A load that takes 75% of the relief pressure leaves √0.25 of the flow.
  exmo::HydraulicPlant loaded(ideal_plant(), (p.min_length + p.max_length) / 2);
  loaded.set_loads(Vec3(0.75 * p.max_pressure * p.extend_area[0], 0.0, 0.0));
  loaded.step(Vec3(0.5, 0.0, 0.0));
  EXPECT_NEAR(loaded.velocities()[0], 0.5 * 0.5 * p.valve_flow[0] / p.extend_area[0], 1e-9);
  // Overrunning (the load pulls the way the cylinder retracts) costs nothing.
  loaded.step(Vec3(-0.5, 0.0, 0.0));
  EXPECT_NEAR(loaded.velocities()[0], -0.5 * p.valve_flow[0] / p.retract_area[0], 1e-9);

  exmo::HydraulicPlant stop(ideal_plant(), p.max_length - Vec3::Constant(1e-4));
  for (int k = 0; k < 100; ++k) stop.step(Vec3(1.0, 1.0, 1.0));
  EXPECT_EQ(stop.lengths(), p.max_length) << "the stroke ends are hard stops";
  EXPECT_EQ(stop.velocities(), Vec3::Zero());
}

TEST(Plant, TransportDelayHoldsCommandsBack) {
  exmo::PlantParameters p = ideal_plant();
  p.transport_delay = 0.005;
  exmo::HydraulicPlant plant(p, (p.min_length + p.max_length) / 2);
  for (int k = 0; k < 5; ++k) {
    plant.step(Vec3(1.0, 0.0, 0.0));
    EXPECT_EQ(plant.spools()[0], 0.0) << "step " << k;
  }
  plant.step(Vec3(1.0, 0.0, 0.0));
  EXPECT_NEAR(plant.spools()[0], 1.0, 1e-9);

  p.transport_delay = 1.0;
  EXPECT_THROW(exmo::HydraulicPlant(p, Vec3::Ones()), std::invalid_argument);
}

TEST(Sensors, QuantizeFreezeAndJump) {
  exmo::PlantParameters p = ideal_plant();
  p.sensor_resolution = 1e-3;
  exmo::PositionSensors sensors(p, 1);
  EXPECT_NEAR(sensors.read(Vec3(1.2004, 1.2006, 1.0))[0], 1.200, 1e-12);
  EXPECT_NEAR(sensors.read(Vec3(1.2004, 1.2006, 1.0))[1], 1.201, 1e-12);
  sensors.freeze(Drive::Arm);
  sensors.jump(Drive::Bucket, 0.05);
  const Vec3 read = sensors.read(Vec3(1.3, 1.3, 1.0));
  EXPECT_NEAR(read[0], 1.3, 1e-12);
  EXPECT_NEAR(read[1], 1.201, 1e-12) << "frozen at its last reading";
  EXPECT_NEAR(read[2], 1.05, 1e-12);
}

TEST(Control, DefaultGainsAreThePapersAndTheBoomMatchesTheArmsLoop) {
  const exmo::PlantParameters p = exmo::plant_parameters(exmo::load_machine("exact"));
  const auto gains = exmo::default_gains(p);
  EXPECT_DOUBLE_EQ(gains[1].gain, 7.3);
  EXPECT_DOUBLE_EQ(gains[1].integral_time, 0.2463213);
  EXPECT_DOUBLE_EQ(gains[2].gain, 10.3);
  EXPECT_DOUBLE_EQ(gains[2].integral_time, 0.37);
  const auto loop = [&](int i) {
    return p.valve_flow[i] / (p.extend_area[i] * (p.max_length[i] - p.min_length[i]));
  };
  EXPECT_NEAR(gains[0].gain * loop(0), gains[1].gain * loop(1), 1e-12);
  EXPECT_DOUBLE_EQ(gains[0].integral_time, gains[1].integral_time);
}

TEST(Control, SetPointStepMatchesTheAnalyticFirstOrderResponse) {
  // A P controller on an integrating cylinder: ė = −a·e with a = Kreg·Q / (A·stroke). Run at the
  // integration step, so the loop is the continuous one to O(dt).
  exmo::PlantParameters p = ideal_plant();
  const double dt = p.integration_step;
  const double kreg = 7.3;
  const double stroke = p.max_length[1] - p.min_length[1];
  const double a = kreg * p.valve_flow[1] / (p.extend_area[1] * stroke);
  const Vec3 start = (p.min_length + p.max_length) / 2;
  const double step = 0.005;
  exmo::HydraulicPlant plant(p, start);
  exmo::PositionController controller({kreg, 0.0, 0.0}, stroke, dt);
  for (int k = 0; k <= 1000; ++k) {
    const double error = start[1] + step - plant.lengths()[1];
    EXPECT_NEAR(error, step * std::exp(-a * k * dt), 0.01 * step) << "t = " << k * dt;
    // Sampled exactly: the error shrinks by (1 − a·dt) per period.
    EXPECT_NEAR(error, step * std::pow(1.0 - a * dt, k), 1e-12);
    plant.step(Vec3(0.0, controller.step(start[1] + step, plant.lengths()[1]), 0.0));
  }
}

TEST(Control, SaturationDoesNotWindTheIntegralUp) {
  exmo::PositionController controller({7.3, 0.25, 0.0}, 0.5, 0.01);
  for (int k = 0; k < 500; ++k) EXPECT_DOUBLE_EQ(controller.step(1.0, 0.5), 1.0);
  // Past the set point by a little: a wound-up integral would hold the output at +1 for seconds.
  EXPECT_LT(controller.step(1.0, 1.01), 0.0);
}

TEST(Control, EmergencyStopClosesAtOnceAndStaleSensorStops) {
  const exmo::PlantParameters p = exmo::plant_parameters(exmo::load_machine("exact"));
  exmo::SupervisionLimits limits;
  limits.max_tracking_error = Vec3::Constant(0.05);
  limits.max_sensor_step = Vec3::Constant(0.01);
  exmo::FixtureController estop(exmo::default_gains(p), p, limits, 0.01);
  const Vec3 here(1.1, 1.3, 1.0);
  estop.step(here, here, false);  // the first set point is where the fixture stands
  EXPECT_GT(estop.step(here + Vec3(0.02, 0, 0), here, false).commands[0], 0.0);
  const exmo::ControlOutput& out = estop.step(here + Vec3(0.02, 0, 0), here, true);
  EXPECT_EQ(out.commands, Vec3::Zero());
  EXPECT_TRUE(out.unload_pump);
  EXPECT_EQ(estop.stop_cause(), exmo::StopCause::EmergencyStop);

  exmo::FixtureController stale(exmo::default_gains(p), p, limits, 0.01);
  stale.step(here, here, false);
  int periods = 0;
  while (stale.state() == exmo::ControllerState::Running && periods < 100) {
    stale.step(here + Vec3(0.0, 0.04, 0.0), here, false);  // the arm valve opens, nothing moves
    ++periods;
  }
  EXPECT_EQ(stale.stop_cause(), exmo::StopCause::StaleSensor);
  EXPECT_EQ(stale.stop_drive(), Drive::Arm);
  EXPECT_LE(periods, 14) << "0.1 s of a reading that stays while the valve moves the cylinder";
}

TEST(Control, AReadingTheFirstSetPointRulesOutIsASensorJump) {
  const exmo::PlantParameters p = exmo::plant_parameters(exmo::load_machine("exact"));
  const exmo::SupervisionLimits limits =
      exmo::default_supervision(p, exmo::CylinderLimits::from(exmo::load_machine("exact")), 0.01);
  const Vec3 here(1.1, 1.3, 1.0);
  exmo::FixtureController near(exmo::default_gains(p), p, limits, 0.01);
  near.step(here, here + Vec3(0.0, 1.9 * limits.reading_bound, 0.0), false);
  EXPECT_EQ(near.state(), exmo::ControllerState::Running);
  exmo::FixtureController off(exmo::default_gains(p), p, limits, 0.01);
  off.step(here, here + Vec3(0.0, 2.1 * limits.reading_bound, 0.0), false);
  EXPECT_EQ(off.stop_cause(), exmo::StopCause::SensorJump);
  EXPECT_EQ(off.stop_drive(), Drive::Arm);
}

TEST(Control, StepsAllocateNothing) {
  const exmo::PlantParameters p = exmo::plant_parameters(exmo::load_machine("exact"));
  exmo::FixtureController controller(
      exmo::default_gains(p), p,
      exmo::default_supervision(p, exmo::CylinderLimits::from(exmo::load_machine("exact")), 0.01),
      0.01, true);
  exmo::HydraulicPlant plant(p, (p.min_length + p.max_length) / 2);
  exmo::PositionSensors sensors(p, 3);
  const Vec3 start = plant.lengths(), target = start + Vec3(0.01, -0.01, 0.02);
  const std::size_t before = exmo::testing::allocations();
  for (int k = 0; k < 1000; ++k) {
    // The first set point is where the fixture stands; then a step to the target.
    const exmo::ControlOutput& out =
        controller.step(k == 0 ? start : target, sensors.read(plant.lengths()), false);
    for (int s = 0; s < 10; ++s) plant.step(out.commands);
  }
  EXPECT_EQ(exmo::testing::allocations(), before);
  EXPECT_LT((target - plant.lengths()).cwiseAbs().maxCoeff(), 1e-3) << "and it got there";
}

}  // namespace
