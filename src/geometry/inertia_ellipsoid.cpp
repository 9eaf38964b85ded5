#include "geometry/inertia_ellipsoid.h"

#include "mesh/element.h"

#include "numerics/quadrature.h"
#include "mesh/quadratic_triangle.h"

#include <Eigen/Dense>
#include <cmath>

namespace capsule::geometry
{

ShapeMeasures inertia_ellipsoid(std::span<const double> x,
                                std::span<const std::int32_t> tri, int order)
{
  ShapeMeasures s;
  const std::size_t npt = mesh::element(order).nodes_per_triangle;
  const std::size_t ne = tri.size() / npt;
  // Reference point: the node mean, to keep the moments well conditioned.
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < x.size() / 3; ++i)
    o += Eigen::Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
  o /= static_cast<double>(x.size() / 3);

  double V = 0, A = 0;
  Eigen::Vector3d m1 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d m2 = Eigen::Matrix3d::Zero();
  if (order == 2)
  {
    static const numerics::TriangleRule rule = numerics::collapsed_gauss(5);
    for (std::size_t e = 0; e < ne; ++e)
    {
      Eigen::Vector3d p[6];
      for (int k = 0; k < 6; ++k)
      {
        auto n = tri[6 * e + k];
        p[k] = Eigen::Vector3d(x[3 * n], x[3 * n + 1], x[3 * n + 2]) - o;
      }
      for (std::size_t g = 0; g < rule.weights.size(); ++g)
      {
        double N[6], Ns[6], Nt[6];
        mesh::p2_shape(rule.points[g][1], rule.points[g][2], N, Ns, Nt);
        Eigen::Vector3d y = Eigen::Vector3d::Zero(), ys = y, yt = y;
        for (int k = 0; k < 6; ++k)
          y += N[k] * p[k], ys += Ns[k] * p[k], yt += Nt[k] * p[k];
        const Eigen::Vector3d ndS = 0.5 * rule.weights[g] * ys.cross(yt); // n dS
        const double xn = y.dot(ndS);
        A += ndS.norm();
        V += xn / 3;
        m1 += y * xn / 4;
        m2 += y * y.transpose() * xn / 5;
      }
    }
  }
  else
  for (std::size_t e = 0; e < ne; ++e)
  {
    Eigen::Vector3d p[3];
    for (int k = 0; k < 3; ++k)
    {
      auto n = tri[3 * e + k];
      p[k] = Eigen::Vector3d(x[3 * n], x[3 * n + 1], x[3 * n + 2]) - o;
    }
    A += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    // Tetrahedron (o, p0, p1, p2): signed volume, first and second moments.
    double v = p[0].dot(p[1].cross(p[2])) / 6.0;
    Eigen::Vector3d sum = p[0] + p[1] + p[2];
    V += v;
    m1 += v * sum / 4.0;
    m2 += v / 20.0 * (p[0] * p[0].transpose() + p[1] * p[1].transpose()
                      + p[2] * p[2].transpose() + sum * sum.transpose());
  }
  Eigen::Vector3d c = m1 / V;
  Eigen::Matrix3d S = m2 - V * c * c.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  Eigen::Vector3d ax = (5.0 * eig.eigenvalues() / V).cwiseMax(0).cwiseSqrt();
  // Axis closest to e_z is L3; the other two lie (nearly) in the shear plane.
  int k3 = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(eig.eigenvectors()(2, k)) > std::abs(eig.eigenvectors()(2, k3)))
      k3 = k;
  int ka = (k3 + 1) % 3, kb = (k3 + 2) % 3;
  if (ax[ka] < ax[kb])
    std::swap(ka, kb);
  s.L1 = ax[ka];
  s.L2 = ax[kb];
  s.L3 = ax[k3];
  s.D12 = (s.L1 - s.L2) / (s.L1 + s.L2);
  Eigen::Vector3d e1 = eig.eigenvectors().col(ka);
  double th = std::atan2(e1[1], e1[0]);
  if (th > M_PI / 2)
    th -= M_PI;
  if (th <= -M_PI / 2)
    th += M_PI;
  s.theta = th;
  s.volume = V;
  s.area = A;
  Eigen::Vector3d cg = c + o;
  s.centroid = {cg[0], cg[1], cg[2]};
  return s;
}

} // namespace capsule::geometry
