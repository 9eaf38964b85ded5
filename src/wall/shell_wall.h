// Thin-shell wall of the capsule (Reissner-Mindlin, MITC3; forms/shell/mitc3_capsule.py).
#pragma once

#include "mesh/surface_mesh.h"
#include "wall/wall_model.h"
#include "wall/shell_static.h"

#include <memory>
#include <mpi.h>

namespace capsule::wall
{

/// Shell wall of thickness h = alpha ell of a generalized Hooke material (Eq. 7) with
/// bulk shear modulus G and Poisson ratio nu. Each load() solves Eq. 24b by Newton for
/// the directors and tying fields, warm-started from the previous call, then Eq. 24a
/// for q. Tying: MITC3 (P1 unit nodal directors, forms/shell/mitc3_capsule.py) or
/// Duran-Liberman (P2 directors at the nodes and edge midpoints, each kept at its
/// reference length, forms/shell/dl_capsule.py).
class ShellWall : public WallModel
{
public:
  /// @p length_unit ell, for the reported alpha = h / ell and K_b = M_b / (G_s ell^2);
  /// Newton stops at |r| <= @p newton_rtol |r_0| (capsule.shell_newton_rtol).
  /// @p comm: MPI_COMM_SELF (every rank holds the whole wall and computes the serial
  /// load bit for bit) or the run's communicator (the wall is partitioned over its
  /// ranks; MITC3 only; collective). load() and every call with a state are collective
  /// on @p comm; x and q are whole (every node) on every rank.
  ShellWall(const mesh::SurfaceMesh& reference, double G, double thickness, double nu = 0.5,
            double shear_factor = 5.0 / 6.0, double length_unit = 1.0,
            ShellTying tying = ShellTying::mitc3, double newton_rtol = 1e-5,
            MPI_Comm comm = MPI_COMM_SELF);
  ~ShellWall() override;

  void load(std::span<const double> x, std::span<double> q) override;
  std::vector<double> principal_tensions() override;
  std::string name() const override;
  std::string law() const override { return "hooke (3D, nu = 1/2)"; }
  std::map<std::string, double> diagnostics() const override;
  /// The inertia of the condensed director Hessian over all factorizations.
  WallHealth health() const override;
  /// Directors, tying fields, frames, the load's warm start, and the state at which the
  /// reused Newton factorization was computed (rebuilt on restore).
  std::map<std::string, std::vector<double>> state() const override;
  void restore_state(const std::map<std::string, std::vector<double>>& state) override;

  /// Newton iterations of the last load().
  int last_newton_iterations() const;

private:
  struct Impl;
  std::unique_ptr<Impl> _impl;
};

} // namespace capsule::wall
