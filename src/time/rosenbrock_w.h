// A linearly implicit one-step method for dx/dt = f(x): the Rosenbrock-W method ROS2 of
// Verwer, Spee, Blom & Hundsdorfer (SIAM J. Sci. Comput. 20, 1999), second order for any
// approximation J of df/dx, L-stable with gamma = 1 + 1/sqrt(2), with its embedded
// first-order solution for error control. Each stage solves (I - h gamma J) k = r by
// preconditioned GMRES (numerics/gmres.h) over the Linearization's J.
#pragma once

#include "time/integrator.h"
#include "time/linearization.h"

#include <cmath>
#include <optional>
#include <vector>

namespace capsule::time
{

/// Settings of the ROS2 integrator.
struct RosenbrockOptions
{
  /// A step is accepted when max_i |est_i| <= tolerance, est_i the difference between
  /// the second- and first-order solutions at node i (the first-order solution's local
  /// error, ~ h^2): the second-order solution's global error then grows by about
  /// tolerance per unit time, as RKC's does with its tolerance (per unit time of an
  /// O(h^3) estimate). A criterion per unit time on this O(h^2) estimate would force
  /// h ~ tolerance (measured: 10^5 steps at 1e-5 on a problem RKC does in 10^2).
  double tolerance = 1e-4;
  /// Fixed step (time.dt): no error control.
  std::optional<double> fixed_step;
  double first_step = 1e-2; ///< first step when adaptive
  double max_step = 0.25;   ///< largest step when adaptive (as RKC's, same reason)
  /// Length scale of the state (ell) of the Krylov tolerance.
  double length_scale = 1.0;
  /// Each stage's Krylov residual (RMS per node, velocity units) is at most
  /// krylov_fraction * tolerance * length_scale (with a fixed step: a relative residual
  /// of krylov_rtol).
  double krylov_fraction = 0.1;
  double krylov_rtol = 1e-6;
  int krylov_restart = 40;
  int krylov_max_iterations = 300; ///< per solve; more rejects the step (halved)
};

/// ROS2: (I - h g J) k1 = f(x); (I - h g J) k2 = f(x + h k1) - 2 k1;
/// x_new = x + h (3/2 k1 + 1/2 k2); the embedded x + h k1 is first order. Two
/// evaluations of f per step (one at x, given) and two linear solves with one
/// preconditioner.
class RosenbrockW : public Integrator
{
public:
  explicit RosenbrockW(const RosenbrockOptions& opt);
  std::string name() const override { return "ros2"; }
  int order() const override { return 2; }
  /// L-stable: the whole negative real axis.
  double stability_interval() const override { return INFINITY; }
  bool adaptive() const override { return !_opt.fixed_step; }
  bool linearly_implicit() const override { return true; }
  /// The J the stages solve with (required before step()).
  void set_linearization(Linearization* lin) override { _lin = lin; }
  Linearization* linearization() const { return _lin; }
  StepResult step(double h, std::span<const double> x, std::span<const double> v0,
                  std::span<double> x_new, std::span<double> v_end,
                  const VelocityFunction& f) override;
  std::map<std::string, double> statistics() const override;
  std::map<std::string, std::vector<double>> state() const override;
  void restore_state(const std::map<std::string, std::vector<double>>& state) override;

  static constexpr double gamma = 1.0 + 0.70710678118654752440;

private:
  /// One ROS2 step of size h into x_new with the error estimate est; false if a
  /// Krylov solve did not converge.
  bool ros2_step(double h, std::span<const double> x, std::span<const double> v0,
                 std::span<double> x_new, std::span<double> est, const VelocityFunction& f);
  /// Solve (I - h gamma J) k = r; false if GMRES did not converge.
  bool solve(double hg, std::span<const double> r, std::span<double> k);

  RosenbrockOptions _opt;
  Linearization* _lin = nullptr;
  std::vector<double> _k1, _k2, _y, _fy, _r, _est, _w;
  double _prepared_c = 0;
  bool _last_rejected = false;
  long _accepted = 0, _rejected = 0, _failed_evaluations = 0, _failed_solves = 0,
       _evaluations = 0, _solves = 0, _krylov = 0, _preconditioners = 0;
  int _krylov_max = 0;
};

} // namespace capsule::time
