// SAX reader of flat §2 objects (see flat_object_reader.hpp). The handler tracks the nesting depth,
// which top-level member the next value belongs to, and whether it is inside a skipped value.
#include "flat_object_reader.hpp"

#include <limits>
#include <nlohmann/json.hpp>

#include "fieldtrack/protocol/json_fields.hpp"

namespace fieldtrack::daemon::wire {

namespace {

using json::Json;

constexpr int kNone = -1;
constexpr int kClass = -2;
constexpr int kUnknown = -3;

// The text of a JSON integer the parser read as signed. JSON allows no leading zeros or '+', so
// the decimal form is what was sent, except for "-0": the parser hands non-negative integers to
// number_unsigned, so a signed 0 can only have been written "-0".
std::string integer_text(Json::number_integer_t v) {
  return v == 0 ? std::string("-0") : std::to_string(v);
}

std::string_view kind_phrase(FieldKind kind) {
  switch (kind) {
    case FieldKind::string:
      return "a string";
    case FieldKind::uint64:
      return "an unsigned 64-bit integer";
    case FieldKind::int64:
      return "a signed 64-bit integer";
    case FieldKind::number:
      return "a number";
    case FieldKind::boolean:
      return "true or false";
    case FieldKind::numbers:
      return "an array of numbers";
  }
  return "a value";
}

class Handler {
 public:
  Handler(std::string_view expected_class, std::span<const FieldSpec> specs, std::span<FieldValue> values)
      : expected_class_(expected_class), specs_(specs), values_(values) {}

  // --- nlohmann SAX interface -------------------------------------------------------------------
  bool null() { return scalar("null"); }
  bool boolean(bool v) {
    if (!scalar_target()) return top_level_scalar();
    if (const auto* spec = target_spec(); spec && spec->kind == FieldKind::boolean) {
      store().flag = v;
      return true;
    }
    return mismatch("boolean");
  }
  bool number_integer(Json::number_integer_t v) {
    if (!scalar_target()) return top_level_scalar();
    const auto* spec = target_spec();
    if (!spec) return mismatch("number");
    switch (spec->kind) {
      case FieldKind::int64:
        store().i64 = v;
        return true;
      case FieldKind::uint64:
        return fail(DropReason::bad_value, path() + ": expected " + std::string(kind_phrase(spec->kind)) +
                                               ", got " + integer_text(v));
      case FieldKind::number:
      case FieldKind::numbers:
        return store_number(static_cast<double>(v));
      default:
        return mismatch("number");
    }
  }
  bool number_unsigned(Json::number_unsigned_t v) {
    if (!scalar_target()) return top_level_scalar();
    const auto* spec = target_spec();
    if (!spec) return mismatch("number");
    switch (spec->kind) {
      case FieldKind::uint64:
        store().u64 = v;
        return true;
      case FieldKind::int64:
        if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
          return fail(DropReason::bad_value,
                      path() + ": expected a signed 64-bit integer, got " + std::to_string(v));
        store().i64 = static_cast<std::int64_t>(v);
        return true;
      case FieldKind::number:
      case FieldKind::numbers:
        return store_number(static_cast<double>(v));
      default:
        return mismatch("number");
    }
  }
  bool number_float(Json::number_float_t v, const Json::string_t& text) {
    if (!scalar_target()) return top_level_scalar();
    const auto* spec = target_spec();
    if (!spec) return mismatch("number");
    if (spec->kind == FieldKind::number || spec->kind == FieldKind::numbers) return store_number(v);
    if (spec->kind == FieldKind::uint64 || spec->kind == FieldKind::int64)
      return fail(DropReason::wrong_type,
                  path() + ": expected " + std::string(kind_phrase(spec->kind)) + ", got " + text);
    return mismatch("number");
  }
  bool string(Json::string_t& v) {
    if (!scalar_target()) return top_level_scalar();
    if (member_ == kClass) return class_value(v);
    const auto* spec = target_spec();
    if (!spec || spec->kind != FieldKind::string) return mismatch("string");
    if (spec->size != 0 && v.size() > spec->size)
      return fail(DropReason::bad_value, path() + ": longer than " + std::to_string(spec->size) + " bytes");
    store().text = std::move(v);
    return true;
  }
  bool binary(Json::binary_t& /*unused*/) { return scalar("binary"); }

