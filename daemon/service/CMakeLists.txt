# fieldtrack::service: everything of fieldtrackd that is not main(): the config, the UDP endpoints and
# subscriptions, the control server, the calibration store and its record codec, the calibration
# service over the session, the live path, logging, sd_notify and the Daemon that ties them to one
# io_context. Public: the calibration store (the persistence tests read its files); the rest is in
# src/, reached by fieldtrackd and the tests through fieldtrack::service_internal. Asio, spdlog and
# systemd stay PRIVATE.
#
# The units that read text from outside and need no socket (the record codec, the config and the
# ranges it checks, the log escaping) are listed apart: the fuzz build (FIELDTRACK_FUZZ) builds the
# library from them alone, which keeps its cold build short.
set(text_sources
    src/calibration_record.cpp
    src/config.cpp
    src/control_config.cpp
    src/live_path.cpp
    src/logging.cpp
    src/udp_config.cpp)
set(io_sources
    src/calibration_service.cpp
    src/calibration_store.cpp
    src/control_server.cpp
    src/daemon.cpp
    src/peer.cpp
    src/pose_receiver.cpp
    src/service_notifier.cpp
    src/session_json.cpp
    src/siphash.cpp
    src/subscriptions.cpp
    src/track_publisher.cpp
    src/watch_cookie.cpp)
if(FIELDTRACK_FUZZ)
  set(io_sources)
endif()
fieldtrack_add_library(service INTERNAL
  SOURCES ${text_sources} ${io_sources}
  PUBLIC fieldtrack::calib
  PRIVATE fieldtrack::protocol fieldtrack::session fieldtrack::drivers fieldtrack::transforms
          nlohmann_json::nlohmann_json Boost::headers Threads::Threads spdlog::spdlog PkgConfig::LIBSYSTEMD)
target_compile_definitions(fieldtrack_service PRIVATE FIELDTRACK_VERSION="${PROJECT_VERSION}")
