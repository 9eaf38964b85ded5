// Nodal frames for shell rotations: the director increment theta is a P1 vector field
// whose nodal values are kept orthogonal to the nodal director, theta_i = T1_i a_i +
// T2_i b_i. The full (3 per node) system is reduced by a sparse Q: K_red = Q^T K Q.
#pragma once

#include <petscmat.h>

#include <array>
#include <cstdint>
#include <vector>

namespace capsule::wall
{

/// The map Q from reduced unknowns (every non-rotation dof, then two frame parameters
/// per node) to the full dof vector, as a PETSc matrix. Distributed: each rank holds the
/// rows of its owned full dofs and the columns of its reduced unknowns (its owned
/// non-rotation dofs, then two per owned point), numbered contiguously by rank.
class FrameReduction
{
public:
  /// Sequential: @p n_full  size of the full dof vector; @p theta_dofs  the three full
  /// dofs of theta at each node; @p frames  (T1, T2) at each node, 6 numbers per node,
  /// unit and orthogonal.
  FrameReduction(std::size_t n_full, const std::vector<std::array<std::int32_t, 3>>& theta_dofs,
                 const std::vector<double>& frames);
  /// Distributed over @p comm (collective): @p n_owned  the rank's owned full dofs (local
  /// indices 0 .. n_owned - 1, global row_offset + local); @p theta_dofs  local dofs of
  /// the points this rank owns (all < n_owned); @p frames  6 per owned point.
  FrameReduction(MPI_Comm comm, std::size_t n_owned, PetscInt row_offset,
                 const std::vector<std::array<std::int32_t, 3>>& theta_dofs,
                 const std::vector<double>& frames);
  ~FrameReduction();
  FrameReduction(const FrameReduction&) = delete;
  FrameReduction& operator=(const FrameReduction&) = delete;

  /// Replace the frames (same points), keeping Q's nonzero pattern.
  void update(const std::vector<double>& frames);

  /// Q (n_full x n_reduced).
  Mat Q() const { return _Q; }
  /// Number of reduced unknowns on this rank.
  PetscInt size() const { return _n_red; }
  /// Global index of this rank's first reduced unknown (0 on one rank).
  PetscInt offset() const { return _offset; }
  /// Global reduced index of the owned full dof @p k (which must not be a rotation dof).
  PetscInt reduced(std::int32_t k) const { return _offset + _red[k]; }
  /// Global reduced index of frame parameter @p a (0: T1, 1: T2) of owned point @p i.
  PetscInt frame_parameter(std::size_t i, int a) const
  {
    return _offset + _n_other + 2 * static_cast<PetscInt>(i) + a;
  }

private:
  std::vector<std::array<std::int32_t, 3>> _theta_dofs;
  Mat _Q = nullptr;
  PetscInt _n_red = 0, _n_other = 0, _offset = 0, _row_offset = 0;
  std::vector<PetscInt> _red;
};

/// Unit tangent frames (T1, T2), 6 numbers per node, orthogonal to the unit vectors
/// @p directors (3 per node): T1 = e_k x d / |e_k x d| with e_k the coordinate axis
/// least aligned with d, T2 = d x T1. (Frames may jump between nodes: theta is
/// interpolated as a vector field, so only the nodal constraint theta_i . d_i = 0 counts.)
std::vector<double> tangent_frames(const std::vector<double>& directors);

/// Frames (6 per node) orthogonal to @p directors, obtained from @p frames (orthogonal to
/// @p old_directors) by the smallest rotation taking each old director to the new one
/// (parallel transport on the unit sphere). Unlike tangent_frames, the result varies
/// smoothly as the directors rotate, so a factorization of the reduced Jacobian stays
/// consistent across Newton iterations and time steps of a tank-treading wall.
/// Falls back to tangent_frames at a node whose director turned by more than 90 degrees.
std::vector<double> transport_frames(const std::vector<double>& frames,
                                     const std::vector<double>& old_directors,
                                     const std::vector<double>& directors);

} // namespace capsule::wall
