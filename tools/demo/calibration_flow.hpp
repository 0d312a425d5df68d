// The guided calibration as an operator performs it, through the control socket: calib.start with
// the marks, then sight whichever point the daemon's advice names next (the simulated turntable is
// driven onto it: the operator's hands), until the advice says the requirement is met and no
// further sighting helps; then calib.solve, the solution table, calib.commit.
#pragma once

#include <nlohmann/json.hpp>
#include <random>

#include "console.hpp"
#include "control.hpp"
#include "fieldtrack/drivers/simulator.hpp"
#include "scenario.hpp"

namespace fieldtrack::demo {

// clang-tidy 14 takes the implicit members of a struct holding nlohmann::json for throwing ones.
struct CalibrationRun {  // NOLINT(bugprone-exception-escape)
  int sightings = 0;
  nlohmann::json last_advice;
  nlohmann::json solution;   ///< calib.solve's result
  nlohmann::json committed;  ///< calib.commit's result
};

/// \brief Runs the session to a committed calibration; throws DemoError when the daemon refuses a step.
CalibrationRun run_guided_calibration(ControlClient& control, drivers::Simulator& simulator,
                                      const Scenario& scenario, Console& console, std::mt19937_64& rng);

}  // namespace fieldtrack::demo
