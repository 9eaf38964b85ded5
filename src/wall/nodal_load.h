// The load step shared by every wall model: M q = R_s (Eq. 22-24a) with M the mass matrix
// of the deformed surface, and per-triangle evaluation of a 2-vector expression (the
// principal tensions). DOLFINx heavy: included only by wall .cpp files.
#pragma once

#include <dolfinx/fem/Expression.h>
#include <dolfinx/fem/Form.h>
#include <dolfinx/fem/Function.h>
#include <dolfinx/la/Vector.h>
#include <dolfinx/la/petsc.h>
#include <petscksp.h>

#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace capsule::wall
{

/// Assembles R_s and M and solves M q = R_s by CG/Jacobi (M is an SPD mass matrix) to a
/// relative residual of 1e-13, warm-started from the previous q.
class NodalLoadSolver
{
public:
  /// @p R: the linear form R_s; @p M: the bilinear mass form; @p q: the P1 load field.
  NodalLoadSolver(std::shared_ptr<const dolfinx::fem::Form<double>> R,
                  std::shared_ptr<const dolfinx::fem::Form<double>> M,
                  std::shared_ptr<dolfinx::fem::Function<double>> q);
  ~NodalLoadSolver();
  NodalLoadSolver(const NodalLoadSolver&) = delete;
  NodalLoadSolver& operator=(const NodalLoadSolver&) = delete;

  /// Assemble at the current coefficients and solve; throws if CG does not converge.
  /// Returns the CG iterations.
  int solve();

  /// A nodal force added to R_s after its assembly and before the solve (e.g. the
  /// gradient of a bending energy): called with the assembled vector (owned dofs then
  /// ghosts, 3 per dof); it must add to the owned dofs only.
  void set_added_force(std::function<void(std::span<double>)> add) { _add = std::move(add); }

  /// Assemble the mass matrix at the current displacement without solving (a wall
  /// restored from a checkpoint, whose tangent solves with it). Collective.
  void assemble_mass();

  /// Solve M x = @p b with the mass matrix of the last solve() (the state of the last
  /// load), from x = 0, to the same tolerance; @p b and @p x are PETSc vectors of its
  /// space. Throws if CG does not converge. Returns the CG iterations.
  int solve_mass(Vec b, Vec x);

  /// Seconds spent so far assembling (R_s and M) and in the CG solve.
  double seconds_assembly() const { return _t_assembly; }
  double seconds_solve() const { return _t_solve; }

private:
  /// CG on the mass matrix of the last solve(): M x = b from x; throws naming @p what.
  int cg(Vec b, Vec x, const char* what);

  double _t_assembly = 0, _t_solve = 0;
  std::function<void(std::span<double>)> _add;
  std::shared_ptr<const dolfinx::fem::Form<double>> _R, _M;
  std::shared_ptr<dolfinx::fem::Function<double>> _q;
  dolfinx::la::Vector<double> _b;
  dolfinx::la::petsc::Matrix _A;
  Vec _b_p = nullptr, _q_p = nullptr;
  KSP _ksp = nullptr;
};

/// Evaluate the 2-component cell expression @p e on every local cell and return it in
/// the reference triangle order (2 values per triangle, all @p num_triangles, summed
/// over the ranks of the expression's mesh: collective on its communicator).
std::vector<double> cell_pairs_by_triangle(const dolfinx::fem::Expression<double>& e,
                                           const std::vector<std::int32_t>& cell_to_tri,
                                           std::size_t num_triangles);

/// Gather a blocked (3 per node) P1 function into reference node order on every rank:
/// each rank contributes its owned nodes (@p node_to_dof, -1 for absent nodes), and
/// the sum over the ranks of the function's mesh fills @p out (3 per node). Collective
/// on that mesh's communicator.
void gather_node_vectors(const dolfinx::fem::Function<double>& f,
                         const std::vector<std::int32_t>& node_to_dof, std::span<double> out);

} // namespace capsule::wall
