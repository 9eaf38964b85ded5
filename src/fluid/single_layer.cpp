#include "fluid/single_layer.h"

#include "fluid/boundary_sum.h"
#include "fluid/stokeslet_p2.h"

#include <stdexcept>
#include <string>

namespace capsule::fluid
{

const std::vector<SingleLayerKernel>& single_layer_kernels()
{
  static const std::vector<SingleLayerKernel> k{
      {3, &stokeslet_velocity, &stokeslet_velocity_reference, &stokeslet_operator_parts},
      {6, &stokeslet_velocity_p2, &stokeslet_velocity_p2_reference,
       &stokeslet_p2_operator_parts}};
  return k;
}

const SingleLayerKernel& single_layer_kernel(std::size_t nodes_per_triangle)
{
  for (const auto& k : single_layer_kernels())
    if (k.nodes_per_triangle == nodes_per_triangle)
      return k;
  throw std::invalid_argument("single_layer_velocity: no kernel for "
                              + std::to_string(nodes_per_triangle) + " nodes per triangle");
}

void single_layer_velocity(std::size_t nodes_per_triangle, std::span<const double> x,
                           std::span<const std::int32_t> tri, std::span<const double> q,
                           double mu, std::span<double> v, const StokesletOptions& opt)
{
  single_layer_kernel(nodes_per_triangle).velocity(x, tri, q, mu, v, opt);
}

} // namespace capsule::fluid
