// Membrane wall (no bending): a UFL law from forms/laws/ assembled by DOLFINx.
#pragma once

#include "mesh/surface_mesh.h"
#include "wall/wall_model.h"

#include <map>
#include <memory>
#include <optional>
#include <string>

namespace capsule::wall
{

/// A bending energy added to a membrane law (red-cell walls): the Helfrich energy of
/// wall/helfrich_bending.h with modulus kappa (energy, in the run's units) and
/// spontaneous curvature c0.
struct MembraneBending
{
  double kappa = 0;
  double c0 = 0;
};

/// Membrane wall whose strain energy is the law @p law_name of forms/laws/, plus an
/// optional bending energy of the surface. Keeps DOLFINx out of this header (pimpl).
class MembraneWall : public WallModel
{
public:
  /// @param reference  undeformed mid-surface (checked, outward), which is the
  ///                   reference configuration of the law
  /// @param law_name   a law of membrane_laws(), e.g. "hooke"
  /// @param G_s        small-strain surface shear modulus
  /// @param parameters values of the law's other constants (missing ones take the
  ///                   law's defaults; unknown names are an error)
  /// @param bending    a bending energy whose gradient is added to R_s before the
  ///                   mass solve (M q = R_s + dE_b/dx); none: a pure membrane
  MembraneWall(const mesh::SurfaceMesh& reference, const std::string& law_name,
               double G_s, const std::map<std::string, double>& parameters = {},
               std::optional<MembraneBending> bending = std::nullopt);
  ~MembraneWall() override;

  void load(std::span<const double> x, std::span<double> q) override;
  /// The law's tangent from its UFL energy (membrane_tangent: M dq = K_s du, including
  /// the deformed mass matrix's own change), plus a Helfrich energy's Hessian by central
  /// differences of its exact gradient.
  bool has_tangent() const override;
  void apply_tangent(std::span<const double> dx, std::span<double> dq) override;
  bool tangent_blocks(std::vector<TangentBlock>& blocks) override;
  std::vector<double> principal_tensions() override;
  std::string name() const override;
  std::string law() const override;

  /// Iterations of the last mass-matrix solve.
  int last_solve_iterations() const;
  /// Cells of the distributed DOLFINx mesh on the least and most loaded rank, and the
  /// seconds spent in assembly (R_s, M) and in the mass-matrix solve; with bending its
  /// modulus "bending_kappa", "spontaneous_curvature" and the last "bending_energy".
  std::map<std::string, double> diagnostics() const override;
  /// The warm start of the mass-matrix solve (rank-local).
  std::map<std::string, std::vector<double>> state() const override;
  void restore_state(const std::map<std::string, std::vector<double>>& state) override;

private:
  /// Build the tangent's form and matrix on first use and assemble it at the state of
  /// the last load() (once per load()).
  void assemble_tangent();
  struct Impl;
  std::unique_ptr<Impl> _impl;
};

} // namespace capsule::wall
