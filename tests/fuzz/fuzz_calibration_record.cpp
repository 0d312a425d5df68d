// The calibration store's file format (calibration_record.hpp) over arbitrary text. Invariants: a
// refused file has a reason; a record that is read agrees with itself (one residual per sighting,
// each sighting of one of its points, sigma > 0, and so on: the rules decode_calibration names) and
// writes back to a file that reads to the same record, bit for bit: writing that record again gives
// the same text.
#include <algorithm>

#include "fieldtrack/service/calibration_record.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldtrack::daemon;
  const auto record = decode_calibration(fieldtrack::fuzz::as_text({data, size}));
  if (!record) {
    FUZZ_CHECK(!record.error().reason.empty());
    return 0;
  }
  const CalibrationRecord& r = record.value();
  FUZZ_CHECK(is_valid_calibration_id(r.id));
  FUZZ_CHECK(r.solution.residuals.size() == r.problem.sightings.size());
  FUZZ_CHECK(r.solution.model == r.problem.model && r.problem.sigma_rad > 0.0);
  for (const auto& s : r.problem.sightings) {
    FUZZ_CHECK(std::any_of(r.problem.control_points.begin(), r.problem.control_points.end(),
                           [&](const auto& p) { return p.id == s.point_id; }));
  }
  const auto text = encode_calibration(r);
  FUZZ_CHECK(text.ok());
  const auto again = decode_calibration(text.value());
  FUZZ_CHECK(again.ok());
  const auto text_again = encode_calibration(again.value());
  FUZZ_CHECK(text_again.ok() && text_again.value() == text.value());
  return 0;
}
