// All of exmo in one include: the four layers of docs/architecture.md, each header one concept.
#pragma once

// core
#include "exmo/core/deadline.hpp"
#include "exmo/core/error.hpp"
#include "exmo/core/fences.hpp"
#include "exmo/core/kinematics.hpp"
#include "exmo/core/machine.hpp"
#include "exmo/core/path.hpp"
#include "exmo/core/recording.hpp"
#include "exmo/core/setpoints.hpp"
#include "exmo/core/timing.hpp"
#include "exmo/core/timing/online_stepper.hpp"
#include "exmo/core/timing/time_optimal.hpp"
#include "exmo/core/timing/timed_path.hpp"
#include "exmo/core/units.hpp"
#include "exmo/core/workspace_grid.hpp"

// methods
#include "exmo/methods/cpc.hpp"
#include "exmo/methods/cycle.hpp"
#include "exmo/methods/plan.hpp"
#include "exmo/methods/planner.hpp"
#include "exmo/methods/program.hpp"
#include "exmo/methods/ptp1.hpp"
#include "exmo/methods/ptp2.hpp"
#include "exmo/methods/teach_in.hpp"

// sim
#include "exmo/sim/control.hpp"
#include "exmo/sim/hydraulics.hpp"
#include "exmo/sim/manual_control.hpp"
#include "exmo/sim/simulation.hpp"
#include "exmo/sim/time_scaling.hpp"

// io
#include "exmo/io/joint_trajectory.hpp"
#include "exmo/io/lever_script.hpp"
#include "exmo/io/machine_file.hpp"
#include "exmo/io/output_folder.hpp"
#include "exmo/io/plan_files.hpp"
#include "exmo/io/program_file.hpp"
#include "exmo/io/recording_csv.hpp"
#include "exmo/io/report.hpp"
#include "exmo/io/run.hpp"
#include "exmo/io/simulation_files.hpp"
#include "exmo/io/urdf.hpp"
#include "exmo/io/utf8.hpp"
#include "exmo/io/vocabulary.hpp"
