// Linearly implicit one-step methods for dx/dt = f(x): Rosenbrock-W methods, which keep
// their order for any approximation J of df/dx (Steihaug & Wolfbrandt 1979). Each stage
// solves (I - h gamma J) k = r by preconditioned GMRES (numerics/gmres.h) over the
// Linearization's J. Two tableaus:
//  - ROS2 of Verwer, Spee, Blom & Hundsdorfer (SIAM J. Sci. Comput. 20, 1999): second
//    order, L-stable with gamma = 1 + 1/sqrt(2), an embedded first-order solution;
//  - ROS34PW2 of Rang & Angermann (BIT 45, 2005): third order as a W-method, stiffly
//    accurate, four stages (three new evaluations), an embedded second-order solution.
#pragma once

#include "time/integrator.h"
#include "time/linearization.h"

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace capsule::time
{

/// A Rosenbrock-W method in the form without products by J:
///   (I - h gamma J) k_i = f(x + h sum_{j<i} a_ij k_j) + sum_{j<i} c_ij k_j,
///   x_new = x + h sum_i b_i k_i,  x_hat = x + h sum_i b_hat_i k_i.
struct RosenbrockTableau
{
  std::string name;
  int order = 2;          ///< of x_new
  int embedded_order = 1; ///< of x_hat
  double gamma = 0;
  int stages = 0;
  std::vector<double> a, c; ///< stages x stages, row major, strictly lower
  std::vector<double> b, b_hat;

  /// ROS2 (Verwer et al. 1999).
  static RosenbrockTableau ros2();
  /// ROS34PW2 (Rang & Angermann 2005), from its published (alpha, Gamma, b, b_hat) by
  /// the transformation that removes the products by J (Hairer & Wanner IV.7).
  static RosenbrockTableau ros34pw2();
};

/// Settings of the Rosenbrock-W integrators.
struct RosenbrockOptions
{
  /// A step is accepted when its embedded estimate is small: est_i = x_new - x_hat at node
  /// i. ROS2 (x_hat first order, est ~ h^2): max_i |est_i| <= tolerance per step, so the
  /// second-order solution's global error grows by about tolerance per unit time, as
  /// RKC's does with its tolerance (per unit time of an O(h^3) estimate); a criterion
  /// per unit time on this O(h^2) estimate would force h ~ tolerance (measured: 10^5
  /// steps at 1e-5 on a problem RKC does in 10^2). ROS34PW2 (est ~ h^3): max_i |est_i|
  /// <= tolerance * h, per unit time, as RKC.
  double tolerance = 1e-4;
  /// Fixed step (time.dt): no error control.
  std::optional<double> fixed_step;
  double first_step = 1e-2; ///< first step when adaptive (the driver starts at 1e-2 too)
  double max_step = 0.25;   ///< largest step when adaptive (as RKC's, same reason)
  /// Length scale of the state (ell) of the Krylov tolerance.
  double length_scale = 1.0;
  /// Each stage's Krylov residual (RMS per node, velocity units) is at most
  /// krylov_fraction * tolerance * length_scale (with a fixed step: a relative residual
  /// of krylov_rtol).
  double krylov_fraction = 0.1;
  double krylov_rtol = 1e-6;
  int krylov_restart = 40;
  int krylov_max_iterations = 300; ///< per solve; more rejects the step (h / 4)
};

/// A Rosenbrock-W integrator of a given tableau: per step, stages - 1 evaluations of f at
/// stage states (the first stage uses f(x), given), one linear solve per stage with one
/// preconditioner, and f(x_new) for the next step (returned as v_end).
class RosenbrockW : public Integrator
{
public:
  RosenbrockW(const RosenbrockOptions& opt, RosenbrockTableau tableau = RosenbrockTableau::ros2());
  std::string name() const override { return _tab.name; }
  int order() const override { return _tab.order; }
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

  const RosenbrockTableau& tableau() const { return _tab; }
  /// ROS2's gamma, 1 + 1/sqrt(2).
  static constexpr double gamma = 1.0 + 0.70710678118654752440;

private:
  /// One step of size h into x_new with the error estimate est; false if a Krylov solve
  /// did not converge.
  bool rosenbrock_step(double h, std::span<const double> x, std::span<const double> v0,
                       std::span<double> x_new, std::span<double> est, const VelocityFunction& f);
  /// Solve (I - h gamma J) k = r; false if GMRES did not converge.
  bool solve(double hg, std::span<const double> r, std::span<double> k);

  RosenbrockOptions _opt;
  RosenbrockTableau _tab;
  std::string _key; ///< statistics' prefix ("ros2")
  Linearization* _lin = nullptr;
  std::vector<std::vector<double>> _k;
  std::vector<double> _y, _fy, _r, _est, _w;
  double _prepared_c = 0;
  bool _last_rejected = false;
  long _accepted = 0, _rejected = 0, _failed_evaluations = 0, _failed_solves = 0,
       _evaluations = 0, _solves = 0, _krylov = 0, _preconditioners = 0;
  int _krylov_max = 0;
};

} // namespace capsule::time
