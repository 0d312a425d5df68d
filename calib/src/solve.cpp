// solve(): validation, the closed form for two sightings, otherwise least squares from the closed form
// of the best-conditioned pair, Baarda data snooping, covariance and warnings (docs/geometry.md,
// "Calibration: what is measured and solved").
#include "fieldtrack/calib/solve.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <span>

#include "closed_form_candidates.hpp"
#include "determinacy.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "least_squares.hpp"
#include "model_test.hpp"
#include "seed.hpp"
#include "snooping.hpp"
#include "statistics.hpp"
#include "validate.hpp"
#include "warnings.hpp"

namespace fieldtrack::calib {
namespace {

using detail::Determinacy;
using detail::Fit;
using detail::PreparedProblem;

Error degenerate(std::string reason) {
  return {ErrorCode::degenerate, std::move(reason)};
}

double max_horizontal_range_m(const PreparedProblem& prepared, const StateVector& state) {
  double out = 0.0;
  for (const PointSighting& s : prepared.sightings) {
    out = std::max(out, (s.point_m.head<2>() - state.head<2>()).norm());
  }
  return out;
}

Solution make_solution(const Problem& problem, const PreparedProblem& prepared, const StateVector& state,
                       const Determinacy& determinacy, std::span<const int> kept, Method method,
                       int iterations, std::vector<std::string> snooping_warnings) {
  Solution solution;
  solution.model = problem.model;
  solution.station = to_station(state);
  solution.covariance = determinacy.covariance;
  const auto sigma = [&](int k) { return std::sqrt(determinacy.covariance(k, k)); };
  solution.sigma.x_m = sigma(kX);
  solution.sigma.y_m = sigma(kY);
  solution.sigma.z_m = sigma(kZ);
  solution.sigma.heading_rad = sigma(kHeading);
  if (problem.model == Model::tilt) {
    solution.sigma.tilt_x_rad = sigma(kTiltX);
    solution.sigma.tilt_y_rad = sigma(kTiltY);
    solution.sigma.elevation_index_rad = sigma(kElevationIndex);
  }
  solution.method = method;
  solution.iterations = iterations;

  std::vector<char> is_kept(prepared.sightings.size(), 0);
  for (const int i : kept) is_kept[static_cast<size_t>(i)] = 1;
  double sum_squares = 0.0;
  solution.residuals.reserve(prepared.sightings.size());
  for (size_t i = 0; i < prepared.sightings.size(); ++i) {
    const PointSighting& s = prepared.sightings[i];
    const transforms::AzEl r = angle_residual(s.encoder, transforms::observe(solution.station, s.point_m));
    Residual residual;
    residual.point_id = problem.sightings[i].point_id;
    residual.azimuth_rad = r.azimuth_rad;
    residual.elevation_rad = r.elevation_rad;
    residual.sigma_rad = problem.sigma_rad * s.sigma_scale;
    residual.normalized = std::max(std::abs(r.azimuth_rad), std::abs(r.elevation_rad)) / residual.sigma_rad;
    residual.outlier = is_kept[i] == 0;
    if (!residual.outlier) sum_squares += r.azimuth_rad * r.azimuth_rad + r.elevation_rad * r.elevation_rad;
    solution.residuals.push_back(std::move(residual));
  }
  solution.rms_rad = std::sqrt(sum_squares / (2.0 * static_cast<double>(kept.size())));
  solution.sigma_rad = problem.sigma_rad;
  solution.model_requested = problem.model;
  solution.global_test = detail::global_test(solution.residuals, parameter_count(problem.model));

  const int kept_observations = 2 * static_cast<int>(kept.size());
  solution.warnings = detail::geometry_warnings(problem, prepared, determinacy, kept_observations);
  for (std::string& w : snooping_warnings) solution.warnings.push_back(std::move(w));
  return solution;
}

Result<Solution> solve_closed_form(const Problem& problem, const PreparedProblem& prepared) {
  const std::vector<int> kept{0, 1};
  const PointSighting& first = prepared.sightings[0];
  const PointSighting& second = prepared.sightings[1];
  const detail::ClosedFormCandidates candidates = detail::closed_form_candidates(first, second);
  if (candidates.count != 1) {
    return degenerate(detail::describe_closed_form_failure(
        candidates, first, second, problem.sightings[0].point_id, problem.sightings[1].point_id));
  }
  const StateVector state = to_state(candidates.station[0], Model::level);
  const detail::Linearization at = detail::linearize(Model::level, prepared.sightings, kept, state);
  const Determinacy determinacy =
      detail::analyse_normal(at.normal, problem.sigma_rad, max_horizontal_range_m(prepared, state));
  if (!at.valid || !determinacy.determined) return degenerate(detail::describe_undetermined(determinacy));
  return make_solution(problem, prepared, state, determinacy, kept, Method::closed_form, 0, {});
}

// Distinct points that keep at least one sighting once `kept[position]` is left out.
int distinct_points_without(const PreparedProblem& prepared, std::span<const int> kept, int position) {
  std::vector<char> seen(prepared.points.size(), 0);
  int count = 0;
  for (size_t k = 0; k < kept.size(); ++k) {
    if (static_cast<int>(k) == position) continue;
    char& s = seen[static_cast<size_t>(prepared.point_of_sighting[static_cast<size_t>(kept[k])])];
    if (s == 0) {
      s = 1;
      ++count;
    }
  }
  return count;
}

std::string sighting_name(const Problem& problem, int i) {
  return fmt::format("sightings[{}] ({})", i, problem.sightings[static_cast<size_t>(i)].point_id);
}

// A blunder the geometry cannot place is reported with the solution while it is within this many σ; beyond
// it, no station fits the data and the solution it would report means nothing.
constexpr double kUnresolvedGrossW = 50.0;

// docs/geometry.md, Baarda's data snooping: flag the largest |w| > 3, refit without it, repeat while
// \p budget allows (one sighting a pass, 20 % of them in all), redundancy would remain, and enough
// distinct points stay. Returns the warnings it has to give, or a refusal when a gross disagreement
// cannot be resolved.
Result<std::vector<std::string>> snoop(const Problem& problem, const PreparedProblem& prepared,
                                       std::vector<int>& kept, Fit& fit, int budget) {
  std::vector<std::string> warnings;
  const int params = parameter_count(problem.model);
  const int min_points = problem.model == Model::tilt ? 4 : 2;
  while (2 * static_cast<int>(kept.size()) > params) {
    const detail::Snoop worst = detail::largest_standardised_residual(problem.model, prepared.sightings, kept,
                                                                      fit, problem.sigma_rad);
    if (!worst.found || !(std::abs(worst.w) > detail::kSnoopingThreshold)) break;
    const int sighting = kept[static_cast<size_t>(worst.kept_index)];
    const char* component = worst.component == 0 ? "azimuth" : "elevation";
    const bool gross = std::abs(worst.w) > kUnresolvedGrossW;
    if (worst.twin >= 0) {
      const std::string names = sighting_name(problem, sighting) + " and " +
                                sighting_name(problem, kept[static_cast<size_t>(worst.twin)]);
      if (gross) {
        return degenerate(
            fmt::format("calib: {} disagree far beyond the noise (|w| {:.0f} on {}) and the "
                        "geometry cannot tell which is wrong; sight more points",
                        names, std::abs(worst.w), component));
      }
      warnings.push_back(fmt::format(
          "{} disagree (|w| {:.1f} > 3 on {}) but the geometry cannot tell which is wrong; both kept", names,
          std::abs(worst.w), component));
      break;
    }
    if (distinct_points_without(prepared, kept, worst.kept_index) < min_points) {
      if (gross) {
        return degenerate(
            fmt::format("calib: {} disagrees far beyond the noise (|w| {:.0f} on {}) but "
                        "leaving it out would leave fewer than {} distinct points",
                        sighting_name(problem, sighting), std::abs(worst.w), component, min_points));
      }
      warnings.push_back(fmt::format(
          "{} looks wrong (|w| {:.1f} > 3 on {}) but leaving it out would leave fewer than {} distinct "
          "points; kept",
          sighting_name(problem, sighting), std::abs(worst.w), component, min_points));
      break;
    }
    // The limits on what snooping may conclude: beyond them the global test judges the fit as it is.
    const char* limit = 2 * (static_cast<int>(kept.size()) - 1) <= params
                            ? "leaving it out would leave no redundancy"
                        : budget == 0 ? "20 % of the sightings are flagged already"
                                      : nullptr;
    if (limit != nullptr) {
      warnings.push_back(fmt::format("{} looks wrong (|w| {:.1f} > 3 on {}) but {}; kept",
                                     sighting_name(problem, sighting), std::abs(worst.w), component, limit));
      break;
    }
    warnings.push_back(
        fmt::format("{} flagged as an outlier (|w| {:.1f} > 3 on {}) and left out of the solution",
                    sighting_name(problem, sighting), std::abs(worst.w), component));
    kept.erase(kept.begin() + worst.kept_index);
    --budget;
    const int iterations = fit.iterations;
    fit = detail::fit_least_squares(problem.model, prepared.sightings, kept, fit.state);
    fit.iterations += iterations;
  }
  return warnings;
}

// Distinct points among the kept sightings.
int distinct_points(const PreparedProblem& prepared, std::span<const int> kept) {
  return distinct_points_without(prepared, kept, -1);
}

Fit fit_model(const Problem& problem, const PreparedProblem& prepared, std::span<const int> kept,
              const StateVector& level_start) {
  Fit fit = detail::fit_least_squares(Model::level, prepared.sightings, kept, level_start);
  if (problem.model == Model::tilt) {
    // The tilt model starts from the level solution with zero tilts and index.
    const int level_iterations = fit.iterations;
    fit = detail::fit_least_squares(Model::tilt, prepared.sightings, kept,
                                    to_state(to_station(fit.state), Model::tilt));
    fit.iterations += level_iterations;
  }
  return fit;
}

// The first fit leaves out sightings beyond the gross gate at the seed (a wrong mark can pull a plain fit
// where it has no minimum); each comes back if its w-test at that fit passes, and is flagged otherwise.
// The flags it gives count against \p budget; a screen that would flag more than that is not used.
Fit first_fit(const Problem& problem, const PreparedProblem& prepared, const StateVector& seed,
              std::vector<int>& kept, std::vector<std::string>& warnings, int& budget) {
  const int min_points = problem.model == Model::tilt ? 4 : 2;
  std::vector<int> inside = detail::within_gross_gate(prepared, seed, problem.sigma_rad);
  // The screen needs a consensus that is itself checked: more observations inside than parameters.
  // Otherwise (say three points, one far off) every pair is an equally good story and the plain fit
  // with snooping is the honest answer.
  if (inside.size() == kept.size() || distinct_points(prepared, inside) < min_points ||
      2 * static_cast<int>(inside.size()) <= parameter_count(problem.model)) {
    return fit_model(problem, prepared, kept, seed);
  }
  Fit fit = fit_model(problem, prepared, inside, seed);
  std::vector<int> screened;
  std::set_difference(kept.begin(), kept.end(), inside.begin(), inside.end(), std::back_inserter(screened));
  std::vector<int> readmitted;
  std::vector<std::string> flags;
  for (const int i : screened) {
    const detail::OutsideTest test = detail::standardised_prediction_error(
        problem.model, prepared.sightings[static_cast<size_t>(i)], fit, problem.sigma_rad);
    if (std::abs(test.w) <= detail::kSnoopingThreshold) {
      readmitted.push_back(i);
    } else {
      flags.push_back(fmt::format(
          "{} flagged as an outlier (|w| {:.1f} > 3 on {}) and left out of the solution",
          sighting_name(problem, i), std::abs(test.w), test.component == 0 ? "azimuth" : "elevation"));
    }
  }
  if (static_cast<int>(flags.size()) > budget) return fit_model(problem, prepared, kept, seed);
  budget -= static_cast<int>(flags.size());
  warnings.insert(warnings.end(), flags.begin(), flags.end());
  kept = inside;
  if (!readmitted.empty()) {
    kept.insert(kept.end(), readmitted.begin(), readmitted.end());
    std::sort(kept.begin(), kept.end());
    const int iterations = fit.iterations;
    fit = fit_model(problem, prepared, kept, fit.state.head<kLevelParams>());
    fit.iterations += iterations;
  }
  return fit;
}

Result<Solution> solve_least_squares(const Problem& problem, const PreparedProblem& prepared) {
  Result<StateVector> seed = detail::seed_state(problem, prepared);
  if (!seed) return seed.error();
  std::vector<int> kept(prepared.sightings.size());
  std::iota(kept.begin(), kept.end(), 0);
  std::vector<std::string> snooping_warnings;
  int budget = detail::max_flagged(static_cast<int>(kept.size()));
  Fit fit = first_fit(problem, prepared, seed.value(), kept, snooping_warnings, budget);
  const auto check = [&]() -> Result<Determinacy> {
    Determinacy d =
        detail::analyse_normal(fit.normal, problem.sigma_rad, max_horizontal_range_m(prepared, fit.state));
    if (!d.determined) return degenerate(detail::describe_undetermined(d));
    if (!fit.converged) {
      return degenerate(
          fmt::format("calib: least squares did not converge in {} iterations; some "
                      "sightings disagree grossly (a wrong mark?)",
                      fit.iterations));
    }
    return d;
  };
  if (Result<Determinacy> first = check(); !first) return first.error();
  Result<std::vector<std::string>> more = snoop(problem, prepared, kept, fit, budget);
  if (!more) return more.error();
  snooping_warnings.insert(snooping_warnings.end(), more.value().begin(), more.value().end());
  Result<Determinacy> determinacy = check();
  if (!determinacy) return determinacy.error();
  Solution solution = make_solution(problem, prepared, fit.state, determinacy.value(), kept,
                                    Method::least_squares, fit.iterations, std::move(snooping_warnings));
  if (solution.global_test.passed()) return solution;
  // What the snooping was allowed to leave out still leaves a fit the noise cannot explain: the model
  // is wrong (or σ is), not some sightings. The flags already made stay (each passed its own test).
  solution.warnings.insert(solution.warnings.begin(),
                           detail::misfit_warning(problem.model, prepared, solution.residuals,
                                                  solution.global_test, problem.sigma_rad));
  return solution;
}

Result<Solution> solve_model(const Problem& problem, const PreparedProblem& prepared) {
  if (problem.model == Model::level && prepared.sightings.size() == 2) {
    return solve_closed_form(problem, prepared);
  }
  return solve_least_squares(problem, prepared);
}

Problem with_model(const Problem& problem, Model model) {
  Problem out = problem;
  out.model = model;
  return out;
}

// docs/solve.md, "Choosing the model": both models are solved; over the sightings the tilt solution
// keeps, the level fit's χ² is compared with the tilt fit's by the F-test of the three extra
// parameters, F = ((χ²_level − χ²_tilt) / 3) / (χ²_tilt / r_tilt), against its 95 % quantile. Tilt is
// taken only when it lowers the misfit by more than three parameters explain by chance.
constexpr double kNegligibleChi2 = 1e-6;

Result<Solution> solve_automatic(const Problem& problem, const PreparedProblem& prepared) {
  const Problem level = with_model(problem, Model::level);
  const auto finish = [&](Result<Solution> r, std::string why) -> Result<Solution> {
    if (!r) return r;
    Solution solution = std::move(r).value();
    solution.model_requested = Model::automatic;
    solution.model_choice = std::move(why);
    return solution;
  };
  const int points = static_cast<int>(prepared.points.size());
  if (points < 4) {
    return finish(
        solve_model(level, prepared),
        fmt::format("level: the tilt model needs 4 distinct sighted points, {} were sighted", points));
  }
  Result<Solution> tilted = solve_model(with_model(problem, Model::tilt), prepared);
  Result<Solution> flat = solve_model(level, prepared);
  if (!tilted)
    return finish(std::move(flat), "level: the tilt model cannot be solved: " + tilted.error().reason);
  if (!flat)
    return finish(std::move(tilted), "tilt: the level model cannot be solved: " + flat.error().reason);
  const GlobalTest& t = tilted.value().global_test;
  if (t.redundancy == 0) {
    return finish(std::move(flat), "level: the tilt model leaves no redundancy to test it with");
  }
  std::vector<int> kept;
  for (std::size_t i = 0; i < tilted.value().residuals.size(); ++i) {
    if (!tilted.value().residuals[i].outlier) kept.push_back(static_cast<int>(i));
  }
  const Fit level_fit = detail::fit_least_squares(Model::level, prepared.sightings, kept,
                                                  to_state(tilted.value().station, Model::level));
  const double chi2_level = level_fit.cost / (problem.sigma_rad * problem.sigma_rad);
  const int extra = kTiltParams - kLevelParams;
  const double critical = detail::f_quantile(detail::kTestLevel, extra, t.redundancy);
  // A gain far below one σ² is rounding (exact sightings fit either model), never evidence of tilt.
  const double gain = chi2_level - t.chi2;
  const double f = !(gain > kNegligibleChi2) ? 0.0
                   : t.chi2 > 0.0            ? (gain / extra) / (t.chi2 / t.redundancy)
                                             : std::numeric_limits<double>::infinity();
  const std::string test =
      fmt::format("F = {:.3g} {} {:.2f}, the 95 % limit of F({}, {}); χ² level {:.1f}, tilt {:.1f}", f,
                  f > critical ? ">" : "≤", critical, extra, t.redundancy, chi2_level, t.chi2);
  if (level_fit.converged && !(f > critical)) {
    Result<Solution> chosen = finish(
        std::move(flat), "level: tilting the turntable does not explain the sightings better (" + test + ")");
    if (chosen) {
      Solution solution = std::move(chosen).value();
      solution.unresolved_tilt_covariance = tilted.value().covariance.block<3, 3>(kTiltX, kTiltX);
      return solution;
    }
    return chosen;
  }
  return finish(std::move(tilted), "tilt: the sightings show the turntable is not level (" + test + ")");
}

}  // namespace

Eigen::MatrixXd Solution::station_covariance() const {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(kTiltParams, kTiltParams);
  const Eigen::Index n = std::min<Eigen::Index>(covariance.rows(), kTiltParams);
  if (covariance.cols() == covariance.rows()) c.topLeftCorner(n, n) = covariance.topLeftCorner(n, n);
  if (model == Model::level) c.block<3, 3>(kTiltX, kTiltX) = unresolved_tilt_covariance;
  return c;
}

Result<Solution> solve(const Problem& problem) {
  Result<PreparedProblem> prepared = detail::prepare(problem);
  if (!prepared) return prepared.error();
  if (problem.model == Model::automatic) return solve_automatic(problem, prepared.value());
  return solve_model(problem, prepared.value());
}

}  // namespace fieldtrack::calib
