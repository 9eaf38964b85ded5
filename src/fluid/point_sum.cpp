#include "fluid/point_sum.h"

#include <cmath>
#include <immintrin.h>

namespace capsule::fluid
{
#if defined(__AVX512F__)
namespace
{
/// 1/|r| from |r|^2 per lane (0 where |r|^2 = 0): rsqrt14 and two Newton steps, relative
/// error ~1e-16, an order cheaper than sqrt and divide on this hardware.
inline __m512d inverse_distance(__m512d r2)
{
  const __m512d half = _mm512_set1_pd(0.5), three_halves = _mm512_set1_pd(1.5);
  const __mmask8 nonzero = _mm512_cmp_pd_mask(r2, _mm512_setzero_pd(), _CMP_GT_OQ);
  __m512d ir = _mm512_maskz_rsqrt14_pd(nonzero, r2);
  const __m512d h = _mm512_mul_pd(half, r2);
  ir = _mm512_mul_pd(ir, _mm512_fnmadd_pd(h, _mm512_mul_pd(ir, ir), three_halves));
  ir = _mm512_mul_pd(ir, _mm512_fnmadd_pd(h, _mm512_mul_pd(ir, ir), three_halves));
  return ir;
}
} // namespace
#elif defined(__AVX2__) && defined(__FMA__)
namespace
{
/// 1/|r| from |r|^2 per lane (0 where |r|^2 = 0), for 1e-30 < |r|^2 < 1e30: the
/// single-precision rsqrt (relative error < 3.7e-4) and three Newton steps in double
/// (3.7e-4 -> 2e-7 -> 6e-14 -> rounding), cheaper than sqrt and divide on AVX2 hardware.
inline __m256d inverse_distance(__m256d r2)
{
  const __m256d half = _mm256_set1_pd(0.5), three_halves = _mm256_set1_pd(1.5);
  const __m256d nonzero = _mm256_cmp_pd(r2, _mm256_setzero_pd(), _CMP_GT_OQ);
  __m256d ir = _mm256_and_pd(_mm256_cvtps_pd(_mm_rsqrt_ps(_mm256_cvtpd_ps(r2))), nonzero);
  const __m256d h = _mm256_mul_pd(half, r2);
  for (int k = 0; k < 3; ++k)
    ir = _mm256_mul_pd(ir, _mm256_fnmadd_pd(h, _mm256_mul_pd(ir, ir), three_halves));
  return ir;
}
} // namespace
#endif

/// sum_j G(x - y_j) . f_j over source points j (SoA), skipping points at distance 0.
/// With AVX-512, 1/|r| comes from rsqrt14 and two Newton steps (relative error
/// ~1e-16, an order cheaper than sqrt and divide on this hardware); with AVX2, from the
/// single-precision rsqrt and three Newton steps (for 1e-30 < |r|^2 < 1e30); otherwise a
/// plain loop the compiler vectorizes.
void far_sum(double xi, double yi, double zi, const double* px, const double* py,
             const double* pz, const double* gx, const double* gy, const double* gz,
             std::size_t np, double* out)
{
#if defined(__AVX512F__)
  __m512d vax = _mm512_setzero_pd(), vay = vax, vaz = vax;
  const __m512d X = _mm512_set1_pd(xi), Y = _mm512_set1_pd(yi), Z = _mm512_set1_pd(zi);
  for (std::size_t j = 0; j < np; j += 8)
  {
    const std::size_t left = np - j;
    const __mmask8 lane = left >= 8 ? 0xFF : static_cast<__mmask8>((1u << left) - 1);
    // Masked-off lanes load y = 0, f = 0: they add nothing.
    const __m512d rx = _mm512_sub_pd(X, _mm512_maskz_loadu_pd(lane, px + j));
    const __m512d ry = _mm512_sub_pd(Y, _mm512_maskz_loadu_pd(lane, py + j));
    const __m512d rz = _mm512_sub_pd(Z, _mm512_maskz_loadu_pd(lane, pz + j));
    const __m512d fx = _mm512_maskz_loadu_pd(lane, gx + j);
    const __m512d fy = _mm512_maskz_loadu_pd(lane, gy + j);
    const __m512d fz = _mm512_maskz_loadu_pd(lane, gz + j);
    const __m512d r2 = _mm512_fmadd_pd(rx, rx, _mm512_fmadd_pd(ry, ry, _mm512_mul_pd(rz, rz)));
    const __m512d ir = inverse_distance(r2);
    const __m512d ir3 = _mm512_mul_pd(ir, _mm512_mul_pd(ir, ir));
    const __m512d rf = _mm512_mul_pd(
        _mm512_fmadd_pd(rx, fx, _mm512_fmadd_pd(ry, fy, _mm512_mul_pd(rz, fz))), ir3);
    vax = _mm512_fmadd_pd(fx, ir, _mm512_fmadd_pd(rx, rf, vax));
    vay = _mm512_fmadd_pd(fy, ir, _mm512_fmadd_pd(ry, rf, vay));
    vaz = _mm512_fmadd_pd(fz, ir, _mm512_fmadd_pd(rz, rf, vaz));
  }
  // (_mm512_reduce_add_pd trips a false -Wmaybe-uninitialized in GCC 12.)
  alignas(64) double lanes[3][8];
  _mm512_store_pd(lanes[0], vax);
  _mm512_store_pd(lanes[1], vay);
  _mm512_store_pd(lanes[2], vaz);
  for (int d = 0; d < 3; ++d)
  {
    out[d] = 0;
    for (int k = 0; k < 8; ++k)
      out[d] += lanes[d][k];
  }
#elif defined(__AVX2__) && defined(__FMA__)
  __m256d vax = _mm256_setzero_pd(), vay = vax, vaz = vax;
  const __m256d X = _mm256_set1_pd(xi), Y = _mm256_set1_pd(yi), Z = _mm256_set1_pd(zi);
  const std::size_t n4 = np & ~std::size_t(3);
  for (std::size_t j = 0; j < n4; j += 4)
  {
    const __m256d rx = _mm256_sub_pd(X, _mm256_loadu_pd(px + j));
    const __m256d ry = _mm256_sub_pd(Y, _mm256_loadu_pd(py + j));
    const __m256d rz = _mm256_sub_pd(Z, _mm256_loadu_pd(pz + j));
    const __m256d fx = _mm256_loadu_pd(gx + j), fy = _mm256_loadu_pd(gy + j),
                  fz = _mm256_loadu_pd(gz + j);
    const __m256d r2 = _mm256_fmadd_pd(rx, rx, _mm256_fmadd_pd(ry, ry, _mm256_mul_pd(rz, rz)));
    const __m256d ir = inverse_distance(r2);
    const __m256d ir3 = _mm256_mul_pd(ir, _mm256_mul_pd(ir, ir));
    const __m256d rf = _mm256_mul_pd(
        _mm256_fmadd_pd(rx, fx, _mm256_fmadd_pd(ry, fy, _mm256_mul_pd(rz, fz))), ir3);
    vax = _mm256_fmadd_pd(fx, ir, _mm256_fmadd_pd(rx, rf, vax));
    vay = _mm256_fmadd_pd(fy, ir, _mm256_fmadd_pd(ry, rf, vay));
    vaz = _mm256_fmadd_pd(fz, ir, _mm256_fmadd_pd(rz, rf, vaz));
  }
  alignas(32) double lanes[3][4];
  _mm256_store_pd(lanes[0], vax);
  _mm256_store_pd(lanes[1], vay);
  _mm256_store_pd(lanes[2], vaz);
  for (int d = 0; d < 3; ++d)
    out[d] = (lanes[d][0] + lanes[d][1]) + (lanes[d][2] + lanes[d][3]);
  for (std::size_t j = n4; j < np; ++j)
  {
    const double rx = xi - px[j], ry = yi - py[j], rz = zi - pz[j];
    const double r2 = rx * rx + ry * ry + rz * rz;
    if (!(r2 > 0))
      continue;
    const double ir = 1.0 / std::sqrt(r2);
    const double rf = (rx * gx[j] + ry * gy[j] + rz * gz[j]) * ir * ir * ir;
    out[0] += gx[j] * ir + rx * rf;
    out[1] += gy[j] * ir + ry * rf;
    out[2] += gz[j] * ir + rz * rf;
  }
#else
  double ax = 0, ay = 0, az = 0;
#pragma omp simd reduction(+ : ax, ay, az)
  for (std::size_t j = 0; j < np; ++j)
  {
    double rx = xi - px[j], ry = yi - py[j], rz = zi - pz[j];
    double r2 = rx * rx + ry * ry + rz * rz;
    double m = r2 > 0 ? 1.0 : 0.0;
    double ir = m / std::sqrt(r2 + (1.0 - m));
    double rf = (rx * gx[j] + ry * gy[j] + rz * gz[j]) * ir * ir * ir;
    ax += gx[j] * ir + rx * rf;
    ay += gy[j] * ir + ry * rf;
    az += gz[j] * ir + rz * rf;
  }
  out[0] = ax, out[1] = ay, out[2] = az;
#endif
}

} // namespace capsule::fluid

