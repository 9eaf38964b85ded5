// Membrane wall (no bending): a UFL law from forms/laws/ assembled by DOLFINx.
#pragma once

#include "mesh/surface_mesh.h"
#include "wall/wall_model.h"

#include <map>
#include <memory>
#include <string>

namespace capsule::wall
{

/// Membrane wall whose strain energy is the law @p law_name of forms/laws/.
/// Keeps DOLFINx out of this header (pimpl).
class MembraneWall : public WallModel
{
public:
  /// @param reference  undeformed mid-surface (checked, outward), which is the
  ///                   reference configuration of the law
  /// @param law_name   a law of membrane_laws(), e.g. "hooke"
  /// @param G_s        small-strain surface shear modulus
  /// @param parameters values of the law's other constants (missing ones take the
  ///                   law's defaults; unknown names are an error)
  MembraneWall(const mesh::SurfaceMesh& reference, const std::string& law_name,
               double G_s, const std::map<std::string, double>& parameters = {});
  ~MembraneWall() override;

  void load(std::span<const double> x, std::span<double> q) override;
  std::vector<double> principal_tensions() override;
  std::string name() const override;
  std::string law() const override;

  /// Iterations of the last mass-matrix solve.
  int last_solve_iterations() const;
  /// Cells of the distributed DOLFINx mesh on the least and most loaded rank, and the
  /// seconds spent in assembly (R_s, M) and in the mass-matrix solve.
  std::map<std::string, double> diagnostics() const override;
  /// The warm start of the mass-matrix solve (rank-local).
  std::map<std::string, std::vector<double>> state() const override;
  void restore_state(const std::map<std::string, std::vector<double>>& state) override;

private:
  struct Impl;
  std::unique_ptr<Impl> _impl;
};

} // namespace capsule::wall
