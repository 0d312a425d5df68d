// Text for a person from the daemon's results (see human_output.hpp). Field names and units are
// those of docs/protocol.md §9 and interfaces.md §1; angles in degrees, residuals in arcseconds.
#include "human_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

namespace fieldtrack::cli {

namespace {

const Json& at(const Json& object, std::string_view key) {
  static const Json kNull;
  if (!object.is_object()) return kNull;
  const auto it = object.find(key);
  return it == object.end() ? kNull : *it;
}

std::optional<double> number(const Json& value) {
  if (value.is_number()) return value.get<double>();
  return std::nullopt;
}

// "%.3f" of a number, "?" for anything else.
std::string fixed(const Json& value, int decimals) {
  const auto v = number(value);
  return v ? fmt::format("{:.{}f}", *v, decimals) : "?";
}

std::string text(const Json& value, const char* fallback = "?") {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number() || value.is_boolean()) return value.dump();
  return fallback;
}

// A UTC time stamp of the daemon (`2026-12-13T11:45:02.123456789Z`, nanoseconds as stored) to the
// millisecond: `2026-12-13T11:45:02.123Z`. Cut, not rounded, so the second never changes. Text of
// another shape is shown as it is.
std::string timestamp(const Json& value, const char* fallback = "?") {
  if (!value.is_string()) return fallback;
  std::string stamp = value.get<std::string>();
  const auto dot = stamp.rfind('.');
  if (dot == std::string::npos || stamp.back() != 'Z') return stamp;
  const std::size_t digits = stamp.size() - 1 - (dot + 1);
  const bool all_digits = std::all_of(stamp.begin() + static_cast<std::ptrdiff_t>(dot) + 1, stamp.end() - 1,
                                      [](char c) { return c >= '0' && c <= '9'; });
  if (!all_digits || digits <= 3) return stamp;
  return stamp.substr(0, dot + 4) + "Z";
}

long long count(const Json& value) {
  return value.is_number() ? static_cast<long long>(value.get<double>()) : 0;
}

bool flag(const Json& value) {
  return value.is_boolean() && value.get<bool>();
}

std::string duration(const Json& seconds) {
  const auto s = number(seconds);
  if (!s) return "?";
  const auto total = static_cast<long long>(std::floor(*s));
  if (total < 60) return fmt::format("{:.1f} s", *s);
  if (total < 3600) return fmt::format("{} min {} s", total / 60, total % 60);
  if (total < 86400) return fmt::format("{} h {} min", total / 3600, (total % 3600) / 60);
  return fmt::format("{} d {} h", total / 86400, (total % 86400) / 3600);
}

// "name 3, other 1" for the non-zero numeric members of an object.
std::string nonzero_counts(const Json& object) {
  std::string out;
  if (!object.is_object()) return out;
  for (const auto& [name, value] : object.items()) {
    if (count(value) == 0) continue;
    if (!out.empty()) out += ", ";
    out += name + " " + std::to_string(count(value));
  }
  return out;
}

long long sum_counts(const Json& object) {
  long long total = 0;
  if (!object.is_object()) return total;
  for (const auto& item : object.items()) total += count(item.value());
  return total;
}

std::string station_line(const Json& station) {
  return "x " + fixed(at(station, "x"), 3) + "  y " + fixed(at(station, "y"), 3) + "  z " +
         fixed(at(station, "z"), 3) + " m";
}

std::string sigma_line(const Json& sigma) {
  return "1σ x " + fixed(at(sigma, "x"), 3) + "  y " + fixed(at(sigma, "y"), 3) + "  z " +
         fixed(at(sigma, "z"), 3) + " m, heading " + fixed(at(sigma, "heading_deg"), 4) + "°";
}

// "azimuth -98.0335°, elevation -3.3847°" of §9.1's device.angles_deg, or why there is none.
std::string pointing(const Json& device) {
  const auto& angles = at(device, "angles_deg");
  if (!angles.is_object()) return "no sample yet";
  return "azimuth " + fixed(at(angles, "azimuth"), 4) + "°, elevation " + fixed(at(angles, "elevation"), 4) +
         "°";
}

// "±0.004 ms, drift -12.3 ppm" of device.clock; polled protocols have no device clock.
std::string clock_figures(const Json& clock) {
  const auto& uncertainty = at(clock, "uncertainty_ms");
  return (uncertainty.is_number() ? "±" + fixed(uncertainty, 3) + " ms"
                                  : std::string("uncertainty unknown")) +
         ", drift " + fixed(at(clock, "drift_ppm"), 1) + " ppm";
}

void status_pointing(std::ostringstream& out, const Json& device) {
  out << "pointing      " << pointing(device);
  if (at(device, "angles_deg").is_object() && !flag(at(device, "connected")))
    out << " (the newest sample; device " << text(at(device, "state")) << ")";
  out << '\n';
}

void status_clock(std::ostringstream& out, const Json& clock) {
  out << "clock         " << clock_figures(clock) << "; " << count(at(clock, "delayed_samples"))
      << " delayed samples, " << count(at(clock, "tracker_resets")) << " device clock resets, "
      << count(at(clock, "realtime_steps")) << " wall-clock steps";
  const std::string step = timestamp(at(clock, "last_realtime_step"), "");
  if (!step.empty()) out << " (last " << step << ")";
  out << '\n';
}

void status_device(std::ostringstream& out, const Json& device) {
  out << "device        " << text(at(device, "path")) << " (" << text(at(device, "protocol"))
      << "): " << text(at(device, "state"));
  if (flag(at(device, "connected"))) {
    out << ", " << fixed(at(device, "sample_rate_hz"), 1) << " Hz";
    const auto& age = at(device, "last_sample_age_ms");
    out << (age.is_number() ? ", last sample " + fixed(age, 1) + " ms ago" : ", no sample yet");
  }
  out << '\n';
  const auto& c = at(device, "counters");
  out << "              " << count(at(c, "frames_ok")) << " frames; errors: checksum "
      << count(at(c, "checksum_errors")) << ", framing " << count(at(c, "framing_errors")) << ", lost "
      << count(at(c, "frames_lost")) << ", timeouts " << count(at(c, "timeouts")) << ", reconnects "
      << count(at(c, "reconnects")) << '\n';
  const std::string error = text(at(device, "last_error"), "");
  if (!error.empty()) out << "              last error: " << error << '\n';
  status_clock(out, at(device, "clock"));
}

void status_calibration(std::ostringstream& out, const Json& status) {
  const auto& cal = at(status, "calibration");
  if (!cal.is_object()) {
    const std::string why = text(at(status, "calibration_problem"), "");
    out << "calibration   none" << (why.empty() ? "" : ": " + why) << '\n';
    return;
  }
  out << "calibration   " << text(at(cal, "id")) << ", committed " << timestamp(at(cal, "created")) << " ("
      << duration(at(cal, "age_s")) << " ago)\n"
      << "              station " << station_line(at(cal, "station")) << ", heading "
      << fixed(at(cal, "heading_deg"), 4) << "°\n"
      << "              " << sigma_line(at(cal, "sigma")) << ", rms " << fixed(at(cal, "rms_arcsec"), 1)
      << "″\n";
}

void status_session(std::ostringstream& out, const Json& session) {
  out << "session       " << text(at(session, "state"));
  if (at(session, "sightings").is_number()) out << ", " << count(at(session, "sightings")) << " sightings";
  const auto& sight = at(session, "sight");
  if (sight.is_object()) {
    out << "; " << text(at(sight, "kind"), "sight") << " of " << text(at(sight, "point")) << " "
        << text(at(sight, "phase"), "running");
  }
  out << '\n';
}

void status_flows(std::ostringstream& out, const Json& status) {
  const auto& pose = at(status, "pose");
  const long long dropped = sum_counts(at(pose, "dropped"));
  out << "pose in       " << text(at(pose, "address")) << ":" << text(at(pose, "port")) << "  "
      << fixed(at(pose, "rate_hz"), 1) << " Hz, " << count(at(pose, "accepted")) << " of "
      << count(at(pose, "datagrams")) << " accepted, " << dropped << " dropped";
  if (dropped > 0) out << " (" << nonzero_counts(at(pose, "dropped")) << ")";
  out << '\n';
  const std::string last_drop = text(at(pose, "last_drop"), "");
  if (!last_drop.empty()) out << "              last drop: " << last_drop << '\n';
  const auto& tracks = at(status, "tracks");
  const std::string by_status = nonzero_counts(at(tracks, "by_status"));
  out << "tracks out    " << fixed(at(tracks, "rate_hz"), 1) << " Hz, " << count(at(tracks, "published"))
      << " published" << (by_status.empty() ? "" : " (" + by_status + ")") << ", "
      << count(at(tracks, "send_errors")) << " send errors, " << count(at(tracks, "would_block"))
      << " would block\n";
}

void status_subscribers(std::ostringstream& out, const Json& destinations) {
  std::vector<std::string> subscribers;
  long long fixed_destinations = 0;
  if (destinations.is_array()) {
    for (const auto& d : destinations) {
      if (!flag(at(d, "subscriber"))) {
        ++fixed_destinations;
        continue;
      }
      subscribers.push_back(text(at(d, "peer")) + " (lease " + fixed(at(d, "lease_left_s"), 0) + " s)");
    }
  }
  out << "subscribers   " << subscribers.size();
  for (std::size_t i = 0; i < subscribers.size(); ++i) out << (i == 0 ? ": " : ", ") << subscribers[i];
  out << "; " << fixed_destinations << " configured destination" << (fixed_destinations == 1 ? "" : "s")
      << '\n';
}

}  // namespace

