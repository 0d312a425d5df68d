# Soak and fault programs (docs/soak.md): long runs against the real fieldtrackd that CI does not
# run: they take minutes and measure this machine. Built with the rest so that they keep compiling;
# the binaries go to build/soak/. Each takes a count, so a short run is possible.
add_library(fieldtrack_soak_rig STATIC rig.cpp)
target_include_directories(fieldtrack_soak_rig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fieldtrack_soak_rig PUBLIC fieldtrack::launch fieldtrack::drivers fieldtrack::protocol
                                                 fieldtrack::program_options nlohmann_json::nlohmann_json fmt::fmt
                                                 Threads::Threads)
fieldtrack_target_defaults(fieldtrack_soak_rig)

function(fieldtrack_add_soak name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE fieldtrack_soak_rig ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/soak)
  fieldtrack_target_defaults(${name})
endfunction()

fieldtrack_add_soak(fieldtrack-soak-unplug SOURCES unplug_soak.cpp)
fieldtrack_add_soak(fieldtrack-soak-malformed SOURCES malformed_soak.cpp)
fieldtrack_add_soak(fieldtrack-soak-sigkill SOURCES sigkill_soak.cpp LIBS fieldtrack::service)
# The store driven directly, for power_cut.py: only the store's code, no daemon, no simulator.
add_executable(fieldtrack-soak-store store_tool.cpp)
target_link_libraries(fieldtrack-soak-store PRIVATE fieldtrack::service fieldtrack::protocol fieldtrack::calib
                                                    fieldtrack::program_options nlohmann_json::nlohmann_json)
set_target_properties(fieldtrack-soak-store PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/soak)
fieldtrack_target_defaults(fieldtrack-soak-store)
