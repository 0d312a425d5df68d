# fieldtrackd end to end: the real daemon binary as a child process, the simulated turntable on a
# pty, real UDP and Unix sockets on loopback.
fieldtrack_add_test_suite(test_integration
  SOURCES test_calibrate_and_track.cpp test_time_alignment.cpp test_persistence.cpp test_robustness.cpp test_service.cpp
          test_no_argument_commands.cpp test_pose_wait.cpp test_status_pointing.cpp
  LIBS fieldtrack::service fieldtrack::protocol fieldtrack::drivers fieldtrack::transforms nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(test_integration fieldtrackd)
