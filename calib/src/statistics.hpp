// The distributions behind the solver's tests of its own fit: the χ² of the global model test and the
// F of the choice between the level and the tilt model. Quantiles come from the regularised
// incomplete gamma and beta functions, inverted by bisection; accurate to about 1e-10 relative, far
// below what a 5 % test needs, and fast enough (a few microseconds) for a solve.
#pragma once

namespace fieldtrack::calib::detail {

/// \brief P(a, x): the regularised lower incomplete gamma function, a > 0, x >= 0.
double regularized_gamma_p(double a, double x);
/// \brief I_x(a, b): the regularised incomplete beta function, a, b > 0, 0 <= x <= 1.
double regularized_beta(double a, double b, double x);

/// \brief The value a χ² variable with \p dof degrees of freedom stays below with probability \p p.
double chi2_quantile(double p, int dof);
/// \brief The value an F(\p d1, \p d2) variable stays below with probability \p p.
double f_quantile(double p, int d1, int d2);

}  // namespace fieldtrack::calib::detail
