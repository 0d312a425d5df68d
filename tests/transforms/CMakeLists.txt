fieldtrack_add_test_suite(test_transforms
  SOURCES test_angles.cpp test_turntable.cpp test_station.cpp test_chain.cpp test_chain_jacobian.cpp test_track_covariance.cpp test_encoder_history.cpp
  LIBS fieldtrack::transforms)
