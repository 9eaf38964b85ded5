// The flows a scene can name (flow.type): one registry entry per flow.
#pragma once

#include "flow/background_flow.h"

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace capsule::flow
{

/// What a flow is built from: the numbers of the scene's [flow] table that flows read.
struct FlowInput
{
  std::array<double, 9> gradient{}; ///< flow.gradient (row major; the linear flow)
};

/// One kind of flow, as the scene's flow.type names it.
struct FlowKind
{
  std::string name; ///< flow.type
  std::string help; ///< the flow and its rate, for --help
  /// Build it (rate 1 in run units).
  std::function<std::unique_ptr<BackgroundFlow>(const FlowInput&)> make;
};

/// Every flow, in the order --help lists them. Adding a flow is its class in
/// src/flow/NAME.{h,cpp} and one entry here.
const std::vector<FlowKind>& flow_kinds();

/// The flow named @p name; throws std::invalid_argument for a name not in flow_kinds().
std::unique_ptr<BackgroundFlow> make_flow(const std::string& name, const FlowInput& input);

/// Twice the largest eigenvalue of the strain-rate tensor E = (L + L^T)/2, divided by
/// the flow's rate: 1 for simple shear, 2 for planar extension. The strain that deforms
/// a capsule is Ca_s times this ("shear-equivalent" capillary number factor).
double shear_equivalent_factor(const BackgroundFlow& flow);

} // namespace capsule::flow
