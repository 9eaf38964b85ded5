#include "mesh/initial_shape.h"

#include "mesh/mesh_source.h"
#include "mesh/red_cell.h"
#include "numerics/vec3.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <stdexcept>

namespace capsule::mesh
{
namespace
{
/// Volume and volume centroid of a closed surface by the divergence theorem on its flat
/// triangles (six-node triangles: their four flat sub-triangles), the measure the
/// initial shapes are matched in.
void volume_and_centroid(const SurfaceMesh& m, const std::vector<double>& x, double& volume,
                         double c[3])
{
  volume = 0, c[0] = c[1] = c[2] = 0;
  const std::vector<std::int32_t> flat = flat_triangles(m.triangles, m.order);
  for (std::size_t t = 0; t < flat.size() / 3; ++t)
  {
    const double* a = &x[3 * flat[3 * t]];
    const double* b = &x[3 * flat[3 * t + 1]];
    const double* d = &x[3 * flat[3 * t + 2]];
    // tetrahedron (0, a, b, d)
    const double v = (a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0])
                      + a[2] * (b[0] * d[1] - b[1] * d[0])) / 6;
    volume += v;
    for (int k = 0; k < 3; ++k)
      c[k] += v * (a[k] + b[k] + d[k]) / 4;
  }
  for (int k = 0; k < 3; ++k)
    c[k] /= volume;
}

/// Area of a closed surface on its flat triangles (six-node triangles: their four flat
/// sub-triangles).
double surface_area(const SurfaceMesh& m, const std::vector<double>& x)
{
  double area = 0;
  const std::vector<std::int32_t> flat = flat_triangles(m.triangles, m.order);
  for (std::size_t t = 0; t < flat.size() / 3; ++t)
    area += 0.5 * numerics::norm(
        numerics::triangle_normal(x, flat[3 * t], flat[3 * t + 1], flat[3 * t + 2]));
  return area;
}

/// Scale the positions @p x about their volume centroid by @p k.
void scale_about_centroid(const SurfaceMesh& m, std::vector<double>& x, double k)
{
  double volume = 0, c[3];
  volume_and_centroid(m, x, volume, c);
  for (std::size_t i = 0; i < x.size() / 3; ++i)
    for (int d = 0; d < 3; ++d)
      x[3 * i + d] = c[d] + k * (x[3 * i + d] - c[d]);
}

double aspect_ratio(const std::string& spec)
{
  const std::string r = spec.substr(9);
  double R = 0;
  try
  {
    std::size_t pos = 0;
    R = std::stod(r, &pos);
    if (pos != r.size())
      throw std::invalid_argument("trailing");
  }
  catch (const std::exception&)
  {
    throw MeshError("capsule.initial_shape = \"" + spec + "\": expected \"spheroid:R\" with "
                    "an aspect ratio R, e.g. \"spheroid:2\" (prolate) or \"spheroid:0.5\"");
  }
  if (!(R >= 0.2 && R <= 5))
    throw MeshError("capsule.initial_shape = \"" + spec + "\": the aspect ratio must be in "
                    "[0.2, 5]");
  return R;
}
} // namespace

