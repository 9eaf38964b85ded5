#include "flow/flow_factory.h"

#include "flow/linear_flow.h"
#include "flow/planar_extension.h"
#include "flow/simple_shear.h"

#include <Eigen/Eigenvalues>

namespace capsule::flow
{

std::unique_ptr<BackgroundFlow> make_flow(const io::Scene& sc)
{
  if (sc.flow_type == "planar_extension")
    return std::make_unique<PlanarExtension>(1.0);
  if (sc.flow_type == "linear")
    return std::make_unique<LinearFlow>(sc.gradient);
  return std::make_unique<SimpleShear>(1.0);
}

double shear_equivalent_factor(const BackgroundFlow& flow)
{
  // Exact for the two named flows; an eigenvalue solve for a general gradient.
  if (flow.name() == "shear")
    return 1.0;
  if (flow.name() == "planar_extension")
    return 2.0;
  const auto L = flow.gradient();
  Eigen::Matrix3d E;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      E(i, j) = 0.5 * (L[3 * i + j] + L[3 * j + i]);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(E, Eigen::EigenvaluesOnly);
  return 2 * es.eigenvalues().maxCoeff() / flow.rate();
}

} // namespace capsule::flow
