fieldtrack_add_test_suite(test_tools
  SOURCES test_program_options.cpp test_cli_solve.cpp test_cli_control.cpp test_cli_calibrate.cpp test_cli_watch.cpp
          test_calibration_map.cpp
  LIBS fieldtrack::transforms fieldtrack::geodesy fieldtrack::service_internal fieldtrack::program_options
       nlohmann_json::nlohmann_json Boost::headers Threads::Threads fieldtrack_cli_views)
add_dependencies(test_tools fieldtrack fieldtrack-sim)
# The load tool's command line is tested here too; it exists only with the benches.
if(FIELDTRACK_BUILD_BENCH)
  add_dependencies(test_tools fieldtrack-load)
  target_compile_definitions(test_tools PRIVATE FIELDTRACK_LOAD_BINARY="$<TARGET_FILE:fieldtrack-load>")
endif()
# The man pages (docs/man) and the bash completion against each program's --help.
add_test(NAME CliHelpMatchesManPagesAndCompletion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_help_docs.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE_DIR:fieldtrack>)