std::string format_status(const Json& status) {
  std::ostringstream out;
  out << "fieldtrackd   " << text(at(status, "version")) << ", pid " << text(at(status, "pid")) << ", up "
      << duration(at(status, "uptime_s")) << '\n';
  status_pointing(out, at(status, "device"));
  status_device(out, at(status, "device"));
  status_calibration(out, status);
  status_session(out, at(status, "session"));
  status_flows(out, status);
  status_subscribers(out, at(status, "destinations"));
  const auto& control = at(status, "control");
  const long long clients = count(at(control, "clients"));
  out << "control       " << clients << (clients == 1 ? " client, " : " clients, ")
      << count(at(control, "requests")) << " requests, " << sum_counts(at(control, "errors"))
      << " error replies, " << count(at(control, "dropped_slow")) << " slow clients dropped\n";
  const auto& store = at(status, "store");
  out << "store         " << text(at(store, "directory")) << ": " << count(at(store, "commits"))
      << " commits, " << count(at(store, "rejected_files")) << " rejected files, "
      << count(at(store, "io_errors")) << " I/O errors\n";
  const std::string problem = text(at(store, "last_problem"), "");
  if (!problem.empty()) out << "              last problem: " << problem << '\n';
  return out.str();
}

std::string format_status_line(const Json& status) {
  const auto& device = at(status, "device");
  std::string line = pointing(device) + "; device " + text(at(device, "state"));
  if (flag(at(device, "connected"))) {
    const auto& age = at(device, "last_sample_age_ms");
    line += ", " + fixed(at(device, "sample_rate_hz"), 1) + " Hz, " +
            (age.is_number() ? "last sample " + fixed(age, 1) + " ms ago" : std::string("no sample yet"));
  }
  return line + "; clock " + clock_figures(at(device, "clock"));
}

