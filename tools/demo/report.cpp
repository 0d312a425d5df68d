// How the summary is shown: a table for a person, one JSON object for a program (see summary.hpp).
#include <cmath>

#include "summary.hpp"

namespace fieldtrack::demo {

namespace {

using Json = nlohmann::json;

double ratio(double error, double sigma) {
  return sigma > 0 ? error / sigma : 0.0;
}

Json xyz_json(const Eigen::Vector3d& v) {
  return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}};
}

void print_calibration(Console& console, const CalibrationError& c) {
  console.line("Calibration {} ({} sightings), read back from the daemon with calib.show:", c.id,
               c.sightings);
  // σ is two bytes in UTF-8: its columns get one byte more width.
  console.line("  {:<10} {:>13} {:>13} {:>11} {:>11} {:>8}", "", "daemon", "truth", "error", "daemon 1σ",
               "error/σ");
  const char* axes[] = {"station x", "station y", "station z"};
  for (int i = 0; i < 3; ++i) {
    const double error = c.solved_m[i] - c.true_m[i];
    console.line("  {:<10} {:11.3f} m {:11.3f} m {:9.3f} m {:9.3f} m {:8.1f}", axes[i], c.solved_m[i],
                 c.true_m[i], error, c.sigma_m[i], ratio(error, c.sigma_m[i]));
  }
  console.line("  {:<10} {:11.4f} ° {:11.4f} ° {:9.4f} ° {:9.4f} ° {:8.1f}", "heading", c.solved_heading_deg,
               c.true_heading_deg, c.heading_error_deg, c.heading_sigma_deg,
               ratio(c.heading_error_deg, c.heading_sigma_deg));
  console.line("  heading error {:.4f}° (requirement ≤ 0.1°): {}", std::abs(c.heading_error_deg),
               std::abs(c.heading_error_deg) <= 0.1 ? "met" : "MISSED");
  console.line(
      "  distance error {:.3f}% (worst: to {}; requirement ≤ 0.8%): {}   [advice predicted 1σ {:.4f}° / "
      "{:.3f}%]",
      100 * c.relative_distance_error, c.relative_distance_point,
      c.relative_distance_error <= 0.008 ? "met" : "MISSED", c.predicted_heading_sigma_deg,
      100 * c.predicted_relative_distance_sigma);
}

void print_tracks(Console& console, const Scenario& scenario, const Summary& s) {
  console.line("Tracks: each `ok` TRACK's position_m against the target's true position at its t_ns:");
  console.line("  {:<4} {:<24} {:>6} {:>6} {:>6} {:>13} {:>7} {:>7} {:>9} {:>9} {:>6} {:>6}  {}", "id",
               "target", "POSEs", "TRACKs", "ok", "range m", "RMS m", "max m", "RMS/range", "max/range",
               "NEES", "in 1σ", "expected RMS: noise, calibration 1σ");
  for (const TargetError& e : s.targets)
    console.line(
        "  {:<4} {:<24} {:6} {:6} {:6} {:6.0f}–{:<6.0f} {:7.2f} {:7.2f} {:8.3f}% {:8.3f}% {:6.2f} {:5.1f}%  "
        "{:.2f} "
        "m, {:.2f} m",
        e.id, e.description, e.poses, e.tracks, e.judged, e.range_min_m, e.range_max_m, e.rms_m, e.max_m,
        100 * e.rms_fraction_of_range, 100 * e.max_fraction_of_range, e.mean_nees, 100 * e.sigma_coverage,
        e.expected_noise_rms_m, e.calibration_sigma_rms_m);
  console.line(
      "  NEES: the mean of eᵀΣ⁻¹e with each TRACK's own position_cov_m2 (3 when it is right); in 1σ: the");
  console.line(
      "  share of the whitened error's components within ±1 (68.3 %). One calibration's error is shared");
  console.line(
      "  by every track of a flight, so one run's figures scatter more than independent tracks' would.");
  const Traffic& t = s.traffic;
  console.line("  POSEs sent {}; TRACKs received {}; lost by seq {} (seq 1..{}); POSEs without a TRACK {}",
               t.poses_sent, t.tracks_received, t.lost_by_seq, static_cast<unsigned long long>(t.last_seq),
               t.poses_without_track);
  std::string statuses;
  for (const auto& [status, count] : t.statuses) statuses += fmt::format(" {} {}", status, count);
  console.line("  TRACK statuses:{}", statuses.empty() ? " none" : statuses);
  console.line(
      "  `ok` TRACK angles vs the turntable's true angles at t_ns: RMS {:.1f}″ azimuth, {:.1f}″ elevation "
      "over {} (one encoder reading: {:.0f}″ 1σ)",
      t.azimuth_rms_arcsec, t.elevation_rms_arcsec, t.angles_judged, scenario.encoder_noise_arcsec);
  console.line("  POSE sent → TRACK received: p50 {:.2f} ms, p99 {:.2f} ms, max {:.2f} ms", t.latency_p50_ms,
               t.latency_p99_ms, t.latency_max_ms);
  const Json& c = s.daemon_counters;
  if (c.is_object()) {
    std::string by_status;
    const Json counts = c.value("by_status", Json::object());
    for (const auto& entry : counts.items())
      if (entry.value() != 0) by_status += fmt::format(", {} {}", entry.key(), entry.value().dump());
    console.line("  the daemon's own count (status.tracks): published {}{}, send errors {}, would block {}",
                 c.value("published", Json(0)).dump(), by_status, c.value("send_errors", Json(0)).dump(),
                 c.value("would_block", Json(0)).dump());
  }
}

}  // namespace

