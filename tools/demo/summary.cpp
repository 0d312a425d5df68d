// The comparison of the daemon's output with the truth, and how it is shown (see the header).
#include "summary.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <utility>

#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::demo {

namespace {

using Json = nlohmann::json;
using transforms::rad_to_deg;

constexpr double kHeadingRequirementDeg = 0.1;
constexpr double kRelativeDistanceRequirement = 0.008;

Eigen::Vector3d xyz(const Json& j) {
  return {j.value("x", 0.0), j.value("y", 0.0), j.value("z", 0.0)};
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

double rms(double sum_of_squares, std::size_t n) {
  return n == 0 ? 0.0 : std::sqrt(sum_of_squares / static_cast<double>(n));
}

CalibrationError calibration_error(const Scenario& scenario, const Json& live, const CalibrationRun& run) {
  const Json& solution = live["solution"];
  CalibrationError e;
  e.id = live.value("id", std::string());
  e.sightings = run.sightings;
  e.solved_m = xyz(solution["station"]);
  e.true_m = scenario.station.position_m;
  e.sigma_m = xyz(solution["sigma"]);
  e.solved_heading_deg = solution.value("heading_deg", 0.0);
  e.true_heading_deg = rad_to_deg(scenario.station.heading_rad);
  e.heading_sigma_deg = solution["sigma"].value("heading_deg", 0.0);
  e.heading_error_deg = rad_to_deg(
      transforms::wrap_pi(transforms::deg_to_rad(e.solved_heading_deg) - scenario.station.heading_rad));
  for (const auto& p : scenario.control_points) {
    const double rho_true = (p.position_m - e.true_m).head<2>().norm();
    const double rho_solved = (p.position_m - e.solved_m).head<2>().norm();
    const double relative = std::abs(rho_solved - rho_true) / rho_true;
    if (relative >= e.relative_distance_error) {
      e.relative_distance_error = relative;
      e.relative_distance_point = p.id;
    }
  }
  e.predicted_heading_sigma_deg = run.last_advice.value("heading_sigma_deg", 0.0);
  e.predicted_relative_distance_sigma = run.last_advice.value("relative_distance_sigma", 0.0);
  return e;
}

/// Per target: its matched TRACKs, and error sums over those that say `ok`.
struct TargetSums {
  std::size_t matched = 0;
  std::size_t n = 0;  ///< of them `ok`: the tracks whose error is judged
  double error2 = 0.0, fraction2 = 0.0, noise2 = 0.0, calibration2 = 0.0;
  double max_m = 0.0, max_fraction = 0.0;
  double range_min = 1e300, range_max = 0.0;
  double nees = 0.0;
  std::size_t judged_nees = 0;  ///< `ok` TRACKs with a usable covariance
  std::size_t within = 0;       ///< whitened error components within ±1
};

// The TRACK's position_cov_m2 as a matrix; nullopt when it has none or it is not one.
std::optional<Eigen::Matrix3d> covariance_of(const Json& track) {
  const auto it = track.find("position_cov_m2");
  if (it == track.end() || !it->is_array() || it->size() != 6) return std::nullopt;
  double c[6];
  for (std::size_t i = 0; i < 6; ++i) {
    if (!(*it)[i].is_number()) return std::nullopt;
    c[i] = (*it)[i].get<double>();
  }
  Eigen::Matrix3d m;
  m << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
  return m;
}

void add_consistency(TargetSums& s, const Eigen::Vector3d& error, const Eigen::Matrix3d& covariance) {
  const Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  if (llt.info() != Eigen::Success) return;
  const Eigen::Vector3d z = llt.matrixL().solve(error);
  ++s.judged_nees;
  s.nees += z.squaredNorm();
  for (int i = 0; i < 3; ++i) s.within += std::abs(z(i)) <= 1.0 ? 1 : 0;
}

void add_track(TargetSums& s, const Eigen::Vector3d& error, const Eigen::Vector3d& truth,
               const Scenario& scenario, const CalibrationError& cal) {
  const Eigen::Vector3d from_station = truth - scenario.station.position_m;
  const double range = from_station.norm();
  const double e = error.norm();
  ++s.n;
  s.error2 += e * e;
  s.fraction2 += (e / range) * (e / range);
  s.max_m = std::max(s.max_m, e);
  s.max_fraction = std::max(s.max_fraction, e / range);
  s.range_min = std::min(s.range_min, range);
  s.range_max = std::max(s.range_max, range);
  // Vision: depth along z_C and two lateral axes; encoder: one reading's noise on each axis.
  const double lateral = scenario.vision.lateral_sigma_rad * range;
  const double encoder = transforms::arcsec_to_rad(scenario.encoder_noise_arcsec) * range;
  s.noise2 += std::pow(scenario.vision.depth_sigma_fraction * range, 2) + 2 * lateral * lateral +
              2 * encoder * encoder;
  s.calibration2 +=
      cal.sigma_m.squaredNorm() +
      std::pow(transforms::deg_to_rad(cal.heading_sigma_deg) * from_station.head<2>().norm(), 2);
}

/// Loss by the daemon's seq (1, 2, … per destination) and by the POSEs that got no TRACK.
void count_loss(Traffic& t, const FlightRecord& flight, std::size_t matched) {
  std::set<std::uint64_t> seqs;
  for (const auto& r : flight.tracks) {
    if (!r.track.is_object()) continue;
    const auto seq = r.track.value("seq", std::uint64_t{0});
    if (!seqs.insert(seq).second) ++t.duplicate_seqs;
  }
  t.last_seq = seqs.empty() ? 0 : *seqs.rbegin();
  t.lost_by_seq = static_cast<std::size_t>(t.last_seq) - seqs.size() + (seqs.count(0) ? 1 : 0);
  t.poses_without_track = t.poses_sent - std::min(t.poses_sent, matched);
}

}  // namespace

Summary summarize(const Scenario& scenario, const Json& live, const CalibrationRun& run,
                  const FlightRecord& flight, const drivers::Simulator& simulator) {
  Summary s;
  s.calibration = calibration_error(scenario, live, run);
  Traffic& t = s.traffic;
  t.poses_sent = flight.poses.size();
  t.send_failures = flight.send_failures;
  t.tracks_received = flight.tracks.size();
  std::map<std::pair<std::string, std::uint64_t>, const PoseSent*> sent;
  for (const auto& p : flight.poses) sent[{scenario.targets[p.target].id, p.seq}] = &p;
  std::vector<TargetSums> sums(scenario.targets.size());
  std::vector<double> latencies_ms;
  double az2 = 0.0, el2 = 0.0;
  std::size_t judged = 0;
  std::set<std::pair<std::string, std::uint64_t>> matched;
  for (const auto& r : flight.tracks) {
    if (!r.track.is_object()) {
      ++t.not_json;
      continue;
    }
    const Json& track = r.track;
    ++t.statuses[track.value("status", std::string("(none)"))];
    const auto key =
        std::make_pair(track.value("target", std::string()), track.value("source_seq", std::uint64_t{0}));
    const auto it = sent.find(key);
    if (it == sent.end() || !matched.insert(key).second) {
      ++t.tracks_unmatched;
      continue;
    }
    const PoseSent& pose = *it->second;
    if (track.value("t_ns", std::int64_t{0}) != pose.exposure.time_since_epoch().count()) ++t.t_ns_mismatches;
    latencies_ms.push_back(std::chrono::duration<double, std::milli>(r.received_at - pose.sent_at).count());
    ++sums[pose.target].matched;
    // Only a TRACK that says `ok` claims its angles are right; any other status says they may be off,
    // and the statuses count those.
    if (track.value("status", std::string()) != "ok") continue;
    ++judged;
    const Json& p = track["position_m"];
    const Eigen::Vector3d position(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    const Eigen::Vector3d truth = scenario.targets[pose.target].position_at(
        std::chrono::duration<double>(pose.exposure - flight.start).count());
    add_track(sums[pose.target], position - truth, truth, scenario, s.calibration);
    if (const auto covariance = covariance_of(track))
      add_consistency(sums[pose.target], position - truth, *covariance);
    const transforms::AzEl angles = simulator.true_angles(pose.exposure);
    az2 += std::pow(transforms::rad_to_arcsec(transforms::wrap_pi(
                        transforms::deg_to_rad(track.value("azimuth_deg", 0.0)) - angles.azimuth_rad)),
                    2);
    el2 += std::pow(transforms::rad_to_arcsec(transforms::deg_to_rad(track.value("elevation_deg", 0.0)) -
                                              angles.elevation_rad),
                    2);
  }
  count_loss(t, flight, matched.size());
  t.latency_p50_ms = percentile(latencies_ms, 0.50);
  t.latency_p99_ms = percentile(latencies_ms, 0.99);
  t.latency_max_ms = percentile(latencies_ms, 1.0);
  t.angles_judged = judged;
  t.azimuth_rms_arcsec = rms(az2, judged);
  t.elevation_rms_arcsec = rms(el2, judged);
  for (std::size_t i = 0; i < scenario.targets.size(); ++i) {
    const TargetSums& ts = sums[i];
    TargetError e;
    e.id = scenario.targets[i].id;
    e.description = scenario.targets[i].description;
    e.poses = static_cast<std::size_t>(std::count_if(flight.poses.begin(), flight.poses.end(),
                                                     [i](const PoseSent& p) { return p.target == i; }));
    e.tracks = ts.matched;
    e.judged = ts.n;
    e.range_min_m = ts.n ? ts.range_min : 0.0;
    e.range_max_m = ts.range_max;
    e.rms_m = rms(ts.error2, ts.n);
    e.max_m = ts.max_m;
    e.rms_fraction_of_range = rms(ts.fraction2, ts.n);
    e.max_fraction_of_range = ts.max_fraction;
    e.expected_noise_rms_m = rms(ts.noise2, ts.n);
    e.calibration_sigma_rms_m = rms(ts.calibration2, ts.n);
    const auto k = static_cast<double>(ts.judged_nees);
    e.mean_nees = ts.judged_nees ? ts.nees / k : 0.0;
    e.sigma_coverage = ts.judged_nees ? static_cast<double>(ts.within) / (3.0 * k) : 0.0;
    s.targets.push_back(e);
  }
  return s;
}

void judge(Summary& s) {
  const CalibrationError& c = s.calibration;
  if (std::abs(c.heading_error_deg) > kHeadingRequirementDeg)
    s.failures.push_back(
        fmt::format("calibration heading error {:.4f}° exceeds the 0.1° requirement", c.heading_error_deg));
  if (c.relative_distance_error > kRelativeDistanceRequirement)
    s.failures.push_back(
        fmt::format("calibration distance error {:.3f}% (to {}) exceeds the 0.8% requirement",
                    100 * c.relative_distance_error, c.relative_distance_point));
  const Traffic& t = s.traffic;
  if (t.poses_sent == 0) s.failures.push_back("no POSE was sent");
  if (t.lost_by_seq > 0)
    s.failures.push_back(fmt::format("{} TRACKs lost (gaps in seq 1..{})", t.lost_by_seq,
                                     static_cast<unsigned long long>(t.last_seq)));
  if (t.poses_without_track > 0)
    s.failures.push_back(fmt::format("{} POSEs got no TRACK", t.poses_without_track));
  if (t.send_failures > 0) s.failures.push_back(fmt::format("{} POSEs could not be sent", t.send_failures));
  if (t.tracks_unmatched + t.not_json + t.duplicate_seqs > 0)
    s.failures.push_back(fmt::format("{} TRACKs that match no POSE, {} not JSON, {} duplicate seqs",
                                     t.tracks_unmatched, t.not_json, t.duplicate_seqs));
  if (t.t_ns_mismatches > 0)
    s.failures.push_back(fmt::format("{} TRACKs carry another t_ns than their POSE", t.t_ns_mismatches));
  if (s.daemon_exit_status != 0)
    s.failures.push_back(
        fmt::format("fieldtrackd exited with status {} after SIGTERM (expected 0)", s.daemon_exit_status));
}

}  // namespace fieldtrack::demo