std::string format_accuracy(const Json& advice) {
  std::ostringstream out;
  if (flag(at(advice, "predicted"))) {
    const auto& heading = at(advice, "heading_sigma_deg");
    const auto& distance = at(advice, "relative_distance_sigma");
    const auto heading_req = number(at(advice, "heading_requirement_deg")).value_or(kHeadingRequirementDeg);
    const auto distance_req =
        number(at(advice, "relative_distance_requirement")).value_or(kRelativeDistanceRequirement);
    const auto pct = [](const Json& v) {
      return v.is_number() ? fmt::format("{:.2f}%", v.get<double>() * 100) : "?";
    };
    out << "accuracy      heading 1σ " << fixed(heading, 3) << "° (need ≤ "
        << fmt::format("{:.3f}", heading_req)
        << "°): " << (flag(at(advice, "meets_heading")) ? "met" : "not yet") << '\n'
        << "              distance 1σ " << pct(distance) << " (need ≤ "
        << fmt::format("{:.2f}%", distance_req * 100)
        << "): " << (flag(at(advice, "meets_distance")) ? "met" : "not yet") << '\n';
  } else {
    const std::string why = text(at(advice, "provisional_error"), "");
    out << "accuracy      not predicted yet: "
        << (why.empty() ? "two distinct points must be sighted first" : why) << '\n';
  }
  return out.str();
}

