#include "time/rkc.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace capsule::time
{
namespace
{
constexpr double damping = 2.0 / 13.0; // eps of Verwer et al. 1990


} // namespace

Rkc::Rkc(const RkcOptions& opt) : _opt(opt), _power(opt.length_scale) {}

double Rkc::real_stability_interval(int s)
{
  return 2.0 / 3.0 * (double(s) * s - 1) * (1 - 2 * damping / 15);
}

int Rkc::stages_for(double h_rho)
{
  // beta(s) >= h rho  <=>  s^2 >= 1 + h rho / ((2/3)(1 - 2 eps/15)) ~ 1 + 1.53 h rho
  const double c = 2.0 / 3.0 * (1 - 2 * damping / 15);
  int s = std::max(2, int(std::ceil(std::sqrt(1 + h_rho / c))));
  while (real_stability_interval(s) < h_rho)
    ++s;
  return s;
}

double Rkc::stability_interval() const { return real_stability_interval(_last_stages); }

double Rkc::estimate_spectral_radius(std::span<const double> x, std::span<const double> v0,
                                     const VelocityFunction& f)
{
  const long before = _power.evaluations();
  const double sigma = _power.estimate(x, v0, f);
  _evaluations += _power.evaluations() - before;
  return sigma;
}

void Rkc::rkc_step(double h, int s, std::span<const double> x, std::span<const double> v0,
                   std::span<double> x_new, const VelocityFunction& f)
{
  // Verwer, Hundsdorfer & Sommeijer (1990), as in the RKC code of Sommeijer, Shampine
  // & Verwer (1998): Chebyshev polynomials T_j(w0) and their derivatives by recurrence.
  const std::size_t n = x.size();
  _y1.resize(n), _y2.resize(n), _fy.resize(n);
  const double w0 = 1 + damping / (double(s) * s);
  const double t1 = w0 * w0 - 1, t2 = std::sqrt(t1), arg = s * std::log(w0 + t2);
  const double w1 = std::sinh(arg) * t1 / (std::cosh(arg) * s * t2 - w0 * std::sinh(arg));
  double bjm1 = 1 / (4 * w0 * w0), bjm2 = bjm1;
  // Stage 1: Y1 = Y0 + mu~_1 h F0.
  std::vector<double>& yjm1 = _y1; // Y_{j-1}
  std::vector<double>& yjm2 = _y2; // Y_{j-2}
  const double mus1 = w1 * bjm1;
  for (std::size_t k = 0; k < n; ++k)
  {
    yjm2[k] = x[k];
    yjm1[k] = x[k] + h * mus1 * v0[k];
  }
  double zjm1 = w0, zjm2 = 1, dzjm1 = 1, dzjm2 = 0, d2zjm1 = 0, d2zjm2 = 0;
  for (int j = 2; j <= s; ++j)
  {
    const double zj = 2 * w0 * zjm1 - zjm2;
    const double dzj = 2 * w0 * dzjm1 - dzjm2 + 2 * zjm1;
    const double d2zj = 2 * w0 * d2zjm1 - d2zjm2 + 4 * dzjm1;
    const double bj = d2zj / (dzj * dzj);
    const double ajm1 = 1 - zjm1 * bjm1;
    const double mu = 2 * w0 * bj / bjm1, nu = -bj / bjm2, mus = mu * w1 / w0;
    f(yjm1, _fy);
    ++_evaluations;
    // Y_j = (1 - mu - nu) Y0 + mu Y_{j-1} + nu Y_{j-2} + mu~ h F(Y_{j-1}) + gamma~ h F0,
    // gamma~ = -a_{j-1} mu~; Y_j overwrites Y_{j-2}.
    for (std::size_t k = 0; k < n; ++k)
      yjm2[k] = mu * yjm1[k] + nu * yjm2[k] + (1 - mu - nu) * x[k]
                + h * mus * (_fy[k] - ajm1 * v0[k]);
    std::swap(yjm1, yjm2);
    bjm2 = bjm1, bjm1 = bj;
    zjm2 = zjm1, zjm1 = zj;
    dzjm2 = dzjm1, dzjm1 = dzj;
    d2zjm2 = d2zjm1, d2zjm1 = d2zj;
  }
  std::copy(yjm1.begin(), yjm1.end(), x_new.begin());
  _stages_total += s;
  _stages_max = std::max(_stages_max, s);
  _last_stages = s;
}

StepResult Rkc::step(double h, std::span<const double> x, std::span<const double> v0,
                     std::span<double> x_new, std::span<double> v_end,
                     const VelocityFunction& f)
{
  const std::size_t n = x.size();
  bool fresh_rho = false;
  auto refresh_rho = [&]
  {
    const double sigma = estimate_spectral_radius(x, v0, f);
    _rho = _opt.spectral_safety * sigma;
    _rho_max = std::max(_rho_max, _rho);
    _rho_min = _rho_min == 0 ? _rho : std::min(_rho_min, _rho);
    _steps_since_rho = 0;
    _time_since_rho = 0;
    fresh_rho = true;
  };
  // A fixed stage count (stability maps) needs no spectral radius.
  const bool need_rho = !(_opt.fixed_step && _opt.fixed_stages);
  if (need_rho && (_rho == 0 || _steps_since_rho >= _opt.spectral_refresh
                   || _time_since_rho >= _opt.spectral_refresh_time))
    refresh_rho();

  if (_opt.fixed_step)
  {
    const int s = _opt.fixed_stages ? _opt.fixed_stages
                                    : std::min(_opt.max_stages, stages_for(h * _rho));
    rkc_step(h, s, x, v0, x_new, f);
    ++_accepted, ++_steps_since_rho;
    _time_since_rho += h;
    return {h, h, false};
  }

  // Adaptive: h is the proposal; never more stages than max_stages allow.
  const double tol = _opt.tolerance;
  int failures = 0;
  for (;;)
  {
    if (!(h > 1e-10))
      throw EvaluationFailure("RKC step size underflow (h < 1e-10 / rate) after repeated "
                              "rejections");
    const double h_stab
        = std::min(_opt.max_step, real_stability_interval(_opt.max_stages) / _rho);
    const bool clipped_stab = h > h_stab;
    h = std::min(h, h_stab);
    const int s = stages_for(h * _rho);
    double err = 0;
    try
    {
      rkc_step(h, s, x, v0, x_new, f);
      f(x_new, v_end);
      ++_evaluations;
      // Embedded estimate of the local error (RKC code): est = 0.8 (y_n - y_{n+1})
      // + 0.4 h (F_n + F_{n+1}); per node, Euclidean, against tol * h (per unit time).
      for (std::size_t i = 0; i < n / 3; ++i)
      {
        double e2 = 0;
        for (int d = 0; d < 3; ++d)
        {
          const std::size_t k = 3 * i + d;
          const double est = 0.8 * (x[k] - x_new[k]) + 0.4 * h * (v0[k] + v_end[k]);
          e2 += est * est;
        }
        err = std::max(err, std::sqrt(e2));
      }
      err /= tol * h;
      if (!std::isfinite(err))
        err = INFINITY;
    }
    catch (const EvaluationFailure&)
    {
      ++_failed_evaluations;
      if (++failures > 8)
        throw;
      err = INFINITY;
    }
    if (err <= 1)
    {
      // Accepted. Predictive controller (Gustafsson; as in the RKC code), exponent 1/2
      // for an error per unit step of a second-order method.
      double fac = 5;
      const double e = std::max(err, 1e-10);
      if (_accepted == 0 || _err_prev == 0)
        fac = std::min(fac, 0.8 / std::sqrt(e));
      else
        fac = std::min(fac, 0.8 * (h / _h_prev) * std::sqrt(_err_prev) / e);
      if (_last_rejected)
        fac = std::min(fac, 1.0);
      fac = std::max(fac, 0.1);
      if (clipped_stab)
        fac = std::min(fac, 1.0);
      _err_prev = e, _h_prev = h;
      _last_rejected = false;
      ++_accepted, ++_steps_since_rho;
      _time_since_rho += h;
      return {h, h * fac, true};
    }
    // Rejected: shrink (by 4 on a failed or non-finite evaluation), and re-estimate
    // rho once if it was not just estimated (an underestimate is a likely cause).
    ++_rejected;
    _last_rejected = true;
    h *= std::isfinite(err) ? std::max(0.1, 0.8 / std::sqrt(err)) : 0.25;
    if (!fresh_rho)
    {
      // The power iteration evaluates perturbed states; if one of them fails (a wall
      // solve that does not converge there), keep the current estimate and let the
      // smaller step retry, rather than end the run.
      try
      {
        refresh_rho();
      }
      catch (const EvaluationFailure&)
      {
        ++_failed_evaluations;
        fresh_rho = true;
      }
    }
  }
}

std::map<std::string, double> Rkc::statistics() const
{
  return {{"rkc_accepted_steps", double(_accepted)},
          {"rkc_rejected_steps", double(_rejected)},
          {"rkc_failed_evaluations", double(_failed_evaluations)},
          {"rkc_evaluations", double(_evaluations)},
          {"rkc_power_iteration_evaluations", double(_power.evaluations())},
          {"rkc_spectral_estimates", double(_power.estimates())},
          {"rkc_stages_mean", _accepted ? double(_stages_total) / double(_accepted + _rejected) : 0.0},
          {"rkc_stages_max", double(_stages_max)},
          {"rkc_spectral_radius_last", _rho},
          {"rkc_spectral_radius_min", _rho_min},
          {"rkc_spectral_radius_max", _rho_max},
          {"rkc_tolerance", _opt.fixed_step ? 0.0 : _opt.tolerance}};
}

} // namespace capsule::time

