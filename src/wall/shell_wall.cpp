#include "wall/shell_wall.h"

#include "wall/dolfinx_surface.h"
#include "wall/nodal_frames.h"
#include "wall/nodal_load.h"
#include "wall/shell_static.h"
#include "wall/tying_condensation.h"

#include "dl_capsule.h"
#include "mitc3_capsule.h"

#include <dolfinx.h>
#include <dolfinx/fem/petsc.h>
#include <dolfinx/la/petsc.h>
#include <petscksp.h>

#include <chrono>
#include <map>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <stdexcept>

using namespace dolfinx;

namespace
{
/// CAPSULE_NEWTON_TRACE=2: every Newton iteration on stderr.
bool trace_iterations()
{
  static const bool on = [] {
    const char* v = std::getenv("CAPSULE_NEWTON_TRACE");
    return v && std::string(v) == "2";
  }();
  return on;
}
} // namespace

namespace capsule::wall
{

struct ShellWall::Impl
{
  std::size_t nn = 0, num_triangles = 0;
  /// Director points: the nodes (MITC3), or the nodes and edge midpoints (DL); with a
  /// distributed wall, the nodes this rank owns.
  std::size_t np = 0;
  /// The wall's communicator: MPI_COMM_SELF (each rank holds the whole wall) or the
  /// run's (the wall distributed over its ranks).
  MPI_Comm comm = MPI_COMM_SELF;
  bool distributed = false; // more than one rank on comm
  /// Owned entries of the mixed space's dof vector (local indices 0 .. n_owned - 1),
  /// and the global index of the first.
  std::size_t n_owned = 0;
  PetscInt w_offset = 0;
  ShellTying tying = ShellTying::mitc3;
  /// Reference length of the director at each point, |N_h| there: 1 at a node,
  /// |N_a + N_b| / 2 at the midpoint of edge ab (exactly 1.0 at the nodes).
  std::vector<double> ref_length;
  double G = 0, h = 0, G_s = 0, nu = 0.5, ell = 1;
  std::vector<double> X;                   // reference positions
  std::shared_ptr<dolfinx::mesh::Mesh> dmesh;
  std::shared_ptr<fem::FunctionSpace> W, Vu;
  std::shared_ptr<fem::Function<double>> w, u, q, N_h;
  std::shared_ptr<fem::Function<double>> N_ref; // DL: P2 reference director
  std::shared_ptr<fem::Form<double>> R_w, J_w, R_s, M;
  std::shared_ptr<fem::Expression<double>> tensions;
  std::vector<std::int32_t> udof, cell_to_tri;     // node -> P1v3 block dof
  std::vector<std::array<std::int32_t, 3>> theta_dofs; // point -> 3 full dofs of theta
  /// The reference nodes of each director point: (a, a) at node a, (a, b) at the
  /// midpoint of edge ab.
  std::vector<std::array<std::int32_t, 2>> point_nodes;
  std::unique_ptr<la::Vector<double>> rw, dw;
  std::unique_ptr<la::petsc::Matrix> Jmat;
  Vec rw_p = nullptr, dw_p = nullptr;
  std::unique_ptr<NodalLoadSolver> load_solver;
  std::unique_ptr<FrameReduction> red; // persistent: same pattern, frames updated
  /// Nodal tangent frames and the directors they are orthogonal to, transported with
  /// the directors (transport_frames) so that a reused factorization stays consistent.
  std::vector<double> frames, frame_directors;
  Mat K = nullptr;                     // reduced Jacobian, reused (same pattern)
  // Inertia of the condensed director Hessian at the factorizations (negative pivots).
  int negative_pivots_last = 0, negative_pivots_max = 0;
  long saddle_factorizations = 0;
  Vec r_red = nullptr, d_red = nullptr;
  std::unique_ptr<TyingCondensation> condensed; // factored Newton matrix, reused
  bool refactor = true;   // refactor at the next Newton iteration
  long factorizations = 0;
  int last_iterations = 0;
  long total_iterations = 0, solves = 0;
  int max_iterations = 0;
  double t_assemble = 0, t_solve = 0, t_load = 0, t_ptap = 0, t_factor = 0; // seconds
  /// Newton stops at |r| <= rtol |r_0| (r_0: residual at the call's start, i.e. the
  /// change the new positions made) or |r| <= 1e-11 G_s. 1e-5: D12 unchanged in 8
  /// digits against 1e-8 (octasphere:8192, RKC, to t = 0.3) for 35 % fewer iterations.
  double rtol = 1e-5;
  double worst_relative_residual = 0; // max over calls of the final |r| / |r_0|
  double worst_residual = 0;          // max over calls of the final |r| / G_s
  /// Refactor when |r_k+1| > max_rate |r_k| with a reused matrix.
  double max_rate = 0.2;
  /// The (w, u, frames) at which the current factorization was computed.
  std::vector<double> factor_w, factor_u, factor_frames;

