// Which far-field summation a run uses (direct or treecode) and the treecode's degree,
// chosen from the mesh, and the treecode's error measured on the run's own mesh.
// Free of DOLFINx.
#pragma once

#include "fluid/stokeslet.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace capsule::fluid
{

/// The far-field method of a run and why.
struct FarFieldChoice
{
  FarField method = FarField::direct;
  int degree = 0;                      ///< treecode degree (0: direct)
  double theta = 0.6;                  ///< treecode separation
  double discretization_error = 0;     ///< estimated relative velocity error of the mesh
  double expected_error = 0;           ///< the treecode's measured error at this degree
  std::string reason;                  ///< one line for the log and summary.json
};

/// Estimated relative (max-norm) error of the single-layer velocity on a sphere-like
/// mesh of @p triangles elements of order @p order (1: flat P1, 2: curved P2), from the
/// convergence measured in docs/accuracy.md for a uniform density on the icosphere
/// (P1: 1.6e-3 at 5120 elements, order 2 in dx; P2: 9.1e-6 at 1280, order 4).
double single_layer_discretization_error(std::size_t triangles, int order);

/// Far-rule source points per triangle of @p rule (the vertex rule: one per node, about
/// N_E / 2 on a closed surface).
double far_points_per_triangle(FarRule rule);

/// Relative max-norm error of the treecode at degree @p n and theta = 0.6 against the
/// direct sum, as measured on the icosphere ladder 1280-327680 (bench/treecode_cost,
/// docs/far_field.md; the largest over the ladder). A scene's other theta is not modelled
/// (the reason of choose_far_field says so).
double treecode_error_at_degree(int n);

/// The far field of a run: @p method "auto" | "direct" | "treecode"; @p degree the
/// treecode degree if the scene gives it (else the smallest degree whose measured error
/// is at most a tenth of the mesh's discretization error); "auto" takes the treecode
/// where it pays: from @p crossover_pairs target-source pairs (targets = nodes, sources
/// = far-rule points, @p points_per_triangle per triangle). Throws std::invalid_argument for an unknown method.
FarFieldChoice choose_far_field(const std::string& method, std::optional<int> degree,
                                double theta, std::size_t nodes, std::size_t triangles,
                                int order, double points_per_triangle,
                                double crossover_pairs = 1e8);

/// The treecode's error on this mesh: the single-layer velocity of a smooth test load
/// (q = (sin 3y, xz, 1 + x)) by @p opt and by the direct sum, on @p samples targets in
/// four blocks spread over the node numbering (a cost of samples/nodes of one direct
/// evaluation plus four tree and weight builds); returns max |v - v_direct| / max |v_direct| over them.
double sampled_far_field_error(std::size_t nodes_per_triangle, std::span<const double> x,
                               std::span<const std::int32_t> tri, const StokesletOptions& opt,
                               std::size_t samples = 256);

} // namespace capsule::fluid
