#include "wall/membrane_wall.h"

#include "wall/dolfinx_surface.h"
#include "wall/membrane_law_registry.h"

#include <dolfinx.h>
#include <dolfinx/fem/petsc.h>
#include <dolfinx/la/petsc.h>
#include <petscksp.h>

#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>

using namespace dolfinx;

namespace capsule::wall
{

struct MembraneWall::Impl
{
  std::string law;
  std::size_t num_nodes = 0, num_triangles = 0;
  std::vector<double> X; // reference positions, node order
  std::shared_ptr<dolfinx::mesh::Mesh> dmesh;
  std::shared_ptr<fem::FunctionSpace> V;
  std::shared_ptr<fem::Function<double>> u, q;
  std::map<std::string, std::shared_ptr<const fem::Constant<double>>> constants;
  std::shared_ptr<fem::Form<double>> R, M;
  std::shared_ptr<fem::Expression<double>> tensions;
  std::vector<std::int32_t> node_to_dof;  // reference node -> P1 dof (block)
  std::vector<std::int32_t> cell_to_tri;  // DOLFINx cell -> reference triangle
  la::Vector<double> b;
  Vec b_petsc = nullptr, q_petsc = nullptr;
  std::unique_ptr<la::petsc::Matrix> A;
  KSP ksp = nullptr;
  int iterations = 0;

  Impl(std::shared_ptr<const common::IndexMap> map, int bs) : b(map, bs) {}
};


MembraneWall::MembraneWall(const capsule::mesh::SurfaceMesh& reference,
                           const std::string& law_name, double G_s,
                           const std::map<std::string, double>& parameters)
{
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size != 1)
    throw std::runtime_error("MembraneWall: MPI runs with more than one rank are not "
                             "supported yet; run in serial");
  const MembraneLawInfo& info = find_membrane_law(law_name);
  for (const auto& [k, val] : parameters)
  {
    bool known = std::any_of(info.parameters.begin(), info.parameters.end(),
                             [&](const auto& p) { return p.first == k; });
    if (!known)
    {
      std::string names;
      for (const auto& p : info.parameters)
        names += (names.empty() ? "" : ", ") + p.first;
      throw std::invalid_argument("law '" + law_name + "' has no parameter '" + k
                                  + "' (its parameters: "
                                  + (names.empty() ? "none" : names) + ")");
    }
  }

  auto dmesh = create_dolfinx_surface(reference);
  auto V = std::make_shared<fem::FunctionSpace>(
      fem::create_functionspace(info.function_space, "u", dmesh));
  _impl = std::make_unique<Impl>(V->dofmap()->index_map, V->dofmap()->index_map_bs());
  Impl& s = *_impl;
  s.law = law_name;
  s.dmesh = dmesh;
  s.V = V;
  s.num_nodes = reference.num_nodes();
  s.num_triangles = reference.num_triangles();
  s.X = reference.x;
  s.u = std::make_shared<fem::Function<double>>(V);
  s.q = std::make_shared<fem::Function<double>>(V);

  s.constants["G_s"] = std::make_shared<fem::Constant<double>>(G_s);
  for (const auto& [k, def] : info.parameters)
  {
    auto it = parameters.find(k);
    s.constants[k]
        = std::make_shared<fem::Constant<double>>(it == parameters.end() ? def : it->second);
  }
  const std::map<std::string, std::shared_ptr<const fem::Function<double>>> coeffs
      = {{"u", s.u}};
  const std::map<std::string, std::shared_ptr<const fem::Constant<double>>> no_consts;
  const std::map<fem::IntegralType, const dolfinx::mesh::MeshTags<int>*> no_subdomains;
  s.R = std::make_shared<fem::Form<double>>(
      fem::create_form<double>(*info.residual(), {V}, coeffs, s.constants, no_subdomains));
  s.M = std::make_shared<fem::Form<double>>(
      fem::create_form<double>(*info.mass(), {V, V}, coeffs, no_consts, no_subdomains));
  s.tensions = std::make_shared<fem::Expression<double>>(
      fem::create_expression<double>(*info.tensions(), coeffs, s.constants, dmesh));

  // Reference node -> dof, and DOLFINx cell -> reference triangle.
  s.node_to_dof = node_dofs(*dmesh, *V, s.num_nodes);
  s.cell_to_tri = cell_to_triangle(*dmesh, reference);

