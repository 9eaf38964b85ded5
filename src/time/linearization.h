// The linearization J ~ df/dx of the velocity that linearly implicit schemes solve
// with, (I - c J) k = r, and its preconditioner. A W-method keeps its order with any J;
// how close J is to df/dx decides its stability and how fast the Krylov solves converge.
#pragma once

#include <algorithm>
#include <span>

namespace capsule::time
{

/// J w for the state last given to linearize(), and an approximate inverse of I - c J.
class Linearization
{
public:
  virtual ~Linearization() = default;

  /// Linearize at @p x, where @p v = f(x) is known: later apply() calls use this state.
  virtual void linearize(std::span<const double> x, std::span<const double> v) = 0;

  /// @p Jw = J @p w at the state of the last linearize().
  virtual void apply(std::span<const double> w, std::span<double> Jw) = 0;

  /// Build the preconditioner of I - @p c J at the last linearize() (default: none).
  virtual void prepare_preconditioner(double c) { (void)c; }

  /// True if precondition() does more than copy.
  virtual bool has_preconditioner() const { return false; }

  /// @p z ~ (I - c J)^{-1} @p r with the c of the last prepare_preconditioner().
  virtual void precondition(std::span<const double> r, std::span<double> z)
  {
    std::copy(r.begin(), r.end(), z.begin());
  }
};

} // namespace capsule::time
