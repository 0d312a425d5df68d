// The calibration problem and its answer, as plain data: control points with known field
// coordinates, encoder sightings of them, and the solved station with uncertainties and residuals.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/station.hpp"

namespace fieldtrack::calib {

/// \brief A mark of known field coordinates (G, metres).
struct ControlPoint {
  std::string id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

/// \brief One stationary encoder reading with the line of sight on a control point.
struct Sighting {
  std::string point_id;
  transforms::AzEl encoder;  // radians, docs/geometry.md signs
  double sigma_rad = 0.0;    // 1σ of this sighting, both axes (SightingSigma); 0: the Problem's sigma_rad
};

enum class Model {
  level,      ///< X, Y, Z, heading
  tilt,       ///< level plus tilt_x, tilt_y, elevation index; needs >= 4 distinct sighted points
  automatic,  ///< a Problem's choice only: level, or tilt where the data support it (an F-test)
};

struct Problem {
  std::vector<ControlPoint> control_points;
  std::vector<Sighting> sightings;
  double sigma_rad = 20.0 * transforms::kRadPerArcsec;  // 1σ of a sighting without its own, both axes
  Model model = Model::level;
};

enum class Method { closed_form, least_squares };

/// \brief Index of each solved parameter in the state vector and the covariance.
enum Param : int { kX = 0, kY, kZ, kHeading, kTiltX, kTiltY, kElevationIndex };
inline constexpr int kLevelParams = 4;
inline constexpr int kTiltParams = 7;

/// \brief 1 sigma of each parameter (metres, radians); tilt entries are zero for Model::level.
struct StationSigma {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0, heading_rad = 0.0;
  double tilt_x_rad = 0.0, tilt_y_rad = 0.0, elevation_index_rad = 0.0;
};

/// \brief Residual of one sighting at the reported solution: observed minus predicted.
struct Residual {
  std::string point_id;
  double azimuth_rad = 0.0;  // wrapped into (-pi, pi]
  double elevation_rad = 0.0;
  double normalized = 0.0;  // max(|azimuth|, |elevation|) / sigma_rad
  bool outlier = false;     // flagged by data snooping and left out of the reported fit
  double sigma_rad = 0.0;   // the a-priori 1σ it was weighted with (its own, or the Problem's)
};

/// \brief The global model test of a fit: is the scatter of the kept sightings' residuals what their
/// a-priori σ says? χ² = Σ (r/σᵢ)² over the kept components, each with its sighting's σ, follows
/// χ²(redundancy) when the model fits and σ is right; the test fails at the 5 % level.
struct GlobalTest {
  int redundancy = 0;            ///< kept components − parameters; 0: nothing can be tested
  double chi2 = 0.0;             ///< Σ (r/σᵢ)² over the kept components
  double variance_factor = 0.0;  ///< σ̂₀² = χ² / redundancy, about 1 when all is well
  double critical = 0.0;         ///< the 95 % quantile of χ²(redundancy)

  bool tested() const { return redundancy > 0; }
  bool passed() const { return redundancy == 0 || chi2 <= critical; }
};

struct Solution {
  Model model = Model::level;            ///< the model solved (never Model::automatic)
  Model model_requested = Model::level;  ///< the Problem's
  std::string model_choice;              ///< with Model::automatic: the model taken and why
  double sigma_rad = 0.0;                ///< the Problem's a-priori σ (each Residual has its own)
  GlobalTest global_test;                ///< at the reported fit, after data snooping
  transforms::StationPose station;
  Eigen::MatrixXd covariance;  // kLevelParams or kTiltParams square, order of Param
  /// With Model::automatic taking level: how far from level the sightings still allow the turntable to
  /// be, the tilt fit's covariance of tilt_x, tilt_y and elevation_index (rad²). The level solution
  /// takes them as zero; what is not significant in the sightings can still matter for a target in a
  /// direction no mark covered, so a TRACK's covariance adds this. Zero otherwise.
  Eigen::Matrix3d unresolved_tilt_covariance = Eigen::Matrix3d::Zero();
  StationSigma sigma;
  Method method = Method::least_squares;
  double rms_rad = 0.0;             // RMS of the residual components of the sightings kept in the fit
  std::vector<Residual> residuals;  // one per sighting, input order
  std::vector<std::string> warnings;
  int iterations = 0;

  /// The global test fails even with every blunder snooping may remove left out: the model does not
  /// fit the data (a station that is not level solved as level, a wrong σ, a wrong mark coordinate).
  /// The first warning names the likely cause. A misfit solution is shown, never offered as good.
  bool model_misfit() const { return !global_test.passed(); }

  /// \brief The station's covariance as everything downstream of the solver takes it (every TRACK,
  /// the drift check): kTiltParams square in the order of Param, with the tilt terms the tilt model
  /// solved, or for a level solution the tilt auto could not rule out (unresolved_tilt_covariance),
  /// else zero.
  Eigen::MatrixXd station_covariance() const;
};

}  // namespace fieldtrack::calib
