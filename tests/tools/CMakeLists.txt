fieldtrack_add_test_suite(test_tools
  SOURCES test_cli_solve.cpp
  LIBS fieldtrack::transforms nlohmann_json::nlohmann_json)
add_dependencies(test_tools fieldtrack)
