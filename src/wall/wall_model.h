// The interface shared by every wall model: deformed positions in, nodal load out.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <span>
#include <string>
#include <vector>

namespace capsule::wall
{

/// The health of a wall's solves, for the run's checks (typed, not diagnostics() keys).
struct WallHealth
{
  /// The most negative eigenvalues of the shell's condensed director Hessian at any
  /// factorization (its inertia from MUMPS): > 0 means a saddle, not a minimum.
  int negative_pivots_max = 0;
  /// Factorizations that found a saddle.
  long saddle_factorizations = 0;
};

/// One 3x3 block of a sparse matrix over the nodes: a[3 r + c] couples component r of
/// node i with component c of node j.
struct TangentBlock
{
  std::int32_t i = 0, j = 0;
  std::array<double, 9> a{};
};

/// A capsule wall. Node order is the order of the reference SurfaceMesh it was built on.
class WallModel
{
public:
  virtual ~WallModel() = default;

  /// Nodal load q (3 per node) of Eq. 22-23, M q = R, for the deformed node positions
  /// @p x (3 per node). q is the traction jump the wall balances; Eq. 14 turns it into
  /// the velocity.
  virtual void load(std::span<const double> x, std::span<double> q) = 0;

  /// True if apply_tangent() is available for this wall.
  virtual bool has_tangent() const { return false; }

  /// The load's linearization at the state of the last load() call: @p dq = K @p dx
  /// (3 per node each), the change of q for a small change @p dx of the positions
  /// (issue 37: the base of implicit time stepping). Throws std::logic_error where the
  /// wall has none (has_tangent() false).
  virtual void apply_tangent(std::span<const double> dx, std::span<double> dq)
  {
    (void)dx, (void)dq;
    throw std::logic_error(name() + ": no tangent of the load");
  }

  /// The assembled stiffness of the tangent at the last load(), dR = A dx in node
  /// order (the load is dq = Mass^-1 dR: the driver's preconditioner lumps the mass),
  /// without the Helfrich bending energy's part. Returns false (and no blocks) where the
  /// wall has no such matrix (a shell, six-node triangles). Collective under MPI (a
  /// distributed membrane gathers every rank's rows on every rank).
  virtual bool tangent_blocks(std::vector<TangentBlock>& blocks)
  {
    blocks.clear();
    return false;
  }

  /// Principal Cauchy tensions (forces per unit deformed length), two per triangle in
  /// the reference mesh order (larger first), at the positions of the last load() call.
  virtual std::vector<double> principal_tensions() = 0;

  /// Short description, e.g. "membrane/hooke".
  virtual std::string name() const = 0;

  /// The constitutive law, e.g. "hooke" or "hooke (3D, nu = 1/2)".
  virtual std::string law() const = 0;

  /// Called by the driver after each accepted time step. No wall overrides it today:
  /// the shell keeps the directors of its last load() as the start of the next Newton
  /// solve (a rejected RKC step included), and the checkpoint takes them from state().
  /// A wall whose state must not advance on a rejected step would commit it here.
  virtual void accept() {}

  /// The wall's own parameters (a shell: "thickness" alpha = h / ell, "K_b" of Eq. 18,
  /// "nu") and solver statistics accumulated over all load() calls (e.g. Newton
  /// iterations). A membrane reports no thickness and no K_b.
  virtual std::map<std::string, double> diagnostics() const { return {}; }

  /// The health of the solves so far (a membrane: always healthy).
  virtual WallHealth health() const { return {}; }

  /// Internal state that the next load() depends on (warm starts, reused
  /// factorizations, counters), as named arrays local to this MPI rank: with it a run
  /// resumed from a checkpoint continues bit for bit. A stateless wall returns none.
  virtual std::map<std::string, std::vector<double>> state() const { return {}; }

  /// Restore a state() of a wall built on the same mesh with the same parameters.
  /// Throws std::runtime_error if an array is missing or has the wrong size.
  virtual void restore_state(const std::map<std::string, std::vector<double>>& state)
  {
    (void)state;
  }
};

} // namespace capsule::wall