std::vector<double> initial_positions(const SurfaceMesh& reference, const InitialShape& shape,
                                      double radius, const std::string& base_dir)
{
  if (!(shape.inflation >= 1) || !std::isfinite(shape.inflation))
    throw MeshError("capsule.inflation must be a number >= 1");
  if (shape.match_area && (!is_mapped_shape(shape.shape) || is_reference_shape(shape.shape)))
    throw MeshError("capsule.initial_size = \"area\" scales a mapped capsule.initial_shape "
                    "(\"sphere\", \"spheroid:R\" or \"red_cell\"), not \""
                    + (shape.shape.empty() ? std::string("reference") : shape.shape) + "\"");
  std::vector<double> x = reference.x;
  const std::size_t n = reference.num_nodes();
  double volume = 0, c[3];
  if (shape.shape == "sphere")
  {
    volume_and_centroid(reference, x, volume, c);
    const double r = std::cbrt(3 * volume / (4 * M_PI));
    for (std::size_t i = 0; i < n; ++i)
    {
      double d[3], dd = 0;
      for (int k = 0; k < 3; ++k)
        d[k] = x[3 * i + k] - c[k], dd += d[k] * d[k];
      const double s = r / std::sqrt(dd);
      for (int k = 0; k < 3; ++k)
        x[3 * i + k] = c[k] + s * d[k];
    }
  }
  else if (shape.shape.rfind("spheroid:", 0) == 0)
  {
    const double R = aspect_ratio(shape.shape);
    const double an = std::sqrt(shape.axis[0] * shape.axis[0] + shape.axis[1] * shape.axis[1]
                                + shape.axis[2] * shape.axis[2]);
    const double a[3] = {shape.axis[0] / an, shape.axis[1] / an, shape.axis[2] / an};
    volume_and_centroid(reference, x, volume, c);
    const double along = std::cbrt(R * R), across = 1 / std::cbrt(R);
    for (std::size_t i = 0; i < n; ++i)
    {
      double d[3];
      for (int k = 0; k < 3; ++k)
        d[k] = x[3 * i + k] - c[k];
      const double p = d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
      for (int k = 0; k < 3; ++k)
        x[3 * i + k] = c[k] + across * d[k] + (along - across) * p * a[k];
    }
  }
  else if (shape.shape == "red_cell" && reference.source.rfind("red_cell:", 0) == 0)
  {
    // The mesh is the cell already (red_cell:N_E, turned by capsule.orientation like the
    // map's axis): mapping its nodes again would squash the rim's (issue 36: six huge
    // flat triangles, nodes moved by 0.86 ell). The identity.
  }
  else if (shape.shape == "red_cell")
  {
    const double an = std::sqrt(shape.axis[0] * shape.axis[0] + shape.axis[1] * shape.axis[1]
                                + shape.axis[2] * shape.axis[2]);
    volume_and_centroid(reference, x, volume, c);
    // the cell of the reference's volume: rim radius R0 = 1.3858 r, r its sphere's radius
    const double r = std::cbrt(3 * volume / (4 * M_PI));
    map_to_evans_fung(x, {c[0], c[1], c[2]},
                      {shape.axis[0] / an, shape.axis[1] / an, shape.axis[2] / an},
                      r * EvansFung::radius_for_unit_sphere_volume());
  }
  else if (!is_reference_shape(shape.shape))
  {
    SurfaceMesh other;
    try
    {
      other = oriented(load_surface_mesh(shape.shape, radius, base_dir, reference.order),
                       shape.axis);
    }
    catch (const MeshError& e)
    {
      throw MeshError(std::string("capsule.initial_shape: ") + e.what());
    }
    if (other.num_nodes() != n || other.triangles != reference.triangles)
      throw MeshError("capsule.initial_shape = \"" + shape.shape + "\": its mesh ("
                      + std::to_string(other.num_nodes()) + " nodes, "
                      + std::to_string(other.num_triangles()) + " triangles) does not have "
                      "the reference mesh's nodes and triangles (" + std::to_string(n)
                      + " nodes, " + std::to_string(reference.num_triangles())
                      + " triangles, the same node indices): an initial shape is the "
                      "reference's triangles at other positions");
    x = other.x;
  }
  if (shape.shape == "sphere" || shape.shape == "red_cell")
  {
    // The mapped mesh's own (discrete) volume differs from the reference's by the
    // faceting: scale it about its centroid to the reference's exactly.
    double v_ref = 0, c_ref[3];
    volume_and_centroid(reference, reference.x, v_ref, c_ref);
    volume_and_centroid(reference, x, volume, c);
    scale_about_centroid(reference, x, std::cbrt(v_ref / volume));
  }
  if (shape.match_area) // the same flat-triangle measure: the shape's area made the reference's
    scale_about_centroid(reference, x,
                         std::sqrt(surface_area(reference, reference.x) / surface_area(reference, x)));
  if (shape.inflation != 1)
    scale_about_centroid(reference, x, shape.inflation);
  if (!is_reference_shape(shape.shape))
    check_start(reference, x, shape.shape);
  return x;
}

