// The calibration problem's JSON (docs/solve.md, what `fieldtrack solve` and calib.solve read)
// through the reader and the solver. Invariants: the reader accepts or refuses with bad_input and a
// reason; the solver answers a problem with a solution or a bad_input / degenerate reason; a
// solution has one residual per sighting, a covariance of its model's size and only finite numbers,
// no sigma or rms below zero, and writes as JSON that reads back; and a problem the solver took as
// valid input reads back from its own JSON with the same points, sightings, sigma and model.
#include <cmath>
#include <nlohmann/json.hpp>

#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/protocol/problem_json.hpp"
#include "fieldtrack/protocol/solve_json.hpp"
#include "fuzz_check.hpp"

namespace {

using namespace fieldtrack;

// Degrees on the wire, radians inside: a value may come back a few units in the last place off.
bool close(double a, double b) {
  return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)) || a == b;
}

// Least squares with data snooping grows with the square of the sightings; beyond this the
// target measures the solver's speed, not its correctness.
constexpr std::size_t kMaxSolvedSightings = 64;

void check_solution(const calib::Problem& problem, const calib::Solution& s) {
  const Eigen::Index n = s.model == calib::Model::tilt ? calib::kTiltParams : calib::kLevelParams;
  FUZZ_CHECK(s.model == problem.model);
  FUZZ_CHECK(s.covariance.rows() == n && s.covariance.cols() == n && s.covariance.allFinite());
  FUZZ_CHECK(s.residuals.size() == problem.sightings.size());
  for (std::size_t i = 0; i < s.residuals.size(); ++i) {
    const calib::Residual& r = s.residuals[i];
    FUZZ_CHECK(r.point_id == problem.sightings[i].point_id);
    FUZZ_CHECK(std::isfinite(r.azimuth_rad) && std::isfinite(r.elevation_rad) && r.normalized >= 0.0);
  }
  FUZZ_CHECK(s.station.position_m.allFinite() && std::isfinite(s.station.heading_rad));
  FUZZ_CHECK(std::isfinite(s.station.tilt_x_rad) && std::isfinite(s.station.tilt_y_rad) &&
             std::isfinite(s.station.elevation_index_rad));
  for (const double sigma : {s.sigma.x_m, s.sigma.y_m, s.sigma.z_m, s.sigma.heading_rad, s.sigma.tilt_x_rad,
                             s.sigma.tilt_y_rad, s.sigma.elevation_index_rad}) {
    FUZZ_CHECK(std::isfinite(sigma) && sigma >= 0.0);
  }
  FUZZ_CHECK(std::isfinite(s.rms_rad) && s.rms_rad >= 0.0);
  const auto text = daemon::solution_to_json(s);
  FUZZ_CHECK(nlohmann::json::accept(text));
}

void check_round_trip(const calib::Problem& p) {
  const auto again = daemon::parse_problem(daemon::problem_json(p).dump());
  FUZZ_CHECK(again.ok());
  const calib::Problem& a = again.value();
  FUZZ_CHECK(a.model == p.model && close(a.sigma_rad, p.sigma_rad));
  FUZZ_CHECK(a.control_points.size() == p.control_points.size() && a.sightings.size() == p.sightings.size());
  for (std::size_t i = 0; i < p.control_points.size(); ++i) {
    FUZZ_CHECK(a.control_points[i].id == p.control_points[i].id);
    FUZZ_CHECK(a.control_points[i].position_m == p.control_points[i].position_m);  // metres: exact
  }
  for (std::size_t i = 0; i < p.sightings.size(); ++i) {
    FUZZ_CHECK(a.sightings[i].point_id == p.sightings[i].point_id);
    FUZZ_CHECK(close(a.sightings[i].encoder.azimuth_rad, p.sightings[i].encoder.azimuth_rad));
    FUZZ_CHECK(close(a.sightings[i].encoder.elevation_rad, p.sightings[i].encoder.elevation_rad));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto problem = daemon::parse_problem(fuzz::as_text({data, size}));
  if (!problem) {
    FUZZ_CHECK(problem.error().code == calib::ErrorCode::bad_input && !problem.error().reason.empty());
    return 0;
  }
  const calib::Problem& p = problem.value();
  if (p.sightings.size() > kMaxSolvedSightings) return 0;
  const auto solution = calib::solve(p);
  if (solution) {
    check_solution(p, solution.value());
  } else {
    FUZZ_CHECK(!solution.error().reason.empty());
    if (solution.error().code == calib::ErrorCode::bad_input) return 0;
  }
  check_round_trip(p);
  return 0;
}
