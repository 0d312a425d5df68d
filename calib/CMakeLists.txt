# fieldtrack::calib: the calibration solvers (closed form, least squares, data snooping, predictor).
# Pure math: its interface is Eigen and fieldtrack::transforms only; no I/O, no JSON, no logging. fmt
# builds its error and warning texts, privately: no calib header names it.
fieldtrack_add_library(calib
  SOURCES
    src/observation_model.cpp
    src/closed_form.cpp
    src/determinacy.cpp
    src/least_squares.cpp
    src/seed.cpp
    src/snooping.cpp
    src/statistics.cpp
    src/model_test.cpp
    src/validate.cpp
    src/warnings.cpp
    src/solve.cpp
    src/predictor.cpp
  PUBLIC fieldtrack::transforms Eigen3::Eigen
  PRIVATE fmt::fmt
  INTERNAL)
