// Thin-shell wall of the capsule (Reissner-Mindlin, MITC3; forms/shell/mitc3_capsule.py).
#pragma once

#include "mesh/surface_mesh.h"
#include "wall/wall_model.h"

#include <memory>

namespace capsule::wall
{

/// Shell wall of thickness h = alpha ell of a generalized Hooke material (Eq. 7) with
/// bulk shear modulus G and Poisson ratio nu. Each load() solves Eq. 24b by Newton for
/// the unit nodal directors and tying fields, warm-started from the previous call, then
/// Eq. 24a for q.
class ShellWall : public WallModel
{
public:
  ShellWall(const mesh::SurfaceMesh& reference, double G, double thickness, double nu = 0.5,
            double shear_factor = 5.0 / 6.0);
  ~ShellWall() override;

  void load(std::span<const double> x, std::span<double> q) override;
  std::vector<double> principal_tensions() override;
  std::string name() const override;
  std::map<std::string, double> diagnostics() const override;
  /// Nothing to commit: the directors are warm-started as they are.
  void accept() override;

  /// Newton iterations of the last load().
  int last_newton_iterations() const;

private:
  struct Impl;
  std::unique_ptr<Impl> _impl;
};

} // namespace capsule::wall
