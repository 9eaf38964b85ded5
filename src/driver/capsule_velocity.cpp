#include "driver/capsule_velocity.h"

#include "fluid/plane_wall.h"
#include "fluid/single_layer.h"
#include "geometry/volume_flux.h"
#include "mesh/element.h"

#include "time/integrator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mpi.h>
#include <stdexcept>
#include <string>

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

void CapsuleVelocity::remove_volume_fluxes(std::span<const double> pos, std::span<double> vel) const
{
  if (surfaces.empty())
    geometry::remove_volume_flux(pos, m.triangles, m.order, vel);
  for (const auto& tri : surfaces)
    geometry::remove_volume_flux(pos, tri, m.order, vel);
}

void CapsuleVelocity::load(std::span<const double> pos)
{
  q.resize(pos.size());
  try
  {
    wall.load(pos, q);
  }
  catch (const std::runtime_error& e)
  {
    // A wall solve that fails on a shape the flow has torn apart is the symptom of
    // an unstable step; reported as such (exit 3), with the last good output.
    throw time::EvaluationFailure(std::string("the wall solve failed (") + e.what() + ")");
  }
  if (contact_load)
  {
    q_wall = q;
    contact_pairs_max = std::max(contact_pairs_max, contact_load->add(pos, q));
  }
}

void CapsuleVelocity::operator()(std::span<const double> pos, std::span<double> vel)
{
  x_last.assign(pos.begin(), pos.end());
  auto t0 = clock::now();
  load(pos);
  t_wall += seconds_since(t0);
  t0 = clock::now();
  fluid::single_layer_velocity(mesh::element(m.order).nodes_per_triangle, pos, m.triangles, q,
                               mu, vel, fopt);
  if (plane_wall)
  {
    const double gap = fluid::distance_to_wall(pos, *plane_wall);
    if (!(gap > 0))
      throw time::EvaluationFailure("a node crossed the plane wall y = 0 (its height is "
                                    + std::to_string(gap) + ")");
    fluid::PlaneWallOptions o = plane_wall_options;
    o.target_begin = fopt.target_begin, o.target_end = fopt.target_end;
    fluid::add_plane_wall_velocity(pos, m.triangles, q, mu, *plane_wall, vel, o);
  }
  if (nranks > 1)
    MPI_Allreduce(MPI_IN_PLACE, vel.data(), static_cast<int>(vel.size()), MPI_DOUBLE,
                  MPI_SUM, MPI_COMM_WORLD);
  t_fluid += seconds_since(t0);
  flow.add_velocity(pos, vel);
  if (contrast)
  {
    // lambda != 1: the velocity above is the right-hand side of the double-layer equation.
    const std::vector<double> b(vel.begin(), vel.end());
    t0 = clock::now();
    try
    {
      contrast->solve(pos, m.triangles, b, vel);
    }
    catch (const std::runtime_error& e)
    {
      throw time::EvaluationFailure(e.what());
    }
    t_fluid += seconds_since(t0);
  }
  else if (keep_volume)
    remove_volume_fluxes(pos, vel);
  ++evaluations;
  bool finite = true;
  if (last_evaluation_only)
    vmax = umax = 0;
  for (std::size_t i = 0; i < pos.size() / 3; ++i)
  {
    double s2 = vel[3 * i] * vel[3 * i] + vel[3 * i + 1] * vel[3 * i + 1]
                + vel[3 * i + 2] * vel[3 * i + 2];
    finite = finite && std::isfinite(s2);
    vmax = std::max(vmax, std::sqrt(s2));
  }
  umax = std::max(umax, flow.max_speed(pos));
  if (!finite)
    throw time::EvaluationFailure("the velocity or positions are no longer finite");
}

} // namespace capsule::driver
