#include "wall/wall_factory.h"

#include "wall/membrane_wall.h"
#include "wall/shell_wall.h"

namespace capsule::wall
{

WallParameters wall_parameters(const io::Scene& sc)
{
  WallParameters p;
  const double mu = 1.0, rate = 1.0, ell = sc.radius;
  if (sc.Ca_v)
  {
    p.Ca_v = *sc.Ca_v;
    p.Ca_s = *sc.Ca_v / *sc.thickness; // Eq. 17 (load_scene checked the thickness)
  }
  else
  {
    p.Ca_s = sc.Ca_s;
    if (sc.wall == "shell")
      p.Ca_v = sc.Ca_s * *sc.thickness;
  }
  p.G_s = mu * rate * ell / p.Ca_s; // Eq. 17
  return p;
}

std::unique_ptr<WallModel> make_wall(const io::Scene& sc, const mesh::SurfaceMesh& reference)
{
  const WallParameters p = wall_parameters(sc);
  if (sc.wall == "shell")
  {
    const double h = *sc.thickness * sc.radius; // wall thickness alpha ell
    const ShellTying tying = sc.shell_tying == "duran_liberman" ? ShellTying::duran_liberman
                                                                : ShellTying::mitc3;
    return std::make_unique<ShellWall>(
        reference, p.G_s / h, h, 0.5, 5.0 / 6.0, sc.radius, tying, sc.shell_newton_rtol,
        sc.shell_layout == "distributed" ? MPI_COMM_WORLD : MPI_COMM_SELF);
  }
  std::optional<MembraneBending> bending;
  if (sc.bending_modulus) // E_b = kappa / (G_s ell^2), c0 given as c0 ell
    bending = MembraneBending{*sc.bending_modulus * p.G_s * sc.radius * sc.radius,
                              sc.spontaneous_curvature / sc.radius};
  return std::make_unique<MembraneWall>(reference, sc.law, p.G_s, sc.law_parameters, bending);
}

} // namespace capsule::wall
