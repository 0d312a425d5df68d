# The fuzz targets (docs/testing.md): one LLVMFuzzerTestOneInput for each parser of outside bytes,
# each checking its invariants with FUZZ_CHECK. Two builds of the same source:
# - with -DFIELDTRACK_FUZZ=ON (clang, tools/fuzz.sh): linked with libFuzzer, under ASan and UBSan;
# - in the normal build: linked with replay_main.cpp, and registered in ctest to replay the
#   target's regressions/ (every input that once broke it) and corpus/ (its seeds) directories, so
#   that no clang is needed to keep a fixed finding fixed.
# The binaries are build/fuzz/fuzz_<name> either way.
if(NOT FIELDTRACK_FUZZ)
  add_library(fieldtrack_fuzz_replay OBJECT replay_main.cpp)
  fieldtrack_target_defaults(fieldtrack_fuzz_replay)
endif()

# fieldtrack_add_fuzz_target(<name> LIBS <targets...>): tests/fuzz/fuzz_<name>.cpp.
function(fieldtrack_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} fuzz_${name}.cpp)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  fieldtrack_target_defaults(${target})
  if(FIELDTRACK_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    return()
  endif()
  target_link_libraries(${target} PRIVATE fieldtrack_fuzz_replay)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(PREPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME fuzz_replay.${name} COMMAND ${target} ${inputs})
  set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 300)
endfunction()

fieldtrack_add_fuzz_target(pelco_parser LIBS fieldtrack::drivers_internal)
fieldtrack_add_fuzz_target(flir_parser LIBS fieldtrack::drivers_internal)
fieldtrack_add_fuzz_target(stream_parser LIBS fieldtrack::drivers_internal)
fieldtrack_add_fuzz_target(pelco_session LIBS fieldtrack::drivers_internal)
fieldtrack_add_fuzz_target(flir_session LIBS fieldtrack::drivers_internal)
fieldtrack_add_fuzz_target(stream_session LIBS fieldtrack::drivers_internal)
fieldtrack_add_fuzz_target(datagram LIBS fieldtrack::protocol fieldtrack::service_internal)
fieldtrack_add_fuzz_target(control_request LIBS fieldtrack::protocol)
fieldtrack_add_fuzz_target(config LIBS fieldtrack::service_internal)
fieldtrack_add_fuzz_target(solve_problem LIBS fieldtrack::protocol fieldtrack::calib)
fieldtrack_add_fuzz_target(calibration_record LIBS fieldtrack::service)
