#include "numerics/gmres.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace capsule::numerics
{
namespace
{
double dot(std::span<const double> a, std::span<const double> b)
{
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    s += a[k] * b[k];
  return s;
}
} // namespace

GmresResult gmres(const LinearOperator& A, const LinearOperator& precondition,
                  std::span<const double> b, std::span<double> x, const GmresOptions& opt)
{
  const std::size_t n = b.size();
  if (x.size() != n)
    throw std::invalid_argument("gmres: x and b differ in size");
  if (!(opt.restart >= 1) || !(opt.max_iterations >= 0))
    throw std::invalid_argument("gmres: restart must be >= 1 and max_iterations >= 0");
  GmresResult res;
  res.rhs_norm = std::sqrt(dot(b, b));
  const double target = std::max(opt.rtol * res.rhs_norm, opt.atol);
  const int m = opt.restart;
  std::vector<std::vector<double>> V(m + 1, std::vector<double>(n)), Z(m, std::vector<double>(n));
  std::vector<double> H((m + 1) * m), cs(m), sn(m), g(m + 1), w(n);
  auto h = [&](int i, int j) -> double& { return H[i * m + j]; };
  for (;;)
  {
    // r = b - A x
    A(x, w);
    for (std::size_t k = 0; k < n; ++k)
      V[0][k] = b[k] - w[k];
    double beta = std::sqrt(dot(V[0], V[0]));
    res.residual = beta;
    if (beta <= target)
    {
      res.converged = true;
      return res;
    }
    if (res.iterations >= opt.max_iterations)
      return res;
    for (std::size_t k = 0; k < n; ++k)
      V[0][k] /= beta;
    std::fill(g.begin(), g.end(), 0.0);
    g[0] = beta;
    int j = 0;
    for (; j < m && res.iterations < opt.max_iterations; ++j)
    {
      if (precondition)
        precondition(V[j], Z[j]);
      else
        Z[j] = V[j];
      A(Z[j], w);
      ++res.iterations;
      // Modified Gram-Schmidt, twice (the Krylov vectors of stiff systems lose
      // orthogonality fast).
      for (int i = 0; i <= j; ++i)
        h(i, j) = 0;
      for (int pass = 0; pass < 2; ++pass)
        for (int i = 0; i <= j; ++i)
        {
          const double c = dot(w, V[i]);
          h(i, j) += c;
          for (std::size_t k = 0; k < n; ++k)
            w[k] -= c * V[i][k];
        }
      const double hn = std::sqrt(dot(w, w));
      h(j + 1, j) = hn;
      if (hn > 0)
        for (std::size_t k = 0; k < n; ++k)
          V[j + 1][k] = w[k] / hn;
      // Givens rotations keep H upper triangular; |g[j+1]| is the residual norm.
      for (int i = 0; i < j; ++i)
      {
        const double t = cs[i] * h(i, j) + sn[i] * h(i + 1, j);
        h(i + 1, j) = -sn[i] * h(i, j) + cs[i] * h(i + 1, j);
        h(i, j) = t;
      }
      const double r = std::hypot(h(j, j), h(j + 1, j));
      if (r == 0)
      {
        // A singular Hessenberg column (the new direction lies in the old ones and adds
        // nothing): the cycle ends with the columns before it, not converged.
        res.residual = std::abs(g[j]);
        break;
      }
      cs[j] = h(j, j) / r;
      sn[j] = h(j + 1, j) / r;
      h(j, j) = r;
      h(j + 1, j) = 0;
      g[j + 1] = -sn[j] * g[j];
      g[j] = cs[j] * g[j];
      res.residual = std::abs(g[j + 1]);
      if (res.residual <= target || hn == 0)
      {
        ++j;
        break;
      }
    }
    // x += Z y, H y = g (back substitution over the j columns built).
    std::vector<double> y(j);
    for (int i = j - 1; i >= 0; --i)
    {
      double s = g[i];
      for (int l = i + 1; l < j; ++l)
        s -= h(i, l) * y[l];
      y[i] = h(i, i) != 0 ? s / h(i, i) : 0.0;
    }
    for (int i = 0; i < j; ++i)
      for (std::size_t k = 0; k < n; ++k)
        x[k] += y[i] * Z[i][k];
    if (res.residual <= target)
    {
      res.converged = true;
      return res;
    }
    if (res.iterations >= opt.max_iterations)
    {
      // The recursive estimate of the last cycle; the loop head recomputes it exactly
      // only when another cycle may run.
      return res;
    }
  }
}

} // namespace capsule::numerics
