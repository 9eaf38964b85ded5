// Reference solutions of rigid spheres in Stokes flow (near a no-slip plane wall; two
// spheres in tandem), and their drag computed with the single layer (and Blake's image,
// fluid/plane_wall.h): shared by tests/test_plane_wall.cpp, tests/test_two_surfaces.cpp
// and the benches bench/plane_wall_sphere_drag.cpp, bench/two_sphere_drag.cpp.
#pragma once

#include "fluid/plane_wall.h"
#include "fluid/single_layer_operator.h"
#include "mesh/sphere_mesh.h"
#include "mesh/surface_mesh.h"
#include "numerics/gmres.h"

#include <cmath>
#include <vector>

namespace capsule::reference
{
/// The computed drag over Stokes' drag, and how the first-kind equation was solved.
struct SphereDrag
{
  double lambda = 0;
  int gmres_iterations = 0;
  bool converged = false;
};
/// Brenner (1961, Chem. Eng. Sci. 16, 242-251, Eq. 2.19): the exact drag of a sphere of
/// radius a moving normal to a plane wall, its centre at h over it, over Stokes' drag;
/// cosh(alpha) = h/a. Brenner's table: 3.036 at h/a = 1.5431.
inline double brenner_normal_drag(double h_over_a)
{
  const double al = std::acosh(h_over_a);
  double s = 0;
  for (int n = 1; n < 200; ++n)
  {
    const double num = 2 * std::sinh((2 * n + 1) * al) + (2 * n + 1) * std::sinh(2 * al);
    const double den = 4 * std::pow(std::sinh((n + 0.5) * al), 2)
                       - std::pow((2 * n + 1) * std::sinh(al), 2);
    const double term = n * (n + 1.0) / ((2 * n - 1.0) * (2 * n + 3.0)) * (num / den - 1);
    s += term;
    if (std::abs(term) < 1e-16 * std::abs(s)) // before sinh overflows
      break;
  }
  return 4.0 / 3.0 * std::sinh(al) * s;
}

/// Faxen's reflection series for a sphere moving parallel to a plane wall (Happel &
/// Brenner 1965, Eq. 7-4.39), beta = a/h: drag over Stokes' drag, error O(beta^6).
inline double faxen_parallel_drag(double h_over_a)
{
  const double b = 1 / h_over_a;
  return 1 / (1 - 9.0 / 16 * b + 1.0 / 8 * std::pow(b, 3) - 45.0 / 256 * std::pow(b, 4)
              - 1.0 / 16 * std::pow(b, 5));
}

/// int q dS over the flat triangles [@p first, @p last) of @p m, q (3 per node) linear on
/// each (the lumped rule is exact for a linear q's integral).
inline numerics::Vec3 load_integral(const mesh::SurfaceMesh& m, const std::vector<double>& q,
                                    std::size_t first, std::size_t last)
{
  numerics::Vec3 F{0, 0, 0};
  for (std::size_t e = first; e < last; ++e)
  {
    const std::int32_t* t = &m.triangles[3 * e];
    numerics::Vec3 X[3];
    for (int c = 0; c < 3; ++c)
      X[c] = {m.x[3 * t[c]], m.x[3 * t[c] + 1], m.x[3 * t[c] + 2]};
    const double area = 0.5 * numerics::norm(numerics::cross(numerics::sub(X[1], X[0]),
                                                               numerics::sub(X[2], X[0])));
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d)
        F[d] += area / 3 * q[3 * t[c] + d];
  }
  return F;
}

/// The drag over Stokes' drag of the unit sphere @p m centred at height h over the wall
/// y = 0, translating rigidly with velocity @p U: the single layer with the wall's image
/// equals U on the surface (a first-kind equation for the load q, solved by GMRES), and
/// the force is the integral of q.
inline SphereDrag sphere_drag(const mesh::SurfaceMesh& m0, double h, const numerics::Vec3& U,
                              const fluid::PlaneWallOptions& image = {})
{
  mesh::SurfaceMesh m = m0;
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    m.x[3 * i + 1] += h;
  const fluid::PlaneWall wall{1, 0.0};
  fluid::StokesletOptions o;
  o.far_rule = fluid::FarRule::vertex;
  o.correction_blend = 0.5;
  const fluid::SingleLayerOperator M(3, m.x, m.triangles, 1.0, o);
  const numerics::LinearOperator A = [&](std::span<const double> q, std::span<double> v) {
    M.apply(q, v);
    fluid::add_plane_wall_velocity(m.x, m.triangles, q, 1.0, wall, v, image);
  };
  std::vector<double> b(m.x.size()), q(m.x.size(), 0.0);
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    for (int d = 0; d < 3; ++d)
      b[3 * i + d] = U[d];
  numerics::GmresOptions go;
  go.rtol = 1e-9, go.restart = 100, go.max_iterations = 2000;
  const auto r = numerics::gmres(A, {}, b, q, go);
  const numerics::Vec3 F = load_integral(m, q, 0, m.num_triangles());
  // Eq. 14's v = -1/(8 pi mu) int G q: the drag on the sphere is int q = -6 pi mu a U lambda.
  return {-numerics::dot(F, U) / (6 * M_PI * numerics::dot(U, U)), r.iterations, r.converged};
}

