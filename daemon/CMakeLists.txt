# fieldtrack::daemon: everything of fieldtrackd that is not main(): JSON codecs, and (with the daemon
# issue) the sockets, the live path, the calibration session and the store.
add_library(fieldtrack_daemon
  src/calibration_service.cpp
  src/calibration_session.cpp src/stationarity.cpp
  src/calibration_record.cpp
  src/calibration_store.cpp
  src/control_protocol.cpp
  src/control_server.cpp
  src/config.cpp
  src/daemon.cpp
  src/logging.cpp
  src/json_fields.cpp
  src/live_path.cpp
  src/flat_object_reader.cpp
  src/message_decode.cpp
  src/message_encode.cpp
  src/peer.cpp
  src/pose_receiver.cpp
  src/service_notifier.cpp
  src/session_json.cpp
  src/siphash.cpp
  src/subscriptions.cpp
  src/track_publisher.cpp
  src/udp_config.cpp
  src/watch_cookie.cpp
  src/solve_json.cpp)
add_library(fieldtrack::daemon ALIAS fieldtrack_daemon)
target_include_directories(fieldtrack_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fieldtrack_daemon PUBLIC fieldtrack::calib fieldtrack::drivers PRIVATE nlohmann_json::nlohmann_json)
# The UDP data path (pose_receiver, track_publisher): Asio stays out of the public headers.
target_link_libraries(fieldtrack_daemon PRIVATE Boost::headers Threads::Threads spdlog::spdlog PkgConfig::LIBSYSTEMD)
target_compile_definitions(fieldtrack_daemon PRIVATE FIELDTRACK_VERSION="${PROJECT_VERSION}")
fieldtrack_target_defaults(fieldtrack_daemon)

# fieldtrackd itself: main() over the library. It includes the library's internal headers (src/).
add_executable(fieldtrackd main.cpp)
target_include_directories(fieldtrackd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fieldtrackd PRIVATE fieldtrack::daemon Boost::headers spdlog::spdlog nlohmann_json::nlohmann_json)
fieldtrack_target_defaults(fieldtrackd)
