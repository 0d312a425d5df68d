# Tests of fieldtrack::drivers: pure parsers, clock tracking, and every protocol end to end over a
# pty through the real transport and the simulator (internals via fieldtrack::drivers_internal).
fieldtrack_add_test_suite(test_drivers
  SOURCES test_protocols.cpp test_end_to_end.cpp test_faults.cpp test_clock_tracker.cpp test_replay.cpp test_polled_pairing.cpp
          test_stream_session.cpp test_host_clock.cpp
  LIBS fieldtrack::drivers_internal)
