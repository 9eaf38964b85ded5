// Restarted GMRES with right preconditioning for the linear systems of the linearly
// implicit time schemes: matrix-free (the operator is a callable), deterministic (the
// same iterates on every MPI rank that calls it with the same data), no PETSc vectors.
#pragma once

#include <functional>
#include <span>

namespace capsule::numerics
{

/// y = A x for vectors of the system's size.
using LinearOperator = std::function<void(std::span<const double> x, std::span<double> y)>;

/// Settings of gmres().
struct GmresOptions
{
  /// Converged when ||b - A x||_2 <= max(rtol ||b||_2, atol).
  double rtol = 1e-8;
  double atol = 0;
  int restart = 40;         ///< Krylov vectors kept before a restart
  /// Krylov iterations at most (each applies the operator and the preconditioner once;
  /// every cycle also applies the operator once for its true residual).
  int max_iterations = 400;
};

/// What gmres() did.
struct GmresResult
{
  int iterations = 0;    ///< operator applications (= preconditioner applications)
  double residual = 0;   ///< ||b - A x||_2 at the end (the recursive estimate)
  double rhs_norm = 0;   ///< ||b||_2
  bool converged = false;
};

/// Solve A x = b by GMRES(restart) with right preconditioning, A P^{-1} (P x) = b: the
/// residual it minimizes is the true one. @p x holds the initial guess and receives the
/// solution. @p precondition (z = P^{-1} r) may be empty (no preconditioner).
GmresResult gmres(const LinearOperator& A, const LinearOperator& precondition,
                  std::span<const double> b, std::span<double> x, const GmresOptions& opt = {});

} // namespace capsule::numerics
