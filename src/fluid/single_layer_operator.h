// The single layer of Eq. 14 on one frozen geometry as a linear operator of the nodal
// loads, built once and applied many times (the linearly implicit schemes' J w, issue 37):
// the far-rule source points and the treecode's trees are set up once, and the near
// corrections, linear in the load, are kept as sparse 3x3 blocks per (target, node), so an
// application costs the far sum and a sparse product instead of a whole evaluation.
// Free of DOLFINx: node positions, triangles and nodal loads in, velocities out.
#pragma once

#include "fluid/stokeslet.h"

#include <cstdint>
#include <memory>
#include <span>

namespace capsule::fluid
{

/// v = M q at the positions given to the constructor, M the production single layer of
/// single_layer_velocity() with the same options (element kind, far rule, near set and
/// blend, far field, target range): apply() equals single_layer_velocity() to rounding
/// (the near corrections are summed per node instead of per element).
class SingleLayerOperator
{
public:
  /// The operator of the mesh (@p x, 3 per node; @p tri, @p nodes_per_triangle per
  /// triangle) for viscosity @p mu and the quadrature @p opt; copies the geometry. Throws
  /// std::invalid_argument on sizes or options single_layer_velocity() refuses.
  SingleLayerOperator(std::size_t nodes_per_triangle, std::span<const double> x,
                      std::span<const std::int32_t> tri, double mu,
                      const StokesletOptions& opt = {});
  ~SingleLayerOperator();
  SingleLayerOperator(const SingleLayerOperator&) = delete;
  SingleLayerOperator& operator=(const SingleLayerOperator&) = delete;

  /// @p v (3 per node) = the disturbance velocity of the nodal loads @p q (3 per node) at
  /// the targets of the options; the other nodes' entries are set to 0.
  void apply(std::span<const double> q, std::span<double> v) const;

  /// Nodes of the geometry.
  std::size_t num_nodes() const;
  /// Stored near blocks (3x3), the operator's memory in units of 72 bytes.
  std::size_t near_blocks() const;

private:
  struct Impl;
  std::unique_ptr<Impl> _d;
};

} // namespace capsule::fluid
