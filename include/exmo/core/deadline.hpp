// A budget of CPU time for the work on one thread, which the library's long loops check as they
// go (the closed loop's periods, the sampling of a table, eq. (7)'s search, a manual recording):
// the server gives each heavy request one, so that no request holds a worker for long
// (docs/reliability.md). With no budget installed, as in the CLI, the checks never throw.
#pragma once

#include <chrono>
#include <cstdint>
#include <stdexcept>

namespace exmo {

//! The work on this thread used up its CPU budget. Not an exmo::Error: the input is not at fault
//! but the caller's budget, so it passes through the library's handlers of input errors (which
//! reword those as a method's PlanError) to the caller that installed the budget.
class DeadlineExceeded : public std::runtime_error {
 public:
  explicit DeadlineExceeded(std::chrono::milliseconds budget);
  std::chrono::milliseconds budget() const { return budget_; }

 private:
  std::chrono::milliseconds budget_;
};

//! Installs a CPU budget on the calling thread for its lifetime, counted from its construction in
//! the thread's own CPU time (CLOCK_THREAD_CPUTIME_ID): time spent waiting for a core or a turn
//! is not counted, so a request is stopped by what it costs, not by how busy the machine is. A
//! budget installed inside another replaces it until it ends.
class CpuBudget {
 public:
  explicit CpuBudget(std::chrono::milliseconds budget);
  ~CpuBudget();
  CpuBudget(const CpuBudget&) = delete;
  CpuBudget& operator=(const CpuBudget&) = delete;

 private:
  std::chrono::milliseconds budget_;
  std::int64_t end_ns_;
  const CpuBudget* outer_;
  friend void check_deadline();
};

//! Throws DeadlineExceeded when this thread's CpuBudget is spent. No allocation and no system
//! call on most calls: the clock is read once every `deadline_check_stride` calls, so a loop
//! that calls it once per step of a few microseconds overruns its budget by well under 1 ms.
void check_deadline();
inline constexpr std::uint32_t deadline_check_stride{32};

}  // namespace exmo