  /// Directions of the current directors (3 per point, unit: d / ref_length), from w.
  std::vector<double> directors() const
  {
    std::vector<double> d(3 * np);
    auto wa = w->x()->array(); // owned points: their dofs are owned
    for (std::size_t i = 0; i < np; ++i)
      for (int k = 0; k < 3; ++k)
        d[3 * i + k] = wa[theta_dofs[i][k]] / ref_length[i];
    return d;
  }

  /// Move the tangent frames to the current directors and update the reduction Q.
  void update_frames()
  {
    std::vector<double> d = directors();
    frames = transport_frames(frames, frame_directors, d);
    frame_directors.swap(d);
    red->update(frames);
  }

  /// Build the frame reduction Q for the current frames and the condensation of the
  /// tying fields (once: the pattern never changes).
  void init_reduction()
  {
    const std::size_t n_full = rw->array().size();
    red = std::make_unique<FrameReduction>(comm, n_owned, w_offset, theta_dofs, frames);
    MatCreateVecs(red->Q(), &r_red, nullptr);
    VecDuplicate(r_red, &d_red);
    // Reduced indices: rotations (two frame parameters per node), then the tied
    // strain and multiplier of each edge, paired through the cells' local edges.
    std::vector<PetscInt> t, g, p;
    for (std::size_t i = 0; i < np; ++i)
      for (int a = 0; a < 2; ++a)
        t.push_back(red->frame_parameter(i, a));
    auto Wg = W->sub({1}), Wp = W->sub({2});
    std::vector<char> seen(n_full, 0);
    const auto ncells = dmesh->topology().index_map(2)->size_local();
    for (std::int32_t c = 0; c < ncells; ++c)
    {
      auto cg = Wg->dofmap()->cell_dofs(c);
      auto cp = Wp->dofmap()->cell_dofs(c);
      for (std::size_t k = 0; k < cg.size(); ++k)
        if (!seen[cg[k]] && static_cast<std::size_t>(cg[k]) < n_owned)
        {
          // An edge's two N1curl dofs sit on the edge: one owner (DOLFINx: a dof's owner
          // is its entity's).
          if (static_cast<std::size_t>(cp[k]) >= n_owned)
            throw std::logic_error("ShellWall: an edge's tied strain is owned here, its "
                                   "multiplier is not");
          seen[cg[k]] = 1;
          g.push_back(red->reduced(cg[k]));
          p.push_back(red->reduced(cp[k]));
        }
    }
    // Every owned non-rotation unknown is an edge's strain or multiplier (an owned edge
    // lies in an owned cell): else solve() would leave some of d unset.
    if (2 * static_cast<PetscInt>(g.size()) != red->size() - 2 * static_cast<PetscInt>(np))
      throw std::logic_error("ShellWall: " + std::to_string(g.size()) + " owned edges for "
                             + std::to_string(red->size() - 2 * static_cast<PetscInt>(np))
                             + " owned tying unknowns");
    condensed = std::make_unique<TyingCondensation>(comm, t, g, p, red->offset());
  }

