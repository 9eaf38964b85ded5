#include "time/rosenbrock_w.h"

#include "numerics/gmres.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace capsule::time
{

RosenbrockTableau RosenbrockTableau::ros2()
{
  RosenbrockTableau t;
  t.name = "ros2", t.order = 2, t.embedded_order = 1, t.stages = 2;
  t.gamma = RosenbrockW::gamma;
  // (I - h g J) k1 = f(x); (I - h g J) k2 = f(x + h k1) - 2 k1; x_new = x + h (3/2 k1 +
  // 1/2 k2); x_hat = x + h k1.
  t.a = {0, 0, 1, 0};
  t.c = {0, 0, -2, 0};
  t.b = {1.5, 0.5};
  t.b_hat = {1, 0};
  return t;
}

RosenbrockTableau RosenbrockTableau::ros34pw2()
{
  // Rang & Angermann 2005, Table: (I - h g J) K_i = f(x + h sum alpha_ij K_j) + h J sum_{j<i}
  // gamma_ij K_j, x_new = x + h sum b_i K_i (the same numbers as PETSc's TSROSWRA34PW2).
  constexpr int s = 4;
  const double g = 4.3586652150845900e-01;
  const std::array<double, 16> alpha{0, 0, 0, 0,
                                     8.7173304301691801e-01, 0, 0, 0,
                                     8.4457060015369423e-01, -1.1299064236484185e-01, 0, 0,
                                     0, 0, 1, 0};
  const std::array<double, 16> Gamma{g, 0, 0, 0,
                                     -8.7173304301691801e-01, g, 0, 0,
                                     -9.0338057013044082e-01, 5.4180672388095326e-02, g, 0,
                                     2.4212380706095346e-01, -1.2232505839045147e+00,
                                     5.4526025533510214e-01, g};
  const std::array<double, 4> b{2.4212380706095346e-01, -1.2232505839045147e+00,
                                1.5452602553351020e+00, 4.3586652150845900e-01};
  const std::array<double, 4> b2{3.7810903145819369e-01, -9.6042292212423178e-02,
                                 5.0000000000000000e-01, 2.1793326075422950e-01};
  // With k = Gamma K / g (so that each stage's matrix is I - h g J and no J product is
  // left): a = g alpha Gamma^-1, c_ij = -g (Gamma^-1)_ij (j < i), b = g b^T Gamma^-1.
  std::array<double, 16> inv{};
  for (int i = 0; i < s; ++i)
  {
    inv[i * s + i] = 1 / Gamma[i * s + i];
    for (int j = 0; j < i; ++j)
    {
      double sum = 0;
      for (int k = j; k < i; ++k)
        sum += Gamma[i * s + k] * inv[k * s + j];
      inv[i * s + j] = -sum / Gamma[i * s + i];
    }
  }
  RosenbrockTableau t;
  t.name = "ros34pw2", t.order = 3, t.embedded_order = 2, t.stages = s, t.gamma = g;
  t.a.assign(s * s, 0.0), t.c.assign(s * s, 0.0), t.b.assign(s, 0.0), t.b_hat.assign(s, 0.0);
  for (int i = 0; i < s; ++i)
    for (int j = 0; j < i; ++j)
    {
      double sum = 0;
      for (int k = j; k < i; ++k)
        sum += alpha[i * s + k] * inv[k * s + j];
      t.a[i * s + j] = g * sum;
      t.c[i * s + j] = -g * inv[i * s + j];
    }
  for (int j = 0; j < s; ++j)
    for (int i = j; i < s; ++i)
    {
      t.b[j] += g * b[i] * inv[i * s + j];
      t.b_hat[j] += g * b2[i] * inv[i * s + j];
    }
  return t;
}

RosenbrockW::RosenbrockW(const RosenbrockOptions& opt, RosenbrockTableau tableau)
    : _opt(opt), _tab(std::move(tableau)), _key(_tab.name)
{
  if (!(opt.tolerance > 0) && !opt.fixed_step)
    throw std::invalid_argument(_tab.name + ": the tolerance must be > 0");
  if (_tab.stages < 1 || _tab.a.size() != std::size_t(_tab.stages * _tab.stages)
      || _tab.c.size() != _tab.a.size() || _tab.b.size() != std::size_t(_tab.stages)
      || _tab.b_hat.size() != _tab.b.size())
    throw std::invalid_argument(_tab.name + ": an inconsistent tableau");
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

bool RosenbrockW::rosenbrock_step(double h, std::span<const double> x,
                                  std::span<const double> v0, std::span<double> x_new,
                                  std::span<double> est, const VelocityFunction& f)
{
  const std::size_t n = x.size();
  const int s = _tab.stages;
  _k.resize(s);
  for (auto& k : _k)
    k.resize(n);
  _y.resize(n), _fy.resize(n), _r.resize(n);
  const double hg = h * _tab.gamma;
  if (_prepared_c != hg)
  {
    _lin->prepare_preconditioner(hg);
    _prepared_c = hg;
    ++_preconditioners;
  }
  for (int i = 0; i < s; ++i)
  {
    // r = f(x + h sum_j a_ij k_j) + sum_j c_ij k_j; the first stage's argument is x.
    if (i == 0)
      std::copy(v0.begin(), v0.end(), _r.begin());
    else
    {
      std::copy(x.begin(), x.end(), _y.begin());
      for (int j = 0; j < i; ++j)
        if (const double a = _tab.a[i * s + j]; a != 0)
          for (std::size_t k = 0; k < n; ++k)
            _y[k] += h * a * _k[j][k];
      f(_y, _fy);
      ++_evaluations;
      std::copy(_fy.begin(), _fy.end(), _r.begin());
      for (int j = 0; j < i; ++j)
        if (const double c = _tab.c[i * s + j]; c != 0)
          for (std::size_t k = 0; k < n; ++k)
            _r[k] += c * _k[j][k];
    }
    if (!solve(hg, _r, _k[i]))
      return false;
  }
  for (std::size_t k = 0; k < n; ++k)
  {
    double acc = 0, diff = 0;
    for (int i = 0; i < s; ++i)
      acc += _tab.b[i] * _k[i][k], diff += (_tab.b[i] - _tab.b_hat[i]) * _k[i][k];
    x_new[k] = x[k] + h * acc;
    est[k] = h * diff; // x_new - x_hat
  }
  return true;
}

StepResult RosenbrockW::step(double h, std::span<const double> x, std::span<const double> v0,
                             std::span<double> x_new, std::span<double> v_end,
                             const VelocityFunction& f)
{
  if (!_lin)
    throw std::logic_error(_tab.name + ": no linearization given (set_linearization)");
  const std::size_t n = x.size();
  _est.resize(n);
  _lin->linearize(x, v0);
  _prepared_c = 0; // a new state: a new preconditioner
  if (_opt.fixed_step)
  {
    if (!rosenbrock_step(h, x, v0, x_new, _est, f))
      throw EvaluationFailure(_tab.name + ": a Krylov solve did not converge in "
                              + std::to_string(_opt.krylov_max_iterations)
                              + " iterations at the fixed step (smaller time.dt?)");
    ++_accepted;
    f(x_new, v_end); // the next step's f(x), and the state the caller's checks judge
    ++_evaluations;
    return {h, h, true};
  }
  // ROS2's estimate (~h^2) is held below the tolerance per step, a higher embedded order's
  // (~h^3) per unit time: err ~ h^2 either way, exponent 1/2.
  const bool per_unit_time = _tab.embedded_order >= 2;
  int failures = 0;
  for (;;)
  {
    if (!(h > 1e-10))
      throw EvaluationFailure(_tab.name + " step size underflow (h < 1e-10 / rate) after "
                                          "repeated rejections");
    h = std::min(h, _opt.max_step);
    double err = INFINITY;
    // A failed evaluation (at a stage, or at x_new) rejects the step; the linearization's
    // state goes back to x.
    auto failed = [&]
    {
      ++_failed_evaluations;
      if (++failures > 8)
        throw;
      _lin->linearize(x, v0);
      _prepared_c = 0;
      err = INFINITY;
    };
    try
    {
      if (rosenbrock_step(h, x, v0, x_new, _est, f))
      {
        err = 0;
        for (std::size_t i = 0; i < n / 3; ++i)
        {
          const double e2 = _est[3 * i] * _est[3 * i] + _est[3 * i + 1] * _est[3 * i + 1]
                            + _est[3 * i + 2] * _est[3 * i + 2];
          err = std::max(err, std::sqrt(e2));
        }
        err /= per_unit_time ? _opt.tolerance * h : _opt.tolerance;
        if (!std::isfinite(err))
          err = INFINITY;
      }
      // The next step's f(x), and the state the caller's checks judge.
      if (err <= 1)
      {
        f(x_new, v_end);
        ++_evaluations;
      }
    }
    catch (const EvaluationFailure&)
    {
      failed();
    }
    if (err <= 1)
    {
      double fac = std::clamp(0.8 / std::sqrt(std::max(err, 1e-10)), 0.2, 5.0);
      if (_last_rejected)
        fac = std::min(fac, 1.0);
      _last_rejected = false;
      ++_accepted;
      return {h, h * fac, true};
    }
    ++_rejected;
    _last_rejected = true;
    h *= std::isfinite(err) ? std::max(0.2, 0.8 / std::sqrt(err)) : 0.25;
  }
}

std::map<std::string, double> RosenbrockW::statistics() const
{
  const double solves = double(std::max(_solves, 1L));
  const std::string& p = _key;
  return {{p + "_accepted_steps", double(_accepted)},
          {p + "_rejected_steps", double(_rejected)},
          {p + "_failed_evaluations", double(_failed_evaluations)},
          {p + "_failed_solves", double(_failed_solves)},
          {p + "_stage_evaluations", double(_evaluations)},
          {p + "_linear_solves", double(_solves)},
          {p + "_krylov_iterations", double(_krylov)},
          {p + "_krylov_per_solve_mean", double(_krylov) / solves},
          {p + "_krylov_per_solve_max", double(_krylov_max)},
          {p + "_preconditioners", double(_preconditioners)},
          {p + "_tolerance", _opt.fixed_step ? 0.0 : _opt.tolerance}};
}

std::map<std::string, std::vector<double>> RosenbrockW::state() const
{
  return {{_key + "_scalars",
           {_last_rejected ? 1.0 : 0.0, double(_accepted), double(_rejected),
            double(_failed_evaluations), double(_failed_solves), double(_evaluations),
            double(_solves), double(_krylov), double(_preconditioners), double(_krylov_max)}}};
}

void RosenbrockW::restore_state(const std::map<std::string, std::vector<double>>& st)
{
  auto sc = st.find(_key + "_scalars");
  if (sc == st.end() || sc->second.size() != 10)
    throw std::runtime_error("the checkpoint holds no " + _tab.name
                             + " state (was it written by another time.scheme?)");
  const auto& v = sc->second;
  _last_rejected = v[0] != 0;
  _accepted = long(v[1]), _rejected = long(v[2]), _failed_evaluations = long(v[3]);
  _failed_solves = long(v[4]), _evaluations = long(v[5]), _solves = long(v[6]);
  _krylov = long(v[7]), _preconditioners = long(v[8]), _krylov_max = int(v[9]);
}

} // namespace capsule::time
