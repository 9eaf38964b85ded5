#include "driver/cost_model.h"

#include "shipped_data.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace capsule::driver
{
namespace
{
/// The treecode's cost over the direct sum's for one single-layer evaluation of
/// @p pairs target-source pairs (model "treecode_ratio": P1 icosphere points measured by
/// bench/far_field_cost, 3 far-rule points a triangle), log-log interpolated in the pairs,
/// the end slopes extended; 1 without at least two points.
double treecode_ratio(const nlohmann::json& model, double pairs)
{
  std::vector<std::pair<double, double>> p;
  for (const auto& q : model.at("treecode_ratio").at("points"))
  {
    const double ne = q.at("N_E").get<double>(), r = q.at("ratio").get<double>();
    if (ne > 0 && r > 0)
      p.emplace_back(std::log((ne / 2 + 2) * ne * 3), std::log(r));
  }
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end(),
                      [](const auto& a, const auto& b) { return a.first == b.first; }),
          p.end());
  if (p.size() < 2 || !(pairs > 0))
    return 1.0;
  const double x = std::log(pairs);
  std::size_t k = 1;
  while (k + 1 < p.size() && x > p[k].first)
    ++k;
  const double t = (x - p[k - 1].first) / (p[k].first - p[k - 1].first);
  return std::exp(p[k - 1].second + t * (p[k].second - p[k - 1].second));
}

} // namespace

nlohmann::json plan_model()
{
  const char* text = analysis::shipped::plan_model_json;
  if (!text || !*text)
    throw std::runtime_error("capsule plan: data/plan_model.json was not embedded at build "
                             "time (run demos/plan/plan_model and re-run cmake)");
  return nlohmann::json::parse(text);
}

std::string cost_family(const std::string& wall, const std::string& element)
{
  return wall + "_" + element;
}

/// The far field a run of element @p p2 / P1 with @p nodes nodes would use: the scene's
/// fluid.far_field and (if the scene gives it) fluid.far_rule, else the element's default
/// rule, as the run's setup resolves them (run_setup.cpp).
fluid::FarFieldChoice candidate_far_field(const std::string& far_field, const std::string& far_rule,
                                          bool p2, int nodes, double* pairs)
{
  const double ne = std::max(1.0, p2 ? (nodes - 2) / 2.0 : 2.0 * (nodes - 2));
  const std::string rule = far_rule.empty() ? (p2 ? "dunavant6" : "dunavant3") : far_rule;
  const double pts = fluid::far_points_per_triangle(fluid::far_rule_from_string(rule));
  if (pairs)
    *pairs = double(nodes) * ne * pts;
  return fluid::choose_far_field(far_field, std::nullopt, 0.6, std::size_t(nodes),
                                 std::size_t(ne), p2 ? 2 : 1, pts);
}

/// Seconds per evaluation of the shipped cost shape, N (a + b N): b N^2 holds the direct
/// far sum (the membrane's b of the same element; a shell's larger b keeps its excess);
/// where the run's far field resolves to the treecode that part is scaled by the measured
/// treecode ratio (which includes the near corrections common to both sums, so it
/// overstates the treecode's share a little).
double cost_shape(const nlohmann::json& model, const std::string& fam, int nodes,
                  const std::string& far_field, const std::string& far_rule)
{
  const auto& costs = model.at("cost_per_evaluation");
  const auto& c = costs.at(fam);
  const bool p2 = fam.size() > 3 && fam.substr(fam.size() - 3) == "_p2";
  const double b = c.at("b").get<double>();
  double far = b * nodes;
  if (nodes > 2 && model.contains("treecode_ratio"))
  {
    double pairs = 0;
    if (candidate_far_field(far_field, far_rule, p2, nodes, &pairs).method == fluid::FarField::treecode)
    {
      const std::string mem = p2 ? "membrane_p2" : "membrane_p1";
      const double bsum = costs.contains(mem) ? std::min(b, costs.at(mem).at("b").get<double>()) : b;
      far = (bsum * treecode_ratio(model, pairs) + (b - bsum)) * nodes;
    }
  }
  return nodes * (c.at("a").get<double>() + far);
}

double predicted_seconds_per_evaluation(const std::string& wall, const std::string& element,
                                        std::size_t nodes, const std::string& far_field,
                                        const std::string& far_rule)
{
  try
  {
    return cost_shape(plan_model(), cost_family(wall, element), static_cast<int>(nodes),
                      far_field, far_rule);
  }
  catch (const std::exception&)
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

} // namespace capsule::driver
