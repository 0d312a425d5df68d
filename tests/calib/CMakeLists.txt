fieldtrack_add_test_suite(test_calib
  SOURCES test_observation_model.cpp test_closed_form.cpp test_solve.cpp test_validation.cpp test_snooping.cpp test_monte_carlo.cpp test_predictor.cpp test_allocation.cpp test_model_test.cpp test_sighting_sigma.cpp
  LIBS fieldtrack::calib_internal)
