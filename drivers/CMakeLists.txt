# fieldtrack::drivers: serial transport, turntable protocols, simulator. Public API in
# include/fieldtrack/drivers/ (driver, config, sample, simulator); protocols, sessions and the
# transport stay in src/, reached by the drivers' own tests and benchmarks through
# fieldtrack::drivers_internal. Asio and libserial are PRIVATE: the public headers only
# forward-declare boost::asio::io_context.
#
# The byte-level half (config, the protocol table, parsers, sessions, clock tracking, and the
# simulated devices the table names: no I/O) is listed apart: the fuzz build (FIELDTRACK_FUZZ)
# builds the library from it alone, which keeps its cold build short.
set(byte_sources
    src/config.cpp
    src/host_clock.cpp
    src/clock_tracker.cpp
    src/protocols.cpp
    src/frame_scanner.cpp
    src/pelco_d.cpp
    src/flir_ptu.cpp
    src/stream_protocol.cpp
    src/pelco_session.cpp
    src/flir_session.cpp
    src/stream_session.cpp
    src/sim_motion.cpp
    src/sim_faults.cpp
    src/pelco_device.cpp
    src/flir_device.cpp
    src/stream_device.cpp)
set(io_sources
    src/realtime_step_watcher.cpp
    src/serial_transport.cpp
    src/driver.cpp
    src/pty_pair.cpp
    src/pty_link.cpp
    src/sim_line.cpp
    src/simulator.cpp)
if(FIELDTRACK_FUZZ)
  set(io_sources)
endif()
fieldtrack_add_library(drivers INTERNAL
  SOURCES ${byte_sources} ${io_sources}
  PUBLIC fieldtrack::transforms
  PRIVATE Boost::boost PkgConfig::LIBSERIAL spdlog::spdlog Threads::Threads util)
