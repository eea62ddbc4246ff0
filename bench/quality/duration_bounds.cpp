// exmo_duration_bounds: how close each method's planned duration comes to a lower bound on its
// own path (docs/performance.md, "Planned durations against a lower bound").
//
// For every method and timing mode it generates --count random programs on the `exact` preset
// from a fixed --seed, writes each as program-file YAML, reads it back with the library's
// program reader and plans it with exmo::plan(), as `exmo plan` does. Of each planned table it
// computes, from the table's rows alone (the cylinder lengths at each sample), a lower bound on
// the time any motion along that path needs under the program's limits, and prints the ratio
// duration / bound as a Markdown table.
//
// The bound (docs/performance.md says why each part holds):
//   (a) speed and pump: Σ over consecutive rows of max(max_i |ΔL_i| / v_i, Σ_i A_i |ΔL_i| / Q),
//       A_i the piston area when L_i grows and the annulus area when it shrinks;
//   (b) rest to rest: max_i of 2·√(|L_i(end) − L_i(0)| / a_i) and, for the sample farthest from
//       the start, L_i(p), where L_i turns and so rests, 2·√(|L_i(p) − L_i(0)| / a_i) +
//       2·√(|L_i(end) − L_i(p)| / a_i);
//   B = max(a, b).
// The limits are the program's planning limits (its limits times its utilization, what every
// self-timed method times to); B_full is B under the full limits, which the validator holds
// every table to, so that no table can beat it.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"
#include "random_programs.hpp"

namespace {

using namespace random_programs;

// ---------------------------------------------------------------------------------------------
// The lower bound.

struct Bound {
  double speed{0.0};  //!< s, (a) with the speed term alone
  double pump{0.0};   //!< s, (a) with the pump term alone
  double path{0.0};   //!< s, (a): the larger of the two per interval, summed
  double rest{0.0};   //!< s, (b)
  double value() const { return std::max(path, rest); }
  //! Which limit B comes from: speed, pump or acceleration.
  char limited_by() const { return rest >= path ? 'a' : (speed >= pump ? 's' : 'p'); }
};

Bound lower_bound(const exmo::SetPointTable& table, const exmo::CylinderLimits& limits) {
  Bound bound;
  const std::vector<exmo::SetPoint>& rows = table.rows;
  if (rows.size() < 2) return bound;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const Vec3 step = rows[k].cylinders - rows[k - 1].cylinders;
    double by_speed = 0.0, volume = 0.0;
    for (int i = 0; i < 3; ++i) {
      by_speed = std::max(by_speed, std::abs(step[i]) / limits.max_speed[i]);
      volume +=
          (step[i] > 0.0 ? limits.extend_area[i] : limits.retract_area[i]) * std::abs(step[i]);
    }
    const double by_pump = limits.pump_flow_m3s > 0.0 ? volume / limits.pump_flow_m3s : 0.0;
    bound.speed += by_speed;
    bound.pump += by_pump;
    bound.path += std::max(by_speed, by_pump);
  }
  for (int i = 0; i < 3; ++i) {
    const double a = limits.max_acceleration[i];
    const double start = rows.front().cylinders[i];
    const double end = rows.back().cylinders[i];
    double peak = start;
    for (const exmo::SetPoint& row : rows) {
      const double length = row.cylinders[i];
      if (std::abs(length - start) > std::abs(peak - start)) peak = length;
    }
    const double direct = 2.0 * std::sqrt(std::abs(end - start) / a);
    const double excursion =
        2.0 * std::sqrt(std::abs(peak - start) / a) + 2.0 * std::sqrt(std::abs(end - peak) / a);
    bound.rest = std::max({bound.rest, direct, excursion});
  }
  return bound;
}

struct Outcome {
  int index{0};
  std::string yaml;
  bool planned{false};
  bool internal{false};  //!< refused by an exception that is not an exmo::Error: a bug
  std::string refusal;
  double duration{0.0};
  Bound bound, full;
  double seconds{0.0};  //!< to read and plan it
  double ratio() const { return duration / bound.value(); }
  double full_ratio() const { return duration / full.value(); }
};

