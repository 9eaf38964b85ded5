// Planar extensional flow u_inf = eps_dot (x, -y, 0).
#pragma once

#include "flow/background_flow.h"

namespace capsule::flow
{

/// Planar (2D) extension, stretching along x and compressing along y; irrotational.
/// Ca_s = mu eps_dot ell / G_s. Its strain-rate tensor equals that of a simple shear at
/// gamma_dot = 2 eps_dot, so at small deformation D12 = (25/12) (2 Ca_s) with the long
/// axis on x (Barthes-Biesel & Rallison 1981).
class PlanarExtension : public BackgroundFlow
{
public:
  /// @p eps_dot extension rate (> 0)
  explicit PlanarExtension(double eps_dot = 1.0);
  void add_velocity(std::span<const double> x, std::span<double> v) const override;
  double max_speed(std::span<const double> x) const override;
  std::array<double, 9> gradient() const override;
  double rate() const override { return _eps_dot; }
  std::string name() const override { return "planar_extension"; }
  std::string description() const override;

private:
  double _eps_dot;
};

} // namespace capsule::flow