  /// Assemble the Newton matrix at the current w, u and frames, reduce and factor it;
  /// remembers (w, u, frames) so that a resumed run can rebuild the same factorization.
  void factor_newton_matrix()
  {
    {
      auto wa = w->x()->array();
      auto ua = u->x()->array();
      factor_w.assign(wa.begin(), wa.end());
      factor_u.assign(ua.begin(), ua.end());
      factor_frames = frames;
    }
    auto t0 = std::chrono::steady_clock::now();
    auto since = [](std::chrono::steady_clock::time_point a)
    { return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count(); };
    Mat J = Jmat->mat();
    MatZeroEntries(J);
    fem::assemble_matrix(la::petsc::Matrix::set_block_fn(J, ADD_VALUES), *J_w, {});
    MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY);
    MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY);
    t_assemble += since(t0);
    t0 = std::chrono::steady_clock::now();
    if (!K)
      MatPtAP(J, red->Q(), MAT_INITIAL_MATRIX, 2.0, &K);
    else
      MatPtAP(J, red->Q(), MAT_REUSE_MATRIX, 2.0, &K);
    // The curvature of the constraint |d_j| = L_j (Riemannian Newton on the spheres):
    // the Hessian restricted to the tangent planes gets -(r_j . d_j) / L_j^2 on each
    // point's two frame parameters, with r_j = dPi/dd_j (the residual's director part).
    // Without it Newton converges only linearly, with a rate set by the normal force on
    // the directors: stagnation for thin Duran-Liberman walls (alpha = 0.005).
    {
      la::Vector<double> r(W->dofmap()->index_map, W->dofmap()->index_map_bs());
      auto ra = r.mutable_array();
      fem::assemble_vector<double>(ra, *R_w);
      if (distributed)
        r.scatter_rev(std::plus<double>());
      auto wa = w->x()->array();
      for (std::size_t i = 0; i < np; ++i)
      {
        double rd = 0;
        for (int k = 0; k < 3; ++k)
          rd += ra[theta_dofs[i][k]] * wa[theta_dofs[i][k]];
        const double c = -rd / (ref_length[i] * ref_length[i]);
        for (int a = 0; a < 2; ++a)
        {
          const PetscInt idx = red->frame_parameter(i, a);
          MatSetValue(K, idx, idx, c, ADD_VALUES);
        }
      }
      MatAssemblyBegin(K, MAT_FINAL_ASSEMBLY);
      MatAssemblyEnd(K, MAT_FINAL_ASSEMBLY);
    }
    t_ptap += since(t0);
    t0 = std::chrono::steady_clock::now();
    condensed->factor(K);
    t_factor += since(t0);
    ++factorizations;
    negative_pivots_last = condensed->negative_pivots();
    negative_pivots_max = std::max(negative_pivots_max, negative_pivots_last);
    if (negative_pivots_last > 0)
      ++saddle_factorizations;
    refactor = false;
    if (std::getenv("CAPSULE_NEWTON_TRACE") && !distributed)
      trace_local_stability();
  }

  /// Diagnostics (CAPSULE_NEWTON_TRACE): each director point's own 2x2 block of the
  /// condensed Hessian S (its tilt stiffness with every other point held), the smallest
  /// eigenvalue over nodes and over edge midpoints, how many are negative, and for the
  /// softest midpoint the angle of its soft tilt to the deformed edge (90 degrees: the
  /// co-normal tilt, which no tying constrains). One line on stderr per factorization.
  void trace_local_stability() const
  {
    Mat S = condensed->condensed_matrix();
    auto ua = u->x()->array();
    double lmin[2] = {INFINITY, INFINITY};
    int nneg[2] = {0, 0};
    double soft_angle = -1;
    for (std::size_t i = 0; i < np; ++i)
    {
      // Rows of S: the rotation unknowns in point order, two per point (init_reduction).
      PetscInt rows[2] = {PetscInt(2 * i), PetscInt(2 * i + 1)};
      PetscScalar b[4];
      MatGetValues(S, 2, rows, 2, rows, b);
      const double tr = 0.5 * (b[0] + b[3]), det = b[0] * b[3] - b[1] * b[2];
      const double disc = std::sqrt(std::max(tr * tr - det, 0.0));
      const double l = tr - disc;
      const int kind = point_nodes[i][0] == point_nodes[i][1] ? 0 : 1;
      nneg[kind] += l < 0;
      if (l < lmin[kind])
      {
        lmin[kind] = l;
        if (kind == 1)
        {
          // Eigenvector (v0, v1) of l in the frame (T1, T2), as a 3D tilt direction.
          double v0 = b[1], v1 = l - b[0];
          if (std::abs(v0) + std::abs(v1) < 1e-300)
            v0 = 1, v1 = 0;
          double tv[3], e[3], ln = 0, le = 0, dot = 0;
          const auto [na, nb] = point_nodes[i];
          for (int k = 0; k < 3; ++k)
          {
            tv[k] = v0 * frames[6 * i + k] + v1 * frames[6 * i + 3 + k];
            e[k] = (X[3 * nb + k] + ua[3 * udof[nb] + k]) - (X[3 * na + k] + ua[3 * udof[na] + k]);
            ln += tv[k] * tv[k], le += e[k] * e[k], dot += tv[k] * e[k];
          }
          soft_angle = std::acos(std::min(1.0, std::abs(dot) / std::sqrt(ln * le))) * 180 / M_PI;
        }
      }
    }
    std::fprintf(stderr,
                 "newton: local tilt stiffness min: nodes %.3e (%d < 0), mid-edges %.3e "
                 "(%d < 0), softest mid-edge tilt at %.1f deg to its edge\n",
                 lmin[0], nneg[0], np > nn ? lmin[1] : 0.0, nneg[1], soft_angle);
  }

  /// Rescale each director in w to its reference length (retraction on the sphere of
  /// radius ref_length: a rigid rotation of the wall, d = R N_h, stays exact); a
  /// distributed wall then sends the owned values of w to the ranks that ghost them.
  void normalize_directors()
  {
    auto wa = w->x()->mutable_array();
    for (std::size_t i = 0; i < np; ++i)
    {
      double l = 0;
      for (int k = 0; k < 3; ++k)
        l += wa[theta_dofs[i][k]] * wa[theta_dofs[i][k]];
      l = std::sqrt(l) / ref_length[i];
      for (int k = 0; k < 3; ++k)
        wa[theta_dofs[i][k]] /= l;
    }
    if (distributed)
      w->x()->scatter_fwd();
  }
};

