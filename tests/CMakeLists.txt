# One GoogleTest executable per library, registered with CTest through fieldtrack_add_test_suite.
include(GoogleTest)

# fieldtrack_add_test_suite(<name> SOURCES <files...> LIBS <targets...>)
function(fieldtrack_add_test_suite name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} fieldtrack::test_support GTest::gtest GTest::gmock
                                        GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  fieldtrack_target_defaults(${name})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(support)
add_subdirectory(transforms)
add_subdirectory(geodesy)
add_subdirectory(calib)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(integration)
add_subdirectory(demo)
add_subdirectory(fuzz)   # the fuzz targets linked with a replay main: their corpora in ctest
