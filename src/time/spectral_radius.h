// The spectral radius of the velocity Jacobian df/dx by nonlinear power iteration: what
// RKC chooses its stages from, and what the default Euler/Heun step is scaled by for
// walls stiffer than the Hooke membrane (driver/run_setup.cpp).
#pragma once

#include "time/integrator.h"

#include <span>
#include <vector>

namespace capsule::time
{

/// Power iteration on finite differences f(x + d) - f(x), warm-started from the previous
/// direction (a deterministic pseudo-random one at first, so runs are reproducible).
class SpectralRadiusEstimator
{
public:
  /// @p length_scale (ell) sets the perturbation: 1e-6 ell RMS per node.
  explicit SpectralRadiusEstimator(double length_scale = 1.0) : _length(length_scale) {}

  /// The spectral radius of df/dx at @p x (with @p v0 = f(x)), without a safety factor.
  /// Costs one f per iteration (at most 30 for the first estimate, 10 after).
  double estimate(std::span<const double> x, std::span<const double> v0,
                  const VelocityFunction& f);

  /// Evaluations of f spent, estimates made.
  long evaluations() const { return _evaluations; }
  long estimates() const { return _estimates; }

  /// The current direction (for checkpoints) and its restoration with the counters.
  const std::vector<double>& direction() const { return _dir; }
  void restore(std::vector<double> direction, long evaluations, long estimates);

private:
  double _length;
  std::vector<double> _dir, _xp, _fp;
  long _evaluations = 0, _estimates = 0;
};

} // namespace capsule::time
