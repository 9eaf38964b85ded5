#include "driver/capsule_linearization.h"

#include "fluid/plane_wall.h"
#include "fluid/single_layer.h"
#include "geometry/node_normals.h"
#include "geometry/volume_flux.h"
#include "mesh/element.h"
#include "time/integrator.h"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mpi.h>
#include <stdexcept>

namespace capsule::driver
{
namespace
{
using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t0)
{
  return std::chrono::duration<double>(clock::now() - t0).count();
}
} // namespace

struct CapsuleLinearization::Factorization
{
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
  Eigen::VectorXd r, z;
  /// The pattern the ordering was computed for (COLAMD depends on the pattern only, so
  /// a factorization over the same pattern reuses it with the same result).
  std::vector<int> outer, inner;
};

CapsuleLinearization::CapsuleLinearization(CapsuleVelocity& v)
    : _vel(v), _exact_tangent(v.wall.has_tangent())
{
}

void CapsuleLinearization::linearize(std::span<const double> x, std::span<const double>)
{
  _x.assign(x.begin(), x.end());
  _q.resize(x.size());
  // The wall's last load() is normally at x (the time loop evaluated v = f(x)); if not
  // (a reused end velocity), load it there.
  if (_vel.last_positions() != _x)
    _vel.load(_x);
  _q = _vel.wall_load();
  if (_vel.contact_load)
  {
    // The repulsion's part of K by finite differences about its load at x.
    _c0.assign(_x.size(), 0.0);
    _vel.contact_load->add(_x, _c0);
  }
  _wall_evaluation = _vel.evaluations;
}

void CapsuleLinearization::rebuild_operator_at(std::span<const double> x)
{
  _M.reset();
  _x_operator.assign(x.begin(), x.end());
}

void CapsuleLinearization::apply_single_layer(std::span<const double> dq, std::span<double> v)
{
  if (!use_operator)
  {
    fluid::single_layer_velocity(mesh::element(_vel.m.order).nodes_per_triangle, _x,
                                 _vel.m.triangles, dq, _vel.mu, v, _vel.fopt);
    return;
  }
  ensure_operator();
  _M->apply(dq, v);
}

void CapsuleLinearization::ensure_operator()
{
  if (_M && _operator_checked_at == _x)
    return;
  const std::size_t npt = mesh::element(_vel.m.order).nodes_per_triangle;
  auto build = [&](bool counted)
  {
    const auto t0 = clock::now();
    auto opt = jacobian_fopt;
    opt.target_begin = _vel.fopt.target_begin, opt.target_end = _vel.fopt.target_end;
    _M.reset();
    _M = std::make_unique<fluid::SingleLayerOperator>(npt, _x_operator, _vel.m.triangles,
                                                      _vel.mu, opt);
    operator_builds += counted;
    ++_operator_epoch;
    t_operator += seconds_since(t0);
  };
  // The first build at x, or at the positions of a resumed run's last build; then a
  // rebuild once the shape has changed by more than jacobian_refresh (below).
  if (!_M)
  {
    // A resumed run's rebuild of the build it restored is not another build.
    const bool restored = _x_operator.size() == _x.size();
    if (!restored)
      _x_operator = _x;
    build(!restored);
  }
  // The largest change of a vertex edge vector since the build, over its length: the
  // strain and rotation of the node's neighbourhood that the near blocks describe (a
  // translation changes nothing; a rotation turns every block and the far field).
  const auto& tri = _vel.m.triangles;
  double change = 0;
  for (std::size_t e = 0; e < tri.size() / npt; ++e)
    for (int k = 0; k < 3; ++k)
    {
      const std::size_t a = 3 * std::size_t(tri[npt * e + k]),
                        b = 3 * std::size_t(tri[npt * e + (k + 1) % 3]);
      double d2 = 0, l2 = 0;
      for (int d = 0; d < 3; ++d)
      {
        const double e0 = _x_operator[b + d] - _x_operator[a + d], e1 = _x[b + d] - _x[a + d];
        d2 += (e1 - e0) * (e1 - e0), l2 += e0 * e0;
      }
      change = std::max(change, d2 / l2);
    }
  if (std::sqrt(change) > jacobian_refresh)
  {
    _x_operator = _x;
    build(true);
  }
  _operator_checked_at = _x;
}