  bool start_object(std::size_t /*elements*/) {
    if (depth_ == 0) {
      depth_ = 1;
      return true;
    }
    return open_container("object");
  }
  bool start_array(std::size_t /*elements*/) {
    if (depth_ == 0) {  // skipped to its end, so that a syntax error inside or after it still wins
      not_object_ = "expected an object, got array";
      skip_base_ = 0;
      depth_ = 1;
      return true;
    }
    if (depth_ == 1 && skip_base_ == kNone && member_ >= 0 &&
        specs_[static_cast<std::size_t>(member_)].kind == FieldKind::numbers) {
      depth_ = 2;
      array_count_ = 0;
      return true;
    }
    return open_container("array");
  }
  bool end_object() { return close_container(); }
  bool end_array() {
    if (depth_ == 2 && skip_base_ == kNone && member_ >= 0) {
      const auto& spec = specs_[static_cast<std::size_t>(member_)];
      if (array_count_ != spec.size)
        fail(DropReason::bad_value, std::string(spec.name) + ": expected " + std::to_string(spec.size) +
                                        " numbers, got " + std::to_string(array_count_));
      member_ = kNone;
      depth_ = 1;
      return true;
    }
    return close_container();
  }
  bool key(Json::string_t& name) {
    if (depth_ != 1 || skip_base_ != kNone) return true;
    member_ = kUnknown;
    if (name == "class") {
      if (class_seen_) return fail(DropReason::bad_value, "class: appears twice");
      class_seen_ = true;
      member_ = kClass;
      return true;
    }
    for (std::size_t i = 0; i < specs_.size(); ++i) {
      if (specs_[i].name != name) continue;
      if (values_[i].present) {
        member_ = kUnknown;  // keep the first value, report the duplicate
        return fail(DropReason::bad_value, std::string(specs_[i].name) + ": appears twice");
      }
      values_[i].present = true;
      member_ = static_cast<int>(i);
      return true;
    }
    return true;
  }
  bool parse_error(std::size_t /*position*/, const std::string& /*token*/,
                   const nlohmann::detail::exception& e) {
    syntax_failed_ = true;
    // nlohmann reports a number that overflows a double as out_of_range.406.
    if (e.id == 406) {
      overflow_ = true;
      overflow_path_ = member_ >= 0 ? path() : std::string("(unknown member)");
    }
    syntax_message_ = e.what();
    return false;
  }

  // --- result -----------------------------------------------------------------------------------
  std::optional<WireError> result(bool parsed) const {
    if (!parsed || syntax_failed_) {
      if (overflow_) return WireError{DropReason::non_finite, overflow_path_ + ": number out of range"};
      std::string why = syntax_message_;
      if (const auto end = why.find("] "); !why.empty() && why.front() == '[' && end != std::string::npos)
        why.erase(0, end + 2);
      return WireError{DropReason::not_json, "not valid JSON: " + why};
    }
    if (!not_object_.empty()) return WireError{DropReason::not_object, not_object_};
    if (!class_seen_) return WireError{DropReason::missing_field, "class: missing"};
    if (class_error_) return class_error_;
    if (field_error_) return field_error_;
    for (std::size_t i = 0; i < specs_.size(); ++i) {
      if (specs_[i].required && !values_[i].present)
        return WireError{DropReason::missing_field, std::string(specs_[i].name) + ": missing"};
    }
    return std::nullopt;
  }

 private:
  // A scalar value lands on a member (depth 1) or an array element (depth 2), unless skipped.
  bool scalar_target() const { return depth_ >= 1; }
  // Parsing goes on after a top-level scalar: `"point": 1}` is not JSON at all, and the parser's
  // syntax error (not_json) must win over not_object, which is for valid JSON only.
  bool top_level_scalar() {
    not_object_ = "expected an object";
    return true;
  }

  const FieldSpec* target_spec() const {
    if (skip_base_ != kNone || member_ < 0) return nullptr;
    return &specs_[static_cast<std::size_t>(member_)];
  }
  FieldValue& store() { return values_[static_cast<std::size_t>(member_)]; }

