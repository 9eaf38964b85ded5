// Whether a point is inside a closed triangulated surface: the generalized winding number
// (the solid angle the surface subtends at the point over 4 pi; Van Oosterom & Strackee
// 1983 per triangle). Used to refuse capsules that overlap at the start.
#pragma once

#include "numerics/vec3.h"

#include <cstdint>
#include <span>

namespace capsule::geometry
{

/// The winding number of the closed, outward oriented surface (@p x 3 per node, @p tri
/// of elements of @p order; a six-node triangle counts by its flat vertex triangle) around
/// @p p: 1 inside, 0 outside, fractional on or near the surface.
double winding_number(std::span<const double> x, std::span<const std::int32_t> tri, int order,
                      const numerics::Vec3& p);

} // namespace capsule::geometry
