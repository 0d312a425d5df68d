fieldtrack_add_test_suite(test_daemon
  SOURCES test_solve_json.cpp test_calibration_store.cpp
  LIBS fieldtrack::daemon nlohmann_json::nlohmann_json)
