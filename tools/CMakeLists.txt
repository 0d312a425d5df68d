# Executables over the libraries: the operator CLI, and the simulator. The CLI links the protocol
# (wire formats, solve JSON, the control-socket client) and calib, not the daemon's service.
add_subdirectory(launch)  # linked by the demo, the load tool and the tests
add_executable(fieldtrack
  cli/main.cpp
  cli/solve_command.cpp
  cli/verb_support.cpp
  cli/human_output.cpp
  cli/status_command.cpp
  cli/calib_command.cpp
  cli/calibrate_command.cpp
  cli/watch_command.cpp
  cli/stop_signals.cpp)
target_link_libraries(fieldtrack PRIVATE fieldtrack::protocol fieldtrack::calib fieldtrack::program_options fmt::fmt)
fieldtrack_target_defaults(fieldtrack)
# The CLI's views without I/O (watch rows, the calibration map), linked by the CLI and its tests.
add_library(fieldtrack_cli_views STATIC cli/watch_view.cpp cli/calibration_map.cpp)
target_include_directories(fieldtrack_cli_views PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(fieldtrack_cli_views PUBLIC fieldtrack::protocol)
fieldtrack_target_defaults(fieldtrack_cli_views)
target_link_libraries(fieldtrack PRIVATE fieldtrack_cli_views)
add_subdirectory(program_options)
add_subdirectory(sim)
add_subdirectory(demo)
add_subdirectory(soak)  # outside CI: docs/soak.md