ShellWall::ShellWall(const mesh::SurfaceMesh& reference, double G, double thickness,
                     double nu, double shear_factor, double length_unit, ShellTying tying,
                     double newton_rtol, MPI_Comm comm)
    : _impl(std::make_unique<Impl>())
{
  _impl->rtol = newton_rtol;
  Impl& s = *_impl;
  s.comm = comm;
  {
    int size = 1;
    MPI_Comm_size(comm, &size);
    s.distributed = size > 1;
  }
  s.nn = reference.num_nodes();
  s.num_triangles = reference.num_triangles();
  s.G = G;
  s.h = thickness;
  s.G_s = G * thickness;
  s.nu = nu;
  s.ell = length_unit;
  s.tying = tying;
  if (tying == ShellTying::untied)
    throw std::invalid_argument("ShellWall: the capsule wall has MITC3 and Duran-Liberman "
                                "tying (the untied shell locks; it exists for the static "
                                "locking study only)");
  const bool dl = tying == ShellTying::duran_liberman;
  if (dl && s.distributed)
    throw std::invalid_argument("ShellWall: the distributed shell has MITC3 tying only "
                                "(capsule.shell_layout = \"replicated\" for Duran-Liberman)");

  s.X = reference.x;
  // On MPI_COMM_SELF every rank holds the whole shell and computes the same load as a
  // serial run; on the run's communicator the wall mesh is partitioned, each rank
  // assembles its cells and owns the directors of its nodes, and the condensed director
  // system is factored by parallel MUMPS (docs/shell_mpi.md).
  s.dmesh = create_dolfinx_surface(reference, comm);
  s.W = std::make_shared<fem::FunctionSpace>(fem::create_functionspace(
      dl ? functionspace_form_dl_capsule_R_w : functionspace_form_mitc3_capsule_R_w, "w",
      s.dmesh));
  s.Vu = std::make_shared<fem::FunctionSpace>(fem::create_functionspace(
      dl ? functionspace_form_dl_capsule_R_s : functionspace_form_mitc3_capsule_R_s, "v",
      s.dmesh));
  s.w = std::make_shared<fem::Function<double>>(s.W);
  s.u = std::make_shared<fem::Function<double>>(s.Vu);
  s.q = std::make_shared<fem::Function<double>>(s.Vu);
  s.N_h = std::make_shared<fem::Function<double>>(s.Vu);
  s.udof = node_dofs(*s.dmesh, *s.Vu, s.nn);
  s.cell_to_tri = cell_to_triangle(*s.dmesh, reference);
  {
    const auto& wmap = *s.W->dofmap()->index_map;
    const int bs = s.W->dofmap()->index_map_bs();
    s.n_owned = static_cast<std::size_t>(wmap.size_local() * bs);
    s.w_offset = static_cast<PetscInt>(wmap.local_range()[0] * bs);
  }
  // Director points with the reference nodes they sit on ((a, a) at node a, (a, b) at
  // the midpoint of edge ab). MITC3: in node order.
  std::vector<std::array<std::int32_t, 2>> point_nodes;
  if (!dl)
  {
    std::array<std::vector<std::int32_t>, 3> td;
    for (int k = 0; k < 3; ++k)
      td[k] = node_dofs(*s.dmesh, *s.W->sub({0})->sub({k}), s.nn);
    // A distributed wall keeps the points whose dofs this rank owns (a node's three
    // components sit on its vertex, with one owner).
    for (std::size_t i = 0; i < s.nn; ++i)
    {
      if (td[0][i] < 0 || static_cast<std::size_t>(td[0][i]) >= s.n_owned)
        continue;
      s.theta_dofs.push_back({td[0][i], td[1][i], td[2][i]});
      point_nodes.push_back({std::int32_t(i), std::int32_t(i)});
    }
  }
  else
  {
    RotationPoints rp = rotation_points(*s.dmesh, *s.W->sub({0}));
    s.theta_dofs = std::move(rp.dofs);
    point_nodes = std::move(rp.nodes);
  }
  s.point_nodes = point_nodes;
  s.np = s.theta_dofs.size();
  if (s.distributed)
  {
    unsigned long np_local = s.np, np_total = 0;
    MPI_Allreduce(&np_local, &np_total, 1, MPI_UNSIGNED_LONG, MPI_SUM, comm);
    if (np_total != s.nn)
      throw std::logic_error("ShellWall: the ranks own " + std::to_string(np_total)
                             + " director points, the wall has " + std::to_string(s.nn)
                             + " nodes");
  }

  // Reference nodal normal (Eq. 20) = initial director. MITC3: N_h (P1) at the nodes.
  // Duran-Liberman: the P2 reference director N_ref, the unit normal at the nodes and
  // the normalized average of the two end normals at the edge midpoints; every director
  // stays a unit vector (ref_length 1).
  const std::vector<double> normal = shell_node_normals(reference, {});
  {
    auto a = s.N_h->x()->mutable_array();
    auto wa = s.w->x()->mutable_array();
    for (std::size_t i = 0; i < s.nn; ++i)
      if (s.udof[i] >= 0)
        for (int k = 0; k < 3; ++k)
          a[3 * s.udof[i] + k] = normal[3 * i + k];
    s.ref_length.assign(s.np, 1.0);
    std::vector<double> dir(3 * s.np);
    for (std::size_t j = 0; j < s.np; ++j)
    {
      const auto [na, nb] = point_nodes[j];
      double l2 = 0;
      for (int k = 0; k < 3; ++k)
      {
        dir[3 * j + k] = na == nb ? normal[3 * na + k]
                                  : 0.5 * (normal[3 * na + k] + normal[3 * nb + k]);
        l2 += dir[3 * j + k] * dir[3 * j + k];
      }
      if (na != nb)
        for (int k = 0; k < 3; ++k)
          dir[3 * j + k] /= std::sqrt(l2);
      for (int k = 0; k < 3; ++k)
        wa[s.theta_dofs[j][k]] = dir[3 * j + k];
    }
    if (dl)
    {
      auto Vref = std::make_shared<fem::FunctionSpace>(
          fem::create_functionspace(functionspace_form_dl_capsule_R_w, "N_ref", s.dmesh));
      s.N_ref = std::make_shared<fem::Function<double>>(Vref);
      const RotationPoints rp = rotation_points(*s.dmesh, *Vref);
      std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> at;
      for (std::size_t j = 0; j < s.np; ++j)
        at[std::minmax(point_nodes[j][0], point_nodes[j][1])] = j;
      auto ra = s.N_ref->x()->mutable_array();
      for (std::size_t j = 0; j < rp.dofs.size(); ++j)
      {
        const std::size_t p = at.at(std::minmax(rp.nodes[j][0], rp.nodes[j][1]));
        for (int k = 0; k < 3; ++k)
          ra[rp.dofs[j][k]] = dir[3 * p + k];
      }
    }
    if (s.distributed)
    {
      s.N_h->x()->scatter_fwd();
      s.w->x()->scatter_fwd();
    }
  }

  std::map<std::string, std::shared_ptr<const fem::Constant<double>>> consts
      = {{"G", std::make_shared<fem::Constant<double>>(G)},
         {"nu", std::make_shared<fem::Constant<double>>(nu)},
         {"h", std::make_shared<fem::Constant<double>>(thickness)},
         {"kappa", std::make_shared<fem::Constant<double>>(shear_factor)}};
  std::map<std::string, std::shared_ptr<const fem::Function<double>>> coeffs;
  coeffs["w"] = s.w;
  coeffs["u"] = s.u;
  coeffs["N_h"] = s.N_h;
  if (dl)
    coeffs["N_ref"] = s.N_ref;
  const std::map<fem::IntegralType, const dolfinx::mesh::MeshTags<int>*> no_sub;
  const std::map<std::string, std::shared_ptr<const fem::Constant<double>>> no_consts;
  s.R_w = std::make_shared<fem::Form<double>>(fem::create_form<double>(
      dl ? *form_dl_capsule_R_w : *form_mitc3_capsule_R_w, {s.W}, coeffs, consts, no_sub));
  s.J_w = std::make_shared<fem::Form<double>>(fem::create_form<double>(
      dl ? *form_dl_capsule_J_w : *form_mitc3_capsule_J_w, {s.W, s.W}, coeffs, consts, no_sub));
  s.R_s = std::make_shared<fem::Form<double>>(fem::create_form<double>(
      dl ? *form_dl_capsule_R_s : *form_mitc3_capsule_R_s, {s.Vu}, coeffs, consts, no_sub));
  s.M = std::make_shared<fem::Form<double>>(fem::create_form<double>(
      dl ? *form_dl_capsule_M : *form_mitc3_capsule_M, {s.Vu, s.Vu}, coeffs, no_consts, no_sub));
  s.tensions = std::make_shared<fem::Expression<double>>(fem::create_expression<double>(
      dl ? *expression_dl_capsule_tensions : *expression_mitc3_capsule_tensions, coeffs, consts,
      s.dmesh));

  const auto& wmap = s.W->dofmap()->index_map;
  const int wbs = s.W->dofmap()->index_map_bs();
  s.rw = std::make_unique<la::Vector<double>>(wmap, wbs);
  s.dw = std::make_unique<la::Vector<double>>(wmap, wbs);
  s.Jmat = std::make_unique<la::petsc::Matrix>(fem::petsc::create_matrix(*s.J_w), false);
  s.rw_p = la::petsc::create_vector_wrap(*s.rw);
  s.dw_p = la::petsc::create_vector_wrap(*s.dw);
  s.load_solver = std::make_unique<NodalLoadSolver>(s.R_s, s.M, s.q);
}

