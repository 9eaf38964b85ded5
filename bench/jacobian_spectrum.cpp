// Spectrum of the capsule's velocity Jacobian at rest, J = d v / d x (v: the disturbance
// velocity of the wall load through the Stokeslet, Eq. 14 with Eq. 22), by central
// differences, for the Hooke membrane on P1 and P2 meshes with the same node count.
// An explicit integrator is stable when dt lambda lies in its stability region for
// every eigenvalue lambda: RKC's region hugs the negative real axis, so eigenvalues with
// large imaginary parts, or positive real parts (an unstable semi-discretization), matter.
//   build/bench/jacobian_spectrum [G_s]        (default 100, i.e. Ca_s = 0.01)
// Prints per mesh: the largest |lambda|, the largest Re(lambda) (rigid modes give ~0),
// and the largest |Im(lambda)| / |lambda| among |lambda| > 1e-3 max |lambda|.
#include "fluid/stokeslet.h"
#include "fluid/stokeslet_p2.h"
#include "mesh/sphere_mesh.h"
#include "wall/membrane_wall.h"

#include <Eigen/Dense>
#include <petscsys.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <cstdlib>

using namespace capsule;

namespace
{
void report(const char* name, const mesh::SurfaceMesh& m, double G_s)
{
  wall::MembraneWall w(m, "hooke", G_s);
  const std::size_t n = 3 * m.num_nodes();
  fluid::StokesletOptions o;
  if (m.order == 2)
    o.far_rule = fluid::FarRule::dunavant6, o.near_factor = 1.5;
  auto velocity = [&](const std::vector<double>& x, std::vector<double>& v)
  {
    std::vector<double> q(n);
    w.load(x, q);
    if (m.order == 2)
      fluid::stokeslet_velocity_p2(x, m.triangles, q, 1.0, v, o);
    else
      fluid::stokeslet_velocity(x, m.triangles, q, 1.0, v, o);
  };
  Eigen::MatrixXd J(n, n);
  const double eps = 1e-6;
  std::vector<double> xp(m.x), xm(m.x), vp(n), vm(n);
  for (std::size_t j = 0; j < n; ++j)
  {
    xp = m.x, xm = m.x;
    xp[j] += eps, xm[j] -= eps;
    velocity(xp, vp);
    velocity(xm, vm);
    for (std::size_t i = 0; i < n; ++i)
      J(i, j) = (vp[i] - vm[i]) / (2 * eps);
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(J, false);
  const auto ev = es.eigenvalues();
  double amax = 0, remax = -1e300, imrel = 0;
  for (int k = 0; k < ev.size(); ++k)
    amax = std::max(amax, std::abs(ev[k]));
  int positive = 0;
  for (int k = 0; k < ev.size(); ++k)
  {
    remax = std::max(remax, ev[k].real());
    if (ev[k].real() > 1e-6 * amax)
      ++positive;
    if (std::abs(ev[k]) > 1e-3 * amax)
      imrel = std::max(imrel, std::abs(ev[k].imag()) / std::abs(ev[k]));
  }
  std::printf("%-22s nodes %5zu: max|lambda| %.4g, max Re %.3g (%d with Re > 1e-6 max|lambda|), "
              "max |Im|/|lambda| %.3g\n",
              name, m.num_nodes(), amax, remax, positive, imrel);
  std::fflush(stdout);
}
} // namespace

int main(int argc, char** argv)
{
  for (int a = 1; a < argc; ++a)
    if (std::string(argv[a]) == "-h" || std::string(argv[a]) == "--help")
    {
      std::printf("usage: jacobian_spectrum [G_s]   (default 100)\nSpectrum of the capsule velocity Jacobian at rest, Hooke membrane on P1 and P2 meshes.\n");
      return 0;
    }
  PetscInitialize(&argc, &argv, nullptr, nullptr);
  const double G_s = argc > 1 ? std::atof(argv[1]) : 100.0;
  report("P1 icosphere:320", mesh::icosphere(2), G_s);
  report("P2 icosphere:80", mesh::quadratic_sphere(mesh::icosphere(1)), G_s);
  report("P1 icosphere:1280", mesh::icosphere(3), G_s);
  report("P2 icosphere:320", mesh::quadratic_sphere(mesh::icosphere(2)), G_s);
  PetscFinalize();
}
