#include "surface_teleop/estimation/chi_square.h"

#include <cmath>
#include <limits>

namespace surface_teleop
{
namespace estimation
{
namespace
{
// Regularized lower incomplete gamma P(a, x): its power series converges fast below a + 1,
// the continued fraction of the complement Q above (Abramowitz & Stegun 6.5.29 and 6.5.31).
double lowerRegularizedGamma(double a, double x)
{
  if (x <= 0.0)
    return 0.0;
  const double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0)
  {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 1000; ++n)
    {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-15)
        break;
    }
    return sum * std::exp(log_prefactor);
  }
  // Modified Lentz evaluation of Q(a, x)'s continued fraction.
  const double tiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / tiny;
  double d = 1.0 / b;
  double h = d;
  for (int n = 1; n < 1000; ++n)
  {
    const double an = -n * (n - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny)
      d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny)
      c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15)
      break;
  }
  return 1.0 - std::exp(log_prefactor) * h;
}
}  // namespace

double chiSquareCdf(double x, int dof)
{
  return lowerRegularizedGamma(0.5 * dof, 0.5 * x);
}

double chiSquareQuantile(double probability, int dof)
{
  if (!(probability > 0.0 && probability < 1.0) || dof < 1)
    return std::numeric_limits<double>::quiet_NaN();
  // The CDF is monotonic: bracket, then bisect.
  double low = 0.0;
  double high = dof + 10.0;
  while (chiSquareCdf(high, dof) < probability)
    high *= 2.0;
  for (int i = 0; i < 200 && high - low > 1e-10 * high; ++i)
  {
    const double mid = 0.5 * (low + high);
    if (chiSquareCdf(mid, dof) < probability)
      low = mid;
    else
      high = mid;
  }
  return 0.5 * (low + high);
}

}  // namespace estimation
}  // namespace surface_teleop
