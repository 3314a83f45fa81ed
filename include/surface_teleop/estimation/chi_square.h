// Chi-square quantiles for the innovation gates of the estimator: a measurement whose squared
// Mahalanobis distance exceeds the quantile of its dimension is an outlier. Thread-safe.
#pragma once

namespace surface_teleop
{
namespace estimation
{
// x such that P(X <= x) = probability for X ~ chi-square with `dof` degrees of freedom.
// probability in (0, 1), dof >= 1; accurate to 1e-9 relative.
double chiSquareQuantile(double probability, int dof);

// P(X <= x) for X ~ chi-square(dof): the regularized lower incomplete gamma P(dof/2, x/2).
double chiSquareCdf(double x, int dof);

}  // namespace estimation
}  // namespace surface_teleop
