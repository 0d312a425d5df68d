fieldtrack_add_test_suite(test_daemon
  SOURCES test_calibration_session.cpp test_solve_json.cpp test_live_path.cpp test_track_nees.cpp test_config.cpp test_calibration_store.cpp test_control_server.cpp test_logging.cpp test_messages.cpp test_subscriptions.cpp test_udp_path.cpp test_link_integrity.cpp test_pose_wait.cpp
  LIBS fieldtrack::protocol fieldtrack::geodesy fieldtrack::session fieldtrack::service_internal nlohmann_json::nlohmann_json
       Boost::headers Threads::Threads)
