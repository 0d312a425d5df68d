// Jacobians of the live chain's point: p_G = t + Rz(h)·Ry(ty)·Rx(tx) · Rz(a)·Rx(b − index) · q,
// q = T_E_C · p_C. Each rotation's derivative is its axis crossed into what it rotates:
// d/dθ (R(θ)·v) = e × (R(θ)·v) for R about e.
#include "fieldtrack/transforms/chain_jacobian.hpp"

#include <cmath>

namespace fieldtrack::transforms {

PointJacobians point_jacobians(const FieldChain& chain, AzEl encoder, const Eigen::Vector3d& p_C) {
  const AzEl angles = true_angles(chain.station, encoder);
  const double ca = std::cos(angles.azimuth_rad), sa = std::sin(angles.azimuth_rad);
  const double cb = std::cos(angles.elevation_rad), sb = std::sin(angles.elevation_rad);
  const Eigen::Vector3d e_x = Eigen::Vector3d::UnitX(), e_y = Eigen::Vector3d::UnitY(),
                        e_z = Eigen::Vector3d::UnitZ();

  const Eigen::Vector3d q = chain.T_E_C.apply(p_C);                                  // the point in E
  const Eigen::Vector3d w(q.x(), cb * q.y() - sb * q.z(), sb * q.y() + cb * q.z());  // Rx(b)·q
  const Eigen::Vector3d u(ca * w.x() - sa * w.y(), sa * w.x() + ca * w.y(), w.z());  // Rz(a)·w, in R
  const Eigen::Matrix3d& R_G_R = chain.T_G_R.rotation();
  const Eigen::Vector3d v = R_G_R * u;  // the same, in G's axes

  PointJacobians j;
  j.station.setZero();
  j.station.leftCols<3>().setIdentity();
  j.station.col(3) = e_z.cross(v);
  // Rx(tilt_x)·u = (Rz·Ry)ᵀ·v and Ry(tilt_y)·Rx(tilt_x)·u = Rzᵀ·v: no angle is evaluated again.
  j.station.col(4) = chain.R_heading_tilt_y * e_x.cross(chain.R_heading_tilt_y.transpose() * v);
  j.station.col(5) = chain.R_heading * e_y.cross(chain.R_heading.transpose() * v);

  j.encoder.col(0) = R_G_R * e_z.cross(u);
  const Eigen::Vector3d dw = e_x.cross(w);  // d(Rx(b)·q)/db
  j.encoder.col(1) = R_G_R * Eigen::Vector3d(ca * dw.x() - sa * dw.y(), sa * dw.x() + ca * dw.y(), dw.z());
  j.station.col(6) = -j.encoder.col(1);  // the encoder reads true elevation + index

  Eigen::Matrix3d R_R_E;
  R_R_E << ca, -sa * cb, sa * sb, sa, ca * cb, -ca * sb, 0.0, sb, cb;
  j.camera = R_G_R * R_R_E * chain.T_E_C.rotation();
  return j;
}

}  // namespace fieldtrack::transforms
