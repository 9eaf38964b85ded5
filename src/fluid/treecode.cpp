#include "fluid/treecode.h"

#include "fluid/point_sum.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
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

TreecodeStats treecode_stokeslet_sum(std::span<const double> x, std::size_t i0,
                                     std::size_t i1, const double* yx, const double* yy,
                                     const double* yz, const double* fx, const double* fy,
                                     const double* fz, std::size_t np,
                                     const TreecodeOptions& opt, std::span<double> out)
{
  if (opt.degree < 1 || opt.degree > 20)
    throw std::invalid_argument("treecode: degree must be in [1, 20]");
  if (!(opt.theta > 0 && opt.theta < 1))
    throw std::invalid_argument("treecode: theta must be in (0, 1)");
  if (x.size() >= (std::size_t(1) << 32) || np >= (std::size_t(1) << 32))
    throw std::invalid_argument("treecode: at most 2^32 - 1 sources and targets");
  if (i1 < i0 || 3 * i1 > x.size() || out.size() < 3 * (i1 - i0))
    throw std::invalid_argument("treecode: target range or output size");
  TreecodeStats st;
  const std::size_t nt = i1 - i0;
  std::fill(out.begin(), out.begin() + 3 * nt, 0.0);
  if (nt == 0 || np == 0)
    return st;
  const int n = opt.degree, n1 = n + 1;
  const std::size_t P = std::size_t(n1) * n1 * n1;
  const std::size_t leaf = std::max<std::size_t>(1, opt.leaf_size);

  // Source tree; the sources copied in tree order.
  std::vector<std::uint32_t> sperm(np);
  std::iota(sperm.begin(), sperm.end(), 0u);
  const double* sp[3] = {yx, yy, yz};
  std::vector<Node> src = build_tree(sp, sperm, leaf);
  std::vector<double> s[6];
  const double* sf[6] = {yx, yy, yz, fx, fy, fz};
  for (int c = 0; c < 6; ++c)
  {
    s[c].resize(np);
    for (std::size_t k = 0; k < np; ++k)
      s[c][k] = sf[c][sperm[k]];
  }

  const auto tA = std::chrono::steady_clock::now();
  // Proxies of every cluster larger than its proxy set: positions and modified weights.
  std::vector<std::int32_t> with_proxies;
  for (std::size_t k = 0; k < src.size(); ++k)
    if (src[k].size() > P)
    {
      src[k].proxy = static_cast<std::int64_t>(with_proxies.size() * P);
      with_proxies.push_back(static_cast<std::int32_t>(k));
    }
  st.clusters = with_proxies.size();
  std::vector<double> q[6];
  for (auto& v : q)
    v.assign(with_proxies.size() * P, 0.0);
#pragma omp parallel for schedule(dynamic)
  for (std::size_t w = 0; w < with_proxies.size(); ++w)
  {
    const Node& nd = src[with_proxies[w]];
    double cs[3][32], cw[3][32], a[3][32], a23[32 * 32];
    for (int d = 0; d < 3; ++d)
      chebyshev(nd.c[d], 0.5 * (nd.hi[d] - nd.lo[d]), n, cs[d], cw[d]);
    const std::size_t o = static_cast<std::size_t>(nd.proxy);
    double* QX = q[3].data() + o;
    double* QY = q[4].data() + o;
    double* QZ = q[5].data() + o;
    for (int m1 = 0; m1 < n1; ++m1)
      for (int m2 = 0; m2 < n1; ++m2)
        for (int m3 = 0; m3 < n1; ++m3)
        {
          const std::size_t k = (std::size_t(m1) * n1 + m2) * n1 + m3;
          q[0][o + k] = cs[0][m1], q[1][o + k] = cs[1][m2], q[2][o + k] = cs[2][m3];
        }
    for (std::size_t j = nd.begin; j < nd.end; ++j)
    {
      lagrange(s[0][j], n, cs[0], cw[0], a[0]);
      lagrange(s[1][j], n, cs[1], cw[1], a[1]);
      lagrange(s[2][j], n, cs[2], cw[2], a[2]);
      const double gx = s[3][j], gy = s[4][j], gz = s[5][j];
      // The (m2, m3) products once, then one contiguous (vectorizable) row per m1.
      const int n2 = n1 * n1;
      for (int m2 = 0; m2 < n1; ++m2)
        for (int m3 = 0; m3 < n1; ++m3)
          a23[m2 * n1 + m3] = a[1][m2] * a[2][m3];
      for (int m1 = 0; m1 < n1; ++m1)
      {
        const double a1 = a[0][m1];
        double* qx = QX + std::size_t(m1) * n2;
        double* qy = QY + std::size_t(m1) * n2;
        double* qz = QZ + std::size_t(m1) * n2;
#pragma omp simd
        for (int k = 0; k < n2; ++k)
        {
          const double wt = a1 * a23[k];
          qx[k] += wt * gx;
          qy[k] += wt * gy;
          qz[k] += wt * gz;
        }
      }
    }
  }

  const auto tB = std::chrono::steady_clock::now();
  // Target batches: the leaves of a tree over all the targets of x, whatever [i0, i1)
  // is, so that a target gets the same batch, lists and sums (bit for bit) when MPI
  // ranks share the targets; batches without a target in [i0, i1) are skipped.
  const std::size_t nall = x.size() / 3;
  std::vector<double> t[3];
  for (int d = 0; d < 3; ++d)
  {
    t[d].resize(nall);
    for (std::size_t k = 0; k < nall; ++k)
      t[d][k] = x[3 * k + d];
  }
  std::vector<std::uint32_t> tperm(nall);
  std::iota(tperm.begin(), tperm.end(), 0u);
  const double* tp[3] = {t[0].data(), t[1].data(), t[2].data()};
  const std::vector<Node> tnodes = build_tree(tp, tperm, std::max<std::size_t>(1, opt.batch_size));
  std::vector<std::int32_t> batches;
  for (std::size_t k = 0; k < tnodes.size(); ++k)
    if (tnodes[k].nchild == 0)
    {
      bool mine = false;
      for (std::size_t j = tnodes[k].begin; j < tnodes[k].end && !mine; ++j)
        mine = tperm[j] >= i0 && tperm[j] < i1;
      if (mine)
        batches.push_back(static_cast<std::int32_t>(k));
    }
  st.batches = batches.size();

  double proxy_pairs = 0, direct_pairs = 0;
  const double theta = opt.theta;
#pragma omp parallel reduction(+ : proxy_pairs, direct_pairs)
  {
    std::vector<std::int32_t> stack, approx;
    std::vector<std::size_t> direct; // begin, end pairs
#pragma omp for schedule(dynamic)
    for (std::size_t b = 0; b < batches.size(); ++b)
    {
      const Node& B = tnodes[batches[b]];
      approx.clear(), direct.clear(), stack.assign(1, 0);
      while (!stack.empty())
      {
        const Node& S = src[stack.back()];
        stack.pop_back();
        const double dx = B.c[0] - S.c[0], dy = B.c[1] - S.c[1], dz = B.c[2] - S.c[2];
        const double sep = B.r + S.r;
        if (S.proxy >= 0 && sep * sep < theta * theta * (dx * dx + dy * dy + dz * dz))
          approx.push_back(static_cast<std::int32_t>(&S - src.data()));
        else if (S.nchild == 0 || S.size() <= P)
          direct.push_back(S.begin), direct.push_back(S.end);
        else
          for (std::int32_t c = 0; c < S.nchild; ++c)
            stack.push_back(S.first_child + c);
      }
      std::size_t nd = 0;
      for (std::size_t k = 0; k < direct.size(); k += 2)
        nd += direct[k + 1] - direct[k];
      std::size_t in_range = 0;
      for (std::size_t k = B.begin; k < B.end; ++k)
        in_range += tperm[k] >= i0 && tperm[k] < i1;
      proxy_pairs += double(in_range) * double(approx.size() * P);
      direct_pairs += double(in_range) * double(nd);
      for (std::size_t k = B.begin; k < B.end; ++k)
      {
        const std::size_t i = tperm[k];
        if (i < i0 || i >= i1)
          continue;
        const double xi = t[0][i], yi = t[1][i], zi = t[2][i];
        double acc[3] = {0, 0, 0}, part[3];
        for (const std::int32_t c : approx)
        {
          const std::size_t o = static_cast<std::size_t>(src[c].proxy);
          far_sum(xi, yi, zi, q[0].data() + o, q[1].data() + o, q[2].data() + o,
                  q[3].data() + o, q[4].data() + o, q[5].data() + o, P, part);
          acc[0] += part[0], acc[1] += part[1], acc[2] += part[2];
        }
        for (std::size_t r = 0; r < direct.size(); r += 2)
        {
          const std::size_t j = direct[r];
          far_sum(xi, yi, zi, s[0].data() + j, s[1].data() + j, s[2].data() + j,
                  s[3].data() + j, s[4].data() + j, s[5].data() + j, direct[r + 1] - j,
                  part);
          acc[0] += part[0], acc[1] += part[1], acc[2] += part[2];
        }
        out[3 * (i - i0)] = acc[0], out[3 * (i - i0) + 1] = acc[1], out[3 * (i - i0) + 2] = acc[2];
      }
    }
  }
  st.proxy_pairs = proxy_pairs, st.direct_pairs = direct_pairs;
  if (std::getenv("CAPSULE_TREECODE_DEBUG"))
  {
    const auto tC = std::chrono::steady_clock::now();
    std::fprintf(stderr, "treecode: np %zu nt %zu clusters %zu batches %zu proxy %.3g direct %.3g weights %.3f s eval %.3f s\n",
                 np, nt, st.clusters, st.batches, proxy_pairs, direct_pairs,
                 std::chrono::duration<double>(tB - tA).count(), std::chrono::duration<double>(tC - tB).count());
  }
  return st;
}

} // namespace capsule::fluid
