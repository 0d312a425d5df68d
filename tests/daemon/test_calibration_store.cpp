// The calibration store: records read back bit for bit, the newest 20 are kept, rollback appends a
// copy, every kind of damaged file is skipped with a reason naming it, and a writer SIGKILLed at
// random moments never leaves a torn or unreadable newest record.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <boost/crc.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>

#include <gtest/gtest.h>

#include "fieldtrack/launch/temp_dir.hpp"
#include "fieldtrack/service/calibration_store.hpp"
#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::daemon {
namespace {

namespace fs = std::filesystem;
using transforms::kPi;

/// A fresh store directory per test.
class TempDir : public launch::TempDir {
 public:
  TempDir() : launch::TempDir("fieldtrack-store") {}
};

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

mode_t permissions(const fs::path& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 0777;
}

// Record k: every number derived from k, none of them short in decimal, note "k". Odd k use the tilt
// model (7 x 7 covariance), even k the level model (4 x 4).
CalibrationRecord make_record(int k) {
  const double x = k;
  CalibrationRecord r;
  r.created = UnixTime(std::chrono::nanoseconds(1'765'626'302'123'456'789LL + k));
  r.note = std::to_string(k);
  const calib::Model model = k % 2 != 0 ? calib::Model::tilt : calib::Model::level;
  r.problem.model = model;
  r.problem.sigma_rad = transforms::arcsec_to_rad(20.0 + x / 7.0);
  r.problem.control_points = {{"P1", {0.0, 260.0 + x / 3.0, 0.1}},
                              {"P2", {0.0, 350.0, -x / 9.0}},
                              {"P3", {40.0 + x / 11.0, 300.0, 0.0}}};
  r.problem.sightings = {{"P1", {-1.71 + x * 1e-9 / 3.0, -0.059}, transforms::arcsec_to_rad(18.3 + x / 13.0)},
                         {"P2", {-0.2088, -0.059 + x / 1e7}},
                         {"P3", {0.3, x / 1e5}}};
  calib::Solution& s = r.solution;
  s.model = model;
  s.method = k % 3 != 0 ? calib::Method::least_squares : calib::Method::closed_form;
  s.station.position_m = {-48.2 + x / 3.0, 305.0 + std::sqrt(x), 3.9 - x / 7.0};
  s.station.heading_rad = std::remainder(x * 0.7390851332151607, 2.0 * kPi);
  if (model == calib::Model::tilt) {
    s.station.tilt_x_rad = x * 1e-5 / 3.0;
    s.station.tilt_y_rad = -x * 1e-5 / 7.0;
    s.station.elevation_index_rad = x * 1e-4 / 11.0;
  }
  const int n = model == calib::Model::tilt ? calib::kTiltParams : calib::kLevelParams;
  s.covariance = Eigen::MatrixXd(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      s.covariance(i, j) = i == j ? 1e-4 * (1.0 + x / (i + 1)) : 1e-7 * x / (i + j + 1.0);
  }
  s.sigma = {std::sqrt(s.covariance(0, 0)), std::sqrt(s.covariance(1, 1)), std::sqrt(s.covariance(2, 2)),
             std::sqrt(s.covariance(3, 3))};
  s.rms_rad = x * 1e-6 / 3.0;
  s.residuals = {
      {"P1", x * 1e-7 / 3.0, -x * 1e-7 / 7.0, x / 13.0, k % 5 == 0, r.problem.sightings[0].sigma_rad},
      {"P2", 0.0, 1e-7, 0.5, false, r.problem.sigma_rad},
      {"P3", -1e-7, 0.0, 0.25, false, r.problem.sigma_rad}};
  s.warnings = {"warning " + std::to_string(k)};
  s.iterations = k % 50;
  return r;
}

void expect_bits(double expected, double actual, const std::string& what) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(expected), std::bit_cast<std::uint64_t>(actual))
      << what << ": expected " << std::hexfloat << expected << ", got " << actual;
}

void expect_same_station(const transforms::StationPose& e, const transforms::StationPose& a) {
  expect_bits(e.position_m.x(), a.position_m.x(), "station.x");
  expect_bits(e.position_m.y(), a.position_m.y(), "station.y");
  expect_bits(e.position_m.z(), a.position_m.z(), "station.z");
  expect_bits(e.heading_rad, a.heading_rad, "station.heading");
  expect_bits(e.tilt_x_rad, a.tilt_x_rad, "station.tilt_x");
  expect_bits(e.tilt_y_rad, a.tilt_y_rad, "station.tilt_y");
  expect_bits(e.elevation_index_rad, a.elevation_index_rad, "station.elevation_index");
}

