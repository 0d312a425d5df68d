// Canned daemon answers in the shapes of docs/protocol.md §9 (advice, sight progress and results,
// a §1 solution, commit), and helpers to run the CLI, shared by the CLI's control-socket tests.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fake_daemon.hpp"
#include "subprocess.hpp"

namespace fieldtrack::testing {

using nlohmann::json;

inline const std::string kCli = FIELDTRACK_BINARY_DIR "/bin/fieldtrack";

inline bool is_one_error_line(const std::string& err) {
  return err.rfind("fieldtrack: error: ", 0) == 0 && err.find('\n') == err.size() - 1;
}

inline json control_points() {
  return json::array({{{"id", "P1"}, {"x", 0.0}, {"y", 260.0}, {"z", 0.0}},
                      {{"id", "P2"}, {"x", 0.0}, {"y", 350.0}, {"z", 0.0}},
                      {{"id", "P3"}, {"x", 30.0}, {"y", 300.0}, {"z", 1.5}}});
}

/// ADVICE of §9.2. \p next empty: no point helps (null).
inline json advice(const std::string& next, bool predicted, bool meets, bool helps,
                   const std::string& summary, std::vector<std::string> warnings = {}) {
  json a = {{"sightings_per_point", json::array({{{"point", "P1"}, {"sightings", 1}},
                                                 {{"point", "P2"}, {"sightings", 0}},
                                                 {{"point", "P3"}, {"sightings", 0}}})},
            {"distinct_points", predicted ? 2 : 1},
            {"predicted", predicted},
            {"provisional_error", nullptr},
            {"heading_sigma_deg", predicted ? json(meets ? 0.042 : 0.387) : json()},
            {"relative_distance_sigma", predicted ? json(meets ? 0.0011 : 0.0123) : json()},
            {"heading_requirement_deg", 0.1},
            {"relative_distance_requirement", 0.008},
            {"meets_heading", meets},
            {"meets_distance", meets},
            {"meets_requirement", meets},
            {"another_point_helps", helps},
            {"next", next.empty() ? json()
                                  : json{{"point", next},
                                         {"heading_sigma_deg", nullptr},
                                         {"relative_distance_sigma", nullptr}}},
            {"summary", summary},
            {"warnings", warnings}};
  return a;
}

inline json progress(const std::string& phase, double stationary_s, int samples) {
  return {{"kind", "sighting"},
          {"point", "P1"},
          {"phase", phase},
          {"stationary_s", stationary_s},
          {"stationary_required_s", 1.0},
          {"samples", samples},
          {"samples_required", 200},
          {"azimuth_motion_arcsec", 3.1},
          {"elevation_motion_arcsec", 1.2},
          {"restarts", 0},
          {"elapsed_s", 0.6},
          {"timeout_s", 60.0}};
}

inline std::vector<json> sight_progress() {
  return {progress("settling", 0.0, 0), progress("settling", 0.5, 0), progress("settling", 1.0, 0),
          progress("averaging", 1.0, 100), progress("averaging", 1.0, 200)};
}

inline json averaged(double azimuth_deg, double elevation_deg) {
  return {{"azimuth_deg", azimuth_deg},
          {"elevation_deg", elevation_deg},
          {"azimuth_spread_arcsec", 19.8},
          {"elevation_spread_arcsec", 20.3},
          {"samples", 200},
          {"span_s", 0.2},
          {"restarts", 0},
          {"settled_at", "2026-12-13T11:40:01.2Z"}};
}

inline json sight_result(const std::string& point, int index, json next_advice) {
  return {{"point", point},
          {"sighting_index", index},
          {"averaged", averaged(-98.0335 + index, -3.3847)},
          {"advice", std::move(next_advice)}};
}

inline json solution() {
  return json::parse(R"({
    "station": {"x": -48.2, "y": 305.0, "z": 3.9}, "heading_deg": -35.0,
    "sigma": {"x": 0.0066, "y": 0.1124, "z": 0.0045, "heading_deg": 0.0715},
    "method": "least_squares", "rms_arcsec": 12.5,
    "residuals": [
      {"point": "P1", "azimuth_arcsec": 4.2, "elevation_arcsec": -1.5, "normalized": 0.21, "outlier": false},
      {"point": "P2", "azimuth_arcsec": -3.9, "elevation_arcsec": 2.5, "normalized": 0.2, "outlier": false},
      {"point": "P3", "azimuth_arcsec": 55.0, "elevation_arcsec": 0.5, "normalized": 3.1, "outlier": true}],
    "warnings": ["azimuth spread 86.1° is outside the recommended 40°–80°"]})");
}

inline json committed() {
  return {{"id", "cal-20261213T114502Z-3f2a"},
          {"created", "2026-12-13T11:45:02.1Z"},
          {"file", "/var/lib/fieldtrack/calibrations/0000000007-cal-20261213T114502Z-3f2a.json"},
          {"station", {{"x", -48.2}, {"y", 305.0}, {"z", 3.9}}},
          {"heading_deg", -35.0},
          {"sigma", {{"x", 0.0066}, {"y", 0.1124}, {"z", 0.0045}, {"heading_deg", 0.0715}}}};
}

/// A calibrate run over the fake: start, two sightings (P1, then P2 which meets the requirement
/// with no further point helping), solve, then commit or abort.
inline void script_guided_flow(FakeDaemon& fake) {
  fake.answer("calib.start",
              {{"points", 3}, {"advice", advice("P1", false, false, true, "sight a first point, e.g. P1")}});
  fake.script(
      "calib.sight",
      {Script{sight_progress(),
              sight_result("P1", 0,
                           advice("P2", false, false, true,
                                  "sight another point: two are needed; P2 is the farthest from P1 "
                                  "(90.0 m)")),
              {}},
       Script{sight_progress(),
              // Like fieldtrackd: the best candidate is named even when it no longer helps.
              sight_result("P2", 1,
                           advice("P3", true, true, false,
                                  "requirement met (heading 1σ 0.042° <= 0.100°, distance 1σ 0.11% <= "
                                  "0.80%): solve and commit",
                                  {"no redundancy: a wrong sighting cannot be detected"})),
              {}}});
  fake.answer("calib.solve", solution());
  fake.answer("calib.commit", committed());
  fake.answer("calib.abort", {{"ended_session", true}, {"cancelled_sight", false}});
}

inline ProcessResult run_cli(const FakeDaemon& fake, std::vector<std::string> args,
                             const std::string& input = "") {
  std::vector<std::string> argv = {kCli};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back("--socket");
  argv.push_back(fake.socket_path());
  return run_process(argv, input);
}

}  // namespace fieldtrack::testing
