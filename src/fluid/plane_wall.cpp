#include "fluid/plane_wall.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace capsule::fluid
{
namespace
{
void check_wall(const PlaneWall& wall)
{
  if (wall.normal_axis < 0 || wall.normal_axis > 2 || !std::isfinite(wall.position))
    throw std::invalid_argument("plane wall: normal_axis must be 0, 1 or 2 and the position finite");
}

/// The image tensor in wall coordinates: axis 2 the normal, the wall at 0, the source at
/// height h over it, R = x - y* (y* the mirror point).
void image_in_wall_frame(const double R[3], double h, double W[3][3])
{
  const double R2 = R[0] * R[0] + R[1] * R[1] + R[2] * R[2];
  const double iR = 1.0 / std::sqrt(R2), iR3 = iR * iR * iR, iR5 = iR3 * iR * iR;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
    {
      const double dij = i == j ? 1.0 : 0.0, di3 = i == 2 ? 1.0 : 0.0, dj3 = j == 2 ? 1.0 : 0.0;
      // -S(R), the mirror Stokeslet
      const double mirror = -(dij * iR + R[i] * R[j] * iR3);
      // d/dR_j [h R_i/R^3 - delta_i3/R - R_i R_3/R^3]
      const double dA = h * (dij * iR3 - 3.0 * R[i] * R[j] * iR5) + di3 * R[j] * iR3
                        - (dij * R[2] + R[i] * dj3) * iR3 + 3.0 * R[i] * R[2] * R[j] * iR5;
      W[i][j] = mirror + 2.0 * h * (j == 2 ? -1.0 : 1.0) * dA;
    }
}

/// out = W f in wall coordinates (image_in_wall_frame times f, without the matrix):
/// -(f/R + R (R.f)/R^3) + 2h sum_j s_j f_j dA_i/dR_j.
inline void image_times_force(const double R[3], double h, const double f[3], double out[3])
{
  const double R2 = R[0] * R[0] + R[1] * R[1] + R[2] * R[2];
  const double iR = 1.0 / std::sqrt(R2), iR3 = iR * iR * iR, iR5 = iR3 * iR * iR;
  const double g[3] = {f[0], f[1], -f[2]}; // s_j f_j
  const double Rf = R[0] * f[0] + R[1] * f[1] + R[2] * f[2];
  const double Rg = R[0] * g[0] + R[1] * g[1] + R[2] * g[2];
  for (int i = 0; i < 3; ++i)
  {
    const double dA = h * (g[i] * iR3 - 3.0 * R[i] * Rg * iR5) + (i == 2 ? Rg * iR3 : 0.0)
                      - (g[i] * R[2] + R[i] * g[2]) * iR3 + 3.0 * R[i] * R[2] * Rg * iR5;
    out[i] = -(f[i] * iR + R[i] * Rf * iR3) + 2.0 * h * dA;
  }
}
} // namespace

std::array<double, 9> blake_image_tensor(const numerics::Vec3& x, const numerics::Vec3& y,
                                         const PlaneWall& wall)
{
  check_wall(wall);
  const int a = wall.normal_axis;
  // Wall frame: components (t1, t2, n) = (a+1, a+2, a) mod 3, a rotation of the axes.
  const int ax[3] = {(a + 1) % 3, (a + 2) % 3, a};
  const double h = y[a] - wall.position;
  if (!(h > 0))
    throw std::invalid_argument("plane wall: a source point at height " + std::to_string(h)
                                + " is not above the wall");
  double R[3], W[3][3];
  for (int k = 0; k < 3; ++k)
    R[k] = x[ax[k]] - y[ax[k]];
  R[2] = (x[a] - wall.position) + h; // x - y*, y* = y mirrored in the wall
  image_in_wall_frame(R, h, W);
  std::array<double, 9> out{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out[3 * ax[i] + ax[j]] = W[i][j];
  return out;
}

double distance_to_wall(std::span<const double> x, const PlaneWall& wall)
{
  check_wall(wall);
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 2 < x.size(); i += 3)
    d = std::min(d, x[i + wall.normal_axis] - wall.position);
  return d;
}

void add_plane_wall_velocity(std::span<const double> x, std::span<const std::int32_t> tri,
                             std::span<const double> q, double mu, const PlaneWall& wall,
                             std::span<double> v, const PlaneWallOptions& opt)
{
  const FarRule rule = opt.rule;
  check_wall(wall);
  const std::size_t n = x.size() / 3;
  if (x.size() % 3 || tri.size() % 3 || q.size() != x.size() || v.size() != x.size())
    throw std::invalid_argument("plane wall: x, q and v need 3 entries per node, tri 3 per triangle");
  if (!(mu > 0))
    throw std::invalid_argument("plane wall: the viscosity must be positive");
  if (!(opt.near_wall_factor > 0) || opt.max_levels < 0 || opt.max_levels > 8)
    throw std::invalid_argument("plane wall: near_wall_factor must be positive, max_levels in [0, 8]");
  const std::size_t target_end = std::min(opt.target_end, n);
  if (opt.target_begin > target_end)
    throw std::invalid_argument("plane wall: the target range is empty or reversed");
  for (auto t : tri)
    if (t < 0 || static_cast<std::size_t>(t) >= n)
      throw std::invalid_argument("plane wall: a triangle names a node that does not exist");
  if (n > 0 && !(distance_to_wall(x, wall) > 0))
    throw std::invalid_argument("plane wall: a node is not above the wall");
  // The source points: the interior rule on every flat triangle (or on its pieces near the
  // wall), q linear on it, weight w = area * rule weight, carrying w q(y); kept in wall
  // coordinates (axes (a+1, a+2, a) mod 3, heights over the wall).
  const int a = wall.normal_axis;
  const int ax[3] = {(a + 1) % 3, (a + 2) % 3, a};
  const auto& rule_points = interior_rule(rule);
  const std::size_t np = rule_points.weights.size();
  const std::size_t ne = tri.size() / 3;
  std::vector<std::array<double, 3>> py, pf;
  py.reserve(ne * np), pf.reserve(ne * np);
  // A flat piece with corners X (wall frame), loads Q: the rule's points, or its four
  // halves when it is wider than near_wall_factor times its lowest corner's height (W on
  // it is then not smooth at the piece's scale: its singularity, the mirror of the nearest
  // source point, is as close as that height).
  struct Piece
  {
    std::array<double, 3> X[3], Q[3];
    int level;
  };
  std::vector<Piece> stack;
  for (std::size_t e = 0; e < ne; ++e)
  {
    const std::int32_t* t = &tri[3 * e];
    Piece top{};
    top.level = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k)
      {
        top.X[c][k] = x[3 * t[c] + ax[k]] - (k == 2 ? wall.position : 0.0);
        top.Q[c][k] = q[3 * t[c] + ax[k]];
      }
    stack.push_back(top);
    while (!stack.empty())
    {
      const Piece P = stack.back();
      stack.pop_back();
      double diameter = 0;
      for (int c = 0; c < 3; ++c)
      {
        double d2 = 0;
        for (int k = 0; k < 3; ++k)
          d2 += (P.X[c][k] - P.X[(c + 1) % 3][k]) * (P.X[c][k] - P.X[(c + 1) % 3][k]);
        diameter = std::max(diameter, std::sqrt(d2));
      }
      const double lowest = std::min({P.X[0][2], P.X[1][2], P.X[2][2]});
      if (P.level < opt.max_levels && diameter > opt.near_wall_factor * lowest)
      {
        // Midpoints m01, m12, m20; children (0, m01, m20), (m01, 1, m12), (m20, m12, 2),
        // (m01, m12, m20): the loads linear, so halved exactly.
        std::array<double, 3> MX[3], MQ[3];
        for (int c = 0; c < 3; ++c)
          for (int k = 0; k < 3; ++k)
          {
            MX[c][k] = 0.5 * (P.X[c][k] + P.X[(c + 1) % 3][k]);
            MQ[c][k] = 0.5 * (P.Q[c][k] + P.Q[(c + 1) % 3][k]);
          }
        const Piece kids[4] = {{{P.X[0], MX[0], MX[2]}, {P.Q[0], MQ[0], MQ[2]}, P.level + 1},
                               {{MX[0], P.X[1], MX[1]}, {MQ[0], P.Q[1], MQ[1]}, P.level + 1},
                               {{MX[2], MX[1], P.X[2]}, {MQ[2], MQ[1], P.Q[2]}, P.level + 1},
                               {{MX[0], MX[1], MX[2]}, {MQ[0], MQ[1], MQ[2]}, P.level + 1}};
        for (const auto& kid : kids)
          stack.push_back(kid);
        continue;
      }
      numerics::Vec3 e1, e2;
      for (int k = 0; k < 3; ++k)
        e1[k] = P.X[1][k] - P.X[0][k], e2[k] = P.X[2][k] - P.X[0][k];
      const double area = 0.5 * numerics::norm(numerics::cross(e1, e2));
      for (std::size_t p = 0; p < np; ++p)
      {
        const double l0 = rule_points.points[p][0], l1 = rule_points.points[p][1],
                     l2 = rule_points.points[p][2];
        const double w = area * rule_points.weights[p];
        std::array<double, 3> y, f;
        for (int k = 0; k < 3; ++k)
        {
          y[k] = l0 * P.X[0][k] + l1 * P.X[1][k] + l2 * P.X[2][k];
          f[k] = w * (l0 * P.Q[0][k] + l1 * P.Q[1][k] + l2 * P.Q[2][k]);
        }
        py.push_back(y), pf.push_back(f);
      }
    }
  }
  for (const auto& p : py)
    if (!(p[2] > 0))
      throw std::invalid_argument("plane wall: a quadrature point is not above the wall");
  const double scale = -1.0 / (8.0 * M_PI * mu);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = static_cast<std::ptrdiff_t>(opt.target_begin);
       i < static_cast<std::ptrdiff_t>(target_end); ++i)
  {
    const double xi[3] = {x[3 * i + ax[0]], x[3 * i + ax[1]], x[3 * i + a] - wall.position};
    double acc[3] = {0, 0, 0};
    for (std::size_t s = 0; s < py.size(); ++s)
    {
      const double h = py[s][2];
      const double R[3] = {xi[0] - py[s][0], xi[1] - py[s][1], xi[2] + h};
      double u[3];
      image_times_force(R, h, pf[s].data(), u);
      acc[0] += u[0], acc[1] += u[1], acc[2] += u[2];
    }
    for (int k = 0; k < 3; ++k)
      v[3 * i + ax[k]] += scale * acc[k];
  }
}

numerics::Vec3 point_dipole_image_velocity(const std::array<double, 9>& D, const numerics::Vec3& c,
                                           double mu, const PlaneWall& wall)
{
  check_wall(wall);
  const double h = c[wall.normal_axis] - wall.position;
  if (!(h > 0))
    throw std::invalid_argument("point_dipole_image_velocity: the point is not above the wall");
  const double e = 1e-4 * h;
  numerics::Vec3 u{0, 0, 0};
  for (int k = 0; k < 3; ++k)
  {
    numerics::Vec3 yp = c, ym = c;
    yp[k] += e, ym[k] -= e;
    const auto Wp = blake_image_tensor(c, yp, wall), Wm = blake_image_tensor(c, ym, wall);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        u[i] += -1.0 / (8 * M_PI * mu) * D[3 * j + k] * (Wp[3 * i + j] - Wm[3 * i + j]) / (2 * e);
  }
  return u;
}

} // namespace capsule::fluid
