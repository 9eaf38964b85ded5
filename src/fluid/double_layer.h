// The double layer of the boundary integral with a viscosity contrast (Pozrikidis 1992,
// Boundary Integral and Singularity Methods, Ch. 5-6) on flat P1 and curved P2 triangles.
// Free of DOLFINx: node positions, triangles and nodal velocities in, K[u] at the nodes out.
#pragma once

#include "fluid/stokeslet.h"

#include <cstdint>
#include <memory>
#include <span>

namespace capsule::fluid
{

/// K[u](x_i) = PV int u(y) . T(y - x_i) . n(y) dS(y) at every node i, with the stresslet
/// T_jkl(r) = -6 r_j r_k r_l / |r|^5 and n the outward normal; u is interpolated from the
/// nodal @p u on each triangle (linear on flat 3-node triangles, quadratic on curved
/// 6-node ones with the geometry, @p nodes_per_triangle). By singularity subtraction with the
/// identity PV int T . n dS = -4 pi I on a closed smooth surface,
///   K[u](x_i) = int (u(y) - u_i) . T(y - x_i) . n(y) dS(y) - 4 pi u_i,
/// whose integrand is bounded: on the flat triangles holding x_i it vanishes ((y - x_i).n
/// = 0), on curved ones it is integrated in Duffy coordinates centred on x_i's parametric
/// point (opt.singular_points per direction; one sub-triangle from a vertex, two from a
/// mid-edge node). Rigid-body fields are eigenfunctions with eigenvalue -4 pi (exactly, for any
/// mesh); on the unit sphere K[n] = 4 pi n and K[E x] = -4 pi/5 E x for a traceless
/// symmetric E (tests/test_double_layer.cpp derives both).
/// Production kernel: the far rule of @p opt beyond opt.correction_factor element
/// diameters in one loop over all source points, the elements nearer corrected to the
/// accurate rule (recursive splitting until each piece is opt.near_factor piece
/// diameters away in the parent triangle, at most opt.max_levels times, Dunavant's 7
/// points per piece); OpenMP
/// over targets, opt.target_begin/target_end split them over ranks (the others set to 0).
/// @p x, @p u, @p out: 3 values per node; @p tri: 3 nodes per triangle, outward.
void double_layer_velocity(std::span<const double> x, std::span<const std::int32_t> tri,
                           std::span<const double> u, std::span<double> out,
                           const StokesletOptions& opt = {}, std::size_t nodes_per_triangle = 3);

/// K as a linear operator on one shape, for iterative solves: the geometry of the far
/// rule and the near corrections (3x3 blocks per target and node: the accurate rule minus
/// the far rule on the elements within opt.correction_factor diameters) are computed once;
/// each apply() is then the far sum over all source points plus a sparse product.
/// double_layer_velocity builds one and applies it once.
class DoubleLayerOperator
{
public:
  /// The operator of the shape @p x (3 per node), @p tri (3 per triangle), for the targets
  /// opt.target_begin..target_end. Throws std::invalid_argument on bad sizes or options.
  DoubleLayerOperator(std::span<const double> x, std::span<const std::int32_t> tri,
                      const StokesletOptions& opt = {}, std::size_t nodes_per_triangle = 3);
  ~DoubleLayerOperator();
  /// out = K[u] at this operator's targets, 0 at the others.
  void apply(std::span<const double> u, std::span<double> out) const;

private:
  struct Data;
  std::unique_ptr<Data> _d;
};

/// The same integral with the accurate rule on every element (the oracle for tests).
void double_layer_reference(std::span<const double> x, std::span<const std::int32_t> tri,
                            std::span<const double> u, std::span<double> out,
                            const StokesletOptions& opt = {}, std::size_t nodes_per_triangle = 3);

} // namespace capsule::fluid
