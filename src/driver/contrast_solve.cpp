#include "driver/contrast_solve.h"

#include "fluid/double_layer.h"
#include "geometry/node_normals.h"
#include "geometry/volume_flux.h"
#include "mesh/element.h"
#include "numerics/vec3.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <mpi.h>
#include <numeric>
#include <stdexcept>

namespace capsule::driver
{

double contrast_rtol(bool error_controlled, double time_tolerance)
{
  return error_controlled ? std::min(1e-5, 1e-2 * time_tolerance) : 1e-6;
}

ContrastSolver::ContrastSolver(double lambda, double rtol, const fluid::StokesletOptions& fopt,
                               int nranks, std::size_t nodes_per_triangle)
    : _lambda(lambda), _kappa((1 - lambda) / (1 + lambda)), _rtol(rtol), _nodes(nodes_per_triangle),
      _fopt(fopt), _nranks(nranks)
{
}

ContrastSolver::~ContrastSolver()
{
  if (_ksp)
    KSPDestroy(&_ksp);
  if (_A)
    MatDestroy(&_A);
}

PetscErrorCode ContrastSolver::mult(Mat A, Vec in, Vec out)
{
  ContrastSolver* s = nullptr;
  MatShellGetContext(A, &s);
  const PetscScalar* u = nullptr;
  PetscScalar* y = nullptr;
  VecGetArrayRead(in, &u);
  VecGetArray(out, &y);
  const std::size_t n = static_cast<std::size_t>(s->_n);
  std::span<const double> us(u, n);
  s->_k.resize(n);
  s->_op->apply(us, s->_k);
  if (s->_nranks > 1)
    MPI_Allreduce(MPI_IN_PLACE, s->_k.data(), static_cast<int>(n), MPI_DOUBLE, MPI_SUM,
                  MPI_COMM_WORLD);
  const double c = s->_kappa / (4 * M_PI);
  // The deflated normal mode: + kappa n <n . u>.
  double flux = 0;
  for (std::size_t i = 0; i < n / 3; ++i)
    flux += s->_weight[i] * (s->_normal[3 * i] * u[3 * i] + s->_normal[3 * i + 1] * u[3 * i + 1]
                             + s->_normal[3 * i + 2] * u[3 * i + 2]);
  for (std::size_t i = 0; i < n; ++i)
    y[i] = u[i] - c * s->_k[i] + s->_kappa * flux * s->_normal[i];
  VecRestoreArray(out, &y);
  VecRestoreArrayRead(in, &u);
  return 0;
}

void ContrastSolver::solve(std::span<const double> x, std::span<const std::int32_t> tri,
                           std::span<const double> b, std::span<double> u)
{
  const auto t0 = std::chrono::steady_clock::now();
  const PetscInt n = static_cast<PetscInt>(b.size());
  if (!_ksp || n != _n)
  {
    if (_ksp)
      KSPDestroy(&_ksp), MatDestroy(&_A);
    _n = n;
    MatCreateShell(PETSC_COMM_SELF, n, n, n, n, this, &_A);
    MatShellSetOperation(_A, MATOP_MULT, reinterpret_cast<void (*)(void)>(&ContrastSolver::mult));
    KSPCreate(PETSC_COMM_SELF, &_ksp);
    KSPSetOptionsPrefix(_ksp, "capsule_contrast_");
    KSPSetOperators(_ksp, _A, _A);
    KSPSetType(_ksp, KSPGMRES);
    KSPGMRESSetRestart(_ksp, 100);
    PC pc;
    KSPGetPC(_ksp, &pc);
    PCSetType(pc, PCNONE);
    // |r| <= rtol |rhs| (no absolute floor); at most 500 iterations.
    KSPSetTolerances(_ksp, _rtol, 0.0, PETSC_DEFAULT, 500);
    KSPSetNormType(_ksp, KSP_NORM_UNPRECONDITIONED);
    KSPSetInitialGuessNonzero(_ksp, PETSC_TRUE);
  }
  _x = x, _tri = tri;
  _op = std::make_unique<fluid::DoubleLayerOperator>(x, tri, _fopt, _nodes);
  // Nodal normals and weights (a third of the adjacent flat triangles' areas; six-node
  // triangles through their four flat sub-triangles) of this shape.
  const std::vector<std::int32_t> flat = mesh::flat_triangles(tri, mesh::element_with_nodes(_nodes).order);
  _normal = geometry::node_normals(x, flat);
  _weight.assign(x.size() / 3, 0.0);
  double area = 0;
  for (std::size_t e = 0; e < flat.size() / 3; ++e)
  {
    const double a = 0.5 * numerics::norm(numerics::triangle_normal(x, flat[3 * e], flat[3 * e + 1], flat[3 * e + 2]));
    for (int k = 0; k < 3; ++k)
      _weight[flat[3 * e + k]] += a / 3;
    area += a;
  }
  for (double& w : _weight)
    w /= area;
  Vec rhs, sol;
  VecCreateSeq(PETSC_COMM_SELF, n, &rhs);
  VecDuplicate(rhs, &sol);
  PetscScalar* r = nullptr;
  PetscScalar* s = nullptr;
  VecGetArray(rhs, &r);
  VecGetArray(sol, &s);
  const double scale = 2 / (1 + _lambda);
  for (PetscInt i = 0; i < n; ++i)
    r[i] = scale * b[i];
  first_guess(std::span<const double>(r, static_cast<std::size_t>(n)),
              std::span<double>(s, static_cast<std::size_t>(n)));
  VecRestoreArray(sol, &s);
  VecRestoreArray(rhs, &r);
  PetscReal bn = 0;
  VecNorm(rhs, NORM_2, &bn);
  {
    // |r| <= rtol min(|rhs|, 3 sqrt(n) velocity_scale): the relative tolerance, capped in
    // absolute terms where the right-hand side is far above the flow's velocity unit (a
    // shear flow's stays below 3 per entry: 2/(1 + lambda) times speeds up to ~ell rate).
    // (Not below 1e-11: GMRES stalls near rounding, and would then fail.)
    const double cap = 3 * std::sqrt(static_cast<double>(n)) * velocity_scale;
    KSPSetTolerances(_ksp, bn > cap ? std::max(_rtol * cap / bn, 1e-11) : _rtol, 0.0,
                     PETSC_DEFAULT, 500);
  }
  KSPSolve(_ksp, rhs, sol);
  KSPConvergedReason reason;
  KSPGetConvergedReason(_ksp, &reason);
  PetscInt its = 0;
  KSPGetIterationNumber(_ksp, &its);
  PetscReal rn = 0;
  KSPGetResidualNorm(_ksp, &rn);
  const PetscScalar* sv = nullptr;
  VecGetArrayRead(sol, &sv);
  std::copy(sv, sv + n, u.begin());
  VecRestoreArrayRead(sol, &sv);
  if (reason > 0)
  {
    // this solve joins the basis of the next first guesses
    const PetscScalar* rv = nullptr;
    VecGetArrayRead(rhs, &rv);
    previous_rhs.emplace_back(rv, rv + n);
    VecRestoreArrayRead(rhs, &rv);
    previous_solutions.emplace_back(u.begin(), u.end());
    if (previous_rhs.size() > projection_depth)
    {
      previous_rhs.erase(previous_rhs.begin());
      previous_solutions.erase(previous_solutions.begin());
    }
  }
  // The volume the capsule keeps: remove the discrete volume flux dV/dt = sum_i N_i . u_i
  // (N = dV/dx of the element's surface: flat triangles, or the curved six-node ones
  // whose volume the run measures) left by the discretization, u -= F N / |N|^2.
  // A rank-one correction of the size of the discretization error; the exact solution
  // has F = 0 (an incompressible inner liquid).
  geometry::remove_volume_flux(x, tri, mesh::element_with_nodes(_nodes).order, u);
  VecDestroy(&rhs);
  VecDestroy(&sol);
  ++solves;
  iterations += its;
  iterations_max = std::max(iterations_max, static_cast<int>(its));
  residual_last = bn > 0 ? rn / bn : 0.0;
  seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (reason < 0)
    throw std::runtime_error(fmt::format("the viscosity-contrast GMRES did not converge ({} "
                                         "iterations, residual {:.2e} of the right-hand side, "
                                         "PETSc reason {})",
                                         its, residual_last, static_cast<int>(reason)));
}

void ContrastSolver::first_guess(std::span<const double> rhs, std::span<double> x0) const
{
  const std::size_t n = rhs.size(), m = previous_rhs.size();
  if (m == 0 || previous_rhs.front().size() != n)
  {
    std::copy(rhs.begin(), rhs.end(), x0.begin()); // first solve: the right-hand side
    return;
  }
  // Modified Gram-Schmidt on the stored right-hand sides R = [r_1 .. r_m], newest first;
  // the same combinations of the solutions: Q = R T, V = U T, then x0 = V Q^T rhs, the
  // solution of min |rhs - R c|. A direction whose part outside the span of the newer
  // ones is below 1e-3 of its norm is dropped: dividing by that part amplifies the
  // solutions' own errors (GMRES's tolerance, and the operator's change with the shape)
  // by as much. Measured (RKC 1e-4, lambda = 0.05, icosphere:1280): 1.9 iterations per
  // solve with a 1e-6 floor, 4.2 with 1e-3, 6.8 without the projection; but with the
  // 1e-6 floor, mpirun -n 2 drifted from the serial history by 6e-8 (last-bit
  // differences of the target split, amplified), with 1e-3 by 5e-12.
  std::vector<std::vector<double>> q, v;
  for (std::size_t k = m; k-- > 0;)
  {
    std::vector<double> a = previous_rhs[k], w = previous_solutions[k];
    const double a0 = std::sqrt(std::inner_product(a.begin(), a.end(), a.begin(), 0.0));
    for (std::size_t j = 0; j < q.size(); ++j)
    {
      const double c = std::inner_product(q[j].begin(), q[j].end(), a.begin(), 0.0);
      for (std::size_t i = 0; i < n; ++i)
        a[i] -= c * q[j][i], w[i] -= c * v[j][i];
    }
    const double an = std::sqrt(std::inner_product(a.begin(), a.end(), a.begin(), 0.0));
    if (!(an > 1e-3 * a0))
      continue;
    for (std::size_t i = 0; i < n; ++i)
      a[i] /= an, w[i] /= an;
    q.push_back(std::move(a));
    v.push_back(std::move(w));
  }
  std::fill(x0.begin(), x0.end(), 0.0);
  for (std::size_t j = 0; j < q.size(); ++j)
  {
    const double c = std::inner_product(q[j].begin(), q[j].end(), rhs.begin(), 0.0);
    for (std::size_t i = 0; i < n; ++i)
      x0[i] += c * v[j][i];
  }
}

} // namespace capsule::driver