//! With `bound_sample_time`, the bound is taken from the table of the same program re-planned
//! at that sample time (a finer table follows the path more closely); else from its own table.
Outcome run_one(const Case& c, const Context& context, std::uint64_t seed, int index,
                std::optional<double> bound_sample_time) {
  Outcome outcome;
  outcome.index = index;
  Rng rng(seed, stream_of(c.key), static_cast<std::uint64_t>(index));
  try {
    outcome.yaml = c.generate(rng, context);
  } catch (const GenerationFailure& failure) {
    outcome.refusal = "not generated: " + failure.why;
    return outcome;
  }
  const auto begin = std::chrono::steady_clock::now();
  try {
    const exmo::Program program = exmo::parse_program(outcome.yaml, std::filesystem::current_path(),
                                                      fmt::format("{}[{}]", c.key, index));
    const exmo::Plan plan = exmo::plan(program);
    outcome.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    outcome.planned = true;
    outcome.duration = plan.table.duration();
    exmo::SetPointTable table = plan.table;
    if (bound_sample_time) {
      exmo::Program finer = program;
      finer.sample_time = *bound_sample_time;
      try {
        table = exmo::plan(finer).table;
      } catch (const exmo::Error& error) {
        outcome.planned = false;
        outcome.refusal = std::string("re-planned for the bound: ") + error.what();
        return outcome;
      }
    }
    outcome.bound = lower_bound(table, exmo::planning_limits_of(program));
    outcome.full = lower_bound(table, exmo::limits_of(program));
  } catch (const exmo::Error& error) {
    outcome.refusal = error.what();
  } catch (const std::exception& error) {
    outcome.internal = true;
    outcome.refusal = std::string("internal error: ") + error.what();
  }
  return outcome;
}

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct Options {
  int count{200};
  std::uint64_t seed{1};
  double sample_time{0.01};
  std::optional<double> bound_sample_time;
  std::optional<std::filesystem::path> dump;
  std::vector<std::string> only_cases;
  std::optional<int> index;
  bool check{false};
  bool verbose{false};
};

[[noreturn]] void usage(const std::string& message) {
  std::cerr << "exmo_duration_bounds: " << message << "\n"
            << "usage: exmo_duration_bounds [--count N] [--seed S] [--sample-time SECONDS]\n"
               "         [--bound-sample-time SECONDS] [--dump DIR] [--case KEY]... [--index I]\n"
               "         [--check] [--verbose] [--list]\n";
  std::exit(2);
}