// Everything but the id and the created time, which the store may assign.
void expect_same_content(const CalibrationRecord& e, const CalibrationRecord& a) {
  EXPECT_EQ(e.note, a.note);
  EXPECT_EQ(e.rollback_of, a.rollback_of);
  EXPECT_EQ(e.problem.model, a.problem.model);
  expect_bits(e.problem.sigma_rad, a.problem.sigma_rad, "problem.sigma");
  ASSERT_EQ(e.problem.control_points.size(), a.problem.control_points.size());
  for (std::size_t i = 0; i < e.problem.control_points.size(); ++i) {
    EXPECT_EQ(e.problem.control_points[i].id, a.problem.control_points[i].id);
    for (int c = 0; c < 3; ++c) {
      expect_bits(e.problem.control_points[i].position_m[c], a.problem.control_points[i].position_m[c],
                  "control_points[" + std::to_string(i) + "]");
    }
  }
  ASSERT_EQ(e.problem.sightings.size(), a.problem.sightings.size());
  for (std::size_t i = 0; i < e.problem.sightings.size(); ++i) {
    EXPECT_EQ(e.problem.sightings[i].point_id, a.problem.sightings[i].point_id);
    expect_bits(e.problem.sightings[i].encoder.azimuth_rad, a.problem.sightings[i].encoder.azimuth_rad, "az");
    expect_bits(e.problem.sightings[i].encoder.elevation_rad, a.problem.sightings[i].encoder.elevation_rad,
                "el");
    expect_bits(e.problem.sightings[i].sigma_rad, a.problem.sightings[i].sigma_rad, "sighting sigma");
  }
  const calib::Solution& es = e.solution;
  const calib::Solution& as = a.solution;
  EXPECT_EQ(es.model, as.model);
  EXPECT_EQ(es.method, as.method);
  expect_same_station(es.station, as.station);
  ASSERT_EQ(es.covariance.rows(), as.covariance.rows());
  ASSERT_EQ(es.covariance.cols(), as.covariance.cols());
  for (Eigen::Index i = 0; i < es.covariance.size(); ++i) {
    expect_bits(es.covariance.data()[i], as.covariance.data()[i], "covariance[" + std::to_string(i) + "]");
  }
  const std::tuple<double, double, const char*> scalars[] = {
      {es.sigma.x_m, as.sigma.x_m, "sigma.x"},
      {es.sigma.y_m, as.sigma.y_m, "sigma.y"},
      {es.sigma.z_m, as.sigma.z_m, "sigma.z"},
      {es.sigma.heading_rad, as.sigma.heading_rad, "sigma.heading"},
      {es.sigma.tilt_x_rad, as.sigma.tilt_x_rad, "sigma.tilt_x"},
      {es.sigma.tilt_y_rad, as.sigma.tilt_y_rad, "sigma.tilt_y"},
      {es.sigma.elevation_index_rad, as.sigma.elevation_index_rad, "sigma.elevation_index"},
      {es.rms_rad, as.rms_rad, "rms"}};
  for (const auto& [expected, actual, name] : scalars) expect_bits(expected, actual, name);
  ASSERT_EQ(es.residuals.size(), as.residuals.size());
  for (std::size_t i = 0; i < es.residuals.size(); ++i) {
    EXPECT_EQ(es.residuals[i].point_id, as.residuals[i].point_id);
    expect_bits(es.residuals[i].azimuth_rad, as.residuals[i].azimuth_rad, "residual.azimuth");
    expect_bits(es.residuals[i].elevation_rad, as.residuals[i].elevation_rad, "residual.elevation");
    expect_bits(es.residuals[i].normalized, as.residuals[i].normalized, "residual.normalized");
    EXPECT_EQ(es.residuals[i].outlier, as.residuals[i].outlier);
    expect_bits(es.residuals[i].sigma_rad, as.residuals[i].sigma_rad, "residual.sigma");
  }
  EXPECT_EQ(es.warnings, as.warnings);
  EXPECT_EQ(es.iterations, as.iterations);
}

void expect_same_record(const CalibrationRecord& e, const CalibrationRecord& a) {
  EXPECT_EQ(e.id, a.id);
  EXPECT_EQ(e.created, a.created);
  expect_same_content(e, a);
}

