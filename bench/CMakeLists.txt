# Google Benchmark programs; not part of the tests. Run e.g. build/bench/bench_calib.
function(fieldtrack_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
  fieldtrack_target_defaults(${name})
endfunction()

fieldtrack_add_bench(bench_transforms SOURCES bench_transforms.cpp LIBS fieldtrack::transforms)
fieldtrack_add_bench(bench_calib SOURCES bench_calib.cpp LIBS fieldtrack::calib)
fieldtrack_add_bench(bench_drivers SOURCES bench_drivers.cpp LIBS fieldtrack::drivers_internal)
fieldtrack_add_bench(bench_daemon SOURCES bench_daemon.cpp LIBS fieldtrack::protocol fieldtrack::service_internal)

# fieldtrack-load: fieldtrackd's POSE -> TRACK latency, loss and memory figures (bench/README.md).
add_executable(fieldtrack-load load/main.cpp load/load_step.cpp load/system_under_test.cpp)
target_link_libraries(fieldtrack-load PRIVATE fieldtrack::launch fieldtrack::protocol fieldtrack::drivers
                                              fieldtrack::program_options nlohmann_json::nlohmann_json
                                              Threads::Threads)
set_target_properties(fieldtrack-load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
fieldtrack_target_defaults(fieldtrack-load)
# A smoke test of the tool and the daemon together; it asserts matching and sequence numbers, never timing.
if(FIELDTRACK_BUILD_TESTS AND TARGET fieldtrackd)
  add_test(NAME LoadSmoke COMMAND fieldtrack-load --daemon $<TARGET_FILE:fieldtrackd> --rate 200 --duration 2
                                  --warm-up 0 --check)
  set_tests_properties(LoadSmoke PROPERTIES TIMEOUT 120)
endif()

# The clock tracker's mapping error against stall length on a replayed stream; prints a table
# (docs/drivers.md, "Time stamps").
add_executable(bench_clock_replay bench_clock_replay.cpp)
target_link_libraries(bench_clock_replay PRIVATE fieldtrack::drivers_internal)
set_target_properties(bench_clock_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
fieldtrack_target_defaults(bench_clock_replay)

# The fraction of TRACKs that are not ok at 1 kHz, with and without busy loops beside it; prints a
# table (docs/drivers.md, "Time stamps").
add_executable(bench_link_status bench_link_status.cpp)
target_link_libraries(bench_link_status PRIVATE fieldtrack::service_internal Threads::Threads)
set_target_properties(bench_link_status PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
fieldtrack_target_defaults(bench_link_status)
