# fieldtrackd in three libraries, one concern each, and a thin main over them:
#   protocol  wire formats and the control-socket client (no sockets of the daemon, no logging)
#   session   the guided calibration session (pure logic over calib and transforms)
#   service   the daemon proper: config, sockets, store, live path, logging, systemd
add_subdirectory(protocol)
add_subdirectory(session)
add_subdirectory(service)

# fieldtrackd itself: main() over the service (its Daemon, config and logging are internal headers).
# Not in the fuzz build, which has the libraries only (and no program_options).
if(NOT FIELDTRACK_FUZZ)
  add_executable(fieldtrackd main.cpp)
  target_link_libraries(fieldtrackd PRIVATE fieldtrack::service_internal fieldtrack::program_options spdlog::spdlog)
  fieldtrack_target_defaults(fieldtrackd)
endif()
