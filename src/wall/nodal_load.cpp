#include "wall/nodal_load.h"

#include <dolfinx/fem/assembler.h>
#include <dolfinx/fem/petsc.h>

#include <chrono>
#include <stdexcept>
#include <xtensor/xtensor.hpp>

namespace capsule::wall
{

NodalLoadSolver::NodalLoadSolver(std::shared_ptr<const dolfinx::fem::Form<double>> R,
                                 std::shared_ptr<const dolfinx::fem::Form<double>> M,
                                 std::shared_ptr<dolfinx::fem::Function<double>> q)
    : _R(R), _M(M), _q(q),
      _b(R->function_spaces()[0]->dofmap()->index_map,
         R->function_spaces()[0]->dofmap()->index_map_bs()),
      _A(dolfinx::fem::petsc::create_matrix(*M, "baij"), false)
{
  _b_p = dolfinx::la::petsc::create_vector_wrap(_b);
  _q_p = dolfinx::la::petsc::create_vector_wrap(*_q->x());
  KSPCreate(R->mesh()->comm(), &_ksp);
  KSPSetType(_ksp, KSPCG);
  PC pc;
  KSPGetPC(_ksp, &pc);
  PCSetType(pc, PCJACOBI);
  // No divergence test: with a warm start the initial residual can exceed |b| by far.
  KSPSetTolerances(_ksp, 1e-13, 1e-300, 1e300, 500);
  KSPSetInitialGuessNonzero(_ksp, PETSC_TRUE);
}

NodalLoadSolver::~NodalLoadSolver()
{
  KSPDestroy(&_ksp);
  VecDestroy(&_b_p);
  VecDestroy(&_q_p);
}

int NodalLoadSolver::solve()
{
  using clk = std::chrono::steady_clock;
  const auto t0 = clk::now();
  auto ba = _b.mutable_array();
  std::fill(ba.begin(), ba.end(), 0.0);
  dolfinx::fem::assemble_vector<double>(ba, *_R);
  _b.scatter_rev(std::plus<double>());
  if (_add)
    _add(ba);
  assemble_mass();
  const auto t1 = clk::now();
  _t_assembly += std::chrono::duration<double>(t1 - t0).count();
  const int its = cg(_b_p, _q_p, "M q = R_s");
  _t_solve += std::chrono::duration<double>(clk::now() - t1).count();
  return its;
}

void NodalLoadSolver::assemble_mass()
{
  Mat A = _A.mat();
  MatZeroEntries(A);
  dolfinx::fem::assemble_matrix(dolfinx::la::petsc::Matrix::set_block_fn(A, ADD_VALUES), *_M,
                                {});
  MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY);
  MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY);
}

int NodalLoadSolver::solve_mass(Vec b, Vec x)
{
  VecSet(x, 0.0);
  return cg(b, x, "M dq = K du");
}

int NodalLoadSolver::cg(Vec b, Vec x, const char* what)
{
  Mat A = _A.mat();
  KSPSetOperators(_ksp, A, A);
  KSPSolve(_ksp, b, x);
  KSPConvergedReason reason;
  KSPGetConvergedReason(_ksp, &reason);
  if (reason < 0)
    throw std::runtime_error(std::string("mass-matrix solve ") + what
                             + " did not converge (PETSc reason " + std::to_string(reason) + ")");
  PetscInt its = 0;
  KSPGetIterationNumber(_ksp, &its);
  return static_cast<int>(its);
}

std::vector<double> cell_pairs_by_triangle(const dolfinx::fem::Expression<double>& e,
                                           const std::vector<std::int32_t>& cell_to_tri,
                                           std::size_t num_triangles)
{
  const std::size_t ncells = cell_to_tri.size();
  std::vector<std::int32_t> cells(ncells);
  for (std::size_t c = 0; c < ncells; ++c)
    cells[c] = static_cast<std::int32_t>(c);
  xt::xtensor<double, 2> values = xt::zeros<double>({ncells, std::size_t(2)});
  e.eval(std::span<const std::int32_t>(cells), values);
  std::vector<double> out(2 * num_triangles, 0.0);
  for (std::size_t c = 0; c < ncells; ++c)
  {
    out[2 * cell_to_tri[c]] = values(c, 0);
    out[2 * cell_to_tri[c] + 1] = values(c, 1);
  }
  const MPI_Comm comm = e.mesh()->comm();
  int size = 1;
  MPI_Comm_size(comm, &size);
  if (size > 1)
    MPI_Allreduce(MPI_IN_PLACE, out.data(), static_cast<int>(out.size()), MPI_DOUBLE,
                  MPI_SUM, comm);
  return out;
}

void gather_node_vectors(const dolfinx::fem::Function<double>& f,
                         const std::vector<std::int32_t>& node_to_dof, std::span<double> out)
{
  const auto owned = f.function_space()->dofmap()->index_map->size_local();
  const std::span<const double> a = f.x()->array();
  const MPI_Comm comm = f.function_space()->mesh()->comm();
  int size = 1;
  MPI_Comm_size(comm, &size);
  for (std::size_t i = 0; i < node_to_dof.size(); ++i)
  {
    const auto b = node_to_dof[i];
    const bool mine = b >= 0 && (size == 1 || b < owned);
    for (int d = 0; d < 3; ++d)
      out[3 * i + d] = mine ? a[3 * b + d] : 0.0;
  }
  if (size > 1)
    MPI_Allreduce(MPI_IN_PLACE, out.data(), static_cast<int>(out.size()), MPI_DOUBLE,
                  MPI_SUM, comm);
}

} // namespace capsule::wall