/// Stimson & Jeffery (1926, Proc. R. Soc. A 111, 110): the exact drag of each of two equal
/// spheres of radius a moving with the same velocity along their line of centres, over
/// Stokes' drag; @p d_over_a the half distance between the centres, cosh(alpha) = d/a.
/// 0.645 at contact, 1 - 3a/(4d) far apart.
inline double stimson_jeffery_drag(double d_over_a)
{
  const double al = std::acosh(d_over_a);
  double s = 0;
  for (int n = 1; n < 2000; ++n)
  {
    const double num = 4 * std::pow(std::sinh((n + 0.5) * al), 2)
                       - std::pow((2 * n + 1) * std::sinh(al), 2);
    const double den = 2 * std::sinh((2 * n + 1) * al) + (2 * n + 1) * std::sinh(2 * al);
    const double term = n * (n + 1.0) / ((2 * n - 1.0) * (2 * n + 3.0)) * (1 - num / den);
    s += term;
    if (std::abs(term) < 1e-16 * std::abs(s))
      break;
  }
  return 4.0 / 3.0 * std::sinh(al) * s;
}

/// Two equal spheres moving towards each other along their line of centres with equal
/// speeds: the exact drag of each over Stokes' drag (Maude 1961; Brenner 1961, whose
/// sphere approaching a plane free surface is the same problem by symmetry), d/a the half
/// distance between the centres, cosh(alpha) = d/a. Tends to 1 + 3a/(4d) far apart and to
/// the lubrication limit a/(2 gap) at contact.
inline double approaching_spheres_drag(double d_over_a)
{
  const double al = std::acosh(d_over_a);
  double s = 0;
  for (int n = 1; n < 20000; ++n)
  {
    const double num = 4 * std::pow(std::cosh((n + 0.5) * al), 2)
                       + std::pow((2 * n + 1) * std::sinh(al), 2);
    const double den = 2 * std::sinh((2 * n + 1) * al) - (2 * n + 1) * std::sinh(2 * al);
    const double term = n * (n + 1.0) / ((2 * n - 1.0) * (2 * n + 3.0)) * (num / den - 1);
    s += term;
    if (std::abs(term) < 1e-16 * std::abs(s))
      break;
  }
  return 4.0 / 3.0 * std::sinh(al) * s;
}

/// Two unit spheres (@p sphere each) centred at (-d, 0, 0) and (d, 0, 0) as one mesh of
/// two surfaces (mesh::disjoint_union), translating along x together (@p approaching
/// false: both at +U) or towards each other (true: the first at +U, the second at -U): the
/// single layer over both surfaces equals each sphere's velocity on it (a first-kind
/// equation, GMRES), and each sphere's drag is the integral of q over its own nodes.
/// Returns the mean of the two magnitudes over Stokes' drag (equal by symmetry: their
/// relative difference is in @p asymmetry).
inline SphereDrag two_sphere_drag(const mesh::SurfaceMesh& sphere, double d,
                                  const fluid::StokesletOptions& o, double* asymmetry = nullptr,
                                  bool approaching = false)
{
  mesh::SurfaceMesh a = sphere, b = sphere;
  for (std::size_t i = 0; i < sphere.num_nodes(); ++i)
    a.x[3 * i] -= d, b.x[3 * i] += d;
  const mesh::SurfaceMesh m = mesh::disjoint_union({a, b});
  const fluid::SingleLayerOperator M(3, m.x, m.triangles, 1.0, o);
  const numerics::LinearOperator A = [&](std::span<const double> q, std::span<double> v) {
    M.apply(q, v);
  };
  std::vector<double> rhs(m.x.size(), 0.0), q(m.x.size(), 0.0);
  const std::size_t half = sphere.num_nodes();
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    rhs[3 * i] = approaching && i >= half ? -1.0 : 1.0;
  numerics::GmresOptions go;
  go.rtol = 1e-9, go.restart = 100, go.max_iterations = 3000;
  const auto r = numerics::gmres(A, {}, rhs, q, go);
  // Each sphere's force along x: the first sphere's triangles come first in the union.
  const std::size_t nt = sphere.num_triangles();
  double F[2] = {load_integral(m, q, 0, nt)[0], load_integral(m, q, nt, 2 * nt)[0]};
  if (approaching)
    F[1] = -F[1];
  if (asymmetry)
    *asymmetry = std::abs(F[0] - F[1]) / std::abs(F[0] + F[1]);
  return {-(F[0] + F[1]) / 2 / (6 * M_PI), r.iterations, r.converged};
}

} // namespace capsule::reference