std::string format_advice(const Json& advice) {
  std::ostringstream out;
  out << format_accuracy(advice) << "advice        " << text(at(advice, "summary"), "(none)") << '\n';
  const auto& warnings = at(advice, "warnings");
  if (warnings.is_array()) {
    for (const auto& w : warnings) out << "warning       " << text(w) << '\n';
  }
  return out.str();
}

std::string format_averaged(const std::string& point, const Json& averaged) {
  return point + ": azimuth " + fixed(at(averaged, "azimuth_deg"), 4) + "°, elevation " +
         fixed(at(averaged, "elevation_deg"), 4) + "° (spread " +
         fixed(at(averaged, "azimuth_spread_arcsec"), 1) + "″ / " +
         fixed(at(averaged, "elevation_spread_arcsec"), 1) + "″, " +
         std::to_string(count(at(averaged, "samples"))) + " samples over " +
         fixed(at(averaged, "span_s"), 2) + " s, " + std::to_string(count(at(averaged, "restarts"))) +
         " restarts)\n";
}

std::string format_solution(const Json& solution) {
  std::ostringstream out;
  const auto& station = at(solution, "station");
  const auto& sigma = at(solution, "sigma");
  out << "                     value           1σ\n";
  for (const char* axis : {"x", "y", "z"}) {
    out << fmt::format("station {}     {:>12} m  {:>9} m\n", axis, fixed(at(station, axis), 3).c_str(),
                       fixed(at(sigma, axis), 3).c_str());
  }
  const auto heading_sigma = number(at(sigma, "heading_deg"));
  out << fmt::format("heading       {:>12}°  {:>9}°   requirement ≤ {:.3f}°: {}\n",
                     fixed(at(solution, "heading_deg"), 4).c_str(),
                     fixed(at(sigma, "heading_deg"), 4).c_str(), kHeadingRequirementDeg,
                     !heading_sigma ? "?" : (*heading_sigma <= kHeadingRequirementDeg ? "met" : "NOT met"));
  for (const char* extra : {"tilt_x_deg", "tilt_y_deg", "elevation_index_deg"}) {
    if (!at(solution, extra).is_number()) continue;
    out << fmt::format("{:<13} {:>12}°  {:>9}°\n", extra, fixed(at(solution, extra), 4).c_str(),
                       fixed(at(sigma, extra), 4).c_str());
  }
  const auto& residuals = at(solution, "residuals");
  out << "method        " << text(at(solution, "method")) << ", rms " << fixed(at(solution, "rms_arcsec"), 1)
      << "″ over " << (residuals.is_array() ? residuals.size() : 0) << " sightings\n";
  if (at(solution, "model_choice").is_string())
    out << "model         " << text(at(solution, "model_choice")) << '\n';
  if (at(solution, "global_test").is_string() && text(at(solution, "global_test")) != "none") {
    const bool pass = text(at(solution, "global_test")) == "pass";
    out << fmt::format("global test   {}: variance factor {} (χ² {} {} {}, {} degrees of freedom)\n",
                       pass ? "pass" : "FAIL", fixed(at(solution, "variance_factor"), 2),
                       fixed(at(solution, "chi2"), 1), pass ? "≤" : ">", fixed(at(solution, "chi2_limit"), 1),
                       at(solution, "redundancy").dump());
  }
  if (text(at(solution, "status"), "ok") == "model_misfit")
    out << "MODEL MISFIT  the data do not support this solution (see the first warning); calib commit "
           "refuses it without --force\n";
  out << "\n  #  point           azimuth″  elevation″  normalized\n";
  if (residuals.is_array()) {
    int index = 1;
    for (const auto& r : residuals) {
      out << fmt::format("{:3}  {:<14} {:>9}  {:>10}  {:>10}{}\n", index++, text(at(r, "point")).c_str(),
                         fixed(at(r, "azimuth_arcsec"), 1).c_str(),
                         fixed(at(r, "elevation_arcsec"), 1).c_str(), fixed(at(r, "normalized"), 2).c_str(),
                         flag(at(r, "outlier")) ? "  OUTLIER" : "");
    }
  }
  const auto& warnings = at(solution, "warnings");
  if (warnings.is_array() && !warnings.empty()) {
    out << "\nwarnings\n";
    for (const auto& w : warnings) out << "  - " << text(w) << '\n';
  }
  return out.str();
}

