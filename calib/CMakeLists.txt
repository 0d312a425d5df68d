# fieldtrack::calib: the calibration solvers (closed form, least squares, data snooping, predictor).
# Pure math: Eigen and fieldtrack::transforms only; no I/O, no JSON, no logging.
add_library(fieldtrack_calib
  src/observation_model.cpp
  src/closed_form.cpp
  src/determinacy.cpp
  src/least_squares.cpp
  src/seed.cpp
  src/snooping.cpp
  src/validate.cpp
  src/warnings.cpp
  src/solve.cpp
  src/predictor.cpp
  src/format.cpp)
add_library(fieldtrack::calib ALIAS fieldtrack_calib)
target_include_directories(fieldtrack_calib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fieldtrack_calib PUBLIC fieldtrack::transforms Eigen3::Eigen)
fieldtrack_target_defaults(fieldtrack_calib)
