#include "time/rosenbrock_w.h"

#include "numerics/gmres.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace capsule::time
{

RosenbrockW::RosenbrockW(const RosenbrockOptions& opt) : _opt(opt)
{
  if (!(opt.tolerance > 0) && !opt.fixed_step)
    throw std::invalid_argument("ros2: the tolerance must be > 0");
}

bool RosenbrockW::solve(double hg, std::span<const double> r, std::span<double> k)
{
  const std::size_t n = r.size();
  _w.resize(n);
  numerics::GmresOptions go;
  go.restart = _opt.krylov_restart;
  go.max_iterations = _opt.krylov_max_iterations;
  if (_opt.fixed_step)
    go.rtol = _opt.krylov_rtol;
  else
  {
    go.rtol = 1e-12;
    go.atol = _opt.krylov_fraction * _opt.tolerance * _opt.length_scale
              * std::sqrt(double(n) / 3.0);
  }
  auto A = [&](std::span<const double> u, std::span<double> Au)
  {
    _lin->apply(u, _w);
    for (std::size_t i = 0; i < n; ++i)
      Au[i] = u[i] - hg * _w[i];
  };
  numerics::LinearOperator P;
  if (_lin->has_preconditioner())
    P = [&](std::span<const double> u, std::span<double> z) { _lin->precondition(u, z); };
  // The start: k = r (exact where J = 0, the non-stiff limit).
  std::copy(r.begin(), r.end(), k.begin());
  const auto res = numerics::gmres(A, P, r, k, go);
  ++_solves;
  _krylov += res.iterations;
  _krylov_max = std::max(_krylov_max, res.iterations);
  if (!res.converged)
    ++_failed_solves;
  return res.converged;
}

bool RosenbrockW::ros2_step(double h, std::span<const double> x, std::span<const double> v0,
                            std::span<double> x_new, std::span<double> est,
                            const VelocityFunction& f)
{
  const std::size_t n = x.size();
  _k1.resize(n), _k2.resize(n), _y.resize(n), _fy.resize(n), _r.resize(n);
  const double hg = h * gamma;
  if (_prepared_c != hg)
  {
    _lin->prepare_preconditioner(hg);
    _prepared_c = hg;
    ++_preconditioners;
  }
  if (!solve(hg, v0, _k1))
    return false;
  for (std::size_t k = 0; k < n; ++k)
    _y[k] = x[k] + h * _k1[k];
  f(_y, _fy);
  ++_evaluations;
  for (std::size_t k = 0; k < n; ++k)
    _r[k] = _fy[k] - 2 * _k1[k];
  if (!solve(hg, _r, _k2))
    return false;
  for (std::size_t k = 0; k < n; ++k)
  {
    x_new[k] = x[k] + h * (1.5 * _k1[k] + 0.5 * _k2[k]);
    est[k] = 0.5 * h * (_k1[k] + _k2[k]); // x_new - (x + h k1)
  }
  return true;
}

StepResult RosenbrockW::step(double h, std::span<const double> x, std::span<const double> v0,
                             std::span<double> x_new, std::span<double>, const VelocityFunction& f)
{
  if (!_lin)
    throw std::logic_error("ros2: no linearization given (set_linearization)");
  const std::size_t n = x.size();
  _est.resize(n);
  _lin->linearize(x, v0);
  _prepared_c = 0; // a new state: a new preconditioner
  if (_opt.fixed_step)
  {
    if (!ros2_step(h, x, v0, x_new, _est, f))
      throw EvaluationFailure("ros2: a Krylov solve did not converge in "
                              + std::to_string(_opt.krylov_max_iterations)
                              + " iterations at the fixed step (smaller time.dt?)");
    ++_accepted;
    return {h, h, false};
  }
  int failures = 0;
  for (;;)
  {
    if (!(h > 1e-10))
      throw EvaluationFailure("ros2 step size underflow (h < 1e-10 / rate) after repeated "
                              "rejections");
    h = std::min(h, _opt.max_step);
    double err = INFINITY;
    try
    {
      if (ros2_step(h, x, v0, x_new, _est, f))
      {
        err = 0;
        for (std::size_t i = 0; i < n / 3; ++i)
        {
          const double e2 = _est[3 * i] * _est[3 * i] + _est[3 * i + 1] * _est[3 * i + 1]
                            + _est[3 * i + 2] * _est[3 * i + 2];
          err = std::max(err, std::sqrt(e2));
        }
        err /= _opt.tolerance;
        if (!std::isfinite(err))
          err = INFINITY;
      }
    }
    catch (const EvaluationFailure&)
    {
      ++_failed_evaluations;
      if (++failures > 8)
        throw;
      // The linearization's state is that of x (the failure was at a stage).
      _lin->linearize(x, v0);
      _prepared_c = 0;
    }
    // The estimate is the first-order solution's local error, ~ h^2: exponent 1/2.
    if (err <= 1)
    {
      double fac = std::clamp(0.8 / std::sqrt(std::max(err, 1e-10)), 0.2, 5.0);
      if (_last_rejected)
        fac = std::min(fac, 1.0);
      _last_rejected = false;
      ++_accepted;
      return {h, h * fac, false};
    }
    ++_rejected;
    _last_rejected = true;
    h *= std::isfinite(err) ? std::max(0.2, 0.8 / std::sqrt(err)) : 0.25;
  }
}

std::map<std::string, double> RosenbrockW::statistics() const
{
  const double solves = double(std::max(_solves, 1L));
  return {{"ros2_accepted_steps", double(_accepted)},
          {"ros2_rejected_steps", double(_rejected)},
          {"ros2_failed_evaluations", double(_failed_evaluations)},
          {"ros2_failed_solves", double(_failed_solves)},
          {"ros2_stage_evaluations", double(_evaluations)},
          {"ros2_linear_solves", double(_solves)},
          {"ros2_krylov_iterations", double(_krylov)},
          {"ros2_krylov_per_solve_mean", double(_krylov) / solves},
          {"ros2_krylov_per_solve_max", double(_krylov_max)},
          {"ros2_preconditioners", double(_preconditioners)},
          {"ros2_tolerance", _opt.fixed_step ? 0.0 : _opt.tolerance}};
}

std::map<std::string, std::vector<double>> RosenbrockW::state() const
{
  return {{"ros2_scalars",
           {_last_rejected ? 1.0 : 0.0, double(_accepted), double(_rejected),
            double(_failed_evaluations), double(_failed_solves), double(_evaluations),
            double(_solves), double(_krylov), double(_preconditioners), double(_krylov_max)}}};
}

void RosenbrockW::restore_state(const std::map<std::string, std::vector<double>>& st)
{
  auto sc = st.find("ros2_scalars");
  if (sc == st.end() || sc->second.size() != 10)
    throw std::runtime_error("the checkpoint holds no ros2 state (was it written by another "
                             "time.scheme?)");
  const auto& v = sc->second;
  _last_rejected = v[0] != 0;
  _accepted = long(v[1]), _rejected = long(v[2]), _failed_evaluations = long(v[3]);
  _failed_solves = long(v[4]), _evaluations = long(v[5]), _solves = long(v[6]);
  _krylov = long(v[7]), _preconditioners = long(v[8]), _krylov_max = int(v[9]);
}

} // namespace capsule::time