namespace capsule::fluid
{
namespace
{
/// The double layer's far sums, with (Moment) or without the geometric moment: one body
/// for both, so that the velocity part is the same operations in the same order (bit for
/// bit the same values) whether or not the moment is accumulated.
template <bool Moment>
void stresslet_sum(double xi, double yi, double zi, const double* px, const double* py,
                   const double* pz, const double* nx, const double* ny, const double* nz,
                   const double* ux, const double* uy, const double* uz, std::size_t np,
                   double* out)
{
  constexpr int nacc = Moment ? 9 : 3;
#if defined(__AVX512F__)
  __m512d acc[nacc];
  for (auto& a : acc)
    a = _mm512_setzero_pd();
  const __m512d X = _mm512_set1_pd(xi), Y = _mm512_set1_pd(yi), Z = _mm512_set1_pd(zi);
  for (std::size_t j = 0; j < np; j += 8)
  {
    const std::size_t left = np - j;
    const __mmask8 lane = left >= 8 ? 0xFF : static_cast<__mmask8>((1u << left) - 1);
    // r = y - x; masked-off lanes load y = 0, n = 0: they add nothing (n = 0).
    const __m512d rx = _mm512_sub_pd(_mm512_maskz_loadu_pd(lane, px + j), X);
    const __m512d ry = _mm512_sub_pd(_mm512_maskz_loadu_pd(lane, py + j), Y);
    const __m512d rz = _mm512_sub_pd(_mm512_maskz_loadu_pd(lane, pz + j), Z);
    const __m512d r2 = _mm512_fmadd_pd(rx, rx, _mm512_fmadd_pd(ry, ry, _mm512_mul_pd(rz, rz)));
    const __m512d ir = inverse_distance(r2);
    const __m512d ir2 = _mm512_mul_pd(ir, ir);
    const __m512d ir5 = _mm512_mul_pd(_mm512_mul_pd(ir2, ir2), ir);
    const __m512d rn = _mm512_mul_pd(
        _mm512_fmadd_pd(rx, _mm512_maskz_loadu_pd(lane, nx + j),
                        _mm512_fmadd_pd(ry, _mm512_maskz_loadu_pd(lane, ny + j),
                                        _mm512_mul_pd(rz, _mm512_maskz_loadu_pd(lane, nz + j)))),
        ir5);
    const __m512d ru = _mm512_mul_pd(
        _mm512_fmadd_pd(rx, _mm512_maskz_loadu_pd(lane, ux + j),
                        _mm512_fmadd_pd(ry, _mm512_maskz_loadu_pd(lane, uy + j),
                                        _mm512_mul_pd(rz, _mm512_maskz_loadu_pd(lane, uz + j)))),
        rn);
    acc[0] = _mm512_fmadd_pd(ru, rx, acc[0]);
    acc[1] = _mm512_fmadd_pd(ru, ry, acc[1]);
    acc[2] = _mm512_fmadd_pd(ru, rz, acc[2]);
    if constexpr (Moment)
    {
      const __m512d rnx = _mm512_mul_pd(rn, rx), rny = _mm512_mul_pd(rn, ry);
      acc[3] = _mm512_fmadd_pd(rnx, rx, acc[3]);
      acc[4] = _mm512_fmadd_pd(rnx, ry, acc[4]);
      acc[5] = _mm512_fmadd_pd(rnx, rz, acc[5]);
      acc[6] = _mm512_fmadd_pd(rny, ry, acc[6]);
      acc[7] = _mm512_fmadd_pd(rny, rz, acc[7]);
      acc[8] = _mm512_fmadd_pd(_mm512_mul_pd(rn, rz), rz, acc[8]);
    }
  }
  alignas(64) double lanes[8];
  for (int d = 0; d < nacc; ++d)
  {
    _mm512_store_pd(lanes, acc[d]);
    out[d] = 0;
    for (int k = 0; k < 8; ++k)
      out[d] += lanes[k];
  }
  std::size_t j0 = np; // no scalar tail
#elif defined(__AVX2__) && defined(__FMA__)
  __m256d acc[nacc];
  for (auto& a : acc)
    a = _mm256_setzero_pd();
  const __m256d X = _mm256_set1_pd(xi), Y = _mm256_set1_pd(yi), Z = _mm256_set1_pd(zi);
  const std::size_t j0 = np & ~std::size_t(3);
  for (std::size_t j = 0; j < j0; j += 4)
  {
    const __m256d rx = _mm256_sub_pd(_mm256_loadu_pd(px + j), X);
    const __m256d ry = _mm256_sub_pd(_mm256_loadu_pd(py + j), Y);
    const __m256d rz = _mm256_sub_pd(_mm256_loadu_pd(pz + j), Z);
    const __m256d r2 = _mm256_fmadd_pd(rx, rx, _mm256_fmadd_pd(ry, ry, _mm256_mul_pd(rz, rz)));
    const __m256d ir = inverse_distance(r2);
    const __m256d ir2 = _mm256_mul_pd(ir, ir);
    const __m256d ir5 = _mm256_mul_pd(_mm256_mul_pd(ir2, ir2), ir);
    const __m256d rn = _mm256_mul_pd(
        _mm256_fmadd_pd(rx, _mm256_loadu_pd(nx + j),
                        _mm256_fmadd_pd(ry, _mm256_loadu_pd(ny + j),
                                        _mm256_mul_pd(rz, _mm256_loadu_pd(nz + j)))),
        ir5);
    const __m256d ru = _mm256_mul_pd(
        _mm256_fmadd_pd(rx, _mm256_loadu_pd(ux + j),
                        _mm256_fmadd_pd(ry, _mm256_loadu_pd(uy + j),
                                        _mm256_mul_pd(rz, _mm256_loadu_pd(uz + j)))),
        rn);
    acc[0] = _mm256_fmadd_pd(ru, rx, acc[0]);
    acc[1] = _mm256_fmadd_pd(ru, ry, acc[1]);
    acc[2] = _mm256_fmadd_pd(ru, rz, acc[2]);
    if constexpr (Moment)
    {
      const __m256d rnx = _mm256_mul_pd(rn, rx), rny = _mm256_mul_pd(rn, ry);
      acc[3] = _mm256_fmadd_pd(rnx, rx, acc[3]);
      acc[4] = _mm256_fmadd_pd(rnx, ry, acc[4]);
      acc[5] = _mm256_fmadd_pd(rnx, rz, acc[5]);
      acc[6] = _mm256_fmadd_pd(rny, ry, acc[6]);
      acc[7] = _mm256_fmadd_pd(rny, rz, acc[7]);
      acc[8] = _mm256_fmadd_pd(_mm256_mul_pd(rn, rz), rz, acc[8]);
    }
  }
  alignas(32) double lanes[4];
  for (int d = 0; d < nacc; ++d)
  {
    _mm256_store_pd(lanes, acc[d]);
    out[d] = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
  }
#else
  for (int d = 0; d < nacc; ++d)
    out[d] = 0;
  const std::size_t j0 = 0;
#endif
  // The scalar loop: the whole sum without SIMD, the remainder with AVX2.
  for (std::size_t j = j0; j < np; ++j)
  {
    const double rx = px[j] - xi, ry = py[j] - yi, rz = pz[j] - zi;
    const double r2 = rx * rx + ry * ry + rz * rz;
    if (!(r2 > 0))
      continue;
    const double ir = 1.0 / std::sqrt(r2);
    const double ir5 = ir * ir * ir * ir * ir;
    const double rn = (rx * nx[j] + ry * ny[j] + rz * nz[j]) * ir5;
    const double ru = (rx * ux[j] + ry * uy[j] + rz * uz[j]) * rn;
    out[0] += ru * rx, out[1] += ru * ry, out[2] += ru * rz;
    if constexpr (Moment)
    {
      out[3] += rn * rx * rx, out[4] += rn * rx * ry, out[5] += rn * rx * rz;
      out[6] += rn * ry * ry, out[7] += rn * ry * rz, out[8] += rn * rz * rz;
    }
  }
}
} // namespace

void far_stresslet_sum(double xi, double yi, double zi, const double* px, const double* py,
                       const double* pz, const double* nx, const double* ny, const double* nz,
                       const double* ux, const double* uy, const double* uz, std::size_t np,
                       double* out)
{
  stresslet_sum<true>(xi, yi, zi, px, py, pz, nx, ny, nz, ux, uy, uz, np, out);
}

void far_stresslet_velocity_sum(double xi, double yi, double zi, const double* px,
                                const double* py, const double* pz, const double* nx,
                                const double* ny, const double* nz, const double* ux,
                                const double* uy, const double* uz, std::size_t np,
                                double* out)
{
  stresslet_sum<false>(xi, yi, zi, px, py, pz, nx, ny, nz, ux, uy, uz, np, out);
}

void far_symmetric_stresslet_sum(double xi, double yi, double zi, const double* px,
                                 const double* py, const double* pz, const double* const* S,
                                 std::size_t np, double* out)
{
  const double *s0 = S[0], *s1 = S[1], *s2 = S[2], *s3 = S[3], *s4 = S[4], *s5 = S[5];
  double a0 = 0, a1 = 0, a2 = 0;
#pragma omp simd reduction(+ : a0, a1, a2)
  for (std::size_t j = 0; j < np; ++j)
  {
    const double rx = px[j] - xi, ry = py[j] - yi, rz = pz[j] - zi;
    const double r2 = rx * rx + ry * ry + rz * rz;
    const double m = r2 > 0 ? 1.0 : 0.0;
    const double ir = m / std::sqrt(r2 + (1.0 - m));
    const double ir2 = ir * ir;
    const double q = s0[j] * rx * rx + s3[j] * ry * ry + s5[j] * rz * rz
                     + 2 * (s1[j] * rx * ry + s2[j] * rx * rz + s4[j] * ry * rz);
    const double c = q * ir2 * ir2 * ir;
    a0 += c * rx, a1 += c * ry, a2 += c * rz;
  }
  out[0] = a0, out[1] = a1, out[2] = a2;
}

void far_stresslet_moment_sum(double xi, double yi, double zi, const double* px,
                              const double* py, const double* pz, const double* nx,
                              const double* ny, const double* nz, std::size_t np, double* out)
{
  double m00 = 0, m01 = 0, m02 = 0, m11 = 0, m12 = 0, m22 = 0;
#pragma omp simd reduction(+ : m00, m01, m02, m11, m12, m22)
  for (std::size_t j = 0; j < np; ++j)
  {
    const double rx = px[j] - xi, ry = py[j] - yi, rz = pz[j] - zi;
    const double r2 = rx * rx + ry * ry + rz * rz;
    const double m = r2 > 0 ? 1.0 : 0.0;
    const double ir = m / std::sqrt(r2 + (1.0 - m));
    const double ir2 = ir * ir;
    const double rn = (rx * nx[j] + ry * ny[j] + rz * nz[j]) * ir2 * ir2 * ir;
    m00 += rn * rx * rx, m01 += rn * rx * ry, m02 += rn * rx * rz;
    m11 += rn * ry * ry, m12 += rn * ry * rz, m22 += rn * rz * rz;
  }
  out[0] = m00, out[1] = m01, out[2] = m02, out[3] = m11, out[4] = m12, out[5] = m22;
}

} // namespace capsule::fluid
