// Quadrature rules on the triangle and the interval: the boundary integral (src/fluid),
// the curved-element geometry (src/geometry) and the wrinkle sections use them.
#pragma once

#include <array>
#include <vector>

namespace capsule::numerics
{

/// A rule on the reference triangle: barycentric points (l0, l1, l2), weights summing to 1.
struct TriangleRule
{
  std::vector<std::array<double, 3>> points;
  std::vector<double> weights;
};

/// Dunavant's degree-5, 7-point rule (Dunavant 1985, Int. J. Numer. Meth. Eng. 21).
const TriangleRule& dunavant7();

/// Dunavant's degree-4, 6-point rule (Dunavant 1985).
const TriangleRule& dunavant6();

/// Collapsed (Duffy) tensor Gauss rule of @p n x @p n points: exact for polynomials of
/// degree 2n - 2 on the triangle (n Gauss points in the collapsed direction carry the
/// extra factor u of the map), any degree by raising n.
TriangleRule collapsed_gauss(int n);

/// Gauss-Legendre rule with @p n points on [0, 1]: (points, weights summing to 1).
std::pair<std::vector<double>, std::vector<double>> gauss_legendre01(int n);

} // namespace capsule::numerics