void check_start(const SurfaceMesh& reference, const std::vector<double>& x,
                 const std::string& what)
{
  using numerics::triangle_normal;
  double volume = 0, c[3];
  volume_and_centroid(reference, x, volume, c);
  if (!(volume > 0))
    throw MeshError(fmt::format(
        "capsule.initial_shape = \"{}\" on capsule.mesh = \"{}\": the initial shape encloses "
        "a volume of {:.3g} (its triangles face inwards: a mirror image or an inside-out "
        "mesh)", what, reference.source, volume));
  const std::vector<std::int32_t> flat = flat_triangles(reference.triangles, reference.order);
  const std::size_t nt = flat.size() / 3;
  std::vector<std::array<double, 3>> normal(nt);
  for (std::size_t t = 0; t < nt; ++t)
  {
    const std::int32_t* v = &flat[3 * t];
    // Principal stretches of the affine map of the reference triangle onto the initial
    // one: the singular values of F = e E^+ with E, e the edge matrices (3 x 2).
    double E[3][2], e[3][2];
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 2; ++j)
        E[k][j] = reference.x[3 * v[j + 1] + k] - reference.x[3 * v[0] + k],
        e[k][j] = x[3 * v[j + 1] + k] - x[3 * v[0] + k];
    // Metric tensors G = E^T E (reference) and g = e^T e (initial): the squared stretches
    // are the eigenvalues of G^-1 g.
    double G[2][2] = {}, g[2][2] = {};
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int k = 0; k < 3; ++k)
          G[a][b] += E[k][a] * E[k][b], g[a][b] += e[k][a] * e[k][b];
    const double detG = G[0][0] * G[1][1] - G[0][1] * G[1][0];
    const double detg = g[0][0] * g[1][1] - g[0][1] * g[1][0];
    const double tr = (G[1][1] * g[0][0] - 2 * G[0][1] * g[0][1] + G[0][0] * g[1][1]) / detG;
    const double det = detg / detG;
    const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
    const double l1 = std::sqrt(std::max(0.0, tr / 2 + disc));
    const double l2 = std::sqrt(std::max(0.0, tr / 2 - disc));
    if (!(l1 <= kMaxStartStretch && l2 >= kMinStartStretch))
      throw MeshError(fmt::format(
          "capsule.initial_shape = \"{}\" on capsule.mesh = \"{}\": triangle {} is {} by {:.3g} "
          "from the stress-free shape (principal stretches {:.3g} and {:.3g}; a start may "
          "stretch the wall by at most {:g} and compress it to {:g}): the initial shape "
          "does not fit this mesh (squashed or degenerate triangles); map it from a sphere "
          "mesh (capsule.mesh = \"icosphere:N_E\") or give a shape closer to the mesh",
          what, reference.source, t, l1 > kMaxStartStretch ? "stretched" : "compressed",
          l1 > kMaxStartStretch ? l1 : l2, l1, l2, kMaxStartStretch, kMinStartStretch));
    const auto n = triangle_normal(x, v[0], v[1], v[2]);
    const double nn = numerics::norm(n);
    normal[t] = {n[0] / nn, n[1] / nn, n[2] / nn};
  }
  // A fold: neighbouring triangles whose normals turn by more than 120 degrees (the
  // ladder meshes and the red cell: 18-34 degrees) is an inverted or folded start.
  std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> first;
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i)
    {
      const std::int32_t a = flat[3 * t + i], b = flat[3 * t + (i + 1) % 3];
      const auto key = std::minmax(a, b);
      const auto [it, fresh] = first.emplace(key, t);
      if (fresh)
        continue;
      const auto& n1 = normal[it->second];
      const auto& n2 = normal[t];
      if (n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2] < -0.5)
        throw MeshError(fmt::format(
            "capsule.initial_shape = \"{}\" on capsule.mesh = \"{}\": triangles {} and {} fold "
            "onto each other (their normals turn by more than 120 degrees across their "
            "edge): the initial shape is inverted or folded on this mesh",
            what, reference.source, it->second, t));
    }
}

} // namespace capsule::mesh
