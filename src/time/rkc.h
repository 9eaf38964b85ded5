// Second-order Runge-Kutta-Chebyshev (RKC) method with damping, automatic stage count
// from an estimated spectral radius and embedded error control (Sommeijer, Shampine &
// Verwer, J. Comput. Appl. Math. 88, 1998; Verwer, Hundsdorfer & Sommeijer, Numer. Math.
// 57, 1990 for the coefficients).
#pragma once

#include "time/integrator.h"
#include "time/spectral_radius.h"

#include <optional>
#include <vector>

namespace capsule::time
{

/// Settings of the RKC integrator.
struct RkcOptions
{
  /// Local error per unit time allowed in any node position: a step h is accepted when
  /// max_i |est_i| <= tolerance * h (est_i the embedded estimate of node i's position
  /// error), so the global position error grows at most ~ tolerance per unit time.
  double tolerance = 1e-4;
  /// Fixed step (time.dt): no error control, the stages follow from rho.
  std::optional<double> fixed_step;
  /// Re-estimate the spectral radius every this many accepted steps, or after this
  /// much time (1/rate: rho grows as the capsule deforms, measured x2 from rest to the
  /// steady shape at Ca_s = 0.6), and after a rejection.
  int spectral_refresh = 25;
  double spectral_refresh_time = 0.5;
  /// Safety factor on the power-iteration estimate (which converges from below).
  double spectral_safety = 1.2;
  /// Largest stage count (the recurrence is stable to several hundred; memory is 5 states).
  int max_stages = 200;
  /// First step when adaptive.
  double first_step = 1e-2;
  /// Largest step when adaptive, in 1/rate: a tank-treading node turns by about
  /// rate h / 2, and the embedded estimate is asymptotic (it fails to see the error of
  /// steps of order one: measured, tolerance 0.1 accepted steps of ~1 with D12 19 % off).
  double max_step = 0.25;
  /// Fixed stage count (time.stages, with a fixed step: stability maps); 0 = from rho.
  int fixed_stages = 0;
  /// Length scale of the state (ell): sets the finite-difference perturbation of the
  /// power iteration (1e-6 ell RMS per node).
  double length_scale = 1.0;
};

/// RKC2 with damping eps = 2/13: s stages, real stability interval
/// beta(s) = (2/3)(s^2 - 1)(1 - 2 eps/15) ~ 0.653 s^2, second order for s >= 2.
class Rkc : public Integrator
{
public:
  explicit Rkc(const RkcOptions& opt);
  std::string name() const override { return "rkc"; }
  int order() const override { return 2; }
  /// beta(s) of the last step's stage count.
  double stability_interval() const override;
  bool adaptive() const override { return !_opt.fixed_step; }
  StepResult step(double h, std::span<const double> x, std::span<const double> v0,
                  std::span<double> x_new, std::span<double> v_end,
                  const VelocityFunction& f) override;
  std::map<std::string, double> statistics() const override;
  std::map<std::string, std::vector<double>> state() const override;
  void restore_state(const std::map<std::string, std::vector<double>>& state) override;

  /// beta(s) = (2/3)(s^2 - 1)(1 - 2 eps / 15) for s stages.
  static double real_stability_interval(int s);
  /// Smallest s >= 2 with beta(s) >= h rho.
  static int stages_for(double h_rho);

  /// Spectral radius of df/dx at @p x (with v0 = f(x)) by the power iteration of
  /// SpectralRadiusEstimator (counted in this integrator's evaluations). Returns the
  /// estimate (without the safety factor); costs one f per iteration.
  double estimate_spectral_radius(std::span<const double> x, std::span<const double> v0,
                                  const VelocityFunction& f);

  /// Last spectral radius estimate (with the safety factor), 0 before the first.
  double spectral_radius() const override { return _rho; }

private:
  /// One RKC step of size h with s stages from (x, v0) into x_new.
  void rkc_step(double h, int s, std::span<const double> x, std::span<const double> v0,
                std::span<double> x_new, const VelocityFunction& f);

  RkcOptions _opt;
  double _rho = 0, _rho_max = 0;
  int _steps_since_rho = 0, _last_stages = 2;
  double _time_since_rho = 0;
  SpectralRadiusEstimator _power;
  std::vector<double> _y1, _y2, _fy;
  bool _last_rejected = false;
  double _err_prev = 0, _h_prev = 0; // for the step-size controller
  long _accepted = 0, _rejected = 0, _failed_evaluations = 0, _evaluations = 0,
       _stages_total = 0;
  int _stages_max = 0;
  double _rho_min = 0;
};

} // namespace capsule::time
