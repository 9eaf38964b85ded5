#include "numerics/quadrature.h"

#include <cmath>
#include <stdexcept>

namespace capsule::numerics
{

const TriangleRule& dunavant7()
{
  static const TriangleRule rule = []
  {
    TriangleRule r;
    const double a1 = 0.059715871789770, b1 = 0.470142064105115,
                 w1 = 0.132394152788506;
    const double a2 = 0.797426985353087, b2 = 0.101286507323456,
                 w2 = 0.125939180544827;
    r.points = {{1.0 / 3, 1.0 / 3, 1.0 / 3}, {a1, b1, b1}, {b1, a1, b1}, {b1, b1, a1},
                {a2, b2, b2}, {b2, a2, b2}, {b2, b2, a2}};
    r.weights = {0.225, w1, w1, w1, w2, w2, w2};
    return r;
  }();
  return rule;
}

const TriangleRule& dunavant6()
{
  static const TriangleRule rule = []
  {
    TriangleRule r;
    const double a = 0.445948490915965, wa = 0.223381589678011;
    const double b = 0.091576213509771, wb = 0.109951743655322;
    r.points = {{1 - 2 * a, a, a}, {a, 1 - 2 * a, a}, {a, a, 1 - 2 * a},
                {1 - 2 * b, b, b}, {b, 1 - 2 * b, b}, {b, b, 1 - 2 * b}};
    r.weights = {wa, wa, wa, wb, wb, wb};
    return r;
  }();
  return rule;
}

TriangleRule collapsed_gauss(int n)
{
  // (l1, l2) = (u (1 - v), u v), dA = u du dv on the triangle of area 1/2.
  const auto [x, w] = gauss_legendre01(n);
  TriangleRule r;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
    {
      const double u = x[i], v = x[j];
      r.points.push_back({1 - u, u * (1 - v), u * v});
      r.weights.push_back(2 * w[i] * w[j] * u);
    }
  return r;
}

std::pair<std::vector<double>, std::vector<double>> gauss_legendre01(int n)
{
  if (n < 1 || n > 64)
    throw std::invalid_argument("gauss_legendre01: n must be in [1, 64]");
  std::vector<double> x(n), w(n);
  for (int i = 0; i < n; ++i)
  {
    // Newton on P_n starting from the Chebyshev-like guess.
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it)
    {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k)
      {
        double p2 = ((2.0 * k - 1) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1)
        p1 = z, p0 = 1;
      dp = n * (z * p1 - p0) / (z * z - 1);
      double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15)
        break;
    }
    x[i] = 0.5 * (1 - z);
    w[i] = 1.0 / ((1 - z * z) * dp * dp); // = (2/((1-z^2) P'^2)) / 2
  }
  return {x, w};
}

} // namespace capsule::numerics