  // Mass matrix and its solver (CG + Jacobi: M is an SPD mass matrix).
  s.A = std::make_unique<la::petsc::Matrix>(fem::petsc::create_matrix(*s.M, "baij"), false);
  s.b_petsc = la::petsc::create_vector_wrap(s.b);
  s.q_petsc = la::petsc::create_vector_wrap(*s.q->x());
  KSPCreate(MPI_COMM_WORLD, &s.ksp);
  KSPSetType(s.ksp, KSPCG);
  PC pc;
  KSPGetPC(s.ksp, &pc);
  PCSetType(pc, PCJACOBI);
  KSPSetTolerances(s.ksp, 1e-13, 1e-300, PETSC_DEFAULT, 500);
  KSPSetInitialGuessNonzero(s.ksp, PETSC_TRUE);
}

MembraneWall::~MembraneWall()
{
  if (_impl)
  {
    if (_impl->ksp)
      KSPDestroy(&_impl->ksp);
    if (_impl->b_petsc)
      VecDestroy(&_impl->b_petsc);
    if (_impl->q_petsc)
      VecDestroy(&_impl->q_petsc);
  }
}

void MembraneWall::load(std::span<const double> x, std::span<double> q)
{
  Impl& s = *_impl;
  if (x.size() != 3 * s.num_nodes || q.size() != 3 * s.num_nodes)
    throw std::invalid_argument("MembraneWall::load: expected 3 values per node");
  std::span<double> ua = s.u->x()->mutable_array();
  for (std::size_t i = 0; i < s.num_nodes; ++i)
    for (int d = 0; d < 3; ++d)
      ua[3 * s.node_to_dof[i] + d] = x[3 * i + d] - s.X[3 * i + d];
  s.u->x()->scatter_fwd();

  // R_s (Eq. 23 right side) and the mass matrix on the deformed surface (Eq. 22).
  std::span<double> ba = s.b.mutable_array();
  std::fill(ba.begin(), ba.end(), 0.0);
  fem::assemble_vector<double>(ba, *s.R);
  s.b.scatter_rev(std::plus<double>());
  Mat A = s.A->mat();
  MatZeroEntries(A);
  fem::assemble_matrix(la::petsc::Matrix::set_block_fn(A, ADD_VALUES), *s.M, {});
  MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY);
  MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY);

  // M q = R_s (Eq. 24a).
  KSPSetOperators(s.ksp, A, A);
  KSPSolve(s.ksp, s.b_petsc, s.q_petsc);
  KSPConvergedReason reason;
  KSPGetConvergedReason(s.ksp, &reason);
  PetscInt its = 0;
  KSPGetIterationNumber(s.ksp, &its);
  s.iterations = static_cast<int>(its);
  if (reason < 0)
    throw std::runtime_error("MembraneWall: mass-matrix solve did not converge (PETSc "
                             "reason "
                             + std::to_string(reason) + ")");
  const std::span<const double> qa = s.q->x()->array();
  for (std::size_t i = 0; i < s.num_nodes; ++i)
    for (int d = 0; d < 3; ++d)
      q[3 * i + d] = qa[3 * s.node_to_dof[i] + d];
}

std::vector<double> MembraneWall::principal_tensions()
{
  Impl& s = *_impl;
  const auto ncells = static_cast<std::int32_t>(s.cell_to_tri.size());
  std::vector<std::int32_t> cells(ncells);
  for (std::int32_t c = 0; c < ncells; ++c)
    cells[c] = c;
  xt::xtensor<double, 2> values = xt::zeros<double>({std::size_t(ncells), std::size_t(2)});
  s.tensions->eval(std::span<const std::int32_t>(cells), values);
  std::vector<double> out(2 * s.num_triangles);
  for (std::int32_t c = 0; c < ncells; ++c)
  {
    out[2 * s.cell_to_tri[c]] = values(c, 0);
    out[2 * s.cell_to_tri[c] + 1] = values(c, 1);
  }
  return out;
}

std::string MembraneWall::name() const { return "membrane/" + _impl->law; }

int MembraneWall::last_solve_iterations() const { return _impl->iterations; }

} // namespace capsule::wall
