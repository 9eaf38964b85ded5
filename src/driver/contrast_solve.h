// The wall velocity of a capsule whose inner liquid has lambda times the outer viscosity:
// the boundary integral with the double layer (Pozrikidis 1992, Ch. 5),
//   (1 + lambda)/2 u = u_inf + S[q] + (1 - lambda)/(8 pi) K[u],
// S[q] the single layer of Eq. 14, K the double layer (fluid/double_layer.h), solved
// matrix-free by PETSc GMRES at every velocity evaluation.
#pragma once

#include "fluid/double_layer.h"
#include "fluid/stokeslet.h"

#include <cstdint>
#include <memory>
#include <petscksp.h>
#include <span>
#include <vector>

namespace capsule::driver
{

/// Solves (I - kappa/(4 pi) K) u = 2/(1 + lambda) b, kappa = (1 - lambda)/(1 + lambda), with
/// b = u_inf + S[q] the velocity at lambda = 1. K's spectrum on a closed surface lies in
/// [-4 pi, 4 pi] (sphere: rigid modes -4 pi, the normal mode 4 pi), so the operator's is in
/// [1 - |kappa|, 1 + |kappa|]: well conditioned for lambda in [0.05, 20] (condition number
/// up to ~21 at lambda = 20). The one mode near the singular end as lambda -> 0 is the
/// normal field (eigenvalue 1 - kappa = 2 lambda/(1 + lambda)): a discretization error in
/// the right-hand side's flux would be amplified by 1/lambda and change the volume. It is
/// deflated (Wielandt; Pozrikidis 1992, Sec. 6.4): the operator applied is
/// L u + kappa n <n . u>, <.> the area-weighted mean over the nodes, which maps n to n and
/// leaves every field of zero flux as it was, so the incompressible solution is unchanged
/// and its flux is that of the right-hand side, not amplified.
/// GMRES (PETSc KSPGMRES, no preconditioner) starts from the combination of the last
/// solutions whose stored right-hand sides fit this one best (least squares; Fischer 1998,
/// Comput. Methods Appl. Mech. Engrg. 163, "Projection techniques for iterative solution of
/// Ax = b with successive right-hand sides"): exact if the operator had not changed, and
/// the shape changes little from one evaluation to the next. It stops at
/// |r| <= rtol min(|rhs|, 3 sqrt(n) velocity_scale) (n entries): relative for velocities
/// of the flow's size (bit for bit as before in shear), and absolute where they are far
/// larger (a capsule started away from its stress-free shape relaxes at ~ell/Ca_s). The
/// time integrators bound the error per node in the flow's velocity unit, which a
/// relative residual does not: RKC's step underflowed at t = 0 for a red cell on a
/// spheroidal stress-free shape at lambda = 0.5 (the solve's error, ~rtol |rhs| per node,
/// above the tolerance at any step size). The solution's discrete volume flux (exact for flat
/// triangles) is then removed, a rank-one correction of the size of the discretization
/// error: the inner liquid is incompressible, and without it lambda < 1 amplified the
/// single layer's flux error (volume -2.9 % by t = 20 at lambda = 0.2, icosphere:1280).
class ContrastSolver
{
public:
  /// @p lambda viscosity ratio, @p rtol GMRES relative tolerance, @p fopt the quadrature
  /// (and this rank's targets), @p nranks the ranks that share the targets, @p
  /// nodes_per_triangle 3 (flat P1) or 6 (curved P2).
  ContrastSolver(double lambda, double rtol, const fluid::StokesletOptions& fopt, int nranks,
                 std::size_t nodes_per_triangle = 3);
  ~ContrastSolver();
  ContrastSolver(const ContrastSolver&) = delete;
  ContrastSolver& operator=(const ContrastSolver&) = delete;

  /// @p u (3 per node) from @p b at node positions @p x of the triangles @p tri.
  /// Throws std::runtime_error if GMRES does not converge.
  void solve(std::span<const double> x, std::span<const std::int32_t> tri,
             std::span<const double> b, std::span<double> u);

  /// The velocity unit (ell times the flow's rate unit) of the residual's absolute cap.
  double velocity_scale = 1;

  double lambda() const { return _lambda; }
  double rtol() const { return _rtol; }
  /// The last solutions (GMRES's, before the flux removal) and their right-hand sides,
  /// oldest first, at most projection_depth of each: the first guess of the next solve is
  /// their combination that fits its right-hand side best. Part of a checkpoint.
  std::vector<std::vector<double>> previous_solutions, previous_rhs;
  /// How many solutions the first guess combines (RKC's stages of one step, mostly).
  static constexpr std::size_t projection_depth = 8;

  long solves = 0, iterations = 0; ///< GMRES solves and iterations so far
  int iterations_max = 0;          ///< most iterations of one solve
  double residual_last = 0;        ///< relative residual |r| / |rhs| of the last solve
  double seconds = 0;              ///< in the solves (double-layer sums included)

private:
  static PetscErrorCode mult(Mat A, Vec in, Vec out);
  /// The first guess @p x0 for @p rhs (the right-hand side itself on the first solve).
  void first_guess(std::span<const double> rhs, std::span<double> x0) const;
  double _lambda, _kappa, _rtol;
  std::size_t _nodes;
  const fluid::StokesletOptions& _fopt;
  int _nranks;
  std::span<const double> _x;
  std::span<const std::int32_t> _tri;
  std::vector<double> _k;
  std::unique_ptr<fluid::DoubleLayerOperator> _op; ///< K on the shape of the current solve
  std::vector<double> _normal, _weight; ///< nodal unit normals and area weights (sum 1)
  Mat _A = nullptr;
  KSP _ksp = nullptr;
  PetscInt _n = 0;
};

/// The GMRES tolerance for a run: fixed steps 1e-6 (velocity errors a thousand times
/// below the discretization's at the meshes in use; D12 at icosphere:1280, lambda = 5,
/// t = 1 is the same to 5 digits as with 1e-8, with 5.5 instead of 7.6 iterations); an
/// error-controlled scheme min(1e-5, 1e-2 x time.tolerance), the velocity error a
/// hundredth of the position error RKC allows per unit time (at RKC 1e-3, t = 4, D12
/// within 2.2e-6 of the 1e-6 solve's, below RKC's own ~1e-5, with 2.3 instead of 3.7
/// iterations at lambda = 5).
double contrast_rtol(bool error_controlled, double time_tolerance);

} // namespace capsule::driver
