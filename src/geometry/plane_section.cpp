#include "geometry/plane_section.h"

namespace capsule::geometry
{

std::vector<std::array<double, 4>> plane_section(std::span<const double> x,
                                                 std::span<const std::int32_t> tri,
                                                 int axis, double offset)
{
  const int ia = (axis + 1) % 3, ib = (axis + 2) % 3;
  std::vector<std::array<double, 4>> seg;
  for (std::size_t e = 0; e < tri.size() / 3; ++e)
  {
    double pts[2][2];
    int np = 0;
    for (int k = 0; k < 3 && np < 2; ++k)
    {
      auto i = tri[3 * e + k], j = tri[3 * e + (k + 1) % 3];
      double di = x[3 * i + axis] - offset, dj = x[3 * j + axis] - offset;
      // Half-open rule: a vertex exactly on the plane counts on the positive side.
      if ((di >= 0) == (dj >= 0))
        continue;
      double s = di / (di - dj);
      pts[np][0] = x[3 * i + ia] + s * (x[3 * j + ia] - x[3 * i + ia]);
      pts[np][1] = x[3 * i + ib] + s * (x[3 * j + ib] - x[3 * i + ib]);
      ++np;
    }
    if (np == 2)
      seg.push_back({pts[0][0], pts[0][1], pts[1][0], pts[1][1]});
  }
  return seg;
}

} // namespace capsule::geometry
