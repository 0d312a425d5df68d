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
fieldtrack_add_bench(bench_daemon SOURCES bench_daemon.cpp LIBS fieldtrack::daemon)