std::string command_line(int argc, char** argv) {
  std::string line = argv[0];
  for (int k = 1; k < argc; ++k) line += std::string(" ") + argv[k];
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const std::vector<Case> all = cases();
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    const auto value = [&]() -> std::string {
      if (k + 1 >= argc) usage(arg + " needs a value");
      return argv[++k];
    };
    try {
      if (arg == "--count") {
        options.count = std::stoi(value());
        if (options.count < 1) usage("--count must be at least 1");
      } else if (arg == "--seed") {
        options.seed = std::stoull(value());
      } else if (arg == "--sample-time") {
        options.sample_time = std::stod(value());
        if (!(options.sample_time > 0.0)) usage("--sample-time must be positive");
      } else if (arg == "--bound-sample-time") {
        options.bound_sample_time = std::stod(value());
        if (!(*options.bound_sample_time > 0.0)) usage("--bound-sample-time must be positive");
      } else if (arg == "--dump") {
        options.dump = value();
      } else if (arg == "--case") {
        options.only_cases.push_back(value());
      } else if (arg == "--index") {
        options.index = std::stoi(value());
      } else if (arg == "--check") {
        options.check = true;
      } else if (arg == "--verbose") {
        options.verbose = true;
      } else if (arg == "--list") {
        for (const Case& c : all) fmt::print("{:24} {}\n", c.key, c.label);
        return 0;
      } else {
        usage("unknown argument " + arg);
      }
    } catch (const std::logic_error&) {
      usage(arg + ": not a number");
    }
  }
  std::vector<Case> selected;
  for (const Case& c : all) {
    if (options.only_cases.empty() ||
        std::find(options.only_cases.begin(), options.only_cases.end(), c.key) !=
            options.only_cases.end()) {
      selected.push_back(c);
    }
  }
  if (selected.empty()) usage("no case matches --case (see --list)");

  const exmo::Machine machine = exmo::load_machine("exact");
  const Context context{machine, exmo::Kinematics(machine), options.sample_time};
  if (options.dump) std::filesystem::create_directories(*options.dump);

  const auto started = std::chrono::steady_clock::now();
  fmt::print("Command: `{}`\n\n", command_line(argc, argv));
  fmt::print(
      "{} programs per row on `exact`, seed {}, sample time {} s. T is the planned duration, B "
      "the lower bound on its path: max(the speed-and-pump time along the path, the rest-to-rest "
      "acceleration time), under the planning limits (the limits × utilization); B_full is B "
      "under the full limits, which the validator holds every table to. The bounds are taken "
      "from {}. Worst: the largest T/B.{}\n\n",
      options.index ? 1 : options.count, options.seed, options.sample_time,
      options.bound_sample_time
          ? fmt::format("the same program re-planned at {} s", *options.bound_sample_time)
          : std::string("each planned table's own rows"),
      options.index ? fmt::format(" Program {} only.", *options.index) : "");
  fmt::print(
      "| method / mode | planned | refused | T/B median | T/B worst | T/B lowest | "
      "T/B_full lowest | B from speed/pump/accel. | ms per plan |\n");
  fmt::print("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");

  // What reproduces one program of a row: the options that change the programs and the bound.
  std::string options_line = fmt::format("--seed {}", options.seed);
  if (options.sample_time != 0.01)
    options_line += fmt::format(" --sample-time {}", options.sample_time);
  if (options.bound_sample_time) {
    options_line += fmt::format(" --bound-sample-time {}", *options.bound_sample_time);
  }
  // A plan below a bound that holds it is a wrong bound (or a plan past its limits).
  constexpr double floor = 0.99;
  std::vector<std::string> worst_lines, refusal_lines, failures;
  for (const Case& c : selected) {
    const std::string reproduce =
        fmt::format("exmo_duration_bounds {} --case {} --index", options_line, c.key);
    std::vector<Outcome> outcomes;
    const int first = options.index.value_or(0);
    const int last = options.index ? first + 1 : options.count;
    for (int index = first; index < last; ++index) {
      outcomes.push_back(run_one(c, context, options.seed, index, options.bound_sample_time));
    }
    std::vector<double> ratios;
    double seconds = 0.0;
    int planned = 0, refused = 0, counts[3] = {0, 0, 0};
    const Outcome* worst = nullptr;
    const Outcome* lowest = nullptr;
    const Outcome* lowest_full = nullptr;
    std::string first_refusal;
    for (const Outcome& o : outcomes) {
      if (options.verbose) {
        // The program's own keys, without the machine, the method and the lists.
        std::string keys;
        std::istringstream lines(o.yaml);
        for (std::string line; std::getline(lines, line);) {
          if (line.empty() || line[0] == ' ' || line.back() == ':') continue;
          if (line.starts_with("machine:") || line.starts_with("method:")) continue;
          keys += (keys.empty() ? "" : "; ") + line;
        }
        fmt::print(stderr, "{} [{}] {}: {}\n", c.key, o.index, keys,
                   o.planned ? fmt::format("T {:.3f} s, B {:.3f} s (speed {:.3f}, pump {:.3f}, "
                                           "path {:.3f}, rest {:.3f}), T/B {:.4f}, T/B_full {:.4f}",
                                           o.duration, o.bound.value(), o.bound.speed, o.bound.pump,
                                           o.bound.path, o.bound.rest, o.ratio(), o.full_ratio())
                             : "refused: " + o.refusal);
      }
      if (!o.planned) {
        ++refused;
        if (o.internal) {
          failures.push_back(fmt::format("{}: {}: `{} {}`", c.key, o.refusal, reproduce, o.index));
        }
        if (first_refusal.empty()) first_refusal = fmt::format("[{}] {}", o.index, o.refusal);
        continue;
      }
      ++planned;
      ratios.push_back(o.ratio());
      seconds += o.seconds;
      const char by = o.bound.limited_by();
      ++counts[by == 's' ? 0 : by == 'p' ? 1 : 2];
      if (!worst || o.ratio() > worst->ratio()) worst = &o;
      if (!lowest || o.ratio() < lowest->ratio()) lowest = &o;
      if (!lowest_full || o.full_ratio() < lowest_full->full_ratio()) lowest_full = &o;
    }
    const auto cell = [](const Outcome* o, double (Outcome::*ratio)() const) {
      return o ? fmt::format("{:.3f}", (o->*ratio)()) : std::string("—");
    };
    fmt::print("| {} | {} | {} | {} | {} | {}{} | {} | {}/{}/{} | {} |\n", c.label, planned,
               refused, ratios.empty() ? "—" : fmt::format("{:.3f}", median(ratios)),
               cell(worst, &Outcome::ratio), cell(lowest, &Outcome::ratio), c.self_timed ? "" : "¹",
               cell(lowest_full, &Outcome::full_ratio), counts[0], counts[1], counts[2],
               planned ? fmt::format("{:.1f}", 1e3 * seconds / planned) : "—");
    std::fflush(stdout);

    if (worst) {
      worst_lines.push_back(fmt::format(
          "- {}: T/B {:.3f} (T {:.3f} s, B {:.3f} s: speed {:.3f}, pump {:.3f}, "
          "speed and pump {:.3f}, rest to rest {:.3f}): `{} {}`",
          c.key, worst->ratio(), worst->duration, worst->bound.value(), worst->bound.speed,
          worst->bound.pump, worst->bound.path, worst->bound.rest, reproduce, worst->index));
    }
    if (!first_refusal.empty()) {
      if (first_refusal.size() > 220) first_refusal = first_refusal.substr(0, 217) + "...";
      refusal_lines.push_back(
          fmt::format("- {}: {} refused; the first, {}", c.key, refused, first_refusal));
    }
    const auto below = [&](const Outcome* o, double ratio, const char* which) {
      failures.push_back(fmt::format("{}: T/{} = {:.4f} < {}: `{} {}`", c.key, which, ratio, floor,
                                     reproduce, o->index));
    };
    if (lowest_full && lowest_full->full_ratio() < floor) {
      below(lowest_full, lowest_full->full_ratio(), "B_full");
    }
    if (c.self_timed && lowest && lowest->ratio() < floor) below(lowest, lowest->ratio(), "B");
    if (options.dump) {
      const auto write = [&](const Outcome& o, const std::string& what) {
        std::ofstream out(*options.dump / (c.key + "-" + what + ".yaml"));
        out << fmt::format("# {} of {}: `{} {}`\n", what, c.key, reproduce, o.index);
        if (o.planned) {
          out << fmt::format("# T {:.3f} s, B {:.3f} s, T/B {:.4f}, T/B_full {:.4f}\n", o.duration,
                             o.bound.value(), o.ratio(), o.full_ratio());
        } else {
          out << "# refused: " << o.refusal.substr(0, 300) << "\n";
        }
        out << o.yaml;
      };
      if (worst) write(*worst, "worst");
      if (lowest && lowest->ratio() < floor) write(*lowest, "lowest");
      if (!worst && !outcomes.empty() && !outcomes.front().yaml.empty()) {
        write(outcomes.front(), "refused");
      }
    }
  }
  fmt::print(
      "\n¹ timed by the program (its speed, its recording), not to the planning limits: only "
      "B_full holds it.\n\nThe worst program of each row (`--dump DIR` writes it as "
      "DIR/KEY-worst.yaml):\n\n");
  for (const std::string& line : worst_lines) fmt::print("{}\n", line);
  if (!refusal_lines.empty()) {
    fmt::print("\nRefusals:\n\n");
    for (const std::string& line : refusal_lines) fmt::print("{}\n", line);
  }
  fmt::print("\n{:.1f} s in all.\n",
             std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  if (!failures.empty()) {
    fmt::print("\nBelow a bound, or an internal error:\n\n");
    for (const std::string& line : failures) fmt::print("- {}\n", line);
    if (options.check) return 1;
  }
  return 0;
}
