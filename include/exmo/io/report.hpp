// The plan report (docs/report.md): report.html, one page that shows a planned table the way
// the paper's figures do. It holds the set-point runs of each cylinder (Fig. 2), their
// velocities, the pump flow against its limit, the cutting angle, and the tool path in the x–y
// plane over the fixture drawn at several instants. The page is self-contained: the plotting
// library (uPlot), its stylesheet, the report's script and the data are all inline, so it opens
// from a file with no network.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "exmo/core/machine.hpp"
#include "exmo/methods/plan.hpp"

namespace exmo {

struct SimulationResult;

//! How many instants of the motion the x–y view draws the fixture at, evenly spaced in time
//! from the first sample to the last.
constexpr int report_fixture_instants{6};

//! The data the page plots, as JSON: the summary, the machine, the sampled series and the
//! fixture's outlines; with a simulation, also its tracking (the paper's Fig. 6) and metrics.
nlohmann::json report_data_json(const Plan& plan, const SimulationResult* simulation = nullptr);

//! The whole report.html text.
std::string report_html(const Plan& plan, const SimulationResult* simulation = nullptr);

//! Writes the report of a plan to `file`. Throws std::runtime_error if it cannot.
void write_report(const Plan& plan, const std::filesystem::path& file);

}  // namespace exmo