std::string format_check(const Json& check) {
  std::ostringstream out;
  const std::string point = text(at(check, "point"));
  out << format_averaged(point, at(check, "averaged"));
  out << "predicted     azimuth " << fixed(at(check, "predicted_azimuth_deg"), 4) << "°, elevation "
      << fixed(at(check, "predicted_elevation_deg"), 4) << "° (calibration " << text(at(check, "calibration"))
      << ")\n"
      << "residual      azimuth " << fixed(at(check, "azimuth_residual_arcsec"), 1) << "″ ± "
      << fixed(at(check, "azimuth_sigma_arcsec"), 1) << "″, elevation "
      << fixed(at(check, "elevation_residual_arcsec"), 1) << "″ ± "
      << fixed(at(check, "elevation_sigma_arcsec"), 1) << "″ (1σ)\n"
      << "result        " << fixed(at(check, "normalized"), 2)
      << "σ: " << (flag(at(check, "within_3_sigma")) ? "within 3σ, the calibration holds" : "OUTSIDE 3σ")
      << '\n';
  return out.str();
}

std::string format_committed(const Json& committed) {
  std::ostringstream out;
  out << "live now      " << text(at(committed, "id")) << " (created " << timestamp(at(committed, "created"))
      << ")";
  const std::string of = text(at(committed, "rollback_of"), "");
  if (!of.empty()) out << ", a copy of " << of;
  out << "\nstation       " << station_line(at(committed, "station")) << ", heading "
      << fixed(at(committed, "heading_deg"), 4) << "°\n"
      << "              " << sigma_line(at(committed, "sigma")) << '\n'
      << "file          " << text(at(committed, "file")) << '\n';
  return out.str();
}