TEST(CalibrationStore, RoundTripIsBitExactAcrossReopen) {
  TempDir tmp;
  const fs::path state = tmp.path() / "state";
  CalibrationRecord record = make_record(7);
  auto& station = record.solution.station;
  station.position_m = {0.1, 1.0 / 3.0, -0.0};  // shortest decimal, repeating decimal, signed zero
  station.heading_rad = std::nextafter(kPi, 0.0);
  station.tilt_x_rad = std::numeric_limits<double>::denorm_min();
  station.tilt_y_rad = -std::numeric_limits<double>::min();
  record.solution.covariance(0, 0) = std::numeric_limits<double>::max();
  // A covariance still (symmetric, correlations within ±1), with digits that must survive.
  record.solution.covariance(1, 1) = record.solution.covariance(2, 2) = 2e8;
  record.solution.covariance(1, 2) = record.solution.covariance(2, 1) = 123456789.12345678;
  record.note = "after the storm \"re-survey\"\n\tP3 moved 2 cm — 3σ check ok";

  StoredCalibration committed = [&] {
    CalibrationStore store(state);
    auto result = store.commit(record);
    EXPECT_TRUE(result) << result.error().reason;
    return result.value();
  }();
  EXPECT_EQ(committed.seq, 1u);
  const std::string id_prefix = "cal-20251213T114502Z-";  // then 4 hex digits
  EXPECT_EQ(committed.record.id.rfind(id_prefix, 0), 0u) << committed.record.id;
  EXPECT_EQ(committed.record.id.size(), id_prefix.size() + 4) << committed.record.id;
  EXPECT_EQ(committed.record.id.find_first_not_of("0123456789abcdef", id_prefix.size()), std::string::npos)
      << committed.record.id;
  EXPECT_EQ(committed.file, state / "calibrations" / ("00000001-" + committed.record.id + ".json"));
  EXPECT_EQ(permissions(state), 0750u);
  EXPECT_EQ(permissions(state / "calibrations"), 0750u);
  EXPECT_EQ(permissions(committed.file), 0640u);

  CalibrationStore reopened(state);
  const LatestCalibration latest = reopened.latest();
  ASSERT_TRUE(latest.calibration);
  EXPECT_TRUE(latest.rejected.empty());
  EXPECT_EQ(latest.calibration->seq, 1u);
  expect_same_record(committed.record, latest.calibration->record);
  expect_same_content(record, latest.calibration->record);
  EXPECT_EQ(format_utc(latest.calibration->record.created), "2025-12-13T11:45:02.123456796Z");
}

TEST(CalibrationStore, FileIsTheDocumentedFormat) {
  TempDir tmp;
  CalibrationStore store(tmp.path());
  const auto committed = store.commit(make_record(2));
  ASSERT_TRUE(committed) << committed.error().reason;
  const auto doc = nlohmann::json::parse(read_text(committed.value().file));
  EXPECT_EQ(doc.at("format"), "fieldtrack-calibration");
  EXPECT_EQ(doc.at("version"), 1);
  boost::crc_32_type crc;  // the checksum of the compact, key-sorted dump of "record"
  const std::string canonical = doc.at("record").dump();
  crc.process_bytes(canonical.data(), canonical.size());
  char expected[9];
  std::snprintf(expected, sizeof expected, "%08x", static_cast<unsigned>(crc.checksum()));
  EXPECT_EQ(doc.at("crc32"), expected);
  const auto& record = doc.at("record");
  EXPECT_EQ(record.at("id"), committed.value().record.id);
  EXPECT_EQ(record.at("created_ns"), 1'765'626'302'123'456'791LL);
  EXPECT_EQ(record.at("created_utc"), "2025-12-13T11:45:02.123456791Z");
  EXPECT_EQ(record.at("note"), "2");
  EXPECT_EQ(record.at("solution").at("model"), "level");
  EXPECT_EQ(record.at("solution").at("covariance").size(), 4u);
  EXPECT_EQ(record.at("solution").at("station").at("heading_rad"),
            make_record(2).solution.station.heading_rad);
}

TEST(CalibrationStore, CommitRefusesWhatWouldNotReadBack) {
  TempDir tmp;
  CalibrationStore store(tmp.path());
  CalibrationRecord nan = make_record(1);
  nan.solution.station.position_m.x() = std::numeric_limits<double>::quiet_NaN();
  CalibrationRecord not_utf8 = make_record(1);
  not_utf8.note = "\xff\xfe";
  CalibrationRecord bad_id = make_record(1);
  bad_id.id = "../escape";
  const std::pair<CalibrationRecord, const char*> cases[] = {
      {nan, "refusing to commit \"cal-"},
      {not_utf8, "invalid UTF-8"},
      {bad_id, "\"../escape\" is not a valid calibration id"},
  };
  for (const auto& [record, reason] : cases) {
    const auto result = store.commit(record);
    ASSERT_FALSE(result) << reason;
    EXPECT_NE(result.error().reason.find(reason), std::string::npos) << result.error().reason;
  }
  const auto nan_result = store.commit(nan);
  EXPECT_NE(nan_result.error().reason.find("record.solution.station.x_m: expected a number, got null"),
            std::string::npos)
      << nan_result.error().reason;
  EXPECT_TRUE(fs::is_empty(store.directory()));

  CalibrationRecord named = make_record(1);
  named.id = "cal-survey-2026";
  ASSERT_TRUE(store.commit(named));
  const auto duplicate = store.commit(named);
  ASSERT_FALSE(duplicate);
  EXPECT_EQ(duplicate.error().reason, "calibration store: id \"cal-survey-2026\" is already in the store");
}