ShellWall::~ShellWall()
{
  Impl& s = *_impl;
  s.condensed.reset();
  s.load_solver.reset();
  for (Vec* v : {&s.rw_p, &s.dw_p, &s.r_red, &s.d_red})
    if (*v)
      VecDestroy(v);
  if (s.K)
    MatDestroy(&s.K);
  s.red.reset();
}

void ShellWall::load(std::span<const double> x, std::span<double> q)
{
  Impl& s = *_impl;
  if (x.size() != 3 * s.nn || q.size() != 3 * s.nn)
    throw std::invalid_argument("ShellWall::load: expected 3 values per node");
  auto ua = s.u->x()->mutable_array();
  for (std::size_t i = 0; i < s.nn; ++i)
    if (s.udof[i] >= 0)
      for (int k = 0; k < 3; ++k)
        ua[3 * s.udof[i] + k] = x[3 * i + k] - s.X[3 * i + k];
  if (s.distributed)
    s.u->x()->scatter_fwd();

  // Newton on Eq. 24b, warm-started from the last directors and tying fields; each
  // director increment is tangent to the current nodal director, then renormalized.
  if (!s.red)
  {
    s.frame_directors = s.directors();
    s.frames = tangent_frames(s.frame_directors);
    s.init_reduction();
  }
  else
    s.update_frames();
  FrameReduction* red = s.red.get();
  Vec r_red = s.r_red, d_red = s.d_red;
  // The state this call starts from: restored if Newton fails, so that the caller's
  // retry (RKC rejects the step and shrinks it) warm-starts from the last converged
  // directors, not from a diverged iterate.
  struct Saved
  {
    std::vector<double> w, frames, frame_directors;
  } saved;
  {
    auto wa = s.w->x()->array();
    saved.w.assign(wa.begin(), wa.end());
    saved.frames = s.frames;
    saved.frame_directors = s.frame_directors;
  }
  auto restore = [&]
  {
    auto wa = s.w->x()->mutable_array();
    std::copy(saved.w.begin(), saved.w.end(), wa.begin());
    s.frames = saved.frames;
    s.frame_directors = saved.frame_directors;
    s.red->update(s.frames);
    s.refactor = true;
  };
  Mat& K = s.K;
  // Modified Newton: the condensed Newton matrix is factored when the contraction
  // rate of the iteration degrades (or it fails), and reused across iterations and
  // time steps otherwise; the residual is always the exact one.
  const double atol = 1e-11 * s.G_s;
  double r0 = 0, rn = 0, rprev = 0;
  int it = 0;
  bool last_fresh = false; // the last solve used a matrix factored at that iteration
  using clk = std::chrono::steady_clock;
  auto since = [](clk::time_point t0)
  { return std::chrono::duration<double>(clk::now() - t0).count(); };
  for (;; ++it)
  {
    auto t0 = clk::now();
    auto ra = s.rw->mutable_array();
    std::fill(ra.begin(), ra.end(), 0.0);
    fem::assemble_vector<double>(ra, *s.R_w);
    if (s.distributed)
      s.rw->scatter_rev(std::plus<double>());
    MatMultTranspose(red->Q(), s.rw_p, r_red);
    VecNorm(r_red, NORM_2, &rn);
    s.t_assemble += since(t0);
    if (it == 0)
      r0 = rn;
    if (rn <= atol || (it > 0 && rn <= s.rtol * r0))
      break;
    if (it > 0 && rn > s.max_rate * rprev && !last_fresh)
      s.refactor = true; // slow contraction with a reused matrix
    if (it == 40 || !std::isfinite(rn))
    {
      restore();
      throw std::runtime_error("ShellWall: Newton on Eq. 24b did not converge (residual "
                               + std::to_string(rn) + " after " + std::to_string(it)
                               + " iterations, initial " + std::to_string(r0) + ")");
    }
    if (trace_iterations())
      std::fprintf(stderr, "newton:   it %d r %.3e%s\n", it, rn, s.refactor ? " refactor" : "");
    rprev = rn;
    if (s.refactor)
    {
      s.factor_newton_matrix();
      last_fresh = true;
    }
    else
      last_fresh = false;
    t0 = clk::now();
    s.condensed->solve(r_red, d_red);
    MatMult(red->Q(), d_red, s.dw_p);
    auto wa = s.w->x()->mutable_array();
    auto da = s.dw->array();
    for (std::size_t k = 0; k < s.n_owned; ++k) // Q d: the owned entries
      wa[k] -= da[k];
    s.normalize_directors();
    s.update_frames();
    s.t_solve += since(t0);
  }
  auto t_load0 = clk::now();
  // CAPSULE_NEWTON_TRACE=1: one line per call on stderr (diagnostics of hard solves).
  static const bool trace = std::getenv("CAPSULE_NEWTON_TRACE") != nullptr;
  if (trace)
    std::fprintf(stderr, "newton: it %d r0 %.3e r %.3e factorizations %ld negative pivots %d\n",
                 it, r0, rn, s.factorizations, s.negative_pivots_last);
  s.last_iterations = it;
  if (it > 0)
    s.worst_relative_residual = std::max(s.worst_relative_residual, rn / r0);
  s.worst_residual = std::max(s.worst_residual, rn / s.G_s);
  s.total_iterations += it;
  s.max_iterations = std::max(s.max_iterations, it);
  ++s.solves;

  // Load: M q = R_s (Eq. 24a), on the deformed surface.
  s.load_solver->solve();
  if (s.distributed)
    s.q->x()->scatter_fwd();
  gather_node_vectors(*s.q, s.udof, q);
  s.t_load += since(t_load0);
}

