// Time integrators of Eq. 15, dx/dt = v(x): they advance node positions given a velocity
// callable and keep their own statistics. Each integrator is one class in one file.
#pragma once

#include "time/linearization.h"

#include <functional>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace capsule::time
{

/// v = f(x): the node velocities (3 per node) at node positions x (3 per node). The
/// system is autonomous (the undisturbed flows are steady).
using VelocityFunction = std::function<void(std::span<const double> x, std::span<double> v)>;

/// Thrown by a VelocityFunction that cannot evaluate at x (e.g. the wall solve fails on
/// a shape torn apart by an unstable step). Adaptive integrators retry a smaller step.
class EvaluationFailure : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// What one call of Integrator::step did.
struct StepResult
{
  double h = 0;              ///< the step taken: x_new is the state at t + h
  double h_next = 0;         ///< the step proposed for the next call
  bool end_velocity = false; ///< v_end holds f(x_new) (first-same-as-last reuse)
};

/// A one-step method for dx/dt = f(x) (explicit, or linearly implicit over a
/// Linearization of f).
class Integrator
{
public:
  virtual ~Integrator() = default;

  /// Name as in the scene's time.scheme.
  virtual std::string name() const = 0;

  /// Order of accuracy.
  virtual int order() const = 0;

  /// Length beta of the real stability interval [-beta, 0] of h lambda with the current
  /// settings (Euler and Heun: 2; RKC with s stages: about 0.65 s^2).
  virtual double stability_interval() const = 0;

  /// True if step() chooses its own step size (embedded error control).
  virtual bool adaptive() const { return false; }

  /// The spectral radius of the velocity Jacobian the last step was sized for (with
  /// any safety factor), for messages; 0 for schemes that do not estimate it.
  virtual double spectral_radius() const { return 0; }

  /// Advance the state @p x (with @p v0 = f(x)) by a step of at most @p h: x_new is the
  /// state at t + result.h. Fixed-step methods take exactly h. Throws EvaluationFailure
  /// when f does and the method cannot recover.
  virtual StepResult step(double h, std::span<const double> x, std::span<const double> v0,
                          std::span<double> x_new, std::span<double> v_end,
                          const VelocityFunction& f)
      = 0;

  /// True for a linearly implicit scheme: step() solves with the Linearization given
  /// by set_linearization().
  virtual bool linearly_implicit() const { return false; }
  /// The J a linearly implicit scheme solves with (ignored by the explicit ones).
  virtual void set_linearization(Linearization* lin) { (void)lin; }

  /// Counters and measured quantities (evaluations, stages, rejected steps, ...).
  virtual std::map<std::string, double> statistics() const { return {}; }

  /// What the next step() depends on besides its arguments (estimates, controller
  /// history, counters) as named arrays, for checkpoints; none for Euler and Heun.
  virtual std::map<std::string, std::vector<double>> state() const { return {}; }
  /// Restore a state(); throws std::runtime_error on a missing array.
  virtual void restore_state(const std::map<std::string, std::vector<double>>& state)
  {
    (void)state;
  }
};

} // namespace capsule::time
