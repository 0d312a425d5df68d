# fieldtrack-demo: the README's main job (tools/demo.sh): the real fieldtrackd beside it, driven end to
# end against the pty simulator and a simulated vision system, judged against the simulator's truth.
add_executable(fieldtrack-demo
  main.cpp
  scenario.cpp
  processes.cpp
  console.cpp
  calibration_flow.cpp
  flight.cpp
  summary.cpp
  report.cpp
  ../cli/control_client.cpp)  # the CLI's client of the control socket, the one an operator's verbs use
target_include_directories(fieldtrack-demo PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../cli)
target_link_libraries(fieldtrack-demo PRIVATE fieldtrack::drivers fieldtrack::transforms
                                              nlohmann_json::nlohmann_json Threads::Threads)
fieldtrack_target_defaults(fieldtrack-demo)
add_dependencies(fieldtrack-demo fieldtrackd)  # it runs the daemon built beside it
