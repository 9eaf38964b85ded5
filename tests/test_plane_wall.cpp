// The plane wall by Blake's image system (fluid/plane_wall.h, issue 38): the image tensor
// against the properties that define it (no slip on the wall, the reciprocal theorem, zero
// divergence), and a rigid sphere near the wall against the exact drag of Brenner (1961)
// and Faxen's reflection series.
#include "fluid/plane_wall.h"
#include "fluid/single_layer_operator.h"
#include "mesh/sphere_mesh.h"
#include "numerics/gmres.h"
#include "numerics/quadrature.h"
#include "sphere_drag_references.h"

#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <vector>

using namespace capsule;
using namespace capsule::reference;
using numerics::Vec3;

namespace
{
/// G(r) = I/|r| + r r/|r|^3, row-major.
std::array<double, 9> stokeslet(const Vec3& r)
{
  const double n = numerics::norm(r);
  std::array<double, 9> g{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      g[3 * i + j] = (i == j ? 1.0 / n : 0.0) + r[i] * r[j] / (n * n * n);
  return g;
}

/// G(x - y) + W(x, y), Blake's Green's function of the wall.
std::array<double, 9> blake(const Vec3& x, const Vec3& y, const fluid::PlaneWall& w)
{
  auto g = stokeslet(numerics::sub(x, y));
  const auto W = fluid::blake_image_tensor(x, y, w);
  for (int k = 0; k < 9; ++k)
    g[k] += W[k];
  return g;
}

double max_abs(const std::array<double, 9>& a)
{
  double m = 0;
  for (double v : a)
    m = std::max(m, std::abs(v));
  return m;
}

/// A random point at height in (lo, hi) over the wall.
Vec3 point_above(std::mt19937& rng, const fluid::PlaneWall& w, double lo, double hi)
{
  std::uniform_real_distribution<double> u(-2, 2), h(lo, hi);
  Vec3 p{u(rng), u(rng), u(rng)};
  p[w.normal_axis] = w.position + h(rng);
  return p;
}
} // namespace

TEST(PlaneWall, BlakeTensorVanishesOnTheWall)
{
  std::mt19937 rng(7);
  for (int axis = 0; axis < 3; ++axis)
  {
    const fluid::PlaneWall w{axis, axis - 0.7};
    for (int k = 0; k < 50; ++k)
    {
      const Vec3 y = point_above(rng, w, 0.05, 3);
      Vec3 x = point_above(rng, w, 0, 1);
      x[axis] = w.position; // on the wall
      EXPECT_LT(max_abs(blake(x, y, w)), 1e-13 * max_abs(stokeslet(numerics::sub(x, y))))
          << "axis " << axis;
    }
  }
}

TEST(PlaneWall, BlakeTensorIsReciprocalAndSolenoidal)
{
  // Lorentz's reciprocal theorem: G^W_ij(x, y) = G^W_ji(y, x); and div_x G^W = 0. Neither
  // is built into the formula: a sign error of any of its terms breaks one of them.
  std::mt19937 rng(11);
  for (int axis = 0; axis < 3; ++axis)
  {
    const fluid::PlaneWall w{axis, 0.3};
    for (int k = 0; k < 30; ++k)
    {
      const Vec3 x = point_above(rng, w, 0.1, 2), y = point_above(rng, w, 0.1, 2);
      const auto a = blake(x, y, w), b = blake(y, x, w);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          EXPECT_NEAR(a[3 * i + j], b[3 * j + i], 1e-12 * max_abs(a));
      const double e = 1e-5;
      for (int j = 0; j < 3; ++j)
      {
        double div = 0;
        for (int i = 0; i < 3; ++i)
        {
          Vec3 xp = x, xm = x;
          xp[i] += e, xm[i] -= e;
          div += (fluid::blake_image_tensor(xp, y, w)[3 * i + j]
                  - fluid::blake_image_tensor(xm, y, w)[3 * i + j]) / (2 * e);
        }
        EXPECT_LT(std::abs(div), 1e-5 * max_abs(fluid::blake_image_tensor(x, y, w)) / 0.1);
      }
    }
  }
}

TEST(PlaneWall, RefusesSourcesBelowTheWallAndBadInput)
{
  const fluid::PlaneWall w{1, 0.0};
  EXPECT_THROW(fluid::blake_image_tensor({0, 1, 0}, {0, -0.1, 0}, w), std::invalid_argument);
  EXPECT_THROW(fluid::blake_image_tensor({0, 1, 0}, {0, 0.1, 0}, fluid::PlaneWall{3, 0}),
               std::invalid_argument);
  const auto m = mesh::icosphere(1); // centred at 0: half of it below y = 0
  std::vector<double> q(m.x.size(), 1.0), v(m.x.size());
  EXPECT_THROW(fluid::add_plane_wall_velocity(m.x, m.triangles, q, 1.0, w, v),
               std::invalid_argument);
  EXPECT_LT(fluid::distance_to_wall(m.x, w), 0);
}


TEST(PlaneWall, RigidSphereDragAgainstBrennerAndFaxen)
{
  // The series themselves against the values printed by their authors first.
  EXPECT_NEAR(brenner_normal_drag(1.5431), 3.036, 2e-3);
  EXPECT_NEAR(brenner_normal_drag(1e4), 1.0, 1e-3);
  // Normal motion at h/a = 1.5431 (gap 0.54 a) and 3.7622, parallel motion at 3.7622
  // (Faxen's series is accurate to ~1e-4 there), on icosphere:320. Its errors here are
  // -1.8 %, -0.69 % and -0.58 %, and 2.4x smaller on icosphere:1280
  // (bench/plane_wall_sphere_drag, docs/plane_wall.md); a sign error in any term of the
  // image changes the near-wall drag by far more.
  const auto m = mesh::icosphere(2);
  for (const numerics::Vec3 U : {numerics::Vec3{0, 1, 0}, numerics::Vec3{1, 0, 0}})
    EXPECT_TRUE(sphere_drag(m, 1.5431, U).converged);
  EXPECT_NEAR(sphere_drag(m, 1.5431, {0, 1, 0}).lambda / brenner_normal_drag(1.5431), 1.0, 3e-2);
  EXPECT_NEAR(sphere_drag(m, 3.7622, {0, 1, 0}).lambda / brenner_normal_drag(3.7622), 1.0, 1.2e-2);
  EXPECT_NEAR(sphere_drag(m, 3.7622, {1, 0, 0}).lambda / faxen_parallel_drag(3.7622), 1.0, 1.2e-2);
}

TEST(PlaneWall, ImageVelocityIsTheTensorSummedOverTheRule)
{
  // add_plane_wall_velocity applies W to the load in the wall's frame without forming it:
  // against blake_image_tensor summed over Dunavant's 7 points here, for every axis.
  const std::vector<double> x0 = {0.2, 0.5, 0.1, 0.9, 0.7, 0.3, 0.4, 1.2, 0.6, -0.3, 0.8, 1.1};
  const std::vector<std::int32_t> tri = {0, 1, 2, 1, 3, 2};
  const std::vector<double> q = {1.0, -0.4, 0.3, 0.2, 0.9, -0.7, -0.5, 0.1, 0.6, 0.3, 0.3, -0.2};
  const auto& rule = numerics::dunavant7();
  for (int axis = 0; axis < 3; ++axis)
  {
    const fluid::PlaneWall w{axis, -0.5};
    std::vector<double> v(x0.size(), 0.0), ref(x0.size(), 0.0);
    fluid::PlaneWallOptions o;
    o.rule = fluid::FarRule::dunavant7, o.max_levels = 0; // no split: the rule as it stands
    fluid::add_plane_wall_velocity(x0, tri, q, 2.0, w, v, o);
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t e = 0; e < 2; ++e)
      {
        const std::int32_t* t = &tri[3 * e];
        Vec3 X[3];
        for (int c = 0; c < 3; ++c)
          X[c] = {x0[3 * t[c]], x0[3 * t[c] + 1], x0[3 * t[c] + 2]};
        const double area = 0.5 * numerics::norm(numerics::cross(numerics::sub(X[1], X[0]),
                                                                   numerics::sub(X[2], X[0])));
        for (std::size_t p = 0; p < rule.weights.size(); ++p)
        {
          Vec3 y{}, f{};
          for (int c = 0; c < 3; ++c)
            for (int d = 0; d < 3; ++d)
              y[d] += rule.points[p][c] * X[c][d], f[d] += rule.points[p][c] * q[3 * t[c] + d];
          const auto W = fluid::blake_image_tensor({x0[3 * i], x0[3 * i + 1], x0[3 * i + 2]}, y, w);
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
              ref[3 * i + r] += -1.0 / (8 * M_PI * 2.0) * area * rule.weights[p] * W[3 * r + c] * f[c];
        }
      }
    for (std::size_t k = 0; k < v.size(); ++k)
      EXPECT_NEAR(v[k], ref[k], 1e-13) << "axis " << axis << " entry " << k;
  }
}

