// Rows and counters of `fieldtrack watch` (see watch_view.hpp).
#include "watch_view.hpp"

#include <algorithm>
#include <cstdio>

namespace fieldtrack::cli {

namespace {

using std::chrono::duration;

constexpr auto kRateWindow = std::chrono::seconds(1);
constexpr std::size_t kMaxArrivals = 100000;  // a rate meter for up to 100 kHz per target
constexpr std::size_t kMinNameWidth = 6;
constexpr std::size_t kMaxNameWidth = 24;

bool is_continuation(char c) {
  return (static_cast<unsigned char>(c) & 0xC0) == 0x80;
}

std::size_t code_points(std::string_view text) {
  return static_cast<std::size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return !is_continuation(c); }));
}

double seconds_between(WatchClock::time_point from, WatchClock::time_point to) {
  return duration<double>(to - from).count();
}

}  // namespace

std::string printable(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7F) c = '?';
  }
  return out;
}

std::string fit_to_width(const std::string& line, std::size_t columns) {
  std::size_t seen = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (is_continuation(line[i])) continue;
    if (seen == columns) return line.substr(0, i);
    ++seen;
  }
  return line;
}

void TrackTable::on_version() {
  ++counters_.subscriptions;
  last_seq_ = 0;
}

void TrackTable::on_track(const daemon::TrackMessage& track, WatchClock::time_point now) {
  ++counters_.tracks;
  if (last_seq_ != 0 && track.seq <= last_seq_) {
    ++counters_.out_of_order;
    if (track.seq < last_seq_ && counters_.lost > 0) --counters_.lost;  // late, not lost
  } else {
    const std::uint64_t expected = last_seq_ + 1;
    if (track.seq > expected && last_seq_ != 0) counters_.lost += track.seq - expected;
    last_seq_ = track.seq;
  }
  calibration_ = printable(track.calibration);
  auto [it, inserted] = rows_.try_emplace(printable(track.target));
  Row& row = it->second;
  if (inserted) row.first_seen = now;
  row.last = track;
  row.last_seen = now;
  row.updated = true;
  row.recent.push_back(now);
  if (row.recent.size() > kMaxArrivals) row.recent.pop_front();
}

void TrackTable::on_malformed(const std::string& reason) {
  ++counters_.malformed;
  counters_.last_malformed = printable(reason);
}

std::size_t TrackTable::name_width() const {
  std::size_t width = kMinNameWidth;
  for (const auto& entry : rows_) width = std::max(width, std::min(code_points(entry.first), kMaxNameWidth));
  return width;
}

std::string TrackTable::column_header() const {
  char line[256];
  std::snprintf(line, sizeof line, "%-*s %-13s %10s %10s %9s %9s %8s %7s %8s %6s",
                static_cast<int>(name_width()), "target", "status", "x m", "y m", "z m", "az deg", "el deg",
                "enc ms", "rate Hz", "last s");
  return line;
}

std::string TrackTable::format_row(const std::string& name, Row& row, WatchClock::time_point now) const {
  while (!row.recent.empty() && now - row.recent.front() > kRateWindow) row.recent.pop_front();
  const double span_s = std::min(seconds_between(row.first_seen, now), 1.0);
  char rate[32] = "-";
  if (span_s >= 0.2)
    std::snprintf(rate, sizeof rate, "%.1f", static_cast<double>(row.recent.size()) / span_s);

  const std::size_t width = name_width();
  std::string shown = name;
  if (code_points(shown) > width) shown = fit_to_width(shown, width - 1) + "~";
  const std::size_t pad = width - code_points(shown);  // printf pads bytes, not characters
  shown.append(pad, ' ');

  const auto& t = row.last;
  char line[512];
  std::snprintf(line, sizeof line, "%s %-13s %10.2f %10.2f %9.2f %9.3f %8.3f %7.1f %8s %6.1f", shown.c_str(),
                std::string(daemon::track_status_name(t.status)).c_str(), t.position_m[0], t.position_m[1],
                t.position_m[2], t.azimuth_deg, t.elevation_deg, t.encoder_age_ms, rate,
                seconds_between(row.last_seen, now));
  return line;
}

std::vector<std::string> TrackTable::rows(WatchClock::time_point now, std::size_t max_rows) {
  std::vector<std::string> lines;
  std::size_t shown = 0;
  for (auto& [name, row] : rows_) {
    if (shown == max_rows) break;
    lines.push_back(format_row(name, row, now));
    row.updated = false;
    ++shown;
  }
  if (shown < rows_.size()) lines.push_back("... " + std::to_string(rows_.size() - shown) + " more targets");
  return lines;
}

std::vector<std::string> TrackTable::updated_rows(WatchClock::time_point now) {
  std::vector<std::string> lines;
  for (auto& [name, row] : rows_) {
    if (!row.updated) continue;
    lines.push_back(format_row(name, row, now));
    row.updated = false;
  }
  return lines;
}

}  // namespace fieldtrack::cli
