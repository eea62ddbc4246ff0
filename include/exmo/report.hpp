// The plan report (DESIGN.md "Outputs"): report.html, one page that shows a planned table the way
// the paper's figures do. It holds the set-point runs of each cylinder (Fig. 2), their
// velocities, the pump flow against its limit, the cutting angle, and the tool path in the x–y
// plane over the fixture drawn at several instants. The page is self-contained: the plotting
// library (uPlot), its stylesheet, the report's script and the data are all inline, so it opens
// from a file with no network.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "exmo/machine.hpp"
#include "exmo/plan.hpp"

namespace exmo {

//! How many instants of the motion the x–y view draws the fixture at, evenly spaced in time
//! from the first sample to the last.
constexpr int report_fixture_instants{6};

//! The data the page plots, as JSON: the summary, the machine, the sampled series and the
//! fixture's outlines. Without a machine the fixture is left out and `fixture_note` says why.
std::string report_data_json(const Plan& plan, const Machine* machine);

//! The whole report.html text.
std::string report_html(const Plan& plan, const Machine* machine);

//! Writes the report of a plan on `machine` to `file`. Throws std::runtime_error if it cannot.
void write_report(const Plan& plan, const Machine& machine, const std::filesystem::path& file);

//! Writes the report with the machine found from the plan itself: the preset (or machine file)
//! that `summary.machine` names, or the preset whose `name` it is, provided that machine's
//! kinematics reproduce the table's tool poses. When none does, the report shows the tool path
//! without the fixture and says so.
void write_report(const Plan& plan, const std::filesystem::path& file);

//! The machine `write_report(plan, file)` draws: see there. Empty when there is none.
std::optional<Machine> find_plan_machine(const Plan& plan);

}  // namespace exmo