TEST(PlaneWall, PiecesNearTheWallConverge)
{
  // Two triangles lying 0.02 over the wall, 1 wide, and targets over them: the unsplit
  // rule sees W far from smooth. Each split level must bring the result closer to a
  // reference of Dunavant's 7 points on 4^7 pieces, and the default split within 1e-3.
  const std::vector<double> x0 = {0, 0.02, 0, 1, 0.03, 0, 0, 0.025, 1, 1, 0.02, 1};
  const std::vector<std::int32_t> tri = {0, 2, 1, 1, 2, 3};
  const std::vector<double> q = {1.0, -0.4, 0.3, 0.2, 0.9, -0.7, -0.5, 0.1, 0.6, 0.3, 0.3, -0.2};
  const fluid::PlaneWall w{1, 0.0};
  auto velocity = [&](fluid::FarRule rule, double factor, int levels) {
    std::vector<double> v(x0.size(), 0.0);
    fluid::PlaneWallOptions o;
    o.rule = rule, o.near_wall_factor = factor, o.max_levels = levels;
    fluid::add_plane_wall_velocity(x0, tri, q, 1.0, w, v, o);
    return v;
  };
  const auto ref = velocity(fluid::FarRule::dunavant7, 1e-3, 7);
  double scale = 0;
  for (double r : ref)
    scale = std::max(scale, std::abs(r));
  double last = 1e300;
  for (int levels = 0; levels <= 5; ++levels)
  {
    const auto v = velocity(fluid::FarRule::dunavant3, 1e-3, levels);
    double err = 0;
    for (std::size_t k = 0; k < v.size(); ++k)
      err = std::max(err, std::abs(v[k] - ref[k]) / scale);
    EXPECT_LT(err, last) << levels << " levels";
    last = err;
  }
  const auto v = velocity(fluid::FarRule::dunavant3, 1.0, 6); // the defaults
  for (std::size_t k = 0; k < v.size(); ++k)
    EXPECT_NEAR(v[k], ref[k], 1e-3 * scale);
}

