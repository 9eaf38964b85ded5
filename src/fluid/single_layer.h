// The single layer of Eq. 14 on the surface mesh's elements: one entry point for every
// element kind (flat P1, curved P2), chosen by the nodes per triangle.
#pragma once

#include "fluid/stokeslet.h"

#include <cstdint>
#include <span>
#include <vector>

namespace capsule::fluid
{

struct OperatorParts;

/// A single-layer kernel of one element kind: the production sum and its oracle.
struct SingleLayerKernel
{
  std::size_t nodes_per_triangle; ///< 3: flat P1 triangles, 6: curved P2 triangles
  /// The production kernel (far rule + near corrections, boundary_sum.h).
  void (*velocity)(std::span<const double> x, std::span<const std::int32_t> tri,
                   std::span<const double> q, double mu, std::span<double> v,
                   const StokesletOptions& opt);
  /// The plain double loop with the accurate rule everywhere (tests).
  void (*reference)(std::span<const double> x, std::span<const std::int32_t> tri,
                    std::span<const double> q, double mu, std::span<double> v,
                    const StokesletOptions& opt);
  /// The production kernel's parts as a linear operator of the loads on one geometry
  /// (boundary_sum.h; SingleLayerOperator).
  void (*operator_parts)(std::span<const double> x, std::span<const std::int32_t> tri,
                         const StokesletOptions& opt, OperatorParts& out);
};

/// Every element kind the fluid module integrates over, one entry per nodes-per-triangle.
/// A new element order needs an element policy for boundary_sum and an entry here, and
/// also the double layer's own element code (double_layer.cpp), the wall's forms and
/// the driver's order-dependent branches (docs/architecture.md lists them).
const std::vector<SingleLayerKernel>& single_layer_kernels();

/// The kernel for @p nodes_per_triangle; throws std::invalid_argument if there is none.
const SingleLayerKernel& single_layer_kernel(std::size_t nodes_per_triangle);

/// Disturbance velocity at every node, v_i = -1/(8 pi mu) sum_e int_e G(x_i - y) . q(y)
/// dS(y) (Eq. 14), on elements of @p nodes_per_triangle nodes (see stokeslet.h and
/// stokeslet_p2.h for the quadrature of each kind).
void single_layer_velocity(std::size_t nodes_per_triangle, std::span<const double> x,
                           std::span<const std::int32_t> tri, std::span<const double> q,
                           double mu, std::span<double> v, const StokesletOptions& opt = {});

} // namespace capsule::fluid
