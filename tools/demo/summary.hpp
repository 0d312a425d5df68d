// The demo's verdict: the daemon's output (the live calibration from calib.show, every TRACK it
// published) compared with the simulator's truth (the station it runs on, the targets' paths, the
// turntable's true angles). Nothing here is printed from the truth alone: every figure is a
// difference between what the daemon said and what was so, or a count of what the daemon sent.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration_flow.hpp"
#include "console.hpp"
#include "fieldtrack/drivers/simulator.hpp"
#include "flight.hpp"
#include "scenario.hpp"

namespace fieldtrack::demo {

struct CalibrationError {
  std::string id;
  int sightings = 0;
  Eigen::Vector3d solved_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d true_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Zero();  ///< the daemon's 1σ
  double solved_heading_deg = 0.0;
  double true_heading_deg = 0.0;
  double heading_sigma_deg = 0.0;
  double heading_error_deg = 0.0;  ///< solved − true, wrapped
  /// Largest |ρ_solved − ρ_true| / ρ_true over the control points, ρ the horizontal range from the
  /// station (the figure the 0.8 % requirement is about, calib/predictor.hpp).
  double relative_distance_error = 0.0;
  std::string relative_distance_point;
  double predicted_heading_sigma_deg = 0.0;  ///< the advice's, at the last sighting
  double predicted_relative_distance_sigma = 0.0;
};

struct TargetError {
  std::string id;
  std::string description;
  std::size_t poses = 0;
  std::size_t tracks = 0;  ///< TRACKs matched to one of its POSEs
  std::size_t judged = 0;  ///< of them `ok`: the errors below are over these
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  double rms_m = 0.0;
  double max_m = 0.0;
  double rms_fraction_of_range = 0.0;  ///< RMS of error / range
  double max_fraction_of_range = 0.0;
  /// What the error should be, RMS over its tracks: the vision and encoder noise alone, and the
  /// daemon's calibration 1σ propagated to each track (station position and heading × range).
  double expected_noise_rms_m = 0.0;
  double calibration_sigma_rms_m = 0.0;
  /// How well each `ok` TRACK's own covariance describes its error: the mean of eᵀΣ⁻¹e (3 when Σ is
  /// right), and the fraction of the whitened error's components within ±1 (68.3 %). The tracks of
  /// one flight share one calibration's error, so these scatter more from run to run than as many
  /// independent tracks would.
  double mean_nees = 0.0;
  double sigma_coverage = 0.0;
};

struct Traffic {
  std::size_t poses_sent = 0;
  std::size_t send_failures = 0;
  std::size_t tracks_received = 0;
  std::size_t not_json = 0;
  std::uint64_t last_seq = 0;
  std::size_t lost_by_seq = 0;  ///< seq numbers 1..last_seq never received
  std::size_t duplicate_seqs = 0;
  std::size_t poses_without_track = 0;
  std::size_t tracks_unmatched = 0;  ///< a TRACK whose (target, source_seq) was never sent
  std::size_t t_ns_mismatches = 0;   ///< a TRACK whose t_ns is not its POSE's
  std::map<std::string, std::size_t> statuses;
  double latency_p50_ms = 0.0;
  double latency_p99_ms = 0.0;
  double latency_max_ms = 0.0;
  std::size_t angles_judged = 0;    ///< matched TRACKs that say `ok`, over which the RMS below runs
  double azimuth_rms_arcsec = 0.0;  ///< TRACK angles vs the turntable's true angles at t_ns
  double elevation_rms_arcsec = 0.0;
};

struct Summary {
  CalibrationError calibration;
  std::vector<TargetError> targets;
  Traffic traffic;
  nlohmann::json daemon_counters;  ///< status.tracks at the end, the daemon's own count
  int daemon_exit_status = -1;
  bool temp_dir_removed = false;
  double wall_time_s = 0.0;
  std::vector<std::string> failures;  ///< empty: the demo passed
};

/// \brief Compares the daemon's live calibration (calib.show's `live`) and TRACKs with the truth.
Summary summarize(const Scenario& scenario, const nlohmann::json& live, const CalibrationRun& run,
                  const FlightRecord& flight, const drivers::Simulator& simulator);

/// \brief Fills Summary::failures: the 0.1° / 0.8 % requirement missed, tracks lost, a bad exit.
void judge(Summary& summary);

void print_summary(Console& console, const Scenario& scenario, const Summary& summary);
nlohmann::json summary_json(const Scenario& scenario, const Summary& summary);

}  // namespace fieldtrack::demo
