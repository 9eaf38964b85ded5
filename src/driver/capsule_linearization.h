// The linearization of Eq. 15's right-hand side that the linearly implicit schemes
// (time.scheme = "ros2") solve with: J w = L w + M(x) K(x) w, the wall's tangent K
// (WallModel::apply_tangent, or finite differences of its load where it has none), the
// single layer M at the frozen positions, the undisturbed flow's gradient L, and the
// contrast solve or the volume-flux projection where the velocity has them. The change
// of M with the positions (M'(x) w q) is left out: a W-method keeps its order with it.
#pragma once

#include "driver/capsule_velocity.h"
#include "fluid/single_layer_operator.h"
#include "time/linearization.h"

#include <map>
#include <memory>
#include <string>
#include <span>
#include <vector>

namespace capsule::driver
{

/// J = L + M K at the last linearize() state, applied matrix-free.
class CapsuleLinearization : public time::Linearization
{
public:
  /// Over the velocity @p v (its wall, flow, fluid options, contrast, MPI split).
  explicit CapsuleLinearization(CapsuleVelocity& v);

  void linearize(std::span<const double> x, std::span<const double> v) override;
  void apply(std::span<const double> w, std::span<double> Jw) override;

  /// The local preconditioner P = I - c (L + D A / m): the wall's assembled stiffness A
  /// (WallModel::tangent_blocks) over the lumped mass m, times each node's
  /// self-mobility D, the single layer of a flat disk of the node's area under a hat
  /// load, -(R / 8 mu) (3/2 I - 1/2 n n^T), R = sqrt(3 m / pi); factored sparse (Eigen
  /// SparseLU). It captures the mesh-scale modes that make the system stiff; the far
  /// field's coupling is left to the Krylov solver. None (identity) where the wall gives
  /// no blocks (and there is no preconditioner_wall), or where use_preconditioner is false.
  void prepare_preconditioner(double c) override;
  bool has_preconditioner() const override { return _have_preconditioner; }
  void precondition(std::span<const double> r, std::span<double> z) override;

  bool use_preconditioner = true;
  /// A wall whose assembled tangent stands in for the run's wall in the preconditioner
  /// where the run's wall has none (a shell: the Hooke membrane of the same in-plane
  /// modulus, loaded at the linearized state), or null.
  wall::WallModel* preconditioner_wall = nullptr;
  long factorizations = 0;
  double t_preconditioner = 0; ///< seconds building and factoring it

  /// How J applies the single layer: true (time.jacobian_fluid = "operator"): a
  /// fluid::SingleLayerOperator built at the linearized positions with the far rule
  /// jacobian_fopt.far_rule, and rebuilt only once a vertex edge vector has changed by
  /// more than jacobian_refresh of its length since (the strain or rotation of the wall;
  /// a W-method keeps its order with any J, so an M of a shape a few steps old is one);
  /// false ("kernel"): the run's single-layer kernel at the linearized positions for
  /// every application.
  bool use_operator = true;
  fluid::StokesletOptions jacobian_fopt{};
  double jacobian_refresh = 0.02;
  long operator_builds = 0;
  double t_operator = 0; ///< seconds building the operator (not in t_fluid)

  /// The positions the operator was built at (empty: none yet), for a checkpoint; set
  /// them back with rebuild_operator_at() on resume so that the run continues bit for bit.
  const std::vector<double>& operator_positions() const { return _x_operator; }
  /// Build the operator at @p x at the next application (a resumed run's last build).
  void rebuild_operator_at(std::span<const double> x);
  /// The c the preconditioner was last built for if it is built at the operator's
  /// positions and current (0 otherwise), for a checkpoint; rebuild_preconditioner_for()
  /// sets it back on resume, after rebuild_operator_at().
  double current_preconditioner_c() const
  {
    return use_operator && _have_preconditioner && _M && _preconditioner_epoch == _operator_epoch
               ? _preconditioner_c
               : 0.0;
  }
  void rebuild_preconditioner_for(double c) { _restored_preconditioner_c = c; }
  /// The run wall's state that the current preconditioner's tangent was assembled from
  /// (empty where it needs none: built from the preconditioner wall, a function of the
  /// positions alone), for a checkpoint; set back with preconditioner_wall_state_for().
  using WallState = std::map<std::string, std::vector<double>>;
  const WallState& preconditioner_wall_state() const { return _preconditioner_wall_state; }
  void preconditioner_wall_state_for(WallState st) { _preconditioner_wall_state = std::move(st); }

  /// Applications of J, and seconds in the wall's tangent and in the fluid.
  long applications = 0;
  double t_tangent = 0, t_fluid = 0;
  /// True if the wall's tangent is finite differences of its load.
  bool finite_difference_tangent() const { return !_exact_tangent; }

private:
  /// Put the wall back at the linearized state where a stage evaluation moved it.
  void wall_at_state();

  /// The single layer of J: the operator at _x_operator, rebuilt where _x is too far.
  void apply_single_layer(std::span<const double> dq, std::span<double> v);
  /// Build J's operator if there is none, or rebuild it if the shape at _x is too far
  /// from _x_operator's (jacobian_refresh); checked once per state.
  void ensure_operator();
  /// P = I - c (L + D A / m) at positions @p xs (the wall's tangent there).
  void build_preconditioner(double c, std::span<const double> xs,
                            const WallState* restored = nullptr);

  CapsuleVelocity& _vel;
  std::unique_ptr<fluid::SingleLayerOperator> _M;
  std::vector<double> _x_operator, _operator_checked_at;
  long _operator_epoch = 0, _preconditioner_epoch = -1;
  double _preconditioner_c = 0, _restored_preconditioner_c = 0;
  WallState _preconditioner_wall_state;
  bool _exact_tangent;
  std::vector<double> _x, _q, _dq, _xp, _qp, _b;
  std::vector<double> _c0, _cp; // the repulsion's load at x and at x + e w (contact.range)
  long _wall_evaluation = -1; ///< the velocity's evaluation count when the wall was at _x
  bool _have_preconditioner = false;
  struct Factorization;
  std::shared_ptr<Factorization> _lu;
};

} // namespace capsule::driver