TEST(CalibrationStore, KeepsTheTwentyNewestInHistoryOrder) {
  TempDir tmp;
  CalibrationStore store(tmp.path());
  for (int k = 1; k <= 25; ++k) ASSERT_TRUE(store.commit(make_record(k))) << k;
  const auto history = store.history();
  ASSERT_EQ(history.size(), CalibrationStore::kKeep);
  for (std::size_t i = 0; i < history.size(); ++i) {
    const int k = 25 - static_cast<int>(i);
    EXPECT_TRUE(history[i].valid) << history[i].reason;
    EXPECT_EQ(history[i].seq, static_cast<std::uint64_t>(k));
    EXPECT_EQ(history[i].note, std::to_string(k));
    expect_bits(make_record(k).solution.station.heading_rad, history[i].station.heading_rad, "heading");
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(store.directory()), fs::directory_iterator()), 20);
  EXPECT_EQ(store.counters().pruned, 5u);
  EXPECT_EQ(store.counters().commits, 25u);
  EXPECT_EQ(store.latest().calibration->record.note, "25");
}

TEST(CalibrationStore, PruningNeverDropsTheLastValidRecords) {
  TempDir tmp;
  CalibrationStore store(tmp.path());
  for (int k = 1; k <= 20; ++k) ASSERT_TRUE(store.commit(make_record(k)));
  write_text(store.history().front().file, "{");  // record 20 damaged
  ASSERT_TRUE(store.commit(make_record(21)));     // 20 valid: nothing to prune
  ASSERT_EQ(store.history().size(), 21u);
  ASSERT_TRUE(store.commit(make_record(22)));  // 21 valid: record 1 goes, the damaged 20 stays
  const auto history = store.history();
  ASSERT_EQ(history.size(), 21u);
  EXPECT_EQ(history.back().note, "2");
  EXPECT_FALSE(history[2].valid);
  EXPECT_EQ(history[2].seq, 20u);
  EXPECT_EQ(store.counters().pruned, 1u);
}

TEST(CalibrationStore, RollbackCommitsACopyAsTheNewest) {
  TempDir tmp;
  CalibrationStore store(tmp.path());
  EXPECT_EQ(store.rollback().error().reason,
            "calibration store: no earlier valid calibration to roll back to");
  std::vector<std::string> ids;
  for (int k = 1; k <= 3; ++k) ids.push_back(store.commit(make_record(k)).value().record.id);

  const auto back = store.rollback();  // live is 3: back to 2
  ASSERT_TRUE(back) << back.error().reason;
  EXPECT_EQ(back.value().seq, 4u);
  EXPECT_EQ(back.value().record.rollback_of, ids[1]);
  EXPECT_NE(back.value().record.id, ids[1]);
  CalibrationRecord expected = make_record(2);
  expected.rollback_of = ids[1];
  expect_same_content(expected, store.latest().calibration->record);

  const auto to_first = store.rollback_to(ids[0], "back to the survey of 1");
  ASSERT_TRUE(to_first) << to_first.error().reason;
  EXPECT_EQ(to_first.value().record.note, "back to the survey of 1");
  EXPECT_EQ(to_first.value().record.rollback_of, ids[0]);
  expect_same_station(make_record(1).solution.station, store.latest().calibration->record.solution.station);

  const auto history = store.history();
  ASSERT_EQ(history.size(), 5u);
  const std::vector<std::string> notes = {history[0].note, history[1].note, history[2].note, history[3].note,
                                          history[4].note};
  EXPECT_EQ(notes, (std::vector<std::string>{"back to the survey of 1", "2", "3", "2", "1"}));
  EXPECT_EQ(history[0].rollback_of, ids[0]);
  EXPECT_EQ(history[1].rollback_of, ids[1]);
  EXPECT_EQ(history[2].rollback_of, "");

  const std::string live = to_first.value().record.id;
  EXPECT_EQ(store.rollback_to(live).error().reason,
            "calibration store: \"" + live + "\" is the live calibration already");
  EXPECT_NE(store.rollback_to("cal-nope").error().reason.find("no valid calibration \"cal-nope\""),
            std::string::npos);
}

void recompute_checksum(nlohmann::json& doc) {
  const std::string canonical = doc.at("record").dump();
  boost::crc_32_type crc;
  crc.process_bytes(canonical.data(), canonical.size());
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08x", static_cast<unsigned>(crc.checksum()));
  doc["crc32"] = hex;
}

struct Corruption {
  const char* what;
  std::function<void(const fs::path&)> damage;  // applied to the newest record file
  const char* reason;                           // expected after "<file>: "
};

