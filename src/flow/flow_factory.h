// Turn a scene's [flow] table into the undisturbed flow.
#pragma once

#include "flow/background_flow.h"
#include "io/scene.h"

#include <memory>

namespace capsule::flow
{

/// The flow of flow.type (rate 1 in run units): SimpleShear, PlanarExtension or
/// LinearFlow(flow.gradient).
std::unique_ptr<BackgroundFlow> make_flow(const io::Scene& scene);

/// Twice the largest eigenvalue of the strain-rate tensor E = (L + L^T)/2, divided by
/// the flow's rate: 1 for simple shear, 2 for planar extension. The strain that deforms
/// a capsule is Ca_s times this ("shear-equivalent" capillary number factor).
double shear_equivalent_factor(const BackgroundFlow& flow);

} // namespace capsule::flow
