# fieldtrack::transforms: frames, rigid transforms, turntable kinematics, the observation model. Eigen only.
fieldtrack_add_library(transforms
  SOURCES
    src/rigid_transform.cpp
    src/turntable.cpp
    src/station.cpp
    src/chain.cpp
    src/encoder_history.cpp
    src/chain_jacobian.cpp
    src/track_covariance.cpp
  PUBLIC Eigen3::Eigen)
add_subdirectory(geodesy)
