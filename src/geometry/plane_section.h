// Cross-section of a triangulated surface by a coordinate plane (capsule profiles).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace capsule::geometry
{

/// Segments where the plane {x[axis] = offset} cuts the triangles, each as (a0, b0, a1,
/// b1) in the two other coordinates in cyclic order (axis 2: (x, y); 0: (y, z); 1: (z, x)).
std::vector<std::array<double, 4>> plane_section(std::span<const double> x,
                                                 std::span<const std::int32_t> tri,
                                                 int axis, double offset);

} // namespace capsule::geometry
