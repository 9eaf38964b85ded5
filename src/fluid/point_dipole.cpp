#include "fluid/point_dipole.h"

#include <cmath>
#include <stdexcept>

namespace capsule::fluid
{

std::array<double, 9> load_first_moment(std::span<const double> x,
                                        std::span<const std::int32_t> tri,
                                        std::span<const double> q, const numerics::Vec3& c)
{
  if (x.size() % 3 || tri.size() % 3 || q.size() != x.size())
    throw std::invalid_argument("load_first_moment: x and q need 3 entries per node, tri 3 per triangle");
  std::array<double, 9> D{};
  for (std::size_t e = 0; e < tri.size() / 3; ++e)
  {
    const std::int32_t* t = &tri[3 * e];
    numerics::Vec3 X[3];
    for (int a = 0; a < 3; ++a)
      for (int d = 0; d < 3; ++d)
        X[a][d] = x[3 * t[a] + d] - c[d];
    const double area = 0.5 * numerics::norm(numerics::cross(numerics::sub(X[1], X[0]),
                                                               numerics::sub(X[2], X[0])));
    // int phi_a phi_b dS = area (1 + delta_ab) / 12 on a flat triangle.
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
      {
        const double m = area * (a == b ? 2.0 : 1.0) / 12.0;
        for (int j = 0; j < 3; ++j)
          for (int k = 0; k < 3; ++k)
            D[3 * j + k] += m * q[3 * t[a] + j] * X[b][k];
      }
  }
  return D;
}

numerics::Vec3 point_dipole_velocity(const std::array<double, 9>& D, const numerics::Vec3& c,
                                     const numerics::Vec3& x, double mu)
{
  const numerics::Vec3 r = numerics::sub(x, c);
  const double rn = numerics::norm(r);
  if (!(rn > 0))
    throw std::invalid_argument("point_dipole_velocity: the point is at the dipole");
  const double ir3 = 1 / (rn * rn * rn), ir5 = ir3 / (rn * rn);
  // d/dy_k = -d/dr_k; dG_ij/dr_k = -delta_ij r_k/r^3 + (delta_ik r_j + delta_jk r_i)/r^3
  // - 3 r_i r_j r_k/r^5.
  numerics::Vec3 u{0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
      {
        const double dG = -(i == j ? r[k] : 0.0) * ir3
                          + ((i == k ? r[j] : 0.0) + (j == k ? r[i] : 0.0)) * ir3
                          - 3 * r[i] * r[j] * r[k] * ir5;
        u[i] += 1.0 / (8 * M_PI * mu) * D[3 * j + k] * dG;
      }
  return u;
}

} // namespace capsule::fluid
