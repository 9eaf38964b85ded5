// Node normals of a triangulated surface.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace capsule::geometry
{

/// Unit area-weighted node normals (3 per node) of the surface with node positions @p x
/// (3 per node) and outward triangles @p tri.
std::vector<double> node_normals(std::span<const double> x, std::span<const std::int32_t> tri);

} // namespace capsule::geometry
