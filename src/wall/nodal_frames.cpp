#include "wall/nodal_frames.h"

#include "numerics/vec3.h"

#include <cmath>
#include <stdexcept>

namespace capsule::wall
{
using numerics::cross;
using numerics::Vec3;

FrameReduction::FrameReduction(std::size_t n_full,
                               const std::vector<std::array<std::int32_t, 3>>& theta_dofs,
                               const std::vector<double>& frames)
    : FrameReduction(PETSC_COMM_SELF, n_full, 0, theta_dofs, frames)
{
}

FrameReduction::FrameReduction(MPI_Comm comm, std::size_t n_owned, PetscInt row_offset,
                               const std::vector<std::array<std::int32_t, 3>>& theta_dofs,
                               const std::vector<double>& frames)
    : _theta_dofs(theta_dofs), _row_offset(row_offset), _red(n_owned, 0)
{
  const std::size_t nn = theta_dofs.size();
  if (frames.size() != 6 * nn)
    throw std::invalid_argument("FrameReduction: 6 frame numbers per node expected");
  for (const auto& t : theta_dofs)
    for (auto k : t)
    {
      if (k < 0 || static_cast<std::size_t>(k) >= n_owned)
        throw std::invalid_argument("FrameReduction: a rotation dof is not owned");
      _red[k] = -1;
    }
  for (std::size_t k = 0; k < n_owned; ++k)
    if (_red[k] >= 0)
      _red[k] = _n_other++;
  _n_red = _n_other + 2 * static_cast<PetscInt>(nn);
  MPI_Exscan(&_n_red, &_offset, 1, MPIU_INT, MPI_SUM, comm);
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0)
    _offset = 0; // MPI_Exscan leaves rank 0's result undefined

  // Every column of an owned row is an owned reduced unknown: all in the diagonal block.
  MatCreateAIJ(comm, static_cast<PetscInt>(n_owned), _n_red, PETSC_DETERMINE, PETSC_DETERMINE,
               2, nullptr, 0, nullptr, &_Q);
  for (std::size_t k = 0; k < n_owned; ++k)
    if (_red[k] >= 0)
      MatSetValue(_Q, _row_offset + static_cast<PetscInt>(k), _offset + _red[k], 1.0,
                  INSERT_VALUES);
  update(frames);
}

void FrameReduction::update(const std::vector<double>& frames)
{
  const std::size_t nn = _theta_dofs.size();
  if (frames.size() != 6 * nn)
    throw std::invalid_argument("FrameReduction: 6 frame numbers per node expected");
  for (std::size_t i = 0; i < nn; ++i)
    for (int d = 0; d < 3; ++d)
    {
      PetscInt row = _row_offset + _theta_dofs[i][d];
      PetscInt cols[2] = {frame_parameter(i, 0), frame_parameter(i, 1)};
      PetscScalar vals[2] = {frames[6 * i + d], frames[6 * i + 3 + d]};
      MatSetValues(_Q, 1, &row, 2, cols, vals, INSERT_VALUES);
    }
  MatAssemblyBegin(_Q, MAT_FINAL_ASSEMBLY);
  MatAssemblyEnd(_Q, MAT_FINAL_ASSEMBLY);
}

FrameReduction::~FrameReduction()
{
  if (_Q)
    MatDestroy(&_Q);
}

std::vector<double> tangent_frames(const std::vector<double>& directors)
{
  const std::size_t nn = directors.size() / 3;
  std::vector<double> f(6 * nn);
  for (std::size_t i = 0; i < nn; ++i)
  {
    const double* d = &directors[3 * i];
    int k = 0;
    for (int j = 1; j < 3; ++j)
      if (std::abs(d[j]) < std::abs(d[k]))
        k = j;
    Vec3 e{0, 0, 0};
    e[k] = 1;
    const Vec3 dv{d[0], d[1], d[2]};
    Vec3 t1 = cross(e, dv);
    double l = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (double& c : t1)
      c /= l;
    const Vec3 t2 = cross(dv, t1);
    for (int c = 0; c < 3; ++c)
      f[6 * i + c] = t1[c], f[6 * i + 3 + c] = t2[c];
  }
  return f;
}

std::vector<double> transport_frames(const std::vector<double>& frames,
                                     const std::vector<double>& old_directors,
                                     const std::vector<double>& directors)
{
  const std::size_t nn = directors.size() / 3;
  std::vector<double> f(6 * nn);
  for (std::size_t i = 0; i < nn; ++i)
  {
    const double* a = &old_directors[3 * i];
    const double* b = &directors[3 * i];
    const double c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double t[2][3];
    if (c <= 0)
    {
      auto fr = tangent_frames({b[0], b[1], b[2]});
      for (int k = 0; k < 6; ++k)
        f[6 * i + k] = fr[k];
      continue;
    }
    // Rodrigues: R v = v c + (k x v) + k (k . v) / (1 + c), k = a x b (|k| = sin).
    const Vec3 av{a[0], a[1], a[2]}, bv{b[0], b[1], b[2]};
    const Vec3 k = cross(av, bv);
    for (int m = 0; m < 2; ++m)
    {
      const double* v = &frames[6 * i + 3 * m];
      const double kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
      const Vec3 kx = cross(k, {v[0], v[1], v[2]});
      for (int d = 0; d < 3; ++d)
        t[m][d] = v[d] * c + kx[d] + k[d] * kv / (1 + c);
    }
    // Re-orthonormalize against b (round-off): T1 _|_ b, T2 = b x T1.
    double tb = t[0][0] * b[0] + t[0][1] * b[1] + t[0][2] * b[2];
    for (int d = 0; d < 3; ++d)
      t[0][d] -= tb * b[d];
    const double l = std::sqrt(t[0][0] * t[0][0] + t[0][1] * t[0][1] + t[0][2] * t[0][2]);
    for (int d = 0; d < 3; ++d)
      t[0][d] /= l;
    const Vec3 t2 = cross(bv, {t[0][0], t[0][1], t[0][2]});
    for (int d = 0; d < 3; ++d)
      f[6 * i + d] = t[0][d], f[6 * i + 3 + d] = t2[d];
  }
  return f;
}

} // namespace capsule::wall
