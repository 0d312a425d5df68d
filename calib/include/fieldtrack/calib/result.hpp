// The calibration library's error policy: no exceptions; every entry point returns either its
// value or a typed error with a reason a person can act on.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace fieldtrack::calib {

enum class ErrorCode {
  bad_input,   ///< malformed problem: unknown point, duplicate id, NaN, |elevation| >= 90 deg, ...
  degenerate,  ///< well-formed, but the geometry cannot determine the solution
};

struct Error {
  ErrorCode code;
  std::string reason;
};

template <typename T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  const Error& error() const { return std::get<Error>(v_); }

 private:
  std::variant<T, Error> v_;
};

}  // namespace fieldtrack::calib
