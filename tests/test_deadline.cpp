// The CPU budget of core/deadline.hpp: the checks are silent without a budget, throw once the
// thread's CPU time passes it (and not before), allocate nothing, and sit in each long loop of
// the library, so that a budget stops a closed loop, a table's sampling, eq. (7)'s search and a
// manual recording part-way.
#include <gtest/gtest.h>
#include <time.h>

#include <chrono>
#include <thread>

#include "allocation_counter.hpp"
#include "exmo/core/deadline.hpp"
#include "exmo/exmo.hpp"

namespace {

using namespace std::chrono_literals;

double thread_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + now.tv_nsec * 1e-9;
}

//! Calls check_deadline until it throws, for at most `calls`; the CPU seconds used, or −1.
double seconds_until_it_throws(long calls) {
  const double start = thread_cpu_seconds();
  for (long k = 0; k < calls; ++k) {
    try {
      exmo::check_deadline();
    } catch (const exmo::DeadlineExceeded&) {
      return thread_cpu_seconds() - start;
    }
  }
  return -1.0;
}

TEST(CpuBudget, WithoutABudgetTheCheckNeverThrows) {
  EXPECT_EQ(seconds_until_it_throws(1'000'000), -1.0);
}

TEST(CpuBudget, ThrowsOnceTheThreadsCpuTimePassesTheBudgetAndNotBefore) {
  const double start = thread_cpu_seconds();
  const exmo::CpuBudget budget(30ms);
  ASSERT_GE(seconds_until_it_throws(2'000'000'000), 0.0);
  EXPECT_GE(thread_cpu_seconds() - start, 0.030) << "thrown before its budget was used";
  try {
    exmo::check_deadline();
    FAIL() << "a spent budget stays spent";
  } catch (const exmo::DeadlineExceeded& error) {
    EXPECT_EQ(error.budget(), 30ms);
    EXPECT_STREQ(error.what(), "the work used up its CPU time budget of 0.03 s");
  }
}

TEST(CpuBudget, AnInnerBudgetReplacesTheOuterUntilItEnds) {
  const exmo::CpuBudget outer(0ms);
  {
    const exmo::CpuBudget inner(1h);
    EXPECT_EQ(seconds_until_it_throws(10'000), -1.0);
  }
  EXPECT_GE(seconds_until_it_throws(exmo::deadline_check_stride), 0.0);
}

TEST(CpuBudget, IsTheInstallingThreadsOnly) {
  const exmo::CpuBudget spent(0ms);
  double other = 0.0;
  std::thread([&] { other = seconds_until_it_throws(10'000); }).join();
  EXPECT_EQ(other, -1.0);
  EXPECT_GE(seconds_until_it_throws(exmo::deadline_check_stride), 0.0);
}

TEST(CpuBudget, TheCheckAllocatesNothing) {
  const exmo::CpuBudget budget(1h);
  const std::size_t before = exmo::testing::allocations();
  for (int k = 0; k < 100'000; ++k) exmo::check_deadline();
  EXPECT_EQ(exmo::testing::allocations(), before);
}

//! `work` runs to its end without a budget, and with one of 0 s throws DeadlineExceeded.
template <class Work>
void expect_stopped_by_a_spent_budget(Work&& work) {
  EXPECT_NO_THROW(work());
  const exmo::CpuBudget spent(0ms);
  EXPECT_THROW(work(), exmo::DeadlineExceeded);
}

TEST(CpuBudget, StopsEachLongLoopOfTheLibrary) {
  const exmo::ProgramFile file =
      exmo::load_program_file(std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig3.yaml");
  // A table's sampling (every method's), then the closed loop's periods.
  expect_stopped_by_a_spent_budget([&] { return exmo::plan(file.program); });
  const exmo::Plan plan = exmo::plan(file.program);
  expect_stopped_by_a_spent_budget(
      [&] { return exmo::simulate_program(file.program, plan, file.simulation); });
  // Eq. (7)'s search along CPC's path.
  const exmo::Program cpc =
      exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/cpc-fig7.yaml");
  const exmo::Kinematics kinematics(cpc.machine);
  expect_stopped_by_a_spent_budget([&] { return exmo::plan_cutting_angle(cpc.cpc(), kinematics); });
  // A manual recording (the server's teach route).
  const exmo::PlantParameters plant = exmo::recording_plant(cpc.machine);
  exmo::LeverScript script;
  script.times = {0.0, 2.0};
  script.levers = {exmo::Vec3(0.5, 0.0, 0.0), exmo::Vec3(0.5, 0.0, 0.0)};
  expect_stopped_by_a_spent_budget(
      [&] { return exmo::record_manual(plant, script, exmo::mid_stroke(cpc.machine), 0.01); });
}

}  // namespace