  std::string path() const {
    const std::string_view name =
        member_ == kClass ? std::string_view("class") : specs_[static_cast<std::size_t>(member_)].name;
    if (depth_ == 2) return json::index(name, array_count_);
    return std::string(name);
  }

  bool scalar(std::string_view type) {
    if (!scalar_target()) return top_level_scalar();
    return mismatch(type);
  }

  // A value of the wrong JSON type where a known member (or array element) was expected.
  bool mismatch(std::string_view type) {
    if (skip_base_ != kNone || member_ == kUnknown || member_ == kNone) return done_scalar();
    if (member_ == kClass) {
      if (!class_error_)
        class_error_ =
            WireError{DropReason::wrong_type, "class: expected a string, got " + std::string(type)};
      member_ = kNone;
      return true;
    }
    const auto& spec = specs_[static_cast<std::size_t>(member_)];
    const std::string_view want = depth_ == 2 ? std::string_view("a number") : kind_phrase(spec.kind);
    return fail(DropReason::wrong_type,
                path() + ": expected " + std::string(want) + ", got " + std::string(type));
  }

  bool done_scalar() {
    if (depth_ == 1 && skip_base_ == kNone) member_ = kNone;
    return true;
  }

  bool store_number(double v) {
    auto& value = store();
    if (depth_ == 2) {
      if (array_count_ < value.numbers.size()) value.numbers[array_count_] = v;
      ++array_count_;
      return true;
    }
    if (specs_[static_cast<std::size_t>(member_)].kind == FieldKind::numbers)
      return fail(DropReason::wrong_type, path() + ": expected an array of numbers, got number");
    value.numbers[0] = v;
    member_ = kNone;
    return true;
  }

  bool class_value(const std::string& name) {
    if (name != expected_class_ && !class_error_) {
      class_error_ = WireError{DropReason::wrong_class, "class: expected \"" + std::string(expected_class_) +
                                                            "\", got \"" + name.substr(0, 32) + "\""};
    }
    member_ = kNone;
    return true;
  }

  bool open_container(std::string_view type) {
    if (skip_base_ == kNone) {
      if (member_ >= 0 || member_ == kClass) mismatch(type);
      skip_base_ = depth_;
    }
    ++depth_;
    return true;
  }

  bool close_container() {
    --depth_;
    if (skip_base_ != kNone && depth_ == skip_base_) {
      skip_base_ = kNone;  // an array element that was a container is counted by mismatch()
      if (depth_ == 1) member_ = kNone;
    }
    return true;
  }

  // Records the first bad member and keeps parsing, so a later syntax error still wins.
  bool fail(DropReason reason, std::string detail) {
    if (!field_error_) field_error_ = WireError{reason, std::move(detail)};
    if (depth_ == 2) {
      ++array_count_;
    } else if (depth_ == 1) {
      member_ = kNone;
    }
    return true;
  }

  std::string_view expected_class_;
  std::span<const FieldSpec> specs_;
  std::span<FieldValue> values_;

  int depth_ = 0;
  int member_ = kNone;     // index into specs_, or kClass / kUnknown / kNone
  int skip_base_ = kNone;  // depth at which a skipped container started
  std::size_t array_count_ = 0;
  bool class_seen_ = false;

  std::string not_object_;  // why the document, valid JSON, is no object; empty while it may be one
  bool syntax_failed_ = false;
  bool overflow_ = false;
  std::string overflow_path_;
  std::string syntax_message_;
  std::optional<WireError> class_error_;
  std::optional<WireError> field_error_;
};

}  // namespace

std::optional<WireError> read_flat_object(std::string_view datagram, std::string_view expected_class,
                                          std::span<const FieldSpec> specs, std::span<FieldValue> values) {
  if (datagram.empty()) return WireError{DropReason::not_json, "not valid JSON: empty datagram"};
  Handler handler(expected_class, specs, values);
  const bool parsed =
      Json::sax_parse(datagram.begin(), datagram.end(), &handler, nlohmann::json::input_format_t::json,
                      /*strict=*/true, /*ignore_comments=*/false);
  return handler.result(parsed);
}

}  // namespace fieldtrack::daemon::wire
