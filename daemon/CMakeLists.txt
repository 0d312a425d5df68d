# fieldtrack::daemon: everything of fieldtrackd that is not main(): JSON codecs, and (with the daemon
# issue) the sockets, the live path, the calibration session and the store.
add_library(fieldtrack_daemon
  src/calibration_record.cpp
  src/calibration_store.cpp
  src/control_protocol.cpp
  src/control_server.cpp
  src/json_fields.cpp
  src/solve_json.cpp)
add_library(fieldtrack::daemon ALIAS fieldtrack_daemon)
target_include_directories(fieldtrack_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fieldtrack_daemon PUBLIC fieldtrack::calib PRIVATE nlohmann_json::nlohmann_json)
fieldtrack_target_defaults(fieldtrack_daemon)