std::vector<double> ShellWall::principal_tensions()
{
  return cell_pairs_by_triangle(*_impl->tensions, _impl->cell_to_tri, _impl->num_triangles);
}

std::string ShellWall::name() const
{
  return _impl->tying == ShellTying::duran_liberman ? "shell/duran_liberman" : "shell/mitc3";
}

std::map<std::string, double> ShellWall::diagnostics() const
{
  const Impl& s = *_impl;
  // M_b = E h^3 / (12 (1 - nu^2)) = G h^3 / (6 (1 - nu)) (Eq. 13), K_b = M_b / (G_s ell^2)
  // (Eq. 18): alpha^2 / 3 for nu = 1/2.
  const double alpha = s.h / s.ell;
  int ranks = 1; // the ranks the wall is distributed over (1: whole on every rank)
  MPI_Comm_size(s.comm, &ranks);
  return {{"thickness", alpha},
          {"K_b", alpha * alpha / (6 * (1 - s.nu))},
          {"nu", s.nu},
          {"newton_iterations_mean",
           s.solves ? double(s.total_iterations) / double(s.solves) : 0.0},
          {"newton_iterations_max", double(s.max_iterations)},
          {"newton_relative_residual_max", s.worst_relative_residual},
          {"newton_residual_over_Gs_max", s.worst_residual},
          {"wall_solves", double(s.solves)},
          {"shell_seconds_newton_assembly", s.t_assemble},
          {"shell_seconds_newton_solve", s.t_solve},
          {"shell_seconds_newton_factor", s.t_factor},
          {"shell_factorizations", double(s.factorizations)},
          {"shell_negative_pivots_max", double(s.negative_pivots_max)},
          {"shell_saddle_factorizations", double(s.saddle_factorizations)},
          {"shell_seconds_newton_reduction", s.t_ptap},
          {"shell_seconds_load_and_mass", s.t_load},
          {"shell_ranks", double(ranks)}};
}