TEST(PlaneWall, LoadFirstMomentIsExactForLinearLoads)
{
  // q_j = A_jk y_k is linear on every flat triangle, so D_jl = A_jk int y_k y_l dS, which
  // Dunavant's degree-5 rule integrates exactly on each triangle (an independent route).
  const auto m = mesh::icosphere(2);
  const double A[9] = {0.3, -1.0, 0.2, 0.5, 0.1, -0.4, 0.7, 0.0, -0.6};
  std::vector<double> q(m.x.size());
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        q[3 * i + j] += A[3 * j + k] * m.x[3 * i + k];
  const Vec3 c{0.1, -0.2, 0.05};
  const auto D = fluid::load_first_moment(m.x, m.triangles, q, c);
  std::array<double, 9> ref{};
  const auto& rule = numerics::dunavant7();
  for (std::size_t e = 0; e < m.num_triangles(); ++e)
  {
    const std::int32_t* t = &m.triangles[3 * e];
    Vec3 X[3];
    for (int a = 0; a < 3; ++a)
      X[a] = {m.x[3 * t[a]], m.x[3 * t[a] + 1], m.x[3 * t[a] + 2]};
    const double area = 0.5 * numerics::norm(numerics::cross(numerics::sub(X[1], X[0]),
                                                               numerics::sub(X[2], X[0])));
    for (std::size_t p = 0; p < rule.weights.size(); ++p)
    {
      Vec3 y{};
      for (int a = 0; a < 3; ++a)
        for (int d = 0; d < 3; ++d)
          y[d] += rule.points[p][a] * X[a][d];
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l)
          for (int k = 0; k < 3; ++k)
            ref[3 * j + l] += area * rule.weights[p] * A[3 * j + k] * y[k] * (y[l] - c[l]);
    }
  }
  for (int k = 0; k < 9; ++k)
    EXPECT_NEAR(D[k], ref[k], 1e-13);
}

