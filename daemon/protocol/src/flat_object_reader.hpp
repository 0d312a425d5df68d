// One datagram's JSON object read in a single SAX pass against a small schema: the `class`, and
// members that are scalars or short arrays of numbers. Every §2 message has that shape, so every
// decoder goes through here; nothing is allocated for members the schema does not name (they are
// skipped, however deeply nested), and no exception is thrown for a bad datagram.
//
// Priority of the reported reason: not_json > not_object > the class (missing, wrong type, wrong
// class) > the first bad member in document order > the first missing required member.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "fieldtrack/protocol/messages.hpp"

namespace fieldtrack::daemon::wire {

enum class FieldKind : std::uint8_t {
  string,   ///< size: maximum bytes (0: unbounded)
  uint64,   ///< exact, 0..2^64-1
  int64,    ///< exact, -2^63..2^63-1
  number,   ///< any JSON number, as a double
  boolean,  ///< true or false
  numbers,  ///< an array of exactly `size` numbers (size <= 6)
};

struct FieldSpec {
  std::string_view name;
  FieldKind kind;
  bool required;
  std::size_t size = 0;
};

struct FieldValue {
  bool present = false;
  std::string text;
  std::uint64_t u64 = 0;
  std::int64_t i64 = 0;
  bool flag = false;
  std::array<double, 6> numbers{};  // `number` uses numbers[0]
};

/// \brief Reads \p datagram as an object of class \p expected_class; fills values[i] for specs[i].
/// \return nullopt when the object is complete and well-typed, else the reason it is not.
std::optional<WireError> read_flat_object(std::string_view datagram, std::string_view expected_class,
                                          std::span<const FieldSpec> specs, std::span<FieldValue> values);

}  // namespace fieldtrack::daemon::wire
