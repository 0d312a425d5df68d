// A committed calibration as fieldtrackd keeps it, and its file codec. A record holds the problem it
// was solved from, the solution, and when, why and by which rollback it came to be. The file is
// versioned, checksummed JSON; it is the store's own format, not a wire interface, so numbers are in
// radians and metres as inside the code and every double reads back bit for bit.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "fieldtrack/calib/problem.hpp"
#include "fieldtrack/transforms/result.hpp"
#include "fieldtrack/transforms/unix_time.hpp"

namespace fieldtrack::daemon {

using transforms::UnixTime;

/// \brief One calibration: what the daemon applies and names in every TRACK's "calibration" field.
struct CalibrationRecord {
  std::string id;            ///< unique in its store, e.g. "cal-20261213T114502Z-3f2a"
  UnixTime created{};        ///< when it was committed
  std::string note;          ///< free text from whoever committed it
  std::string rollback_of;   ///< the id this record copies; empty unless made by a rollback
  calib::Problem problem;    ///< control points, sightings and sigma it was solved from
  calib::Solution solution;  ///< station, covariance, sigma, rms, residuals, warnings
};

inline constexpr std::string_view kCalibrationFormat = "fieldtrack-calibration";
inline constexpr int kCalibrationVersion = 1;

/// \brief Why a calibration file or a store operation failed, naming the file and the problem.
struct StoreError {
  std::string reason;
};

/// \brief A value or a StoreError; the store's functions return these instead of throwing.
template <typename T>
using StoreResult = fieldtrack::Result<T, StoreError>;

/// \brief Ids are file-name safe: 1 to 64 of [A-Za-z0-9._-], not starting with '.' or '-'.
bool is_valid_calibration_id(std::string_view id);

/// \brief The id for a record created at \p created: "cal-<UTC, seconds>-<4 hex digits of \p salt>".
std::string make_calibration_id(UnixTime created, std::uint32_t salt);

/// \brief CRC-32 (IEEE 802.3, as zlib and Boost's crc_32_type) of \p bytes.
std::uint32_t crc32(std::string_view bytes);

/// \brief The file text of \p record: `{"format", "version", "crc32", "record"}`, indented, ending in
/// a newline. "crc32" is the CRC-32, 8 lowercase hex digits, of the canonical payload: the "record"
/// object dumped compactly with its keys sorted (nlohmann's default dump), numbers in the shortest
/// form that reads back exactly. Fails only for text that is not UTF-8. Non-finite numbers are
/// written as null and so refused by decode_calibration, which the store runs before it commits.
StoreResult<std::string> encode_calibration(const CalibrationRecord& record);

/// \brief Reads a file's text; any problem (not JSON, wrong format or version, checksum mismatch,
/// missing, unknown or wrong-typed field, covariance of the wrong shape) is an error naming the
/// field, e.g. `record.solution.station.heading_rad: missing`. Nothing is half-read. A CRC-valid
/// record must also agree with itself, or the error names the rule it breaks: sigma_rad > 0; the
/// control points' ids non-empty and unique; every sighting of one of its own points; the solution
/// of the problem's model, with one residual per sighting in their order; no negative sigma,
/// variance, rms or normalized residual; and for the level model, tilt terms and their sigma 0.
StoreResult<CalibrationRecord> decode_calibration(std::string_view text);

/// \brief UTC in ISO 8601 with nanoseconds, e.g. "2026-12-13T11:45:02.123456789Z".
std::string format_utc(UnixTime t);

}  // namespace fieldtrack::daemon
