// The files that carry a plan out of exmo (docs/formats.md "Outputs"): setpoints.csv,
// summary.json and report.html.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>

#include "exmo/core/setpoints.hpp"
#include "exmo/io/output_folder.hpp"
#include "exmo/methods/plan.hpp"

namespace exmo {

//! Writes `setpoints.csv`: t, q, q rates, q accelerations, then joint angles or cylinder lengths
//! (whichever q is not; neither on a joint machine), tool x, y, φ, cutting angle and pump flow,
//! one row per sample.
void write_csv(const SetPointTable& table, std::ostream& out);

//! What summary.json holds.
nlohmann::json summary_json(const PlanSummary& summary);

//! Writes DIR/setpoints.csv, DIR/summary.json and DIR/report.html, creating DIR, whole: an
//! OutputFolder put in place once all three are written, without an earlier run's other outputs.
void write_plan(const Plan& plan, const std::filesystem::path& directory);
//! Writes the three into `folder`, to be put in place with its other files.
void write_plan(const Plan& plan, OutputFolder& folder);

}  // namespace exmo