WallHealth ShellWall::health() const
{
  return {_impl->negative_pivots_max, _impl->saddle_factorizations};
}

std::map<std::string, std::vector<double>> ShellWall::state() const
{
  const Impl& s = *_impl;
  auto wa = s.w->x()->array();
  auto qa = s.q->x()->array();
  std::map<std::string, std::vector<double>> st;
  st["shell_w"].assign(wa.begin(), wa.end());
  st["shell_q"].assign(qa.begin(), qa.end()); // warm start of M q = R_s
  // The mid-surface displacement of the last load(): the tensions of a frame written
  // right after a resume come from it (issue 20).
  auto ua = s.u->x()->array();
  st["shell_u"].assign(ua.begin(), ua.end());
  st["shell_frames"] = s.frames;
  st["shell_frame_directors"] = s.frame_directors;
  st["shell_factor_w"] = s.factor_w;
  st["shell_factor_u"] = s.factor_u;
  st["shell_factor_frames"] = s.factor_frames;
  st["shell_counters"] = {double(s.red != nullptr), double(s.K != nullptr),
                          double(s.refactor), double(s.factorizations),
                          double(s.last_iterations), double(s.total_iterations),
                          double(s.solves), double(s.max_iterations), s.worst_relative_residual,
                          s.worst_residual, s.t_assemble, s.t_solve, s.t_load, s.t_ptap,
                          s.t_factor};
  st["shell_inertia"] = {double(s.negative_pivots_last), double(s.negative_pivots_max),
                         double(s.saddle_factorizations)};
  return st;
}

