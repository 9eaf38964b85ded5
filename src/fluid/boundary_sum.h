// The production sum of the single layer (Eq. 14), written once for every element kind:
// far-rule source points summed by one vectorized loop per target (far_sum), and the
// elements near the target (found with a cell list) corrected from the far rule to the
// accurate one. Internal to src/fluid; the element kinds are FlatTriangles
// (stokeslet.cpp) and CurvedTriangles (stokeslet_p2.cpp).
#pragma once

#include "fluid/point_sum.h"
#include "fluid/stokeslet.h"
#include "fluid/treecode.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace capsule::fluid
{

/// Far-rule source points y_j and their weighted loads w_j q(y_j), structure of arrays.
struct SourcePoints
{
  std::vector<double> yx, yy, yz, fx, fy, fz;
  /// Add the point @p y with load @p f times the weight @p w.
  void push(const point_kernel::Vec3& y, const point_kernel::Vec3& f, double w)
  {
    yx.push_back(y[0]), yy.push_back(y[1]), yz.push_back(y[2]);
    fx.push_back(w * f[0]), fy.push_back(w * f[1]), fz.push_back(w * f[2]);
  }
  std::size_t size() const { return yx.size(); }
};

/// The elements near each target, boundary_sum's correction set: those whose centroid
/// lies within opt.correction_factor diameters of the target or that hold it as a node
/// (weight 1), and with opt.correction_blend > 0 those in the blend band beyond (weight
/// the C2 step 1 - (10 s^3 - 15 s^4 + 6 s^5), s the band fraction: the velocity and its
/// first two derivatives are continuous where an element leaves the near set). Over the
/// element centroids (cx, cy, cz), diameters and their cell list, whose cells are at
/// least the largest reach.
template <int Nodes>
struct NearElements
{
  std::span<const double> x;
  std::span<const std::int32_t> tri;
  const std::vector<double>&cx, &cy, &cz, &diam;
  const CellList& cells;
  const StokesletOptions& opt;

  /// f(e, w) for every element e near target node @p i, in the cell list's order.
  template <typename F>
  void operator()(std::size_t i, F&& f) const
  {
    const double blend = opt.correction_blend;
    const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
    const auto ii = static_cast<std::int32_t>(i);
    cells.around(xi, yi, zi,
                 [&](std::int32_t e)
                 {
                   const double dx = xi - cx[e], dy = yi - cy[e], dz = zi - cz[e];
                   const double reach = opt.correction_factor * diam[e];
                   const std::int32_t* nodes = &tri[Nodes * e];
                   bool touches = false;
                   for (int k = 0; k < Nodes; ++k)
                     touches = touches || nodes[k] == ii;
                   const double d2 = dx * dx + dy * dy + dz * dz;
                   if (touches || d2 <= reach * reach)
                     f(e, 1.0);
                   else if (blend > 0 && d2 < reach * reach * (1 + blend) * (1 + blend))
                   {
                     const double s = (std::sqrt(d2) / reach - 1) / blend;
                     f(e, 1 - s * s * s * (10 + s * (-15 + 6 * s)));
                   }
                 });
  }
};

/// The near pairs (target, element) of the targets [i0, i1): listed target by target in
/// NearElements' order (first[i - i0] .. first[i - i0 + 1]: target i's pairs, with their
/// element, target and weight), and the same pairs element by element (efirst[e] ..
/// efirst[e + 1] index epair, targets in increasing order), for element kinds that reuse
/// one element's quadrature across its near targets. Threads (OpenMP) over targets; the
/// lists do not depend on the number of threads.
struct NearPairs
{
  std::vector<std::size_t> first, efirst, epair;
  std::vector<std::int32_t> element, target;
  std::vector<double> weight;
};

template <int Nodes>
NearPairs near_pairs(const NearElements<Nodes>& near_elements, std::size_t i0, std::size_t i1,
                     std::size_t ne)
{
  const std::size_t nt = i1 - i0;
  NearPairs P;
  P.first.assign(nt + 1, 0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = i0; i < i1; ++i)
  {
    std::size_t n = 0;
    near_elements(i, [&](std::int32_t, double) { ++n; });
    P.first[i - i0 + 1] = n;
  }
  for (std::size_t k = 0; k < nt; ++k)
    P.first[k + 1] += P.first[k];
  const std::size_t np_near = P.first[nt];
  P.element.resize(np_near), P.target.resize(np_near), P.weight.resize(np_near);
#pragma omp parallel for schedule(static)
  for (std::size_t i = i0; i < i1; ++i)
  {
    std::size_t p = P.first[i - i0];
    near_elements(i,
                  [&](std::int32_t e, double w)
                  {
                    P.target[p] = static_cast<std::int32_t>(i);
                    P.weight[p] = w;
                    P.element[p++] = e;
                  });
  }
  // The same pairs element by element (counting sort: targets in increasing order).
  P.efirst.assign(ne + 1, 0);
  for (std::size_t p = 0; p < np_near; ++p)
    ++P.efirst[P.element[p] + 1];
  for (std::size_t e = 0; e < ne; ++e)
    P.efirst[e + 1] += P.efirst[e];
  P.epair.resize(np_near);
  std::vector<std::size_t> fill(P.efirst.begin(), P.efirst.end() - 1);
  for (std::size_t p = 0; p < np_near; ++p)
    P.epair[fill[P.element[p]]++] = p;
  return P;
}

/// v_i = -1/(8 pi mu) sum_e int_e G(x_i - y) . q(y) dS(y) for the targets of @p opt, over
/// the elements of kind @p E, which provides
///   E::nodes                                      nodes per triangle;
///   E::by_element                                 near pairs computed element by
///                                                 element (true) or target by target;
///   prepare(e, SourcePoints&, centroid, diameter) the far-rule points of element e, its
///                                                 centroid and diameter;
///   finish(SourcePoints&)                         points not owned by one element;
///   near_corrections(e, targets, out)             out[k] = accurate - far rule of e at
///                                                 target node targets[k], for all the
///                                                 near targets of e at once (so that an
///                                                 element can reuse its own quadrature
///                                                 geometry across them).
/// The near pairs (target, element) are listed target by target in the cell list's order;
/// with E::by_element they are computed element by element (threads over elements), else
/// target by target; either way each target sums its pairs in the listed order, so the
/// result does not depend on the number of threads or ranks, nor on by_element.
template <class E>
void boundary_sum(std::span<const double> x, std::span<const std::int32_t> tri, double mu,
                  std::span<double> v, const StokesletOptions& opt, E& el, const char* name)
{
  using point_kernel::Vec3;
  if (!(opt.correction_factor >= 1.0))
    throw std::invalid_argument(std::string(name) + ": correction_factor must be >= 1");
  const std::size_t nn = x.size() / 3, ne = tri.size() / E::nodes;
  SourcePoints src;
  std::vector<double> cx(ne), cy(ne), cz(ne), diam(ne);
  double max_reach = 0;
  for (std::size_t e = 0; e < ne; ++e)
  {
    Vec3 ce;
    el.prepare(e, src, ce, diam[e]);
    cx[e] = ce[0], cy[e] = ce[1], cz[e] = ce[2];
    max_reach = std::max(max_reach, opt.correction_factor * diam[e]);
  }
  el.finish(src);
  const std::size_t np = src.size();
  // With a blend the corrections fade out between correction_factor and (1 + blend)
  // correction_factor diameters: no jump where an element crosses the radius.
  const double blend = opt.correction_blend;
  if (!(blend >= 0.0) || !std::isfinite(blend))
    throw std::invalid_argument(std::string(name) + ": correction_blend must be >= 0");
  max_reach *= 1.0 + blend;
  const CellList cells(cx, cy, cz, max_reach);
  const double c = -1.0 / (8 * M_PI * mu);
  const std::size_t i0 = std::min(opt.target_begin, nn),
                    i1 = std::max(i0, std::min(opt.target_end, nn));
  std::fill(v.begin(), v.begin() + 3 * i0, 0.0);
  std::fill(v.begin() + 3 * i1, v.end(), 0.0);
  // The far rule over every source point: by the treecode for all targets at once, or
  // per target below (the direct sum).
  std::vector<double> far;
  if (opt.far_field == FarField::treecode)
  {
    far.resize(3 * (i1 - i0));
    treecode_stokeslet_sum(x, i0, i1, src.yx.data(), src.yy.data(), src.yz.data(),
                           src.fx.data(), src.fy.data(), src.fz.data(), np, opt.treecode, far);
  }

  // Near pairs, target by target: the elements whose centroid lies within
  // correction_factor diameters of the target, and those holding it as a node.
  const NearElements<E::nodes> near_elements{x, tri, cx, cy, cz, diam, cells, opt};
  // Element kinds that reuse one element's quadrature geometry across its near targets
  // (E::by_element) get the pairs element by element; the others target by target. The
  // per-pair values and their order of summation are the same either way.
  NearPairs pairs;
  std::vector<Vec3> contrib;
  if constexpr (E::by_element)
  {
    pairs = near_pairs(near_elements, i0, i1, ne);
    const auto& efirst = pairs.efirst;
    const auto& epair = pairs.epair;
    const auto& pair_target = pairs.target;
    // Accurate minus far rule for every pair, element by element.
    contrib.resize(pairs.element.size());
#pragma omp parallel
    {
      std::vector<std::int32_t> targets;
      std::vector<Vec3> out;
#pragma omp for schedule(dynamic, 16)
      for (std::size_t e = 0; e < ne; ++e)
      {
        const std::size_t b = efirst[e], n = efirst[e + 1] - b;
        if (n == 0)
          continue;
        targets.resize(n), out.resize(n);
        for (std::size_t k = 0; k < n; ++k)
          targets[k] = pair_target[epair[b + k]];
        el.near_corrections(e, targets, out);
        for (std::size_t k = 0; k < n; ++k)
          contrib[epair[b + k]] = out[k];
      }
    }
  }

#pragma omp parallel for schedule(static)
  for (std::size_t i = i0; i < i1; ++i)
  {
    const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
    // Far rule over every source point (a point at distance 0 is skipped).
    double acc[3];
    if (far.empty())
      far_sum(xi, yi, zi, src.yx.data(), src.yy.data(), src.yz.data(), src.fx.data(),
              src.fy.data(), src.fz.data(), np, acc);
    else
      acc[0] = far[3 * (i - i0)], acc[1] = far[3 * (i - i0) + 1], acc[2] = far[3 * (i - i0) + 2];
    // Near elements: replace the far rule by the accurate one.
    Vec3 corr{0, 0, 0};
    if constexpr (E::by_element)
      for (std::size_t p = pairs.first[i - i0]; p < pairs.first[i - i0 + 1]; ++p)
      {
        const double w = pairs.weight[p];
        for (int d = 0; d < 3; ++d)
          corr[d] += w == 1.0 ? contrib[p][d] : w * contrib[p][d];
      }
    else
    {
      const std::int32_t target = static_cast<std::int32_t>(i);
      near_elements(i,
                    [&](std::int32_t e, double w)
                    {
                      Vec3 o;
                      el.near_corrections(e, std::span<const std::int32_t>(&target, 1),
                                          std::span<Vec3>(&o, 1));
                      for (int d = 0; d < 3; ++d)
                        corr[d] += w == 1.0 ? o[d] : w * o[d];
                    });
    }
    v[3 * i] = c * (acc[0] + corr[0]);
    v[3 * i + 1] = c * (acc[1] + corr[1]);
    v[3 * i + 2] = c * (acc[2] + corr[2]);
  }
}

/// What a SingleLayerOperator keeps of one geometry (boundary_operator): the far-rule
/// source positions, the far rule's weighted loads as a function of the nodal loads, and
/// the near corrections as 3x3 blocks per (target, node), rows by target.
struct OperatorParts
{
  std::size_t i0 = 0, i1 = 0;      ///< the targets [i0, i1)
  SourcePoints positions;          ///< far-rule source points (their loads unused)
  /// The far-rule source points and weighted loads of the nodal loads q (the same points,
  /// in the same order, as @p positions).
  std::function<void(std::span<const double> q, SourcePoints&)> sources;
  std::vector<std::size_t> row;    ///< row[i - i0] .. row[i - i0 + 1]: target i's blocks
  std::vector<std::int32_t> col;   ///< the node of each block
  std::vector<std::array<double, 9>> block; ///< accurate - far rule, row major: B q_col
};

/// boundary_sum's near corrections of one geometry as a linear map of the nodal loads: the
/// same near pairs and weights (NearElements), each pair's correction of each node's load
/// taken from E::near_corrections under unit loads (so the element kinds keep one
/// quadrature code), summed per (target, node) into @p out. @p make(q) returns an element
/// policy over the loads q (with x and tri). Threads (OpenMP) over elements and targets;
/// the blocks do not depend on the number of threads.
template <class E, class MakeE>
void boundary_operator(std::span<const double> x, std::span<const std::int32_t> tri,
                       const StokesletOptions& opt, MakeE&& make, OperatorParts& out,
                       const char* name)
{
  using point_kernel::Vec3;
  if (!(opt.correction_factor >= 1.0))
    throw std::invalid_argument(std::string(name) + ": correction_factor must be >= 1");
  const double blend = opt.correction_blend;
  if (!(blend >= 0.0) || !std::isfinite(blend))
    throw std::invalid_argument(std::string(name) + ": correction_blend must be >= 0");
  const std::size_t nn = x.size() / 3, ne = tri.size() / E::nodes;
  std::vector<double> cx(ne), cy(ne), cz(ne), diam(ne);
  double max_reach = 0;
  {
    const std::vector<double> zero(x.size(), 0.0);
    E el = make(std::span<const double>(zero));
    out.positions = SourcePoints{};
    for (std::size_t e = 0; e < ne; ++e)
    {
      Vec3 ce;
      el.prepare(e, out.positions, ce, diam[e]);
      cx[e] = ce[0], cy[e] = ce[1], cz[e] = ce[2];
      max_reach = std::max(max_reach, opt.correction_factor * diam[e]);
    }
    el.finish(out.positions);
  }
  max_reach *= 1.0 + blend;
  const CellList cells(cx, cy, cz, max_reach);
  const std::size_t i0 = std::min(opt.target_begin, nn),
                    i1 = std::max(i0, std::min(opt.target_end, nn)), nt = i1 - i0;
  out.i0 = i0, out.i1 = i1;
  const NearElements<E::nodes> near_elements{x, tri, cx, cy, cz, diam, cells, opt};

  // The near pairs target by target (boundary_sum's order), then element by element.
  const NearPairs pairs = near_pairs(near_elements, i0, i1, ne);
  const auto& first = pairs.first;
  const auto& efirst = pairs.efirst;
  const auto& epair = pairs.epair;
  const auto& pair_element = pairs.element;
  const auto& pair_target = pairs.target;
  const auto& pair_weight = pairs.weight;
  const std::size_t np_near = pair_element.size();
  // Each pair's 3x3 block per element node: column d is the correction of a unit load
  // in direction d at that node.
  constexpr int nb = E::nodes * 9;
  std::vector<double> pb(np_near * nb);
#pragma omp parallel
  {
    std::vector<double> unit(x.size(), 0.0);
    E el = make(std::span<const double>(unit));
    std::vector<std::int32_t> targets;
    std::vector<Vec3> o;
#pragma omp for schedule(dynamic, 16)
    for (std::size_t e = 0; e < ne; ++e)
    {
      const std::size_t b = efirst[e], n = efirst[e + 1] - b;
      if (n == 0)
        continue;
      targets.resize(n), o.resize(n);
      for (std::size_t k = 0; k < n; ++k)
        targets[k] = pair_target[epair[b + k]];
      for (int k = 0; k < E::nodes; ++k)
        for (int d = 0; d < 3; ++d)
        {
          const std::size_t u = 3 * std::size_t(tri[E::nodes * e + k]) + d;
          unit[u] = 1;
          el.near_corrections(e, targets, o);
          unit[u] = 0;
          for (std::size_t t = 0; t < n; ++t)
            for (int a = 0; a < 3; ++a)
              pb[epair[b + t] * nb + 9 * k + 3 * a + d] = o[t][a];
        }
    }
  }
  // Summed per (target, node): count the distinct nodes of each row, then fill.
  out.row.assign(nt + 1, 0);
  auto for_row = [&](std::size_t r, std::vector<std::int32_t>& slot, auto&& f)
  {
    std::size_t n = 0;
    for (std::size_t p = first[r]; p < first[r + 1]; ++p)
      for (int k = 0; k < E::nodes; ++k)
      {
        const std::int32_t node = tri[E::nodes * pair_element[p] + k];
        if (slot[node] < 0)
          slot[node] = static_cast<std::int32_t>(n++);
        f(node, std::size_t(slot[node]), &pb[p * nb + 9 * k], pair_weight[p]);
      }
    for (std::size_t p = first[r]; p < first[r + 1]; ++p)
      for (int k = 0; k < E::nodes; ++k)
        slot[tri[E::nodes * pair_element[p] + k]] = -1;
    return n;
  };
#pragma omp parallel
  {
    std::vector<std::int32_t> slot(nn, -1);
#pragma omp for schedule(static)
    for (std::size_t r = 0; r < nt; ++r)
      out.row[r + 1] = for_row(r, slot, [](std::int32_t, std::size_t, const double*, double) {});
  }
  for (std::size_t r = 0; r < nt; ++r)
    out.row[r + 1] += out.row[r];
  out.col.assign(out.row[nt], 0);
  out.block.assign(out.row[nt], std::array<double, 9>{});
#pragma omp parallel
  {
    std::vector<std::int32_t> slot(nn, -1);
#pragma omp for schedule(static)
    for (std::size_t r = 0; r < nt; ++r)
      for_row(r, slot,
              [&](std::int32_t node, std::size_t k, const double* B, double w)
              {
                const std::size_t j = out.row[r] + k;
                out.col[j] = node;
                for (int c = 0; c < 9; ++c)
                  out.block[j][c] += w * B[c];
              });
  }
}

/// boundary_operator() on flat P1 triangles (stokeslet.cpp) and on curved P2 triangles
/// (stokeslet_p2.cpp): the single_layer_kernels() table's operator_parts.
void stokeslet_operator_parts(std::span<const double> x, std::span<const std::int32_t> tri,
                              const StokesletOptions& opt, OperatorParts& out);
void stokeslet_p2_operator_parts(std::span<const double> x, std::span<const std::int32_t> tri,
                                 const StokesletOptions& opt, OperatorParts& out);

} // namespace capsule::fluid
