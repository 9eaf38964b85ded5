// Turn a scene into a wall model: the one place that converts the scene's capillary
// numbers and thickness into the wall's moduli (Eq. 16-18).
#pragma once

#include "io/scene.h"
#include "mesh/surface_mesh.h"
#include "wall/wall_model.h"

#include <memory>
#include <optional>

namespace capsule::wall
{

/// The dimensionless groups of a scene, in the units of a run (ell = mu = rate = 1).
struct WallParameters
{
  double Ca_s = 0;             ///< surface capillary number mu rate ell / G_s (Eq. 17)
  std::optional<double> Ca_v;  ///< bulk capillary number mu rate / G (Eq. 16), shell only
  double G_s = 0;              ///< surface shear modulus = 1 / Ca_s
};

/// Ca_s from flow.Ca_s, or from flow.Ca_v / capsule.thickness (Eq. 17); G_s = mu rate
/// ell / Ca_s with mu = rate = 1 and ell = capsule.radius.
WallParameters wall_parameters(const io::Scene& scene);

/// The wall of @p scene on @p reference: MembraneWall(capsule.law) or ShellWall (3D Hooke,
/// nu = 1/2, G = G_s / h, h = alpha ell). Throws on bad law names or parameters.
std::unique_ptr<WallModel> make_wall(const io::Scene& scene, const mesh::SurfaceMesh& reference);

} // namespace capsule::wall