void ShellWall::restore_state(const std::map<std::string, std::vector<double>>& st)
{
  Impl& s = *_impl;
  auto get = [&](const std::string& k) -> const std::vector<double>&
  {
    auto it = st.find(k);
    if (it == st.end())
      throw std::runtime_error("the checkpoint holds no shell state '" + k
                               + "' (was it written by another capsule.wall?)");
    return it->second;
  };
  auto set_array = [](std::span<double> a, const std::vector<double>& v, const std::string& k)
  {
    if (v.size() != a.size())
      throw std::runtime_error("the checkpoint's shell state '" + k + "' has "
                               + std::to_string(v.size()) + " values, this mesh needs "
                               + std::to_string(a.size()));
    std::copy(v.begin(), v.end(), a.begin());
  };
  const auto& c = get("shell_counters");
  if (c.size() != 15)
    throw std::runtime_error("the checkpoint's shell counters have the wrong size");
  {
    // Checked on every rank before the collective rebuild below (a throw on one rank
    // alone would leave the others waiting).
    int bad = get("shell_frames").size() != 6 * s.np
              || get("shell_frame_directors").size() != 3 * s.np;
    MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, s.comm);
    if (bad)
      throw std::runtime_error("the checkpoint's shell frames do not fit this wall's "
                               "director points (another mesh, layout or rank count?)");
  }
  s.frames = get("shell_frames");
  s.frame_directors = get("shell_frame_directors");
  if (c[0] != 0)
  {
    if (!s.red)
      s.init_reduction();
    if (c[1] != 0)
    {
      // Rebuild the factorization the interrupted run was reusing: the Newton matrix at
      // the (w, u, frames) it was computed at, then the current state on top.
      set_array(s.w->x()->mutable_array(), get("shell_factor_w"), "shell_factor_w");
      set_array(s.u->x()->mutable_array(), get("shell_factor_u"), "shell_factor_u");
      std::vector<double> fr = get("shell_factor_frames");
      std::swap(s.frames, fr); // the factorization's frames
      s.red->update(s.frames);
      s.factor_newton_matrix();
      std::swap(s.frames, fr); // the current frames
    }
    s.red->update(s.frames);
  }
  set_array(s.w->x()->mutable_array(), get("shell_w"), "shell_w");
  set_array(s.q->x()->mutable_array(), get("shell_q"), "shell_q");
  if (st.count("shell_u"))
    set_array(s.u->x()->mutable_array(), get("shell_u"), "shell_u");
  s.refactor = c[2] != 0;
  s.factorizations = long(c[3]);
  s.last_iterations = int(c[4]);
  s.total_iterations = long(c[5]);
  s.solves = long(c[6]);
  s.max_iterations = int(c[7]);
  s.worst_relative_residual = c[8], s.worst_residual = c[9];
  s.t_assemble = c[10], s.t_solve = c[11], s.t_load = c[12], s.t_ptap = c[13];
  s.t_factor = c[14];
  if (auto it = st.find("shell_inertia"); it != st.end() && it->second.size() == 3)
  {
    s.negative_pivots_last = int(it->second[0]);
    s.negative_pivots_max = int(it->second[1]);
    s.saddle_factorizations = long(it->second[2]);
  }
}

int ShellWall::last_newton_iterations() const { return _impl->last_iterations; }

} // namespace capsule::wall