TEST(CalibrationStore, DamagedNewestFileFallsBackToTheOlderRecord) {
  const Corruption cases[] = {
      {"truncated file", [](const fs::path& f) { fs::resize_file(f, fs::file_size(f) / 2); },
       "file: not valid JSON"},
      {"flipped byte in the payload",
       [](const fs::path& f) {
         std::string text = read_text(f);
         const auto at = text.find_first_of("0123456789", text.find("\"heading_rad\": "));
         text[at] = static_cast<char>(text[at] ^ 1);  // still a digit: valid JSON, other number
         write_text(f, text);
       },
       "checksum mismatch: crc32 says"},
      {"wrong version",
       [](const fs::path& f) {
         std::string text = read_text(f);
         text.replace(text.find("\"version\": 1"), 12, "\"version\": 2");
         write_text(f, text);
       },
       "version: 2 is not supported (this reader knows version 1)"},
      {"valid JSON and checksum, a field missing",
       [](const fs::path& f) {
         auto doc = nlohmann::json::parse(read_text(f));
         doc["record"]["solution"]["station"].erase("heading_rad");
         recompute_checksum(doc);
         write_text(f, doc.dump(2));
       },
       "record.solution.station.heading_rad: missing"},
      {"valid JSON and checksum, a field of the wrong type",
       [](const fs::path& f) {
         auto doc = nlohmann::json::parse(read_text(f));
         doc["record"]["solution"]["covariance"][1][2] = "0.5";
         recompute_checksum(doc);
         write_text(f, doc.dump(2));
       },
       "record.solution.covariance[1][2]: expected a number, got string"},
      {"valid JSON and checksum, 10 residuals for 3 sightings",
       [](const fs::path& f) {
         auto doc = nlohmann::json::parse(read_text(f));
         auto& residuals = doc["record"]["solution"]["residuals"];
         while (residuals.size() < 10) residuals.push_back(residuals[0]);
         recompute_checksum(doc);
         write_text(f, doc.dump(2));
       },
       "record.solution.residuals: 10 residuals for 3 sightings (one per sighting)"},
      {"empty file", [](const fs::path& f) { write_text(f, ""); }, "empty file"},
      {"garbage bytes", [](const fs::path& f) { write_text(f, std::string("\0\x01\xff garbage", 11)); },
       "file: not valid JSON"},
      {"a directory where the file should be",
       [](const fs::path& f) {
         fs::remove(f);
         fs::create_directory(f);
       },
       "is a directory, not a calibration file"},
      {"file name and record disagree",
       [](const fs::path& f) { fs::rename(f, f.parent_path() / "00000002-cal-elsewhere.json"); },
       "the file name says id \"cal-elsewhere\""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    TempDir tmp;
    fs::path newest;
    {
      CalibrationStore store(tmp.path());
      ASSERT_TRUE(store.commit(make_record(1)));
      newest = store.commit(make_record(2)).value().file;
    }
    c.damage(newest);
    if (!fs::exists(newest)) newest = newest.parent_path() / "00000002-cal-elsewhere.json";

    CalibrationStore store(tmp.path());
    const LatestCalibration latest = store.latest();
    ASSERT_TRUE(latest.calibration);
    EXPECT_EQ(latest.calibration->record.note, "1");
    expect_same_content(make_record(1), latest.calibration->record);
    ASSERT_EQ(latest.rejected.size(), 1u);
    EXPECT_EQ(latest.rejected[0].file, newest);
    EXPECT_EQ(latest.rejected[0].reason.rfind(newest.string() + ": " + c.reason, 0), 0u)
        << latest.rejected[0].reason;
    EXPECT_EQ(store.counters().rejected_files, 1u);
    EXPECT_EQ(store.counters().last_problem, latest.rejected[0].reason);

    const auto history = store.history();  // the same file again: still counted once
    ASSERT_EQ(history.size(), 2u);
    EXPECT_FALSE(history[0].valid);
    EXPECT_EQ(history[0].reason, latest.rejected[0].reason);
    EXPECT_TRUE(history[1].valid);
    EXPECT_EQ(store.counters().rejected_files, 1u);

    const auto next = store.commit(make_record(3));  // the store goes on past the damaged file
    ASSERT_TRUE(next) << next.error().reason;
    EXPECT_EQ(next.value().seq, 3u);
  }
}

// A CRC proves the bytes are those written, not that what was written is whole: each row is a
// record a faulty writer could have produced, with the rule its decoding must name.
TEST(CalibrationRecordCodec, AnAutoProblemKeepsTheModelItChose) {
  // The guided session's default: the problem asks for auto, the solution is what auto chose.
  for (const int k : {1, 2}) {
    CalibrationRecord record = make_record(k);  // 1: tilt, 2: level
    record.id = "cal-test";
    record.problem.model = calib::Model::automatic;
    const auto text = encode_calibration(record);
    ASSERT_TRUE(text);
    EXPECT_NE(text.value().find(R"("model": "auto")"), std::string::npos) << text.value();
    const auto decoded = decode_calibration(text.value());
    ASSERT_TRUE(decoded) << decoded.error().reason;
    EXPECT_EQ(decoded.value().problem.model, calib::Model::automatic);
    EXPECT_EQ(decoded.value().solution.model, record.solution.model);
  }
}

TEST(CalibrationRecordCodec, ALevelSolutionKeepsTheTiltItCouldNotRuleOut) {
  CalibrationRecord record = make_record(2);
  record.id = "cal-test";
  Eigen::Matrix3d bound;
  bound << 4e-8, 1e-9, 0, 1e-9, 9e-8, 0, 0, 0, 2.5e-7;
  record.solution.unresolved_tilt_covariance = bound;
  const auto decoded = decode_calibration(encode_calibration(record).value());
  ASSERT_TRUE(decoded) << decoded.error().reason;
  EXPECT_EQ(decoded.value().solution.unresolved_tilt_covariance, bound);
}

TEST(CalibrationRecordCodec, RefusesARecordThatContradictsItself) {
  struct Case {
    const char* what;
    int k;  // make_record(k): 1 is a tilt record, 2 a level one
    std::function<void(CalibrationRecord&)> damage;
    const char* reason;
  };
  const Case cases[] = {
      {"more residuals than sightings", 1,
       [](CalibrationRecord& r) {
         while (r.solution.residuals.size() < 10) r.solution.residuals.push_back(r.solution.residuals[0]);
       },
       "record.solution.residuals: 10 residuals for 3 sightings (one per sighting)"},
      {"fewer residuals than sightings", 1, [](CalibrationRecord& r) { r.solution.residuals.pop_back(); },
       "record.solution.residuals: 2 residuals for 3 sightings (one per sighting)"},
      {"residuals out of the sightings' order", 1,
       [](CalibrationRecord& r) { std::swap(r.solution.residuals[0], r.solution.residuals[1]); },
       R"(record.solution.residuals[0].point: "P2" is not the point of sightings[0] ("P1"))"},
      {"a sighting of a point the record does not have", 1,
       [](CalibrationRecord& r) {
         r.problem.sightings[2].point_id = "P9";
         r.solution.residuals[2].point_id = "P9";
       },
       R"(record.problem.sightings[2].point: "P9" is none of the record's control points)"},
      {"two control points with one id", 1,
       [](CalibrationRecord& r) { r.problem.control_points[2].id = "P1"; },
       R"(record.problem.control_points[2]: duplicate id "P1" (first at control_points[0]))"},
      {"a control point without an id", 1, [](CalibrationRecord& r) { r.problem.control_points[1].id = ""; },
       "record.problem.control_points[1].id: must not be empty"},
      {"sigma zero", 1, [](CalibrationRecord& r) { r.problem.sigma_rad = 0.0; },
       "record.problem.sigma_rad: must be > 0, got 0.0"},
      {"sigma negative", 1, [](CalibrationRecord& r) { r.problem.sigma_rad = -1e-4; },
       "record.problem.sigma_rad: must be > 0, got -0.0001"},
      {"a negative station sigma", 1, [](CalibrationRecord& r) { r.solution.sigma.y_m = -0.5; },
       "record.solution.sigma.y_m: must be >= 0, got -0.5"},
      {"a negative variance", 1, [](CalibrationRecord& r) { r.solution.covariance(2, 2) = -1.0; },
       "record.solution.covariance[2][2]: must be >= 0, got -1.0"},
      {"a negative rms", 1, [](CalibrationRecord& r) { r.solution.rms_rad = -1e-6; },
       "record.solution.rms_rad: must be >= 0, got -1e-06"},
      {"a negative normalized residual", 1,
       [](CalibrationRecord& r) { r.solution.residuals[1].normalized = -2.0; },
       "record.solution.residuals[1].normalized: must be >= 0, got -2.0"},
      {"solution of another model than the problem", 1,
       [](CalibrationRecord& r) { r.problem.model = calib::Model::level; },
       R"(record.solution.model: "tilt" is not the problem's model ("level"))"},
      {"a level solution with a tilt", 2, [](CalibrationRecord& r) { r.solution.station.tilt_y_rad = 1e-5; },
       "record.solution.station.tilt_y_rad: must be 0 for model level (only the tilt model solves it), got "
       "1e-05"},
      {"a tilt solution with a tilt it could not resolve", 1,
       [](CalibrationRecord& r) {
         r.solution.unresolved_tilt_covariance = Eigen::Matrix3d::Identity() * 1e-8;
       },
       "record.solution.unresolved_tilt_covariance: only a level solution has one, this one is tilt"},
      {"an asymmetric covariance", 1, [](CalibrationRecord& r) { r.solution.covariance(0, 1) *= 2.0; },
       "record.solution.covariance[0][1]: not equal to record.solution.covariance[1][0] (not symmetric)"},
      {"a correlation beyond one", 2,
       [](CalibrationRecord& r) {
         r.solution.covariance(0, 3) = r.solution.covariance(3, 0) =
             1.1 * std::sqrt(r.solution.covariance(0, 0) * r.solution.covariance(3, 3));
       },
       "record.solution.covariance[0][3]: a correlation beyond ±1 with its variances"},
      {"a negative unresolved tilt variance", 2,
       [](CalibrationRecord& r) { r.solution.unresolved_tilt_covariance(1, 1) = -1e-8; },
       "record.solution.unresolved_tilt_covariance[1][1]: must be >= 0"},
      {"a negative residual sigma", 1,
       [](CalibrationRecord& r) { r.solution.residuals[0].sigma_rad = -1e-5; },
       "record.solution.residuals[0].sigma_rad: must be >= 0"},
      {"a level solution with an elevation-index sigma", 2,
       [](CalibrationRecord& r) { r.solution.sigma.elevation_index_rad = 1e-6; },
       "record.solution.sigma.elevation_index_rad: must be 0 for model level"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    CalibrationRecord record = make_record(c.k);
    record.id = "cal-test";
    ASSERT_TRUE(decode_calibration(encode_calibration(record).value())) << "the undamaged record decodes";
    c.damage(record);
    const auto text = encode_calibration(record);
    ASSERT_TRUE(text) << "the codec writes what it is given; the reader judges it";
    const auto decoded = decode_calibration(text.value());
    ASSERT_FALSE(decoded);
    EXPECT_EQ(decoded.error().reason.rfind(c.reason, 0), 0u) << decoded.error().reason;
  }
}

TEST(CalibrationStore, StaleTempFileIsRemovedAtOpenAndNeverRead) {
  TempDir tmp;
  fs::path calibrations;
  {
    CalibrationStore store(tmp.path());
    ASSERT_TRUE(store.commit(make_record(1)));
    calibrations = store.directory();
  }
  const fs::path temp = calibrations / ".00000002-cal-20251213T114502Z-0000.json.tmp";
  write_text(temp, "{\"format\": \"fieldtrack-calibration\", \"vers");
  CalibrationStore store(tmp.path());
  EXPECT_EQ(store.counters().stale_temp_removed, 1u);
  EXPECT_FALSE(fs::exists(temp));
  const auto latest = store.latest();
  ASSERT_TRUE(latest.calibration);
  EXPECT_EQ(latest.calibration->record.note, "1");
  EXPECT_TRUE(latest.rejected.empty());
  EXPECT_EQ(store.counters().rejected_files, 0u);
}

TEST(CalibrationStore, NoValidFileMeansUncalibrated) {
  TempDir tmp;
  CalibrationStore empty(tmp.path() / "new");
  const auto none = empty.latest();
  EXPECT_FALSE(none.calibration);
  EXPECT_TRUE(none.rejected.empty());
  EXPECT_TRUE(empty.history().empty());

  write_text(empty.directory() / "00000001-cal-x.json", "not json");
  write_text(empty.directory() / "README", "files here that are not records are left alone");
  CalibrationStore damaged(tmp.path() / "new");
  const auto latest = damaged.latest();
  EXPECT_FALSE(latest.calibration);
  ASSERT_EQ(latest.rejected.size(), 1u);
  EXPECT_EQ(damaged.counters().rejected_files, 1u);
}

TEST(CalibrationStore, IoErrorsComeBackAsResultsWithErrnoText) {
  TempDir tmp;
  CalibrationStore store(tmp.path());
  ASSERT_TRUE(store.commit(make_record(1)));
  fs::remove_all(store.directory());
  write_text(store.directory(), "a file where the directory was");

  const auto commit = store.commit(make_record(2));
  ASSERT_FALSE(commit);
  EXPECT_EQ(commit.error().reason.rfind("calibration store: cannot list " + store.directory().string(), 0),
            0u)
      << commit.error().reason;
  EXPECT_NE(commit.error().reason.find("Not a directory"), std::string::npos) << commit.error().reason;
  const auto latest = store.latest();
  EXPECT_FALSE(latest.calibration);
  ASSERT_EQ(latest.rejected.size(), 1u);
  EXPECT_GE(store.counters().io_errors, 2u);
  EXPECT_FALSE(store.rollback());

  try {
    CalibrationStore broken(tmp.path());
    ADD_FAILURE() << "opened a store whose calibrations directory is a file";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "calibration store: " + store.directory().string() + " is not a directory");
  }
}

// ---- Crash safety ----

// Every state an interrupted commit can leave, built by hand: the temp file holding any prefix of
// the new record (killed before the rename) must be removed at open and the old record loaded; and
// no proper prefix of a record file decodes, so not even a torn file under a record's name (which
// this store never writes) could be half-read.
TEST(CalibrationStoreCrash, EveryInterruptedStateLoadsAWholeRecord) {
  TempDir tmp;
  {
    CalibrationStore store(tmp.path());
    ASSERT_TRUE(store.commit(make_record(1)));
  }
  CalibrationRecord next = make_record(2);
  next.id = "cal-next";
  const auto encoded = encode_calibration(next);
  ASSERT_TRUE(encoded) << encoded.error().reason;
  const std::string& text = encoded.value();
  ASSERT_EQ(text.back(), '\n');

  for (std::size_t length = 0; length < text.size(); ++length) {
    const auto prefix = decode_calibration(std::string_view(text).substr(0, length));
    ASSERT_EQ(prefix.ok(), length == text.size() - 1) << "prefix of " << length << " of " << text.size();
  }
  const fs::path temp = tmp.path() / "calibrations" / ".00000002-cal-next.json.tmp";
  for (std::size_t length = 0; length <= text.size(); length += length + 64 < text.size() ? 61 : 1) {
    write_text(temp, std::string_view(text).substr(0, length));
    CalibrationStore store(tmp.path());
    ASSERT_EQ(store.counters().stale_temp_removed, 1u) << length;
    ASSERT_FALSE(fs::exists(temp));
    const auto latest = store.latest();
    ASSERT_TRUE(latest.calibration) << length;
    ASSERT_EQ(latest.calibration->record.note, "1") << length;
    ASSERT_TRUE(latest.rejected.empty()) << latest.rejected.front().reason;
  }
}

// The child: opens the store, continues the sequence from the newest record and commits record
// k + 1, k + 2, ... until killed, writing each k to \p report_fd once its commit has returned.
[[noreturn]] void run_writer(const fs::path& state_dir, int report_fd) {
  try {
    CalibrationStore store(state_dir);
    const auto latest = store.latest();
    int k = latest.calibration ? std::stoi(latest.calibration->record.note) : 0;
    for (int n = 0; n < 100000; ++n) {
      ++k;
      if (!store.commit(make_record(k))) ::_exit(3);
      if (::write(report_fd, &k, sizeof k) != static_cast<ssize_t>(sizeof k)) ::_exit(4);
    }
    ::_exit(0);
  } catch (...) {
    ::_exit(2);
  }
}

// Reads the ks the writer reported; returns the last, or \p last if none. Waits for at least one if
// \p wait_for_one, so that the kill lands while the writer is committing, not while it starts.
int read_reports(int fd, int last, bool wait_for_one) {
  pollfd p{fd, POLLIN, 0};
  if (wait_for_one && ::poll(&p, 1, 10000) != 1) return -1;
  int k = 0;
  while (::poll(&p, 1, 0) == 1 && ::read(fd, &k, sizeof k) == static_cast<ssize_t>(sizeof k)) {
    last = k;
    if (wait_for_one) break;
  }
  return last;
}

// SIGKILL from outside tests the atomicity of the rename protocol: a killed writer has done some
// prefix of its system calls, and whichever prefix it was, the newest record must be the old or the
// new one, whole. It cannot cut power (the page cache outlives the process); the fsyncs, which the
// code does and this cannot observe, make the same hold across a power cut. Nor would it reliably
// catch a store that wrote in place: one write(2) of a few kB is not interrupted by SIGKILL, so the
// torn file would need a kill inside microseconds. EveryInterruptedStateLoadsAWholeRecord covers
// those states deterministically.
TEST(CalibrationStoreCrash, SigkillDuringCommitsLeavesTheOldOrTheNewRecord) {
  TempDir tmp;
  const fs::path state = tmp.path() / "state";
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> delay_us(0, 3000);
  // At least 100 kills; more while the loop is under 5 s (fsync speed varies a lot between disks).
  constexpr int kMinIterations = 100;
  constexpr int kMaxIterations = 200;
  constexpr auto kBudget = std::chrono::seconds(5);
  int last_k = 0;
  int kills_mid_write = 0, kills_after_rename = 0;
  const auto start = std::chrono::steady_clock::now();
  int i = 0;
  for (; i < kMinIterations || (i < kMaxIterations && std::chrono::steady_clock::now() - start < kBudget);
       ++i) {
    SCOPED_TRACE("iteration " + std::to_string(i));
    int pipe_fds[2];
    ASSERT_EQ(::pipe2(pipe_fds, O_CLOEXEC), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(pipe_fds[0]);
      run_writer(state, pipe_fds[1]);
    }
    ::close(pipe_fds[1]);
    const int first = read_reports(pipe_fds[0], last_k, /*wait_for_one=*/true);
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const int reported = read_reports(pipe_fds[0], first, /*wait_for_one=*/false);
    ::close(pipe_fds[0]);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "writer ended by itself, status " << status << " (2: open threw, 3: commit failed)";
    ASSERT_GT(first, last_k) << "the writer reported nothing";

    CalibrationStore store(state);
    kills_mid_write += static_cast<int>(store.counters().stale_temp_removed);
    const LatestCalibration latest = store.latest();
    ASSERT_TRUE(latest.calibration) << "no record after a kill";
    ASSERT_TRUE(latest.rejected.empty()) << latest.rejected.front().reason;
    const int k = std::stoi(latest.calibration->record.note);
    ASSERT_TRUE(k == reported || k == reported + 1)
        << "loaded " << k << ", last commit reported " << reported;
    kills_after_rename += k == reported + 1 ? 1 : 0;
    expect_same_content(make_record(k), latest.calibration->record);
    ASSERT_FALSE(::testing::Test::HasFailure());
    for (const auto& entry : store.history()) ASSERT_TRUE(entry.valid) << entry.reason;
    last_k = k;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("kill loop: %d kills in %.1f s, %d left a temp file, %d came after the rename; %d records\n", i,
              seconds, kills_mid_write, kills_after_rename, last_k);
  EXPECT_GT(kills_mid_write, 0) << "no kill landed inside a commit: the loop tested nothing";
}

}  // namespace
}  // namespace fieldtrack::daemon
