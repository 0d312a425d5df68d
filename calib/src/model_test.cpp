// The global test (χ² of the weighted residuals against its 95 % quantile) and the misfit diagnosis:
// a least-squares fit of e_i = a + b·cos α_i + c·sin α_i to the elevation residuals e_i at the
// sighting azimuths α_i. A tilt of the azimuth axis by τ toward direction θ changes the elevation seen
// at azimuth α by about τ·cos(α − θ), and an index error by a constant, so when this fit explains
// most of the elevation residuals the station is not level (docs/solve.md, "The global test").
#include "model_test.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "fieldtrack/transforms/angles.hpp"
#include "statistics.hpp"

namespace fieldtrack::calib::detail {
namespace {

/// The sine-and-offset fit must leave at most this share of the elevation residuals' sum of squares.
constexpr double kSineUnexplained = 0.25;

struct SineFit {
  bool fitted = false;
  double offset_rad = 0.0, amplitude_rad = 0.0, unexplained = 1.0;
};

SineFit fit_sine(const PreparedProblem& prepared, std::span<const Residual> residuals) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    if (residuals[i].outlier) continue;
    const double az = prepared.sightings[i].encoder.azimuth_rad;
    const Eigen::Vector3d row(1.0, std::cos(az), std::sin(az));
    normal += row * row.transpose();
    rhs += row * residuals[i].elevation_rad;
    total += residuals[i].elevation_rad * residuals[i].elevation_rad;
  }
  SineFit out;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(normal);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-9) || !(total > 0.0)) return out;
  const Eigen::Vector3d x = ldlt.solve(rhs);
  double left = 0.0;
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    if (residuals[i].outlier) continue;
    const double az = prepared.sightings[i].encoder.azimuth_rad;
    const double e = residuals[i].elevation_rad - (x[0] + x[1] * std::cos(az) + x[2] * std::sin(az));
    left += e * e;
  }
  out.fitted = true;
  out.offset_rad = x[0];
  out.amplitude_rad = std::hypot(x[1], x[2]);
  out.unexplained = left / total;
  return out;
}

std::string test_text(const GlobalTest& test) {
  return fmt::format("variance factor {:.3g} (χ² {:.1f} > {:.1f}, the 95 % limit for {} degrees of freedom)",
                     test.variance_factor, test.chi2, test.critical, test.redundancy);
}

}  // namespace

int max_flagged(int sightings) {
  return static_cast<int>(std::floor(kMaxFlaggedShare * sightings + 1e-9));
}

GlobalTest global_test(std::span<const Residual> residuals, int parameters) {
  GlobalTest out;
  int components = 0;
  for (const Residual& r : residuals) {
    if (r.outlier) continue;
    components += 2;
    out.chi2 +=
        (r.azimuth_rad * r.azimuth_rad + r.elevation_rad * r.elevation_rad) / (r.sigma_rad * r.sigma_rad);
  }
  out.redundancy = std::max(0, components - parameters);
  if (out.redundancy > 0) {
    out.variance_factor = out.chi2 / out.redundancy;
    out.critical = chi2_quantile(kTestLevel, out.redundancy);
  }
  return out;
}

std::string misfit_warning(Model model, const PreparedProblem& prepared, std::span<const Residual> residuals,
                           const GlobalTest& test, double sigma_rad) {
  const std::string what = fmt::format("model misfit: the sightings do not fit the {} model: {}",
                                       model == Model::tilt ? "tilt" : "level", test_text(test));
  const SineFit sine = model == Model::level ? fit_sine(prepared, residuals) : SineFit{};
  const bool leveling = sine.fitted && sine.unexplained <= kSineUnexplained &&
                        std::max(sine.amplitude_rad, std::abs(sine.offset_rad)) > sigma_rad;
  if (leveling) {
    const bool enough = prepared.points.size() >= 4;
    return fmt::format(
        "{}. The elevation residuals follow the azimuth like a sine ({:.0f}″ amplitude, {:.0f}″ offset): the "
        "turntable is not level, or its elevation index is off. {}",
        what, transforms::rad_to_arcsec(sine.amplitude_rad), transforms::rad_to_arcsec(sine.offset_rad),
        enough ? "Solve with `model: tilt` (or `auto`)"
               : "Sight at least 4 distinct marks and solve with `model: tilt` (or `auto`)");
  }
  return fmt::format(
      "{}. Check the sighting σ (encoder noise and aiming), the marks' coordinates, and that the vehicle did "
      "not "
      "move{}",
      what, model == Model::level ? "; a turntable that is not level shows the same: try `model: tilt`" : "");
}

}  // namespace fieldtrack::calib::detail
