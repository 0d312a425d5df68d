# The end-to-end demo (tools/demo) in its fast mode, judged from its --json summary.
fieldtrack_add_test_suite(test_demo
  SOURCES test_demo.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_demo fieldtrack-demo fieldtrackd)
