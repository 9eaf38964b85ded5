// The shipped cost model of one velocity evaluation (data/plan_model.json, fitted to
// bench/step_breakdown): what capsule plan ranks its candidates by and what a run says it
// will cost before it starts. No run, no planner: a table and its formulas.
#pragma once

#include "fluid/far_field_choice.h"

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

namespace capsule::driver
{

/// data/plan_model.json as embedded at build time; throws std::runtime_error if it was not.
nlohmann::json plan_model();

/// The model's family name of a @p wall ("membrane", "shell") of @p element ("p1", "p2").
std::string cost_family(const std::string& wall, const std::string& element);

/// The far field a run of element P2 (@p p2) or P1 with @p nodes nodes would use: the
/// scene's fluid.far_field and (if the scene gives it) fluid.far_rule, else the element's
/// default rule, as the run's setup resolves them (run_setup.cpp); @p pairs (if given)
/// receives the target-source pairs of its far sum.
fluid::FarFieldChoice candidate_far_field(const std::string& far_field, const std::string& far_rule,
                                          bool p2, int nodes, double* pairs = nullptr);

/// Seconds per evaluation of the shipped cost shape, N (a + b N), for the family @p fam
/// with @p nodes nodes: b N^2 holds the direct far sum, scaled by the measured treecode
/// ratio where the far field resolves to the treecode.
double cost_shape(const nlohmann::json& model, const std::string& fam, int nodes,
                  const std::string& far_field = "auto", const std::string& far_rule = "");

/// Predicted seconds of one velocity evaluation (wall load + Stokeslet sum) on this
/// machine for a @p wall ("membrane" or "shell") of @p element ("p1", "p2") with
/// @p nodes nodes, from the shipped cost model (misfit 9-19 %; the far sum scaled by the
/// measured treecode ratio where @p far_field with the far rule @p far_rule ("": the
/// element's default) resolves to the treecode); NaN if the model has no such family.
double predicted_seconds_per_evaluation(const std::string& wall, const std::string& element,
                                        std::size_t nodes, const std::string& far_field = "auto",
                                        const std::string& far_rule = "");

} // namespace capsule::driver
