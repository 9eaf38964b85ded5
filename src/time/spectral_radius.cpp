#include "time/spectral_radius.h"

#include <cmath>
#include <cstdint>

namespace capsule::time
{
namespace
{
double norm2(std::span<const double> a)
{
  double s = 0;
  for (double v : a)
    s += v * v;
  return std::sqrt(s);
}

/// Deterministic pseudo-random start vector (xorshift64*), so runs are reproducible.
void random_direction(std::span<double> v)
{
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  for (double& a : v)
  {
    s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
    a = double((s * 0x2545F4914F6CDD1Dull) >> 11) / double(1ull << 53) - 0.5;
  }
}
} // namespace

double SpectralRadiusEstimator::estimate(std::span<const double> x, std::span<const double> v0,
                                         const VelocityFunction& f)
{
  const std::size_t n = x.size();
  if (_dir.size() != n)
  {
    _dir.assign(n, 0.0);
    random_direction(_dir);
  }
  _xp.resize(n);
  _fp.resize(n);
  // Perturbation of RMS size 1e-6 ell per node: far above the wall solvers' tolerances,
  // small enough for the linearization.
  const double dnrm = 1e-6 * _length * std::sqrt(double(n) / 3);
  double vn = norm2(_dir), sigma = 0;
  if (!(vn > 0))
    random_direction(_dir), vn = norm2(_dir);
  // Converged when two successive estimates agree to 2 %: the safety factor (1.2) and
  // the error control cover the rest. A warm start converges in a few iterations.
  const int max_it = _estimates == 0 ? 30 : 10;
  for (int it = 1; it <= max_it; ++it)
  {
    for (std::size_t k = 0; k < n; ++k)
      _xp[k] = x[k] + _dir[k] * (dnrm / vn);
    f(_xp, _fp);
    ++_evaluations;
    for (std::size_t k = 0; k < n; ++k)
      _fp[k] -= v0[k];
    const double dfn = norm2(_fp);
    const double sigma_prev = sigma;
    sigma = dfn / dnrm;
    _dir.assign(_fp.begin(), _fp.end());
    vn = dfn;
    if (!(dfn > 0))
    {
      random_direction(_dir), vn = norm2(_dir);
      continue;
    }
    if (it >= 2 && std::abs(sigma - sigma_prev) <= 0.02 * sigma)
      break;
  }
  ++_estimates;
  return sigma;
}

void SpectralRadiusEstimator::restore(std::vector<double> direction, long evaluations,
                                      long estimates)
{
  _dir = std::move(direction);
  _evaluations = evaluations;
  _estimates = estimates;
}

} // namespace capsule::time
