#include "fluid/single_layer_operator.h"

#include "fluid/boundary_sum.h"
#include "fluid/single_layer.h"

#include <optional>
#include <stdexcept>
#include <vector>

namespace capsule::fluid
{

struct SingleLayerOperator::Impl
{
  std::vector<double> x;
  std::vector<std::int32_t> tri;
  double mu = 1;
  StokesletOptions opt;
  OperatorParts parts;
  std::unique_ptr<FarFieldTree> tree; ///< with opt.far_field = treecode
};

SingleLayerOperator::SingleLayerOperator(std::size_t nodes_per_triangle,
                                         std::span<const double> x,
                                         std::span<const std::int32_t> tri, double mu,
                                         const StokesletOptions& opt)
    : _d(std::make_unique<Impl>())
{
  const SingleLayerKernel& kernel = single_layer_kernel(nodes_per_triangle);
  if (x.size() % 3 || tri.size() % nodes_per_triangle)
    throw std::invalid_argument("SingleLayerOperator: array sizes do not match");
  if (!(mu > 0))
    throw std::invalid_argument("SingleLayerOperator: the viscosity must be > 0");
  Impl& D = *_d;
  D.x.assign(x.begin(), x.end());
  D.tri.assign(tri.begin(), tri.end());
  D.mu = mu, D.opt = opt;
  kernel.operator_parts(D.x, D.tri, D.opt, D.parts);
  if (opt.far_field == FarField::treecode)
  {
    const SourcePoints& p = D.parts.positions;
    D.tree = std::make_unique<FarFieldTree>(std::span<const double>(D.x), D.parts.i0,
                                            D.parts.i1, p.yx.data(), p.yy.data(),
                                            p.yz.data(), p.size(), opt.treecode);
  }
}

SingleLayerOperator::~SingleLayerOperator() = default;

std::size_t SingleLayerOperator::num_nodes() const { return _d->x.size() / 3; }

std::size_t SingleLayerOperator::near_blocks() const { return _d->parts.block.size(); }

void SingleLayerOperator::apply(std::span<const double> q, std::span<double> v) const
{
  const Impl& D = *_d;
  if (q.size() != D.x.size() || v.size() != D.x.size())
    throw std::invalid_argument("SingleLayerOperator::apply: expected 3 values per node");
  SourcePoints src;
  D.parts.sources(q, src);
  const std::size_t i0 = D.parts.i0, i1 = D.parts.i1, np = src.size();
  std::vector<double> far;
  if (D.tree)
  {
    far.resize(3 * (i1 - i0));
    D.tree->stokeslet(src.fx.data(), src.fy.data(), src.fz.data(), far);
  }
  std::fill(v.begin(), v.begin() + 3 * i0, 0.0);
  std::fill(v.begin() + 3 * i1, v.end(), 0.0);
  const double c = -1.0 / (8 * M_PI * D.mu);
  const auto& row = D.parts.row;
  const auto& col = D.parts.col;
  const auto& block = D.parts.block;
#pragma omp parallel for schedule(static)
  for (std::size_t i = i0; i < i1; ++i)
  {
    double acc[3];
    if (far.empty())
      far_sum(D.x[3 * i], D.x[3 * i + 1], D.x[3 * i + 2], src.yx.data(), src.yy.data(),
              src.yz.data(), src.fx.data(), src.fy.data(), src.fz.data(), np, acc);
    else
      acc[0] = far[3 * (i - i0)], acc[1] = far[3 * (i - i0) + 1], acc[2] = far[3 * (i - i0) + 2];
    for (std::size_t j = row[i - i0]; j < row[i - i0 + 1]; ++j)
    {
      const double* qn = &q[3 * std::size_t(col[j])];
      const auto& B = block[j];
      for (int a = 0; a < 3; ++a)
        acc[a] += B[3 * a] * qn[0] + B[3 * a + 1] * qn[1] + B[3 * a + 2] * qn[2];
    }
    for (int a = 0; a < 3; ++a)
      v[3 * i + a] = c * acc[a];
  }
}

} // namespace capsule::fluid
