fieldtrack_add_test_suite(test_calib
  SOURCES test_observation_model.cpp
  LIBS fieldtrack::calib)
