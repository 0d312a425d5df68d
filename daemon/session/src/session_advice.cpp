// The session's advice (session_advice.hpp): counts per point, then either the geometric fallback
// or the predictor's ranking at a provisional solution, worded for the person at the turntable.
#include "session_advice.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "fieldtrack/calib/checks.hpp"
#include "fieldtrack/calib/observation_model.hpp"
#include "fieldtrack/calib/predictor.hpp"
#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::daemon::detail {
namespace {

using transforms::rad_to_deg;

// Another sighting "helps" when it improves the worse figure by at least this fraction.
constexpr double kWorthwhileImprovement = 0.1;

std::string percent(double fraction) {
  return fmt::format("{:.2f}%", 100.0 * fraction);
}
std::string degrees(double rad) {
  return fmt::format("{:.3f}°", rad_to_deg(rad));
}

// Before a provisional solution there is no station to predict from: suggest the point farthest
// (horizontally) from every sighted one, which lengthens the baseline; before any sighting, the first.
void advise_fallback(const calib::Problem& problem, Advice& out, const std::vector<int>& counts,
                     const std::string& why) {
  const std::vector<calib::ControlPoint>& points = problem.control_points;
  size_t best = 0;
  double best_distance = -1.0;
  std::string nearest_sighted;
  for (size_t i = 0; i < points.size(); ++i) {
    double distance = std::numeric_limits<double>::infinity();
    std::string from;
    for (size_t j = 0; j < points.size(); ++j) {
      if (counts[j] == 0) continue;
      const double d = (points[i].position_m.head<2>() - points[j].position_m.head<2>()).norm();
      if (d < distance) {
        distance = d;
        from = points[j].id;
      }
    }
    if (std::isinf(distance)) distance = -0.5;  // nothing sighted: keep the first point
    if (distance > best_distance) {
      best = i;
      best_distance = distance;
      nearest_sighted = from;
    }
  }
  out.next = NextPoint{points[best].id, 0.0, 0.0};
  if (out.distinct_points == 0) {
    out.summary = fmt::format("sight a first point, e.g. {}", points[best].id.c_str());
  } else if (out.distinct_points == 1) {
    out.summary = fmt::format("sight another point: {}; {} is the farthest from {} ({:.1f} m)", why.c_str(),
                              points[best].id.c_str(), nearest_sighted.c_str(), best_distance);
  } else {
    out.summary = fmt::format("{}; sight {} next, the farthest from the sighted points ({:.1f} m)",
                              why.c_str(), points[best].id.c_str(), best_distance);
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (counts[i] == 0) continue;
    double sum = 0.0;
    for (const calib::Sighting& s : problem.sightings) {
      if (s.point_id == points[i].id) sum += s.encoder.elevation_rad;
    }
    if (auto warning = calib::low_elevation_warning(points[i].id, sum / counts[i])) {
      out.warnings.push_back(std::move(*warning));
    }
  }
  out.warnings.emplace_back("no redundancy: a wrong sighting cannot be detected");
}

void advise_predicted(const calib::Problem& problem, Advice& out, const calib::Solution& provisional,
                      const std::vector<int>& counts) {
  const std::vector<calib::ControlPoint>& points = problem.control_points;
  // The plan counts the sightings the provisional fit kept (outliers are not evidence).
  std::vector<calib::PlannedPoint> plan;
  for (size_t i = 0; i < points.size(); ++i) plan.push_back({points[i].position_m, counts[i]});
  int kept = 0;
  for (const calib::Residual& r : provisional.residuals) {
    if (!r.outlier) {
      ++kept;
      continue;
    }
    for (size_t i = 0; i < points.size(); ++i) {
      if (points[i].id == r.point_id) --plan[i].sightings;
    }
  }
  const double sigma_rad = problem.sigma_rad;
  // The model the provisional solve took (with `auto`, level until the sightings show tilt): the advice
  // predicts the calibration that solve would commit, never Model::automatic itself.
  const calib::Model model = provisional.model;
  const calib::Result<calib::Prediction> now = calib::predict(provisional.station, model, plan, sigma_rad);
  out.warnings = provisional.warnings;
  if (!now) {
    out.provisional_error = now.error().reason;
    std::vector<int> kept_counts;
    kept_counts.reserve(plan.size());
    for (const calib::PlannedPoint& p : plan) kept_counts.push_back(p.sightings);
    advise_fallback(problem, out, kept_counts, "no prediction yet: " + now.error().reason);
    out.warnings = provisional.warnings;
    return;
  }
  const calib::Prediction& p = now.value();
  out.predicted = true;
  out.heading_sigma_rad = p.heading_sigma_rad;
  out.relative_distance_sigma = p.relative_distance_sigma;
  out.meets_heading = p.meets_heading;
  out.meets_distance = p.meets_distance;
  out.meets_requirement = p.meets_requirement();
  const bool no_redundancy = 2 * kept <= calib::parameter_count(model);
  const double score = std::max(p.heading_sigma_rad / calib::kHeadingRequirementRad,
                                p.relative_distance_sigma / calib::kRelativeDistanceRequirement);

  const std::vector<calib::NextSighting> ranked =
      calib::rank_next_sighting(provisional.station, model, plan, sigma_rad);
  const bool have_next = !ranked.empty() && ranked.front().determined;
  const bool improves = have_next && ranked.front().score < (1.0 - kWorthwhileImprovement) * score;
  out.another_point_helps = !out.meets_requirement || no_redundancy || improves;
  if (have_next) {
    const calib::NextSighting& n = ranked.front();
    out.next =
        NextPoint{points[static_cast<size_t>(n.point)].id, n.heading_sigma_rad, n.relative_distance_sigma};
  }
  if (!out.another_point_helps) {
    out.summary = fmt::format(
        "requirement met (heading 1σ {} <= {}, distance 1σ {} <= {}): solve and commit",
        degrees(p.heading_sigma_rad).c_str(), degrees(calib::kHeadingRequirementRad).c_str(),
        percent(p.relative_distance_sigma).c_str(), percent(calib::kRelativeDistanceRequirement).c_str());
    return;
  }
  if (!out.next) {
    out.summary = "no single point makes the geometry determined: add control points";
    return;
  }
  const std::string step = fmt::format(
      "sight {} next: heading 1σ {} → {}, distance 1σ {} → {}", out.next->point_id.c_str(),
      degrees(p.heading_sigma_rad).c_str(), degrees(out.next->heading_sigma_rad).c_str(),
      percent(p.relative_distance_sigma).c_str(), percent(out.next->relative_distance_sigma).c_str());
  if (!out.meets_requirement) {
    out.summary = step;
  } else if (no_redundancy) {
    out.summary = "requirement met, but no redundancy yet; " + step;
  } else {
    out.summary = "requirement met; to improve, " + step;
  }
}

}  // namespace

Advice make_advice(const calib::Problem& problem) {
  const std::vector<calib::ControlPoint>& points = problem.control_points;
  Advice out;
  out.heading_requirement_rad = calib::kHeadingRequirementRad;
  out.relative_distance_requirement = calib::kRelativeDistanceRequirement;
  std::vector<int> counts(points.size(), 0);
  for (const calib::Sighting& s : problem.sightings) {
    for (size_t i = 0; i < points.size(); ++i) {
      if (points[i].id == s.point_id) ++counts[i];
    }
  }
  for (size_t i = 0; i < points.size(); ++i) {
    out.sightings_per_point.push_back({points[i].id, counts[i]});
    if (counts[i] > 0) ++out.distinct_points;
  }
  if (out.distinct_points < 2) {
    advise_fallback(problem, out, counts, out.distinct_points == 0 ? "" : "two are needed");
    return out;
  }
  calib::Result<calib::Solution> provisional = calib::solve(problem);
  if (!provisional) {
    out.provisional_error = provisional.error().reason;
    advise_fallback(problem, out, counts, "no provisional solution yet: " + provisional.error().reason);
    return out;
  }
  advise_predicted(problem, out, provisional.value(), counts);
  return out;
}

}  // namespace fieldtrack::daemon::detail
