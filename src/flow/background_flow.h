// The undisturbed flow u_inf(x) in which the capsule is suspended (Eq. 1 for simple shear).
#pragma once

#include <array>
#include <span>
#include <string>

namespace capsule::flow
{

/// A linear undisturbed flow u_inf(x) = L x. Units: the capsule radius ell and the flow's
/// reference rate (its rate(), which defines Ca_s = mu rate ell / G_s and the time unit)
/// are 1 in a run. Each flow is one class in one file of src/flow/.
class BackgroundFlow
{
public:
  virtual ~BackgroundFlow() = default;

  /// Add u_inf(x_i) to v_i for every node i (3 values per node).
  virtual void add_velocity(std::span<const double> x, std::span<double> v) const = 0;

  /// Largest |u_inf(x_i)| over the nodes (the flow speed that run-away detection compares
  /// node speeds with).
  virtual double max_speed(std::span<const double> x) const = 0;

  /// Velocity gradient L (row major, L[3 i + j] = d u_i / d x_j), traceless.
  virtual std::array<double, 9> gradient() const = 0;

  /// The reference rate that defines the capillary number and the time unit.
  virtual double rate() const = 0;

  /// Name as in the scene's flow.type ("shear", "planar_extension", "linear", "rest").
  virtual std::string name() const = 0;

  /// One line for the log and --help: the flow and the rate Ca_s is defined with.
  virtual std::string description() const = 0;
};

} // namespace capsule::flow
