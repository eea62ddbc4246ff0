#include "exmo/core/deadline.hpp"

#include <fmt/format.h>
#include <time.h>

namespace exmo {
namespace {

std::int64_t thread_cpu_ns() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

//! The budget in force on this thread, and the calls left before its clock is read again.
constinit thread_local const CpuBudget* current_budget = nullptr;
constinit thread_local std::uint32_t calls_to_next_read = 0;

}  // namespace

DeadlineExceeded::DeadlineExceeded(std::chrono::milliseconds budget)
    : std::runtime_error(
          fmt::format("the work used up its CPU time budget of {:g} s", budget.count() / 1e3)),
      budget_(budget) {}

CpuBudget::CpuBudget(std::chrono::milliseconds budget)
    : budget_(budget),
      end_ns_(thread_cpu_ns() + std::chrono::nanoseconds(budget).count()),
      outer_(current_budget) {
  current_budget = this;
  calls_to_next_read = 0;
}

CpuBudget::~CpuBudget() {
  current_budget = outer_;
  calls_to_next_read = 0;
}

void check_deadline() {
  if (current_budget == nullptr || calls_to_next_read-- > 0) return;
  // Once spent, every check throws: a caller that catches one still cannot go on.
  calls_to_next_read = 0;
  if (thread_cpu_ns() >= current_budget->end_ns_) throw DeadlineExceeded(current_budget->budget_);
  calls_to_next_read = deadline_check_stride - 1;
}

}  // namespace exmo