void CapsuleLinearization::wall_at_state()
{
  if (_vel.evaluations == _wall_evaluation)
    return;
  // A stage evaluated f elsewhere: the wall's tangent is that of its last load().
  _qp.resize(_x.size());
  try
  {
    _vel.wall.load(_x, _qp);
  }
  catch (const std::runtime_error& e)
  {
    throw time::EvaluationFailure(std::string("the wall solve failed (") + e.what() + ")");
  }
  _wall_evaluation = _vel.evaluations;
}

void CapsuleLinearization::apply(std::span<const double> w, std::span<double> Jw)
{
  const std::size_t n = _x.size();
  if (w.size() != n || Jw.size() != n)
    throw std::invalid_argument("CapsuleLinearization::apply: expected 3 values per node");
  _dq.resize(n);
  auto t0 = clock::now();
  if (_exact_tangent)
  {
    wall_at_state();
    _vel.wall.apply_tangent(w, _dq);
  }
  else
  {
    // dq = (q(x + e w) - q(x)) / e, e = 1e-7 ell / max |w| (a shell's load is smooth
    // in the positions; the step sits between round-off and curvature errors).
    double wmax = 0;
    for (double v : w)
      wmax = std::max(wmax, std::abs(v));
    if (wmax == 0)
      std::fill(_dq.begin(), _dq.end(), 0.0);
    else
    {
      const double e = 1e-7 * _vel.length_scale / wmax;
      _xp.resize(n), _qp.resize(n);
      for (std::size_t k = 0; k < n; ++k)
        _xp[k] = _x[k] + e * w[k];
      try
      {
        _vel.wall.load(_xp, _qp);
      }
      catch (const std::runtime_error& err)
      {
        throw time::EvaluationFailure(std::string("the wall solve failed (") + err.what() + ")");
      }
      _wall_evaluation = -1;
      for (std::size_t k = 0; k < n; ++k)
        _dq[k] = (_qp[k] - _q[k]) / e;
    }
  }
  if (_vel.contact_load)
  {
    // + the repulsion's tangent, (c(x + e w) - c(x)) / e (it is a smooth function of the
    // positions: (1 - d/d0)^2), so that a stiff contact is treated implicitly too.
    double wmax = 0;
    for (double v : w)
      wmax = std::max(wmax, std::abs(v));
    if (wmax > 0)
    {
      const double e = 1e-7 * _vel.length_scale / wmax;
      _xp.resize(n), _cp.assign(n, 0.0);
      for (std::size_t k = 0; k < n; ++k)
        _xp[k] = _x[k] + e * w[k];
      _vel.contact_load->add(_xp, _cp);
      for (std::size_t k = 0; k < n; ++k)
        _dq[k] += (_cp[k] - _c0[k]) / e;
    }
  }
  t_tangent += seconds_since(t0);
  t0 = clock::now();
  const double built_before = t_operator;
  apply_single_layer(_dq, Jw);
  if (_vel.plane_wall)
  {
    // The plane wall's image at x (fluid/plane_wall.h), this rank's targets: J keeps the
    // wall's share of M, which is what holds the capsule off the wall.
    fluid::PlaneWallOptions o = _vel.plane_wall_options;
    o.target_begin = _vel.fopt.target_begin, o.target_end = _vel.fopt.target_end;
    fluid::add_plane_wall_velocity(_x, _vel.m.triangles, _dq, _vel.mu, *_vel.plane_wall, Jw, o);
  }
  if (_vel.nranks > 1)
    MPI_Allreduce(MPI_IN_PLACE, Jw.data(), static_cast<int>(Jw.size()), MPI_DOUBLE, MPI_SUM,
                  MPI_COMM_WORLD);
  // The undisturbed flow's part, L w.
  const auto L = _vel.flow.gradient();
  for (std::size_t i = 0; i < n / 3; ++i)
    for (int a = 0; a < 3; ++a)
      Jw[3 * i + a] += L[3 * a] * w[3 * i] + L[3 * a + 1] * w[3 * i + 1] + L[3 * a + 2] * w[3 * i + 2];
  if (_vel.contrast)
  {
    _b.assign(Jw.begin(), Jw.end());
    try
    {
      _vel.contrast->solve(_x, _vel.m.triangles, _b, Jw);
    }
    catch (const std::runtime_error& e)
    {
      throw time::EvaluationFailure(e.what());
    }
  }
  else if (_vel.keep_volume)
    _vel.remove_volume_fluxes(_x, Jw);
  t_fluid += seconds_since(t0) - (t_operator - built_before); // builds: t_operator
  ++applications;
}

} // namespace capsule::driver