namespace capsule::time
{

std::map<std::string, std::vector<double>> Rkc::state() const
{
  // Every member that a later step reads, so that a resumed run takes the same steps.
  return {{"rkc_scalars",
           {_rho, _rho_max, _rho_min, double(_steps_since_rho), double(_last_stages),
            _time_since_rho, _last_rejected ? 1.0 : 0.0, _err_prev, _h_prev,
            double(_accepted), double(_rejected), double(_failed_evaluations),
            double(_evaluations), double(_power.evaluations()), double(_power.estimates()),
            double(_stages_total), double(_stages_max)}},
          {"rkc_eigenvector", _power.direction()}};
}

void Rkc::restore_state(const std::map<std::string, std::vector<double>>& st)
{
  auto sc = st.find("rkc_scalars");
  auto ev = st.find("rkc_eigenvector");
  if (sc == st.end() || sc->second.size() != 17 || ev == st.end())
    throw std::runtime_error("the checkpoint holds no RKC state (was it written by another "
                             "time.scheme?)");
  const auto& v = sc->second;
  _rho = v[0], _rho_max = v[1], _rho_min = v[2];
  _steps_since_rho = int(v[3]), _last_stages = int(v[4]);
  _time_since_rho = v[5], _last_rejected = v[6] != 0, _err_prev = v[7], _h_prev = v[8];
  _accepted = long(v[9]), _rejected = long(v[10]), _failed_evaluations = long(v[11]);
  _evaluations = long(v[12]);
  _power.restore(ev->second, long(v[13]), long(v[14]));
  _stages_total = long(v[15]), _stages_max = int(v[16]);
}

} // namespace capsule::time
