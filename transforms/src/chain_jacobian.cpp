// Jacobians of the live chain's point: p_G = t + Rz(h)·Ry(ty)·Rx(tx) · Rz(a)·Rx(b − index) · q,
// q = T_E_C · p_C. Each rotation's derivative is its axis crossed into what it rotates:
// d/dθ (R(θ)·v) = e × (R(θ)·v) for R about e.
#include "fieldtrack/transforms/chain_jacobian.hpp"

#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::transforms {

PointJacobians point_jacobians(const FieldChain& chain, AzEl encoder, const Eigen::Vector3d& p_C) {
  const StationPose& s = chain.station;
  const AzEl angles = true_angles(s, encoder);
  const Eigen::Vector3d e_x = Eigen::Vector3d::UnitX(), e_y = Eigen::Vector3d::UnitY(),
                        e_z = Eigen::Vector3d::UnitZ();

  const Eigen::Vector3d q = chain.T_E_C.apply(p_C);        // the point in E
  const Eigen::Vector3d w = Rx(angles.elevation_rad) * q;  // after the elevation axis
  const Eigen::Matrix3d R_R_E = T_R_E(angles).rotation();
  const Eigen::Vector3d u = R_R_E * q;  // the point in R, from R's origin
  const Eigen::Matrix3d& R_G_R = chain.T_G_R.rotation();
  const Eigen::Vector3d v = R_G_R * u;  // the same, in G's axes

  PointJacobians j;
  j.station.setZero();
  j.station.leftCols<3>().setIdentity();
  j.station.col(3) = e_z.cross(v);
  const Eigen::Matrix3d R_z = Rz(s.heading_rad), R_y = Ry(s.tilt_y_rad), R_x = Rx(s.tilt_x_rad);
  const Eigen::Vector3d after_x = R_x * u;
  j.station.col(4) = R_z * R_y * e_x.cross(after_x);
  j.station.col(5) = R_z * e_y.cross(R_y * after_x);

  j.encoder.col(0) = R_G_R * e_z.cross(u);
  j.encoder.col(1) = R_G_R * Rz(angles.azimuth_rad) * e_x.cross(w);
  j.station.col(6) = -j.encoder.col(1);  // the encoder reads true elevation + index

  j.camera = R_G_R * R_R_E * chain.T_E_C.rotation();
  return j;
}

}  // namespace fieldtrack::transforms