void print_summary(Console& console, const Scenario& scenario, const Summary& s) {
  console.line("");
  console.line("== Summary: the daemon's output against the simulator's truth ({:.0f} s flight)",
               scenario.flight_s);
  print_calibration(console, s.calibration);
  print_tracks(console, scenario, s);
  console.line("fieldtrackd: SIGTERM → exit status {}; temporary directory {}", s.daemon_exit_status,
               s.temp_dir_removed ? "removed" : "kept");
  if (s.failures.empty()) {
    console.line(
        "RESULT: PASS — calibration within 0.1° / 0.8%, no track lost, clean stop (wall time {:.1f} s)",
        s.wall_time_s);
  } else {
    for (const auto& f : s.failures) console.line("FAILED: {}", f);
    console.line("RESULT: FAIL (wall time {:.1f} s)", s.wall_time_s);
  }
}

Json summary_json(const Scenario& scenario, const Summary& s) {
  const CalibrationError& c = s.calibration;
  const Eigen::Vector3d error = c.solved_m - c.true_m;
  Json calibration = {
      {"id", c.id},
      {"sightings", c.sightings},
      {"station",
       {{"solved_m", xyz_json(c.solved_m)},
        {"true_m", xyz_json(c.true_m)},
        {"error_m", xyz_json(error)},
        {"sigma_m", xyz_json(c.sigma_m)},
        {"error_sigmas", xyz_json(error.cwiseQuotient(c.sigma_m.cwiseMax(1e-12)))},
        {"horizontal_error_m", error.head<2>().norm()}}},
      {"heading",
       {{"solved_deg", c.solved_heading_deg},
        {"true_deg", c.true_heading_deg},
        {"error_deg", c.heading_error_deg},
        {"sigma_deg", c.heading_sigma_deg},
        {"error_sigmas", ratio(c.heading_error_deg, c.heading_sigma_deg)}}},
      {"relative_distance_error", c.relative_distance_error},
      {"relative_distance_point", c.relative_distance_point},
      {"predicted",
       {{"heading_sigma_deg", c.predicted_heading_sigma_deg},
        {"relative_distance_sigma", c.predicted_relative_distance_sigma}}},
      {"meets_requirement", std::abs(c.heading_error_deg) <= 0.1 && c.relative_distance_error <= 0.008}};
  Json targets = Json::array();
  for (const TargetError& e : s.targets)
    targets.push_back({{"target", e.id},
                       {"description", e.description},
                       {"poses", e.poses},
                       {"tracks", e.tracks},
                       {"judged", e.judged},
                       {"range_m", {e.range_min_m, e.range_max_m}},
                       {"rms_m", e.rms_m},
                       {"max_m", e.max_m},
                       {"rms_fraction_of_range", e.rms_fraction_of_range},
                       {"max_fraction_of_range", e.max_fraction_of_range},
                       {"expected_noise_rms_m", e.expected_noise_rms_m},
                       {"calibration_sigma_rms_m", e.calibration_sigma_rms_m},
                       {"mean_nees", e.mean_nees},
                       {"sigma_coverage", e.sigma_coverage}});
  const Traffic& t = s.traffic;
  Json traffic = {
      {"poses_sent", t.poses_sent},
      {"send_failures", t.send_failures},
      {"tracks_received", t.tracks_received},
      {"not_json", t.not_json},
      {"last_seq", t.last_seq},
      {"lost_by_seq", t.lost_by_seq},
      {"duplicate_seqs", t.duplicate_seqs},
      {"poses_without_track", t.poses_without_track},
      {"tracks_unmatched", t.tracks_unmatched},
      {"t_ns_mismatches", t.t_ns_mismatches},
      {"statuses", t.statuses},
      {"latency_ms", {{"p50", t.latency_p50_ms}, {"p99", t.latency_p99_ms}, {"max", t.latency_max_ms}}},
      {"angle_rms_arcsec",
       {{"azimuth", t.azimuth_rms_arcsec},
        {"elevation", t.elevation_rms_arcsec},
        {"tracks", t.angles_judged}}}};
  const VisionModel& v = scenario.vision;
  Json scenario_json = {{"flight_s", scenario.flight_s},
                        {"encoder_noise_arcsec", scenario.encoder_noise_arcsec},
                        {"operator_pointing_sigma_arcsec", scenario.operator_pointing_sigma_arcsec},
                        {"vision",
                         {{"lateral_sigma_rad", v.lateral_sigma_rad},
                          {"depth_sigma_fraction", v.depth_sigma_fraction},
                          {"latency_ms", {v.min_latency.count(), v.max_latency.count()}}}}};
  return {{"passed", s.failures.empty()},
          {"failures", s.failures},
          {"wall_time_s", s.wall_time_s},
          {"calibration", calibration},
          {"targets", targets},
          {"traffic", traffic},
          {"daemon", {{"exit_status", s.daemon_exit_status}, {"counters", s.daemon_counters}}},
          {"temp_dir_removed", s.temp_dir_removed},
          {"scenario", scenario_json}};
}

}  // namespace fieldtrack::demo
