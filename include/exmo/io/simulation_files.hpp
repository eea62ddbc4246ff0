// The files of a simulation (docs/formats.md "Outputs"): tracking.csv and metrics.json beside the
// plan's files, and an operator's lever script for manual control.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

#include "exmo/io/output_folder.hpp"
#include "exmo/methods/plan.hpp"
#include "exmo/sim/manual_control.hpp"
#include "exmo/sim/simulation.hpp"

namespace exmo {

//! tracking.csv: t, set points, actual lengths, controller outputs, then the planned and actual
//! tool pose, the pump flow and whether the pump limited the motion.
void write_tracking_csv(const SimulationResult& result, std::ostream& out);
//! What metrics.json holds.
nlohmann::json metrics_json(const SimulationResult& result);
//! Writes what write_plan writes (the report with Fig. 6 added), tracking.csv and metrics.json,
//! whole (an OutputFolder).
void write_simulation(const Plan& plan, const SimulationResult& result,
                      const std::filesystem::path& directory);
//! The same into `folder`, to be put in place with its other files.
void write_simulation(const Plan& plan, const SimulationResult& result, OutputFolder& folder);

//! Reads a lever CSV (header t,boom,arm,bucket). Throws ProgramError naming the row and the
//! column for a malformed row, a lever outside [−1, 1] or times not increasing.
LeverScript load_lever_script(const std::filesystem::path& file);

}  // namespace exmo
