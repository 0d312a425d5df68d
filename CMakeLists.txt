# fieldtrack: camera-frame target poses to runway field frame, for vehicle-mounted tracking turntables.
cmake_minimum_required(VERSION 3.25)
project(fieldtrack VERSION 0.1.0 DESCRIPTION "Field-frame tracking daemon for turntable-mounted cameras"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# Line tables only (-g1): backtraces, gdb's "where" and sanitizer reports keep file:line, and the
# Asio/nlohmann-heavy units compile about 30 % faster (objects 4x smaller) than with full -g.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# ccache when installed (tools/setup.sh installs it): CI builds a fresh clone twice, and on the same
# machine most units are unchanged since the last run. The base directory makes paths relative to
# this clone, so a clone in another folder hits the same entries.
find_program(FIELDTRACK_CCACHE ccache)
if(FIELDTRACK_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
                                  CCACHE_NOHASHDIR=1 ${FIELDTRACK_CCACHE})
endif()

option(FIELDTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FIELDTRACK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FIELDTRACK_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Only the libFuzzer targets of tests/fuzz/ and the libraries they link, with clang (tools/fuzz.sh).
option(FIELDTRACK_FUZZ "Build the libFuzzer targets (clang) under ASan and UBSan, and nothing else" OFF)

if(FIELDTRACK_SANITIZE OR FIELDTRACK_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FIELDTRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR CMAKE_CXX_COMPILER_VERSION VERSION_LESS 14)
    message(FATAL_ERROR "FIELDTRACK_FUZZ needs clang 14 or later for libFuzzer, got "
                        "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}: configure with "
                        "-DCMAKE_CXX_COMPILER=clang++-14 (tools/fuzz.sh does)")
  endif()
  # Coverage feedback for libFuzzer in every unit; the targets' mains link libFuzzer itself
  # (tests/fuzz/CMakeLists.txt). Assertions stay on: a failed one is a finding too.
  add_compile_options(-fsanitize=fuzzer-no-link)
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1")
endif()

# Every dependency comes from a Debian package (tools/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)            # Asio and CRC are header-only
find_package(Threads REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSERIAL REQUIRED IMPORTED_TARGET libserial)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# Debian's libgeographiclib-dev ships a pkg-config file (its FindGeographicLib.cmake sits outside
# CMake's module path and defines no imported target).
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib>=1.52)
find_package(CLI11 2.1 CONFIG REQUIRED)   # the programs' command lines (fieldtrack::program_options)
find_package(fmt 9 REQUIRED)             # text formatting: calib (privately), the daemon, the programs; spdlog uses it too

# Warnings are errors in project code; dependencies are included as SYSTEM by their imported targets.
function(fieldtrack_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Werror)
endfunction()

# fieldtrack_add_library(<name> SOURCES <files...> [PUBLIC <targets...>] [PRIVATE <targets...>] [INTERNAL])
# The one shape of a project library in <folder>: target fieldtrack_<name>, used as fieldtrack::<name>,
# its API in <folder>/include, its own headers in <folder>/src, the project's warnings. INTERNAL adds
# fieldtrack::<name>_internal for the library's tests and benchmarks: the src/ headers, and the
# PRIVATE dependencies those headers may include.
function(fieldtrack_add_library name)
  cmake_parse_arguments(ARG "INTERNAL" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target fieldtrack_${name})
  add_library(${target} ${ARG_SOURCES})
  add_library(fieldtrack::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  fieldtrack_target_defaults(${target})
  if(ARG_INTERNAL)
    add_library(${target}_internal INTERFACE)
    add_library(fieldtrack::${name}_internal ALIAS ${target}_internal)
    target_include_directories(${target}_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(${target}_internal INTERFACE ${target} ${ARG_PRIVATE})
  endif()
endfunction()

add_subdirectory(transforms)
add_subdirectory(calib)
add_subdirectory(drivers)
add_subdirectory(daemon)
if(FIELDTRACK_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(tools)
add_subdirectory(systemd)   # install layout, systemd unit, Debian package (after the targets it installs)

if(FIELDTRACK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FIELDTRACK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
