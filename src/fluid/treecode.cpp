#include "fluid/treecode.h"

#include "fluid/point_sum.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace capsule::fluid
{
namespace
{
/// A node of a tree over points: the points perm[begin, end), their bounding box, its
/// centre and half-diagonal, children contiguous from first_child.
struct Node
{
  std::size_t begin, end;
  double lo[3], hi[3], c[3], r;
  std::int32_t first_child = -1, nchild = 0;
  std::int64_t proxy = -1; ///< first proxy of the cluster (sources only), -1: none
  std::size_t size() const { return end - begin; }
};

/// Build a tree over the points (p[0][k], p[1][k], p[2][k]) for k in perm: a node of
/// more than @p leaf points is bisected along each dimension whose extent exceeds
/// 1/sqrt(2) of the largest one (2, 4 or 8 children, as BaryTree does), empty children
/// dropped. perm is reordered so that every node holds a contiguous range.
std::vector<Node> build_tree(const double* const p[3], std::vector<std::uint32_t>& perm,
                             std::size_t leaf)
{
  std::vector<Node> nodes;
  nodes.push_back(Node{0, perm.size(), {}, {}, {}, 0});
  for (std::size_t k = 0; k < nodes.size(); ++k)
  {
    Node nd = nodes[k];
    for (int d = 0; d < 3; ++d)
    {
      nd.lo[d] = INFINITY, nd.hi[d] = -INFINITY;
      for (std::size_t s = nd.begin; s < nd.end; ++s)
      {
        const double v = p[d][perm[s]];
        nd.lo[d] = std::min(nd.lo[d], v), nd.hi[d] = std::max(nd.hi[d], v);
      }
      nd.c[d] = 0.5 * (nd.lo[d] + nd.hi[d]);
    }
    const double ex[3] = {nd.hi[0] - nd.lo[0], nd.hi[1] - nd.lo[1], nd.hi[2] - nd.lo[2]};
    nd.r = 0.5 * std::sqrt(ex[0] * ex[0] + ex[1] * ex[1] + ex[2] * ex[2]);
    const double emax = std::max({ex[0], ex[1], ex[2]});
    if (nd.size() > leaf && emax > 0)
    {
      // Split the range by each chosen dimension in turn.
      std::vector<std::size_t> cuts{nd.begin, nd.end};
      for (int d = 0; d < 3; ++d)
      {
        if (!(ex[d] > emax / std::sqrt(2.0)))
          continue;
        std::vector<std::size_t> next{nd.begin};
        for (std::size_t q = 0; q + 1 < cuts.size(); ++q)
        {
          auto mid = std::partition(perm.begin() + cuts[q], perm.begin() + cuts[q + 1],
                                    [&](std::uint32_t s) { return p[d][s] < nd.c[d]; });
          next.push_back(static_cast<std::size_t>(mid - perm.begin()));
          next.push_back(cuts[q + 1]);
        }
        cuts = next;
      }
      // A split that leaves every point on one side (an extent of a few ulps, whose
      // midpoint rounds to an end) would repeat forever: the node stays a leaf.
      std::size_t nonempty = 0;
      for (std::size_t q = 0; q + 1 < cuts.size(); ++q)
        nonempty += cuts[q + 1] > cuts[q];
      if (nonempty > 1)
      {
        nd.first_child = static_cast<std::int32_t>(nodes.size());
        for (std::size_t q = 0; q + 1 < cuts.size(); ++q)
          if (cuts[q + 1] > cuts[q])
          {
            nodes.push_back(Node{cuts[q], cuts[q + 1], {}, {}, {}, 0});
            ++nd.nchild;
          }
      }
    }
    nodes[k] = nd;
  }
  return nodes;
}

/// Chebyshev points of the second kind on [c - h, c + h], s_m = c + h cos(m pi / n), and
/// their barycentric weights (-1)^m, halved at both ends.
void chebyshev(double c, double h, int n, double* s, double* w)
{
  for (int m = 0; m <= n; ++m)
  {
    s[m] = c + h * std::cos(M_PI * m / n);
    w[m] = (m % 2 ? -1.0 : 1.0) * (m == 0 || m == n ? 0.5 : 1.0);
  }
}

/// The n + 1 Lagrange basis values at y (barycentric formula of the second kind), exact
/// at a node.
void lagrange(double y, int n, const double* s, const double* w, double* a)
{
  double sum = 0;
  for (int m = 0; m <= n; ++m)
  {
    const double d = y - s[m];
    if (d == 0)
    {
      std::fill(a, a + n + 1, 0.0);
      a[m] = 1;
      return;
    }
    a[m] = w[m] / d;
    sum += a[m];
  }
  for (int m = 0; m <= n; ++m)
    a[m] /= sum;
}
} // namespace

/// The trees, the proxy points and the interaction lists of one geometry (targets and
/// source points); the weights of each sum are applied to them.
struct FarFieldTree::Impl
{
  TreecodeOptions opt;
  std::size_t i0 = 0, i1 = 0, np = 0;
  int n = 0;
  std::size_t P = 0;
  std::vector<Node> src;
  std::vector<std::uint32_t> sperm;
  std::vector<double> s[3];               ///< source positions in tree order
  std::vector<std::int32_t> with_proxies; ///< source nodes with proxies
  std::vector<double> q[3];               ///< proxy positions
  std::vector<double> t[3];               ///< target positions
  std::vector<std::uint32_t> tperm;
  std::vector<Node> tnodes;
  std::vector<std::int32_t> batches;
  /// Per batch (CSR): clusters acting through their proxies, direct source ranges.
  std::vector<std::size_t> approx_start, direct_start;
  std::vector<std::int32_t> approx;
  std::vector<std::size_t> direct; // begin, end pairs
  TreecodeStats st;

  /// Modified weights of @p in source components (original order) at every cluster's
  /// proxies: @p w_out[c] has P values per cluster.
  void weights(int in, const double* const* w, std::vector<double>* sorted,
               std::vector<double>* w_out) const
  {
    for (int c = 0; c < in; ++c)
    {
      sorted[c].resize(np);
      for (std::size_t k = 0; k < np; ++k)
        sorted[c][k] = w[c][sperm[k]];
      w_out[c].assign(with_proxies.size() * P, 0.0);
    }
    const int n1 = n + 1, n2 = n1 * n1;
#pragma omp parallel for schedule(dynamic)
    for (std::size_t k = 0; k < with_proxies.size(); ++k)
    {
      const Node& nd = src[with_proxies[k]];
      double cs[3][32], cw[3][32], a[3][32], a23[32 * 32];
      for (int d = 0; d < 3; ++d)
        chebyshev(nd.c[d], 0.5 * (nd.hi[d] - nd.lo[d]), n, cs[d], cw[d]);
      const std::size_t o = k * P;
      for (std::size_t j = nd.begin; j < nd.end; ++j)
      {
        for (int d = 0; d < 3; ++d)
          lagrange(s[d][j], n, cs[d], cw[d], a[d]);
        // The (m2, m3) products once, then one contiguous (vectorizable) row per m1.
        for (int m2 = 0; m2 < n1; ++m2)
          for (int m3 = 0; m3 < n1; ++m3)
            a23[m2 * n1 + m3] = a[1][m2] * a[2][m3];
        for (int c = 0; c < in; ++c)
        {
          const double g = sorted[c][j];
          for (int m1 = 0; m1 < n1; ++m1)
          {
            const double a1g = a[0][m1] * g;
            double* qc = w_out[c].data() + o + std::size_t(m1) * n2;
#pragma omp simd
            for (int m = 0; m < n2; ++m)
              qc[m] += a1g * a23[m];
          }
        }
      }
    }
  }

  /// out[OUT (i - i0) + d] = sum over the batch lists of sum(target, points, weights).
  template <int IN, int OUT, class Sum>
  void evaluate(const double* const* w, std::span<double> out, Sum&& sum) const
  {
    if (out.size() < OUT * (i1 - i0))
      throw std::invalid_argument("treecode: output size");
    std::fill(out.begin(), out.begin() + OUT * (i1 - i0), 0.0);
    if (batches.empty())
      return;
    std::vector<double> sorted[IN], qw[IN];
    weights(IN, w, sorted, qw);
#pragma omp parallel for schedule(dynamic)
    for (std::size_t b = 0; b < batches.size(); ++b)
    {
      const Node& B = tnodes[batches[b]];
      for (std::size_t k = B.begin; k < B.end; ++k)
      {
        const std::size_t i = tperm[k];
        if (i < i0 || i >= i1)
          continue;
        const double xi = t[0][i], yi = t[1][i], zi = t[2][i];
        double acc[OUT] = {}, part[OUT];
        const double* wp[IN];
        for (std::size_t a = approx_start[b]; a < approx_start[b + 1]; ++a)
        {
          const std::size_t o = static_cast<std::size_t>(src[approx[a]].proxy);
          for (int c = 0; c < IN; ++c)
            wp[c] = qw[c].data() + o;
          sum(xi, yi, zi, q[0].data() + o, q[1].data() + o, q[2].data() + o, wp, P, part);
          for (int d = 0; d < OUT; ++d)
            acc[d] += part[d];
        }
        for (std::size_t r = direct_start[b]; r < direct_start[b + 1]; r += 2)
        {
          const std::size_t j = direct[r];
          for (int c = 0; c < IN; ++c)
            wp[c] = sorted[c].data() + j;
          sum(xi, yi, zi, s[0].data() + j, s[1].data() + j, s[2].data() + j, wp,
              direct[r + 1] - j, part);
          for (int d = 0; d < OUT; ++d)
            acc[d] += part[d];
        }
        for (int d = 0; d < OUT; ++d)
          out[OUT * (i - i0) + d] = acc[d];
      }
    }
  }
};

FarFieldTree::FarFieldTree(std::span<const double> x, std::size_t i0, std::size_t i1,
                           const double* yx, const double* yy, const double* yz, std::size_t np,
                           const TreecodeOptions& opt)
    : _d(std::make_unique<Impl>())
{
  if (opt.degree < 1 || opt.degree > 20)
    throw std::invalid_argument("treecode: degree must be in [1, 20]");
  if (!(opt.theta > 0 && opt.theta < 1))
    throw std::invalid_argument("treecode: theta must be in (0, 1)");
  if (x.size() >= (std::size_t(1) << 32) || np >= (std::size_t(1) << 32))
    throw std::invalid_argument("treecode: at most 2^32 - 1 sources and targets");
  if (i1 < i0 || 3 * i1 > x.size())
    throw std::invalid_argument("treecode: target range");
  Impl& D = *_d;
  D.opt = opt, D.i0 = i0, D.i1 = i1, D.np = np, D.n = opt.degree;
  const int n1 = D.n + 1;
  D.P = std::size_t(n1) * n1 * n1;
  if (i1 == i0 || np == 0)
  {
    D.approx_start.assign(1, 0), D.direct_start.assign(1, 0);
    return;
  }
  const std::size_t P = D.P;

  // Source tree; the source positions in tree order.
  D.sperm.resize(np);
  std::iota(D.sperm.begin(), D.sperm.end(), 0u);
  const double* sp[3] = {yx, yy, yz};
  D.src = build_tree(sp, D.sperm, std::max<std::size_t>(1, opt.leaf_size));
  for (int c = 0; c < 3; ++c)
  {
    D.s[c].resize(np);
    for (std::size_t k = 0; k < np; ++k)
      D.s[c][k] = sp[c][D.sperm[k]];
  }
  // Proxies of every cluster larger than its proxy set.
  for (std::size_t k = 0; k < D.src.size(); ++k)
    if (D.src[k].size() > P)
    {
      D.src[k].proxy = static_cast<std::int64_t>(D.with_proxies.size() * P);
      D.with_proxies.push_back(static_cast<std::int32_t>(k));
    }
  D.st.clusters = D.with_proxies.size();
  for (auto& v : D.q)
    v.resize(D.with_proxies.size() * P);
  for (std::size_t w = 0; w < D.with_proxies.size(); ++w)
  {
    const Node& nd = D.src[D.with_proxies[w]];
    double cs[3][32], cw[3][32];
    for (int d = 0; d < 3; ++d)
      chebyshev(nd.c[d], 0.5 * (nd.hi[d] - nd.lo[d]), D.n, cs[d], cw[d]);
    for (int m1 = 0; m1 < n1; ++m1)
      for (int m2 = 0; m2 < n1; ++m2)
        for (int m3 = 0; m3 < n1; ++m3)
        {
          const std::size_t k = w * P + (std::size_t(m1) * n1 + m2) * n1 + m3;
          D.q[0][k] = cs[0][m1], D.q[1][k] = cs[1][m2], D.q[2][k] = cs[2][m3];
        }
  }

  // Target batches: the leaves of a tree over all the targets of x, whatever [i0, i1)
  // is, so that a target gets the same batch, lists and sums (bit for bit) when MPI
  // ranks share the targets; batches without a target in [i0, i1) are skipped.
  const std::size_t nall = x.size() / 3;
  for (int d = 0; d < 3; ++d)
  {
    D.t[d].resize(nall);
    for (std::size_t k = 0; k < nall; ++k)
      D.t[d][k] = x[3 * k + d];
  }
  D.tperm.resize(nall);
  std::iota(D.tperm.begin(), D.tperm.end(), 0u);
  const double* tp[3] = {D.t[0].data(), D.t[1].data(), D.t[2].data()};
  D.tnodes = build_tree(tp, D.tperm, std::max<std::size_t>(1, opt.batch_size));
  for (std::size_t k = 0; k < D.tnodes.size(); ++k)
    if (D.tnodes[k].nchild == 0)
    {
      bool mine = false;
      for (std::size_t j = D.tnodes[k].begin; j < D.tnodes[k].end && !mine; ++j)
        mine = D.tperm[j] >= i0 && D.tperm[j] < i1;
      if (mine)
        D.batches.push_back(static_cast<std::int32_t>(k));
    }
  D.st.batches = D.batches.size();

  // The interaction lists of each batch (in parallel, then joined in batch order).
  const std::size_t nb = D.batches.size();
  std::vector<std::vector<std::int32_t>> ap(nb);
  std::vector<std::vector<std::size_t>> dr(nb);
  double proxy_pairs = 0, direct_pairs = 0;
  const double theta = opt.theta;
#pragma omp parallel reduction(+ : proxy_pairs, direct_pairs)
  {
    std::vector<std::int32_t> stack;
#pragma omp for schedule(dynamic)
    for (std::size_t b = 0; b < nb; ++b)
    {
      const Node& B = D.tnodes[D.batches[b]];
      stack.assign(1, 0);
      while (!stack.empty())
      {
        const Node& S = D.src[stack.back()];
        stack.pop_back();
        const double dx = B.c[0] - S.c[0], dy = B.c[1] - S.c[1], dz = B.c[2] - S.c[2];
        const double sep = B.r + S.r;
        if (S.proxy >= 0 && sep * sep < theta * theta * (dx * dx + dy * dy + dz * dz))
          ap[b].push_back(static_cast<std::int32_t>(&S - D.src.data()));
        else if (S.nchild == 0 || S.size() <= P)
          dr[b].push_back(S.begin), dr[b].push_back(S.end);
        else
          for (std::int32_t c = 0; c < S.nchild; ++c)
            stack.push_back(S.first_child + c);
      }
      std::size_t nd = 0, in_range = 0;
      for (std::size_t k = 0; k < dr[b].size(); k += 2)
        nd += dr[b][k + 1] - dr[b][k];
      for (std::size_t k = B.begin; k < B.end; ++k)
        in_range += D.tperm[k] >= i0 && D.tperm[k] < i1;
      proxy_pairs += double(in_range) * double(ap[b].size() * P);
      direct_pairs += double(in_range) * double(nd);
    }
  }
  D.approx_start.assign(1, 0), D.direct_start.assign(1, 0);
  for (std::size_t b = 0; b < nb; ++b)
  {
    D.approx.insert(D.approx.end(), ap[b].begin(), ap[b].end());
    D.direct.insert(D.direct.end(), dr[b].begin(), dr[b].end());
    D.approx_start.push_back(D.approx.size());
    D.direct_start.push_back(D.direct.size());
  }
  D.st.proxy_pairs = proxy_pairs, D.st.direct_pairs = direct_pairs;
}

FarFieldTree::~FarFieldTree() = default;

TreecodeStats FarFieldTree::stats() const { return _d->st; }

void FarFieldTree::stokeslet(const double* fx, const double* fy, const double* fz,
                             std::span<double> out) const
{
  const double* w[3] = {fx, fy, fz};
  _d->evaluate<3, 3>(w, out,
                     [](double x, double y, double z, const double* px, const double* py,
                      const double* pz, const double* const* g, std::size_t n, double* o)
                   { far_sum(x, y, z, px, py, pz, g[0], g[1], g[2], n, o); });
}

void FarFieldTree::stresslet(const double* const* S, std::span<double> out) const
{
  _d->evaluate<6, 3>(S, out,
                     [](double x, double y, double z, const double* px, const double* py,
                      const double* pz, const double* const* g, std::size_t n, double* o)
                   { far_symmetric_stresslet_sum(x, y, z, px, py, pz, g, n, o); });
}

void FarFieldTree::stresslet_moment(const double* nx, const double* ny, const double* nz,
                                    std::span<double> out) const
{
  const double* w[3] = {nx, ny, nz};
  _d->evaluate<3, 6>(w, out,
                     [](double x, double y, double z, const double* px, const double* py,
                      const double* pz, const double* const* g, std::size_t n, double* o)
                   { far_stresslet_moment_sum(x, y, z, px, py, pz, g[0], g[1], g[2], n, o); });
}

TreecodeStats treecode_stokeslet_sum(std::span<const double> x, std::size_t i0,
                                     std::size_t i1, const double* yx, const double* yy,
                                     const double* yz, const double* fx, const double* fy,
                                     const double* fz, std::size_t np,
                                     const TreecodeOptions& opt, std::span<double> out)
{
  if (i1 < i0 || out.size() < 3 * (i1 - i0))
    throw std::invalid_argument("treecode: target range or output size");
  const FarFieldTree tree(x, i0, i1, yx, yy, yz, np, opt);
  tree.stokeslet(fx, fy, fz, out);
  return tree.stats();
}

} // namespace capsule::fluid
