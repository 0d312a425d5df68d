// The value types of the guided calibration session: what a sight reports while it runs and when
// it ends, the advice after a sighting, a drift check's residual and the live calibration it is
// checked against. Plain structs, kept apart from the session façade (calibration_session.hpp) so
// that the sight machinery, the advice and the drift check share them without its state machine.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "fieldtrack/calib/problem.hpp"
#include "fieldtrack/transforms/encoder_history.hpp"
#include "fieldtrack/transforms/station.hpp"

namespace fieldtrack::daemon {

using transforms::UnixTime;

enum class SightKind {
  sighting,  ///< a session sight: the result is recorded as a sighting
  check,     ///< a drift check against the live calibration: nothing is recorded
};

enum class SightPhase {
  settling,   ///< waiting for stationary_time of stillness
  averaging,  ///< averaging samples after settling
};

/// \brief Where a sight stands, for progress replies.
struct SightProgress {
  SightKind kind = SightKind::sighting;
  std::string point_id;
  SightPhase phase = SightPhase::settling;
  std::chrono::milliseconds stationary_for{0};  ///< settling: how long it has been still
  std::chrono::milliseconds stationary_required{0};
  int samples_averaged = 0;  ///< averaging: n of samples_required
  int samples_required = 0;
  /// Span of the block means over the last stationary_time; empty until two blocks are complete.
  std::optional<double> azimuth_motion_arcsec;
  std::optional<double> elevation_motion_arcsec;
  int restarts = 0;                      ///< averaging restarted because the turntable moved
  std::chrono::milliseconds elapsed{0};  ///< since the sight began, to the latest sample or poll
  std::chrono::milliseconds timeout{0};
};

/// \brief The averaged encoder reading of one sight.
struct AveragedAngles {
  transforms::AzEl angles;               ///< mean; azimuth averaged on the circle and wrapped into (-pi, pi]
  double azimuth_spread_arcsec = 0.0;    ///< 1σ of the averaged samples (n - 1 in the denominator)
  double elevation_spread_arcsec = 0.0;  ///< 1σ of the averaged samples
  int sample_count = 0;
  UnixTime settled_at{};    ///< when the stationary window ended and averaging began
  UnixTime first_sample{};  ///< time of the first averaged sample
  UnixTime last_sample{};   ///< time of the last averaged sample
  int restarts = 0;         ///< averaging restarts because the turntable moved
  std::chrono::nanoseconds span() const { return last_sample - first_sample; }
};

/// \brief How many sightings a control point has in the session.
struct PointCount {
  std::string point_id;
  int sightings = 0;
};

/// \brief The point the predictor ranks best for the next sighting, and what it would give.
struct NextPoint {
  std::string point_id;
  /// Predicted figures with one more sighting of it (zero when predicted is false).
  double heading_sigma_rad = 0.0;
  double relative_distance_sigma = 0.0;
};

/// \brief What to do next, after start and after every recorded sighting.
struct Advice {
  std::vector<PointCount> sightings_per_point;  ///< in control point order
  int distinct_points = 0;                      ///< points with at least one sighting
  /// True when a provisional solution (calib::solve, >= 2 distinct points) and the predictor at it
  /// gave the figures below; false before that or when calib refused (provisional_error says why).
  bool predicted = false;
  std::optional<std::string> provisional_error;
  double heading_sigma_rad = 0.0;              ///< predicted 1σ now
  double relative_distance_sigma = 0.0;        ///< predicted 1σ now (fraction, 0.008 = 0.8 %)
  double heading_requirement_rad = 0.0;        ///< calib::kHeadingRequirementRad
  double relative_distance_requirement = 0.0;  ///< calib::kRelativeDistanceRequirement
  bool meets_heading = false;
  bool meets_distance = false;
  bool meets_requirement = false;
  /// Another sighting is worth it: the requirement is not met, or there is no redundancy yet, or
  /// the best next point improves the worse of the two figures (relative to its requirement) by 10 %.
  bool another_point_helps = true;
  std::optional<NextPoint> next;  ///< the point to sight next (best ranked, or the fallback rule)
  std::string summary;            ///< one line, e.g. "sight P4 next: heading 1σ 0.094° → 0.021°, ..."
  /// docs/geometry.md's warnings: from the provisional solution (as interfaces.md §1), or before it
  /// |elevation| < 2° of the sighted points and "no redundancy".
  std::vector<std::string> warnings;
};

/// \brief The residual of a drift check against the live calibration.
struct CheckResult {
  transforms::AzEl predicted;  ///< encoder angles the live calibration predicts for the point
  /// Observed minus predicted (azimuth wrapped), arcsec.
  double azimuth_residual_arcsec = 0.0;
  double elevation_residual_arcsec = 0.0;
  /// 1σ of the residual: sighting_sigma_arcsec combined with the calibration's own, per axis.
  double azimuth_sigma_arcsec = 0.0;
  double elevation_sigma_arcsec = 0.0;
  double sighting_sigma_arcsec = 0.0;             ///< calib::SightingSigma::of_average(samples averaged)
  double azimuth_calibration_sigma_arcsec = 0.0;  ///< sqrt(J C Jᵀ), azimuth
  double elevation_calibration_sigma_arcsec = 0.0;
  double normalized = 0.0;  ///< max over both axes of |residual| / sigma
  bool within_3_sigma = false;
};

enum class SightFailureCode {
  timeout,     ///< not stationary (or not enough samples) within the timeout
  no_samples,  ///< no encoder sample for sample_gap_timeout
};

/// \brief The live calibration a check compares against (from the live CalibrationRecord).
struct LiveCalibration {
  transforms::StationPose station;
  Eigen::MatrixXd covariance;                       ///< 4x4 (level) or 7x7 (tilt), Param order
  double sigma_rad = 0.0;                           ///< the solved problem's a-priori σ (validated only)
  std::vector<calib::ControlPoint> control_points;  ///< where POINT ids are looked up
};

}  // namespace fieldtrack::daemon
