// The control socket's wire protocol (see control_protocol.hpp and docs/protocol.md). Decoding goes
// through json_fields so that a bad request reads like a bad config: `request.cmd: missing`.
#include "fieldtrack/protocol/control_protocol.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

#include "fieldtrack/protocol/json_fields.hpp"

namespace fieldtrack::daemon::control {

namespace {

constexpr std::array<std::string_view, kErrorCodeCount> kErrorNames = {
    "bad_request", "too_large",     "unknown_command", "bad_args", "wrong_state",
    "busy",        "not_permitted", "internal",        "failed",
};

// A message is one line for a person; a handler's multi-line text must not break the framing (the
// JSON encoder escapes it anyway) nor flood a terminal.
constexpr std::size_t kMaxMessageBytes = 1000;

// The CLI prints a message on a terminal, and a message may quote what a request carried (an
// unknown command's name, an unknown key, the JSON parser's "last read"). JSON escaping protects the
// framing only: decoded, an ESC or a C1 control would reach the terminal. So every control
// character, C0, DEL and C1 (U+0080..U+009F, 0xC2 0x80..0x9F in UTF-8), is shown as <U+XXXX>, the
// JSON parser's own notation; a newline or carriage return becomes a space.
std::string one_line(std::string_view text) {
  std::string out;
  const auto shown = [&out](unsigned code) {
    std::array<char, 12> buffer{};
    std::snprintf(buffer.data(), buffer.size(), "<U+%04X>", code);
    out += buffer.data();
  };
  for (std::size_t i = 0; i < text.size() && out.size() < kMaxMessageBytes; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    const auto next = i + 1 < text.size() ? static_cast<unsigned char>(text[i + 1]) : 0u;
    if (c == '\n' || c == '\r') {
      out += ' ';
    } else if (c < 0x20 || c == 0x7f) {
      shown(c);
    } else if (c == 0xc2 && next >= 0x80 && next <= 0x9f) {
      shown(next);
      ++i;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

// Handlers put arbitrary strings into replies; invalid UTF-8 is replaced rather than thrown on.
std::string to_line(const Json& reply) {
  std::string line = reply.dump(-1, ' ', false, Json::error_handler_t::replace);
  line += '\n';
  return line;
}

bool valid_id(const Json& id) {
  return id.is_number_integer() || (id.is_string() && id.get_ref<const std::string&>().size() <= kMaxIdBytes);
}

}  // namespace

std::string_view to_string(ErrorCode code) {
  return kErrorNames[static_cast<std::size_t>(code)];
}

std::optional<ErrorCode> error_code_from_string(std::string_view name) {
  const auto it = std::find(kErrorNames.begin(), kErrorNames.end(), name);
  if (it == kErrorNames.end()) return std::nullopt;
  return static_cast<ErrorCode>(it - kErrorNames.begin());
}

std::variant<Request, RequestError> decode_request(std::string_view line, int max_depth) {
  Json doc;
  try {
    doc = json::parse(line, "request", max_depth);
  } catch (const json::FieldError& e) {
    return RequestError{nullptr, ErrorCode::bad_request, e.what()};
  }
  if (!doc.is_object()) {
    return RequestError{nullptr, ErrorCode::bad_request,
                        "request: expected an object, got " + json::type_name(doc)};
  }
  Json id = nullptr;
  if (const Json* raw = json::optional(doc, "id"); raw != nullptr && !raw->is_null()) {
    if (!valid_id(*raw)) {
      return RequestError{nullptr, ErrorCode::bad_request,
                          "request.id: expected an integer or a string of at most " +
                              std::to_string(kMaxIdBytes) + " bytes, got " + json::type_name(*raw)};
    }
    id = *raw;
  }
  try {
    json::reject_unknown(doc, "request", {"id", "cmd", "args"});
    std::string cmd = json::expect_string(json::require(doc, "request", "cmd"), "request.cmd");
    if (cmd.empty() || cmd.size() > kMaxCmdBytes) {
      throw json::FieldError("request.cmd: expected 1.." + std::to_string(kMaxCmdBytes) + " bytes, got " +
                             std::to_string(cmd.size()));
    }
    Json args = Json::object();
    if (auto it = doc.find("args"); it != doc.end() && !it->is_null()) {
      json::expect_object(*it, "request.args");
      args = std::move(*it);
    }
    return Request{std::move(id), std::move(cmd), std::move(args)};
  } catch (const json::FieldError& e) {
    return RequestError{std::move(id), ErrorCode::bad_request, e.what()};
  }
}

std::string encode_progress(const Json& id, const Json& fields) {
  Json reply = Json::object();
  reply["id"] = id;
  reply["event"] = "progress";
  if (fields.is_object()) {
    for (const auto& [key, value] : fields.items()) {
      if (key == "id" || key == "event" || key == "ok" || key == "result" || key == "error") continue;
      reply[key] = value;
    }
  }
  return to_line(reply);
}

std::string encode_result(const Json& id, const Json& result) {
  return to_line(Json{{"id", id}, {"ok", true}, {"result", result}});
}

std::string encode_error(const Json& id, ErrorCode code, std::string_view message) {
  return to_line(Json{
      {"id", id}, {"ok", false}, {"error", {{"code", to_string(code)}, {"message", one_line(message)}}}});
}

void LineFramer::feed(std::span<const char> bytes) {
  if (overflowed_) return;
  if (consumed_ > 0 && consumed_ >= buffer_.size() / 2) {  // compact before the buffer grows
    buffer_.erase(0, consumed_);
    scanned_ -= consumed_;
    consumed_ = 0;
  }
  buffer_.append(bytes.data(), bytes.size());
}

std::optional<std::string> LineFramer::next_line() {
  if (overflowed_) return std::nullopt;
  const std::size_t newline = buffer_.find('\n', std::max(scanned_, consumed_));
  if (newline == std::string::npos) {
    scanned_ = buffer_.size();
    // One byte of grace for a '\r' that a '\n' may still follow.
    if (buffer_.size() - consumed_ > max_line_bytes_ + 1) overflowed_ = true;
    return std::nullopt;
  }
  std::size_t end = newline;
  if (end > consumed_ && buffer_[end - 1] == '\r') --end;
  if (end - consumed_ > max_line_bytes_) {
    overflowed_ = true;
    return std::nullopt;
  }
  std::string line = buffer_.substr(consumed_, end - consumed_);
  consumed_ = newline + 1;
  scanned_ = consumed_;
  return line;
}

bool peer_allowed(const PeerCredentials& peer, uid_t own_uid, std::span<const uid_t> allowed_uids,
                  std::span<const gid_t> allowed_gids) {
  if (peer.uid == 0 || peer.uid == own_uid) return true;
  if (std::find(allowed_uids.begin(), allowed_uids.end(), peer.uid) != allowed_uids.end()) return true;
  const auto gid_listed = [&](gid_t gid) {
    return std::find(allowed_gids.begin(), allowed_gids.end(), gid) != allowed_gids.end();
  };
  return gid_listed(peer.gid) || std::any_of(peer.groups.begin(), peer.groups.end(), gid_listed);
}

}  // namespace fieldtrack::daemon::control
