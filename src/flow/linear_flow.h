// A general linear flow u_inf = L x with a traceless velocity gradient L.
#pragma once

#include "flow/background_flow.h"

namespace capsule::flow
{

/// u_inf = L x. L is given in units of the reference rate (rate() = 1): Ca_s =
/// mu ell / (G_s T) with T the time unit in which L is written. L = [[0,1,0],[0,0,0],
/// [0,0,0]] is the simple shear, diag(1,-1,0) the planar extension.
class LinearFlow : public BackgroundFlow
{
public:
  /// @p L row major; throws std::invalid_argument unless finite and traceless
  /// (|tr L| <= 1e-12 max |L_ij|: the Stokeslet flow is divergence free).
  explicit LinearFlow(const std::array<double, 9>& L);
  void add_velocity(std::span<const double> x, std::span<double> v) const override;
  double max_speed(std::span<const double> x) const override;
  std::array<double, 9> gradient() const override { return _L; }
  double rate() const override { return 1.0; }
  std::string name() const override { return "linear"; }
  std::string description() const override;

private:
  std::array<double, 9> _L;
};

} // namespace capsule::flow
