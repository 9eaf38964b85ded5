#include "wall/nodal_frames.h"

#include <stdexcept>

namespace capsule::wall
{

FrameReduction::FrameReduction(std::size_t n_full,
                               const std::vector<std::array<std::int32_t, 3>>& theta_dofs,
                               const std::vector<double>& frames)
    : _red(n_full, 0)
{
  const std::size_t nn = theta_dofs.size();
  if (frames.size() != 6 * nn)
    throw std::invalid_argument("FrameReduction: 6 frame numbers per node expected");
  for (const auto& t : theta_dofs)
    for (auto k : t)
      _red[k] = -1;
  for (std::size_t k = 0; k < n_full; ++k)
    if (_red[k] >= 0)
      _red[k] = _n_other++;
  _n_red = _n_other + 2 * static_cast<PetscInt>(nn);

  MatCreateSeqAIJ(PETSC_COMM_SELF, static_cast<PetscInt>(n_full), _n_red, 2, nullptr, &_Q);
  for (std::size_t k = 0; k < n_full; ++k)
    if (_red[k] >= 0)
      MatSetValue(_Q, static_cast<PetscInt>(k), _red[k], 1.0, INSERT_VALUES);
  for (std::size_t i = 0; i < nn; ++i)
    for (int d = 0; d < 3; ++d)
    {
      PetscInt row = theta_dofs[i][d];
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

} // namespace capsule::wall