namespace capsule::driver
{

void CapsuleLinearization::prepare_preconditioner(double c)
{
  if (!use_preconditioner)
  {
    _have_preconditioner = false;
    return;
  }
  if (!use_operator)
  {
    build_preconditioner(c, _x);
    return;
  }
  // With J's operator, P is built at the operator's positions and kept while the operator
  // is and c stays within a factor 2 of its own: P^-1 (I - c J) then clusters the stiff
  // modes at c / c_P instead of 1, which GMRES does not mind (its factorization costs
  // several evaluations on fine meshes). A resumed run first rebuilds the P it had.
  ensure_operator();
  if (_restored_preconditioner_c > 0)
  {
    const long kept = factorizations;
    const double seconds = t_preconditioner;
    const WallState saved = std::move(_preconditioner_wall_state);
    build_preconditioner(_restored_preconditioner_c, _x_operator,
                         saved.empty() ? nullptr : &saved);
    factorizations = kept, t_preconditioner = seconds;
    _preconditioner_epoch = _operator_epoch;
    _restored_preconditioner_c = 0;
  }
  if (_have_preconditioner && _preconditioner_epoch == _operator_epoch
      && c <= 2 * _preconditioner_c && c >= 0.5 * _preconditioner_c)
    return;
  build_preconditioner(c, _x_operator);
  _preconditioner_epoch = _operator_epoch;
}

void CapsuleLinearization::build_preconditioner(double c, std::span<const double> xs,
                                                const WallState* restored)
{
  _have_preconditioner = false;
  _preconditioner_c = c;
  auto t0 = clock::now();
  const bool here = std::equal(xs.begin(), xs.end(), _x.begin(), _x.end());
  // The run wall's assembled tangent: that of its last load() where P is built at x, of a
  // load at xs otherwise, or of a resumed run's saved state of that load. A membrane's
  // tangent holds its load q, which its mass solve warm-starts from the last one: the
  // state P was built from is kept (and checkpointed) with the operator, and the wall is
  // put back as it was, so that its later loads do not see this one.
  std::vector<wall::TangentBlock> blocks;
  bool have_blocks = false;
  if (_exact_tangent && here && !restored)
  {
    wall_at_state(); // its assembled tangent is that of its last load()
    have_blocks = _vel.wall.tangent_blocks(blocks);
    if (use_operator)
      _preconditioner_wall_state = _vel.wall.state();
  }
  else if (_exact_tangent)
  {
    const WallState now = _vel.wall.state();
    try
    {
      if (restored)
        _vel.wall.restore_state(*restored);
      else
      {
        _qp.resize(xs.size());
        _vel.wall.load(xs, _qp);
      }
      have_blocks = _vel.wall.tangent_blocks(blocks);
      _preconditioner_wall_state = _vel.wall.state();
    }
    catch (const std::runtime_error&)
    {
      _vel.wall.restore_state(now);
      return;
    }
    _vel.wall.restore_state(now);
  }
  if (!have_blocks)
  {
    if (!preconditioner_wall)
      return;
    _qp.resize(xs.size());
    try
    {
      // From a zero start each time (the wall's warm start cleared): its load, and so the
      // preconditioner, is a function of x alone, as a resumed run rebuilds it.
      auto st = preconditioner_wall->state();
      for (auto& [k, v] : st)
        std::fill(v.begin(), v.end(), 0.0);
      preconditioner_wall->restore_state(st);
      preconditioner_wall->load(xs, _qp);
    }
    catch (const std::runtime_error&)
    {
      return; // no preconditioner for this step rather than no step
    }
    if (!preconditioner_wall->tangent_blocks(blocks))
      return;
  }
  const std::size_t nn = xs.size() / 3;
  const auto& tri = _vel.m.triangles;
  // Lumped mass: a third of the area of each node's triangles (P1).
  std::vector<double> m(nn, 0.0);
  for (std::size_t e = 0; e < tri.size() / 3; ++e)
  {
    const std::int32_t* t = &tri[3 * e];
    double a[3], b[3];
    for (int d = 0; d < 3; ++d)
      a[d] = xs[3 * t[1] + d] - xs[3 * t[0] + d], b[d] = xs[3 * t[2] + d] - xs[3 * t[0] + d];
    const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2],
                 cz = a[0] * b[1] - a[1] * b[0];
    const double area = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    for (int k = 0; k < 3; ++k)
      m[t[k]] += area / 3;
  }
  const auto nrm = geometry::node_normals(xs, tri);
  // S_i = D_i / m_i, D_i the self-mobility of node i.
  std::vector<std::array<double, 9>> S(nn);
  for (std::size_t i = 0; i < nn; ++i)
  {
    const double R = std::sqrt(3 * m[i] / M_PI), f = -R / (8 * _vel.mu * m[i]);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        S[i][3 * a + b] = f * ((a == b ? 1.5 : 0.0) - 0.5 * nrm[3 * i + a] * nrm[3 * i + b]);
  }
  const auto L = _vel.flow.gradient();
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(9 * (blocks.size() + nn));
  for (std::size_t i = 0; i < nn; ++i)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        trip.emplace_back(3 * i + a, 3 * i + b, (a == b ? 1.0 : 0.0) - c * L[3 * a + b]);
  for (const auto& B : blocks)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
      {
        double v = 0;
        for (int k = 0; k < 3; ++k)
          v += S[B.i][3 * a + k] * B.a[3 * k + b];
        trip.emplace_back(3 * B.i + a, 3 * B.j + b, -c * v);
      }
  Eigen::SparseMatrix<double> P(3 * nn, 3 * nn);
  P.setFromTriplets(trip.begin(), trip.end());
  if (!_lu)
    _lu = std::make_shared<Factorization>();
  P.makeCompressed();
  const std::vector<int> outer(P.outerIndexPtr(), P.outerIndexPtr() + P.outerSize() + 1),
      inner(P.innerIndexPtr(), P.innerIndexPtr() + P.nonZeros());
  if (outer != _lu->outer || inner != _lu->inner)
  {
    _lu->lu.analyzePattern(P);
    _lu->outer = outer, _lu->inner = inner;
  }
  _lu->lu.factorize(P);
  ++factorizations;
  t_preconditioner += seconds_since(t0);
  _have_preconditioner = _lu->lu.info() == Eigen::Success;
}

void CapsuleLinearization::precondition(std::span<const double> r, std::span<double> z)
{
  if (!_have_preconditioner)
  {
    std::copy(r.begin(), r.end(), z.begin());
    return;
  }
  _lu->r = Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  _lu->z = _lu->lu.solve(_lu->r);
  std::copy(_lu->z.data(), _lu->z.data() + z.size(), z.begin());
}

} // namespace capsule::driver