TEST(PlaneWall, PointDipoleImageLiftsAsTheSquareOfTheHeight)
{
  // A force-free particle's far-field migration near a wall is the image of its stresslet,
  // decaying as h^-2 (Smart & Leighton 1991): none for a pure shear stresslet S_xy (a rigid
  // sphere in shear does not migrate); for a normal-stress stresslet the exponent is exact.
  const fluid::PlaneWall w{1, 0.0};
  std::array<double, 9> shear{}, normal{};
  shear[1] = shear[3] = 1;   // S_xy = S_yx
  normal[4] = 1, normal[0] = -1; // S_yy = -S_xx
  for (double h : {2.0, 5.0})
  {
    const auto us = fluid::point_dipole_image_velocity(shear, {0, h, 0}, 1.0, w);
    EXPECT_NEAR(us[1], 0.0, 1e-9 / (h * h));
    const auto u1 = fluid::point_dipole_image_velocity(normal, {0, h, 0}, 1.0, w);
    const auto u2 = fluid::point_dipole_image_velocity(normal, {0, 2 * h, 0}, 1.0, w);
    EXPECT_NEAR(u1[1] / u2[1], 4.0, 1e-6);
    EXPECT_NEAR(u1[0], 0.0, 1e-9);
    EXPECT_NEAR(u1[2], 0.0, 1e-9);
  }
  // Sign and size: the image part of two opposite point forces +f at c + e e_k and -f at
  // c - e e_k (D_jk = 2 e f_j) at c, with Eq. 14's sign, for a general D.
  const numerics::Vec3 c{0.3, 1.7, -0.2};
  const numerics::Vec3 f{0.4, -0.9, 0.6};
  for (int k = 0; k < 3; ++k)
  {
    const double e = 1e-4;
    std::array<double, 9> D{};
    for (int j = 0; j < 3; ++j)
      D[3 * j + k] = 2 * e * f[j];
    numerics::Vec3 cp = c, cm = c;
    cp[k] += e, cm[k] -= e;
    const auto Wp = fluid::blake_image_tensor(c, cp, w), Wm = fluid::blake_image_tensor(c, cm, w);
    const auto u = fluid::point_dipole_image_velocity(D, c, 1.0, w);
    for (int i = 0; i < 3; ++i)
    {
      double pair = 0;
      for (int j = 0; j < 3; ++j)
        pair += -1.0 / (8 * M_PI) * (Wp[3 * i + j] - Wm[3 * i + j]) * f[j];
      EXPECT_NEAR(u[i], pair, 1e-6 * std::abs(pair) + 1e-12) << "arm " << k << ", component " << i;
    }
  }
}