std::string format_show(const Json& show) {
  std::ostringstream out;
  const auto& live = at(show, "live");
  if (live.is_object()) {
    const auto& solution = at(live, "solution");
    out << "live          " << text(at(live, "id")) << ", created " << timestamp(at(live, "created")) << " ("
        << duration(at(live, "age_s")) << " ago)";
    const std::string note = text(at(live, "note"), "");
    if (!note.empty()) out << ", note: " << note;
    out << "\n\n" << format_solution(solution);
  } else {
    out << "live          none (uncalibrated)\n";
  }
  const auto& session = at(show, "session");
  if (session.is_object()) {
    const auto& sightings = at(session, "sightings");
    out << "\nsession       " << text(at(session, "state")) << ", "
        << (sightings.is_array() ? sightings.size() : 0) << " sightings\n"
        << format_advice(at(session, "advice"));
  }
  const auto& history = at(show, "history");
  out << "\nhistory (newest first)\n";
  if (!history.is_array() || history.empty()) out << "  (empty)\n";
  if (history.is_array()) {
    for (const auto& h : history) {
      out << fmt::format("  {} {:>6}  {:<32} {}", flag(at(h, "live")) ? "*" : " ", text(at(h, "seq")).c_str(),
                         text(at(h, "id")).c_str(), timestamp(at(h, "created")).c_str());
      if (at(h, "valid").is_boolean() && !flag(at(h, "valid"))) {
        out << "  INVALID: " << text(at(h, "reason"), "");
      } else {
        out << "  heading " << fixed(at(h, "heading_deg"), 4) << "°, rms " << fixed(at(h, "rms_arcsec"), 1)
            << "″";
      }
      const std::string of = text(at(h, "rollback_of"), "");
      if (!of.empty()) out << ", rollback of " << of;
      out << '\n';
    }
  }
  return out.str();
}

void SightProgressDisplay::update(const Json& event) {
  const std::string phase = text(at(event, "phase"), "");
  const long long restarts = count(at(event, "restarts"));
  last_ = event;
  if (!terminal_) {
    if (restarts > restarts_) out_ << "  the turntable moved: settling again\n";
    if (phase != phase_ && phase == "settling") {
      out_ << "  settling: waiting for " << fixed(at(event, "stationary_required_s"), 1)
           << " s of stillness (timeout " << fixed(at(event, "timeout_s"), 0) << " s)\n";
    } else if (phase != phase_ && phase == "averaging") {
      out_ << "  averaging " << count(at(event, "samples_required")) << " samples\n";
    }
    out_.flush();
    phase_ = phase;
    restarts_ = restarts;
    return;
  }
  constexpr int kWidth = 24;
  double fraction = 0.0;
  std::string detail;
  if (phase == "averaging") {
    const double required = std::max(1.0, number(at(event, "samples_required")).value_or(1.0));
    fraction = number(at(event, "samples")).value_or(0.0) / required;
    detail = std::to_string(count(at(event, "samples"))) + " of " +
             std::to_string(count(at(event, "samples_required"))) + " samples";
  } else {
    const double required = std::max(1e-3, number(at(event, "stationary_required_s")).value_or(1.0));
    fraction = number(at(event, "stationary_s")).value_or(0.0) / required;
    detail = "still " + fixed(at(event, "stationary_s"), 1) + " of " +
             fixed(at(event, "stationary_required_s"), 1) + " s";
    if (at(event, "azimuth_motion_arcsec").is_number() || at(event, "elevation_motion_arcsec").is_number()) {
      detail += ", motion " + fixed(at(event, "azimuth_motion_arcsec"), 1) + "″/" +
                fixed(at(event, "elevation_motion_arcsec"), 1) + "″";
    }
  }
  const int filled = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * kWidth));
  out_ << "\r\033[K  " << fmt::format("{:<9}", phase.empty() ? "waiting" : phase.c_str()) << " ["
       << std::string(static_cast<std::size_t>(filled), '#')
       << std::string(static_cast<std::size_t>(kWidth - filled), '-') << "] " << detail << "  ("
       << fixed(at(event, "elapsed_s"), 1) << " of " << fixed(at(event, "timeout_s"), 0) << " s)";
  if (restarts > 0) out_ << ", " << restarts << " restarts";
  out_.flush();
  drawn_ = true;
  phase_ = phase;
  restarts_ = restarts;
}

void SightProgressDisplay::finish(bool completed) {
  if (!terminal_ || !drawn_) return;
  if (completed && last_.is_object()) {
    Json full = last_;
    full["phase"] = "averaging";
    full["samples"] = at(last_, "samples_required");
    update(full);
  }
  out_ << '\n';
  out_.flush();
  drawn_ = false;
}

}  // namespace fieldtrack::cli
