// Simple shear flow u_inf = gamma_dot (y, 0, 0) (Eq. 1 of the paper).
#pragma once

#include "flow/background_flow.h"

namespace capsule::flow
{

/// Simple shear in the xy plane, vorticity along -z; Ca_s = mu gamma_dot ell / G_s (Eq. 17).
class SimpleShear : public BackgroundFlow
{
public:
  /// @p gamma_dot shear rate (> 0)
  explicit SimpleShear(double gamma_dot = 1.0);
  void add_velocity(std::span<const double> x, std::span<double> v) const override;
  double max_speed(std::span<const double> x) const override;
  std::array<double, 9> gradient() const override;
  double rate() const override { return _gamma_dot; }
  std::string name() const override { return "shear"; }
  std::string description() const override;

private:
  double _gamma_dot;
};

} // namespace capsule::flow
