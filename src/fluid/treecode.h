// A fast far field for the boundary integrals: the barycentric Lagrange treecode of
// Wang, Krasny & Tlupova (Commun. Comput. Phys. 28, 2020), with target batches as in
// their BaryTree library (Vaughn, Wilson & Krasny 2020). The Stokeslet sum over the
// far-rule source points, out_i = sum_j G(x_i - y_j) . f_j with G = I/|r| + r r/|r|^3,
// is split by a source tree: a cluster that is well separated from a batch of targets
// acts through (n+1)^3 proxy points, its Chebyshev points of the second kind, carrying
// the modified weights  f^_k = sum_j L_k(y_j) f_j  (L_k the tensor Lagrange basis of
// the cluster's box); the rest is summed directly. The kernel is used only as a point
// kernel (far_sum), so the same vectorized loop serves proxies and sources.
// Free of DOLFINx; internal to src/fluid but tested and benchmarked alone.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

namespace capsule::fluid
{

/// Settings of the treecode. Its error is governed by the degree n (per dimension, with
/// (n+1)^3 proxies per cluster) and the separation theta; the measured error against
/// the direct sum is in tests/test_treecode.cpp and bench/treecode_cost.
struct TreecodeOptions
{
  /// Interpolation degree n >= 1 per dimension.
  int degree = 6;
  /// Multipole acceptance: a cluster of box half-diagonal r_c acts through its proxies
  /// on a batch of radius r_b when r_b + r_c < theta |c_b - c_c|.
  double theta = 0.6;
  /// Sources per leaf cluster and targets per batch (measured at degree 5 on
  /// icosphere:20480: leaf 128-512 and batch 16-64 within 30 % of the best, 256/32).
  std::size_t leaf_size = 256;
  std::size_t batch_size = 32;
};

/// What one treecode sum did (for reports and the cost model).
struct TreecodeStats
{
  std::size_t clusters = 0;       ///< source clusters with proxies
  std::size_t batches = 0;        ///< target batches
  double proxy_pairs = 0;         ///< target-proxy kernel evaluations
  double direct_pairs = 0;        ///< target-source kernel evaluations
};

/// The treecode of one geometry: the trees over the targets (@p x, 3 per node; those in
/// [i0, i1) are evaluated) and the @p np source points (@p yx, @p yy, @p yz), the proxy
/// points and every batch's interaction lists, built once; each sum then only computes
/// its modified weights and evaluates (an operator applied many times on one shape, as
/// the double layer's GMRES does, builds it once). OpenMP threads over clusters and
/// batches. Throws std::invalid_argument on bad options or sizes.
class FarFieldTree
{
public:
  FarFieldTree(std::span<const double> x, std::size_t i0, std::size_t i1, const double* yx,
               const double* yy, const double* yz, std::size_t np, const TreecodeOptions& opt);
  ~FarFieldTree();
  FarFieldTree(const FarFieldTree&) = delete;
  FarFieldTree& operator=(const FarFieldTree&) = delete;
  /// out[3 (i - i0) + a] = sum_j G(x_i - y_j) . f_j, G = I/|r| + r r/|r|^3 (far_sum).
  void stokeslet(const double* fx, const double* fy, const double* fz,
                 std::span<double> out) const;
  /// out[3 (i - i0) + a] = sum_j r_a (r . S_j r)/|r|^5, r = y_j - x_i, S_j symmetric given
  /// as @p S[0..5] = (xx, xy, xz, yy, yz, zz) arrays (far_symmetric_stresslet_sum).
  void stresslet(const double* const* S, std::span<double> out) const;
  /// out[6 (i - i0) + ab] = sum_j (r . n_j) r_a r_b/|r|^5 as (xx, xy, xz, yy, yz, zz)
  /// (far_stresslet_moment_sum).
  void stresslet_moment(const double* nx, const double* ny, const double* nz,
                        std::span<double> out) const;
  /// What the trees and lists hold (pairs counted for the targets in [i0, i1)).
  TreecodeStats stats() const;

private:
  struct Impl;
  std::unique_ptr<Impl> _d;
};

/// out[3 (i - i0) + d] = sum_j G(x_i - y_j) . f_j for the targets i in [i0, i1) of @p x
/// (3 per node, interleaved) over the @p np source points (y, f) in structure-of-arrays
/// form; a source at distance 0 from a target is skipped (as far_sum does). OpenMP
/// threads over target batches. Returns what it did.
TreecodeStats treecode_stokeslet_sum(std::span<const double> x, std::size_t i0,
                                     std::size_t i1, const double* yx, const double* yy,
                                     const double* yz, const double* fx, const double* fy,
                                     const double* fz, std::size_t np,
                                     const TreecodeOptions& opt, std::span<double> out);

} // namespace capsule::fluid
