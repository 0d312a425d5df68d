# Executables over the libraries: the operator CLI, and the simulator.
add_executable(fieldtrack
  cli/main.cpp
  cli/solve_command.cpp)
target_link_libraries(fieldtrack PRIVATE fieldtrack::daemon)
fieldtrack_target_defaults(fieldtrack)
add_subdirectory(sim)
