// Central-difference Jacobian of any vector function of an Eigen vector: the one generic helper every
// analytic Jacobian in the tests is checked against (manif's evalComposeJac idea).
#pragma once

#include <Eigen/Core>

namespace fieldtrack::test {

/// \brief d f / d x at \p x by central differences, column k = (f(x + h·e_k) − f(x − h·e_k)) / 2h.
/// \param f   callable taking an Eigen vector of x's type and returning an Eigen column vector; to check
///            an angle, let f return its difference to a reference, wrapped, so a ±pi jump cannot occur.
/// \param x   the linearisation point.
/// \param step h, the same in every coordinate (pick it for the coordinates' units).
template <typename F, typename Vector>
Eigen::MatrixXd numeric_jacobian(F&& f, const Vector& x, double step = 1e-6) {
  using Point = Eigen::Matrix<double, Eigen::Dynamic, 1>;
  const Point x0 = x;
  const Eigen::VectorXd f0 = f(Vector(x0));
  Eigen::MatrixXd jacobian(f0.size(), x0.size());
  for (Eigen::Index k = 0; k < x0.size(); ++k) {
    Point plus = x0, minus = x0;
    plus(k) += step;
    minus(k) -= step;
    const Eigen::VectorXd f_plus = f(Vector(plus));
    const Eigen::VectorXd f_minus = f(Vector(minus));
    jacobian.col(k) = (f_plus - f_minus) / (2.0 * step);
  }
  return jacobian;
}

}  // namespace fieldtrack::test
