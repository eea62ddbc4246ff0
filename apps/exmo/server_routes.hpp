// The answers of `exmo serve`'s routes (docs/web.md), each from the request's body as JSON, by
// route: kinematics and machines (server_kinematics.cpp), teach (server_teach.cpp), plan and
// simulate with their CSV tables (server_plan.cpp). server.cpp serves them; server_request.hpp
// reads their fields.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

namespace exmo::app {

//! POST /api/fk: {machine?, cylinders} or {machine?, joints}.
nlohmann::json fk_answer(const nlohmann::json& body);
//! POST /api/ik: {machine?, tip, bucket_angle}.
nlohmann::json ik_answer(const nlohmann::json& body);
//! POST /api/reach: {machine?, tip}.
nlohmann::json reach_answer(const nlohmann::json& body);
//! GET /api/machines/{name}: a preset described for the desk; HttpError 404 for another name.
nlohmann::json machine_answer(const std::string& name);
//! POST /api/teach: {machine?, start?, levers}.
nlohmann::json teach_answer(const nlohmann::json& body);
//! POST /api/plan: {program, current?}; a plan of more than `max_samples` set points is refused.
nlohmann::json plan_answer(const nlohmann::json& body, std::size_t max_samples);
//! POST /api/simulate: the same, then the closed loop; so is a run of more than `max_samples`.
nlohmann::json simulate_answer(const nlohmann::json& body, std::size_t max_samples);
//! POST /api/plan/setpoints.csv: the same body as /api/plan; the whole table, as `exmo plan`
//! writes setpoints.csv, into `out` (streamed to the client as it is written).
void plan_table_csv(const nlohmann::json& body, std::size_t max_samples, std::ostream& out);
//! POST /api/simulate/tracking.csv: the same body as /api/simulate; tracking.csv into `out`.
void simulate_tracking_csv(const nlohmann::json& body, std::size_t max_samples, std::ostream& out);

}  // namespace exmo::app
