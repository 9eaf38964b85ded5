#include "wall/shell_static.h"

#include "geometry/node_normals.h"

#include "numerics/vec3.h"
#include "wall/dolfinx_surface.h"
#include "wall/nodal_frames.h"

#include "mitc3_static.h"
#include "untied_static.h"
#include "dl_static.h"

#include <dolfinx.h>
#include <dolfinx/fem/petsc.h>
#include <dolfinx/la/petsc.h>
#include <petscksp.h>

#include <cmath>
#include <set>
#include <stdexcept>

using namespace dolfinx;

namespace capsule::wall
{
namespace
{
using numerics::cross;
using numerics::dot;
using numerics::normalized;
using numerics::Vec3;
} // namespace

std::vector<double> shell_node_normals(const mesh::SurfaceMesh& m,
                                       const std::vector<NodeConstraint>& constraints)
{
  std::vector<geometry::PlaneNode> in_plane;
  for (const auto& c : constraints)
    if (c.symmetry_axis)
      for (auto i : c.nodes)
        in_plane.push_back({i, *c.symmetry_axis});
  return geometry::node_normals(m.x, m.triangles, in_plane);
}

StaticResult solve_shell_static(const mesh::SurfaceMesh& m, ShellTying tying,
                                const ShellMaterial& mat,
                                const std::vector<NodeConstraint>& constraints,
                                const StaticLoads& loads, int max_newton, double newton_rtol)
{
  const std::size_t nn = m.num_nodes();
  auto dmesh = create_dolfinx_surface(m);
  ufcx_function_space* (*fs)(const char*) = functionspace_form_mitc3_static_F_res;
  ufcx_form *F_ufcx = form_mitc3_static_F_res, *J_ufcx = form_mitc3_static_J;
  if (tying == ShellTying::untied)
  {
    fs = functionspace_form_untied_static_F_res;
    F_ufcx = form_untied_static_F_res;
    J_ufcx = form_untied_static_J;
  }
  else if (tying == ShellTying::duran_liberman)
  {
    fs = functionspace_form_dl_static_F_res;
    F_ufcx = form_dl_static_F_res;
    J_ufcx = form_dl_static_J;
  }
  auto V = std::make_shared<fem::FunctionSpace>(fem::create_functionspace(fs, "w", dmesh));
  auto Vc = std::make_shared<fem::FunctionSpace>(fem::create_functionspace(fs, "N_h", dmesh));

  // Reference nodal normals N_h (Eq. 20): also the initial director.
  std::vector<double> normal = shell_node_normals(m, constraints);
  auto w = std::make_shared<fem::Function<double>>(V);
  auto N_h = std::make_shared<fem::Function<double>>(Vc);
  const auto cdof = node_dofs(*dmesh, *Vc, nn);
  {
    auto an = N_h->x()->mutable_array();
    for (std::size_t i = 0; i < nn; ++i)
      for (int d = 0; d < 3; ++d)
        an[3 * cdof[i] + d] = normal[3 * i + d];
  }

  const double G = mat.E / (2 * (1 + mat.nu));
  std::map<std::string, std::shared_ptr<const fem::Constant<double>>> consts
      = {{"G", std::make_shared<fem::Constant<double>>(G)},
         {"nu", std::make_shared<fem::Constant<double>>(mat.nu)},
         {"h", std::make_shared<fem::Constant<double>>(mat.thickness)},
         {"kappa", std::make_shared<fem::Constant<double>>(mat.shear_factor)},
         {"f_area", std::make_shared<fem::Constant<double>>(
                        std::span<const double>(loads.area_force.data(), 3))},
         {"pressure", std::make_shared<fem::Constant<double>>(loads.pressure)}};
  std::map<std::string, std::shared_ptr<const fem::Function<double>>> coeffs;
  coeffs["w"] = w;
  coeffs["N_h"] = N_h;
  const std::map<fem::IntegralType, const dolfinx::mesh::MeshTags<int>*> no_sub;
  auto F = std::make_shared<fem::Form<double>>(fem::create_form<double>(
      *F_ufcx, {V}, coeffs, consts, no_sub));
  auto J = std::make_shared<fem::Form<double>>(fem::create_form<double>(
      *J_ufcx, {V, V}, coeffs, consts, no_sub));

  // Dofs of u_k at every node; rotation points (nodes, and edge midpoints for P2).
  std::array<std::vector<std::int32_t>, 3> udof;
  for (int k = 0; k < 3; ++k)
    udof[k] = node_dofs(*dmesh, *V->sub({0})->sub({k}), nn);
  const RotationPoints rp = rotation_points(*dmesh, *V->sub({1}));
  const std::size_t np = rp.dofs.size();
  // Frames at the rotation points: orthogonal to the interpolated director; on a
  // symmetry plane T1 is the plane normal (fixing its parameter keeps d in the plane).
  std::vector<std::vector<Vec3>> node_sym(nn);
  std::vector<char> node_clamped(nn, 0);
  for (const auto& c : constraints)
    for (auto i : c.nodes)
    {
      if (c.symmetry_axis)
      {
        Vec3 e{0, 0, 0};
        e[*c.symmetry_axis] = 1;
        node_sym[i].push_back(e);
      }
      if (c.fix_rotations)
        node_clamped[i] = 1;
    }
  // Initial director: the P1 (or P2) interpolant of N_h, (N_a + N_b)/2 at each point.
  {
    auto wa = w->x()->mutable_array();
    for (std::size_t j = 0; j < np; ++j)
    {
      auto [a, b] = rp.nodes[j];
      for (int d = 0; d < 3; ++d)
        wa[rp.dofs[j][d]] = 0.5 * (normal[3 * a + d] + normal[3 * b + d]);
    }
  }
  std::vector<double> frames(6 * np);
  std::vector<char> t1_fixed(np, 0), t2_fixed(np, 0), p_clamped(np, 0);
  for (std::size_t j = 0; j < np; ++j)
  {
    auto [a, b] = rp.nodes[j];
    Vec3 nv = normalized({normal[3 * a] + normal[3 * b], normal[3 * a + 1] + normal[3 * b + 1],
                          normal[3 * a + 2] + normal[3 * b + 2]});
    // Symmetry planes shared by both end nodes.
    std::vector<Vec3> sym;
    for (const auto& e : node_sym[a])
      for (const auto& f : node_sym[b])
        if (e == f)
          sym.push_back(e);
    p_clamped[j] = node_clamped[a] && node_clamped[b];
    Vec3 t1;
    if (!sym.empty())
    {
      const Vec3& e = sym[0];
      double en = dot(e, nv);
      t1 = normalized({e[0] - en * nv[0], e[1] - en * nv[1], e[2] - en * nv[2]});
      t1_fixed[j] = 1;
      t2_fixed[j] = sym.size() > 1;
    }
    else
    {
      int k = 0;
      for (int d = 1; d < 3; ++d)
        if (std::abs(nv[d]) < std::abs(nv[k]))
          k = d;
      Vec3 e{0, 0, 0};
      e[k] = 1;
      t1 = normalized(cross(e, nv));
    }
    Vec3 t2 = cross(nv, t1);
    for (int d = 0; d < 3; ++d)
      frames[6 * j + d] = t1[d], frames[6 * j + 3 + d] = t2[d];
  }
  const auto& map = V->dofmap()->index_map;
  const int bs = V->dofmap()->index_map_bs();
  const std::size_t n_full = static_cast<std::size_t>(map->size_local() * bs);
  FrameReduction red(n_full, rp.dofs, frames);

  std::set<PetscInt> fixed;
  for (const auto& c : constraints)
    for (auto i : c.nodes)
    {
      for (int k = 0; k < 3; ++k)
        if (c.fix_u[k] || (c.symmetry_axis && *c.symmetry_axis == k))
          fixed.insert(red.reduced(udof[k][i]));
    }
  for (std::size_t j = 0; j < np; ++j)
  {
    if (t1_fixed[j] || p_clamped[j])
      fixed.insert(red.frame_parameter(j, 0));
    if (t2_fixed[j] || p_clamped[j])
      fixed.insert(red.frame_parameter(j, 1));
  }
  std::vector<PetscInt> rows(fixed.begin(), fixed.end());

  la::Vector<double> b(map, bs), point(map, bs);
  {
    auto pa = point.mutable_array();
    for (const auto& pl : loads.points)
      for (auto i : pl.nodes)
        for (int k = 0; k < 3; ++k)
          pa[udof[k][i]] += pl.force[k];
  }
  la::petsc::Matrix A(fem::petsc::create_matrix(*J), false);
  Vec b_p = la::petsc::create_vector_wrap(b);
  la::Vector<double> dw(map, bs);
  Vec dw_p = la::petsc::create_vector_wrap(dw);
  Vec r_red, d_red;
  VecCreateSeq(PETSC_COMM_SELF, red.size(), &r_red);
  VecDuplicate(r_red, &d_red);
  Mat K_red = nullptr;
  KSP ksp;
  KSPCreate(MPI_COMM_WORLD, &ksp);
  KSPSetType(ksp, KSPPREONLY);
  PC pc;
  KSPGetPC(ksp, &pc);
  PCSetType(pc, PCLU);
  PCFactorSetMatSolverType(pc, MATSOLVERMUMPS);

  StaticResult res;
  res.num_dofs = static_cast<std::size_t>(red.size());
  double r0 = 0;
  for (int it = 0; it < max_newton; ++it)
  {
    // Right side -(R - P) in the full space, then reduced: Q^T.
    auto ba = b.mutable_array();
    std::fill(ba.begin(), ba.end(), 0.0);
    fem::assemble_vector<double>(ba, *F);
    auto pa = point.array();
    for (std::size_t k = 0; k < ba.size(); ++k)
      ba[k] = -(ba[k] - pa[k]);
    MatMultTranspose(red.Q(), b_p, r_red);
    for (auto r : rows)
      VecSetValue(r_red, r, 0.0, INSERT_VALUES);
    VecAssemblyBegin(r_red);
    VecAssemblyEnd(r_red);
    double rn = 0;
    VecNorm(r_red, NORM_2, &rn);
    if (it == 0)
      r0 = rn;
    res.residual_norm = rn;
    if (it > 0 && rn <= newton_rtol * r0)
      break;
    MatZeroEntries(A.mat());
    fem::assemble_matrix(la::petsc::Matrix::set_block_fn(A.mat(), ADD_VALUES), *J, {});
    MatAssemblyBegin(A.mat(), MAT_FINAL_ASSEMBLY);
    MatAssemblyEnd(A.mat(), MAT_FINAL_ASSEMBLY);
    if (!K_red)
      MatPtAP(A.mat(), red.Q(), MAT_INITIAL_MATRIX, 2.0, &K_red);
    else
      MatPtAP(A.mat(), red.Q(), MAT_REUSE_MATRIX, 2.0, &K_red);
    MatZeroRowsColumns(K_red, static_cast<PetscInt>(rows.size()), rows.data(), 1.0, nullptr,
                       nullptr);
    KSPSetOperators(ksp, K_red, K_red);
    if (it == 0)
    {
      // MUMPS: more workspace (ICNTL(14), percent) for the saddle-point systems of very
      // thin shells, on this solver's factor only (not a global PETSc option).
      PCFactorSetUpMatSolverType(pc);
      Mat F;
      PCFactorGetMatrix(pc, &F);
      MatMumpsSetIcntl(F, 14, 200);
    }
    KSPSolve(ksp, r_red, d_red);
    KSPConvergedReason reason;
    KSPGetConvergedReason(ksp, &reason);
    if (reason < 0)
    {
      PCFailedReason pcr;
      PCGetFailedReason(pc, &pcr);
      throw std::runtime_error("shell static: linear solve failed (PETSc KSP reason "
                               + std::to_string(reason) + ", PC reason "
                               + std::to_string(pcr) + ")");
    }
    MatMult(red.Q(), d_red, dw_p);
    auto wa = w->x()->mutable_array();
    auto da = dw.array();
    for (std::size_t k = 0; k < wa.size(); ++k)
      wa[k] += da[k];
    res.newton_iterations = it + 1;
  }
  KSPDestroy(&ksp);
  if (K_red)
    MatDestroy(&K_red);
  VecDestroy(&r_red);
  VecDestroy(&d_red);
  VecDestroy(&b_p);
  VecDestroy(&dw_p);

  res.displacement.resize(3 * nn);
  auto wa = w->x()->array();
  for (std::size_t i = 0; i < nn; ++i)
    for (int k = 0; k < 3; ++k)
      res.displacement[3 * i + k] = wa[udof[k][i]];
  return res;
}

} // namespace capsule::wall
