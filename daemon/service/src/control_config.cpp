// The control section's ranges (see control_config.hpp), apart from the server so that the config
// parser, and the fuzz build that runs it, need no Asio.
#include "control_config.hpp"

#include <sys/un.h>

#include "fieldtrack/protocol/json_fields.hpp"

namespace fieldtrack::daemon {

namespace {

constexpr std::size_t kMaxSocketPath = sizeof(sockaddr_un::sun_path) - 1;

std::string range_error(std::string_view path, std::string_view key, std::string_view range,
                        std::string_view got) {
  return json::join(path, key) + ": expected " + std::string(range) + ", got " + std::string(got);
}

}  // namespace

std::optional<std::string> ControlConfig::validate(std::string_view path) const {
  if (socket_path.empty() || socket_path.front() != '/' || socket_path.back() == '/' ||
      socket_path.size() > kMaxSocketPath) {
    return range_error(path, "socket_path",
                       "an absolute file path of at most " + std::to_string(kMaxSocketPath) + " bytes",
                       '"' + socket_path + '"');
  }
  for (std::size_t i = 0; i < allowed_uids.size(); ++i) {
    if (allowed_uids[i] == static_cast<uid_t>(-1))
      return range_error(path, json::index("allowed_uids", i), "a uid", std::to_string(allowed_uids[i]));
  }
  for (std::size_t i = 0; i < allowed_gids.size(); ++i) {
    if (allowed_gids[i] == static_cast<gid_t>(-1))
      return range_error(path, json::index("allowed_gids", i), "a gid", std::to_string(allowed_gids[i]));
  }
  if (max_request_bytes < 256 || max_request_bytes > std::size_t{16} * 1024 * 1024)
    return range_error(path, "max_request_bytes", "256..16777216", std::to_string(max_request_bytes));
  if (max_depth < 2 || max_depth > 64)
    return range_error(path, "max_depth", "2..64", std::to_string(max_depth));
  if (max_clients < 1 || max_clients > 256)
    return range_error(path, "max_clients", "1..256", std::to_string(max_clients));
  if (max_in_flight < 1 || max_in_flight > 256)
    return range_error(path, "max_in_flight", "1..256", std::to_string(max_in_flight));
  if (max_output_bytes < 4096 || max_output_bytes > (std::size_t{1} << 30))
    return range_error(path, "max_output_bytes", "4096..1073741824", std::to_string(max_output_bytes));
  if (idle_timeout.count() < 0 || idle_timeout.count() > 86400)
    return range_error(path, "idle_timeout_s", "0..86400", std::to_string(idle_timeout.count()));
  return std::nullopt;
}

}  // namespace fieldtrack::daemon
